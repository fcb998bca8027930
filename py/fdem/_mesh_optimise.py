# SPDX-License-Identifier: GPL-2.0-or-later
"""Improve a triangle mesh in place of its geometry: the step after CGAL that :func:`fdem.mesh.polygon`
takes when it is given ``min_angle`` or ``min_edge`` (:mod:`fdem._mesh_bounds`).

CGAL's Delaunay refinement bounds the angles (~20.7 deg) and the longest edge, not the shortest:
a circumcentre inserted near a vertex or an encroached boundary piece split in two leaves a few
edges of 0.1-0.3 of the target size, and Eq. 6 and the contact bound take the smallest element.
Three moves, all keeping the domain exactly (corners never move, boundary nodes slide along
their own straight piece of boundary only):

* smoothing -- every interior node to the area-weighted mean of the centroids of its triangles (a
  step towards a centroidal Voronoi tessellation), every boundary node that is not a corner to the
  middle of its two boundary neighbours; a move that would invert a triangle, or give it an edge
  shorter than ``min_length`` that it did not have, is undone;
* Delaunay flips -- an interior edge whose two opposite angles sum above pi is flipped (unless the
  new diagonal is shorter than ``min_length`` and than the old one);
* collapses -- an edge shorter than ``min_length`` loses a node (an interior one at the middle of
  two interior ones, onto a boundary node, a boundary one onto its boundary neighbour; of an edge
  across the domain between two boundary nodes, one of them onto its other boundary neighbour),
  when the collapse keeps the mesh manifold and no triangle gets an angle below ``angle_floor``;
* an altitude climb -- the nodes of the triangles of smallest altitude (2 A / longest edge, what
  the contact bound takes) moved by small steps while that rises, within the same edge and angle
  bounds.
"""
import math

import numpy as np

__all__ = ["optimise", "angles", "edge_lengths"]


def angles(nodes, tris):
    """Interior angle at each corner of each triangle [rad], shape (M, 3)."""
    p = nodes[tris]
    out = np.empty(tris.shape)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        v = p[:, (k + 2) % 3] - p[:, k]
        out[:, k] = np.arctan2(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]), (u * v).sum(axis=1))
    return out


def edge_lengths(nodes, tris):
    """Length of edge k (vertex k to k + 1) of each triangle, shape (M, 3)."""
    p = nodes[tris]
    return np.linalg.norm(p[:, [1, 2, 0]] - p, axis=2)


def _signed_areas(nodes, tris):
    p = nodes[tris]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))


def _boundary(tris, n):
    """Directed boundary edges (E, 2) and, per node, its boundary successor and predecessor (-1 inside)."""
    half = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = np.minimum(half[:, 0], half[:, 1]) * n + np.maximum(half[:, 0], half[:, 1])
    uniq, counts = np.unique(key, return_counts=True)
    edges = half[np.isin(key, uniq[counts == 1])]
    nxt = np.full(n, -1)
    prv = np.full(n, -1)
    nxt[edges[:, 0]] = edges[:, 1]
    prv[edges[:, 1]] = edges[:, 0]
    return edges, nxt, prv


def _smooth(nodes, tris, corner, rounds, min_length):
    n = len(nodes)
    _, nxt, prv = _boundary(tris, n)
    on_boundary = nxt >= 0
    slide = on_boundary & ~corner
    free = ~on_boundary
    for _ in range(rounds):
        area = _signed_areas(nodes, tris)
        centroid = nodes[tris].mean(axis=1)
        weight = np.zeros(n)
        moment = np.zeros((n, 2))
        for k in range(3):
            np.add.at(weight, tris[:, k], area)
            np.add.at(moment, tris[:, k], area[:, None] * centroid)
        target = nodes.copy()
        target[free] = moment[free] / weight[free, None]
        target[slide] = 0.5 * (nodes[nxt[slide]] + nodes[prv[slide]])
        old = nodes
        old_shortest = edge_lengths(old, tris).min(axis=1)
        nodes = target
        # undo the moves of the nodes of triangles that inverted (or nearly) or got an edge below
        # min_length that they did not have, until none is left
        for _ in range(20):
            shortest = edge_lengths(nodes, tris).min(axis=1)
            bad = ((_signed_areas(nodes, tris) <= 1e-3 * np.abs(_signed_areas(old, tris)))
                   | ((shortest < min_length) & (shortest < old_shortest)))
            if not bad.any():
                break
            back = np.unique(tris[bad])
            nodes[back] = old[back]
    return nodes


