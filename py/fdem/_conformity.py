# SPDX-License-Identifier: GPL-2.0-or-later
"""Conformity tests of a triangle mesh in O(N log N): nodes closer than a tolerance, and nodes lying
inside another edge (hanging nodes, T-junctions), for :meth:`fdem.mesh.Mesh.check_conforming` and
:func:`fdem.mesh.merge`. Arrays: nodes (N, 2) float64, edges (E, 2) int64 node pairs; distances in
metres (Euclidean)."""

import numpy as np

#: Default tolerance of the checks, relative to the diagonal of the nodes' bounding box.
RELATIVE_TOLERANCE = 1e-9


def default_tolerance(nodes):
    return RELATIVE_TOLERANCE * float(np.linalg.norm(np.ptp(nodes, axis=0)))


def _same_cell_pairs(cells):
    """Pairs (i, j), i < j, of rows with equal integer cells (N, 2)."""
    order = np.lexsort((cells[:, 1], cells[:, 0]))
    c = cells[order]
    pairs = []
    for d in range(1, len(order)):
        same = (c[d:] == c[:-d]).all(axis=1)
        if not same.any():
            break  # sorted: a group spanning d + 1 rows also spans d rows
        pairs.append(np.column_stack([order[:-d][same], order[d:][same]]))
    if not pairs:
        return np.zeros((0, 2), np.int64)
    p = np.concatenate(pairs)
    return np.sort(p, axis=1)


def coincident_pairs(nodes, tol):
    """All pairs (i, j), i < j, of nodes at most ``tol`` apart, shape (P, 2), sorted by (i, j).

    Two points at most tol apart share a cell of side 3 tol in at least one of the four grids
    shifted by 0 or 1.5 tol along each axis (along one axis they straddle at most one of the two
    grids' cell borders, which lie 1.5 tol apart), so sorting the cells of the four grids finds them.
    """
    if len(nodes) < 2:
        return np.zeros((0, 2), np.int64)
    cell = 3.0 * tol
    found = []
    for sx in (0.0, 1.5 * tol):
        for sy in (0.0, 1.5 * tol):
            cells = np.floor((nodes - (sx, sy)) / cell).astype(np.int64)
            p = _same_cell_pairs(cells)
            close = np.linalg.norm(nodes[p[:, 0]] - nodes[p[:, 1]], axis=1) <= tol
            found.append(p[close])
    return np.unique(np.concatenate(found), axis=0)


def hanging_nodes(nodes, candidates, edges, tol):
    """Pairs (node, edge index) where a node of ``candidates`` lies within ``tol`` of the inside of
    edge ``edges[k]`` (farther than tol from both its ends) without being one of its ends.

    A uniform grid (cell: the mean edge length, at least 1/8 of the longest) holds each edge in the
    cells of its bounding box widened by tol; each candidate node is tested against the edges of
    its cell only.
    """
    if len(edges) == 0 or len(candidates) == 0:
        return np.zeros((0, 2), np.int64)
    a, b = nodes[edges[:, 0]], nodes[edges[:, 1]]
    lengths = np.linalg.norm(b - a, axis=1)
    cell = max(float(lengths.mean()), float(lengths.max()) / 8)
    lo = nodes.min(axis=0) - 2 * tol
    ny = int(np.floor((nodes[:, 1].max() + 2 * tol - lo[1]) / cell)) + 1
    i0 = np.floor((np.minimum(a, b) - tol - lo) / cell).astype(np.int64)
    i1 = np.floor((np.maximum(a, b) + tol - lo) / cell).astype(np.int64)
    span = i1 - i0 + 1
    count = span[:, 0] * span[:, 1]
    edge = np.repeat(np.arange(len(edges)), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)  # rank within the edge's cells
    ix = i0[edge, 0] + k // span[edge, 1]
    iy = i0[edge, 1] + k % span[edge, 1]
    key = ix * ny + iy
    order = np.argsort(key, kind="stable")
    key, edge = key[order], edge[order]

    cells = np.floor((nodes[candidates] - lo) / cell).astype(np.int64)
    node_key = cells[:, 0] * ny + cells[:, 1]
    first = np.searchsorted(key, node_key, side="left")
    hits = np.searchsorted(key, node_key, side="right") - first
    node = np.repeat(candidates, hits)
    e = edge[np.repeat(first, hits) + np.arange(hits.sum()) - np.repeat(np.cumsum(hits) - hits, hits)]

    own = (edges[e, 0] == node) | (edges[e, 1] == node)
    node, e = node[~own], e[~own]
    p, pa, pb = nodes[node], nodes[edges[e, 0]], nodes[edges[e, 1]]
    d = pb - pa
    t = np.clip(((p - pa) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    near_line = np.linalg.norm(pa + t[:, None] * d - p, axis=1) <= tol
    off_ends = (np.linalg.norm(p - pa, axis=1) > tol) & (np.linalg.norm(p - pb, axis=1) > tol)
    hang = near_line & off_ends
    return np.column_stack([node[hang], e[hang]])
