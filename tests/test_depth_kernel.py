# Tests of the depth field (kernels/DepthField.hpp) and of the overlap-integrated depth potential
# (kernels/DepthContact.hpp) through the _fdem_kernels binding: every gradient component against
# central differences on random pairs, the analytical values of single pairs, and, summed over all
# element pairs of meshes (tests/depth_helpers.py), the flat punch's force P delta (L - delta/2)
# (symmetric form) or P delta L (one-sided) on random and graded meshes, and the tilted punch's
# rotational stiffness. Derivations: doc/depth_potential.md; notes: doc/notes/depth_potential.md.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import _fdem_kernels as K
from depth_helpers import (FLAT_TARGETS, H_P, L_P, grid_mesh, mesh_potential, mesh_specs, named_target,
                           normal_chain, punch_mesh)
from kernel_helpers import (PLACED_KINDS, collinear_edges, cross, min_height, pair_strategy, pair_triangles, place_contactor, rot,
                            tri_area)

U = np.finfo(float).eps
T1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


# ---------------------------------------------------------------------------------------------
# random pairs with random depth descriptions

NGEO = 16
NSPEC = 18  # per triangle: 3 free, 3 boundary, 3 reflex, 6 normal angles, 3 depths
NPAR = NGEO + 2 * NSPEC
KINDS = ["generic", "sliver_c", "vertex_edge", "vertex_vertex", "small", "kite", "contained", "reflex"]


def unit(a):
    return np.array([math.cos(a), math.sin(a)])


def random_spec(u, kind):
    """A depth description from 18 uniforms: free edges and boundary nodes each with probability
    1/2 (all three edges free with probability 1/8, none and no boundary node: interpolation),
    vertex kinds line, reflex, corner with probability 1/3 each (node 0 reflex for 'reflex', with no
    free edge)."""
    spec = {"free": [bool(x < 0.5) for x in u[0:3]], "boundary": [bool(x < 0.5) for x in u[3:6]],
            "vertex": [1 + min(int(3 * x), 2) for x in u[6:9]],
            # a vertex's two normals differ (by 0.3 to 2.8 rad): identical lines would be a tie of
            # the max everywhere, where phi is only one-sided differentiable in them
            "normals": np.array([[unit(2 * math.pi * u[9 + 2 * i]), unit(2 * math.pi * u[9 + 2 * i] + 0.3 + 2.5 * u[10 + 2 * i])] for i in range(3)]),
            "depths": 0.5 * np.asarray(u[15:18])}
    if kind == "reflex":
        spec["free"] = [False] * 3
        spec["boundary"][0] = True
        spec["vertex"][0] = 2
    return spec


def build_pair(kind, u):
    """(C, T, spec of C, spec of T) from NPAR uniforms; T has edges of order 1 around the origin."""
    u = np.asarray(u, float)
    C, T, sizeC = pair_triangles(u, sliver_c=4 if kind == "sliver_c" else 0, small=kind in ("small", "contained"))
    if kind in PLACED_KINDS:
        C = place_contactor(kind, C, T, sizeC, u)
    elif kind == "kite":  # C = T mirrored about a line through a point near its centroid: a symmetric overlap
        n = unit(math.pi * u[13])
        p = T.mean(0) + 0.2 * (u[14] - 0.5) * n
        C = (T - 2 * np.outer((T - p) @ n, n))[::-1].copy()
    elif kind == "contained":  # a small fragment wholly inside T
        bc = np.array([0.2 + 0.6 * u[13], 0.0])
        bc[1] = (1 - bc[0]) * (0.2 + 0.6 * u[14])
        centre = T[0] + bc[0] * (T[1] - T[0]) + bc[1] * (T[2] - T[0])
        C = C - C.mean(0) + centre
    return C, T, random_spec(u[NGEO:NGEO + NSPEC], kind), random_spec(u[NGEO + NSPEC:], kind)


def contact(C, sa, T, sb, P=1.0, wa=0.5, wb=0.5):
    return K.depth_contact(np.asarray(C, float), sa, np.asarray(T, float), sb, P, wa, wb)


def analytic_vector(r):
    return np.concatenate([r["dphi_dx_a"].ravel(), r["dphi_dx_b"].ravel(), r["dphi_dn_a"].ravel(), r["dphi_dn_b"].ravel()])


def with_params(C, T, sa, sb, x):
    """The pair with its 36 parameters (12 nodal coordinates, 12 + 12 normal components) set to x."""
    sa2, sb2 = dict(sa), dict(sb)
    sa2["normals"] = x[12:24].reshape(3, 2, 2)
    sb2["normals"] = x[24:36].reshape(3, 2, 2)
    return x[0:6].reshape(3, 2), x[6:12].reshape(3, 2), sa2, sb2


def with_normals(spec):
    out = dict(spec)
    out["normals"] = np.asarray(spec.get("normals", np.zeros((3, 2, 2))), float)
    return out


def overlap_polygons(C, T):
    """The overlap polygons of both orders of the pair that are not empty: the kernel clips in its
    canonical order, and the two differ by rounding (one of a sliver an ulp thick can be empty)."""
    return [p for p in (K.triangle_overlap(C, T)["polygon"], K.triangle_overlap(T, C)["polygon"]) if len(p)]


