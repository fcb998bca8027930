# Tests of Munjiza's potential contact (kernels/Munjiza.hpp) through the _fdem_kernels binding.
# Reference numbers: doc/notes/algorithms.md, part B (vectors B-1..B-4; B-4 on A-8's punch).
# Independent references used here: the area form p int_S (grad phi_C - grad phi_T) dA from the
# overlap areas of kernels/Overlap.hpp with the sub-triangles, a dense numerical quadrature along the
# edges (numpy), and finite differences of the energy p int_S phi dA (clipping, another code path).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import _fdem_kernels as K
from kernel_helpers import (assert_printed, cross, draw_pairs, edge_frame, make_tri, moment, pair_strategy, pair_triangles,
                            printed, rot, sensitivity, tri_area)

U = np.finfo(float).eps
T1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
Z = np.zeros((3, 2))
H0 = np.zeros((2, 3))


# ---------------------------------------------------------------------------------------------
# helpers


def pas(C, T, p=1.0):
    return K.munjiza_pass(np.asarray(C, float), np.asarray(T, float), p)


def contact(C, T, vC=Z, vT=Z, p=1.0, pt=0.0, mu=0.0, slide=H0, dt=0.0):
    return K.munjiza_contact(np.asarray(C, float), np.asarray(T, float), np.asarray(vC, float), np.asarray(vT, float), p, pt, mu, np.asarray(slide, float), dt)


def bary(Y, x):
    """Barycentric coordinates of the points x (..., 2) in triangle Y (numpy reference)."""
    a = 2 * tri_area(Y)
    return np.stack([cross(Y[(d + 1) % 3] - x, Y[(d + 2) % 3] - x) / a for d in range(3)], axis=-1)


def grad_lambda(Y):
    """Gradients of the three barycentric coordinates of Y (3x2): -R(opposite edge)/(2A)."""
    a = 2 * tri_area(Y)
    out = np.zeros((3, 2))
    for d in range(3):
        e = Y[(d + 2) % 3] - Y[(d + 1) % 3]
        out[d] = np.array([-e[1], e[0]]) / a
    return out


def area_form(C, T, p=1.0):
    """-p int_S grad phi_T dA (the first pass's resultant on C) from the overlap areas of C with the
    sub-triangles (centroid, T_j, T_j+1), where phi_T = 3 lambda_{j+2}."""
    G = T.mean(0)
    gl = grad_lambda(T)
    f = np.zeros(2)
    for j in range(3):
        sub = np.array([G, T[j], T[(j + 1) % 3]])
        f -= p * K.triangle_overlap(C, sub)["area"] * 3 * gl[(j + 2) % 3]
    return f


def area_form_error(C, T, p=1.0):
    """Rounding bound of area_form: each clipped area is a few shoelace terms of vertices within L of
    the local origin, so it carries ~u L^2 (L the largest edge of the pair), times 3 |grad lambda|,
    which is 1/height: large when T is small or a sliver."""
    L = max(np.linalg.norm(X[(k + 1) % 3] - X[k]) for X in (C, T) for k in range(3))
    return 64 * U * p * L * L * 3 * np.linalg.norm(grad_lambda(T), axis=1).sum()


def quadrature_pass(X, Y, p=1.0, n=100001):
    """Nodal forces of one pass by the trapezoidal rule on n points per edge: phi is piecewise linear
    with a few kinks, so the error is O(1/n^2) per kink."""
    con, tar = np.zeros((3, 2)), np.zeros((3, 2))
    for k in range(3):
        A, B = X[k], X[(k + 1) % 3]
        # a coarse scan finds the support, which is then sampled with n points (a small overlap on a
        # long edge would otherwise fall between samples)
        s = np.linspace(0.0, 1.0, n)
        inside = np.flatnonzero(bary(Y, (1 - s)[:, None] * A + s[:, None] * B).min(1) > 0)
        if len(inside) == 0:
            continue
        s = np.linspace(s[max(inside[0] - 1, 0)], s[min(inside[-1] + 1, n - 1)], n)
        x = (1 - s)[:, None] * A + s[:, None] * B
        lam = bary(Y, x)
        phi = 3 * np.maximum(0.0, lam.min(1))
        nL = np.array([B[1] - A[1], A[0] - B[0]])
        con[k] -= p * np.trapz(phi * (1 - s), s) * nL
        con[(k + 1) % 3] -= p * np.trapz(phi * s, s) * nL
        for d in range(3):
            tar[d] += p * np.trapz(phi * lam[:, d], s) * nL
    return con, tar


