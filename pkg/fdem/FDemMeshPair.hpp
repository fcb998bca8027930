// The contact table of a pair of FDEM bodies held as arrays (FDemMesh), or of one fracturable mesh
// with itself: the element pairs in contact with their Coulomb shear history (saved), on request
// the pairs' forces and overlaps of the last step (saved), and the Verlet list of candidate pairs
// (not saved).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/IPhys.hpp>
#include "arrays/ElementPairs.hpp"
#include <boost/python.hpp>

namespace yade {

// Kept on the collider's interaction of two mesh bodies (so it is saved with the scene and goes
// when the bodies' bounds part), or in FDemMesh.selfContact for the pairs inside one body.
class FDemMeshPair : public IPhys {
public:
	virtual ~FDemMeshPair();
	fdem::arrays::VerletPairs<Real> candidates; // rebuilt after a load
	long                            revisionA = -1, revisionB = -1; // of the meshes the list was built for
	long                            rulesRevision = -1;             // of the self-contact rules (FDemMesh.contactRulesRevision)
	// Python: the Verlet list as (element of body 1, element of body 2) tuples.
	boost::python::list candidateElements() const
	{
		boost::python::list out;
		for (const auto& [a, b] : candidates.pairs)
			out.append(boost::python::make_tuple(a, b));
		return out;
	}
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMeshPair, IPhys,
		"The contact state of two :yref:`FDemMesh` bodies (interaction id1 < id2; body 1's elements are the contactors), or of a "
		"fracturable mesh with itself (:yref:`FDemMesh.selfContact`; the lower element of each pair is the contactor), kept by "
		":yref:`FDemMeshContact`: the element pairs that overlapped at the last step and their incremental Coulomb shear force; "
		"with :yref:`FDemMeshContact.recordPairs`, per pair its record (forces, and for "
		"the energy-conserving law the overlap area, its gradient, the contact point and the sliding flag), numpy arrays through "
		"``fdem.arrays.ArrayBody.contact_pairs``. The records are saved with the table.",
		((vector<int>, elements1, , Attr::readonly, "Element of body 1 (the contactor) of each pair in contact."))
		((vector<int>, elements2, , Attr::readonly, "Element of body 2 of each pair in contact."))
		((vector<Real>, shear, , Attr::readonly, "The friction history of each pair: the energy-conserving law's tangential force Fs on its contactor, along the pair's tangent [N/m]; Munjiza's six edge slides [m] (contactor edges in the target's potential, then the target's)."))
		((Real, friction, -1, , "The Coulomb coefficient of this pair of bodies; < 0 (default): the smaller of the two materials' (FDemContactParameters)."))
		((Vector2r, forceOn2, Vector2r::Zero(), Attr::readonly, "Total contact force of body 1 on body 2 at the last step [N/m]."))
		((vector<Real>, normalForces, , Attr::readonly, "Per pair in contact (the order of elements1), the normal force on body 2's element, x and y [N/m] (YADE's convention, as :yref:`FDemContactPhys` and :yref:`FDemMunjizaPhys` hold it): -F_n r (energy-conserving law), minus the normal part's resultant on body 1's element (Munjiza: -Fn of kernels/Munjiza.hpp). Only with :yref:`FDemMeshContact.recordPairs`, else empty."))
		((vector<Real>, shearForces, , Attr::readonly, "Per pair, the tangential force on body 2's element, x and y [N/m]: -F_s t (energy-conserving), minus the resultant of the edges' friction forces on body 1's element (Munjiza: -Ft). Only with recordPairs."))
		((vector<Real>, areas, , Attr::readonly, "Per pair, the overlap area S [m^2] (energy-conserving law with recordPairs; Munjiza's law computes none: empty)."))
		((vector<Real>, gradients, , Attr::readonly, "Per pair, grad S with respect to a translation of body 1's element, x and y [m] (energy-conserving law with recordPairs)."))
		((vector<Real>, contactPoints, , Attr::readonly, "Per pair, the contact point P, x and y [m] (energy-conserving law with recordPairs)."))
		((vector<int>, sliding, , Attr::readonly, "Per pair, 1 where the Coulomb cap was active in the last step (energy-conserving law with recordPairs)."))
		((long, candidatePairs, 0, Attr::readonly, "Element pairs in the current Verlet list."))
		((long, listBuilds, 0, Attr::readonly, "How many times the Verlet list was built.")),
		/* ctor */ createIndex();,
		/* py */ .add_property("candidateElements", &FDemMeshPair::candidateElements, "The current Verlet list: per candidate pair, (element of body 1, element of body 2) (a fracturable or group mesh's own table: the lower element first); empty after a load until the next step.")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FDemMeshPair, IPhys);
};
REGISTER_SERIALIZABLE(FDemMeshPair);

} // namespace yade
