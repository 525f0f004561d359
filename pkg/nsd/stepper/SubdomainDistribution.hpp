// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// DepthTimeStepper under YADE's MPI module (yade.mpy): the criteria of a scene split into subdomains, one per
// process, reduced over the processes so that every one takes the same, globally safe step (parallelMode).
// Without YADE_MPI there is no distributed scene: distributedScene() is false and nothing is reduced.
#pragma once
#include "ContactSpectrum.hpp"
#include <vector>
#include <core/Scene.hpp>
#ifdef YADE_MPI
#include <mpi.h>
#endif

namespace yade {

class SubdomainDistribution : public nsd::Distribution {
public:
	// The scene is one subdomain of a communicator of more than one process (mpy's split scene).
	static bool distributedScene(const Scene* scene);
	explicit SubdomainDistribution(Scene* scene);
	bool owns(int body) const override;
	void sum(double* x, int n) override;
	void max(double* x, int n) override;
	void min(double* x, int n);
	// every process's values, concatenated in rank order (the same on every process)
	std::vector<double> allgather(const std::vector<double>& mine);
	// the copies' entries from their owners (Subdomain.mirrorIntersections), the own bodies' entries that
	// the neighbours hold copies of sent to them (Subdomain.intersections), as mpy sends their states
	void exchange(std::vector<double>& x, int dofsPerBody) override;

private:
	Scene* scene;
#ifdef YADE_MPI
	MPI_Comm comm;
	void     allreduce(double* x, int n, MPI_Op op);
#endif
};

} // namespace yade
