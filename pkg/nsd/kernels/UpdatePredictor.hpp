// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Whether DepthTimeStepper's next update will be a full estimate, free of YADE: its ContactCollector reads the
// contacts in the loop before an update only if one is predicted. A full estimate needs every contact read;
// a collection for an update that then is checked is wasted (a third of a step, docs/cost.md), and a full estimate without one scans the interactions instead (the same reading a step later, slower
// in time: cold and serial per contact). docs/cost.md, "Which updates the loop reads the contacts for". (DepthTimeStepper::armCollector
// also collects where a full estimate is certain: an estimate that cannot be checked, a refresh due.)
//  - After a full estimate: the kind of update that followed the last full estimate of the same collision state
//    (whether a collision set its step) - a pour has full estimates only, a bed at rest one or two checks after
//    each, a rattler's collision holds the step and the checks pass while it lasts.
//  - After a checked update: a full estimate if the check's margin (the factor by which the bound's step may
//    still fall before the check fails) would be used up by another fall like its last one: the bound falls
//    step by step as the contacts drift from the estimate's.
#pragma once
#include <array>
#include <cstddef>

namespace nsd {

class UpdatePredictor {
	std::array<bool, 2> fullAfterFull { true, true }; // per collision state of a full estimate: a full one followed it
	bool                seen = false, lastFull = true, lastCollision = false;
	double              margin = 0, fall = 0; // of the last update; fall: margin of the one before minus it

public:
	// an update was made: a full estimate or a checked one, its step set by a collision or not, with the check's
	// margin (safety x bound x (1 + checkTolerance) / the step a full estimate would take, minus 1; a full
	// estimate's own: checkTolerance)
	void observe(bool full, bool collision, double margin_)
	{
		if (seen && lastFull) fullAfterFull[std::size_t(lastCollision)] = full;
		fall          = full ? 0 : margin - margin_;
		margin        = margin_;
		lastFull      = full;
		lastCollision = collision;
		seen          = true;
	}
	// the next update is predicted to be a full estimate (also before any update)
	bool fullNext() const
	{
		if (!seen) return true;
		if (lastFull) return fullAfterFull[std::size_t(lastCollision)];
		return !(margin - fall > 0); // (a margin that grew, as a collision's step fell: checked again)
	}
};

} // namespace nsd