def perimeter(poly):
    return np.linalg.norm(np.roll(poly, -1, 0) - poly, axis=1).sum()


def rounding_scales(C, T, sa, sb, r):
    """Rounding floors of one pair's results: (phi, the gradient's own sums). The kernel sums
    boundary terms ~ g x perimeter and interior terms ~ |dg/dp| S, |dg/dp| <~ (1 + |grad g|)(1 + L/l)
    (free-edge lines: tau = (x - X_k).e/l^2, l the shortest edge), besides the results themselves
    (max |dphi/dp| = fmax)."""
    L = max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
    lmin = min(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
    if r["area"] <= 0:
        return 0.0, 0.0
    polys = overlap_polygons(C, T)
    poly = np.vstack(polys)
    g = np.abs(K.depth_value(C, with_normals(sa), poly)) + np.abs(K.depth_value(T, with_normals(sb), poly))
    per = max(perimeter(p) for p in polys)
    beta = max(np.linalg.norm(pc["beta"]) for s, X in ((sa, C), (sb, T)) for pc in K.depth_field(X, with_normals(s))["pieces"])
    fmax = np.abs(analytic_vector(r)).max()
    fscale = fmax + g.max() * per + (1 + beta) * (1 + L / lmin) * r["area"]
    return U * (abs(r["Ia"]) + abs(r["Ib"]) + L * fscale), U * fscale


def signature(r):
    return (r["area"] > 0, r["parts"], r["vertices"], r["contained"])


def one_sided_match(derivative, phi0, rs, changed, h, floor):
    """Whether ``derivative`` is the one-sided difference of phi on a side of the stencil whose
    points (``rs`` at +h, -h, +h/2, -h/2) keep the base's parts (``changed`` False), within its
    Richardson estimate 2 |E(h) - E(h/2)| plus ``floor``."""
    for side, (i, j) in ((1.0, (0, 2)), (-1.0, (1, 3))):
        if not (changed[i] or changed[j]):
            E1, E2 = side * (rs[i]["phi"] - phi0) / h, side * (rs[j]["phi"] - phi0) / (h / 2)
            if abs(derivative - E2) <= 2 * abs(E1 - E2) + floor:
                return True
    return False


def fd_check(C, T, sa, sb, wa=0.5, wb=0.5, rng=None):
    """All 36 analytic derivatives against central differences.

    Step: 1e-5 of the smallest feature w (heights of the two triangles, sqrt S) for coordinates,
    1e-5 for the normal components. Tolerance per component: 2 |D(h) - D(h/2)| (Richardson
    estimate of the truncation error of D(h/2)) + 8 noise/h, `noise` the rounding of phi measured
    at tiny random perturbations (where the linear model is exact far below rounding), + 16 u of
    the largest derivative; and only where the stencil crosses a kink of phi (the parts of the
    split overlap change: a vertex meets an edge or a piece boundary, a contact begins), the
    variation of the analytic derivative over the stencil, of which D(h) is a mean, or else the
    one-sided difference on a side whose points keep the base's parts (with the same Richardson
    estimate): the kernel's derivative at a kink is a one-sided one, and a kink within h/2 can be a
    feature far smaller than h (the corner of a vertex passing 2e-10 from another), whose steep
    derivative no central difference samples: phi then steps between the points. Pairs with
    collinear overlapping edges (within 10 h) are not checked (returns None)."""
    rng = rng or np.random.default_rng(0)
    sa, sb = with_normals(sa), with_normals(sb)
    x0 = np.concatenate([C.ravel(), T.ravel(), sa["normals"].ravel(), sb["normals"].ravel()])
    base = contact(C, sa, T, sb, 1.0, wa, wb)
    an = analytic_vector(base)
    L = max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
    w = min(min_height(C), min_height(T))
    if base["area"] > 0:
        w = min(w, math.sqrt(base["area"]))
    hs = np.concatenate([np.full(12, 1e-5 * w), np.full(24, 1e-5)])
    if collinear_edges(C, T, 10 * hs[0]):
        return None

    def ev(x):
        c, t, a, b = with_params(C, T, sa, sb, x)
        return contact(c, a, t, b, 1.0, wa, wb)

    noise = 0.0
    for _ in range(8):
        d = rng.standard_normal(36)
        d[:12] *= 64 * U * L / np.linalg.norm(d[:12])
        d[12:] *= 64 * U / np.linalg.norm(d[12:])
        noise = max(noise, abs(ev(x0 + d)["phi"] - base["phi"] - an @ d))
    noise += U * (abs(base["Ia"]) + abs(base["Ib"]))
    scale = max(np.abs(an).max(), 1e-300)
    for k in range(36):
        h = hs[k]
        rs = []
        for s in (1.0, -1.0, 0.5, -0.5):
            x = x0.copy()
            x[k] += s * h
            rs.append(ev(x))
        D1 = (rs[0]["phi"] - rs[1]["phi"]) / (2 * h)
        D2 = (rs[2]["phi"] - rs[3]["phi"]) / h
        tol = 2 * abs(D1 - D2) + 8 * noise / h + 16 * U * scale
        changed = [signature(r) != signature(base) for r in rs]
        if any(changed):
            tol += max(abs(analytic_vector(r)[k] - an[k]) for r in rs)
        err = abs(an[k] - D2)
        if err > tol and any(changed) and one_sided_match(an[k], base["phi"], rs, changed, h, 16 * noise / h + 16 * U * scale):
            continue  # at a kink the kernel's derivative is a one-sided one
        assert err <= tol, f"parameter {k}: analytic {an[k]!r} FD {D2!r} err {err:.3e} tol {tol:.3e}; C={C.tolist()} T={T.tolist()} sa={sa} sb={sb}"
    return base


# ---------------------------------------------------------------------------------------------
# gradients


pair_params = pair_strategy(KINDS, NPAR)


# A vertex of C passing 2e-10 below one of T (found by a scan): the stencil's left half meets a
# corner of T of 2.3e-20 m^2, whole from 1e-9 on, so phi steps by 5.9e-21 between the points and the
# central difference read -1.94e-15 where phi' = 0 (the Richardson estimate at exactly that size).
PASSING_VERTEX = ("vertex_vertex", [0.5939861666696896, 1.0, 0.8598395828359316, 0.40656055031490435, 0.0, 1.0, 0.5,
                                    0.8486289802859371, 0.0001220703125, 0.5, 0.7728913848809584, 1.0, 0.0,
                                    0.5642123256289195, 0.99999, 0.44909065748783683, 0.5, 0.99999, 0.99999, 1.0, 0.5,
                                    0.6948738181336791, 0.0, 0.5, 0.09892670602268705, 0.0, 0.0001220703125, 0.0, 1.0,
                                    0.0001220703125, 0.6702518828984371, 0.99999, 0.99999, 0.5, 0.3214316081557337, 0.5,
                                    0.8787563637005328, 0.0, 0.99999, 0.8635583564380789, 0.9542346823110904,
                                    0.5780027074552503, 0.0001220703125, 1.0, 0.3726909090455176, 0.9483884952530971,
                                    0.7474482726154514, 0.99999, 0.9972381631497077, 0.00594533218984139,
                                    0.1848325223713051, 0.0])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pair_params)
