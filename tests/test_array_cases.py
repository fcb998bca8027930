# The cases of fdem.cases built on the array core (core='arrays') against the node-body core
# (core='bodies') on the same scene, a few hundred steps at small size: positions, velocities,
# contact forces and every ledger entry, plus the case's own physics where it is cheap.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from fdem import cases  # noqa: E402
from fdem.cases import (collision, elastic_bar, incline, joint_compliance, joint_patch, ledger,  # noqa: E402
                        mesh_sensitivity, normal_direction, resting, rock_mass, tangential, vaiont)
from yade import O  # noqa: E402

ARRAY_MODELS = fdem.models.ARRAY_MODELS


def on_arrays(case_models):
    """The models of a case's ``case_models`` that the array core has."""
    return [m for m in ARRAY_MODELS if m in case_models]


EPS = np.finfo(float).eps
# Where bodies touch, the array core adds the contact forces after the element forces, in
# element-pair order, the node-body core before them, in the collider's interaction order: the
# same terms summed in another order, so each nodal force differs by a few ulps (~1e-16 of the
# largest term), and so does each position. ULPS rounding steps of the largest coordinate bound
# the positions; a velocity is a position difference over one step, so the velocities' bound is
# that over dt; the ledger's entries are quadratic in the velocities (and balanced against the
# kinetic energy), so their bound is twice the velocities' relative one times the largest entry.
# Without contact both cores do the same operations in the same order: equal to the last bit.
ULPS = 64


def run_both(build, steps, probe=None, check=None):
    """Build the scene with ``build(core)`` for each core, run ``steps``, call ``check(scene)`` (the
    case's physics, on each core); per core: positions and velocities of every body stacked, the
    ledger, ``probe(scene)`` (compared between the cores) and the scene's info."""
    out = {}
    for core in fdem.scene.CORES:
        scene = build(core)
        assert scene.info.get("core", core) == core
        fdem.run(steps)
        bodies = list(scene.bodies.values())
        out[core] = {"x": np.vstack([b.positions() for b in bodies]), "v": np.vstack([b.velocities() for b in bodies]),
                     "energy": fdem.energy(), "probe": probe(scene) if probe else None, "info": scene.info, "dt": O.dt}
        if check:
            check(scene)
    return out["bodies"], out["arrays"]


def assert_exact(old, new):
    np.testing.assert_array_equal(new["x"], old["x"])
    np.testing.assert_array_equal(new["v"], old["v"])
    for key, value in old["energy"].items():
        assert new["energy"][key] == value, key
    if old["probe"] is not None:
        np.testing.assert_array_equal(new["probe"], old["probe"])


def assert_prescribed(old, new):
    """Every DOF prescribed: the same positions and velocities to the last bit; the contact forces
    from them, summed in another order, differ by a few ulps of the largest pair force, and the
    ledger's entries (works of those forces) by as little of the largest entry."""
    np.testing.assert_array_equal(new["x"], old["x"])
    np.testing.assert_array_equal(new["v"], old["v"])
    assert np.abs(new["probe"] - old["probe"]).max() <= ULPS * EPS * np.abs(old["probe"]).max()
    e_scale = max(abs(v) for v in old["energy"].values())
    for key, value in old["energy"].items():
        assert abs(new["energy"][key] - value) <= ULPS * EPS * e_scale, key


def assert_round_off(old, new):
    """``new`` equals ``old`` within the round-off of the contact forces' order (the notes above)."""
    tol_x = ULPS * EPS * np.abs(old["x"]).max()
    tol_v = tol_x / old["dt"]
    assert np.abs(new["x"] - old["x"]).max() <= tol_x
    assert np.abs(new["v"] - old["v"]).max() <= tol_v
    v_scale = max(np.abs(old["v"]).max(), tol_v)
    e_scale = max(abs(v) for v in old["energy"].values())
    for key, value in old["energy"].items():
        assert abs(new["energy"][key] - value) <= 2 * tol_v / v_scale * e_scale, key


def contact_force(name1, name2):
    """The probe: the contact force of body ``name2`` on body ``name1``."""
    return lambda scene: scene[name1].contact_force(scene[name2])


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_collision_on_both_cores_conserves_momentum(scene, model):
    def build(core):
        return collision.build(model, gap=2e-6, core=core)  # they meet after ~70 steps
    p0 = collision.block_mass() * collision.V0

    def check(s):
        assert s["block2"].velocity()[0] > 0.01 * collision.V0  # the impact happened
        p = s["block1"].momentum() + s["block2"].momentum()  # frictionless, no gravity: conserved
        assert abs(p[0] - p0) < 1e-12 * p0 and abs(p[1]) < 1e-12 * p0
    old, new = run_both(build, 600, check=check)
    assert_round_off(old, new)


