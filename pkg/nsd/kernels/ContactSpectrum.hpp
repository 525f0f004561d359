// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Largest eigenvalue of the linearised contact stiffness A = M^-1/2 K M^-1/2 of a DEM scene, free of YADE:
// a guaranteed upper bound (Gershgorin rows, weighted) and a near-exact estimate (power iteration, warm-started).
// Matrix-free: each contact contributes k*w*w^T per direction, with w the map from the two bodies'
// generalised displacements to the relative displacement at the contact along that direction. Each
// direction's mass-scaled S w is built once per estimate, with the Gershgorin row sums; every sweep then
// streams over them for K~x and C~x. Without rotations (frictionless scenes of spheres) the 3 dofs of the
// normal direction alone are used.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

namespace nsd {

struct SpectralContact {
	int                   body1, body2; // indices into the body arrays
	std::array<double, 3> n;            // unit normal, from body 1 to body 2
	double                kn, ks;       // tangent stiffnesses (ks used only with rotations)
	double                cn, cs;       // linearised dashpot coefficients
	std::array<double, 3> a1, a2;       // lever arms: contact point minus each body's centre
};

// A scene split over processes (YADE's MPI subdomains): each process holds its own bodies, copies of the
// neighbours' bodies they touch, and every contact of its own bodies, so that the rows of K~ of its own
// bodies are complete there. With a Distribution the iteration sums and maximises over the own rows only,
// reduces over the processes, and takes the copies' vector entries from their owners before each sweep:
// every process iterates on the same global vector and gets the same estimate (the serial one, up to the
// order of the sums).
class Distribution {
public:
	virtual ~Distribution()                                         = default;
	virtual bool owns(int body) const                               = 0;
	virtual void sum(double* x, int n)                              = 0; // in place, over all processes
	virtual void max(double* x, int n)                              = 0; // in place, over all processes
	virtual void exchange(std::vector<double>& x, int dofsPerBody) = 0; // the copies' entries from their owners
};

class ContactSpectrum {
public:
	// nullptr (default): one process holds the whole scene
	void setDistribution(Distribution* d) { dist = d; }
	// Size the body arrays for nBodies bodies with dofsPerBody = 3 (translations) or 6 (and rotations),
	// all zero; then fill scale()[body*dofs + c] = 1/sqrt(mass or inertia), leaving 0 for blocked dofs and
	// immovable bodies. The contacts are filled separately, into contactParts().
	void                 reset(int nBodies, int dofsPerBody);
	// A body whose rotational dofs are rotations about its own principal axes (its inertia is principal
	// there, and its integrator uses the full R diag(I) R^T): Rt = R^T row-major, mapping a global rotation
	// to those axes, so that a contact's coupling (a x e).theta becomes (R^T (a x e)).theta' and scale()
	// holds 1/sqrt(I_i) of the principal inertias. Bodies without a frame (spheres) use the global axes.
	void                 setFrame(int body, const std::array<double, 9>& Rt);
	int                  dofsPerBody() const { return dofs; }
	std::vector<double>& scale() { return s; }
	// The contacts, in any number of parts and any order (e.g. one part per thread that collected them,
	// swapped in without a copy); powerIteration orders them in a fixed order.
	std::vector<std::vector<SpectralContact>>& contactParts() { return parts; }
	std::size_t                                contactCount() const;

