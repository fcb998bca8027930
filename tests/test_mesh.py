# SPDX-License-Identifier: GPL-2.0-or-later
"""Geometry of the meshes of fdem.mesh: areas, orientation, boundaries, edge lengths, import."""
import math
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdem import mesh as fm

# Round-off: sums of O(M) products of coordinates, relative to the domain's scale.
RTOL = 1e-12
# CGAL's shape bound 0.125 = sin^2 of the smallest angle it allows.
MIN_ANGLE = math.degrees(math.asin(math.sqrt(fm.SHAPE_BOUND)))


def ring_area(p):
    """Signed (shoelace) area of a closed polygon."""
    p = np.asarray(p, float)
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def ring_perimeter(p):
    p = np.asarray(p, float)
    return float(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum())


def boundary_lengths(m):
    b = m.boundary_edges()
    return np.linalg.norm(m.nodes[b[:, 1]] - m.nodes[b[:, 0]], axis=1)


def boundary_shoelace(m):
    """Sum over the directed boundary edges of (x_a y_b - x_b y_a) / 2: the area, when the domain lies to their left."""
    b = m.boundary_edges()
    a, c = m.nodes[b[:, 0]], m.nodes[b[:, 1]]
    return 0.5 * float(np.sum(a[:, 0] * c[:, 1] - c[:, 0] * a[:, 1]))


def min_angle_deg(m):
    L = m.edge_lengths()  # column k: edge k -> k+1, opposite vertex k+2
    s = np.sort(L, axis=1)
    # smallest angle, opposite the shortest edge: sin = 2A / (l_mid l_max)
    return math.degrees(float(np.arcsin(np.clip(2 * m.areas() / (s[:, 1] * s[:, 2]), 0, 1)).min()))


def check_mesh(m, area, perimeter, scale):
    """Geometry every valid mesh of a domain of the given area and boundary length must have."""
    assert m.nodes.dtype == np.float64 and m.nodes.shape[1] == 2
    assert m.triangles.dtype == np.int64 and m.triangles.shape[1] == 3
    assert (m.areas() > 0).all()
    # counter-clockwise, recomputed independently of Mesh
    p = m.nodes[m.triangles]
    cross = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
    assert (cross > 0).all()
    assert np.unique(m.triangles).size == len(m.nodes), "every node is used"
    assert m.area() == pytest.approx(area, rel=RTOL)
    assert boundary_lengths(m).sum() == pytest.approx(perimeter, rel=RTOL)
    assert boundary_shoelace(m) == pytest.approx(area, rel=RTOL, abs=RTOL * scale**2)


def check_sizes(m, size):
    L = m.edge_lengths()
    assert L.max() <= fm.EDGE_BOUND_FACTOR * size * (1 + 1e-12)
    assert boundary_lengths(m).max() <= size * (1 + 1e-12)
    assert m.mean_edge_length() == pytest.approx(size, rel=0.05)
    assert min_angle_deg(m) >= MIN_ANGLE - 1e-6


# --- Delaunay meshes ----------------------------------------------------------------------------
@pytest.mark.parametrize("w, h, size, origin", [
    (10e-3, 10e-3, 1e-3, (0.0, 0.0)),      # the 10 mm block, 1 mm elements
    (0.1, 0.02, 2.5e-3, (-0.3, 1.7)),      # elongated, off the origin
    (1.0, 1.0, 0.05, (0.0, 0.0)),
])
def test_rectangle_delaunay(w, h, size, origin):
    m = fm.rectangle(w, h, size, origin=origin)
    check_mesh(m, w * h, 2 * (w + h), max(w, h))
    check_sizes(m, size)
    lo = m.nodes.min(axis=0)
    hi = m.nodes.max(axis=0)
    np.testing.assert_allclose(lo, origin, rtol=0, atol=1e-15 * (1 + abs(max(origin, key=abs))))
    np.testing.assert_allclose(hi - lo, (w, h), rtol=RTOL)
    # boundary nodes lie on the sides
    b = np.unique(m.boundary_edges())
    x, y = m.nodes[b, 0] - origin[0], m.nodes[b, 1] - origin[1]
    on_side = np.minimum.reduce([np.abs(x), np.abs(x - w), np.abs(y), np.abs(y - h)])
    assert on_side.max() <= 1e-14 * (1 + max(map(abs, origin)))


@pytest.mark.parametrize("orient", [1, -1])
def test_l_shape(orient):
    a = 0.01
    pts = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float) * a
    m = fm.polygon(pts[::orient], 1e-3)
    check_mesh(m, 3 * a * a, 8 * a, 2 * a)
    check_sizes(m, 1e-3)
    # the reentrant corner is a node, and no triangle lies in the cut-out square
    assert np.any(np.all(m.nodes == [a, a], axis=1))
    c = m.nodes[m.triangles].mean(axis=1)
    assert not np.any((c[:, 0] > a) & (c[:, 1] > a))


def test_equilateral_triangle_60mm():
    L = 60e-3
    pts = [(0, 0), (L, 0), (L / 2, L * math.sqrt(3) / 2)]
    m = fm.polygon(pts, 2.5e-3)
    check_mesh(m, math.sqrt(3) / 4 * L * L, 3 * L, L)
    check_sizes(m, 2.5e-3)


def test_square_with_square_hole():
    outer = [(0, 0), (0.04, 0), (0.04, 0.04), (0, 0.04)]
    hole = [(0.01, 0.015), (0.01, 0.03), (0.025, 0.03), (0.025, 0.015)]  # clockwise: either is fine
    m = fm.polygon(outer, 1e-3, holes=[hole])
    check_mesh(m, 0.04**2 - 0.015**2, 4 * 0.04 + 4 * 0.015, 0.04)
    check_sizes(m, 1e-3)
    c = m.nodes[m.triangles].mean(axis=1)
    assert not np.any((c[:, 0] > 0.01) & (c[:, 0] < 0.025) & (c[:, 1] > 0.015) & (c[:, 1] < 0.03))
    # the hole's boundary runs clockwise (domain on the left), the outer one counter-clockwise
    b = m.boundary_edges()
    on_hole = np.all((m.nodes[b] >= 0.01 - 1e-15).all(axis=2) & (m.nodes[b] <= 0.03 + 1e-15).all(axis=2), axis=1)
    hole_loop = m.nodes[b[on_hole]]
    signed = 0.5 * np.sum(hole_loop[:, 0, 0] * hole_loop[:, 1, 1] - hole_loop[:, 1, 0] * hole_loop[:, 0, 1])
    assert signed == pytest.approx(-0.015**2, rel=RTOL)


