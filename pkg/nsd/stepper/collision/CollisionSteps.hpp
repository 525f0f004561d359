// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Steps per collision time a collision needs, for DepthTimeStepper's collision criterion (CollisionOnset.hpp).
#pragma once
#include "CollisionErrorModel.hpp"
#include "CollisionQuantityModel.hpp"
#include "LinearPairs.hpp"
#include "SceneEngines.hpp"
#include <array>
#include <map>
#include <vector>

namespace yade {

class Interaction;

// Steps per collision time a collision needs: nCollision, or more where collisionTolerance asks for them,
// n(tolerance, e, xi) of the error model (CollisionErrorModel.hpp) from the pair's own restitution e at its
// speed and damping exponent xi - a contact's from its physics (NSDPhys: eta_n, xi; MindlinPhys: betan or
// beta), a pair not in contact yet from the scene's Ip2 functor and the two materials. The larger wins.
// Under gravity, a collision slower than a fall over its static overlap under its own weight, v^2 < 2 g d_w
// with d_w = (m_r g/Kn)^(2/3), is a load fluctuation of a bed, not a binary collision: its restitution
// does not matter (its energy is below m_r g d_w) and it keeps nCollision (a settled bed is unaffected).
// With all (collisionQuantities 'all') the model is that of every quantity (CollisionQuantityModel.hpp): the
// normal ones from e and xi, the tangential ones of an NSD pair from its incidence at the contact point, its
// friction and kappa = k_s/k_n - a pair's incidence as collisionOnset last saw it approaching (the contact's
// once it touches: seen()), not known for an unseen partner nor a contact never seen approaching (then the
// most over all angles).
// Hertz-Mindlin acts with point forces at the steps a contact starts and ends in (the NSD law with the force's mean
// over their window): at nCollision = 7 a binary collision rebounds up to 0.7 % faster than elastic, 6 % faster than
// e = 0.5 at some onset phases. Under a tolerance its pairs and contacts get at least nsd::pointForceSteps(e, xi)
// (docs/stepper.md, nCollision: why not at the default).
class CollisionSteps {
public:
	// n steps per collision time, chosen for restitution e (NaN: no tolerance, or a load fluctuation)
	struct Need {
		Real n, e;
	};

private:
	// the scene's Ip2_FrictMat_FrictMat_NSDPhys or _MindlinPhys (null without a tolerance)
	const Ip2_FrictMat_FrictMat_NSDPhys*     nsdIp2     = nullptr;
	const Ip2_FrictMat_FrictMat_MindlinPhys* mindlinIp2 = nullptr;
	nsd::RestitutionMemo memo;          // kept between updates: e per bin of dimensionless damping
	Real                 gravity = 0;    // |g| of the scene
	// the error model's n per (tolerance asked, e, xi), kept between updates: the same few values recur
	// (e is binned or a material's en), and each evaluation interpolates four table nodes through logs
	std::vector<std::array<Real, 5>> nMemo; // (tol, e, xi, all, n)
	// the tangential part's inputs (collisionStepsTangentialPart); exact false: tanTheta a lower bound
	struct Oblique {
		Real tanTheta, mu, kappa;
		bool exact;
	};
	// each pair's tan(theta) of its approach and the scan that saw it (seen())
	std::map<std::pair<long, long>, std::pair<Real, long>> incidence;
	long                                                   scans = 0;
	bool                             loadFluctuation(Real Kn, Real mr, Real v) const;
	Need                             fromModel(Real e, Real xi, const Oblique* oblique = nullptr);
	Need                             pointForces(Real e, Real xi); // a Hertz-Mindlin collision's: fromModel's, floored

public:
	Real nCollision = 0, tolerance = 0;
	bool all = false; // every quantity (collisionQuantities)
	Real safety   = 1;     // the stepper's: a linear pair's step is safety x its stability limit
	bool hertzian = false; // the live loops have Hertz contacts (SceneEngines)
	bool linear   = false; // ... linear ones
	PairLaws laws;         // each pair's law and a linear pair's contact (LinearPairs.hpp)
	long     lawsOf = -1;  // the engines' generation laws were reset for
	// Whether another collision may change the step while one lasts (more than one pair of bodies can
	// touch): then the model is asked for SHARE x tolerance. Even with StepChange (no first-order kick), a
	// collision that starts at its own step and ends at a finer one loses the partial cancellation of its
	// onset and end errors (docs/accuracy.md gives by how much).
	bool                  reserve = false;
	static constexpr Real SHARE   = 0.6;
	// gravity (|g|) is read from the engines only with a tolerance (the load-fluctuation floor needs it)
	void configure(const SceneEngines& engines, Real nCollision_, Real tolerance_, Real safety_);
	bool on() const { return nCollision > 0 || tolerance > 0; }
	// a real contact (physics of I) of effective mass mr at equivalent impact speed v
	Need ofContact(const Interaction* I, Real mr, Real v);
	// a pair of these materials (Hertz coefficient Kn, effective mass mr) approaching at v (no physics yet), its
	// contact point at tanTheta = |v_t|/v (NaN: not known)
	Need ofPair(const Material* m1, const Material* m2, Real Kn, Real mr, Real v, Real tanTheta = NaN);
	// with all: the pair (id1, id2) approaches at tanTheta, as its contact will start (in the scan newScan began)
	void seen(long id1, long id2, Real tanTheta);
	void newScan();
	// an upper bound of ofPair's n over the scene's materials at speeds up to vMax (inf: none known)
	Real upper(const Scene* scene, Real vMax);
	// v^2 below which a collision of Hertz coefficient Kn and effective mass mr is a load fluctuation
	// (ofPair: nCollision whatever the tolerance; 0 when that does not apply: no tolerance, no gravity)
	Real fluctuationSpeed2(Real Kn, Real mr) const;
};

} // namespace yade