def energy(C, T, p=1.0):
    return contact(C, T, p=p)["energy"]


# ---------------------------------------------------------------------------------------------
# vectors of notes B, every number as printed there (p = 1)

B1_C = np.array([[0.2, -0.5], [0.6, -0.5], [0.4, 0.1]])  # the A-3 tip, in target T1


def test_B1_tip():
    r = pas(B1_C, T1)
    assert_printed(r["resultant"], ["0", "-0.0100"])
    np.testing.assert_allclose(r["resultant"], area_form(B1_C, T1), rtol=0, atol=8 * U)
    f = contact(B1_C, T1)
    assert_printed(f["forces_con"].sum(0), ["0", "-0.018333"])
    assert_printed(f["Fn"], ["0", "-0.018333"])
    assert_printed(f["forces_con"], ["0.000833", "-0.000972", "-0.000833", "-0.000972", "0", "-0.016389"])
    assert_printed(f["forces_tar"], ["-0.000333", "0.010333", "0.000333", "0.007333", "0", "0.000667"])
    # exact values: pass 1 is 3y on C's two tip edges, pass 2 a tent of height 1/4 and base 1/15 on T's base
    np.testing.assert_allclose(f["Fn"], [0, -0.01 - 1 / 120], rtol=0, atol=8 * U)
    F = np.vstack([f["forces_con"], f["forces_tar"]])
    X = np.vstack([B1_C, T1])
    assert np.abs(F.sum(0)).max() <= 8 * U * np.abs(F).sum()
    assert abs(moment(X, F, np.zeros(2))) <= 8 * U * np.abs(F).sum()
    assert np.all(f["Ft"] == 0) and f["slip_work"] == 0


def test_B2_translated_copy():
    C = T1 + 0.25
    assert_printed(pas(C, T1)["resultant"], ["0.28125", "0.28125"])
    assert_printed(contact(C, T1)["Fn"], ["0.46875", "0.46875"])
    np.testing.assert_allclose(pas(C, T1)["resultant"], area_form(C, T1), rtol=0, atol=8 * U)


def b3_pair(xc, depth=0.03):
    T = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, math.sqrt(3) / 2]])
    h = 0.5 * math.sqrt(3) / 2
    C = np.array([[xc - 0.25, depth - h], [xc + 0.25, depth - h], [xc, depth]])
    return C, T


def angle(F):
    return math.degrees(math.atan2(F[1], F[0]))


@pytest.mark.parametrize("xc", [0.1, 0.2, 0.35, 0.5, 0.65, 0.9])
def test_B3_direction_away_from_the_corners(xc):
    C, T = b3_pair(xc)
    F = contact(C, T)["Fn"]
    assert printed(np.linalg.norm(F), "3.600e-3") and printed(angle(F), "-90.000")
    # the EC law of notes A on the same pair
    Sd = (tri_area(C) + tri_area(T)) / 2
    e = K.ec_contact_forces(C, T, Z, Z, 1.0, 0.0, 0.0, Sd, 0.0, 0.0, "paper")["forces_con"].sum(0)
    assert printed(np.linalg.norm(e), "6.6511e-5") and printed(angle(e), "-90")


def test_B3_direction_near_a_corner():
    F = contact(*b3_pair(0.02))["Fn"]
    assert printed(np.linalg.norm(F), "2.539e-3") and printed(angle(F), "-105.15")
    # the mirror image about x = 1/2 (to rounding: the mirrored inputs are not exact)
    Fm = contact(*b3_pair(0.98))["Fn"]
    assert np.linalg.norm(Fm) == pytest.approx(np.linalg.norm(F), rel=1e-12)
    assert angle(Fm) == pytest.approx(-180 - angle(F), abs=1e-9)
    # -90 to rounding as soon as S lies in the bottom sub-triangle: the tip (xc, 0.03) under the
    # sub-triangle boundary y = x/sqrt(3), i.e. xc > 0.03 sqrt(3) = 0.05196
    F = contact(*b3_pair(0.053))["Fn"]
    assert abs(F[0]) <= 16 * U * abs(F[1]) and printed(np.linalg.norm(F), "3.600e-3")
    F = contact(*b3_pair(0.051))["Fn"]
    assert abs(F[0]) > 1e-9 * abs(F[1])


