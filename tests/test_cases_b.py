# SPDX-License-Identifier: GPL-2.0-or-later
"""The cases fdem.cases.elastic_bar, .mesh_sensitivity (paper 3.3), .normal_direction (3.4) and
.tangential (3.5): their analytical values at known points, a build for every model each supports
(checked against those values where one step suffices), and the models they refuse, by name."""
import math
import re

import numpy as np
import pytest

from fdem import models
from fdem.cases import elastic_bar, mesh_sensitivity, normal_direction, tangential

CASES = (elastic_bar, mesh_sensitivity, normal_direction, tangential)
SQ3 = math.sqrt(3.0)


def case_id(case):
    return case.__name__.rsplit(".", 1)[1]


@pytest.mark.parametrize("case", CASES, ids=case_id)
@pytest.mark.parametrize("model", ("polyhedra", "polyhedra/soft", "energy", "Munjiza"))
def test_a_model_the_case_cannot_be_built_with_is_refused_by_name(scene, case, model):
    with pytest.raises(ValueError, match=re.escape(repr(model))):
        case.build(model)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_every_case_supports_every_fdem_model_and_no_polyhedra_one(case):
    assert tuple(m for m in case.MODELS if m not in models.OPT_IN_MODELS) == models.FDEM_MODELS


# --- elastic bar ---------------------------------------------------------------------------------
def test_bar_period_is_two_lengths_over_the_plane_strain_wave_speed():
    c = math.sqrt(32e9 / 2700)          # E/(1 - nu^2) = 30 GPa / 0.9375
    assert elastic_bar.wave_speed() == pytest.approx(c, rel=1e-15)
    assert elastic_bar.period() == pytest.approx(2 * 0.1 / c, rel=1e-15)


def test_bar_first_mode_shape_and_end_displacement():
    T, v0 = elastic_bar.period(), elastic_bar.V0
    assert elastic_bar.initial_velocity(0.0) == v0
    assert elastic_bar.initial_velocity(elastic_bar.LENGTH / 2) == pytest.approx(0.0, abs=1e-17)
    assert elastic_bar.initial_velocity(elastic_bar.LENGTH) == pytest.approx(-v0, rel=1e-15)
    amplitude = v0 * T / (2 * math.pi)
    assert elastic_bar.end_amplitude() == pytest.approx(amplitude, rel=1e-15)
    # the end starts moving left (v(L, 0) = -v0): u(T/4) = -amplitude, u(3T/4) = +amplitude
    assert elastic_bar.end_displacement([0.0, T / 4, T / 2, 3 * T / 4]) == pytest.approx(
        [0.0, -amplitude, 0.0, amplitude], abs=1e-15 * amplitude)


def test_bar_is_the_same_run_for_every_fdem_model(scene):
    """One free body meets no contact: every model's contact law leaves the run alone."""
    import fdem
    positions = []
    for model in elastic_bar.MODELS:
        built = elastic_bar.build(model, dt=0.5, mesh=2.0)
        bar = built["bar"]
        assert built.dt == 0.5 * fdem.stable_dt() and not built.capped
        assert built.info["triangles"] == 80   # the quick mesh of 5 mm
        assert bar.mass() == pytest.approx(elastic_bar.RHO * elastic_bar.LENGTH * elastic_bar.HEIGHT, rel=1e-12)
        x = bar.reference_nodes[:, 0]
        assert bar.velocities()[:, 0] == pytest.approx([elastic_bar.initial_velocity(xi) for xi in x], abs=1e-15)
        assert np.all(bar.velocities()[:, 1] == 0)
        p0 = bar.momentum()
        fdem.run(50)
        assert np.abs(bar.momentum() - p0).max() < 1e-13 * bar.mass() * elastic_bar.V0   # free: momentum kept
        positions.append(bar.positions())
    assert all(np.array_equal(p, positions[0]) for p in positions)


# --- 3.3 mesh sensitivity -----------------------------------------------------------------------
def test_body_level_force_is_pn_depth_side_squared_over_the_mean_body_area():
    # 300 GPa x 0.05 mm x (10 mm)^2 / ((100 + 900) mm^2 / 2) = 3 MN/m
    assert mesh_sensitivity.body_level_force() == pytest.approx(3e6, rel=1e-14)


def test_top_edges_of_a_structured_block2_tile_its_top_side():
    h = 5e-3
    edges = mesh_sensitivity.top_edges(mesh_sensitivity.block2_mesh(structured=h))
    assert len(edges) == 18
    assert edges[0, 0] == pytest.approx(0.0, abs=1e-15) and edges[-1, 1] == pytest.approx(0.09, rel=1e-14)
    assert np.allclose(edges[1:, 0], edges[:-1, 1], rtol=0, atol=1e-15)   # contiguous
    assert edges[:, 2] == pytest.approx(h * h / 2, rel=1e-12)             # right triangles of the 'diagonal' pattern


