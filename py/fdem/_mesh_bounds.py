# SPDX-License-Identifier: GPL-2.0-or-later
"""Meshes with a bounded smallest element: :func:`fdem.mesh.polygon` with ``min_angle`` or ``min_edge``.

The time steps of a scene are set by its worst element (Eq. 6 by the shortest edge, the contact
bound by the smallest altitude, the elements' critical step by both), so a mesh of mean edge h
costs what its few worst elements cost. :func:`bounded_polygon` makes a mesh whose every angle is at
least ``min_angle`` and every edge at least ``min_edge * size`` long, or raises:

1. geometry clean-up (:func:`clean_rings`): a boundary edge shorter than ``min_edge * size``
   loses one of its ends (near-coincident vertices snapped): one that is not reflex if it has one,
   so that the domain only shrinks, and of two the one whose removal changes the area least; a
   corner sharper than the blunting angle -- ``min_angle``, or 2 asin(min_edge / 2) where that is
   larger: the isosceles triangle with sides ``size`` at such a corner has a base shorter than
   ``min_edge * size`` -- is cut off by a segment ``size`` long (:data:`BLUNT_CUT`). Each such change
   moves the boundary by a known distance; ``deviation_bound`` bounds the Hausdorff distance between
   the input and the cleaned rings, composing the changes that meet at an edge;
2. CGAL's Delaunay refinement of the cleaned rings (as :func:`fdem.mesh.polygon` without bounds);
3. :func:`fdem._mesh_optimise.optimise`: smoothing, Delaunay flips and collapses of the edges
   shorter than ``min_edge * size``, then a climb on the smallest altitudes (towards
   :data:`TARGET_HEIGHT` ``* size``, the length of the contact bound), the cleaned boundary kept
   exactly;
4. the bounds measured on the result: ValueError, naming the bound, what was reached and where,
   when one is not met.

The report (``Mesh.quality``) gives the measured minimum angle and edge, the mesh's area against
the input polygon's, and the Hausdorff distance between the input boundary and the mesh's
(:func:`hausdorff`, sampled every ``size / 8``: exact to ``size / 16``).
"""
import math
import numbers

import numpy as np

from . import _mesh_optimise

__all__ = ["bounded_polygon", "clean_rings", "check_bounds", "blunt_angle", "hausdorff", "BLUNT_CUT"]

#: Length of the segment that blunts a sharp corner, in units of ``size`` (at least 1.05 ``min_edge``,
#: so that it is not itself a short edge to round-off): one element across the cut tip, whose two new
#: corners of 90 + alpha / 2 deg then hold triangles of altitude ~0.58 size, where a cut of
#: ``min_edge * size`` leaves ~0.48 size.
BLUNT_CUT = 1.0
#: Target of the altitude climb (:func:`fdem._mesh_optimise.optimise`), in units of ``size``.
TARGET_HEIGHT = 0.6
#: Largest minimum angle asked for [deg]: an equilateral mesh has 60, and CGAL's refinement
#: followed by smoothing reaches about 30-34 in practice.
MAX_MIN_ANGLE = 60.0


def check_bounds(min_angle, min_edge):
    """``(min_angle [deg], min_edge [fraction of size])`` as floats, or ValueError naming the value."""
    for name, value, high, why in (("min_angle", min_angle, MAX_MIN_ANGLE, "degrees; no triangle has all its angles above 60"),
                                   ("min_edge", min_edge, 1.0, "a fraction of size, the mean edge")):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
        if not 0 < value < high:
            raise ValueError(f"{name} = {value!r} cannot be met: it must lie in (0, {high:g}) ({why})")
    return float(min_angle), float(min_edge)


def blunt_angle(min_angle, min_edge):
    """The corners sharper than this [deg] are cut off (module notes): ``max(min_angle, 2 asin(min_edge / 2))``."""
    min_angle, min_edge = check_bounds(min_angle, min_edge)
    return max(min_angle, math.degrees(2 * math.asin(min_edge / 2)))


