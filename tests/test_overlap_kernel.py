# Tests of the overlap geometry (kernels/Overlap.hpp) and of the energy-conserving contact law
# (kernels/EnergyContact.hpp) through the _fdem_kernels binding.
# Reference numbers: doc/notes/algorithms.md, part A (vectors A-1..A-6) and part E (friction cap).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import _fdem_kernels as K
from kernel_helpers import (PLACED_KINDS, assert_printed, collinear_edges, cross, draw_pairs, min_height, moment,
                            pair_strategy, pair_triangles, place_contactor, printed, rot, sensitivity, tri_area)

U = np.finfo(float).eps  # 2.2e-16
T1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
Z = np.zeros((3, 2))


# ---------------------------------------------------------------------------------------------
# helpers


def overlap(C, T):
    return K.triangle_overlap(np.asarray(C, float), np.asarray(T, float))


def contact(C, T, vC=Z, vT=Z, Pn=1.0, Ps=0.0, mu=0.0, Sd=None, Fs_prev=0.0, dt=0.0, distribution="paper"):
    if Sd is None:
        Sd = (tri_area(C) + tri_area(T)) / 2
    return K.ec_contact_forces(np.asarray(C, float), np.asarray(T, float), np.asarray(vC, float), np.asarray(vT, float), Pn, Ps, mu, Sd, Fs_prev, dt, distribution)


def fd_nodal(C, T, h):
    """Central differences of S with respect to the 12 node coordinates (6x2)."""
    out = np.zeros((6, 2))
    for n in range(6):
        for c in range(2):
            Cp, Tp, Cm, Tm = C.copy(), T.copy(), C.copy(), T.copy()
            (Cp if n < 3 else Tp)[n % 3, c] += h
            (Cm if n < 3 else Tm)[n % 3, c] -= h
            out[n, c] = (overlap(Cp, Tp)["area"] - overlap(Cm, Tm)["area"]) / (2 * h)
    return out


# ---------------------------------------------------------------------------------------------
# vectors of notes A, every number as printed there (Pn = 1, target T1)


def test_A1_translated_copy():
    C = T1 + 0.25
    g = overlap(C, T1)
    assert g["area"] == pytest.approx(0.125, abs=4 * U)
    np.testing.assert_allclose(g["grad"], [-0.5, -0.5], atol=4 * U)
    assert g["runs"] == 1 and g["intersections"] == 2 and not g["contained"]
    np.testing.assert_allclose(g["G"][0], [0.25, 0.75], atol=4 * U)
    np.testing.assert_allclose(g["H"][0], [0.75, 0.25], atol=4 * U)
    assert printed(np.linalg.norm(g["H"][0] - g["G"][0]), "0.707107")
    Sd = (tri_area(C) + tri_area(T1)) / 2
    assert Sd == 0.5
    f = contact(C, T1, Sd=Sd)
    np.testing.assert_allclose(f["forces_con"].sum(0), [0.125, 0.125], atol=4 * U)
    np.testing.assert_allclose(g["point"], [0.5, 0.5], atol=4 * U)
    np.testing.assert_allclose(g["N_con"], [0.5, 0.25, 0.25], atol=4 * U)
    np.testing.assert_allclose(g["N_tar"], [0.0, 0.5, 0.5], atol=4 * U)
    np.testing.assert_allclose(g["dS_dx_con"], [[-0.375, -0.375], [0, -0.125], [-0.125, 0]], atol=4 * U)
    np.testing.assert_allclose(g["dS_dx_tar"], [[0, 0], [0.25, 0.25], [0.25, 0.25]], atol=4 * U)
    # sign conventions: r points along the force on C, t = (r_y, -r_x) = (H - G)/|GH|
    np.testing.assert_allclose(g["normal"], [math.sqrt(0.5)] * 2, atol=4 * U)
    np.testing.assert_allclose(g["tangent"], (g["H"][0] - g["G"][0]) / np.linalg.norm(g["H"][0] - g["G"][0]), atol=4 * U)
    np.testing.assert_allclose(g["tangent"], [g["normal"][1], -g["normal"][0]], atol=0)


A2 = np.array([[0.6520551153, 0.2747429913], [1.6073916044, 0.5702631979], [0.3565349086, 1.2300794804]])


def test_A2_generic():
    g = overlap(A2, T1)
    assert printed(g["area"], "0.00324627")
    assert_printed(g["grad"], ["-0.0886935", "-0.0886935"])
    h = 1e-7
    fd = fd_nodal(A2, T1, h)
    assert np.abs(fd[:3].sum(0) - g["grad"]).max() <= 1e-10  # "central FD (h = 1e-7) agrees to 1e-10"
    assert printed(np.linalg.norm(g["H"][0] - g["G"][0]), "0.125432")
    assert_printed(g["point"], ["0.663616", "0.336384"])
    f = contact(A2, T1)
    assert_printed(f["forces_con"].sum(0), ["5.7585e-4", "5.7585e-4"])
    assert printed(g["dS_dtheta"], "-0.0290233")
    fd_theta = (overlap(rot(A2, h), T1)["area"] - overlap(rot(A2, -h), T1)["area"]) / (2 * h)
    assert printed(fd_theta, "-0.0290233")
    an = np.vstack([g["dS_dx_con"], g["dS_dx_tar"]])
    assert np.abs(an - fd).max() <= 2e-10  # "all 12 nodal derivatives match FD to <= 2e-10"


