// Contact between FDEM bodies held as arrays (FDemMesh): for each pair of mesh bodies the collider
// pairs, the element pairs of a Verlet list (arrays/ElementPairs.hpp), the overlap geometry and
// the energy-conserving force of the kernels (per element pair, or per pair of bodies:
// arrays/BodyLevel.hpp), with each element pair's Coulomb shear history.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemBodySlots.hpp"
#include "FDemMat.hpp"
#include "FDemMesh.hpp"
#include "arrays/BodyLevel.hpp"

namespace yade {

class Interaction;

class FDemMeshContact : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(FDemMeshContact, GlobalEngine,
		"Energy-conserving contact (Cai et al. 2023, Eqs. 13-31; the paper's per-pair potential P_n S^2/(2 S_d)), or Munjiza's "
		"(:yref:`law<FDemMeshContact.law>`), between the "
		"elements of every two :yref:`FDemMesh` bodies the collider pairs, and between the elements of one fracturable mesh that "
		"its joints leave to contact (:yref:`FDemMeshJoints`: pairs whose joint broke, pairs meeting at a vertex where a joint broke). Per pair of bodies, a Verlet list of element "
		"pairs whose boxes, enlarged by :yref:`margin<FDemMeshContact.margin>`, overlap (rebuilt when a node of either "
		"body has moved more than half the margin, or a joint broke), then for each the separating-line test, the overlap geometry and the "
		"force of kernels/EnergyContact.hpp with its shear history (Munjiza: the overlap test and the forces of kernels/Munjiza.hpp "
		"with the six edge slides), the candidates evaluated in parallel a block at a time and applied in their order (the result does not depend on the number of threads). Forces go to the meshes' nodes (added by "
		":yref:`FDemMeshStep`); place it after the collider and before :yref:`FDemMeshStep`. Energy (with "
		":yref:`Omega.trackEnergy`): ``fdemContact`` (potential + shear spring) and ``fdemFriction`` (slip work; the springs of a table whose interaction the collider "
		"erases included). In a distributed run "
		"(fdem.mpi) a pair with another rank's mesh is evaluated on both ranks and its energies count on one (FDemRanks.hpp); "
		"a pair of two mirrors, and a mirror's inside, are left to their owners. With :yref:`FDemMeshStep.substeps` = k > 1 the pairs "
		"are evaluated every O.dt/k (their shear increments over O.dt/k), the bodies with element pairs within the margin stepping on that fast clock.",
		((std::string, law, "energy", , "The contact law: 'energy' (the energy-conserving contact) or 'munjiza' (Munjiza's potential contact with its edge-wise Coulomb friction, kernels/Munjiza.hpp)."))
		((bool, variational, true, , "Energy-conserving law: the normal force as the exact gradient of the potential on every node (else the paper's: at the contact point, spread by shape functions)."))
		((std::string, potential, "pair", , "Energy-conserving law: 'pair' (the paper's potential of each element pair), 'body' (one potential P_n S_ab^2/(2 S_d,ab) of the summed overlap of all element pairs of two bodies, S_d,ab = (A_a + A_b)/2, a body being a mesh body or a piece of a group; arrays/BodyLevel.hpp) or 'depth' (the overlap-integrated depth potential of each element pair with its normal chain, P = P_n/:yref:`depthLength<FDemMeshContact.depthLength>`, on the meshes' depth data FDemMesh.depth*; arrays/Depth.hpp, doc/notes/depth_potential.md); 'body' and 'depth': no fracturable meshes."))
		((Real, depthLength, 0, , "potential = 'depth': l_ref [m], > 0, P = P_n/l_ref (``fdem.engines`` sets it as the depth law's)."))
		((Real, margin, -1, , "Verlet margin of the element lists [m]; < 0: the collider's verletDist."))
		((bool, recordPairs, false, , "Keep, per element pair in contact, the last step's forces (both laws) and, for the energy-conserving law, its overlap area, gradient, contact point and sliding flag in the pair's :yref:`FDemMeshPair` (off: nothing is kept, at no cost)."))
		((long, containedPairs, 0, Attr::readonly, "Element pairs met so far with one triangle wholly inside the other (no force direction: no force)."))
		((vector<int>, lastContained, , Attr::readonly, "The first such pair of the last step that had one: (body id, element) of the contactor, then of the target ([] before any)."))
		((long, contactPairs, 0, Attr::readonly, "Element pairs in contact at the last step."))
		((vector<int>, heldPairs, , Attr::readonly, "The body pairs (id1, id2, 2 per pair) whose contact tables held shear springs at the last step (with Omega.trackEnergy)."))
		((vector<Real>, heldSpringEnergy, , Attr::readonly, "The energy of those springs [J/m]: booked as friction work when the collider erases the pair's interaction, whose table goes with it."))
		((Real, pendingSlipWork, 0, Attr::readonly, "FDemMeshStep.substeps > 1: the slip work of the fast steps after the last whole step [J/m], booked as friction work at the next one (the ledger is of whole steps)."))
	);
	// clang-format on
	DECLARE_LOGGER;

