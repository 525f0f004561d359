// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// The degrees of freedom a body moves with, in one place for Ip2's calibration, the contact collector,
// the collision criterion and DepthTimeStepper: NewtonIntegrator integrates a clump only and moves its
// members with it (Clump::moveMembers), and a member's force f acts on the clump as f and
// (member pos - clump pos) x f (Clump::addForceTorqueFromMembers); every other body moves by itself.
#pragma once
#include <core/Body.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/Sphere.hpp>

namespace yade {

// A sphere: its contact points lie on the normals through its centre (ScGeom), so a normal force has no torque
// on it - whatever its position has done since the geometry was computed (a scan between two loops).
inline bool isSphere(const Body* b) { return b->shape && b->shape->getClassIndex() == Sphere::getClassIndexStatic(); }

// The body of an id held across steps, or null if it was erased since (O.bodies.erase, a DomainLimiter, a factory's
// outflow): ids kept from one step to the next must be looked up through this, never dereferenced directly.
inline Body* bodyAt(const Scene* scene, long id)
{
	return id >= 0 && id < long(scene->bodies->size()) ? (*scene->bodies)[Body::id_t(id)].get() : nullptr;
}

// The body whose State carries the dofs b moves with (its clump for a clump member).
inline const Body* dofBody(const Body* b, const Scene* scene) { return b->isClumpMember() ? (*scene->bodies)[b->clumpId].get() : b; }

// Whether NewtonIntegrator translates the dofs body d carries (d = dofBody(...)): dynamic, and not all three
// translations blocked; otherwise d is immovable along any normal, as a wall.
inline bool translates(const Body* d) { return d->isDynamic() && (d->state->blockedDOFs & State::DOF_XYZ) != State::DOF_XYZ; }

// Translational mass of the dofs b moves with as a collision partner (Ip2's m_r, collision times); 0: immovable.
inline Real dofMass(const Body* b, const Scene* scene)
{
	b = dofBody(b, scene);
	return translates(b) ? b->state->mass : 0;
}

// What a body adds to 1/m_t, the inverse tangential mass of a contact point (Ip2's shear dashpot, the law's energy
// of it): 1/m of the dofs it moves with if they translate, plus |a|^2/I if they turn (not all three rotations
// blocked), a their lever arm to the point and I their mean principal moment; 0 for an immovable body.
inline Real inverseShearMass(const Body* b, const Scene* scene, const Vector3r& point)
{
	const Body* d = dofBody(b, scene);
	if (!d->isDynamic()) return 0;
	const State* s = d->state.get();
	const Real   I = s->inertia.sum() / 3;
	Real         q = translates(d) ? 1 / s->mass : 0;
	if ((s->blockedDOFs & State::DOF_RXRYRZ) != State::DOF_RXRYRZ && I > 0) q += (point - s->pos).squaredNorm() / I;
	return q;
}

} // namespace yade
