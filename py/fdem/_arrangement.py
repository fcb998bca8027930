# SPDX-License-Identifier: GPL-2.0-or-later
"""The cells of a convex polygon cut by straight lines, on one shared vertex table.

Cells are counter-clockwise lists of indices into the vertex table. Each line splits every cell it
crosses in two (the cells stay convex); the point where it crosses an edge is computed once, from
the edge's endpoints in a fixed order, so that both cells along a face hold the same vertex, bit
for bit. Blocks (sets of cells, after sliver merging) get their boundary by cancelling the edges
they share, and lose the vertices that no longer mark a corner or a junction.
"""
import numpy as np

# sin of the angle below which a vertex lies on a straight run of its ring (round-off of the
# intersections, relative).
STRAIGHT_SINE = 1e-9


class Arrangement:
    """A convex domain (counter-clockwise vertices) and the cells its lines cut it into."""

    def __init__(self, domain):
        self.vertices = [tuple(map(float, p)) for p in domain]
        self.cells = [list(range(len(self.vertices)))]
        self._crossings = {}  # (line, low vertex, high vertex) -> vertex index

    def cut(self, normal, offset, line):
        """Split every cell by the line normal . x = offset (``line``: its number, a cache key)."""
        n = np.asarray(normal, dtype=np.float64)
        side = {}
        cells = []
        for cell in self.cells:
            s = [side.setdefault(v, float(n @ self.vertices[v]) - offset) for v in cell]
            if min(s) >= 0 or max(s) <= 0:
                cells.append(cell)
                continue
            below, above = [], []
            for k, v in enumerate(cell):
                w, sv, sw = cell[(k + 1) % len(cell)], s[k], s[(k + 1) % len(cell)]
                if sv <= 0:
                    below.append(v)
                if sv >= 0:
                    above.append(v)
                if sv * sw < 0:
                    x = self._crossing(line, v, w, sv, sw)
                    below.append(x)
                    above.append(x)
            cells += [below, above]
        self.cells = cells

    def _crossing(self, line, v, w, sv, sw):
        lo, hi, slo, shi = (v, w, sv, sw) if v < w else (w, v, sw, sv)
        key = (line, lo, hi)
        if key not in self._crossings:
            a, b = np.array(self.vertices[lo]), np.array(self.vertices[hi])
            self.vertices.append(tuple(a + slo / (slo - shi) * (b - a)))
            self._crossings[key] = len(self.vertices) - 1
        return self._crossings[key]

    def points(self, ring):
        return np.array([self.vertices[v] for v in ring])


def boundary_ring(cells):
    """The counter-clockwise vertex ring around the union of ``cells`` (vertex lists), or None if
    the union is not bounded by one simple ring (a hole, or two parts touching at a vertex)."""
    edges = {(c[k], c[(k + 1) % len(c)]) for c in cells for k in range(len(c))}
    outer = [e for e in edges if (e[1], e[0]) not in edges]
    after = {}
    for a, b in outer:
        if a in after:
            return None  # a pinch: two boundary runs leave this vertex
        after[a] = b
    ring = [outer[0][0]]
    while after[ring[-1]] != ring[0]:
        ring.append(after[ring[-1]])
        if len(ring) > len(outer):
            return None
    return ring if len(ring) == len(outer) else None


def straight(points):
    """Which vertices of a ring (K x 2) lie on a straight run (turning angle ~0)."""
    d_in = points - np.roll(points, 1, axis=0)
    d_out = np.roll(points, -1, axis=0) - points
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dot = (d_in * d_out).sum(axis=1)
    norms = np.linalg.norm(d_in, axis=1) * np.linalg.norm(d_out, axis=1)
    return (np.abs(cross) <= STRAIGHT_SINE * norms) & (dot > 0)


def simplify(rings, vertices):
    """The rings without the vertices that are straight in every ring holding them and held by at
    most two rings (the ends of a face merged away); a vertex where a third ring meets stays, so
    neighbouring rings still share every vertex of their common faces."""
    holders = {}
    for r in rings:
        for v in r:
            holders[v] = holders.get(v, 0) + 1
    drop = set(holders)
    for r in rings:
        flat = straight(np.array([vertices[v] for v in r]))
        drop -= {v for v, f in zip(r, flat) if not f}
    drop = {v for v in drop if holders[v] <= 2}
    return [[v for v in r if v not in drop] for r in rings]