def punch(offset, h, diagonal, depth=0.05, x0=-20.0, x1=40.0):
    """[S] section 3.3 / notes A-8: a 10 x 10 block split by its diagonals into 4 triangles, pushed
    `depth` into a strip of structured right triangles of size h (two rows; cells split by one
    diagonal, either way)."""
    a, b = np.array([offset, -depth]), np.array([offset + 10, -depth])
    c, e = np.array([offset + 10, 10 - depth]), np.array([offset, 10 - depth])
    m = (a + c) / 2
    block = [np.array([a, b, m]), np.array([b, c, m]), np.array([c, e, m]), np.array([e, a, m])]
    target = []
    for j in range(2):
        for i in range(int(round((x1 - x0) / h))):
            x, y = x0 + i * h, -(j + 1) * h
            p00, p10, p11, p01 = np.array([x, y]), np.array([x + h, y]), np.array([x + h, y + h]), np.array([x, y + h])
            if diagonal:
                target += [np.array([p00, p10, p11]), np.array([p00, p11, p01])]
            else:
                target += [np.array([p00, p10, p01]), np.array([p10, p11, p01])]
    return block, target


@pytest.mark.parametrize("h,text,offsets", [(2.0, "1.0117", (0.0, 1.0, 0.37)), (2.5, "0.8735", (0.0, 1.25, 0.37)), (5.0, "0.5893", (0.0, 2.5, 0.37))])
def test_B4_flat_punch(h, text, offsets):
    for diagonal in (True, False):
        for off in offsets:
            block, target = punch(off, h, diagonal)
            F = np.zeros(2)
            for C in block:
                for T in target:
                    F += contact(C, T)["Fn"]
            # the block's face spans a whole number of periods h of the strip: no offset dependence
            assert printed(F[1], text), (h, diagonal, off, F)
            assert abs(F[0]) <= 1e-14


# ---------------------------------------------------------------------------------------------
# independent references on random pairs

NPAR = 14
KINDS = ["generic", "sliver_c", "sliver_t", "vertex_edge", "small", "contained", "container"]


def build_pair(kind, u):
    """Contactor and target from NPAR uniforms in [0, 1]; T has edges of order 1 around the origin.
    Slivers: apex height 10^(-2 - 3 u); small and contained contactors: size 10^(-2.5 + 1.5 u[3])."""
    C, T, sizeC = pair_triangles(u, sliver_c=3 if kind == "sliver_c" else 0, sliver_t=3 if kind == "sliver_t" else 0,
                                 small=kind in ("small", "contained"))
    if kind in ("vertex_edge", "small"):
        i, j, e, inward = edge_frame(T, u)
        if kind == "vertex_edge":
            target = T[j] + (0.02 + 0.96 * u[13]) * e + 0.05 * (u[10] - 0.3) * inward
            C = C + (target - C[i])
        else:
            C = C + (T[j] + (0.02 + 0.96 * u[13]) * e + 0.3 * sizeC * (u[10] - 0.5) * inward - C.mean(0))
    if kind == "contained":  # C inside T: at the centroid of T, scaled below its inradius
        C = make_tri(0.0, 0.0, 1.0, 2 * math.pi * u[4], 0.5, math.sqrt(3) / 2)
        C = T.mean(0) + 0.5 * (2 * tri_area(T) / np.sum(np.linalg.norm(T - np.roll(T, -1, 0), axis=1))) * (C - C.mean(0))
    if kind == "container":  # T inside C
        C, T = 4 * (T - T.mean(0)) + T.mean(0) + 0.1 * (u[7] - 0.5), T
    return C, T


pair_params = pair_strategy(KINDS, NPAR)


def random_pairs(n, seed, kinds=KINDS, touching=True):
    """n pairs (cycling through `kinds`) with a nonzero normal force unless not `touching`."""
    return draw_pairs(build_pair, NPAR, n, seed, kinds, lambda C, T: not touching or np.abs(contact(C, T)["Fn"]).max() > 0)


def test_pass_matches_quadrature_and_area_form():
    for C, T in random_pairs(24, 5, kinds=["generic", "sliver_c", "vertex_edge", "small", "contained"]):
        for X, Y in ((C, T), (T, C)):
            r = pas(X, Y)
            con, tar = quadrature_pass(X, Y)
            scale = np.abs(con).max() + np.abs(tar).max() + 1e-300
            np.testing.assert_allclose(r["forces_con"], con, rtol=0, atol=1e-8 * scale)
            np.testing.assert_allclose(r["forces_tar"], tar, rtol=0, atol=1e-8 * scale)
            np.testing.assert_allclose(r["resultant"], area_form(X, Y), rtol=0, atol=64 * U * scale + area_form_error(X, Y))