def test_flat_estimate_on_whole_elements():
    """Block-1's 10 mm side over five whole 2 mm top edges of h^2/2 triangles:
    F = P_n delta 5 h^2 / ((25 mm^2 + h^2/2)/2)."""
    h = 2e-3
    edges = mesh_sensitivity.top_edges(mesh_sensitivity.block2_mesh(structured=h))
    expected = 300e9 * 5e-5 * 5 * h ** 2 / ((25e-6 + h * h / 2) / 2)
    assert mesh_sensitivity.flat_estimate(edges, 0.01) == pytest.approx(expected, rel=1e-12)
    # half an element off: four whole edges and two halves
    expected_half = 300e9 * 5e-5 * (4 * h ** 2 + 2 * (h / 2) ** 2) / ((25e-6 + h * h / 2) / 2)
    assert mesh_sensitivity.flat_estimate(edges, 0.011) == pytest.approx(expected_half, rel=1e-12)


def test_table_1_meshes_cover_block2_and_bad_cases_are_refused():
    for c in (1, 4):
        mesh = mesh_sensitivity.block2_mesh(c)
        assert mesh.area() == pytest.approx(0.09 * 0.01, rel=1e-12)
        assert 250 < len(mesh) < 320   # the paper's Block-2 has 275
    with pytest.raises(ValueError, match="case = 7"):
        mesh_sensitivity.block2_mesh(7)
    with pytest.raises(ValueError, match="give one of"):
        mesh_sensitivity.block2_mesh()


@pytest.mark.parametrize("model", mesh_sensitivity.MODELS)
def test_mesh_sensitivity_builds_and_gives_the_known_first_force(scene, model):
    """Structured h = 5 mm Block-2, Block-1's left side on a node: notes A-8 for the per-pair
    energy-conserving force (both distributions have the same resultant), the analytical
    P_n S |grad S| / S_d,ab for the body-level one, notes B-4 for Munjiza's."""
    import fdem
    h = 5e-3
    built = mesh_sensitivity.build(model, structured=h)
    assert built.dt == mesh_sensitivity.DT and not built.capped
    assert built.info["block2_triangles"] == 2 * 18 * 2   # 18 x 2 squares of 5 mm, halved
    block1, block2 = built["block1"], built["block2"]
    assert block1.fixed and block2.fixed   # every DOF prescribed
    fdem.run(1)
    fx, fy = block1.contact_force(block2)
    expected = {"energy/paper": mesh_sensitivity.scale_notes(mesh_sensitivity.NOTES_A8[(h, 0)]),
                "energy/variational": mesh_sensitivity.scale_notes(mesh_sensitivity.NOTES_A8[(h, 0)]),
                "energy/body": mesh_sensitivity.body_level_force(),
                "energy/depth": mesh_sensitivity.depth_force(),
                "munjiza": mesh_sensitivity.scale_notes(mesh_sensitivity.NOTES_B4[h])}[model]
    tolerance = 1e-12 if model in ("energy/body", "energy/depth") else 2e-3   # the notes give four digits
    assert fy == pytest.approx(expected, rel=tolerance)
    if model in ("energy/body", "energy/depth", "munjiza"):   # additive over the slide direction; per pair it is not (0.6 %)
        assert abs(fx) < 1e-9 * fy


# --- 3.4 normal direction -----------------------------------------------------------------------
def test_normal_force_of_the_constant_equilateral_overlap():
    # S |GH| = (d^2/sqrt3)(2 d/sqrt3) = 2 d^3/3, S_d = sqrt3/8 (L1^2 + L2^2)
    d = 2e-3
    expected = 300e9 * (2 * d ** 3 / 3) / (SQ3 / 8 * (1e-4 + 25e-6))
    assert normal_direction.normal_force() == pytest.approx(expected, rel=1e-14)


def test_the_apex_crosses_abo_boc_aoc_on_a_slide_centred_on_bc():
    x0 = normal_direction.start_apex_x()
    x1 = x0 + normal_direction.V0 * normal_direction.DURATION
    assert (x0 + x1) / 2 == pytest.approx(normal_direction.L1 / 2, rel=1e-14)
    d = normal_direction.DEPTH
    assert [normal_direction.sub_triangle(x, d) for x in (x0, (x0 + x1) / 2, x1)] == list(normal_direction.REGIONS)
    # the borders of BOC at apex height, x = sqrt3 DEPTH and L1 - sqrt3 DEPTH, a quarter of the way in and out
    assert normal_direction.sub_triangle(SQ3 * d * 0.999, d) == "ABO"
    assert normal_direction.sub_triangle(SQ3 * d * 1.001, d) == "BOC"
    assert (SQ3 * d - x0) / (x1 - x0) == pytest.approx(0.25, abs=0.02)


