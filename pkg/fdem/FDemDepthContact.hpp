// The overlap-integrated depth potential (kernels/DepthContact.hpp) as a YADE contact law over the
// energy-conserving contact's geometry and physics (FDemContact.hpp), with the same incremental
// Coulomb shear per element pair. Derivation: doc/depth_potential.md.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "FDemContact.hpp"
#include "kernels/DepthContact.hpp"

namespace yade {

class Law2_FDemContactGeom_FDemContactPhys_Depth : public LawFunctor {
	int contactEnergyIndex = -1, frictionWorkIndex = -1; // slots in Scene::energy
	// The depth description (kernels/DepthField.hpp) of triangle body `id` (shape t) from the depth
	// data and the current positions of its nodes and of their boundary neighbours: outward normals
	// of the boundary edges (arriving neighbour -> node) and (node -> leaving neighbour). Throws
	// std::runtime_error when the body has no depth data.
	fdem::DepthSpec<Real> currentDepthSpec(Body::id_t id, const FDemTriangle& t) const;
	// Adds -(d phi/dn . dn/dx) of triangle t's boundary normals to the nodes they depend on.
	void applyNormalChain(Body::id_t id, const FDemTriangle& t, const std::array<std::array<fdem::Vec2<Real>, 2>, 3>& dphiDn);

public:
	bool go(shared_ptr<IGeom>&, shared_ptr<IPhys>&, Interaction*) override;
	FUNCTOR2D(FDemContactGeom, FDemContactPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_FDemContactGeom_FDemContactPhys_Depth, LawFunctor,
		"Overlap-integrated depth contact (doc/depth_potential.md): for each pair of triangles i of body a and j of body b, "
		"phi_ij = (P/2) integral over the overlap of T_i and T_j of [g_a(x) + g_b(x)] dA, g the depth field of each element, i.e. the distance "
		"to its body's free boundary (piecewise affine; kernels/DepthField.hpp), P = P_n/depthLength [Pa/m] the pressure per "
		"unit penetration. The nodal forces are the exact -d phi_ij/dx of the kernel (kernels/DepthContact.hpp), plus the "
		"share of the boundary normals: node i's outward normals are computed here, every step, from the current positions "
		"of its boundary neighbours (:yref:`boundaryNeighbours<Law2_FDemContactGeom_FDemContactPhys_Depth.boundaryNeighbours>`), and -d phi/dn . dn/dx is added to those "
		"neighbours (one ring, possibly nodes of neither triangle of the pair). A flat punch of width L pressed delta into a "
		"flat face gets F = P delta (L - delta/2) whatever either mesh; a tilted one the rotational stiffness "
		"P L^3/12 (1 - 3 delta/L + ...); one triangle inside the other still gets a force (P/2) A grad g.\n\n"
		"Friction: the incremental Coulomb shear of the per-pair law (Eqs. 26-31), per element pair, along the tangent of "
		"the overlap's geometry (:yref:`FDemContactGeom`), spread at its contact point, capped at mu F_n with F_n the "
		"component of the pair's depth force on body 1 along the geometry's normal (clamped at 0); its history lives in "
		":yref:`FDemContactPhys.shearScalar`. A pair with one triangle inside the other has no tangent and gets no shear. "
		":yref:`FDemContactPhys`: ``normalForce`` is the whole depth force on body 2 (not only its normal component), "
		"``normalMagnitude`` F_n, ``potential`` phi_ij. With :yref:`Omega.trackEnergy`: phi_ij plus the shear spring "
		"energies as ``fdemContact``, the friction work as ``fdemFriction``.\n\n"
		"Needs the depth data of every triangle (the attributes below, indexed by body id, which ``fdem.engines`` computes "
		"from the reference meshes of the bodies in the scene: add bodies before it; a triangle without data raises). Limits: "
		"the free boundary is fixed at set-up (no fracturable bodies); beyond about half a body's thickness g stops "
		"measuring the gap; the penalty P_n is the pair's (the smaller of the two materials'), P = P_n/depthLength with one "
		"depthLength for the whole scene (a per-element length would bring the mesh dependence back). The contact "
		"stiffness of a node is about P times its tributary boundary length, P_n l_elem/depthLength; ``fdem.time_steps()`` "
		"bounds the step with the stiffness P_n L/depthLength of a flat punch on an element's longest edge L. "
		"``fdem.engines(contact='energy', potential='depth')`` builds it.",
		((Real, depthLength, 0, , "l_ref [m], > 0: the length that turns the penalty P_n [Pa] into the depth stiffness P = P_n/l_ref "
		                          "[Pa/m], the pressure per unit penetration (a flat face of length L pressed delta deep carries "
		                          "P_n delta L/l_ref). One value per scene; ``fdem.engines`` sets the mean reference edge length "
		                          "of the scene's elements unless given ``depth_length``."))
		((vector<int>, freeEdges, , , "Depth data by body id: for a triangle, bit k set when its edge k (node k -> node k+1) is on the "
		                             "free boundary of its body's mesh (an edge of one triangle); -1 for any other body or a triangle "
		                             "without depth data."))
		((vector<int>, boundaryNeighbours, , , "Depth data, 6 per body id: for node i of the triangle, [6 id + 2i] the id of the node "
		                                      "body the free boundary arrives from and [6 id + 2i + 1] the one it leaves to (the body on "
		                                      "the boundary's left); -1 for a node not on the boundary."))
		((vector<int>, vertexKinds, , , "Depth data, 3 per body id: 0 not on the boundary, 1 line (straight reference boundary, |sin| "
		                               "<= 1e-12: the averaged normal), 2 reflex, 3 convex corner (both edge normals), from the "
		                               "reference turn of the boundary (kernels/DepthField.hpp, DepthVertex)."))
		((vector<Real>, nodalDepths, , , "Depth data, 3 per body id: reference depths of the triangle's nodes [m] (distance to the "
		                                "nearest free edge of the reference mesh), used only by a triangle with no boundary node."))
		((long, containedPairs, 0, Attr::readonly, "Pair-steps in which one triangle lay inside the other (they get the depth "
		                                            "force, no shear)."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Law2_FDemContactGeom_FDemContactPhys_Depth);

} // namespace yade
