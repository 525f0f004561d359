// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "DepthTimeStepper.hpp"
#include "CellRamp.hpp"
#include "CollisionOnset.hpp"
#include "InputErrorRaiser.hpp"
#include "NSDKernels.hpp"
#include "TimeStepCriteria.hpp"
#include <core/Scene.hpp>
#include <exception>
#include <pkg/common/ElastMat.hpp>
#include <pkg/common/GravityEngines.hpp>
#include <pkg/common/Sphere.hpp>
#include <core/InteractionLoop.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <pkg/dem/ViscoelasticPM.hpp>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((DepthTimeStepper));
CREATE_LOGGER(DepthTimeStepper);

namespace {
	// the first iteration's sweeps, in maxSweeps (contactCriterion): a loaded scene's needs 2-4 x (a settled bed 76); a
	// cold start after bodies were added keeps maxSweeps (factories add bodies often)
	const int FIRST_SWEEPS = 5;
	// a periodic cell's ramp step this far below O.dt updates at once (isActivated); a smaller gap waits for the window
	const Real RAMP_SLACK = 0.02;
}

void DepthTimeStepper::postLoad(DepthTimeStepper&)
{
	auto bad = [](const std::string& attr, const std::string& rule, Real v) {
		throw std::invalid_argument("DepthTimeStepper." + attr + " must be " + rule + ", got " + std::to_string(v));
	};
	if (!(safety > 0 && safety <= 1)) bad("safety", "in (0, 1]", safety);
	if (!(maxGrowth >= 1)) bad("maxGrowth", ">= 1", maxGrowth);
	if (maxSweeps < 1) bad("maxSweeps", ">= 1", maxSweeps);
	if (recoverySweeps < 1) bad("recoverySweeps", ">= 1", recoverySweeps);
	if (!(tolerance > 0 && tolerance < 1)) bad("tolerance", "in (0, 1)", tolerance);
	if (!(residualTolerance > 0)) bad("residualTolerance", "> 0", residualTolerance);
	if (!(nCollision == 0 || nCollision >= 1)) bad("nCollision", ">= 1 (or 0: off)", nCollision);
	if (!(collisionTolerance == 0 || (collisionTolerance > 0 && collisionTolerance < 1)))
		bad("collisionTolerance", "in (0, 1) (or 0: off)", collisionTolerance);
	if (collisionQuantities != "normal" && collisionQuantities != "all")
		throw std::invalid_argument("DepthTimeStepper.collisionQuantities must be 'normal' or 'all', got '" + collisionQuantities + "'");
	if (refreshInterval < 1) bad("refreshInterval", ">= 1", refreshInterval);
	if (!(rampSteps >= 0 && std::isfinite(rampSteps))) bad("rampSteps", "finite and >= 0 (0: off)", rampSteps);
}

bool DepthTimeStepper::isActivated()
{
	if (!active) return false;
	// a first update that read no contacts (the stepper before the loop) while the collider has pairs: the second is
	// due at the next step, whatever the interval (a packing created overlapping touches in the loop after it).
	// (Distributed: the pairs are each process's; every process updates at every step there.)
	const bool firstContacts = updates == 1 && contacts == 0 && !distribution && scene->interactions->size() > 0;
	updateDue = !computedOnce || firstContacts || (timeStepUpdateInterval == 0 ? autoDue() : scene->iter % timeStepUpdateInterval == 0);
	// a cell's strain rate that began to ramp since the last update (a new goal, the stress past it): at once
	// (distributed: every process updates at every step already)
	if (!updateDue && scene->isPeriodic && !distribution) {
		engines.update(scene, this);
		updateDue = !engines.cellControllers.empty() && cellRampStep(scene, engines.cellControllers, rampSteps) < (1 - RAMP_SLACK) * scene->dt;
	}
	// also in the step after a change of the step, whatever the interval: to apply StepChange's correction
	return updateDue || change.due(scene);
}

void DepthTimeStepper::action()
{
	if (updateDue) computeTimeStep(scene);
	else change.apply(scene); // between updates: only the correction of the change the last update made
}
bool DepthTimeStepper::autoDue()
{
	// distributed: every process must take the same decision, which would need a reduction per step; bodies added
	// (a factory, an impactor from Python): their contacts are not in the last update's limit
	// (every update ends with estimateBodies the body count)
	return distribution || scene->iter < lastIter || scene->iter - lastIter >= horizon || scene->bodies->size() != estimateBodies;
}

void DepthTimeStepper::planWindow(Real limit, Real ref, long refIter, Real dtBefore, bool restart, Real undamped, Real undampedRef)
{
	if (timeStepUpdateInterval != 0) return;
	auto d = [](Real x) { return std::isfinite(x) ? double(x) : NAN; };
	// a collision that holds the step below the limit: the fall of the limit it can absorb
	const Real slack = collisionSet > 0 && std::isfinite(limit) && limit > 0 ? 1 - scene->dt / (safety * limit) : 0;
	window.plan(scene->iter, d(limit), d(ref), refIter, double(dtBefore), horizon, restart || distribution, growthCapped, d(undamped), d(undampedRef), d(slack));
	horizon = window.steps;
}

long DepthTimeStepper::collisionWindow() const { return std::max(1L, long(std::ceil(collisionSet))); }

