# SPDX-License-Identifier: GPL-2.0-or-later
"""The checks :func:`fdem.run` makes before it steps: scenes that YADE would run silently wrong.

- O.engines not made for the scene: YADE's default engines, FDEM bodies without FDemMeshStep or
  NewtonIntegrator (its gravity), fracturable ones without FDemMeshJoints (their joints never act),
  their joints' or contact's engine after FDemMeshStep (a step late);
- two discrete bodies (or pieces of a group) that start in overlap (their contact potential,
  released at once, throws them apart at speeds far above any in the run);
- a material changed after :func:`fdem.add_body` in a way the scene cannot follow (the density
  the node masses were lumped from, the penalties and friction the contacts copied, a joint law the
  joints were made with), or elements and joints removed from a moving mesh body's arrays (their
  nodes keep the mass and the other joints the load).
"""
import json

import numpy as np
from yade import O
from yade.wrapper import FDemJointMat, FDemMesh, FDemMeshContact, FDemMeshJoints, FDemMeshStep, NewtonIntegrator

from ._engine_scheme import ENGINE_LABELS

_MATERIAL_TAG = "fdem.material.{}"
_COUNTS_TAG = "fdem.elementCounts"
_OVERLAP_TAG = "fdem.initialOverlap"
#: FDemMat attributes the scene copies when a body is added (density: node masses) or a contact
#: starts (the rest); young, poisson, damping and planeStress are read every step.
_COPIED = ("density", "normalPenalty", "shearPenalty", "friction")
_READ_EACH_STEP = ("young", "poisson", "damping", "planeStress")
_JOINT_LAW = ("tensileStrength", "cohesion", "frictionAngle", "fractureEnergyI", "fractureEnergyII", "penalty", "softening")
#: An overlap below this fraction of the smaller triangle's area is round-off of bodies in touch.
OVERLAP_AREA_TOLERANCE = 1e-9


def _fingerprint(mat):
    names = _JOINT_LAW if isinstance(mat, FDemJointMat) else _COPIED + _READ_EACH_STEP
    return {n: getattr(mat, n) for n in names}


def remember_material(mat):
    """Record ``mat``'s parameters as the scene uses them now (add_body, add_joints)."""
    O.tags[_MATERIAL_TAG.format(mat.id)] = json.dumps(_fingerprint(mat))


def _check_materials():
    for mat in O.materials:
        try:
            before = json.loads(O.tags[_MATERIAL_TAG.format(mat.id)])
        except KeyError:
            continue  # no body of fdem.add_body uses it
        now = _fingerprint(mat)
        changed = {n: (before[n], now[n]) for n in now if before[n] != now[n]}
        if not changed:
            continue
        what = ", ".join(f"{n} {a!r} -> {b!r}" for n, (a, b) in changed.items())
        name = f"material #{mat.id}" + (f" ({mat.label!r})" if mat.label else "")
        if isinstance(mat, FDemJointMat):
            raise RuntimeError(f"fdem.run: the joint law of {name} changed after fdem.add_body ({what}): the joints "
                               "hold the parameters they were made with. Give fdem.add_body the law you "
                               "mean (fdem.joints(...)) before the run")
        if "density" in changed:
            raise RuntimeError(f"fdem.run: {name} changed after fdem.add_body ({what}): the node masses were lumped from "
                               "the density it had then. Set the density before adding the body, or add it with a new "
                               "fdem.material(...)")
        copied = [n for n in changed if n in _COPIED]
        if copied and O.iter > 0:
            raise RuntimeError(f"fdem.run: {name} changed during the run ({what}): the contacts made so far copied "
                               f"{', '.join(copied)} when they started and would keep the old values. Set them before "
                               "the first step")
        # young, poisson, damping, planeStress: read every step; the critical steps are refreshed
        for e in O.engines:
            if isinstance(e, FDemMeshJoints):
                e.updateCriticalDt()
            elif isinstance(e, FDemMeshStep):
                e.criticalTimeStep()
        remember_material(mat)


def _scan():
    """{mesh body id: [elements, joints]} of the scene."""
    return {b.id: [b.shape.elementCount, b.shape.jointCount] for b in O.bodies if isinstance(b.shape, FDemMesh)}


def _mesh_moves(body_id):
    """Whether a node of mesh body ``body_id`` may move (not held in x and y)."""
    held = 3  # fdem.arrays.PRESCRIBED_X | PRESCRIBED_Y
    return bool((np.frombuffer(O.bodies[body_id].shape.getArray("prescribed"), dtype=np.int32) != held).any())


