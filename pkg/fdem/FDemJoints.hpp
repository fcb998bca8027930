// The engine of the cohesive joints of fracturable FDEM bodies: forces, breakage, the hand-over of
// broken pairs to contact, the joints' part of the energy ledger and their time-step bound.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include <set>
#include "FDemJoint.hpp"
#include "FDemMat.hpp"
#include "FDemTriangle.hpp"

namespace yade {

class FDemJoints : public GlobalEngine {
public:
	void action() override;
	// Critical step of the joints alone over the nodes the integrator moves, and combined with the
	// elements' (FDemElasticity.criticalDt); fills the two attributes and returns the combined one.
	Real updateCriticalDt();
	void postLoad(FDemJoints&) { cachedBodyCount = 0; }

private:
	struct Entry {
		FDemJoint*          joint;
		const FDemJointMat* mat;
		fdem::JointParams<Real> params; // mat's with the triangles' contact friction and P_s, validated when the cache is built
		Body*               a; // the triangles' bodies, id a < id b (the collider's interaction order)
		Body*               b;
	};
	enum class ContactLaw { None, EnergyPerPair, EnergyBodyLevel, Munjiza };
	std::vector<Entry> joints;
	std::vector<char>  justBroken; // per joint, set in the parallel loop, handled serially after it
	size_t             cachedBodyCount = 0;
	ContactLaw         contactLaw      = ContactLaw::None;
	int jointEnergyIndex = -1, fractureIndex = -1, handoverIndex = -1; // slots in Scene::energy

	void       rebuildCache();
	ContactLaw findContactLaw() const;
	Real       elementsCriticalDt() const;
	Real       jointsCriticalDt(bool movingOnly) const;
	void       requireStableTimeStep();
	void       breakJoint(Entry& e);
	Real       contactPotentialAtOnset(Body* a, Body* b) const; // id a < id b
	void       releaseVertexPairs(const Entry& e, std::set<std::pair<int, int>>& seen);

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemJoints, GlobalEngine,
		"Advances every intact :yref:`FDemJoint` of the scene one step (kernels/Joint.hpp, jointElementAdvance: the law at the "
		"three Simpson points, irreversible secant damage, the work of the tractions integrated along the step) and adds its "
		"four nodal forces; runs in parallel over joints. Place it after the collider and before the :yref:`InteractionLoop` "
		"(fdem.engines does): a joint that breaks in a step hands its pair to contact in the same step, so the contact's "
		"potential at the onset is evaluated at the same positions as the joint's last state.\n\n"
		"Breakage (2 of 3 points failed) removes the pair from both triangles' :yref:`joinedWith<FDemTriangle.joinedWith>`, so "
		"the contact functors take it from then on; the first broken joint at a vertex of the original mesh also releases the pairs "
		"of triangles that share only that vertex (:yref:`vertexNeighbours<FDemTriangle.vertexNeighbours>`), and their contact "
		"potential at the onset joins ``fdemHandover``. Energy (with :yref:`Omega.trackEnergy`), into :yref:`Scene.energy`: "
		"``fdemJoint`` the recoverable energy of the intact joints, ``fdemFracture`` the cumulative fracture dissipation "
		"(work of the tractions minus recoverable energy, the energy a joint held at breakage included), ``fdemHandover`` "
		"the cumulative contact potential that pairs broken while overlapping start with (energy the ledger gains at the "
		"hand-over; computed for the per-pair energy-conserving and Munjiza contacts, 0 for the body-level variant).\n\n"
		"Friction: each joint's slider takes the contact friction mu and tangential penalty P_s of its two triangles' "
		":yref:`FDemMat` (smaller of the two, as the contact law does), so a broken joint's interface carries the friction "
		"its slider carried.\n\n"
		"Time step: a joint's stiffness at a node is at most P_f + P_s (Gershgorin row sum over 2x2 blocks of the "
		"Simpson-weighted stiffness, P_f/h0 w_k in both directions plus the slider's P_s/h0 w_k along the joint where it "
		"can carry friction; P_f alone is exact for one joint's in-phase mode), so the joints' critical step is min over "
		"nodes of 2 sqrt(m_node / sum of those); combined with the elements' by 1/dt^2 = 1/dt_e^2 + 1/dt_j^2 (Weyl's bound on the largest "
		"eigenvalue of a sum). The run stops with an error when O.dt exceeds the combined step.",
		((bool, checkTimeStep, true, , "Stop with an error when O.dt exceeds :yref:`combinedCriticalDt<FDemJoints.combinedCriticalDt>`."))
		((Real, jointEnergy, 0, Attr::readonly, "Recoverable energy of the intact joints at the last step [J/m]."))
		((Real, fractureDissipation, 0, Attr::readonly, "Cumulative dissipation of all joints [J/m] (broken ones: their whole work)."))
		((Real, frictionDissipation, 0, Attr::readonly, "The part of fractureDissipation that the joints' sliders dissipated by friction [J/m]."))
		((Real, handoverEnergy, 0, Attr::readonly, "Cumulative contact potential of pairs at the step their joint broke [J/m]."))
		((long, brokenJoints, 0, Attr::readonly, "Number of broken joints."))
		((Real, criticalDt, 0, Attr::readonly, "Critical step of the joints alone over the nodes the integrator moves [s] (+inf without joints)."))
		((Real, combinedCriticalDt, 0, Attr::readonly, "Critical step of joints and elements together [s], the one checked.")),
		/* ctor */,
		/* py */ .def("updateCriticalDt", &FDemJoints::updateCriticalDt, "Recompute and return :yref:`combinedCriticalDt<FDemJoints.combinedCriticalDt>`.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemJoints);

} // namespace yade
