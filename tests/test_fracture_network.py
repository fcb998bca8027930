# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.fracture_network: the Poisson line network, its blocks, their meshes, against exact expectations."""
import itertools
import math

import numpy as np
import pytest
import shapely.geometry as sg

from fdem import fracture_network as fr
from fdem import mesh as fm

# The paper's 4.1 rock mass (10 m x 20 m) at N ~ 100 blocks (notes/applications.md).
DOMAIN = [(0.0, 0.0), (10.0, 0.0), (10.0, 20.0), (0.0, 20.0)]
AREA, PERIMETER = 200.0, 60.0
P21 = 1.25
REALISATIONS = 200


def sample_mean_within(values, expected, sigmas=3.0):
    """The mean of ``values`` lies within ``sigmas`` standard errors (sample std) of ``expected``."""
    v = np.asarray(values, float)
    err = v.std(ddof=1) / math.sqrt(len(v))
    assert abs(v.mean() - expected) <= sigmas * err, (v.mean(), expected, err)


def crossings_inside(lines, centre):
    """Pairs of lines crossing inside the domain, computed from the lines alone."""
    n = np.column_stack([np.cos(lines[:, 0]), np.sin(lines[:, 0])])
    d = lines[:, 1] + n @ centre
    count = 0
    for i, j in itertools.combinations(range(len(lines)), 2):
        x, y = np.linalg.solve(np.array([n[i], n[j]]), [d[i], d[j]])
        count += 0 < x < 10 and 0 < y < 20
    return count


@pytest.fixture(scope="module")
def raw():
    return [fr.network(DOMAIN, P21, seed, merge_slivers=False) for seed in range(REALISATIONS)]


# --- tiling -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("merge", [False, True])
def test_blocks_tile_the_domain(merge):
    for seed in range(5):
        net = fr.network(DOMAIN, P21, seed, size=0.3, mesh=False, merge_slivers=merge)
        areas = net.stats["areas"]
        assert (areas > 0).all()
        assert abs(areas.sum() - AREA) <= 1e-12 * AREA
        shapes = [sg.Polygon(p) for p in net.polygons]
        assert all(s.is_valid for s in shapes)
        for a, b in itertools.combinations(shapes, 2):
            assert a.intersection(b).area <= 1e-12 * AREA


def test_polygons_are_counter_clockwise_and_listed_with_their_stats():
    net = fr.network(DOMAIN, P21, 7, mesh=False)
    signed = [0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]) for p in net.polygons]
    np.testing.assert_array_equal(net.stats["areas"], signed)
    assert net.stats["blocks"] == len(net.polygons) == net.stats["cells"] - net.stats["merges"]
    np.testing.assert_allclose(net.stats["perimeters"], [sg.Polygon(p).length for p in net.polygons], rtol=1e-14)
    assert net.radius == pytest.approx(math.hypot(5, 10), rel=1e-15)


# --- statistics of the line process (200 realisations, unmerged cells) -----------------------------
def test_number_of_lines_is_poisson(raw):
    n = [net.stats["lines"] for net in raw]
    mean = 2 * P21 * math.hypot(5, 10)
    sample_mean_within(n, mean)
    assert np.var(n, ddof=1) == pytest.approx(mean, rel=3 * math.sqrt(2 / (REALISATIONS - 1)))


def test_fracture_length_per_area_is_p21(raw):
    sample_mean_within([net.stats["intensity"] for net in raw], P21)


def test_lines_hitting_the_domain_crofton(raw):
    sample_mean_within([net.stats["lines_hitting"] for net in raw], P21 * PERIMETER / math.pi)


def test_crossings_inside_miles(raw):
    """Crossing intensity P21^2 / pi: the reciprocal of Miles' mean cell area pi / P21^2."""
    sample_mean_within([crossings_inside(net.lines, net.centre) for net in raw[:50]], P21 ** 2 * AREA / math.pi)


def test_cells_are_one_plus_hits_plus_crossings_in_every_realisation(raw):
    for net in raw[:50]:
        assert net.stats["cells"] == 1 + net.stats["lines_hitting"] + crossings_inside(net.lines, net.centre)


def test_mean_number_of_cells_with_the_border_term(raw):
    """E[cells] = 1 + P21 L / pi + P21^2 A / pi: Miles' A / (pi / P21^2) plus the cells the border
    cuts (25 of 124 here, so the mean cell area A / E[cells] is 20 % below pi / P21^2)."""
    sample_mean_within([net.stats["cells"] for net in raw], 1 + P21 * PERIMETER / math.pi + P21 ** 2 * AREA / math.pi)


def test_total_cell_perimeter(raw):
    """Every fracture is a face of two cells, the border of one: E = 2 P21 A + L (Miles' 2 pi / P21 per
    cell in the limit)."""
    sample_mean_within([net.stats["perimeters"].sum() for net in raw], 2 * P21 * AREA + PERIMETER)
    for net in raw[:20]:
        assert net.stats["perimeters"].sum() == pytest.approx(2 * net.stats["length"] + PERIMETER, rel=1e-12)


