// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// A Hertz contact that is still being loaded, and a collision about to start, free of YADE
// (docs/physics.md §4). Used by ContactCollector (peak stiffness, impact phase) and DepthTimeStepper
// (collision onset).
//
// A contact at overlap d closing at speed u (relative normal velocity at the contact point, > 0 approaching)
// keeps loading until its kinetic energy m_r u^2/2 is stored as 2/5 Kn d^(5/2) (elastic estimate; a dashpot
// only lowers it): it reaches
//   d_max = (d^(5/2) + 5 m_r u^2 / (4 Kn))^(2/5),
// and the stiffness the step must be stable for is that of the peak, 1.5 Kn sqrt(d_max), not the current
// 1.5 Kn sqrt(d) (at a new contact d is tiny and that criterion is far above the collision's own limit).
// The same energy gives the contact's equivalent impact speed v = sqrt(u^2 + 4/5 Kn d^(5/2)/m_r), the speed
// of the elastic collision it is a moment of, hence its duration t_c(v) (eq. 9).
#pragma once
#include "NSDKernels.hpp"
#include <cmath>
#include <limits>

namespace nsd {

// Overlap of a Hertz contact of coefficient Kn from its tangent stiffness kt = 1.5 Kn sqrt(d) (the stored
// tangent stiffness is always available, ScGeom.penetrationDepth is NaN after O.load).
inline double overlapOfTangentStiffness(double kt, double Kn)
{
	const double s = kt / (1.5 * Kn);
	return s * s;
}

struct LoadingContact {
	double d;     // current overlap
	double dMax;  // overlap it will reach (d when opening)
	double share; // kinetic share m_r u^2/2 / (m_r u^2/2 + 2/5 Kn d^(5/2)) of the collision's energy
	double v;     // equivalent impact speed sqrt(u^2 + 4/5 Kn d^(5/2)/m_r)
	// ratio of the peak tangent stiffness to the current one, sqrt(d_max/d) (>= 1): k ~ sqrt(d) for the
	// normal and the Mindlin shear spring alike
	double stiffening() const { return d > 0 ? std::sqrt(dMax / d) : 1.; }
};

// kt: current tangent stiffness, Kn: Hertz coefficient, mr: effective mass (finite, > 0), u: approach speed
// at the contact point (> 0 closing). Opening (u <= 0) or standing contacts are returned as they are.
inline LoadingContact loadingContact(double kt, double Kn, double mr, double u)
{
	const double d   = overlapOfTangentStiffness(kt, Kn);
	const double d52 = d * d * std::sqrt(d);
	const double kin = 1.25 * mr * u * u / Kn; // m_r u^2/2 over 2/5 Kn: the overlap^(5/2) it adds
	LoadingContact c { d, d, kin > 0 ? kin / (d52 + kin) : 0., std::sqrt(u * u + 0.8 * Kn * d52 / mr) };
	if (u > 0) c.dMax = std::pow(d52 + kin, 0.4);
	return c;
}

// A real contact is in an impact phase while most of the collision's energy is kinetic: share > 1/2, i.e.
// most of d_max^(5/2) still to be loaded while closing (the first ~55 % of an elastic loading), and the
// matching part of the rebound while opening (the end of a contact falls on a step boundary as its start
// does: a first-order error the collision step must resolve as well). A contact of a settled bed carries a
// static load at a speed that is nearly zero: its share is ~0, it is never in an impact phase.
inline bool inImpactPhase(const LoadingContact& c) { return c.share > 0.5; }

// A contact in the impact phase of a collision: its collision time t_c at the equivalent impact speed v, and
// the bodies that carry its dofs; tc = +inf when the contact is not in an impact phase.
struct ContactImpact {
	double tc = std::numeric_limits<double>::infinity(), v = 0;
	long   id1 = -1, id2 = -1;
	bool   found() const { return tc < std::numeric_limits<double>::infinity(); }
};

// The impact of a loading contact c of Hertz coefficient Kn and effective mass mr (none if not in the phase).
inline ContactImpact impactOf(const LoadingContact& c, double Kn, double mr, long id1, long id2)
{
	ContactImpact i;
	if (!inImpactPhase(c)) return i;
	i.tc  = hertzCollisionTime(Kn, mr, c.v);
	i.v   = c.v;
	i.id1 = id1;
	i.id2 = id2;
	return i;
}

// A pair of bodies not yet in contact, at gap g (< 0: already overlapping but not yet a real contact)
// closing at speed u > 0, may start a collision before the step chosen now is next revised, which is after
// `horizon` = (update interval) x (candidate step) of simulated time, if g < 2 u horizon. Why 2: a contact
// that starts inside the horizon must start at the collision step, not at the coarse one, and the approach
// may speed up before it (gravity, neighbours, the step's own growth by maxGrowth at the next update);
// a pair farther than twice what it closes in the horizon cannot touch before the next update, which looks
// at it again. A pair moving apart (u <= 0) never counts.
inline bool mayCollideWithin(double g, double u, double horizon) { return u > 0 && g < 2. * u * horizon; }

} // namespace nsd