Vector3r DepthTimeStepper::sceneGravity()
{
	engines.update(scene, this); // NewtonIntegrator's and any GravityEngine's
	return engines.gravity();
}

void DepthTimeStepper::rayleighAndDepth(const Vector3r& g)
{
	const Real gNorm = g.norm();
	const Vector3r down  = gNorm > 0 ? Vector3r(g / gNorm) : Vector3r::Zero();
	Real           tR    = Mathr::MAX_REAL;
	Real           deepest = -Mathr::MAX_REAL, weight = 0;
	const Body*    deep  = nullptr;
	std::vector<std::pair<Real, Real>> depthAndRadius; // of dynamic spheres, for the bottom layer
	for (const auto& b : *scene->bodies) {
		if (!b || !b->isDynamic() || (distribution && !distribution->owns(b->id))) continue;
		const auto* sph = dynamic_cast<const Sphere*>(b->shape.get());
		const auto* mat = dynamic_cast<const ElastMat*>(b->material.get());
		if (!sph || !mat) continue;
		// a material given by its contact time: its law uses neither young nor Hertz (materialContactStep instead)
		if (const auto* v = dynamic_cast<const ViscElMat*>(mat))
			if (definedByContactTime(v)) continue;
		tR = math::min(tR, Real(nsd::rayleighTime(sph->radius, mat->young, mat->poisson, mat->density)));
		if (gNorm > 0) {
			const Real p = b->state->pos.dot(down);
			depthAndRadius.emplace_back(p, sph->radius);
			weight += b->state->mass * gNorm;
			if (p > deepest) {
				deepest = p;
				deep    = b.get();
			}
		}
	}
	// over all subdomains: each sphere counted by its owner (mpy keeps copies of the neighbours' spheres)
	tR = globalMin(tR);
	if (tR < Mathr::MAX_REAL) dtRayleigh = tR;
	if (!(gNorm > 0)) return;
	const Real deepestAll = globalMax(deepest);
	if (deepestAll == -Mathr::MAX_REAL) return; // no dynamic sphere anywhere
	// overburden per particle at the bottom: the whole weight shared by the spheres of the bottom layer
	Real nBottom = 0;
	for (const auto& pr : depthAndRadius)
		if (pr.first >= deepestAll - pr.second) ++nBottom;
	depthLoad = globalSum(weight) / globalSum(nBottom);
	Real dt   = Mathr::MAX_REAL; // from the deepest sphere, on the process that owns it
	if (deep && deepest == deepestAll) {
		const auto* mat = static_cast<const ElastMat*>(deep->material.get());
		const Real  R   = static_cast<const Sphere*>(deep->shape.get())->radius;
		const Real  Kn  = nsd::hertzCoefficient(nsd::effectiveModulus(mat->young, mat->poisson, mat->young, mat->poisson), R / 2);
		dt              = nsd::depthTime(deep->state->mass, Kn, depthLoad);
	}
	dtDepth = globalMin(dt);
}

void DepthTimeStepper::distribute()
{
	const bool distributed = parallelMode && SubdomainDistribution::distributedScene(scene);
	if (distributed && !distribution) distribution.reset(new SubdomainDistribution(scene));
	if (!distributed) distribution.reset();
	spectrum.setDistribution(distribution.get());
}

void DepthTimeStepper::installCollector()
{
	if (engines.loops.empty()) return;
	InteractionLoop* loop = engines.loops.front(); // the first one, live or not
	for (const auto& cb : loop->callbacks)
		if (auto c = YADE_PTR_DYN_CAST<ContactCollector>(cb)) collector = c; // e.g. after O.load
	if (!collector) {
		collector = shared_ptr<ContactCollector>(new ContactCollector);
		loop->callbacks.push_back(collector);
		engines.update(scene, this); // (a new callback: the signature again)
	}
}

bool DepthTimeStepper::beforeCollectingLoop() const
{
	// read from the engine list, not inferred from iteration numbers
	for (size_t i = 0; i < engines.loopsBefore; ++i)
		for (const auto& cb : engines.loops[i]->callbacks)
			if (cb == collector) return false;
	return true;
}

ContactBatch DepthTimeStepper::scanContacts()
{
	auto& parts   = spectrum.contactParts();
	contactSource = "scan";
	ContactBatch batch;
	// Split over the threads in contiguous chunks (static schedule), each into its own part and batch: the
	// spectrum orders the contacts, so the estimate is the serial scan's to the last bit, and the batches merged
	// in thread order give the serial one's first invalid contact and order of impacts.
	InteractionContainer& intrs = *scene->interactions;
	const long            n     = long(intrs.size());
#ifdef YADE_OPENMP
	const int threads = std::max(1, std::min(omp_get_max_threads(), int(n / 1024) + 1)); // a small scene: one
#else
	const int threads = 1;
#endif
	parts.resize(size_t(threads));
	for (auto& p : parts) // all of them: the team may be smaller than asked for
		p.clear();
	std::vector<ContactBatch>       batches(static_cast<size_t>(threads));
	std::vector<std::exception_ptr> failed(static_cast<size_t>(threads)); // rethrown after the region
#ifdef YADE_OPENMP
#pragma omp parallel num_threads(threads) if (threads > 1)
#endif
	{
#ifdef YADE_OPENMP
		const int t = omp_get_thread_num();
#else
		const int t = 0;
#endif
#ifdef YADE_OPENMP
#pragma omp for schedule(static)
#endif
		for (long i = 0; i < n; ++i) {
			if (failed[size_t(t)]) continue;
			try {
				Interaction* I = intrs[size_t(i)].get();
				if (I->isReal()) readContact(I, scene, kinds, batches[size_t(t)], parts[size_t(t)]);
			} catch (...) { // (an exception may not leave the region: it would terminate the process)
				failed[size_t(t)] = std::current_exception();
			}
		}
	}
	for (const auto& e : failed)
		if (e) std::rethrow_exception(e);
	for (const ContactBatch& b : batches)
		batch.merge(b);
	return batch;
}

