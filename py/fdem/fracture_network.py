# SPDX-License-Identifier: GPL-2.0-or-later
"""A rock mass cut into blocks by random, fully persistent fractures (paper section 4.1).

:func:`network` draws an isotropic Poisson line process of fracture intensity P21 [m/m^2] (the
fracture length per unit area): with R the radius of a circle around the domain, Poisson(2 P21 R)
lines at angles U[0, pi) and signed distances U[-R, R] from its centre. Any circle holding the
domain gives the same process inside it; :func:`network` takes the centre of the domain's bounding
box and the farthest vertex (for a rectangle, the circumscribed circle). The lines cut the convex
domain into convex cells (exactly: each crossing is computed once and shared by the cells on both
sides, :mod:`fdem._arrangement`).

Slivers are merged, not rejected. In a Poisson line tessellation they are the rule: a pair of lines
meets at under 15 degrees with probability 1/6, and the 4.1 scene's ~28 lines make ~100 such
pairs, so a realisation without one practically never comes. A cell whose area is below
``min_area`` times the expected mean pi / P21^2, with a corner sharper than ``min_angle`` or (when
meshed) an edge shorter than ``min_edge`` times the element size joins a neighbour: across the
offending edge, or either side of the sharp corner, or the neighbour it shares most boundary with;
the smallest offender goes first, until none is left. Merged blocks may be non-convex, and a block
merged around a small cell that went to another block (where three lines cross nearly at one
point) closes to a neck or slit as narrow as that cell (seed 0 at 4.1's P21 and h: 1.7 mm): when
meshed, a block whose :func:`clearance` (its narrowest place away from its corners) is below
``min_edge`` times the element size is pinched and merges too, across the edge it nears or either
side of the vertex. The edge
bound defaults to h / 2, not 2 h: the fracture crossings along a line are a Poisson process of rate
2 P21 / pi, so at 4.1's P21 = 1.25 and h = 0.3 m 38 % of the faces are shorter than 2 h and merging
them all swallows the network (seeds 0-19: 142 cells on average, 60 blocks left at h, 84 at h / 2,
as few as 1 and 32, before pinches merged; with them, 67 +- 22 blocks at h / 2, 29 to 109).

Exact expectations of the unmerged cells of a convex domain of area A and perimeter L (Miles 1964,
Crofton): E[line length inside] = P21 A; E[lines hitting it] = P21 L / pi; E[crossings inside] =
P21^2 A / pi; hence E[cells] = 1 + P21 L / pi + P21^2 A / pi and E[sum of cell perimeters] =
2 P21 A + L. The typical cell of the unbounded tessellation (mean area pi / P21^2, mean perimeter
2 pi / P21) is their limit for A -> infinity: in a finite domain the border cuts cells, so the
border term 1 + P21 L / pi (25 of 124 cells for 4.1's 10 x 20 m at P21 = 1.25) lowers the mean
cell area (by 20 % there). Compare realisations with the exact finite-domain expectations.

Every block is meshed with :func:`fdem.mesh.polygon`; its faces are split with
:func:`fdem.mesh.split_segment` from the lower-numbered vertex, and a node the mesher adds on a face
is given to the block on its other side too (meshed again), so the two blocks along a face get
the same nodes there, bit for bit (conforming faces; the blocks stay separate bodies).
"""
import dataclasses
import math
import numbers

import numpy as np

from . import _arrangement
from . import mesh as fmesh

__all__ = ["FractureNetwork", "network", "clearance", "MIN_AREA", "MIN_ANGLE", "MIN_EDGE"]

#: Sliver thresholds: area / (pi / P21^2), corner angle [deg], edge / element size.
MIN_AREA, MIN_ANGLE, MIN_EDGE = 0.05, 15.0, 0.5


@dataclasses.dataclass
class FractureNetwork:
    """A realisation: ``polygons`` (counter-clockwise (K, 2) arrays, one per block), ``meshes``
    (one :class:`fdem.mesh.Mesh` per block, or None without a ``size``), ``lines`` ((n, 2): angle
    [rad] and signed distance [m] from ``centre``), ``centre`` and ``radius`` [m] of the circle
    they were drawn in, and ``stats``: ``lines`` (drawn), ``lines_hitting`` (crossing the domain),
    ``length`` (of fractures inside it [m]), ``intensity`` (P21 obtained, length / area
    [1/m]), ``expected_intensity``, ``cells`` (before merging), ``blocks``, ``merges``, ``areas``
    and ``perimeters`` of the blocks [m^2, m], ``mean_area`` and ``expected_mean_area``
    (pi / P21^2, the unbounded tessellation's)."""
    polygons: list
    meshes: object
    lines: np.ndarray
    centre: np.ndarray
    radius: float
    stats: dict


