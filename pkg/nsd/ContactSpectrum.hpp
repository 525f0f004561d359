// Largest eigenvalue of the linearised contact stiffness A = M^-1/2 K M^-1/2 of a DEM scene, free of YADE:
// a guaranteed upper bound (Gershgorin) and a near-exact estimate (power iteration, warm-started).
// Matrix-free: each contact contributes k*w*w^T per direction, with w the map from the two bodies'
// generalised displacements to the relative displacement at the contact along that direction. One fused
// pass over the contacts gives K~x, C~x and the Gershgorin row sums; without rotations (frictionless
// scenes) a 3-dof pass of the normal direction alone is used.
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

class ContactSpectrum {
public:
	// Size the body arrays for nBodies bodies with dofsPerBody = 3 (translations) or 6 (and rotations),
	// all zero; then fill scale()[body*dofs + c] = 1/sqrt(mass or inertia), leaving 0 for blocked dofs and
	// immovable bodies. The contacts are filled separately, into contactParts().
	void                 reset(int nBodies, int dofsPerBody);
	int                  dofsPerBody() const { return dofs; }
	std::vector<double>& scale() { return s; }
	// The contacts, in any number of parts and any order (e.g. one part per thread that collected them,
	// swapped in without a copy); powerIteration gathers them into contacts() in a fixed order.
	std::vector<std::vector<SpectralContact>>& contactParts() { return parts; }
	std::size_t                                contactCount() const;
	const std::vector<SpectralContact>&        contacts() const { return c; } // as the last powerIteration ordered them

	// The leapfrog's exact limit is the dt at which lambda_max(dt^2 K~ + 2 dt C~) = 4 (K~, C~ the mass-scaled
	// stiffness and dashpot matrices; yade_nsd.stability), for any mix of damping. The iteration works on
	// B(h) = h^2 K~ + 2h C~ with h updated each sweep from the Rayleigh quotients a = v.K~v, c = v.C~v
	// (a h^2 + 2 c h = 4): at its fixed point v is the top eigenvector of B(h) and h the limit. The quotient
	// bounds lambda_max(B) from below, so h approaches the limit from above: it is an estimate, not a bound.
	struct Estimate {
		double lambda;      // a = v.K~v of the last vector (a lower bound of the largest eigenvalue of K~)
		double dampingC;    // c = v.C~v of the same unit vector
		double dt;          // the damped limit estimate h (0 if nothing is stiff)
		double residual;    // |B(h) v - 4 v| / 4 of the last sweep
		double gershgorin;  // upper bound of the largest eigenvalue of K~ (max row sum)
		double gershgorinC; // the same for C~
		double dtBound;     // certified lower bound of the damped limit: the smallest per-row root of
		                    // h^2 rowK_i + 2h rowC_i = 4 (Gershgorin on B(h))
		int    sweeps;      // sweeps used
		bool   converged;   // relative change of h between the last two sweeps below tol and residual below residualTol
		bool   seeded;      // the vector was seeded at the stiffest Gershgorin row (see powerIteration)
		bool   coldStart;   // no vector of this size was kept: started from a fixed one
	};
	// The contacts are first gathered from their parts in the order of their bodies (body1, then body2;
	// O(contacts + bodies)), so that every sum - a row of K~x, of the Gershgorin bound - adds the same terms
	// in the same order however they were split and ordered (threads of InteractionLoop, history of the
	// interaction container): the estimate is a function of the set of contacts, to the last bit.
	// Iteration from the vector kept from the previous call (when the size matches), at least 2 and at most
	// maxSweeps sweeps (all of them if allSweeps). If seedAbove > 0 and the first sweep's ratio of the
	// Gershgorin bound to the quotient exceeds it - a new stiff mode the warm start hardly contains, which
	// for a localised mode sits where the Gershgorin row is largest - that row's unit vector is added to the
	// vector with the vector's own weight and the iteration goes on from there.
	Estimate powerIteration(int maxSweeps, double tol, double residualTol, double seedAbove = 0, bool allSweeps = false);

private:
	int                          dofs = 3;
	std::vector<double>          s;
	std::vector<std::vector<SpectralContact>> parts;
	std::vector<SpectralContact>              c;                         // parts, ordered
	std::vector<double>                       v, yK, yC, yB, rowK, rowC; // v: eigenvector estimate, kept between calls
	std::vector<std::size_t>                  bucket;                    // scratch of orderContacts
	void                                      orderContacts();
	// one pass: yK = K~x, yC = C~x and, if rows, the Gershgorin row sums of K~ and C~
	template <int D> void sweepT(const std::vector<double>& x, bool rows);
};

} // namespace nsd
