// Munjiza's potential contact between FDEM triangles of different bodies (Munjiza 2004), the
// baseline the paper compares against, over the YADE-free kernel kernels/Munjiza.hpp.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Dispatching.hpp>
#include <core/IGeom.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include "FDemMat.hpp"
#include "FDemTriangle.hpp"

namespace yade {

// Two triangles whose interiors overlap; the law reads everything else from their nodes.
class FDemPairGeom : public IGeom {
public:
	virtual ~FDemPairGeom();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FDemPairGeom, IGeom,
		"Geometry of a Munjiza contact: only whether the two :yref:`FDemTriangle` elements overlap (separating-axis test); "
		"the law integrates the potentials along the edges itself.",
		((bool, overlapping, false, Attr::readonly, "The interiors of the two triangles intersect.")),
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemPairGeom, IGeom);
};
REGISTER_SERIALIZABLE(FDemPairGeom);

class FDemMunjizaPhys : public FrictPhys {
public:
	virtual ~FDemMunjizaPhys();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FDemMunjizaPhys, FrictPhys,
		"Physics of a Munjiza triangle pair: penalty p, tangential penalty p_t, friction mu (= tangensOfFrictionAngle) and the "
		"friction history, the elastic slide of each contactor edge of both passes (body 1's edges in body 2's potential, then "
		"body 2's in body 1's), kept per pair. normalForce and shearForce hold the force on body 2 (YADE's convention).",
		((Real, penalty, 0, , "Normal penalty p [Pa]."))
		((Real, shearPenalty, 0, , "Tangential penalty p_t [Pa]."))
		((vector<Real>, slides, vector<Real>(6, 0.), , "Elastic slide of edge k of pass q at index 3 q + k [m], along that edge's tangent."))
		((Real, potential, 0, Attr::readonly, "p times the integral of (phi_1 + phi_2) over the overlap [J/m], computed only while energy is tracked (a potential of the force for rigid motions only).")),
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMunjizaPhys, FrictPhys);
};
REGISTER_SERIALIZABLE(FDemMunjizaPhys);

class Ig2_FDemTriangle_FDemTriangle_FDemPairGeom : public IGeomFunctor {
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
	YADE_CLASS_BASE_DOC(Ig2_FDemTriangle_FDemTriangle_FDemPairGeom, IGeomFunctor,
		"Separating-axis overlap test of two :yref:`FDemTriangle` elements for Munjiza's contact. A pair that does not overlap "
		"creates no interaction; an existing one is kept, not overlapping, so that the law can end it.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Ig2_FDemTriangle_FDemTriangle_FDemPairGeom);

class Ip2_FDemMat_FDemMat_FDemMunjizaPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(FDemMat, FDemMat);
	// clang-format off
	YADE_CLASS_BASE_DOC(Ip2_FDemMat_FDemMat_FDemMunjizaPhys, IPhysFunctor,
		"Creates :yref:`FDemMunjizaPhys`: the penalties and the friction coefficient are the smaller of the two materials' "
		"(p = min(p_i, p_j) as in Munjiza's code; the same rule as :yref:`Ip2_FDemMat_FDemMat_FDemContactPhys`).");
	// clang-format on
};
REGISTER_SERIALIZABLE(Ip2_FDemMat_FDemMat_FDemMunjizaPhys);

class Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza : public LawFunctor {
	int contactEnergyIndex = -1, frictionWorkIndex = -1; // slots in Scene::energy

public:
	bool go(shared_ptr<IGeom>&, shared_ptr<IPhys>&, Interaction*) override;
	FUNCTOR2D(FDemPairGeom, FDemMunjizaPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC(Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza, LawFunctor,
		"Munjiza's potential contact: phi = 3 min(barycentric coordinates) in each triangle, the force "
		"p int_S (grad phi_1 - grad phi_2) dA evaluated on the boundaries (both passes), spread to the six nodes; friction "
		"from the slide of each contactor edge along that edge, capped by Coulomb (the original's definition, with its known "
		"defect: a corner approaching a face normally gets a tangential force, paper Fig. 10). With :yref:`Omega.trackEnergy` "
		"it adds p int_S (phi_1 + phi_2) dA plus the tangential spring energy as ``fdemContact`` and the slip work as "
		"``fdemFriction``. That potential is exact for rigid motions only: on deforming triangles the law does work of its own.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza);

} // namespace yade
