// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// DepthTimeStepper's automatic interval, free of YADE: how many steps until the next update, from how fast the
// limit fell between the last two updates. The window doubles while the limit falls by less than FALL over it
// (extrapolated at its last rate), is cut to what keeps the extrapolated fall within FALL otherwise, and starts
// again at one step when the step taken over the last window was above the limit found at its end. The step of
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
	double                  limit = NAN; // the limit of the last update, and its iteration
	long                    iter  = -1;

	// the window to look ahead over at this update (the collision criterion): the longest the plan can give
	long candidate(long longest) const { return std::min(2 * steps, std::max(1L, longest)); }
	// the factor the step of a window of n steps is lowered by: the fall predicted over it
	double cut(long n) const { return 1 - std::min(FALL, rate * double(n)); }
	// After an update at iteration it that found the limit lim (finite, > 0), taking the step dt before it: the
	// next window, at most longest steps. A restart (no earlier limit, bodies changed): one step.
	void plan(long it, double lim, double dtBefore, long longest, bool restart)
	{
		longest = std::max(1L, longest);
		if (restart || !(limit > 0) || it <= iter || !(lim > 0)) {
			steps = 1;
			rate  = 0;
		} else {
			rate = std::max(0., 1 - lim / limit) / double(it - iter);
			// the last window outran its limit, or fell by more than any window may: faster than its rate said
			if (dtBefore > lim || rate * double(it - iter) > FALL) steps = 1;
			else {
				steps = std::min(2 * steps, longest);
				if (rate > 0) steps = std::max(1L, std::min(steps, long(FALL / rate)));
			}
		}
		limit = lim;
		iter  = it;
	}
};

} // namespace nsd
