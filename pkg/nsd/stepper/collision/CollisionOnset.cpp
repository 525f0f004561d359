// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "CollisionOnset.hpp"
#include "BodyDofs.hpp"
#include <core/InteractionContainer.hpp>
#include "SubdomainDistribution.hpp"
#include "LoadingContact.hpp"
#include "NSDKernels.hpp"
#include <algorithm>
#include <boost/weak_ptr.hpp>
#include <cstring>
#include <core/Cell.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/ViscoelasticPM.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/common/Wall.hpp>
#include <pkg/common/Box.hpp>
#include <pkg/common/Facet.hpp>
#include <typeinfo>
#include <vector>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

namespace {
	const Real INF = std::numeric_limits<Real>::infinity();

	// E/(1-nu^2), the modulus one side contributes to Y_r
	Real planeModulus(const ElastMat* m) { return m->young / (1 - m->poisson * m->poisson); }

	// The point of triangle abc nearest to p: p projected on its plane if that falls inside, else the nearest point
	// of its nearest edge or vertex (by the regions of the barycentric coordinates, Ericson's Real-Time Collision
	// Detection, 5.1.5).
	Vector3r nearestOnTriangle(const Vector3r& p, const Vector3r& a, const Vector3r& b, const Vector3r& c)
	{
		const Vector3r ab = b - a, ac = c - a, ap = p - a;
		const Real     d1 = ab.dot(ap), d2 = ac.dot(ap);
		if (d1 <= 0 && d2 <= 0) return a;
		const Vector3r bp = p - b;
		const Real     d3 = ab.dot(bp), d4 = ac.dot(bp);
		if (d3 >= 0 && d4 <= d3) return b;
		const Real vc = d1 * d4 - d3 * d2;
		if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
		const Vector3r cp = p - c;
		const Real     d5 = ab.dot(cp), d6 = ac.dot(cp);
		if (d6 >= 0 && d5 <= d6) return c;
		const Real vb = d5 * d2 - d1 * d6;
		if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
		const Real va = d3 * d6 - d5 * d4;
		if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
		const Real den = 1 / (va + vb + vc);
		return a + ab * (vb * den) + ac * (vc * den);
	}
}

namespace {
	// A sphere, or a flat body a sphere can touch: an axis-aligned wall, a box, a facet (their shapes read when a pair
	// of them is evaluated)
	enum class Kind : unsigned char { NONE, SPHERE, WALL, BOX, FACET };
	bool flat(Kind k) { return k == Kind::WALL || k == Kind::BOX || k == Kind::FACET; }

	// What the criterion reads of a body, in one pass per update: its shape kind, material, dofs' mass and
	// motion, and whether a collision of it could bind at all (cand, fast: per-body skip bounds). Kept between
	// updates (OnsetTable): the kind and material while the body's shape and material objects are the same,
	// and its worst partner's terms while the body's radius, mass and modulus and the scene's extremes are.
	struct Row {
		const Body*     b   = nullptr;
		const ElastMat* mat = nullptr;
		const Shape*    shape    = nullptr;
		const Material* material = nullptr;
		// the objects b, the kind and mat were read from, watched (sameObject): weakly, as a body erased (its last
		// owner O.bodies) must not be destroyed here - the criterion runs in the simulation thread, without the
		// GIL, and an object made in Python is released through its Python object
		boost::weak_ptr<Body>     heldBody;
		boost::weak_ptr<Shape>    heldShape;
		boost::weak_ptr<Material> heldMaterial;
		Vector3r        pos = Vector3r::Zero(), vel = Vector3r::Zero();
		Vector3r        angVel = Vector3r::Zero(); // read with collisionQuantities 'all' only (a pair's incidence)
		Real            r = 0, m = 0, s = 0, ep = 0; // sphere radius, dofMass, speed, planeModulus(mat)
		Real            mass = 0;                    // State.mass (what the Ip2 functors read)
		// a sphere's radius growth rate (> 0: a script grows it, as TriaxialStressController's internalCompaction),
		// from its radius rSeen at time tSeen of the last update that read it; s includes it
		Real            grow = 0, rSeen = NaN, tSeen = NaN;
		int             cls  = -1;                   // the material's class index (its pairs' laws: PairLaws)
		int             axis = 0;                    // a wall's
		Kind            kind = Kind::NONE;
		bool            dyn = false, covered = false; // isDynamic; its collider bound covers its motion
		bool            cand = false, fast = false;
		// the worst partner's terms (worstPartner) for r, m, ep of generation gen of the extremes: Hertz
		// coefficient, effective mass, q = C^5 (m_r/Kn)^2 and the load-fluctuation speed (0: none)
		Real            keyR = NaN, keyM = NaN, keyE = NaN;
		long            gen = -1;
		bool            partner = false;
		Real            Kn = 0, mr = 0, q = 0, vf = 0;
		// linear pairs: the smallest step of a pair of this body (its worst partner of each material, linearBound)
		// and that pair's duration, for generation linGen and the r, m, mass they were computed for; lcand: it is
		// below the candidate step (NaN: not known, every linear pair of the body evaluated)
		Real            lin = NaN, linTc = NaN, linR = NaN, linM = NaN, linMass = NaN;
		long            linGen = -1;
		bool            lcand = false;
	};

	// a flat body's refR over its sphere's (PairLaws)
	Real flatFactor(const PairLaws& l, Kind k) { return k == Kind::WALL ? l.wallFactor : k == Kind::BOX ? l.boxFactor : l.facetFactor; }

	// The farthest a point of a box or a facet is from its centre (its spin moves that point the fastest).
	Real reach(const Row& w)
	{
		if (w.kind == Kind::BOX) return static_cast<const Box*>(w.shape)->extents.norm();
		Real r = 0;
		for (const Vector3r& v : static_cast<const Facet*>(w.shape)->vertices)
			r = math::max(r, v.norm());
		return r;
	}

