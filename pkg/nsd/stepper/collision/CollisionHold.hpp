// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Collisions in progress, for DepthTimeStepper's collision criterion.
#pragma once
#include "CollisionOnset.hpp"
#include <map>
#include <vector>

namespace yade {

// A contact found in an impact phase keeps its collision's step t_c(v)/n while it stays a real contact, for at
// most HOLD x t_c from then (the collision's duration with a margin; a contact that comes to rest on a bed is
// released after that and judged by the other criteria again). A collision whose step t_c/n the other criteria
// already give is kept too, not binding (binds false): its bodies are still kicked by a change of the step
// (StepChange).
class CollisionHold {
	struct Entry {
		Real tc, v, n, e, since;
		bool binds;
	};
	std::map<std::pair<long, long>, Entry> held;

public:
	static constexpr Real HOLD = 1.25;
	void                  add(long id1, long id2, Real tc, Real v, Real n, Real e, Real now, bool binds = true);
	// the shortest binding collision step still in progress (drops the finished ones)
	CollisionOnset current(const Scene* scene);
	void           clear() { held.clear(); }
	// the dynamic bodies of the collisions held, binding or not (for StepChange)
	std::vector<long> bodies(const Scene* scene) const;
};

} // namespace yade