def test_A3_tip():
    C = np.array([[0.2, -0.5], [0.6, -0.5], [0.4, 0.1]])
    g = overlap(C, T1)
    assert g["area"] == pytest.approx(1 / 300, abs=4 * U)
    np.testing.assert_allclose(g["grad"], [0, 1 / 15], atol=4 * U)
    Sd = (tri_area(C) + tri_area(T1)) / 2
    assert Sd == pytest.approx(0.31, abs=4 * U)
    f = contact(C, T1)
    assert_printed(f["forces_con"].sum(0), ["0", "-7.1685e-4"])
    np.testing.assert_allclose(g["point"], [0.4, 0.0], atol=4 * U)
    np.testing.assert_allclose(g["N_con"], [1 / 12, 1 / 12, 5 / 6], atol=4 * U)
    np.testing.assert_allclose(g["N_tar"], [0.6, 0.4, 0.0], atol=4 * U)


def test_A4_containment():
    C = 0.2 * T1 + 0.2
    g = overlap(C, T1)
    assert g["area"] == pytest.approx(0.02, abs=4 * U)
    assert g["contained"] and g["runs"] == 0 and g["intersections"] == 0
    assert np.all(g["grad"] == 0) and np.all(g["normal"] == 0)
    for dist in ("paper", "variational"):
        f = contact(C, T1, distribution=dist)
        assert f["contained"] and f["Fn"] == 0 and np.all(f["forces_con"] == 0) and np.all(f["forces_tar"] == 0)


def test_A5_four_intersections():
    C = np.array([[0.3, 0.0], [0.8, -0.4], [0.9, 0.2]])
    g = overlap(C, T1)
    assert printed(g["area"], "0.0536310")
    assert g["runs"] == 2 and g["intersections"] == 4
    assert_printed(g["grad"], ["-0.0607143", "0.505952"])
    f = contact(C, T1)
    assert_printed(f["forces_con"].sum(0), ["0.0097199", "-0.0809991"])
    X = np.vstack([C, T1])
    for dist in ("paper", "variational"):
        f = contact(C, T1, distribution=dist)
        F = np.vstack([f["forces_con"], f["forces_tar"]])
        scale = np.abs(F).sum()
        assert np.abs(F.sum(0)).max() <= 8 * U * scale
        assert abs(moment(X, F, np.zeros(2))) <= 8 * U * scale


def test_A6_vertex_on_edge():
    C = np.array([[0.3, 0.0], [0.6, -0.3], [0.5, 0.2]])
    g = overlap(C, T1)
    assert g["area"] == pytest.approx(0.024, abs=4 * U)
    np.testing.assert_allclose(g["grad"], [0, 0.24], atol=4 * U)
    for d in (1e-9, -1e-9):
        gd = overlap(C + [0, d], T1)
        # S moves by grad . delta to first order, and grad S is continuous (Lipschitz ~1 here)
        assert gd["area"] == pytest.approx(0.024 + 0.24 * d, abs=1e-15)
        assert np.abs(gd["grad"] - [0, 0.24]).max() <= 2 * abs(d)
        assert gd["runs"] == 1


# ---------------------------------------------------------------------------------------------
# friction (notes E and A5)


def test_friction_cap_notes_E():
    # A-1 geometry with Pn chosen so that Fn = 100 N/m; the contactor slides along t at 0.01 m/s.
    C = T1 + 0.25
    g = overlap(C, T1)
    Sd = 0.5
    Pn = 100.0 / (g["area"] * np.linalg.norm(g["grad"]) / Sd)
    vC = np.tile(0.01 * g["tangent"], (3, 1))
    Fs, expected = 0.0, [-10, -20, -30, -40, -50, -50, -50, -50]
    for step, want in enumerate(expected, 1):
        f = contact(C, T1, vC=vC, Pn=Pn, Ps=1e9, mu=0.5, Sd=Sd, Fs_prev=Fs, dt=1e-6)
        assert f["Fn"] == pytest.approx(100.0, rel=4 * U)
        assert f["Fs"] == pytest.approx(want, rel=1e-12), step
        # slip only once the cap holds: |Fs| du = 50 N/m x 1e-8 m per step
        assert f["slip_work"] == pytest.approx(5e-7 if step > 5 else 0.0, rel=1e-9, abs=1e-20)
        assert f["sliding"] == (step > 5)
        Fs = f["Fs"]
        # the friction force on C opposes its motion along t
        assert np.dot(f["forces_con"].sum(0), g["tangent"]) == pytest.approx(Fs, rel=1e-12)


def test_shear_resets_without_contact():
    C = T1 + [2.0, 0.0]
    f = contact(C, T1, vC=np.ones((3, 2)), Ps=1e9, mu=0.5, Fs_prev=-30.0, dt=1e-6)
    assert f["Fs"] == 0 and f["slip_work"] == 0 and f["Fn"] == 0