	// The distance from point p to the surface of box or facet w, and the unit normal n from the surface's nearest point
	// to p (NaN: p on the surface). A point inside a box: minus its distance to the nearest face, n that face's.
	Real surfaceDistance(const Row& w, const Vector3r& p, Vector3r& n)
	{
		const State&   st  = *w.b->state;
		const Matrix3r rot = st.ori.toRotationMatrix();
		const Vector3r q   = rot.transpose() * (p - st.pos); // p in the body's frame
		Vector3r       c;                                     // the nearest point, in that frame
		if (w.kind == Kind::BOX) {
			const Vector3r& e = static_cast<const Box*>(w.shape)->extents;
			c                 = q.cwiseMax(-e).cwiseMin(e);
			if (c == q) { // inside: the nearest face
				int k = 0;
				for (int i = 1; i < 3; ++i)
					if (e[i] - std::abs(q[i]) < e[k] - std::abs(q[k])) k = i;
				n    = rot * Vector3r::Unit(k) * (q[k] >= 0 ? 1 : -1);
				return -(e[k] - std::abs(q[k]));
			}
		} else {
			const auto& v = static_cast<const Facet*>(w.shape)->vertices;
			c             = nearestOnTriangle(q, v[0], v[1], v[2]);
		}
		const Vector3r d    = q - c;
		const Real     dist = d.norm();
		if (!(dist > 0)) return NaN;
		n = rot * (d / dist);
		return dist;
	}

	// The scene's partners of a linear pair, by material (its values: YADE's utils give every body a material of
	// its own by default) and kind: the largest sphere of each (a linear pair's stiffness grows with the radius) or
	// its walls. A body's worst partner of a group is that radius with the lightest dynamic mass of the scene.
	struct PartnerGroup {
		std::array<Real, 9> key;
		size_t              row; // a body of the group (its material, class)
		Kind                kind;
		Real                rMax;
		bool                dyn; // a flat group with a dynamic body (its partner mass: the lightest dynamic one)
	};
	const size_t MAX_GROUPS = 16; // beyond: no bound, every linear pair of the scene evaluated

	// What pairsOfContainer's screen reads of a flagged body: the ball about its centre that the pair tests cannot see
	// it leave before the next update - what the body spans (a sphere's radius, a box's or a facet's reach) and
	// twice its speed over the horizon, as a pair's gap closes no faster than the sum of the two speeds and
	// mayCollideWithin passes it only below 2 u horizon (NaN: none, a wall spans a plane); and a facet's plane
	// (unit normal, offset from the centre) with the part of the ball that is not its span. Enlarged above
	// pairsOfContainer's own margins and their rounding.
	struct Reach {
		Vector3r c, n;
		Real     ball, plane = NaN, sweep = NaN;
	};
	std::array<Real, 9> materialKey(const Row& w);
}

// collisionOnset's table of the bodies (OnsetCache::table) and the extremes its partner terms were
// computed for (a new generation when they change)
struct OnsetTable {
	std::vector<Row>           rows;
	std::vector<unsigned char> flag;
	std::vector<Reach>         reaches; // each flagged body's (pairsOfContainer)
	std::vector<unsigned char> stale;  // readBodies: the bodies whose objects must be read again
	std::vector<unsigned char> passed; // pairsOfContainer: the entries that passed its screen
	std::array<Real, 9>        key {};
	long                       gen = 0;
	std::vector<std::pair<int, size_t>> classes; // the material classes seen, each with a body of it
	std::vector<PartnerGroup>  groups, lastGroups; // linear partners (PartnerGroup), and those linGen was for
	std::array<Real, 3>        linKey {};          // and the masses it was for
	long                       linGen = 0;
};

namespace {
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
	// its Hertz coefficient and effective mass bound those of every real partner (t_c falls with Kn, grows with
	// m_r), and are those of an 'unseen' sphere's collision. False: no partner.
	bool worstPartner(const Row& w, long id, const Extremes& x, Real& Kn, Real& mr)
	{
		const Real mp = id == x.lightest ? x.mMin2 : x.mMin;
		Real       Rr;
		if (flat(w.kind)) Rr = x.rMax; // a flat body's partner is a sphere
		else {
			const Real rp = x.walls ? INF : (id == x.largest ? x.rMax2 : x.rMax);
			Rr            = std::isfinite(rp) ? nsd::effectiveRadius(w.r, rp) : w.r;
		}
		// an immovable body's partner moves (pairs of two immovable ones are not collisions)
		mr = w.m > 0 ? (mp < INF ? nsd::effectiveMass(w.m, mp) : w.m) : mp;
		if (!(Rr > 0 && mr > 0 && mr < INF)) return false;
		Kn = nsd::hertzCoefficient(1 / (1 / w.ep + 1 / x.eMax), Rr);
		return true;
	}
	// its approach speed: the fastest other body's, head on
	Real worstSpeed(const Row& w, long id, const Extremes& x) { return w.s + (id == x.fastest ? x.s2 : x.s1); }

	// Relative margin of the skip bounds: they are computed in another order than the pairs' own values.
	const Real MARGIN = 1e-6;

	// Whether p is still the object w was taken from: the same address and the same owner (a weak_ptr keeps its
	// control block, so no later object has that one, even if it took the address of an expired one).
	template <class T> bool sameObject(const void* raw, const boost::weak_ptr<T>& w, const shared_ptr<T>& p)
	{
		return raw == p.get() && !w.owner_before(p) && !p.owner_before(w);
	}
}

namespace {
	std::array<Real, 9> materialKey(const Row& w)
	{
		auto v = [](Real a) { return std::isnan(a) ? -INF : a; }; // (NaN would never compare equal)
		std::array<Real, 9> k { Real(w.cls), Real(w.material->id), v(w.mat->young), -INF, -INF, -INF, -INF, -INF, -INF };
		if (const auto* m = cachedCast<ViscElMat>(w.material)) k = { k[0], k[1], k[2], v(m->tc), v(m->en), v(m->et), v(m->kn), v(m->cn), v(m->cs) };
		return k;
	}

