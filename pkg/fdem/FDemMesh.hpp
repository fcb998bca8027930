// A deformable FDEM body as one YADE body: its nodes and constant-strain triangles, and for a
// fracturable body its cohesive joints, held as arrays (structure of arrays) in the Shape, stepped
// by FDemMeshJoints and FDemMeshStep (arrays/JointPasses.hpp, arrays/MeshPasses.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Dispatching.hpp>
#include <core/Shape.hpp>
#include "FDemJointMat.hpp"
#include "FDemMeshPair.hpp"
#include "arrays/JointPasses.hpp"
#include "arrays/MeshPasses.hpp"
#include <boost/python.hpp>
#include <boost/serialization/nvp.hpp>

namespace fdem {
// The joints' history and works in O.save/O.load (boost finds these by argument-dependent lookup).
template <class Archive> void serialize(Archive& ar, JointPointState<double>& p, const unsigned int)
{
	using boost::serialization::make_nvp;
	ar& make_nvp("maxDamage", p.maxDamage) & make_nvp("normalSecant", p.normalSecant) & make_nvp("shearSecant", p.shearSecant);
	ar& make_nvp("opening", p.opening) & make_nvp("slip", p.slip) & make_nvp("frictionSlip", p.frictionSlip);
}
template <class Archive> void serialize(Archive& ar, JointElementState<double>& st, const unsigned int)
{
	using boost::serialization::make_nvp;
	ar& make_nvp("end0", st.points[0]) & make_nvp("middle", st.points[1]) & make_nvp("end1", st.points[2]) & make_nvp("broken", st.broken);
}
template <class Archive> void serialize(Archive& ar, JointPointWorks<double>& p, const unsigned int)
{
	using boost::serialization::make_nvp;
	ar& make_nvp("normalStress", p.normalStress) & make_nvp("shearStress", p.shearStress) & make_nvp("frictionStress", p.frictionStress);
	ar& make_nvp("work", p.work) & make_nvp("frictionWork", p.frictionWork);
}
template <class Archive> void serialize(Archive& ar, JointElementWorks<double>& w, const unsigned int)
{
	using boost::serialization::make_nvp;
	ar& make_nvp("end0", w.points[0]) & make_nvp("middle", w.points[1]) & make_nvp("end1", w.points[2]);
	ar& make_nvp("released", w.released) & make_nvp("ledgerWork", w.ledgerWork);
}
} // namespace fdem

namespace yade {

class FDemMesh : public Shape {
public:
	virtual ~FDemMesh();
	long nodeCount() const { return (long)pos.size(); }
	long elementCount() const { return (long)triangles.size() / 3; }
	long jointCount() const { return (long)joints.size() / 4; }
	// Whether FDemMeshContact steps the body's elements against each other: the pieces of a group
	// body, or those a fracturable body's broken joints make.
	bool hasSelfContact() const { return jointCount() > 0 || !elementPiece.empty(); }
	// Which elements take part in contact (arrays/ElementPairs.hpp's takesPart): null for every one.
	const std::vector<int>* contactFlags() const { return elementContact.empty() ? nullptr : &elementContact; }
	// Throws std::invalid_argument naming the first inconsistency (array sizes, node indices,
	// masses, an inverted or degenerate reference triangle).
	void validate() const;
	void validateJoints() const;
	void validatePieces() const;
	void validateContactFlags() const;
	void validateLoads() const;
	// The nodal loads FDemMeshStep adds to the forces, null when there are none.
	const std::vector<Vector2r>* loads() const { return load.empty() ? nullptr : &load; }
	// After 'joints' was assigned (previous: the joints before): each joint keeps the history of
	// the joint before with the same four nodes; the others start intact.
	void carryJointHistory(const std::vector<int>& previous);
	// Derived data (element references, node corners, the joints' topology and open vertices),
	// rebuilt when the arrays they come from change.
	const std::vector<fdem::CstReference<Real>>& references();
	// Node i's element corners, or null where every node is the corner of one element (a fracturable
	// mesh's: the element pass writes its forces to the nodes, arrays/MeshPasses.hpp meshStep).
	const fdem::arrays::NodeCorners*              sharedCorners();
	const fdem::arrays::JointTopology&            jointTopology();
	std::vector<char>&                            openVertices(); // FDemMeshJoints opens a vertex when a joint at it breaks
	// Any array assigned (from Python or a load): the derived data and the engine's checks start again.
	void                                          postLoad(FDemMesh&) { arraysChanged(); }
	void                                          arraysChanged()
	{
		derivedValid = false;
		++revision;
	}
	// Python: the named array as bytes of doubles (or int32), row-major; the setter copies a buffer of the same size in.
	boost::python::object getArray(const std::string& name) const;
	void                  setArray(const std::string& name, boost::python::object buffer);
	// fdem.mpi: a mirror's node positions and velocities from its owner's (not an assignment: the
	// derived data, Verlet lists and checks stay), and the contact forces the workers evaluated on a
	// master's body added to its last step's forces.
	boost::python::object nodeStates() const;
	void                  setNodeStates(boost::python::object buffer);
	void                  addForces(boost::python::object buffer);