def test_concave_hole_whose_centroid_is_outside_it():
    # a U-shaped hole: its vertex centroid (0.5, ~0.43) lies in the notch, i.e. in the domain
    outer = [(-1, -1), (2, -1), (2, 2), (-1, 2)]
    hole = [(0, 0), (1, 0), (1, 1), (0.8, 1), (0.8, 0.2), (0.2, 0.2), (0.2, 1), (0, 1)]
    m = fm.polygon(outer, 0.1, holes=[hole])
    check_mesh(m, 9 - ring_area(hole), ring_perimeter(outer) + ring_perimeter(hole), 3)
    check_sizes(m, 0.1)


def test_two_holes_and_many_triangles():
    outer = [(0, 0), (1, 0), (1, 1), (0, 1)]
    t = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    h1 = np.column_stack([0.3 + 0.15 * np.cos(t), 0.5 + 0.15 * np.sin(t)])
    h2 = [(0.6, 0.2), (0.9, 0.2), (0.9, 0.8), (0.6, 0.8)]
    m = fm.polygon(outer, 0.02, holes=[h1, h2])
    check_mesh(m, 1 - ring_area(h1) - 0.18, 4 + ring_perimeter(h1) + 1.8, 1)
    check_sizes(m, 0.02)


# Integers scaled to lengths: Debian's hypothesis 6.67 fails its data_too_large health check on
# several st.floats draws per example.
@settings(max_examples=25, deadline=None)
@given(wi=st.integers(200, 5000), hi=st.integers(200, 5000), n=st.integers(4, 30),
       xi=st.integers(-10000, 10000), yi=st.integers(-10000, 10000))
def test_rectangle_delaunay_random(wi, hi, n, xi, yi):
    w, h, x0, y0 = wi * 1e-3, hi * 1e-3, xi * 1e-3, yi * 1e-3
    size = min(w, h) / n * 3
    m = fm.rectangle(w, h, size, origin=(x0, y0))
    scale = max(w, h) + abs(x0) + abs(y0)  # round-off relative to the coordinates' magnitude
    assert m.area() == pytest.approx(w * h, rel=0, abs=1e-13 * scale * scale)
    assert boundary_lengths(m).sum() == pytest.approx(2 * (w + h), rel=RTOL)
    assert (m.areas() > 0).all()
    assert m.edge_lengths().max() <= fm.EDGE_BOUND_FACTOR * size * (1 + 1e-12)


def test_mesher_module_directly():
    import _fdem_mesher
    # an acute triangle is already a quality mesh: one face; the closing point is dropped
    nodes, tris = _fdem_mesher.triangulate([(0, 0), (1, 0), (0.5, 0.8), (0, 0)], size=10.0)
    assert nodes.dtype == np.float64 and tris.dtype == np.int64
    assert sorted(map(tuple, nodes)) == [(0, 0), (0.5, 0.8), (1, 0)]
    m = fm.Mesh(nodes, tris)
    assert len(m) == 1 and m.area() == pytest.approx(0.4, rel=1e-15)
    with pytest.raises(ValueError, match="size must be a positive finite length, got nan"):
        _fdem_mesher.triangulate([(0, 0), (1, 0), (0, 1)], size=float("nan"))
    with pytest.raises(ValueError, match=r"max_nodes=1000 "):
        _fdem_mesher.triangulate([(0, 0), (1, 0), (1, 1), (0, 1)], size=1e-3, max_nodes=1000)
    with pytest.raises(ValueError, match=r"boundary_size 1e-300 is too small"):  # refused before allocating
        _fdem_mesher.triangulate([(0, 0), (1, 0), (0, 1)], size=1.0, boundary_size=1e-300)


# --- structured rectangles ----------------------------------------------------------------------
def test_cross_single_cell_is_block_of_four():
    w, h = 10e-3, 10e-3
    m = fm.rectangle(w, h, 10e-3, origin=(1e-3, 2e-3), pattern="cross")
    assert len(m) == 4 and len(m.nodes) == 5
    np.testing.assert_allclose(m.areas(), w * h / 4, rtol=1e-14)
    assert np.any(np.all(m.nodes == [1e-3 + w / 2, 2e-3 + h / 2], axis=1))
    check_mesh(m, w * h, 2 * (w + h), w)
    assert len(m.boundary_edges()) == 4


@pytest.mark.parametrize("w, h, size, nx, ny", [(10e-3, 10e-3, 1e-3, 10, 10), (0.03, 0.01, 0.0035, 9, 3), (1.0, 0.2, 5.0, 1, 1)])
def test_diagonal(w, h, size, nx, ny):
    m = fm.rectangle(w, h, size, pattern="diagonal")
    assert len(m) == 2 * nx * ny
    assert len(m.nodes) == (nx + 1) * (ny + 1)
    np.testing.assert_allclose(m.areas(), w * h / (2 * nx * ny), rtol=1e-12)
    check_mesh(m, w * h, 2 * (w + h), max(w, h))
    assert len(m.boundary_edges()) == 2 * (nx + ny)
    assert m.edge_lengths().max() == pytest.approx(math.hypot(w / nx, h / ny), rel=1e-14)


