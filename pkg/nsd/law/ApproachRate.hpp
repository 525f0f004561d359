// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// How fast a contact closes, in one place for the NSD law and the contact collector.
#pragma once
#include <core/State.hpp>

namespace yade {

// The rate at which a contact closes (> 0 approaching): the normal component (n from body 1 to body 2) of the
// velocity of body 1's point at the contact relative to body 2's. arm1, arm2: from each state's centre (body 2's
// periodic image) to the contact point; spins: whether the states' spins move that point along n (not for two
// spheres, whose arms lie on n); shiftVel: the velocity of body 2's image (a sheared periodic cell, else zero).
inline Real approachRate(
        const Vector3r& n, const State& s1, const Vector3r& arm1, const State& s2, const Vector3r& arm2, const Vector3r& shiftVel, bool spins)
{
	Vector3r dv = s1.vel - s2.vel;
	if (spins) dv += s1.angVel.cross(arm1) - s2.angVel.cross(arm2);
	dv -= shiftVel;
	return n.dot(dv);
}

} // namespace yade