	// Not saved: the last step's total nodal forces (gravity excluded) and the per-element outputs.
	std::vector<Vector2r>                     force;
	fdem::arrays::ElementOutputs<Real>        elementOut;
	std::vector<Vector2r>                     wholeStepVelocity; // scratch of the ledger
	std::vector<Vector2r>                     interactionForce;  // added by FDemMeshJoints and FDemMeshContact, taken (and zeroed) by FDemMeshStep
	fdem::arrays::JointOutputs<Real>          jointOut;
	bool                                      contactNear = false; // FDemMeshContact: element pairs of it within the margin this step (substeps > 1)
	long                                      contactRulesRevision = 0; // counts the breakages that changed which element pairs may touch
	// The elements' critical step (FDemMeshStep's), kept for the arrays' revision and the material
	// values it was computed for: every engine list, time-step bound and first step asks for it.
	struct CriticalStep {
		long                revision = -1;
		std::array<Real, 5> material {};
		Real                dt = 0;
	};
	CriticalStep criticalStep;

	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMesh, Shape,
		"A deformable FDEM body (the constant-strain triangles of Cai et al. 2023, Eq. 8, on lumped-mass nodes) held as "
		"arrays in one YADE body: nodes (position, velocity, mass, prescribed DOFs, reference position) and elements (three "
		"node indices each, counter-clockwise). :yref:`FDemMeshStep` evaluates the elements and integrates the nodes in "
		"passes over these arrays; the body itself is massless with every DOF blocked (NewtonIntegrator, whose mask from fdem.engines includes it so that the collider sees it at rest, moves nothing). "
		"A prescribed DOF keeps its velocity (a fixed node: velocity 0). Optional permanent nodal loads (:yref:`load<FDemMesh.load>`, "
		"fdem.arrays.ArrayBody.set_loads) are added to the nodes' forces every step. From Python use fdem.add_body(..., core='arrays'), "
		"whose fdem.arrays.ArrayBody reads and writes the arrays as numpy arrays (getArray/setArray copy them).",
		((vector<Vector2r>, pos, , Attr::triggerPostLoad, "Current node positions [m]."))
		((vector<Vector2r>, vel, , Attr::triggerPostLoad, "Node velocities [m/s] (of t - dt/2 between steps, YADE's leapfrog)."))
		((vector<Vector2r>, refPos, , Attr::triggerPostLoad, "Reference (undeformed) node positions [m]."))
		((vector<Real>, mass, , Attr::triggerPostLoad, "Lumped node masses [kg/m], > 0."))
		((vector<int>, prescribed, , Attr::triggerPostLoad, "Per node: bit 0 x, bit 1 y held at its velocity (the integrator keeps it)."))
		((vector<Vector2r>, load, , , "Permanent nodal loads [N/m], one per node (empty, the default: none): :yref:`FDemMeshStep` adds node i's to its force every step, before the leapfrog, until it is changed (the array core's O.forces.setPermF). On a prescribed DOF it moves nothing: it is part of the reaction (and of the boundary work, with which its own work cancels). The ledger books its work in boundary_work (the trapezoid of F.v at whole steps, doc/notes/ledger.md). Finite, checked by validate; saved with the scene; set through setArray('load') (ArrayBody.set_loads), which does not count as an assignment of the arrays (revision unchanged)."))
		((vector<int>, triangles, , Attr::triggerPostLoad, "Three node indices per element, counter-clockwise in the reference configuration."))
		((int, discreteBody, -1, , "Index of the discrete body (fdem.scene: the collider mask bits that keep a body's own elements apart)."))
		((vector<int>, elementPiece, , Attr::triggerPostLoad, "A group body (fdem.add_group): per element the piece it belongs to (>= 0); elements of different pieces contact each other (FDemMeshContact), those of one piece never do, and no node belongs to two pieces. Empty: one piece."))
		((vector<int>, elementContact, , Attr::triggerPostLoad, "Per element, 1 when it takes part in contact, 0 when it takes no part in :yref:`FDemMeshContact`'s broad phase (no candidate pair, no cost: fdem.add_body(..., contact_elements='boundary') clears it on the elements with no node on the mesh boundary, exact while no other body reaches past that layer); empty (default): every element takes part. Only on a body without self contact (no joints, no pieces: a crack or a piece makes interior elements boundary ones)."))
		((vector<int>, elementVertex, , Attr::triggerPostLoad, "Fracturable body: per element corner, the vertex of the original mesh it is a copy of (3 per element; empty otherwise)."))
		((vector<int>, joints, , Attr::triggerPostLoad, "Four node indices per cohesive joint: element A's edge 0 -> 1 counter-clockwise, then B's facing nodes 2, 3 ."))
		((vector<int>, jointElements, , Attr::triggerPostLoad, "Elements A and B of each joint (2 per joint)."))
		((vector<Real>, jointLength, , Attr::triggerPostLoad, "Reference length h0 of each joint [m]."))
		((vector<fdem::JointElementState<Real>>, jointStates, , Attr::hidden, "Per joint, the history of its three Simpson points and whether it broke (kernels/Joint.hpp); numpy views through getArray."))
		((vector<fdem::JointElementWorks<Real>>, jointWorks, , Attr::hidden, "Per joint, the works of its points and what the ledger books (kernels/Joint.hpp, JointElementWorks), advanced by the steps with :yref:`Omega.trackEnergy` on: empty in a scene that never tracked energy (the first step with it starts them from the history); numpy views through getArray."))
		((bool, jointWorksCurrent, false, Attr::hidden, "Whether :yref:`jointWorks<FDemMesh.jointWorks>` holds the tractions of the last step (its joint pass kept the ledger); otherwise the next pass with the ledger restarts them from the history, the works so far kept."))
		((bool, vertexRule, true, Attr::triggerPostLoad, "The vertex rule of a fracturable body's self contact: a pair of elements that share only one vertex of the original mesh takes no contact while every joint at that vertex is intact (doc/notes/fracture.md section 6). False: such pairs are contact candidates from the start, as any pair that shares no joint (what the rule leaves out, scripts/bench/joints.py)."))
		((vector<int>, crackJoints, , Attr::readonly, "The joints that broke, in the order they broke (each once): the cracks, a record each (few joints break, so a record per crack rather than a field per joint; getArray('jointBrokenAt'), 'jointModes' give them per joint)."))
		((vector<int>, crackIterations, , Attr::readonly, "Per crack, the iteration its joint broke at."))
		((vector<Real>, crackModes, , Attr::readonly, "Per crack, the sums over its joint's points of the mode I and II damage components at breakage (2 per crack)."))
		((shared_ptr<FDemJointMat>, jointLaw, , , "The cohesive law of the joints (none without joints); its friction and slider stiffness are the body material's contact friction and shear penalty."))
		((shared_ptr<FDemMeshPair>, selfContact, , Attr::readonly, "Contact table of the body's elements with each other (a group body: its pieces meet; a fracturable body: pieces that broke apart meet, its joints' rule deciding; kept by FDemMeshContact)."))
		((vector<int>, depthFreeEdges, , , "Depth data (:yref:`FDemMeshContact.potential` = 'depth', set by ``fdem.engines``; empty otherwise): per element, bit k set when its edge k (node k -> k + 1) is on the free boundary of its body (a piece of a group: of the piece)."))
		((vector<int>, depthNeighbours, , , "Depth data, 2 per node: the node the free boundary arrives from and the one it leaves to (the body on its left); -1 for a node not on the boundary."))
		((vector<int>, depthKinds, , , "Depth data, per node: 0 not on the boundary, 1 line, 2 reflex, 3 convex corner (kernels/DepthField.hpp, DepthVertex), from the reference turn of the boundary."))
		((vector<Real>, depthNodalDepths, , , "Depth data, per node: the reference depth [m] (distance to the nearest free edge of its body's reference mesh)."))
		((bool, fastClock, false, Attr::readonly, "FDemMeshStep.substeps > 1: whether the body stepped on the fast clock (dt/substeps) in the last step, having element pairs within the Verlet margin of another body's; saved, as the next step's trailing half kick follows it."))
		((long, revision, 0, Attr::readonly, "Counts the assignments of the arrays (the engine's checks and derived data follow it).")),
		/* ctor */ createIndex();,
		/* py */
		.def("getArray", &FDemMesh::getArray, (boost::python::arg("name")), "The named array as bytes: 'pos', 'vel', 'refPos', 'force', 'load' (doubles, 2 per node), "
		     "'mass' (1 per node), 'prescribed' (int32 per node), 'triangles' (int32, 3 per element), 'stress' (sxx, syy, sxy per element), "
		     "'strainEnergy', 'jacobian' (1 per element); joints: 'joints' (int32, 4 per joint), 'jointElements' (int32, 2), "
		     "'elementPiece' (int32 per element, a group body's), 'elementContact' (int32 per element, or empty), 'elementVertex' (int32, 3 per element), 'jointLength', 'jointBroken' (int32), 'jointBrokenAt' (int32, the iteration it broke at, -1 intact), 'jointModes' (2 per joint, 0 intact), 'jointReleased' (recoverable energy at breakage), "
		     "'jointLedgerWork' (the work the nodes did on each joint so far, what the ledger books; this, 'jointReleased' and 'jointWork' count the steps with :yref:`Omega.trackEnergy` on, zeros without), 'vertexOpen' (int32 per vertex of the original mesh: 1 where a joint at it has broken), "
		     "'jointStored', 'jointDissipated' (1 per joint, of the last step), and per point (3 per joint) 'jointDamage' (D_max), "
		     "'jointOpening', 'jointSlip', 'jointNormalStress', 'jointShearStress' (the law at the last separation, 0 on a broken joint), 'jointWork', 'jointFailed' (int32). Per-element and per-joint outputs and 'force' are those of "
		     "the last step (zeros before it).")
		.def("setArray", &FDemMesh::setArray, (boost::python::arg("name"), boost::python::arg("buffer")), "Replace 'pos', 'vel', 'refPos' (doubles, 2 per node), "
		     "'mass', 'jointLength' (doubles) or 'prescribed', 'triangles', 'elementPiece', 'elementContact', 'elementVertex', 'jointElements', 'joints' (int32; a joint given by 'joints' keeps the history, broken or damaged, of the joint before it with the same four nodes, and a new one starts intact) by the contents of a buffer (a C-contiguous numpy array of float64 or int32); "
		     "ValueError on another name, item type or a size that is not a whole number of records. The arrays are checked together "
		     "(validate) before the next step. 'load' (doubles, 2 per node, or empty for none) is checked at once (its size and values) "
		     "and is not an assignment of the arrays (revision unchanged).")
		.def("validate", &FDemMesh::validate, "Raise ValueError naming the first inconsistency of the arrays.")
		.def("nodeStates", &FDemMesh::nodeStates, "The node positions then velocities as bytes of doubles (4 per node: what a mirror of the body on another MPI rank needs every step, fdem.mpi).")
		.def("setNodeStates", &FDemMesh::setNodeStates, (boost::python::arg("buffer")), "Replace the node positions and velocities by a buffer of "
		     "float64 laid out as nodeStates (4 per node), without counting as an assignment of the arrays (revision unchanged: the "
		     "element references, Verlet lists and checks stay). ValueError on another item type or size.")
		.def("addForces", &FDemMesh::addForces, (boost::python::arg("buffer")), "Add a buffer of float64 (2 per node) to the last step's "
		     "nodal forces 'force' (fdem.mpi: the contact forces the workers evaluated on a master's body). ValueError on another item type or size.")
		.add_property("nodeCount", &FDemMesh::nodeCount)
		.add_property("elementCount", &FDemMesh::elementCount)
		.add_property("jointCount", &FDemMesh::jointCount)
		.add_property("hasSelfContact", &FDemMesh::hasSelfContact)
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMesh, Shape);

private:
	bool                                  derivedValid = false;
	std::vector<fdem::CstReference<Real>> refs;
	fdem::arrays::NodeCorners             nodeCornerIndex; // empty where ownNodes
	bool                                  ownNodes = false;
	fdem::arrays::JointTopology           topology;
	std::vector<char>                     openVertex;
	void                                  rebuildDerived();
};
REGISTER_SERIALIZABLE(FDemMesh);

class Bo1_FDemMesh_Aabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>&, shared_ptr<Bound>&, const Se3r&, const Body*) override;
	FUNCTOR1D(FDemMesh);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Bo1_FDemMesh_Aabb, BoundFunctor,
		"Bounds an :yref:`FDemMesh` by the box of its current nodes (thickness 0 in z) enlarged by :yref:`margin<Bo1_FDemMesh_Aabb.margin>`: "
		"the body itself never moves, so the dispatcher's sweep, which follows the body's displacement, is 0 after the first step, "
		"and :yref:`FDemMeshStep` asks the collider to run when a node leaves the box.",
		((Real, margin, 0, , "Added on every side of the nodes' box [m] (fdem.engines: the collider's verletDist), so that the collider pairs two mesh bodies before their elements meet and runs only when a node has moved that far."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_FDemMesh_Aabb);

} // namespace yade
