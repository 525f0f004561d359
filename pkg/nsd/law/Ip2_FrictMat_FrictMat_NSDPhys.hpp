// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Creates NSDPhys from two FrictMats: Hertz coefficient, Mindlin shear coefficient (frictional pairs
// only) and the damping coefficient that realises the requested restitution under the clipped law.
#pragma once
#include "NSDPhys.hpp"
#include <array>
#include <atomic>
#include <map>
#include <mutex>

namespace yade {

class Ip2_FrictMat_FrictMat_NSDPhys : public IPhysFunctor {
	// Dimensionless damping Pi(en, xi) is costly to calibrate (ODE + root finding) and universal: computed once
	// per (en, xi). Functors are called inside InteractionLoop's OpenMP loop, where a bed may create all its
	// contacts in one step: a hit must not serialise the threads, so the table is append-only and read
	// without a lock (an entry is written, then published by the release store of size); only the first use
	// of a value (postLoad fills the functor's own values) takes the mutex.
	struct Calibration {
		struct Entry {
			Real e, xi, pi;
		};
		static const int                       capacity = 64;
		std::array<Entry, capacity>            entries;
		std::atomic<int>                       size { 0 };
		std::mutex                             mutex;    // writers; the overflow map
		std::map<std::pair<Real, Real>, Real> overflow; // values beyond capacity (guarded by mutex)
		Real                                   get(Real e, Real xi);
	};
	shared_ptr<Calibration> calibration { new Calibration };
	Real                    dimensionlessDamping(Real e, Real xi) const;
	void                    reportInputError(const std::string& what, const shared_ptr<Interaction>& I);
	// the pair's value e of a restitution (1 without one); false: bad input, reported (the contact made inert)
	bool pairRestitution(const shared_ptr<MatchMaker>& mm, const char* name, const FrictMat* m1, const FrictMat* m2, const shared_ptr<Interaction>& I,
	                     Real& e);

public:
	void go(const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& I) override;
	// the pair's friction angle: frictAngle's, else the smaller of the two materials'
	Real pairFrictionAngle(const FrictMat* m1, const FrictMat* m2) const;
	void postLoad(Ip2_FrictMat_FrictMat_NSDPhys&);
	FUNCTOR2D(FrictMat, FrictMat);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Ip2_FrictMat_FrictMat_NSDPhys,IPhysFunctor,R"""(Create :yref:`NSDPhys` from two :yref:`FrictMat` for the nonlinear spring-dashpot law :yref:`Law2_ScGeom_NSDPhys_NSD`.

* $K_n=\frac43 Y_r\sqrt{R_r}$ with $1/Y_r=(1-\nu_1^2)/E_1+(1-\nu_2^2)/E_2$ and $R_r$ from :yref:`ScGeom.refR1`/``refR2`` (a wall or facet counts as flat only with the geometry functor's ``hertzian=True``).
* $\eta_n=\alpha\sqrt{m_rK_n}$ (with the masses the contact moves: a clump member's clump's; a wall, a non-dynamic body or one whose three translations are blocked counts as immovable) is calibrated so that the *realised* restitution of a binary collision, under the law's own no-attraction convention (the contact ends when the clipped force vanishes), equals :yref:`en<Ip2_FrictMat_FrictMat_NSDPhys.en>`. For $\xi=1/4$ it does not depend on the impact speed; for other $\xi$ it holds at :yref:`vRef<Ip2_FrictMat_FrictMat_NSDPhys.vRef>`. The calibration (dimensionless, per $(e_n, \xi)$) is computed once: when en or xi is set, for the values en holds, else at its first use; creating a contact then takes no lock, so that threads create contacts in parallel.
* Friction: $\tan\varphi$ from :yref:`frictAngle<Ip2_FrictMat_FrictMat_NSDPhys.frictAngle>` (minimum of the two materials by default); the Mindlin shear coefficient $8G_r\sqrt{R_r}$ is set only for a frictional pair.
* Shear dashpot (frictional pairs, only with :yref:`es<Ip2_FrictMat_FrictMat_NSDPhys.es>` < 1): $c_s=\eta_s\delta^{1/4}$ with $\eta_s=2\zeta_s\sqrt{m_tk_{so}}$, $\zeta_s=-\ln e_s/\sqrt{\pi^2+\ln^2e_s}$ and $1/m_t=\sum(1/m+|a|^2/I)$ over the bodies the contact moves (translations and, of a body that turns, rotations; $a$ the lever arm to the contact point, $I$ the mean principal moment), so that the sticking shear oscillation at a constant overlap reverses the contact point's velocity with restitution es every half period.

Bad input (young < 0 - young = 0 gives a contact without force, as YADE's own laws do -, poisson outside (-1, 0.5), friction angle outside [0, pi/2), radius <= 0, non-positive mass, en or es outside (0, 1] or no value for a pair of materials, xi outside [0, 1], vRef <= 0) raises ValueError naming the attribute where an exception can reach Python (attribute assignment, :yref:`yade.utils.createInteraction`); inside InteractionLoop's OpenMP loop, which no exception may leave, the contact is created inert, the message is kept in :yref:`inputError<Ip2_FrictMat_FrictMat_NSDPhys.inputError>` and logged, and an :yref:`InputErrorRaiser` raises it at the start of the next step, before anything moves again: ``O.run(n, True)`` raises it as RuntimeError (YADE's re-raise of an engine's exception), ``O.step()`` as ValueError.)""",
		((shared_ptr<MatchMaker>,en,,Attr::triggerPostLoad,"Normal restitution coefficient in (0, 1]: a number or a :yref:`MatchMaker`; ``None`` means 1 (no damping term)."))
		((shared_ptr<MatchMaker>,es,,Attr::triggerPostLoad,"Shear restitution coefficient in (0, 1] of a frictional pair (class description): a number or a :yref:`MatchMaker`; ``None`` means 1 (no shear dashpot)."))
		((Real,xi,0.25,Attr::triggerPostLoad,"Damping exponent $\\xi$ in [0, 1]: 1/4 (Tsuji, restitution independent of speed), 1/2 (Kuwabara-Kono), or any value in between."))
		((Real,vRef,1.0,Attr::triggerPostLoad,"Reference impact speed [m/s] at which the restitution equals en when $\\xi\\neq 1/4$ (unused for $\\xi=1/4$)."))
		((shared_ptr<MatchMaker>,frictAngle,,Attr::triggerPostLoad,"Friction angle of the pair in [0, pi/2) as a :yref:`MatchMaker`; ``None`` takes the minimum of the two materials' :yref:`FrictMat.frictionAngle`."))
		((std::string,inputError,"",(Attr::readonly | Attr::noSave),"First input error met inside InteractionLoop (empty if none); raised at the start of the next step."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Ip2_FrictMat_FrictMat_NSDPhys);

} // namespace yade
