# Helpers shared by the stand-alone kernel tests (test_overlap_kernel.py, test_munjiza_kernel.py,
# test_cst_kernel.py): triangle geometry, the notes' printed-number comparison, and the pieces of
# their random contactor/target pair builders. Not a test module (pytest collects test_*.py only);
# the tests import it by name, the tests folder being on sys.path under pytest's rootdir-based
# import mode (as test_munjiza_contact.py imports from test_contact).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
from hypothesis import strategies as st


# ---------------------------------------------------------------------------------------------
# the notes' printed numbers


def printed(value, text):
    """value equals the number printed as `text` in the notes: within half a unit of its last digit."""
    mant = text.lower().split("e")[0]
    exp = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    tol = 0.5 * 10.0 ** (exp - decimals) * (1 + 1e-9)
    return abs(value - float(text)) <= tol


def assert_printed(values, texts):
    """Every entry of `values` (flattened) is printed(...) as the text at its place in `texts`."""
    values = np.atleast_1d(np.asarray(values, float)).ravel()
    assert len(values) == len(texts)
    for v, t in zip(values, texts):
        assert printed(v, t), f"{v!r} is not {t} as printed"


# ---------------------------------------------------------------------------------------------
# geometry


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def tri_area(X):
    """Signed area of the triangle X (3x2): positive when counter-clockwise."""
    X = np.asarray(X, float)
    return 0.5 * ((X[1, 0] - X[0, 0]) * (X[2, 1] - X[0, 1]) - (X[2, 0] - X[0, 0]) * (X[1, 1] - X[0, 1]))


def moment(X, f, p):
    """Moment about p of the forces f (n x 2) at the points X (n x 2)."""
    return float(np.sum(cross(X - p, f)))


def rot(X, a, about=(0.0, 0.0)):
    """The points X rotated by the angle a about the point `about`."""
    c, s = math.cos(a), math.sin(a)
    R = np.array([[c, -s], [s, c]])
    return (np.asarray(X) - about) @ R.T + about


def sensitivity(fn, C, T, delta):
    """Largest change of fn per unit input perturbation (max norm), at steps delta and 1e-4 delta: an
    edge crossing at a grazing angle theta is linear only for perturbations well below theta L, so
    the coarse step alone can miss (by orders of magnitude) the sensitivity that amplifies a rounding
    of the inputs. At each step, over random perturbations and the worst one of the linearisation:
    the row sums of the finite-difference Jacobian (one coordinate perturbed at a time), which bound
    the change for any perturbation of that size (random directions alone can fall short of it)."""
    rng = np.random.default_rng(1)
    y0 = np.asarray(fn(C, T))
    k = 0.0
    for step in (delta, 1e-4 * delta):
        for _ in range(6):
            d = rng.standard_normal((6, 2))
            d *= step / np.abs(d).max()
            k = max(k, np.abs(fn(C + d[:3], T + d[3:]) - y0).max() / step)
        rows = np.zeros(y0.shape)
        for i in range(12):
            d = np.zeros((6, 2))
            d.flat[i] = step
            rows += np.abs(fn(C + d[:3], T + d[3:]) - y0) / step
        k = max(k, float(rows.max()))
    return k


# ---------------------------------------------------------------------------------------------
# random pairs from uniform parameters (each test file has its own kinds on top of these)


def make_tri(cx, cy, size, angle, a, b):
    """The triangle (0, 0), (1, 0), (a, b) about its centroid, turned by `angle`, scaled by `size`
    and centred on (cx, cy); b > 0: counter-clockwise."""
    X = np.array([[0.0, 0.0], [1.0, 0.0], [a, b]])  # b > 0: counter-clockwise
    X -= X.mean(0)
    c, s = math.cos(angle), math.sin(angle)
    return X @ np.array([[c, s], [-s, c]]) * size + [cx, cy]


