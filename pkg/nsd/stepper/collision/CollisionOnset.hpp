// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Collisions about to start, for DepthTimeStepper's collision criterion: a collision
// must not start at a coarse step, because its onset overlap, anywhere in (0, u dt], is a first-order error
// of the realised restitution (energy creation when dt is a good part of the collision time).
//
// Two sources, read from the current positions and velocities (the stepper runs before the collider and the
// loop, so the contacts the collector read are one step old):
//   pair   - the collider's potential (not real) interactions of spheres and axis-aligned walls whose gap
//            closes fast enough to start a contact before the next update (nsd::mayCollideWithin), with t_c
//            of that pair (Hertz coefficient from the materials, as the Ip2 functors compute it);
//   unseen - a sphere whose bound (Aabb enlarged by the collider's sweep length) stops covering its motion
//            within that horizon: the collider will create its new potential pairs only in the step it runs,
//            which may be the last step before they touch, after this update. Its partner is not known: the
//            worst one is taken (the fastest other body approaching head on, the lightest dynamic mass and
//            the stiffest material of the scene, the sphere's own radius as for a wall).
// Nothing is scanned unless some collision could bind: a lower bound of every pair's t_c (lightest mass,
// stiffest material, largest radius, the two largest speeds) is checked against the candidate step first,
// then each body's own bound (its mass, modulus, radius and speed against the worst partner's): only the
// pairs of bodies that could bind are evaluated (collisionOnset, CollisionOnset.cpp).
// A pair whose law is linear (FrictPhys, ViscElPhys: PairLaws) gets the contact its Ip2 functor will compute
// from the two materials, stiff from the first touch: its step is safety x that contact's leapfrog limit on the
// pair's effective mass, whatever the speed (a stability limit, not an accuracy one: nCollision and the tolerance
// do not apply; t_c = pi sqrt(m_r/k)). Its skip bound is each body's limit against the worst partner of each
// material of the scene (docs/physics.md §13).
#pragma once
#include "CollisionErrorModel.hpp"
#include "LinearPairs.hpp"
#include <core/Scene.hpp>
#include <array>
#include <map>
#include <memory>
#include <vector>
#include <string>

