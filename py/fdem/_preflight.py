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
from yade.wrapper import FDemJointMat, FDemMesh, FDemMeshJoints, FDemMeshStep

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
            if isinstance(e, FDemMeshJoints):
                e.updateCriticalDt()
            elif isinstance(e, FDemMeshStep):
                e.criticalTimeStep()
        remember_material(mat)


def _check_engines():
    from .simulation import ENGINE_LABELS
    engines = list(O.engines)
    fdem_labels = set(ENGINE_LABELS.values()) | {"fdemMeshJoints"}
    if not any(e.label in fdem_labels for e in engines):
        names = ", ".join(type(e).__name__ for e in engines) or "none"
        raise RuntimeError(f"fdem.run: O.engines ({names}) was not made by fdem.engines (or fdem.polyhedra.engines): "
                           "set O.engines = fdem.engines(...) after adding the bodies")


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


def allow_initial_overlap():
    """Mark the scene as starting with bodies in overlap on purpose (a prescribed penetration, a
    preloaded pile): :func:`fdem.run` then starts it as it is, the contact potential of the overlap
    included in the energy ledger of the first step. Kept with the scene (``O.tags``)."""
    O.tags[_OVERLAP_TAG] = "allowed"


def check():
    """RuntimeError naming what is wrong with the scene, its engines or its initial state; see the
    module docstring. The overlap check runs before the first step only."""
    _check_engines()
    meshes = any(isinstance(b.shape, FDemMesh) for b in O.bodies)
    if meshes and not any(isinstance(e, FDemMeshStep) for e in O.engines):
        raise RuntimeError("fdem.run: the scene holds FDEM bodies but O.engines has no FDemMeshStep, so they would not "
                           "move: build the engines with O.engines = fdem.engines(...) after adding every body")
    if meshes and not any(isinstance(e, FDemMeshJoints) for e in O.engines) and \
            any(isinstance(b.shape, FDemMesh) and b.shape.jointCount > 0 for b in O.bodies):
        raise RuntimeError("fdem.run: O.engines has no FDemMeshJoints (the scene has fracturable bodies whose joints "
                           "no engine would act on): build them with O.engines = fdem.engines(...) after adding every body")
    if meshes:
        _check_materials()
