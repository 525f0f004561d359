// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Physics of the nonlinear spring-dashpot (NSD) normal contact, free of YADE:
//   F = Kn*d^(3/2) + eta*d^xi*ddot  (d > 0, F clipped at 0: no attraction).
// The YADE classes (Ip2_FrictMat_FrictMat_NSDPhys, Law2_ScGeom_NSDPhys_NSD) are thin adapters over
// these functions, so the physics can be tested on its own (python module yade_nsd._kernels).
// Formulas: docs/physics.md §1 (Kn), §2 (force), §3 (restitution calibration), §4 (collision time).
#pragma once
#include <cmath>

namespace nsd {

// Effective ("relative") quantities of a pair; a non-dynamic partner (wall) is passed as mass <= 0.
double effectiveModulus(double E1, double nu1, double E2, double nu2);      // Y_r
double effectiveShearModulus(double E1, double nu1, double E2, double nu2); // G_r of Mindlin (as YADE's Hertz-Mindlin)
double effectiveRadius(double R1, double R2);                               // R_r
double effectiveMass(double m1, double m2);                                 // m_r; m <= 0 means immovable

inline double hertzCoefficient(double Yr, double Rr) { return 4. / 3. * Yr * std::sqrt(Rr); } // Kn, eq. 7
inline double mindlinCoefficient(double Gr, double Rr) { return 8. * Gr * std::sqrt(Rr); }  // ks = kso*sqrt(d)

// d^xi without std::pow for the two common exponents (pow is ~4x slower per contact).
inline double overlapPower(double d, double sqrtD, double xi)
{
	if (xi == 0.25) return std::sqrt(sqrtD);
	if (xi == 0.5) return sqrtD;
	if (xi == 0.) return 1.;
	return std::pow(d, xi);
}

struct NormalForce {
	double elastic; // Kn*d^(3/2)
	double total;   // elastic + damping, clipped at >= 0
	double kt;      // tangent stiffness dF_elastic/dd = 1.5*Kn*sqrt(d)
	double c;       // damping coefficient eta*d^xi of the linearised contact
};

// Normal force for overlap d > 0 (sqrtD = sqrt(d), shared with the shear stiffness) and approach
// rate ddot (> 0 approaching). The damping term is evaluated only when eta != 0.
inline NormalForce normalForce(double d, double sqrtD, double ddot, double Kn, double eta, double xi)
{
	const double s  = sqrtD;
	const double fe = Kn * d * s;
	NormalForce  f { fe, fe, 1.5 * Kn * s, 0. };
	if (eta != 0.) {
		f.c     = eta * overlapPower(d, s, xi);
		f.total = fe + f.c * ddot;
		if (f.total < 0.) f.total = 0.;
	}
	return f;
}
inline NormalForce normalForce(double d, double ddot, double Kn, double eta, double xi) { return normalForce(d, std::sqrt(d), ddot, Kn, eta, xi); }

// A contact that starts or ends within a leapfrog step (docs/physics.md §2.1). The force at step t acts over
// [t - dt/2, t + dt/2]; the overlap moves there as d + ddot s. Where the contact covers only part of that window,
// the point force Kn d^(3/2) is a midpoint rule on a function that is zero on the rest: a collision started
// between steps rebounds with spring energy it was never given, or keeps a force after it has ended. The
// contact then acts with the force's mean over the window instead, from its onset (a contact whose overlap
// at the previous step, d - ddot dt, was none: the missed part of the previous window included) or up to its
// end (separating, d < |ddot| dt/2): elastic = mean of d^(3/2), damping = mean of d^xi, over dt. Elsewhere
// partial = false (the point values stand). fresh: the contact did not act at the previous step (its interaction
// made real at this one): only such a contact has an onset, and only another one an end (a pair that never
// touched is not pushed apart).
struct StepShare {
	bool   partial = false;
	double elastic = 0, damping = 0;
};
inline StepShare stepShare(double d, double ddot, double dt, double xi, bool fresh)
{
	StepShare    s;
	const double w = std::abs(ddot) * dt; // the overlap's travel over a step
	if (!(w > 0)) return s;
	// (a start exactly in touch has d = w: up to rounding, 1e-6 w, the contact was none a step ago)
	const bool onset = fresh && ddot > 0 && d > 0 && d <= w * (1 + 1e-6);
	const bool end   = !fresh && ddot < 0 && d < w / 2 && d + w / 2 > 0;
	if (!(onset || end)) return s;
	const double hi = d + w / 2; // the overlap at the window's end (onset) or start (end); zero at the other
	s.partial       = true;
	s.elastic       = hi * hi * std::sqrt(hi) / (2.5 * w);
	s.damping       = std::pow(hi, 1 + xi) / ((1 + xi) * w);
	return s;
}

// The normal force of such a step (share.partial): the same law on the window's means; kt and c as at d (0 for
// d <= 0, a contact that has ended at the step itself).
inline NormalForce normalForce(const StepShare& share, double d, double ddot, double Kn, double eta, double xi)
{
	const double s  = d > 0 ? std::sqrt(d) : 0.;
	const double fe = Kn * share.elastic;
	NormalForce  f { fe, fe, 1.5 * Kn * s, 0. };
	if (eta != 0.) {
		f.c     = d > 0 ? eta * overlapPower(d, s, xi) : 0.;
		f.total = fe + eta * share.damping * ddot;
		if (f.total < 0.) f.total = 0.;
	}
	return f;
}
inline double tangentialStiffness(double kso, double sqrtD) { return kso * sqrtD; } // Mindlin, no slip
// Damping ratio of the linear oscillator whose velocity reverses with restitution e every half period,
// e = exp(-pi zeta / sqrt(1 - zeta^2)) (docs/physics.md §2.2).
inline double dampingRatioOfRestitution(double e)
{
	const double l = std::log(e);
	return -l / std::sqrt(M_PI * M_PI + l * l);
}
// Shear dashpot eta_s of c_s = eta_s d^(1/4) for restitution es of the sticking shear oscillation of tangential mass
// mt: c_s / (2 sqrt(mt k_s)) is that damping ratio at every overlap, k_s = kso sqrt(d).
inline double shearDashpot(double es, double kso, double mt) { return 2. * dampingRatioOfRestitution(es) * std::sqrt(mt * kso); }
inline double elasticEnergy(double d, double Kn) { return 0.4 * Kn * d * d * std::sqrt(d); } // 2/5*Kn*d^(5/2)

// Restitution of the clipped law in dimensionless form x'' = -x^(3/2) - Pi*x^xi*x', x(0)=0, x'(0)=1,
// the contact ending when the clipped force vanishes or x returns to 0. Pi is the dimensionless damping
//   Pi = alpha * (m_r/Kn)^((4xi-1)/10) * v^((4xi-1)/5),   eta = alpha*sqrt(m_r*Kn),
// so for xi = 1/4, Pi = alpha whatever the impact speed v.
double restitutionOfDamping(double Pi, double xi);
// Inverse: the Pi that realises restitution e (0 < e <= 1) for exponent xi in [0, 1].
double dampingForRestitution(double e, double xi);
// Dimensional damping coefficient eta from the dimensionless Pi, for a pair (Kn, m_r) at impact speed vRef.
double etaOfDimensionless(double Pi, double xi, double Kn, double mr, double vRef);
// Dimensional damping coefficient eta realising restitution e at impact speed vRef (vRef unused for xi = 1/4).
double etaForRestitution(double e, double xi, double Kn, double mr, double vRef);
// Dimensionless contact duration of the same ODE (elastic: 3.21806546, docs/physics.md §4), for checks of eq. 9.
double contactDurationOfDamping(double Pi, double xi);

// Elastic Hertz collision time, eq. 9 with its exact constant (docs/physics.md §4: the
// paper's rounded constants are off by up to 0.1 %): t_c = 3.2180654597190*(m_r/Kn)^(2/5)*v^(-1/5).
double hertzCollisionTime(double Kn, double mr, double v);

} // namespace nsd
