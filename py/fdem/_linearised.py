# SPDX-License-Identifier: GPL-2.0-or-later
"""The current state's critical step of central differences from the assembled linearisation of the
scene's meshes (doc/notes/stability.md, "The linearised step"): with A = M^-1/2 K M^-1/2 and
B = M^-1/2 C M^-1/2 over the DOFs the integrator moves (lumped masses as the meshes hold them), the
largest h with lambda_max(h^2 A + 2 h B) <= 4, by Lanczos (see _damped_step; for one mode it is the
elements' own formula 2 / omega (sqrt(1 + xi^2) - xi), kernels/Cst.hpp).

K and C, assembled from per-item blocks at the current positions (one numpy pass each, no loop over
nodes):

- elements: the CST's small-strain tangent A B^T D B (D of lambda, mu; plane strain or stress) and
  its viscosity A B^T diag(eta, eta, eta/2) B, on the current triangle (the finite-strain law's
  tangent at the reference, turned with the element; its stress terms, O(strain), left out);
- intact joints: the law's largest tangent, P_f / h0 in opening and slip, plus the slider's P_s / h0
  in slip at the points in compression now where the law has friction (mu or phi > 0), at the three
  Simpson points in the current frame (the frame's turning, O(traction / stiffness), left out);
  broken joints none;
- element pairs in contact at the last step (the contact tables), energy-conserving law with the
  per-pair potential: P_n / S_d grad S grad S^T (the Hessian of P_n S^2 / (2 S_d) less its
  S grad^2 S part, grad S the overlap kernel's exact gradient, S_d the mean reference area) plus the
  shear spring P_s q q^T (q the shape functions of the contact point along the tangent) where the
  pair sticks (a pair sliding at its Coulomb cap has no tangent in slip). The other contact laws
  and potentials are not linearised: their worst-case bound ``critical_contact`` adds
  (2 / critical_contact)^2 to A (safe: lambda_max(A + B) <= lambda_max(A) + lambda_max(B)).
"""
import math

import numpy as np
from yade import O
from yade.wrapper import FDemMeshContact

import _fdem_kernels

from .arrays import PRESCRIBED_X, PRESCRIBED_Y, meshes, pair_tables
from .mesh import _signed_areas

LANCZOS_STEPS = 300   # at most; some tens reach the tolerance on the paper scenes
TOLERANCE = 1e-6      # relative residual of the top Ritz pair


def _array(shape, name, dtype=np.float64, columns=None):
    a = np.frombuffer(shape.getArray(name), dtype=dtype)
    return a.reshape(-1, columns) if columns else a


class _Scene:
    """The meshes' nodes numbered body after body: positions, masses and free DOFs of the scene."""

    def __init__(self):
        self.bodies = {b.id: b for b in meshes()}
        self.offset, start = {}, 0
        for i, b in self.bodies.items():
            self.offset[i], start = start, start + b.shape.nodeCount
        shapes = [b.shape for b in self.bodies.values()]
        self.pos = {i: _array(b.shape, "pos", columns=2) for i, b in self.bodies.items()}
        self.tris = {i: _array(b.shape, "triangles", np.int32, 3) for i, b in self.bodies.items()}
        self.mass = np.concatenate([_array(s, "mass") for s in shapes]).repeat(2)
        held = np.concatenate([_array(s, "prescribed", np.int32) for s in shapes])
        self.free = np.stack([held & PRESCRIBED_X == 0, held & PRESCRIBED_Y == 0], axis=1).ravel()
        self.free &= self.mass > 0

    def dofs(self, body_id, nodes):
        """Global DOFs (..., 2 k) of ``nodes`` (..., k) of body ``body_id``: x, y per node."""
        g = 2 * (self.offset[body_id] + np.asarray(nodes, dtype=np.int64))
        return np.stack([g, g + 1], axis=-1).reshape(*g.shape[:-1], -1)


