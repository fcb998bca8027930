# SPDX-License-Identifier: GPL-2.0-or-later
"""Two-dimensional triangle meshes for the combined finite-discrete element method.

A :class:`Mesh` is a set of nodes (``(N, 2)`` float64 coordinates, in metres) and of
counter-clockwise triangles over them (``(M, 3)`` int64 node indices). It is checked when it is
built and it is immutable: its arrays are read-only, and the transformations return new meshes.

Meshes come from

* :func:`rectangle` -- a rectangle, either unstructured ('delaunay') or structured
  ('diagonal': two right triangles per cell, 'cross': four triangles around each cell centre);
* :func:`polygon` -- a simple polygon with optional polygonal holes, unstructured;
* :func:`read` -- a gmsh ``.msh`` file, or any file meshio reads that holds triangle cells;
* :func:`read_groups` -- the named parts of a gmsh ``.msh`` file: one mesh per physical surface,
  carrying the physical curves and points on it as named node sets (:attr:`Mesh.node_sets`);
* :func:`merge` -- one conforming mesh of several meshes that share nodes along their interfaces
  (:func:`split_segment` splits an interface the way :func:`polygon` splits a boundary edge).

:class:`Mesh` checks shapes, indices and orientation; :meth:`Mesh.check_conforming` (which
:func:`fdem.add_body` calls) also rejects coincident nodes, hanging nodes and edges of more than
two triangles; :meth:`Mesh.regions` labels the parts that hold together (triangles sharing an
edge), which :func:`fdem.add_body` requires to be one.

:func:`rectangle` ('delaunay') and :func:`polygon` also make graded meshes: ``size_regions``
prescribes other sizes inside axis-aligned boxes (see :func:`local_size` for the size field).

The unstructured meshes are quality constrained Delaunay triangulations by CGAL's 2D mesher (the
compiled module ``_fdem_mesher``, imported only when one is made or :func:`local_size` called), with
every angle at least about
20.7 degrees away from sharp input corners.

This module imports neither YADE nor, unless needed, ``_fdem_mesher``, meshio or matplotlib.

Notes
-----
Size calibration. CGAL bounds the longest edge of every triangle. ``polygon(..., size=h)`` and
``rectangle(..., size=h, pattern='delaunay')`` split every boundary edge into equal pieces no
longer than ``h`` and give CGAL the edge bound ``EDGE_BOUND_FACTOR * h`` with
``EDGE_BOUND_FACTOR = 1.45``, a factor fitted on rectangles so that the mean edge length (each
edge counted once, see :meth:`Mesh.mean_edge_length`) comes out at ``h``. Measured on random
rectangles, ``mean / h`` lies in [0.94, 1.11] with 2 to 5 elements across the short side, in
[0.98, 1.06] with 5 to 10 and in [1.00, 1.04] beyond 10 (mean bias about +1.5 %); the 10 mm block at
1 mm gives 1.014, the 60 mm equilateral triangle at 2.5 mm 1.016. Every edge is at most ``1.45 h``
long (a guarantee), and in practice at least about ``0.7 h`` long unless the domain has features
(short input edges, narrow parts) smaller than that.

Graded meshes. With ``size_regions`` the target size becomes a field h(x) (:func:`local_size`):
the boundary is split into pieces following h (equal increments of the integral of ds/h, so a
piece inside one box is at most that box's size), and CGAL bounds the longest edge of each
triangle by ``EDGE_BOUND_FACTOR * h(centroid)``. The shape bound makes the element sizes grade
over one to two elements across a border between boxes of different sizes; ``gradation`` spreads
the smaller size further, linearly. Away from the borders (by about the larger size) the mean
edge length of a box comes out at its size, with the uniform calibration above (tests:
tests/test_mesh.py, graded section).
"""

import math
import numbers

import numpy as np

from . import _conformity, _physical_groups, _regions

__all__ = ["Mesh", "rectangle", "polygon", "read", "read_groups", "merge", "split_segment", "local_size", "PATTERNS", "EDGE_BOUND_FACTOR",
           "SHAPE_BOUND"]

#: Ratio of CGAL's edge-length bound to the requested ``size`` (see the module notes).
EDGE_BOUND_FACTOR = 1.45
#: CGAL's default shape bound B = sin^2(minimum angle): 0.125 gives about 20.7 degrees.
SHAPE_BOUND = 0.125
#: The patterns :func:`rectangle` knows.
PATTERNS = ("delaunay", "diagonal", "cross")


def _mesher():
    try:
        import _fdem_mesher
    except ImportError as err:
        raise ImportError(
            "fdem.mesh needs the compiled module _fdem_mesher for unstructured meshes: build the "
            "CMake target _fdem_mesher and put <build>/py on sys.path") from err
    return _fdem_mesher


