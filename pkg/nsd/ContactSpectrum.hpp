// Largest eigenvalue of the linearised contact stiffness A = M^-1/2 K M^-1/2 of a DEM scene, free of YADE:
// a guaranteed upper bound (Gershgorin) and a near-exact estimate (power iteration, warm-started).
// Matrix-free: each contact contributes k*w*w^T per direction, with w the map from the two bodies'
// generalised displacements to the relative displacement at the contact along that direction.
#pragma once
#include <array>
#include <vector>

namespace nsd {

struct SpectralContact {
	int                   body1, body2; // indices into the body arrays (-1: immovable partner)
	std::array<double, 3> n;            // unit normal, from body 1 to body 2
	double                kn, ks;       // tangent stiffnesses (ks used only with rotations)
	double                cn, cs;       // linearised dashpot coefficients
	double                r1, r2;       // lever arms from the centres to the contact point along n
};

class ContactSpectrum {
public:
	// dofsPerBody: 3 (translations) or 6 (translations and rotations, when friction is active).
	explicit ContactSpectrum(int dofsPerBody = 3)
	        : dofs(dofsPerBody)
	{
	}
	int  dofsPerBody() const { return dofs; }
	// Size the body arrays for nBodies bodies (all zero); fill scale()[body*dofs + c] = 1/sqrt(mass or
	// inertia), leaving 0 for blocked dofs and immovable bodies. contacts() is filled separately.
	void                         reset(int nBodies, int dofsPerBody);
	std::vector<double>&         scale() { return s; }
	std::vector<SpectralContact>& contacts() { return c; }

	// y = A x (stiffness) or y = M^-1/2 C M^-1/2 x (damping)
	void   apply(const std::vector<double>& x, std::vector<double>& y, bool damping) const;
	// Gershgorin upper bound of the largest eigenvalue (max absolute row sum; row sums of the contact
	// terms, which bound those of the assembled matrix)
	double gershgorin(bool damping) const;

	struct Estimate {
		double lambda;    // Rayleigh quotient after the last sweep (a lower bound of the largest eigenvalue)
		double dampingC;  // v^T C~ v of the same unit vector: 2*zeta*omega of that mode
		int    sweeps;    // sweeps used
		bool   converged; // relative change of lambda below tol
	};
	// Power iteration from the vector kept from the previous call (when sizes match), at most maxSweeps.
	Estimate powerIteration(int maxSweeps, double tol);

private:
	int                          dofs;
	std::vector<double>          s;
	std::vector<SpectralContact> c;
	std::vector<double>          v, w; // eigenvector estimate (kept between calls) and work vector
};

} // namespace nsd
