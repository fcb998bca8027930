// Body-level variant of the energy-conserving contact: one potential of the summed overlap of all
// element pairs between the same two bodies, instead of one potential per element pair.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemBodySlots.hpp"
#include "FDemContact.hpp"
#include <map>

namespace yade {

class FDemBodyLevelContact : public GlobalEngine {
public:
	void action() override;
	void postLoad(FDemBodyLevelContact&) { cachedBodies.forget(); }

private:
	// Everything one pair of bodies (a, b), a < b, holds in a step.
	struct BodyPair {
		Real overlap       = 0;  // S_ab, the sum of the element pairs' overlap areas [m^2]
		Real penalty       = -1; // P_n, the same for every element pair of the two bodies (-1: not yet seen)
		Real referenceArea = 0;  // S_d,ab = (A_a + A_b)/2 [m^2]
	};
	// The element pair of one interaction, with the body pair it belongs to.
	struct ElementPair {
		Interaction*        interaction;
		const FDemTriangle* con;
		const FDemTriangle* tar;
		const BodyPair*     bodies; // stable: std::map does not move its entries
	};
	std::map<std::pair<int, int>, BodyPair> pairs;
	std::vector<ElementPair>                elementPairs; // refilled every step, its storage kept
	std::vector<Real> bodyAreas; // reference area of each discrete body [m^2]
	FDemBodySlots     cachedBodies; // the container when bodyAreas were summed
	int               contactEnergyIndex = -1, frictionWorkIndex = -1; // slots in Scene::energy

	Law2_FDemContactGeom_FDemContactPhys_EnergyConserving* deferringLaw() const;
	void                                                   updateBodyAreas();

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(FDemBodyLevelContact, GlobalEngine,
		"Forces of the body-level variant of the energy-conserving contact. For every pair of FDEM bodies (a, b) in contact "
		"the potential is phi_ab = P_n S_ab^2/(2 S_d,ab) of the summed overlap S_ab = sum S_ij of all element pairs (i of a, j "
		"of b), with S_d,ab = (A_a + A_b)/2 from the bodies' reference areas: the paper's Eq. 23 with the elements replaced "
		"by the bodies. Each element pair gets the normal force phi_ab' |grad S_ij| = P_n S_ab |grad S_ij|/S_d,ab along its "
		"normal, so the nodal forces are exactly -d phi_ab/dx, and its own incremental Coulomb shear as in the per-pair law. "
		"S_ab, its gradient and S_d,ab do not depend on how either body is meshed, so neither does the force (paper section "
		"3.3); a pair with one triangle inside the other still counts in S_ab (its gradient is zero, correctly).\n\n"
		"Limits: the pressure along a contact is uniform (phi' on every element pair, whatever its depth), so a closed flat "
		"contact resists a tilt only through the faces that cross it (a moment ~depth/length of the per-pair model's): a "
		"moment, e.g. of friction on a block sliding down an incline, is carried by lifting part of the face off, and such "
		"a contact chatters (measured: normal-force scatter 6 % against 3e-7 per pair). The stiffness is P_n L^2/S_d,ab for "
		"a flat contact of length L, set by the body sizes rather than the elements'. Separate contact patches of the same "
		"two bodies share one potential, so each patch's force grows with the other's overlap. It is a reference for "
		"mesh-independence studies rather than a general replacement of the per-pair law.\n\n"
		"Needs an :yref:`InteractionLoop` before it whose :yref:`Law2_FDemContactGeom_FDemContactPhys_EnergyConserving` has "
		":yref:`bodyLevel<Law2_FDemContactGeom_FDemContactPhys_EnergyConserving.bodyLevel>` set (that law's "
		":yref:`variational<Law2_FDemContactGeom_FDemContactPhys_EnergyConserving.variational>` chooses the distribution); "
		"``fdem.engines(contact='energy', potential='body')`` builds both. With :yref:`Omega.trackEnergy` it adds the "
		"potentials (with the shear spring energies) as ``fdemContact`` and the friction work as ``fdemFriction``.",
		((int, bodyPairs, 0, Attr::readonly, "Pairs of bodies in contact in the last step."))
		((Real, potential, 0, Attr::readonly, "Sum of the body pairs' potentials phi_ab in the last step [J/m]."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemBodyLevelContact);

} // namespace yade
