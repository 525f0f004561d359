// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
#include "Ip2_FrictMat_FrictMat_NSDPhys.hpp"
#include "BodyDofs.hpp"
#include "InputErrorRaiser.hpp"
#include "NSDKernels.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <sstream>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

static_assert(std::is_same<Real, double>::value, "the NSD kernels are written for Real == double (YADE_REAL_BIT=64)");

YADE_PLUGIN((NSDPhys)(Ip2_FrictMat_FrictMat_NSDPhys));
CREATE_LOGGER(Ip2_FrictMat_FrictMat_NSDPhys);

namespace {
	bool        validRestitution(Real e) { return e > 0 && e <= 1; }
	std::string restitutionError(const char* name, Real e)
	{
		std::ostringstream o;
		o << "Ip2_FrictMat_FrictMat_NSDPhys." << name << " must be in (0, 1], got " << e;
		return o.str();
	}
	void requireRestitutions(const char* name, const shared_ptr<MatchMaker>& mm)
	{
		if (!mm) return;
		if (mm->algo == "val" && !validRestitution(mm->val)) throw std::invalid_argument(restitutionError(name, mm->val));
		for (const Vector3r& m : mm->matches)
			if (!validRestitution(m[2])) throw std::invalid_argument(restitutionError(name, m[2]) + " (in " + name + ".matches)");
	}
	// tan(phi) < 0 would turn the shear force around, tan(pi/2) is infinite
	bool validFrictionAngle(Real phi) { return phi >= 0 && phi < M_PI / 2; }
	void requireFrictionAngle(Real phi, const std::string& where)
	{
		if (!validFrictionAngle(phi)) {
			std::ostringstream o;
			o << "Ip2_FrictMat_FrictMat_NSDPhys.frictAngle must be in [0, pi/2), got " << phi << where;
			throw std::invalid_argument(o.str());
		}
	}
}

void Ip2_FrictMat_FrictMat_NSDPhys::postLoad(Ip2_FrictMat_FrictMat_NSDPhys&)
{
	if (!(xi >= 0 && xi <= 1)) throw std::invalid_argument("Ip2_FrictMat_FrictMat_NSDPhys.xi must be in [0, 1], got " + std::to_string(xi));
	if (!(vRef > 0 && std::isfinite(vRef)))
		throw std::invalid_argument("Ip2_FrictMat_FrictMat_NSDPhys.vRef must be a finite speed > 0, got " + std::to_string(vRef));
	requireRestitutions("en", en);
	requireRestitutions("es", es);
	if (en) {
		// calibrate the values known now, outside the loop; a value met later (en.val changed in place)
		// is calibrated at its first use. A failure is left to go(), which reports it per contact.
		auto calibrate = [this](Real e) {
			if (e < 1) try {
					dimensionlessDamping(e, xi);
				} catch (const std::exception&) {
				}
		};
		if (en->algo == "val") calibrate(en->val);
		for (const Vector3r& m : en->matches)
			calibrate(m[2]);
	}
	if (frictAngle) {
		if (frictAngle->algo == "val") requireFrictionAngle(frictAngle->val, "");
		for (const Vector3r& m : frictAngle->matches) requireFrictionAngle(m[2], " (in frictAngle.matches)");
	}
}

Real Ip2_FrictMat_FrictMat_NSDPhys::pairFrictionAngle(const FrictMat* m1, const FrictMat* m2) const
{
	return frictAngle ? Real((*frictAngle)(m1->id, m2->id, m1->frictionAngle, m2->frictionAngle)) : math::min(m1->frictionAngle, m2->frictionAngle);
}

Real Ip2_FrictMat_FrictMat_NSDPhys::Calibration::get(Real e, Real xi_)
{
	const int n = size.load(std::memory_order_acquire);
	for (int k = 0; k < n; ++k)
		if (entries[k].e == e && entries[k].xi == xi_) return entries[k].pi;
	std::lock_guard<std::mutex> lock(mutex);
	const int                   m = size.load(std::memory_order_relaxed); // another writer may have added it
	for (int k = n; k < m; ++k)
		if (entries[k].e == e && entries[k].xi == xi_) return entries[k].pi;
	const auto key = std::make_pair(e, xi_);
	auto       it  = overflow.find(key);
	if (it != overflow.end()) return it->second;
	const Real pi = nsd::dampingForRestitution(e, xi_); // may throw: nothing is stored then
	if (m < capacity) {
		entries[m] = Entry { e, xi_, pi };
		size.store(m + 1, std::memory_order_release);
	} else
		overflow.emplace(key, pi);
	return pi;
}

Real Ip2_FrictMat_FrictMat_NSDPhys::dimensionlessDamping(Real e, Real xi_) const { return calibration->get(e, xi_); }

void Ip2_FrictMat_FrictMat_NSDPhys::reportInputError(const std::string& what, const shared_ptr<Interaction>& I)
{
	const std::string msg = what + " (interaction " + std::to_string(I->getId1()) + "-" + std::to_string(I->getId2()) + ")";
#ifdef YADE_OPENMP
	// No exception may leave an OpenMP region, even one run by a single thread (GCC makes the region
	// must-not-throw: std::terminate): keep the message, make the contact inert, raise it from the next step.
	if (omp_get_level() > 0) {
		std::lock_guard<std::mutex> lock(calibration->mutex);
		if (inputError.empty()) {
			inputError = msg;
			LOG_ERROR(msg << "; raised at the start of the next step.");
			InputErrorRaiser::schedule(scene, msg);
		}
		I->phys = shared_ptr<NSDPhys>(new NSDPhys);
		return;
	}
#endif
	throw std::invalid_argument(msg);
}

