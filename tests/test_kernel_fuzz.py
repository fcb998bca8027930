"""Fuzz of the contact kernels on adversarial triangle pairs: shared vertices and edges, collinear
and overlapping edges, round-off overlaps, coincident and contained triangles, slivers, and tiny
(1e-9 m), unit and huge (1e6 m) triangles at the origin and 1e6 m away from it.

For every pair (1.2e6 in the suite; FDEM_FUZZ_PAIRS=N for a longer run) the overlap area, its
gradient and nodal derivatives, and the six nodal forces of the energy-conserving law (both
distributions) and of Munjiza's law are finite; the area lies in [0, min(A_C, A_T)]; the forces of
each law balance (momentum); grad S is the sum of the contactor's nodal derivatives; the Ig2's
separating-line pre-test (separatedForOverlap) separates no pair of S > 0 and does separate pairs
of every kind that has gaps, round-off gaps included. On a
subsample the area matches shapely (GEOS; where GEOS fails on near-collinear edges, which it does,
the exact clipping decides), and on a smaller one an exact rational clipping of the same double
inputs (fractions.Fraction), to 1e-11 L^2, L the pair's longest edge: the kernel's own
departures from the exact area are the dropped round-off slivers without a crossing (at most
1e4 eps L^2 = 2.2e-12 L^2, Overlap.hpp) and the 16-ulp inside band of the clip (~1e-14 L^2).
"""
import os
from fractions import Fraction

import numpy as np
import pytest

_fdem_kernels = pytest.importorskip("_fdem_kernels")

EPS = np.finfo(float).eps
AREA_TOL = 1e-11  # x L^2, see the module docstring
PAIRS = int(os.environ.get("FDEM_FUZZ_PAIRS", 1_200_000))
BATCH = 100_000
SIZES = (1e-9, 1e-3, 1.0, 1e6)
OFFSETS = (0.0, 1e6)


def _twice_area(X):
    d1, d2 = X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]
    return d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]


def _ccw(X):
    """X with each clockwise triangle's last two nodes swapped."""
    X = X.copy()
    cw = _twice_area(X) < 0
    X[cw, 1], X[cw, 2] = X[cw, 2].copy(), X[cw, 1].copy()
    return X


def _random_triangles(rng, n, aspect=None):
    X = rng.uniform(-0.5, 0.5, (n, 3, 2))
    if aspect is not None:  # a sliver: the third node within aspect x the base length of the base line
        a, b = X[:, 0], X[:, 1]
        t = rng.uniform(-0.2, 1.2, (n, 1))
        nrm = np.stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]], axis=1)
        X[:, 2] = a + t * (b - a) + aspect[:, None] * nrm
    return _ccw(X)


def _pairs(rng, kind, n):
    """n pairs (C, T) of one adversarial kind, unit size about the origin."""
    T = _random_triangles(rng, n)
    perm = rng.integers(0, 3, n)
    roll = lambda X, k: np.stack([X[np.arange(n), (k + i) % 3] for i in range(3)], axis=1)
    if kind == "random":
        C = _random_triangles(rng, n) + rng.uniform(-0.3, 0.3, (n, 1, 2))
    elif kind == "shared_vertex":
        C = _random_triangles(rng, n)
        C[:, 0] = T[np.arange(n), perm]
        C = _ccw(C)
    elif kind == "shared_edge":  # mesh neighbours across an edge (S = 0), or folded onto it (S > 0)
        a, b = T[np.arange(n), perm], T[np.arange(n), (perm + 1) % 3]
        x = rng.uniform(-0.5, 0.5, (n, 2))
        C = _ccw(np.stack([b, a, x], axis=1))
    elif kind == "collinear":  # a contactor edge on the line of a target edge, partly overlapping it
        a, b = T[np.arange(n), perm], T[np.arange(n), (perm + 1) % 3]
        s, t = rng.uniform(-0.5, 1.5, (2, n, 1))
        x = rng.uniform(-0.5, 0.5, (n, 2))
        C = _ccw(np.stack([a + s * (b - a), a + t * (b - a), x], axis=1))
    elif kind == "roundoff":  # a hair across (or short of) a target edge: offsets of 1e-17..1e-11
        a, b = T[np.arange(n), perm], T[np.arange(n), (perm + 1) % 3]
        nrm = np.stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]], axis=1)  # outward
        d = rng.choice([-1, 1], (n, 1)) * 10.0 ** rng.uniform(-17, -11, (n, 1))
        C = _ccw(np.stack([b + d * nrm, a + d * nrm, b + d * nrm + rng.uniform(-0.5, 0.5, (n, 2))], axis=1))
    elif kind == "coincident":
        C = roll(T, perm)
    elif kind == "contained":
        c = T.mean(axis=1, keepdims=True)
        f = 10.0 ** rng.uniform(-6, -0.05, (n, 1, 1))
        small = c + f * (roll(T, perm) - c)
        swap = rng.random(n) < 0.5
        C = np.where(swap[:, None, None], T, small)
        T = np.where(swap[:, None, None], small, T)
    elif kind == "sliver":
        aspect = 10.0 ** rng.uniform(-14, -4, n)
        C = _random_triangles(rng, n, aspect) + rng.uniform(-0.2, 0.2, (n, 1, 2))
        T = np.where((rng.random(n) < 0.5)[:, None, None], _random_triangles(rng, n, aspect[::-1]), T)
    else:
        raise ValueError(kind)
    return C, T


