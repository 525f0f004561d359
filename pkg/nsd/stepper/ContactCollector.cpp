// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "ContactCollector.hpp"
#include "ApproachRate.hpp"
#include "LoadingContact.hpp"
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <core/Cell.hpp>
#include <core/Omega.hpp>
#include <pkg/dem/HertzMindlin.hpp>
#include <pkg/dem/ViscoelasticPM.hpp>
#include <pkg/dem/ScGeom.hpp>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((ContactCollector));

unsigned ContactKinds::classify(const Serializable* s)
{
	unsigned k = KNOWN | (dynamic_cast<const NormShearPhys*>(s) ? NORMSHEAR : 0) | (dynamic_cast<const FrictPhys*>(s) ? FRICT : 0)
	        | (dynamic_cast<const NSDPhys*>(s) ? NSD : 0) | (dynamic_cast<const MindlinPhys*>(s) ? MINDLIN : 0)
	        | (dynamic_cast<const ViscElPhys*>(s) ? VISCEL : 0) | (dynamic_cast<const GenericSpheresContact*>(s) ? SPHERES : 0)
	        | (dynamic_cast<const ScGeom*>(s) ? SCGEOM : 0);
	// the plain linear classes have no dashpot; a subclass of them may have one the stepper does not know
	const std::string name = s->getClassName();
	if ((k & NORMSHEAR) && !(k & (NSD | MINDLIN | VISCEL)) && name != "NormShearPhys" && name != "FrictPhys") k |= UNREAD;
	return k;
}

unsigned ContactKinds::of(Table& t, const Serializable* s, int classIndex)
{
	if (classIndex < 0 || classIndex >= N) return classify(s);
	unsigned k = t[classIndex].load(std::memory_order_relaxed);
	if (!k) t[classIndex].store(k = classify(s), std::memory_order_relaxed); // racing writers store the same value
	return k;
}

