// Node of an FDEM mesh: a point-mass YADE body integrated by NewtonIntegrator.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Dispatching.hpp>
#include <core/Shape.hpp>

namespace yade {

class FDemNode : public Shape {
public:
	virtual ~FDemNode();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FDemNode, Shape,
		"Shape of an FDEM mesh node: a point. Node bodies carry the lumped mass (rho A0/3 from each adjacent "
		":yref:`FDemTriangle`) and are moved by :yref:`NewtonIntegrator`. They are bounded by a point :yref:`Aabb` "
		"(:yref:`Bo1_FDemNode_Aabb`) with groupMask 0, so they never interact but still trigger the collider whenever a "
		"node moves past the sweep distance: a triangle that deforms while its centroid stays put still gets a fresh bound.",
		/* attrs */,
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemNode, Shape);
};
REGISTER_SERIALIZABLE(FDemNode);

class Bo1_FDemNode_Aabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>&, shared_ptr<Bound>&, const Se3r&, const Body*) override;
	FUNCTOR1D(FDemNode);
	// clang-format off
	YADE_CLASS_BASE_DOC(Bo1_FDemNode_Aabb, BoundFunctor, "Point :yref:`Aabb` of an :yref:`FDemNode` at the node position.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_FDemNode_Aabb);

} // namespace yade
