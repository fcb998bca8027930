// Contact between FDEM triangles of different bodies: geometry, physics and the energy-conserving
// law of Cai et al. (2023), section 2.3, over the YADE-free kernels Overlap.hpp and EnergyContact.hpp.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Dispatching.hpp>
#include <core/IGeom.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include "FDemMat.hpp"
#include "FDemTriangle.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Overlap.hpp"

namespace yade {

// Overlap of two triangles, body 1 the contactor and body 2 the target: the record the laws read
// (kernels/Overlap.hpp), written once per step by the Ig2; Python reads it through properties.
class FDemContactGeom : public IGeom {
public:
	virtual ~FDemContactGeom();
	fdem::OverlapRecord<Real> overlap; // this step's overlap (not saved: the Ig2 recomputes it before the next law)
	Vector2r                  pointG = Vector2r::Zero(), pointH = Vector2r::Zero(); // ends of the first run (diagnostics)
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemContactGeom, IGeom,
		"Overlap geometry of two :yref:`FDemTriangle` elements of different bodies, updated every step by "
		":yref:`Ig2_FDemTriangle_FDemTriangle_FDemContactGeom`: overlap area S, gradient of S with respect to the "
		"contactor (body 1), normal r = -grad S/|grad S| (direction of the force on body 1), tangent, contact point P "
		"and the boundary intersection points G, H of the first run. Read-only, and not saved: after :yref:`Omega.load` "
		"they read zero until the next step recomputes them.",
		/* attrs */ ,
		/* ctor */ createIndex();,
		/* py */
		.add_property("area", +[](const FDemContactGeom& g) { return g.overlap.area; }, "Overlap area S [m^2].")
		.add_property("gradient", +[](const FDemContactGeom& g) { return in3d(g.overlap.grad); },
		              "Gradient of S with respect to a translation of the contactor (body 1) [m].")
		.add_property("normal", +[](const FDemContactGeom& g) { return in3d(g.overlap.normal); },
		              "Unit normal r: direction of the normal force on body 1 (zero without a direction).")
		.add_property("tangent", +[](const FDemContactGeom& g) { return in3d(g.overlap.tangent); }, "Unit tangent t = (r_y, -r_x), along GH.")
		.add_property("contactPoint", +[](const FDemContactGeom& g) { return in3d(g.overlap.point); },
		              "Contact point P [m]: the midpoint of GH for one run.")
		.add_property("pointG", +[](const FDemContactGeom& g) { return in3d(g.pointG); },
		              "First intersection point G of the (first) run of contactor boundary inside the target (zero without a run).")
		.add_property("pointH", +[](const FDemContactGeom& g) { return in3d(g.pointH); }, "Second intersection point H of that run.")
		.add_property("runs", +[](const FDemContactGeom& g) { return g.overlap.nRuns; },
		              "Number of runs of contactor boundary inside the target (2 intersection points each).")
		.add_property("contained", +[](const FDemContactGeom& g) { return g.overlap.contained; },
		              "One triangle lies entirely inside the other: S > 0 but grad S = 0 (no force direction).")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemContactGeom, IGeom);
};
REGISTER_SERIALIZABLE(FDemContactGeom);

// Penalties, friction and the shear history of one pair. Derives from FrictPhys so that YADE's
// utilities (unbalancedForce, ...) read normalForce and shearForce.
class FDemContactPhys : public FrictPhys {
public:
	virtual ~FDemContactPhys();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FDemContactPhys, FrictPhys,
		"Physics of an FDEM triangle pair: penalties P_n, P_s, friction mu (= tangensOfFrictionAngle), the constant "
		"S_d = (S_c + S_t)/2 of the reference areas, and the incremental shear force kept here (never in the law functor) "
		"so that every pair has its own history. normalForce and shearForce hold the force on body 2 (YADE's convention).",
		((Real, normalPenalty, 0, , "Normal penalty P_n [Pa]."))
		((Real, shearPenalty, 0, , "Tangential penalty P_s [Pa]."))
		((Real, referenceArea, 0, , "S_d = (S_c + S_t)/2 of the two triangles' reference areas [m^2], fixed for the pair."))
		((Real, shearScalar, 0, , "Tangential force on body 1 along the current tangent [N/m] (Eqs. 29-31), the shear history."))
		((Real, normalMagnitude, 0, Attr::readonly, "Magnitude F_n of the normal force of the last step [N/m]."))
		((Real, potential, 0, Attr::readonly, "Contact potential phi = P_n S^2/(2 S_d) of the last step [J/m]."))
		((bool, sliding, false, Attr::readonly, "The Coulomb cap was active in the last step.")),
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemContactPhys, FrictPhys);
};
REGISTER_SERIALIZABLE(FDemContactPhys);