def _elements(scene):
    """Per element its DOFs (M, 6), tangent stiffness K_e and viscosity C_e (M, 6, 6)."""
    dofs, K, C = [], [], []
    for i, b in scene.bodies.items():
        t, m = scene.tris[i], b.material
        x = scene.pos[i][t]                                        # (M, 3, 2)
        xj, xk = x[:, [1, 2, 0]], x[:, [2, 0, 1]]
        area = _signed_areas(scene.pos[i], t)
        grad = np.stack([xj[..., 1] - xk[..., 1], xk[..., 0] - xj[..., 0]], axis=-1) / (2 * area[:, None, None])
        B = np.zeros((len(t), 3, 6))
        B[:, 0, 0::2], B[:, 1, 1::2] = grad[..., 0], grad[..., 1]
        B[:, 2, 0::2], B[:, 2, 1::2] = grad[..., 1], grad[..., 0]
        lam, mu = _fdem_kernels.lame_constants(m.young, m.poisson, m.planeStress)
        D = np.array([[lam + 2 * mu, lam, 0], [lam, lam + 2 * mu, 0], [0, 0, mu]])
        V = np.diag([m.damping, m.damping, m.damping / 2])
        K.append(area[:, None, None] * np.einsum("mai,ab,mbj->mij", B, D, B))
        C.append(area[:, None, None] * np.einsum("mai,ab,mbj->mij", B, V, B))
        dofs.append(scene.dofs(i, t))
    return np.concatenate(dofs), np.concatenate(K), np.concatenate(C)


# The Simpson points' separations d_A = x0 - x3, d_m, d_B = x1 - x2 as weights of the joint's 4 nodes,
# and per point (w_k / h0) c_k c_k^T: a point of stiffness k per length adds h0 k (w_k / h0) c_k c_k^T
# (x) (its 2 x 2 frame stiffness) to the joint's K.
_SEPARATIONS = np.array([[1.0, 0, 0, -1], [0.5, 0.5, -0.5, -0.5], [0, 1.0, -1, 0]])
_POINT_WEIGHTS = np.einsum("k,ka,kb->kab", [1 / 6, 2 / 3, 1 / 6], _SEPARATIONS, _SEPARATIONS)


def _joints(scene):
    """Per intact joint its DOFs (J, 8) and stiffness (J, 8, 8): at each Simpson point P_f n n^T +
    (P_f + P_s') e1 e1^T in the current frame (h0 cancels: P_f / h0 per length over weights summing
    to h0), P_s' = P_s where the point is in compression now and the law has friction, else 0."""
    dofs, K = [], []
    for i, b in scene.bodies.items():
        s = b.shape
        if not s.jointCount:
            continue
        nodes = _array(s, "joints", np.int32, 4)
        broken = _array(s, "jointBroken", np.int32)
        if len(broken) == len(nodes):  # before the first step the array may be empty: all intact
            nodes = nodes[broken == 0]
        x = scene.pos[i][nodes]                                   # (J, 4, 2)
        e = (x[:, 1] + x[:, 2] - x[:, 0] - x[:, 3]) / 2
        e1 = e / np.linalg.norm(e, axis=1)[:, None]
        n = np.stack([-e1[:, 1], e1[:, 0]], axis=1)
        law, m = s.jointLaw, b.material
        friction = m.shearPenalty > 0 and (m.friction > 0 or law.frictionAngle > 0)
        opening = np.einsum("ka,jac,jc->jk", _SEPARATIONS, x, n)  # (J, 3)
        shear = law.penalty + np.where(friction & (opening < 0), m.shearPenalty, 0.0)
        frames = (law.penalty * np.einsum("ja,jb->jab", n, n)[:, None]
                  + shear[:, :, None, None] * np.einsum("ja,jb->jab", e1, e1)[:, None])  # (J, 3, 2, 2)
        K.append(np.einsum("kpq,jkab->jpaqb", _POINT_WEIGHTS, frames).reshape(-1, 8, 8))
        dofs.append(scene.dofs(i, nodes))
    if not dofs:
        return np.zeros((0, 8), dtype=np.int64), np.zeros((0, 8, 8))
    return np.concatenate(dofs), np.concatenate(K)


