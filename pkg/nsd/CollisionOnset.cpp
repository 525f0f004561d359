#include "CollisionOnset.hpp"
#include "ContactCollector.hpp"
#include "SubdomainDistribution.hpp"
#include "Ip2_FrictMat_FrictMat_NSDPhys.hpp"
#include "LoadingContact.hpp"
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <algorithm>
#include <core/Cell.hpp>
#include <core/InteractionLoop.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/HertzMindlin.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/common/Wall.hpp>

namespace yade {

namespace {
	const Real INF = std::numeric_limits<Real>::infinity();

	// whether the scene's contacts are Hertzian (NSD or Hertz-Mindlin physics functors): t_c is theirs
	bool hertzianScene(const Scene* scene)
	{
		for (const auto& e : scene->engines) {
			const auto* loop = dynamic_cast<const InteractionLoop*>(e.get());
			if (!loop || e->dead) continue;
			for (const auto& f : loop->physDispatcher->functors) {
				const std::string n = f->getClassName();
				if (n.find("NSDPhys") != std::string::npos || n.find("MindlinPhys") != std::string::npos) return true;
			}
		}
		return false;
	}

	// E/(1-nu^2), the modulus one side contributes to Y_r
	Real planeModulus(const ElastMat* m) { return m->young / (1 - m->poisson * m->poisson); }
}

void CollisionSteps::configure(const Scene* scene, Real nCollision_, Real tolerance_, Real gravity_)
{
	gravity    = gravity_;
	nCollision = nCollision_;
	tolerance  = tolerance_;
	e          = NaN;
	ip2        = nullptr;
	if (!(tolerance > 0)) return;
	for (const auto& eng : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(eng.get());
		if (!loop || eng->dead) continue;
		for (const auto& f : loop->physDispatcher->functors)
			if (dynamic_cast<const Ip2_FrictMat_FrictMat_NSDPhys*>(f.get()) || dynamic_cast<const Ip2_FrictMat_FrictMat_MindlinPhys*>(f.get())) {
				ip2 = f.get();
				return;
			}
	}
}

Real CollisionSteps::fromModel(Real e_, Real xi)
{
	e = e_;
	return math::max(nCollision, Real(nsd::collisionStepsForTolerance(reserve ? SHARE * tolerance : tolerance, e_, xi)));
}

bool CollisionSteps::loadFluctuation(Real Kn, Real mr, Real v) const
{
	return gravity > 0 && v * v < 2 * gravity * std::cbrt(std::pow(mr * gravity / Kn, 2));
}

Real CollisionSteps::ofContact(const Interaction* I, Real mr, Real v)
{
	e = NaN;
	if (!(tolerance > 0)) return nCollision;
	const IPhys* p = I ? I->phys.get() : nullptr;
	if (const auto* np = dynamic_cast<const NSDPhys*>(p)) {
		if (loadFluctuation(np->kno, mr, v)) return nCollision;
		return fromModel(memo.restitution(nsd::dimensionlessDamping(np->etan, np->xi, np->kno, mr, v), np->xi), np->xi);
	}
	if (const auto* mp = dynamic_cast<const MindlinPhys*>(p)) {
		if (loadFluctuation(mp->kno, mr, v)) return nCollision;
		// its dashpots as ContactCollector reads them: c = 2 betan sqrt(m_r 1.5 Kn sqrt(d)), i.e. Pi = 2 sqrt(1.5)
		// betan at xi = 1/4; or Mueller's c = (2/3) beta (Kn/m_r)^-0.4 kn, i.e. Pi = beta v^(1/5) at xi = 1/2
		if (mp->betan != 0) return fromModel(memo.restitution(2 * std::sqrt(1.5) * mp->betan, 0.25), 0.25);
		if (mp->beta != 0) return fromModel(memo.restitution(mp->beta * std::pow(v, 0.2), 0.5), 0.5);
	}
	return fromModel(1, 0.25);
}

Real CollisionSteps::ofPair(const Material* m1, const Material* m2, Real Kn, Real mr, Real v)
{
	e = NaN;
	if (!(tolerance > 0) || loadFluctuation(Kn, mr, v)) return nCollision;
	if (const auto* f = dynamic_cast<const Ip2_FrictMat_FrictMat_NSDPhys*>(ip2)) {
		const Real en = f->en ? (*f->en)(m1->id, m2->id) : 1;
		// the target holds at vRef; for xi != 1/4 the pair's damping at its own speed sets its e
		if (en >= 1 || f->xi == 0.25 || !(v > 0)) return fromModel(en, f->xi);
		const Real Pi = memo.damping(en, f->xi) * std::pow(v / f->vRef, (4 * f->xi - 1) / 5);
		return fromModel(memo.restitution(Pi, f->xi), f->xi);
	}
	if (const auto* f = dynamic_cast<const Ip2_FrictMat_FrictMat_MindlinPhys*>(ip2)) {
		// en: Thornton's betan (xi = 1/4) or, with vn, Mueller's beta (xi = 1/2), both made to realise en
		if (f->en) return fromModel((*f->en)(m1->id, m2->id), f->vn ? 0.5 : 0.25);
		if (f->betan) return fromModel(memo.restitution(2 * std::sqrt(1.5) * (*f->betan)(m1->id, m2->id), 0.25), 0.25);
	}
	return fromModel(1, 0.25);
}

Real CollisionSteps::upper(const Scene* scene, Real vMax)
{
	if (!(tolerance > 0)) return nCollision;
	// for xi >= 1/4 the restitution falls with the speed (or does not change): vMax gives the most steps
	if (const auto* f = dynamic_cast<const Ip2_FrictMat_FrictMat_NSDPhys*>(ip2))
		if (f->xi < 0.25) return std::numeric_limits<Real>::infinity();
	Real n = nCollision;
	for (const auto& m1 : scene->materials)
		for (const auto& m2 : scene->materials)
			if (m1 && m2 && m1->id <= m2->id) n = math::max(n, ofPair(m1.get(), m2.get(), INF, 0, vMax)); // no floor: a bound
	return n;
}

CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, Real dtCandidate, Real horizon, SubdomainDistribution* dist)
{
	CollisionOnset out;
	if (!(steps.on() && dtCandidate > 0 && std::isfinite(dtCandidate)) || !hertzianScene(scene)) return out;
	// bounds of every pair's t_c: lightest dynamic mass, stiffest material, largest radius, two largest speeds;
	// the two lightest masses and largest radii too, for the worst partner of an 'unseen' sphere (not itself)
	Real mMin = INF, mMin2 = INF, eMax = 0, rMax = 0, rMax2 = 0, s1 = 0, s2 = 0;
	long fastest = -1, lightest = -1, largest = -1;
	bool walls = false;
	auto top2  = [](Real x, long id, Real& first, Real& second, long& firstId, bool larger) {
                if (larger ? x > first : x < first) {
                        second  = first;
                        first   = x;
                        firstId = id;
                } else if (larger ? x > second : x < second)
                        second = x;
	};
	auto mine = [&](const Body* b) { return !dist || dist->owns(b->id); };
	for (const auto& b : *scene->bodies) {
		if (!b || b->isClump() || !mine(b.get())) continue;
		const auto* mat = dynamic_cast<const ElastMat*>(b->material.get());
		const auto* sph = dynamic_cast<const Sphere*>(b->shape.get());
		const bool  wal = dynamic_cast<const Wall*>(b->shape.get());
		if (!mat || !(sph || wal)) continue;
		eMax  = math::max(eMax, planeModulus(mat));
		walls = walls || wal;
		if (sph) top2(sph->radius, b->id, rMax, rMax2, largest, true);
		const Real m = dofMass(b.get(), scene);
		if (m > 0) top2(m, b->id, mMin, mMin2, lightest, false);
		top2(b->state->vel.norm(), b->id, s1, s2, fastest, true);
	}
	if (dist) {
		// every process's top two (with the first's id) fed through top2 again: the global top two, in the same
		// order on every process
		const std::vector<double> all = dist->allgather({ eMax, walls ? 1. : 0., rMax, rMax2, double(largest), mMin, mMin2, double(lightest), s1, s2,
		                                                   double(fastest) });
		eMax = rMax = rMax2 = s1 = s2 = 0;
		mMin = mMin2 = INF;
		walls        = false;
		largest = lightest = fastest = -1;
		for (size_t r = 0; r + 11 <= all.size(); r += 11) {
			const double* q = &all[r];
			eMax            = math::max(eMax, Real(q[0]));
			walls           = walls || q[1] > 0;
			top2(q[2], long(q[4]), rMax, rMax2, largest, true);
			top2(q[3], -2, rMax, rMax2, largest, true);
			top2(q[5], long(q[7]), mMin, mMin2, lightest, false);
			top2(q[6], -2, mMin, mMin2, lightest, false);
			top2(q[8], long(q[10]), s1, s2, fastest, true);
			top2(q[9], -2, s1, s2, fastest, true);
		}
	}
	if (!(mMin < INF && eMax > 0 && rMax > 0 && s1 > 0)) return out;
	// Y_r <= eMax/2, R_r <= rMax, m_r >= mMin/2, approach speed <= s1 + s2
	const Real tcLow = nsd::hertzCollisionTime(nsd::hertzCoefficient(eMax / 2, rMax), mMin / 2, s1 + s2);
	if (!(tcLow / steps.upper(scene, s1 + s2) < dtCandidate)) return out; // no collision can bind: nothing scanned
	auto keep = [&](Real tc, Real n, Real v, long a, long b, const char* src) {
		++out.pairs;
		const Real dt = tc / n;
		if (dt < out.dt || (dt == out.dt && (a < out.id1 || (a == out.id1 && b < out.id2)))) {
			out.dt     = dt;
			out.v      = v;
			out.n      = n;
			out.e      = steps.e;
			out.id1    = a;
			out.id2    = b;
			out.source = src;
		}
	};
	// spheres whose bounds lapse within the horizon: their new pairs are not in the container yet
	for (const auto& b : *scene->bodies) {
		if (!b || !b->isDynamic() || b->isClump() || !mine(b.get())) continue;
		const auto* sph = dynamic_cast<const Sphere*>(b->shape.get());
		const auto* mat = dynamic_cast<const ElastMat*>(b->material.get());
		if (!sph || !mat) continue;
		const Real s = b->state->vel.norm();
		if (!(s > 0)) continue;
		const Bound* bd    = b->bound.get();
		const Real   moved = bd ? (b->state->pos - bd->refPos).norm() : NaN;
		if (bd && std::isfinite(moved) && moved + 2 * s * horizon < bd->sweepLength) continue; // still covered
		// the worst partner among the others: fastest (head on), lightest (an immovable one: m_r = m), largest
		// radius (a wall: R_r = R), stiffest material
		const Real u  = s + (b->id == fastest ? s2 : s1);
		const Real mp = b->id == lightest ? mMin2 : mMin;
		const Real rp = walls ? INF : (b->id == largest ? rMax2 : rMax);
		const Real Rr = std::isfinite(rp) ? nsd::effectiveRadius(sph->radius, rp) : sph->radius;
		if (!(Rr > 0)) continue; // no other sphere nor wall: nothing to collide with
		const Real Yr = 1 / (1 / planeModulus(mat) + 1 / eMax);
		const Real Kn = nsd::hertzCoefficient(Yr, Rr);
		const Real mr = nsd::effectiveMass(dofMass(b.get(), scene), mp < INF ? mp : 0);
		// and the most damped material partner (the most steps)
		Real n = steps.nCollision, e = NaN;
		if (steps.tolerance > 0)
			for (const auto& m2 : scene->materials)
				if (m2) {
					const Real k = steps.ofPair(mat, m2.get(), Kn, mr, u);
					if (k >= n) {
						n = k;
						e = steps.e;
					}
				}
		steps.e = e;
		keep(nsd::hertzCollisionTime(Kn, mr, u), n, u, b->id, -1, "unseen");
	}
	// the collider's potential pairs that close fast
	for (const auto& I : *scene->interactions) {
		if (I->isReal()) continue;
		const Body* b1 = (*scene->bodies)[I->getId1()].get();
		const Body* b2 = (*scene->bodies)[I->getId2()].get();
		if (!b1 || !b2 || !(mine(b1) || mine(b2))) continue;
		const Real m1 = dofMass(b1, scene), m2 = dofMass(b2, scene);
		if (!(m1 > 0 || m2 > 0)) continue;
		const auto* e1 = dynamic_cast<const ElastMat*>(b1->material.get());
		const auto* e2 = dynamic_cast<const ElastMat*>(b2->material.get());
		if (!e1 || !e2) continue;
		const auto* sp1 = dynamic_cast<const Sphere*>(b1->shape.get());
		const auto* sp2 = dynamic_cast<const Sphere*>(b2->shape.get());
		Real        gap, u, Rr;
		if (sp1 && sp2) {
			Vector3r d  = b2->state->pos - b1->state->pos;
			Vector3r dv = b2->state->vel - b1->state->vel;
			if (scene->isPeriodic) {
				d += scene->cell->hSize * I->cellDist.cast<Real>();
				dv += scene->cell->intrShiftVel(I->cellDist);
			}
			const Real dist = d.norm();
			if (!(dist > 0)) continue;
			gap = dist - sp1->radius - sp2->radius;
			u   = -dv.dot(d) / dist;
			Rr  = nsd::effectiveRadius(sp1->radius, sp2->radius);
		} else {
			const Body*   w  = sp1 ? b2 : b1;
			const Body*   s  = sp1 ? b1 : b2;
			const Sphere* ss = sp1 ? sp1 : sp2;
			const auto*   wl = dynamic_cast<const Wall*>(w->shape.get());
			if (!ss || !wl) continue; // facets, boxes...: not covered
			const int  a    = wl->axis;
			const Real side = s->state->pos[a] - w->state->pos[a];
			gap             = std::abs(side) - ss->radius;
			u               = -(s->state->vel[a] - w->state->vel[a]) * (side >= 0 ? 1 : -1);
			Rr              = ss->radius;
		}
		if (!nsd::mayCollideWithin(gap, u, horizon)) continue;
		const Real Kn = nsd::hertzCoefficient(nsd::effectiveModulus(e1->young, e1->poisson, e2->young, e2->poisson), Rr);
		const Real mr = nsd::effectiveMass(m1, m2);
		const Real n  = steps.ofPair(e1, e2, Kn, mr, u);
		keep(nsd::hertzCollisionTime(Kn, mr, u), n, u, I->getId1(), I->getId2(), "pair");
	}
	return out;
}