@example(PASSING_VERTEX)
def test_gradients_match_finite_differences_hypothesis(kp):
    kind, u = kp
    C, T, sa, sb = build_pair(kind, u)
    fd_check(C, T, sa, sb)


@pytest.mark.parametrize("kind", KINDS)
def test_gradients_match_finite_differences_each_kind(kind):
    """Every kind, with the pairs that overlap (a test that sees only empty pairs checks nothing)."""
    rng = np.random.default_rng(11)
    n = 0
    while n < 12:
        C, T, sa, sb = build_pair(kind, rng.random(NPAR))
        r = fd_check(C, T, sa, sb, rng=rng)
        n += r is not None and r["area"] > 0
    assert n == 12


def test_gradients_one_sided_form():
    rng = np.random.default_rng(5)
    for _ in range(20):
        C, T, sa, sb = build_pair("generic", rng.random(NPAR))
        fd_check(C, T, sa, sb, wa=0.0, wb=1.0, rng=rng)


def test_reflex_corner_gradients():
    """A boundary vertex at a reflex corner (two free edges meeting at 270 degrees, the body an L):
    the elements that touch it only at that vertex take the larger of the two edge lines."""
    V = np.array([0.3, 0.4])
    n1, n2 = np.array([0.0, 1.0]), np.array([1.0, 0.0])  # outward normals of the two free edges at V
    Xb = np.array([V, V + [-0.9, -0.2], V + [-0.1, -0.8]])  # inside the body, below-left of V
    sb = {"boundary": [True, False, False], "vertex": [2, 1, 1], "normals": np.array([[n1, n2], [n1, n1], [n1, n1]])}
    pts = Xb[0] + np.array([[-0.3, -0.1], [-0.1, -0.3], [-0.2, -0.2], [-0.05, -0.4]])
    g = K.depth_value(Xb, sb, pts)
    np.testing.assert_allclose(g, np.maximum((V - pts) @ n1, (V - pts) @ n2), rtol=0, atol=4 * U)
    f = K.depth_field(Xb, sb)
    assert len(f["pieces"]) == 2 and f["features"] == 1
    rng = np.random.default_rng(3)
    n = 0
    for _ in range(40):
        C = V + rng.normal(0, 0.35, 2) + np.array([[0.0, 0.0], [0.6, 0.1], [0.2, 0.5]]) @ rot(np.eye(2), rng.random() * 6.3)
        if tri_area(C) < 0:
            C = C[::-1].copy()
        sa = {"free": [True, bool(rng.random() < 0.5), False]}
        r = fd_check(C, Xb, sa, sb, rng=rng)
        n += r is not None and r["area"] > 0
    assert n >= 10


def test_coincident_and_shared_vertices():
    """Vertices of C exactly on vertices of T (a shared corner, and C = T itself)."""
    sb = {"free": [True, False, False]}
    sa = {"free": [True, True, True]}
    for C in (np.array([[0.0, 0.0], [0.5, -0.3], [0.4, 0.4]]), T1.copy(), np.array([[1.0, 0.0], [0.2, 0.5], [0.3, -0.2]])):
        if tri_area(C) < 0:
            C = C[::-1].copy()
        r = contact(C, sa, T1, sb)
        assert r["area"] > 0
        assert np.all(np.isfinite(analytic_vector(r)))
    # C = T1: Omega = T1, g_b = y, g_a = T1's distance to its own boundary (incentre pieces)
    r = contact(T1, sa, T1, sb)
    A, rin = 0.5, (2 - math.sqrt(2)) / 2
    assert r["Ib"] == pytest.approx(A / 3, abs=4 * U)
    assert r["Ia"] == pytest.approx(A * rin / 3, abs=4 * U)