def _counts():
    """{mesh body id: [elements, joints]} of the scene, as the last run left them unless bodies were
    added or erased since (O.bodies' length; its useRedirection, which YADE sets on the first erase),
    then scanned again; RuntimeError if elements of a moving mesh body or joints were removed from
    its arrays (a whole mesh body erased takes its nodes with it: no error)."""
    try:
        before = json.loads(O.tags[_COUNTS_TAG])
    except KeyError:
        before = {"bodies": -1, "meshes": {}}
    meshes_before = {int(k): n for k, n in before.get("meshes", {}).items()}
    if before["bodies"] == len(O.bodies) and not O.bodies.useRedirection:
        meshes = {k: [O.bodies[k].shape.elementCount, O.bodies[k].shape.jointCount] for k in meshes_before}
        if meshes == meshes_before:
            return meshes
    else:
        meshes = _scan()
    lost = []
    for k, (elements, mesh_joints) in meshes_before.items():
        if k not in meshes:
            continue
        if meshes[k] != [elements, mesh_joints]:
            O.bodies[k].shape.validate()  # ValueError naming what is inconsistent in the arrays, if anything
        if meshes[k][0] < elements and _mesh_moves(k):
            lost.append(f"mesh body #{k}: elements {elements} -> {meshes[k][0]}")
        if meshes[k][1] < mesh_joints:
            lost.append(f"mesh body #{k}: joints {mesh_joints} -> {meshes[k][1]}")
    if lost:
        raise RuntimeError(f"fdem.run: elements or joints were removed since the last run ({'; '.join(lost)}): the "
                           "nodes keep the mass lumped from removed elements, and removed joints take their load and "
                           "energy with them. Build the scene again without them (O.reset()), or let joints break "
                           "through their law")
    O.tags[_COUNTS_TAG] = json.dumps({"bodies": len(O.bodies), "meshes": {str(k): n for k, n in meshes.items()}})
    return meshes


def _position(engines, cls):
    return next((i for i, e in enumerate(engines) if isinstance(e, cls)), None)


def _check_engines(meshes):
    engines = list(O.engines)
    fdem_labels = set(ENGINE_LABELS.values()) | {"fdemMeshJoints"}
    if not any(e.label in fdem_labels for e in engines):
        names = ", ".join(type(e).__name__ for e in engines) or "none"
        raise RuntimeError(f"fdem.run: O.engines ({names}) was not made by fdem.engines (or fdem.polyhedra.engines): "
                           "set O.engines = fdem.engines(...) after adding the bodies")
    if meshes:
        _check_mesh_engines(engines, any(j for _, j in meshes.values()))


def _check_mesh_engines(engines, has_joints):
    """The engines the FDEM bodies need, in their order: FDemMeshJoints (fracturable
    bodies) and FDemMeshContact (if any) put this step's forces into the meshes, FDemMeshStep sums
    and integrates them (run before them, it would take the last step's), with NewtonIntegrator's
    gravity and damping (without it, none)."""
    step = _position(engines, FDemMeshStep)
    if step is None:
        raise RuntimeError("fdem.run: the scene holds FDEM bodies but O.engines has no FDemMeshStep, so "
                           "they would not move: build the engines with O.engines = fdem.engines(...) after adding every body")
    if has_joints and _position(engines, FDemMeshJoints) is None:
        raise RuntimeError("fdem.run: O.engines has no FDemMeshJoints (the scene has fracturable bodies whose joints "
                           "no engine would act on): build them with O.engines = fdem.engines(...) after adding every body")
    newton = _position(engines, NewtonIntegrator)
    if newton is None:
        raise RuntimeError("fdem.run: O.engines has no NewtonIntegrator (FDemMeshStep takes the gravity and damping of the "
                           "FDEM bodies from it): build them with O.engines = fdem.engines(...)")
    before = {cls.__name__: _position(engines, cls) for cls in (FDemMeshJoints, FDemMeshContact)}
    late = [n for n, i in before.items() if i is not None and i > step]
    if late or not step < newton:
        at = ", ".join(f"{n} {i}" for n, i in before.items() if i is not None)
        raise RuntimeError(f"fdem.run: O.engines must run FDemMeshJoints and FDemMeshContact, then FDemMeshStep, then "
                           f"NewtonIntegrator (positions: {at + ', ' if at else ''}FDemMeshStep {step}, NewtonIntegrator "
                           f"{newton}): use O.engines = fdem.engines(...)")