def network(domain, intensity, seed, size=None, *, mesh=True, merge_slivers=True, min_area=MIN_AREA, min_angle=MIN_ANGLE,
            min_edge=MIN_EDGE):
    """Cut a convex polygonal ``domain`` into blocks by a Poisson line process of fracture
    intensity ``intensity`` (P21 [1/m]), drawn with ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    domain : (K, 2) array_like
        Vertices of a convex polygon [m], either orientation, K >= 3.
    intensity : float
        P21, fracture length per unit area [1/m], > 0.
    seed : int
        The realisation; the same seed gives the same network.
    size : float, optional
        Element size [m]: every block is meshed with :func:`fdem.mesh.polygon` at it, and edges
        shorter than ``min_edge * size`` count as slivers. None: no meshes, no edge criterion.
    mesh : bool
        With a ``size``, mesh the blocks (False: only the geometry, with the edge criterion).
    merge_slivers : bool
        Merge slivers into neighbours (module notes); False keeps the raw cells.
    min_area, min_angle, min_edge : float
        Sliver thresholds: area as a fraction of pi / P21^2, corner angle [deg], edge length and
        clearance (the width of a pinch) in element sizes.

    Returns
    -------
    FractureNetwork

    Raises
    ------
    ValueError
        For a domain that is not a convex polygon of finite vertices, a non-positive or non-finite
        intensity, size or threshold, or a seed that is not an integer.
    """
    points = _convex_domain(domain)
    p21 = _positive("intensity", intensity)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    h = None if size is None else _positive("size", size)
    thresholds = (_positive("min_area", min_area), _positive("min_angle", min_angle), _positive("min_edge", min_edge))

    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = float(np.linalg.norm(points - centre, axis=1).max())
    rng = np.random.default_rng(seed)
    n = rng.poisson(2 * p21 * radius)
    lines = np.column_stack([rng.uniform(0, math.pi, n), rng.uniform(-radius, radius, n)])

    cut = _arrangement.Arrangement(points)
    lengths = []
    for k, (theta, p) in enumerate(lines):
        normal = np.array([math.cos(theta), math.sin(theta)])
        offset = p + float(normal @ centre)
        lengths.append(_chord(points, normal, offset))
        cut.cut(normal, offset, k)
    blocks = [[c] for c in range(len(cut.cells))]
    merges = 0
    if merge_slivers:
        blocks, merges = _merge_slivers(cut, blocks, math.pi / p21 ** 2, h, thresholds)
    rings = _arrangement.simplify([_arrangement.boundary_ring([cut.cells[c] for c in b]) for b in blocks],
                                  cut.vertices)
    polygons = [cut.points(r) for r in rings]
    meshes = None if h is None or not mesh else _conforming_meshes(cut, rings, h)

    area = _ring_area(points)
    areas = np.array([_ring_area(p) for p in polygons])
    stats = {"lines": int(n), "lines_hitting": int(sum(L > 0 for L in lengths)), "length": float(sum(lengths)),
             "intensity": float(sum(lengths)) / area, "expected_intensity": p21, "cells": len(cut.cells),
             "blocks": len(blocks), "merges": merges, "areas": areas,
             "perimeters": np.array([_ring_perimeter(p) for p in polygons]), "mean_area": float(areas.mean()),
             "expected_mean_area": math.pi / p21 ** 2}
    return FractureNetwork(polygons, meshes, lines, centre, radius, stats)