# ---------------------------------------------------------------------------------------------
# analytical values of single pairs


def test_lone_triangle_field_is_the_incentre_split():
    X = np.array([[0.1, -0.2], [1.3, 0.1], [0.4, 0.9]])
    spec = {"free": [True, True, True]}
    f = K.depth_field(X, spec)
    assert len(f["pieces"]) == 3 and not f["interpolated"]
    l = [np.linalg.norm(X[(k + 1) % 3] - X[k]) for k in range(3)]
    A = tri_area(X)
    r = 2 * A / sum(l)
    inc = sum(l[(k + 1) % 3] * X[k] for k in range(3)) / sum(l)
    assert K.depth_value(X, spec, inc[None])[0] == pytest.approx(r, abs=8 * U)
    # integral over the whole triangle: r A / 3 (each incentre sub-triangle: l_k r^2 / 6)
    big = np.array([[-5.0, -5.0], [10.0, -5.0], [-5.0, 10.0]])
    res = contact(X, spec, big, {"free": [True, False, False]}, wa=1.0, wb=0.0)
    assert res["Ia"] == pytest.approx(r * A / 3, abs=16 * U)
    assert res["phi"] == pytest.approx(r * A / 3, abs=16 * U)


def test_interpolated_field():
    X = np.array([[0.0, 0.0], [2.0, 0.3], [0.5, 1.5]])
    spec = {"depths": [0.1, 0.4, 0.7]}
    f = K.depth_field(X, spec)
    assert f["interpolated"] and len(f["pieces"]) == 1
    np.testing.assert_allclose(K.depth_value(X, spec, X), [0.1, 0.4, 0.7], rtol=0, atol=4 * U)


