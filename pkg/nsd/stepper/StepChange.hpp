// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// The correction DepthTimeStepper gives the collisions in progress when it changes the step.
#pragma once
#include <core/Scene.hpp>
#include <vector>

namespace yade {

// YADE's leapfrog takes v += a dt_new across a change of the step, where the variable-step leapfrog takes
// v += a (dt_old + dt_new)/2: each change kicks every body by a (dt_new - dt_old)/2, a first-order error of
// the collision in progress (a slow collision at tol 0.01 whose step a fast one elsewhere cut to 0.4x realised
// up to 2 % off; docs/accuracy.md). StepChange records the velocities of the bodies of the
// collisions in progress when the step changes, and at the next update, one step later, when the
// acceleration a of that step is known from their change, gives those bodies the missing
// a (dt_old - dt_new)/2 (and its drift over dt_new): the change is then the variable-step leapfrog's.
class StepChange {
	struct Kept {
		long     id;
		Vector3r vel, angVel;
	};
	std::vector<Kept> kept;
	long              iter  = -1; // the step taken with dtNew
	Real              dtOld = NaN, dtNew = NaN;

public:
	// the step changes from dtOld to dtNew at the step scene->iter for these bodies
	void record(const Scene* scene, const std::vector<long>& ids, Real dtOld_, Real dtNew_);
	// the correction of the change made in the previous step (nothing if that step had none); returns the
	// number of bodies corrected
	int  apply(Scene* scene);
	void clear() { kept.clear(); iter = -1; }
	// whether this step is the one after a recorded change (the stepper must run in it)
	bool due(const Scene* scene) const { return iter >= 0 && scene->iter == iter + 1; }
};

} // namespace yade