def _flip(nodes, tris, min_length, passes=50):
    tris = tris.copy()
    for _ in range(passes):
        m = len(tris)
        half = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
        opposite = np.concatenate([tris[:, 2], tris[:, 0], tris[:, 1]])
        owner = np.tile(np.arange(m), 3)
        key = np.minimum(half[:, 0], half[:, 1]) * len(nodes) + np.maximum(half[:, 0], half[:, 1])
        order = np.argsort(key, kind="stable")
        pair = np.flatnonzero(key[order][1:] == key[order][:-1])
        i, j = order[pair], order[pair + 1]  # the two half-edges of each interior edge
        a, b = half[i, 0], half[i, 1]
        o1, o2 = opposite[i], opposite[j]

        def angle_at(o, p, q):
            u, v = nodes[p] - nodes[o], nodes[q] - nodes[o]
            return np.arctan2(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]), (u * v).sum(axis=1))

        excess = angle_at(o1, a, b) + angle_at(o2, a, b) - math.pi
        # no flip to a new diagonal below min_length (the old one being longer)
        diagonal = np.linalg.norm(nodes[o1] - nodes[o2], axis=1)
        shorter = (diagonal < min_length) & (diagonal < np.linalg.norm(nodes[a] - nodes[b], axis=1))
        candidates = np.flatnonzero((excess > 1e-9) & ~shorter)
        if not candidates.size:
            return tris
        touched = np.zeros(m, dtype=bool)
        flipped = 0
        for c in candidates[np.argsort(-excess[candidates])]:
            t1, t2 = owner[i[c]], owner[j[c]]
            if touched[t1] or touched[t2]:
                continue
            new = np.array([[o1[c], o2[c], b[c]], [o2[c], o1[c], a[c]]])
            if (_signed_areas(nodes, new) <= 0).any():
                continue  # the quadrilateral is not convex
            tris[t1], tris[t2] = new
            touched[t1] = touched[t2] = True
            flipped += 1
        if not flipped:
            return tris
    return tris


def _collapse(nodes, tris, corner, min_length, angle_floor):
    """One pass of collapses of the edges shorter than min_length, shortest first, none touching
    another's triangles. Returns (nodes, tris, corner, collapsed)."""
    n = len(nodes)
    _, nxt, prv = _boundary(tris, n)
    on_boundary = nxt >= 0
    lengths = edge_lengths(nodes, tris)
    short = np.argwhere(lengths < min_length)
    if not len(short):
        return nodes, tris, corner, 0
    node_tris = [[] for _ in range(n)]
    for t, row in enumerate(tris):
        for v in row:
            node_tris[v].append(t)
    nodes = nodes.copy()
    tris = tris.copy()
    alive = np.ones(len(tris), dtype=bool)
    touched = np.zeros(len(tris), dtype=bool)
    removed = np.zeros(n, dtype=bool)
    collapsed = 0
    for t, k in short[np.argsort(lengths[short[:, 0], short[:, 1]])]:
        u, v = int(tris[t, k]), int(tris[t, (k + 1) % 3])
        pairs = [(u, v), (v, u)]  # a goes, b stays
        if on_boundary[u] and on_boundary[v] and v not in (nxt[u], prv[u]):
            # an edge across the domain between two boundary nodes: one of them slides away along its boundary
            pairs = [(a, b) for a in (u, v) for b in (nxt[a], prv[a])]
        for a, b in pairs:
            if corner[a] or removed[a] or removed[b]:
                continue
            if on_boundary[a] and b not in (nxt[a], prv[a]):
                continue  # a boundary node slides along its own boundary only
            ring = node_tris[a] + node_tris[b]
            if touched[ring].any():
                continue
            target = nodes[b] if on_boundary[a] or on_boundary[b] else 0.5 * (nodes[a] + nodes[b])
            shared = [s for s in node_tris[a] if b in tris[s]]
            third = {int(x) for s in shared for x in tris[s] if x not in (a, b)}
            around_a = {int(x) for s in node_tris[a] for x in tris[s]} - {a, b}
            around_b = {int(x) for s in node_tris[b] for x in tris[s]} - {a, b}
            if around_a & around_b != third:
                continue  # the collapse would glue two parts of the mesh (link condition)
            keep = sorted(set(ring) - set(shared))
            trial = tris[keep].copy()
            trial[trial == a] = b
            moved = nodes.copy()
            moved[b] = target
            if (_signed_areas(moved, trial) <= 0).any() or angles(moved, trial).min() < angle_floor:
                continue
            nodes[b] = target
            tris[keep] = trial
            alive[shared] = False
            touched[ring] = True
            removed[a] = True
            for s in node_tris[a]:
                if s not in shared:
                    node_tris[b].append(s)
            collapsed += 1
            break
    tris = tris[alive]
    used = np.unique(tris)
    index = np.full(n, -1)
    index[used] = np.arange(len(used))
    return nodes[used], index[tris], corner[used], collapsed