def _ring(points, where):
    p = np.array(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or not np.isfinite(p).all():
        raise ValueError(f"{where} must be (K, 2) finite vertices with K >= 3, got {np.shape(points)}")
    if (p[0] == p[-1]).all():
        p = p[:-1]
    return p


def _area(p):
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def _corner_angles(p):
    """Angle of the domain at each vertex of a ring with the domain on its left [rad], reflex above pi."""
    back = np.roll(p, 1, axis=0) - p
    ahead = np.roll(p, -1, axis=0) - p
    angle = np.arctan2(ahead[:, 0] * back[:, 1] - ahead[:, 1] * back[:, 0], (back * ahead).sum(axis=1))
    return np.where(angle < 0, angle + 2 * math.pi, angle)


def _point_segment(x, a, b):
    d = b - a
    t = np.clip((x - a) @ d / (d @ d), 0.0, 1.0)
    return float(np.linalg.norm(a + t * d - x))


# The clean-up's deviation bound, kept per edge of the ring: dev[k] bounds the Hausdorff distance
# between edge k (p[k] -> p[k + 1]) and the piece of the input boundary it stands for. Replacing the
# path a -> v -> b by the chord a -> b moves the boundary by dist(v, chord) (both ways: the path is
# within the apex's distance of the chord and the chord within it of the path), so the chord's bound
# is the larger of the two edges' plus that distance; the ring's deviation is the largest bound.
# Steps compose this way: a vertex removed next to an earlier removal adds to it.


def _snap(p, shortest, where):
    """Remove vertices of ring p until no edge is shorter than ``shortest``; returns (ring, removed,
    dev), dev the per-edge deviation bounds (see above)."""
    removed, dev = 0, np.zeros(len(p))
    while True:
        edges = np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)
        k = int(edges.argmin())
        if edges[k] >= shortest:
            return p, removed, dev
        if len(p) <= 3:
            raise ValueError(f"{where}: edge {k} is {edges[k]:.6g} m long, under min_edge * size = {shortest:.6g} m, "
                             f"and the ring has only {len(p)} vertices: nothing to snap; lower min_edge or size")
        # of the edge's two ends drop one that is not reflex (the domain only shrinks: neighbouring
        # bodies meshed alike do not overlap), of two the one whose triangle with its neighbours
        # (the area the removal changes) is smaller: a straight vertex first
        ends = [k, (k + 1) % len(p)]
        cost = []
        for i in ends:
            change = abs(_area(p[[(i - 1) % len(p), i, (i + 1) % len(p)]]))
            reflex = _corner_angles(p)[i] > math.pi and change > 1e-12 * edges[k] ** 2
            cost.append((reflex, change))
        i = ends[min(range(2), key=lambda j: cost[j])]
        before = (i - 1) % len(p)  # the edge into p[i]; edge i leaves it
        dev[before] = max(dev[before], dev[i]) + _point_segment(p[i], p[before], p[(i + 1) % len(p)])
        p, dev = np.delete(p, i, axis=0), np.delete(dev, i)
        removed += 1