bool DepthTimeStepper::takeCollected(ContactBatch& batch)
{
	if (collect && !collector) installCollector();
	if (!collector) return false;
	// the loop whose data this update may use: the previous step's if the stepper runs before it
	const long expected = beforeCollectingLoop() ? scene->iter - 1 : scene->iter;
	if (collect && collector->fresh && collector->collectedIter == expected) {
		++collections;
		batch = collector->take(spectrum.contactParts());
		return true;
	}
	collector->fresh = false; // whatever it holds is not for this update
	return false;
}

long DepthTimeStepper::nextUpdate() const
{
	// isActivated's next multiple of the interval, or the next step while none has set dt (automatic interval:
	// the end of the horizon; an earlier update scans)
	return !computedOnce ? scene->iter + 1
	                     : timeStepUpdateInterval == 0 ? lastIter + horizon
	                                                   : (lastIter / timeStepUpdateInterval + 1) * timeStepUpdateInterval;
}

void DepthTimeStepper::armCollector()
{
	if (!collector) return;
	// the loop before the next update (an earlier one, bodies added or a ramp, scans)
	const long next      = nextUpdate();
	collector->collectAt = !collect ? -1 : beforeCollectingLoop() ? next - 1 : next;
}

void DepthTimeStepper::scaleBody(const Body& b, bool rot, bool exactAspherical, double amplified)
{
	// immovable bodies and clump members (their clump carries their dofs) keep 0
	if (b.isClumpMember() || !b.isDynamic()) return;
	const int      dofs    = rot ? 6 : 3;
	const unsigned blocked = b.state->blockedDOFs;
	double*        sb      = &spectrum.scale()[size_t(b.id) * dofs];
	const double   amp     = b.state->isDamped ? amplified : 1.;
	for (int a = 0; a < 3; ++a) {
		if (!(blocked & (State::DOF_X << a)) && b.state->mass > 0) sb[a] = amp / std::sqrt(b.state->mass);
		if (rot && !(blocked & (State::DOF_RX << a)) && b.state->inertia[a] > 0) sb[3 + a] = amp / std::sqrt(b.state->inertia[a]);
	}
	if (rot && exactAspherical && b.isAspherical() && !(blocked & State::DOF_RXRYRZ)) {
		const Matrix3r        R = b.state->ori.toRotationMatrix();
		std::array<double, 9> Rt;
		for (int i = 0; i < 3; ++i)
			for (int j = 0; j < 3; ++j)
				Rt[size_t(3 * i + j)] = R(j, i);
		spectrum.setFrame(int(b.id), Rt);
	}
}

void DepthTimeStepper::gatherBodies(bool rot, bool all)
{
	const auto& B = scene->bodies->body;
	if (!all) {
		spectrum.reset(int(B.size()), rot ? 6 : 3);
		scaled.assign(B.size(), 0);
		estimateDamping = engines.numericalDamping();
	}
	// NewtonIntegrator's rotational mass: R diag(I) R^T (I principal in the body's frame R = ori) for an
	// aspherical body under its exact aspherical integrator with no rotation blocked, else diag(I) in the
	// global axes (its spherical integrator divides the torque by inertia component-wise).
	const bool exactAspherical = engines.exactAsphericalRot();
	// NewtonIntegrator's damping D scales a damped body's acceleration by 1 + D where it opposes the velocity,
	// as it does at every step of the leapfrog's sign-flipping mode: that body's mass enters as m / (1 + D)
	const double amplified = std::sqrt(1 + double(estimateDamping));
	auto         scale     = [&](size_t k) {
                if (k >= scaled.size() || scaled[k]) return;
                scaled[k] = 1;
                if (B[k]) scaleBody(*B[k], rot, exactAspherical, amplified);
	};
	if (!all) { // the bodies the contacts touch: all that the bound reads (a pour's falling bodies are not read)
		for (const auto& part : spectrum.contactParts())
			for (const nsd::SpectralContact& c : part) {
				scale(size_t(c.body1));
				scale(size_t(c.body2));
			}
		return;
	}
	// the others, before an iteration: its start vector and first sweep read every dof (the same values as one
	// pass over all bodies, to the last bit)
	for (size_t k = 0; k < B.size(); ++k)
		scale(k);
}