@pytest.mark.parametrize("w, h, size, nx, ny", [(10e-3, 10e-3, 1e-3, 10, 10), (0.03, 0.01, 0.0035, 9, 3)])
def test_cross(w, h, size, nx, ny):
    m = fm.rectangle(w, h, size, pattern="cross")
    assert len(m) == 4 * nx * ny
    assert len(m.nodes) == (nx + 1) * (ny + 1) + nx * ny
    np.testing.assert_allclose(m.areas(), w * h / (4 * nx * ny), rtol=1e-12)
    check_mesh(m, w * h, 2 * (w + h), max(w, h))


# --- Mesh ---------------------------------------------------------------------------------------
def test_mesh_measures_on_known_triangles():
    # unit square from two triangles plus one unused node
    m = fm.Mesh([(0, 0), (1, 0), (1, 1), (0, 1), (5, 5)], [(0, 1, 2), (0, 2, 3)])
    assert len(m) == 2 and len(m.nodes) == 5  # the unused node is kept, not dropped silently
    np.testing.assert_array_equal(m.areas(), [0.5, 0.5])
    assert m.area() == 1.0
    np.testing.assert_allclose(m.edge_lengths(), [[1, 1, math.sqrt(2)], [math.sqrt(2), 1, 1]], rtol=1e-15)
    assert m.min_edge_length() == 1.0
    assert m.mean_edge_length() == pytest.approx((4 + math.sqrt(2)) / 5, rel=1e-15)
    np.testing.assert_array_equal(m.edges(), [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]])
    b = {tuple(e) for e in m.boundary_edges().tolist()}
    assert b == {(0, 1), (1, 2), (2, 3), (3, 0)}
    assert "5 nodes" in repr(m) and "2 triangles" in repr(m)
    with pytest.raises(ValueError):
        m.nodes[0, 0] = 3.0  # read-only


def test_translated_and_rotated():
    m = fm.rectangle(2.0, 1.0, 0.25, pattern="diagonal")
    t = m.translated(3.0, -1.0)
    np.testing.assert_array_equal(t.nodes, m.nodes + [3.0, -1.0])
    np.testing.assert_array_equal(t.triangles, m.triangles)
    r = m.rotated(math.pi / 2, center=(1.0, 0.0))
    i = int(np.flatnonzero(np.all(m.nodes == [2.0, 0.0], axis=1))[0])
    np.testing.assert_allclose(r.nodes[i], [1.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(r.areas(), m.areas(), rtol=1e-14)
    assert r.area() == pytest.approx(2.0, rel=RTOL)


def test_plot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    lines = fm.rectangle(1.0, 1.0, 0.5, pattern="cross").plot(ax, color="k", lw=0.5)
    assert len(lines) == 2 and lines[0].get_color() == "k"
    plt.close(fig)


# --- read ---------------------------------------------------------------------------------------
def test_read_roundtrip_gmsh22(tmp_path):
    meshio = pytest.importorskip("meshio")
    pts = np.array([[9.0, 9.0, 0.0],  # unused (a geometry point, say)
                    [0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0], [1, 2, 0]], float)
    tris = np.array([[1, 2, 3], [1, 4, 3], [4, 3, 5]])  # the second is clockwise
    cells = [("vertex", np.array([[0]])), ("line", np.array([[1, 2], [2, 3]])), ("triangle", tris)]
    path = tmp_path / "m.msh"
    meshio.write(str(path), meshio.Mesh(pts, cells), file_format="gmsh22", binary=False)
    m = fm.read(path)
    assert len(m.nodes) == 5 and len(m) == 3
    np.testing.assert_array_equal(m.nodes, pts[1:, :2])
    np.testing.assert_allclose(m.areas(), [1.0, 1.0, 1.0], rtol=1e-15)
    assert m.area() == 3.0
    # same triangles as written, the clockwise one reoriented
    expect = [[0, 1, 2], [0, 2, 3], [3, 2, 4]]
    for got, want in zip(m.triangles.tolist(), expect):
        assert got in [want[k:] + want[:k] for k in range(3)]
    assert boundary_lengths(m).sum() == pytest.approx(2 + 1 + 1 + 2 * math.sqrt(2), rel=1e-15)
    assert boundary_shoelace(m) == pytest.approx(3.0, rel=1e-15)


def test_read_mesh_made_by_gmsh(tmp_path):
    gmsh = shutil.which("gmsh")
    if gmsh is None:
        pytest.skip("no gmsh binary")
    geo = tmp_path / "plate.geo"
    geo.write_text(
        "Point(1)={0,0,0,0.004}; Point(2)={0.03,0,0,0.004}; Point(3)={0.03,0.02,0,0.004}; Point(4)={0,0.02,0,0.004};\n"
        "Point(5)={0.01,0.005,0,0.002}; Point(6)={0.02,0.005,0,0.002}; Point(7)={0.02,0.015,0,0.002}; Point(8)={0.01,0.015,0,0.002};\n"
        "Line(1)={1,2}; Line(2)={2,3}; Line(3)={3,4}; Line(4)={4,1};\n"
        "Line(5)={5,6}; Line(6)={6,7}; Line(7)={7,8}; Line(8)={8,5};\n"
        "Curve Loop(1)={1,2,3,4}; Curve Loop(2)={5,6,7,8}; Plane Surface(1)={1,2};\n")
    out = tmp_path / "plate.msh"
    subprocess.run([gmsh, "-2", str(geo), "-o", str(out), "-format", "msh41"], check=True, capture_output=True, timeout=120)
    m = fm.read(out)
    check_mesh(m, 0.03 * 0.02 - 0.01 * 0.01, 2 * (0.03 + 0.02) + 4 * 0.01, 0.03)


def test_read_errors(tmp_path):
    meshio = pytest.importorskip("meshio")
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], float)
    lines = tmp_path / "lines.msh"
    meshio.write(str(lines), meshio.Mesh(pts, [("line", np.array([[0, 1], [1, 2]]))]), file_format="gmsh22", binary=False)
    with pytest.raises(ValueError, match="no linear triangle cells.*line"):
        fm.read(lines)
    bent = tmp_path / "bent.msh"
    pts3 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.5]], float)
    meshio.write(str(bent), meshio.Mesh(pts3, [("triangle", np.array([[0, 1, 2]]))]), file_format="gmsh22", binary=False)
    with pytest.raises(ValueError, match="not in a plane z = const"):
        fm.read(bent)


