// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "StepChange.hpp"
#include "BodyDofs.hpp"

namespace yade {

void StepChange::record(const Scene* scene, const std::vector<long>& ids, Real dtOld_, Real dtNew_)
{
	kept.clear();
	iter  = scene->iter;
	dtOld = dtOld_;
	dtNew = dtNew_;
	for (long id : ids) {
		const Body* b = bodyAt(scene, id);
		if (b) kept.push_back({ id, b->state->vel, b->state->angVel });
	}
}

int StepChange::apply(Scene* scene)
{
	int n = 0;
	if (iter >= 0 && scene->iter == iter + 1 && dtNew > 0) {
		// dv = a dtNew over the step just made; the variable-step leapfrog's increment is a (dtOld + dtNew)/2
		const Real f = (dtOld - dtNew) / (2 * dtNew);
		for (const auto& k : kept) {
			Body* b = bodyAt(scene, k.id);
			if (!b || !b->isDynamic()) continue;
			State*         s   = b->state.get();
			const Vector3r dv  = (s->vel - k.vel) * f;
			s->vel += dv;
			s->pos += dv * dtNew; // the drift of the step just made, with the corrected velocity
			if (!b->isAspherical()) s->angVel += (s->angVel - k.angVel) * f;
			++n;
		}
	}
	clear();
	return n;
}

} // namespace yade
