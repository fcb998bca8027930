// A deformable FDEM body as one YADE body: its nodes and constant-strain triangles held as arrays
// (structure of arrays) in the Shape, stepped by FDemMeshStep (arrays/MeshPasses.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Dispatching.hpp>
#include <core/Shape.hpp>
#include "arrays/MeshPasses.hpp"
#include <boost/python.hpp>

namespace yade {

class FDemMesh : public Shape {
public:
	virtual ~FDemMesh();
	long nodeCount() const { return (long)pos.size(); }
	long elementCount() const { return (long)triangles.size() / 3; }
	// Throws std::invalid_argument naming the first inconsistency (array sizes, node indices,
	// masses, an inverted or degenerate reference triangle).
	void validate() const;
	// Derived data (element references, node corners), rebuilt when the arrays they come from change.
	const std::vector<fdem::CstReference<Real>>& references();
	const fdem::arrays::NodeCorners&              corners();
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

	// Not saved: the last step's total nodal forces (gravity excluded) and the per-element outputs.
	std::vector<Vector2r>                     force;
	fdem::arrays::ElementOutputs<Real>        elementOut;
	std::vector<Vector2r>                     wholeStepVelocity; // scratch of the ledger
	std::vector<Vector2r>                     contactForce;      // added by FDemMeshContact, taken (and zeroed) by FDemMeshStep

	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMesh, Shape,
		"A deformable FDEM body (the constant-strain triangles of Cai et al. 2023, Eq. 8, on lumped-mass nodes) held as "
		"arrays in one YADE body: nodes (position, velocity, mass, prescribed DOFs, reference position) and elements (three "
		"node indices each, counter-clockwise). :yref:`FDemMeshStep` evaluates the elements and integrates the nodes in "
		"passes over these arrays; the body itself is massless with every DOF blocked (NewtonIntegrator skips it by mask). "
		"A prescribed DOF keeps its velocity (a fixed node: velocity 0). From Python use fdem.add_body(..., core='arrays'), "
		"whose fdem.arrays.ArrayBody reads and writes the arrays as numpy arrays (getArray/setArray copy them).",
		((vector<Vector2r>, pos, , Attr::triggerPostLoad, "Current node positions [m]."))
		((vector<Vector2r>, vel, , Attr::triggerPostLoad, "Node velocities [m/s] (of t - dt/2 between steps, YADE's leapfrog)."))
		((vector<Vector2r>, refPos, , Attr::triggerPostLoad, "Reference (undeformed) node positions [m]."))
		((vector<Real>, mass, , Attr::triggerPostLoad, "Lumped node masses [kg/m], > 0."))
		((vector<int>, prescribed, , Attr::triggerPostLoad, "Per node: bit 0 x, bit 1 y held at its velocity (the integrator keeps it)."))
		((vector<int>, triangles, , Attr::triggerPostLoad, "Three node indices per element, counter-clockwise in the reference configuration."))
		((int, discreteBody, -1, , "Index of the discrete body (as FDemTriangle.discreteBody)."))
		((long, revision, 0, Attr::readonly, "Counts the assignments of the arrays (the engine's checks and derived data follow it).")),
		/* ctor */ createIndex();,
		/* py */
		.def("getArray", &FDemMesh::getArray, (boost::python::arg("name")), "The named array as bytes: 'pos', 'vel', 'refPos', 'force' (doubles, 2 per node), "
		     "'mass' (1 per node), 'prescribed' (int32 per node), 'triangles' (int32, 3 per element), 'stress' (sxx, syy, sxy per element), "
		     "'strainEnergy', 'jacobian' (1 per element). Per-element outputs and 'force' are those of the last step (zeros before it).")
		.def("setArray", &FDemMesh::setArray, (boost::python::arg("name"), boost::python::arg("buffer")), "Replace 'pos', 'vel', 'refPos' (doubles, 2 per node), "
		     "'mass' (doubles) or 'prescribed', 'triangles' (int32) by the contents of a buffer (a C-contiguous numpy array of float64 or int32); "
		     "ValueError on another name, item type or a size that is not a whole number of records. The arrays are checked together "
		     "(validate) before the next step.")
		.def("validate", &FDemMesh::validate, "Raise ValueError naming the first inconsistency of the arrays.")
		.add_property("nodeCount", &FDemMesh::nodeCount)
		.add_property("elementCount", &FDemMesh::elementCount)
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMesh, Shape);

private:
	bool                                  derivedValid = false;
	std::vector<fdem::CstReference<Real>> refs;
	fdem::arrays::NodeCorners             nodeCornerIndex;
	void                                  rebuildDerived();
};
REGISTER_SERIALIZABLE(FDemMesh);

class Bo1_FDemMesh_Aabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>&, shared_ptr<Bound>&, const Se3r&, const Body*) override;
	FUNCTOR1D(FDemMesh);
	// clang-format off
	YADE_CLASS_BASE_DOC(Bo1_FDemMesh_Aabb, BoundFunctor,
		"Bounds an :yref:`FDemMesh` by the box of its current nodes (thickness 0 in z); the dispatcher enlarges it by the sweep distance.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_FDemMesh_Aabb);

} // namespace yade