# --- errors -------------------------------------------------------------------------------------
def test_mesh_rejects_bad_input():
    with pytest.raises(ValueError, match=r"node 1 has a non-finite coordinate \(nan, 0.0\)"):
        fm.Mesh([(0, 0), (float("nan"), 0), (0, 1)], [(0, 1, 2)])
    with pytest.raises(ValueError, match=r"triangle 1 \(nodes \[0, 1, 3\]\) has signed area 0 m\^2, zero"):
        fm.Mesh([(0, 0), (1, 0), (0, 1), (2, 0)], [(0, 1, 2), (0, 1, 3)])
    with pytest.raises(ValueError, match=r"triangle 0 \(nodes \[0, 2, 1\]\) has signed area -0.5 m\^2, negative"):
        fm.Mesh([(0, 0), (1, 0), (0, 1)], [(0, 2, 1)])
    with pytest.raises(ValueError, match=r"triangle 0 has node indices \[0, 1, 3\] out of range for 3 nodes"):
        fm.Mesh([(0, 0), (1, 0), (0, 1)], [(0, 1, 3)])
    with pytest.raises(ValueError, match="integer node indices, got dtype float64"):
        fm.Mesh([(0, 0), (1, 0), (0, 1)], [(0.0, 1.0, 2.0)])
    with pytest.raises(ValueError, match=r"shape \(N, 2\), got \(3, 3\)"):
        fm.Mesh(np.zeros((3, 3)), [(0, 1, 2)])
    with pytest.raises(ValueError, match="at least one triangle"):
        fm.Mesh([(0, 0), (1, 0), (0, 1)], np.zeros((0, 3), int))


def test_generators_reject_bad_input():
    with pytest.raises(ValueError, match=r"size must be a positive finite length \[m\], got -0.001"):
        fm.rectangle(0.01, 0.01, -1e-3)
    with pytest.raises(ValueError, match=r"size must be a positive finite length \[m\], got -1"):
        fm.polygon([(0, 0), (1, 0), (0, 1)], -1)
    with pytest.raises(ValueError, match=r"width must be a positive finite length \[m\], got nan"):
        fm.rectangle(float("nan"), 1.0, 0.1)
    with pytest.raises(ValueError, match=r"height must be a positive finite length \[m\], got 0"):
        fm.rectangle(1.0, 0, 0.1, pattern="diagonal")
    with pytest.raises(ValueError, match=r"unknown pattern 'hexagonal'; valid patterns are 'delaunay', 'diagonal', 'cross'"):
        fm.rectangle(1.0, 1.0, 0.1, pattern="hexagonal")
    with pytest.raises(ValueError, match=r"outer boundary: point 2 has a non-finite coordinate \(nan, 1.0\)"):
        fm.polygon([(0, 0), (1, 0), (float("nan"), 1)], 0.1)
    with pytest.raises(ValueError, match=r"hole 0: point 1 has a non-finite coordinate \(0.5, inf\)"):
        fm.polygon([(0, 0), (1, 0), (1, 1), (0, 1)], 0.1, holes=[[(0.2, 0.2), (0.5, float("inf")), (0.2, 0.5)]])
    with pytest.raises(ValueError, match="needs at least 3 distinct points, got 2"):
        fm.polygon([(0, 0), (1, 0), (0, 0)], 0.1)
    with pytest.raises(ValueError, match="zero area"):
        fm.polygon([(0, 0), (1, 0), (2, 0)], 0.1)


@pytest.mark.parametrize("outer, holes, match", [
    ([(0, 0), (1, 1), (1, 0), (0, 1)], [], r"outer boundary edge 2 \(1.0, 0.0\) - \(0.0, 1.0\) crosses"),
    ([(0, 0), (1, 0), (1, 1), (0.5, 0), (0, 1)], [], r"touches itself: outer boundary edge 0 .* passes through"),
    ([(0, 0), (1, 0), (1, 1), (0, 1)], [[(0, 0), (0.5, 0.2), (0.5, 0.5)]], r"hole 0 point 0 \(0.0, 0.0\) coincides with outer boundary point 0"),
    ([(0, 0), (1, 0), (1, 1), (0, 1)], [[(0.5, 0.5), (1.5, 0.5), (1.5, 0.7)]], r"hole 0 edge .* crosses"),
    ([(0, 0), (1, 0), (1, 1), (0, 1)], [[(2, 2), (3, 2), (3, 3)]], "hole 0 is not inside the outer boundary"),
    ([(0, 0), (1, 0), (1, 1), (0, 1)], [[(0.1, 0.1), (0.9, 0.1), (0.9, 0.9), (0.1, 0.9)], [(0.2, 0.2), (0.3, 0.2), (0.3, 0.3)]],
     "hole 1 lies inside another hole"),
    ([(0.1, 0.1), (0.9, 0.1), (0.9, 0.9), (0.1, 0.9)], [[(0, 0), (1, 0), (1, 1), (0, 1)]], "outer boundary must enclose every hole"),
])
def test_polygon_rejects_bad_topology(outer, holes, match):
    with pytest.raises(ValueError, match=match):
        fm.polygon(outer, 0.1, holes=holes)


# --- graded meshes (size_regions) ---------------------------------------------------------------
def edge_midpoints_and_lengths(m):
    e = m.edges()
    return m.nodes[e].mean(axis=1), np.linalg.norm(m.nodes[e[:, 1]] - m.nodes[e[:, 0]], axis=1)


