// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Collisions about to start, for DepthTimeStepper's collision criterion: a collision
// must not start at a coarse step, because its onset overlap, anywhere in (0, u dt], is a first-order error
// of the realised restitution (energy creation when dt is a good part of the collision time).
//
// Two sources, read from the current positions and velocities (the stepper runs before the collider and the
// loop, so the contacts the collector read are one step old):
//   pair   - the collider's potential (not real) interactions of a sphere with a sphere, an axis-aligned wall, a
//            box or a facet whose gap closes fast enough to start a contact before the next update
//            (nsd::mayCollideWithin; a growing radius closes it too), with t_c of that pair (Hertz coefficient
//            from the materials, as the Ip2 functors compute it);
//   unseen - a sphere (or a moving wall, box, facet) whose bound (Aabb enlarged by the collider's sweep length) stops covering its motion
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
#include "CollisionSteps.hpp"
#include <core/Scene.hpp>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace yade {

class SubdomainDistribution;

struct CollisionOnset {
	Real        dt = std::numeric_limits<Real>::infinity(); // smallest t_c/n found (inf: none)
	Real        v  = NaN;                                   // the approach speed that set it
	Real        n  = NaN;                                   // its steps per collision time
	Real        e  = NaN;                                   // the restitution n was chosen for (NaN: tolerance off)
	long        id1 = -1, id2 = -1;                         // its pair (id2 = -1 for an unseen partner)
	std::string source;                                     // "pair" or "unseen"
	int         pairs = 0;                                  // pairs and spheres that entered the criterion
	// this one, or o if it is shorter (equal: the smaller pair, so the answer does not depend on the order)
	void keep(const CollisionOnset& o);
};

// What collisionOnset keeps between updates: its table of the bodies (CollisionOnset.cpp), and its copy of the
// interaction container's entries and their ids, brought up to date by pointer comparison (held: an entry's
// address is not reused while it is compared)
struct OnsetCache {
	std::shared_ptr<struct OnsetTable>                                         table;
	std::vector<std::pair<shared_ptr<Interaction>, std::array<Body::id_t, 2>>> pairs;
};

// The question: the step the other criteria give (dtCandidate), the simulated time until the next update
// (horizon); reference: without the skips, every sphere and potential pair evaluated (tests); driven: a body's speed
// is at least the one an engine gives it.
struct OnsetQuery {
	Real                     dtCandidate, horizon;
	bool                     reference = false;
	const std::vector<Real>* driven    = nullptr; // speeds engines give bodies (SceneEngines::drivenSpeeds; null: none)
};

// dist (a scene split over MPI processes, else null): the scene-wide bounds over all processes' own bodies,
// and only this process's own bodies and their pairs scanned (the stepper takes the smallest over them).
CollisionOnset collisionOnset(const Scene* scene, CollisionSteps& steps, OnsetCache& cache, const OnsetQuery& q, SubdomainDistribution* dist = nullptr);

} // namespace yade
