// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Python module _nsd_kernels: the NSD physics kernels alone, for fast tests against scipy.
#include "CollisionErrorModel.hpp"
#include "CollisionQuantityModel.hpp"
#include "ContactSpectrum.hpp"
#include "LoadingContact.hpp"
#include "NSDKernels.hpp"
#include <boost/python.hpp>
#include <stdexcept>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace py = boost::python;

static py::tuple normalForce(double d, double ddot, double Kn, double eta, double xi)
{
	const nsd::NormalForce f = nsd::normalForce(d, ddot, Kn, eta, xi);
	return py::make_tuple(f.total, f.elastic, f.kt, f.c);
}

static py::tuple stepShare(double d, double ddot, double dt, double xi, bool fresh)
{
	const nsd::StepShare sh = nsd::stepShare(d, ddot, dt, xi, fresh);
	return py::make_tuple(sh.partial, sh.elastic, sh.damping);
}

static py::tuple stepForce(double d, double ddot, double dt, double Kn, double eta, double xi, bool fresh)
{
	const nsd::StepShare   sh = nsd::stepShare(d, ddot, dt, xi, fresh);
	const nsd::NormalForce f  = sh.partial ? nsd::normalForce(sh, d, ddot, Kn, eta, xi) : nsd::normalForce(d, ddot, Kn, eta, xi);
	return py::make_tuple(f.total, f.elastic, f.kt, f.c);
}

static py::tuple loadingContact(double kt, double Kn, double mr, double u)
{
	const nsd::LoadingContact c = nsd::loadingContact(kt, Kn, mr, u);
	return py::make_tuple(c.d, c.dMax, c.share, c.v, c.stiffening(), nsd::inImpactPhase(c));
}

namespace {
// One process holding the whole scene, owning the bodies flagged: the sums and maxima over the own rows alone
// (a process's share of a distributed estimate, without the other processes to reduce with)
struct OwnRows : nsd::Distribution {
	std::vector<char> flags;
	bool              owns(int body) const override { return flags[size_t(body)]; }
	void              sum(double*, int) override {}
	void              max(double*, int) override {}
	void              exchange(std::vector<double>&, int) override {}
};

std::array<double, 3> vec3(const py::object& o) { return { py::extract<double>(o[0]), py::extract<double>(o[1]), py::extract<double>(o[2]) }; }
}

static py::list spectrumEstimates(const py::list& scale, int dofs, const py::list& contacts, int updates, int maxSweeps, double tol, double residualTol,
                                  double seedAbove, int threads, int parts, const py::list& owned, const py::list& frames, bool boundsFirst)
{
	nsd::ContactSpectrum sp;
	const long           ns = py::len(scale);
	sp.reset(int(ns / dofs), dofs);
	for (long i = 0; i < ns; ++i)
		sp.scale()[size_t(i)] = py::extract<double>(scale[i]);
	for (long i = 0; i < py::len(frames); ++i) {
		const py::object      f = frames[i];
		std::array<double, 9> Rt;
		for (int k = 0; k < 9; ++k)
			Rt[size_t(k)] = py::extract<double>(f[1][k]);
		sp.setFrame(py::extract<int>(f[0]), Rt);
	}
	OwnRows own;
	if (py::len(owned) > 0) {
		for (long i = 0; i < py::len(owned); ++i)
			own.flags.push_back(py::extract<bool>(owned[i]) ? 1 : 0);
		sp.setDistribution(&own);
	}
	auto& ps = sp.contactParts();
	ps.resize(size_t(std::max(1, parts)));
	for (long i = 0; i < py::len(contacts); ++i) {
		const py::object     t = contacts[i];
		nsd::SpectralContact k;
		k.body1 = py::extract<int>(t[0]);
		k.body2 = py::extract<int>(t[1]);
		k.n     = vec3(t[2]);
		k.kn    = py::extract<double>(t[3]);
		k.ks    = py::extract<double>(t[4]);
		k.cn    = py::extract<double>(t[5]);
		k.cs    = py::extract<double>(t[6]);
		k.a1    = vec3(t[7]);
		k.a2    = vec3(t[8]);
		ps[size_t(i) % ps.size()].push_back(k);
	}
#ifdef _OPENMP
	const int before = omp_get_max_threads();
	omp_set_num_threads(threads);
#else
	(void)threads;
#endif
	py::list out;
	for (int u = 0; u < updates; ++u) {
		double bound[2] = { 0., 0. };
		if (boundsFirst) {
			const auto b = sp.bounds();
			bound[0]     = b.gershgorin;
			bound[1]     = b.dtBound;
		}
		const auto e = sp.powerIteration(maxSweeps, tol, residualTol, seedAbove);
		out.append(py::make_tuple(e.lambda, e.dt, e.residual, e.gershgorin, e.dtBound, e.sweeps, e.converged, e.seeded, e.coldStart, e.threads,
		                          bound[0], bound[1], e.weightedGershgorin, e.weightedDtBound, e.boundSweeps));
	}
#ifdef _OPENMP
	omp_set_num_threads(before);
#endif
	return out;
}

static void translate(const std::domain_error& e) { PyErr_SetString(PyExc_ValueError, e.what()); }