def check_conforming(m, euler=1):
    """One conforming mesh: no node inside another element's edge (no hanging nodes), every interior
    edge shared by exactly two triangles, and V - E + F = euler (1: simply connected)."""
    e = m.edges()
    a, b = m.nodes[e[:, 0]], m.nodes[e[:, 1]]
    d = b - a
    L2 = (d**2).sum(axis=1)
    for i, p in enumerate(m.nodes):
        t = ((p - a) @ np.eye(2) * d).sum(axis=1) / L2
        inner = (t > 1e-9) & (t < 1 - 1e-9)
        dist = np.abs(d[:, 0] * (p[1] - a[:, 1]) - d[:, 1] * (p[0] - a[:, 0])) / np.sqrt(L2)
        assert not np.any(inner & (dist < 1e-9 * np.sqrt(L2))), f"node {i} hangs on an edge"
    t = m.triangles
    half = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, uses = np.unique(half, axis=0, return_counts=True)
    assert uses.max() == 2
    assert len(m.nodes) - len(e) + len(t) == euler


def graded_edge_checks(m, size, regions, gradation=None):
    """Every triangle's longest edge within EDGE_BOUND_FACTOR x the local size at its centroid, and
    every boundary piece with both ends and its middle in the same size no longer than that size."""
    c = m.nodes[m.triangles].mean(axis=1)
    h = fm.local_size(c, size, regions, gradation)
    assert (m.edge_lengths().max(axis=1) <= fm.EDGE_BOUND_FACTOR * h * (1 + 1e-12)).all()
    b = m.boundary_edges()
    p, q = m.nodes[b[:, 0]], m.nodes[b[:, 1]]
    hp, hq, hm = (fm.local_size(x, size, regions, gradation) for x in (p, q, 0.5 * (p + q)))
    lengths = np.linalg.norm(q - p, axis=1)
    one = (hp == hq) & (hq == hm)
    assert one.sum() > 0.8 * len(b)
    assert (lengths[one] <= hm[one] * (1 + 1e-12)).all()
    assert (lengths <= np.maximum(hp, hq) * (1 + 1e-12)).all()  # a piece across a border: the larger size


TABLE_1 = [(2, 3, 5), (2, 5, 3), (3, 2, 5), (3, 5, 2), (5, 2, 3), (5, 3, 2)]  # [S] Table 1, mm


@pytest.mark.parametrize("sizes_mm", TABLE_1)
def test_graded_rectangle_three_segments(sizes_mm):
    """[S] section 3.3: a 90 x 10 mm block in three 30 mm segments of different sizes."""
    W, H, seg = 0.09, 0.01, 0.03
    sizes = [s * 1e-3 for s in sizes_mm]
    regions = [((seg * i, 0.0, seg * (i + 1), H), s) for i, s in enumerate(sizes)]
    m = fm.rectangle(W, H, max(sizes), size_regions=regions)
    check_mesh(m, W * H, 2 * (W + H), W)
    check_conforming(m)
    graded_edge_checks(m, max(sizes), regions)
    assert min_angle_deg(m) >= MIN_ANGLE - 1e-6
    mid, L = edge_midpoints_and_lengths(m)
    for (box, s) in regions:
        # away from the borders by the largest size, the mean edge length is the segment's size
        core = (mid[:, 0] > box[0] + 5e-3) & (mid[:, 0] < box[2] - 5e-3)
        assert L[core].mean() == pytest.approx(s, rel=0.1), (s, L[core].mean())  # measured 0.997-1.069
    # the transition is graded: triangles that share an edge differ in size by less than the size ratio
    t = m.triangles
    half = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    face = np.tile(np.arange(len(t)), 3)
    order = np.lexsort((half[:, 1], half[:, 0]))
    k, f = half[order], face[order]
    same = (k[1:] == k[:-1]).all(axis=1)
    r = np.sqrt(m.areas())
    ratio = np.maximum(r[f[:-1][same]], r[f[1:][same]]) / np.minimum(r[f[:-1][same]], r[f[1:][same]])
    assert ratio.max() < 2.5  # measured 1.61-2.28
    # the paper's model has 279 elements, 275 of them in this block; the meshers differ
    assert 250 < len(m) < 320


def test_graded_polygon_with_hole_and_overlapping_regions():
    outer = [(0, 0), (0.04, 0), (0.04, 0.02), (0, 0.02)]
    hole = [(0.025, 0.005), (0.035, 0.005), (0.035, 0.015), (0.025, 0.015)]
    regions = [((0.0, 0.0, 0.02, 0.02), 1e-3), ((0.015, 0.0, 0.03, 0.01), 5e-4)]  # overlap: 0.5 mm wins
    m = fm.polygon(outer, 2e-3, holes=[hole], size_regions=regions)
    check_mesh(m, 0.04 * 0.02 - 0.01**2, 2 * (0.04 + 0.02) + 0.04, 0.04)
    check_conforming(m, euler=0)
    graded_edge_checks(m, 2e-3, regions)
    np.testing.assert_array_equal(fm.local_size([(0.01, 0.01), (0.017, 0.005), (0.035, 0.018), (0.02, 0.01)], 2e-3, regions),
                                  [1e-3, 5e-4, 2e-3, 5e-4])  # closed boxes: (0.02, 0.01) lies in both
    mid, L = edge_midpoints_and_lengths(m)
    for lo, hi, s in ((0.001, 0.012, 1e-3), (0.036, 0.04, 2e-3)):
        band = (mid[:, 0] > lo) & (mid[:, 0] < hi) & (mid[:, 1] > 0.012)
        assert L[band].mean() == pytest.approx(s, rel=0.1)
    band = (mid[:, 0] > 0.0165) & (mid[:, 0] < 0.0235) & (mid[:, 1] < 0.0085)
    assert L[band].mean() == pytest.approx(5e-4, rel=0.1)