def _blunt(p, dev, sharp, cut, shortest, where):
    """Cut off every corner of ring p sharper than ``sharp`` [rad] by a segment ``cut`` long; dev:
    p's per-edge deviation bounds. Returns (ring, blunted, its per-edge deviation bounds)."""
    out, out_dev, blunted = [], [], 0
    angles = _corner_angles(p)
    k = len(p)
    for i in range(k):
        alpha = angles[i]
        if alpha >= sharp:
            out.append(p[i])
            out_dev.append(dev[i])
            continue
        d = cut / (2 * math.sin(alpha / 2))  # along each side from the apex
        prev, nxt = p[(i - 1) % k], p[(i + 1) % k]
        sides = [float(np.linalg.norm(prev - p[i])), float(np.linalg.norm(nxt - p[i]))]
        # the remaining piece of each side must stay at least `shortest` long (a sharp neighbour
        # takes its own cut from the other end)
        need = [d + shortest + (cut / (2 * math.sin(angles[j] / 2)) if angles[j] < sharp else 0.0)
                for j in ((i - 1) % k, (i + 1) % k)]
        if sides[0] < need[0] or sides[1] < need[1]:
            raise ValueError(f"{where}: the corner at ({p[i, 0]!r}, {p[i, 1]!r}) of {math.degrees(alpha):.4g} deg is sharper "
                             f"than {math.degrees(sharp):.4g} deg (min_angle, min_edge) and its sides "
                             f"({sides[0]:.4g}, {sides[1]:.4g} m) are too short to cut it off by {cut:.4g} m; lower "
                             f"min_angle / min_edge or size")
        # the cut replaces the apex's path between its two new ends (pieces of edges i - 1 and i)
        out.append(p[i] + d * (prev - p[i]) / sides[0])
        out_dev.append(max(dev[(i - 1) % k], dev[i]) + d * math.cos(alpha / 2))
        out.append(p[i] + d * (nxt - p[i]) / sides[1])
        out_dev.append(dev[i])
        blunted += 1
    return np.array(out), blunted, np.array(out_dev)


def clean_rings(outer, holes, shortest, sharp, cut):
    """The rings cleaned (module notes, step 1: edges below ``shortest`` [m] snapped, corners below
    ``sharp`` [rad] cut off by ``cut`` [m]), the domain on their left (outer counter-clockwise, holes
    clockwise), and a dict: ``snapped`` and ``blunted`` (counts), ``deviation_bound`` [m]."""
    from shapely.geometry import Polygon

    rings = [_ring(outer, "the outer boundary")] + [_ring(h, f"hole {i}") for i, h in enumerate(holes)]
    report = {"snapped": 0, "blunted": 0, "deviation_bound": 0.0}
    cleaned = []
    for r, p in enumerate(rings):
        where = "the outer boundary" if r == 0 else f"hole {r - 1}"
        if (_area(p) < 0) == (r == 0):
            p = p[::-1].copy()
        p, snapped, dev = _snap(p, shortest, where)
        p, blunted, dev = _blunt(p, dev, sharp, cut, shortest, where)
        report["snapped"] += snapped
        report["blunted"] += blunted
        report["deviation_bound"] = max(report["deviation_bound"], float(dev.max()))
        cleaned.append(p)
    shape = Polygon(cleaned[0], cleaned[1:])
    if not shape.is_valid:
        from shapely.validation import explain_validity
        raise ValueError(f"the boundary after snapping and blunting is not a valid polygon ({explain_validity(shape)}); "
                         f"lower min_edge or size")
    return cleaned, report


def _segments(rings):
    """The rings' edges as (start (E, 2), end (E, 2))."""
    return (np.vstack(rings), np.vstack([np.roll(r, -1, axis=0) for r in rings]))


def _dense(segments, step):
    """Points along the segments, at most ``step`` apart."""
    a, b = segments
    out = []
    for p, q in zip(a, b):
        n = max(1, math.ceil(float(np.linalg.norm(q - p)) / step))
        out.append(p + (q - p) * (np.arange(n)[:, None] / n))
    return np.vstack(out)


def _distance_to(points, segments, chunk=2048):
    """Distance of each point to the nearest of the segments."""
    a, b = segments
    d = b - a
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        x = points[s:s + chunk, None, :] - a[None]
        t = np.clip((x * d[None]).sum(axis=2) / (d * d).sum(axis=1)[None], 0.0, 1.0)
        out[s:s + chunk] = np.linalg.norm(x - t[..., None] * d[None], axis=2).min(axis=1)
    return out