DepthTimeStepper::Limit DepthTimeStepper::contactCriterion()
{
	// A new stiff, localised mode (an impact) may hardly show in the warm-started iteration, but it shows
	// in the Gershgorin bound, which sees every row: a jump of their ratio seeds the iteration at the
	// stiffest row, and the estimate stays distrusted (the bound governs) until it has converged on the new
	// spectrum - the ratio back to where it was, or recoverySweeps sweeps made since the jump.
	const Real jumpAt = std::isfinite(trustedRatio) ? 1.1 * trustedRatio : 0;
	gatherBodies(rotations, true);
	// the first iteration has no vector to start from: up to FIRST_SWEEPS x maxSweeps, so that a loaded scene (a
	// settled bed, a saved state) starts at its spectral limit, not at the bound's
	const int  sweepsNow = sweptOnce ? maxSweeps : FIRST_SWEEPS * maxSweeps;
	const auto est    = spectrum.powerIteration(sweepsNow, tolerance, residualTolerance, distrusting ? 0 : jumpAt);
	if (!(est.gershgorin > 0)) return {};
	sweptOnce    = true;
	dtGershgorin = 2 / std::sqrt(est.gershgorin);
	boundSweeps  = est.boundSweeps;
	sweeps       = est.sweeps;
	converged    = est.converged;
	if (est.lambda > 0) dtSpectral = 2 / std::sqrt(est.lambda);
	// (of the plain rows, at every iteration: the same kind of ratio as the trusted one)
	const Real ratio = est.lambda > 0 ? est.gershgorin / est.lambda : Mathr::MAX_REAL;
	// a cold start (bodies added or removed) is a new spectrum too, unless it is the first one
	const bool jumped = est.seeded || (est.coldStart && jumpAt > 0) || (jumpAt > 0 && ratio > jumpAt && !distrusting);
	if (jumped) {
		distrusting     = true;
		sweepsSinceJump = 0;
	}
	if (distrusting) {
		sweepsSinceJump += est.sweeps;
		// an estimate is confirmed by a later update, never by the one that saw the jump
		if (!jumped && converged && (ratio <= jumpAt || sweepsSinceJump >= recoverySweeps)) distrusting = false;
		else
			converged = false; // not (yet) on the new spectrum
	}
	if (converged) trustedRatio = ratio; // follows slow changes of the bed, not jumps
	residual = est.residual;
	if (converged) return dampingReported({ est.dt, "spectral" }, dtSpectral); // the damped limit itself (any mix of damping)
	// its certified lower bound, the weighted one (made by the iteration if it did not converge, else here)
	return weightedLimit(est.boundSweeps > 0 ? est : spectrum.weightedAgain());
}

DepthTimeStepper::Limit DepthTimeStepper::boundCriterion()
{
	const auto est = spectrum.bounds();
	if (!(est.gershgorin > 0)) return {};
	dtGershgorin = 2 / std::sqrt(est.gershgorin);
	Limit l       = dampingReported({ est.dtBound, "gershgorin" }, dtGershgorin);
	l.bound       = l.ofContacts;
	estimateBound = l.dt;
	return l;
}

DepthTimeStepper::Limit DepthTimeStepper::weightedCriterion()
{
	const auto est = spectrum.bounds(true);
	return est.weightedGershgorin > 0 ? weightedLimit(est) : Limit();
}

DepthTimeStepper::Limit DepthTimeStepper::weightedLimit(const nsd::ContactSpectrum::Estimate& w)
{
	dtWeighted  = 2 / std::sqrt(w.weightedGershgorin);
	boundSweeps = w.boundSweeps;
	Limit l     = dampingReported({ w.weightedDtBound, "gershgorin" }, dtWeighted);
	l.weighted  = l.ofContacts; // (compared with weighted bounds only: planWindow)
	return l;
}

DepthTimeStepper::Limit DepthTimeStepper::dampingReported(Limit l, Real undamped)
{
	l.ofContacts  = std::isfinite(l.dt);
	dampingFactor = 1;
	zeta          = 0;
	if (l.dt < (1 - 1e-12) * undamped) {
		dampingFactor = l.dt / undamped;
		zeta          = (1 - dampingFactor * dampingFactor) / (2 * dampingFactor); // f = sqrt(1+z^2) - z
		l.by += "+damping";
	}
	return l;
}

DepthTimeStepper::Step DepthTimeStepper::estimatedStep(Limit& limit)
{
	// the collisions in progress that would bind below the limit are held (CollisionHold): the last iterated limit
	// stands for the one the iteration would find
	auto free = [&](const Limit& l) { return safety * (std::isfinite(iteratedDt) ? math::max(l.dt, iteratedDt) : l.dt); };
	Step s    = proposedStep(limit, free(limit));
	// the bound itself sets the step (within rounding): only a tighter bound or the iteration can raise it; the
	// decision is the same on every process (limit, growth cap and collision are reduced)
	auto sets = [&](const Step& st, const Limit& l) { return !(st.dt < (1 - 1e-12) * safety * l.dt * fallCut); };
	if (!limit.bound || !sets(s, limit)) return s;
	// the weighted bound first while the iteration is distrusted (it would give the bound then); a trusted one
	// usually converges in its first sweeps, and the weighting would be a cost on top of them
	const Limit weighted = distrusting ? weightedCriterion() : Limit();
	if (std::isfinite(weighted.dt)) {
		limit = weighted;
		s     = proposedStep(limit, free(limit));
		if (!sets(s, limit)) return s;
	}
	const Limit iterated = contactCriterion();
	if (!std::isfinite(iterated.dt)) return s; // no iterated limit (a null start vector): the bounds' step stands
	limit = iterated;
	if (converged) iteratedDt = limit.dt;
	return proposedStep(limit);
}