	void postLoad(FDemMeshContact&) { cachedBodies.forget(); }
	// FDemMeshStep.substeps > 1: this step's pairs once more over a fast kick of h, at the current
	// positions (forces into interactionForce, shear histories and slip work; the contact energy
	// stays the whole step's).
	void substepPass(Real h);

	// What one candidate element pair gives: evaluated in parallel, a block of candidates at a time,
	// then applied to the forces, the table and the sums in candidate order (so the result does not
	// depend on the number of threads).
	struct PairResult {
		long                last    = -1; // its entry in the last step's table (-1: none)
		size_t              releaseTo = 0; // the last table's entries before this index end before this pair
		bool                contact = false, contained = false, sliding = false;
		fdem::Tri2<Real>    con, tar;             // forces on the contactor's and the target's nodes
		std::array<Real, 6> history;              // the pair's new friction history (1 or 6 values)
		Real                energy = 0, slipWork = 0;
		Vector2r            normalOn2, shearOn2;  // recordPairs: the forces on body 2's element
		Real                area = 0;             // recordPairs, energy law: the overlap's S, grad S, point
		Vector2r            grad, point;
	};
	std::vector<PairResult> pairResults; // the block's results (not saved)
	// What the body-level and depth potentials keep during a pass (not saved): the body pairs' sums,
	// and per candidate of the block the depth potential's d phi/dn of the contactor's and the
	// target's element (kernels/DepthContact.hpp), applied with the pair's forces.
	using DepthNormals = std::array<std::array<std::array<Vector2r, 2>, 3>, 2>;
	struct PotentialScratch {
		fdem::arrays::BodyPairSums<Real> bodyLevel;
		std::vector<DepthNormals>        depthNormals;
	};
	PotentialScratch potentialScratch;

private:
	struct SteppedTable {
		std::pair<int, int> bodies; // ids, lower first
		Real                springs; // the energy its shear springs hold after the step
		bool                fresh;   // its interaction is new this step
	};
	std::vector<SteppedTable> stepped; // this step's body pairs
	Real                      releaseErasedTables();
	int                contactEnergyIndex = -1, frictionWorkIndex = -1;
	FDemBodySlots      cachedBodies;
	std::vector<Body*> meshBodies; // the scene's FDemMesh bodies (none: the engine has nothing to do)
	std::vector<Interaction*> meshPairs; // this step's interactions of two mesh bodies, in id order
	struct PairToStep {
		FDemMesh *      con, *tar;
		const FDemMat * matCon, *matTar;
		FDemMeshPair*   pair;
	};
	std::vector<PairToStep> substepPairs; // this step's pairs, in their order, for the fast kicks (substeps > 1)
};
REGISTER_SERIALIZABLE(FDemMeshContact);

} // namespace yade
