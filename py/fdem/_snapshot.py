# SPDX-License-Identifier: GPL-2.0-or-later
"""The scene's elements, nodes and contacts as numpy arrays: what the ParaView writer and the
velocity plots draw."""
import dataclasses

import numpy as np
from yade import O


@dataclasses.dataclass
class Snapshot:
    """``points`` (N, 2) current node positions [m], ``velocity`` and ``displacement`` (N, 2)
    [m/s, m] (from the elements' reference nodes), ``triangles`` (M, 3) indices into the points,
    ``body`` (M,) discrete body index, ``stress`` (M, 2, 2) Cauchy stress [Pa],
    ``strain_energy_density`` (M,) strain energy per reference area [J/m^3]; contacts: ``pairs``
    (C, 2) triangle indices (body 1, body 2 of the pair's table), ``normal_force`` and
    ``shear_force`` (C, 2) on the body-2 triangle [N/m], ``contact_point`` (C, 2) [m]."""
    time: float
    points: np.ndarray
    velocity: np.ndarray
    displacement: np.ndarray
    triangles: np.ndarray
    body: np.ndarray
    stress: np.ndarray
    strain_energy_density: np.ndarray
    pairs: np.ndarray
    normal_force: np.ndarray
    shear_force: np.ndarray
    contact_point: np.ndarray


def array_bodies(bodies=None):
    """The :class:`fdem.arrays.ArrayBody` handles among ``bodies`` (None: every body of the scene held as arrays)."""
    from . import arrays
    if bodies is None:
        return [arrays.ArrayBody(b.shape.discreteBody, b.id, b.material) for b in arrays.meshes()]
    return [b for b in bodies if isinstance(b, arrays.ArrayBody)]


def _array_parts(bodies):
    """Per body held as arrays: (points, velocity, displacement, triangles, body, stress, energy density)."""
    parts = []
    for b in array_bodies(bodies):
        tri = np.frombuffer(b.shape.getArray("triangles"), dtype=np.int32).reshape(-1, 3).astype(np.int64)
        x, ref = b.positions(), np.frombuffer(b.shape.getArray("refPos")).reshape(-1, 2)
        d1, d2 = ref[tri[:, 1]] - ref[tri[:, 0]], ref[tri[:, 2]] - ref[tri[:, 0]]
        area = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
        energy = b._array("strainEnergy")
        stress = b.stresses()
        if len(energy) != len(tri):  # before the first step
            energy, stress = np.zeros(len(tri)), np.zeros((len(tri), 2, 2))
        parts.append((x, b.velocities(), x - ref, tri, np.full(len(tri), b.shape.discreteBody), stress, energy / area))
    return parts


def _array_contacts(bodies, first_triangles):
    """The element pairs in contact between and inside ``bodies`` (held as arrays; their first
    triangles' indices in the snapshot): (pairs (C, 2), normal and shear force on the pair's body-2
    element (C, 2), contact point (C, 2), NaN where the law has none), from the tables' records of
    the last step (:attr:`FDemMeshContact.recordPairs`; a table stepped without them gives none)."""
    from yade.wrapper import FDemMeshPair
    first = {b.body_id: k for b, k in zip(bodies, first_triangles)}
    tables = [(min(I.id1, I.id2), max(I.id1, I.id2), I.phys) for I in O.interactions.all(onlyReal=False)  # no geom: not "real"
              if I.id1 in first and I.id2 in first and isinstance(I.phys, FDemMeshPair)]
    tables += [(b.body_id, b.body_id, b.shape.selfContact) for b in bodies if b.shape.selfContact is not None]
    out = []
    for id1, id2, t in sorted(tables, key=lambda x: x[:2]):
        n = len(t.elements1)
        if n == 0 or len(t.normalForces) != 2 * n:
            continue
        point = np.asarray(t.contactPoints, dtype=np.float64).reshape(-1, 2) if len(t.contactPoints) else np.full((n, 2), np.nan)
        out.append((np.stack([first[id1] + np.asarray(t.elements1), first[id2] + np.asarray(t.elements2)], axis=1),
                    np.asarray(t.normalForces, dtype=np.float64).reshape(-1, 2),
                    np.asarray(t.shearForces, dtype=np.float64).reshape(-1, 2), point))
    return out


def take(bodies=None):
    """The snapshot of the elements of ``bodies`` (:class:`fdem.arrays.ArrayBody` list; None: every
    element of the scene) and of the contacts between their elements, from the per-pair records of
    the last step (:attr:`FDemMeshContact.recordPairs`, which :class:`fdem.ParaviewWriter` turns on)."""
    parts, offset, first_triangles = [], 0, []
    for part in _array_parts(bodies):  # each body's nodes after the previous ones', its triangles renumbered
        first_triangles.append(sum(len(p[3]) for p in parts))
        parts.append((*part[:3], part[3] + offset, *part[4:]))
        offset += len(part[0])
    empty = (np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64),
             np.zeros(0, dtype=np.int64), np.zeros((0, 2, 2)), np.zeros(0))
    x, v, u, tri, bod, sig, w = (np.concatenate([p[k] for p in [empty, *parts]]) for k in range(7))
    contacts = [(np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)))]
    contacts += _array_contacts(array_bodies(bodies), first_triangles)
    return Snapshot(O.time, x, v, u, tri, bod, sig, w, *(np.concatenate([c[k] for c in contacts]) for k in range(4)))


def von_mises(stress):
    """Von Mises stress of in-plane stresses (..., 2, 2) [Pa], the out-of-plane stress taken as 0."""
    sxx, syy, sxy = stress[..., 0, 0], stress[..., 1, 1], stress[..., 0, 1]
    return np.sqrt(sxx ** 2 - sxx * syy + syy ** 2 + 3 * sxy ** 2)
