// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// The ramps of a periodic cell's strain rate that PeriTriaxController integrates with dynCell (rampStep).
#pragma once
#include <core/Scene.hpp>
#include <vector>

namespace yade {

class PeriTriaxController;

// The smallest step that gives each stress-controlled axis's ramp n steps per ramp time (infinity: none ramps):
// the acceleration the controller will apply next, (1 -/+ growDamping) (goal - stress) / mass, the mass as it
// sets it (the bodies' sum) before its first run.
Real cellRampStep(const Scene* scene, const std::vector<const PeriTriaxController*>& controllers, Real n);

} // namespace yade
