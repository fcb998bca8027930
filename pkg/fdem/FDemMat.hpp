// Material of FDEM deformable bodies: the constant-strain triangle law and the contact penalties.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Material.hpp>
#include <algorithm>

namespace yade {

class FDemMat : public Material {
public:
	virtual ~FDemMat();
	// Throws std::invalid_argument (Python ValueError) naming the first bad value.
	void validate() const;
	void postLoad(FDemMat&) { validate(); }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMat, Material,
		"Material of a deformable FDEM body (an :yref:`FDemMesh` of constant-strain triangles). The elements follow the finite-strain "
		"law of Cai et al. (2023), Eq. 8: sigma = lambda/2 (J - 1/J) I + mu/J (B - I) + eta D, in plane strain by default. "
		"The penalties and the friction coefficient are used by the FDEM contact laws between triangles of different bodies. "
		"Per unit thickness throughout (forces in N/m). Invalid values raise ValueError when set from Python.",
		((Real, young, 30e9, Attr::triggerPostLoad, "Young's modulus E [Pa], > 0."))
		((Real, poisson, 0.25, Attr::triggerPostLoad, "Poisson's ratio nu, in (-1, 0.5)."))
		((Real, damping, 0, Attr::triggerPostLoad, "Viscous damping coefficient eta of the element law [Pa s] (kg/(m s)), >= 0: adds eta D to the Cauchy stress."))
		((bool, planeStress, false, , "Plane stress (lambda replaced by 2 lambda mu/(lambda + 2 mu)) instead of plane strain."))
		((Real, normalPenalty, 0, Attr::triggerPostLoad, "Normal contact penalty P_n [Pa], >= 0 (0: no contact stiffness set)."))
		((Real, shearPenalty, 0, Attr::triggerPostLoad, "Tangential contact penalty P_s [Pa], >= 0."))
		((Real, friction, 0, Attr::triggerPostLoad, "Coulomb friction coefficient mu, >= 0.")),
		/* ctor */ createIndex(); density = 2700;,
		/* py */ .def("validate", &FDemMat::validate, "Raise ValueError naming the first invalid parameter (density included, "
		                                             "which YADE's Material does not check on assignment).")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMat, Material);
};
REGISTER_SERIALIZABLE(FDemMat);

// Contact parameters of two FDEM materials, the rule of every FDEM contact law: each penalty is the
// smaller one (the softer surface governs) and so is the friction coefficient (as FrictMat's angles).
struct FDemContactParameters {
	Real normalPenalty, shearPenalty, friction;
	FDemContactParameters(const FDemMat& a, const FDemMat& b)
	        : normalPenalty(std::min(a.normalPenalty, b.normalPenalty))
	        , shearPenalty(std::min(a.shearPenalty, b.shearPenalty))
	        , friction(std::min(a.friction, b.friction))
	{
	}
};

} // namespace yade
