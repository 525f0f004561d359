// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// What DepthTimeStepper reads of the scene's engine list, looked up again only when that list changes.
#pragma once
#include <core/Scene.hpp>
#include <string>
#include <vector>

namespace yade {

class Engine;
class IPhysFunctor;
class LawFunctor;
class IGeomFunctor;
class IntrCallback;
class NewtonIntegrator;
class GravityEngine;
class InteractionLoop;
class Ip2_FrictMat_FrictMat_NSDPhys;
class Ip2_FrictMat_FrictMat_MindlinPhys;
class PeriTriaxController;

// The engines the stepper works with - its place among the InteractionLoops, their physics and law functors and
// callbacks, gravity (NewtonIntegrator, GravityEngine), the Ip2 functor, whether the contacts are Hertzian -
// read again only when the list changes (the engines, their dead flags, each loop's geometry, physics and law
// functors and callbacks):
// the dynamic_casts and class names of a lookup at every update were a good part of an update's cost on a
// settled bed (docs/cost.md). Gravity and NewtonIntegrator's flags are read at every call (a script may
// change them between steps).
class SceneEngines {
	std::vector<const void*>       signature, scratch;
	size_t                         engineEntries = 0; // the signature's part of the engines
	// the engines and functors the signature and pointers below were read from, held: an address is not reused
	// while it is compared (nor read through after the user dropped the engine)
	std::vector<shared_ptr<Engine>>       heldEngines;
	std::vector<shared_ptr<IPhysFunctor>> heldPhysFunctors;
	std::vector<shared_ptr<LawFunctor>>   heldLawFunctors;
	std::vector<shared_ptr<IGeomFunctor>> heldGeomFunctors;
	std::vector<shared_ptr<IntrCallback>> heldCallbacks;
	std::vector<const NewtonIntegrator*>  newtons;
	std::vector<const GravityEngine*>     gravities;
	std::vector<const Engine*>            drivers; // live engines that set bodies' velocities (drivenSpeeds)
	void                                  appendLoopEntries(std::vector<const void*>& to) const;
	void                                  rescan(const Scene* scene, const Engine* self);

public:
	std::vector<InteractionLoop*> loops;           // every InteractionLoop, in the list's order (dead ones too)
	size_t                        loopsBefore = 0; // how many of them run before the stepper (all: it is not listed)
	// the first Ip2_FrictMat_FrictMat_NSDPhys or _MindlinPhys of a live loop (at most one of them set)
	const Ip2_FrictMat_FrictMat_NSDPhys*     nsdIp2     = nullptr;
	const Ip2_FrictMat_FrictMat_MindlinPhys* mindlinIp2 = nullptr;
	bool                   hertzian = false;   // a live loop has an NSD or Hertz-Mindlin physics functor
	bool                   linear   = false;   // ... or Ip2_FrictMat_FrictMat_FrictPhys, Ip2_ViscElMat_ViscElMat_ViscElPhys
	std::string            unread;             // the live loops' other physics functors, whose pairs are not predicted
	const InteractionLoop* firstLiveLoop = nullptr; // its dispatcher gives each pair's law
	std::vector<const PeriTriaxController*> cellControllers; // the live ones (their dynCell is read when used)
	long                   generation = 0;     // counts the rescans
	// self: the stepper, whose place in the list is read
	void     update(const Scene* scene, const Engine* self);
	Vector3r gravity() const;              // the sum of the live engines' gravity
	bool     exactAsphericalRot() const;   // a live NewtonIntegrator integrates aspherical rotation exactly
	Real     numericalDamping() const;     // the largest damping of the live NewtonIntegrators (0: none)
	// The speeds engines give bodies, for the first update, before they have run (it sees a triaxial box's walls at
	// rest): a TriaxialStressController's walls max_vel times its largest axis factor (3), a TranslationEngine's
	// bodies its velocity; by body id (0: none), empty if no such engine is live.
	std::vector<Real> drivenSpeeds(const Scene* scene) const;
};

} // namespace yade