def test_normal_approach_gives_no_shear_generic():
    rng = np.random.default_rng(7)
    n = 0
    for _ in range(300):
        C, T = build_pair("generic", rng.random(NPAR))
        g = overlap(C, T)
        if g["area"] <= 0 or g["contained"]:
            continue
        n += 1
        vC = np.tile(-0.3 * g["normal"], (3, 1))  # C moves along -r, into T
        f = contact(C, T, vC=vC, Pn=1e9, Ps=1e9, mu=0.5, dt=1e-6)
        # V_rp . t is zero up to the rounding of r and t (a few ulps of |V|)
        assert abs(f["Fs"]) <= 1e9 * 8 * U * 0.3 * 1e-6
    assert n > 100


def test_normal_approach_fig10():
    """[S] section 3.5: a square block (2 triangles) pushed straight down into a rectangle (2
    triangles) with no tangential motion. Every pair keeps Fs = 0 up to the rounding of its own
    contact direction, and the total shear is negligible next to the normal force."""
    mm = 1e-3

    def split(q):
        a, b, c, e = (np.array(p, float) * mm for p in q)
        return [np.array([a, b, c]), np.array([a, c, e])]

    block1 = split([(5, 5), (15, 5), (15, 15), (5, 15)])
    block2 = split([(0, 0), (20, 0), (20, 5), (0, 5)])
    Pn = Ps = 30e9
    mu, dt, v = 0.2, 4e-7, np.array([0.0, -0.01])
    Fs = {}
    steps = 400
    for step in range(1, steps + 1):
        total = np.zeros(2)
        shear = 0.0
        for i, C0 in enumerate(block1):
            C = C0 + v * dt * step
            for j, T in enumerate(block2):
                f = contact(C, T, vC=np.tile(v, (3, 1)), Pn=Pn, Ps=Ps, mu=mu, Sd=(tri_area(C0) + tri_area(T)) / 2, Fs_prev=Fs.get((i, j), 0.0), dt=dt)
                Fs[(i, j)] = f["Fs"]
                total += f["forces_con"].sum(0)
                shear += abs(f["Fs"])
                if f["Fn"] > 0:
                    g = overlap(C, T)
                    # direction of t known to ~ 16 u |x| / |GH|; slip accumulated so far <= |v| t
                    gh = np.linalg.norm(g["grad"])
                    bound = Ps * np.linalg.norm(v) * dt * step * 16 * U * 20 * mm / gh
                    assert abs(f["Fs"]) <= bound
    assert total[1] > 0
    assert shear <= 1e-9 * total[1]
    assert abs(total[0]) <= 1e-9 * total[1]


# ---------------------------------------------------------------------------------------------
# random pairs: one builder from uniform parameters, fed by hypothesis and by numpy

NPAR = 16
KINDS = ["generic", "sliver_c", "sliver_t", "sliver_both", "vertex_edge", "vertex_vertex", "small"]


def build_pair(kind, u):
    """Contactor and target from NPAR uniforms in [0, 1]; T has edges of order 1 around the origin.
    Slivers: apex height 10^(-2 - 4 u); small contactors: size 10^(-2.5 + 1.5 u[3])."""
    C, T, sizeC = pair_triangles(u, sliver_c=4 if kind in ("sliver_c", "sliver_both") else 0,
                                 sliver_t=4 if kind in ("sliver_t", "sliver_both") else 0, small=kind == "small")
    if kind in PLACED_KINDS:
        C = place_contactor(kind, C, T, sizeC, u)
    return C, T


def seg_dist(p, a, b):
    d = b - a
    t = np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1)
    return np.linalg.norm(p - a - t * d)


def kink_distance(C, T):
    """Distance to the nearest topology change: a vertex of one triangle meeting an edge of the other."""
    return min(min(seg_dist(p, Y[k], Y[(k + 1) % 3]) for k in range(3)) for X, Y in ((C, T), (T, C)) for p in X)




