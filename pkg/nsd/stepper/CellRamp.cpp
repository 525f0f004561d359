// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "CellRamp.hpp"
#include "RateRamp.hpp"
#include <pkg/dem/PeriIsoCompressor.hpp>

namespace yade {

Real cellRampStep(const Scene* scene, const std::vector<const PeriTriaxController*>& controllers, Real n)
{
	Real dt = std::numeric_limits<Real>::infinity();
	if (!scene->isPeriodic || !(n > 0)) return dt;
	for (const auto* c : controllers) {
		if (!c->dynCell) continue;
		Real mass = c->mass;
		if (std::isnan(mass)) {
			mass = 0;
			for (const auto& b : *scene->bodies)
				if (b && b->state) mass += b->state->mass;
		}
		if (!(mass > 0)) continue;
		for (int axis = 0; axis < 3; ++axis) {
			if (!(c->stressMask & (1 << axis))) continue;
			const Real rate = scene->cell->velGrad(axis, axis), diff = c->goal[axis] - c->stress[axis];
			const Real damp = 1 - c->growDamping * math::sign(rate * diff);
			dt              = math::min(dt, Real(nsd::rampStep(rate, damp * diff / mass, c->maxStrainRate[axis], n)));
		}
	}
	return dt;
}

} // namespace yade