def test_both_passes_are_the_area_form():
    """f_C = p int_S (grad phi_C - grad phi_T) dA."""
    # (small and sliver triangles: covered pass by pass above; here the reference's bound would be loose)
    for C, T in random_pairs(20, 6, kinds=["generic", "vertex_edge", "contained", "container"]):
        F = contact(C, T)["Fn"]
        tol = 64 * U * np.abs(F).max() + area_form_error(C, T) + area_form_error(T, C)
        np.testing.assert_allclose(F, area_form(C, T) - area_form(T, C), rtol=0, atol=tol)
        assert tol <= 1e-7 * np.abs(F).max()  # still a sharp check


def balance_scale(C, T, f):
    """Size of the terms the six nodal forces are summed from: each contactor edge's normal force
    p L (IA + IB) and tangential force, times the shape-function weights |lambda_d| at its ends (large
    where a node lies far outside the other triangle)."""
    s = np.abs(np.vstack([f["forces_con"], f["forces_tar"]])).sum()
    for q, (X, Y) in enumerate(((C, T), (T, C))):
        lam = np.abs(bary(Y, X)).sum(1)
        for k in range(3):
            w = 1 + lam[k] + lam[(k + 1) % 3]
            s += w * (f["edge_Fn"][q, k] + abs(f["edge_Ft"][q, k]))
    return s


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pair_params, st.lists(st.floats(-1, 1, allow_nan=False), min_size=18, max_size=18))
def test_total_force_and_moment_vanish(kp, r):
    kind, u = kp
    C, T = build_pair(kind, np.array(u))
    vC, vT = np.array(r[:6]).reshape(3, 2), np.array(r[6:12]).reshape(3, 2)
    slide = 1e-3 * np.array(r[12:]).reshape(2, 3)
    f = contact(C, T, vC, vT, p=1e10, pt=5e9, mu=0.4, slide=slide, dt=1e-3)
    F = np.vstack([f["forces_con"], f["forces_tar"]])
    assert np.all(np.isfinite(F)) and f["valid"]
    X = np.vstack([C, T])
    s = balance_scale(C, T, f)
    assert np.abs(F.sum(0)).max() <= 16 * U * s
    # the moment rests on sum_d lambda_d(A) x_d = A; barycentric() makes the weights sum to 1, so the
    # rounding is ~u |lambda| |x| per term, which s (weighted by |lambda|) times the lever arm covers
    size = np.ptp(X, axis=0).max()
    for p in (X.mean(0), np.zeros(2), np.array([37.0, -250.0])):
        assert abs(moment(X, F, p)) <= 16 * U * s * (size + np.abs(X - p).max())
    # the resultants on C add up to the nodal forces on C
    np.testing.assert_allclose(f["Fn"] + f["Ft"], f["forces_con"].sum(0), rtol=0, atol=16 * U * s)


def test_action_reaction_and_roles():
    """Swapping the roles of C and T swaps the passes: same nodal forces, history rows swapped."""
    rng = np.random.default_rng(3)
    for C, T in random_pairs(30, 8):
        vC, vT = rng.standard_normal((3, 2)), rng.standard_normal((3, 2))
        slide = 1e-3 * rng.standard_normal((2, 3))
        a = contact(C, T, vC, vT, p=1e9, pt=1e9, mu=0.3, slide=slide, dt=1e-4)
        b = contact(T, C, vT, vC, p=1e9, pt=1e9, mu=0.3, slide=slide[::-1], dt=1e-4)
        s = balance_scale(C, T, a)
        np.testing.assert_allclose(a["forces_con"], b["forces_tar"], rtol=0, atol=64 * U * s)
        np.testing.assert_allclose(a["forces_tar"], b["forces_con"], rtol=0, atol=64 * U * s)
        np.testing.assert_allclose(a["slide"], b["slide"][::-1], rtol=1e-9, atol=1e-18)
        np.testing.assert_allclose(a["Fn"], -b["Fn"], rtol=0, atol=64 * U * s)
        assert a["energy"] == pytest.approx(b["energy"], rel=1e-12, abs=1e-300)
        # pass level: the target takes exactly the opposite resultant
        r = pas(C, T)
        lam = np.abs(bary(T, C)).sum(1)
        L = np.linalg.norm(np.roll(C, -1, 0) - C, axis=1)
        w = sum(L[k] * r["I"][k].sum() * (1 + lam[k] + lam[(k + 1) % 3]) for k in range(3))
        np.testing.assert_allclose(r["forces_tar"].sum(0), -r["resultant"], rtol=0, atol=16 * U * w)


