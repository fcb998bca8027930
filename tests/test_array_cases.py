# The cases of fdem.cases (every deformable body one FDemMesh body), a few hundred steps at small
# size: the case's own physics where it is cheap.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from fdem.cases import (collision, elastic_bar, incline, joint_compliance, joint_patch, ledger,  # noqa: E402
                        mesh_sensitivity, normal_direction, resting, rock_mass, tangential, vaiont)
from yade import O  # noqa: E402

ARRAY_MODELS = fdem.models.ARRAY_MODELS


def on_arrays(case_models):
    """The models of a case's ``case_models`` that the array core has."""
    return [m for m in ARRAY_MODELS if m in case_models]


def run(build, steps, probe=None, check=None):
    """Build the scene with ``build()``, run ``steps``, call ``check(scene)`` (the case's physics);
    positions and velocities of every body stacked, the ledger, ``probe(scene)`` and the scene's info."""
    scene = build()
    fdem.run(steps)
    bodies = list(scene.bodies.values())
    out = {"x": np.vstack([b.positions() for b in bodies]), "v": np.vstack([b.velocities() for b in bodies]),
           "energy": fdem.energy(), "probe": probe(scene) if probe else None, "info": scene.info, "dt": O.dt}
    if check:
        check(scene)
    return out


def contact_force(name1, name2):
    """The probe: the contact force of body ``name2`` on body ``name1``."""
    return lambda scene: scene[name1].contact_force(scene[name2])


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_collision_conserves_momentum(scene, model):
    p0 = collision.block_mass() * collision.V0

    def check(s):
        assert s["block2"].velocity()[0] > 0.01 * collision.V0  # the impact happened
        p = s["block1"].momentum() + s["block2"].momentum()  # frictionless, no gravity: conserved
        assert abs(p[0] - p0) < 1e-12 * p0 and abs(p[1]) < 1e-12 * p0
    run(lambda: collision.build(model, gap=2e-6), 600, check=check)  # they meet after ~70 steps


def test_elastic_bar_exchanges_kinetic_and_strain_energy(scene):
    new = run(lambda: elastic_bar.build("energy/paper", mesh=2.0), 400, lambda s: s["bar"].mass())
    # undamped: kinetic and strain energy exchange, their sum stays the initial kinetic energy
    e = new["energy"]
    k0 = 0.5 * new["probe"] * elastic_bar.V0 ** 2 / 2  # v0 cos(pi x / L) averaged over the bar
    assert e["strain"] > 0.1 * k0
    assert abs(e["kinetic"] + e["strain"] - k0) < 0.02 * k0


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_resting_block_stays_put(scene, model):
    def check(s):  # it settles by its penalty and elastic compression only, ~ m g / P_n
        assert np.abs(s["block"].positions() - s["block"].reference_nodes).max() < 1e-9
    run(lambda: resting.build(model), 400, check=check)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_incline_slides(scene, model):
    steps = 400

    def check(s):
        v = s["block"].velocity() @ incline.TANGENT  # down the slope, a t (Eq. 34)
        a_t = incline.velocity(incline.MU, steps * s.dt)
        assert 0.5 * a_t < v < 1.5 * a_t
    run(lambda: incline.build(model, height=incline.HEIGHT_QUICK), steps, check=check)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_normal_direction(scene, model):
    def build():
        return normal_direction.build(model, velocity=10 * normal_direction.V0, duration=normal_direction.DURATION / 10)
    new = run(build, 200, contact_force("block1", "block2"))
    f = new["probe"]
    assert f[1] > 0
    angle = math.degrees(math.atan2(f[1], f[0]))
    if model == "energy/depth":  # the apex still over ABO: Block-1's depth follows AB there, the force tilts
        v = 10 * normal_direction.V0
        assert not normal_direction.overlap_in_boc(normal_direction.start_apex_x(v, normal_direction.DURATION / 10) + 200 * new["dt"] * v)
        assert abs(angle - normal_direction.GAMMA) > 1.0
    elif model.startswith("energy"):  # the paper's claim (Fig. 9): along +y wherever the apex is; not Munjiza's
        assert abs(angle - normal_direction.GAMMA) < 1e-6


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_tangential_force_is_zero_under_a_normal_approach(scene, model):
    new = run(lambda: tangential.build(model, velocity=0.1), 800, contact_force("block1", "block2"))
    f = new["probe"]
    assert f[1] > 0
    if model.startswith("energy"):  # zero but for the round-off of the overlap's geometry, eps |x| / depth ~ 4e-13
        assert abs(f[0]) < 1e-12 * f[1]  # (Munjiza's edge slides make one: the paper's Fig. 10)


