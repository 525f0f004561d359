#include "Law2_ScGeom_NSDPhys_NSD.hpp"
#include "NSDKernels.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((Law2_ScGeom_NSDPhys_NSD));

namespace {
	bool              isSphere(const Body* b) { return b->shape && b->shape->getClassIndex() == Sphere::getClassIndexStatic(); }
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

bool Law2_ScGeom_NSDPhys_NSD::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	ScGeom*    geom = static_cast<ScGeom*>(ig.get());
	NSDPhys*   phys = static_cast<NSDPhys*>(ip.get());
	const Real d    = geom->penetrationDepth;
	if (d <= 0) return false;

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
	// approach rate at the contact point
	Vector3r dv = s1->vel - s2->vel;
	if (!centred) dv += s1->angVel.cross(geom->contactPoint - s1->se3.position) - s2->angVel.cross(geom->contactPoint - s2->se3.position - shift2);
	if (scene->isPeriodic) dv -= scene->cell->intrShiftVel(I->cellDist);
	const Real              ddot  = geom->normal.dot(dv);
	const Real              sqrtD = std::sqrt(d);
	const nsd::NormalForce  f     = nsd::normalForce(d, sqrtD, ddot, phys->kno, phys->etan, phys->xi);
	phys->kn                      = f.kt;
	phys->cn                      = f.c;
	phys->normalForce             = f.total * geom->normal;
	if (watch) {
#ifdef YADE_OPENMP
		nsd::StiffnessWatch::Slot& w = watch->slot(omp_get_thread_num());
#else
		nsd::StiffnessWatch::Slot& w = watch->slot(0);
#endif
		nsd::StiffnessWatch::begin(w, scene->iter);
		// upper bound of the largest eigenvalue of a contact's terms per unit stiffness, |S w|^2 summed over
		// its directions: 1/m of each translating body, + |a|^2/I_min of each turning one (normal: off centre)
		Real       in = -1, is = 0;
		const bool bounded = !(b1->isClumpMember() || b2->isClumpMember()) && (centred || !(b1->isDynamic() && b2->isDynamic()));
		auto       weights = [&]() {
                        Real im = 0, rot = 0;
                        auto add = [&](const Body* b, const State* st, const Vector3r& a) {
                                if (!b->isDynamic()) return;
                                im += 1 / st->mass;
                                rot += a.squaredNorm() / st->inertia.minCoeff();
                        };
                        add(b1, s1, geom->contactPoint - s1->se3.position);
                        add(b2, s2, geom->contactPoint - s2->se3.position - shift2);
                        in = centred ? im : im + rot;
                        is = phys->isFrictional() ? 2 * (im + rot) : 0; // two shear directions
		};
		const NSDPhys::Reference* ref  = phys->reference(watch->refSlot, watch->refEpoch);
		const Real                turn = ref ? Real((geom->normal - ref->n).squaredNorm()) : Real(0);
		if (ref && !(turn > watch->turnAsNew2)) { // ks ~ sqrt(d) as kn: its ratio is kn's
			const Real rk = f.kt / ref->kn, rc = ref->cn > 0 ? Real(f.c / ref->cn) : Real(0);
			w.ratio       = math::max(w.ratio, math::max(rk, rc));
			w.turn        = math::max(w.turn, turn);
			if (rk > watch->bulk || rc > watch->bulk) {
				if (!bounded) ++w.fresh;
				else {
					weights();
					const Real ek = math::max(Real(0), 1 - watch->bulk / rk); // excess share of k (and ks)
					w.freshK += ek * (f.kt * in + nsd::tangentialStiffness(phys->kso, sqrtD) * is);
					w.freshC += math::max(Real(0), f.c - watch->bulk * ref->cn) * in;
				}
			}
		} else if (bounded) { // a new contact, or one whose normal turned beyond the watch's limit: all of its terms
			weights();
			w.freshK += f.kt * in + nsd::tangentialStiffness(phys->kso, sqrtD) * is;
			w.freshC += f.c * in;
		} else
			++w.fresh; // no bound of its terms here: a full estimate is needed
	}
	Vector3r force                = -phys->normalForce; // on body 1

	if (scene->trackEnergy) {
		addEnergy(ELAST, nsd::elasticEnergy(d, phys->kno));
		// work of the dashpot force actually applied (after clipping) over this step
		if (phys->etan != 0) addEnergy(VISC, (f.total - f.elastic) * ddot * scene->dt);
	}
	if (phys->isFrictional()) friction(geom, phys, sqrtD, f.total, force);
	if (phys->isFrictional() || !centred) {
		applyForceAtContactPoint(force, geom->contactPoint, id1, s1->se3.position, id2, s2->se3.position + shift2);
	} else {
		scene->forces.addForce(id1, force);
		scene->forces.addForce(id2, -force);
	}
	return true;
}

void Law2_ScGeom_NSDPhys_NSD::friction(ScGeom* geom, NSDPhys* phys, Real sqrtD, Real Fn, Vector3r& force)
{
	phys->ks     = nsd::tangentialStiffness(phys->kso, sqrtD);
	Vector3r& Fs = geom->rotate(phys->shearForce);
	Fs -= phys->ks * geom->shearIncrement();
	const Real maxFs = Fn * phys->tangensOfFrictionAngle;
	const Real fs2   = Fs.squaredNorm();
	if (fs2 > maxFs * maxFs) {
		const Real fs    = std::sqrt(fs2);
		const Real ratio = maxFs / fs;
		// slip: the spring's excess (fs - maxFs)/ks is plastic displacement working against maxFs
		if (scene->trackEnergy && phys->ks > 0) addEnergy(PLAST, (fs - maxFs) * maxFs / phys->ks);
		Fs *= ratio;
	}
	if (scene->trackEnergy && phys->ks > 0) addEnergy(ELAST, 0.5 * Fs.squaredNorm() / phys->ks);
	force -= Fs;
}

} // namespace yade
