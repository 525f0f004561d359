// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "CollisionSteps.hpp"
#include "MatchMakerValue.hpp"
#include "Ip2_FrictMat_FrictMat_NSDPhys.hpp"
#include "NSDKernels.hpp"
#include "NSDPhys.hpp"
#include <core/Interaction.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/HertzMindlin.hpp>

namespace yade {

void CollisionSteps::configure(const SceneEngines& engines, Real nCollision_, Real tolerance_, Real safety_)
{
	nCollision = nCollision_;
	tolerance  = tolerance_;
	safety     = safety_;
	hertzian   = engines.hertzian;
	linear     = engines.linear;
	if (lawsOf != engines.generation) {
		laws.reset(engines.firstLiveLoop);
		lawsOf = engines.generation;
	}
	nsdIp2     = tolerance > 0 ? engines.nsdIp2 : nullptr;
	// its point forces need more than nCollision for a collision's restitution: under a tolerance (the default's
	// nCollision, given to Hertz-Mindlin's start-up contacts as to NSD's, keeps a just-touching lattice's energy)
	mindlinIp2 = tolerance > 0 ? engines.mindlinIp2 : nullptr;
	gravity    = tolerance > 0 ? Real(engines.gravity().norm()) : 0;
}

CollisionSteps::Need CollisionSteps::pointForces(Real e, Real xi)
{
	Need k = fromModel(e, xi);
	k.n    = math::max(k.n, Real(nsd::pointForceSteps(e, xi)));
	return k;
}

CollisionSteps::Need CollisionSteps::fromModel(Real e, Real xi, const Oblique* oblique)
{
	const Real tol = reserve ? SHARE * tolerance : tolerance;
	// (the tangential part, two table nodes, is not remembered: its tan(theta) is every pair's own)
	const Real tangential = all && oblique ? nsd::collisionStepsTangentialPart(tol, oblique->tanTheta, oblique->mu, oblique->kappa, oblique->exact) : 0;
	for (const auto& k : nMemo)
		if (k[0] == tol && k[1] == e && k[2] == xi && k[3] == Real(all)) return { math::max(math::max(nCollision, k[4]), tangential), e };
	if (nMemo.size() >= 64) nMemo.clear(); // a scene whose speeds spread e over many bins: start again
	const Real n = all ? nsd::collisionStepsNormalQuantities(tol, e, xi) : nsd::collisionStepsForTolerance(tol, e, xi);
	nMemo.push_back({ tol, e, xi, Real(all), n });
	return { math::max(math::max(nCollision, n), tangential), e };
}

void CollisionSteps::seen(long id1, long id2, Real tanTheta) { incidence[{ id1, id2 }] = { tanTheta, scans }; }

void CollisionSteps::newScan()
{
	++scans;
	// pairs that approached but did not touch for many scans: dropped (a contact still in its impact phase that
	// long falls back to the most over all angles)
	if (incidence.size() > 4096)
		for (auto it = incidence.begin(); it != incidence.end();)
			it = it->second.second + 64 < scans ? incidence.erase(it) : std::next(it);
}

Real CollisionSteps::fluctuationSpeed2(Real Kn, Real mr) const { return gravity > 0 ? 2 * gravity * std::cbrt(std::pow(mr * gravity / Kn, 2)) : 0; }

// v^2 < 2 g (m_r g/Kn)^(2/3), cubed: no root to take (it is asked for every contact in an impact phase)
bool CollisionSteps::loadFluctuation(Real Kn, Real mr, Real v) const
{
	if (!(gravity > 0)) return false;
	const Real h = v * v / (2 * gravity), w = mr * gravity / Kn;
	return h * h * h < w * w;
}

CollisionSteps::Need CollisionSteps::ofContact(const Interaction* I, Real mr, Real v)
{
	const Need none { nCollision, NaN };
	if (!(tolerance > 0)) return none;
	const IPhys* p = I ? I->phys.get() : nullptr;
	if (const auto* np = dynamic_cast<const NSDPhys*>(p)) {
		if (loadFluctuation(np->kno, mr, v)) return none;
		Oblique ob { 0, np->tangensOfFrictionAngle, np->kno > 0 ? np->kso / (1.5 * np->kno) : 0, false };
		if (all) {
			const auto it = incidence.find({ I->getId1(), I->getId2() });
			if (it != incidence.end()) ob = { it->second.first, ob.mu, ob.kappa, true };
		}
		return fromModel(memo.restitution(nsd::dimensionlessDamping(np->etan, np->xi, np->kno, mr, v), np->xi), np->xi, &ob);
	}
	if (const auto* mp = dynamic_cast<const MindlinPhys*>(p)) {
		if (loadFluctuation(mp->kno, mr, v)) return none;
		// its dashpots as ContactCollector reads them: c = 2 betan sqrt(m_r 1.5 Kn sqrt(d)), i.e. Pi = 2 sqrt(1.5)
		// betan at xi = 1/4; or Mueller's c = (2/3) beta (Kn/m_r)^-0.4 kn, i.e. Pi = beta v^(1/5) at xi = 1/2
		if (mp->betan != 0) return pointForces(memo.restitution(2 * std::sqrt(1.5) * mp->betan, 0.25), 0.25);
		if (mp->beta != 0) return pointForces(memo.restitution(mp->beta * std::pow(v, 0.2), 0.5), 0.5);
		return pointForces(1, 0.25);
	}
	return fromModel(1, 0.25);
}

CollisionSteps::Need CollisionSteps::ofPair(const Material* m1, const Material* m2, Real Kn, Real mr, Real v, Real tanTheta)
{
	if (!(tolerance > 0) || loadFluctuation(Kn, mr, v)) return { nCollision, NaN };
	if (const auto* f = nsdIp2) {
		Real en = 1;
		if (f->en && !matchMakerValue(*f->en, m1, m2, en)) return { nCollision, NaN };
		// the contact its Ip2 will make: friction tan(phi), kappa = k_so/(1.5 K_n) = 4 G_r/Y_r
		Oblique     ob { std::isnan(tanTheta) ? 0 : tanTheta, 0, 0, !std::isnan(tanTheta) };
		const auto* f1 = all ? dynamic_cast<const FrictMat*>(m1) : nullptr;
		const auto* f2 = all ? dynamic_cast<const FrictMat*>(m2) : nullptr;
		if (f1 && f2) {
			ob.mu          = std::tan(f->pairFrictionAngle(f1, f2));
			ob.kappa       = 4 * nsd::effectiveShearModulus(f1->young, f1->poisson, f2->young, f2->poisson)
			        / nsd::effectiveModulus(f1->young, f1->poisson, f2->young, f2->poisson);
		}
		// the target holds at vRef; for xi != 1/4 the pair's damping at its own speed sets its e
		if (en >= 1 || f->xi == 0.25 || !(v > 0)) return fromModel(en, f->xi, &ob);
		const Real Pi = memo.damping(en, f->xi) * std::pow(v / f->vRef, (4 * f->xi - 1) / 5);
		return fromModel(memo.restitution(Pi, f->xi), f->xi, &ob);
	}
	if (const auto* f = mindlinIp2) {
		// en: Thornton's betan (xi = 1/4) or, with vn, Mueller's beta (xi = 1/2), both made to realise en
		Real v;
		if (f->en) return matchMakerValue(*f->en, m1, m2, v) ? pointForces(v, f->vn ? 0.5 : 0.25) : Need { nCollision, NaN };
		if (f->betan) return matchMakerValue(*f->betan, m1, m2, v) ? pointForces(memo.restitution(2 * std::sqrt(1.5) * v, 0.25), 0.25) : Need { nCollision, NaN };
		return pointForces(1, 0.25);
	}
	return fromModel(1, 0.25);
}

Real CollisionSteps::upper(const Scene* scene, Real vMax)
{
	if (!(tolerance > 0)) return nCollision;
	// for xi >= 1/4 the restitution falls with the speed (or does not change): vMax gives the most steps
	if (nsdIp2 && nsdIp2->xi < 0.25) return std::numeric_limits<Real>::infinity();
	Real n = nCollision;
	for (const auto& m1 : scene->materials)
		for (const auto& m2 : scene->materials)
			if (m1 && m2 && m1->id <= m2->id) // no load-fluctuation floor (Kn = inf): a bound
				n = math::max(n, ofPair(m1.get(), m2.get(), std::numeric_limits<Real>::infinity(), 0, vMax).n);
	return n;
}

} // namespace yade