def test_tangential_deformable_drive_makes_contact(scene):
    """The deformable variant, x held on every node of Block-1: the drive presses the blocks together."""
    new = run(lambda: tangential.build("energy/paper", velocity=0.1, deformable=True), 800)
    assert new["energy"]["contact"] > 0


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_mesh_sensitivity(scene, model):
    def check(s):
        f = s["block1"].contact_force(s["block2"])[1]
        if model == "energy/body":  # P_n S_ab |grad S_ab|/S_d,ab whatever the meshes (as tests/test_cases_b.py)
            assert f == pytest.approx(mesh_sensitivity.body_level_force(), rel=1e-12)
        elif model == "energy/depth":  # the flat punch's P delta (L - delta/2) whatever the meshes
            assert f == pytest.approx(mesh_sensitivity.depth_force(), rel=1e-12)
        elif model.startswith("energy"):  # the per-pair model's flat-intrusion estimate (notes A3), within 5 %
            flat = mesh_sensitivity.flat_estimate(s.info["block2_top_edges"], s["block1"].positions()[:, 0].min())
            assert abs(f / flat - 1) < 0.05
    new = run(lambda: mesh_sensitivity.build(model, structured=5e-3), 200, contact_force("block1", "block2"), check)
    assert new["probe"][1] > 0


@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_collision_breaks_joints_and_keeps_momentum(scene, model):
    def check(s):  # no gravity, p0 = 0: conserved
        p = s["block1"].momentum() + s["block2"].momentum()
        assert np.abs(p).max() < 1e-12 * ledger.SPEED * s["block1"].mass()

    def cracks(s):
        return sorted((c["iteration"], c["mode"]) for b in s.bodies.values() for c in b.cracks())

    def build():
        s = ledger.build_collision(model)
        assert s.info["steps"] > 600  # the impact at ~260 steps
        return s
    new = run(build, 400, cracks, check)
    assert len(new["probe"]) > 0


@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_drop_books_friction_when_the_block_leaves(scene, model):
    # The block leaves the slab at step 313: the collider erases the two bodies' interaction and its
    # contact table with it; FDemMeshContact books the table's shear springs as friction work.
    new = run(lambda: ledger.build_drop(model), 400)
    assert new["energy"]["friction"] > 0


@pytest.mark.parametrize("mode", ["I", "II"])
def test_ledger_joint_breaks_once(scene, mode):
    new = run(lambda: ledger.build_joint(mode), ledger.JOINT_STEPS[mode],
              lambda s: [(c["iteration"], c["mode"]) for c in s["pair"].cracks()])
    assert len(new["probe"]) == 1


def test_joint_compliance_square_pushes_its_rollers_down(scene):
    def reaction(s):
        return s["square"].forces(s.info["bottom"])[:, 1].sum()
    new = run(lambda: joint_compliance.build(L_over_h=10), 400, reaction)
    assert new["info"]["joints"] > 0
    assert new["probe"] < 0  # the square, pressed from the top, pushes its rollers down


def test_joint_patch_is_stable_below_its_bound(scene):
    def build():
        s = joint_patch.build()
        O.dt = 0.9 * s.info["time_steps"]["critical_combined"]
        s.info["e0"] = joint_patch.mechanical_energy()
        return s
    new = run(build, 400, lambda s: joint_patch.mechanical_energy())
    assert new["probe"] < 5 * new["info"]["e0"]
    assert joint_patch.grows(4 * new["info"]["time_steps"]["critical_combined"], steps=400)


@pytest.mark.parametrize("model", on_arrays(rock_mass.MODELS))
def test_rock_mass_falls(scene, model):
    """A 4 x 6 m rock mass of 1 m elements collapsing under gravity, friction 0.3."""
    new = run(lambda: rock_mass.build(model, mesh=1.0 / rock_mass.SIZE, size=(4.0, 6.0), mu=0.3), 300,
              lambda s: sum(b.momentum() for b in rock_mass.blocks(s)))
    assert new["info"]["blocks"] > 1
    assert new["energy"]["contact"] > 0
    # the blocks fall: their momentum points down
    assert new["probe"][1] < 0


@pytest.mark.parametrize("model", on_arrays(vaiont.MODELS))
def test_vaiont_base_friction_slows_the_slide(scene, model):
    """The quick build (573 one-triangle rocks, the pieces of one group) sliding for 300 steps from
    rest; with 0.20 on the base (the base-friction runner) against 0.15 everywhere (the runner off):
    the runner sets it on the slide-base pair, which every element pair takes at once, and the base
    friction slows the slide."""
    def build(friction):
        def build_scene():
            s = vaiont.build(model, mesh=4.0)
            next(e for e in O.engines if e.label == "baseFriction").dead = not friction
            return s
        return build_scene

    def base_pair(s):
        assert O.interactions[s["slide"].body_id, s["base"].body_id].phys.friction == vaiont.MU_BASE
        assert vaiont.base_friction(s) == 0  # the pair persisted: set once, after the first step
    off = run(build(False), 300)
    assert off["energy"]["friction"] > 0 and np.abs(off["v"]).max() > 0.1  # it slides, with friction
    on = run(build(True), 300, check=base_pair)
    assert on["energy"]["kinetic"] < 0.99 * off["energy"]["kinetic"]


@pytest.mark.parametrize("build", [collision.build, incline.build, resting.build])
def test_cases_build_the_polyhedra_models_without_an_fdem_body(scene, build):
    """The polyhedra models are YADE's own rigid prisms: no FDEM body in the scene."""
    build("polyhedra")
    shapes = {type(b.shape).__name__ for b in O.bodies}
    assert "Polyhedra" in shapes and "FDemMesh" not in shapes
