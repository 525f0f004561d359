// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Which contact law a pair of materials gets from the scene's physics dispatcher, and a linear law's contact as
// its Ip2 functor will compute it when the pair touches (FrictPhys, ViscElPhys: nsd::LinearContact.hpp): read
// before the contact exists, for the collision criterion of the pairs about to touch (CollisionOnset.cpp;
// docs/physics.md §13).
#pragma once
#include "LinearContact.hpp"
#include <core/Material.hpp>
#include <string>
#include <vector>

namespace yade {

class IPhysFunctor;
class InteractionLoop;

// NONE: no functor for the pair (no contact force); HERTZ: NSD or Hertz-Mindlin; FRICT, VISCEL: the linear
// laws; UNREAD: another functor, whose contact the criterion cannot predict
enum class PairLaw : unsigned char { NONE, HERTZ, FRICT, VISCEL, UNREAD };
// by the functor's class name: a subclass may compute its contact otherwise
PairLaw lawOfFunctor(const IPhysFunctor* f);

// One side of a pair as its Ip2 functor reads it: the material, the radius its geometry gives it (ScGeom.refR),
// State.mass; and the mass of the dofs it moves with (dofMass, 0: immovable), which the contact acts on.
struct PairSide {
	const Material* mat = nullptr;
	Real            R = 0, mass = 0, dofMass = 0;
};

// The law of each pair of material classes, asked of the first live InteractionLoop's dispatcher once per pair
// (the dispatch depends on the classes only), and the geometry functors' radius of a wall, box or facet.
class PairLaws {
	struct Entry {
		int                 c1, c2;
		PairLaw             law;
		const IPhysFunctor* functor;
	};
	std::vector<Entry>     table;
	const InteractionLoop* loop = nullptr;

public:
	// a flat body's refR over its sphere's, as the geometry functors give it (1e8 when hertzian; else a wall's and a
	// box's 1, a facet's 2)
	Real wallFactor = 1, boxFactor = 1, facetFactor = 2;
	// the loop whose dispatcher is asked (null: none), read again when the engines changed
	void reset(const InteractionLoop* firstLiveLoop);
	// the entry of classes c1, c2 (null until resolved); resolve asks the dispatcher with materials of those classes
	const Entry* find(int c1, int c2) const;
	const Entry* resolve(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2);
	// A linear pair's spring and dashpot as its functor computes them (law FRICT or VISCEL); k NaN: materials that
	// functor refuses or its MatchMakers do not match (it throws when the pair touches)
	static nsd::LinearSpring linear(const Entry& e, const PairSide& s1, const PairSide& s2);
	// The pair's step: the smaller of safety x the leapfrog limit of that contact on the pair's effective mass and
	// tc / nCollision (nCollision > 0), and its duration tc (inf, inf: no force)
	static Real step(const Entry& e, const PairSide& s1, const PairSide& s2, Real safety, Real nCollision, Real& tc);
};

} // namespace yade