def test_pieces_agree_with_features():
    """The pieces tile the plane with the value of g (min over the features, max for a reflex vertex)."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        C, T, sa, sb = build_pair("generic", rng.random(NPAR))
        f = K.depth_field(T, sb)
        pts = T.mean(0) + rng.normal(0, 0.5, (50, 2))
        g = K.depth_value(T, sb, pts)
        # inside the triangle exactly one piece region holds each point (up to ties) with the value g
        bc = np.linalg.solve(np.c_[T[1] - T[0], T[2] - T[0]], (pts - T[0]).T).T
        inside = (bc[:, 0] > 1e-9) & (bc[:, 1] > 1e-9) & (bc.sum(1) < 1 - 1e-9)
        for p, gv in zip(pts[inside], g[inside]):
            vals = [pc["alpha"] + pc["beta"] @ p for pc in f["pieces"] if np.all(pc["cuts"][:, 0] + pc["cuts"][:, 1:] @ p >= -1e-12)]
            assert vals and max(abs(v - gv) for v in vals) <= 1e-11 * (1 + abs(gv))


def test_contained_fragment_feels_half_P_A_grad_g():
    """A fragment wholly inside a target element with one free edge: Ib = A g_b(centroid), the
    force on the fragment -(P/2) A grad g_b = (P/2) A n (towards the free edge), on the target the
    opposite; the overlap-area potentials give such a pair nothing."""
    rng = np.random.default_rng(9)
    P = 3.0
    count = 0
    for _ in range(50):
        C, T, sa, sb = build_pair("contained", rng.random(NPAR))
        sb = {"free": [True, False, False]}
        r = contact(C, sa, T, sb, P)
        if not r["contained"] or abs(r["area"] - tri_area(C)) > 1e-14:
            continue
        A = tri_area(C)
        e = T[1] - T[0]
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        gb = n @ (T[0] - C.mean(0))
        phi_round, f_round = rounding_scales(C, T, sa, sb, r)
        assert abs(r["Ib"] - A * gb) <= 32 * phi_round
        Fa = -r["dphi_dx_a"].sum(0)
        np.testing.assert_allclose(Fa, P / 2 * A * n, rtol=0, atol=64 * P * f_round)
        np.testing.assert_allclose(-r["dphi_dx_b"].sum(0), -P / 2 * A * n, rtol=0, atol=64 * P * f_round)
        count += 1
    assert count >= 25


# Pairs where the two orders differed by rounding before the kernel's canonical order (found by
# hypothesis against the rounding models the symmetry test had then). A vertex on a nearly collinear
# edge (7.5e-7 rad): the orders differed by 3.7e-15.
GRAZING_VERTEX = ("vertex_vertex", [2.0**-23, 1.0] + [0.0] * 9 + [0.5] + [0.0] * 4 + [1.0] + [0.0] * 35)


# Two vertices at a grazing crossing (the suite of 3e0c356).
GRAZING_VERTICES = ("vertex_vertex", [0.0001220703125000004] + [0.0] * 12 + [1.0, 0.0, 0.08288574218750001] + [0.0] * 20
                    + [1.0] + [0.0] * 5 + [1.0] + [0.0] * 9)


# Two triangles touching along collinear edges whose lines differ by rounding: an overlap one ulp
# thick (phi 2e-33, forces 4e-17), where the gradients summed to 4.3e-19 against a floor of 9.3e-30
# before the floor knew the overlap's thickness (found by hypothesis; the same before and after the
# pair record of 2026-12-22).
ULP_THICK_SLIVER = ("vertex_vertex", [0.5, 0.0, 0.0, 1.0] + [0.0] * 7 + [0.5] + [0.0] * 40)


# Two grazing vertices: 8.2e-13 in forces of 0.02, 1.1x the rounding model's bound.
GRAZING_VERTEX_PAIR = ("vertex_vertex", [2.0**-13, 0.0, 0.5] + [0.0] * 10 + [1.0, 0.0, 0.40625] + [0.0] * 20
                       + [1.0] + [0.0] * 5 + [1.0] + [0.0] * (NPAR - 43))


@settings(max_examples=300, deadline=None)
@given(pair_params, st.sampled_from([(0.5, 0.5), (0.0, 1.0), (0.3, 0.7)]))
@example(GRAZING_VERTEX, (0.5, 0.5))
@example(GRAZING_VERTICES, (0.5, 0.5))
@example(GRAZING_VERTEX_PAIR, (0.5, 0.5))
@example(ULP_THICK_SLIVER, (0.0, 1.0))
def test_roles_are_symmetric(kp, weights):
    """Swapping contactor and target, with their weights, gives the same phi and the same forces
    bit for bit: the kernel evaluates a pair in one canonical order (DepthContact.hpp). In exact
    arithmetic the potential is symmetric; in floating point the clipping's order and origin would
    change the rounding (8.2e-13 of forces of 0.02 at grazing vertices), and where an edge of one
    lies on an edge line of the other the one-sided derivative the tags pick."""
    kind, u = kp
    wa, wb = weights
    C, T, sa, sb = build_pair(kind, u)
    r1 = K.depth_contact(C, sa, T, sb, 1.0, wa, wb)
    r2 = K.depth_contact(T, sb, C, sa, 1.0, wb, wa)
    assert r1["phi"] == r2["phi"] and r1["area"] == r2["area"]
    assert (r1["Ia"], r1["Ib"]) == (r2["Ib"], r2["Ia"])
    for x, y in (("dphi_dx_a", "dphi_dx_b"), ("dphi_dn_a", "dphi_dn_b")):
        assert np.array_equal(r1[x], r2[y]) and np.array_equal(r1[y], r2[x])


# Vertex pairs whose overlap (1.1e-22 m^2) only the kernel's canonical order (target first) finds:
# the floors took the other order's empty polygon (found by hypothesis after the canonical order).
SLIVER_ONE_ORDER = ("vertex_vertex", [1.0, 0.0, 0.0, 0.0, 0.5] + [0.0] * (NPAR - 5))
SLIVER_ONE_ORDER_B = ("vertex_vertex", [1.0, 0.0, 0.0, 0.0, 0.5, 0.501220703125] + [0.0] * (NPAR - 6))


@settings(max_examples=300, deadline=None)
@given(pair_params)
@example(ULP_THICK_SLIVER)
@example(SLIVER_ONE_ORDER)
@example(SLIVER_ONE_ORDER_B)
def test_total_force_and_moment_vanish(kp):
    """phi is invariant under a translation of the pair (normals fixed) and a rotation (normals turning
    with it): the 6 nodal gradients sum to zero, and their moment plus n x dphi/dn of every normal too.
    Floors: the rounding of the sums, and the rounding ~u L of the overlap's vertices, which is a
    relative error u L / w of whatever is integrated over an overlap of thickness w = 2 S / perimeter
    (negligible for a real contact, of order one for an overlap as thin as the rounding)."""
    kind, u = kp
    C, T, sa, sb = build_pair(kind, u)
    r = contact(C, sa, T, sb)
    g = np.vstack([r["dphi_dx_a"], r["dphi_dx_b"]])
    _, f_round = rounding_scales(C, T, sa, sb, r)
    f_thin = 0.0
    if r["area"] > 0:
        per = max(perimeter(p) for p in overlap_polygons(C, T))
        L = max(np.linalg.norm(Y[(k + 1) % 3] - Y[k]) for Y in (C, T) for k in range(3))
        f_thin = U * L / (2 * r["area"] / per) * np.abs(g).max()
    assert np.abs(g.sum(0)).max() <= 32 * f_round + 8 * f_thin
    X = np.vstack([C, T])
    na, nb = np.asarray(sa["normals"]), np.asarray(sb["normals"])
    mom = cross(X, g).sum() + cross(na, r["dphi_dn_a"]).sum() + cross(nb, r["dphi_dn_b"]).sum()
    assert abs(mom) <= (64 * f_round + 8 * f_thin) * (1 + np.abs(X).max())


# A right-angled corner element of a 'diagonal'-pattern block touched at its corner: the line of the
# corner's other edge and the element's free edge are equally distant on the corner's bisector, which
# is the element's own diagonal, an edge of the overlap. The pair and the depth descriptions of
# tests/test_depth_contact.py's bounce at dt = 2e-3, step 251 (the law's, dumped from the run): the
# contactor's top-right element and the other block's bottom-right one, a 2e-4 corner overlap.
CORNER_A = np.array([[0.5, 0.5250999999999972], [1.0, 0.5250999999999972], [1.0, 1.0250999999999972]])
CORNER_SPEC_A = {"free": [False, True, False], "boundary": [False, True, True], "vertex": [1, 1, 3], "depths": [0.5, 0.0, 0.0],
                 "normals": np.array([[[0.0, 0.0], [0.0, 0.0]], [[1.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [0.0, 1.0]]])}
CORNER_B = np.array([[0.8, 1.0249000000000028], [1.3, 1.0249000000000028], [1.3, 1.5249000000000026]])
CORNER_SPEC_B = {"free": [True, True, False], "boundary": [True, True, True], "vertex": [1, 3, 1], "depths": [0.0, 0.0, 0.0],
                 "normals": np.array([[[0.0, -1.0], [0.0, -1.0]], [[0.0, -1.0], [1.0, 0.0]], [[1.0, 0.0], [1.0, 0.0]]])}


def test_corner_touched_on_its_bisector_feels_balanced_forces():
    """The pair above gave the contactor a force along x only and the target one along y only (the
    boundary term of the overlap edge on the diagonal was lost with a zero-area part of the split
    overlap): total 2e-8 against gradients of 2e-8. Now the gradients sum to zero to round-off and
    match central differences, there and wherever the corner meets the target's bottom edge."""
    r = fd_check(CORNER_A, CORNER_B, CORNER_SPEC_A, CORNER_SPEC_B)
    assert r is not None and r["area"] > 0
    _, f_round = rounding_scales(CORNER_A, CORNER_B, CORNER_SPEC_A, CORNER_SPEC_B, r)
    assert np.abs(r["dphi_dx_a"].sum(0) + r["dphi_dx_b"].sum(0)).max() <= 32 * f_round
    checked = 0
    for depth in 10.0 ** -np.arange(2.0, 9.0, 0.5):
        for dx in (-0.3, -0.1, 0.0, 0.137):
            T = CORNER_B + [dx, CORNER_A[2, 1] - CORNER_B[0, 1] - depth]
            r = contact(CORNER_A, CORNER_SPEC_A, T, CORNER_SPEC_B)
            if not r["area"] > 0:
                continue
            _, f_round = rounding_scales(CORNER_A, T, CORNER_SPEC_A, CORNER_SPEC_B, r)
            assert np.abs(r["dphi_dx_a"].sum(0) + r["dphi_dx_b"].sum(0)).max() <= 32 * f_round, (depth, dx)
            checked += 1
    assert checked >= 40