# --- sliver merging -------------------------------------------------------------------------------
def _merge_slivers(cut, blocks, mean_area, h, thresholds):
    owner = {(c[k], c[(k + 1) % len(c)]): i for i, c in enumerate(cut.cells) for k in range(len(c))}
    merges = 0
    verdicts = {}  # ring -> (area, sides, offends): most rings stay the same from one merge to the next
    while True:
        block_of = {c: b for b, cells in enumerate(blocks) for c in cells}
        raw = [_arrangement.boundary_ring([cut.cells[c] for c in b]) for b in blocks]
        rings = _arrangement.simplify(raw, cut.vertices)
        worst = None
        for b, ring in enumerate(rings):
            key = tuple(ring)
            if key not in verdicts:
                verdicts[key] = _offence(cut.points(ring), mean_area, h, thresholds)
            area, sides, offends = verdicts[key]
            if offends and (worst is None or area < worst[0]):
                worst = (area, b, sides)
        if worst is None:
            return blocks, merges
        _, b, sides = worst
        neighbours = _neighbours(cut, raw[b], rings[b], sides, owner, block_of)
        for other in neighbours:
            if _arrangement.boundary_ring([cut.cells[c] for c in blocks[b] + blocks[other]]) is not None:
                blocks[b] = blocks[b] + blocks[other]
                del blocks[other]
                merges += 1
                break
        else:
            raise RuntimeError(f"block {b} is a sliver that no neighbour can absorb into one simple polygon")


def _offence(p, mean_area, h, thresholds):
    """(area, sides, offends) of a block's ring p: whether it is a sliver or pinched, and the ring
    positions k (edge ring[k] -> ring[k + 1]) to merge across first."""
    min_area, min_angle, min_edge = thresholds
    area, angles, edges = _ring_area(p), _corner_angles(p), np.linalg.norm(np.roll(p, -1, 0) - p, axis=1)
    sides = []
    if h is not None and edges.min() < min_edge * h:
        k = int(edges.argmin())  # across it, or across a side at its ends if it is the domain's
        sides += [k, (k + 1) % len(p), (k - 1) % len(p)]
    if angles.min() < math.radians(min_angle):
        k = int(angles.argmin())
        sides += [k, (k - 1) % len(p)]
    if h is not None:
        gap, i, j = clearance(p)
        if gap < min_edge * h:  # a pinch: across the edge it nears, or either side of the vertex
            sides += [j, i, (i - 1) % len(p)]
    return area, sides, bool(sides) or area < min_area * mean_area


def _neighbours(cut, raw, ring, sides, owner, block_of):
    """The blocks to try to merge with: across the given sides of ``ring`` first, then by the
    boundary length shared, longest first."""
    nxt = {v: raw[(k + 1) % len(raw)] for k, v in enumerate(raw)}
    shared = {}
    for a, b in nxt.items():
        c = owner.get((b, a))
        if c is not None:
            o = block_of[c]
            shared[o] = shared.get(o, 0.0) + math.dist(cut.vertices[a], cut.vertices[b])
    first = []
    for k in sides:
        a = ring[k]
        c = owner.get((nxt[a], a))
        if c is not None and block_of[c] not in first:
            first.append(block_of[c])
    return first + sorted((o for o in shared if o not in first), key=lambda o: -shared[o])


# --- geometry -------------------------------------------------------------------------------------
def _conforming_meshes(cut, rings, h, rounds=10):
    """A mesh of every ring at size h whose nodes on each face are those of the neighbour's.

    Faces start split by :func:`fdem.mesh.split_segment` from their lower-numbered vertex; where the
    mesher adds a node on a face (a Steiner point against encroachment), that node joins the face
    and the block on its other side is meshed again, until no face changes. A corner sharper than
    CGAL's angle bound (20.7 deg; merged blocks keep corners down to ``MIN_ANGLE``) is refined by
    the mesher towards its apex, and meshed again with that refinement as input it halves it, round
    after round: each block is meshed with an angle bound below its sharpest corner
    (:func:`_shape_bound`)."""
    faces, holders = {}, {}
    for i, r in enumerate(rings):
        for a, b in zip(r, r[1:] + r[:1]):
            lo, hi = min(a, b), max(a, b)
            faces.setdefault((lo, hi), fmesh.split_segment(cut.vertices[lo], cut.vertices[hi], h))
            holders.setdefault((lo, hi), []).append(i)
    meshes = [None] * len(rings)
    todo = set(range(len(rings)))
    for _ in range(rounds):
        if not todo:
            return meshes
        again = set()
        for i in sorted(todo):
            ring_faces = list(zip(rings[i], rings[i][1:] + rings[i][:1]))
            points = np.vstack([(faces[(a, b)] if a < b else faces[(b, a)][::-1])[:-1] for a, b in ring_faces])
            meshes[i] = fmesh.polygon(points, h, shape_bound=_shape_bound(cut.points(rings[i])))
            given = {tuple(x) for x in points}
            extra = [x for x in meshes[i].nodes[np.unique(meshes[i].boundary_edges())] if tuple(x) not in given]
            for x in extra:
                key = min(((min(a, b), max(a, b)) for a, b in ring_faces), key=lambda k: _distance(cut, k, x))
                faces[key] = _insert(faces[key], x)
                again |= {j for j in holders[key] if j != i}  # block i's own mesh has x already
        todo = again
    raise RuntimeError(f"the block meshes at size {h} still add nodes on shared faces after {rounds} rounds")