BOOST_PYTHON_MODULE(_nsd_kernels)
{
	py::register_exception_translator<std::domain_error>(&translate);
	py::def("effectiveModulus", nsd::effectiveModulus, (py::arg("E1"), "nu1", "E2", "nu2"), "Y_r = 1/((1-nu1^2)/E1 + (1-nu2^2)/E2)");
	py::def("effectiveShearModulus", nsd::effectiveShearModulus, (py::arg("E1"), "nu1", "E2", "nu2"), "Mindlin's G_r, as YADE's Hertz-Mindlin");
	py::def("effectiveRadius", nsd::effectiveRadius, (py::arg("R1"), "R2"));
	py::def("effectiveMass", nsd::effectiveMass, (py::arg("m1"), "m2"), "m_r; a mass <= 0 means immovable");
	py::def("hertzCoefficient", nsd::hertzCoefficient, (py::arg("Yr"), "Rr"), "Kn = 4/3*Y_r*sqrt(R_r)");
	py::def("normalForce", normalForce, (py::arg("d"), "ddot", "Kn", "eta", "xi"), "(total clipped force, elastic force, tangent stiffness, damping coefficient)");
	py::def("stepShare", stepShare, (py::arg("d"), "ddot", "dt", "xi", "fresh"),
	        "(partial, mean of d^(3/2), mean of d^xi) over a leapfrog step the contact starts or ends within (partial False: point values)");
	py::def("stepForce", stepForce, (py::arg("d"), "ddot", "dt", "Kn", "eta", "xi", "fresh"),
	        "the law's normal force at a step of size dt: (total clipped force, elastic force, tangent stiffness, damping coefficient)");
	py::def("restitutionOfDamping", nsd::restitutionOfDamping, (py::arg("Pi"), "xi"), "realised restitution of the clipped law for dimensionless damping Pi");
	py::def("dampingForRestitution", nsd::dampingForRestitution, (py::arg("e"), "xi"), "dimensionless damping Pi realising restitution e");
	py::def("contactDurationOfDamping", nsd::contactDurationOfDamping, (py::arg("Pi"), "xi"), "dimensionless contact duration");
	py::def("etaForRestitution", nsd::etaForRestitution, (py::arg("e"), "xi", "Kn", "mr", "vRef"), "eta realising e at impact speed vRef");
	py::def("loadingContact", loadingContact, (py::arg("kt"), "Kn", "mr", "u"),
	        "(overlap, peak overlap, kinetic share, equivalent impact speed, peak/current stiffness, in impact phase) of a Hertz contact of tangent stiffness kt closing at u");
	py::def("mayCollideWithin", nsd::mayCollideWithin, (py::arg("gap"), "u", "horizon"), "whether a pair at gap closing at u may touch before the next update");
	py::def("collisionStepsForTolerance", nsd::collisionStepsForTolerance, (py::arg("tol"), "en", "xi"),
	        "steps per collision time at which the worst-phase restitution error of a binary Hertz collision is <= tol (error model, docs/accuracy.md)");
	py::def("collisionStepsNormalQuantities", nsd::collisionStepsNormalQuantities, (py::arg("tol"), "en", "xi"),
	        "steps per collision time at which e, the largest overlap and force and the contact time are within tol (CollisionQuantityModel.hpp)");
	py::def("collisionStepsTangential", nsd::collisionStepsTangential, (py::arg("tol"), "psi"),
	        "steps per collision time at which et, the rebound spin (rolling-off units) and the rebound angle (over the incidence angle) are within tol at stick parameter psi = kappa tan(theta)/mu");
	py::def("collisionStepsTangentialFrom", nsd::collisionStepsTangentialFrom, (py::arg("tol"), "psiLow"),
	        "the most collisionStepsTangential asks for at a stick parameter >= psiLow");
	py::def("collisionStepsAllQuantities", nsd::collisionStepsAllQuantities, (py::arg("tol"), "en", "xi", "tanTheta", "mu", "kappa", py::arg("exact") = true),
	        "steps per collision time at which every quantity of the collision is within tol (collisionQuantities='all'); exact False: tanTheta a lower bound");
	py::def("pointForceSteps", nsd::pointForceSteps, (py::arg("en"), "xi"),
	        "steps per collision time at which Hertz-Mindlin's point forces over-restitute by at most 0.5 % (PointForceTable.hpp)");
	py::def("spectrumEstimates", spectrumEstimates,
	        (py::arg("scale"), "dofs", "contacts", "updates", "maxSweeps", "tol", "residualTol", "seedAbove", "threads", "parts",
	         py::arg("owned") = py::list(), py::arg("frames") = py::list(), py::arg("boundsFirst") = false),
	        "ContactSpectrum.powerIteration called `updates` times (warm-started) on `threads` OpenMP threads: a list of (lambda, dt, residual, "
	        "gershgorin, dtBound, sweeps, converged, seeded, coldStart, threads, bounds' gershgorin, bounds' dtBound, weighted gershgorin, weighted "
	        "dtBound, weighting sweeps; the weighted ones made where the iteration did not converge, else the plain ones); scale: 1/sqrt(mass or "
	        "inertia) per dof; contacts (body1, body2, n, kn, ks, cn, cs, a1, a2), dealt round-robin into `parts` parts; owned: per body, "
	        "whether this process owns it (empty: no distribution); frames: (body, R^T row-major); boundsFirst: bounds() before each estimate");
	py::def("hertzCollisionTime", nsd::hertzCollisionTime, (py::arg("Kn"), "mr", "v"), "eq. 9 of Huang et al. 2014");
}