void CollisionHold::add(long id1, long id2, Real tc, Real v, Real n, Real e, Real now, bool binds)
{
	auto it = held.find({ id1, id2 });
	if (it == held.end()) held[{ id1, id2 }] = Entry { tc, v, n, e, now, binds };
	else {
		if (tc / n < it->second.tc / it->second.n || (binds && !it->second.binds)) { // keep when it started
			it->second.tc = tc;
			it->second.v  = v;
			it->second.n  = n;
			it->second.e  = e;
		}
		it->second.binds = it->second.binds || binds;
	}
}

CollisionOnset CollisionHold::current(const Scene* scene)
{
	CollisionOnset out;
	for (auto it = held.begin(); it != held.end();) {
		const auto I = scene->interactions->find(Body::id_t(it->first.first), Body::id_t(it->first.second));
		const Entry& e = it->second;
		if (!I || !I->isReal() || scene->time > e.since + HOLD * e.tc || scene->time < e.since) { // < : after O.resetTime()
			it = held.erase(it);
			continue;
		}
		if (!e.binds) {
			++it;
			continue;
		}
		++out.pairs;
		if (e.tc / e.n < out.dt) { // map order: ties go to the smaller pair, whatever the threads did
			out.dt  = e.tc / e.n;
			out.v   = e.v;
			out.n   = e.n;
			out.e   = e.e;
			out.id1 = it->first.first;
			out.id2 = it->first.second;
		}
		++it;
	}
	return out;
}

