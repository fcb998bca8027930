# SPDX-License-Identifier: GPL-2.0-or-later
"""The checks :func:`fdem.run` makes before it steps: scenes that YADE would run silently wrong.

- O.engines not made for the scene: YADE's default engines, an FDEM scene without FDemElasticity,
  NewtonIntegrator or ForceResetter, fracturable bodies without FDemJoints (their joints never act);
- two discrete bodies that start in overlap (their contact potential, released at once, throws
  them apart at speeds far above any in the run);
- a material changed after :func:`fdem.add_body` in a way the scene cannot follow (the density
  the node masses were lumped from, the penalties and friction the contacts copied, a joint law the
  FDemJoints engine holds), or elements and joints removed from a body (their nodes keep the mass
  and the other joints the load).
"""
import json

import numpy as np
from yade import O
from yade.wrapper import (FDemElasticity, FDemJoint, FDemJointMat, FDemJoints, FDemMesh, FDemMeshJoints, FDemMeshStep, FDemTriangle,
                          ForceResetter, NewtonIntegrator)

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
            raise RuntimeError(f"fdem.run: the joint law of {name} changed after fdem.add_body ({what}): the FDemJoints "
                               "engine holds the parameters its joints were made with. Give fdem.add_body the law you "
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
            if isinstance(e, (FDemElasticity, FDemJoints, FDemMeshJoints)):
                e.updateCriticalDt()
            elif isinstance(e, FDemMeshStep):
                e.criticalTimeStep()
        remember_material(mat)


def _scan():
    """({discrete body index: number of triangles}, number of joint bodies) of the scene."""
    triangles, joints = {}, 0
    for b in O.bodies:
        s = b.shape
        if isinstance(s, FDemTriangle):
            triangles[s.discreteBody] = triangles.get(s.discreteBody, 0) + 1
        elif isinstance(s, FDemJoint):
            joints += 1
    return triangles, joints


def _moves(body):
    """Whether a node of discrete body ``body``'s triangles may move (a fixed body may lose
    triangles: its nodes' masses are never used)."""
    return any(not {"x", "y"} <= set(n.state.blockedDOFs) for b in O.bodies
               if isinstance(b.shape, FDemTriangle) and b.shape.discreteBody == body for n in b.shape.nodes)


def _counts():
    """({discrete body index: triangles}, joint bodies) of the scene, as the last run left them
    unless bodies were added or erased since (O.bodies' length; its useRedirection, which YADE sets
    on the first erase); then scanned again, RuntimeError if triangles of a moving body or joints
    were removed."""
    try:
        before = json.loads(O.tags[_COUNTS_TAG])
    except KeyError:
        before = {"bodies": -1, "triangles": {}, "joints": 0}
    if before["bodies"] == len(O.bodies) and not O.bodies.useRedirection:
        return {int(k): n for k, n in before["triangles"].items()}, before["joints"]
    triangles, joints = _scan()
    lost = [f"discrete body {k}: triangles {n} -> {triangles.get(int(k), 0)}"
            for k, n in before["triangles"].items() if triangles.get(int(k), 0) < n and _moves(int(k))]
    if joints < before["joints"]:
        lost.append(f"joints {before['joints']} -> {joints}")
    if lost:
        raise RuntimeError(f"fdem.run: bodies were removed since the last run ({'; '.join(lost)}): the nodes keep the "
                           "mass lumped from removed triangles, and removed joints take their load and energy with "
                           "them. Build the scene again without them (O.reset()), or let joints break through their law")
    O.tags[_COUNTS_TAG] = json.dumps({"bodies": len(O.bodies), "triangles": {str(k): n for k, n in triangles.items()},
                                      "joints": joints})
    return triangles, joints


def _position(engines, cls):
    return next((i for i, e in enumerate(engines) if isinstance(e, cls)), None)


def _check_engines(has_elements, has_joints):
    from .simulation import ENGINE_LABELS
    engines = list(O.engines)
    fdem_labels = set(ENGINE_LABELS.values()) | {"fdemJoints", "fdemMeshJoints"}
    if not any(e.label in fdem_labels for e in engines):
        names = ", ".join(type(e).__name__ for e in engines) or "none"
        raise RuntimeError(f"fdem.run: O.engines ({names}) was not made by fdem.engines (or fdem.polyhedra.engines): "
                           "set O.engines = fdem.engines(...) after adding the bodies")
    if not has_elements:
        return
    where = {cls.__name__: _position(engines, cls) for cls in (ForceResetter, FDemElasticity, NewtonIntegrator)}
    if has_joints:
        where["FDemJoints"] = _position(engines, FDemJoints)
    missing = [n for n, i in where.items() if i is None]
    if missing:
        why = ("the scene has fracturable bodies whose joints no engine would act on"
               if missing == ["FDemJoints"] else "the scene's FDEM elements need it")
        raise RuntimeError(f"fdem.run: O.engines has no {', '.join(missing)} ({why}): build them with "
                           "O.engines = fdem.engines(...) after adding every body")
    if not where["ForceResetter"] < where["FDemElasticity"] < where["NewtonIntegrator"]:
        raise RuntimeError("fdem.run: O.engines must run ForceResetter, then FDemElasticity, then NewtonIntegrator "
                           f"(they are at positions {where['ForceResetter']}, {where['FDemElasticity']}, "
                           f"{where['NewtonIntegrator']}): use O.engines = fdem.engines(...)")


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


def _boundary_distance(points, body):
    """Distance [m] of ``points`` (P x 2) to the free boundary of discrete body ``body`` (its
    element edges that no other of its elements shares; every edge for a fracturable body)."""
    tris = [b.shape for b in O.bodies if isinstance(b.shape, FDemTriangle) and b.shape.discreteBody == body]
    edges = {}
    for t in tris:
        for k in range(3):
            a, b = t.nodes[k], t.nodes[(k + 1) % 3]
            edges.setdefault(frozenset((a.id, b.id)), []).append((a.state.pos, b.state.pos))
    seg = np.array([[(p[0], p[1]) for p in e[0]] for e in edges.values() if len(e) == 1])  # S x 2 x 2
    d = seg[:, 1] - seg[:, 0]
    rel = points[:, None, :] - seg[None, :, 0]
    t = np.clip((rel * d).sum(axis=2) / (d * d).sum(axis=1), 0, 1)
    return np.linalg.norm(rel - t[..., None] * d, axis=2).min(axis=1)


def _depth(pairs, bodies):
    """The deepest node of either of ``bodies`` (a, b) inside the other, from the other's free
    boundary [m]; ``pairs`` (K x 2): their overlapping triangles, a's first."""
    x = np.array([[(n.state.pos[0], n.state.pos[1]) for n in O.bodies[int(t)].shape.nodes] for t in pairs.ravel()])
    x = x.reshape(-1, 2, 3, 2)
    depth = 0.0
    for c in (0, 1):
        inside = _inside(x[:, c], x[:, 1 - c])
        if inside.any():
            depth = max(depth, _boundary_distance(np.unique(x[:, c][inside], axis=0), bodies[1 - c]).max())
    return depth


def initial_overlaps():
    """The overlapping element pairs of different discrete bodies now: (triangle bodies (K x 2),
    discrete bodies (K x 2), areas (K,) [m^2]), each area above OVERLAP_AREA_TOLERANCE of the
    smaller triangle's."""
    import _fdem_kernels

    tris = [b for b in O.bodies if isinstance(b.shape, FDemTriangle)]
    empty = (np.zeros((0, 2), int), np.zeros((0, 2), int), np.zeros(0))
    if not tris:
        return empty
    x = np.array([[(n.state.pos[0], n.state.pos[1]) for n in b.shape.nodes] for b in tris]).reshape(-1, 3, 2)
    owner = np.array([b.shape.discreteBody for b in tris])
    ids = np.array([b.id for b in tris])
    finite = np.isfinite(x).all(axis=(1, 2))  # a non-finite node stops the first step, naming its element
    x, owner, ids = x[finite], owner[finite], ids[finite]
    if not len(ids):
        return empty
    i, j = _candidate_pairs(x.min(axis=1), x.max(axis=1), owner)
    if not len(i):
        return empty
    area = _fdem_kernels.overlap_batch(x[i], x[j])["area"]
    d1, d2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    own = np.abs(0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))
    hit = area > OVERLAP_AREA_TOLERANCE * np.minimum(own[i], own[j])
    i, j = i[hit], j[hit]
    return np.column_stack([ids[i], ids[j]]), np.column_stack([owner[i], owner[j]]), area[hit]


