# SPDX-License-Identifier: GPL-2.0-or-later
"""The exact critical step of a scene's linearised contact stiffness, to check the contact bound of
:func:`fdem.time_steps` against (doc/notes/stability.md): per overlapping pair of elements
P_n / S_d grad S grad S^T (the Hessian of P_n S^2 / (2 S_d) less its S grad^2 S part, O(depth / edge)),
grad S the overlap kernel's exact gradient, S_d the mean of the two reference areas; lumped node
masses, prescribed DOFs held. Normal contact only: no shear springs, no element stiffness."""
import math

import numpy as np
from yade import O
from yade.wrapper import FDemMeshPair

import _fdem_kernels

from .arrays import PRESCRIBED_X, PRESCRIBED_Y, meshes

DENSE_DOFS = 2000  # up to this many DOFs the eigenvalues are exact (eigvalsh), above by power iteration


def _array(shape, name, dtype=np.float64, columns=None):
    a = np.frombuffer(shape.getArray(name), dtype=dtype)
    return a.reshape(-1, columns) if columns else a


def _table_pairs():
    """The element pairs in contact at the last step, from the contact tables of the mesh bodies
    (their pairs and, inside a body, its selfContact): ((body id, element), (body id, element))."""
    pairs = []
    for I in O.interactions.all():  # the tables' interactions are not real (no IGeom)
        if isinstance(I.phys, FDemMeshPair):
            pairs += [((I.id1, a), (I.id2, b)) for a, b in zip(I.phys.elements1, I.phys.elements2)]
    for b in meshes():
        t = b.shape.selfContact
        if t is not None:
            pairs += [((b.id, e1), (b.id, e2)) for e1, e2 in zip(t.elements1, t.elements2)]
    return pairs


def linearised_contact_step(pairs=None, iterations=500, top=6):
    """``{'dt', 'pairs', 'mode_nodes'}``: 2 / omega_max of the linearised contact stiffness over
    ``pairs`` (element pairs ((mesh body id, element), (mesh body id, element)) of the bodies held
    as arrays; default those in contact at the last step), the number of pairs that overlap, and the
    ``top`` nodes (mesh body id, node index) carrying most of the mode's kinetic energy with their
    shares."""
    bodies = {b.id: b for b in meshes()}
    pairs = [(a, b) for a, b in (_table_pairs() if pairs is None else pairs) if a[0] in bodies and b[0] in bodies]
    if not pairs:
        raise ValueError("linearised_contact_step: no pair of elements to linearise")
    offset, start = {}, 0  # the scene's nodes numbered body after body
    for i, b in bodies.items():
        offset[i], start = start, start + b.shape.nodeCount
    nodes = [(i, n) for i, b in bodies.items() for n in range(b.shape.nodeCount)]
    tris = {i: _array(b.shape, "triangles", np.int32, 3) for i, b in bodies.items()}
    pos = {i: _array(b.shape, "pos", columns=2) for i, b in bodies.items()}
    ref = {i: _array(b.shape, "refPos", columns=2) for i, b in bodies.items()}
    mass = np.concatenate([_array(b.shape, "mass") for b in bodies.values()]).repeat(2)
    held = np.concatenate([_array(b.shape, "prescribed", np.int32) for b in bodies.values()])
    free = np.stack([held & PRESCRIBED_X == 0, held & PRESCRIBED_Y == 0], axis=1).ravel().astype(float)

    def positions(side):
        return np.array([pos[p[side][0]][tris[p[side][0]][p[side][1]]] for p in pairs])

    def reference_area(i, e):
        r = ref[i][tris[i][e]]
        d1, d2 = r[1] - r[0], r[2] - r[0]
        return 0.5 * (d1[0] * d2[1] - d1[1] * d2[0])

    r = _fdem_kernels.overlap_batch(positions(0), positions(1))
    hit = np.flatnonzero(r["area"] > 0)
    pairs = [pairs[p] for p in hit]
    grad = np.concatenate([r["dS_dx_con"][hit].reshape(-1, 6), r["dS_dx_tar"][hit].reshape(-1, 6)], axis=1)
    dofs = np.array([[2 * (offset[i] + n) + d for i, e in pair for n in tris[i][e] for d in (0, 1)] for pair in pairs])
    grad = grad * free[dofs]  # a prescribed DOF does not move
    k = np.array([bodies[a[0]].material.normalPenalty / ((reference_area(*a) + reference_area(*b)) / 2) for a, b in pairs])
    if free.sum() <= DENSE_DOFS:
        K = np.zeros((len(mass),) * 2)
        for g, d, kp in zip(grad, dofs, k):
            K[np.ix_(d, d)] += kp * np.outer(g, g)
        sel = np.flatnonzero(free)
        w, v = np.linalg.eigh(K[np.ix_(sel, sel)] / np.sqrt(np.outer(mass[sel], mass[sel])))
        lam, mode = w[-1], np.zeros(len(mass))
        mode[sel] = v[:, -1] / np.sqrt(mass[sel])
    else:
        def apply(u):  # M^-1 K u
            s = k * np.einsum("pc,pc->p", grad, u[dofs])
            out = np.zeros_like(u)
            np.add.at(out, dofs, grad * s[:, None])
            return out / mass
        mode = np.random.default_rng(0).normal(size=len(mass)) * free
        lam = 0.0
        for _ in range(iterations):
            w = apply(mode)
            lam = float(np.linalg.norm(w) / np.linalg.norm(mode))
            mode = w / np.linalg.norm(w)
    energy = (mode ** 2 * mass).reshape(-1, 2).sum(axis=1)
    order = np.argsort(energy)[::-1][:top]
    return {"dt": 2 / math.sqrt(lam), "pairs": len(pairs),
            "mode_nodes": [(nodes[i], float(energy[i] / energy.sum())) for i in order]}
