// Collisions about to start, for DepthTimeStepper's collision criterion (issue 9 item 2b): a collision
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
// stiffest material, largest radius, the two largest speeds) is checked against the candidate step first.
#pragma once
#include <core/Scene.hpp>
#include <map>
#include <string>

namespace yade {

struct CollisionOnset {
	Real        dt = std::numeric_limits<Real>::infinity(); // smallest t_c/nCollision found (inf: none)
	Real        v  = NaN;                                   // the approach speed that set it
	long        id1 = -1, id2 = -1;                         // its pair (id2 = -1 for an unseen partner)
	std::string source;                                     // "pair" or "unseen"
	int         pairs = 0;                                  // pairs and spheres that entered the criterion
};

// dtCandidate: the step the other criteria give; horizon: the simulated time until the next update.
CollisionOnset collisionOnset(const Scene* scene, Real nCollision, Real dtCandidate, Real horizon);

// Collisions in progress: a contact found in an impact phase keeps its collision's step t_c(v)/nCollision
// while it stays a real contact, for at most HOLD x t_c from then (the collision's duration with a margin;
// a contact that comes to rest on a bed is released after that and judged by the other criteria again).
class CollisionHold {
	struct Entry {
		Real tc, v, since;
	};
	std::map<std::pair<long, long>, Entry> held;

public:
	static constexpr Real HOLD = 1.25;
	void                  add(long id1, long id2, Real tc, Real v, Real now);
	// the shortest held collision still in progress (drops the finished ones)
	CollisionOnset current(const Scene* scene, Real nCollision);
	void           clear() { held.clear(); }
};

} // namespace yade