class Ig2_FDemTriangle_FDemTriangle_FDemContactGeom : public IGeomFunctor {
public:
	bool go(const shared_ptr<Shape>& s1, const shared_ptr<Shape>& s2, const State&, const State&, const Vector3r& shift2, const bool& force,
	        const shared_ptr<Interaction>& I) override;
	bool goReverse(const shared_ptr<Shape>& s1, const shared_ptr<Shape>& s2, const State& st1, const State& st2, const Vector3r& shift2,
	               const bool& force, const shared_ptr<Interaction>& I) override
	{
		return go(s1, s2, st1, st2, shift2, force, I);
	}
	FUNCTOR2D(FDemTriangle, FDemTriangle);
	DEFINE_FUNCTOR_ORDER_2D(FDemTriangle, FDemTriangle);
	// clang-format off
	YADE_CLASS_BASE_DOC(Ig2_FDemTriangle_FDemTriangle_FDemContactGeom, IGeomFunctor,
		"Overlap geometry of two :yref:`FDemTriangle` elements from their current nodes (clipping of the contactor, body 1, "
		"by the target, body 2; doc/notes/algorithms.md A1-A4). A pair that does not overlap creates no interaction; "
		"an existing one is kept with zero area so that the law can end it.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Ig2_FDemTriangle_FDemTriangle_FDemContactGeom);

class Ip2_FDemMat_FDemMat_FDemContactPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(FDemMat, FDemMat);
	// clang-format off
	YADE_CLASS_BASE_DOC(Ip2_FDemMat_FDemMat_FDemContactPhys, IPhysFunctor,
		"Creates :yref:`FDemContactPhys`. Combination rule: each penalty is the smaller of the two materials' (the softer "
		"surface governs, and the stable time step follows the stiffest pair), friction the smaller of the two coefficients "
		"(as YADE's FrictMat does with friction angles); S_d is the mean of the two reference areas (Eq. 23).");
	// clang-format on
};
REGISTER_SERIALIZABLE(Ip2_FDemMat_FDemMat_FDemContactPhys);

class Law2_FDemContactGeom_FDemContactPhys_EnergyConserving : public LawFunctor {
	int contactEnergyIndex = -1, frictionWorkIndex = -1; // slots in Scene::energy

public:
	bool go(shared_ptr<IGeom>&, shared_ptr<IPhys>&, Interaction*) override;
	FUNCTOR2D(FDemContactGeom, FDemContactPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_FDemContactGeom_FDemContactPhys_EnergyConserving, LawFunctor,
		"Energy-conserving overlap-area contact of Cai et al. (2023): phi(S) = P_n S^2/(2 S_d), F_n = phi'(S) |grad S| along "
		"r, incremental Coulomb shear along the tangent (Eqs. 26-31) with its history in :yref:`FDemContactPhys`, the "
		"normal force spread to the six nodes as -phi' dS/dx (:yref:`variational<Law2_FDemContactGeom_FDemContactPhys_EnergyConserving.variational>`) or, as in the paper, applied at the contact point P with the shear force. With :yref:`Omega.trackEnergy` it adds "
		"the contact potential (with the shear spring energy) as ``fdemContact`` and the friction work as ``fdemFriction`` "
		"to :yref:`Scene.energy`. A pair with one triangle inside the other (S > 0, grad S = 0) has no force direction: "
		"it gets no force and is counted in :yref:`containedPairs<Law2_FDemContactGeom_FDemContactPhys_EnergyConserving.containedPairs>`.",
		((bool, variational, true, , "Spread the normal force variationally, f_a = -phi' dS/dx_a on each of the six nodes (exact "
		                             "for deforming triangles; the default), instead of the paper's scheme (False: the whole force "
		                             "at P spread by the shape functions, exact for rigid motions only, which does work of its own "
		                             "on deforming triangles; for reproducing the paper). The shear part is spread at P in both."))
		((bool, bodyLevel, false, , "Leave the forces to :yref:`FDemBodyLevelContact`, which must follow the InteractionLoop: the law "
		                            "then only keeps the touching pairs and ends the separated ones (the body-level variant, one "
		                            "potential of the summed overlap of each pair of bodies)."))
		((long, containedPairs, 0, Attr::readonly, "Pair-steps in which one triangle lay inside the other, so that no force could be computed."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Law2_FDemContactGeom_FDemContactPhys_EnergyConserving);

// Keeps the pair's forces f in phys (normalForce and shearForce on body 2, YADE's convention) and
// adds them to the six nodes of the contactor con and the target tar. Thread-safe.
void applyPairForces(Scene* scene, const FDemContactGeom& g, FDemContactPhys& phys, const FDemTriangle& con, const FDemTriangle& tar,
                     const fdem::EcForces<Real>& f);

} // namespace yade