void DepthTimeStepper::resetReport()
{
	governing = "";
	dtCollision = collisionSpeed = collisionSteps = collisionRestitution = NaN;
	collisionPair   = Vector2i(-1, -1);
	collisionSource = "";
	dtRayleigh = dtDepth = depthLoad = dtGershgorin = dtWeighted = dtSpectral = residual = estimateBound = NaN;
	boundSweeps   = 0;
	zeta          = 0;
	dampingFactor = 1;
	sweeps        = 0;
	converged     = false;
}

void DepthTimeStepper::checkScene()
{
	engines.update(scene, this);
	unprotectedLaws = engines.unread;
	if (!unprotectedLaws.empty() && warnedUnprotected.insert(unprotectedLaws).second)
		LOG_WARN("DepthTimeStepper: the collision criterion cannot predict the contacts of " << unprotectedLaws
		                                                                                     << ": their new contacts are seen at the next update only");
	// the materials, once per object, when the bodies or the engines changed: refused before any contact needs them
	if (computedOnce && scene->bodies->size() == checkedBodies && engines.generation == checkedEngines) return;
	checkedBodies  = scene->bodies->size();
	checkedEngines = engines.generation;
	std::set<const Material*> checkedMaterials;
	const bool hertz = engines.hertzian, linear = engines.linear;
	if (!(hertz || linear)) return;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->material || !checkedMaterials.insert(b->material.get()).second) continue;
		const std::string why = materialError(b->material.get(), hertz, linear);
		if (!why.empty()) InputErrorRaiser::raise(why + " (body " + std::to_string(b->id) + ")");
	}
}

std::string DepthTimeStepper::materialError(const Material* m, bool hertz, bool linear)
{
	auto fmt = [&](const char* attr, const char* rule, Real v) {
		return m->getClassName() + "." + attr + " must be " + rule + ", got " + std::to_string(v) + (m->label.empty() ? "" : " (material '" + m->label + "')");
	};
	const auto* e = dynamic_cast<const ElastMat*>(m);
	if (!e) return "";
	if (!(e->young >= 0 && std::isfinite(e->young))) return fmt("young", ">= 0 (0: no contact force)", e->young);
	if (const auto* v = dynamic_cast<const ViscElMat*>(m)) {
		// as its Ip2 reads it: tc with en, et; or kn, ks, cn, cs; or young with cn, cs or en
		if (std::isfinite(v->tc) || std::isfinite(v->en) || std::isfinite(v->et)) {
			if (std::isfinite(v->tc) && !(v->tc > 0)) return fmt("tc", "> 0", v->tc);
			if (std::isfinite(v->en) && !(v->en > 0 && v->en <= 1)) return fmt("en", "in (0, 1]", v->en);
			if (std::isfinite(v->et) && !(v->et > 0 && v->et <= 1)) return fmt("et", "in (0, 1]", v->et);
		}
		for (const auto& kv : { std::make_pair("kn", Real(v->kn)), std::make_pair("ks", Real(v->ks)), std::make_pair("cn", Real(v->cn)), std::make_pair("cs", Real(v->cs)) })
			if (!std::isnan(kv.second) && !(kv.second >= 0 && std::isfinite(kv.second))) return fmt(kv.first, ">= 0", kv.second);
		return "";
	}
	// Hertz laws need E/(1 - nu^2) and G = E/(2(1 + nu)); the linear one ks = poisson kn
	if (hertz && !(e->poisson > -1 && e->poisson < 0.5)) return fmt("poisson", "in (-1, 0.5)", e->poisson);
	if (!hertz && linear && !(e->poisson >= 0 && std::isfinite(e->poisson))) return fmt("poisson", ">= 0 (ks = poisson kn)", e->poisson);
	return "";
}

void DepthTimeStepper::computeTimeStep(Scene*)
{
	checkScene();
	++updates;
	resetReport();
	if (collisionTolerance > 0) change.apply(scene); // the last update's change of the step, before anything reads the velocities
	else change.clear();
	distribute();
	// automatic: look ahead over the longest window this update can plan, the step cut by the fall predicted over it
	const Real dtBefore = scene->dt;
	// (on every process if on one: a start-up's depth is read over all subdomains)
	const bool added    = computedOnce && globalMax(scene->bodies->size() != estimateBodies ? 1 : 0) > 0;
	if (added) {
		window.restart();
		regrowing = depthRead = false; // their contacts: a start-up again
		startUp   = true;
	}
	horizon   = timeStepUpdateInterval == 0 ? window.candidate(long(refreshInterval), growthCapped) : 1;
	// after a step a collision set, the look-ahead (and so the window) spans at most its steps per collision time: a
	// longer one finds more pairs about to collide and lowers the step by more than the updates it saves (docs/cost.md)
	if (collisionSet > 0) horizon = std::min(horizon, collisionWindow());
	fallCut   = timeStepUpdateInterval == 0 ? Real(window.cut(horizon)) : Real(1);
	// while the step grows back after a collision set it, the growth cap allows maxGrowth per step since the last
	// update, as interval 1 does; else per update (per step over a window blew up a just-touching lattice at interval 8)
	// (at most the window planned: a stepper made inactive, an interval changed, counts no more steps)
	growthSteps = timeStepUpdateInterval == 0 && regrowing && lastIter >= 0 && scene->iter > lastIter ? std::min(scene->iter - lastIter, window.steps) : 1;
	lastIter  = scene->iter;
	// the loop's contacts, if it collected for this update; else a scan
	ContactBatch collected;
	const bool   fromLoop = takeCollected(collected);
	if (fromLoop) contactSource = "loop";
	estimate(fromLoop ? &collected : nullptr, dtBefore, added);
	armCollector();
}

