// Linearised contact data (normal, tangent stiffnesses, dashpots, lever arms) read from YADE interactions,
// for DepthTimeStepper. Either by a scan of the interaction container, or - without scanning the many
// virtual interactions - by an IntrCallback that InteractionLoop calls for every real interaction it
// has just processed (per-thread buffers, so it is safe inside the OpenMP loop).
#pragma once
#include "ContactSpectrum.hpp"
#include <array>
#include <atomic>
#include <core/Callbacks.hpp>
#include <core/Interaction.hpp>
#include <core/Scene.hpp>

namespace yade {

// What a phys/geom class is, found by dynamic_cast once per class index (thread-safe). IPhys and IGeom
// number their classes separately, hence one table each.
class ContactKinds {
public:
	enum : unsigned { KNOWN = 1, NORMSHEAR = 2, FRICT = 4, NSD = 8, MINDLIN = 16, SPHERES = 32, SCGEOM = 64 };
	unsigned ofPhys(const IPhys* p) { return of(phys, p, p->getClassIndex()); }
	unsigned ofGeom(const IGeom* g) { return of(geom, g, g->getClassIndex()); }

private:
	static const int N = 1024;
	using Table        = std::array<std::atomic<unsigned>, N>;
	Table           phys {}, geom {};
	static unsigned of(Table& t, const Serializable* s, int classIndex);
	static unsigned classify(const Serializable* s);
};

// Fill c from a real interaction; false if it is not a loaded NormShearPhys contact of spheres-like
// geometry. frictional: whether its tangential spring is active.
bool linearisedContact(const Interaction* I, const Scene* scene, ContactKinds& kinds, nsd::SpectralContact& c, bool& frictional);

class ContactCollector : public IntrCallback {
	static void collect(IntrCallback* self, Interaction* I);

public:
	ContactKinds                               kinds;
	std::vector<std::vector<nsd::SpectralContact>> perThread;
	std::vector<char>                          frictionPerThread;
	long                                       collectedIter = -1; // iteration of the last loop collected
	long                                       nextUpdate    = -1; // set by the stepper: collect only for it
	FuncPtr                                    stepInit() override;
	// Move the last collection into out; returns whether any contact was frictional.
	bool take(std::vector<nsd::SpectralContact>& out);
	// clang-format off
	YADE_CLASS_BASE_DOC(ContactCollector,IntrCallback,"Collects the linearised data of real contacts for :yref:`DepthTimeStepper` while :yref:`InteractionLoop` processes them (installed by the stepper into :yref:`InteractionLoop.callbacks`), so that the stepper need not scan all interactions.");
	// clang-format on
};
REGISTER_SERIALIZABLE(ContactCollector);

} // namespace yade