def outputs(C, T):
    f = contact(C, T, vC=np.array([[0.1, 0.2], [0.0, 0.3], [-0.1, 0.1]]), p=1.0, pt=0.5, mu=0.3, slide=0.01 * np.ones((2, 3)), dt=0.01)
    return np.concatenate([[f["energy"]], f["forces_con"].ravel(), f["forces_tar"].ravel(), f["slide"].ravel()])


def test_translation_invariance_far_away():
    """Shift by 1e6 m. The inputs themselves are rounded to ulp(1e6)/2 = 5.8e-11 m, so:
    (a) on the same rounded inputs C' = fl(C + s) - s (exact by Sterbenz), the kernel must add
        nothing: it works relative to T[0], and those differences are exact either way;
    (b) against the original inputs the change is bounded by the sensitivity of each output
        (measured by perturbation) times that input rounding."""
    s = np.array([1e6, -1e6])
    rnd = np.spacing(1e6) / 2
    for C, T in random_pairs(30, 9, kinds=["generic", "vertex_edge", "small", "contained"]):
        Cs, Ts = C + s, T + s
        Cr, Tr = Cs - s, Ts - s
        far, near, orig = outputs(Cs, Ts), outputs(Cr, Tr), outputs(C, T)
        ref = np.abs(near).max()
        np.testing.assert_allclose(far, near, rtol=0, atol=8 * U * ref)
        kappa = sensitivity(outputs, C, T, 1e-7)
        np.testing.assert_allclose(orig, near, rtol=0, atol=4 * kappa * rnd + 8 * U * ref)


@settings(max_examples=150, deadline=None)
@given(pair_params, st.floats(0, 2 * math.pi), st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
def test_rotation_invariance(kp, ang, about):
    """Rotating both triangles rotates the nodal forces and keeps the energy. The rotated inputs are
    rounded to ~4u|x|; the tolerance is the measured sensitivity of the outputs times that rounding."""
    kind, u = kp
    C, T = build_pair(kind, np.array(u))
    about = np.array(about)
    Cr, Tr = rot(C, ang, about), rot(T, ang, about)
    fa, fb = contact(C, T), contact(Cr, Tr)
    Rm = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])

    def out(X, Y):
        f = contact(X, Y)
        return np.concatenate([[f["energy"]], f["forces_con"].ravel(), f["forces_tar"].ravel()])

    a, b = out(C, T), out(Cr, Tr)
    a[1:] = (a[1:].reshape(-1, 2) @ Rm.T).ravel()
    feature = min(2 * tri_area(X) / max(np.linalg.norm(X - np.roll(X, -1, 0), axis=1)) for X in (C, T))
    kappa = max(sensitivity(out, X, Y, 1e-4 * feature) for X, Y in ((C, T), (Cr, Tr)))
    delta = 4 * U * (np.abs(np.vstack([C, T])).max() + np.abs(about).max())
    s = max(balance_scale(C, T, fa), balance_scale(Cr, Tr, fb))
    tol = 8 * kappa * delta + 32 * U * s + 1e-300
    assert np.abs(a - b).max() <= tol


def test_quarter_turns_are_exact():
    Rq = np.array([[0.0, -1.0], [1.0, 0.0]])
    for C, T in random_pairs(20, 12):
        a, b = contact(C, T), contact(C @ Rq.T, T @ Rq.T)  # exact inputs; T[0] turns with them
        s = balance_scale(C, T, a)
        np.testing.assert_allclose(a["forces_con"] @ Rq.T, b["forces_con"], rtol=0, atol=8 * U * s)
        np.testing.assert_allclose(a["forces_tar"] @ Rq.T, b["forces_tar"], rtol=0, atol=8 * U * s)


# ---------------------------------------------------------------------------------------------
# degenerate configurations