	// The leapfrog's exact limit is the dt at which lambda_max(dt^2 K~ + 2 dt C~) = 4 (K~, C~ the mass-scaled
	// stiffness and dashpot matrices; yade_nsd.stability), for any mix of damping. The iteration works on
	// B(h) = h^2 K~ + 2h C~ with h updated each sweep from the Rayleigh quotients a = v.K~v, c = v.C~v
	// (a h^2 + 2 c h = 4): at its fixed point v is the top eigenvector of B(h) and h the limit. The quotient
	// bounds lambda_max(B) from below, so h approaches the limit from above: it is an estimate, not a bound.
	struct Estimate {
		double lambda;      // a = v.K~v of the last vector (a lower bound of the largest eigenvalue of K~)
		double dt;          // the damped limit estimate h (0 if nothing is stiff)
		double residual;    // |B(h) v - 4 v| / 4 of the last sweep
		double gershgorin;  // upper bound of the largest eigenvalue of K~ (max row sum)
		double dtBound;     // certified lower bound of the damped limit: the smallest per-row root of
		                    // h^2 rowK_i + 2h rowC_i = 4 (Gershgorin on B(h))
		int    sweeps;      // sweeps used
		bool   converged;   // relative change of h between the last two sweeps below tol and residual below residualTol
		bool   seeded;      // the vector was seeded at the stiffest Gershgorin row (see powerIteration)
		bool   coldStart;   // no vector of this size was kept: started from a fixed one
		int    threads = 1; // OpenMP threads the estimate ran on (1 below parallelTerms)
		// the same bounds from the rows weighted by boundSweeps sweeps of |B| (weightedBounds; 0 sweeps: the plain ones)
		double weightedGershgorin = 0., weightedDtBound = 0.;
		int    boundSweeps = 0;
	};
	// The contacts are first gathered from their parts in the order of their bodies (body1, then body2;
	// O(contacts + bodies)), so that every sum - a row of K~x, of the Gershgorin bound - adds the same terms
	// in the same order however they were split and ordered (threads of InteractionLoop, history of the
	// interaction container): the estimate is a function of the set of contacts, to the last bit.
	// Iteration from the vector kept from the previous call (when the size matches), at least 2 and at most
	// maxSweeps sweeps, until it converges. If seedAbove > 0 and the first sweep's ratio of the Gershgorin bound
	// to the quotient exceeds it - a new stiff mode the warm start hardly contains, which for a localised mode
	// sits where the Gershgorin row is largest - that row's unit vector is added to the vector with the
	// vector's own weight and the iteration goes on from there.
	// On OpenMP threads (omp_get_max_threads() at most, one per parallelTerms terms) at and above parallelTerms
	// terms (a contact's 1 direction, or 3 with rotations): the terms, and each row of K~x, C~x and of the
	// Gershgorin bounds gathered over its body's terms in the order the serial scatter adds them; every sum over
	// the dofs is then one of fixed blocks of blockBodies bodies added in block order (on one thread). The
	// estimate is the same to the last bit whatever the number of threads; below parallelTerms the sums run over
	// the dofs in their order.
	static constexpr std::size_t parallelTerms = 4096;
	static constexpr std::size_t blockBodies   = 1024;
	Estimate powerIteration(int maxSweeps, double tol, double residualTol, double seedAbove = 0);
	// The certified part alone (lambda, dt 0; sweeps 0): gershgorin and dtBound from the plain Gershgorin rows (no
	// sweep), and with weighting the weighted ones too: the rows weighted by WEIGHT_SWEEPS sweeps of |B|
	// (weightedBounds; kept for these contacts - an iteration that does not converge makes them). A powerIteration
	// after it on the same contacts uses the terms it built (no second ordering or build).
	Estimate bounds(bool weighting = false);
	// The weighted bounds of the contacts of the last bounds() or powerIteration() (made once; the contacts read again
	// after a reset)
	Estimate weightedAgain();

private:
	Distribution*                dist = nullptr;
	std::vector<char>            own; // per dof: a row of this process (empty: all)
	bool   owned(std::size_t i) const { return own.empty() || own[i]; }
	double reducedSum(double x) { if (dist) dist->sum(&x, 1); return x; }
	double reducedMax(double x) { if (dist) dist->max(&x, 1); return x; }
	int                          dofs = 3;
	std::vector<double>          s;
	std::vector<std::vector<SpectralContact>> parts;
	std::vector<const SpectralContact*>       c;                         // the parts' contacts, ordered (into parts: valid until they change)
	std::vector<int>                          frameOf; // per body: index into frames, -1 none (empty: no body has one)
	std::vector<std::array<double, 9>>        frames;
	std::vector<double>                       v, yK, yC, yB, rowK, rowC; // v: eigenvector estimate, kept between calls
	std::vector<std::size_t>                  bucket;                    // scratch of orderContacts
	std::vector<char>                         floorSign;                 // per dof: the sign an entry below the floor takes
	// the first dof of each body some term touches, ascending: after the first sweep every other entry of v, yK,
	// yC and yB is 0 and stays 0, so the later sweeps read and write these bodies' dofs only (the same sums, the
	// zeros left out: a pour's free-falling bodies, most of a facet box's)
	std::vector<std::size_t>                  active;
	std::vector<char>                         touched; // scratch: per body, whether a term touches it
	template <int D> void activeBodies();
	void                                      activeBlocks();
	void                                      orderContacts();
	// The threaded path (team > 1; the team and blocked fixed by prepare from the size of the estimate):
	// rowStart, rowEntry: per body its contacts (2 j + 1 where it is body2 of c[j]) in their order;
	// termStart: per contact its first term (6 dofs: 1 or 3 terms); termQ: per term its sum of |S w|;
	// blockActive: per block of the sums its first entry of active
	int                                       team    = 1;
	bool                                      blocked = false; // sums in blocks (at and above parallelTerms)
	std::vector<std::size_t>                  rowStart, rowEntry, termStart, blockActive;
	std::vector<double>                       termQ;
	void                                      buildRows();
	std::size_t                               blockCount() const { return (s.size() / std::size_t(dofs) + blockBodies - 1) / blockBodies; }
	// out[0..K) = the sums of f(i, acc) over the dofs (as forDofs): plain below parallelTerms, else per block
	// and the blocks' partials in their order
	template <int K, class F> void sumDofs(bool all, F&& f, double* out);
	bool                                      prepared = false; // terms, rows and active bodies built for the current contacts
	void                                      prepare();
	// the steps of powerIteration: the start vector (returns whether it was a cold start), a unit vector in the
	// own rows' norm (returns its squared norm before), one sweep (yK, yC of v; all: every dof, else the active bodies'), the Gershgorin bounds of the rows, the
	// seed at the stiffest row, and the damped Rayleigh step: h from v's quotients, v = B(h) v / |B(h) v|
	bool   startVector();
	void   ownRows(); // own: per dof, whether this process owns its body (empty without a Distribution)
	double normalise(std::vector<double>& x);
	void   sweep(bool all); // sweepOf the eigenvector estimate v
	// yK = K~x, yC = C~x (Abs: |K~| x, |C~| x of the terms' magnitudes), the copies' entries of x taken first
	template <bool Abs> void sweepOf(std::vector<double>& x, bool all);
	void   rowBounds(Estimate& est) const; // the plain and the weighted bounds of the current terms into est
	Estimate certifiedOnly() const;        // an estimate of those bounds alone (lambda, dt 0; sweeps 0)
	// The certified bounds of the plain rows (prepare) and the weighted ones (weightedBounds; the plain ones until
	// then): gershgorin and dtBound of Estimate; wgt the weights of the last sweep
	struct Certified {
		double gershgorin = 0., dtBound = 0.;
		int    sweeps = 0; // of the weighted rows (0: the plain ones)
	} plain, certified;
	bool                weighted   = false; // certified holds the weighted rows' bounds
	bool                termsValid = false; // the terms are of the current contacts (prepare; reset clears it)
	std::vector<double> wgt;
	static constexpr int WEIGHT_SWEEPS = 3;
	void                weightedBounds();
	// over the own rows with terms: the largest rk_i / x_i (lambda) and the smallest root of h^2 rk_i/x_i + 2h rc_i/x_i = 4
	// (dtBound), x null: weights 1; false where a row with terms has no weight (no bound)
	bool weightedRows(const std::vector<double>* x, const std::vector<double>& rk, const std::vector<double>& rc, double& lambda, double& dtBound);
	void   seedStiffestRow(double rowSum);
	bool   quotientStep(Estimate& est, bool all);
	// f(i) over the dofs: every one (all), else the active bodies' only
	template <class F> void forDofs(bool all, F&& f) const
	{
		if (all)
			for (std::size_t i = 0; i < s.size(); ++i)
				f(i);
		else
			for (const std::size_t o : active)
				for (std::size_t i = o; i < o + std::size_t(dofs); ++i)
					f(i);
	}
	// One direction of one contact: its S w over the D dofs of each body (offsets o1, o2 into the dof
	// arrays) with its stiffness and dashpot coefficients. Built once per estimate (buildT), streamed by
	// every sweep: no per-contact allocation, no geometry recomputed per sweep.
	template <int D> struct Term {
		int    o1, o2;
		double kk, cc;
		double sw1[D], sw2[D];
	};
	std::vector<Term<3>> terms3;
	std::vector<Term<6>> terms6;
	template <int D> std::vector<Term<D>>& termsOf()
	{
		if constexpr (D == 6) return terms6;
		else
			return terms3;
	}
	// the terms of the ordered contacts and the Gershgorin row sums of K~ and C~
	template <int D> void buildT();
	// f(term, q) for each of contact k's terms (its normal; with 6 dofs and a tangential stiffness or damping, its
	// two tangents), in that order, each with its S w and q = sum |S w|: what both builds make of a contact
	template <int D, class F> void eachTerm(const SpectralContact& k, F f) const;
	template <int D> void buildTThreaded();
	// one pass: yK = K~x, yC = C~x (all: every entry set, else those of the active bodies: the rest is 0 already)
	// (Abs: with the magnitudes of S w, |K~| x and |C~| x of the terms' magnitudes: weightedBounds)
	template <int D, bool Abs> void sweepT(const std::vector<double>& x, bool all);
	template <int D, bool Abs> void sweepTThreaded(const std::vector<double>& x, bool all);
};

} // namespace nsd
