# SPDX-License-Identifier: GPL-2.0-or-later
"""Fracturable FDEM bodies: cohesive joints on every interior edge of the mesh.

A fracturable body (``fdem.add_body(mesh, material, fracture=fdem.joints(...))``) gives every
triangle its own three nodes (lumped mass of that triangle only) and joins each pair of triangles
that share an edge of the mesh by a 4-node joint (:attr:`FDemMesh.joints`, advanced by the
:class:`FDemMeshJoints` engine; the nodes coincide pairwise at the start).

Contact inside a fracturable body (its :attr:`FDemMesh.selfContact` table). A pair of elements is
refused while an intact joint holds it: the joint's compression branch resists its overlap.
Elements that only share a vertex (the "vertex neighbours": both incident to one node of the
original mesh, :attr:`FDemMesh.elementVertex`, each with its own copy of it) are refused too while
every joint on the mesh edges at that vertex is intact: the chain of intact joints around the
vertex then ties all the copies of the vertex to within the joints' separations delta (openings
and slips at their end points), and two corners of a fan that meet with an angular gap alpha > 0
(at least one triangle between them) can overlap only over a region of size ~delta / sin(alpha)
next to the vertex: area S <= C delta^2, second order, against the joints' first-order forces
P_f delta / h. The first broken joint at a vertex releases all its vertex-neighbour pairs to
contact, and FDemMeshJoints books their contact potential at that step into the hand-over
(``fdem.energy()['handover']``), as for the joint's own pair: the ledger stays exact, and the model
simply omits the second-order contact of vertex neighbours held by intact joints
(doc/notes/fracture.md, section 6, for the measured size of what is omitted). Without the rule,
these pairs cost the overlap kernel every step (12456 pairs in a 1914-triangle body).

Everything is per unit thickness, SI units; angles in radians.
"""
import math

import numpy as np
from yade import O
from yade.wrapper import FDemJointMat, FDemMesh, FDemMeshJoints

SOFTENING = ("codes", "exact")
ENGINE_LABEL = "fdemMeshJoints"
#: Classification of a crack by the angle atan2(D_II, D_I) of its damage at breakage [rad]:
#: below the first bound mode 'I', above the second mode 'II', 'mixed' between.
MODE_BOUNDS = (math.radians(15), math.radians(75))


def joints(f_t, c, phi, G_I, G_II, P_f, softening="codes"):
    """The cohesive joint law of a fracturable body, an :class:`FDemJointMat` for
    ``fdem.add_body(..., fracture=...)``.

    f_t : tensile strength [Pa]; c : cohesion [Pa]; phi : internal friction angle [rad], in
    [0, pi/2): the intact joint's friction tan(phi), which goes to the contact friction of the
    body's material as the cohesion softens (the joints' frictional part takes that material's
    friction and shear penalty; doc/notes/fracture.md section 9); G_I, G_II : mode I and II fracture energies [J/m^2]; P_f : cohesive penalty [Pa]
    (initial stiffness P_f/h0 per unit length); softening : 'codes' (softening lengths 3 G/f, as
    the Y-family codes: 1.159 G dissipated) or 'exact' (G dissipated).

    Raises ValueError naming the first bad parameter (the kernel's validation).
    """
    if softening not in SOFTENING:
        raise ValueError(f"softening = {softening!r} is not one of {SOFTENING}")
    values = {}
    for name, value in (("f_t", f_t), ("c", c), ("phi", phi), ("G_I", G_I), ("G_II", G_II), ("P_f", P_f)):
        try:
            values[name] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} = {value!r} is not a number") from None
    mat = FDemJointMat(tensileStrength=values["f_t"], cohesion=values["c"], frictionAngle=values["phi"],
                       fractureEnergyI=values["G_I"], fractureEnergyII=values["G_II"], penalty=values["P_f"],
                       softening=softening)
    mat.validate()
    return mat


def require_joint_law(fracture):
    """ValueError unless ``fracture`` is a valid joint law from :func:`joints`."""
    if not isinstance(fracture, FDemJointMat):
        raise ValueError(f"fracture must be an FDemJointMat (see fdem.joints), not {type(fracture).__name__}")
    fracture.validate()


def separate_triangles(nodes, triangles):
    """(nodes, triangles) with each triangle given its own three nodes: node 3 t + i of the result
    is node ``triangles[t, i]`` of the input."""
    triangles = np.asarray(triangles)
    return np.asarray(nodes)[triangles.ravel()], np.arange(3 * len(triangles)).reshape(-1, 3)


