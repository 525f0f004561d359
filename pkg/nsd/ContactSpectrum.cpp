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
		const Vec a = std::fabs(n[0]) < 0.9 ? Vec { 1, 0, 0 } : Vec { 0, 1, 0 };
		t1          = cross(n, a);
		const double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
		for (double& x : t1)
			x /= l;
		t2 = cross(n, t1);
	}

	// The 12 (or 6) entries of w for direction e: relative displacement at the contact along e is
	// e.(u1 + th1 x r1 n - u2 - th2 x (-r2 n)) = e.u1 + (r1 n x e).th1 - e.u2 + (r2 n x e).th2
	struct Direction {
		Vec t1, rot1, t2, rot2;
	};
	inline Direction direction(const SpectralContact& k, const Vec& e)
	{
		const Vec ne = cross(k.n, e);
		return { e, { k.r1 * ne[0], k.r1 * ne[1], k.r1 * ne[2] }, { -e[0], -e[1], -e[2] }, { k.r2 * ne[0], k.r2 * ne[1], k.r2 * ne[2] } };
	}
}

void ContactSpectrum::reset(int nBodies, int dofsPerBody)
{
	dofs = dofsPerBody;
	s.assign(size_t(nBodies) * dofs, 0.);
}

void ContactSpectrum::apply(const std::vector<double>& x, std::vector<double>& y, bool damping) const
{
	y.assign(x.size(), 0.);
	const bool rot = dofs == 6;
	for (const SpectralContact& k : c) {
		const double* s1 = k.body1 >= 0 ? &s[size_t(k.body1) * dofs] : nullptr;
		const double* s2 = k.body2 >= 0 ? &s[size_t(k.body2) * dofs] : nullptr;
		const double* x1 = k.body1 >= 0 ? &x[size_t(k.body1) * dofs] : nullptr;
		const double* x2 = k.body2 >= 0 ? &x[size_t(k.body2) * dofs] : nullptr;
		double*       y1 = k.body1 >= 0 ? &y[size_t(k.body1) * dofs] : nullptr;
		double*       y2 = k.body2 >= 0 ? &y[size_t(k.body2) * dofs] : nullptr;
		auto          add = [&](const Direction& d, double stiff) {
                        if (stiff == 0.) return;
                        double p = 0.; // w . (S x)
                        for (int a = 0; a < 3; ++a) {
                                if (s1) p += d.t1[a] * s1[a] * x1[a] + (rot ? d.rot1[a] * s1[3 + a] * x1[3 + a] : 0.);
                                if (s2) p += d.t2[a] * s2[a] * x2[a] + (rot ? d.rot2[a] * s2[3 + a] * x2[3 + a] : 0.);
                        }
                        p *= stiff;
                        for (int a = 0; a < 3; ++a) {
                                if (s1) {
                                        y1[a] += s1[a] * d.t1[a] * p;
                                        if (rot) y1[3 + a] += s1[3 + a] * d.rot1[a] * p;
                                }
                                if (s2) {
                                        y2[a] += s2[a] * d.t2[a] * p;
                                        if (rot) y2[3 + a] += s2[3 + a] * d.rot2[a] * p;
                                }
                        }
		};
		add(direction(k, k.n), damping ? k.cn : k.kn);
		if (rot) {
			Vec t1, t2;
			tangents(k.n, t1, t2);
			const double kt = damping ? k.cs : k.ks;
			add(direction(k, t1), kt);
			add(direction(k, t2), kt);
		}
	}
}

double ContactSpectrum::gershgorin(bool damping) const
{
	std::vector<double> row(s.size(), 0.);
	const bool          rot = dofs == 6;
	for (const SpectralContact& k : c) {
		const double* s1  = k.body1 >= 0 ? &s[size_t(k.body1) * dofs] : nullptr;
		const double* s2  = k.body2 >= 0 ? &s[size_t(k.body2) * dofs] : nullptr;
		double*       r1  = k.body1 >= 0 ? &row[size_t(k.body1) * dofs] : nullptr;
		double*       r2  = k.body2 >= 0 ? &row[size_t(k.body2) * dofs] : nullptr;
		auto          add = [&](const Direction& d, double stiff) {
                        if (stiff == 0.) return;
                        double sum = 0.; // sum_j |w_j| s_j
                        for (int a = 0; a < 3; ++a) {
                                if (s1) sum += std::fabs(d.t1[a]) * s1[a] + (rot ? std::fabs(d.rot1[a]) * s1[3 + a] : 0.);
                                if (s2) sum += std::fabs(d.t2[a]) * s2[a] + (rot ? std::fabs(d.rot2[a]) * s2[3 + a] : 0.);
                        }
                        sum *= stiff;
                        for (int a = 0; a < 3; ++a) {
                                if (s1) {
                                        r1[a] += s1[a] * std::fabs(d.t1[a]) * sum;
                                        if (rot) r1[3 + a] += s1[3 + a] * std::fabs(d.rot1[a]) * sum;
                                }
                                if (s2) {
                                        r2[a] += s2[a] * std::fabs(d.t2[a]) * sum;
                                        if (rot) r2[3 + a] += s2[3 + a] * std::fabs(d.rot2[a]) * sum;
                                }
                        }
		};
		add(direction(k, k.n), damping ? k.cn : k.kn);
		if (rot) {
			Vec t1, t2;
			tangents(k.n, t1, t2);
			const double kt = damping ? k.cs : k.ks;
			add(direction(k, t1), kt);
			add(direction(k, t2), kt);
		}
	}
	return row.empty() ? 0. : *std::max_element(row.begin(), row.end());
}

ContactSpectrum::Estimate ContactSpectrum::powerIteration(int maxSweeps, double tol)
{
	const size_t n = s.size();
	if (v.size() != n) { // cold start: a fixed, sign-varying vector (contains every mode generically)
		v.resize(n);
		for (size_t i = 0; i < n; ++i)
			v[i] = std::sin(1.0 + 2.3999632 * double(i));
	}
	for (size_t i = 0; i < n; ++i)
		if (s[i] == 0.) v[i] = 0.; // blocked or immovable dofs take no part
	auto norm = [](const std::vector<double>& a) {
		double q = 0.;
		for (double x : a)
			q += x * x;
		return std::sqrt(q);
	};
	Estimate est { 0., 0., 0, false };
	double   nv = norm(v);
	if (nv == 0.) return est;
	for (double& x : v)
		x /= nv;
	double lambda = -1.;
	for (int k = 0; k < std::max(1, maxSweeps); ++k) {
		apply(v, w, false);
		double q = 0.;
		for (size_t i = 0; i < n; ++i)
			q += v[i] * w[i];
		est.sweeps = k + 1;
		const double nw = norm(w);
		if (nw == 0.) break;
		for (size_t i = 0; i < n; ++i)
			v[i] = w[i] / nw;
		if (lambda > 0. && std::fabs(q - lambda) <= tol * q) {
			est.converged = true;
			lambda        = q;
			break;
		}
		lambda = q;
	}
	est.lambda = std::max(lambda, 0.);
	apply(v, w, true);
	for (size_t i = 0; i < n; ++i)
		est.dampingC += v[i] * w[i];
	return est;
}

} // namespace nsd