	// Each body's smallest step of a linear pair: its pair with the worst partner of every group (PartnerGroup:
	// the group's largest radius, the lightest other dynamic mass; a wall immovable), a lower bound of every
	// linear pair's step (the stiffness grows with the partner's radius, the limit with the effective mass;
	// ViscElPhys's dashpot on its pair mass is at most the one of two dynamic bodies). lcand: below dtCandidate
	// (or all). Returns the number of candidates.
	size_t linearBounds(OnsetTable& T, const Extremes& x, CollisionSteps& steps, Real dtCandidate, bool all)
	{
		auto& rows = T.rows;
		T.groups.clear();
		bool overflow = false;
		for (size_t id = 0; id < rows.size(); ++id) {
			const Row& w = rows[id];
			if (w.kind == Kind::NONE) continue;
			const auto key  = materialKey(w);
			auto       g    = std::find_if(T.groups.begin(), T.groups.end(), [&](const PartnerGroup& p) { return p.kind == w.kind && p.key == key; });
			if (g == T.groups.end()) {
				if (T.groups.size() >= MAX_GROUPS) {
					overflow = true;
					continue;
				}
				T.groups.push_back({ key, id, w.kind, 0, false });
				g = T.groups.end() - 1;
			}
			if (w.kind == Kind::SPHERE) g->rMax = math::max(g->rMax, w.r);
			g->dyn = g->dyn || w.m > 0;
		}
		const std::array<Real, 3> masses { x.mMin, x.mMin2, Real(x.lightest) };
		const bool                same = masses == T.linKey && T.groups.size() == T.lastGroups.size()
		        && std::equal(T.groups.begin(), T.groups.end(), T.lastGroups.begin(), [](const PartnerGroup& a, const PartnerGroup& b) {
			           return a.key == b.key && a.kind == b.kind && a.rMax == b.rMax && a.row == b.row && a.dyn == b.dyn;
		           });
		if (!same) {
			T.linKey     = masses;
			T.lastGroups = T.groups;
			++T.linGen;
		}
		size_t n = 0;
		for (size_t id = 0; id < rows.size(); ++id) {
			Row& w = rows[id];
			if (w.kind == Kind::NONE) continue;
			if (overflow) w.lin = w.linTc = NaN;
			else if (w.linGen != T.linGen || w.linR != w.r || w.linM != w.m || w.linMass != w.mass) {
				w.linGen = T.linGen;
				w.linR   = w.r;
				w.linM   = w.m;
				w.linMass = w.mass;
				w.lin = w.linTc = INF;
				const Real mp   = long(id) == x.lightest ? x.mMin2 : x.mMin; // the lightest other dynamic body
				for (const PartnerGroup& g : T.groups) {
					const Row& p   = rows[g.row];
					const auto* law = steps.laws.find(w.cls, p.cls);
					if (!law || !(law->law == PairLaw::FRICT || law->law == PairLaw::VISCEL)) continue;
					if (flat(w.kind) && flat(g.kind)) continue; // two flat bodies
					PairSide self { w.material, w.r, w.mass, w.m }, other { p.material, g.rMax, mp < INF ? mp : 0, mp < INF ? mp : 0 };
					if (flat(g.kind)) { // immovable, unless an engine-free body of the group is dynamic
						const Real m = g.dyn && mp < INF ? mp : 0;
						other        = { p.material, flatFactor(steps.laws, g.kind) * w.r, m, m };
					}
					if (flat(w.kind)) self.R = flatFactor(steps.laws, w.kind) * g.rMax;
					if (!(self.dofMass > 0 || other.dofMass > 0)) continue;
					Real       tc;
					const Real dt = PairLaws::step(*law, self, other, steps.safety, steps.nCollision, tc);
					if (dt < w.lin) {
						w.lin   = dt;
						w.linTc = tc;
					}
				}
			}
			w.lcand = all || !(w.lin >= dtCandidate); // NaN (no bound): a candidate
			n += w.lcand;
		}
		return n;
	}
}

namespace {
	bool owns(const SubdomainDistribution* dist, const Body* b) { return !dist || dist->owns(b->id); }

	// x among the two largest (larger) or smallest values so far, with the first one's id
	void top2(Real x, long id, Real& first, Real& second, long& firstId, bool larger)
	{
		if (larger ? x > first : x < first) {
			second  = first;
			first   = x;
			firstId = id;
		} else if (larger ? x > second : x < second)
			second = x;
	}

	// whether w was read from body held, its shape and material (readObjects' test)
	bool readFrom(const Row& w, const shared_ptr<Body>& held)
	{
		const Body* b = held.get();
		return sameObject(w.b, w.heldBody, held) && sameObject(w.shape, w.heldShape, b->shape) && sameObject(w.material, w.heldMaterial, b->material);
	}

	// w's shape kind, material and material class, read again when body k, its shape or its material is another
	// object than they were read from (its partner terms then too: gen)
	void readObjects(Row& w, OnsetTable& T, const shared_ptr<Body>& held, size_t k)
	{
		const Body* b = held.get();
		if (readFrom(w, held)) return;
		w.heldBody     = held;
		w.b            = b;
		w.heldShape    = b->shape;
		w.shape        = b->shape.get();
		w.heldMaterial = b->material;
		w.material     = b->material.get();
		w.mat          = cachedCast<ElastMat>(w.material);
		w.kind         = Kind::NONE;
		w.cls          = w.material ? w.material->getClassIndex() : -1;
		if (w.material) { // the class's body to ask the dispatcher with: the latest one read
			auto c = std::find_if(T.classes.begin(), T.classes.end(), [&](const std::pair<int, size_t>& e) { return e.first == w.cls; });
			if (c == T.classes.end()) T.classes.emplace_back(w.cls, k);
			else
				c->second = k;
		}
		if (cachedCast<Sphere>(w.shape)) w.kind = Kind::SPHERE;
		else if (const auto* wl = cachedCast<Wall>(w.shape)) {
			w.kind = Kind::WALL;
			w.axis = wl->axis;
		} else if (cachedCast<Box>(w.shape))
			w.kind = Kind::BOX;
		else if (cachedCast<Facet>(w.shape))
			w.kind = Kind::FACET;
		if (!w.mat) w.kind = Kind::NONE;
		w.gen   = -1;
		w.rSeen = w.tSeen = NaN;
		w.grow  = 0;
	}