def test_elastic_bar_on_both_cores_bit_for_bit(scene):
    old, new = run_both(lambda core: elastic_bar.build("energy/paper", mesh=2.0, core=core), 400,
                        lambda s: s["bar"].mass())
    assert_exact(old, new)
    # undamped: kinetic and strain energy exchange, their sum stays the initial kinetic energy
    e = new["energy"]
    k0 = 0.5 * new["probe"] * elastic_bar.V0 ** 2 / 2  # v0 cos(pi x / L) averaged over the bar
    assert e["strain"] > 0.1 * k0
    assert abs(e["kinetic"] + e["strain"] - k0) < 0.02 * k0


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_resting_block_on_both_cores_stays_put(scene, model):
    def check(s):  # it settles by its penalty and elastic compression only, ~ m g / P_n
        assert np.abs(s["block"].positions() - s["block"].reference_nodes).max() < 1e-9
    old, new = run_both(lambda core: resting.build(model, core=core), 400, check=check)
    assert_round_off(old, new)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_incline_on_both_cores_slides(scene, model):
    steps = 400
    def check(s):
        v = s["block"].velocity() @ incline.TANGENT  # down the slope, a t (Eq. 34)
        a_t = incline.velocity(incline.MU, steps * s.dt)
        assert 0.5 * a_t < v < 1.5 * a_t
    old, new = run_both(lambda core: incline.build(model, height=incline.HEIGHT_QUICK, core=core), steps, check=check)
    assert_round_off(old, new)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_normal_direction_on_both_cores(scene, model):
    def build(core):
        return normal_direction.build(model, velocity=10 * normal_direction.V0, duration=normal_direction.DURATION / 10,
                                      core=core)
    old, new = run_both(build, 200, contact_force("block1", "block2"))
    assert_prescribed(old, new)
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
def test_tangential_force_on_both_cores_is_zero_under_a_normal_approach(scene, model):
    old, new = run_both(lambda core: tangential.build(model, velocity=0.1, core=core), 800,
                        contact_force("block1", "block2"))
    assert_prescribed(old, new)
    f = new["probe"]
    assert f[1] > 0
    if model.startswith("energy"):  # zero but for the round-off of the overlap's geometry, eps |x| / depth ~ 4e-13
        assert abs(f[0]) < 1e-12 * f[1]  # (Munjiza's edge slides make one: the paper's Fig. 10)


def test_tangential_deformable_drive_on_both_cores(scene):
    old, new = run_both(lambda core: tangential.build("energy/paper", velocity=0.1, deformable=True, core=core), 800)
    assert new["energy"]["contact"] > 0
    assert_round_off(old, new)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_mesh_sensitivity_on_both_cores(scene, model):
    def check(s):
        f = s["block1"].contact_force(s["block2"])[1]
        if model == "energy/body":  # P_n S_ab |grad S_ab|/S_d,ab whatever the meshes (as tests/test_cases_b.py)
            assert f == pytest.approx(mesh_sensitivity.body_level_force(), rel=1e-12)
        elif model == "energy/depth":  # the flat punch's P delta (L - delta/2) whatever the meshes
            assert f == pytest.approx(mesh_sensitivity.depth_force(), rel=1e-12)
        elif model.startswith("energy"):  # the per-pair model's flat-intrusion estimate (notes A3), within 5 %
            flat = mesh_sensitivity.flat_estimate(s.info["block2_top_edges"], s["block1"].positions()[:, 0].min())
            assert abs(f / flat - 1) < 0.05
    old, new = run_both(lambda core: mesh_sensitivity.build(model, structured=5e-3, core=core), 200,
                        contact_force("block1", "block2"), check)
    assert_prescribed(old, new)
    assert new["probe"][1] > 0


@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_collision_on_both_cores(scene, model):
    def check(s):  # no gravity, p0 = 0: conserved
        p = s["block1"].momentum() + s["block2"].momentum()
        assert np.abs(p).max() < 1e-12 * ledger.SPEED * s["block1"].mass()

    def cracks(s):
        return sorted((c["iteration"], c["mode"]) for b in s.bodies.values() for c in b.cracks())
    def build(core):
        s = ledger.build_collision(model, core=core)
        assert s.info["steps"] > 600  # the impact at ~260 steps
        return s
    old, new = run_both(build, 400, cracks, check)
    assert_round_off(old, new)
    assert len(old["probe"]) > 0 and new["probe"] == old["probe"]  # the same joints break at the same steps


@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_drop_on_both_cores(scene, model):
    # The block leaves the slab at step 313: the collider erases the two bodies' interaction and its
    # contact table with it; FDemMeshContact books the table's shear springs as friction work, as
    # the node-body law books the pairs that end (7.7e-5 J/m of 2e-3).
    old, new = run_both(lambda core: ledger.build_drop(model, core=core), 400)
    assert old["energy"]["friction"] > 0
    assert_round_off(old, new)


@pytest.mark.parametrize("mode", ["I", "II"])
def test_ledger_joint_on_both_cores_bit_for_bit(scene, mode):
    old, new = run_both(lambda core: ledger.build_joint(mode, core=core), ledger.JOINT_STEPS[mode],
                        lambda s: [(c["iteration"], c["mode"]) for c in s["pair"].cracks()])
    assert_exact(old, new)
    assert len(new["probe"]) == 1


