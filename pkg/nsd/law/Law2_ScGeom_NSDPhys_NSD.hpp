// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Nonlinear spring-dashpot contact law: Hertz spring, dashpot eta*d^xi, no attraction; Coulomb
// friction with a Mindlin-type tangential spring, computed only for frictional pairs.
#pragma once
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <atomic>
#include <core/Dispatching.hpp>
#include <mutex>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

class Law2_ScGeom_NSDPhys_NSD : public LawFunctor {
	void friction(ScGeom* geom, NSDPhys* phys, Real sqrtD, Real Fn, Vector3r& force, const Body* b1, const Body* b2, const Vector3r& shift2);
	void shearDashpot(ScGeom* geom, NSDPhys* phys, Real sqrtD, Real maxFs, bool slips, Vector3r& force, const Body* b1, const Body* b2,
	                  const Vector3r& shift2);
	void trackNormalEnergy(const NSDPhys* phys, const nsd::NormalForce& f, Real d, Real ddot, const Body* b1, const Body* b2);
	// The energy tracker's indices, shared by all threads of the loop: each registered by one thread under the
	// lock before any thread adds to it, and again when the tracker changed (another scene, O.energy.clear()).
	enum { ELAST, VISC, PLAST, N_ENERGIES };
	struct EnergySetup {
		std::mutex                        mutex;
		std::atomic<const EnergyTracker*> tracker { nullptr };
		std::atomic<int>                  ix[N_ENERGIES] { { -1 }, { -1 }, { -1 } };
	};
	shared_ptr<EnergySetup> energySetup { new EnergySetup };
	void                    addEnergy(int which, Real value);
	int                     registerEnergy(int which);

public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	FUNCTOR2D(ScGeom, NSDPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC(Law2_ScGeom_NSDPhys_NSD,LawFunctor,R"""(Nonlinear spring-dashpot (NSD) normal contact of [Huang2014]_, eq. 6:

$F_n=\max\left(0,\ K_n\delta^{3/2}+\eta_n\delta^\xi\dot\delta\right)$, $\dot\delta>0$ approaching; the contact is removed when $\delta\le 0$.

Friction (only if the pair's friction angle is non-zero): incremental shear force with the Mindlin tangent stiffness $k_s=k_{so}\sqrt\delta$ (each increment with the mean of $k_s$ at its two ends), capped by Coulomb's $|F_s|\le F_n\tan\varphi$; torques from the contact point. A pair with a shear dashpot (:yref:`NSDPhys.etas`, from :yref:`es<Ip2_FrictMat_FrictMat_NSDPhys.es>`) adds $-c_s\dot u_s$, $c_s=\eta_s\delta^{1/4}$, while the spring sticks, the sum within Coulomb's cap (:yref:`NSDPhys.shearViscous`). Without friction between two spheres only the central normal force is applied (its torque is zero); a contact with any other body (a box, a facet: its contact point is off the normal through the centre) applies the force at the contact point, torques included, and its approach rate is the normal relative velocity at the contact point (spins included). A clump member's force reaches its clump through NewtonIntegrator, with the torque of its lever arm to the clump's centre.

The law keeps :yref:`NormShearPhys.kn` $=1.5K_n\sqrt\delta$ and :yref:`NormShearPhys.ks` $=k_{so}\sqrt\delta$, and :yref:`NSDPhys.cn` $=\eta_n\delta^\xi$, for time steppers. With :yref:`Omega.trackEnergy` it reports (indices into the tracker set up once per tracker, by one thread) ``elastPotential`` ($\frac25K_n\delta^{5/2}$ plus the shear spring), ``viscDissip`` (work of the dashpots) and ``plastDissip`` (Coulomb slip).)""");
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_ScGeom_NSDPhys_NSD);

} // namespace yade
