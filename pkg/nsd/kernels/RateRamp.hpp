// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// A rate that an engine integrates explicitly toward a clamp (PeriTriaxController with dynCell: the cell's
// strain rate r += a dt, then the strain with the new r), free of YADE (docs/physics.md §14).
#pragma once
#include <cmath>
#include <limits>

namespace nsd {

// A rate changed by a dt once per step and held over a whole step is off the ramp r(t) by a dt/2 on average (the
// step's mean against its one end: YADE moves the cell at the start of the step after, so the strain lags), so the
// strain is off by a dt^2/2 per step, R dt/2 over a ramp to the clamp R (ramp time T = R/|a|), whatever the ramp's
// shape; the strain the ramp itself makes is R T/2, so n steps per ramp time keep that error at 1/n of it. Held at
// its clamp by a (|r| >= R, a pushing on), or with no acceleration, the rate is constant: no ramp error, no limit
// (infinity; also for an infinite clamp, whose ramp never ends).
inline double rampStep(double rate, double accel, double clamp, double n)
{
	if (!(n > 0) || !std::isfinite(n) || !(clamp > 0) || !std::isfinite(clamp) || !(std::abs(accel) > 0) || !std::isfinite(accel)) return std::numeric_limits<double>::infinity();
	if (std::abs(rate) >= clamp && rate * accel > 0) return std::numeric_limits<double>::infinity();
	return clamp / std::abs(accel) / n;
}

} // namespace nsd