def fd_check_batch(Cs, Ts, rng):
    """Analytic dS/dx (12 coordinates) and grad S (translation of C) against central differences.

    Step: h = 1e-4 of the smallest feature w (heights of the two triangles, sqrt S), reduced to stay
    below the distance to the nearest kink (a vertex meeting an edge, where S is only C^1) but not
    below 1e-6 w. Tolerance per component: 2 |D(h) - D(h/2)| (Richardson estimate of the truncation error
    of D(h/2); also covers one kink inside the stencil) + 8 noise/h, with `noise` the rounding
    error of S measured at tiny random perturbations (where the linear model is exact far below
    rounding); and, only when the stencil reaches a kink, the variation of the analytic S' over
    the stencil (near-parallel edges put two kinks within h).
    Returns the relative tolerances, for a check that the test stays sharp."""
    M = len(Cs)
    X = np.concatenate([Cs, Ts], axis=1).reshape(M, 12)
    base = K.overlap_batch(Cs, Ts)
    g12 = np.concatenate([base["dS_dx_con"], base["dS_dx_tar"]], axis=1).reshape(M, 12)
    dirs = np.zeros((14, 12))
    dirs[:12] = np.eye(12)
    dirs[12, [0, 2, 4]] = 1.0  # translate C along x
    dirs[13, [1, 3, 5]] = 1.0  # and along y
    analytic = np.concatenate([g12, base["grad"]], axis=1)  # (M, 14)
    L = np.array([max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (Cs[m], Ts[m]) for k in range(3)) for m in range(M)])
    w = np.array([min(min_height(Cs[m]), min_height(Ts[m]), L[m]) for m in range(M)])
    dk = np.array([kink_distance(Cs[m], Ts[m]) for m in range(M)])
    w = np.where(base["area"] > 0, np.minimum(w, np.sqrt(base["area"])), w)  # a tiny overlap is a feature too
    h = np.minimum(1e-4 * w, np.maximum(0.3 * dk, 1e-6 * w))
    smooth = np.array([not collinear_edges(Cs[m], Ts[m], 10 * h[m]) for m in range(M)])
    steps = np.array([1.0, -1.0, 0.5, -0.5])
    pert = X[:, None, None, :] + steps[None, None, :, None] * h[:, None, None, None] * dirs[None, :, None, :]  # (M,14,4,12)
    nz = rng.standard_normal((M, 8, 12))
    nz *= (64 * U * L)[:, None, None] / np.linalg.norm(nz, axis=2, keepdims=True)
    tiny = X[:, None, :] + nz
    allX = np.concatenate([pert.reshape(M, 56, 12), tiny], axis=1).reshape(-1, 6, 2)
    res = K.overlap_batch(np.ascontiguousarray(allX[:, :3]), np.ascontiguousarray(allX[:, 3:]))
    S = res["area"].reshape(M, 64)
    # analytic derivative at the stencil points, component i along direction i
    gall = np.concatenate([res["dS_dx_con"].reshape(-1, 6), res["dS_dx_tar"].reshape(-1, 6), res["grad"]], axis=1).reshape(M, 64, 14)
    gst = gall[:, :56].reshape(M, 14, 4, 14)[:, np.arange(14), :, np.arange(14)].transpose(1, 0, 2)  # (M,14,4)
    Sp = S[:, :56].reshape(M, 14, 4)
    D1 = (Sp[:, :, 0] - Sp[:, :, 1]) / (2 * h[:, None])
    D2 = (Sp[:, :, 2] - Sp[:, :, 3]) / h[:, None]
    lin = base["area"][:, None] + np.einsum("mk,mk->m", g12[:, None, :].repeat(8, 1).reshape(-1, 12), nz.reshape(-1, 12)).reshape(M, 8)
    # floor: vertices carry rounding ~u L, which moves S by ~u L x (perimeter of S ~ sum |dS/dx|)
    noise = np.abs(S[:, 56:] - lin).max(1) + U * L * np.abs(g12).sum(1)
    # + the analytic value's own rounding: b n carries the vertex rounding ~u L
    tol = 2 * np.abs(D1 - D2) + 8 * noise[:, None] / h[:, None] + 16 * U * L[:, None]
    # A stencil that reaches a kink (several kinks defeat the Richardson estimate): D(h) is the
    # mean of S' over [x - h, x + h], so it can differ from S'(x) by the variation of S' there.
    near = dk < h
    tol += near[:, None] * np.abs(gst - analytic[:, :, None]).max(2)
    err = np.abs(analytic - D2)
    bad = (err > tol) & smooth[:, None]
    if bad.any():
        m = int(np.argwhere(bad.any(1))[0, 0])
        raise AssertionError(f"pair {m}: C={Cs[m].tolist()} T={Ts[m].tolist()} h={h[m]} err={err[m]} tol={tol[m]}")
    scale = np.maximum(np.abs(analytic).max(1), 1e-300)
    return tol.max(1) / scale, base, smooth


pair_params = pair_strategy(KINDS, NPAR)


@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pair_params)
def test_gradients_match_finite_differences_hypothesis(kp):
    kind, u = kp
    C, T = build_pair(kind, np.array(u))
    fd_check_batch(C[None], T[None], np.random.default_rng(0))


def test_gradients_match_finite_differences_batch():
    rng = np.random.default_rng(20230415)
    n_per = 500
    Cs, Ts, kinds = [], [], []
    for kind in KINDS:
        for _ in range(n_per):
            C, T = build_pair(kind, rng.random(NPAR))
            Cs.append(C)
            Ts.append(T)
            kinds.append(kind)
    Cs, Ts, kinds = np.array(Cs), np.array(Ts), np.array(kinds)
    rel, base, smooth = fd_check_batch(Cs, Ts, rng)
    touching = (base["area"] > 0) & smooth
    assert touching.sum() > 0.5 * len(Cs)
    assert (base["runs"] >= 2).sum() > 20  # multi-run pairs are exercised
    # the check stays sharp on generic pairs: FD agrees to ~1e-9 of the gradient's size
    gen = touching & (kinds == "generic")
    assert np.median(rel[gen]) < 1e-7


# ---------------------------------------------------------------------------------------------
# balance, invariance, degenerate cases