def _check_initial_overlap():
    pairs, owners, areas = initial_overlaps()
    if not len(areas):
        return
    k = int(np.argmax(areas))
    same = np.all(np.sort(owners, axis=1) == np.sort(owners[k]), axis=1)
    flip = owners[same, 0] != owners[k, 0]  # every row body k[0]'s triangle first
    depth = _depth(np.where(flip[:, None], pairs[same][:, ::-1], pairs[same]), owners[k])
    a, b = (O.bodies[int(t)] for t in pairs[k])
    raise RuntimeError(
        f"fdem.run: discrete bodies {owners[k][0]} and {owners[k][1]} start in overlap: {int(same.sum())} pairs of their "
        f"triangles overlap, {areas[same].sum():.3g} m^2 in all, a node up to {depth:.3g} m deep; the largest, triangle "
        f"#{a.id} and #{b.id} at x = ({a.state.pos[0]:.6g}, {a.state.pos[1]:.6g}), by {areas[k]:.3g} m^2 "
        f"({len(areas)} overlapping pairs in the scene). Their contact potential would throw the bodies apart at "
        "the first steps. Move the bodies apart (place them touching, or with a gap), or call "
        "fdem.allow_initial_overlap() before fdem.run to start from this state on purpose")


def allow_initial_overlap():
    """Mark the scene as starting with bodies in overlap on purpose (a prescribed penetration, a
    preloaded pile): :func:`fdem.run` then starts it as it is, the contact potential of the overlap
    included in the energy ledger of the first step. Kept with the scene (``O.tags``)."""
    O.tags[_OVERLAP_TAG] = "allowed"


