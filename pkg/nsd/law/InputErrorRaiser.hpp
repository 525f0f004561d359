// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Bad input met inside InteractionLoop's OpenMP loop, which no exception may leave, is recorded there and
// raised from outside it: an engine put first for the next step (through Scene::_nextEngines, YADE's way of
// changing engines during a step) throws it, so that O.run(n, True) / O.step() raise it in Python.
#pragma once
#include <core/GlobalEngine.hpp>

namespace yade {

class InputErrorRaiser : public GlobalEngine {
public:
	// Safe from any thread of the loop: the first message of a step wins.
	static void schedule(Scene* scene, const std::string& message);
	// Raise it now, from an engine outside any OpenMP region (as a ValueError)
	[[noreturn]] static void raise(const std::string& message);
	void        action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(InputErrorRaiser,GlobalEngine,"Raises, at the start of the step after the one that met it, an input error recorded inside :yref:`InteractionLoop` (e.g. by :yref:`Ip2_FrictMat_FrictMat_NSDPhys`), where no exception may leave the OpenMP loop; it then takes itself out of :yref:`O.engines<Omega.engines>`. Not meant to be created by hand.",
		((std::string,message,"",Attr::readonly,"The error to raise (a ValueError)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(InputErrorRaiser);

} // namespace yade