KINDS = ("random", "shared_vertex", "shared_edge", "collinear", "roundoff", "coincident", "contained", "sliver")


def _scaled(C, T, size, offset):
    return C * size + offset, T * size + offset


def _batch(rng, n):
    """n pairs, every kind at every size and offset, and the facts to check them."""
    kinds = rng.integers(0, len(KINDS), n)
    size = np.array(SIZES)[rng.integers(0, len(SIZES), n)]
    offset = np.array(OFFSETS)[rng.integers(0, len(OFFSETS), n)] * rng.choice([-1, 1], n)
    C = np.empty((n, 3, 2))
    T = np.empty((n, 3, 2))
    for k, kind in enumerate(KINDS):
        sel = np.flatnonzero(kinds == k)
        c, t = _pairs(rng, kind, len(sel))
        C[sel], T[sel] = _scaled(c, t, size[sel, None, None], offset[sel, None, None])
    # what the scene allows: both triangles counter-clockwise with a positive area as the doubles
    # give it (the element inversion check stops a run before any element reaches zero area)
    o = T[:, :1]
    keep = (_twice_area(C - o) > 0) & (_twice_area(T - o) > 0)
    return C[keep], T[keep], kinds[keep], size[keep]


def _longest_edge(C, T):
    e = lambda X: np.linalg.norm(X[:, [1, 2, 0]] - X, axis=2).max(axis=1)
    return np.maximum(e(C), e(T))


def _run(C, T, rng):
    n = len(C)
    o = T[:, :1]
    Sd = (_twice_area(C - o) + _twice_area(T - o)) / 4
    L = _longest_edge(C, T)
    v = rng.uniform(-1, 1, (n, 3, 2)) * L[:, None, None]  # deforming: the nodes move independently
    out = _fdem_kernels.kernel_fuzz_batch(C, T, v, np.zeros_like(v), Sd, p=1.0, mu=0.5, dt=1e-3)
    return out, L, Sd


def _exact_area(C, T):
    """Area of C clipped by T's three half-planes in exact rational arithmetic."""
    poly = [(Fraction(x), Fraction(y)) for x, y in C]
    t = [(Fraction(x), Fraction(y)) for x, y in T]
    for j in range(3):
        (ox, oy), (px, py) = t[j], t[(j + 1) % 3]
        ex, ey = px - ox, py - oy
        side = lambda q: ex * (q[1] - oy) - ey * (q[0] - ox)
        out = []
        for i, P in enumerate(poly):
            Q = poly[(i + 1) % len(poly)]
            sP, sQ = side(P), side(Q)
            if sP >= 0:
                out.append(P)
            if (sP >= 0) != (sQ >= 0):
                f = sP / (sP - sQ)
                out.append((P[0] + f * (Q[0] - P[0]), P[1] + f * (Q[1] - P[1])))
        poly = out
        if not poly:
            return Fraction(0)
    twice = sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                for i in range(len(poly)))
    return twice / 2