def touching_pairs(n, seed, kinds=("generic",)):
    """n pairs (cycling through `kinds`) overlapping by more than 1e-6, neither inside the other."""
    def keep(C, T):
        g = overlap(C, T)
        return g["area"] > 1e-6 and not g["contained"]

    return draw_pairs(build_pair, NPAR, n, seed, kinds, keep)


@settings(max_examples=400, deadline=None)
@given(pair_params, st.lists(st.floats(-1, 1, allow_nan=False), min_size=13, max_size=13), st.sampled_from(["paper", "variational"]))
def test_total_force_and_moment_vanish(kp, r, dist):
    kind, u = kp
    C, T = build_pair(kind, np.array(u))
    vC = np.array(r[:6]).reshape(3, 2)
    vT = np.array(r[6:12]).reshape(3, 2)
    f = contact(C, T, vC=vC, vT=vT, Pn=1e10, Ps=5e9, mu=0.4, Fs_prev=1e8 * r[12], dt=1e-3, distribution=dist)
    F = np.vstack([f["forces_con"], f["forces_tar"]])
    X = np.vstack([C, T])
    if f["Fn"] == 0:
        assert np.all(F == 0)
        return
    # Scale of the rounding: the nodal forces, and the edge terms phi' b n they are summed from
    # (on a sliver those largely cancel at the nodes, so the first alone would be too small).
    g = overlap(C, T)
    poly = g["polygon"]
    perimeter = np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1).sum()
    fmag = np.abs(F).sum() + 1e10 * g["area"] / ((tri_area(C) + tri_area(T)) / 2) * perimeter
    size = np.ptp(X, axis=0).max()
    assert np.abs(F.sum(0)).max() <= 16 * U * fmag
    # The moment balance rests on sum N_a x_a = P, which holds to the conditioning of the
    # barycentric coordinates, L^2/(2A) for each triangle (large for a sliver).
    kappa = max(max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for k in range(3)) ** 2 / (2 * tri_area(Y)) for Y in (C, T))
    for p in (X.mean(0), np.array([0.0, 0.0]), np.array([37.0, -250.0])):
        assert abs(moment(X, F, p)) <= 16 * U * fmag * (kappa * size + np.abs(X - p).max())


def outputs(C, T, dist="paper"):
    g = overlap(C, T)
    f = contact(C, T, vC=np.array([[0.1, 0.2], [0.0, 0.3], [-0.1, 0.1]]), Ps=0.5, mu=0.3, Fs_prev=0.01, dt=0.01, distribution=dist)
    return np.concatenate([[g["area"], np.linalg.norm(f["forces_con"].sum(0))], f["forces_con"].ravel(), f["forces_tar"].ravel(), g["dS_dx_con"].ravel(), g["dS_dx_tar"].ravel()])


@pytest.mark.parametrize("dist", ["paper", "variational"])
def test_translation_invariance_far_away(dist):
    """Shift by 1e6 m. The inputs themselves are rounded to ulp(1e6)/2 = 5.8e-11 m, so:
    (a) against the unshifted run on the same rounded inputs C' = fl(C + s) - s (exact), the kernel
        must add nothing (it works relative to T[0], and those differences are exact);
    (b) against the original inputs, the change is bounded by the sensitivity of each output
        (measured by perturbation) times that input rounding."""
    s = np.array([1e6, -1e6])
    rnd = np.spacing(1e6) / 2
    for C, T in touching_pairs(60, 3):
        Cs, Ts = C + s, T + s
        Cr, Tr = Cs - s, Ts - s
        far, near, orig = outputs(Cs, Ts, dist), outputs(Cr, Tr, dist), outputs(C, T, dist)
        ref = np.abs(near).max()
        np.testing.assert_allclose(far, near, rtol=0, atol=8 * U * ref)
        kappa = sensitivity(lambda a, b: outputs(a, b, dist), C, T, 1e-7)
        np.testing.assert_allclose(orig, near, rtol=0, atol=4 * kappa * rnd + 8 * U * ref)
        # and the contact point follows the shift
        np.testing.assert_allclose(overlap(Cs, Ts)["point"] - s, overlap(Cr, Tr)["point"], rtol=0, atol=2 * rnd)


def geometry_outputs(C, T, dist):
    """S, dS/dx (12) and the frictionless nodal forces (12) of a pair: all rotate with the pair."""
    g, f = overlap(C, T), contact(C, T, distribution=dist)
    return np.concatenate([[g["area"], f["Fn"]], g["dS_dx_con"].ravel(), g["dS_dx_tar"].ravel(), f["forces_con"].ravel(), f["forces_tar"].ravel()])


