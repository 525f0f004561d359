// yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
// Interaction physics of the NSD contact. Derived from FrictPhys so that YADE's time steppers and
// utilities see kn/ks: the law keeps them equal to the current tangent stiffnesses.
#pragma once
#include <pkg/dem/FrictPhys.hpp>

namespace yade {

class NSDPhys : public FrictPhys {
public:
	virtual ~NSDPhys() = default;
	bool isFrictional() const { return tangensOfFrictionAngle != 0; }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(NSDPhys,FrictPhys,R"""(Physics of the nonlinear spring-dashpot contact $F_n=K_n\delta^{3/2}+\eta_n\delta^\xi\dot\delta$ (no attraction), created by :yref:`Ip2_FrictMat_FrictMat_NSDPhys` and used by :yref:`Law2_ScGeom_NSDPhys_NSD`.

:yref:`NormShearPhys.kn` and :yref:`NormShearPhys.ks` hold the current tangent stiffnesses $1.5K_n\sqrt\delta$ and $k_{so}\sqrt\delta$ (zero without friction), as YADE's time steppers expect.)""",
		((Real,kno,0,,"Hertz coefficient $K_n=\\frac43Y_r\\sqrt{R_r}$ [N/m^1.5]"))
		((Real,kso,0,,"Mindlin shear coefficient $8G_r\\sqrt{R_r}$, so that $k_s=k_{so}\\sqrt\\delta$ [N/m^1.5]; 0 for a frictionless pair"))
		((Real,etan,0,,"Normal damping coefficient $\\eta_n$ [N s/m^(1+xi)]; 0 means no damping"))
		((Real,xi,0.25,,"Damping exponent $\\xi$"))
		((Real,cn,0,,"Current damping coefficient of the linearised contact, $\\eta_n\\delta^\\xi$ [N s/m]"))
		((Real,etas,0,,"Shear dashpot coefficient $\\eta_s$ [N s/m^1.25], so that $c_s=\\eta_s\\delta^{1/4}$; 0 means no shear dashpot"))
		((Real,cs,0,,"Current shear dashpot coefficient $\\eta_s\\delta^{1/4}$ [N s/m]"))
		((Vector3r,shearViscous,Vector3r::Zero(),,"Shear dashpot force of the last step (zero while sliding); the shear force applied is :yref:`shearForce<NormShearPhys.shearForce>` (the spring's) plus this")),
		createIndex()
	);
	// clang-format on
	REGISTER_CLASS_INDEX(NSDPhys, FrictPhys);
};
REGISTER_SERIALIZABLE(NSDPhys);

} // namespace yade