def _positive_length(name, value):
    """Return ``value`` as a float, or raise ValueError unless it is a positive finite number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a positive finite length [m], got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive finite length [m], got {value!r}")
    return v


def _signed_areas(nodes, triangles):
    p = nodes[triangles]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))


def _size_regions(size_regions):
    """Check ``size_regions`` and return it as a list of ((xmin, ymin, xmax, ymax), size) of floats."""
    out = []
    for i, item in enumerate(() if size_regions is None else size_regions):
        try:
            box, s = item
            box = tuple(float(v) for v in box)
        except (TypeError, ValueError):
            raise ValueError(f"size_regions[{i}] must be ((xmin, ymin, xmax, ymax), size), got {item!r}") from None
        if len(box) != 4 or not all(math.isfinite(v) for v in box):
            raise ValueError(f"size_regions[{i}]: the box must be four finite numbers (xmin, ymin, xmax, ymax), "
                             f"got {box!r}")
        if not (box[0] < box[2] and box[1] < box[3]):
            raise ValueError(f"size_regions[{i}]: the box needs xmin < xmax and ymin < ymax, got {box!r}")
        out.append((box, _positive_length(f"size_regions[{i}] size", s)))
    return out


def _gradation(gradation):
    if gradation is None:
        return math.inf
    if (isinstance(gradation, bool) or not isinstance(gradation, numbers.Real)
            or not (math.isfinite(gradation) and gradation > 0)):
        raise ValueError(f"gradation must be None or a positive finite number, got {gradation!r}")
    return float(gradation)


def local_size(points, size, size_regions=(), gradation=None):
    """The target element size of a graded mesh at ``points`` [m].

    Parameters
    ----------
    points : (P, 2) array_like of float
        Positions [m].
    size : float
        Size outside every box [m].
    size_regions : sequence of ((xmin, ymin, xmax, ymax), size_i)
        Axis-aligned boxes [m] (closed) and their sizes [m]; where boxes overlap the smallest
        size holds.
    gradation : float, optional
        None: the size is piecewise constant. A number g > 0: it is also at most
        ``size_i + g * dist(x, box_i)`` for every box, so that small sizes spread into the
        neighbouring coarser parts with slope g (0.3 to 1 are usual values).

    Returns
    -------
    (P,) float64 ndarray
        The field that :func:`polygon` and :func:`rectangle` mesh to (the same formula as the
        compiled mesher's, evaluated by it).
    """
    d = _positive_length("size", size)
    regions = _size_regions(size_regions)
    g = _gradation(gradation)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return _mesher().local_size(p, d, regions, g)


class Mesh:
    """A checked, immutable 2D triangle mesh.

    Parameters
    ----------
    nodes : (N, 2) array_like of float
        Node coordinates [m].
    triangles : (M, 3) array_like of int
        Node indices of each triangle, counter-clockwise. Nodes used by no triangle are allowed
        and kept as they are.
    node_sets : mapping of str to array_like of int, optional
        Named sets of node indices (a gmsh physical curve or point, say: :func:`read_groups`);
        each is stored sorted and without repeats.

    Attributes
    ----------
    nodes : (N, 2) float64 ndarray, read-only
    triangles : (M, 3) int64 ndarray, read-only
    node_sets : mapping of str to sorted (K,) int64 ndarray, read-only (empty by default)
    quality : dict or None
        The report of a :func:`polygon` meshed with ``min_angle`` / ``min_edge``; None otherwise.

    Raises
    ------
    ValueError
        If the arrays have the wrong shape or type, a coordinate is not finite, an index is out of
        range, there is no triangle, or a triangle has a signed area that is not strictly positive
        (clockwise or degenerate), or a node set is not named by a non-empty string or holds an
        index out of range; the message names the first offending node, triangle or set.

    Notes
    -----
    The constructor does not test conformity (a mesh may be a stage of a construction, e.g. parts
    before :func:`merge`); :meth:`check_conforming` does, and :func:`fdem.add_body` calls it.
    """

    def __init__(self, nodes, triangles, node_sets=None):
        nodes = np.array(nodes, dtype=np.float64)
        if nodes.ndim != 2 or nodes.shape[1] != 2:
            raise ValueError(f"nodes must have shape (N, 2), got {nodes.shape}")
        triangles = np.array(triangles)
        if triangles.size == 0:
            raise ValueError(f"a Mesh needs at least one triangle, got triangles of shape {triangles.shape}")
        if not np.issubdtype(triangles.dtype, np.integer):
            raise ValueError(f"triangles must hold integer node indices, got dtype {triangles.dtype}")
        if triangles.ndim != 2 or triangles.shape[1] != 3:
            raise ValueError(f"triangles must have shape (M, 3), got {triangles.shape}")
        triangles = triangles.astype(np.int64)

        bad = np.flatnonzero(~np.isfinite(nodes).all(axis=1))
        if bad.size:
            i = bad[0]
            raise ValueError(f"node {i} has a non-finite coordinate ({nodes[i, 0]!r}, {nodes[i, 1]!r})")
        n = len(nodes)
        bad = np.flatnonzero(((triangles < 0) | (triangles >= n)).any(axis=1))
        if bad.size:
            i = bad[0]
            raise ValueError(f"triangle {i} has node indices {triangles[i].tolist()} out of range for {n} nodes")
        areas = _signed_areas(nodes, triangles)
        bad = np.flatnonzero(~(areas > 0))
        if bad.size:
            i = bad[0]
            kind = "zero (degenerate)" if areas[i] == 0 else "negative (clockwise)"
            raise ValueError(
                f"triangle {i} (nodes {triangles[i].tolist()}) has signed area {areas[i]:.6g} m^2, {kind}; "
                f"every triangle must be counter-clockwise with positive area ({bad.size} bad in all)")

        nodes.setflags(write=False)
        triangles.setflags(write=False)
        self.node_sets = _node_sets(node_sets, n)
        self.nodes = nodes
        self.triangles = triangles
        self._areas = areas
        self.quality = None
        self._areas.setflags(write=False)

    # --- measures -------------------------------------------------------------------------------
    def areas(self):
        """Area of every triangle [m^2], shape (M,)."""
        return self._areas

    def area(self):
        """Total area [m^2]."""
        return float(self._areas.sum())

    def edge_lengths(self):
        """Edge lengths [m], shape (M, 3); column k is the edge from vertex k to vertex (k+1) % 3."""
        p = self.nodes[self.triangles]
        return np.linalg.norm(p[:, [1, 2, 0]] - p, axis=2)

    def edges(self):
        """Unique undirected edges, shape (E, 2), each as (i, j) with i < j, sorted."""
        t = self.triangles
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        return np.unique(np.sort(e, axis=1), axis=0)

    def min_edge_length(self):
        """Length of the shortest edge [m]."""
        return float(self.edge_lengths().min())

    def mean_edge_length(self):
        """Mean length of the unique edges [m], each edge counted once (shared ones too)."""
        e = self.edges()
        return float(np.linalg.norm(self.nodes[e[:, 1]] - self.nodes[e[:, 0]], axis=1).mean())

    def boundary_edges(self):
        """Edges used by one triangle only, shape (E, 2), as directed node pairs (a, b).

        The triangles being counter-clockwise, the domain lies to the left of a -> b: the outer
        boundary runs counter-clockwise and hole boundaries clockwise.
        """
        return self._boundary_half_edges()[0]

    def _half_edges(self):
        """Directed edges of every triangle, shape (3M, 2): row k * M + i is edge k of triangle i."""
        t = self.triangles
        return np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])

    def _boundary_half_edges(self):
        """The boundary edges (see :meth:`boundary_edges`) and the triangle of each."""
        half = self._half_edges()
        n = np.int64(len(self.nodes))
        key = np.minimum(half[:, 0], half[:, 1]) * n + np.maximum(half[:, 0], half[:, 1])
        order = np.argsort(key)
        shared = np.flatnonzero(key[order][1:] == key[order][:-1])
        boundary = np.ones(len(half), dtype=bool)
        boundary[order[shared]] = boundary[order[shared + 1]] = False
        return half[boundary], np.flatnonzero(boundary) % len(self.triangles)

    # --- conformity -----------------------------------------------------------------------------
    def check_conforming(self, tolerance=None):
        """Raise ValueError unless the mesh is conforming, one body whose elements hold together.

        Checked, in this order, in O(N log N):

        * no two nodes lie within ``tolerance`` of each other (duplicate nodes cut the body into
          pieces that pass through each other; :func:`merge` joins them);
        * no edge belongs to more than two triangles, nor to two in the same direction (overlapping
          triangles);
        * no boundary node lies within ``tolerance`` of the inside of a boundary edge whose end it
          is not (a hanging node: a T-junction or an unjoined seam between two parts).

        Nodes used by no triangle and bodies of several separate regions pass.

        Parameters
        ----------
        tolerance : float, optional
            Distance [m]; default ``1e-9`` times the diagonal of the nodes' bounding box.
        """
        tol = _tolerance(tolerance, self.nodes)
        pairs = _conformity.coincident_pairs(self.nodes, tol)
        if len(pairs):
            i, j = (int(v) for v in pairs[0])
            raise ValueError(
                f"nodes {i} and {j} coincide at {_point(self.nodes[i])} and {_point(self.nodes[j])} "
                f"(within the tolerance {tol:.3g} m; {len(pairs)} such pairs in all): the body would fall "
                f"apart there; join the parts with fdem.mesh.merge")
        self._check_edge_uses()
        edges, owner = self._boundary_half_edges()
        hang = _conformity.hanging_nodes(self.nodes, np.unique(edges), edges, tol)
        if len(hang):
            node, k = (int(v) for v in hang[0])
            a, b = (int(v) for v in edges[k])
            raise ValueError(
                f"node {node} at {_point(self.nodes[node])} lies inside edge {a}-{b} "
                f"({_point(self.nodes[a])} - {_point(self.nodes[b])}) of triangle {int(owner[k])} without being "
                f"its vertex: the mesh is not conforming (a hanging node, T-junction or seam; "
                f"{len(hang)} such nodes in all)")

    def _check_edge_uses(self):
        """An edge of more than two triangles, or of two in the same direction, raises ValueError."""
        half = self._half_edges()
        n = np.int64(len(self.nodes))
        undirected = np.sort(half, axis=1)
        for key, limit in ((undirected[:, 0] * n + undirected[:, 1], 2), (half[:, 0] * n + half[:, 1], 1)):
            order = np.argsort(key, kind="stable")
            k = key[order]
            over = np.flatnonzero(k[limit:] == k[:-limit])
            if not len(over):
                continue
            same = order[k == k[over[0]]]
            tris = sorted(int(h) % len(self.triangles) for h in same)
            a, b = (int(v) for v in half[same[0]])
            if limit == 2:
                raise ValueError(f"edge {min(a, b)}-{max(a, b)} is shared by {len(tris)} triangles {tris}; "
                                 f"an edge of a conforming mesh has one or two")
            raise ValueError(f"triangles {tris} all have the edge {a} -> {b} in the same direction: they overlap")

    # --- connectivity -------------------------------------------------------------------------
    def regions(self):
        """Region of every triangle, shape (M,) int64: 0, 1, ... in the order of each region's
        first triangle. A region is a set of triangles linked through shared edges; triangles
        touching only at a vertex are *not* connected (one node holds no moment)."""
        return _regions.edge_regions(self.triangles, len(self.nodes))

    def check_connected(self):
        """Raise ValueError unless the triangles form one region (:meth:`regions`), naming the
        number of regions and where the second one lies."""
        label = self.regions()
        count = int(label.max()) + 1
        if count > 1:
            first = int(np.flatnonzero(label == 1)[0])
            raise ValueError(
                f"the mesh has {count} disconnected regions (triangles connect through shared edges, not "
                f"through a vertex alone): region 1 begins at triangle {first} near "
                f"{_point(self.nodes[self.triangles[first]].mean(axis=0))}; as one body its parts would pass "
                f"through each other: add each region as its own body (Mesh.split_regions, "
                f"fdem.add_bodies(..., split='region')) or pass allow_disconnected=True")

    def split_regions(self):
        """One mesh per region (:meth:`regions`), in region order, each over its own nodes (in
        their order here) with the node sets restricted to them (sets left empty dropped)."""
        label = self.regions()
        return [self._subset(np.flatnonzero(label == r)) for r in range(int(label.max()) + 1)]

    def _subset(self, rows):
        """The mesh of triangles ``rows`` over the nodes they use."""
        used, tris = np.unique(self.triangles[rows].ravel(), return_inverse=True)
        return Mesh(self.nodes[used], tris.reshape(-1, 3), _restricted_sets(self.node_sets, used))

    # --- transformations --------------------------------------------------------------------
    def translated(self, dx, dy):
        """Copy moved by (dx, dy) [m] (node sets kept)."""
        return Mesh(self.nodes + np.array([dx, dy], dtype=np.float64), self.triangles, self.node_sets)

    def rotated(self, angle, center=(0.0, 0.0)):
        """Copy rotated counter-clockwise by ``angle`` [rad] about ``center`` [m] (node sets kept)."""
        c, s = math.cos(angle), math.sin(angle)
        o = np.asarray(center, dtype=np.float64).reshape(2)
        d = self.nodes - o
        return Mesh(o + np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]]), self.triangles,
                    self.node_sets)

    # --- display ------------------------------------------------------------------------------
    def plot(self, ax=None, **kw):
        """Draw the edges with matplotlib's ``triplot`` on ``ax`` (default: the current axes).

        Keyword arguments go to ``triplot``; the axes get an equal aspect ratio.
        Returns what ``triplot`` returns (the edge and node line artists).
        """
        if ax is None:
            import matplotlib.pyplot as plt
            ax = plt.gca()
        lines = ax.triplot(self.nodes[:, 0], self.nodes[:, 1], self.triangles, **kw)
        ax.set_aspect("equal", adjustable="datalim")
        return lines

    def __len__(self):
        return len(self.triangles)

    def __repr__(self):
        return f"Mesh({len(self.nodes)} nodes, {len(self.triangles)} triangles, area={self.area():.6g} m^2)"


def _point(p):
    return f"({float(p[0])!r}, {float(p[1])!r})"


def _node_sets(node_sets, node_count):
    """``node_sets`` checked, as a read-only mapping of names to sorted unique int64 arrays."""
    import types
    out = {}
    for name, ids in ({} if node_sets is None else dict(node_sets)).items():
        if not isinstance(name, str) or not name:
            raise ValueError(f"node set names must be non-empty strings, got {name!r}")
        ids = np.unique(np.asarray(ids).reshape(-1))
        if ids.size and not np.issubdtype(ids.dtype, np.integer):
            raise ValueError(f"node set {name!r} must hold integer node indices, got dtype {ids.dtype}")
        ids = ids.astype(np.int64)
        if ids.size and (ids[0] < 0 or ids[-1] >= node_count):
            bad = int(ids[0] if ids[0] < 0 else ids[-1])
            raise ValueError(f"node set {name!r} holds node index {bad}, out of range for {node_count} nodes")
        ids.setflags(write=False)
        out[name] = ids
    return types.MappingProxyType(out)


def _restricted_sets(node_sets, used):
    """The node sets on the sorted nodes ``used``, renumbered to positions in it; empty ones dropped."""
    out = {}
    for name, ids in node_sets.items():
        kept = ids[np.isin(ids, used)]
        if kept.size:
            out[name] = np.searchsorted(used, kept)
    return out


def _tolerance(tolerance, nodes):
    if tolerance is None:
        return _conformity.default_tolerance(nodes)
    return _positive_length("tolerance", tolerance)


# --- generators ---------------------------------------------------------------------------------
def rectangle(width, height, size, origin=(0.0, 0.0), pattern="delaunay", size_regions=(), gradation=None):
    """Mesh of the rectangle [x0, x0 + width] x [y0, y0 + height].

    Parameters
    ----------
    width, height : float
        Side lengths [m], positive.
    size : float
        Target edge length [m], positive. For 'delaunay' see the calibration in the module notes
        (mean edge length ~ ``size``, longest edge <= ``EDGE_BOUND_FACTOR * size``). For the
        structured patterns the rectangle is cut into ``nx = max(1, round(width / size))`` by
        ``ny = max(1, round(height / size))`` equal cells (halves rounded up).
    origin : (float, float)
        Lower-left corner (x0, y0) [m].
    pattern : {'delaunay', 'diagonal', 'cross'}
        'delaunay': unstructured CGAL mesh, boundary split uniformly into pieces <= ``size``.
        'diagonal': two right triangles per cell, cut by the diagonal from the lower-left corner.
        'cross': four triangles per cell around an added cell-centre node; one cell
        (``size >= width, height``) gives the four equal triangles of a single block.
    size_regions : sequence of ((xmin, ymin, xmax, ymax), size_i)
        'delaunay' only: a graded mesh, with target size ``size_i`` inside each box [m]
        (absolute coordinates) and ``size`` elsewhere; see :func:`polygon`.
    gradation : float, optional
        'delaunay' only: see :func:`local_size`.

    Returns
    -------
    Mesh

    Raises
    ------
    ValueError
        For an unknown pattern or a non-positive or non-finite width, height, size or origin, or
        ``size_regions`` with a structured pattern.
    """
    if pattern not in PATTERNS:
        raise ValueError(f"unknown pattern {pattern!r}; valid patterns are {', '.join(map(repr, PATTERNS))}")
    w = _positive_length("width", width)
    h = _positive_length("height", height)
    d = _positive_length("size", size)
    o = np.asarray(origin, dtype=np.float64)
    if o.shape != (2,) or not np.isfinite(o).all():
        raise ValueError(f"origin must be two finite coordinates (x0, y0) [m], got {origin!r}")
    x0, y0 = float(o[0]), float(o[1])

    if pattern == "delaunay":
        corners = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]
        return polygon(corners, d, size_regions=size_regions, gradation=gradation)
    if size_regions or gradation is not None:
        raise ValueError(f"size_regions and gradation need pattern='delaunay', not {pattern!r}")

    nx = max(1, int(math.floor(w / d + 0.5)))
    ny = max(1, int(math.floor(h / d + 0.5)))
    xs = np.linspace(x0, x0 + w, nx + 1)
    ys = np.linspace(y0, y0 + h, ny + 1)
    gx, gy = np.meshgrid(xs, ys)  # node (i, j) at row j, column i: index j * (nx + 1) + i
    nodes = [np.column_stack([gx.ravel(), gy.ravel()])]
    jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    n00 = (jj * (nx + 1) + ii).ravel()
    n10, n01 = n00 + 1, n00 + nx + 1
    n11 = n01 + 1
    if pattern == "diagonal":
        tris = np.concatenate([np.column_stack([n00, n10, n11]), np.column_stack([n00, n11, n01])])
    else:  # cross
        cx = 0.5 * (xs[:-1] + xs[1:])
        cy = 0.5 * (ys[:-1] + ys[1:])
        ccx, ccy = np.meshgrid(cx, cy)
        nodes.append(np.column_stack([ccx.ravel(), ccy.ravel()]))
        c = (nx + 1) * (ny + 1) + np.arange(nx * ny)
        tris = np.concatenate([np.column_stack([n00, n10, c]), np.column_stack([n10, n11, c]),
                               np.column_stack([n11, n01, c]), np.column_stack([n01, n00, c])])
    return Mesh(np.concatenate(nodes), tris)


def polygon(points, size, holes=(), *, max_edge=None, shape_bound=SHAPE_BOUND, max_nodes=10_000_000, size_regions=(),
            gradation=None, min_angle=None, min_edge=None):
    """Unstructured mesh of a simple polygon with optional polygonal holes.

    Parameters
    ----------
    points : (K, 2) array_like of float
        Vertices of the outer boundary [m], K >= 3, in either orientation; a closing vertex equal
        to the first one is ignored.
    size : float
        Target edge length [m]: every boundary and hole edge is split into equal pieces no longer
        than ``size``, and the mean edge length comes out close to ``size`` (module notes).
    holes : sequence of (K_i, 2) array_like
        Hole boundaries [m], either orientation, each strictly inside the outer boundary and
        disjoint from the other holes. Holes may be concave: no seed point is needed, the domain
        is the set of faces inside an odd number of boundaries.
    max_edge : float, optional
        Bound on every edge length given to CGAL [m]; default ``EDGE_BOUND_FACTOR * size``.
    shape_bound : float
        CGAL's shape bound B = sin^2(minimum angle), in [0, 0.125]; 0.125 gives ~20.7 degrees.
    max_nodes : int
        Refinement fails with ValueError beyond this many nodes (guards against a tiny ``size``).
    size_regions : sequence of ((xmin, ymin, xmax, ymax), size_i)
        A graded mesh: target size ``size_i`` [m] inside each axis-aligned box (coordinates [m];
        the smallest where boxes overlap), ``size`` elsewhere. The boundary is split following the
        local size and CGAL's edge bound is ``max_edge / size`` times the local size at each
        triangle's centroid; the result is one conforming mesh whose sizes grade across the box
        borders (module notes). E.g. three segments of a 90 x 10 mm bar::

            polygon([(0, 0), (0.09, 0), (0.09, 0.01), (0, 0.01)], 5e-3,
                    size_regions=[((0, 0, 0.03, 0.01), 2e-3), ((0.03, 0, 0.06, 0.01), 3e-3)])
    gradation : float, optional
        None (default): piecewise-constant sizes. A number g > 0: sizes also at most
        ``size_i + g * dist(x, box_i)`` (:func:`local_size`).
    min_angle, min_edge : float, optional
        Bounds on the worst element (:mod:`fdem._mesh_bounds`): every angle at least ``min_angle``
        [deg], every edge at least ``min_edge * size`` long. Given either (the other defaults to
        20 deg or 0.5), the boundary is cleaned first -- edges shorter than ``min_edge * size``
        snapped away, corners sharper than ``max(min_angle, 2 asin(min_edge / 2))`` cut off -- and
        the mesh smoothed, flipped and its short edges collapsed; then both bounds are measured and
        a ValueError names the one that is not met. Uniform size only (no ``size_regions``,
        ``max_edge`` or ``shape_bound``). The mesh's :attr:`quality` reports ``min_angle`` [deg],
        ``min_edge`` [m], ``min_edge_ratio`` and ``min_height_ratio`` (the shortest edge and the smallest
        altitude 2 A / longest edge, to ``size``), ``mean_edge`` [m], ``area`` and
        ``input_area`` [m^2], ``area_change`` (relative), ``hausdorff`` [m] (input boundary against
        the mesh's), ``deviation_bound`` [m] (the largest move of the clean-up: the Hausdorff
        distance is at most this, to ``size / 16``), ``snapped`` and ``blunted`` (counts),
        ``blunt_angle`` [deg] and the ``bounds`` asked for.

    Returns
    -------
    Mesh
        Counter-clockwise triangles over compactly numbered nodes; the input vertices are nodes
        (without bounds; with them, the cleaned boundary's vertices are).

    Raises
    ------
    ValueError
        For a non-positive or non-finite size, non-finite coordinates, fewer than 3 distinct
        vertices, zero-length edges, boundaries that cross or touch, holes outside the outer
        boundary or inside one another, a mesh larger than ``max_nodes``, or malformed
        ``size_regions`` (an empty or non-finite box, a non-positive size) or ``gradation``.
    """
    d = _positive_length("size", size)
    bound = EDGE_BOUND_FACTOR * d if max_edge is None else _positive_length("max_edge", max_edge)
    holes = [] if holes is None else list(holes)
    regions = _size_regions(size_regions)
    g = _gradation(gradation)
    if min_angle is not None or min_edge is not None:
        if regions or gradation is not None or max_edge is not None or shape_bound != SHAPE_BOUND:
            raise ValueError("min_angle and min_edge take a uniform size: no size_regions, gradation, max_edge or shape_bound")
        from . import _mesh_bounds
        nodes, tris, report = _mesh_bounds.bounded_polygon(
            _mesher().triangulate, points, holes, d, bound, 20.0 if min_angle is None else min_angle,
            0.5 if min_edge is None else min_edge, int(max_nodes))
        mesh = Mesh(nodes, tris)
        mesh.quality = dict(report, mean_edge=mesh.mean_edge_length())
        return mesh
    if not regions:
        nodes, tris = _mesher().triangulate(points, holes, size=bound, shape_bound=float(shape_bound),
                                            boundary_size=d, max_nodes=int(max_nodes))
        return Mesh(nodes, tris)
    factor = bound / d  # edge bound / target size, applied to every region
    nodes, tris = _mesher().triangulate(points, holes, size=bound, shape_bound=float(shape_bound), boundary_size=d,
                                        max_nodes=int(max_nodes), size_regions=[(b, factor * s) for b, s in regions],
                                        gradation=factor * g)
    return Mesh(nodes, tris)


# --- import ---------------------------------------------------------------------------------------
def read(path, file_format=None):
    """Read the triangles of a mesh file into a :class:`Mesh`.

    Parameters
    ----------
    path : str or os.PathLike
        A gmsh ``.msh`` file (formats 2.2 and 4.x) or any file meshio reads.
    file_format : str, optional
        meshio's format name, when the file extension does not tell it.

    Returns
    -------
    Mesh
        All linear ('triangle') cells, in file order, on the x, y coordinates; clockwise triangles
        are reoriented counter-clockwise and nodes used by no triangle (gmsh's geometry points,
        say) are dropped, the others keeping their relative order. Other cell types (vertices,
        lines, quadrilaterals, ...) are ignored.

    Raises
    ------
    ValueError
        If the file has no triangle cells, names two or more physical surfaces (separate parts:
        :func:`read_groups` reads them), the used nodes do not lie in one plane z = const, or a
        triangle is degenerate (zero area).
    """
    m, points = _load(path, file_format)
    surfaces = _physical_groups.groups(m, path)[0]
    if len(surfaces) > 1:
        raise ValueError(f"{path}: the file names {len(surfaces)} physical surfaces ({', '.join(map(repr, surfaces))}), "
                         f"separate parts: read them with fdem.mesh.read_groups")
    blocks = [c.data for c in m.cells if c.type == "triangle"]
    if not blocks:
        found = sorted({c.type for c in m.cells})
        raise ValueError(f"{path}: no linear triangle cells (found {', '.join(found) if found else 'no cells'})")
    return _planar_part(path, points, np.concatenate(blocks).astype(np.int64))[1]


def read_groups(path, file_format=None):
    """Read the named parts of a gmsh ``.msh`` file (formats 2.2 and 4.x): one :class:`Mesh` per
    physical surface, carrying the physical curves and points as node sets.

    Parameters
    ----------
    path : str or os.PathLike
        A gmsh file whose parts are named, e.g. ``Physical Surface("rock") = {1};`` and
        ``Physical Curve("bottom") = {4};`` in the ``.geo``.
    file_format : str, optional
        meshio's format name, when the file extension does not tell it.

    Returns
    -------
    dict of str to Mesh
        In the file's order of names. Each surface's mesh is read as :func:`read` reads a file
        (x, y coordinates, triangles counter-clockwise, its own nodes only, in file order), its
        :attr:`Mesh.node_sets` holding every physical curve or point that has nodes on it (a curve
        on the interface of two surfaces is on both). A surface meshed in several separate
        pieces stays one mesh (:meth:`Mesh.split_regions` splits it); surfaces sharing curves
        get their own copies of the shared nodes (separate bodies that touch: :func:`merge` bonds
        them). Triangles in no physical surface are not read.

    Raises
    ------
    ValueError
        If the file names no physical surface (:func:`read` reads it), a physical group has no
        name or no linear cells, or a surface is not in one plane z = const or has a degenerate
        triangle; the message names the file and the group.
    """
    m, points = _load(path, file_format)
    surfaces, node_sets = _physical_groups.groups(m, path)
    if not surfaces:
        raise ValueError(f"{path}: no physical surface is named; name the parts in gmsh "
                         f"(Physical Surface(\"rock\") = {{1}};) or read the file with fdem.mesh.read")
    out = {}
    for name, tris in surfaces.items():
        used, mesh = _planar_part(f"{path}: physical surface {name!r}", points, tris)
        out[name] = Mesh(mesh.nodes, mesh.triangles, _restricted_sets(node_sets, used))
    return out


def _load(path, file_format):
    """The meshio mesh of ``path`` and its points as an (N, 2 or 3) float64 array."""
    import meshio

    m = meshio.read(path, file_format=file_format)
    points = np.asarray(m.points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] < 2:
        raise ValueError(f"{path}: points of shape {points.shape}, expected (N, 2) or (N, 3)")
    return m, points


def _planar_part(where, points, tris):
    """The sorted indices of the points that triangles ``tris`` use, and the :class:`Mesh` of those
    triangles over them (counter-clockwise, on x, y); ValueError unless they lie in a plane z = const."""
    if tris.min() < 0 or tris.max() >= len(points):
        raise ValueError(f"{where}: triangle node indices out of range for {len(points)} points")
    used, tris = np.unique(tris.ravel(), return_inverse=True)
    tris = tris.reshape(-1, 3)
    points = points[used]
    if points.shape[1] > 2:
        z = points[:, 2:]
        extent = float(np.ptp(points[:, :2], axis=0).max())
        if np.ptp(z, axis=0).max() > 1e-9 * extent:
            raise ValueError(f"{where}: the triangle nodes are not in a plane z = const "
                             f"(z spans {float(np.ptp(z)):.6g} m); only 2D meshes are read")
    xy = np.ascontiguousarray(points[:, :2])
    flip = _signed_areas(xy, tris) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return used, Mesh(xy, tris)


# --- assembly -------------------------------------------------------------------------------------
def split_segment(p, q, h):
    """Points splitting the segment p -> q into ``n = ceil(|q - p| / h)`` equal pieces, shape (n + 1, 2),
    both ends included.

    The points are those :func:`polygon` puts on a boundary edge p -> q meshed at ``size=h`` (the
    same formula: bit for bit along p -> q, to round-off along q -> p), so two meshes whose
    boundaries share the segment split this way have the same nodes on it and :func:`merge` joins
    them (unless the mesher splits a piece further, which merge reports). Chain segments with
    ``np.vstack([split_segment(a, b, h)[:-1], split_segment(b, c, h)[:-1], ...])`` for a ring.

    Raises ValueError for a non-finite point, p == q or a non-positive ``h``.
    """
    a = np.asarray(p, dtype=np.float64)
    b = np.asarray(q, dtype=np.float64)
    if a.shape != (2,) or b.shape != (2,) or not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError(f"split_segment needs two finite points (x, y), got p={p!r}, q={q!r}")
    step = _positive_length("h", h)
    length = math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2)  # as the mesher computes it
    if length == 0:
        raise ValueError(f"split_segment: p and q coincide at {_point(a)}")
    n = max(1, math.ceil(length / step * (1 - 1e-12)))  # as the mesher: a segment of exactly k h gives k pieces
    t = np.arange(n + 1, dtype=np.float64) / n
    out = a + t[:, None] * (b - a)
    out[-1] = b
    return out


def merge(*meshes, tolerance=None):
    """One mesh of several, their coincident nodes joined: the parts of one body meshed separately
    (e.g. a fine band and a coarse rest, :func:`split_segment`).

    Parameters
    ----------
    *meshes : Mesh or objects with ``nodes`` and ``triangles``
        The parts, at least one; their nodes on a shared interface must coincide (within
        ``tolerance``), every interface node of one part being a node of the other.
    tolerance : float, optional
        Nodes at most this far apart [m] become one (transitively), placed where the first of them
        (in the order of the parts, then of their nodes) lies; default ``1e-9`` times the diagonal
        of the bounding box of all nodes.

    Returns
    -------
    Mesh
        The triangles of the parts in order over the joined nodes, numbered in order of first
        appearance, with the union of the parts' node sets of each name; it passes
        :meth:`Mesh.check_conforming`.

    Raises
    ------
    ValueError
        If no mesh is given, a part is not a valid :class:`Mesh`, joining makes a triangle
        degenerate (``tolerance`` too large), or the result is not conforming: a node of one part
        lying inside an edge of another (a seam or T-junction, where the parts' interface nodes do
        not match), an edge of more than two triangles, or overlapping parts; the message names the
        node (merged numbering) and where it lies.
    """
    if not meshes:
        raise ValueError("merge needs at least one mesh")
    parts = [Mesh(m.nodes, m.triangles, getattr(m, "node_sets", None)) for m in meshes]
    nodes = np.concatenate([m.nodes for m in parts])
    offsets = np.cumsum([0] + [len(m.nodes) for m in parts[:-1]])
    triangles = np.concatenate([m.triangles + o for m, o in zip(parts, offsets)])
    tol = _tolerance(tolerance, nodes)
    # each node's label: the smallest index in its cluster of nodes linked by pairs within tol
    label = np.arange(len(nodes))
    pairs = _conformity.coincident_pairs(nodes, tol)
    while len(pairs):
        low = np.minimum(label[pairs[:, 0]], label[pairs[:, 1]])
        if (label[pairs[:, 0]] == low).all() and (label[pairs[:, 1]] == low).all():
            break
        np.minimum.at(label, pairs[:, 0], low)
        np.minimum.at(label, pairs[:, 1], low)
        label = label[label]  # follow the chains
    keep, index = np.unique(label, return_inverse=True)  # keep: the first node of every cluster, in order
    index = index.reshape(-1)
    sets = {}
    for m, o in zip(parts, offsets):
        for name, ids in m.node_sets.items():
            sets.setdefault(name, []).append(index[ids + o])
    merged = Mesh(nodes[keep], index[triangles], {name: np.concatenate(ids) for name, ids in sets.items()})
    merged.check_conforming(tol)
    return merged
