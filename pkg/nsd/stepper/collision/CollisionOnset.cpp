// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "CollisionOnset.hpp"
#include "ContactCollector.hpp"
#include "SubdomainDistribution.hpp"
#include "Ip2_FrictMat_FrictMat_NSDPhys.hpp"
#include "LoadingContact.hpp"
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <algorithm>
#include <boost/weak_ptr.hpp>
#include <core/Cell.hpp>
#include <core/InteractionLoop.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/common/GravityEngines.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <pkg/dem/HertzMindlin.hpp>
#include <pkg/dem/ViscoelasticPM.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/common/Wall.hpp>
#include <typeinfo>
#include <vector>

namespace yade {

namespace {
	const Real INF = std::numeric_limits<Real>::infinity();

	// E/(1-nu^2), the modulus one side contributes to Y_r
	Real planeModulus(const ElastMat* m) { return m->young / (1 - m->poisson * m->poisson); }
}

void SceneEngines::update(const Scene* scene)
{
	// the signature: every engine and its dead flag, then the physics functors of the loops found last time
	// (the same engine pointers: the same loops)
	scratch.clear();
	for (const auto& e : scene->engines) {
		scratch.push_back(e.get());
		scratch.push_back(e->dead ? &scratch : nullptr);
	}
	const bool sameEngines = scratch.size() == engineEntries && std::equal(scratch.begin(), scratch.end(), signature.begin());
	if (sameEngines)
		for (const InteractionLoop* loop : loops) {
			scratch.push_back(nullptr); // separator: a functor moved between loops changes the signature
			for (const auto& f : loop->physDispatcher->functors)
				scratch.push_back(f.get());
		}
	if (sameEngines && scratch == signature) return;
	rescan(scene);
}

void SceneEngines::rescan(const Scene* scene)
{
	loops.clear();
	newtons.clear();
	gravities.clear();
	nsdIp2     = nullptr;
	mindlinIp2 = nullptr;
	hertzian   = false;
	linear     = false;
	unread.clear();
	firstLoop = nullptr;
	++generation;
	signature.clear();
	heldEngines = scene->engines;
	heldFunctors.clear();
	for (const auto& e : scene->engines) {
		signature.push_back(e.get());
		signature.push_back(e->dead ? &scratch : nullptr);
		if (const auto* loop = dynamic_cast<const InteractionLoop*>(e.get())) loops.push_back(loop);
		if (e->dead) continue;
		if (const auto* n = dynamic_cast<const NewtonIntegrator*>(e.get())) newtons.push_back(n);
		else if (const auto* g = dynamic_cast<const GravityEngine*>(e.get()))
			gravities.push_back(g);
	}
	engineEntries = signature.size();
	for (const InteractionLoop* loop : loops) {
		signature.push_back(nullptr);
		for (const auto& f : loop->physDispatcher->functors) {
			signature.push_back(f.get());
			heldFunctors.push_back(f);
			if (loop->dead) continue;
			if (!firstLoop) firstLoop = loop;
			const PairLaw law = lawOfFunctor(f.get());
			hertzian          = hertzian || law == PairLaw::HERTZ;
			linear            = linear || law == PairLaw::FRICT || law == PairLaw::VISCEL;
			if (law == PairLaw::UNREAD && unread.find(f->getClassName()) == std::string::npos)
				unread += (unread.empty() ? "" : ", ") + f->getClassName();
			if (nsdIp2 || mindlinIp2) continue;
			nsdIp2 = dynamic_cast<const Ip2_FrictMat_FrictMat_NSDPhys*>(f.get());
			if (!nsdIp2) mindlinIp2 = dynamic_cast<const Ip2_FrictMat_FrictMat_MindlinPhys*>(f.get());
		}
	}
}

Vector3r SceneEngines::gravity() const
{
	Vector3r g = Vector3r::Zero();
	for (const auto* n : newtons)
		g += n->gravity;
	for (const auto* e : gravities)
		g += e->gravity;
	return g;
}

void CollisionSteps::configure(const Scene* scene, Real nCollision_, Real tolerance_, Real safety_)
{
	nCollision = nCollision_;
	tolerance  = tolerance_;
	safety     = safety_;
	e          = NaN;
	engines.update(scene);
	if (lawsOf != engines.generation) {
		laws.reset(engines.firstLoop);
		lawsOf = engines.generation;
	}
	nsdIp2     = tolerance > 0 ? engines.nsdIp2 : nullptr;
	mindlinIp2 = tolerance > 0 ? engines.mindlinIp2 : nullptr;
	gravity = tolerance > 0 ? Real(engines.gravity().norm()) : 0;
}

Real CollisionSteps::fromModel(Real e_, Real xi)
{
	e              = e_;
	const Real tol = reserve ? SHARE * tolerance : tolerance;
	for (const auto& k : nMemo)
		if (k[0] == tol && k[1] == e_ && k[2] == xi) return math::max(nCollision, k[3]);
	if (nMemo.size() >= 64) nMemo.clear(); // a scene whose speeds spread e over many bins: start again
	const Real n = nsd::collisionStepsForTolerance(tol, e_, xi);
	nMemo.push_back({ tol, e_, xi, n });
	return math::max(nCollision, n);
}

Real CollisionSteps::fluctuationSpeed2(Real Kn, Real mr) const { return gravity > 0 ? 2 * gravity * std::cbrt(std::pow(mr * gravity / Kn, 2)) : 0; }

// v^2 < 2 g (m_r g/Kn)^(2/3), cubed: no root to take (it is asked for every contact in an impact phase)
bool CollisionSteps::loadFluctuation(Real Kn, Real mr, Real v) const
{
	if (!(gravity > 0)) return false;
	const Real h = v * v / (2 * gravity), w = mr * gravity / Kn;
	return h * h * h < w * w;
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
	if (const auto* f = nsdIp2) {
		const Real en = f->en ? (*f->en)(m1->id, m2->id) : 1;
		// the target holds at vRef; for xi != 1/4 the pair's damping at its own speed sets its e
		if (en >= 1 || f->xi == 0.25 || !(v > 0)) return fromModel(en, f->xi);
		const Real Pi = memo.damping(en, f->xi) * std::pow(v / f->vRef, (4 * f->xi - 1) / 5);
		return fromModel(memo.restitution(Pi, f->xi), f->xi);
	}
	if (const auto* f = mindlinIp2) {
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
	if (nsdIp2 && nsdIp2->xi < 0.25) return std::numeric_limits<Real>::infinity();
	Real n = nCollision;
	for (const auto& m1 : scene->materials)
		for (const auto& m2 : scene->materials)
			if (m1 && m2 && m1->id <= m2->id) n = math::max(n, ofPair(m1.get(), m2.get(), INF, 0, vMax)); // no floor: a bound
	return n;
}

namespace {
	enum class Kind : unsigned char { NONE, SPHERE, WALL };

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
		Real            r = 0, m = 0, s = 0, ep = 0; // sphere radius, dofMass, speed, planeModulus(mat)
		Real            mass = 0;                    // State.mass (what the Ip2 functors read)
		int             cls  = -1;                   // the material's class index (its pairs' laws: PairLaws)
		int             axis = 0;                    // a wall's
		Kind            kind = Kind::NONE;
		bool            dyn = false, covered = false; // isDynamic; a sphere's collider bound covers its motion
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

	// The scene's partners of a linear pair, by material (its values: YADE's utils give every body a material of
	// its own by default) and kind: the largest sphere of each (a linear pair's stiffness grows with the radius) or
	// its walls. A body's worst partner of a group is that radius with the lightest dynamic mass of the scene.
	struct PartnerGroup {
		std::array<Real, 9> key;
		size_t              row; // a body of the group (its material, class)
		bool                wall;
		Real                rMax;
	};
	const size_t MAX_GROUPS = 16; // beyond: no bound, every linear pair of the scene evaluated
	std::array<Real, 9> materialKey(const Row& w);
}

// collisionOnset's table of the bodies (CollisionSteps::table) and the extremes its partner terms were
// computed for (a new generation when they change)
struct OnsetTable {
	std::vector<Row>           rows;
	std::vector<unsigned char> flag;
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
		if (w.kind == Kind::WALL) Rr = x.rMax; // a wall's partner is a sphere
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
			const bool wall = w.kind == Kind::WALL;
			auto       g    = std::find_if(T.groups.begin(), T.groups.end(), [&](const PartnerGroup& p) { return p.wall == wall && p.key == key; });
			if (g == T.groups.end()) {
				if (T.groups.size() >= MAX_GROUPS) {
					overflow = true;
					continue;
				}
				T.groups.push_back({ key, id, wall, 0 });
				g = T.groups.end() - 1;
			}
			if (!wall) g->rMax = math::max(g->rMax, w.r);
		}
		const std::array<Real, 3> masses { x.mMin, x.mMin2, Real(x.lightest) };
		const bool                same = masses == T.linKey && T.groups.size() == T.lastGroups.size()
		        && std::equal(T.groups.begin(), T.groups.end(), T.lastGroups.begin(), [](const PartnerGroup& a, const PartnerGroup& b) {
			           return a.key == b.key && a.wall == b.wall && a.rMax == b.rMax && a.row == b.row;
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
					if (w.kind == Kind::WALL && g.wall) continue; // two walls
					PairSide self { w.material, w.r, w.mass, w.m }, other { p.material, g.rMax, mp < INF ? mp : 0, mp < INF ? mp : 0 };
					if (g.wall) other = { p.material, steps.laws.wallFactor * w.r, 0, 0 };
					if (w.kind == Kind::WALL) self.R = steps.laws.wallFactor * g.rMax;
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

CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, Real dtCandidate, Real horizon, SubdomainDistribution* dist)
{
	CollisionOnset out;
	bool       hertz = steps.engines.hertzian;
	const bool linear = steps.engines.linear;
	if (!(steps.on() && dtCandidate > 0 && std::isfinite(dtCandidate)) || !(hertz || linear)) return out;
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
	if (!steps.table) steps.table = std::make_shared<OnsetTable>();
	OnsetTable&       T = *steps.table;
	std::vector<Row>& rows = T.rows;
	const auto&       B    = scene->bodies->body;
	rows.resize(B.size());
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
		Row&        w = rows[k];
		w.cand = w.fast = w.lcand = false;
		if (!b || b->isClump() || size_t(b->id) != k) { // (a body's id is its index in the container)
			w = Row();
			continue;
		}
		if (!sameObject(w.b, w.heldBody, B[k]) || !sameObject(w.shape, w.heldShape, b->shape)
		    || !sameObject(w.material, w.heldMaterial, b->material)) {
			w.heldBody     = B[k];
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
			}
			if (!w.mat) w.kind = Kind::NONE;
			w.gen = -1;
		}
		if (w.kind == Kind::NONE) continue;
		if (w.kind == Kind::SPHERE) w.r = static_cast<const Sphere*>(w.shape)->radius;
		else
			w.axis = static_cast<const Wall*>(w.shape)->axis;
		w.ep  = planeModulus(w.mat);
		w.pos = b->state->pos;
		w.vel = b->state->vel;
		w.m   = dofMass(b, scene);
		w.mass = b->state->mass;
		w.s   = w.vel.norm();
		w.dyn = b->isDynamic();
		if (w.kind == Kind::SPHERE) {
			// whether the bound still covers the sphere's motion within the horizon (else its new pairs are unseen)
			const Bound* bd    = b->bound.get();
			const Real   moved = bd ? (w.pos - bd->refPos).norm() : NaN;
			w.covered          = bd && std::isfinite(moved) && moved + 2 * w.s * horizon < bd->sweepLength;
		}
		if (!mine(b)) continue;
		x.eMax  = math::max(x.eMax, w.ep);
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
	// the law of every pair of the classes seen, asked once per pair with bodies of those classes (alive: in B; a
	// class's body erased since, another one of it)
	auto exemplar = [&](std::pair<int, size_t>& c) {
		auto ok = [&](size_t k) { return k < B.size() && B[k] && B[k]->material && B[k]->material->getClassIndex() == c.first; };
		for (size_t k = 0; k < B.size() && !ok(c.second); ++k)
			if (ok(k)) c.second = k;
		return ok(c.second);
	};
	for (size_t i = 0; i < T.classes.size(); ++i)
		for (size_t j = i; j < T.classes.size(); ++j)
			if (!steps.laws.find(T.classes[i].first, T.classes[j].first) && exemplar(T.classes[i]) && exemplar(T.classes[j]))
				steps.laws.resolve(B[T.classes[i].second]->material, B[T.classes[j].second]->material);
	// a sheared periodic cell moves the images of bodies at rest: no speed bound holds, everything is scanned
	bool sheared = false;
	if (scene->isPeriodic)
		for (int a = 0; a < 3; ++a)
			sheared = sheared || scene->cell->intrShiftVel(Vector3i::Unit(a)) != Vector3r::Zero();
	const bool all = steps.reference || sheared;
	if (!all && !(x.mMin < INF && x.rMax > 0 && x.s1 > 0)) return out;
	const Real nUp = hertz ? steps.upper(scene, x.s1 + x.s2) : 0;
	if (!all && hertz) {
		// Y_r <= eMax/2, R_r <= rMax, m_r >= mMin/2, approach speed <= s1 + s2
		const Real tcLow = x.eMax > 0 ? nsd::hertzCollisionTime(nsd::hertzCoefficient(x.eMax / 2, x.rMax), x.mMin / 2, x.s1 + x.s2) : INF;
		if (!(tcLow / nUp < dtCandidate)) hertz = false; // no Hertz collision can bind
	}
	// linear pairs: each body's bound against its worst partners (cached while they and the body are the same)
	size_t nLinear = linear ? linearBounds(T, x, steps, dtCandidate, all) : 0;
	if (!hertz && nLinear == 0) return out; // no collision can bind: nothing scanned
	// Per-body skip bounds. A pair (i, j) binds only if t_c/n < dt, t_c = C (m_r/Kn)^(2/5) u^(-1/5): with the
	// worst partner's Kn and m_r (worstPartner) that needs an approach speed u > U(n) = C^5 (m_r/Kn)^2 / (n dt)^5,
	// n at most nUp, and nCollision below the speed Vf under which every pair of the body is a load
	// fluctuation (CollisionSteps: u^2 < 2 g (m_r g/Kn)^(2/3)). With U_i the smallest speed at which a pair of
	// body i can bind and u <= s_i + s_j: a binding pair has both bodies 'cand' (s + fastest partner > U), and
	// one of them 'fast' (s > U/2: s_i + s_j > max(U_i, U_j) >= (U_i + U_j)/2). Only the pairs of fast bodies
	// are looked at, and only the cand ones evaluated: the smallest t_c/n below dtCandidate and its pair
	// are exactly those of the full scan (steps.reference), whatever is found above it may differ.
	// The worst partner's terms depend on the body's radius, mass and modulus and on the extremes other than
	// the speeds (and gravity): computed again only when one of them changed (a settled bed: never).
	const std::array<Real, 9> key { x.mMin, x.mMin2, Real(x.lightest), x.eMax, x.rMax, x.rMax2, Real(x.largest), Real(x.walls), steps.fluctuationSpeed2(1, 1) };
	if (key != T.key) {
		T.key = key;
		++T.gen;
	}
	const Real C5    = std::pow(nsd::hertzCollisionTime(1, 1, 1), 5);
	auto       terms = [&](Row& w, long id) { // false: no partner
		if (w.gen != T.gen || w.keyR != w.r || w.keyM != w.m || w.keyE != w.ep) {
			w.gen     = T.gen;
			w.keyR    = w.r;
			w.keyM    = w.m;
			w.keyE    = w.ep;
			w.partner = worstPartner(w, id, x, w.Kn, w.mr);
			w.q       = C5 * (w.mr / w.Kn) * (w.mr / w.Kn);
			w.vf      = std::sqrt(steps.fluctuationSpeed2(w.Kn, w.mr)) * (1 - MARGIN);
		}
		return w.partner;
	};
	auto       den   = [&](Real n) { return n > 0 ? std::pow(n * dtCandidate, 5) : 0; }; // U(n) = q/den(n), 0: none
	const Real denUp = den(nUp), denC = den(steps.nCollision);
	size_t     nFast = 0;
	for (size_t id = 0; id < rows.size() && hertz; ++id) {
		Row& w = rows[id];
		if (w.kind == Kind::NONE) continue;
		if (all) {
			w.cand = w.fast = true;
			continue;
		}
		if (!terms(w, long(id))) continue;
		const Real Uup = denUp > 0 ? w.q / denUp : INF;
		Real       Ui  = Uup;
		if (nUp > steps.nCollision && Uup < w.vf) Ui = math::min(denC > 0 ? w.q / denC : INF, w.vf);
		Ui *= 1 - MARGIN;
		w.cand = worstSpeed(w, long(id), x) > Ui;
		w.fast = w.cand && 2 * w.s > Ui;
		nFast += w.fast;
	}
	// the bodies whose pairs are looked at: a fast one's (Hertz) or a linear candidate's
	auto looked = [&](const Row& w) { return w.fast || w.lcand; };
	if (linear) {
		nFast = 0;
		for (const Row& w : rows)
			nFast += looked(w);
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
		Row& w = rows[id];
		if (w.kind != Kind::SPHERE || !w.dyn || !mine(w.b) || !(w.s > 0) || w.covered) continue;
		if (w.lcand && std::isfinite(w.lin)) { // its worst linear partner's
			steps.e = NaN;
			keep(w.linTc, w.linTc / w.lin, worstSpeed(w, long(id), x), long(id), -1, "unseen");
		}
		if (!hertz || !w.cand) continue;
		if (!terms(w, long(id))) continue; // no other sphere nor wall: nothing to collide with
		const Real Kn = w.Kn, mr = w.mr, u = worstSpeed(w, long(id), x);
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
		if (I->isReal() || !(mine(w1.b) || mine(w2.b)) || !(w1.m > 0 || w2.m > 0)) return;
		const auto* law = steps.laws.find(w1.cls, w2.cls);
		if (!law) return;
		const bool isLinear = law->law == PairLaw::FRICT || law->law == PairLaw::VISCEL;
		if (isLinear ? !(all || (w1.lcand && w2.lcand)) : law->law != PairLaw::HERTZ || !hertz || !w1.cand || !w2.cand || !(w1.fast || w2.fast)) return;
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
		if (isLinear) {
			// each side with the radius its geometry functor gives it (a wall: its factor times the sphere's)
			const Real R1 = w1.kind == Kind::SPHERE ? w1.r : steps.laws.wallFactor * w2.r;
			const Real R2 = w2.kind == Kind::SPHERE ? w2.r : steps.laws.wallFactor * w1.r;
			Real       tc;
			const Real dt = PairLaws::step(*law, { w1.material, R1, w1.mass, w1.m }, { w2.material, R2, w2.mass, w2.m }, steps.safety, steps.nCollision, tc);
			steps.e       = NaN;
			if (std::isfinite(dt)) keep(tc, tc / dt, u, id1, id2, "pair");
			return;
		}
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
			if (!looked(rows[id])) continue;
			for (const auto& kv : rows[id].b->intrs) {
				const Interaction* I = kv.second.get();
				if (looked(rows[size_t(kv.first)]) && I->getId1() != long(id)) continue;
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
		std::vector<unsigned char>& flag = T.flag;
		flag.resize(rows.size());
		for (size_t id = 0; id < rows.size(); ++id)
			flag[id] = (rows[id].cand ? 1 : 0) | (rows[id].fast ? 2 : 0) | (rows[id].lcand ? 4 : 0);
		for (size_t k = 0; k < C.size(); ++k) {
			const Body::id_t i1 = cache[k].second[0], i2 = cache[k].second[1];
			const unsigned   f1 = flag[size_t(i1)], f2 = flag[size_t(i2)];
			if ((!(f1 & f2 & 1) || !((f1 | f2) & 2)) && !(f1 & f2 & 4)) continue;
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
			const Body* b = bodyAt(scene, id);
			if (b && b->isDynamic() && !b->isClumpMember()) ids.push_back(id);
		}
	std::sort(ids.begin(), ids.end());
	ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
	return ids;
}

} // namespace yade
