// The material of the cohesive joint law of a fracturable FDEM body (kernels/JointLaw.hpp); the
// joints themselves live in the FDemMesh arrays (FDemMesh.joints, FDemMeshJoints).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Material.hpp>
#include "kernels/Joint.hpp"

namespace yade {

class FDemJointMat : public Material {
public:
	virtual ~FDemJointMat();
	// The kernel's parameters; throws std::invalid_argument (Python ValueError) naming a bad one.
	fdem::JointParams<Real> params() const;
	void                    validate() const { params(); }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemJointMat, Material,
		"Parameters of the cohesive joint law of a fracturable FDEM body (Munjiza 2004 ch. 7; kernels/JointLaw.hpp): "
		"pre-peak parabola up to f_t (opening) and c (slip), initial stiffness P_f/h0 per unit length in both directions, "
		"Evans-Marathe softening over o_t, s_t, breakage when 2 of the 3 Simpson points of a joint have failed. Under "
		"compression sigma < 0 a Coulomb slider in parallel adds up to mu(z) |sigma|, mu(z) = mu + (tan(phi) - mu) z, with "
		"the contact friction mu and tangential penalty P_s of the joint's two triangles (:yref:`FDemMat`): only the "
		"cohesion softens, and the broken interface carries the same mu |sigma| through contact. Build it with "
		"``fdem.joints(...)``.",
		((Real, tensileStrength, 2e6, , "Tensile strength f_t [Pa], > 0."))
		((Real, cohesion, 18e6, , "Cohesion c [Pa], > 0."))
		((Real, frictionAngle, 0, , "Internal friction angle phi [rad], in [0, pi/2): the intact joint's friction coefficient tan(phi), which goes to the contact's mu as the cohesion softens."))
		((Real, fractureEnergyI, 8, , "Mode I fracture energy G_I [J/m^2], > 0."))
		((Real, fractureEnergyII, 60, , "Mode II fracture energy G_II [J/m^2], > 0."))
		((Real, penalty, 125e9, , "Cohesive penalty P_f [Pa], > 0: the joint's initial stiffness is P_f/h0 per unit length."))
		((std::string, softening, "codes", , "Softening length: 'codes' (o_t = 3 G_I/f_t, s_t = 3 G_II/f_s, floors 2 o_p, 2 s_p: dissipates "
		                                    "1.159 G in softening) or 'exact' (dissipates G).")),
		/* ctor */ createIndex(); density = 0;,
		/* py */ .def("validate", &FDemJointMat::validate, "Raise ValueError naming the first invalid parameter.")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemJointMat, Material);
};
REGISTER_SERIALIZABLE(FDemJointMat);

} // namespace yade