def heights(nodes, tris):
    """Smallest altitude of each triangle, 2 A / its longest edge [m] (the contact bound's length)."""
    return 2 * np.abs(_signed_areas(nodes, tris)) / edge_lengths(nodes, tris).max(axis=1)


def _climb(nodes, tris, corner, min_length, angle_floor, target, sweeps=10):
    """Raise the smallest altitudes: every movable node of a triangle whose altitude is below
    ``target`` tries steps of 0.1, 0.05 and 0.02 of ``target`` in eight directions (a boundary node:
    along its boundary) and takes the best one that raises the smallest altitude of its triangles
    without an edge below ``min_length`` or an angle below ``angle_floor``."""
    nodes = nodes.copy()
    _, nxt, prv = _boundary(tris, len(nodes))
    node_tris = [[] for _ in range(len(nodes))]
    for t, row in enumerate(tris):
        for v in row:
            node_tris[v].append(t)
    circle = np.array([(math.cos(a), math.sin(a)) for a in np.arange(8) * math.pi / 4])

    def score(star):
        return min(heights(nodes, star).min(), target)

    def allowed(star, before):
        lengths = edge_lengths(nodes, star).min()
        worst = angles(nodes, star).min()
        return ((_signed_areas(nodes, star) > 0).all() and (lengths >= min_length or lengths >= before[0])
                and (worst >= angle_floor or worst >= before[1]))

    for _ in range(sweeps):
        low = np.flatnonzero(heights(nodes, tris) < target)
        if not low.size:
            break
        moved = 0
        for v in np.unique(tris[low]):
            if corner[v]:
                continue
            star = tris[node_tris[v]]
            if nxt[v] >= 0:
                d = nodes[nxt[v]] - nodes[prv[v]]
                d = d / np.linalg.norm(d)
                directions = np.array([d, -d])
            else:
                directions = circle
            home = nodes[v].copy()
            before = (edge_lengths(nodes, star).min(), angles(nodes, star).min())
            best, best_score = None, score(star)
            for step in (0.1, 0.05, 0.02):
                for d in directions:
                    nodes[v] = home + step * target * d
                    if allowed(star, before):
                        value = score(star)
                        if value > best_score + 1e-12 * target:
                            best, best_score = nodes[v].copy(), value
                nodes[v] = home
                if best is not None:
                    break
            if best is not None:
                nodes[v] = best
                moved += 1
        if not moved:
            break
    return nodes


def optimise(nodes, tris, corner, min_length, angle_floor, rounds=8, target_height=None):
    """The mesh (nodes, tris) improved by smoothing, flips and collapses (module notes).

    ``corner``: (N,) bool, the nodes that must not move (the domain's corners); ``min_length`` [m]:
    edges shorter than this are collapsed where possible; ``angle_floor`` [rad]: no collapse makes a
    smaller angle; ``target_height`` [m]: then climb on the altitudes below it (:func:`_climb`).
    Returns (nodes, tris); nodes used by no triangle are dropped."""
    nodes = np.array(nodes, dtype=np.float64)
    tris = np.array(tris, dtype=np.int64)
    corner = np.asarray(corner, dtype=bool)
    for _ in range(rounds):
        nodes = _smooth(nodes, tris, corner, 3, min_length)
        tris = _flip(nodes, tris, min_length)
        nodes, tris, corner, collapsed = _collapse(nodes, tris, corner, min_length, angle_floor)
        if not collapsed and edge_lengths(nodes, tris).min() >= min_length:
            break
    nodes = _smooth(nodes, tris, corner, 5, min_length)
    tris = _flip(nodes, tris, min_length)
    if target_height is not None:
        nodes = _climb(nodes, tris, corner, min_length, angle_floor, target_height)
    return nodes, tris