namespace yade {

class Material;
class IPhysFunctor;
class NewtonIntegrator;
class GravityEngine;
class InteractionLoop;
class Ip2_FrictMat_FrictMat_NSDPhys;
class Ip2_FrictMat_FrictMat_MindlinPhys;

// What the collision criterion reads of the scene's engines - gravity (NewtonIntegrator, GravityEngine), the
// Ip2 functor, whether the contacts are Hertzian - looked up again only when the engine list changes (the
// engines, their dead flags, the physics functors of each InteractionLoop): the dynamic_casts and class
// names of a lookup at every update were a good part of a checked update's cost on a settled bed
// (docs/accuracy.md). Gravity itself is read at every call (it may be changed between steps).
class SceneEngines {
	std::vector<const void*>             signature, scratch;
	size_t                               engineEntries = 0; // the signature's part of the engines
	// the engines and physics functors the signature and pointers below were read from, held: an address is
	// not reused while it is compared (nor read through after the user dropped the engine)
	std::vector<shared_ptr<Engine>>       heldEngines;
	std::vector<shared_ptr<IPhysFunctor>> heldFunctors;
	std::vector<const InteractionLoop*>  loops;
	std::vector<const NewtonIntegrator*> newtons;
	std::vector<const GravityEngine*>    gravities;
	void                                 rescan(const Scene* scene);

public:
	// the first Ip2_FrictMat_FrictMat_NSDPhys or _MindlinPhys of a live loop (at most one of them set)
	const Ip2_FrictMat_FrictMat_NSDPhys*     nsdIp2     = nullptr;
	const Ip2_FrictMat_FrictMat_MindlinPhys* mindlinIp2 = nullptr;
	bool                hertzian = false;   // a live loop has an NSD or Hertz-Mindlin physics functor
	bool                linear   = false;   // ... or Ip2_FrictMat_FrictMat_FrictPhys, Ip2_ViscElMat_ViscElMat_ViscElPhys
	std::string         unread;             // the live loops' other physics functors, whose pairs are not predicted
	const InteractionLoop* firstLoop = nullptr; // the first live loop (its dispatcher gives each pair's law)
	long                generation = 0;     // counts the rescans
	void                update(const Scene* scene);
	Vector3r            gravity() const; // the sum of the live engines' gravity
};

// Steps per collision time a collision needs: nCollision, or more where collisionTolerance asks for them,
// n(tolerance, e, xi) of the error model (CollisionErrorModel.hpp) from the pair's own restitution e at its
// speed and damping exponent xi - a contact's from its physics (NSDPhys: eta_n, xi; MindlinPhys: betan or
// beta), a pair not in contact yet from the scene's Ip2 functor and the two materials. The larger wins.
// Under gravity, a collision slower than a fall over its static overlap under its own weight, v^2 < 2 g d_w
// with d_w = (m_r g/Kn)^(2/3), is a load fluctuation of a bed, not a binary collision: its restitution
// does not matter (its energy is below m_r g d_w) and it keeps nCollision (a settled bed is unaffected).
class CollisionSteps {
	// the scene's Ip2_FrictMat_FrictMat_NSDPhys or _MindlinPhys (null without a tolerance)
	const Ip2_FrictMat_FrictMat_NSDPhys*     nsdIp2     = nullptr;
	const Ip2_FrictMat_FrictMat_MindlinPhys* mindlinIp2 = nullptr;
	nsd::RestitutionMemo memo;          // kept between updates: e per bin of dimensionless damping
	Real                 gravity = 0;    // |g| of the scene
	// the error model's n per (tolerance asked, e, xi), kept between updates: the same few values recur
	// (e is binned or a material's en), and each evaluation interpolates four table nodes through logs
	std::vector<std::array<Real, 4>> nMemo;
	Real                             fromModel(Real e, Real xi);
	bool                             loadFluctuation(Real Kn, Real mr, Real v) const;

public:
	SceneEngines engines; // the scene's engines as configure last saw them
	// collisionOnset's table of the bodies, kept between updates (CollisionOnset.cpp)
	std::shared_ptr<struct OnsetTable> table;
	Real nCollision = 0, tolerance = 0;
	Real safety = 1;     // the stepper's: a linear pair's step is safety x its stability limit
	PairLaws laws;       // each pair's law and a linear pair's contact (LinearPairs.hpp)
	long     lawsOf = -1; // the engines' generation laws were reset for
	// Whether another collision may change the step while one lasts (more than one pair of bodies can
	// touch): then the model is asked for SHARE x tolerance. Even with StepChange (no first-order kick), a
	// collision that starts at its own step and ends at a finer one loses the partial cancellation of its
	// onset and end errors (docs/accuracy.md gives by how much).
	bool                  reserve = false;
	static constexpr Real SHARE   = 0.6;
	bool reference = false; // collisionOnset without its skips: every sphere and potential pair (tests)
	// collisionOnset's copy of the interaction container's entries and their ids, kept between updates and
	// brought up to date by pointer comparison (held: an entry's address is not reused while it is compared)
	std::vector<std::pair<shared_ptr<Interaction>, std::array<Body::id_t, 2>>> pairs;
	Real e = NaN; // restitution the last evaluation used (NaN: tolerance off)
	// gravity (|g|) is read from the engines only with a tolerance (the load-fluctuation floor needs it)
	void configure(const Scene* scene, Real nCollision_, Real tolerance_, Real safety_);
	bool on() const { return nCollision > 0 || tolerance > 0; }
	// a real contact (physics of I) of effective mass mr at equivalent impact speed v
	Real ofContact(const Interaction* I, Real mr, Real v);
	// a pair of these materials (Hertz coefficient Kn, effective mass mr) approaching at v (no physics yet)
	Real ofPair(const Material* m1, const Material* m2, Real Kn, Real mr, Real v);
	// an upper bound of ofPair over the scene's materials at speeds up to vMax (inf: none known)
	Real upper(const Scene* scene, Real vMax);
	// v^2 below which a collision of Hertz coefficient Kn and effective mass mr is a load fluctuation
	// (ofPair: nCollision whatever the tolerance; 0 when that does not apply: no tolerance, no gravity)
	Real fluctuationSpeed2(Real Kn, Real mr) const;
};

struct CollisionOnset {
	Real        dt = std::numeric_limits<Real>::infinity(); // smallest t_c/n found (inf: none)
	Real        v  = NaN;                                   // the approach speed that set it
	Real        n  = NaN;                                   // its steps per collision time
	Real        e  = NaN;                                   // the restitution n was chosen for (NaN: tolerance off)
	long        id1 = -1, id2 = -1;                         // its pair (id2 = -1 for an unseen partner)
	std::string source;                                     // "pair" or "unseen"
	int         pairs = 0;                                  // pairs and spheres that entered the criterion
};

// dtCandidate: the step the other criteria give; horizon: the simulated time until the next update.
// dist (a scene split over MPI processes, else null): the scene-wide bounds over all processes' own bodies,
// and only this process's own bodies and their pairs scanned (the stepper takes the smallest over them).
class SubdomainDistribution;
CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, Real dtCandidate, Real horizon, SubdomainDistribution* dist = nullptr);

// Collisions in progress: a contact found in an impact phase keeps its collision's step t_c(v)/n
// while it stays a real contact, for at most HOLD x t_c from then (the collision's duration with a margin;
// a contact that comes to rest on a bed is released after that and judged by the other criteria again).
// A collision whose step t_c/n the other criteria already give is kept too, not binding (binds false): its
// bodies are still kicked by a change of the step (StepChange).
class CollisionHold {
	struct Entry {
		Real tc, v, n, e, since;
		bool binds;
	};
	std::map<std::pair<long, long>, Entry> held;

public:
	static constexpr Real HOLD = 1.25;
	void                  add(long id1, long id2, Real tc, Real v, Real n, Real e, Real now, bool binds = true);
	// the shortest binding collision step still in progress (drops the finished ones)
	CollisionOnset current(const Scene* scene);
	void           clear() { held.clear(); }
	// the dynamic bodies of the collisions held, binding or not (for StepChange)
	std::vector<long> bodies(const Scene* scene) const;
};

} // namespace yade