	// w's size, modulus, mass and motion now, and whether the collider's bound of a sphere still covers its
	// motion within the horizon (else its new pairs are unseen). A growing radius closes its gaps as a speed does:
	// the rate since the last update that read it is added to the sphere's speed (and to a pair's approach).
	void readMotion(Row& w, const Body* b, const Scene* scene, Real horizon, Real driven, bool spin)
	{
		if (spin) w.angVel = b->state->angVel;
		if (w.kind == Kind::SPHERE) {
			w.r = static_cast<const Sphere*>(w.shape)->radius;
			if (!(scene->time == w.tSeen)) { // (a second call in the same update keeps the rate)
				w.grow  = scene->time > w.tSeen && w.r > w.rSeen ? (w.r - w.rSeen) / (scene->time - w.tSeen) : 0;
				w.rSeen = w.r;
				w.tSeen = scene->time;
			}
		} else if (w.kind == Kind::WALL)
			w.axis = static_cast<const Wall*>(w.shape)->axis;
		w.ep   = planeModulus(w.mat);
		w.pos  = b->state->pos;
		w.vel  = b->state->vel;
		w.m    = dofMass(b, scene);
		w.mass = b->state->mass;
		w.s    = w.vel.norm() + w.grow;
		// a turning box or facet: its surface's fastest point (a mill's facets turn about the mill's axis)
		if ((w.kind == Kind::BOX || w.kind == Kind::FACET) && b->state->angVel != Vector3r::Zero()) w.s += b->state->angVel.norm() * reach(w);
		w.s = math::max(w.s, driven);
		w.dyn  = b->isDynamic();
		// (a body at rest is covered whatever its bound: a wall, a box or a facet need none to be found by a sphere)
		const Bound* bd    = b->bound.get();
		const Real   moved = bd ? (w.pos - bd->refPos).norm() : NaN;
		w.covered          = w.s == 0 || (bd && std::isfinite(moved) && moved + 2 * w.s * horizon < bd->sweepLength)
		            || (flat(w.kind) && !b->isBounded()); // (an unbounded wall, box or facet meets no sphere)
	}

	void addToExtremes(Extremes& x, const Row& w, long id)
	{
		x.eMax  = math::max(x.eMax, w.ep);
		x.walls = x.walls || flat(w.kind);
		if (w.kind == Kind::SPHERE) top2(w.r, id, x.rMax, x.rMax2, x.largest, true);
		if (w.m > 0) top2(w.m, id, x.mMin, x.mMin2, x.lightest, false);
		top2(w.s, id, x.s1, x.s2, x.fastest, true);
	}

	// Threads for a pass over n items, PARALLEL_ITEMS or more a thread (below: one; a parallel region costs more than a
	// short pass). The threads write only their items' own entries; what depends on the order is done afterwards on
	// the calling thread, in the items' order: the result is the serial pass's to the last bit.
	const size_t PARALLEL_ITEMS = 1024;
	int          teamFor(size_t n)
	{
#ifdef YADE_OPENMP
		return int(std::max<size_t>(1, std::min<size_t>(size_t(omp_get_max_threads()), n / PARALLEL_ITEMS)));
#else
		(void)n;
		return 1;
#endif
	}

	// One pass: the table of every local body (a process's copies of its neighbours' too: their pairs with its own
	// bodies are its to scan), and the extremes over its own bodies; spin: their angular velocities too. The motion on
	// the threads; a body whose objects changed (readObjects: the table's classes) and the extremes in the bodies' order.
	Extremes readBodies(OnsetTable& T, const Scene* scene, Real horizon, const SubdomainDistribution* dist, const std::vector<Real>* driven, bool spin)
	{
		const auto&  B = scene->bodies->body;
		const size_t n = B.size();
		T.rows.resize(n);
		T.stale.assign(n, 0);
		auto motion = [&](Row& w, size_t k) {
			if (w.kind != Kind::NONE) readMotion(w, B[k].get(), scene, horizon, driven && k < driven->size() ? (*driven)[k] : Real(0), spin);
		};
		const int team = teamFor(n);
#pragma omp parallel for schedule(static) num_threads(team) if (team > 1)
		for (size_t k = 0; k < n; ++k) {
			// the bodies, states and shapes are scattered in memory: fetched ahead, not waited for one by one
			if (k + 16 < n && B[k + 16]) __builtin_prefetch(B[k + 16].get());
			if (k + 8 < n && B[k + 8]) {
				const char* st = reinterpret_cast<const char*>(B[k + 8]->state.get());
				__builtin_prefetch(st);
				__builtin_prefetch(st + 64);
				__builtin_prefetch(st + 128);
				__builtin_prefetch(B[k + 8]->shape.get());
				__builtin_prefetch(B[k + 8]->bound.get());
			}
			const Body* b = B[k].get();
			Row&        w = T.rows[k];
			w.cand = w.fast = w.lcand = false;
			if (!b || b->isClump() || size_t(b->id) != k) { // (a body's id is its index in the container)
				w = Row();
				continue;
			}
			if (readFrom(w, B[k])) motion(w, k);
			else
				T.stale[k] = 1;
		}
		Extremes x;
		for (size_t k = 0; k < n; ++k) {
			Row& w = T.rows[k];
			if (T.stale[k]) {
				readObjects(w, T, B[k], k);
				motion(w, k);
			}
			if (w.kind != Kind::NONE && owns(dist, w.b)) addToExtremes(x, w, long(k));
		}
		return x;
	}

	// every process's top two (with the first's id) fed through top2 again: the global top two, in the same order on
	// every process
	Extremes globalExtremes(const Extremes& mine, SubdomainDistribution& dist)
	{
		const std::vector<double> all = dist.allgather({ mine.eMax, mine.walls ? 1. : 0., mine.rMax, mine.rMax2, double(mine.largest), mine.mMin,
		                                                 mine.mMin2, double(mine.lightest), mine.s1, mine.s2, double(mine.fastest) });
		Extremes x;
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
		return x;
	}

	// The law of every pair of the classes seen, asked once per pair with bodies of those classes (alive: in B; a
	// class's body erased since, another one of it).
	void resolveLaws(OnsetTable& T, const std::vector<shared_ptr<Body>>& B, PairLaws& laws)
	{
		auto exemplar = [&](std::pair<int, size_t>& c) {
			auto ok = [&](size_t k) { return k < B.size() && B[k] && B[k]->material && B[k]->material->getClassIndex() == c.first; };
			for (size_t k = 0; k < B.size() && !ok(c.second); ++k)
				if (ok(k)) c.second = k;
			return ok(c.second);
		};
		for (size_t i = 0; i < T.classes.size(); ++i)
			for (size_t j = i; j < T.classes.size(); ++j)
				if (!laws.find(T.classes[i].first, T.classes[j].first) && exemplar(T.classes[i]) && exemplar(T.classes[j]))
					laws.resolve(B[T.classes[i].second]->material, B[T.classes[j].second]->material);
	}

