// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// What the contact law sees of its contacts between two full estimates of DepthTimeStepper, free of YADE:
// per thread of the loop (one cache line each: every thread writes its own), over the loops watched since the
// last full estimate (from, until below), the largest ratio of a contact's current stiffness or dashpot to the
// value that estimate was computed with, the largest turn of a normal, the terms of the contacts that estimate
// did not contain (new ones, turned ones, the excess of stiffened ones) per body, and the number of those it
// cannot bound. Why that bounds the limit (K' <= r K, block Gershgorin over the bodies for the other terms):
// docs/physics.md §8.
#pragma once
#include "LoadingContact.hpp"
#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

namespace nsd {

// Where a reading of the contacts stores each contact's reference: which of its two slots, tagged with
// which epoch. A contact keeps the values of the last full estimate in the slot the law reads, while
// readings for later updates (checked ones, which must not move the references) go to the other slot.
struct ReferenceTarget {
	int  slot  = 0;
	long epoch = -1; // unique per reading (StiffnessWatch::newEpoch); -1: none
};

class StiffnessWatch {
public:
	struct Row {
		long   body;
		double k, c; // the body's share of a term's block-Gershgorin row: stiffness and dashpot parts
	};
	struct alignas(64) Slot {
		double ratio = 0; // largest k/k_ref, c/c_ref
		double turn  = 0; // largest |n - n_ref|^2
		long   fresh = 0; // contacts without a reference whose own terms the law cannot bound
		// the rows of new contacts' own terms and of the excess of the others over bulk x their reference,
		// of the loop of iteration iter only (a later loop starts them again: they bound the current terms)
		std::vector<Row> rows;
		double           totalK = 0, totalC = 0; // the same terms summed over the scene: (q1 + q2) k, one contact's exact
		long             iter = -1;
		long             loops = 0; // loops begun (merged()'s memo: nothing changed if none began since)
		// the contacts of that loop in an impact phase: a checked update's collision criterion reads them
		// (a full one, the collector's or scan's)
		std::vector<ContactImpact> impacts;
		// merged(): upper bounds of the largest eigenvalues of those terms' K~ and C~ (max over the bodies)
		double freshK = 0, freshC = 0;
	};
	// all slots cleared, one per thread
	void reset(int threads)
	{
		slots.assign(std::size_t(std::max(threads, 1)), Slot());
		memoLoops = -1;
		beyond.store(false, std::memory_order_relaxed);
	}
	// the thread's slot; none for a thread beyond the slots (a loop on more threads than at the reset,
	// omp_set_num_threads since): it records nothing, and the watch no longer bounds the contacts (beyondSlots)
	Slot* slot(int thread)
	{
		if (thread >= 0 && std::size_t(thread) < slots.size()) return &slots[std::size_t(thread)];
		beyond.store(true, std::memory_order_relaxed);
		return nullptr;
	}
	bool beyondSlots() const { return beyond.load(std::memory_order_relaxed); }
	// the loop of iteration it begins for this slot (the thread's first contact in it)
	static void begin(Slot& s, long it)
	{
		if (s.iter == it) return;
		s.iter = it;
		++s.loops;
		s.rows.clear();
		s.totalK = s.totalC = 0;
		s.impacts.clear();
	}
	// a term of stiffness k and dashpot c on bodies 1 and 2 (q: |s_i|^2 bound of each, 0 for an immovable
	// body), per direction of the contact
	static void add(Slot& s, long id1, long id2, double q1, double q2, double k, double c)
	{
		const double x = std::sqrt(q1 * q2);
		const Row    r1 { id1, k * (q1 + x), c * (q1 + x) }, r2 { id2, k * (q2 + x), c * (q2 + x) };
		// rows that are not finite numbers (a zero inertia makes q infinite, and sqrt(inf * 0) NaN, which max() in
		// merged() would drop): no bound of these terms, as for a contact the law cannot bound
		if (!(std::isfinite(r1.k) && std::isfinite(r1.c) && std::isfinite(r2.k) && std::isfinite(r2.c))) {
			++s.fresh;
			return;
		}
		s.totalK += k * (q1 + q2);
		s.totalC += c * (q1 + q2);
		if (q1 > 0) s.rows.push_back(r1);
		if (q2 > 0) s.rows.push_back(r2);
	}
	// (remembered until a loop begins or reset: the stepper asks more than once per update)
	Slot merged()
	{
		long loops = 0;
		for (const Slot& s : slots)
			loops += s.loops;
		if (memoLoops == loops) return memo;
		Slot m;
		for (const Slot& s : slots) // the rows of the latest loop only (a thread without contacts in it is stale)
			m.iter = std::max(m.iter, s.iter);
		for (const Slot& s : slots) {
			m.ratio = std::max(m.ratio, s.ratio);
			m.turn  = std::max(m.turn, s.turn);
			m.fresh += s.fresh;
			if (s.iter != m.iter) continue;
			for (const Row& r : s.rows) {
				if (std::size_t(r.body) >= sumK.size()) {
					sumK.resize(std::size_t(r.body) + 1, 0.);
					sumC.resize(std::size_t(r.body) + 1, 0.);
				}
				sumK[std::size_t(r.body)] += r.k;
				sumC[std::size_t(r.body)] += r.c;
			}
		}
		double totalK = 0, totalC = 0;
		for (const Slot& s : slots) { // the largest row sums, and the scratch zeroed again where it was used
			if (s.iter != m.iter) continue;
			totalK += s.totalK;
			totalC += s.totalC;
			for (const Row& r : s.rows) {
				m.freshK = std::max(m.freshK, sumK[std::size_t(r.body)]);
				m.freshC = std::max(m.freshC, sumC[std::size_t(r.body)]);
			}
		}
		// both bound lambda_max: the rows' where many bodies have terms, the sum's where few have (a row's
		// k (q_i + sqrt(q_i q_j)) exceeds a lone contact's exact k (q_i + q_j) when the masses differ)
		m.freshK = std::min(m.freshK, totalK);
		m.freshC = std::min(m.freshC, totalC);
		for (const Slot& s : slots)
			if (s.iter == m.iter)
				for (const Row& r : s.rows)
					sumK[std::size_t(r.body)] = sumC[std::size_t(r.body)] = 0;
		memo      = m;
		memoLoops = loops;
		return m;
	}
	// the impacts of the latest loop (merged().iter)
	void latestImpacts(std::vector<ContactImpact>& out) const
	{
		out.clear();
		long latest = -1;
		for (const Slot& s : slots)
			latest = std::max(latest, s.iter);
		for (const Slot& s : slots)
			if (s.iter == latest) out.insert(out.end(), s.impacts.begin(), s.impacts.end());
	}
	// The references the law compares with: the slot and epoch of the reading the last full estimate used
	// (a contact whose slot carries another epoch was not in it: a new contact)
	int  refSlot  = 0;
	long refEpoch = -1;
	// where the next reading must put its references: the other slot, a new epoch
	ReferenceTarget pending() const { return ReferenceTarget { 1 - refSlot, newEpoch() }; }
	// the estimate from that reading is the new reference
	void adopt(const ReferenceTarget& t)
	{
		refSlot  = t.slot;
		refEpoch = t.epoch;
	}
	// unique over the process (several scenes, watches replaced): a stale tag never matches
	static long newEpoch()
	{
		static std::atomic<long> next { 0 };
		return next.fetch_add(1, std::memory_order_relaxed);
	}
	// ratio up to which a contact's stiffening counts in r (the bulk of K, r K); above, its excess over
	// bulk x its reference is bounded by its own terms (set by the stepper: 1 + tolerance/2)
	double bulk = 1;
	// squared turn of a normal above which a contact counts as a new one, its own terms added instead
	// (K' <= r K + k' w' w'^T: the turned contact's old term dropped from K' only lowers it); below it the
	// turn is recorded in Slot::turn (set by the stepper: its tolerance squared)
	double turnAsNew2 = 0;
	// whether the bound must hold beyond the next step (update interval other than 1, the automatic one included): a
	// closing contact then counts at the stiffness of the overlap it will reach, as a full estimate linearises it (set
	// by the stepper). At every step's check (interval 1) the current stiffness is the one the next step is taken with.
	bool lookAhead = false;
	// The loops the law watches, of iterations from to until (set by the stepper at every update): those its
	// checks read - the one the next update follows. The others
	// skip the watch, which costs the law about a third of its work (docs/cost.md). The latest loop alone bounds
	// the current contacts (each is compared with its own reference).
	long from = 0, until = -1;

private:
	std::vector<Slot>   slots;
	std::atomic<bool>   beyond { false }; // a thread beyond the slots watched a contact since the reset
	std::vector<double> sumK, sumC; // merged()'s per-body scratch, zero between calls
	Slot                memo;
	long                memoLoops = -1;
};

} // namespace nsd