@settings(max_examples=300, deadline=None)
@given(pair_params, st.floats(0, 2 * math.pi), st.tuples(st.floats(-5, 5), st.floats(-5, 5)), st.sampled_from(["paper", "variational"]))
def test_rotation_invariance(kp, angle, about, dist):
    """Rotating both triangles leaves S and Fn unchanged and rotates dS/dx and the nodal forces.
    The rotated inputs are rounded to ~4u|x|, so the tolerance is the sensitivity of the outputs
    (probed with perturbations well inside the smallest feature) times that rounding."""
    kind, u = kp
    C, T = build_pair(kind, np.array(u))
    g = overlap(C, T)
    if g["area"] <= 0 or g["contained"] or collinear_edges(C, T, 1e-9):
        return  # an edge on an edge line: dS/dx jumps there, so any rounding may flip it
    about = np.array(about)
    Cr, Tr = rot(C, angle, about), rot(T, angle, about)
    a, b = geometry_outputs(C, T, dist), geometry_outputs(Cr, Tr, dist)
    Rm = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    a[2:] = (a[2:].reshape(-1, 2) @ Rm.T).ravel()
    delta = 4 * U * (np.abs(np.vstack([C, T])).max() + np.abs(about).max())
    # The smallest feature includes the gap between a vertex of C and one of T (vertex_vertex pairs);
    # a gap within a few thousand roundings of the rotation is a topology the rounding may flip (the
    # clip then orders the two vertices either way and dS/dx jumps), as for collinear edges above.
    gap = min(np.linalg.norm(c - t) for c in C for t in T)
    if gap < 1e4 * delta:
        return
    feature = min(min_height(C), min_height(T), math.sqrt(g["area"]), gap)
    probe = 1e-4 * feature
    kappa = max(sensitivity(lambda x, y: geometry_outputs(x, y, dist), X, Y, probe) for X, Y in ((C, T), (Cr, Tr)))
    # floor: every b n carries the vertex rounding u L, in dS/dx and (times phi') in the forces
    L = max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
    dphi = g["area"] / ((tri_area(C) + tri_area(T)) / 2)
    floor = np.concatenate([[16 * U * g["area"], 16 * U * b[1]], np.full(12, 16 * U * L), np.full(12, 16 * U * L * dphi)])
    tol = 8 * kappa * delta + 16 * U * np.abs(b).max() + floor
    np.testing.assert_array_less(np.abs(a - b), tol * (1 + 1e-12) + 1e-300)


def test_quarter_turns_are_exact():
    for C, T in touching_pairs(40, 11, kinds=KINDS):
        a = overlap(C, T)
        Rq = np.array([[0.0, -1.0], [1.0, 0.0]])
        Cq, Tq = C @ Rq.T, T @ Rq.T  # exact in floating point
        b = overlap(Cq, Tq)
        ref = max(a["area"], 1e-300)
        assert abs(a["area"] - b["area"]) <= 8 * U * ref
        np.testing.assert_allclose(a["grad"] @ Rq.T, b["grad"], rtol=0, atol=8 * U * np.abs(a["grad"]).max())
        np.testing.assert_allclose(a["dS_dx_con"] @ Rq.T, b["dS_dx_con"], rtol=0, atol=8 * U * np.abs(a["dS_dx_con"]).max())


def test_roles_are_symmetric():
    """Swapping contactor and target gives the same overlap and opposite, swapped forces:
    grad_T S = -grad_C S, and P is the same point (same run ends, same line of action)."""
    # The two orders round differently (other local origin, other clip order): the tolerance is the
    # measured sensitivity of the forces times a rounding of the inputs, u max|x|, plus the latitude
    # of G and H: edges shorter than 1e4 u L do not count for the runs, so P may sit at either end
    # of one, which moves the shape-function forces by |F| (1e4 u L)/(smallest height).
    for C, T in touching_pairs(80, 5, kinds=("generic", "small", "vertex_edge")):
        L = max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
        hmin = min(min_height(C), min_height(T))
        for dist in ("paper", "variational"):
            a, b = contact(C, T, distribution=dist), contact(T, C, distribution=dist)
            kappa = sensitivity(lambda x, y: np.vstack([contact(x, y, distribution=dist)["forces_con"]]), C, T, 1e-7)
            fmax = np.abs(a["forces_con"]).max()
            tol = 16 * kappa * U * np.abs(np.vstack([C, T])).max() + 16 * U * fmax + fmax * 1e4 * U * L / hmin
            np.testing.assert_allclose(a["forces_con"], b["forces_tar"], rtol=0, atol=tol)
            np.testing.assert_allclose(a["forces_tar"], b["forces_con"], rtol=0, atol=tol)
        assert overlap(C, T)["area"] == pytest.approx(overlap(T, C)["area"], rel=1e-13)


def test_zero_overlap_gives_zero_everything():
    cases = [
        T1 + [2.0, 0.0],  # far apart
        np.array([[1.0, 0.0], [2.0, 0.0], [1.0, 1.0]]),  # touching at a vertex
        np.array([[0.0, 0.0], [1.0, -1.0], [1.0, 0.0]]),  # sharing an edge from outside
        np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5]]),  # vertex on the hypotenuse, outside
    ]
    for C in cases:
        g = overlap(C, T1)
        assert g["area"] == 0 and g["runs"] == 0 and g["intersections"] == 0 and not g["contained"]
        assert np.all(g["grad"] == 0) and np.all(g["normal"] == 0) and np.all(g["tangent"] == 0)
        assert np.all(g["dS_dx_con"] == 0) and np.all(g["dS_dx_tar"] == 0) and g["dS_dtheta"] == 0
        assert g["polygon"].shape == (0, 2) and g["G"].shape == (0, 2)
        for dist in ("paper", "variational"):
            f = contact(C, T1, vC=np.ones((3, 2)), Pn=1e9, Ps=1e9, mu=0.5, Fs_prev=7.0, dt=1e-3, distribution=dist)
            assert f["Fn"] == 0 and f["Fs"] == 0 and f["potential"] == 0 and f["slip_work"] == 0
            assert np.all(f["forces_con"] == 0) and np.all(f["forces_tar"] == 0)


