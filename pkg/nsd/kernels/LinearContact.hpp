// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// The linear spring-dashpot contact of YADE's linear laws (FrictPhys of Ip2_FrictMat_FrictMat_FrictPhys,
// ViscElPhys of Ip2_ViscElMat_ViscElMat_ViscElPhys), free of YADE: its stiffness and dashpot as those Ip2
// functors compute them from the two materials, known before the contact exists (a linear spring does not
// stiffen with the overlap), and the leapfrog's limit of such a contact (docs/physics.md §13).
#pragma once
#include <algorithm>
#include <cmath>

namespace nsd {

// Ip2_FrictMat_FrictMat_FrictPhys: kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2), R the geometry's refR of each side
// (0 when a side has no stiffness: that functor's 0/0 is a contact without force too)
inline double frictPhysStiffness(double E1, double R1, double E2, double R2)
{
	const double a = E1 * R1, b = E2 * R2;
	return a > 0 && b > 0 ? 2 * a * b / (a + b) : 0.;
}

// ViscElPhys's combination of the two sides' parameters, 1/(1/a + 1/b) with a zero side left out (YADE's
// contactParameterCalculation)
inline double seriesParameter(double a, double b)
{
	const double s = (a != 0 ? 1 / a : 0.) + (b != 0 ? 1 / b : 0.);
	return s != 0 ? 1 / s : 0.;
}

// ViscElPhys's pair mass: the two bodies' masses, a massless one (a wall, a facet) taking the other's
inline double viscElMass(double m1, double m2)
{
	if (m1 == 0 && m2 > 0) m1 = m2;
	else if (m2 == 0 && m1 > 0)
		m2 = m1;
	return m1 + m2 > 0 ? m1 * m2 / (m1 + m2) : 0.;
}

// Restitution of a linear spring-dashpot at damping ratio zeta = c/(2 sqrt(k m)), the contact ending where
// its force vanishes (YADE's get_en_from_cn, in terms of zeta; continuous at the branch points it steps over)
inline double viscElRestitution(double zeta)
{
	if (!(zeta > 0)) return 1.;
	const double s = 1 / std::sqrt(2.);
	if (zeta == s || zeta == 1) zeta *= 1 + 1e-12;
	if (zeta < 1) {
		const double w = std::sqrt(1 - zeta * zeta), q = std::atan(2 * zeta * w / (w * w - zeta * zeta));
		return std::exp(-zeta / w * (zeta < s ? M_PI - q : -q));
	}
	const double W = std::sqrt(zeta * zeta - 1);
	return std::exp(-zeta / W * std::log((zeta + W) / (zeta - W)));
}

// The damping ratio at which viscElRestitution is e (0 < e <= 1; it falls with zeta): the ratio YADE's
// Ip2_ViscElMat_ViscElMat_ViscElPhys gives a material defined by young and en (its Newton iteration, here bisected)
inline double viscElDampingRatio(double e)
{
	if (!(e < 1)) return 0.;
	if (!(e > 0)) return INFINITY;
	double lo = 0, hi = 1;
	while (viscElRestitution(hi) > e && hi < 1e12)
		hi *= 2;
	for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
		const double mid = 0.5 * (lo + hi);
		(viscElRestitution(mid) > e ? lo : hi) = mid;
	}
	return hi;
}

// ViscElMat given by its contact time tc and restitution e (YADE's calibration of Pournin 2001) for the pair
// mass mR: kn = (pi^2 + ln^2 e)/tc^2 mR, cn = -2 ln e/tc mR
struct LinearSpring {
	double k = 0, c = 0;
};
inline LinearSpring viscElOfContactTime(double tc, double e, double mR)
{
	const double l = std::log(e);
	return { (M_PI * M_PI + l * l) / (tc * tc) * mR, -2 * l / tc * mR };
}

// The leapfrog's limit of one contact of stiffness k and dashpot c on the effective mass mr (an immovable
// partner: the other's mass): the root of dt^2 k/mr + dt c/mr = 4, i.e. (2/omega)(sqrt(1+zeta^2) - zeta)
// (docs/physics.md §9); inf without stiffness
inline double linearStepLimit(double k, double c, double mr)
{
	if (!(k > 0)) return INFINITY;
	const double a = k / mr, b = std::max(0., c) / mr;
	return 8 / (b + std::sqrt(b * b + 16 * a));
}

// Duration of such a collision, pi sqrt(mr/k) (undamped; a damped one that ends where its force vanishes is shorter)
inline double linearCollisionTime(double k, double mr) { return k > 0 ? M_PI * std::sqrt(mr / k) : INFINITY; }

} // namespace nsd
