// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "Law2_ScGeom_NSDPhys_NSD.hpp"
#include "ApproachRate.hpp"
#include "BodyDofs.hpp"
#include "NSDKernels.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

namespace yade {

YADE_PLUGIN((Law2_ScGeom_NSDPhys_NSD));

namespace {
	const char* const energyName[]  = { "elastPotential", "viscDissip", "plastDissip" };
	const bool        energyReset[] = { true, false, false };
}

int Law2_ScGeom_NSDPhys_NSD::registerEnergy(int which)
{
	EnergyTracker*              E = scene->energy.get();
	std::lock_guard<std::mutex> lock(energySetup->mutex);
	bool                        same = energySetup->tracker.load(std::memory_order_relaxed) == E;
	for (int k = 0; k < N_ENERGIES && same; ++k) { // a cleared tracker keeps its address but not our entries
		const int i = energySetup->ix[k].load(std::memory_order_relaxed);
		same        = i < 0 || (E->names.count(energyName[k]) && E->names[energyName[k]] == i);
	}
	if (!same) {
		energySetup->tracker.store(nullptr, std::memory_order_relaxed);
		for (auto& i : energySetup->ix)
			i.store(-1, std::memory_order_relaxed);
	}
	int i = energySetup->ix[which].load(std::memory_order_relaxed);
	if (i < 0) {
		E->findId(energyName[which], i, energyReset[which]);
		energySetup->ix[which].store(i, std::memory_order_release);
	}
	energySetup->tracker.store(E, std::memory_order_release);
	return i;
}

void Law2_ScGeom_NSDPhys_NSD::addEnergy(int which, Real value)
{
	EnergyTracker* E = scene->energy.get();
	int            i = energySetup->ix[which].load(std::memory_order_acquire);
	// fast path: registered for this tracker, still inside it (O.energy.clear() empties it)
	if (!(i >= 0 && energySetup->tracker.load(std::memory_order_acquire) == E && size_t(i) < E->energies.size())) i = registerEnergy(which);
	E->add(value, energyName[which], i, energyReset[which]);
}

void Law2_ScGeom_NSDPhys_NSD::trackNormalEnergy(const NSDPhys* phys, const nsd::NormalForce& f, Real d, Real ddot, const Body* b1, const Body* b2)
{
	if (d > 0) addEnergy(ELAST, nsd::elasticEnergy(d, phys->kno));
	// work of the dashpot force actually applied (after clipping) over the leapfrog's step centred on it, at the
	// pair's rate there: the lagged rate ddot minus this contact's own deceleration over half a step (the rate a
	// step earlier overcounts the work where the force changes fast, a coarse-stepped damped contact)
	if (phys->etan != 0) {
		const Real mr = nsd::effectiveMass(dofMass(b1, scene), dofMass(b2, scene));
		const Real h  = mr > 0 && std::isfinite(mr) ? scene->dt / (2 * mr) : Real(0);
		addEnergy(VISC, (f.total - f.elastic) * (ddot - h * f.total) * scene->dt);
	}
}

bool Law2_ScGeom_NSDPhys_NSD::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	ScGeom*    geom = static_cast<ScGeom*>(ig.get());
	NSDPhys*   phys = static_cast<NSDPhys*>(ip.get());
	const Real d    = geom->penetrationDepth;
	// a contact separating may still act over part of this step (nsd::stepShare); none can at d <= -R_min/100
	if (d <= 0 && !(phys->kno > 0 && d > -1e-2 * math::min(geom->refR1, geom->refR2))) return false;

	const Body::id_t id1 = I->getId1(), id2 = I->getId2();
	const Body*      b1 = Body::byId(id1, scene).get();
	const Body*      b2 = Body::byId(id2, scene).get();
	const State*     s1 = b1->state.get();
	const State*     s2 = b2->state.get();
	// A sphere's contact point lies on the normal through its centre: its spin does not enter the normal
	// relative velocity and its normal force has no torque. Any other body (a box, a facet, moving) is
	// pushed at the contact point, and its spin moves that point along the normal.
	const bool     centred = isSphere(b1) && isSphere(b2);
	const Vector3r shift2  = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
	const Vector3r shiftVel = scene->isPeriodic ? Vector3r(scene->cell->intrShiftVel(I->cellDist)) : Vector3r::Zero();
	const Real     ddot     = approachRate(geom->normal, *s1, geom->contactPoint - s1->se3.position, *s2, geom->contactPoint - s2->se3.position - shift2,
                                    shiftVel, !centred);
	// a step the contact starts or ends within acts with its share of that step (docs/physics.md §2.1)
	const nsd::StepShare    share = nsd::stepShare(d, ddot, scene->dt, phys->xi, I->iterMadeReal == scene->iter);
	if (d <= 0 && !share.partial) return false;
	const Real              sqrtD = d > 0 ? std::sqrt(d) : Real(0);
	const nsd::NormalForce  f     = share.partial ? nsd::normalForce(share, d, ddot, phys->kno, phys->etan, phys->xi)
	                                              : nsd::normalForce(d, sqrtD, ddot, phys->kno, phys->etan, phys->xi);
	phys->kn                      = f.kt;
	phys->cn                      = f.c;
	phys->normalForce             = f.total * geom->normal;
	Vector3r force                = -phys->normalForce; // on body 1