def hausdorff(rings_a, rings_b, step):
    """Hausdorff distance [m] between two sets of closed rings: every point of each, sampled at most
    ``step`` apart, against the other's segments exactly (so it is exact to ``step / 2``)."""
    sa, sb = _segments(rings_a), _segments(rings_b)
    return float(max(_distance_to(_dense(sa, step), sb).max(), _distance_to(_dense(sb, step), sa).max()))


def _boundary_rings(nodes, tris):
    """The mesh's boundary as closed rings of points (each boundary edge once)."""
    edges = _mesh_optimise._boundary(tris, len(nodes))[0]
    nxt = dict(zip(edges[:, 0].tolist(), edges[:, 1].tolist()))
    rings = []
    while nxt:
        start, ring = next(iter(nxt)), []
        v = start
        while True:
            ring.append(nodes[v])
            v = nxt.pop(v)
            if v == start:
                break
        rings.append(np.array(ring))
    return rings


def bounded_polygon(mesher, outer, holes, size, edge_bound, min_angle, min_edge, max_nodes):
    """(nodes, triangles, report) of the domain meshed to the bounds (module notes); ``mesher`` is the
    compiled module's triangulate."""
    min_angle, min_edge = check_bounds(min_angle, min_edge)
    shortest = min_edge * size
    blunt = math.radians(blunt_angle(min_angle, min_edge))
    rings, report = clean_rings(outer, list(holes), shortest, blunt, max(BLUNT_CUT, 1.05 * min_edge) * size)
    nodes, tris = mesher(rings[0], rings[1:], size=edge_bound, shape_bound=0.125, boundary_size=size, max_nodes=max_nodes)
    corner = np.zeros(len(nodes), dtype=bool)
    for p in rings:
        corner |= (nodes[:, None, :] == p[None, :, :]).all(axis=2).any(axis=1)
    nodes, tris = _mesh_optimise.optimise(nodes, tris, corner, shortest, math.radians(min_angle), target_height=TARGET_HEIGHT * size)

    angles = np.degrees(_mesh_optimise.angles(nodes, tris))
    lengths = _mesh_optimise.edge_lengths(nodes, tris)
    t_angle, t_edge = np.unravel_index(angles.argmin(), angles.shape), np.unravel_index(lengths.argmin(), lengths.shape)
    if angles[t_angle] < min_angle:
        c = nodes[tris[t_angle[0]]].mean(axis=0)
        raise ValueError(f"min_angle = {min_angle:g} deg cannot be met: the best mesh found has an angle of "
                         f"{angles[t_angle]:.4g} deg in the triangle at ({c[0]:.6g}, {c[1]:.6g}); lower min_angle")
    if lengths[t_edge] < shortest:
        c = nodes[tris[t_edge[0]]].mean(axis=0)
        raise ValueError(f"min_edge = {min_edge:g} cannot be met: the best mesh found has an edge of {lengths[t_edge]:.6g} m "
                         f"= {lengths[t_edge] / size:.4g} size in the triangle at ({c[0]:.6g}, {c[1]:.6g}); lower min_edge")

    inputs = [_ring(outer, "the outer boundary")] + [_ring(h, "hole") for h in holes]
    input_area = abs(_area(inputs[0])) - sum(abs(_area(h)) for h in inputs[1:])
    area = float(np.abs(_mesh_optimise._signed_areas(nodes, tris)).sum())
    step = size / 8
    report.update({"min_angle": float(angles.min()), "min_edge": float(lengths.min()), "min_edge_ratio": float(lengths.min() / size),
                   "area": area, "input_area": input_area,
                   "area_change": (area - input_area) / input_area,
                   "hausdorff": hausdorff(inputs, _boundary_rings(nodes, tris), step),
                   "min_height_ratio": float(_mesh_optimise.heights(nodes, tris).min() / size),
                   "blunt_angle": math.degrees(blunt), "bounds": {"min_angle": min_angle, "min_edge": min_edge}})
    return nodes, tris, report
