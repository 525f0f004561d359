// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// A TimeStepper setting O.dt to safety x the smallest stability criterion that the scene calls for:
// Rayleigh and the gravity-depth criterion of Huang, Nydal & Yao (2014) before contacts exist, then the
// contacts' linearised stiffness (Gershgorin bound / warm-started power iteration), lowered by the leapfrog
// damping factor when the contacts are damped. docs/physics.md §5-§9.
#pragma once
#include "CollisionHold.hpp"
#include "CollisionOnset.hpp"
#include "SceneEngines.hpp"
#include "StepChange.hpp"
#include "ContactCollector.hpp"
#include "ContactSpectrum.hpp"
#include "SubdomainDistribution.hpp"
#include "UpdateHorizon.hpp"
#include <core/TimeStepper.hpp>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

namespace yade {

class ViscElMat;
class Material;

class DepthTimeStepper : public TimeStepper {
	nsd::ContactSpectrum spectrum; // keeps the eigenvector estimate between updates (warm start)
	ContactKinds                 kinds;     // for the scan
	shared_ptr<ContactCollector> collector; // installed in InteractionLoop.callbacks when collect is on
	void                         installCollector();
	bool                         beforeCollectingLoop() const; // whether this stepper runs before the collector's loop
	void                         armCollector();               // ask the collector for the next update's loop
	long                         nextUpdate() const;           // the iteration of the next update at the latest
	bool                 computedOnce = false;
	// A limit before safety and the criterion that gave it (as governing names it); ofContacts: the contacts' one
	struct Limit {
		Real        dt = NaN;
		std::string by;
		bool        ofContacts = false;
		bool        bound      = false; // the contacts' certified bound, before any sweep (boundCriterion)
		bool        weighted   = false; // that bound from weighted rows (weightedCriterion): sweeps of |B|, no iteration
	};
	// A step and why: the limit's name, qualified (+growth), or the collision that set it
	struct Step {
		Real           dt = NaN;
		std::string    governing;
		bool           capped    = false; // held by maxGrowth
		bool           collision = false; // set by a collision of this process's bodies
		CollisionOnset onset;             // the collision criterion's shortest collision (its report)
		// whether the growth cap holds the step: a start-up's collision keeps capped (the start-up goes on), but the
		// collision holds that step
		bool heldByCap() const { return capped && !collision; }
	};
	Real                 trustedRatio   = NaN; // Gershgorin bound / spectral estimate of the last trusted update
	long                 sweepsSinceJump = 0;  // sweeps made since the ratio jumped (while distrusting)
	bool                 sweptOnce = false;    // a power iteration ran since the stepper was made or loaded
	Vector3r             sceneGravity();
	void                 rayleighAndDepth(const Vector3r& g);
	ContactBatch         scanContacts(); // every real interaction's, when the loop did not collect them
	bool                 takeCollected(ContactBatch& batch); // the collector's contacts, if they are for this update
	// the mass scaling of the bodies the gathered contacts touch, and with all the others' (an iteration reads them)
	void                 gatherBodies(bool rotations, bool all = false);
	void                 scaleBody(const Body& b, bool rotations, bool exactAspherical, double amplified);
	std::vector<char>    scaled; // per body: its scaling is gathered
	Limit                boundCriterion();        // the gathered contacts' certified one (Gershgorin on the damped B(h))
	Limit                contactCriterion();      // the gathered contacts' power iteration (its bound if not converged)
	Limit                weightedCriterion();     // the certified bound from weighted rows (tighter, a few sweeps of |B|)
	Limit                weightedLimit(const nsd::ContactSpectrum::Estimate& w); // that bound of w, reported (dtWeighted)
	Limit                dampingReported(Limit l, Real undamped); // l.by "+damping" and dampingFactor, zeta if damping lowers it
	Limit                aprioriCriterion();      // Rayleigh, depth, a material's contact time
	Limit                fullLimit();             // the contacts' bound, else the a-priori one (dt NaN: none)
	// the step of an update: of the contacts' bound if something else (growth cap, collision) sets it below
	// safety x that bound (a larger limit cannot change it: no sweep), else, while the iteration is distrusted, of
	// the weighted bound if something else sets it below that one, else of the power iteration
	Step                 estimatedStep(Limit& limit);
	// the update: the contacts collected (null: scanned), their limit and step, and the next window
	void                 estimate(ContactBatch* collected, Real dtBefore, bool added);
	// safety, growth cap, collision criterion (its holds updated: the collisions that bind below free, by default
	// safety x l.dt)
	Step                 proposedStep(const Limit& l, Real free = NaN);
	Real                 iteratedDt = NaN; // the last converged power iteration's limit (estimatedStep's holds)
	void                 applyStep(const Step& s);     // O.dt and the report of that step
	Real                 growthReference() const; // the step the growth cap multiplies: the previous one, else the a-priori one
	void                 setSceneStep(Real dt);   // O.dt = dt (StepChange recorded)
	void                 resetReport();           // the update's report attributes to none (dtSpectral, sweeps... too)
	bool                 fromContacts = false; // the last update's criterion came from the contacts
	Real                 estimateDamping = 0;    // NewtonIntegrator's damping it was computed with (gatherBodies)
	size_t               estimateBodies = 0;
	long                 lastIter = -1; // iteration of the last update
	long                 growthSteps = 1; // the steps the growth cap of this update allows maxGrowth for
	Real                 collisionSet = 0; // steps per collision time of the collision that set the last step (0: none)
	bool                 regrowing = false; // the step grows back after a collision set it (the growth cap's)
	// the depth criterion's limit of the current start-up (NaN: none; valid once depthRead): contacts whose limit has
	// fallen to it carry the overburden it stands for, so their start-up is over (loadCarried)
	Real                 startUpDepth = NaN;
	bool                 depthRead    = false; // startUpDepth read for this start-up
	void                 readStartUpDepth();
	bool                 loadCarried(Real undamped); // whether contacts of this undamped limit carry the overburden
	long                 collisionWindow() const; // the longest look-ahead after a step a collision set: its steps per collision time
	nsd::UpdateHorizon   window;        // automatic interval: steps until the next update, from the limit's fall
	long                 horizon  = 1;  // the steps the current update looks ahead over (then window.steps)
	Real                 fallCut  = 1;  // the step's cut by the limit's fall predicted over them (automatic)
	bool                 growthCapped = false; // the last step tried was held by maxGrowth
	long                 horizonSteps() const { return timeStepUpdateInterval > 0 ? long(timeStepUpdateInterval) : horizon; }
	void                 planWindow(Real limit, Real ref, long refIter, Real dtBefore, bool restart, Real undamped = NaN, Real undampedRef = NaN); // the next window (automatic)
	// what the automatic interval compares an estimate's limit with: the last one of the same kind (a bound with
	// a bound, a weighted bound with a weighted one, an iterated limit with an iterated one: a bound after an
	// iteration is no fall of the limit)
	struct WindowRef {
		Real dt = NaN, undamped = NaN;
		long iter = -1;
	};
	WindowRef            boundRef, weightedRef, iteratedRef;
	Real                 estimateBound = NaN; // the certified bound of the current estimate (boundCriterion)
	// the contacts' undamped limit of this update: the spectral one if converged, else the tightest bound's
	Real                 certifiedUndamped() const { return converged ? dtSpectral : std::isfinite(dtWeighted) ? dtWeighted : dtGershgorin; }
	bool                 autoDue();               // automatic interval: whether this step needs an update
	bool                 updateDue = false;       // isActivated's decision for action(): an update (else only StepChange's correction)
	std::set<std::string>      warnedUnread; // the classes unreadDamping has been logged for
	std::set<std::string>      warnedUnprotected; // the functors unprotectedLaws has been logged for
	// Before anything reads them: the physics functors the collision criterion cannot predict (unprotectedLaws), and
	// the bodies' materials, refused with the attribute named (a ValueError from O.run / O.step) at the first update
	void                       checkScene();
	Real                       newtonScale() const; // 1/sqrt(1 + D), D NewtonIntegrator's damping
	static std::string         materialError(const Material* m, bool hertz, bool linear); // "" if usable
	size_t                     checkedBodies  = 0;
	long                       checkedEngines = -1;
	std::vector<ContactImpact> impacts; // the gathered contacts in an impact phase
	CollisionHold        hold;          // collisions in progress (not saved: an impact phase is re-detected)
	SceneEngines         engines;       // the engine list as the last update saw it
	CollisionSteps       steps;         // steps per collision time of each pair (nCollision, collisionTolerance)
	OnsetCache           onsetCache;    // collisionOnset's tables, kept between updates
	StepChange           change;        // the kick of a step change to the collisions in progress, undone
	Step                 collisionCriterion(Step s, Real dtFree); // s lowered to dtCollision where a collision needs it
	// A-priori step of a linear viscoelastic material given by its contact time (ViscElMat.tc: YADE's Ip2 makes every
	// collision of it last tc, whatever the speed and the young it does not use): tc / nCollision, over the materials
	Real                 materialContactStep() const;
	static bool          definedByContactTime(const ViscElMat* v);
	struct OnsetMemo {
		long           update = -1; // the value of updates it was computed in
		Real           candidate = NaN, ahead = NaN;
		CollisionOnset onset;
	} onsetMemo; // collisionOnset's last answer (collisionCriterion)
	bool                 severalPairs() const; // whether more than one pair of bodies can touch (CollisionSteps::reserve)
	// the scene's subdomains under yade.mpy with parallelMode (else null): every criterion reduced over them
	std::unique_ptr<SubdomainDistribution> distribution;
	void                                   distribute();
	Real                                   globalMin(Real x) { if (distribution) distribution->min(&x, 1); return x; }
	Real                                   globalMax(Real x) { if (distribution) distribution->max(&x, 1); return x; }
	Real                                   globalSum(Real x) { if (distribution) distribution->sum(&x, 1); return x; }

public:
	unsigned getInterval() const { return timeStepUpdateInterval; }
	long     getNextUpdate() const { return computedOnce ? nextUpdate() : -1; }
	void     setInterval(long i)
	{
		if (i < 0) throw std::invalid_argument("DepthTimeStepper.timeStepUpdateInterval must be >= 0 (0: automatic), got " + std::to_string(i));
		timeStepUpdateInterval = unsigned(i);
	}
	void computeTimeStep(Scene*) override;
	bool isActivated() override;
	void action() override;
	void postLoad(DepthTimeStepper&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(DepthTimeStepper,TimeStepper,R"""(Time stepper for Hertzian granular beds under gravity: sets :yref:`O.dt<Omega.dt>` to :yref:`safety<DepthTimeStepper.safety>` times the smallest stability criterion the scene calls for, and names it in :yref:`governing<DepthTimeStepper.governing>`.

* before contacts exist: ``rayleigh`` ($\pi R/c_R$) and, under gravity, ``depth``: the tangent stiffness of a bottom contact carrying the bed's weight per particle (Huang, Nydal & Yao, Powder Technology 2014);
* contacts (NSD, Hertz-Mindlin, any ``NormShearPhys``): the largest eigenvalue of the linearised stiffness and damping, by warm-started power iteration (``spectral``) or by the certified Gershgorin bound (``gershgorin``), from the damped leapfrog's exact criterion when contacts are damped; closing Hertz contacts count at the overlap they will reach;
* ``collision``: at least :yref:`nCollision<DepthTimeStepper.nCollision>` steps per collision time for contacts in impact and for pairs about to touch (linear laws' pairs too, from the contact their Ip2 will make); :yref:`collisionTolerance<DepthTimeStepper.collisionTolerance>` asks for a relative accuracy of each collision's restitution, or with :yref:`collisionQuantities<DepthTimeStepper.collisionQuantities>` ``'all'`` of every quantity of it (peaks, contact time, et, rebound spin and angle) at any incidence angle.

* ``ramp``: :yref:`rampSteps<DepthTimeStepper.rampSteps>` steps per ramp time of a periodic cell's strain rate that a :yref:`PeriTriaxController` with ``dynCell`` accelerates (an accuracy limit of the cell's strain, not of stability).

The step grows by at most :yref:`maxGrowth<DepthTimeStepper.maxGrowth>` per update, the first one included, so a packing created just touching cannot give a huge first step (growing back after a collision set it, at the automatic interval: per step since the last update).

**Where it goes**: anywhere in O.engines - after ForceResetter, after InteractionLoop (where YADE's scripts put GlobalStiffnessTimeStepper) or after NewtonIntegrator; the steps are the same.

**Default** ``timeStepUpdateInterval=0``: automatic; the window between updates doubles (up to :yref:`refreshInterval<DepthTimeStepper.refreshInterval>`) while the limit falls slowly, and bodies added make it update at once. A positive value updates at that fixed interval. Every update reads the contacts (from the InteractionLoop before it, else by a scan).

**Safety 0.9**: ``gershgorin`` is a certified lower bound of the linearised limit, ``spectral`` an estimate at or above it; 0.9 leaves room for the unproven top mode and for the change until the next update.

Damping read: NSD, Hertz-Mindlin (``betan``, ``betas``, ``beta``), ViscElPhys; another class's dashpots are named in :yref:`unreadDamping<DepthTimeStepper.unreadDamping>`. The derivations, the full rules and every attribute: docs/stepper.md in yade-nsd.)""",
		((Real,safety,0.9,Attr::triggerPostLoad,"Safety factor in (0, 1] applied to the governing criterion."))
		((Real,maxGrowth,1.05,Attr::triggerPostLoad,"Largest ratio of a new step to the previous one (>= 1); while it grows back after a collision set it, maxGrowth^k over the k steps since the last update (automatic interval); at the first update, to the a-priori step (Rayleigh, depth)."))
		((int,maxSweeps,20,Attr::triggerPostLoad,"Largest number of power-iteration sweeps per update (>= 1; the first iteration since the stepper was made or loaded: 5 times that)."))
		((int,recoverySweeps,200,Attr::triggerPostLoad,"Sweeps (>= 1, over updates) after which a converged estimate is trusted again after a new stiff mode appeared (docs/stepper.md)."))
		((Real,tolerance,1e-3,Attr::triggerPostLoad,"Relative change of the estimate between two sweeps below which the iteration may have converged."))
		((Real,residualTolerance,1e-2,Attr::triggerPostLoad,"Relative residual of the iterated vector (> 0) below which the iteration has converged."))
		((Real,nCollision,7,Attr::triggerPostLoad,"Steps per Hertz collision time of the collision criterion (>= 1; 0: off)."))
		((Real,rampSteps,100,Attr::triggerPostLoad,"Steps per ramp time of a periodic cell's strain rate that PeriTriaxController with dynCell integrates explicitly toward its maxStrainRate (>= 0; 0: off): the cell's strain then lags the ramp's own by at most 1/rampSteps of it (docs/physics.md §14)."))
		((Real,collisionTolerance,0,Attr::triggerPostLoad,"Largest relative error of each collision's realised restitution, in (0, 1) (0: off): the step also gives each collision the steps the error model asks for (docs/accuracy.md)."))
		((std::string,collisionQuantities,"normal",Attr::triggerPostLoad,"What collisionTolerance bounds: 'normal', the restitution e; 'all', every quantity of a binary collision - e, the largest overlap and normal force, the contact time, et, the rebound spin (in rolling-off units) and the rebound angle (relative to the incidence angle) - at every incidence angle and onset phase, for the NSD law (Hertz-Mindlin's contacts: the normal ones). More steps, most where the shear spring sticks at the onset (kappa tan(theta) <= mu): about 45 per collision time at 0.01 (docs/stepper.md)."))
		((int,refreshInterval,100,Attr::triggerPostLoad,"The longest automatic interval, in steps (>= 1)."))
		((bool,collisionReference,false,Attr::noSave,"Compute the collision criterion by a full scan without its skip bounds (same steps, slower; for tests)."))
		((bool,collect,true,,"Read the contacts while InteractionLoop processes them (a :yref:`ContactCollector`) before each update, instead of scanning all interactions."))
		((bool,parallelMode,true,,"Under yade.mpy, reduce every criterion over the processes so that all take the same step, safe for the whole scene (does nothing outside mpy; false for comparison only)."))
		((Real,previousDt,NaN,,"Step set by the previous update (NaN before the first)."))
		((Real,dtRayleigh,NaN,(Attr::readonly|Attr::noSave),"Rayleigh criterion of the last update [s] (NaN if not computed)."))
		((Real,dtDepth,NaN,(Attr::readonly|Attr::noSave),"Gravity-depth criterion of the last update [s] (NaN if not computed)."))
		((Real,depthLoad,NaN,(Attr::readonly|Attr::noSave),"Overburden W per bottom particle used by the depth criterion [N]."))
		((Real,dtGershgorin,NaN,(Attr::readonly|Attr::noSave),"Contact criterion from the Gershgorin bound (its plain rows), without the contacts' dashpots (NewtonIntegrator's damping included) [s] (NaN if not computed)."))
		((Real,dtWeighted,NaN,(Attr::readonly|Attr::noSave),"The same from the Gershgorin rows weighted by boundSweeps sweeps of |B| (a certified bound at or above dtGershgorin; NaN if not made: docs/physics.md §8) [s]."))
		((int,boundSweeps,0,(Attr::readonly|Attr::noSave),"Sweeps of |B| that weighted the Gershgorin rows in the last update (0: none made - the plain rows did not set the step, or the iteration converged and is trusted)."))
		((Real,dtSpectral,NaN,(Attr::readonly|Attr::noSave),"Contact criterion from the power iteration, without the contacts' dashpots (NewtonIntegrator's damping included) [s] (NaN if not computed)."))
		((Real,zeta,0,(Attr::readonly|Attr::noSave),"Equivalent damping ratio of the damping factor $\\sqrt{1+\\zeta^2}-\\zeta$."))
		((Real,dampingFactor,1,(Attr::readonly|Attr::noSave),"Damped criterion over the undamped one (1: no damping)."))
		((Real,residual,NaN,(Attr::readonly|Attr::noSave),"Relative residual of the iterated vector in the last update (NaN if none)."))
		((int,sweeps,0,(Attr::readonly|Attr::noSave),"Power-iteration sweeps used in the last update."))
		((bool,converged,false,(Attr::readonly|Attr::noSave),"Whether the power iteration converged in the last update and is trusted."))
		((bool,distrusting,false,(Attr::readonly|Attr::noSave),"Whether the spectral estimate is distrusted after a new stiff, localised mode appeared (an impact): the Gershgorin bound governs until it converges again."))
		((bool,rotations,false,(Attr::readonly|Attr::noSave),"Whether rotational degrees of freedom entered (friction, or a normal force off a moving body's centre)."))
		((int,contacts,0,(Attr::readonly|Attr::noSave),"Number of loaded contacts seen in the last update."))
		((Real,dtCollision,NaN,(Attr::readonly|Attr::noSave),"Collision criterion of the last update [s] (NaN if none)."))
		((Real,collisionSteps,NaN,(Attr::readonly|Attr::noSave),"Steps per collision time of the collision that gave dtCollision (NaN if none)."))
		((Real,collisionRestitution,NaN,(Attr::readonly|Attr::noSave),"Restitution of that collision, for which the error model was evaluated (NaN if none or collisionTolerance is 0)."))
		((Real,collisionSpeed,NaN,(Attr::readonly|Attr::noSave),"Impact or approach speed of that collision [m/s]."))
		((Vector2i,collisionPair,Vector2i(-1,-1),(Attr::readonly|Attr::noSave),"Body ids of that collision (second -1: partner not known yet)."))
		((std::string,collisionSource,"",(Attr::readonly|Attr::noSave),"What gave dtCollision: 'contact' (a contact in impact), 'pair' (a potential interaction closing fast) or 'unseen' (a sphere leaving its collider bound before the next update)."))
		((std::string,unreadDamping,"",(Attr::readonly|Attr::noSave),"Classes of contacts whose dashpots the stepper cannot read and takes as undamped (logged once per class); empty if none."))
		((std::string,unprotectedLaws,"",(Attr::readonly|Attr::noSave),"Physics functors whose contacts the collision criterion cannot predict before they exist (other than NSD, Hertz-Mindlin, FrictPhys, ViscElPhys): their new contacts are seen at the next update (logged once); empty if none."))
		((std::string,contactSource,"",(Attr::readonly|Attr::noSave),"Where the last update read the contacts: 'loop' (collector) or 'scan'."))
		((std::string,contactError,"",(Attr::readonly|Attr::noSave),"Why the last update could compute no criterion (non-finite contact data, logged as an error; O.dt is kept); empty if it could."))
		((bool,startUp,true,(Attr::readonly|Attr::noSave),"Whether the stepper is in a start-up: since it was made, loaded or bodies were added, no step has been at the contacts' limit (neither held by the growth cap nor a collision's) and their undamped limit (spectral, else its Gershgorin bound) has not fallen to the depth criterion's (contacts carrying the overburden). A collision's step keeps the growth cap then, and the windows do not double: the limit of contacts no load has built up is no limit."))
		((Real,estimateLimit,NaN,(Attr::readonly|Attr::noSave),"The limit the last update found (damped if the contacts are), before safety and the step's cuts [s] (NaN before one, or if it found non-finite contact data)."))
		((int,updates,0,(Attr::readonly|Attr::noSave),"Number of updates since the stepper was created or loaded."))
		((int,collections,0,(Attr::readonly|Attr::noSave),"Number of updates for which the loop before them collected the contacts (the others scanned the interactions)."))
		((std::string,governing,"",(Attr::readonly|Attr::noSave),"Criterion that set the step: rayleigh, depth, contact time, spectral, gershgorin, ramp or collision; '+damping' and '+growth' (capped by maxGrowth) qualify it."))
		,
		/*ctor*/ timeStepUpdateInterval = 0;,
		.add_property("timeStepUpdateInterval",&DepthTimeStepper::getInterval,&DepthTimeStepper::setInterval,"Update interval in steps (>= 1), or 0 (the default): automatic.")
		.add_property("nextUpdate",&DepthTimeStepper::getNextUpdate,"The iteration of the next update at the latest (-1 before the first; bodies added, a periodic cell's ramp, O.resetTime() or the first contacts after a first update without any update sooner).")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(DepthTimeStepper);

} // namespace yade
