// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "SceneEngines.hpp"
#include "LinearPairs.hpp"
#include "Ip2_FrictMat_FrictMat_NSDPhys.hpp"
#include <core/InteractionLoop.hpp>
#include <pkg/common/GravityEngines.hpp>
#include <pkg/dem/HertzMindlin.hpp>
#include <pkg/common/KinematicEngines.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <pkg/dem/PeriIsoCompressor.hpp>
#include <pkg/dem/TriaxialStressController.hpp>

namespace yade {

void SceneEngines::appendLoopEntries(std::vector<const void*>& to) const
{
	// a separator per loop and list: a functor or callback moved between them changes the signature
	for (const InteractionLoop* loop : loops) {
		to.push_back(nullptr);
		if (loop->physDispatcher)
			for (const auto& f : loop->physDispatcher->functors)
				to.push_back(f.get());
		to.push_back(nullptr);
		if (loop->geomDispatcher)
			for (const auto& f : loop->geomDispatcher->functors)
				to.push_back(f.get());
		to.push_back(nullptr);
		if (loop->lawDispatcher)
			for (const auto& f : loop->lawDispatcher->functors)
				to.push_back(f.get());
		to.push_back(nullptr);
		for (const auto& c : loop->callbacks)
			to.push_back(c.get());
	}
}

void SceneEngines::update(const Scene* scene, const Engine* self)
{
	// the signature: every engine and its dead flag, then the functors and callbacks of the loops found last
	// time (the same engine pointers: the same loops)
	scratch.clear();
	for (const auto& e : scene->engines) {
		scratch.push_back(e.get());
		scratch.push_back(e->dead ? &scratch : nullptr);
	}
	const bool sameEngines = scratch.size() == engineEntries && std::equal(scratch.begin(), scratch.end(), signature.begin());
	if (sameEngines) appendLoopEntries(scratch);
	if (sameEngines && scratch == signature) return;
	rescan(scene, self);
}

void SceneEngines::rescan(const Scene* scene, const Engine* self)
{
	loops.clear();
	newtons.clear();
	gravities.clear();
	drivers.clear();
	cellControllers.clear();
	loopsBefore   = 0;
	nsdIp2        = nullptr;
	mindlinIp2    = nullptr;
	hertzian      = false;
	linear        = false;
	firstLiveLoop = nullptr;
	unread.clear();
	++generation;
	signature.clear();
	heldEngines.clear(); // all but the stepper itself (which would hold itself)
	for (const auto& e : scene->engines)
		if (e.get() != self) heldEngines.push_back(e);
	heldPhysFunctors.clear();
	heldLawFunctors.clear();
	heldGeomFunctors.clear();
	heldCallbacks.clear();
	bool selfSeen = false;
	for (const auto& e : scene->engines) {
		signature.push_back(e.get());
		signature.push_back(e->dead ? &scratch : nullptr);
		selfSeen = selfSeen || e.get() == self;
		if (auto* loop = dynamic_cast<InteractionLoop*>(e.get())) {
			loops.push_back(loop);
			if (!selfSeen) ++loopsBefore;
		}
		if (e->dead) continue;
		if (const auto* n = dynamic_cast<const NewtonIntegrator*>(e.get())) newtons.push_back(n);
		else if (const auto* g = dynamic_cast<const GravityEngine*>(e.get()))
			gravities.push_back(g);
		else if (dynamic_cast<const TriaxialStressController*>(e.get()) || dynamic_cast<const TranslationEngine*>(e.get()))
			drivers.push_back(e.get());
		else if (const auto* p = dynamic_cast<const PeriTriaxController*>(e.get()))
			cellControllers.push_back(p);
	}
	engineEntries = signature.size();
	appendLoopEntries(signature);
	for (const InteractionLoop* loop : loops) {
		if (loop->lawDispatcher) heldLawFunctors.insert(heldLawFunctors.end(), loop->lawDispatcher->functors.begin(), loop->lawDispatcher->functors.end());
		if (loop->geomDispatcher)
			heldGeomFunctors.insert(heldGeomFunctors.end(), loop->geomDispatcher->functors.begin(), loop->geomDispatcher->functors.end());
		heldCallbacks.insert(heldCallbacks.end(), loop->callbacks.begin(), loop->callbacks.end());
		if (!loop->physDispatcher) continue;
		for (const auto& f : loop->physDispatcher->functors) {
			heldPhysFunctors.push_back(f);
			if (loop->dead) continue;
			if (!firstLiveLoop) firstLiveLoop = loop;
			const PairLaw law = lawOfFunctor(f.get());
			hertzian          = hertzian || law == PairLaw::HERTZ;
			linear            = linear || law == PairLaw::FRICT || law == PairLaw::VISCEL;
			if (law == PairLaw::UNREAD && unread.find(f->getClassName()) == std::string::npos)
				unread += (unread.empty() ? "" : ", ") + f->getClassName();
			if (nsdIp2 || mindlinIp2) continue;
			nsdIp2 = dynamic_cast<const Ip2_FrictMat_FrictMat_NSDPhys*>(f.get());
			if (!nsdIp2) mindlinIp2 = dynamic_cast<const Ip2_FrictMat_FrictMat_MindlinPhys*>(f.get());
		}
	}
}

Vector3r SceneEngines::gravity() const
{
	Vector3r g = Vector3r::Zero();
	for (const auto* n : newtons)
		g += n->gravity;
	for (const auto* e : gravities)
		g += e->gravity;
	return g;
}

std::vector<Real> SceneEngines::drivenSpeeds(const Scene* scene) const
{
	std::vector<Real> v;
	if (drivers.empty()) return v;
	v.assign(scene->bodies->size(), 0);
	auto set = [&](long id, Real s) {
		if (id >= 0 && size_t(id) < v.size() && std::isfinite(s)) v[size_t(id)] = math::max(v[size_t(id)], std::abs(s));
	};
	for (const Engine* e : drivers)
		if (const auto* t = dynamic_cast<const TriaxialStressController*>(e)) {
			// a wall moves at most max_vel times 3 w/(w + h + d) along its axis (TriaxialStressController::max_vel1...)
			for (const long id : { t->wall_bottom_id, t->wall_top_id, t->wall_left_id, t->wall_right_id, t->wall_front_id, t->wall_back_id })
				set(id, 3 * t->max_vel);
		} else if (const auto* k = dynamic_cast<const TranslationEngine*>(e))
			for (const auto id : k->ids)
				set(id, k->velocity);
	return v;
}

bool SceneEngines::exactAsphericalRot() const
{
	for (const auto* n : newtons)
		if (n->exactAsphericalRot) return true;
	return false;
}

Real SceneEngines::numericalDamping() const
{
	Real d = 0;
	for (const auto* n : newtons)
		d = math::max(d, Real(n->damping));
	return d;
}

} // namespace yade