def _contacts(scene):
    """Per overlapping pair of the contact tables its DOFs (P, 12) and stiffness (P, 12, 12): the
    normal P_n / S_d grad S grad S^T, and the shear spring P_s q q^T where friction acts and the pair
    sticks (a sliding pair, |F_s| at its cap mu F_n, F_n = P_n S |grad S| / S_d, has no tangent in
    slip: its spring follows)."""
    dofs, K = [], []
    areas = {}
    for i1, i2, table in pair_tables():
        if not len(table.elements1):
            continue
        b1, b2 = scene.bodies[i1], scene.bodies[i2]
        for i in (i1, i2):
            if i not in areas:
                areas[i] = _signed_areas(_array(scene.bodies[i].shape, "refPos", columns=2), scene.tris[i])
        e1, e2 = np.array(table.elements1, dtype=np.int64), np.array(table.elements2, dtype=np.int64)
        pn = min(b1.material.normalPenalty, b2.material.normalPenalty)
        ps = min(b1.material.shearPenalty, b2.material.shearPenalty)
        mu = table.friction if table.friction >= 0 else min(b1.material.friction, b2.material.friction)
        shear = np.abs(np.array(table.shear)) if len(table.shear) == len(e1) else np.zeros(len(e1))
        t1, t2 = scene.tris[i1][e1], scene.tris[i2][e2]
        x1, x2 = scene.pos[i1][t1], scene.pos[i2][t2]
        rows = []
        for c, t in zip(x1, x2):  # the overlap kernel, one pair a call (no batch gives P's shape functions)
            r = _fdem_kernels.triangle_overlap(c, t)
            tangent = np.asarray(r["tangent"])
            rows.append((r["area"], np.linalg.norm(r["grad"]),
                         np.concatenate([np.ravel(r["dS_dx_con"]), np.ravel(r["dS_dx_tar"])]),
                         np.concatenate([np.outer(r["N_con"], tangent).ravel(), -np.outer(r["N_tar"], tangent).ravel()])))
        area, grad_norm = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
        hit = area > 0
        if not hit.any():
            continue
        g, q = np.array([r[2] for r in rows])[hit], np.array([r[3] for r in rows])[hit]
        sd = (areas[i1][e1[hit]] + areas[i2][e2[hit]]) / 2
        normal = pn * area[hit] * grad_norm[hit] / sd
        sticks = (shear[hit] < 0.99 * mu * normal) if mu > 0 and ps > 0 else np.zeros(len(sd), dtype=bool)
        K.append((pn / sd)[:, None, None] * np.einsum("pa,pb->pab", g, g)
                 + (ps * sticks)[:, None, None] * np.einsum("pa,pb->pab", q, q))
        dofs.append(np.concatenate([scene.dofs(i1, t1[hit]), scene.dofs(i2, t2[hit])], axis=1))
    if not dofs:
        return np.zeros((0, 12), dtype=np.int64), np.zeros((0, 12, 12))
    return np.concatenate(dofs), np.concatenate(K)


class _Operator:
    """M^-1/2 A M^-1/2 over the free DOFs, A the sum of per-item blocks (dofs (n, k), blocks (n, k, k))."""

    def __init__(self, scene, parts):
        self.parts = [(d, b) for d, b in parts if len(d)]
        self.size = len(scene.mass)
        self.free = np.flatnonzero(scene.free)
        self.scale = 1 / np.sqrt(scene.mass[self.free])

    def __call__(self, u):
        full = np.zeros(self.size)
        full[self.free] = u * self.scale
        out = np.zeros(self.size)
        for d, b in self.parts:
            out += np.bincount(d.ravel(), weights=np.einsum("nij,nj->ni", b, full[d]).ravel(), minlength=self.size)
        return out[self.free] * self.scale


def _largest_eigenpair(apply, n, start=None, steps=LANCZOS_STEPS, tol=TOLERANCE):
    """(an upper estimate of the largest eigenvalue, its unit Ritz vector) of the symmetric PSD
    operator ``apply`` on R^n: the top Ritz value of Lanczos (full reorthogonalisation; from ``start``,
    default a fixed random vector), which approaches the top eigenvalue from below, plus its residual norm, within which an
    eigenvalue lies."""
    m = min(steps, n)
    Q = np.empty((m + 1, n))
    v = np.random.default_rng(0).standard_normal(n) if start is None else start
    Q[0] = v / np.linalg.norm(v)
    alpha, beta = [], []
    for k in range(m):
        w = apply(Q[k])
        alpha.append(float(Q[k] @ w))
        basis = Q[:k + 1]
        w -= basis.T @ (basis @ w)
        w -= basis.T @ (basis @ w)  # twice: enough to keep the basis orthogonal in double precision
        b = float(np.linalg.norm(w))
        theta, y = np.linalg.eigh(np.diag(alpha) + np.diag(beta, 1) + np.diag(beta, -1))
        residual = abs(b * y[-1, -1])
        if residual <= tol * abs(theta[-1]) or k == m - 1:
            ritz = basis.T @ y[:, -1]
            return float(theta[-1]) + residual, ritz / np.linalg.norm(ritz)
        beta.append(b)
        Q[k + 1] = w / b