void Ip2_FrictMat_FrictMat_NSDPhys::go(const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	const auto m1  = YADE_CAST<FrictMat*>(b1.get());
	const auto m2  = YADE_CAST<FrictMat*>(b2.get());
	const auto geo = YADE_CAST<GenericSpheresContact*>(I->geom.get());
	for (const FrictMat* m : { m1, m2 }) {
		// the message is built only when needed: this runs for every new contact
		auto who = [m]() { return " (material " + std::to_string(m->id) + (m->label.empty() ? "" : " '" + m->label + "'") + ")"; };
		// young = 0: a contact without force, as YADE's own laws give it (materials used as decoration)
		if (!(m->young >= 0 && std::isfinite(m->young)))
			return reportInputError("FrictMat.young must be >= 0 (0: no contact force), got " + std::to_string(m->young) + who(), I);
		if (!(m->poisson > -1 && m->poisson < 0.5))
			return reportInputError("FrictMat.poisson must be in (-1, 0.5), got " + std::to_string(m->poisson) + who(), I);
		if (!validFrictionAngle(m->frictionAngle))
			return reportInputError("FrictMat.frictionAngle must be in [0, pi/2), got " + std::to_string(m->frictionAngle) + who(), I);
	}
	if (!(geo->refR1 > 0 && geo->refR2 > 0))
		return reportInputError("Sphere.radius must be > 0, got contact radii " + std::to_string(geo->refR1) + ", " + std::to_string(geo->refR2), I);
	Real mass[2];
	for (int k = 0; k < 2; ++k) {
		// the mass the contact moves (a member's clump's); an immovable partner (wall, fixed body, blocked
		// translations) enters m_r as infinite mass
		const Body* b = dofBody(Body::byId(k ? I->getId2() : I->getId1(), scene).get(), scene);
		mass[k]       = dofMass(b, scene);
		if (translates(b) && !(mass[k] > 0))
			return reportInputError("State.mass of body " + std::to_string(b->id) + " must be > 0, got " + std::to_string(b->state->mass), I);
	}

	shared_ptr<NSDPhys> phys(new NSDPhys);
	const Real          Yr = nsd::effectiveModulus(m1->young, m1->poisson, m2->young, m2->poisson);
	const Real          Rr = nsd::effectiveRadius(geo->refR1, geo->refR2);
	phys->kno              = nsd::hertzCoefficient(Yr, Rr);
	phys->xi               = xi;
	Real e = 1.;
	if (!pairRestitution(en, "en", m1, m2, I, e)) return;
	const Real mr = nsd::effectiveMass(mass[0], mass[1]);
	if (e < 1 && mr > 0 && phys->kno > 0) {
		try {
			phys->etan = nsd::etaOfDimensionless(dimensionlessDamping(e, xi), xi, phys->kno, mr, vRef);
		} catch (const std::exception& err) { // nothing may leave the OpenMP loop
			return reportInputError(std::string("Ip2_FrictMat_FrictMat_NSDPhys: calibration of en failed: ") + err.what(), I);
		}
	}
	const Real phi = pairFrictionAngle(m1, m2);
	if (!validFrictionAngle(phi)) return reportInputError("Ip2_FrictMat_FrictMat_NSDPhys.frictAngle must be in [0, pi/2), got " + std::to_string(phi), I);
	phys->tangensOfFrictionAngle = std::tan(phi);
	if (phys->isFrictional() && phys->kno > 0) phys->kso = nsd::mindlinCoefficient(nsd::effectiveShearModulus(m1->young, m1->poisson, m2->young, m2->poisson), Rr);
	Real es_ = 1.;
	if (!pairRestitution(es, "es", m1, m2, I, es_)) return;
	if (es_ < 1 && phys->kso > 0) {
		// the tangential mass of the contact point: the bodies' translations and, where they turn, rotations
		const Vector3r shift2 = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
		const Real     q      = inverseShearMass(Body::byId(I->getId1(), scene).get(), scene, geo->contactPoint)
		        + inverseShearMass(Body::byId(I->getId2(), scene).get(), scene, geo->contactPoint - shift2);
		if (q > 0 && std::isfinite(q)) phys->etas = nsd::shearDashpot(es_, phys->kso, 1 / q);
	}
	I->phys = phys;
}

bool Ip2_FrictMat_FrictMat_NSDPhys::pairRestitution(
        const shared_ptr<MatchMaker>& mm, const char* name, const FrictMat* m1, const FrictMat* m2, const shared_ptr<Interaction>& I, Real& e)
{
	e = 1.;
	if (mm) try {
			e = (*mm)(m1->id, m2->id);
		} catch (const std::exception& err) { // a pair without a match under an algo that needs values: nothing may leave the loop
			reportInputError(std::string("Ip2_FrictMat_FrictMat_NSDPhys.") + name + ": " + err.what(), I);
			return false;
		}
	if (!validRestitution(e)) {
		reportInputError(restitutionError(name, e), I);
		return false;
	}
	return true;
}

} // namespace yade