std::vector<long> CollisionHold::bodies(const Scene* scene) const
{
	std::vector<long> ids;
	for (const auto& h : held)
		for (long id : { h.first.first, h.first.second }) {
			const Body* b = id >= 0 && id < long(scene->bodies->size()) ? (*scene->bodies)[id].get() : nullptr;
			if (b && b->isDynamic() && !b->isClumpMember()) ids.push_back(id);
		}
	std::sort(ids.begin(), ids.end());
	ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
	return ids;
}

void StepChange::record(const Scene* scene, const std::vector<long>& ids, Real dtOld_, Real dtNew_)
{
	kept.clear();
	iter  = scene->iter;
	dtOld = dtOld_;
	dtNew = dtNew_;
	for (long id : ids) {
		const Body* b = (*scene->bodies)[id].get();
		if (b) kept.push_back({ id, b->state->vel, b->state->angVel });
	}
}

int StepChange::apply(Scene* scene)
{
	int n = 0;
	if (iter >= 0 && scene->iter == iter + 1 && dtNew > 0) {
		// dv = a dtNew over the step just made; the variable-step leapfrog's increment is a (dtOld + dtNew)/2
		const Real f = (dtOld - dtNew) / (2 * dtNew);
		for (const auto& k : kept) {
			Body* b = (*scene->bodies)[k.id].get();
			if (!b || !b->isDynamic()) continue;
			State*         s   = b->state.get();
			const Vector3r dv  = (s->vel - k.vel) * f;
			s->vel += dv;
			s->pos += dv * dtNew; // the drift of the step just made, with the corrected velocity
			if (!b->isAspherical()) s->angVel += (s->angVel - k.angVel) * f;
			++n;
		}
	}
	clear();
	return n;
}

} // namespace yade