	// a sheared periodic cell moves the images of bodies at rest: no speed bound holds
	bool shearedCell(const Scene* scene)
	{
		if (!scene->isPeriodic) return false;
		for (int a = 0; a < 3; ++a)
			if (scene->cell->intrShiftVel(Vector3i::Unit(a)) != Vector3r::Zero()) return true;
		return false;
	}

	// whether any Hertz collision can bind: Y_r <= eMax/2, R_r <= rMax, m_r >= mMin/2, approach speed <= s1 + s2
	bool hertzMayBind(const Extremes& x, Real nUp, Real dtCandidate)
	{
		const Real tcLow = x.eMax > 0 ? nsd::hertzCollisionTime(nsd::hertzCoefficient(x.eMax / 2, x.rMax), x.mMin / 2, x.s1 + x.s2) : INF;
		return tcLow / nUp < dtCandidate;
	}

	// Body w's worst partner's terms (worstPartner), computed again only when the body's radius, mass or modulus
	// or the extremes they depend on changed (generation gen; a settled bed: never). False: no partner.
	void computePartnerTerms(Row& w, long id, const Extremes& x, long gen, const CollisionSteps& steps)
	{
		static const Real C5 = std::pow(nsd::hertzCollisionTime(1, 1, 1), 5);
		w.gen     = gen;
		w.keyR    = w.r;
		w.keyM    = w.m;
		w.keyE    = w.ep;
		w.partner = worstPartner(w, id, x, w.Kn, w.mr);
		w.q       = C5 * (w.mr / w.Kn) * (w.mr / w.Kn);
		w.vf      = std::sqrt(steps.fluctuationSpeed2(w.Kn, w.mr)) * (1 - MARGIN);
	}
	// (the test inline, the computation out of line: a call per body and update was most of their cost)
	inline bool partnerTerms(Row& w, long id, const Extremes& x, long gen, const CollisionSteps& steps)
	{
		if (w.gen != gen || w.keyR != w.r || w.keyM != w.m || w.keyE != w.ep) computePartnerTerms(w, id, x, gen, steps);
		return w.partner;
	}

	// Per-body skip bounds of the Hertz pairs. A pair (i, j) binds only if t_c/n < dt, t_c = C (m_r/Kn)^(2/5)
	// u^(-1/5): with the worst partner's Kn and m_r (worstPartner) that needs an approach speed u > U(n) = C^5
	// (m_r/Kn)^2 / (n dt)^5, n at most nUp, and nCollision below the speed Vf under which every pair of the body is
	// a load fluctuation (CollisionSteps: u^2 < 2 g (m_r g/Kn)^(2/3)). With U_i the smallest speed at which a pair
	// of body i can bind and u <= s_i + s_j: a binding pair has both bodies 'cand' (s + fastest partner > U), and
	// one of them 'fast' (s > U/2: s_i + s_j > max(U_i, U_j) >= (U_i + U_j)/2). Only the pairs of fast bodies are
	// looked at, and only the cand ones evaluated: the smallest t_c/n below dtCandidate and its pair are exactly
	// those of the full scan (all), whatever is found above it may differ. Returns the number of fast bodies.
	size_t markHertzCandidates(OnsetTable& T, const Extremes& x, const CollisionSteps& steps, Real dtCandidate, Real nUp, bool all)
	{
		const std::array<Real, 9> key { x.mMin, x.mMin2, Real(x.lightest), x.eMax, x.rMax, x.rMax2, Real(x.largest), Real(x.walls), steps.fluctuationSpeed2(1, 1) };
		if (key != T.key) {
			T.key = key;
			++T.gen;
		}
		auto       den   = [&](Real n) { return n > 0 ? std::pow(n * dtCandidate, 5) : 0; }; // U(n) = q/den(n), 0: none
		const Real denUp = den(nUp), denC = den(steps.nCollision);
		size_t     nFast = 0;
		const int  team  = teamFor(T.rows.size());
#pragma omp parallel for schedule(static) num_threads(team) if (team > 1) reduction(+ : nFast)
		for (size_t id = 0; id < T.rows.size(); ++id) {
			Row& w = T.rows[id];
			if (w.kind == Kind::NONE) continue;
			if (all) {
				w.cand = w.fast = true;
				continue;
			}
			if (!partnerTerms(w, long(id), x, T.gen, steps)) continue;
			const Real Uup = denUp > 0 ? w.q / denUp : INF;
			Real       Ui  = Uup;
			if (nUp > steps.nCollision && Uup < w.vf) Ui = math::min(denC > 0 ? w.q / denC : INF, w.vf);
			Ui *= 1 - MARGIN;
			w.cand = worstSpeed(w, long(id), x) > Ui;
			w.fast = w.cand && 2 * w.s > Ui;
			nFast += w.fast;
		}
		return nFast;
	}

	// the bodies whose pairs are looked at: a fast one's (Hertz) or a linear candidate's
	bool looked(const Row& w) { return w.fast || w.lcand; }

	CollisionOnset found(Real tc, Real n, Real v, Real e, long a, long b, const char* source)
	{
		CollisionOnset c;
		c.dt     = tc / n;
		c.v      = v;
		c.n      = n;
		c.e      = e;
		c.id1    = a;
		c.id2    = b;
		c.source = source;
		c.pairs  = 1;
		return c;
	}

	// What the scans of one update share (read only, but for the partner terms' cache and the steps' memos).
	struct Scan {
		const Scene*                 scene;
		OnsetTable&                  T;
		CollisionSteps&              steps;
		const Extremes&              x;
		const SubdomainDistribution* dist;
		Real                         horizon;
		bool                         all, hertz;
	};