def test_no_overlap_no_potential():
    C = T1 + [1.5, 0.0]
    r = contact(C, {"free": [True] * 3}, T1, {"free": [True] * 3})
    assert r["phi"] == 0 and r["area"] == 0 and np.all(analytic_vector(r) == 0)


# ---------------------------------------------------------------------------------------------
# two deforming meshes: the normals' dependence on the nodes, chained as the caller must


def jittered_grid(x0, y0, w, h, nx, ny, rng, jitter):
    nodes, tris = grid_mesh(np.linspace(x0, x0 + w, nx + 1), np.linspace(y0, y0 + h, ny + 1), lambda i, j: (i + j) % 2 == 0)
    return nodes + jitter * min(w / nx, h / ny) * (rng.random(nodes.shape) - 0.5), tris


@pytest.mark.parametrize("seed", range(4))
def test_mesh_gradient_with_the_normals_chained(seed):
    """Two deformed meshes overlapping at a corner, every boundary node a corner or reflex vertex
    whose normals follow its two boundary edges: the kernel's nodal gradients plus normal_chain of
    its d phi/dn are the central differences of the total phi (reference nodal depths fixed), for
    every nodal coordinate of both bodies (Richardson tolerance + measured rounding, the stencil
    variation only where a pair changes its parts)."""
    rng = np.random.default_rng(seed)
    A = jittered_grid(0.0, 0.0, 1.0, 1.0, 3, 3, rng, 0.3)
    B = jittered_grid(0.75, 0.7, 1.2, 0.9, 3, 2, rng, 0.3)
    da, db = mesh_specs(*A)[0], mesh_specs(*B)[0]
    ref_a = np.zeros(len(A[0]))
    ref_b = np.zeros(len(B[0]))
    for specs, tris, ref in ((da, A[1], ref_a), (db, B[1], ref_b)):
        for sp, t in zip(specs, tris):
            ref[t] = sp["depths"]
    kinds = set(mesh_specs(*A)[2]) | set(mesh_specs(*B)[2])  # 1: interior nodes (and straight ones)
    assert {2, 3} <= kinds  # both reflex and convex vertices occur

    def total(na, nb, sig=None):
        return mesh_potential((na, A[1]), (nb, B[1]), 1.0, 0.5, 0.5, True, ref_a, ref_b, sig)

    sig0 = []
    phi, ga, gb, dna, dnb = total(A[0], B[0], sig0)
    assert phi > 0 and len(sig0) >= 3
    an = np.vstack([ga + normal_chain(A[0], A[1], dna), gb + normal_chain(B[0], B[1], dnb)]).ravel()
    x0 = np.vstack([A[0], B[0]]).ravel()
    na = len(A[0])
    noise = 0.0
    for _ in range(4):
        d = rng.standard_normal(x0.size)
        d *= 64 * U / np.linalg.norm(d)
        xs = (x0 + d).reshape(-1, 2)
        noise = max(noise, abs(total(xs[:na], xs[na:])[0] - phi - an @ d))
    noise += 16 * U * phi
    h = 1e-6
    for k in range(x0.size):
        vals, sigs, ans = [], [], []
        for s in (1.0, -1.0, 0.5, -0.5):
            x = x0.copy()
            x[k] += s * h
            xs = x.reshape(-1, 2)
            sg = []
            r = total(xs[:na], xs[na:], sg)
            vals.append(r[0])
            sigs.append(sg)
            ans.append(np.vstack([r[1] + normal_chain(xs[:na], A[1], r[3]), r[2] + normal_chain(xs[na:], B[1], r[4])]).ravel()[k])
        D1 = (vals[0] - vals[1]) / (2 * h)
        D2 = (vals[2] - vals[3]) / h
        tol = 2 * abs(D1 - D2) + 8 * noise / h + 16 * U * np.abs(an).max()
        if any(sg != sig0 for sg in sigs):
            tol += max(abs(a - an[k]) for a in ans)
        assert abs(an[k] - D2) <= tol, f"coordinate {k}: analytic {an[k]!r} FD {D2!r} tol {tol:.2e}"


