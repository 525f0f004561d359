#include "ContactCollector.hpp"
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <core/Omega.hpp>
#include <pkg/dem/HertzMindlin.hpp>
#include <pkg/dem/ScGeom.hpp>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((ContactCollector));

unsigned ContactKinds::classify(const Serializable* s)
{
	return KNOWN | (dynamic_cast<const NormShearPhys*>(s) ? NORMSHEAR : 0) | (dynamic_cast<const FrictPhys*>(s) ? FRICT : 0)
	        | (dynamic_cast<const NSDPhys*>(s) ? NSD : 0) | (dynamic_cast<const MindlinPhys*>(s) ? MINDLIN : 0)
	        | (dynamic_cast<const GenericSpheresContact*>(s) ? SPHERES : 0) | (dynamic_cast<const ScGeom*>(s) ? SCGEOM : 0);
}

unsigned ContactKinds::of(Table& t, const Serializable* s, int classIndex)
{
	if (classIndex < 0 || classIndex >= N) return classify(s);
	unsigned k = t[classIndex].load(std::memory_order_relaxed);
	if (!k) t[classIndex].store(k = classify(s), std::memory_order_relaxed); // racing writers store the same value
	return k;
}

bool linearisedContact(const Interaction* I, const Scene* scene, ContactKinds& kinds, nsd::SpectralContact& c, bool& frictional)
{
	const unsigned pk = kinds.ofPhys(I->phys.get());
	const unsigned gk = kinds.ofGeom(I->geom.get());
	if (!(pk & ContactKinds::NORMSHEAR) || !(gk & ContactKinds::SPHERES)) return false;
	const auto* phys = static_cast<const NormShearPhys*>(I->phys.get());
	const auto* geom = static_cast<const GenericSpheresContact*>(I->geom.get());
	if (!(phys->kn > 0)) return false;
	c.body1    = I->getId1();
	c.body2    = I->getId2();
	c.n        = { geom->normal[0], geom->normal[1], geom->normal[2] };
	c.kn       = phys->kn;
	c.ks = c.cn = c.cs = 0;
	frictional = phys->ks > 0 && (!(pk & ContactKinds::FRICT) || static_cast<const FrictPhys*>(phys)->tangensOfFrictionAngle > 0);
	if (frictional) c.ks = phys->ks;
	if (pk & ContactKinds::NSD) c.cn = static_cast<const NSDPhys*>(phys)->cn;
	else if (pk & ContactKinds::MINDLIN) {
		// Hertz-Mindlin's dashpots (not stored by its law): c = 2 beta sqrt(mbar k)
		const auto* mp = static_cast<const MindlinPhys*>(phys);
		const Body* b1 = (*scene->bodies)[c.body1].get();
		const Body* b2 = (*scene->bodies)[c.body2].get();
		const Real  m  = nsd::effectiveMass(b1->isDynamic() ? b1->state->mass : 0, b2->isDynamic() ? b2->state->mass : 0);
		if (mp->betan != 0 || mp->betas != 0) {
			c.cn = 2 * mp->betan * std::sqrt(m * phys->kn);
			if (frictional) c.cs = 2 * mp->betas * std::sqrt(m * phys->ks);
		} else if (mp->beta != 0) { // velocity-dependent restitution (Mueller 2011): c = A kn for both
			const Real A = 2 * mp->beta * std::pow(mp->kno / m, -0.4) / 3;
			c.cn         = A * phys->kn;
			if (frictional) c.cs = A * phys->kn;
		}
	}
	const Real d = (gk & ContactKinds::SCGEOM) ? static_cast<const ScGeom*>(geom)->penetrationDepth : 0;
	c.r1         = geom->refR1 - d / 2;
	c.r2         = geom->refR2 - d / 2;
	return true;
}

IntrCallback::FuncPtr ContactCollector::stepInit()
{
	// the stepper's next update at iteration u reads the loop of u-1 (stepper before InteractionLoop) or u;
	// an inactive or removed stepper sets no next update, and nothing is collected
	const long i = scene->iter;
	if (i != nextUpdate - 1 && i != nextUpdate) return nullptr;
#ifdef YADE_OPENMP
	const int threads = omp_get_max_threads();
#else
	const int threads = 1;
#endif
	perThread.resize(threads);
	frictionPerThread.assign(threads, 0);
	for (auto& v : perThread)
		v.clear();
	collectedIter = i;
	return &ContactCollector::collect;
}

void ContactCollector::collect(IntrCallback* self, Interaction* I)
{
	auto* me = static_cast<ContactCollector*>(self);
#ifdef YADE_OPENMP
	const int t = omp_get_thread_num();
#else
	const int t = 0;
#endif
	nsd::SpectralContact c;
	bool                 frict;
	if (!linearisedContact(I, me->scene, me->kinds, c, frict)) return;
	me->perThread[t].push_back(c);
	if (frict) me->frictionPerThread[t] = 1;
}

bool ContactCollector::take(std::vector<nsd::SpectralContact>& out)
{
	bool friction = false;
	collectedIter = -1; // consumed: never handed out twice
	if (perThread.size() == 1) { // one thread: hand the buffer over (the old one is reused next time)
		out.swap(perThread[0]);
		return frictionPerThread[0];
	}
	out.clear();
	for (size_t t = 0; t < perThread.size(); ++t) {
		out.insert(out.end(), perThread[t].begin(), perThread[t].end());
		friction = friction || frictionPerThread[t];
	}
	return friction;
}

} // namespace yade