def _candidate_pairs(lo, hi, owner):
    """Pairs (i, j), i < j, of elements of different bodies whose boxes meet: a uniform grid of
    the median element size, so that touching piles cost ~ their number of elements."""
    size = float(np.median((hi - lo).max(axis=1)))
    size = size if size > 0 else 1.0
    c0 = np.floor((lo - lo.min(axis=0)) / size).astype(np.int64)
    c1 = np.floor((hi - lo.min(axis=0)) / size).astype(np.int64)
    span = c1 - c0 + 1
    counts = span[:, 0] * span[:, 1]
    elem = np.repeat(np.arange(len(lo)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    cx = c0[elem, 0] + local % span[elem, 0]
    cy = c0[elem, 1] + local // span[elem, 0]
    cell = cx * (int(c1[:, 1].max()) + 2) + cy
    order = np.argsort(cell, kind="stable")
    cell, elem = cell[order], elem[order]
    end = np.searchsorted(cell, cell, side="right")  # one past the last entry of each entry's cell
    after = end - np.arange(len(cell)) - 1  # the entries after it in its cell
    first = np.repeat(np.arange(len(cell)), after)
    second = first + 1 + np.arange(after.sum()) - np.repeat(np.cumsum(after) - after, after)
    i, j = elem[first], elem[second]
    keep = (owner[i] != owner[j]) & np.all((hi[i] >= lo[j]) & (lo[i] <= hi[j]), axis=1)
    pairs = np.unique(np.sort(np.column_stack([i[keep], j[keep]]), axis=1), axis=0)
    return pairs[:, 0], pairs[:, 1]


def _inside(a, b):
    """Whether each vertex of triangles ``a`` (K x 3 x 2) lies inside triangle ``b`` (K x 3 x 2,
    counter-clockwise) of its pair, (K x 3)."""
    edge = np.roll(b, -1, axis=1) - b  # edge k from vertex k to k + 1
    rel = a[:, :, None, :] - b[:, None, :, :]  # vertex i of a from vertex k of b
    return (edge[:, None, :, 0] * rel[..., 1] - edge[:, None, :, 1] * rel[..., 0] > 0).all(axis=2)


class _Elements:
    """Every element of the scene's FDemMesh bodies, as arrays: ``x`` node positions (M x 3 x 2),
    ``nodes`` node keys unique in the scene (M x 3), ``part`` what may not overlap another part (a
    discrete body, or a group's piece), ``body`` its discrete body, ``where`` (YADE body id, element
    index) (M x 2), ``piece`` a group's piece (-1 elsewhere)."""

    def __init__(self):
        x, nodes, body, where, piece = [], [], [], [], []
        offset = 0  # each mesh's node keys after the previous meshes'
        for b in O.bodies:
            if not isinstance(b.shape, FDemMesh):
                continue
            t = np.frombuffer(b.shape.getArray("triangles"), dtype=np.int32).reshape(-1, 3)
            pos = np.frombuffer(b.shape.getArray("pos")).reshape(-1, 2)
            if not len(t) or t.max() >= len(pos):
                continue  # inconsistent arrays: the first step names them (FDemMesh.validate)
            x.append(pos[t])
            nodes.append(offset + t)
            offset += len(pos)
            body.append(np.full(len(t), b.shape.discreteBody))
            where.append(np.column_stack([np.full(len(t), b.id), np.arange(len(t))]))
            p = np.frombuffer(b.shape.getArray("elementPiece"), dtype=np.int32)
            piece.append(p if len(p) == len(t) else np.full(len(t), -1))
        cat = (lambda parts, shape: np.concatenate(parts) if parts else np.zeros(shape, int))
        self.x = np.concatenate(x) if x else np.zeros((0, 3, 2))
        self.nodes, self.body = cat(nodes, (0, 3)), cat(body, 0)
        self.where, self.piece = cat(where, (0, 2)), cat(piece, 0)
        keys = np.column_stack([self.body, self.piece])
        self.part = np.unique(keys, axis=0, return_inverse=True)[1].ravel() if len(keys) else np.zeros(0, int)

    def keep(self, mask):
        for name in ("x", "nodes", "body", "where", "piece", "part"):
            setattr(self, name, getattr(self, name)[mask])

    def name(self, k):
        """Element ``k`` in words."""
        body_id, e = (int(v) for v in self.where[k])
        c = self.x[k].mean(axis=0)
        return f"element {e} of mesh body #{body_id} at x = ({c[0]:.6g}, {c[1]:.6g})"

    def parts_name(self, k, m):
        """The parts of elements ``k`` and ``m`` in words."""
        if self.piece[k] < 0 and self.piece[m] < 0:
            return f"discrete bodies {self.body[k]} and {self.body[m]}"
        return " and ".join(f"piece {self.piece[n]} of discrete body {self.body[n]}" if self.piece[n] >= 0
                            else f"discrete body {self.body[n]}" for n in (k, m))

    def boundary_distance(self, points, part):
        """Distance [m] of ``points`` (P x 2) to the free boundary of ``part`` (its element edges that
        no other of its elements shares; every edge for a fracturable body)."""
        edges = {}
        for k in np.flatnonzero(self.part == part):
            for c in range(3):
                a, b = self.nodes[k, c], self.nodes[k, (c + 1) % 3]
                edges.setdefault(frozenset((int(a), int(b))), []).append((self.x[k, c], self.x[k, (c + 1) % 3]))
        seg = np.array([e[0] for e in edges.values() if len(e) == 1])  # S x 2 x 2
        d = seg[:, 1] - seg[:, 0]
        rel = points[:, None, :] - seg[None, :, 0]
        t = np.clip((rel * d).sum(axis=2) / (d * d).sum(axis=1), 0, 1)
        return np.linalg.norm(rel - t[..., None] * d, axis=2).min(axis=1)


def _depth(elements, i, j, parts):
    """The deepest node of either of ``parts`` (a, b) inside the other, from the other's free
    boundary [m]; ``i``, ``j``: their overlapping elements, a's in ``i``."""
    depth = 0.0
    for c in (0, 1):
        mine, other = (i, j) if c == 0 else (j, i)
        inside = _inside(elements.x[mine], elements.x[other])
        if inside.any():
            points = np.unique(elements.x[mine][inside], axis=0)
            depth = max(depth, elements.boundary_distance(points, parts[1 - c]).max())
    return depth


def _overlaps():
    """(elements, i, j, areas): the pairs (i, j) of elements of different parts that overlap now, each
    area above OVERLAP_AREA_TOLERANCE of the smaller element's."""
    import _fdem_kernels

    elements = _Elements()
    elements.keep(np.isfinite(elements.x).all(axis=(1, 2)))  # a non-finite node stops the first step, naming its element
    none = np.zeros(0, int)
    if not len(elements.x):
        return elements, none, none, np.zeros(0)
    x = elements.x
    i, j = _candidate_pairs(x.min(axis=1), x.max(axis=1), elements.part)
    if not len(i):
        return elements, none, none, np.zeros(0)
    area = _fdem_kernels.overlap_batch(x[i], x[j])["area"]
    d1, d2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    own = np.abs(0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))
    hit = area > OVERLAP_AREA_TOLERANCE * np.minimum(own[i], own[j])
    return elements, i[hit], j[hit], area[hit]


def initial_overlaps():
    """The overlapping element pairs of different discrete bodies (or pieces of a group) now:
    (elements (K x 2 x 2): per side its YADE body id and element index;
    discrete bodies (K x 2); areas (K,) [m^2]), each area above OVERLAP_AREA_TOLERANCE of the smaller
    element's."""
    elements, i, j, areas = _overlaps()
    return (np.stack([elements.where[i], elements.where[j]], axis=1).reshape(-1, 2, 2),
            np.column_stack([elements.body[i], elements.body[j]]).reshape(-1, 2), areas)


def _check_initial_overlap():
    elements, i, j, areas = _overlaps()
    if not len(areas):
        return
    k = int(np.argmax(areas))
    parts = (elements.part[i[k]], elements.part[j[k]])
    same = np.sort(np.column_stack([elements.part[i], elements.part[j]]), axis=1) == np.sort(parts)
    same = same.all(axis=1)
    flip = elements.part[i[same]] != parts[0]  # every pair part a's element first
    a, b = np.where(flip, j[same], i[same]), np.where(flip, i[same], j[same])
    depth = _depth(elements, a, b, parts)
    raise RuntimeError(
        f"fdem.run: {elements.parts_name(i[k], j[k])} start in overlap: {int(same.sum())} pairs "
        f"of their elements overlap, {areas[same].sum():.3g} m^2 in all, a node up to {depth:.3g} m deep; the largest, "
        f"{elements.name(i[k])} and {elements.name(j[k])}, by {areas[k]:.3g} m^2 ({len(areas)} overlapping pairs in the "
        "scene). Their contact potential would throw the bodies apart at the first steps. Move the bodies apart (place "
        "them touching, or with a gap), or call fdem.allow_initial_overlap() before fdem.run to start from this state on "
        "purpose")


def allow_initial_overlap():
    """Mark the scene as starting with bodies in overlap on purpose (a prescribed penetration, a
    preloaded pile): :func:`fdem.run` then starts it as it is, the contact potential of the overlap
    included in the energy ledger of the first step. Kept with the scene (``O.tags``)."""
    O.tags[_OVERLAP_TAG] = "allowed"


def check():
    """RuntimeError naming what is wrong with the scene, its engines or its initial state; see the
    module docstring. The overlap check runs before the first step only."""
    meshes = _counts()
    _check_engines(meshes)
    if not meshes:
        return
    _check_materials()
    stepped = any(isinstance(e, FDemMeshStep) and e.firstStepDone for e in O.engines)
    if O.iter == 0 and not stepped and _OVERLAP_TAG not in O.tags.keys():
        _check_initial_overlap()