	// The gap of two bodies and the speed at which it closes (> 0 approaching), along the line of the centres of
	// two spheres (the second one's image shifted by shift, moving at shiftVel more), along a wall's axis, or from
	// the nearest point of a box or a facet (its own velocity there, spin included), the radii's growth included.
	// False: two flat bodies, or coincident centres. What the incidence reads too (incidenceOf): n, the line of the
	// centres (d, unnormalised, and |d|) or a flat body's normal from its surface to the sphere; v, the centres'
	// relative velocity (body 2's minus body 1's) or the sphere image's; vSurface, the flat body's surface point's.
	struct Approach {
		Real     gap, u, dist;
		Vector3r n, v, vSurface;
	};
	bool approachOf(const Row& w1, const Row& w2, const Vector3r& shift, const Vector3r& shiftVel, Approach& a)
	{
		if (w1.kind == Kind::SPHERE && w2.kind == Kind::SPHERE) {
			a.n    = w2.pos - w1.pos + shift; // (in this order: the rounding of the periodic scan's)
			a.dist = a.n.norm();
			if (!(a.dist > 0)) return false;
			a.v   = w2.vel - w1.vel + shiftVel;
			a.gap = a.dist - w1.r - w2.r;
			a.u   = -a.v.dot(a.n) / a.dist + (w1.grow + w2.grow);
			return true;
		}
		const bool sphere1 = w1.kind == Kind::SPHERE;
		if (!(sphere1 ? flat(w2.kind) : w2.kind == Kind::SPHERE && flat(w1.kind))) return false; // (a body of kind NONE: no pair)
		const Row& s = sphere1 ? w1 : w2;
		const Row& w = sphere1 ? w2 : w1;
		// the sphere's image relative to the flat body (the shift is body 2's)
		const Real     sg = sphere1 ? -1 : 1;
		const Vector3r p = s.pos + sg * shift;
		a.v              = s.vel + sg * shiftVel;
		if (w.kind != Kind::WALL) {
			a.dist = surfaceDistance(w, p, a.n);
			if (!std::isfinite(a.dist)) return false;
			const State& st = *w.b->state;
			a.vSurface      = st.vel + st.angVel.cross(p - a.dist * a.n - st.pos); // the surface's nearest point
			a.gap           = a.dist - s.r;
			a.u             = -(a.v - a.vSurface).dot(a.n) + s.grow;
			return true;
		}
		const Real side = p[w.axis] - w.pos[w.axis];
		a.n             = Vector3r::Unit(w.axis) * (side >= 0 ? 1 : -1);
		a.vSurface      = w.vel;
		a.gap           = std::abs(side) - s.r;
		a.u             = -(a.v[w.axis] - w.vel[w.axis]) * (side >= 0 ? 1 : -1) + s.grow;
		return true;
	}

	// tan(theta) = |v_t|/u of the contact point of a pair about to touch (a: approachOf's): the tangential part of its
	// relative velocity, the spins' included (NaN: not approaching).
	Real incidenceOf(const Row& w1, const Row& w2, const Approach& a)
	{
		if (!(a.u > 0)) return NaN;
		Vector3r n, rel;
		if (w1.kind == Kind::SPHERE && w2.kind == Kind::SPHERE) {
			n   = a.n / a.dist;
			rel = a.v - (w1.r * w1.angVel + w2.r * w2.angVel).cross(n);
		} else {
			const Row& sp = w1.kind == Kind::SPHERE ? w1 : w2;
			n             = a.n;
			rel           = a.v - sp.r * sp.angVel.cross(n) - a.vSurface;
		}
		return (rel - rel.dot(n) * n).norm() / a.u;
	}

	// The collision of a Hertz pair closing as a says, its incidence tanTheta (NaN: not known): its own Hertz
	// coefficient (a flat body's R_r the sphere's radius), effective mass and steps.
	CollisionOnset hertzCollision(const Row& w1, long id1, const Row& w2, long id2, const Approach& a, Real tanTheta, const char* source, const Scan& s)
	{
		const Real Rr   = w1.kind == Kind::SPHERE && w2.kind == Kind::SPHERE ? nsd::effectiveRadius(w1.r, w2.r) : (w1.kind == Kind::SPHERE ? w1.r : w2.r);
		const Real Kn   = nsd::hertzCoefficient(nsd::effectiveModulus(w1.mat->young, w1.mat->poisson, w2.mat->young, w2.mat->poisson), Rr);
		const Real mr   = nsd::effectiveMass(w1.m, w2.m);
		const auto need = s.steps.ofPair(w1.mat, w2.mat, Kn, mr, a.u, tanTheta);
		return found(nsd::hertzCollisionTime(Kn, mr, a.u), need.n, a.u, need.e, id1, id2, source);
	}

