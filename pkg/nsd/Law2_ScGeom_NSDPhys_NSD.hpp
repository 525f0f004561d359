// Nonlinear spring-dashpot contact law: Hertz spring, dashpot eta*d^xi, no attraction; Coulomb
// friction with a Mindlin-type tangential spring, computed only for frictional pairs.
#pragma once
#include "NSDPhys.hpp"
#include <core/Dispatching.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

class Law2_ScGeom_NSDPhys_NSD : public LawFunctor {
	void friction(ScGeom* geom, NSDPhys* phys, Real sqrtD, Real Fn, Vector3r& force);

public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	FUNCTOR2D(ScGeom, NSDPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_ScGeom_NSDPhys_NSD,LawFunctor,R"""(Nonlinear spring-dashpot (NSD) normal contact of [Huang2014]_, eq. 6:

$F_n=\max\left(0,\ K_n\delta^{3/2}+\eta_n\delta^\xi\dot\delta\right)$, $\dot\delta>0$ approaching; the contact is removed when $\delta\le 0$.

Friction (only if the pair's friction angle is non-zero): incremental shear force with the Mindlin tangent stiffness $k_s=k_{so}\sqrt\delta$, capped by Coulomb's $|F_s|\le F_n\tan\varphi$; torques from the contact point. Without friction only the central normal force is applied (no torque for spheres).

The law keeps :yref:`NormShearPhys.kn` $=1.5K_n\sqrt\delta$ and :yref:`NormShearPhys.ks` $=k_{so}\sqrt\delta$, and :yref:`NSDPhys.cn` $=\eta_n\delta^\xi$, for time steppers. With :yref:`Omega.trackEnergy` it reports ``elastPotential`` ($\frac25K_n\delta^{5/2}$ plus the shear spring), ``viscDissip`` (work of the dashpot) and ``plastDissip`` (Coulomb slip).)""",
		((int,elastPotentialIx,-1,(Attr::hidden|Attr::noSave),"Index of elastPotential in the energy tracker"))
		((int,viscDissipIx,-1,(Attr::hidden|Attr::noSave),"Index of viscDissip in the energy tracker"))
		((int,plastDissipIx,-1,(Attr::hidden|Attr::noSave),"Index of plastDissip in the energy tracker"))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_ScGeom_NSDPhys_NSD);

} // namespace yade