def _damped_step(stiffness, viscosity, n, shift=0.0, iterations=8):
    """The largest h with lambda_max(h^2 A + 2 h B) <= 4, A = stiffness + shift I, B = viscosity (both
    M^-1/2 . M^-1/2 over the n free DOFs; shift: an omega^2 added to every mode), and omega_max.

    Central differences with the viscous force of the lagged velocity (x_n - x_{n-1}) / h are the
    centred scheme with the mass I - h B / 2, whose energy (x_{n+1} - x_n)^T (I - h B / 2 - h^2 A / 4)
    (x_{n+1} - x_n) + h^2 |x_n + x_{n+1}|_A^2 / 4 never grows: stable where that matrix is positive,
    i.e. lambda_max(h^2 A + 2 h B) < 4. For one mode (omega^2, gamma) this is h = (2 / omega)
    (sqrt(1 + xi^2) - xi), xi = gamma / (2 omega), the elements' own step's formula with the
    gamma of each mode instead of the largest one.
    h from the undamped step down: each top vector v of h^2 A + 2 h B gives the h where its
    quadratic h^2 v.Av + 2 h v.Bv reaches 4, which is above the answer and below the h before (mu(h)
    is convex and grows with h), and the last is scaled by 4 / mu(h) if mu(h) > 4 (mu(s h) <= s mu(h)
    for s <= 1), so that the step returned is inside the estimate."""
    def A(u):
        return stiffness(u) + shift * u
    omega2, v = _largest_eigenpair(A, n)
    if not omega2 > 0:
        gamma, _ = _largest_eigenpair(viscosity, n)
        return (2 / gamma if gamma > 0 else math.inf), 0.0
    h = 2 / math.sqrt(omega2)
    for _ in range(iterations):
        _, v = _largest_eigenpair(lambda u: h * h * A(u) + 2 * h * viscosity(u), n, v)
        a, b = float(v @ A(v)), float(v @ viscosity(v))
        h_next = 4 / (b + math.sqrt(b * b + 4 * a)) if a > 0 else 2 / b
        converged = h - h_next <= 1e-6 * h
        h = min(h, h_next)
        if converged:
            break
    mu, _ = _largest_eigenpair(lambda u: h * h * A(u) + 2 * h * viscosity(u), n, v)
    return h * min(1.0, 4 / mu), math.sqrt(omega2)


def _contact_linearised():
    """(whether the scene's contact law is one this module linearises: energy-conserving, per-pair
    potential; whether there is a contact law at all)."""
    law = next((e for e in O.engines if isinstance(e, FDemMeshContact)), None)
    if law is None:
        return True, False
    return law.law == "energy" and law.potential == "pair", True


def linearised_step(contact_bound=math.inf):
    """``{'dt', 'omega', 'contact_pairs', 'contacts'}``: the critical step [s] of the current state
    (see the module's doc), its undamped omega_max [1/s], the number of overlapping element pairs
    linearised, and how contacts entered: 'linearised', 'bound' (a law not linearised here:
    ``contact_bound`` [s], its worst-case step, adds (2 / contact_bound)^2 to every omega^2) or
    'none'. dt is +inf where no DOF moves."""
    scene = _Scene()
    elements, elements_k, elements_c = _elements(scene)
    parts = [(elements, elements_k), _joints(scene)]
    linearised, has_law = _contact_linearised()
    contacts, pairs, shift = "none", 0, 0.0
    if has_law and linearised:
        parts.append(_contacts(scene))
        contacts, pairs = "linearised", len(parts[-1][0])
    elif has_law and math.isfinite(contact_bound):
        contacts, shift = "bound", (2 / contact_bound) ** 2
    stiffness = _Operator(scene, parts)
    n = len(stiffness.free)
    if n == 0:
        return {"dt": math.inf, "omega": 0.0, "contact_pairs": pairs, "contacts": contacts}
    dt, omega = _damped_step(stiffness, _Operator(scene, [(elements, elements_c)]), n, shift)
    return {"dt": dt, "omega": omega, "contact_pairs": pairs, "contacts": contacts}