def interior_edges(triangles):
    """The edges shared by two triangles, as rows (tA, iA, tB, iB): edge iA of triangle tA (from
    its local node iA to iA + 1, counter-clockwise) is edge iB of tB, run the other way; in the
    order of the edges' first appearance in (triangle, local edge) order, (tA, iA) the first.
    ValueError if an edge has more than two triangles or two triangles run it the same way."""
    tri = np.asarray(triangles).reshape(-1, 3)
    start, end = tri.ravel(), np.roll(tri, -1, axis=1).ravel()  # edge 3 t + i runs tri[t, i] -> tri[t, i + 1]
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    order = np.lexsort((np.arange(len(lo)), hi, lo))  # the sides of each edge together, in appearance order
    lo, hi = lo[order], hi[order]
    same = (lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1])  # sides k and k + 1 of the sorted order share an edge
    if (same[1:] & same[:-1]).any():
        k = np.flatnonzero(same[1:] & same[:-1])
        k = k[np.argmin(order[k])]  # the first such edge to appear
        n = int(np.count_nonzero((lo == lo[k]) & (hi == hi[k])))
        raise ValueError(f"edge ({lo[k]}, {hi[k]}) is shared by {n} triangles")
    first, second = order[:-1][same], order[1:][same]
    by_appearance = np.argsort(first, kind="stable")
    first, second = first[by_appearance], second[by_appearance]
    wrong = np.flatnonzero(start[first] == start[second])
    if len(wrong):
        j = wrong[0]
        a, b = sorted((int(start[first[j]]), int(end[first[j]])))
        raise ValueError(f"triangles {first[j] // 3} and {second[j] // 3} run edge ({a}, {b}) the same way: inconsistent orientation")
    return np.stack([first // 3, first % 3, second // 3, second % 3], axis=1).astype(int)


def _has_mesh_joints():
    return any(isinstance(b.shape, FDemMesh) and b.shape.jointCount > 0 for b in O.bodies)


def joint_engines(potential="pair"):
    """[FDemMeshJoints], the part of :func:`fdem.engines` that goes after the collider
    and before the contact engines: always with the per-pair potential, so that a fracturable body
    added after the engines were made has its joints acted on (the engines cost nothing without
    joints). With
    potential='body' or 'depth', [] without joints and ValueError with them: the body-level contact
    sums every element pair of two bodies into one potential and has no notion of two fragments of
    one body; the depth potential's free boundary is built once (:func:`fdem.run` refuses joints
    added later without an FDemMeshJoints engine)."""
    if potential == "pair":
        return [FDemMeshJoints(label=ENGINE_LABEL)]
    if not _has_mesh_joints():
        return []
    if potential == "body":
        raise ValueError("potential = 'body' does not support fracturable bodies (fdem.add_body(..., fracture=...)): use potential='pair'")
    if potential == "depth":
        raise ValueError("potential = 'depth' does not support fracturable bodies (fdem.add_body(..., fracture=...)): their free "
                         "boundary, from which the depth fields are built once, grows with the cracks; use potential='pair'")
    raise ValueError(f"potential = {potential!r} is not 'pair', 'body' or 'depth'")


def joints_engine():
    """The engine of the scene's joints in ``O.engines``, :class:`FDemMeshJoints` (RuntimeError if none)."""
    for e in O.engines:
        if isinstance(e, FDemMeshJoints):
            return e
    raise RuntimeError("no FDemMeshJoints engine in O.engines: build them with O.engines = fdem.engines(...)")


def time_step_bounds():
    """{'critical_joints', 'critical_combined'} [s] of the scene's joints (empty without joints):
    see :class:`FDemMeshJoints` for the bound."""
    if not _has_mesh_joints():
        return {}
    e = FDemMeshJoints()
    combined = e.updateCriticalDt()
    return {"critical_joints": e.criticalDt, "critical_combined": combined}


def _mode_name(angle):
    if angle < MODE_BOUNDS[0]:
        return "I"
    if angle > MODE_BOUNDS[1]:
        return "II"
    return "mixed"


def joint_states(body):
    """Per joint of ``body``, a dict (:meth:`fdem.arrays.ArrayBody.joints`)."""
    return body.joints()


def cracks(body):
    """The broken joints of ``body``: per joint a dict with ``id``, ``nodes`` (4 x 2 current node
    positions, m), ``iteration`` (when it broke), ``mode`` ('I', 'II' or 'mixed'), ``mode_angle``
    (atan2(D_II, D_I) at breakage, rad) and ``released`` (energy it held then, J/m)."""
    return body.cracks()


def crack_record(joint_id, nodes, iteration, mode_I, mode_II, released):
    """One entry of :func:`cracks`: ``nodes`` 4 x 2, the damage components at breakage ``mode_I``, ``mode_II``."""
    angle = math.atan2(mode_II, mode_I)
    return {"id": joint_id, "nodes": np.asarray(nodes), "iteration": int(iteration), "mode": _mode_name(angle),
            "mode_angle": angle, "released": released}
