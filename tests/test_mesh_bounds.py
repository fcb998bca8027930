# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.mesh.polygon with min_angle / min_edge (issue 20, item 3): the bounds measured on the
meshes made, the geometry's deviation against the input (area change, Hausdorff distance) within
what the clean-up states, bad bounds refused, and the 4.1 / 4.2 scenes' time steps near the
paper's dt."""
import math

import numpy as np
import pytest
import shapely.geometry as sg
from hypothesis import example, given, settings
from hypothesis import strategies as st

from fdem import mesh as fm
from fdem._mesh_bounds import BLUNT_CUT
from fdem.cases import rock_mass, vaiont

L_SHAPE = [(0, 0), (30, 0), (30, 12), (12, 12), (12, 25), (0, 25)]
HOLE = [(4, 4), (8, 4), (8, 8), (4, 8)]


def measured(m):
    """Smallest angle [deg] and edge [m] of a mesh, from its nodes (independent of the report)."""
    p = m.nodes[m.triangles]
    worst = math.inf
    for k in range(3):
        u, v = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        cos = (u * v).sum(axis=1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        worst = min(worst, float(np.degrees(np.arccos(np.clip(cos, -1, 1))).min()))
    return worst, m.min_edge_length()


def boundary_shape(m):
    b = m.boundary_edges()
    return sg.MultiLineString([m.nodes[[i, j]] for i, j in b])


def hausdorff(rings, m, step):
    """Hausdorff distance between the rings' boundary and the mesh's: points every ``step`` along each
    against the other as shapely lines (exact to ``step / 2``)."""
    def dense(segs):
        return [a + (b - a) * t for a, b in segs for t in np.linspace(0, 1, max(1, math.ceil(np.linalg.norm(b - a) / step)) + 1)]
    segs = [(np.asarray(r[i], float), np.asarray(r[(i + 1) % len(r)], float)) for r in rings for i in range(len(r))]
    mesh_segs = [(m.nodes[i], m.nodes[j]) for i, j in m.boundary_edges()]
    lines, mesh_lines = sg.MultiLineString([list(s) for s in segs]), sg.MultiLineString([list(s) for s in mesh_segs])
    return max(max(mesh_lines.distance(sg.Point(p)) for p in dense(segs)),
               max(lines.distance(sg.Point(p)) for p in dense(mesh_segs)))


@pytest.mark.parametrize("points, holes, size", [(L_SHAPE, [HOLE], 1.0), (L_SHAPE, [], 2.5),
                                                 ([(0, 0), (40, 0), (40, 20), (0, 20)], [], 1.3)])
@pytest.mark.parametrize("min_angle, min_edge", [(25.0, 0.6), (28.0, 0.68)])
def test_bounds_hold_and_the_geometry_is_kept(points, holes, size, min_angle, min_edge):
    m = fm.polygon(points, size, holes, min_angle=min_angle, min_edge=min_edge)
    m.check_conforming()
    angle, edge = measured(m)
    assert angle >= min_angle and edge >= min_edge * size
    q = m.quality
    assert q["min_angle"] == pytest.approx(angle, abs=1e-9) and q["min_edge"] == pytest.approx(edge, rel=1e-12)
    # nothing to clean (edges >= size, corners of 90 and 270 deg): the domain is the input's, exactly
    assert q["snapped"] == q["blunted"] == 0 and q["deviation_bound"] == 0
    area = sg.Polygon(points, holes).area
    assert abs(m.area() - area) < 1e-12 * area and abs(q["area_change"]) < 1e-12
    assert hausdorff([points] + holes, m, size / 8) < 1e-9 * size and q["hausdorff"] < 1e-9 * size
    # the mean edge stays the target size (the calibration of fdem.mesh)
    assert 0.95 < m.mean_edge_length() / size < 1.08


def test_near_coincident_vertices_are_snapped_within_the_stated_deviation():
    # a vertex 2 mm from a corner of a 20 m square meshed at 1 m: the 2 mm edge would be the mesh's shortest
    points = [(0, 0), (20, 0), (20, 20), (0.002, 20), (0, 20)]
    plain = fm.polygon(points, 1.0)
    assert plain.min_edge_length() < 0.01
    m = fm.polygon(points, 1.0, min_angle=25, min_edge=0.6)
    q = m.quality
    assert q["snapped"] == 1 and q["blunted"] == 0
    angle, edge = measured(m)
    assert angle >= 25 and edge >= 0.6
    h = hausdorff([points], m, 1 / 8)
    assert h <= q["deviation_bound"] + 1 / 16 and q["hausdorff"] == pytest.approx(h, abs=1 / 16)
    assert q["deviation_bound"] <= 0.002  # the removed vertex lies on the new boundary's line here
    assert abs(m.area() - 400) < 1e-9  # collinear: no area lost


def test_a_sharp_corner_is_cut_off_by_the_stated_amount():
    alpha, size, f = math.radians(20.0), 1.0, 0.6
    length = 30.0
    points = [(0, 0), (length, 0), (length * math.cos(alpha), length * math.sin(alpha))]
    m = fm.polygon(points, size, min_angle=25, min_edge=f)
    q = m.quality
    assert q["blunted"] == 1 and q["blunt_angle"] == pytest.approx(max(25.0, math.degrees(2 * math.asin(f / 2))))
    cut = max(BLUNT_CUT, 1.05 * f) * size  # one element across the cut tip
    tip_area = cut ** 2 / (4 * math.tan(alpha / 2))  # the isosceles tip of base `cut`
    assert m.area() == pytest.approx(0.5 * length ** 2 * math.sin(alpha) - tip_area, rel=1e-12)
    depth = cut / (2 * math.tan(alpha / 2))  # the apex's distance to the cut
    assert q["deviation_bound"] == pytest.approx(depth, rel=1e-12)
    assert hausdorff([points], m, size / 8) == pytest.approx(depth, abs=size / 16)
    angle, edge = measured(m)
    assert angle >= 25 and edge >= f * size


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.integers(5, 9), st.floats(0.5, 2.0), st.sampled_from([(20.0, 0.5), (25.0, 0.6), (25.0, 0.66)]))
@example(35, 5, 2.0, (25.0, 0.66))  # a vertex snapped beside a corner then blunted: the two moves add up
def test_bounds_are_met_or_refused_never_missed(seed, corners, size, bounds):
    """A random star-shaped polygon of radius ~10 m: the mesh meets both bounds or polygon raises ValueError."""
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0, 2 * math.pi, corners))
    r = 10 * rng.uniform(0.5, 1.0, corners)
    points = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    if not sg.Polygon(points).is_valid or sg.Polygon(points).area < 1:
        return
    try:
        m = fm.polygon(points, size, min_angle=bounds[0], min_edge=bounds[1])
    except ValueError as e:
        assert "cannot be met" in str(e) or "too short" in str(e) or "not a valid polygon" in str(e) or "nothing to snap" in str(e)
        return
    angle, edge = measured(m)
    assert angle >= bounds[0] and edge >= bounds[1] * size
    assert hausdorff([points], m, size / 8) <= m.quality["deviation_bound"] + size / 16