def check():
    """RuntimeError naming what is wrong with the scene, its engines or its initial state; see the
    module docstring. The overlap check runs before the first step only."""
    triangles, joints = _counts()
    _check_engines(bool(triangles), bool(joints))
    mesh_step = any(isinstance(e, FDemMeshStep) for e in O.engines)
    if not triangles or not mesh_step:  # a scan of the bodies only where it can find something
        meshes = any(isinstance(b.shape, FDemMesh) for b in O.bodies)
        if meshes and not mesh_step:
            raise RuntimeError("fdem.run: the scene holds bodies of core = 'arrays' but O.engines has no FDemMeshStep, so "
                               "they would not move: build the engines with O.engines = fdem.engines(...) after adding every body")
        if meshes and not any(isinstance(e, FDemMeshJoints) for e in O.engines) and \
                any(isinstance(b.shape, FDemMesh) and b.shape.jointCount > 0 for b in O.bodies):
            raise RuntimeError("fdem.run: O.engines has no FDemMeshJoints (the scene has fracturable bodies of core = "
                               "'arrays' whose joints no engine would act on): build them with O.engines = fdem.engines(...) "
                               "after adding every body")
        if not triangles:
            if meshes:
                _check_materials()
            return
    _check_materials()
    first = O.iter == 0 and not any(isinstance(e, FDemElasticity) and e.firstStepDone for e in O.engines)
    if first and _OVERLAP_TAG not in O.tags.keys():
        _check_initial_overlap()