def test_joint_compliance_on_both_cores_bit_for_bit(scene):
    def reaction(s):
        return s["square"].forces(s.info["bottom"])[:, 1].sum()
    old, new = run_both(lambda core: joint_compliance.build(L_over_h=10, core=core), 400, reaction)
    assert_exact(old, new)
    assert new["info"]["joints"] == old["info"]["joints"] > 0
    assert new["probe"] < 0  # the square, pressed from the top, pushes its rollers down


def test_joint_patch_on_both_cores_bit_for_bit_and_stable_below_its_bound(scene):
    def build(core):
        s = joint_patch.build(core=core)
        O.dt = 0.9 * s.info["time_steps"]["critical_combined"]
        s.info["e0"] = joint_patch.mechanical_energy()
        return s
    old, new = run_both(build, 400, lambda s: joint_patch.mechanical_energy())
    assert_exact(old, new)
    assert new["probe"] < 5 * new["info"]["e0"]
    assert joint_patch.grows(4 * new["info"]["time_steps"]["critical_combined"], core="arrays", steps=400)


@pytest.mark.parametrize("model", on_arrays(rock_mass.MODELS))
def test_rock_mass_on_both_cores(scene, model):
    """A 4 x 6 m rock mass of 1 m elements collapsing under gravity, friction 0.3."""
    def build(core):
        return rock_mass.build(model, mesh=1.0 / rock_mass.SIZE, size=(4.0, 6.0), mu=0.3, core=core)
    old, new = run_both(build, 300, lambda s: sum(b.momentum() for b in rock_mass.blocks(s)))
    assert new["info"]["blocks"] == old["info"]["blocks"] > 1
    assert old["energy"]["contact"] > 0
    assert_round_off(old, new)
    # the blocks fall: their momentum points down
    assert new["probe"][1] < 0


@pytest.mark.parametrize("model", on_arrays(vaiont.MODELS))
def test_vaiont_on_both_cores_with_the_base_friction(scene, model):
    """The quick build (573 one-triangle rocks: node bodies, or the pieces of one group) sliding for
    300 steps from rest. With one coefficient everywhere (the base-friction runner off: 0.15) the two
    cores agree to round-off. With 0.20 on the base the array core sets it on the slide-base pair,
    which every element pair takes at once, where the node-body runner sets it on each real contact
    after its first step (and a new one up to FRICTION_EVERY steps late): the slide's momentum and
    kinetic energy then differ between the cores by that lag, far less than the base friction's own
    effect, which slows the slide."""
    def build(friction):
        def build_core(core):
            s = vaiont.build(model, mesh=4.0, core=core)
            next(e for e in O.engines if e.label == "baseFriction").dead = not friction
            return s
        return build_core

    def momentum(s):
        return vaiont.rock_masses(s) @ vaiont.rock_velocities(s)

    def base_pair(s):
        if s.info["core"] == "arrays":
            assert O.interactions[s["slide"].body_id, s["base"].body_id].phys.friction == vaiont.MU_BASE
            assert vaiont.base_friction(s) == 0  # the pair persisted: set once, after the first step
    old, new = run_both(build(False), 300, momentum)
    assert_round_off(old, new)
    assert old["energy"]["friction"] > 0 and np.abs(new["v"]).max() > 0.1  # it slides, with friction
    on_old, on_new = run_both(build(True), 300, momentum, base_pair)
    assert np.linalg.norm(on_new["probe"] - on_old["probe"]) < 0.05 * np.linalg.norm(on_new["probe"] - new["probe"])
    kinetic = [r["energy"]["kinetic"] for r in (new, on_old, on_new)]
    assert abs(kinetic[2] - kinetic[1]) < 0.05 * (kinetic[0] - kinetic[2])
    assert kinetic[2] < 0.99 * kinetic[0]


@pytest.mark.parametrize("build", [collision.build, incline.build, resting.build])
def test_cases_build_the_polyhedra_models_on_either_core(scene, build):
    """The polyhedra models are YADE's own rigid prisms, which no core holds (fdem.cases.check_core):
    core='arrays' builds the scene core='bodies' builds, with no FDEM body in it; a bad core is refused."""
    shapes = {}
    for core in fdem.scene.CORES:
        O.reset()
        build("polyhedra", core=core)
        shapes[core] = sorted(type(b.shape).__name__ for b in O.bodies)
    assert shapes["arrays"] == shapes["bodies"] and "Polyhedra" in shapes["arrays"]
    assert not {"FDemMesh", "FDemTriangle", "FDemNode"} & set(shapes["arrays"])
    with pytest.raises(ValueError, match="'tubes'"):
        build("polyhedra", core="tubes")


def test_check_core_names_a_bad_core(scene):
    with pytest.raises(ValueError, match="'tubes'"):
        cases.check_core("energy/paper", "tubes")
