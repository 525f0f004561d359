// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "InputErrorRaiser.hpp"
#include <core/Scene.hpp>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace yade {

YADE_PLUGIN((InputErrorRaiser));

namespace {
	std::mutex scheduleMutex; // several functors may meet bad input in the same loop
}

void InputErrorRaiser::schedule(Scene* scene, const std::string& message)
{
	std::lock_guard<std::mutex> lock(scheduleMutex);
	// engines may already have been replaced during this step (O.engines set by a PyRunner): prepend to those
	std::vector<shared_ptr<Engine>> next = scene->_nextEngines.empty() ? scene->engines : scene->_nextEngines;
	if (!next.empty() && dynamic_cast<InputErrorRaiser*>(next.front().get())) return; // one is pending
	shared_ptr<InputErrorRaiser> raiser(new InputErrorRaiser);
	raiser->message = message;
	raiser->label   = "";
	next.insert(next.begin(), raiser);
	scene->_nextEngines = next;
}

void InputErrorRaiser::action()
{
	// out of the engines from the next step on, then raise (outside any OpenMP region: engines run serially)
	std::vector<shared_ptr<Engine>> rest;
	for (const auto& e : scene->engines)
		if (e.get() != this) rest.push_back(e);
	scene->_nextEngines = rest;
	raise(message);
}

void InputErrorRaiser::raise(const std::string& message)
{
	// O.run(n, True) re-raises only if it is already waiting when the run stops (pyOmega::wait returns at once
	// if nothing runs): a run that meets bad input in its first step could end before it waits
	std::this_thread::sleep_for(std::chrono::milliseconds(200));
	throw std::invalid_argument(message);
}

} // namespace yade
