// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Restitution calibration of the clipped NSD law: the dimensionless collision is integrated with
// Boost.Odeint (Dormand-Prince with dense output) and inverted with Boost.Math's TOMS 748 root finder.
#include "NSDKernels.hpp"
#include <array>
#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace nsd {

double effectiveModulus(double E1, double nu1, double E2, double nu2) { return 1. / ((1. - nu1 * nu1) / E1 + (1. - nu2 * nu2) / E2); }
double effectiveShearModulus(double E1, double nu1, double E2, double nu2)
{
	const double G1 = E1 / (2. * (1. + nu1)), G2 = E2 / (2. * (1. + nu2));
	return 1. / ((2. - nu1) / G1 + (2. - nu2) / G2);
}
double effectiveRadius(double R1, double R2) { return R1 * R2 / (R1 + R2); }
double effectiveMass(double m1, double m2)
{
	if (m1 <= 0.) return m2;
	if (m2 <= 0.) return m1;
	return m1 * m2 / (m1 + m2);
}

// 2*(5/4)^(2/5)*(2/5)*B(2/5, 1/2) (docs/physics.md §4)
double hertzCollisionTime(double Kn, double mr, double v) { return 3.2180654597190 * std::pow(mr / Kn, 0.4) * std::pow(v, -0.2); }

namespace {
	using State = std::array<double, 2>; // x, x'

	struct Collision {
		double Pi, xi;
		// unclipped dimensionless force; below x = 0 the overlap itself, so that its root also ends the contact
		double force(const State& s) const { return s[0] > 0. ? s[0] * std::sqrt(s[0]) + Pi * std::pow(s[0], xi) * s[1] : s[0]; }
		void   operator()(const State& s, State& ds, double /*t*/) const
		{
			ds[0] = s[1];
			ds[1] = s[0] > 0. ? -std::max(0., force(s)) : 0.;
		}
		bool ended(const State& s) const { return s[1] < 0. && force(s) <= 0.; }
	};

	struct End {
		double t, v;
	};

	End integrate(double Pi, double xi)
	{
		if (!(Pi >= 0.) || !std::isfinite(Pi)) throw std::domain_error("nsd: damping Pi must be finite and >= 0, got " + std::to_string(Pi));
		if (!(xi >= 0. && xi <= 1.)) throw std::domain_error("nsd: xi must be in [0, 1], got " + std::to_string(xi));
		namespace ode = boost::numeric::odeint;
		const Collision sys { Pi, xi };
		auto            stepper = ode::make_dense_output(1e-12, 1e-12, ode::runge_kutta_dopri5<State>());
		stepper.initialize(State { 0., 1. }, 0., 1e-4);
		for (int n = 0; n < 1000000; ++n) {
			const auto span = stepper.do_step(sys);
			if (!sys.ended(stepper.current_state())) continue;
			// bisect the event inside the last step on the dense output
			double a = span.first, b = span.second;
			State  s;
			for (int k = 0; k < 100 && b - a > 1e-15 * b; ++k) {
				const double m = 0.5 * (a + b);
				stepper.calc_state(m, s);
				(sys.ended(s) ? b : a) = m;
			}
			stepper.calc_state(b, s);
			return End { b, -s[1] };
		}
		throw std::runtime_error("nsd: collision did not end (Pi=" + std::to_string(Pi) + ")");
	}
} // namespace

double restitutionOfDamping(double Pi, double xi) { return integrate(Pi, xi).v; }
double contactDurationOfDamping(double Pi, double xi) { return integrate(Pi, xi).t; }

double dampingForRestitution(double e, double xi)
{
	if (!(e > 0. && e <= 1.)) throw std::domain_error("nsd: restitution must be in (0, 1], got " + std::to_string(e));
	if (e == 1.) return 0.;
	const auto f  = [&](double Pi) { return restitutionOfDamping(Pi, xi) - e; };
	double     lo = 0., hi = 1., fhi = f(hi);
	for (int k = 0; fhi > 0.; ++k) { // e(Pi) decreases monotonically: widen until bracketed
		if (k == 60) throw std::domain_error("nsd: restitution " + std::to_string(e) + " is not reachable with xi=" + std::to_string(xi));
		lo  = hi;
		hi  = 2. * hi;
		fhi = f(hi);
	}
	std::uintmax_t iters = 200;
	const auto     root  = boost::math::tools::toms748_solve(f, lo, hi, f(lo), fhi, boost::math::tools::eps_tolerance<double>(44), iters);
	return 0.5 * (root.first + root.second);
}

double etaForRestitution(double e, double xi, double Kn, double mr, double vRef)
{
	return etaOfDimensionless(dampingForRestitution(e, xi), xi, Kn, mr, vRef);
}

double etaOfDimensionless(double Pi, double xi, double Kn, double mr, double vRef)
{
	const double p     = 4. * xi - 1.;
	const double alpha = (p == 0.) ? Pi : Pi / (std::pow(mr / Kn, p / 10.) * std::pow(vRef, p / 5.));
	return alpha * std::sqrt(mr * Kn);
}

} // namespace nsd
