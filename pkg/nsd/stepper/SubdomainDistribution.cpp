// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "SubdomainDistribution.hpp"
#include <stdexcept>
#include <string>
#ifdef YADE_MPI
#include <core/Subdomain.hpp>
#endif

namespace yade {

#ifdef YADE_MPI
namespace {
	const Subdomain* subdomainOf(const Scene* scene) { return dynamic_cast<const Subdomain*>(scene->subD.get()); }
	const int        TAG = 9177; // not one of mpy's tags
}

bool SubdomainDistribution::distributedScene(const Scene* scene)
{
	int initialised = 0;
	MPI_Initialized(&initialised);
	const Subdomain* sd = subdomainOf(scene);
	if (!initialised || !sd) return false;
	int size = 1;
	MPI_Comm_size(const_cast<Subdomain*>(sd)->selfComm(), &size);
	return size > 1;
}

SubdomainDistribution::SubdomainDistribution(Scene* s)
        : scene(s)
        , comm(const_cast<Subdomain*>(subdomainOf(s))->selfComm())
{
}

bool SubdomainDistribution::owns(int body) const
{
	const auto& b = (*scene->bodies)[body];
	return b && b->subdomain == scene->subdomain;
}

void SubdomainDistribution::allreduce(double* x, int n, MPI_Op op) { MPI_Allreduce(MPI_IN_PLACE, x, n, MPI_DOUBLE, op, comm); }
void SubdomainDistribution::sum(double* x, int n) { allreduce(x, n, MPI_SUM); }
void SubdomainDistribution::max(double* x, int n) { allreduce(x, n, MPI_MAX); }
void SubdomainDistribution::min(double* x, int n) { allreduce(x, n, MPI_MIN); }

std::vector<double> SubdomainDistribution::allgather(const std::vector<double>& mine)
{
	int size = 1;
	MPI_Comm_size(comm, &size);
	std::vector<double> all(mine.size() * size_t(size));
	MPI_Allgather(mine.data(), int(mine.size()), MPI_DOUBLE, all.data(), int(mine.size()), MPI_DOUBLE, comm);
	return all;
}

void SubdomainDistribution::exchange(std::vector<double>& x, int dofs)
{
	// As mpy's state exchange: the master (rank 0) neither sends nor receives; its bodies are immovable
	// walls (their entries stay 0). intersections[rank] lists the neighbours.
	const int rank = scene->subdomain;
	if (rank == 0) return;
	const Subdomain*                  sd = subdomainOf(scene);
	const auto&                       in = sd->intersections;
	const auto&                       mirror = sd->mirrorIntersections;
	if (size_t(rank) >= in.size()) return;
	std::vector<int>                  peers;
	for (Body::id_t k : in[rank])
		if (k != rank && k != 0) peers.push_back(k);
	std::vector<std::vector<double>> out(peers.size());
	std::vector<MPI_Request>          sent;
	for (size_t p = 0; p < peers.size(); ++p) {
		const int k = peers[p];
		if (size_t(k) >= in.size() || in[k].empty()) continue;
		for (Body::id_t id : in[k])
			for (int a = 0; a < dofs; ++a)
				out[p].push_back(x[size_t(id) * dofs + a]);
		sent.emplace_back();
		MPI_Isend(out[p].data(), int(out[p].size()), MPI_DOUBLE, k, TAG, comm, &sent.back());
	}
	// the sends are posted: probing each neighbour's message before receiving it cannot deadlock, and a
	// message of another size than the copies held here (inconsistent intersections) is an error, not data
	std::vector<double> got;
	for (const int k : peers) {
		if (size_t(k) >= mirror.size() || mirror[k].empty()) continue;
		MPI_Status st;
		MPI_Probe(k, TAG, comm, &st);
		int count = 0;
		MPI_Get_count(&st, MPI_DOUBLE, &count);
		const auto& ids = mirror[k];
		if (size_t(count) != ids.size() * size_t(dofs))
			throw std::runtime_error("DepthTimeStepper (parallelMode): subdomain " + std::to_string(k) + " sent " + std::to_string(count)
			                         + " vector entries, subdomain " + std::to_string(rank) + " holds " + std::to_string(ids.size())
			                         + " copies of its bodies x " + std::to_string(dofs) + " dofs");
		got.resize(size_t(count));
		MPI_Recv(got.data(), count, MPI_DOUBLE, k, TAG, comm, MPI_STATUS_IGNORE);
		for (size_t j = 0; j < ids.size(); ++j)
			for (int a = 0; a < dofs; ++a)
				x[size_t(ids[j]) * dofs + a] = got[j * dofs + a];
	}
	MPI_Waitall(int(sent.size()), sent.data(), MPI_STATUSES_IGNORE);
}
#else
bool SubdomainDistribution::distributedScene(const Scene*) { return false; }
SubdomainDistribution::SubdomainDistribution(Scene* s)
        : scene(s)
{
}
bool SubdomainDistribution::owns(int) const { return true; }
void SubdomainDistribution::sum(double*, int) { }
void SubdomainDistribution::max(double*, int) { }
void SubdomainDistribution::min(double*, int) { }
std::vector<double> SubdomainDistribution::allgather(const std::vector<double>& mine) { return mine; }
void SubdomainDistribution::exchange(std::vector<double>&, int) { }
#endif

} // namespace yade