def test_kernels_stay_finite_balanced_and_bounded_on_adversarial_pairs():
    rng = np.random.default_rng(20240613)
    done = 0
    seen = np.zeros(len(KINDS), int)
    separated_seen = np.zeros(len(KINDS), int)
    while done < PAIRS:
        C, T, kinds, size = _batch(rng, BATCH)
        out, L, Sd = _run(C, T, rng)
        S, grad, dS = out["area"], out["grad"], out["dS_dx"]
        for name in ("area", "grad", "dS_dx", "paper", "variational", "munjiza"):
            bad = ~np.isfinite(out[name]).reshape(len(C), -1).all(axis=1)
            assert not bad.any(), f"{name} not finite for {bad.sum()} pairs, e.g. C = {C[bad][0].tolist()}, " \
                                  f"T = {T[bad][0].tolist()} ({KINDS[kinds[bad][0]]})"
        o = T[:, :1]
        amin = np.minimum(_twice_area(C - o), _twice_area(T - o)) / 2
        assert (S >= 0).all()
        over = S - amin > AREA_TOL * L ** 2
        assert not over.any(), f"S above the smaller triangle's area: C = {C[over][0].tolist()}, T = {T[over][0].tolist()}"
        # grad S is the sum of the contactor's nodal derivatives, and all six sum to zero (S is
        # invariant under a translation of both): rounding of terms of size L
        # (a pair taken as contained, grad = 0, may have target edges shorter than the kernel's 1e4 ulp
        # run threshold, whose b n the contactor's derivatives still hold: up to 1e4 eps L)
        contained = (S > 0) & ~np.abs(grad).any(axis=1)
        slack = np.where(contained, 2e4, 64) * EPS * L
        assert (np.abs(dS[:, :3].sum(axis=1) - grad).max(axis=1) <= slack).all()  # the same terms, summed otherwise
        assert (np.abs(dS.sum(axis=1)) <= 64 * EPS * L[:, None]).all()
        for law in ("paper", "variational", "munjiza"):
            f = out[law]
            # rounding of the forces themselves and of the pair's force scale p L (p = 1): a sliver can
            # produce round-off forces (~1e-15 p L) that balance only to eps p L
            scale = np.abs(f).sum(axis=(1, 2)) + L
            net = np.abs(f.sum(axis=1)).max(axis=1)
            unbalanced = net > 64 * EPS * scale
            assert not unbalanced.any(), f"{law}: net force {net[unbalanced][0]} of {scale[unbalanced][0]} for " \
                                         f"C = {C[unbalanced][0].tolist()}, T = {T[unbalanced][0].tolist()}"
        # no force where there is no overlap (energy-conserving laws)
        assert not np.abs(out["paper"][S == 0]).any() and not np.abs(out["variational"][S == 0]).any()
        # the Ig2's separating-line pre-test settles only pairs whose overlap is exactly zero
        sep = out["separated"]
        wrong = sep & (S != 0)
        assert not wrong.any(), f"pre-test separated a pair of S = {S[wrong][0]}: C = {C[wrong][0].tolist()}, " \
                                f"T = {T[wrong][0].tolist()} ({KINDS[kinds[wrong][0]]})"
        separated_seen += np.bincount(kinds[sep], minlength=len(KINDS))
        seen += np.bincount(kinds, minlength=len(KINDS))
        done += len(C)
    assert (seen > PAIRS / len(KINDS) / 3).all(), dict(zip(KINDS, seen))  # every kind well represented
    # the pre-test met separated pairs of every kind that has them (pairs sharing a vertex or an edge,
    # coincident or contained have none), round-off gaps of up to 1e-11 L included: its margin is 2.2e-12 L
    has_gaps = [KINDS.index(kind) for kind in ("random", "collinear", "roundoff", "sliver")]
    assert (separated_seen[has_gaps] > 0).all(), dict(zip(KINDS, separated_seen))


def test_overlap_area_matches_shapely_and_exact_clipping():
    shapely = pytest.importorskip("shapely.geometry")
    rng = np.random.default_rng(7)
    C, T, kinds, size = _batch(rng, 8_000)
    S = _fdem_kernels.overlap_batch(C, T)["area"]
    L = _longest_edge(C, T)
    # shapely on coordinates relative to T[0] (GEOS works in absolute coordinates, whose rounding at
    # 1e6 m would swamp a 1e-9 m triangle): the subtraction rounds by eps L at most
    o = T[:, :1]
    Cr, Tr = C - o, T - o
    ref = np.array([shapely.Polygon(c).intersection(shapely.Polygon(t)).area for c, t in zip(Cr, Tr)])
    err = np.abs(S - ref) / L ** 2
    # GEOS is not robust on near-collinear edges (measured: 7 of 24000 pairs of the roundoff and
    # collinear kinds off by up to 0.11 L^2, e.g. a full overlap reported for two mesh neighbours
    # a hair apart); the exact clipping decides those
    disputed = np.flatnonzero(err > AREA_TOL)
    assert len(disputed) <= 1e-3 * len(C)
    for i in disputed:
        exact = float(_exact_area(C[i], T[i]))
        assert abs(S[i] - exact) <= AREA_TOL * L[i] ** 2, (KINDS[kinds[i]], S[i], exact, ref[i], C[i].tolist(), T[i].tolist())
    # exact rational clipping of the very doubles given to the kernel, every kind at every size and offset
    pick = np.concatenate([np.flatnonzero(kinds == k)[:60] for k in range(len(KINDS))])
    exact = np.array([float(_exact_area(C[i], T[i])) for i in pick])
    err = np.abs(S[pick] - exact) / L[pick] ** 2
    assert err.max() <= AREA_TOL, (err.max(), KINDS[kinds[pick][err.argmax()]])


def test_exactly_degenerate_triangles_give_no_contact_and_no_nan():
    """Zero-area triangles are outside what a scene holds (the element inversion check stops the run
    first), but the kernels must not turn them into NaN: no overlap, no force."""
    rng = np.random.default_rng(3)
    n = 20_000
    T = _random_triangles(rng, n)
    a, b = T[:, 0], T[:, 1]
    t = rng.uniform(-0.5, 1.5, (n, 1))
    flat = np.stack([a, b, a + t * (b - a)], axis=1)  # the third node on the line of the first two
    for C, T2 in ((flat, T), (T, flat), (flat, flat[::-1].copy())):
        out, L, Sd = _run(C, T2, rng)
        for name in ("area", "grad", "dS_dx", "paper", "variational", "munjiza"):
            assert np.isfinite(out[name]).all(), name
        assert (out["area"] <= AREA_TOL * L ** 2).all()
