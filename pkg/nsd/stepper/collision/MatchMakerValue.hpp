// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// A MatchMaker's value for a pair of materials, read before the pair touches (the collision criterion's Hertz and
// linear pairs).
#pragma once
#include <core/Material.hpp>
#include <pkg/common/MatchMaker.hpp>
#include <limits>
#include <stdexcept>

namespace yade {

// The value of mm for materials m1, m2 (with their own values v1, v2 for its algo); false where it has none for
// them (no match, no algo values): its Ip2 raises for such a pair when it touches, so the pair is no collision to
// resolve (the facets of a spheresFactory's floor, matched for sphere pairs only, never touch each other).
inline bool matchMakerValue(const MatchMaker& mm, const Material* m1, const Material* m2, Real& value,
                            Real v1 = std::numeric_limits<Real>::quiet_NaN(), Real v2 = std::numeric_limits<Real>::quiet_NaN())
{
	try {
		value = mm(m1->id, m2->id, v1, v2);
		return true;
	} catch (const std::exception&) {
		return false;
	}
}

} // namespace yade
