# SPDX-License-Identifier: GPL-2.0-or-later
"""The application scenes' case modules (paper 4.1 rock mass, 4.2 Vaiont): builds, block counts,
areas that tile their domains, and the Vaiont section's data file."""
import math

import pytest
import shapely.geometry as sg

from fdem.cases import rock_mass, vaiont


def test_rock_mass_blocks_tile_the_domain():
    net = rock_mass.network()
    assert net.stats["blocks"] == 27  # seed 29 at P21 = 1.25 (cells merged at 0.3 m, no pinch)
    union = sg.Polygon(net.polygons[0])
    for p in net.polygons[1:]:
        union = union.union(sg.Polygon(p))
    assert abs(sum(net.stats["areas"]) - rock_mass.WIDTH * rock_mass.HEIGHT) < 1e-9
    assert abs(union.area - rock_mass.WIDTH * rock_mass.HEIGHT) < 1e-9  # no overlap, no gap


@pytest.mark.parametrize("model", ["energy/paper", "energy/variational", "munjiza"])
def test_rock_mass_builds(model):
    scene = rock_mass.build(model, mesh=1.0 / rock_mass.SIZE, mu=0.2)
    blocks, = rock_mass.blocks(scene)  # the group whose pieces are the blocks
    assert blocks.piece_count == scene.info["blocks"] == 27
    mass = blocks.piece_masses().sum()
    assert abs(mass / (rock_mass.RHO * rock_mass.WIDTH * rock_mass.HEIGHT) - 1) < 1e-12  # the meshes tile it
    assert scene["ground"].fixed
    assert scene.capped and scene.dt < rock_mass.DT  # the paper's 7e-6 s is above the critical step here


def test_rock_mass_refuses_polyhedra():
    with pytest.raises(ValueError):
        rock_mass.build("polyhedra")


def test_vaiont_profile_data():
    d = vaiont.profile()
    for key in ("ground_pre_slide", "opposite_flank", "sliding_surface"):
        x = [p[0] for p in d[key]["points"]]
        assert x == sorted(x), key  # each line runs downstream
    slide = vaiont.slide_polygon()
    poly = sg.Polygon(slide)
    assert poly.is_valid and poly.exterior.is_ring  # a closed simple polygon
    assert vaiont.polygon_area(slide) > 0  # counter-clockwise
    target = 8750 * math.sqrt(3) / 4 * 4.2 ** 2
    assert target == pytest.approx(d["checks"]["slide_area_target_m2"], rel=1e-4)
    assert abs(poly.area / target - 1) < 0.02  # 67,539 m^2 against 66,835 (+1.1 %)
    # the sliding surface's ends lie on the pre-slide ground
    ground = sg.LineString(d["ground_pre_slide"]["points"])
    for p in (d["sliding_surface"]["points"][0], d["sliding_surface"]["points"][-1]):
        assert ground.distance(sg.Point(p)) < 0.1
    base = sg.Polygon(vaiont.base_polygon())
    assert base.is_valid and base.intersection(poly).area < 1e-6  # base and slide touch, never overlap
    for name, p in vaiont.monitoring_points().items():
        assert poly.contains(sg.Point(p)), name


def test_vaiont_builds_one_piece_per_triangle():
    import numpy as np
    scene = vaiont.build(mesh=4.0)
    slide, = vaiont.rocks(scene)  # the group whose pieces are the rocks
    assert (np.bincount(slide.element_pieces) == 1).all() and slide.piece_count == scene.info["triangles"]
    assert abs(scene.info["slide_area"] / sg.Polygon(vaiont.slide_polygon()).area - 1) < 1e-9
    assert scene["base"].fixed
    assert set(scene.info["monitors"]) == {"MP-1", "MP-2", "MP-3"}


def test_vaiont_base_friction_is_0_20_rock_0_15():
    from yade import O
    import fdem
    scene = vaiont.build(mesh=4.0)
    fdem.run(2 * vaiont.FRICTION_EVERY)
    slide, base = scene["slide"], scene["base"]
    assert len(slide.contact_elements(base)[0]) > 0 and len(slide.contact_elements(slide)[0]) > 0
    # the slide-base table holds the base's coefficient; the rocks' own pairs take the smaller material's
    assert O.interactions[slide.body_id, base.body_id].phys.friction == vaiont.MU_BASE
    assert slide.shape.selfContact.friction < 0 and slide.material.friction == vaiont.MU_ROCK


def test_vaiont_friction_runner_leaves_the_script_globals_alone():
    """YADE's PyRunner copies the locals of the frame that steps (fdem.run's: steps, step, law, ...)
    into __main__ unless told not to: a script's global of such a name would change under it."""
    import __main__
    import fdem
    vaiont.build(mesh=4.0)
    before = dict(vars(__main__))
    fdem.run(vaiont.FRICTION_EVERY + 1)
    after = vars(__main__)
    assert {k for k in after if k not in before or after[k] is not before[k]} == set()
