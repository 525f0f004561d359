// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// DepthTimeStepper's automatic interval, free of YADE: how many steps until the next update, from how fast the
// limit fell between the last two updates. The window doubles while the limit falls by less than FALL over it
// (extrapolated at its last rate) and the step is not held by the growth cap (a start-up: the limit of contacts
// no load has built up yet is no limit), is cut to what keeps the extrapolated fall within FALL (or half a
// collision's headroom below the limit, slack) otherwise, is never longer than the update looked ahead over, and starts
// again at one step when the step taken over the last window was above the limit found at its end (or it fell by
// more than the window may extrapolate). The step of
// the window is lowered by the fall predicted over it, so that it stays within safety of the extrapolated limit.
// Between updates nothing is read: what changes faster than its last rate is seen at the next update only (the
// collision criterion looks ahead over the window for the pairs about to collide). docs/physics.md §12.
#pragma once
#include <algorithm>
#include <cmath>

namespace nsd {

struct UpdateHorizon {
	static constexpr double FALL = 0.05; // largest fall of the limit extrapolated over a window
	long                    steps = 1;   // the window: steps until the next update at the latest
	double                  rate  = 0;   // relative fall of the limit per step, as last measured (>= 0)

	// one step, no rate: nothing measured yet, or bodies changed
	void restart()
	{
		steps = 1;
		rate  = 0;
	}
	// the window to look ahead over at this update (the collision criterion), the longest plan() may give after
	// it: twice the current one, or the current one while the step is held by the growth cap (it does not grow then)
	long candidate(long longest, bool capped) const { return std::min(capped ? steps : 2 * steps, std::max(1L, longest)); }
	// After an update at iteration it that found the limit lim (finite, > 0), to be compared with the limit ref
	// found at iteration refIter (the last estimate's of the same kind: a bound with a bound, an iterated limit with
	// an iterated one), taking the step dt before it: the next window, at most longest
	// steps. The rate remembers half the last one (a single calm measurement does not forget a fall under way).
	// A restart (no reference, bodies changed): one step.
	// the factor the step of a window of n steps is lowered by: the fall predicted over it
	double cut(long n) const { return 1 - std::min(FALL, rate * double(n)); }
	// longest: the window the update looked ahead over (candidate).
	// undamped, undampedRef: the undamped limits of the same two estimates (NaN if not known): a damped limit falls
	// slowly while the damping ratio falls with a stiffening, then as fast as the undamped one - the larger of the
	// two rates is taken.
	// slack: the fall of the limit the step taken now can absorb, 1 - dt / (safety lim) (a collision that holds the
	// step below the limit): a window may extrapolate a fall up to half of it instead of FALL.
	void plan(long it, double lim, double ref, long refIter, double dtBefore, long longest, bool restart, bool capped = false,
	          double undamped = NAN, double undampedRef = NAN, double slack = 0)
	{
		longest = std::max(1L, longest);
		if (restart || !(ref > 0) || it <= refIter || !(lim > 0)) return this->restart();
		const double fall  = std::max(0., 1 - lim / ref);
		const double fallU = undamped > 0 && undampedRef > 0 ? std::max(0., 1 - undamped / undampedRef) : 0.;
		rate               = std::max(std::max(fall, fallU) / double(it - refIter), 0.5 * rate);
		// the last window outran its limit, or the limit fell by more than any window may: faster than its rate said
		// (half the headroom: a fall twice as fast as its rate said still stays below the step's limit)
		const double allowed = std::max(FALL, 0.5 * slack);
		if (dtBefore > lim || fall > allowed) steps = 1;
		else {
			// a step held by the growth cap is not at its limit yet: the limit it would meet is not known
			if (!capped) steps = 2 * steps; // (at most longest: below)
			if (rate > 0) steps = std::max(1L, std::min(steps, long(allowed / rate)));
		}
		steps = std::min(steps, longest); // never longer than the update looked ahead over
	}
};

} // namespace nsd