def test_graded_gradation_spreads_the_small_size():
    W, H = 0.06, 0.01
    regions = [((0.0, 0.0, 0.02, H), 1e-3)]
    plain = fm.rectangle(W, H, 4e-3, size_regions=regions)
    graded = fm.rectangle(W, H, 4e-3, size_regions=regions, gradation=0.3)
    for m, g in ((plain, None), (graded, 0.3)):
        check_mesh(m, W * H, 2 * (W + H), W)
        check_conforming(m)
        graded_edge_checks(m, 4e-3, regions, g)
    np.testing.assert_allclose(fm.local_size([(0.01, 0.005), (0.025, 0.005), (0.05, 0.005)], 4e-3, regions, 0.3),
                               [1e-3, 2.5e-3, 4e-3], rtol=1e-12)
    assert len(graded) > len(plain)
    for m, lo in ((plain, 3.4e-3), (graded, 2.0e-3)):
        mid, L = edge_midpoints_and_lengths(m)
        near = (mid[:, 0] > 0.022) & (mid[:, 0] < 0.03)  # the coarse side of the border
        assert L[near].mean() == pytest.approx(lo, rel=0.25)


def test_graded_size_regions_outside_and_everywhere():
    # a box outside the domain changes nothing but the code path; a box covering it sets its size
    m0 = fm.rectangle(0.01, 0.01, 1e-3)
    m1 = fm.rectangle(0.01, 0.01, 1e-3, size_regions=[((1.0, 1.0, 2.0, 2.0), 1e-4)])
    assert len(m1) == len(m0) and m1.mean_edge_length() == pytest.approx(m0.mean_edge_length(), rel=1e-6)
    m2 = fm.rectangle(0.01, 0.01, 5e-3, size_regions=[((-1.0, -1.0, 1.0, 1.0), 1e-3)])
    check_mesh(m2, 1e-4, 0.04, 0.01)
    check_sizes(m2, 1e-3)


def test_graded_rejects_bad_input():
    rect = dict(width=0.01, height=0.01, size=1e-3)
    with pytest.raises(ValueError, match=r"size_regions\[0\]: the box needs xmin < xmax"):
        fm.rectangle(**rect, size_regions=[((0.0, 0.0, 0.0, 1.0), 1e-3)])
    with pytest.raises(ValueError, match=r"size_regions\[1\] size must be a positive finite length \[m\], got 0"):
        fm.rectangle(**rect, size_regions=[((0, 0, 1, 1), 1e-3), ((0, 0, 1, 1), 0)])
    with pytest.raises(ValueError, match=r"size_regions\[0\]: the box must be four finite numbers"):
        fm.polygon([(0, 0), (1, 0), (0, 1)], 0.1, size_regions=[((0, 0, 1, float("nan")), 0.1)])
    with pytest.raises(ValueError, match=r"size_regions\[0\] must be \(\(xmin, ymin, xmax, ymax\), size\)"):
        fm.polygon([(0, 0), (1, 0), (0, 1)], 0.1, size_regions=[(0, 0, 1, 1)])
    with pytest.raises(ValueError, match="gradation must be None or a positive finite number, got 0"):
        fm.rectangle(**rect, size_regions=[((0, 0, 1, 1), 1e-3)], gradation=0)
    with pytest.raises(ValueError, match="size_regions and gradation need pattern='delaunay', not 'diagonal'"):
        fm.rectangle(**rect, pattern="diagonal", size_regions=[((0, 0, 1, 1), 1e-3)])
    import _fdem_mesher  # the compiled module checks on its own
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(ValueError, match=r"size_regions\[0\]: the box needs xmin < xmax and ymin < ymax"):
        _fdem_mesher.triangulate(square, size=0.5, size_regions=[((0, 1, 1, 0), 0.1)])
    with pytest.raises(ValueError, match=r"size_regions\[0\]: the size must be a positive finite length, got -0.1"):
        _fdem_mesher.triangulate(square, size=0.5, size_regions=[((0, 0, 1, 1), -0.1)])
    with pytest.raises(ValueError, match=r"size_regions\[0\]: expected \(\(xmin, ymin, xmax, ymax\), size\)"):
        _fdem_mesher.triangulate(square, size=0.5, size_regions=[("ab", 0.1, 3)])
    with pytest.raises(ValueError, match="gradation must be a positive"):
        _fdem_mesher.triangulate(square, size=0.5, size_regions=[((0, 0, 1, 1), 0.1)], gradation=-1.0)
    with pytest.raises(ValueError, match=r"max_nodes=1000"):  # the graded boundary split is counted first
        _fdem_mesher.triangulate(square, size=0.5, boundary_size=0.5, size_regions=[((0, 0, 1, 1), 1e-4)], max_nodes=1000)


def test_check_conforming_detects_a_hanging_node():
    m = fm.Mesh([(0, 0), (2, 0), (1, 1), (1, 0), (1, -1)], [(0, 1, 2), (0, 4, 3), (3, 4, 1)])
    with pytest.raises(AssertionError, match="node 3 hangs on an edge"):
        check_conforming(m)


# --- the size field, evaluated by the compiled mesher ---------------------------------------------
def test_local_size_values():
    regions = [((0.0, 0.0, 1.0, 1.0), 0.1), ((0.5, 0.0, 2.0, 0.5), 0.05)]
    pts = [(0.2, 0.8), (1.0, 1.0), (0.75, 0.25), (3.0, 3.0), (1.5, 0.9), (2.5, 0.25)]
    np.testing.assert_array_equal(fm.local_size(pts, 1.0, regions), [0.1, 0.1, 0.05, 1.0, 1.0, 1.0])
    # gradation 0.5: 0.05 + 0.5 * 0.4 from the second box at (1.5, 0.9); 0.05 + 0.5 * 0.5 at (2.5, 0.25)
    np.testing.assert_allclose(fm.local_size(pts, 1.0, regions, 0.5), [0.1, 0.1, 0.05, 1.0, 0.25, 0.3], rtol=1e-15)
    assert fm.local_size((0.2, 0.8), 1.0, regions).shape == (1,)
    np.testing.assert_array_equal(fm.local_size(pts, 0.3), [0.3] * 6)