def _shape_bound(ring):
    """CGAL's shape bound sin^2(minimum angle) for a block: the default's 20.7 deg, or 0.9 of the
    block's sharpest corner where that is smaller (no triangle can beat an input angle there)."""
    return min(fmesh.SHAPE_BOUND, math.sin(0.9 * float(_corner_angles(ring).min())) ** 2)


def _distance(cut, face, x):
    a, b = np.array(cut.vertices[face[0]]), np.array(cut.vertices[face[1]])
    t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(a + t * (b - a) - x))


def _insert(points, x):
    """The face's points (from its lower-numbered vertex) with x among them, in order."""
    t = (points - points[0]) @ (points[-1] - points[0])
    k = int(np.searchsorted(t, (x - points[0]) @ (points[-1] - points[0])))
    return np.insert(points, k, x, axis=0)


def clearance(p):
    """The narrowest place of a ring (K, 2) away from its corners: (distance, i, j), the smallest
    distance from a vertex i to an edge j (ring[j] -> ring[j + 1]) that neither touches i nor
    shares a vertex with an edge at i (inf, -1, -1 for K < 5). A block pinched to a neck or a slit
    by a cell merged away has a small one however long its edges and wide its corners are."""
    k = len(p)
    a, d = p, np.roll(p, -1, axis=0) - p
    rel = p[:, None, :] - a[None, :, :]  # vertex i against edge j
    t = np.clip((rel * d[None]).sum(axis=2) / (d * d).sum(axis=1)[None], 0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * d[None], axis=2)
    offset = (np.arange(k)[None, :] - np.arange(k)[:, None]) % k  # j - i
    dist[(offset <= 1) | (offset >= k - 2)] = np.inf
    i, j = np.unravel_index(int(dist.argmin()), dist.shape)
    return (float(dist[i, j]), int(i), int(j)) if np.isfinite(dist[i, j]) else (math.inf, -1, -1)


def _chord(points, normal, offset):
    """Length of the line normal . x = offset inside the convex polygon."""
    s = points @ normal - offset
    q = np.roll(points, -1, axis=0)
    t = np.roll(s, -1)
    hits = [a + sa / (sa - sb) * (b - a) for a, b, sa, sb in zip(points, q, s, t) if sa * sb < 0]
    return float(np.linalg.norm(hits[1] - hits[0])) if len(hits) == 2 else 0.0


def _ring_area(p):
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def _ring_perimeter(p):
    return float(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum())


def _corner_angles(p):
    """Interior angle at every vertex of a counter-clockwise ring [rad], reflex ones above pi."""
    back = np.roll(p, 1, axis=0) - p
    ahead = np.roll(p, -1, axis=0) - p
    angle = np.arctan2(ahead[:, 0] * back[:, 1] - ahead[:, 1] * back[:, 0], (back * ahead).sum(axis=1))
    return np.where(angle < 0, angle + 2 * math.pi, angle)


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def _convex_domain(domain):
    try:
        p = np.array(domain, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"domain must be (K, 2) polygon vertices, got {domain!r}") from None
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise ValueError(f"domain must be (K, 2) polygon vertices with K >= 3, got shape {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError(f"domain has a non-finite vertex: {p.tolist()}")
    if _ring_area(p) < 0:
        p = p[::-1].copy()
    turns = _corner_angles(p)
    if _ring_area(p) == 0 or (turns >= math.pi).any():
        raise ValueError(f"domain must be a convex polygon without straight or reflex corners, got {p.tolist()}")
    return p
