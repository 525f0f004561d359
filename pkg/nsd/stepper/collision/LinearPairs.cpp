// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "LinearPairs.hpp"
#include "MatchMakerValue.hpp"
#include "NSDKernels.hpp"
#include <core/InteractionLoop.hpp>
#include <pkg/common/MatchMaker.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/Ig2_Box_Sphere_ScGeom.hpp>
#include <pkg/dem/Ig2_Facet_Sphere_ScGeom.hpp>
#include <pkg/dem/ViscoelasticPM.hpp>

namespace yade {

PairLaw lawOfFunctor(const IPhysFunctor* f)
{
	if (!f) return PairLaw::NONE;
	const std::string n = f->getClassName();
	if (n.find("NSDPhys") != std::string::npos || n.find("MindlinPhys") != std::string::npos) return PairLaw::HERTZ;
	if (n == "Ip2_FrictMat_FrictMat_FrictPhys") return PairLaw::FRICT;
	if (n == "Ip2_ViscElMat_ViscElMat_ViscElPhys") return PairLaw::VISCEL;
	return PairLaw::UNREAD;
}

void PairLaws::reset(const InteractionLoop* firstLiveLoop)
{
	table.clear();
	loop       = firstLiveLoop;
	wallFactor  = 1;
	boxFactor   = 1;
	facetFactor = 2;
	if (!loop || !loop->geomDispatcher) return;
	for (const auto& g : loop->geomDispatcher->functors) // (1e8: their hertzFac, private)
		if (const auto* w = dynamic_cast<const Ig2_Wall_Sphere_ScGeom*>(g.get())) wallFactor = w->hertzian ? 1e8 : 1;
		else if (const auto* b = dynamic_cast<const Ig2_Box_Sphere_ScGeom*>(g.get()))
			boxFactor = b->hertzian ? 1e8 : 1;
		else if (const auto* f = dynamic_cast<const Ig2_Facet_Sphere_ScGeom*>(g.get()))
			facetFactor = f->hertzian ? 1e8 : 2;
}

const PairLaws::Entry* PairLaws::find(int c1, int c2) const
{
	for (const auto& e : table)
		if ((e.c1 == c1 && e.c2 == c2) || (e.c1 == c2 && e.c2 == c1)) return &e;
	return nullptr;
}

const PairLaws::Entry* PairLaws::resolve(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2)
{
	const int c1 = m1->getClassIndex(), c2 = m2->getClassIndex();
	if (const Entry* e = find(c1, c2)) return e;
	shared_ptr<IPhysFunctor> f;
	if (loop && c1 >= 0 && c2 >= 0) {
		shared_ptr<Material> a = m1, b = m2; // (the dispatcher's arguments are not const)
		bool                 swap = false;
		f = loop->physDispatcher->getFunctor2D(a, b, swap);
	}
	table.push_back({ c1, c2, lawOfFunctor(f.get()), f.get() }); // the loop holds its functors while the table lives
	return &table.back();
}

namespace {
	bool finite(Real x) { return std::isfinite(x); }
}

nsd::LinearSpring PairLaws::linear(const Entry& e, const PairSide& s1, const PairSide& s2)
{
	const Real nan = std::numeric_limits<Real>::quiet_NaN();
	if (e.law == PairLaw::FRICT) {
		const auto* f  = static_cast<const Ip2_FrictMat_FrictMat_FrictPhys*>(e.functor);
		const auto* m1 = static_cast<const FrictMat*>(s1.mat);
		const auto* m2 = static_cast<const FrictMat*>(s2.mat);
		Real        kn = nsd::frictPhysStiffness(m1->young, s1.R, m2->young, s2.R);
		if (f->kn && !matchMakerValue(*f->kn, m1, m2, kn, m1->young * s1.R, m2->young * s2.R)) return { nan, nan };
		return { kn, 0 };
	}
	if (e.law != PairLaw::VISCEL) return { nan, nan };
	const auto* f  = static_cast<const Ip2_ViscElMat_ViscElMat_ViscElPhys*>(e.functor);
	const auto* m1 = static_cast<const ViscElMat*>(s1.mat);
	const auto* m2 = static_cast<const ViscElMat*>(s2.mat);
	const Real  mR = nsd::viscElMass(s1.mass, s2.mass);
	if ((finite(m1->tc) && finite(m1->en) && finite(m1->et)) || (f->tc && f->en && f->et)) {
		Real tc = (m1->tc + m2->tc) / 2, en = (m1->en + m2->en) / 2;
		if ((f->tc && !matchMakerValue(*f->tc, m1, m2, tc)) || (f->en && !matchMakerValue(*f->en, m1, m2, en))) return { nan, nan };
		if (!(tc > 0 && en > 0 && en <= 1)) return { nan, nan };
		const nsd::LinearSpring s = nsd::viscElOfContactTime(tc, en, mR);
		return { s.k, s.c };
	}
	if (finite(m1->kn) && finite(m1->ks) && finite(m1->cn) && finite(m1->cs))
		return { nsd::seriesParameter(m1->kn, m2->kn), nsd::seriesParameter(m1->cn, m2->cn) };
	const Real k = nsd::seriesParameter(2 * m1->young * s1.R, 2 * m2->young * s2.R);
	if (finite(m1->cn) && finite(m1->cs)) return { k, nsd::seriesParameter(m1->cn, m2->cn) };
	if (!finite(m1->en)) return { nan, nan };
	Real en = (m1->en + m2->en) / 2;
	if (f->en && !matchMakerValue(*f->en, m1, m2, en)) return { nan, nan };
	if (!(en > 0 && en <= 1)) return { nan, nan };
	// the ratio its Newton iteration finds for en, on its pair mass (a few recurring values: remembered)
	thread_local Real lastEn = nan, lastZeta = nan;
	if (en != lastEn) {
		lastEn   = en;
		lastZeta = nsd::viscElDampingRatio(en);
	}
	return { k, 2 * lastZeta * std::sqrt(k * mR) };
}

Real PairLaws::step(const Entry& e, const PairSide& s1, const PairSide& s2, Real safety, Real nCollision, Real& tc)
{
	const nsd::LinearSpring s  = linear(e, s1, s2);
	const Real              mr = nsd::effectiveMass(s1.dofMass, s2.dofMass);
	if (!(s.k > 0 && mr > 0)) {
		tc = std::numeric_limits<Real>::infinity();
		return tc; // (NaN: materials its functor refuses, which the stepper refuses at its first update)
	}
	tc = nsd::linearCollisionTime(s.k, mr);
	// stable is not enough: a collision starting and ending between coarse steps rebounds faster than it came
	// (up to 2.2x at the stability limit), so also nCollision steps per collision, as for Hertz pairs
	const Real accurate = nCollision > 0 ? tc / nCollision : std::numeric_limits<Real>::infinity();
	return math::min(safety * nsd::linearStepLimit(s.k, s.c, mr), accurate);
}

} // namespace yade