def test_local_size_of_the_compiled_module_checks_its_arguments():
    import _fdem_mesher
    with pytest.raises(ValueError, match=r"size must be a positive finite length, got -1.0"):
        _fdem_mesher.local_size([(0, 0)], -1.0)
    with pytest.raises(ValueError, match=r"gradation must be a positive length ratio \(inf: none\), got 0.0"):
        _fdem_mesher.local_size([(0, 0)], 1.0, [], 0.0)
    with pytest.raises(ValueError, match=r"size_regions\[1\]: the box needs xmin < xmax and ymin < ymax, got \(0.0, 0.0, 1.0, 0.0\)"):
        _fdem_mesher.local_size([(0, 0)], 1.0, [((0, 0, 1, 1), 0.1), ((0, 0, 1, 0), 0.1)])
    with pytest.raises(ValueError, match=r"points: expected shape \(K, 2\), got \(3,\)"):
        _fdem_mesher.local_size([0, 0, 1], 1.0)


# --- conformity ---------------------------------------------------------------------------------
def test_check_conforming_passes_the_generators():
    meshes = [fm.rectangle(0.01, 0.01, 1e-3, pattern=p) for p in fm.PATTERNS]
    meshes.append(fm.polygon([(0, 0), (0.04, 0), (0.04, 0.04), (0, 0.04)], 1e-3,
                             holes=[[(0.01, 0.01), (0.02, 0.01), (0.02, 0.02)], [(0.025, 0.025), (0.03, 0.025), (0.03, 0.03)]]))
    meshes.append(fm.rectangle(0.09, 0.01, 5e-3, size_regions=[((0, 0, 0.03, 0.01), 2e-3)], gradation=0.5))
    meshes.append(fm.Mesh([(0, 0), (1, 0), (0, 1), (2, 0), (3, 0), (2, 1), (9, 9)], [(0, 1, 2), (3, 4, 5)]))  # two regions, an unused node
    meshes.append(fm.Mesh([(0, 0), (1, 0), (0, 1), (-1, 0), (0, -1)], [(0, 1, 2), (0, 3, 4)]))  # two regions sharing a vertex
    for m in meshes:
        m.check_conforming()


def test_check_conforming_passes_a_read_mesh(tmp_path):
    meshio = pytest.importorskip("meshio")
    m = fm.rectangle(0.02, 0.01, 2e-3)
    path = tmp_path / "rect.msh"
    meshio.write(str(path), meshio.Mesh(np.column_stack([m.nodes, np.zeros(len(m.nodes))]), [("triangle", m.triangles)]),
                 file_format="gmsh22", binary=False)
    fm.read(path).check_conforming()


SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]


@pytest.mark.parametrize("nodes, tris, match", [
    # the square as two triangles that do not share their diagonal's nodes
    (SQUARE + [(0, 0), (1, 1)], [(0, 1, 2), (4, 5, 3)],
     r"nodes 0 and 4 coincide at \(0.0, 0.0\) and \(0.0, 0.0\) \(within the tolerance 1.41e-09 m; 2 such pairs in all\)"),
    # nodes 1e-12 apart, within the tolerance 1e-9 x diagonal
    (SQUARE + [(1 + 1e-12, 1)], [(0, 1, 2), (0, 4, 3)], r"nodes 2 and 4 coincide at \(1.0, 1.0\) and \(1.000000000001, 1.0\)"),
    # a T-junction: node 3 halfway along the edge 0-1 of triangle 0
    ([(0, 0), (2, 0), (1, 1), (1, 0), (1, -1)], [(0, 1, 2), (0, 4, 3), (3, 4, 1)],
     r"node 3 at \(1.0, 0.0\) lies inside edge 0-1 \(\(0.0, 0.0\) - \(2.0, 0.0\)\) of triangle 0 without being its vertex"),
    ([(0, 0), (1, 0), (0, 1), (0, -1), (0.5, -0.5)], [(0, 1, 2), (1, 0, 3), (1, 0, 4)],
     r"edge 0-1 is shared by 3 triangles \[0, 1, 2\]"),
    ([(0, 0), (1, 0), (0, 1), (0.5, 0.5)], [(0, 1, 2), (0, 1, 3)], r"triangles \[0, 1\] all have the edge 0 -> 1 in the same direction"),
])
def test_check_conforming_rejects(nodes, tris, match):
    m = fm.Mesh(nodes, tris)  # the constructor accepts it: the parts of a merge may look like this
    with pytest.raises(ValueError, match=match):
        m.check_conforming()


def test_check_conforming_tolerance():
    m = fm.Mesh([(0, 0), (1, 0), (0, 1), (1 + 1e-6, 0), (2, 0), (2, 1)], [(0, 1, 2), (3, 4, 5)])
    m.check_conforming()  # 1e-6 apart: two nodes at the default tolerance 2.2e-9
    with pytest.raises(ValueError, match="nodes 1 and 3 coincide"):
        m.check_conforming(tolerance=2e-6)
    with pytest.raises(ValueError, match=r"tolerance must be a positive finite length \[m\], got -1"):
        m.check_conforming(tolerance=-1)


def test_check_conforming_finds_every_coincident_pair_across_cell_borders():
    # pairs at every offset up to the tolerance, in all directions, on a lattice of cells
    rng = np.random.default_rng(1)
    base = rng.uniform(0, 1, size=(2000, 2))
    angle = rng.uniform(0, 2 * np.pi, 2000)
    r = rng.uniform(0, 1, 2000) * 1e-6
    twin = base + r[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
    from fdem import _conformity
    pairs = _conformity.coincident_pairs(np.concatenate([base, twin]), 1e-6)
    np.testing.assert_array_equal(pairs, np.column_stack([np.arange(2000), np.arange(2000) + 2000]))


# --- assembly: split_segment and merge -----------------------------------------------------------
def test_split_segment():
    p = fm.split_segment((0.0, 1.0), (0.3, 1.4), 0.1)  # length 0.5: 5 pieces of 0.1
    assert p.shape == (6, 2)
    np.testing.assert_array_equal(p[[0, -1]], [(0.0, 1.0), (0.3, 1.4)])
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1), 0.1, rtol=1e-14)
    assert len(fm.split_segment((0, 0), (1, 0), 0.3)) == 5  # 4 pieces of 0.25
    assert len(fm.split_segment((0, 0), (1, 0), 2.0)) == 2
    # the nodes polygon puts on the edge, bit for bit
    m = fm.polygon([(0, 0), (0.01, 0), (0, 0.007)], 1e-3)
    on_edge = {tuple(x) for x in m.nodes if x[1] == 0}
    assert on_edge == {tuple(x) for x in fm.split_segment((0, 0), (0.01, 0), 1e-3)}
    with pytest.raises(ValueError, match=r"split_segment: p and q coincide at \(1.0, 2.0\)"):
        fm.split_segment((1, 2), (1, 2), 0.1)
    with pytest.raises(ValueError, match=r"h must be a positive finite length \[m\], got 0"):
        fm.split_segment((0, 0), (1, 0), 0)
    with pytest.raises(ValueError, match="two finite points"):
        fm.split_segment((0, float("nan")), (1, 0), 0.1)