# --- slivers, seeds, meshes ------------------------------------------------------------------------
def test_merged_blocks_have_no_slivers():
    h = 0.3
    for seed in range(5):
        net = fr.network(DOMAIN, P21, seed, size=h, mesh=False)
        for p in net.polygons:
            assert sg.Polygon(p).area >= fr.MIN_AREA * math.pi / P21 ** 2
            assert np.linalg.norm(np.roll(p, -1, 0) - p, axis=1).min() >= fr.MIN_EDGE * h
            assert math.degrees(fr._corner_angles(p).min()) >= fr.MIN_ANGLE


def test_the_seed_gives_the_realisation():
    a, b, c = (fr.network(DOMAIN, P21, s, mesh=False) for s in (3, 3, 4))
    assert len(a.polygons) == len(b.polygons)
    for p, q in zip(a.polygons, b.polygons):
        np.testing.assert_array_equal(p, q)
    assert not np.array_equal(a.lines, c.lines)


def assert_conforming_meshes(net):
    """Every block's mesh fills its polygon, and nodes on a shared face coincide bit for bit: every
    boundary node of a block lying on another block's boundary is a node of that block's mesh."""
    assert len(net.meshes) == len(net.polygons)
    for m, p in zip(net.meshes, net.polygons):
        assert m.area() == pytest.approx(sg.Polygon(p).area, rel=1e-12)
    nodes = [{tuple(x) for x in m.nodes[np.unique(m.boundary_edges())]} for m in net.meshes]
    rings = [sg.Polygon(p).exterior for p in net.polygons]
    shared = 0
    for i, j in itertools.permutations(range(len(net.meshes)), 2):
        if rings[i].distance(rings[j]) > 1e-9:
            continue
        on_j = [x for x in nodes[i] if rings[j].distance(sg.Point(x)) < 1e-9]
        assert set(on_j) <= nodes[j], (i, j)
        shared += len(on_j)
    assert shared > 0
    fm.merge(*net.meshes).check_conforming()


def test_meshes_fill_their_blocks_and_conform_on_shared_faces():
    net = fr.network(DOMAIN, 0.6, 11, size=0.5)
    assert len(net.meshes) > 3
    assert_conforming_meshes(net)


@pytest.mark.parametrize("seed", [0, 1, 2, 29])
def test_the_4_1_networks_mesh_conforming_at_0_3_m(seed):
    """The 4.1 scene's network at its element size: the mesher refines corners sharper than its
    angle bound towards the apex, and fed that back it halved it every round (seeds 0-10 failed
    after 10 rounds before the blocks got an angle bound below their sharpest corner)."""
    net = fr.network(DOMAIN, P21, seed, size=0.3)
    assert sum(net.stats["areas"]) == pytest.approx(AREA, rel=1e-12)
    assert sum(m.area() for m in net.meshes) == pytest.approx(AREA, rel=1e-12)
    assert_conforming_meshes(net)


def test_clearance_is_the_narrowest_place_away_from_the_corners():
    hexagon = np.array([(math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)) for k in range(6)])
    assert fr.clearance(hexagon)[0] == pytest.approx(math.sqrt(3), rel=1e-14)  # the short diagonal
    assert fr.clearance(hexagon[:4])[0] == math.inf  # every edge touches a corner's neighbours
    w = 0.01  # an hourglass: two 1 x 1 lobes joined by a neck w wide
    neck = np.array([(0, 0), (1, 0), (1, 0.5 - w / 2), (1.5, 0.5 - w / 2), (1.5, 0), (2.5, 0), (2.5, 1),
                     (1.5, 1), (1.5, 0.5 + w / 2), (1, 0.5 + w / 2), (1, 1), (0, 1)])
    assert fr.clearance(neck)[0] == pytest.approx(w, rel=1e-12)


def test_merged_blocks_are_simple_and_not_pinched():
    """Sliver merging may close a block around a small cell merged elsewhere (a near-triple crossing):
    a neck or slit millimetres wide (seed 0: 1.7 mm) that the mesher fills with tiny elements. No
    block is narrower than the edge bound anywhere away from its corners."""
    h = 0.3
    for seed in range(10):
        net = fr.network(DOMAIN, P21, seed, size=h, mesh=False)
        union = sg.Polygon()
        for p in net.polygons:
            poly = sg.Polygon(p)
            assert poly.is_valid and poly.exterior.is_simple, seed
            assert fr.clearance(p)[0] >= fr.MIN_EDGE * h, seed
            union = union.union(poly)
        assert union.area == pytest.approx(AREA, rel=1e-12) and sum(net.stats["areas"]) == pytest.approx(AREA, rel=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    (dict(domain=[(0, 0), (1, 0), (0.2, 0.2), (0, 1)]), "convex"),
    (dict(domain=[(0, 0), (1, 0)]), "K >= 3"),
    (dict(domain=[(0, 0), (1, 0), (math.nan, 1)]), "non-finite"),
    (dict(intensity=0.0), "intensity"),
    (dict(intensity=math.inf), "intensity"),
    (dict(intensity="1"), "intensity"),
    (dict(seed=-1), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(seed=True), "seed"),
    (dict(size=0.0), "size"),
    (dict(min_angle=-5.0), "min_angle"),
])
def test_bad_input_is_named(kwargs, name):
    args = dict(domain=DOMAIN, intensity=P21, seed=0, mesh=False) | kwargs
    with pytest.raises(ValueError, match=name):
        fr.network(**args)
