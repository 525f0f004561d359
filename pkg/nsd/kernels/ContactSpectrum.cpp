// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "ContactSpectrum.hpp"
#include <algorithm>
#include <cmath>
#include <limits>
#ifdef _OPENMP
#include <omp.h>
// a loop over the team of this estimate (prepare: 1 below ContactSpectrum::parallelTerms terms)
#define NSD_PARALLEL_FOR _Pragma("omp parallel for schedule(static) num_threads(team)")
#else
#define NSD_PARALLEL_FOR
#endif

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
	// (with R1, R2 = R^T of a body's principal frame, its rotational entries R^T (a x e): ContactSpectrum::setFrame)
	inline Vec rotated(const double* Rt, const Vec& x)
	{
		if (!Rt) return x;
		return { Rt[0] * x[0] + Rt[1] * x[1] + Rt[2] * x[2], Rt[3] * x[0] + Rt[4] * x[1] + Rt[5] * x[2], Rt[6] * x[0] + Rt[7] * x[1] + Rt[8] * x[2] };
	}
	template <int D> struct W {
		double w1[D], w2[D];
		W(const SpectralContact& k, const Vec& e, const double* R1, const double* R2)
		{
			for (int a = 0; a < 3; ++a) {
				w1[a] = e[a];
				w2[a] = -e[a];
			}
			if constexpr (D == 6) {
				const Vec c1 = rotated(R1, cross(k.a1, e)), c2 = rotated(R2, cross(k.a2, e));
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
	dofs     = dofsPerBody;
	prepared = termsValid = weighted = false;
	s.assign(size_t(nBodies) * dofs, 0.);
	frameOf.clear();
	frames.clear();
}

void ContactSpectrum::setFrame(int body, const std::array<double, 9>& Rt)
{
	if (frameOf.empty()) frameOf.assign(s.size() / size_t(dofs), -1);
	frameOf[size_t(body)] = int(frames.size());
	frames.push_back(Rt);
}

template <int D, class F> void ContactSpectrum::eachTerm(const SpectralContact& k, F f) const
{
	const double* s1 = &s[size_t(k.body1) * D];
	const double* s2 = &s[size_t(k.body2) * D];
	const double* R1 = nullptr;
	const double* R2 = nullptr;
	if (D == 6 && !frameOf.empty()) {
		if (frameOf[size_t(k.body1)] >= 0) R1 = frames[size_t(frameOf[size_t(k.body1)])].data();
		if (frameOf[size_t(k.body2)] >= 0) R2 = frames[size_t(frameOf[size_t(k.body2)])].data();
	}
	auto one = [&](const W<D>& w, double kk, double cc) {
		Term<D> t;
		t.o1     = k.body1 * D;
		t.o2     = k.body2 * D;
		t.kk     = kk;
		t.cc     = cc;
		double q = 0.;
		for (int a = 0; a < D; ++a) {
			t.sw1[a] = s1[a] * w.w1[a];
			t.sw2[a] = s2[a] * w.w2[a];
			q += std::fabs(t.sw1[a]) + std::fabs(t.sw2[a]);
		}
		f(t, q);
	};
	one(W<D>(k, k.n, R1, R2), k.kn, k.cn);
	if constexpr (D == 6) {
		if (k.ks == 0. && k.cs == 0.) return;
		Vec t1, t2;
		tangents(k.n, t1, t2);
		one(W<D>(k, t1, R1, R2), k.ks, k.cs);
		one(W<D>(k, t2, R1, R2), k.ks, k.cs);
	}
}

template <int D> void ContactSpectrum::buildT()
{
	// Each direction's S w (the mass scaling applied to the map w) is the same in every sweep: built once
	// per estimate, with the Gershgorin rows, so that a sweep streams over the terms (no tangents, crosses
	// or frames recomputed). The same operations in the same order as a sweep that built them itself.
	const size_t          n     = s.size();
	std::vector<Term<D>>& terms = termsOf<D>();
	if constexpr (D == 3) std::vector<Term<6>>().swap(terms6); // back to 3 dofs: the 6-dof terms' memory goes
	if (team > 1) {
		buildTThreaded<D>();
		return;
	}
	rowK.assign(n, 0.);
	rowC.assign(n, 0.);
	terms.clear();
	for (const SpectralContact* kp : c)
		eachTerm<D>(*kp, [&](const Term<D>& t, double q) {
			double* g1 = &rowK[size_t(t.o1)];
			double* g2 = &rowK[size_t(t.o2)];
			double* h1 = &rowC[size_t(t.o1)];
			double* h2 = &rowC[size_t(t.o2)];
			for (int a = 0; a < D; ++a) {
				g1[a] += t.kk * q * std::fabs(t.sw1[a]);
				g2[a] += t.kk * q * std::fabs(t.sw2[a]);
				h1[a] += t.cc * q * std::fabs(t.sw1[a]);
				h2[a] += t.cc * q * std::fabs(t.sw2[a]);
			}
			terms.push_back(t);
		});
}

template <int D> void ContactSpectrum::buildTThreaded()
{
	// The terms built in parallel over the contacts, each into its own slots; each Gershgorin row gathered
	// over its body's contacts in their order: the terms the serial scatter adds into it, in its order - the
	// same sums to the last bit.
	const size_t          n = s.size(), nc = c.size(), nb = n / size_t(D);
	std::vector<Term<D>>& terms = termsOf<D>();
	buildRows();
	size_t nt = nc;
	if constexpr (D == 6) { // 1 term a contact without tangential stiffness and damping, else 3
		termStart.resize(nc + 1);
		nt = 0;
		for (size_t j = 0; j < nc; ++j) {
			termStart[j] = nt;
			nt += (c[j]->ks == 0. && c[j]->cs == 0.) ? 1 : 3;
		}
		termStart[nc] = nt;
	}
	terms.resize(nt);
	termQ.resize(nt);
	rowK.resize(n);
	rowC.resize(n);
#ifdef _OPENMP
#pragma omp parallel num_threads(team)
#endif
	{
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
		for (long j = 0; j < long(nc); ++j) {
			size_t t = D == 6 ? termStart[size_t(j)] : size_t(j);
			eachTerm<D>(*c[size_t(j)], [&](const Term<D>& T, double q) {
				terms[t]   = T;
				termQ[t++] = q;
			});
		}
		// (the loop's end: every term built before a row reads it)
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
		for (long b = 0; b < long(nb); ++b) {
			double g[D] = {}, h[D] = {};
			for (size_t e = rowStart[size_t(b)]; e < rowStart[size_t(b) + 1]; ++e) {
				const size_t j      = rowEntry[e] >> 1;
				const bool   second = rowEntry[e] & 1;
				const size_t t1     = D == 6 ? termStart[j + 1] : j + 1;
				for (size_t t = D == 6 ? termStart[j] : j; t < t1; ++t) {
					const Term<D>& T  = terms[t];
					const double*  sw = second ? T.sw2 : T.sw1;
					const double   kq = T.kk * termQ[t], cq = T.cc * termQ[t]; // (kk q) |S w|, as the scatter
					for (int a = 0; a < D; ++a) {
						g[a] += kq * std::fabs(sw[a]);
						h[a] += cq * std::fabs(sw[a]);
					}
				}
			}
			for (int a = 0; a < D; ++a) {
				rowK[size_t(b) * D + size_t(a)] = g[a];
				rowC[size_t(b) * D + size_t(a)] = h[a];
			}
		}
	}
}

void ContactSpectrum::buildRows()
{
	// each body's contacts in their order (serial: O(contacts + bodies))
	const size_t nb = s.size() / size_t(dofs), nc = c.size();
	rowStart.assign(nb + 1, 0);
	for (const SpectralContact* k : c) {
		++rowStart[size_t(k->body1) + 1];
		++rowStart[size_t(k->body2) + 1];
	}
	for (size_t i = 0; i < nb; ++i)
		rowStart[i + 1] += rowStart[i];
	rowEntry.resize(2 * nc);
	bucket.assign(rowStart.begin(), rowStart.end() - 1); // the cursors
	for (size_t j = 0; j < nc; ++j) {
		rowEntry[bucket[size_t(c[j]->body1)]++] = 2 * j;
		rowEntry[bucket[size_t(c[j]->body2)]++] = 2 * j + 1;
	}
}

template <int D> void ContactSpectrum::activeBodies()
{
	active.clear();
	if (team > 1) { // the bodies some contact touches: those with a row
		for (size_t b = 0; b + 1 < rowStart.size(); ++b)
			if (rowStart[b + 1] > rowStart[b]) active.push_back(b * D);
		return;
	}
	touched.assign(s.size() / size_t(D), 0);
	for (const Term<D>& t : termsOf<D>()) {
		touched[size_t(t.o1 / D)] = 1;
		touched[size_t(t.o2 / D)] = 1;
	}
	for (size_t b = 0; b < touched.size(); ++b)
		if (touched[b]) active.push_back(b * D);
}

void ContactSpectrum::activeBlocks()
{
	// per block of blockBodies bodies, its first entry of active (ascending)
	const size_t nblocks = blockCount(), per = blockBodies * size_t(dofs);
	blockActive.assign(nblocks + 1, active.size());
	size_t k = 0;
	for (size_t b = 0; b < nblocks; ++b) {
		while (k < active.size() && active[k] < b * per)
			++k;
		blockActive[b] = k;
	}
}

// (not loop-vectorised: with the accumulators a vector GCC 12 emulates strided loads, 1.6x the instructions of a
// scalar loop)
template <int K, class F> __attribute__((optimize("no-tree-loop-vectorize"))) void ContactSpectrum::sumDofs(bool all, F&& f, double* out)
{
	// the accumulators local, so that they stay in registers across the stores f makes
	if (!blocked) {
		double acc[K] = {};
		forDofs(all, [&](size_t i) { f(i, acc); });
		std::copy(acc, acc + K, out);
		return;
	}
	// blocks whose bounds depend on the size only, never on the team (on one thread: a pass over the dofs costs
	// less than a parallel region's start and end on a loaded machine)
	double       sum[K] = {};
	const size_t per    = blockBodies * size_t(dofs), n = s.size();
	for (size_t b = 0; b < blockCount(); ++b) {
		double acc[K] = {};
		if (all)
			for (size_t i = b * per, end = std::min(n, (b + 1) * per); i < end; ++i)
				f(i, acc);
		else
			for (size_t k = blockActive[b]; k < blockActive[b + 1]; ++k)
				for (size_t i = active[k]; i < active[k] + size_t(dofs); ++i)
					f(i, acc);
		for (int j = 0; j < K; ++j)
			sum[j] += acc[j];
	}
	std::copy(sum, sum + K, out);
}

namespace {
	// an entry of S w, or its magnitude (the sweep of |K~|, |C~|: weightedBounds)
	template <bool Abs> inline double entry(double x) { return Abs ? std::fabs(x) : x; }
}

template <int D, bool Abs> void ContactSpectrum::sweepT(const std::vector<double>& x, bool all)
{
	const size_t n = s.size();
	if (team > 1) {
		sweepTThreaded<D, Abs>(x, all);
		return;
	}
	if (all) {
		yK.assign(n, 0.);
		yC.assign(n, 0.);
	} else
		for (const size_t o : active)
			for (size_t a = 0; a < size_t(D); ++a)
				yK[o + a] = yC[o + a] = 0.;
	// S w projected on x, scattered back with the stiffness and damping coefficients
	for (const Term<D>& t : termsOf<D>()) {
		const double* x1 = &x[size_t(t.o1)];
		const double* x2 = &x[size_t(t.o2)];
		double        p  = 0.;
		for (int a = 0; a < D; ++a)
			p += entry<Abs>(t.sw1[a]) * x1[a] + entry<Abs>(t.sw2[a]) * x2[a];
		// (kk p) sw, as a sweep that computed sw itself: the same roundings; hoisted, as the stores into
		// yK and yC may alias the term for all the compiler knows
		const double kp = t.kk * p, cp = t.cc * p;
		double*      k1 = &yK[size_t(t.o1)];
		double*      k2 = &yK[size_t(t.o2)];
		double*      c1 = &yC[size_t(t.o1)];
		double*      c2 = &yC[size_t(t.o2)];
		for (int a = 0; a < D; ++a) {
			k1[a] += kp * entry<Abs>(t.sw1[a]);
			k2[a] += kp * entry<Abs>(t.sw2[a]);
			c1[a] += cp * entry<Abs>(t.sw1[a]);
			c2[a] += cp * entry<Abs>(t.sw2[a]);
		}
	}
}

template <int D, bool Abs> void ContactSpectrum::sweepTThreaded(const std::vector<double>& x, bool all)
{
	// each row gathered over its body's terms in the order the serial scatter adds them, each term's projection
	// computed again for each of its two bodies (the same expression: the same value): one parallel loop, no
	// barrier inside a sweep
	const std::vector<Term<D>>& terms = termsOf<D>();
	yK.resize(s.size());
	yC.resize(s.size());
	auto row = [&](size_t b) {
		double k[D] = {}, d[D] = {};
		for (size_t e = rowStart[b]; e < rowStart[b + 1]; ++e) {
			const size_t j      = rowEntry[e] >> 1;
			const bool   second = rowEntry[e] & 1;
			const size_t t1     = D == 6 ? termStart[j + 1] : j + 1;
			for (size_t t = D == 6 ? termStart[j] : j; t < t1; ++t) {
				const Term<D>& T  = terms[t];
				const double*  x1 = &x[size_t(T.o1)];
				const double*  x2 = &x[size_t(T.o2)];
				double         p  = 0.;
				for (int a = 0; a < D; ++a)
					p += entry<Abs>(T.sw1[a]) * x1[a] + entry<Abs>(T.sw2[a]) * x2[a];
				const double  kp = T.kk * p, cp = T.cc * p;
				const double* sw = second ? T.sw2 : T.sw1;
				for (int a = 0; a < D; ++a) {
					k[a] += kp * entry<Abs>(sw[a]);
					d[a] += cp * entry<Abs>(sw[a]);
				}
			}
		}
		for (int a = 0; a < D; ++a) {
			yK[b * D + size_t(a)] = k[a];
			yC[b * D + size_t(a)] = d[a];
		}
	};
	if (all) {
		NSD_PARALLEL_FOR
		for (long b = 0; b < long(s.size() / size_t(D)); ++b)
			row(size_t(b));
	} else {
		NSD_PARALLEL_FOR
		for (long k = 0; k < long(active.size()); ++k)
			row(active[size_t(k)] / size_t(D));
	}
}

namespace {
	// root h > 0 of a h^2 + 2 c h = 4, written without cancellation (a > 0 or c > 0)
	double dampedRoot(double a, double c) { return 4. / (c + std::sqrt(c * c + 4. * a)); }
	// a fixed, sign-varying sequence over the dofs: the cold-start vector, and the floor's signs
	double coldStartEntry(size_t i) { return std::sin(1.0 + 2.3999632 * double(i)); }
}

std::size_t ContactSpectrum::contactCount() const
{
	std::size_t n = 0;
	for (const auto& p : parts)
		n += p.size();
	return n;
}

void ContactSpectrum::orderContacts()
{
	auto before = [](const SpectralContact& a, const SpectralContact& b) { return a.body1 < b.body1 || (a.body1 == b.body1 && a.body2 < b.body2); };
	// counting sort by body1 (stable), then by body2 within each body1 by insertion (a few contacts each)
	const size_t nb = s.size() / size_t(dofs);
	bucket.assign(nb + 1, 0);
	for (const auto& p : parts)
		for (const SpectralContact& k : p)
			++bucket[size_t(k.body1) + 1];
	for (size_t i = 0; i < nb; ++i)
		bucket[i + 1] += bucket[i];
	// the contacts stay where the parts hold them: only pointers are sorted (a copy of every contact, and
	// swaps of whole contacts, cost more than the sweeps on a large bed at rest)
	c.resize(bucket[nb]);
	for (const auto& p : parts)
		for (const SpectralContact& k : p)
			c[bucket[size_t(k.body1)]++] = &k;
	if (team == 1) {
		for (size_t i = 1; i < c.size(); ++i)
			for (size_t j = i; j > 0 && before(*c[j], *c[j - 1]); --j)
				std::swap(c[j], c[j - 1]);
		return;
	}
	// the same, a body1's contacts (bucket[b - 1] .. bucket[b] now) at a time: no contact moves past another body1
	NSD_PARALLEL_FOR
	for (long b = 0; b < long(nb); ++b) {
		const size_t first = b == 0 ? 0 : bucket[size_t(b) - 1];
		for (size_t i = first + 1; i < bucket[size_t(b)]; ++i)
			for (size_t j = i; j > first && before(*c[j], *c[j - 1]); --j)
				std::swap(c[j], c[j - 1]);
	}
}

void ContactSpectrum::ownRows()
{
	const size_t n = s.size();
	own.clear();
	if (dist) {
		own.resize(n);
		for (size_t b = 0; b < n / size_t(dofs); ++b) // asked once per body, not per dof
			std::fill_n(own.begin() + std::ptrdiff_t(b * size_t(dofs)), dofs, char(dist->owns(int(b))));
	}
}

bool ContactSpectrum::startVector()
{
	const size_t n = s.size();
	// a cold start anywhere is one everywhere: all processes must take the same path
	const bool coldStart = reducedMax(v.size() != n ? 1. : 0.) > 0.;
	if (coldStart) { // a fixed, sign-varying vector (contains every mode generically)
		v.resize(n);
		forDofs(true, [&](size_t i) { v[i] = coldStartEntry(i); });
	}
	// No dof may keep an exactly zero entry: a pair of bodies that has just come into contact away from the
	// rest (an impactor and a sphere it knocked off) would form a mode the iteration never sees.
	double sums[2];
	sumDofs<2>(
	        true,
	        [&](size_t i, double* acc) {
		        if (owned(i)) {
			        acc[0] += v[i] * v[i];
			        acc[1] += 1.;
		        }
	        },
	        sums);
	if (dist) dist->sum(sums, 2);
	const double floor = 1e-2 * std::sqrt(sums[0] / std::max(sums[1], 1.));
	if (floorSign.size() != n) { // the floor's signs, fixed per dof (a sin per small entry would be costly)
		floorSign.resize(n);
		forDofs(true, [&](size_t i) { floorSign[i] = coldStartEntry(i) >= 0.; });
	}
	forDofs(true, [&](size_t i) {
		if (s[i] == 0.) v[i] = 0.; // blocked or immovable dofs take no part
		else if (std::fabs(v[i]) < floor)
			v[i] = floorSign[i] ? floor : -floor;
	});
	return coldStart;
}

double ContactSpectrum::normalise(std::vector<double>& x)
{
	double nn;
	sumDofs<1>(
	        true,
	        [&](size_t i, double* acc) {
		        if (owned(i)) acc[0] += x[i] * x[i];
	        },
	        &nn);
	nn = reducedSum(nn);
	if (nn > 0.) {
		const double norm = std::sqrt(nn);
		forDofs(true, [&](size_t i) { x[i] /= norm; });
	}
	return nn;
}

template <bool Abs> void ContactSpectrum::sweepOf(std::vector<double>& x, bool all)
{
	if (dist) dist->exchange(x, dofs); // (the copies' entries from their owners)
	if (dofs == 6) sweepT<6, Abs>(x, all);
	else
		sweepT<3, Abs>(x, all);
}

void ContactSpectrum::sweep(bool all) { sweepOf<false>(v, all); }

bool ContactSpectrum::weightedRows(const std::vector<double>* x, const std::vector<double>& rk, const std::vector<double>& rc, double& lambda,
                                   double& dtBound)
{
	// the largest ratio of K~'s rows over the own rows; the smallest per-row root as the largest of its negatives (0:
	// none); the rows of the active bodies only (the others are 0). A row with terms and no weight bounds nothing.
	// (m[1] starts at -inf: no root yet; m[2]: a row that bounds nothing, so no bound at all)
	double m[3] = { 0., -std::numeric_limits<double>::infinity(), 0. };
	forDofs(false, [&](size_t i) {
		if (!owned(i) || !(rowK[i] > 0. || rowC[i] > 0.)) return;
		const double w = x ? (*x)[i] : 1.;
		const double a = rk[i] / w, c = rc[i] / w;
		const double h = dampedRoot(a, c);
		if (!(w > 0. && std::isfinite(a) && std::isfinite(c) && h > 0.)) {
			m[2] = 1.;
			return;
		}
		m[0] = std::max(m[0], a);
		m[1] = std::max(m[1], -h);
	});
	if (dist) dist->max(m, 3);
	if (std::isinf(m[1])) m[1] = 0.;
	lambda  = m[0];
	dtBound = -m[1];
	return m[2] == 0. && std::isfinite(lambda) && std::isfinite(dtBound);
}

void ContactSpectrum::weightedBounds()
{
	// For any weights x > 0 on the rows, lambda_max(B) <= rho(|B|) <= max_i (|B| x)_i / x_i (Wielandt, then
	// Collatz-Wielandt; B symmetric, |B| entrywise), and the sum of the terms' magnitudes bounds |B| entrywise. x = 1
	// gives the Gershgorin rows; each x <- |B(h)| x (h the bound's own root) moves it toward the Perron vector of
	// |B(h)|, where the bound is rho(|B|): every iterate is a bound, the best one is kept (docs/physics.md §8).
	weighted = true;
	wgt.resize(s.size());
	const std::vector<double>* k = &rowK; // |K~| x and |C~| x of the last weights (x = 1: the rows)
	const std::vector<double>* c = &rowC;
	for (int sweep = 0; sweep < WEIGHT_SWEEPS && certified.dtBound > 0.; ++sweep) {
		// the next weights over their largest entry (the ratios do not depend on the scale)
		const double h    = certified.dtBound;
		double       zmax = 0.;
		// (the dofs of the bodies some term touches: no term reads the others, no row of theirs is read)
		forDofs(false, [&](size_t i) {
			wgt[i] = h * h * (*k)[i] + 2. * h * (*c)[i];
			if (owned(i)) zmax = std::max(zmax, wgt[i]);
		});
		zmax = reducedMax(zmax);
		if (!(zmax > 0. && std::isfinite(zmax))) break;
		forDofs(false, [&](size_t i) { wgt[i] /= zmax; });
		sweepOf<true>(wgt, yK.size() != s.size() || yC.size() != s.size()); // (the active bodies' rows, once sized)
		double lambda, dtBound;
		if (!weightedRows(&wgt, yK, yC, lambda, dtBound)) break;
		++certified.sweeps;
		certified.gershgorin = std::min(certified.gershgorin, lambda);
		certified.dtBound    = std::max(certified.dtBound, dtBound);
		k                    = &yK;
		c                    = &yC;
	}
}

void ContactSpectrum::rowBounds(Estimate& est) const
{
	est.gershgorin         = plain.gershgorin;
	est.dtBound            = plain.dtBound;
	est.weightedGershgorin = certified.gershgorin;
	est.weightedDtBound    = certified.dtBound;
	est.boundSweeps        = certified.sweeps;
}

void ContactSpectrum::seedStiffestRow(double rowSum)
{
	// the stiffest row of all processes: its owner seeds it
	for (size_t i = 0; i < s.size(); ++i)
		if (owned(i) && rowK[i] == rowSum) {
			v[i] += v[i] >= 0. ? 1. : -1.; // |v| = 1: the row gets the vector's weight, sign kept
			break;
		}
	normalise(v);
}

bool ContactSpectrum::quotientStep(Estimate& est, bool all)
{
	double ac[2];
	sumDofs<2>(
	        all,
	        [&](size_t i, double* acc) {
		        if (!owned(i)) return;
		        acc[0] += v[i] * yK[i];
		        acc[1] += v[i] * yC[i];
	        },
	        ac);
	if (dist) dist->sum(ac, 2);
	const double a = std::max(ac[0], 0.);
	const double c = std::max(ac[1], 0.);
	est.lambda     = a;
	if (!(a > 0. || c > 0.)) return false; // nothing stiff along v
	const double         h = dampedRoot(a, c);
	std::vector<double>& y = yB;
	y.resize(s.size());
	double ny;
	sumDofs<1>(
	        all,
	        [&](size_t i, double* acc) {
		        y[i] = h * h * yK[i] + 2. * h * yC[i];
		        if (owned(i)) acc[0] += y[i] * y[i];
	        },
	        &ny);
	ny           = reducedSum(ny);
	est.dt       = h;
	est.residual = std::sqrt(std::max(ny - 16., 0.)) / 4.; // v.y = 4 and |v| = 1
	ny           = std::sqrt(ny);
	forDofs(all, [&](size_t i) { v[i] = y[i] / ny; });
	return true;
}

void ContactSpectrum::prepare()
{
	// the path from the size of the estimate: the sums' order never depends on the number of threads
	const size_t work = contactCount() * (dofs == 6 ? 3 : 1);
	blocked           = work >= parallelTerms;
#ifdef _OPENMP
	team = blocked ? std::max(1, std::min(omp_get_max_threads(), int(work / parallelTerms) + 1)) : 1;
#else
	team = 1;
#endif
	ownRows(); // (the rows of this process, for the bodies of this estimate)
	orderContacts();
	if (dofs == 6) {
		buildT<6>();
		activeBodies<6>();
	} else {
		buildT<3>();
		activeBodies<3>();
	}
	if (blocked) activeBlocks();
	// the plain rows until weightedBounds
	if (!weightedRows(nullptr, rowK, rowC, plain.gershgorin, plain.dtBound)) { // a row that bounds nothing: no bound
		plain.gershgorin = std::numeric_limits<double>::infinity();
		plain.dtBound    = 0.;
	}
	certified  = plain;
	weighted   = false;
	termsValid = true;
	prepared   = true;
}

ContactSpectrum::Estimate ContactSpectrum::certifiedOnly() const
{
	Estimate est { 0., 0., 0., 0., 0., 0, false, false, false, team };
	rowBounds(est);
	return est;
}

ContactSpectrum::Estimate ContactSpectrum::weightedAgain()
{
	if (!termsValid) prepare();
	if (!weighted) weightedBounds();
	return certifiedOnly();
}

ContactSpectrum::Estimate ContactSpectrum::bounds(bool weighting)
{
	if (!prepared) prepare();
	if (weighting && !weighted) weightedBounds();
	return certifiedOnly();
}

ContactSpectrum::Estimate ContactSpectrum::powerIteration(int maxSweeps, double tol, double residualTol, double seedAbove)
{
	if (!prepared) prepare();
	prepared = false; // the next estimate reads the contacts again
	Estimate est { 0., 0., 0., 0., 0., 0, false, false, startVector(), team };
	if (normalise(v) == 0.) return est;
	// the later sweeps over the active bodies only where they are at most half the dofs: over nearly all of them
	// (a bed) the contiguous loops cost less than the blocks
	const bool sparse = 2 * active.size() * size_t(dofs) <= s.size();
	// Warm start from the previous update's vector; convergence is judged between two sweeps of this
	// update only: a new stiff, localised mode (an impact) hardly shows in the first sweep's quotient.
	double hPrev = -1.;
	for (int k = 0; k < std::max(2, maxSweeps); ++k) {
		const bool all = k == 0 || !sparse; // every dof in the first sweep (see active)
		sweep(all);
		if (k == 0) rowBounds(est);
		est.sweeps = k + 1;
		if (!quotientStep(est, all)) break;
		if (k == 0 && seedAbove > 0. && est.gershgorin > seedAbove * est.lambda) {
			seedStiffestRow(est.gershgorin);
			est.seeded = true;
			hPrev      = -1.; // the estimate so far is of another vector
			continue;
		}
		const bool done = hPrev > 0. && std::fabs(est.dt - hPrev) <= tol * est.dt && est.residual <= residualTol;
		hPrev           = est.dt;
		est.converged   = done;
		if (done) break;
	}
	// not converged: the bound stands for the limit, the weighted one (yK, yC are scratch now)
	if (!est.converged && !weighted) {
		weightedBounds();
		rowBounds(est);
	}
	return est;
}

} // namespace nsd