# ---------------------------------------------------------------------------------------------
# flat punch over multi-element meshes

TARGETS = dict(FLAT_TARGETS, two_layers=dict(top_layers=[0.006, 0.02], nx=36, jitter=0.3))


def target(name):
    return named_target(name, TARGETS)


@pytest.mark.parametrize("name", sorted(TARGETS))
@pytest.mark.parametrize("punch", [(3, 1), (3, 3)])
@pytest.mark.parametrize("x0", [0.0, 0.37])
def test_flat_punch_force(name, punch, x0):
    """A rigid punch of width L pressed delta into the flat top: F = P delta (L - delta/2) in the
    symmetric form (its corners: g_a = min of two distances), P delta L in the one-sided form, to
    round-off, on every target mesh; the total force on both bodies vanishes."""
    delta, P = 0.01, 2.0
    tgt = target(name)
    pm = punch_mesh(L_P, H_P, *punch, x0=x0, y0=-delta)
    phi, ga, gb, _, _ = mesh_potential(pm, tgt, P)
    F = -ga[:, 1].sum()
    assert abs(F / (P * delta * (L_P - delta / 2)) - 1) <= 64 * U
    assert abs(phi / (P / 2 * (delta**2 * L_P - delta**3 / 3)) - 1) <= 64 * U
    assert abs(ga[:, 0].sum()) <= 64 * U * F and np.abs(ga.sum(0) + gb.sum(0)).max() <= 64 * U * F
    phi1, ga1, _, _, _ = mesh_potential(pm, tgt, P, wa=0.0, wb=1.0)
    assert abs(-ga1[:, 1].sum() / (P * delta * L_P) - 1) <= 64 * U
    assert abs(phi1 / (P * delta**2 * L_P / 2) - 1) <= 64 * U


@pytest.mark.parametrize("name", ["random", "graded"])
@pytest.mark.parametrize("punch", [(3, 1), (3, 3), (12, 4)])
def test_flat_punch_force_with_split_corners(name, punch):
    """Punch meshes whose bottom corners are shared by two triangles, each holding one of the
    corner's edges and reaching past its bisector: with the corner kind (both edge lines at a
    convex corner) still P delta (L - delta/2) to round-off; the notes' rule (the averaged normal at
    a vertex not on the element's free edges, nothing at one that is) overestimates g there."""
    delta, P = 0.01, 1.0
    tgt = target(name)
    pm = punch_mesh(L_P, H_P, *punch, x0=0.37, y0=-delta, split_corners=True)
    ref = P * delta * (L_P - delta / 2)
    _, ga, _, _, _ = mesh_potential(pm, tgt, P)
    assert abs(-ga[:, 1].sum() / ref - 1) <= 64 * U
    _, ga, _, _, _ = mesh_potential(pm, tgt, P, corners=False)
    assert -ga[:, 1].sum() / ref - 1 > 1e-5  # measured 1.4e-4 (3x1, 12x4), 1.1e-2 (3x3)


def test_two_layer_target_is_reached_below_its_boundary_layer():
    """In the two-layer mesh delta = 0.01 crosses the first layer (0.006 +- 30 %): the punch overlaps
    elements with no boundary node, whose depth is the interpolation of the nodal depths."""
    nodes, tris = target("two_layers")
    specs, _, _ = mesh_specs(nodes, tris)
    lowest_top_row = -0.006 * 1.15
    deep = [s for s, t in zip(specs, tris) if not any(s["boundary"]) and nodes[t, 1].max() > -0.01 and abs(nodes[t, 0]).max() < 1.5]
    assert deep and nodes[tris][:, :, 1].max(1).min() < lowest_top_row


# ---------------------------------------------------------------------------------------------
# tilted punch: rotational stiffness