@pytest.mark.parametrize("model", normal_direction.MODELS)
def test_normal_direction_builds_and_its_first_force_is_vertical(scene, model):
    """The energy-conserving models (with one element per body the body-level one is the paper's
    law) give the force P_n S |GH| / S_d at exactly 90 degrees; Munjiza's pushes Block-1 up too."""
    import fdem
    built = normal_direction.build(model)
    assert built.dt == normal_direction.DT and not built.capped
    assert built.info["time_steps"]["critical_elements"] == math.inf   # every DOF prescribed
    block1, block2 = built["block1"], built["block2"]
    fdem.run(1)
    fx, fy = block1.contact_force(block2)
    if model in ("munjiza", "energy/depth"):   # energy/depth starts tilted, out of BOC: tests/test_cases_depth.py
        assert fy > 0
    else:
        assert fy == pytest.approx(normal_direction.normal_force(), rel=1e-12)
        assert math.degrees(math.atan2(fy, fx)) == pytest.approx(normal_direction.GAMMA, abs=1e-9)


def test_normal_direction_has_no_element_size(scene):
    with pytest.raises(ValueError, match="mesh = 2"):
        normal_direction.build("energy/paper", mesh=2)


# --- 3.5 tangential force -----------------------------------------------------------------------
def test_rigid_normal_force_is_zero_apart_and_stiffens_with_depth():
    f = tangential.rigid_normal_force
    assert f(0.0) == 0.0 and f(-1e-4) == 0.0
    d, w, sd = 1e-4, 0.01, 50e-6
    assert f(d) == pytest.approx(30e9 / sd * (d * (2 * w - d) / 2 * (w - d) + d ** 3 / 2), rel=1e-14)
    # shallow: the base pair's flat intrusion, P_n d w^2 / S_d
    assert f(1e-9) == pytest.approx(30e9 * 1e-9 * w * w / sd, rel=1e-6)


def test_rigid_drive_force_against_the_analytical_one(scene):
    """Rigid drive at ten times the paper's speed: after the gap is closed the normal force is
    rigid_normal_force(depth) (the force of the last step was computed before its move, v dt)
    and there is no tangential force."""
    import fdem
    v = 10 * tangential.V0
    built = tangential.build("energy/paper", velocity=v)
    block1, block2 = built["block1"], built["block2"]
    assert built.dt == tangential.DT and not built.capped
    assert built.info["time_steps"]["critical_elements"] == math.inf   # no free DOF
    fdem.run(3000)   # 1.2 ms: 0.1 mm past the first touch
    depth = tangential.H2 - block1.positions()[:, 1].min() - v * built.dt
    assert depth == pytest.approx(1e-4 - v * built.dt, rel=1e-9)
    fx, fy = block1.contact_force(block2)
    assert fy == pytest.approx(float(tangential.rigid_normal_force(depth)), rel=1e-12)
    assert abs(fx) < 1e-12 * fy


@pytest.mark.parametrize("model", tangential.MODELS)
@pytest.mark.parametrize("deformable", (False, True))
def test_tangential_builds_with_its_drive_and_time_step(scene, model, deformable):
    import fdem
    built = tangential.build(model, deformable=deformable)
    block1 = built["block1"]
    critical_free = built.info["critical_block1"]
    assert critical_free < tangential.DT   # eta = 2.5e5 limits the free Block-1
    assert not built.capped and built.dt == tangential.DT
    if deformable:   # x held on every node: the elements admit the paper's step
        assert tangential.DT < built.info["time_steps"]["critical_elements"] < math.inf
        assert not block1.fixed
    else:
        assert block1.fixed
    assert block1.velocity() == pytest.approx([0.0, -tangential.V0], abs=1e-15)   # every node starts down
    fdem.run(1)


def test_a_step_above_the_bounds_is_capped(scene):
    built = tangential.build("energy/paper", dt=2.0, deformable=True)
    steps = built.info["time_steps"]
    assert built.capped
    assert built.dt == pytest.approx(0.9 * min(steps["critical_elements"], steps["critical_contact"]), rel=1e-15)


def test_tangential_has_no_element_size(scene):
    with pytest.raises(ValueError, match="mesh = 0.5"):
        tangential.build("energy/paper", mesh=0.5)