def test_zero_force_without_overlap():
    cases = [T1 + [2.0, 0.0],  # apart
             T1 + [1.0 + 1e-12, 0.0],  # a hair from touching T1's vertex (1, 0)
             np.array([[0.6, 0.6], [1.0, 0.5], [0.5, 1.0]]),  # inside T1's bounding box, outside T1
             np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 0.0]])]  # sharing T1's base from below
    for C in cases:
        assert tri_area(C) > 0
        f = contact(C, T1, vC=np.ones((3, 2)), p=1e9, pt=1e9, mu=0.5, slide=np.full((2, 3), 1e-3), dt=1e-6)
        assert np.all(f["forces_con"] == 0) and np.all(f["forces_tar"] == 0), C
        assert np.all(f["slide"] == 0) and f["slip_work"] == 0 and f["energy"] == 0
        r = pas(C, T1)
        assert np.all(r["forces_con"] == 0) and np.all(r["forces_tar"] == 0)


def test_identical_triangles_give_zero_force():
    """Each edge lies on the other triangle's boundary, where its potential vanishes."""
    f = contact(T1, T1)
    assert np.abs(f["forces_con"]).max() <= 8 * U and np.abs(f["forces_tar"]).max() <= 8 * U
    # int_T phi_T dA = A/3: on each sub-triangle (area A/3) phi = 3 lambda, which is 1/9 at its centroid
    assert f["energy"] == pytest.approx(2 * tri_area(T1) / 3, rel=1e-14)


def test_containment():
    """C inside T: the first pass sees all of C's edges, the second nothing. No NaN, balanced, and
    equal to the area form; the force pushes C towards T's nearest edge."""
    C = 0.2 * T1 + 0.2  # notes A-4
    f = contact(C, T1)
    r1, r2 = pas(C, T1), pas(T1, C)
    assert np.all(np.isfinite(f["forces_con"])) and np.all(np.isfinite(f["forces_tar"]))
    assert np.all(r2["forces_con"] == 0) and np.all(r2["forces_tar"] == 0) and not r2["active"].any()
    assert r1["active"].all()
    np.testing.assert_allclose(f["Fn"], area_form(C, T1), rtol=0, atol=8 * U)
    np.testing.assert_allclose(f["Fn"], r1["resultant"], rtol=0, atol=8 * U)
    assert f["Fn"][0] < 0 and f["Fn"][1] < 0  # towards the legs x = 0, y = 0 (C is near the corner)
    F = np.vstack([f["forces_con"], f["forces_tar"]])
    assert np.abs(F.sum(0)).max() <= 8 * U * np.abs(F).sum()
    # T inside a large C: the same with the roles swapped
    g = contact(6 * T1 - [1.0, 2.0], T1)
    assert np.all(np.isfinite(g["forces_con"])) and np.abs(g["Fn"]).max() > 0


def test_invalid_triangles_give_nothing():
    cw = T1[::-1] + 0.25
    line = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    for C, T in ((cw, T1), (T1 + 0.25, T1[::-1]), (line, T1), (T1, line)):
        f = contact(C, T, vC=np.ones((3, 2)), pt=1.0, mu=1.0, dt=1.0)
        assert not f["valid"]
        assert np.all(f["forces_con"] == 0) and np.all(f["forces_tar"] == 0) and f["energy"] == 0


# ---------------------------------------------------------------------------------------------
# energy: a potential for rigid motions, not for the nodal forces of deforming triangles


def fd(fun, x, h):
    return (fun(x + h) - fun(x - h)) / (2 * h)


def test_energy_is_the_potential_of_rigid_motions():
    h = 1e-6
    for C, T in random_pairs(12, 13, kinds=["generic", "vertex_edge", "small", "contained"]):
        f = contact(C, T)
        for X, move_c in ((C, True), (T, False)):
            F = (f["forces_con"] if move_c else f["forces_tar"]).sum(0)
            M = moment(X, f["forces_con"] if move_c else f["forces_tar"], X.mean(0))
            for c in range(2):
                d = np.zeros(2)
                d[c] = 1.0
                e = (lambda t: energy(C + t * d, T)) if move_c else (lambda t: energy(C, T + t * d))
                assert -fd(e, 0.0, h) == pytest.approx(F[c], abs=1e-7 * np.abs(F).max())
            e = (lambda t: energy(rot(C, t, C.mean(0)), T)) if move_c else (lambda t: energy(C, rot(T, t, T.mean(0))))
            assert -fd(e, 0.0, h) == pytest.approx(M, abs=1e-7 * np.abs(F).max() * 2)


