// Constant-strain triangle of an FDEM body: a massless YADE body whose shape references its
// three node bodies and keeps the reference configuration.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Body.hpp>
#include <core/Dispatching.hpp>
#include <core/Shape.hpp>
#include "kernels/Types.hpp"
#include <algorithm>
#include <array>

namespace yade {

// A plane vector of the kernels as a YADE vector (z = 0).
inline Vector3r in3d(const fdem::Vec2<Real>& v) { return Vector3r(v.x(), v.y(), 0); }

class FDemTriangle : public Shape {
public:
	virtual ~FDemTriangle();
	// Node i's state and id: through the node cache once FDemElasticity has filled it, else through
	// `nodes` (the source of truth). The contact functors read these for every pair every step.
	const State& nodeState(int i) const { return cachedStates[i] ? *cachedStates[i] : *nodes[i]->state; }
	Body::id_t   nodeId(int i) const { return cachedStates[i] ? cachedIds[i] : nodes[i]->id; }
	// Current position and velocity of node i in the plane.
	fdem::Vec2<Real> x(int i) const { return nodeState(i).pos.head<2>(); }
	fdem::Vec2<Real> v(int i) const { return nodeState(i).vel.head<2>(); }
	fdem::Tri2<Real> currentNodes() const { return { x(0), x(1), x(2) }; }
	fdem::Tri2<Real> currentVelocities() const { return { v(0), v(1), v(2) }; }
	fdem::Tri2<Real> referenceNodes() const { return { refNodes[0], refNodes[1], refNodes[2] }; }
	Real             referenceArea() const;
	// True when the three node references are set (a default-constructed shape has none); a full
	// node cache was filled from them.
	bool hasNodes() const
	{
		return (cachedStates[0] && cachedStates[1] && cachedStates[2]) || (nodes.size() == 3 && nodes[0] && nodes[1] && nodes[2]);
	}
	// Throws std::invalid_argument naming the problem: missing nodes, non-finite or inverted reference.
	void validate() const;
	boost::python::tuple pyNodeIds() const;
	// True while an intact FDemJoint holds this triangle to triangle body `other`: the contact laws
	// then refuse the pair (the joint's compression branch resists the overlap instead).
	bool joinedTo(Body::id_t other) const { return std::find(joinedWith.begin(), joinedWith.end(), other) != joinedWith.end(); }
	// True while every joint on the mesh edges at corner c (cornerJoints) is intact: read from the
	// joints (cornerJointsIntact) or, when FDemJoints keeps it, from the cornerOpen cache.
	bool cornerIntact(int c) const { return cornerOpen.size() == 3 ? !cornerOpen[c] : cornerJointsIntact(c); }
	bool cornerJointsIntact(int c) const;
	// True while the contact laws must refuse the pair (this, other) of one fracturable body: an
	// intact joint holds it (joinedTo), or the two share only a vertex of the original mesh and
	// every joint at that vertex is intact (see vertexNeighbours).
	bool heldTo(Body::id_t other) const;
	// Fill the node cache from `nodes`; false (and the cache left as it was) when an entry was set
	// and `nodes` now says otherwise: a node body's state object or id was replaced, and functors
	// read the old one since the last refresh. Call where no functor reads this triangle.
	bool refreshNodeCache();
	void clearNodeCache();
	// A loaded or reassigned `nodes` list: the cache no longer describes it.
	void postLoad(FDemTriangle&) { clearNodeCache(); }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemTriangle, Shape,
		"Constant-strain triangle of an FDEM deformable body. The element's own body is massless with all DOFs blocked; "
		":yref:`FDemElasticity` moves its position to the centroid. Its three nodes are :yref:`FDemNode` bodies, listed "
		"counter-clockwise in the reference configuration :yref:`refNodes<FDemTriangle.refNodes>`. Stress and strain energy "
		"are updated by :yref:`FDemElasticity` every step. The contact functors read the nodes through a cache of their states and ids, "
		"derived from :yref:`nodes<FDemTriangle.nodes>` (never saved), which :yref:`FDemElasticity` fills on every step; a node body "
		"whose State object is replaced mid-run (``O.bodies[i].state = ...``, or erased and added again) stops the run with an error "
		"naming the element: set the state's attributes instead.",
		((vector<shared_ptr<Body>>, nodes, , Attr::triggerPostLoad, "The three node bodies, counter-clockwise (assigning the list clears the node cache)."))
		((vector<Vector2r>, refNodes, , , "Reference (undeformed) positions of the three nodes [m], counter-clockwise."))
		((int, discreteBody, -1, , "Index of the discrete (FDEM) body this element belongs to; triangles of the same body never interact, except in a fracturable body (see joinedWith)."))
		((vector<int>, joinedWith, , , "Body ids of the triangles joined to this one by an intact :yref:`FDemJoint` (fracturable bodies, at most 3): the "
		                               "contact functors refuse these pairs; :yref:`FDemJoints` removes a pair when its joint breaks."))
		((vector<int>, vertexIndex, vector<int>(), , "Fracturable bodies: the index in the original mesh of each corner's node (the "
		                               "triangles around one original node each have their own copy of it)."))
		((vector<int>, vertexNeighbours, , , "Fracturable bodies: ids of the triangles that share only a vertex of the original mesh with "
		                               "this one (no edge). The contact functors refuse such a pair while every joint at the shared vertex "
		                               "is intact (:yref:`cornerJoints<FDemTriangle.cornerJoints>`): the copies of the vertex are then held "
		                               "together by the joints, and the pair's overlap is of second order in the joints' separations."))
		((vector<int>, vertexNeighbourCorner, , , "For each of :yref:`vertexNeighbours<FDemTriangle.vertexNeighbours>`, this triangle's corner (0-2) at the shared vertex."))
		((vector<shared_ptr<Body>>, cornerJoints, , , "Fracturable bodies: the joint bodies on the mesh edges at each corner, corners 0, 1, 2 "
		                               "concatenated (ends in :yref:`cornerJointsEnd<FDemTriangle.cornerJointsEnd>`)."))
		((vector<int>, cornerJointsEnd, vector<int>(), , "End offsets in :yref:`cornerJoints<FDemTriangle.cornerJoints>` of corners 0, 1, 2 (empty: none)."))
		((vector<int>, cornerOpen, vector<int>(), Attr::readonly, "Per corner, 1 once a joint at it has broken (a cache of :yref:`cornerJoints<FDemTriangle.cornerJoints>`' "
		                               "state, kept by :yref:`FDemJoints`, which recomputes it when it rebuilds its cache; empty: read the joints)."))
		((Matrix3r, stress, Matrix3r::Zero(), Attr::readonly, "Cauchy stress of the last step [Pa] (in-plane 2x2 block; elastic + viscous)."))
		((Real, strainEnergy, 0, Attr::readonly, "Strain energy A0 W of the last step [J/m]."))
		((Real, jacobian, 1, Attr::readonly, "J = det F = A/A0 of the last step.")),
		/* ctor */ createIndex();,
		/* py */ .def("nodeIds", &FDemTriangle::pyNodeIds, "Ids of the three node bodies.")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemTriangle, Shape);

private:
	// Node cache, derived from `nodes` and never saved (empty after construction, load or a new
	// `nodes`): the node states (shared, so a replaced one cannot dangle) and ids, one hop from
	// the triangle instead of three (nodes' array, Body, State).
	std::array<shared_ptr<State>, 3> cachedStates;
	std::array<Body::id_t, 3>        cachedIds { { -1, -1, -1 } };
};
REGISTER_SERIALIZABLE(FDemTriangle);

class Bo1_FDemTriangle_Aabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>&, shared_ptr<Bound>&, const Se3r&, const Body*) override;
	FUNCTOR1D(FDemTriangle);
	// clang-format off
	YADE_CLASS_BASE_DOC(Bo1_FDemTriangle_Aabb, BoundFunctor,
		"Bounds an :yref:`FDemTriangle` by the box of its three current nodes (thickness 0 in z). The dispatcher then "
		"enlarges it by the sweep distance.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_FDemTriangle_Aabb);

} // namespace yade