@pytest.mark.parametrize("option, value, text", [
    ("min_edge", -0.5, "min_edge = -0.5"), ("min_edge", 0.0, "min_edge = 0.0"), ("min_edge", 1.0, "min_edge = 1.0"),
    ("min_edge", math.nan, "min_edge must be a finite number, got nan"), ("min_edge", True, "min_edge must be a finite"),
    ("min_angle", -10.0, "min_angle = -10.0"), ("min_angle", 60.0, "min_angle = 60.0"), ("min_angle", "30", "min_angle must be"),
])
def test_bad_bounds_are_refused_by_name(option, value, text):
    with pytest.raises(ValueError, match=text.replace("(", r"\(")):
        fm.polygon(L_SHAPE, 1.0, **{option: value})


@pytest.mark.parametrize("options, text", [({"min_angle": 45.0}, "min_angle = 45 deg cannot be met"),
                                           ({"min_edge": 0.95}, "min_edge = 0.95 cannot be met")])
def test_a_bound_the_mesher_cannot_reach_is_refused_with_what_it_reached(options, text):
    with pytest.raises(ValueError, match=text + r": the best mesh found has"):
        fm.polygon(L_SHAPE, 1.0, **options)


def test_a_sharp_corner_too_short_to_blunt_is_refused_naming_it():
    # 10 deg corner, sides 3 m, at 1 m: the cut (0.63 m) needs 3.6 m of each side
    points = [(0, 0), (3, 0), (4, 2), (3 * math.cos(math.radians(10)), 3 * math.sin(math.radians(10)))]
    with pytest.raises(ValueError, match=r"the corner at \(0\.0, 0\.0\) of 10 deg is sharper than"):
        fm.polygon(points, 1.0, min_edge=0.6)


