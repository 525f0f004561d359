// What the contact law sees of its contacts between two full estimates of DepthTimeStepper, free of YADE:
// per thread of the loop (one cache line each: every thread writes its own), the largest ratio of a
// contact's current stiffness or dashpot to the value the last full estimate was computed with, the largest
// turn of a normal since then, bounds of the terms of the contacts that estimate did not contain (new ones),
// and the number of those it cannot bound. For the same contacts, K' = sum k'_c w_c w_c^T <= r K with r the largest ratio
// (each term is positive semi-definite), so lambda_max(B'(dt)) <= r lambda_max(B(dt)) and the leapfrog's
// limit is at least dt_last / r (B(theta dt) <= theta B(dt) for theta <= 1): a bound relative to the last
// estimate that costs one comparison per contact in the law. Removed contacts only lower K.
#pragma once
#include <algorithm>
#include <atomic>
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
	struct alignas(64) Slot {
		double ratio = 0; // largest k/k_ref, c/c_ref
		double turn  = 0; // largest |n - n_ref|^2
		long   fresh = 0; // contacts without a reference whose own terms the law cannot bound
		// new contacts' own terms and the excess of the others over bulk x their reference: sums of upper
		// bounds of their largest eigenvalues, of K~ and of C~ (lambda(B + dB) <= lambda(B) + lambda(dB),
		// lambda of a sum <= the sum)
		// of the loop of iteration iter only (a later loop starts them again: they bound the current terms)
		double freshK = 0, freshC = 0;
		long   iter   = -1;
	};
	// all slots cleared, one per thread
	void reset(int threads) { slots.assign(std::size_t(std::max(threads, 1)), Slot()); }
	Slot& slot(int thread) { return slots[std::size_t(thread) < slots.size() ? std::size_t(thread) : 0]; }
	// the loop of iteration it begins for this slot (the thread's first contact in it)
	static void begin(Slot& s, long it)
	{
		if (s.iter == it) return;
		s.iter   = it;
		s.freshK = s.freshC = 0;
	}
	Slot merged() const
	{
		Slot m;
		for (const Slot& s : slots) // the sums of the latest loop only (a thread without contacts in it is stale)
			m.iter = std::max(m.iter, s.iter);
		for (const Slot& s : slots) {
			if (s.iter != m.iter) {
				m.ratio = std::max(m.ratio, s.ratio);
				m.turn  = std::max(m.turn, s.turn);
				m.fresh += s.fresh;
				continue;
			}
			m.ratio = std::max(m.ratio, s.ratio);
			m.turn  = std::max(m.turn, s.turn);
			m.fresh += s.fresh;
			m.freshK += s.freshK;
			m.freshC += s.freshC;
		}
		return m;
	}
	bool empty() const { return slots.empty(); }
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

private:
	std::vector<Slot> slots;
};

} // namespace nsd