@pytest.mark.parametrize("pattern", ["diagonal", "delaunay"])
def test_merge_two_rectangles_sharing_an_edge(pattern):
    a = fm.rectangle(0.01, 0.01, 1e-3, pattern=pattern)
    b = fm.rectangle(0.02, 0.01, 1e-3, pattern=pattern, origin=(0.01, 0))
    m = fm.merge(a, b)
    shared = np.count_nonzero(np.abs(a.nodes[:, 0] - 0.01) < 1e-15)
    assert shared == 11
    assert len(m.nodes) == len(a.nodes) + len(b.nodes) - shared
    assert len(m) == len(a) + len(b)
    assert m.area() == pytest.approx(a.area() + b.area(), rel=1e-15)
    check_mesh(m, 3e-4, 0.08, 0.03)  # the union's boundary only: the shared edge is interior
    check_conforming(m)
    assert len(m.boundary_edges()) == len(a.boundary_edges()) + len(b.boundary_edges()) - 2 * 10
    np.testing.assert_array_equal(m.nodes[:len(a.nodes)], a.nodes)  # the first part keeps its nodes
    np.testing.assert_array_equal(m.triangles[:len(a)], a.triangles)


def test_merge_of_one_mesh_and_errors():
    a = fm.rectangle(0.01, 0.01, 1e-3, pattern="cross")
    m = fm.merge(a)
    np.testing.assert_array_equal(m.nodes, a.nodes)
    np.testing.assert_array_equal(m.triangles, a.triangles)
    with pytest.raises(ValueError, match="at least one mesh"):
        fm.merge()
    with pytest.raises(ValueError, match=r"tolerance must be a positive finite length \[m\], got 0"):
        fm.merge(a, tolerance=0)
    with pytest.raises(ValueError, match=r"edge 0-121 is shared by 4 triangles \[0, 300, 400, 700\]"):
        fm.merge(a, a)  # a part twice: every triangle lies on itself
    with pytest.raises(ValueError, match=r"triangle .* has signed area 0 m\^2"):
        fm.merge(a, tolerance=1e-3)  # joins the nodes of a triangle


def band_and_core(height, size, band, core_split):
    """The incline of [S] 3.2: the right triangle (0, 0), (lx, 0), (0, height) with a band of depth
    ``band`` under its hypotenuse meshed at ``size`` and the rest at 4 size, both parts splitting
    their interface into pieces of at most ``size`` (``core_split`` for the core's side)."""
    psi = math.radians(30)
    lx = height / math.tan(psi)
    a, b, c = np.array([0.0, 0.0]), np.array([lx, 0.0]), np.array([0.0, height])
    bp = np.array([lx - band / math.sin(psi), 0.0])
    cp = np.array([0.0, height - band / math.cos(psi)])
    ring = lambda *corners_h: np.vstack([fm.split_segment(p, q, h)[:-1] for p, q, h in corners_h])  # noqa: E731
    fine = fm.polygon(ring((bp, b, size), (b, c, size), (c, cp, size), (cp, bp, size)), size)
    rest = fm.polygon(ring((a, bp, 4 * size), (bp, cp, core_split), (cp, a, 4 * size)), 4 * size)
    return fine, rest, (lx, height, bp, cp)


def test_merge_fine_band_and_coarse_core():
    fine, rest, (lx, H, bp, cp) = band_and_core(0.05, 1e-3, 3e-3, 1e-3)
    m = fm.merge(fine, rest)
    interface = len(fm.split_segment(cp, bp, 1e-3))
    assert len(m.nodes) == len(fine.nodes) + len(rest.nodes) - interface
    check_mesh(m, 0.5 * lx * H, lx + H + math.hypot(lx, H), lx)
    check_conforming(m)
    # both sizes survive, and the interface is interior
    L = m.edge_lengths()
    assert L[:len(fine)].max() <= fm.EDGE_BOUND_FACTOR * 1e-3 * (1 + 1e-9) and L[len(fine):].mean() > 2e-3
    e = m.boundary_edges()
    mid = 0.5 * (m.nodes[e[:, 0]] + m.nodes[e[:, 1]])
    u = (bp - cp) / np.linalg.norm(bp - cp)
    assert np.abs((mid - cp) @ np.array([-u[1], u[0]])).min() > 1e-4


def test_merge_rejects_a_seam():
    fine, rest, _ = band_and_core(0.05, 1e-3, 3e-3, 2e-3)  # the core splits the interface coarser
    with pytest.raises(ValueError, match=r"node \d+ at \(.+\) lies inside edge \d+-\d+ \(.+\) of triangle \d+ without being its vertex"):
        fm.merge(fine, rest)
    # overlapping parts, caught where a boundary node of one lies on a boundary edge of the other
    a = fm.rectangle(0.01, 0.01, 1e-3, pattern="diagonal")
    with pytest.raises(ValueError, match="lies inside edge"):
        fm.merge(a, a.translated(0.005, 0.0005))
