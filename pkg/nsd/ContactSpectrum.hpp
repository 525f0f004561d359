// Largest eigenvalue of the linearised contact stiffness A = M^-1/2 K M^-1/2 of a DEM scene, free of YADE:
// a guaranteed upper bound (Gershgorin) and a near-exact estimate (power iteration, warm-started).
// Matrix-free: each contact contributes k*w*w^T per direction, with w the map from the two bodies'
// generalised displacements to the relative displacement at the contact along that direction. One fused
// pass over the contacts gives K~x, C~x and the Gershgorin row sums; without rotations (frictionless
// scenes) a 3-dof pass of the normal direction alone is used.
#pragma once
#include <array>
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
	// immovable bodies. contacts() is filled separately.
	void                          reset(int nBodies, int dofsPerBody);
	int                           dofsPerBody() const { return dofs; }
	std::vector<double>&          scale() { return s; }
	std::vector<SpectralContact>& contacts() { return c; }

	struct Estimate {
		double lambda;     // Rayleigh quotient of the last sweep (a lower bound of the largest eigenvalue)
		double dampingC;   // v^T C~ v of the same unit vector: 2*zeta*omega of that mode
		double gershgorin; // upper bound of the largest eigenvalue of K~
		double gershgorinC; // the same for C~
		int    sweeps;     // sweeps used
		bool   converged;  // relative change of lambda between the last two sweeps below tol
	};
	// Power iteration from the vector kept from the previous call (when the size matches), at least 2 and at
	// most maxSweeps sweeps.
	Estimate powerIteration(int maxSweeps, double tol);

private:
	int                          dofs = 3;
	std::vector<double>          s;
	std::vector<SpectralContact> c;
	std::vector<double>          v, yK, yC, rowK, rowC; // v: eigenvector estimate, kept between calls
	// one pass: yK = K~x, yC = C~x and, if rows, the Gershgorin row sums of K~ and C~
	template <int D> void sweepT(const std::vector<double>& x, bool rows);
};

} // namespace nsd