	// A potential (not real) pair of the collider that closes fast enough to touch before the next update: its
	// collision (pairs 0: none, or it cannot bind).
	CollisionOnset pairCollision(const Interaction* I, const Scan& s)
	{
		const long id1 = I->getId1(), id2 = I->getId2();
		const Row &w1 = s.T.rows[size_t(id1)], &w2 = s.T.rows[size_t(id2)];
		// a pair with a flat body is its sphere's owner's: a flat body is on every process, and the one that owns it may
		// hold stale copies of the others' spheres (yade.mpy's master)
		const bool ours = flat(w1.kind) ? owns(s.dist, w2.b) : flat(w2.kind) ? owns(s.dist, w1.b) : owns(s.dist, w1.b) || owns(s.dist, w2.b);
		if (I->isReal() || !ours || !(w1.m > 0 || w2.m > 0)) return {};
		const auto* law = s.steps.laws.find(w1.cls, w2.cls);
		if (!law) return {};
		const bool isLinear = law->law == PairLaw::FRICT || law->law == PairLaw::VISCEL;
		if (isLinear ? !(s.all || (w1.lcand && w2.lcand)) : law->law != PairLaw::HERTZ || !s.hertz || !w1.cand || !w2.cand || !(w1.fast || w2.fast))
			return {};
		const bool     periodic = s.scene->isPeriodic;
		const Vector3r shift    = periodic ? Vector3r(s.scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
		const Vector3r shiftVel = periodic ? Vector3r(s.scene->cell->intrShiftVel(I->cellDist)) : Vector3r::Zero();
		Approach       a;
		if (!approachOf(w1, w2, shift, shiftVel, a) || !nsd::mayCollideWithin(a.gap, a.u, s.horizon)) return {};
		if (isLinear) {
			// each side with the radius its geometry functor gives it (a flat body: its factor times the sphere's)
			const Real R1 = w1.kind == Kind::SPHERE ? w1.r : flatFactor(s.steps.laws, w1.kind) * w2.r;
			const Real R2 = w2.kind == Kind::SPHERE ? w2.r : flatFactor(s.steps.laws, w2.kind) * w1.r;
			Real       tc;
			const Real dt = PairLaws::step(*law, { w1.material, R1, w1.mass, w1.m }, { w2.material, R2, w2.mass, w2.m }, s.steps.safety, s.steps.nCollision, tc);
			return std::isfinite(dt) ? found(tc, tc / dt, a.u, NaN, id1, id2, "pair") : CollisionOnset();
		}
		const Real tanTheta = s.steps.all ? incidenceOf(w1, w2, a) : NaN;
		if (std::isfinite(tanTheta)) s.steps.seen(id1, id2, tanTheta); // (NaN: not approaching, its incidence not known)
		return hertzCollision(w1, id1, w2, id2, a, tanTheta, "pair", s);
	}

	// Whether a sphere other than body id exists (its worst partner may be one).
	bool otherSphere(long id, const Extremes& x) { return (id == x.largest ? x.rMax2 : x.rMax) > 0; }

	// An unseen sphere's partners are looked at one by one (their incidence matters, with collisionQuantities
	// 'all') where the scene has at most this many bodies and is not periodic (else: its walls, boxes and facets if
	// it has no other sphere to meet, or the worst partner at the worst angle).
	const size_t DIRECT_ROWS = 64;

	// Sphere w's collision with body o (a sphere or a wall) if a Hertz pair of them may touch before the next
	// update: their own Hertz coefficient, effective mass, approach speed and incidence (pairs 0: none).
	CollisionOnset directCollision(const Row& w, long id, const Row& o, long k, const Scan& s)
	{
		if (long(k) == id || o.kind == Kind::NONE || !(w.m > 0 || o.m > 0)) return {};
		const auto* law = s.steps.laws.find(w.cls, o.cls);
		Approach    a;
		if (!law || law->law != PairLaw::HERTZ || !approachOf(w, o, Vector3r::Zero(), Vector3r::Zero(), a)) return {};
		if (!nsd::mayCollideWithin(a.gap, a.u, s.horizon) || !(a.u > 0)) return {};
		return hertzCollision(w, id, o, k, a, incidenceOf(w, o, a), "unseen", s);
	}

	// Spheres whose bounds lapse within the horizon: their new pairs are not in the container yet. Each one's
	// collision with its worst partner (worstPartner; linear: linearBounds'), and the most damped material; with
	// collisionQuantities 'all', in a small scene or for a sphere with only flat bodies to meet, with each body it
	// may reach (directCollision).
	CollisionOnset unseenCollisions(const Scan& s)
	{
		CollisionOnset      out;
		// with collisionQuantities 'all': the partners looked at one by one (DIRECT_ROWS), every body or the flat ones
		const bool          direct = s.steps.all && s.steps.tolerance > 0 && !s.scene->isPeriodic;
		const bool          small  = direct && s.T.rows.size() <= DIRECT_ROWS;
		std::vector<size_t> partners;
		if (direct)
			for (size_t k = 0; k < s.T.rows.size(); ++k)
				if (small || flat(s.T.rows[k].kind)) partners.push_back(k);
		for (size_t id = 0; id < s.T.rows.size(); ++id) {
			Row& w = s.T.rows[id];
			// a dynamic sphere, or a flat body an engine moves (a wall of a triaxial box, a mill's facet)
			if (!(w.kind == Kind::SPHERE ? w.dyn : flat(w.kind)) || !owns(s.dist, w.b) || !(w.s > 0) || w.covered) continue;
			if (w.lcand && std::isfinite(w.lin)) out.keep(found(w.linTc, w.linTc / w.lin, worstSpeed(w, long(id), s.x), NaN, long(id), -1, "unseen"));
			if (!s.hertz || !w.cand) continue;
			if (w.kind == Kind::SPHERE && (small || (direct && !otherSphere(long(id), s.x)))) {
				for (size_t k : partners)
					out.keep(directCollision(w, long(id), s.T.rows[k], long(k), s));
				continue;
			}
			if (!partnerTerms(w, long(id), s.x, s.T.gen, s.steps)) continue; // no other sphere nor flat body: nothing to collide with
			const Real           u = worstSpeed(w, long(id), s.x);
			CollisionSteps::Need need { s.steps.nCollision, NaN };
			if (s.steps.tolerance > 0)
				for (const auto& m2 : s.scene->materials)
					if (m2) {
						const CollisionSteps::Need k = s.steps.ofPair(w.mat, m2.get(), w.Kn, w.mr, u);
						if (k.n >= need.n) need = k;
					}
			out.keep(found(nsd::hertzCollisionTime(w.Kn, w.mr, u), need.n, u, need.e, long(id), -1, "unseen"));
		}
		return out;
	}

	// A few bodies looked at: their own interactions, each pair once (from its first body if both are looked at).
	CollisionOnset pairsOfLookedBodies(const Scan& s)
	{
		CollisionOnset out;
		const auto&    rows = s.T.rows;
		for (size_t id = 0; id < rows.size(); ++id) {
			if (!looked(rows[id])) continue;
			for (const auto& kv : rows[id].b->intrs) {
				const Interaction* I = kv.second.get();
				if (looked(rows[size_t(kv.first)]) && I->getId1() != long(id)) continue;
				out.keep(pairCollision(I, s));
			}
		}
		return out;
	}

	// body w's Reach in this update
	Reach reachOf(const Row& w, Real horizon)
	{
		const Real up   = 1 + 4 * MARGIN;
		const Real span = w.kind == Kind::SPHERE ? w.r : w.kind == Kind::BOX || w.kind == Kind::FACET ? reach(w) : NaN;
		Reach      r;
		r.c    = w.pos;
		r.ball = (span + 2 * w.s * horizon) * up;
		if (w.kind == Kind::FACET) {
			// the plane of its vertices (not Facet.normal, which only postLoad updates); none for a degenerate one
			const auto&    v    = static_cast<const Facet*>(w.shape)->vertices;
			const Vector3r a    = (v[1] - v[0]).cross(v[2] - v[0]);
			const Real     area = a.norm();
			if (area > 0) {
				r.n     = w.b->state->ori * (a / area);
				r.plane = (a / area).dot(v[0]); // (a rotation keeps it)
				r.sweep = 2 * w.s * horizon * up + 4 * MARGIN * span;
			}
		}
		return r;
	}

	// Whether no gap of two bodies can pass pairsOfContainer's test: their balls apart (a box or a facet lies in the
	// ball of its reach, a box's inside too: minus the depth below its nearest face is at least the centre's
	// distance less the reach), or one's ball beyond the other's facet plane (a facet's nearest point is no nearer
	// than its plane). Only a finite sum is compared: a square that overflows proves nothing.
	bool apart(const Reach& r1, const Reach& r2)
	{
		const Real sum2 = (r1.ball + r2.ball) * (r1.ball + r2.ball);
		if (sum2 < INF && (r1.c - r2.c).squaredNorm() >= sum2) return true;
		auto beyond = [](const Reach& f, const Reach& o) { return std::abs(f.n.dot(o.c - f.c) - f.plane) >= o.ball + f.sweep; };
		return (std::isfinite(r1.plane) && beyond(r1, r2)) || (std::isfinite(r2.plane) && beyond(r2, r1));
	}

	// Many: every entry, but the interactions themselves (scattered in memory, most of the cost) are read only for
	// the pairs that pass the flags and, unless periodic, the gap test on the table's copies (an upper bound of
	// pairCollision's: its ids may have been swapped since, which changes the rounding of the gap only).
	CollisionOnset pairsOfContainer(const Scan& s, OnsetCache& cache, InteractionContainer& C)
	{
		auto&        entries = cache.pairs;
		const size_t n       = C.size();
		entries.resize(n);
		// cand and fast of every body in a byte: the first test of every entry reads only these (L1-sized)
		const auto&                 rows = s.T.rows;
		std::vector<unsigned char>& flag = s.T.flag;
		std::vector<Reach>&         reaches = s.T.reaches;
		// the table's copies give a pair's gap only without periodic images: the screen and the gap test below
		const bool aperiodic = !s.scene->isPeriodic;
		flag.resize(rows.size());
		reaches.resize(rows.size());
		const int rowTeam = teamFor(rows.size());
#pragma omp parallel for schedule(static) num_threads(rowTeam) if (rowTeam > 1)
		for (size_t id = 0; id < rows.size(); ++id) {
			flag[id] = (rows[id].cand ? 1 : 0) | (rows[id].fast ? 2 : 0) | (rows[id].lcand ? 4 : 0);
			if (flag[id] && aperiodic) reaches[id] = reachOf(rows[id], s.horizon);
		}
		// the screen on the threads, each marking the entries that pass it; the pairs themselves evaluated in the
		// entries' order (their collision steps' memos are not shared)
		auto& passed = s.T.passed;
		passed.assign(n, 0);
		const int team = teamFor(n);
#pragma omp parallel for schedule(static) num_threads(team) if (team > 1)
		for (size_t k = 0; k < n; ++k) {
			auto& e = entries[k];
			if (e.first.get() != C[k].get()) e = { C[k], { C[k]->getId1(), C[k]->getId2() } };
			const Body::id_t i1 = e.second[0], i2 = e.second[1];
			const unsigned   f1 = flag[size_t(i1)], f2 = flag[size_t(i2)];
			if ((!(f1 & f2 & 1) || !((f1 | f2) & 2)) && !(f1 & f2 & 4)) continue;
			if (aperiodic && apart(reaches[size_t(i1)], reaches[size_t(i2)])) continue;
			Approach a;
			if (aperiodic
			    && !(approachOf(rows[size_t(i1)], rows[size_t(i2)], Vector3r::Zero(), Vector3r::Zero(), a)
			         && nsd::mayCollideWithin(a.gap - 1e-9 * (rows[size_t(i1)].r + rows[size_t(i2)].r), a.u * (1 + MARGIN), s.horizon)))
				continue;
			passed[k] = 1;
		}
		CollisionOnset       out;
		const unsigned char *p = passed.data(), *end = p + n;
		for (const void* q; p < end && (q = std::memchr(p, 1, size_t(end - p)));) { // (the few marks found a word at a time)
			const unsigned char* at = static_cast<const unsigned char*>(q);
			out.keep(pairCollision(entries[size_t(at - passed.data())].first.get(), s));
			p = at + 1;
		}
		return out;
	}
}

void CollisionOnset::keep(const CollisionOnset& o)
{
	pairs += o.pairs;
	if (o.dt < dt || (o.dt == dt && (o.id1 < id1 || (o.id1 == id1 && o.id2 < id2)))) {
		const int counted = pairs;
		*this             = o;
		pairs             = counted;
	}
}

CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, OnsetCache& cache, const OnsetQuery& q, SubdomainDistribution* dist)
{
	if (!(steps.on() && q.dtCandidate > 0 && std::isfinite(q.dtCandidate)) || !(steps.hertzian || steps.linear)) return {};
	if (!cache.table) cache.table = std::make_shared<OnsetTable>();
	OnsetTable& T = *cache.table;
	if (steps.all) steps.newScan();
	Extremes x = readBodies(T, scene, q.horizon, dist, q.driven, steps.all);
	if (dist) x = globalExtremes(x, *dist);
	resolveLaws(T, scene->bodies->body, steps.laws);
	const bool all = q.reference || shearedCell(scene); // everything scanned
	if (!all && !(x.mMin < INF && x.rMax > 0 && x.s1 > 0)) return {};
	const Real nUp = steps.hertzian ? steps.upper(scene, x.s1 + x.s2) : 0;
	const bool hertz = steps.hertzian && (all || hertzMayBind(x, nUp, q.dtCandidate));
	// linear pairs: each body's bound against its worst partners (cached while they and the body are the same)
	const size_t nLinear = steps.linear ? linearBounds(T, x, steps, q.dtCandidate, all) : 0;
	if (!hertz && nLinear == 0) return {}; // no collision can bind: nothing scanned
	size_t nLooked = hertz ? markHertzCandidates(T, x, steps, q.dtCandidate, nUp, all) : 0;
	if (steps.linear) nLooked = size_t(std::count_if(T.rows.begin(), T.rows.end(), looked));
	const Scan     s { scene, T, steps, x, dist, q.horizon, all, hertz };
	CollisionOnset out = unseenCollisions(s);
	auto&          C   = const_cast<InteractionContainer&>(*scene->interactions); // only read: its size() is not const
	if (all) {
		for (const auto& I : C)
			out.keep(pairCollision(I.get(), s));
	} else if (200 * nLooked < C.size())
		out.keep(pairsOfLookedBodies(s));
	else
		out.keep(pairsOfContainer(s, cache, C));
	return out;
}

} // namespace yade