def test_containment_both_ways():
    small = 0.1 * T1 + [0.3, 0.2]
    for C, T, S in ((small, T1, 0.005), (T1, small, 0.005), (T1, T1, 0.5)):
        g = overlap(C, T)
        assert g["area"] == pytest.approx(S, rel=1e-14)
        if T is T1 and C is T1:
            continue  # identical triangles: every edge is shared, see below
        assert g["contained"] and np.all(g["grad"] == 0)
        for dist in ("paper", "variational"):
            f = contact(C, T, Ps=1.0, mu=0.5, vC=np.ones((3, 2)), dt=1.0, distribution=dist)
            assert f["contained"] and f["Fn"] == 0 and f["Fs"] == 0 and np.all(f["forces_con"] == 0)
    # the nodal derivatives stay exact: deforming the inner triangle changes S
    g = overlap(small, T1)
    np.testing.assert_allclose(np.vstack([g["dS_dx_con"], g["dS_dx_tar"]]), fd_nodal(small, T1, 1e-7), atol=1e-9)


def test_collinear_edge_stays_a_contactor_edge():
    """A contactor edge lying on a target edge line keeps its contactor tag (the tolerant clip keeps
    it inside). S has a gradient jump there; the reported gradient is the one-sided derivative for
    motion into the target, the right one when the target body continues across that line."""
    C = np.array([[0.2, 0.0], [1.2, 0.0], [0.2, 0.5]])  # bottom edge on y = 0, crossing the hypotenuse
    g = overlap(C, T1)
    assert ("c", 0) in g["tags"]
    h = 1e-7
    up = (overlap(C + [0, h], T1)["area"] - g["area"]) / h
    down = (g["area"] - overlap(C - [0, h], T1)["area"]) / h
    assert abs(up - down) > 0.3  # really a jump: -0.2 above, -0.6 below
    assert g["grad"][1] == pytest.approx(up, abs=1e-6)
    inside = np.array([[0.1, 0.0], [0.5, 0.0], [0.1, 0.3]])  # inside T along its bottom edge
    gi = overlap(inside, T1)
    assert gi["contained"] and np.all(gi["grad"] == 0)


def test_multi_run_point_on_line_of_action():
    """For several runs P must satisfy (P - x0) x F = M for the moment M = -phi' dS/dtheta, and be
    the projection of the centroid of S onto that line."""
    n = 0
    for C, T in touching_pairs(300, 9, kinds=("generic", "small", "vertex_vertex")):
        g = overlap(C, T)
        if g["runs"] < 2:
            continue
        n += 1
        r, P, grad = g["normal"], g["point"], g["grad"]
        # moment of the force about the origin divided by phi': -dS/dtheta = (P x r)|grad|
        assert cross(P, r) * np.linalg.norm(grad) == pytest.approx(-g["dS_dtheta"], abs=1e-12)
        assert np.dot(g["centroid"] - P, r) == pytest.approx(0, abs=1e-12)
    assert n >= 5


def test_variational_and_paper_differ_only_by_self_equilibrated_forces():
    n_diff = 0
    for C, T in touching_pairs(50, 13):
        kw = dict(vC=np.array([[0.2, 0.1], [0.0, 0.1], [0.1, 0.0]]), Pn=2.0, Ps=1.0, mu=0.3, Fs_prev=0.0, dt=0.1)
        a = contact(C, T, distribution="paper", **kw)
        b = contact(C, T, distribution="variational", **kw)
        assert a["Fn"] == b["Fn"] and a["Fs"] == b["Fs"] and a["potential"] == b["potential"]
        ref = np.abs(a["forces_con"]).sum() + np.abs(b["forces_con"]).sum()
        size = np.ptp(np.vstack([C, T]), axis=0).max()
        for side, X in (("forces_con", C), ("forces_tar", T)):
            np.testing.assert_allclose(a[side].sum(0), b[side].sum(0), rtol=0, atol=16 * U * ref)
            for p in (np.zeros(2), np.array([3.0, -4.0])):
                assert moment(X, a[side], p) == pytest.approx(moment(X, b[side], p), abs=16 * U * ref * (size + 5))
        Fa = np.vstack([a["forces_con"], a["forces_tar"]])
        Fb = np.vstack([b["forces_con"], b["forces_tar"]])
        n_diff += np.abs(Fa - Fb).max() > 1e-3 * np.abs(Fa).max()
    # a generic pair has a non-zero self-equilibrated difference (on C alone it vanishes when the
    # run is a single piece of one contactor edge: both then spread at the middle of that piece)
    assert n_diff == 50


