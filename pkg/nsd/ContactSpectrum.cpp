#include "ContactSpectrum.hpp"
#include <algorithm>
#include <cmath>

namespace nsd {

namespace {
	using Vec = std::array<double, 3>;
	inline Vec cross(const Vec& a, const Vec& b) { return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] }; }

	// Two unit vectors orthogonal to n.
	void tangents(const Vec& n, Vec& t1, Vec& t2)
	{
		const Vec    a = std::fabs(n[0]) < 0.9 ? Vec { 1, 0, 0 } : Vec { 0, 1, 0 };
		t1             = cross(n, a);
		const double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
		for (double& x : t1)
			x /= l;
		t2 = cross(n, t1);
	}

	// w for direction e over the D dofs of each body: the relative displacement at the contact along e is
	// e.(u1 + th1 x a1) - e.(u2 + th2 x a2) = e.u1 + (a1 x e).th1 - e.u2 - (a2 x e).th2
	template <int D> struct W {
		double w1[D], w2[D];
		W(const SpectralContact& k, const Vec& e)
		{
			for (int a = 0; a < 3; ++a) {
				w1[a] = e[a];
				w2[a] = -e[a];
			}
			if constexpr (D == 6) {
				const Vec c1 = cross(k.a1, e), c2 = cross(k.a2, e);
				for (int a = 0; a < 3; ++a) {
					w1[3 + a] = c1[a];
					w2[3 + a] = -c2[a];
				}
			}
		}
	};
}

void ContactSpectrum::reset(int nBodies, int dofsPerBody)
{
	dofs = dofsPerBody;
	s.assign(size_t(nBodies) * dofs, 0.);
}

template <int D> void ContactSpectrum::sweepT(const std::vector<double>& x, bool rows)
{
	const size_t n = s.size();
	yK.assign(n, 0.);
	yC.assign(n, 0.);
	if (rows) {
		rowK.assign(n, 0.);
		rowC.assign(n, 0.);
	}
	for (const SpectralContact& k : c) {
		const double* s1 = &s[size_t(k.body1) * D];
		const double* s2 = &s[size_t(k.body2) * D];
		const double* x1 = &x[size_t(k.body1) * D];
		const double* x2 = &x[size_t(k.body2) * D];
		// S w for one direction, projected on x, scattered back with stiffness and damping coefficients
		auto add = [&](const W<D>& w, double kk, double cc) {
			double sw1[D], sw2[D], p = 0., q = 0.;
			for (int a = 0; a < D; ++a) {
				sw1[a] = s1[a] * w.w1[a];
				sw2[a] = s2[a] * w.w2[a];
				p += sw1[a] * x1[a] + sw2[a] * x2[a];
				if (rows) q += std::fabs(sw1[a]) + std::fabs(sw2[a]);
			}
			double* k1 = &yK[size_t(k.body1) * D];
			double* k2 = &yK[size_t(k.body2) * D];
			double* c1 = &yC[size_t(k.body1) * D];
			double* c2 = &yC[size_t(k.body2) * D];
			for (int a = 0; a < D; ++a) {
				k1[a] += kk * p * sw1[a];
				k2[a] += kk * p * sw2[a];
				c1[a] += cc * p * sw1[a];
				c2[a] += cc * p * sw2[a];
			}
			if (rows) {
				double* g1 = &rowK[size_t(k.body1) * D];
				double* g2 = &rowK[size_t(k.body2) * D];
				double* h1 = &rowC[size_t(k.body1) * D];
				double* h2 = &rowC[size_t(k.body2) * D];
				for (int a = 0; a < D; ++a) {
					g1[a] += kk * q * std::fabs(sw1[a]);
					g2[a] += kk * q * std::fabs(sw2[a]);
					h1[a] += cc * q * std::fabs(sw1[a]);
					h2[a] += cc * q * std::fabs(sw2[a]);
				}
			}
		};
		add(W<D>(k, k.n), k.kn, k.cn);
		if constexpr (D == 6) {
			if (k.ks == 0. && k.cs == 0.) continue;
			Vec t1, t2;
			tangents(k.n, t1, t2);
			add(W<D>(k, t1), k.ks, k.cs);
			add(W<D>(k, t2), k.ks, k.cs);
		}
	}
}

ContactSpectrum::Estimate ContactSpectrum::powerIteration(int maxSweeps, double tol)
{
	const size_t n = s.size();
	if (v.size() != n) { // cold start: a fixed, sign-varying vector (contains every mode generically)
		v.resize(n);
		for (size_t i = 0; i < n; ++i)
			v[i] = std::sin(1.0 + 2.3999632 * double(i));
	}
	Estimate est { 0., 0., 0., 0., 0, false };
	double   nv = 0.;
	for (size_t i = 0; i < n; ++i) {
		if (s[i] == 0.) v[i] = 0.; // blocked or immovable dofs take no part
		nv += v[i] * v[i];
	}
	nv = std::sqrt(nv);
	if (nv == 0.) return est;
	for (double& x : v)
		x /= nv;
	// Warm start from the previous update's vector; convergence is judged between two sweeps of this
	// update only: a new stiff, localised mode (an impact) hardly shows in the first sweep's quotient.
	double lambda = -1.;
	for (int k = 0; k < std::max(2, maxSweeps); ++k) {
		const bool first = (k == 0);
		if (dofs == 6) sweepT<6>(v, first);
		else
			sweepT<3>(v, first);
		if (first) {
			est.gershgorin  = rowK.empty() ? 0. : *std::max_element(rowK.begin(), rowK.end());
			est.gershgorinC = rowC.empty() ? 0. : *std::max_element(rowC.begin(), rowC.end());
		}
		double q = 0., d = 0., nw = 0.;
		for (size_t i = 0; i < n; ++i) {
			q += v[i] * yK[i];
			d += v[i] * yC[i];
			nw += yK[i] * yK[i];
		}
		est.sweeps   = k + 1;
		est.lambda   = q;
		est.dampingC = d;
		nw           = std::sqrt(nw);
		if (nw == 0.) break;
		for (size_t i = 0; i < n; ++i)
			v[i] = yK[i] / nw;
		const bool done = lambda > 0. && std::fabs(q - lambda) <= tol * q;
		lambda          = q;
		if (done) {
			est.converged = true;
			break;
		}
	}
	est.lambda = std::max(est.lambda, 0.);
	return est;
}

} // namespace nsd
