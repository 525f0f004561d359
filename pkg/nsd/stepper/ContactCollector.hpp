// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Linearised contact data (normal, tangent stiffnesses, dashpots, lever arms) read from YADE interactions,
// for DepthTimeStepper. Either by a scan of the interaction container, or - without scanning the many
// virtual interactions - by an IntrCallback that InteractionLoop calls for every real interaction it
// has just processed (per-thread buffers, so it is safe inside the OpenMP loop).
#pragma once
#include "BodyDofs.hpp"
#include "ContactSpectrum.hpp"
#include "LoadingContact.hpp"
#include <array>
#include <atomic>
#include <limits>
#include <string>
#include <core/Callbacks.hpp>
#include <core/Interaction.hpp>
#include <core/Scene.hpp>

namespace yade {

// What a phys/geom class is, found by dynamic_cast once per class index (thread-safe). IPhys and IGeom
// number their classes separately, hence one table each.
class ContactKinds {
public:
	// VISCEL: YADE's ViscElPhys (its cn, cs read); UNREAD: a NormShearPhys whose damping the stepper cannot read
	// (a class other than NormShearPhys, FrictPhys and the three above), taken as undamped and reported
	enum : unsigned { KNOWN = 1, NORMSHEAR = 2, FRICT = 4, NSD = 8, MINDLIN = 16, SPHERES = 32, SCGEOM = 64, VISCEL = 128, UNREAD = 256 };
	unsigned ofPhys(const IPhys* p) { return of(phys, p, p->getClassIndex()); }
	unsigned ofGeom(const IGeom* g) { return of(geom, g, g->getClassIndex()); }

private:
	static const int N = 1024;
	using Table        = std::array<std::atomic<unsigned>, N>;
	Table           phys {}, geom {};
	static unsigned of(Table& t, const Serializable* s, int classIndex);
	static unsigned classify(const Serializable* s);
};

using ContactImpact = nsd::ContactImpact; // a contact in the impact phase of a collision (LoadingContact.hpp)

// Fill c from a real interaction. LOADED: a loaded NormShearPhys contact of spheres-like geometry
// (rotational: whether it needs rotational dofs - its tangential spring is active, or its normal force
// acts off the centre of a moving body: a clump member, a box, a facet); c's bodies are the ones that
// carry the dofs (dofBody) and its lever arms go from their centres; SKIPPED: not such a contact; INVALID: such a
// contact whose data is not finite (why says which datum), so that no criterion can be computed from it.
// Hertz contacts (NSDPhys, MindlinPhys) that are closing are linearised at the overlap they will reach
// (peak stiffness and its dashpot, LoadingContact.hpp); impact is filled when the contact is in the impact
// phase of a collision.
// Dashpots read: NSDPhys's (cn, cs), Hertz-Mindlin's (betan, betas, beta), ViscElPhys's
// (cn, cs); any other class's damping is not (ContactKinds::UNREAD).
enum class ContactStatus { LOADED, SKIPPED, INVALID };
ContactStatus linearisedContact(Interaction* I, const Scene* scene, ContactKinds& kinds, nsd::SpectralContact& c, bool& rotational, std::string& why,
                                ContactImpact& impact);

// The contacts of one pass (the loop's or a scan), with what is needed to judge them.
struct ContactBatch {
	bool          friction = false; // any contact needs rotational dofs (friction, or an off-centre normal force)
	long          invalid  = 0;     // contacts with non-finite data
	std::string   firstInvalid;     // description of one of them
	std::vector<ContactImpact> impacts; // contacts in an impact phase (few: a settled bed has none)
	std::string   unreadPhys;       // the class of a loaded contact whose damping is not read (ContactKinds::UNREAD), if any
	void          merge(const ContactBatch& o);
};

// Read a real interaction (linearisedContact) into a batch and its contacts: a loaded contact appended to out, an
// invalid one counted (the first one described), impacts recorded. The one rule of the collector's and the scan's
// readings.
void readContact(Interaction* I, const Scene* scene, ContactKinds& kinds, ContactBatch& b, std::vector<nsd::SpectralContact>& out);

class ContactCollector : public IntrCallback {
	static void collect(IntrCallback* self, Interaction* I);

public:
	ContactKinds kinds;
	// One thread's share. The threads append to their shares concurrently: each starts a cache line of
	// its own (alignas rounds the size up too), so that no two threads write the same line (false sharing).
	struct alignas(64) ThreadPart {
		std::vector<nsd::SpectralContact> contacts;
		ContactBatch                      batch;
	};
	std::vector<ThreadPart> perThread;
	// Explicit hand-over, independent of iteration arithmetic at iteration 0 or after O.resetTime():
	// the stepper sets collectAt (-1: none); the loop of that iteration collects and marks the buffer
	// fresh; the stepper takes it only if fresh and collected in the loop it expects, and every update
	// marks it consumed, whichever source it used.
	long     collectAt     = -1;
	long     collectedIter = -1;
	bool     fresh         = false;
	FuncPtr  stepInit() override;
	// Move the collection into out, one part per thread, in the scheduling's order (consumed).
	ContactBatch take(std::vector<std::vector<nsd::SpectralContact>>& out);
	// clang-format off
	YADE_CLASS_BASE_DOC(ContactCollector,IntrCallback,"Collects the linearised data of real contacts for :yref:`DepthTimeStepper` while :yref:`InteractionLoop` processes them (installed by the stepper into :yref:`InteractionLoop.callbacks`), so that the stepper need not scan all interactions.");
	// clang-format on
};
REGISTER_SERIALIZABLE(ContactCollector);

} // namespace yade
