// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// A TimeStepper setting O.dt to safety x the smallest stability criterion that the scene calls for:
// Rayleigh and the gravity-depth criterion of Huang, Nydal & Yao (2014) before contacts exist, then the
// contacts' linearised stiffness (Gershgorin bound / warm-started power iteration), lowered by the leapfrog
// damping factor when the contacts are damped. docs/physics.md §5-§9.
#pragma once
#include "CollisionOnset.hpp"
#include "ContactCollector.hpp"
#include "ContactSpectrum.hpp"
#include "StiffnessWatch.hpp"
#include "SubdomainDistribution.hpp"
#include "UpdateHorizon.hpp"
#include "UpdatePredictor.hpp"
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
	void                         armWatch();                   // the loops the law watches until the next update (watchUntil)
	long                         nextUpdate() const;           // the iteration of the next update at the latest
	nsd::UpdatePredictor         predictor;                    // whether the next update is a full estimate (armCollector)
	// an update at iteration it must be a full estimate: refreshInterval steps after the last one, or at or before
	// it (O.resetTime(): the contacts may have been changed meanwhile)
	bool refreshDue(long it) const { return it <= fullIter || it - fullIter >= long(refreshInterval); }
	bool                 computedOnce = false;
	Real                 newDt        = NaN; // undamped-or-damped criterion of the current update, before safety
	Real                 trustedRatio   = NaN; // Gershgorin bound / spectral estimate of the last trusted update
	long                 sweepsSinceJump = 0;  // sweeps made since the ratio jumped (while distrusting)
	Vector3r             sceneGravity();
	void                 rayleighAndDepth(const Vector3r& g);
	ContactBatch         scanContacts(); // every real interaction's, when the loop did not collect them
	bool                 takeCollected(ContactBatch& batch); // the collector's contacts, if they are for this update
	long                 latestLoopIter() const; // the iteration of the InteractionLoop this update follows
	void                 gatherBodies(bool rotations);
	void                 contactCriterion();
	void                 setStep(); // from the gathered contacts, or Rayleigh/depth before contacts exist
	void                 applyStep(); // O.dt from newDt: safety, growth cap, collision criterion
	Real                 proposedStep();          // that step (the criterion's report and holds updated)
	Real                 growthReference() const; // the step the growth cap multiplies: the previous one, else the a-priori one
	void                 setSceneStep(Real dt);   // O.dt = dt (StepChange recorded)
	void                 resetCollisionReport();  // dtCollision, collisionPair... to none
	// The check against the last full estimate (nsd::StiffnessWatch, filled by the NSD laws): valid while
	// every contact of that estimate is watched, none is new, the bodies are the same and no normal has
	// turned by more than tolerance; its ratio r bounds the current stiffnesses by r times those estimated.
	shared_ptr<nsd::StiffnessWatch> watch;
	bool                 otherLaws = false; // the loop has laws besides the NSD one (their contacts are not watched)
	void                 installWatch();
	bool                 watchAll   = false; // every loaded contact of the last full estimate is watched
	bool                 fromContacts = false; // the last full estimate's criterion came from the contacts
	Real                 fullDt     = NaN;   // newDt of the last full estimate
	long                 fullIter   = -1;    // its iteration
	size_t               fullBodies = 0;
	std::string          fullGoverning;
	long                 lastIter = -1; // iteration of the last update
	nsd::UpdateHorizon   window;        // automatic interval: steps until the next update, from the limit's fall
	long                 horizon  = 1;  // the steps the current update looks ahead over (then window.steps)
	Real                 fallCut  = 1;  // the step's cut by the limit's fall predicted over them (automatic)
	bool                 growthCapped = false; // the last proposed step was held by maxGrowth
	long                 horizonSteps() const { return timeStepUpdateInterval > 0 ? long(timeStepUpdateInterval) : horizon; }
	void                 planWindow(Real limit, Real ref, long refIter, Real dtBefore, bool restart, Real undamped = NaN, Real undampedRef = NaN); // the next window (automatic)
	Real                 fullUndamped = NaN; // the last full estimate's undamped limit (planWindow)
	// the check is valid (else why not); limit: its lower bound of the current limit (from the largest
	// k/k_ref over the loops watched since the estimate and the new contacts' own terms)
	bool                 watchHolds(Real& limit, std::string* why = nullptr);
	nsd::ReferenceTarget referenceTarget() const; // where the next reading of the contacts writes their references
	// O.dt from the check, if it is valid and its bound's step is within checkTolerance of the step a full
	// estimate would take (the last one's, cut by growth and the collision criterion); collected: the loop's
	// contacts for this update, if it collected (their impacts; else the law's)
	bool                 checkedUpdate(const ContactBatch* collected);
	bool                 autoDue();               // automatic interval: whether this step needs an update
	bool                 updateDue = false;       // isActivated's decision for action(): an update (else only StepChange's correction)
	std::set<std::string>      warnedUnread; // the classes unreadDamping has been logged for
	std::set<std::string>      warnedUnprotected; // the functors unprotectedLaws has been logged for
	// Before anything reads them: the physics functors the collision criterion cannot predict (unprotectedLaws), and
	// the bodies' materials, refused with the attribute named (a ValueError from O.run / O.step) at the first update
	void                       checkScene();
	static std::string         materialError(const Material* m, bool hertz, bool linear); // "" if usable
	size_t                     checkedBodies  = 0;
	long                       checkedEngines = -1;
	std::vector<ContactImpact> impacts; // the gathered contacts in an impact phase
	CollisionHold        hold;          // collisions in progress (not saved: an impact phase is re-detected)
	CollisionSteps       steps;         // steps per collision time of each pair (nCollision, collisionTolerance)
	StepChange           change;        // the kick of a step change to the collisions in progress, undone
	Real                 collisionCriterion(Real dt, Real dtFree); // dt lowered to dtCollision where a collision needs it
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
	long     getWatchUntil() const { return watch ? watch->until : -1; } // the watch's own, not a copy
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
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(DepthTimeStepper,TimeStepper,R"""(Time stepper for dense Hertzian granular beds under gravity: sets :yref:`O.dt<Omega.dt>` to :yref:`safety<DepthTimeStepper.safety>` times the smallest of the criteria the scene calls for, each computed only when it applies, and records which one governed.

* **before contacts exist** — ``rayleigh``: $\pi R/c_R$ over all spheres (eq. 11-12 of [Huang2014]_), and ``depth`` (only with gravity, from :yref:`NewtonIntegrator.gravity` and any :yref:`GravityEngine`): the tangent stiffness $1.5K_n^{2/3}W^{1/3}$ of a contact carrying the overburden $W$ per particle at the bottom of the bed (total weight / number of spheres within one radius of the deepest one; $N m g$ for a 1-D column), $\Delta t=\sqrt{m/k}$.
* **once contacts exist** — from the contacts' tangent stiffnesses :yref:`NormShearPhys.kn`/``ks`` (:yref:`NSDPhys`, YADE's ``MindlinPhys``, any ``NormShearPhys``): the largest eigenvalue $\lambda$ of $M^{-1/2}KM^{-1/2}$ by power iteration warm-started from the previous update (``spectral``, used when converged within :yref:`maxSweeps<DepthTimeStepper.maxSweeps>` and not :yref:`distrusting<DepthTimeStepper.distrusting>`), else the guaranteed upper bound of Gershgorin (``gershgorin``); $\Delta t=2/\sqrt\lambda$. Tangential springs enter only when a contact has friction, rotations when a contact has friction or its normal force acts off the centre of a moving body (a clump, a box, a facet); lever arms go from the centres to the contact points. A clump member's contacts act on its clump's dofs (mass, principal inertia), through the lever arm to the clump's centre; a body whose rotations NewtonIntegrator integrates with the full inertia tensor $R\,\mathrm{diag}(I)R^T$ (an aspherical body under ``exactAsphericalRot``, no rotation blocked) enters with its rotations about its principal axes, every other one with ``diag(I)`` in global axes, as the integrator treats it. Contacts with non-finite data are reported in :yref:`contactError<DepthTimeStepper.contactError>`, never replaced by another criterion.
* **damping** — when the contacts are damped (:yref:`NSDPhys.cn`, Hertz-Mindlin's ``betan``/``betas``/``beta``, :yref:`ViscElPhys.cn`/``cs``; another class's dashpot is not read, and its name is reported in :yref:`unreadDamping<DepthTimeStepper.unreadDamping>` and logged once), the iteration solves the leapfrog's exact damped criterion $\lambda_{max}(M^{-1/2}(\Delta t^2K+2\Delta tC)M^{-1/2})=4$ directly, for any mix of damping (per material pair, $\xi$, ``beta``), and the Gershgorin bound takes the smallest root of that criterion over the rows.

* **loading contacts** — a Hertz contact (:yref:`NSDPhys`, ``MindlinPhys``) that is closing at speed $u$ (normal relative velocity at the contact point) is linearised at the overlap it will reach, $\delta_{max}=(\delta^{5/2}+5m_ru^2/(4K_n))^{2/5}$ (its tangent stiffnesses times $\sqrt{\delta_{max}/\delta}$, its dashpot at $\delta_{max}$), not at its current small overlap: the step is stable for the collision's peak stiffness.
* **collisions** (``collision``, :yref:`nCollision<DepthTimeStepper.nCollision>` > 0) — $\Delta t\le t_c(v)/n_{collision}$ with $t_c$ the Hertz collision time (eq. 9) of (a) every contact in the impact phase of a collision (more than half of its energy $m_ru^2/2+\frac25K_n\delta^{5/2}$ kinetic, approaching or rebounding; $v$ its equivalent impact speed), held for 1.25 $t_c$ from then while it stays a contact (through the peak, where little of its energy is kinetic; a damped collision lasts less than $t_c$), the step not growing while a held collision is resolved with fewer than $1.5\,n_{collision}$ steps (a leapfrog whose step changes during a contact does not conserve its energy) and (b) every pair about to collide: the collider's potential interactions of spheres and walls whose gap $g$ closes at a speed $u$ with $g<2u\,T$ ($T$: the time until the next update), and the spheres whose collider bound stops covering their motion within $T$ (their partner is not known yet: the worst one of the scene). A collision must not start or end at a coarse step: the onset overlap, anywhere in $(0,u\Delta t]$, creates energy. Computed only when some collision could bind; a settled bed is unaffected. A pair of YADE's linear laws (``FrictPhys`` of ``Ip2_FrictMat_FrictMat_FrictPhys``, :yref:`ViscElPhys` of ``Ip2_ViscElMat_ViscElMat_ViscElPhys``), stiff from its first touch, gets in (b) the contact its Ip2 functor will compute from the two materials: :yref:`safety<DepthTimeStepper.safety>` x that contact's leapfrog limit (damped) on the pair's effective mass, whatever the speed and nCollision (docs/physics.md §13); a physics functor whose contacts the criterion cannot predict is named in :yref:`unprotectedLaws<DepthTimeStepper.unprotectedLaws>`.
* **collision accuracy** (:yref:`collisionTolerance<DepthTimeStepper.collisionTolerance>` > 0) — the same collisions, each with its own number of steps per collision time, the larger of $n_{collision}$ and $n(tol, e, \xi)$ from the error model fitted to binary collisions (docs/accuracy.md; pkg/nsd/CollisionErrorModel.hpp): the smallest $n$ at which the realised restitution of a collision with restitution $e$ and damping exponent $\xi$ is within the relative error $tol$ at every onset phase. $e$ and $\xi$ are the pair's own: a contact's from its physics (:yref:`NSDPhys` $\eta_n$, $\xi$ at its impact speed; Hertz-Mindlin's ``betan`` or ``beta``), a pair not in contact yet from the scene's Ip2 functor and the two materials (the most damped material for an 'unseen' sphere). Steps the model asks for 1 % (its margin of 1.2 included): 6.6 elastic, 8.3 at $e=0.9$, 29 at $e=0.5$, 78 at $e=0.3$, 263 at $e=0.1$ ($\xi=1/4$; docs/accuracy.md).

**Where it goes in O.engines**: anywhere - after ForceResetter, after InteractionLoop (where YADE's scripts place GlobalStiffnessTimeStepper) or after NewtonIntegrator; the steps are the same within one update's growth. The first update is capped like every other: its growth cap multiplies the a-priori step (Rayleigh and depth, what the stepper takes before contacts exist), so contacts that no load has built up yet (a packing created just touching) cannot give a huge first step (docs/physics.md §11).

The step never grows by more than :yref:`maxGrowth<DepthTimeStepper.maxGrowth>` per update (the collision criterion lowers it after that cap, without :yref:`safety<DepthTimeStepper.safety>`: it is an accuracy criterion).

**Between full estimates** — the NSD law compares every contact's stiffness, dashpot and normal with those of the last full estimate (kept in :yref:`NSDPhys`, not saved), in the loops the checks read (:yref:`watchUntil<DepthTimeStepper.watchUntil>`). For the same contacts $K'=\sum_c k'_c w_cw_c^T\preceq rK$ with $r=\max_c k'_c/k_c$ (the same for the dashpots), so $\lambda_{max}(B'(\Delta t))\le r\lambda_{max}(B(\Delta t))$ and the limit is at least the last estimate's over $r$ (removed contacts only lower $K$); $r$ counts up to $1+$ :yref:`checkTolerance<DepthTimeStepper.checkTolerance>`/2, and a contact stiffer than that (a weak contact changes most) or a new one adds its own terms instead, bounded by $k\sum_d|Sw_d|^2\le k\sum(1/m+|a|^2/I_{min})$ over its turning bodies ($\lambda(B+dB)\le\lambda(B)+\lambda(dB)$). After a converged, trusted spectral estimate (the iteration goes on over full updates until then), an update whose contacts all are watched NSD contacts of bodies that move by themselves (no clump member, no off-centre force between two moving bodies), with the same bodies, no normal turned by more than :yref:`tolerance<DepthTimeStepper.tolerance>` (a first-order change of that size: not certified; a contact whose normal turned further counts as a new one, its own terms added: $K'\preceq rK+k'w'w'^T$, the old term dropped only lowers $K'$) and a bounded limit whose step (safety times the bound) is within $1+$ checkTolerance of the step a full estimate would take (the last estimate's, cut by the growth cap and the collision criterion: a collision may set a step far below the last estimate, in an impact or a bed at rest whose rattlers set the step), less than :yref:`refreshInterval<DepthTimeStepper.refreshInterval>` steps after the last full estimate, takes the smaller of that cut step and the bound's (:yref:`checked<DepthTimeStepper.checked>`; ``+check`` in :yref:`governing<DepthTimeStepper.governing>` unless a collision sets the step): no gathering, ordering or iteration; the collision criterion runs as at every update. Any other update is a full estimate. Not under yade.mpy's parallelMode (every update full).

**timeStepUpdateInterval = 0: automatic, the default** (:yref:`TimeStepper.timeStepUpdateInterval`) — the stepper updates where the limit may have moved (docs/physics.md §12): after an update it measures the limit's rate of fall since the update before; the window to the next update doubles (up to :yref:`refreshInterval<DepthTimeStepper.refreshInterval>`) while the fall extrapolated over it stays within 5 %, is cut to what keeps it there otherwise, and starts again at one step when the step of the last window was above the limit found at its end; the step is lowered by the fall predicted over the window, and the collision criterion looks ahead over it. Nothing is read between updates: a change that starts faster than the last rate (a wall set moving, stiffnesses changed from Python) is seen at the next update. An update is a checked one (*Between full estimates*, the NSD law watching the loop before it only) or a full estimate. Interval 1 checks at every step; yade.mpy's parallelMode updates at every step.

Default safety 0.9: what is certified and what is not. For the contacts as linearised at the update the criterion is exact (docs/physics.md §9: the leapfrog loses stability only through an eigenvalue $-1$ of its step matrix, where $\lambda_{max}(B(\Delta t))=4$, $B(\Delta t)=M^{-1/2}(\Delta t^2K+2\Delta t\,C)M^{-1/2}$, increasing with $\Delta t$).

* ``gershgorin`` is certified: no row of $|B(\Delta t)|$ sums to more than $\Delta t^2k_i+2\Delta t\,c_i$ ($k_i$, $c_i$: the Gershgorin row sums of $M^{-1/2}KM^{-1/2}$, $M^{-1/2}CM^{-1/2}$), and the step is the smallest root of $\Delta t^2k_i+2\Delta t\,c_i=4$ over the rows, so $\lambda_{max}(B)\le4$ holds by construction (up to rounding): a lower bound of the limit.
* ``spectral`` is not: the iterated unit vector $v$ has $v^TB(\Delta t)v=4$, so $\lambda_{max}(B)\ge4$ and the estimate lies at or above the limit. Its residual $\rho=|Bv-4v|/4\le$ :yref:`residualTolerance<DepthTimeStepper.residualTolerance>` proves only that *some* eigenvalue of $B$ lies within $4\rho$ of 4 (Krylov-Weinstein), not the largest. If it is the largest - the iteration has converged on the top mode, which the warm start, the seeding at the stiffest Gershgorin row and the distrust after a jump aim at but cannot prove - then $B(\theta\Delta t)\preceq\theta B(\Delta t)$ for $\theta\le1$ puts the limit at $\Delta t/(1+\rho)$ or above ($\Delta t/\sqrt{1+\rho}$ undamped): 0.990 $\Delta t$ at the default tolerance $10^{-2}$.
* neither covers how the scene changes until the next update: contacts stiffening beyond their linearisation, new contacts the collision criterion does not see coming.

So 0.9 is not derived from a certified bound: it leaves 10 % for the unproven top mode and for the change over an update interval (tests/test_depth_stepper_limits.py checks the step at 0.85-1 of the exact limit of columns and beds). A certified default nearer 0.95 would need a certified upper bound of $\lambda_{max}(B)$ near 4 - e.g. Kato-Temple's $\lambda_{max}\le4+16\rho^2/(4-\alpha)$, which needs a certified upper bound $\alpha<4$ of the second eigenvalue (the power iteration and Gershgorin give none; Lanczos' Ritz values are lower bounds too) - and a bound on the stiffness change over an update interval.)""",
		((Real,safety,0.9,Attr::triggerPostLoad,"Safety factor in (0, 1] applied to the governing criterion (what it covers: the class description, *Default safety*)."))
		((Real,maxGrowth,1.05,Attr::triggerPostLoad,"Largest allowed ratio of the new step to the previous one (>= 1), as GlobalStiffnessTimeStepper's 1.05; at the first update, to the a-priori step (Rayleigh, depth)."))
		((int,maxSweeps,20,Attr::triggerPostLoad,"Largest number of power-iteration sweeps per update (>= 1; at least 2 are made, convergence being judged between sweeps of the same update; all of them while :yref:`distrusting<DepthTimeStepper.distrusting>`)."))
		((int,recoverySweeps,200,Attr::triggerPostLoad,"After a jump of the ratio of the Gershgorin bound to the spectral estimate (a new stiff mode), the number of power-iteration sweeps (>= 1, accumulated over updates) after which a converged estimate is trusted again even if the ratio has not come back within 10 % of its value before the jump."))
		((Real,tolerance,1e-3,Attr::triggerPostLoad,"Relative change of the step estimate between two sweeps below which the iteration may have converged."))
		((Real,residualTolerance,1e-2,Attr::triggerPostLoad,"... and relative residual $|Bv-4v|/4$ of the iterated vector (> 0) below which it has converged: a small change alone is no proof in clustered or localised spectra."))
		((Real,nCollision,7,Attr::triggerPostLoad,"Steps per Hertz collision time of the collision criterion, $\\Delta t\\le t_c/n_{collision}$ (>= 1; 0: off). At 7 a binary collision never rebounds faster than its en at any onset phase (the law's step share, docs/physics.md §2.1), and an elastic one realises e within 1 % of 1; a damped one loses more (what it realises: docs/accuracy.md; a bound on it: :yref:`collisionTolerance<DepthTimeStepper.collisionTolerance>`)."))
		((Real,collisionTolerance,0,Attr::triggerPostLoad,"Largest relative error of the realised restitution of the collisions the scene is about to have, in (0, 1) (0: off, the stability and :yref:`nCollision<DepthTimeStepper.nCollision>` criteria only): the step is also at most $t_c(v)/n(tol, e, \\xi)$ per collision, from the error model of binary collisions (docs/accuracy.md). E.g. 0.01: a binary collision's e within 1 % at every onset phase. Where several collisions can overlap in time (more than one pair of bodies can touch: a gas), a fast one cuts the step while a slow one lasts, and YADE's leapfrog takes $v \\mathrel{+}= a\\Delta t_{new}$ across a change, not the variable-step $a(\\Delta t_{old}+\\Delta t_{new})/2$: a first-order kick (the slow collision up to 2 % off at 0.01). So the stepper gives the bodies of the collisions in progress the missing $a(\\Delta t_{old}-\\Delta t_{new})/2$ in the step after each change (it runs in that step whatever :yref:`timeStepUpdateInterval<TimeStepper.timeStepUpdateInterval>`), and asks the model for 0.6 tol: a collision started at its own step and ended at a finer one still realises up to 1.45x the error of its worst phase (docs/accuracy.md). Measured in the 32-sphere gas of scripts/bench_collision_tolerance.py (two seeds): every collision within 0.59 % at 0.01 and 0.19 % at 0.003, at 0.64-0.82x the CPU time of the best fixed step that does. A settled bed's steps are unchanged (collisions slower than a fall over their static overlap keep nCollision), and the stepper's own work grows by 0.9 % of a step (docs/accuracy.md); a granular gas gets the fine step only while it collides."))
		((Real,checkTolerance,0.02,Attr::triggerPostLoad,"Largest relative lowering of the step by checked updates (in [0, 1); 0: every update a full estimate, whatever sets the step) before a full estimate is made: the step of the check's bound (class description, *Between full estimates*) must stay within 1 + checkTolerance of the step a full estimate would take (the last estimate's, cut by the growth cap and the collision criterion); its stiffness ratio counts up to 1 + checkTolerance/2, stiffer contacts add their own terms. The step of a checked update is at most that much below the one a full estimate would give, and never above the bound."))
		((int,refreshInterval,100,Attr::triggerPostLoad,"Largest number of steps between two full estimates of the contact criterion (>= 1) when updates in between are taken from the check (class description, *Between full estimates*); also the longest automatic interval (timeStepUpdateInterval = 0). 1: every update is a full estimate."))
		((bool,collisionReference,false,Attr::noSave,"Compute the collision criterion by the full scan of every sphere and potential pair, without its skip bounds: the reference its tests compare the skips with (the same steps, slower)."))
		((bool,collect,true,,"Read the contacts while InteractionLoop processes them (a :yref:`ContactCollector` in its callbacks) rather than by scanning all interactions, most of which are virtual; the scan remains the fallback (first step, no InteractionLoop). Only for an update predicted to be a full estimate: certainly after an estimate that cannot be checked or when a refresh is due; after a full estimate, if one followed the last full estimate of the same collision state (whether a collision set its step); after a checked update, if another fall of :yref:`checkMargin<DepthTimeStepper.checkMargin>` like its last one would use it up (docs/cost.md). A checked update takes the contacts in an impact phase from the NSD law, and a full estimate without a collection scans (in parallel, the same contacts a step later)."))
		((bool,parallelMode,true,,"Under YADE's MPI module (:ref:`yade.mpy<mpy>`: the scene split into subdomains, one per process), reduce every criterion over the processes, so that all take the same step, safe for the whole scene: Rayleigh and the depth criterion over all spheres, the contacts' power iteration on the global system (each process iterates on its own bodies' rows, which are complete there, and takes the vector entries of its copies of the neighbours' bodies from their owners before each sweep; sums and maxima are reduced), the collision criterion as the smallest over the processes; at every update, from iteration 0, on processes without contacts too. Same name and meaning as :yref:`GlobalStiffnessTimeStepper.parallelMode`, but on by default (it does nothing outside mpy, or in a YADE built without MPI): false gives each process its own step, which breaks the simulation, for comparison only. Bodies of the master (subdomain 0) must be immovable (walls), as in mpy's own examples: the master computes no contacts."))
		((Real,previousDt,NaN,,"Step set by the previous update (NaN before the first)."))
		((Real,dtRayleigh,NaN,(Attr::readonly|Attr::noSave),"Rayleigh criterion of the last update (NaN if not computed)."))
		((Real,dtDepth,NaN,(Attr::readonly|Attr::noSave),"Gravity-depth criterion of the last update (NaN if not computed)."))
		((Real,depthLoad,NaN,(Attr::readonly|Attr::noSave),"Overburden W per bottom particle used by the depth criterion [N]."))
		((Real,dtGershgorin,NaN,(Attr::readonly|Attr::noSave),"Undamped contact criterion from the Gershgorin bound (NaN if not computed)."))
		((Real,dtSpectral,NaN,(Attr::readonly|Attr::noSave),"Undamped contact criterion from the power-iteration estimate (NaN if not computed)."))
		((Real,zeta,0,(Attr::readonly|Attr::noSave),"Equivalent damping ratio of the damping factor $f=\\sqrt{1+\\zeta^2}-\\zeta$."))
		((Real,dampingFactor,1,(Attr::readonly|Attr::noSave),"Damped criterion over the undamped one of the same kind (spectral or Gershgorin; 1: no damping)."))
		((Real,residual,NaN,(Attr::readonly|Attr::noSave),"Relative residual of the iterated vector in the last update (NaN if none)."))
		((int,sweeps,0,(Attr::readonly|Attr::noSave),"Power-iteration sweeps used in the last update."))
		((bool,converged,false,(Attr::readonly|Attr::noSave),"Whether the power iteration converged in the last update (and is trusted: false while :yref:`distrusting<DepthTimeStepper.distrusting>`)."))
		((bool,distrusting,false,(Attr::readonly|Attr::noSave),"Whether the spectral estimate is distrusted since the ratio of the Gershgorin bound to it jumped by more than 10 % (a new stiff, localised mode, e.g. an impact): the vector was seeded at the stiffest Gershgorin row and the bound governs until the estimate has converged on the new spectrum."))
		((bool,rotations,false,(Attr::readonly|Attr::noSave),"Whether rotational degrees of freedom entered (friction active, or a normal force off a moving body's centre: clumps, boxes, facets)."))
		((int,contacts,0,(Attr::readonly|Attr::noSave),"Number of loaded contacts seen in the last update."))
		((Real,dtCollision,NaN,(Attr::readonly|Attr::noSave),"Collision criterion of the last update, $t_c(v)/n$ of the shortest collision step found, n = :yref:`collisionSteps<DepthTimeStepper.collisionSteps>` (NaN if not computed or none found)."))
		((Real,collisionSteps,NaN,(Attr::readonly|Attr::noSave),"Steps per collision time of the collision that gave dtCollision: nCollision, or the error model's $n(tol, e, \\xi)$ when larger (NaN if none)."))
		((Real,collisionRestitution,NaN,(Attr::readonly|Attr::noSave),"Restitution $e$ of that collision the error model was evaluated for (NaN if none or collisionTolerance is 0)."))
		((Real,collisionSpeed,NaN,(Attr::readonly|Attr::noSave),"Speed $v$ of the collision that gave dtCollision [m/s]: a contact's equivalent impact speed, or a pair's approach speed."))
		((Vector2i,collisionPair,Vector2i(-1,-1),(Attr::readonly|Attr::noSave),"Ids of the bodies of that collision (second -1: the partner of an 'unseen' sphere is not known)."))
		((std::string,collisionSource,"",(Attr::readonly|Attr::noSave),"What gave dtCollision: 'contact' (a real contact in its impact phase), 'pair' (a potential interaction closing fast) or 'unseen' (a sphere whose collider bound lapses before the next update, against the worst partner of the scene)."))
		((std::string,unreadDamping,"",(Attr::readonly|Attr::noSave),"Class of contacts whose dashpots, if they have any, the last full estimate cannot read (a NormShearPhys other than NSDPhys, MindlinPhys, ViscElPhys and the plain linear FrictPhys), taken as undamped - a damped one's limit may be lower than the step; logged once per class. Empty if none."))
		((std::string,unprotectedLaws,"",(Attr::readonly|Attr::noSave),"Physics functors of the live loops whose contacts the collision criterion cannot predict before they exist (other than NSD, Hertz-Mindlin, FrictPhys and ViscElPhys ones): a new contact of theirs is seen at the next update only; logged once. Empty if none."))
		((std::string,contactSource,"",(Attr::readonly|Attr::noSave),"Where the last update read the contacts: 'loop' (collector) or 'scan'."))
		((std::string,contactError,"",(Attr::readonly|Attr::noSave),"Why the last update could compute no criterion (contacts with non-finite stiffness, damping, normal or lever arm; logged as an error), empty if it could; O.dt is then kept, never replaced by another criterion."))
		((bool,checked,false,(Attr::readonly|Attr::noSave),"Whether the last update took the step from the check against the last full estimate (the class description, *Between full estimates*) rather than from a full estimate."))
		((std::string,fullReason,"",(Attr::readonly|Attr::noSave),"Why the last update was a full estimate rather than a checked one ('' if checked): 'no NSD law', 'other laws' (the loop has other Law2 functors, whose contacts are not watched, or NSD laws are in several loops), 'distributed', 'invalid contacts' (non-finite data read), 'last estimate not checkable' (not converged, Rayleigh/depth, unwatched contacts), 'bodies', 'new contacts' (that the law cannot bound, or whose data is not finite), 'normal turned', 'refresh' (refreshInterval), 'last loop not seen' (the law's watch is not of the loop this update follows: see :yref:`watchUntil<DepthTimeStepper.watchUntil>`), 'interval changed' (to one above 1 since the last estimate, which did not look ahead), 'stiffer' (the bound's step more than checkTolerance below the one a full estimate would take; always when checkTolerance is 0)."))
		((Real,checkRatio,NaN,(Attr::readonly|Attr::noSave),"Largest ratio r of a contact's stiffness or dashpot to the one of the last full estimate, as the last update read it (NaN if the check was not valid)."))
		((Real,checkLimit,NaN,(Attr::readonly|Attr::noSave),"The check's lower bound of the current limit (before safety) as the last update read it, from the last full estimate's and the terms of new and stiffened contacts (NaN if the check was not valid)."))
		((Real,checkMargin,NaN,(Attr::readonly|Attr::noSave),"Of a checked update: by how much the bound's step may still fall before the check fails, safety x :yref:`checkLimit<DepthTimeStepper.checkLimit>` x (1 + checkTolerance) / the step a full estimate would take, minus 1 (NaN otherwise). Its fall from update to update predicts the next full estimate, for which the loop collects (:yref:`collect<DepthTimeStepper.collect>`)."))
		((int,updates,0,(Attr::readonly|Attr::noSave),"Number of updates (checked or full) since the stepper was created or loaded."))
		((int,fullUpdates,0,(Attr::readonly|Attr::noSave),"Number of full estimates among them."))
		((int,collections,0,(Attr::readonly|Attr::noSave),"Number of those updates for which the loop before them read the contacts (:yref:`collect<DepthTimeStepper.collect>`; used by a full estimate, wasted by a checked update)."))
		((std::string,governing,"",(Attr::readonly|Attr::noSave),"Criterion that set the step: rayleigh, depth, contact time (before contacts exist: the shortest :yref:`ViscElMat.tc` of the materials over nCollision, docs/physics.md §11), spectral or gershgorin ('+damping' when the damping factor applied; '+growth' when capped by maxGrowth), or collision when the collision criterion lowered it; '+check' when the update was checked against the last full estimate, whose criterion it names (a checked update whose step a collision set says collision only)."))
		,
		/*ctor*/ timeStepUpdateInterval = 0;,
		.add_property("timeStepUpdateInterval",&DepthTimeStepper::getInterval,&DepthTimeStepper::setInterval,"Update interval in steps (>= 1), or 0 (the default): automatic, a window chosen from how fast the limit falls (the class description, *timeStepUpdateInterval = 0*).")
		.add_property("watchUntil",&DepthTimeStepper::getWatchUntil,"The last iteration whose :yref:`InteractionLoop` the NSD law watches for the check (the class description, *Between full estimates*): the loop the next update follows, set at every update (-1: no watch). The law watches only the loops the checks read - the one before each update - since its watch costs about a third of its work (docs/cost.md); so a dead or removed stepper leaves the law at its own cost within one update interval, and an update that follows a loop that was not watched (the interval changed meanwhile, the stepper dead for a while, O.resetTime()) is a full estimate ('last loop not seen').")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(DepthTimeStepper);

} // namespace yade