	if (scene->trackEnergy) trackNormalEnergy(phys, f, d, ddot, b1, b2);
	if (phys->isFrictional()) friction(geom, phys, sqrtD, f.total, force, b1, b2, shift2);
	if (phys->isFrictional() || !centred) {
		applyForceAtContactPoint(force, geom->contactPoint, id1, s1->se3.position, id2, s2->se3.position + shift2);
	} else {
		scene->forces.addForce(id1, force);
		scene->forces.addForce(id2, -force);
	}
	return true;
}

void Law2_ScGeom_NSDPhys_NSD::friction(
        ScGeom* geom, NSDPhys* phys, Real sqrtD, Real Fn, Vector3r& force, const Body* b1, const Body* b2, const Vector3r& shift2)
{
	// the increment is taken with the mean of the stiffness at its two ends (second order in the step; the
	// end's alone lags the overlap); a new contact's NSDPhys.ks is 0, the stiffness at zero overlap
	const Real      ksBefore = phys->ks;
	const Vector3r& du       = geom->shearIncrement();
	phys->ks                 = nsd::tangentialStiffness(phys->kso, sqrtD);
	Vector3r& Fs             = geom->rotate(phys->shearForce);
	Fs -= 0.5 * (ksBefore + phys->ks) * du;
	const Real maxFs = Fn * phys->tangensOfFrictionAngle;
	const Real fs2   = Fs.squaredNorm();
	const bool slips = fs2 > maxFs * maxFs;
	if (slips) {
		const Real fs    = std::sqrt(fs2);
		const Real ratio = maxFs / fs;
		// slip: the spring's excess (fs - maxFs)/ks is plastic displacement working against maxFs
		if (scene->trackEnergy && phys->ks > 0) addEnergy(PLAST, (fs - maxFs) * maxFs / phys->ks);
		Fs *= ratio;
	}
	if (scene->trackEnergy && phys->ks > 0) addEnergy(ELAST, 0.5 * Fs.squaredNorm() / phys->ks);
	force -= Fs;
	if (phys->etas != 0) shearDashpot(geom, phys, sqrtD, maxFs, slips, force, b1, b2, shift2);
}

void Law2_ScGeom_NSDPhys_NSD::shearDashpot(
        ScGeom* geom, NSDPhys* phys, Real sqrtD, Real maxFs, bool slips, Vector3r& force, const Body* b1, const Body* b2, const Vector3r& shift2)
{
	const Vector3r& du = geom->shearIncrement();
	const Vector3r& Fs = phys->shearForce;
	Vector3r&       Fv = phys->shearViscous;
	phys->cs           = phys->etas * std::sqrt(sqrtD);
	// as Hertz-Mindlin's: no dashpot while the spring slides; and the force applied stays within Coulomb's cap
	Fv                 = slips ? Vector3r::Zero() : Vector3r(-phys->cs / scene->dt * du);
	const Vector3r Ft  = Fs + Fv;
	if (Ft.squaredNorm() > maxFs * maxFs) Fv = Ft * (maxFs / Ft.norm()) - Fs;
	if (scene->trackEnergy) {
		// its work over the leapfrog's step centred on it, at the contact point's tangential rate there (the lagged
		// rate plus half a step of this contact's own acceleration, as the normal dashpot's)
		const Real q = inverseShearMass(b1, scene, geom->contactPoint) + inverseShearMass(b2, scene, geom->contactPoint - shift2);
		addEnergy(VISC, -Fv.dot(du + 0.5 * scene->dt * scene->dt * q * (Fs + Fv)));
	}
	force -= Fv;
}

} // namespace yade