def test_bounds_refuse_graded_options():
    with pytest.raises(ValueError, match="min_angle and min_edge take a uniform size"):
        fm.polygon(L_SHAPE, 1.0, min_edge=0.6, size_regions=[((0, 0, 5, 5), 0.5)])


def test_vaiont_slide_meets_the_bounds_near_the_paper_count_and_dt():
    slide = fm.polygon(vaiont.slide_polygon(), vaiont.SIZE, **vaiont.MESH_BOUNDS)
    angle, edge = measured(slide)
    assert angle >= vaiont.MESH_BOUNDS["min_angle"] and edge >= vaiont.MESH_BOUNDS["min_edge"] * vaiont.SIZE
    assert abs(len(slide.triangles) / vaiont.PAPER_TRIANGLES - 1) < 0.05  # 8750 in the paper
    # Eq. 6 on the shortest edge, within 1.5 x of the paper's 2e-4 s (3.2e-5 s without the bounds)
    fem = edge / 10 * math.sqrt(vaiont.RHO / vaiont.E)
    assert vaiont.DT / 1.5 < fem < vaiont.DT
    # the contact bound of fdem.time_steps, 2 sqrt(m_node / (k_1 + k_2)), k_e = P_n L_e^2 / A of the two
    # stiffest edges (one-triangle bodies: a node is pressed on both its edges by moving rocks): below
    # the paper's dt, which measured drifts the ledger by 10 % in 0.12 s, and below the measured stable
    # 1.75e-4 s, within 1.5 x of it (doc/notes/stability.md); fdem.capped_dt caps 2e-4 s
    a, longest = slide.areas(), slide.edge_lengths().max(axis=1)
    k = np.sort(vaiont.PN * slide.edge_lengths() ** 2 / a[:, None], axis=1)
    contact = float(np.min(2 * np.sqrt(vaiont.RHO * a / 3 / (k[:, 2] + k[:, 1]))))
    assert 1.75e-4 / 1.5 < contact < 1.75e-4 < vaiont.DT
    assert slide.quality["min_height_ratio"] == pytest.approx(float((2 * a / longest).min()) / vaiont.SIZE, rel=1e-12)
    q = slide.quality  # the 18.5 deg upper tip cut off: a few m^2 of 6.8e4, within its stated depth
    assert q["blunted"] >= 1 and -1e-3 < q["area_change"] < 0
    assert hausdorff([vaiont.slide_polygon()], slide, vaiont.SIZE / 8) <= q["deviation_bound"] + vaiont.SIZE / 16


def test_rock_mass_bounded_network_tiles_the_domain():
    net = rock_mass.network(bounds=True)
    union = sg.Polygon(net.polygons[0])
    for p in net.polygons[1:]:
        union = union.union(sg.Polygon(p))
    area = rock_mass.WIDTH * rock_mass.HEIGHT
    assert abs(sum(net.stats["areas"]) - area) < 1e-9 and abs(union.area - area) < 1e-9  # no overlap, no gap


def test_rock_mass_runs_at_the_paper_dt_with_the_bounds(scene):
    s = rock_mass.build(mu=0.3, bounds=True)
    q = s.info["mesh_quality"]
    assert q["min_angle"] >= rock_mass.MESH_BOUNDS["min_angle"]
    assert q["min_edge"] >= rock_mass.MESH_BOUNDS["min_edge"] * rock_mass.SIZE
    assert abs(q["area_change"]) < 1e-12 and q["hausdorff"] < 1e-9  # the network is cut to the bounds, not the blocks
    assert abs(s.info["triangles"] / rock_mass.PAPER_TRIANGLES - 1) < 0.15  # 5833 in the paper
    assert not s.capped and s.dt == rock_mass.DT  # without the bounds: capped to 1.29e-6 s
    ts = s.info["time_steps"]
    assert ts["recommended"] > rock_mass.DT / 1.5 and ts["critical_elements"] > rock_mass.DT
