// Cohesive joint of a fracturable FDEM body: the material of the joint law and the 4-node joint
// element as a YADE shape (a massless, unbounded body per joint), over kernels/Joint.hpp. The
// joint's whole history lives in the shape's attributes, so O.save/O.load continues bit for bit.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Body.hpp>
#include <core/Material.hpp>
#include <core/Shape.hpp>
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

class FDemJoint : public Shape {
public:
	virtual ~FDemJoint();
	bool                            hasNodes() const { return nodes.size() == 4 && nodes[0] && nodes[1] && nodes[2] && nodes[3]; }
	fdem::Quad2<Real>               currentNodes() const;
	fdem::JointElementState<Real>   kernelState() const;
	void                            setKernelState(const fdem::JointElementState<Real>& st);
	// Throws std::invalid_argument naming the problem (nodes, triangles, length, state sizes).
	void                            validate() const;
	boost::python::tuple            pyNodeIds() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemJoint, Shape,
		"4-node cohesive joint between two :yref:`FDemTriangle` elements of one fracturable body, advanced by "
		":yref:`FDemJoints`. Nodes 0 -> 1 are an edge of triangle A in its counter-clockwise order, nodes 3 and 2 the "
		"facing nodes of triangle B (3 faces 0, 2 faces 1); opening o > 0 apart, slip s along 0 -> 1, sampled at the three "
		"Simpson points (end 0-3, middle, end 1-2). The per-point history (kernels/JointLaw.hpp, JointPointState) is kept "
		"in the per-point attributes (lists of 3). Its body is massless, unbounded and has every DOF blocked.",
		((vector<shared_ptr<Body>>, nodes, , , "The four node bodies (A's edge 0 -> 1, then B's facing nodes 2, 3)."))
		((vector<int>, triangles, vector<int>({-1, -1}), , "Body ids of triangles A and B."))
		((Real, length, 0, , "Reference length h0 [m] (the edge length at construction); tractions and energies are per unit h0."))
		((vector<Real>, maxDamage, vector<Real>(3, 0.), Attr::readonly, "Largest damage D reached at each point (irreversible)."))
		((vector<Real>, normalSecant, vector<Real>(3, 0.), Attr::readonly, "Secant k_n = sigma/o of the last envelope state at each point [Pa/m]."))
		((vector<Real>, shearSecant, vector<Real>(3, 0.), Attr::readonly, "Secant k_s = tau/s of the last envelope state at each point [Pa/m]."))
		((vector<int>, failed, vector<int>(3, 0), Attr::readonly, "1 where the point has failed (D_max >= 1)."))
		((vector<int>, branch, vector<int>(3, 0), Attr::readonly, "Branch of the law at each point: 0 intact, 1 loading, 2 elastic (inside the damaged domain), 3 failed."))
		((vector<Real>, opening, vector<Real>(3, 0.), Attr::readonly, "Opening o at each point at the last step [m] (> 0 apart)."))
		((vector<Real>, slip, vector<Real>(3, 0.), Attr::readonly, "Slip s at each point at the last step [m]."))
		((vector<Real>, normalStress, vector<Real>(3, 0.), Attr::readonly, "Normal traction sigma at each point at the last step [Pa] (tension > 0)."))
		((vector<Real>, shearStress, vector<Real>(3, 0.), Attr::readonly, "Shear traction tau at each point at the last step [Pa]."))
		((vector<Real>, work, vector<Real>(3, 0.), Attr::readonly, "Work of the tractions at each point so far [J/m^2]."))
		((vector<Real>, frictionSlip, vector<Real>(3, 0.), Attr::readonly, "Slip s_f of the frictional slider at each point [m]."))
		((vector<Real>, frictionStress, vector<Real>(3, 0.), Attr::readonly, "Traction tau_f of the slider at each point [Pa] (part of shearStress)."))
		((vector<Real>, frictionWork, vector<Real>(3, 0.), Attr::readonly, "Energy the slider has dissipated at each point [J/m^2] (part of work)."))
		((bool, broken, false, Attr::readonly, "Broken for good (2 of 3 points failed): no force, the pair is handed over to contact."))
		((Real, released, 0, Attr::readonly, "Recoverable energy the joint held when it broke [J/m], part of its dissipation."))
		((long, brokenAt, -1, Attr::readonly, "Iteration at which the joint broke (-1: intact)."))
		((Real, modeI, 0, Attr::readonly, "Sum over the points of the mode I damage component D_I at breakage."))
		((Real, modeII, 0, Attr::readonly, "Sum over the points of the mode II damage component D_II at breakage."))
		((Real, storedEnergy, 0, Attr::readonly, "Recoverable energy sum w_k psi_k at the last step [J/m]."))
		((Real, dissipated, 0, Attr::readonly, "Energy dissipated so far, work - storedEnergy [J/m] (the whole work once broken)."))
		((Real, ledgerWork, 0, Attr::readonly, "Work of the tractions as the leapfrog's nodes received it [J/m]: per step the trapezoid of the "
		                                      "points' tractions over their separation increments, half of the last ones in the step it broke "
		                                      "(doc/notes/ledger.md section 5). The energy ledger books ledgerWork - storedEnergy as fracture "
		                                      "work; it differs from the law's own integral (work, dissipated) where a step does not resolve the law.")),
		/* ctor */ createIndex();,
		/* py */ .def("nodeIds", &FDemJoint::pyNodeIds, "Ids of the four node bodies.")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemJoint, Shape);
};
REGISTER_SERIALIZABLE(FDemJoint);

} // namespace yade
