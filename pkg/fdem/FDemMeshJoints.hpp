// The cohesive joints of fracturable FDEM bodies held as arrays (FDemMesh): forces, breakage, the
// hand-over of broken pairs to contact, the joints' part of the ledger and their time-step bound,
// (arrays/JointPasses.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemBodySlots.hpp"
#include "FDemMat.hpp"
#include "FDemMesh.hpp"

namespace yade {

class FDemMeshJoints : public GlobalEngine {
public:
	void action() override;
	// Critical step of the meshes' joints over the moving nodes, and combined with the elements'
	// (FDemMeshStep); fills the two attributes and returns the combined one.
	Real updateCriticalDt();
	void postLoad(FDemMeshJoints&) { cachedBodies.forget(); }
	// FDemMeshStep.substeps > 1: the joints of the bodies on the fast clock again, at their positions
	// of a fast step (forces into interactionForce, history, works, breakage and hand-over); the
	// energies of the ledger stay the whole step's (their works are booked at the next one).
	void substepPass();

private:
	struct Mesh {
		Body*                   body;
		FDemMesh*               shape;
		const FDemMat*          mat;
		fdem::JointParams<Real> params; // the joint law's, with the body's contact friction and shear penalty
		long                    checkedRevision = -1;
	};
	std::vector<Mesh> meshes;
	FDemBodySlots     cachedBodies;
	std::string       contactLaw; // FDemMeshContact.law of O.engines' contact engine, which broken pairs are handed to ('' without one)
	int               jointEnergyIndex = -1, fractureIndex = -1, handoverIndex = -1;

	void rebuildCache();
	void refresh(Mesh& m);
	void requireStableTimeStep();
	struct PassTotals {
		Real stored = 0, dissipated = 0, friction = 0, booked = 0;
	};
	PassTotals stepJoints(bool fastOnly); // the joints of every owned mesh (fastOnly: of those on the fast clock)
	void breakJoints(Mesh& m, const std::vector<int>& broken);
	Real contactPotential(Mesh& m, int a, int b) const; // a < b: the contact's potential of the pair at the current nodes

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMeshJoints, GlobalEngine,
		"Advances every intact cohesive joint of every :yref:`FDemMesh` (the arrays of :yref:`FDemMesh.joints`) one step: the law at the three Simpson points (kernels/Joint.hpp), the four nodal "
		"forces gathered per node in joint order (the same for any number of threads), breakage at 2 of 3 failed points. "
		"Place it after the collider and before :yref:`FDemMeshContact` (fdem.engines does): a pair whose joint breaks in a "
		"step is taken by contact in the same step. A broken joint releases its pair of elements to contact, and the first "
		"broken joint at a vertex of the original mesh releases the pairs that share only that vertex; the contact potential "
		"these pairs start with joins ``fdemHandover``. Energy (with :yref:`Omega.trackEnergy`): ``fdemJoint``, "
		"``fdemFracture``, ``fdemHandover``. Time step: the joints' bound over the meshes' free nodes (a joint's stiffness against its nodes' masses), "
		"combined with the elements' (:yref:`FDemMeshStep.criticalDt`) by 1/dt^2 = 1/dt_e^2 + 1/dt_j^2; the run stops with an "
		"error when O.dt exceeds it.",
		((bool, checkTimeStep, true, , "Stop with an error when O.dt exceeds :yref:`combinedCriticalDt<FDemMeshJoints.combinedCriticalDt>`."))
		((Real, jointEnergy, 0, Attr::readonly, "Recoverable energy of the intact joints at the last step [J/m]; 0 without :yref:`Omega.trackEnergy`, under which the joints' works and energies are not computed (their forces and history are the same bit for bit)."))
		((Real, fractureDissipation, 0, Attr::readonly, "Cumulative dissipation of all joints [J/m] (broken ones: their whole work); 0 while :yref:`Omega.trackEnergy` is off, and the joints' works count only the steps taken with it on."))
		((Real, frictionDissipation, 0, Attr::readonly, "The part of fractureDissipation that the joints' sliders dissipated by friction [J/m] (0 while :yref:`Omega.trackEnergy` is off)."))
		((Real, handoverEnergy, 0, Attr::readonly, "Cumulative contact potential of pairs at the step their joint (or vertex) opened [J/m]."))
		((long, brokenJoints, 0, Attr::readonly, "Number of broken joints."))
		((Real, criticalDt, 0, Attr::readonly, "Critical step of the joints alone over the nodes the integrator moves [s] (+inf without joints)."))
		((Real, combinedCriticalDt, 0, Attr::readonly, "Critical step of joints and elements together [s], the one checked.")),
		/* ctor */,
		/* py */ .def("updateCriticalDt", &FDemMeshJoints::updateCriticalDt, "Recompute and return :yref:`combinedCriticalDt<FDemMeshJoints.combinedCriticalDt>`.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemMeshJoints);

} // namespace yade
