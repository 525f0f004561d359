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
#include <typeinfo>
#include <vector>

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

Real CollisionSteps::fluctuationSpeed2(Real Kn, Real mr) const { return gravity > 0 ? 2 * gravity * std::cbrt(std::pow(mr * gravity / Kn, 2)) : 0; }

bool CollisionSteps::loadFluctuation(Real Kn, Real mr, Real v) const { return gravity > 0 && v * v < fluctuationSpeed2(Kn, mr); }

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

namespace {
	enum class Kind : unsigned char { NONE, SPHERE, WALL };

	// What the criterion reads of a body, in one pass per update: its shape kind, material, dofs' mass and
	// motion, and whether a collision of it could bind at all (cand, fast: per-body skip bounds).
	struct Row {
		const Body*     b   = nullptr;
		const ElastMat* mat = nullptr;
		Vector3r        pos, vel;
		Real            r = 0, m = 0, s = 0; // sphere radius, dofMass, speed
		int             axis = 0;            // a wall's
		Kind            kind = Kind::NONE;
		bool            dyn = false, covered = false; // isDynamic; a sphere's collider bound covers its motion
		bool            cand = false, fast = false;
	};

	// dynamic_cast remembered per dynamic type: a cast per body and update was a good part of the criterion's
	// cost. Exact: a cast's result depends on the dynamic type only (static_cast then is the same pointer, no
	// base of these classes being virtual).
	template <class To, class From> const To* cachedCast(const From* p)
	{
		if (!p) return nullptr;
		thread_local std::vector<std::pair<const std::type_info*, bool>> seen;
		const std::type_info* t = &typeid(*p);
		for (const auto& s : seen)
			if (s.first == t) return s.second ? static_cast<const To*>(p) : nullptr;
		const To* q = dynamic_cast<const To*>(p);
		seen.emplace_back(t, q != nullptr);
		return q;
	}

	// The scene-wide extremes a pair's partner is bounded by: lightest dynamic mass, stiffest material, largest
	// radius, two largest speeds (and the two lightest masses and largest radii, for a body that is itself the
	// extreme: its partner is another body).
	struct Extremes {
		Real mMin = INF, mMin2 = INF, eMax = 0, rMax = 0, rMax2 = 0, s1 = 0, s2 = 0;
		long fastest = -1, lightest = -1, largest = -1;
		bool walls = false;
	};

	// The worst partner of body w (fastest head on, lightest, largest radius - a wall: R_r = R -, stiffest):
	// its Hertz coefficient, effective mass and approach speed bound those of every real partner (t_c falls
	// with Kn and u, grows with m_r), and are those of an 'unseen' sphere's collision. False: no partner.
	bool worstPartner(const Row& w, long id, const Extremes& x, Real& Kn, Real& mr, Real& u)
	{
		u             = w.s + (id == x.fastest ? x.s2 : x.s1);
		const Real mp = id == x.lightest ? x.mMin2 : x.mMin;
		Real       Rr;
		if (w.kind == Kind::WALL) Rr = x.rMax; // a wall's partner is a sphere
		else {
			const Real rp = x.walls ? INF : (id == x.largest ? x.rMax2 : x.rMax);
			Rr            = std::isfinite(rp) ? nsd::effectiveRadius(w.r, rp) : w.r;
		}
		// an immovable body's partner moves (pairs of two immovable ones are not collisions)
		mr = w.m > 0 ? (mp < INF ? nsd::effectiveMass(w.m, mp) : w.m) : mp;
		if (!(Rr > 0 && mr > 0 && mr < INF)) return false;
		Kn = nsd::hertzCoefficient(1 / (1 / planeModulus(w.mat) + 1 / x.eMax), Rr);
		return true;
	}

	// Relative margin of the skip bounds: they are computed in another order than the pairs' own values.
	const Real MARGIN = 1e-6;
}

CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, Real dtCandidate, Real horizon, SubdomainDistribution* dist)
{
	CollisionOnset out;
	if (!(steps.on() && dtCandidate > 0 && std::isfinite(dtCandidate)) || !hertzianScene(scene)) return out;
	auto top2 = [](Real x, long id, Real& first, Real& second, long& firstId, bool larger) {
		if (larger ? x > first : x < first) {
			second  = first;
			first   = x;
			firstId = id;
		} else if (larger ? x > second : x < second)
			second = x;
	};
	auto mine = [&](const Body* b) { return !dist || dist->owns(b->id); };
	// one pass: the table of every local body (a process's copies of its neighbours' too: their pairs with its
	// own bodies are its to scan), the extremes over its own bodies
	thread_local std::vector<Row> rows;
	const auto&                   B = scene->bodies->body;
	rows.assign(B.size(), Row());
	Extremes x;
	for (size_t k = 0; k < B.size(); ++k) {
		// the bodies, states and shapes are scattered in memory: fetched ahead, not waited for one by one
		if (k + 16 < B.size() && B[k + 16]) __builtin_prefetch(B[k + 16].get());
		if (k + 8 < B.size() && B[k + 8]) {
			const char* st = reinterpret_cast<const char*>(B[k + 8]->state.get());
			__builtin_prefetch(st);
			__builtin_prefetch(st + 64);
			__builtin_prefetch(st + 128);
			__builtin_prefetch(B[k + 8]->shape.get());
			__builtin_prefetch(B[k + 8]->bound.get());
		}
		const Body* b = B[k].get();
		if (!b || b->isClump()) continue;
		const auto* mat = cachedCast<ElastMat>(b->material.get());
		if (!mat) continue;
		Row& w = rows[size_t(b->id)];
		if (const auto* sph = cachedCast<Sphere>(b->shape.get())) {
			w.kind = Kind::SPHERE;
			w.r    = sph->radius;
		} else if (const auto* wl = cachedCast<Wall>(b->shape.get())) {
			w.kind = Kind::WALL;
			w.axis = wl->axis;
		} else
			continue;
		w.b   = b;
		w.mat = mat;
		w.pos = b->state->pos;
		w.vel = b->state->vel;
		w.m   = dofMass(b, scene);
		w.s   = w.vel.norm();
		w.dyn = b->isDynamic();
		if (w.kind == Kind::SPHERE) {
			// whether the bound still covers the sphere's motion within the horizon (else its new pairs are unseen)
			const Bound* bd    = b->bound.get();
			const Real   moved = bd ? (w.pos - bd->refPos).norm() : NaN;
			w.covered          = bd && std::isfinite(moved) && moved + 2 * w.s * horizon < bd->sweepLength;
		}
		if (!mine(b)) continue;
		x.eMax  = math::max(x.eMax, planeModulus(mat));
		x.walls = x.walls || w.kind == Kind::WALL;
		if (w.kind == Kind::SPHERE) top2(w.r, b->id, x.rMax, x.rMax2, x.largest, true);
		if (w.m > 0) top2(w.m, b->id, x.mMin, x.mMin2, x.lightest, false);
		top2(w.s, b->id, x.s1, x.s2, x.fastest, true);
	}
	if (dist) {
		// every process's top two (with the first's id) fed through top2 again: the global top two, in the same
		// order on every process
		const std::vector<double> all = dist->allgather({ x.eMax, x.walls ? 1. : 0., x.rMax, x.rMax2, double(x.largest), x.mMin, x.mMin2,
		                                                   double(x.lightest), x.s1, x.s2, double(x.fastest) });
		x = Extremes();
		for (size_t r = 0; r + 11 <= all.size(); r += 11) {
			const double* q = &all[r];
			x.eMax          = math::max(x.eMax, Real(q[0]));
			x.walls         = x.walls || q[1] > 0;
			top2(q[2], long(q[4]), x.rMax, x.rMax2, x.largest, true);
			top2(q[3], -2, x.rMax, x.rMax2, x.largest, true);
			top2(q[5], long(q[7]), x.mMin, x.mMin2, x.lightest, false);
			top2(q[6], -2, x.mMin, x.mMin2, x.lightest, false);
			top2(q[8], long(q[10]), x.s1, x.s2, x.fastest, true);
			top2(q[9], -2, x.s1, x.s2, x.fastest, true);
		}
	}
	// a sheared periodic cell moves the images of bodies at rest: no speed bound holds, everything is scanned
	bool sheared = false;
	if (scene->isPeriodic)
		for (int a = 0; a < 3; ++a)
			sheared = sheared || scene->cell->intrShiftVel(Vector3i::Unit(a)) != Vector3r::Zero();
	const bool all = steps.reference || sheared;
	if (!all && !(x.mMin < INF && x.eMax > 0 && x.rMax > 0 && x.s1 > 0)) return out;
	const Real nUp = steps.upper(scene, x.s1 + x.s2);
	if (!all) {
		// Y_r <= eMax/2, R_r <= rMax, m_r >= mMin/2, approach speed <= s1 + s2
		const Real tcLow = nsd::hertzCollisionTime(nsd::hertzCoefficient(x.eMax / 2, x.rMax), x.mMin / 2, x.s1 + x.s2);
		if (!(tcLow / nUp < dtCandidate)) return out; // no collision can bind: nothing scanned
	}
	// Per-body skip bounds. A pair (i, j) binds only if t_c/n < dt, t_c = C (m_r/Kn)^(2/5) u^(-1/5): with the
	// worst partner's Kn and m_r (worstPartner) that needs an approach speed u > U(n) = C^5 (m_r/Kn)^2 / (n dt)^5,
	// n at most nUp, and nCollision below the speed Vf under which every pair of the body is a load
	// fluctuation (CollisionSteps: u^2 < 2 g (m_r g/Kn)^(2/3)). With U_i the smallest speed at which a pair of
	// body i can bind and u <= s_i + s_j: a binding pair has both bodies 'cand' (s + fastest partner > U), and
	// one of them 'fast' (s > U/2: s_i + s_j > max(U_i, U_j) >= (U_i + U_j)/2). Only the pairs of fast bodies
	// are looked at, and only the cand ones evaluated: the smallest t_c/n below dtCandidate and its pair
	// are exactly those of the full scan (steps.reference), whatever is found above it may differ.
	const Real C5 = std::pow(nsd::hertzCollisionTime(1, 1, 1), 5);
	auto       den = [&](Real n) { return n > 0 ? std::pow(n * dtCandidate, 5) : 0; }; // U(n) = q/den(n), 0: none
	const Real denUp = den(nUp), denC = den(steps.nCollision);
	size_t     nFast = 0;
	for (size_t id = 0; id < rows.size(); ++id) {
		Row& w = rows[id];
		if (w.kind == Kind::NONE) continue;
		if (all) {
			w.cand = w.fast = true;
			continue;
		}
		Real Kn, mr, u;
		if (!worstPartner(w, long(id), x, Kn, mr, u)) continue;
		const Real q   = C5 * (mr / Kn) * (mr / Kn);
		const Real Uup = denUp > 0 ? q / denUp : INF;
		Real       Ui  = Uup;
		if (nUp > steps.nCollision) {
			const Real Vf = std::sqrt(steps.fluctuationSpeed2(Kn, mr)) * (1 - MARGIN);
			if (Uup < Vf) Ui = math::min(denC > 0 ? q / denC : INF, Vf);
		}
		Ui *= 1 - MARGIN;
		w.cand = u > Ui;
		w.fast = w.cand && 2 * w.s > Ui;
		nFast += w.fast;
	}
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
	for (size_t id = 0; id < rows.size(); ++id) {
		const Row& w = rows[id];
		if (!w.cand || w.kind != Kind::SPHERE || !w.dyn || !mine(w.b) || !(w.s > 0) || w.covered) continue;
		Real Kn, mr, u;
		if (!worstPartner(w, long(id), x, Kn, mr, u)) continue; // no other sphere nor wall: nothing to collide with
		// and the most damped material partner (the most steps)
		Real n = steps.nCollision, e = NaN;
		if (steps.tolerance > 0)
			for (const auto& m2 : scene->materials)
				if (m2) {
					const Real k = steps.ofPair(w.mat, m2.get(), Kn, mr, u);
					if (k >= n) {
						n = k;
						e = steps.e;
					}
				}
		steps.e = e;
		keep(nsd::hertzCollisionTime(Kn, mr, u), n, u, long(id), -1, "unseen");
	}
	// the collider's potential pairs that close fast
	auto pair = [&](const Interaction* I) {
		const long id1 = I->getId1(), id2 = I->getId2();
		const Row &w1 = rows[size_t(id1)], &w2 = rows[size_t(id2)];
		if (!w1.cand || !w2.cand || !(w1.fast || w2.fast) || I->isReal() || !(mine(w1.b) || mine(w2.b)) || !(w1.m > 0 || w2.m > 0)) return;
		Real gap, u, Rr;
		if (w1.kind == Kind::SPHERE && w2.kind == Kind::SPHERE) {
			Vector3r d  = w2.pos - w1.pos;
			Vector3r dv = w2.vel - w1.vel;
			if (scene->isPeriodic) {
				d += scene->cell->hSize * I->cellDist.cast<Real>();
				dv += scene->cell->intrShiftVel(I->cellDist);
			}
			const Real dist = d.norm();
			if (!(dist > 0)) return;
			gap = dist - w1.r - w2.r;
			u   = -dv.dot(d) / dist;
			Rr  = nsd::effectiveRadius(w1.r, w2.r);
		} else if (w1.kind != w2.kind) {
			const Row& s    = w1.kind == Kind::SPHERE ? w1 : w2;
			const Row& w    = w1.kind == Kind::SPHERE ? w2 : w1;
			const int  a    = w.axis;
			const Real side = s.pos[a] - w.pos[a];
			gap             = std::abs(side) - s.r;
			u               = -(s.vel[a] - w.vel[a]) * (side >= 0 ? 1 : -1);
			Rr              = s.r;
		} else
			return; // two walls
		if (!nsd::mayCollideWithin(gap, u, horizon)) return;
		const Real Kn = nsd::hertzCoefficient(nsd::effectiveModulus(w1.mat->young, w1.mat->poisson, w2.mat->young, w2.mat->poisson), Rr);
		const Real mr = nsd::effectiveMass(w1.m, w2.m);
		const Real n  = steps.ofPair(w1.mat, w2.mat, Kn, mr, u);
		keep(nsd::hertzCollisionTime(Kn, mr, u), n, u, id1, id2, "pair");
	};
	auto& C = const_cast<InteractionContainer&>(*scene->interactions); // only read: its size() is not const
	if (all) {
		for (const auto& I : C)
			pair(I.get());
	} else if (200 * nFast < C.size()) { // a few fast bodies: their own interactions, each pair once (from its first body if both are fast)
		for (size_t id = 0; id < rows.size(); ++id) {
			if (!rows[id].fast) continue;
			for (const auto& kv : rows[id].b->intrs) {
				const Interaction* I = kv.second.get();
				if (rows[size_t(kv.first)].fast && I->getId1() != long(id)) continue;
				pair(I);
			}
		}
	} else {
		// Many: every entry, but the interactions themselves (scattered in memory, most of the cost) are read only
		// for the pairs that pass the flags and, unless periodic, the gap test on the table's copies (an upper
		// bound of pair's: its ids may have been swapped since, which changes the rounding of the gap only).
		auto& cache = steps.pairs;
		if (cache.size() > C.size()) cache.resize(C.size());
		for (size_t k = 0; k < C.size(); ++k)
			if (k >= cache.size() || cache[k].first.get() != C[k].get()) {
				const std::array<Body::id_t, 2> ids { C[k]->getId1(), C[k]->getId2() };
				if (k >= cache.size()) cache.emplace_back(C[k], ids);
				else
					cache[k] = { C[k], ids };
			}
		// cand and fast of every body in a byte: the first test of every entry reads only these (L1-sized)
		thread_local std::vector<unsigned char> flag;
		flag.resize(rows.size());
		for (size_t id = 0; id < rows.size(); ++id)
			flag[id] = (rows[id].cand ? 1 : 0) | (rows[id].fast ? 2 : 0);
		for (size_t k = 0; k < C.size(); ++k) {
			const Body::id_t i1 = cache[k].second[0], i2 = cache[k].second[1];
			const unsigned   f1 = flag[size_t(i1)], f2 = flag[size_t(i2)];
			if (!(f1 & f2 & 1) || !((f1 | f2) & 2)) continue;
			const Row &w1 = rows[size_t(i1)], &w2 = rows[size_t(i2)];
			if (!scene->isPeriodic) {
				Real gap, u;
				if (w1.kind == Kind::SPHERE && w2.kind == Kind::SPHERE) {
					const Vector3r d    = w2.pos - w1.pos;
					const Real     dist = d.norm();
					gap                 = dist - w1.r - w2.r - 1e-9 * (w1.r + w2.r);
					u                   = dist > 0 ? -(w2.vel - w1.vel).dot(d) / dist : 1;
				} else if (w1.kind != w2.kind) {
					const Row& s    = w1.kind == Kind::SPHERE ? w1 : w2;
					const Row& w    = w1.kind == Kind::SPHERE ? w2 : w1;
					const Real side = s.pos[w.axis] - w.pos[w.axis];
					gap             = std::abs(side) - s.r;
					u               = -(s.vel[w.axis] - w.vel[w.axis]) * (side >= 0 ? 1 : -1);
				} else
					continue;
				if (!nsd::mayCollideWithin(gap, u * (1 + MARGIN), horizon)) continue;
			}
			pair(cache[k].first.get());
		}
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