def pair_triangles(u, sliver_c=0, sliver_t=0, small=False):
    """Contactor C and target T of a random pair from the uniforms u[0..8] in [0, 1] (u[9], u[10]
    for slivers); T has edges of order 1 around the origin. Apexes (-0.5 + 2 u, 0.2 + 1.3 u) from
    u[1], u[2] (T) and u[5], u[6] (C); angles 2 pi u[0] (T), 2 pi u[4] (C); C of size
    10^(-0.7 + 1.2 u[3]) centred at 1.2 (u[7] - 0.5, u[8] - 0.5).
    sliver_c (sliver_t), if not 0: C's (T's) apex height is 10^(-2 - sliver_c u[9])
    (10^(-2 - sliver_t u[10])) instead; small: C's size is 10^(-2.5 + 1.5 u[3]) instead.
    Returns (C, T, size of C)."""
    aT, bT = -0.5 + 2 * u[1], 0.2 + 1.3 * u[2]
    aC, bC = -0.5 + 2 * u[5], 0.2 + 1.3 * u[6]
    sizeC = 10 ** (-0.7 + 1.2 * u[3])
    if sliver_c:
        bC = 10 ** (-2 - sliver_c * u[9])
    if sliver_t:
        bT = 10 ** (-2 - sliver_t * u[10])
    if small:
        sizeC = 10 ** (-2.5 + 1.5 * u[3])
    T = make_tri(0.0, 0.0, 1.0, 2 * math.pi * u[0], aT, bT)
    C = make_tri(1.2 * (u[7] - 0.5), 1.2 * (u[8] - 0.5), sizeC, 2 * math.pi * u[4], aC, bC)
    return C, T, sizeC


def edge_frame(T, u):
    """(i, j, e, inward): a vertex index i of C (from u[11]), an edge j of T (from u[12]), from T[j]
    to T[j + 1], as the vector e, and the unit normal pointing into T (counter-clockwise)."""
    i, j = int(3 * u[11]) % 3, int(3 * u[12]) % 3
    e = T[(j + 1) % 3] - T[j]
    inward = np.array([-e[1], e[0]]) / np.linalg.norm(e)
    return i, j, e, inward


def pair_strategy(kinds, npar):
    """Hypothesis strategy of (kind, npar uniforms in [0, 1]) for a build_pair(kind, u)."""
    return st.tuples(st.sampled_from(kinds), st.lists(st.floats(0, 1, allow_nan=False), min_size=npar, max_size=npar))


def draw_pairs(build_pair, npar, n, seed, kinds, keep):
    """n pairs build_pair(kind, npar numpy uniforms) with kind cycling through `kinds`, seeded with
    `seed`, keeping those for which keep(C, T) holds."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        C, T = build_pair(kinds[len(out) % len(kinds)], rng.random(npar))
        if keep(C, T):
            out.append((C, T))
    return out


def collinear_edges(C, T, dist):
    """Some edge of C lies on an edge line of T (within `dist`, overlapping along it): the overlap S
    (and any potential of it) has a jump in its gradient there (Overlap.hpp differentiates it from
    one side), so no central difference can be compared with it."""
    for k in range(3):
        a, b = C[k], C[(k + 1) % 3]
        for j in range(3):
            p, q = T[j], T[(j + 1) % 3]
            e = q - p
            le = np.linalg.norm(e)
            if abs(cross(b - a, e)) > 1e-6 * np.linalg.norm(b - a) * le:
                continue
            if max(abs(cross(e, a - p)), abs(cross(e, b - p))) / le > dist:
                continue
            ta, tb = sorted((np.dot(a - p, e) / le**2, np.dot(b - p, e) / le**2))
            if tb > 0 and ta < 1:
                return True
    return False


def min_height(X):
    """The smallest height of triangle X (3, 2)."""
    return min(2 * abs(tri_area(X)) / np.linalg.norm(X[(k + 1) % 3] - X[k]) for k in range(3))


#: The pair kinds whose contactor :func:`place_contactor` moves against the target.
PLACED_KINDS = ("vertex_edge", "vertex_vertex", "small")


def place_contactor(kind, C, T, sizeC, u):
    """C moved against T from the uniforms u[13:16]: a vertex of C at 10^(-3 - 11 u) of an edge of T
    ('vertex_edge') or of a vertex of T ('vertex_vertex'), or a small C straddling an edge ('small')."""
    i, j, e, inward = edge_frame(T, u)
    off = (1 if u[14] < 0.5 else -1) * 10 ** (-3 - 11 * u[13])
    if kind == "vertex_edge":
        target = T[j] + (0.02 + 0.96 * u[15]) * e + off * inward
    elif kind == "vertex_vertex":
        phi = 2 * math.pi * u[15]
        target = T[j] + off * np.array([math.cos(phi), math.sin(phi)])
    else:  # a small contactor straddling an edge
        target = T[j] + (0.02 + 0.96 * u[15]) * e + 0.3 * sizeC * (u[14] - 0.5) * inward
        i = None
    return C + (target - (C[i] if i is not None else C.mean(0)))