def test_energy_and_the_nodal_forces_of_one_pass():
    """Per pass: the contactor's nodal forces are exactly -dE_pass/dx (moving a node moves its edges
    by the shape function), while the target's differ by the self-equilibrated E_pass grad(lambda_d)
    (moving a target node also deforms phi_T: d lambda_k(x)/dx_d = -lambda_d(x) grad lambda_k)."""
    h = 1e-6
    for C, T in random_pairs(10, 14, kinds=["generic", "vertex_edge", "small"]):
        r = pas(C, T)
        E = r["energy"]
        scale = np.abs(r["forces_con"]).max()
        for i in range(3):
            for c in range(2):
                d = np.zeros((3, 2))
                d[i, c] = 1.0
                dEc = fd(lambda t: pas(C + t * d, T)["energy"], 0.0, h)
                dEt = fd(lambda t: pas(C, T + t * d)["energy"], 0.0, h)
                assert -dEc == pytest.approx(r["forces_con"][i, c], abs=1e-7 * scale)
                assert -dEt == pytest.approx(r["forces_tar"][i, c] - E * grad_lambda(T)[i, c], abs=1e-7 * scale)
        # ... and that difference is not small: the law has no potential for deforming triangles
        assert np.abs(E * grad_lambda(T)).max() > 1e-3 * scale


# ---------------------------------------------------------------------------------------------
# friction (notes B "Friction")

FLAT_C = np.array([[-1.0, -0.05], [1.0, -0.05], [0.0, 1.0]])  # flat base 0.05 into the top of TOP_T
TOP_T = np.array([[-3.0, 0.0], [0.0, -3.0], [3.0, 0.0]])  # CCW, top edge (index 2) on y = 0


def test_flat_edge_sliding_is_coulomb_capped():
    """C slides along +x at 0.01 m/s over T's top face. Per edge the slide grows by v.e dt until the
    friction reaches mu times that edge's normal force (return mapping), as in notes E: with p chosen
    for a 100 N/m normal force on C's base, pt = 1e9, dt = 1e-6, mu = 0.5 the base's force is
    -10, -20, ..., -50 N/m and stays there."""
    base = contact(FLAT_C, TOP_T)["edge_Fn"][0, 0]
    p = 100.0 / base
    v = np.tile([0.01, 0.0], (3, 1))
    slide = H0
    for step, want in enumerate([-10, -20, -30, -40, -50, -50, -50], 1):
        f = contact(FLAT_C, TOP_T, vC=v, p=p, pt=1e9, mu=0.5, slide=slide, dt=1e-6)
        assert f["edge_Fn"][0, 0] == pytest.approx(100.0, rel=1e-13)
        assert f["edge_Ft"][0, 0] == pytest.approx(want, rel=1e-9), step
        # every active edge: |ft| <= mu fn, equality once it slips
        assert np.all(np.abs(f["edge_Ft"]) <= 0.5 * f["edge_Fn"] * (1 + 1e-12))
        # friction opposes the motion, and the total is bounded by mu x the sum of the edge normal forces
        assert f["Ft"][0] < 0
        assert np.linalg.norm(f["Ft"]) <= 0.5 * f["edge_Fn"].sum() * (1 + 1e-12)
        slide = f["slide"]
    for _ in range(15):  # T's top edge carries more normal force: it saturates later
        slide = contact(FLAT_C, TOP_T, vC=v, p=p, pt=1e9, mu=0.5, slide=slide, dt=1e-6)["slide"]
    # slipping: dissipation = sum over the capped edges of mu fn |slip|; now all edges are capped
    # and each slips by (v.e) dt per step
    f = contact(FLAT_C, TOP_T, vC=v, p=p, pt=1e9, mu=0.5, slide=slide, dt=1e-6)
    cap = 0.5 * f["edge_Fn"]
    assert np.allclose(np.abs(f["edge_Ft"]), cap, rtol=1e-12)
    e = [[(FLAT_C[(k + 1) % 3] - FLAT_C[k]) / np.linalg.norm(FLAT_C[(k + 1) % 3] - FLAT_C[k]) for k in range(3)],
         [(TOP_T[(k + 1) % 3] - TOP_T[k]) / np.linalg.norm(TOP_T[(k + 1) % 3] - TOP_T[k]) for k in range(3)]]
    vrel = [0.01, -0.01]  # C's edges see +v, T's edges see C moving at +v, i.e. relative velocity -v
    expect = sum(cap[q, k] * abs(vrel[q] * e[q][k][0]) * 1e-6 for q in range(2) for k in range(3) if cap[q, k] > 0)
    assert f["slip_work"] == pytest.approx(expect, rel=1e-9)
    assert f["spring_energy"] == pytest.approx(sum(c * c / (2 * 1e9) for c in cap.ravel()), rel=1e-9)
    # reversing the motion unloads the spring at once (the stored slide was capped): -50 -> -40
    g = contact(FLAT_C, TOP_T, vC=-v, p=p, pt=1e9, mu=0.5, slide=f["slide"], dt=1e-6)
    assert g["edge_Ft"][0, 0] == pytest.approx(-40.0, rel=1e-9)
    assert g["slip_work"] < f["slip_work"]  # only the short side pieces (cap 0.86 N/m < 6.9 N/m per step) slip
    # no friction without pt or mu
    for pt, mu in ((0.0, 0.5), (1e9, 0.0)):
        h = contact(FLAT_C, TOP_T, vC=v, p=p, pt=pt, mu=mu, slide=slide, dt=1e-6)
        assert np.all(h["Ft"] == 0) and np.all(h["edge_Ft"] == 0) and h["slip_work"] == 0