void DepthTimeStepper::estimate(ContactBatch* collected, Real dtBefore, bool added)
{
	const ContactBatch batch = collected ? std::move(*collected) : scanContacts();
	impacts                  = batch.impacts;
	unreadDamping            = batch.unreadPhys;
	if (!unreadDamping.empty() && warnedUnread.insert(unreadDamping).second)
		LOG_WARN("DepthTimeStepper: " << unreadDamping << " contacts: any dashpot of theirs is not read; they are taken as undamped (a damped limit may be lower)");
	// every decision below is the same on all processes of a distributed scene (they meet in each reduction)
	rotations    = globalMax(batch.friction ? 1 : 0) > 0;
	contacts     = int(globalSum(Real(spectrum.contactCount())));
	contactError = "";
	Limit limit;
	Step  step;
	if (globalSum(Real(batch.invalid)) > 0) {
		// no criterion can be computed from these contacts, and none may silently replace it: report, keep O.dt
		contactError = batch.invalid ? std::to_string(batch.invalid) + " contact(s) with non-finite data, e.g. " + batch.firstInvalid
		                             : "contacts with non-finite data in another subdomain";
		LOG_ERROR(contactError << "; O.dt kept at " << scene->dt);
	} else {
		limit     = fullLimit();
		governing = limit.by;
	}
	// (applyStep: a step at the contacts' limit ends a start-up; estimatedStep's iterated limit is the contacts' too)
	fromContacts = limit.ofContacts;
	if (std::isfinite(limit.dt)) { // (never after invalid contacts: limit stays NaN)
		step          = estimatedStep(limit);
		// and so do contacts as stiff as the overburden makes them (the next update's collisions lift the cap)
		if (startUp && fromContacts) startUp = !loadCarried(certifiedUndamped());
		applyStep(step);
		// a collision sets s.collision in its own subdomain only: the start-up goes on wherever it does on one
		const bool anyStartUp = globalMax(startUp ? 1 : 0) > 0;
		if (anyStartUp && !startUp) {
			startUp   = true;
			regrowing = false;
		}
	}
	const WindowRef last = limit.bound ? boundRef : limit.weighted ? weightedRef : iteratedRef;
	estimateLimit        = limit.dt;
	estimateBodies       = scene->bodies->size();
	const Real undamped  = fromContacts ? certifiedUndamped() : NaN;
	planWindow(limit.dt, last.dt, last.iter, dtBefore, !contactError.empty() || added, undamped, last.undamped);
	// (lastIter: this update's iteration)
	if (limit.ofContacts) {
		boundRef = { estimateBound, dtGershgorin, lastIter };
		if (limit.weighted) weightedRef = { limit.dt, undamped, lastIter };
		else if (!limit.bound) iteratedRef = { limit.dt, undamped, lastIter };
	} else // the a-priori limit: compared with whatever comes next, as any limit before contacts
		boundRef = weightedRef = iteratedRef = { limit.dt, NaN, lastIter };
}

DepthTimeStepper::Limit DepthTimeStepper::fullLimit()
{
	Limit l;
	if (contacts > 0) {
		gatherBodies(rotations);
		l = boundCriterion();
	}
	// the first step's growth reference (growthReference): what the stepper takes before contacts exist
	if (l.ofContacts && !std::isfinite(previousDt)) rayleighAndDepth(sceneGravity());
	if (!l.ofContacts) { // before contacts exist (or none is loaded); none either: the contacts' name stays
		const Limit a = aprioriCriterion();
		if (std::isfinite(a.dt) || l.by.empty()) l = a;
	}
	if (!(std::isfinite(l.dt) && l.dt > 0)) { // nothing to base a step on (or invalid materials): keep O.dt
		if (std::isfinite(l.dt)) LOG_ERROR("criterion " << l.by << " gave dt=" << l.dt << "; O.dt kept at " << scene->dt);
		return { NaN, l.by, false };
	}
	return l;
}

DepthTimeStepper::Limit DepthTimeStepper::aprioriCriterion()
{
	rayleighAndDepth(sceneGravity());
	Limit      l;
	const Real n = newtonScale();
	if (std::isfinite(dtRayleigh)) l = { n * dtRayleigh, "rayleigh" };
	if (std::isfinite(dtDepth) && !(n * dtDepth >= l.dt)) l = { n * dtDepth, "depth" };
	const Real tcStep = materialContactStep();
	if (std::isfinite(tcStep) && !(tcStep >= l.dt)) l = { tcStep, "contact time" };
	return l;
}

