// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Closed-form time-step criteria, free of YADE (docs/physics.md §5 Rayleigh, §6 depth, §9 damping).
#pragma once
#include <cmath>

namespace nsd {

// Rayleigh time pi*R/c_R (eq. 11 of Huang et al. 2014) with Achenbach's approximation of the Rayleigh
// speed c_R = (0.862+1.14 nu)/(1+nu)*sqrt(G/rho). The paper's eq. 12 prints 0.114 nu, a typo: that
// version decreases with nu, contrary to the paper's own text (0.955 c_T at nu = 0.5); 1.14 gives
// 0.926 c_T at nu = 0.3 like YADE's RayleighWaveTimeStep fit (0.9255) and the exact root (0.927).
inline double rayleighSpeedRatio(double nu) { return (0.862 + 1.14 * nu) / (1. + nu); }
inline double rayleighTime(double R, double E, double nu, double rho)
{
	const double G = E / (2. * (1. + nu));
	return M_PI * R / (rayleighSpeedRatio(nu) * std::sqrt(G / rho));
}

// Gravity-depth criterion: a particle of mass m whose deepest contact (Hertz coefficient Kn) carries the
// load W has tangent stiffness k = 1.5 Kn^(2/3) W^(1/3); the leapfrog limit of a long chain of such
// contacts tends to 2/omega_max = sqrt(m/k).
inline double depthTime(double m, double Kn, double W) { return std::sqrt(m / (1.5 * std::cbrt(Kn * Kn * W))); }


} // namespace nsd