def test_history_resets_when_an_edge_leaves():
    f = contact(FLAT_C + [0.0, 0.1], TOP_T, vC=np.ones((3, 2)), pt=1e9, mu=0.5, slide=np.full((2, 3), 1e-3), dt=1e-6)
    assert np.all(f["slide"] == 0) and np.all(f["forces_con"] == 0)
    # only the edges inside keep (and advance) their slide
    g = contact(FLAT_C, TOP_T, pt=1.0, mu=1e9, slide=np.full((2, 3), 1e-3), dt=1e-6)
    active = g["edge_Fn"] > 0
    assert np.all(g["slide"][active] == 1e-3) and np.all(g["slide"][~active] == 0)


def corner(tilt, depth=0.02):
    """A corner of C (vertex 2) pushed `depth` into TOP_T's face, the corner's bisector turned by tilt."""
    C = np.array([[0.0, 0.0], [0.5, 1.0], [-0.5, 1.0]])  # apex down, CCW
    C = rot(C, tilt)
    return C - [0.0, depth]


def test_corner_approaching_normally_gets_spurious_friction():
    """The documented defect ([S] Fig. 10): the tangent is the contactor edge's. A corner moving
    straight down into a face, with no tangential motion at all, accumulates slide on its two edges
    (v . e != 0), so a tangential force appears and grows with the penetration. For a symmetric corner
    its face-parallel parts cancel (what remains is along the approach); tilted, they do not."""
    v = np.tile([0.0, -0.01], (3, 1))
    dt = 1e-4
    for tilt in (0.0, 0.3):
        slide, ft = H0, []
        for step in range(5):
            C = corner(tilt) + v[0] * dt * step
            f = contact(C, TOP_T, vC=v, p=1e9, pt=1e9, mu=10.0, slide=slide, dt=dt)
            slide = f["slide"]
            ft.append(f["Ft"])
        ft = np.array(ft)
        mag = np.linalg.norm(ft, axis=1)
        assert np.all(mag > 0) and np.all(np.diff(mag) > 0)  # non-zero and growing
        if tilt == 0.0:
            assert np.all(np.abs(ft[:, 0]) <= 1e-12 * mag)  # symmetric: no face-parallel part
            assert np.all(ft[:, 1] > 0)  # resists the approach, like extra normal stiffness
        else:
            assert np.all(np.abs(ft[:, 0]) > 1e-3 * mag)  # spurious shear along the face
    # the EC law of notes A keeps Fs = 0 for the same motion
    C = corner(0.3)
    Sd = (tri_area(C) + tri_area(TOP_T)) / 2
    e = K.ec_contact_forces(C, TOP_T, v, Z, 1e9, 1e9, 10.0, Sd, 0.0, dt, "paper")
    assert abs(e["Fs"]) <= 1e9 * 0.01 * dt * 1e-12


def test_benchmark_runs():
    Cs = np.array([T1 + 0.25, B1_C, FLAT_C])
    Ts = np.array([T1, T1, TOP_T])
    for mode in ("contact", "normal", "pass"):
        assert K.munjiza_benchmark(Cs, Ts, 10, mode) > 0
    with pytest.raises(ValueError, match="bogus"):
        K.munjiza_benchmark(Cs, Ts, 1, "bogus")