DepthTimeStepper::Step DepthTimeStepper::proposedStep(const Limit& l, Real free)
{
	Step       s { safety * l.dt * fallCut, l.by };
	const Real ref = growthReference();
	const Real cap = math::pow(maxGrowth, Real(growthSteps)) * ref;
	s.capped       = std::isfinite(ref) && s.dt > cap;
	if (s.capped) {
		s.dt = cap;
		s.governing += "+growth";
	}
	// the engines as they are now (the ramp and the collision criterion read them); a periodic cell whose strain rate
	// a controller ramps explicitly (CellRamp.hpp: an accuracy limit, not safety's)
	engines.update(scene, this);
	const Real ramp = cellRampStep(scene, engines.cellControllers, rampSteps);
	if (ramp < s.dt) {
		s.dt        = ramp;
		s.governing = "ramp";
		s.capped    = false;
	}
	s = collisionCriterion(s, std::isnan(free) ? safety * l.dt : free);
	// a collision holds the step below the cap; in a start-up (startUp) the cap stands: the limit of contacts no load
	// has built up is no limit
	if (s.collision && !startUp) s.capped = false;
	// a collision in one subdomain sets the step of all (the others are identical already)
	const Real dtAll = globalMin(s.dt);
	if (dtAll < s.dt) {
		s.dt        = dtAll;
		s.governing = "collision(subdomain)";
		s.collision = false;
	}
	return s;
}

void DepthTimeStepper::applyStep(const Step& s)
{
	governing    = s.governing;
	growthCapped = s.capped;
	collisionSet = s.collision && std::isfinite(s.onset.n) ? s.onset.n : 0;
	// a step at the contacts' limit, neither capped nor a collision's (an a-priori one, before contacts, is no limit
	// of the contacts that form next: a lattice just touching, read by a stepper placed before the loop)
	startUp   = startUp && (s.capped || s.collision || !fromContacts);
	regrowing = !startUp && (collisionSet > 0 || (regrowing && s.capped)); // until the step is at its limit again
	const CollisionOnset& on = s.onset;
	if (on.dt < std::numeric_limits<Real>::infinity()) {
		dtCollision          = on.dt;
		collisionSpeed       = on.v;
		collisionSteps       = on.n;
		collisionRestitution = on.e;
		collisionPair        = Vector2i(int(on.id1), int(on.id2));
		collisionSource      = on.source;
	}
	setSceneStep(s.dt);
}

Real DepthTimeStepper::materialContactStep() const
{
	// (nCollision 0: the collision criterion is off; tc/pi stays below the undamped limit 2 tc/pi of such a contact)
	const Real n  = nCollision > 0 ? Real(nCollision) : Mathr::PI;
	Real       dt = std::numeric_limits<Real>::infinity();
	// (NewtonIntegrator's damping D: (1 + D) w0^2 and (1 + D) g, as for every contact's mode: §9)
	const Real a  = 1 + engines.numericalDamping();
	for (const auto& m : scene->materials) {
		const auto* v = dynamic_cast<const ViscElMat*>(m.get());
		if (!v || !definedByContactTime(v)) continue;
		// and within the leapfrog's damped limit of such a pair, dt^2 w0^2 + 2 dt g <= 4, at its most damped
		// restitution (w0^2 = (pi^2 + ln^2 e)/tc^2, g = -2 ln e/tc: YADE's ViscEl calibration)
		const Real l  = std::log(math::min(Real(v->en), Real(v->et)));
		const Real w2 = a * (Mathr::PI * Mathr::PI + l * l) / (v->tc * v->tc), g = -2 * a * l / v->tc;
		dt            = math::min(dt, math::min(Real(v->tc / n), Real(4 / (g + std::sqrt(g * g + 4 * w2)))));
	}
	return dt;
}

Real DepthTimeStepper::newtonScale() const
{
	// the a-priori criteria of undamped modes, lowered as NewtonIntegrator's damping D lowers every mode's limit (§9)
	return 1 / std::sqrt(1 + engines.numericalDamping());
}

bool DepthTimeStepper::definedByContactTime(const ViscElMat* v)
{
	// as its Ip2 reads it: tc, en and et all given (else kn, cn... or young)
	return v->tc > 0 && v->en > 0 && v->en <= 1 && v->et > 0 && v->et <= 1;
}

void DepthTimeStepper::readStartUpDepth()
{
	// once per start-up (a scene without gravity then has none until the next: NaN); the first update's own reading,
	// made for its growth reference, if it made one (reported in dtRayleigh, dtDepth)
	if (!std::isfinite(dtDepth)) rayleighAndDepth(sceneGravity());
	startUpDepth = newtonScale() * dtDepth;
	depthRead    = true;
}

bool DepthTimeStepper::loadCarried(Real undamped)
{
	// the depth criterion is the limit of a bottom contact carrying the bed's weight per particle: a contacts' limit
	// at or below it (with NewtonIntegrator's damping, as both read it) has the stiffness that load gives, while
	// contacts just touching have none (a lattice's limit falls by orders of magnitude as gravity loads it)
	if (!depthRead) readStartUpDepth();
	return undamped <= startUpDepth;
}

