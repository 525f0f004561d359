// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "CollisionHold.hpp"
#include "BodyDofs.hpp"
#include <algorithm>
#include <core/Scene.hpp>

namespace yade {

void CollisionHold::add(long id1, long id2, Real tc, Real v, Real n, Real e, Real now, bool binds)
{
	auto it = held.find({ id1, id2 });
	if (it == held.end()) held[{ id1, id2 }] = Entry { tc, v, n, e, now, binds };
	else {
		if (tc / n < it->second.tc / it->second.n || (binds && !it->second.binds)) { // keep when it started
			it->second.tc = tc;
			it->second.v  = v;
			it->second.n  = n;
			it->second.e  = e;
		}
		it->second.binds = it->second.binds || binds;
	}
}

CollisionOnset CollisionHold::current(const Scene* scene)
{
	CollisionOnset out;
	for (auto it = held.begin(); it != held.end();) {
		const auto I = scene->interactions->find(Body::id_t(it->first.first), Body::id_t(it->first.second));
		const Entry& e = it->second;
		if (!I || !I->isReal() || scene->time > e.since + HOLD * e.tc || scene->time < e.since) { // < : after O.resetTime()
			it = held.erase(it);
			continue;
		}
		if (!e.binds) {
			++it;
			continue;
		}
		++out.pairs;
		if (e.tc / e.n < out.dt) { // map order: ties go to the smaller pair, whatever the threads did
			out.dt  = e.tc / e.n;
			out.v   = e.v;
			out.n   = e.n;
			out.e   = e.e;
			out.id1 = it->first.first;
			out.id2 = it->first.second;
		}
		++it;
	}
	return out;
}

std::vector<long> CollisionHold::bodies(const Scene* scene) const
{
	std::vector<long> ids;
	for (const auto& h : held)
		for (long id : { h.first.first, h.first.second }) {
			const Body* b = bodyAt(scene, id);
			if (b && b->isDynamic() && !b->isClumpMember()) ids.push_back(id);
		}
	std::sort(ids.begin(), ids.end());
	ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
	return ids;
}

} // namespace yade