def test_variational_forces_are_minus_gradient_of_potential():
    for C, T in touching_pairs(10, 17):
        Sd = 0.7
        f = contact(C, T, Pn=3.0, Sd=Sd, distribution="variational")
        h = 1e-6
        fd = -3.0 * np.vstack([overlap(C, T)["area"] * fd_nodal(C, T, h)]) / Sd  # -phi' dS/dx
        np.testing.assert_allclose(np.vstack([f["forces_con"], f["forces_tar"]]), fd, atol=1e-7 * np.abs(fd).max())
        assert f["potential"] == pytest.approx(3.0 * overlap(C, T)["area"] ** 2 / (2 * Sd), rel=1e-15)


def test_unknown_distribution_is_named():
    with pytest.raises(ValueError, match="bogus"):
        contact(T1 + 0.25, T1, distribution="bogus")
    with pytest.raises(ValueError, match="bogus"):
        K.overlap_benchmark(np.array([T1 + 0.25]), np.array([T1]), 1, "bogus")


def test_benchmark_runs():
    Cs = np.array([T1 + 0.25, A2])
    Ts = np.array([T1, T1])
    for dist in ("paper", "variational", "geometry"):
        assert K.overlap_benchmark(Cs, Ts, 10, dist) > 0


def _equilateral(center, side, angle):
    c = np.asarray(center, float)
    r = side / math.sqrt(3)
    return np.array([c + r * np.array([math.cos(angle + k * 2 * math.pi / 3), math.sin(angle + k * 2 * math.pi / 3)])
                     for k in range(3)])


def test_six_intersection_points_hexagram():
    """Two equilateral triangles turned 180 degrees about a common centre (a hexagram): six crossings,
    three contactor runs, S = 2/3 of either area, and by symmetry S is stationary under translation,
    so grad S = 0 and there is no force direction: zero force, not NaN, and not flagged as contained."""
    T = _equilateral((0.3, -0.2), 1.0, math.pi / 2)
    C = _equilateral((0.3, -0.2), 1.0, -math.pi / 2)
    g = overlap(C, T)
    assert g["intersections"] == 6 and g["runs"] == 3
    assert g["area"] == pytest.approx(2 / 3 * tri_area(T), rel=1e-14)
    assert np.abs(g["grad"]).max() < 1e-15
    assert not g["contained"]
    f = contact(C, T, Pn=1.0)
    assert np.all(np.isfinite(f["forces_con"])) and np.abs(f["forces_con"]).max() < 1e-15
    # Shifted off centre the gradient comes back and matches finite differences of S.
    shift, h = np.array([0.013, -0.007]), 1e-7
    g = overlap(C + shift, T)
    assert g["intersections"] == 6
    fd = [(overlap(C + shift + h * e, T)["area"] - overlap(C + shift - h * e, T)["area"]) / (2 * h) for e in np.eye(2)]
    np.testing.assert_allclose(g["grad"], fd, atol=1e-8)


@pytest.mark.parametrize("depth", [0.0, 1e-300, 1e-17, 1e-15, 1e-12])
def test_round_off_sized_overlaps_stay_finite_and_continuous(depth):
    """A contactor apex sunk by a round-off depth into the target: S = 0.4 depth^2, a force that
    vanishes continuously with the depth (~depth^3), never a NaN or a spurious large force."""
    T = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    C = np.array([[0.6, -1.0], [1.4, -1.0], [1.0, depth]])  # apex pokes `depth` into T across its base
    f = contact(C, T, Pn=1.0)
    g = overlap(C, T)
    assert np.all(np.isfinite(f["forces_con"])) and np.all(np.isfinite(f["forces_tar"]))
    assert 0.0 <= g["area"] <= depth * depth + 1e-300  # a tip of height depth and width ~ depth
    assert np.abs(f["forces_con"]).max() <= 10 * depth * depth  # Fn = Pn S |GH| / Sd ~ depth^3


def test_sliver_below_round_off_is_no_contact_not_containment():
    """Where a vertex of C sits (up to rounding) on a vertex of T, clipping can leave a sliver whose
    every edge is below the round-off of the size: no contact, and not a 'contained' pair."""
    T = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    C = np.array([[1.0 - 1e-17, 0.0], [2.0, -0.5], [2.0, 0.5]])
    g = overlap(C, T)
    assert g["area"] == 0.0
    assert not g["contained"]
    f = contact(C, T, Pn=1.0)
    assert np.all(f["forces_con"] == 0) and np.all(f["forces_tar"] == 0)


def test_corner_meeting_corner_sliver_is_no_contact():
    """Measured in a brick pile where block corners meet: clipping left a 3-vertex sliver of area
    4.7e-29 m^2 with no contactor run, which was flagged as a containment."""
    C = np.array([[0.04999999996031185, 0.02499999828860325], [0.04499999995880871, 0.02499999829126762],
                  [0.04749999996007729, 0.0224999984324252]])
    T = np.array([[0.04999999995371331, 0.02999999801919099], [0.04999999996030215, 0.02499999828825178],
                  [0.05249999995736853, 0.02749999815059212]])
    g = overlap(C, T)
    assert g["area"] == 0.0 and not g["contained"]
