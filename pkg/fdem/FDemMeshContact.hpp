// Contact between FDEM bodies held as arrays (FDemMesh): for each pair of mesh bodies the collider
// pairs, the element pairs of a Verlet list (arrays/ElementPairs.hpp), the overlap geometry and
// the energy-conserving force of the kernels, with each element pair's Coulomb shear history.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include <core/IPhys.hpp>
#include "FDemMesh.hpp"
#include "arrays/ElementPairs.hpp"

namespace yade {

// The contact table of two mesh bodies, kept on the collider's interaction of the pair (so it is
// saved with the scene and goes when the bodies' bounds part): the element pairs in contact at the
// last step with their shear force, and (not saved) the Verlet list of candidates.
class FDemMeshPair : public IPhys {
public:
	virtual ~FDemMeshPair();
	fdem::arrays::VerletPairs<Real> candidates; // rebuilt after a load
	long                            revisionA = -1, revisionB = -1; // of the meshes the list was built for
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FDemMeshPair, IPhys,
		"The contact state of two :yref:`FDemMesh` bodies (interaction id1 < id2; body 1's elements are the contactors), kept by "
		":yref:`FDemMeshContact`: the element pairs that overlapped at the last step and their incremental Coulomb shear force.",
		((vector<int>, elements1, , Attr::readonly, "Element of body 1 of each pair in contact."))
		((vector<int>, elements2, , Attr::readonly, "Element of body 2 of each pair in contact."))
		((vector<Real>, shear, , Attr::readonly, "Tangential force Fs of each pair on its contactor, along the pair's tangent [N/m]."))
		((Vector2r, forceOn2, Vector2r::Zero(), Attr::readonly, "Total contact force of body 1 on body 2 at the last step [N/m]."))
		((long, candidatePairs, 0, Attr::readonly, "Element pairs in the current Verlet list."))
		((long, listBuilds, 0, Attr::readonly, "How many times the Verlet list was built.")),
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMeshPair, IPhys);
};
REGISTER_SERIALIZABLE(FDemMeshPair);

class FDemMeshContact : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(FDemMeshContact, GlobalEngine,
		"Energy-conserving contact (Cai et al. 2023, Eqs. 13-31; the paper's per-pair potential P_n S^2/(2 S_d)) between the "
		"elements of every two :yref:`FDemMesh` bodies the collider pairs. Per pair of bodies, a Verlet list of element "
		"pairs whose boxes, enlarged by :yref:`margin<FDemMeshContact.margin>`, overlap (rebuilt when a node of either "
		"body has moved more than half the margin), then for each the separating-line test, the overlap geometry and the "
		"force of kernels/EnergyContact.hpp with its shear history. Forces go to the meshes' nodes (added by "
		":yref:`FDemMeshStep`); place it after the collider and before :yref:`FDemMeshStep`. Energy (with "
		":yref:`Omega.trackEnergy`): ``fdemContact`` (potential + shear spring) and ``fdemFriction`` (slip work), as the "
		"node-body contact law.",
		((bool, variational, true, , "The normal force as the exact gradient of the potential on every node (else the paper's: at the contact point, spread by shape functions)."))
		((Real, margin, -1, , "Verlet margin of the element lists [m]; < 0: the collider's verletDist."))
		((long, containedPairs, 0, Attr::readonly, "Element pairs met so far with one triangle wholly inside the other (no force direction: no force)."))
		((long, contactPairs, 0, Attr::readonly, "Element pairs in contact at the last step."))
	);
	// clang-format on
	DECLARE_LOGGER;

private:
	int contactEnergyIndex = -1, frictionWorkIndex = -1;
};
REGISTER_SERIALIZABLE(FDemMeshContact);

} // namespace yade
