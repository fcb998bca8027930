# SPDX-License-Identifier: GPL-2.0-or-later
"""The exact critical step of a scene's linearised contact stiffness, to check the contact bound of
:func:`fdem.time_steps` against (doc/notes/stability.md): per overlapping pair of elements
P_n / S_d grad S grad S^T (the Hessian of P_n S^2 / (2 S_d) less its S grad^2 S part, O(depth / edge)),
grad S the overlap kernel's exact gradient, S_d the mean of the two reference areas; lumped node
masses, prescribed DOFs held. Normal contact only: no shear springs, no element stiffness."""
import math

import numpy as np
from yade import O
from yade.wrapper import FDemTriangle

import _fdem_kernels

DENSE_DOFS = 2000  # up to this many DOFs the eigenvalues are exact (eigvalsh), above by power iteration


def _reference_area(body):
    r = np.array([(v[0], v[1]) for v in body.shape.refNodes])
    d1, d2 = r[1] - r[0], r[2] - r[0]
    return 0.5 * (d1[0] * d2[1] - d1[1] * d2[0])


def linearised_contact_step(pairs=None, iterations=500, top=6):
    """``{'dt', 'pairs', 'mode_nodes'}``: 2 / omega_max of the linearised contact stiffness over
    ``pairs`` (element body id pairs; default the real interactions between elements), the number
    of pairs that overlap, and the ``top`` node ids carrying most of the mode's kinetic energy with
    their shares."""
    from .simulation import _moves
    tris = {b.id: b for b in O.bodies if isinstance(b.shape, FDemTriangle)}
    if pairs is None:
        pairs = [(i.id1, i.id2) for i in O.interactions if i.isReal and i.id1 in tris and i.id2 in tris]
    pairs = [(a, b) for a, b in pairs if a in tris and b in tris]
    if not pairs:
        raise ValueError("linearised_contact_step: no pair of elements to linearise")
    nodes = sorted({n.id for b in tris.values() for n in b.shape.nodes})
    index = {n: k for k, n in enumerate(nodes)}
    mass = np.array([O.bodies[n].state.mass for n in nodes]).repeat(2)
    free = np.array([_moves(O.bodies[n].state) for n in nodes]).repeat(2)

    def positions(ids):
        return np.array([[(n.state.pos[0], n.state.pos[1]) for n in tris[i].shape.nodes] for i in ids])

    r = _fdem_kernels.overlap_batch(positions([a for a, _ in pairs]), positions([b for _, b in pairs]))
    hit = np.flatnonzero(r["area"] > 0)
    pairs = [pairs[p] for p in hit]
    grad = np.concatenate([r["dS_dx_con"][hit].reshape(-1, 6), r["dS_dx_tar"][hit].reshape(-1, 6)], axis=1)
    dofs = np.array([[2 * index[n.id] + d for i in pair for n in tris[i].shape.nodes for d in (0, 1)] for pair in pairs])
    grad = grad * free[dofs]  # a prescribed DOF does not move
    k = np.array([tris[a].material.normalPenalty / ((_reference_area(tris[a]) + _reference_area(tris[b])) / 2)
                  for a, b in pairs])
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