namespace {
	bool finite3(const std::array<double, 3>& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
}

namespace {
	// Whether a force along n at lever arm a has a torque that can turn body b: never a sphere's (isSphere:
	// by its shape, as the law decides - a scan reads positions a step later than the geometry, whose lever
	// arms are off the normal by that step's motion); another body's if a is off n beyond rounding.
	bool turns(const Body* b, const Vector3r& a, const Vector3r& n)
	{
		return b->isDynamic() && !isSphere(b) && (b->state->blockedDOFs & State::DOF_RXRYRZ) != State::DOF_RXRYRZ
		        && a.cross(n).squaredNorm() > 1e-12 * a.squaredNorm();
	}
}

namespace {
// The contact's dashpots cn, cs as its law applies them, at the overlap dMax it is linearised at (NaN: its current one)
void contactDashpots(unsigned pk, const NormShearPhys* phys, const Body* own1, const Body* own2, Real dMax, bool frictional, nsd::SpectralContact& c)
{
	if (pk & ContactKinds::NSD) {
		const auto* np = static_cast<const NSDPhys*>(phys);
		c.cn           = std::isnan(dMax) || np->etan == 0 ? np->cn : np->etan * nsd::overlapPower(dMax, std::sqrt(dMax), np->xi);
		if (frictional) c.cs = std::isnan(dMax) || np->etas == 0 ? np->cs : np->etas * std::sqrt(std::sqrt(dMax));
	} else if (pk & ContactKinds::MINDLIN) {
		// Hertz-Mindlin's dashpots (not stored by its law): c = 2 beta sqrt(mbar k), at the stiffness above,
		// with mbar from the interaction's own bodies as that law takes it (a clump member's own mass)
		const auto* mp = static_cast<const MindlinPhys*>(phys);
		const Real  m  = nsd::effectiveMass(own1->isDynamic() ? own1->state->mass : 0, own2->isDynamic() ? own2->state->mass : 0);
		if (mp->betan != 0 || mp->betas != 0) {
			c.cn = 2 * mp->betan * std::sqrt(m * c.kn);
			if (frictional) c.cs = 2 * mp->betas * std::sqrt(m * c.ks);
		} else if (mp->beta != 0) { // velocity-dependent restitution (Mueller 2011): c = A kn for both
			const Real A = 2 * mp->beta * std::pow(mp->kno / m, -0.4) / 3;
			c.cn         = A * c.kn;
			if (frictional) c.cs = A * c.kn;
		}
	} else if (pk & ContactKinds::VISCEL) { // linear spring-dashpot: the law's own constants
		const auto* vp = static_cast<const ViscElPhys*>(phys);
		c.cn           = vp->cn;
		if (frictional) c.cs = vp->cs;
	}
}
} // namespace

ContactStatus linearisedContact(Interaction* I, const Scene* scene, ContactKinds& kinds, nsd::SpectralContact& c, bool& rotational, std::string& why,
                                ContactImpact& impact)
{
	impact = ContactImpact();
	const unsigned pk = kinds.ofPhys(I->phys.get());
	const unsigned gk = kinds.ofGeom(I->geom.get());
	if (!(pk & ContactKinds::NORMSHEAR) || !(gk & ContactKinds::SPHERES)) return ContactStatus::SKIPPED;
	const auto* phys = static_cast<const NormShearPhys*>(I->phys.get());
	const auto* geom = static_cast<const GenericSpheresContact*>(I->geom.get());
	auto        invalid = [&](const char* what) {
                why = "interaction " + std::to_string(I->getId1()) + "-" + std::to_string(I->getId2()) + ": " + what + " is not finite";
                return ContactStatus::INVALID;
	};
	if (std::isnan(phys->kn)) return invalid("kn");
	if (!(phys->kn > 0)) return ContactStatus::SKIPPED; // not loaded
	// the contact acts on the dofs its bodies move with: a clump member's are its clump's
	const Body* own1 = (*scene->bodies)[I->getId1()].get();
	const Body* own2 = (*scene->bodies)[I->getId2()].get();
	const Body* b1   = dofBody(own1, scene);
	const Body* b2   = dofBody(own2, scene);
	c.body1          = b1->id;
	c.body2          = b2->id;
	c.n              = { geom->normal[0], geom->normal[1], geom->normal[2] };
	c.kn             = phys->kn;
	c.ks = c.cn = c.cs = 0;
	const bool frictional = phys->ks > 0 && (!(pk & ContactKinds::FRICT) || static_cast<const FrictPhys*>(phys)->tangensOfFrictionAngle > 0);
	if (frictional) c.ks = phys->ks;
	// Lever arms from the contact point to the centres of those bodies, as the laws apply their torques
	// and NewtonIntegrator passes a member's force to its clump: ScGeom.penetrationDepth is not saved (NaN
	// after O.load until a step has run), and refR is 1e8 R for a flat (hertzian) wall.
	const Vector3r shift2 = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
	const Vector3r a1     = geom->contactPoint - b1->state->pos;
	const Vector3r a2     = geom->contactPoint - (b2->state->pos + shift2);
	c.a1                  = { a1[0], a1[1], a1[2] };
	c.a2                  = { a2[0], a2[1], a2[2] };
	const bool turns1 = turns(b1, a1, geom->normal), turns2 = turns(b2, a2, geom->normal);
	rotational        = frictional || turns1 || turns2;
	// A Hertz contact that is closing is linearised at the overlap it will reach: its current
	// small overlap's stiffness is far above the collision's own limit. Opening contacts as they are.
	Real dMax = NaN; // overlap the dashpot is evaluated at (NaN: the current one, as the law stored it)
	Real Kn   = 0;
	if (pk & ContactKinds::NSD) Kn = static_cast<const NSDPhys*>(phys)->kno;
	else if (pk & ContactKinds::MINDLIN) Kn = static_cast<const MindlinPhys*>(phys)->kno;
	if (Kn > 0) {
		const Real m1 = dofMass(b1, scene), m2 = dofMass(b2, scene);
		if (m1 > 0 || m2 > 0) { // two immovable bodies have no collision
			const Real mr = nsd::effectiveMass(m1, m2);
			// at the contact point, from the bodies that carry the dofs (a clump's spin moves its member's point)
			const Vector3r shiftVel = scene->isPeriodic ? Vector3r(scene->cell->intrShiftVel(I->cellDist)) : Vector3r::Zero();
			const Real     u        = approachRate(geom->normal, *b1->state, a1, *b2->state, a2, shiftVel, true);
			if (!std::isfinite(u)) return invalid("the relative velocity");
			const nsd::LoadingContact lc = nsd::loadingContact(phys->kn, Kn, mr, u);
			if (lc.dMax > lc.d) {
				const Real f = lc.stiffening();
				c.kn *= f;
				c.ks *= f; // the Mindlin shear spring k_s ~ sqrt(d) stiffens with it
				dMax = lc.dMax;
			}
			impact = nsd::impactOf(lc, Kn, mr, c.body1, c.body2);
		}
	}
	contactDashpots(pk, phys, own1, own2, dMax, frictional, c);
	if (!std::isfinite(c.kn)) return invalid("kn");
	if (!std::isfinite(c.ks)) return invalid("ks");
	if (!(std::isfinite(c.cn) && std::isfinite(c.cs))) return invalid("the damping coefficient");
	if (!finite3(c.n)) return invalid("the normal");
	if (!(finite3(c.a1) && finite3(c.a2))) return invalid("the lever arm (contact point or position)");
	return ContactStatus::LOADED;
}

void ContactBatch::merge(const ContactBatch& o)
{
	friction = friction || o.friction;
	if (o.invalid && !invalid) firstInvalid = o.firstInvalid;
	if (unreadPhys.empty()) unreadPhys = o.unreadPhys;
	invalid += o.invalid;
	impacts.insert(impacts.end(), o.impacts.begin(), o.impacts.end());
}

IntrCallback::FuncPtr ContactCollector::stepInit()
{
	// only the loop the stepper asked for (an inactive or removed stepper asks for none)
	if (scene->iter != collectAt) return nullptr;
#ifdef YADE_OPENMP
	const int threads = omp_get_max_threads();
#else
	const int threads = 1;
#endif
	perThread.resize(threads);
	for (auto& p : perThread) {
		p.contacts.clear(); // keeps the capacity of the buffer handed back by take()
		p.batch = ContactBatch();
	}
	collectedIter = scene->iter;
	fresh         = true;
	return &ContactCollector::collect;
}

void readContact(Interaction* I, const Scene* scene, ContactKinds& kinds, ContactBatch& b, std::vector<nsd::SpectralContact>& out)
{
	nsd::SpectralContact c;
	bool                 frict;
	std::string          why;
	ContactImpact        impact;
	switch (linearisedContact(I, scene, kinds, c, frict, why, impact)) {
		case ContactStatus::SKIPPED: return;
		case ContactStatus::INVALID:
			if (!b.invalid++) b.firstInvalid = why;
			return;
		case ContactStatus::LOADED:
			if (b.unreadPhys.empty() && (kinds.ofPhys(I->phys.get()) & ContactKinds::UNREAD)) b.unreadPhys = I->phys->getClassName();
			out.push_back(c);
			b.friction = b.friction || frict;
			if (impact.found()) b.impacts.push_back(impact);
	}
}

void ContactCollector::collect(IntrCallback* self, Interaction* I)
{
	auto* me = static_cast<ContactCollector*>(self);
#ifdef YADE_OPENMP
	const int t = omp_get_thread_num();
#else
	const int t = 0;
#endif
	auto& part = me->perThread[t];
	readContact(I, me->scene, me->kinds, part.batch, part.contacts);
}

ContactBatch ContactCollector::take(std::vector<std::vector<nsd::SpectralContact>>& out)
{
	ContactBatch all;
	fresh = false; // consumed: never handed out twice
	for (const auto& p : perThread)
		all.merge(p.batch);
	// the buffers as they are (the spectrum orders the contacts); out's old ones are reused next time
	out.resize(perThread.size());
	for (size_t t = 0; t < perThread.size(); ++t)
		out[t].swap(perThread[t].contacts);
	return all;
}

} // namespace yade