def punch_phi_exact(theta, delta, L, P):
    """phi of a rigid rectangle (bottom width L) turned by theta about its bottom centre, which lies
    delta below a half-plane's flat top (symmetric form; both boundaries far away). In the punch
    frame the top is v = h(u) = delta/cos - u tan; integral of g_b = cos/2 int h^2, of g_a = 1/2 int h^2
    less the two corner wedges where the side is nearer than the bottom: a^3/(6 (1 + t)) and
    b^3/(6 (1 - t)), a, b = h(-L/2), h(L/2)."""
    c, t = np.cos(theta), np.tan(theta)
    a, b = delta / c + t * L / 2, delta / c - t * L / 2
    ih2 = (delta / c) ** 2 * L + t**2 * L**3 / 12  # int of h^2 over u (= (a^3 - b^3)/(3 t), without its cancellation)
    Ia = ih2 / 2 - a**3 / (6 * (1 + t)) - b**3 / (6 * (1 - t))
    Ib = c / 2 * ih2
    return P / 2 * (Ia + Ib)


def punch_phi_exact_one_sided(theta, delta, L, P):
    """The one-sided form's phi = P integral of g_b: P cos/2 int h^2 (stiffness P L^3/12 + P L delta^2/2)."""
    c, t = np.cos(theta), np.tan(theta)
    return P * c / 2 * ((delta / c) ** 2 * L + t**2 * L**3 / 12)


def punch_dphi_dtheta_exact(theta, delta, L, P, phi=punch_phi_exact):
    h = 1e-30
    return (phi(theta + 1j * h, delta, L, P)).imag / h  # complex step: exact to rounding


def turned(nodes, theta, c):
    return rot(nodes, theta, about=c)


def punch_dphi_dtheta(pm, tgt, theta, c, P, wa=0.5, wb=0.5):
    """dphi/dtheta of the punch turned by theta about c, from the kernel's gradients: the nodes move
    by zhat x (x - c), every vertex normal turns by zhat x n."""
    nodes, tris = pm
    nr = turned(nodes, theta, c)
    phi, ga, _, dna, _ = mesh_potential((nr, tris), tgt, P, wa, wb)
    _, normals, _ = mesh_specs(nr, tris)
    return phi, cross(nr - c, ga).sum() + cross(normals, dna).sum()


@pytest.mark.parametrize("name", ["random", "graded"])
@pytest.mark.parametrize("punch", [(3, 1), (3, 3)])
def test_tilted_punch_rotational_stiffness(name, punch):
    """The moment of the tilted punch is the closed form's, and so its stiffness: exactly
    k = P L^3/12 - P delta L^2/4 + 5 P L delta^2/4 - 5 P delta^3/6 (the notes' 1 - 3 delta/L is its
    first order), the same on every mesh."""
    delta, P, x0 = 0.01, 1.0, 0.37
    tgt = target(name)
    pm = punch_mesh(L_P, H_P, *punch, x0=x0, y0=-delta)
    c = np.array([x0, -delta])
    for th in (-2e-3, 1e-3, 3e-3):
        phi, d = punch_dphi_dtheta(pm, tgt, th, c, P)
        assert abs(phi / punch_phi_exact(th, delta, L_P, P) - 1) <= 256 * U
        de = punch_dphi_dtheta_exact(th, delta, L_P, P)
        assert abs(d - de) <= 256 * U * P * delta * L_P**2
    h = 1e-5
    k = (punch_dphi_dtheta(pm, tgt, h, c, P)[1] - punch_dphi_dtheta(pm, tgt, -h, c, P)[1]) / (2 * h)
    ke = (punch_dphi_dtheta_exact(h, delta, L_P, P) - punch_dphi_dtheta_exact(-h, delta, L_P, P)) / (2 * h)
    assert abs(k - ke) <= 512 * U * P * delta * L_P**2 / h
    k0 = P * L_P**3 / 12 - P * delta * L_P**2 / 4 + 5 * P * L_P * delta**2 / 4 - 5 * P * delta**3 / 6
    # the central difference of the closed form converges to k0 as h^2 (Richardson bound)
    ke2 = (punch_dphi_dtheta_exact(h / 2, delta, L_P, P) - punch_dphi_dtheta_exact(-h / 2, delta, L_P, P)) / h
    assert abs(ke2 - k0) <= 2 * abs(ke - ke2) + 512 * U * P * delta * L_P**2 / h


def test_tilted_punch_one_sided():
    """The one-sided form (the target's depth only): phi and its moment are the closed form's."""
    delta, P, x0 = 0.01, 1.0, 0.37
    tgt = target("random")
    pm = punch_mesh(L_P, H_P, 3, 3, x0=x0, y0=-delta)
    c = np.array([x0, -delta])
    for th in (-2e-3, 1e-3, 3e-3):
        phi, d = punch_dphi_dtheta(pm, tgt, th, c, P, 0.0, 1.0)
        assert abs(phi / punch_phi_exact_one_sided(th, delta, L_P, P) - 1) <= 256 * U
        de = punch_dphi_dtheta_exact(th, delta, L_P, P, punch_phi_exact_one_sided)
        assert abs(d - de) <= 256 * U * P * delta * L_P**2