Real DepthTimeStepper::growthReference() const
{
	// The first update is capped like every other (docs/physics.md §11): contacts that no load has built up yet (a
	// lattice just touching, read by a stepper after InteractionLoop) have almost no Hertz stiffness, so their
	// criterion is no step at all; the step starts from the a-priori one, Rayleigh and depth, as before contacts.
	if (std::isfinite(previousDt)) return previousDt;
	Real apriori = newtonScale() * math::min(std::isfinite(dtRayleigh) ? dtRayleigh : Mathr::MAX_REAL, std::isfinite(dtDepth) ? dtDepth : Mathr::MAX_REAL);
	apriori      = math::min(apriori, materialContactStep());
	return apriori < Mathr::MAX_REAL ? safety * apriori : NaN;
}

void DepthTimeStepper::setSceneStep(Real dt)
{
	if (collisionTolerance > 0 && dt != scene->dt) change.record(scene, hold.bodies(scene), scene->dt, dt);
	scene->dt    = dt;
	previousDt   = dt;
	computedOnce = true;
}

bool DepthTimeStepper::severalPairs() const
{
	// D dynamic bodies and S others can form D(D-1)/2 + D S pairs (a binary collision: one)
	long d = 0, s = 0;
	for (const auto& b : *scene->bodies) {
		if (!b || b->isClump() || !b->shape) continue;
		(b->isDynamic() ? d : s) += 1;
		if (d * (d - 1) / 2 + d * s > 1) return true;
	}
	return false;
}

DepthTimeStepper::Step DepthTimeStepper::collisionCriterion(Step s, Real dtFree)
{
	// (the engines brought up to date by proposedStep, its one caller)
	steps.configure(engines, nCollision, collisionTolerance, safety);
	steps.reserve = collisionTolerance > 0 && severalPairs();
	steps.all     = collisionTolerance > 0 && collisionQuantities == "all";
	if (!steps.on()) {
		hold.clear();
		return s;
	}
	// (a) contacts in an impact phase, held for their collision's duration (CollisionHold: through the peak,
	// where the kinetic share is small, and the rebound); (b) pairs about to collide (collisionOnset). Each
	// with its own steps per collision time (CollisionSteps: the error model reads the pair's damping).
	for (const auto& c : impacts) {
		const Body* b1 = bodyAt(scene, c.id1);
		const Body* b2 = bodyAt(scene, c.id2);
		if (!b1 || !b2) continue; // erased since the loop read it: no collision left
		const Real  mr = nsd::effectiveMass(dofMass(b1, scene), dofMass(b2, scene));
		// (the contact's physics matter only to a tolerance: the lookup, a map search per contact, is skipped without)
		const auto  I  = steps.tolerance > 0 ? scene->interactions->find(Body::id_t(c.id1), Body::id_t(c.id2)) : shared_ptr<Interaction>();
		const auto  need = steps.ofContact(I.get(), mr, c.v);
		if (c.tc / need.n < dtFree) hold.add(c.id1, c.id2, c.tc, c.v, need.n, need.e, scene->time);
		// a binary collision (not a load fluctuation) that does not bind: kept for StepChange only
		else if (collisionTolerance > 0 && std::isfinite(need.e)) hold.add(c.id1, c.id2, c.tc, c.v, need.n, need.e, scene->time, false);
	}
	CollisionOnset on = hold.current(scene);
	on.source         = on.dt < std::numeric_limits<Real>::infinity() ? "contact" : "";

	// while a collision in progress is resolved with fewer than 1.5 n steps the step does not grow:
	// a leapfrog whose step changes during a contact does not conserve its energy (5 % per update over a
	// 6-step collision gave e = 1.02). Finer-resolved ones let it grow up to 1/1.5 of their collision step
	// (a scene with collisions always in progress must not keep the smallest step it ever took).
	if (on.pairs > 0 && previousDt < on.dt && previousDt > on.dt / 1.5) on.dt = previousDt;
	// only a pair shorter than both the step and the held collisions can bind: the tighter its skip bounds
	const Real              candidate = math::min(s.dt, on.dt), ahead = horizonSteps() * s.dt;
	// before the engines have run once, the bodies they move are still at rest: the speeds they will give them
	const std::vector<Real> driven    = computedOnce ? std::vector<Real>() : engines.drivenSpeeds(scene);
	// The bound's step and the iterated one ask in the same update (estimatedStep), often for the same step (a
	// collision or the growth cap sets it): the scene has not moved in between, so the answer is the same.
	if (!(onsetMemo.update == updates && onsetMemo.candidate == candidate && onsetMemo.ahead == ahead) || distribution)
		onsetMemo = { updates, candidate, ahead, collisionOnset(scene, steps, onsetCache, { candidate, ahead, bool(collisionReference), &driven }, distribution.get()) };
	const CollisionOnset& near = onsetMemo.onset;
	if (near.dt < on.dt) on = near;
	if (!(on.dt < std::numeric_limits<Real>::infinity())) return s;
	s.onset = on;
	if (!(on.dt < s.dt)) return s;
	s.dt        = on.dt;
	s.governing = "collision";
	s.collision = true;
	return s;
}

} // namespace yade
