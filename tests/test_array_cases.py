# The cases of fdem.cases built on the array core (core='arrays'), a few hundred steps at small size:
# the case's own physics where it is cheap (runs='arrays'), and the same scene against the node-body
# core (core='bodies', runs='both': positions, velocities, contact forces and every ledger entry; the
# record of agreement, deleted with that core).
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


#: 'arrays': the case on the array core alone; 'both': against the node-body core too (delete with it)
RUNS = ["arrays", "both"]


def run_on(core, build, steps, probe=None, check=None):
    """Build the scene with ``build(core)``, run ``steps``, call ``check(scene)`` (the case's
    physics); positions and velocities of every body stacked, the ledger, ``probe(scene)`` and the
    scene's info."""
    scene = build(core)
    assert scene.info.get("core", core) == core
    fdem.run(steps)
    bodies = list(scene.bodies.values())
    out = {"x": np.vstack([b.positions() for b in bodies]), "v": np.vstack([b.velocities() for b in bodies]),
           "energy": fdem.energy(), "probe": probe(scene) if probe else None, "info": scene.info, "dt": O.dt}
    if check:
        check(scene)
    return out


def run_both(build, steps, probe=None, check=None):
    """:func:`run_on` for each core: (node bodies, arrays), ``check`` on both."""
    return tuple(run_on(core, build, steps, probe, check) for core in ("bodies", "arrays"))


def run(runs, build, steps, probe=None, check=None):
    """(None, the array run) for ``runs`` 'arrays', (the node-body run, the array run) for 'both'."""
    return (None, run_on("arrays", build, steps, probe, check)) if runs == "arrays" else run_both(build, steps, probe, check)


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


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_collision_conserves_momentum(scene, model, runs):
    def build(core):
        return collision.build(model, gap=2e-6, core=core)  # they meet after ~70 steps
    p0 = collision.block_mass() * collision.V0

    def check(s):
        assert s["block2"].velocity()[0] > 0.01 * collision.V0  # the impact happened
        p = s["block1"].momentum() + s["block2"].momentum()  # frictionless, no gravity: conserved
        assert abs(p[0] - p0) < 1e-12 * p0 and abs(p[1]) < 1e-12 * p0
    old, new = run(runs, build, 600, check=check)
    if old is not None:
        assert_round_off(old, new)


@pytest.mark.parametrize("runs", RUNS)
def test_elastic_bar_exchanges_kinetic_and_strain_energy(scene, runs):
    old, new = run(runs, lambda core: elastic_bar.build("energy/paper", mesh=2.0, core=core), 400,
                   lambda s: s["bar"].mass())
    if old is not None:
        assert_exact(old, new)  # bit for bit
    # undamped: kinetic and strain energy exchange, their sum stays the initial kinetic energy
    e = new["energy"]
    k0 = 0.5 * new["probe"] * elastic_bar.V0 ** 2 / 2  # v0 cos(pi x / L) averaged over the bar
    assert e["strain"] > 0.1 * k0
    assert abs(e["kinetic"] + e["strain"] - k0) < 0.02 * k0


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_resting_block_stays_put(scene, model, runs):
    def check(s):  # it settles by its penalty and elastic compression only, ~ m g / P_n
        assert np.abs(s["block"].positions() - s["block"].reference_nodes).max() < 1e-9
    old, new = run(runs, lambda core: resting.build(model, core=core), 400, check=check)
    if old is not None:
        assert_round_off(old, new)


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_incline_slides(scene, model, runs):
    steps = 400
    def check(s):
        v = s["block"].velocity() @ incline.TANGENT  # down the slope, a t (Eq. 34)
        a_t = incline.velocity(incline.MU, steps * s.dt)
        assert 0.5 * a_t < v < 1.5 * a_t
    old, new = run(runs, lambda core: incline.build(model, height=incline.HEIGHT_QUICK, core=core), steps, check=check)
    if old is not None:
        assert_round_off(old, new)


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_normal_direction(scene, model, runs):
    def build(core):
        return normal_direction.build(model, velocity=10 * normal_direction.V0, duration=normal_direction.DURATION / 10,
                                      core=core)
    old, new = run(runs, build, 200, contact_force("block1", "block2"))
    if old is not None:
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


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_tangential_force_is_zero_under_a_normal_approach(scene, model, runs):
    old, new = run(runs, lambda core: tangential.build(model, velocity=0.1, core=core), 800,
                   contact_force("block1", "block2"))
    if old is not None:
        assert_prescribed(old, new)
    f = new["probe"]
    assert f[1] > 0
    if model.startswith("energy"):  # zero but for the round-off of the overlap's geometry, eps |x| / depth ~ 4e-13
        assert abs(f[0]) < 1e-12 * f[1]  # (Munjiza's edge slides make one: the paper's Fig. 10)


# compares the cores only: delete with the node-body core
def test_tangential_deformable_drive_on_both_cores(scene):
    old, new = run_both(lambda core: tangential.build("energy/paper", velocity=0.1, deformable=True, core=core), 800)
    assert new["energy"]["contact"] > 0
    assert_round_off(old, new)


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_mesh_sensitivity(scene, model, runs):
    def check(s):
        f = s["block1"].contact_force(s["block2"])[1]
        if model == "energy/body":  # P_n S_ab |grad S_ab|/S_d,ab whatever the meshes (as tests/test_cases_b.py)
            assert f == pytest.approx(mesh_sensitivity.body_level_force(), rel=1e-12)
        elif model == "energy/depth":  # the flat punch's P delta (L - delta/2) whatever the meshes
            assert f == pytest.approx(mesh_sensitivity.depth_force(), rel=1e-12)
        elif model.startswith("energy"):  # the per-pair model's flat-intrusion estimate (notes A3), within 5 %
            flat = mesh_sensitivity.flat_estimate(s.info["block2_top_edges"], s["block1"].positions()[:, 0].min())
            assert abs(f / flat - 1) < 0.05
    old, new = run(runs, lambda core: mesh_sensitivity.build(model, structured=5e-3, core=core), 200,
                   contact_force("block1", "block2"), check)
    if old is not None:
        assert_prescribed(old, new)
    assert new["probe"][1] > 0


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_collision_breaks_joints_and_keeps_momentum(scene, model, runs):
    def check(s):  # no gravity, p0 = 0: conserved
        p = s["block1"].momentum() + s["block2"].momentum()
        assert np.abs(p).max() < 1e-12 * ledger.SPEED * s["block1"].mass()

    def cracks(s):
        return sorted((c["iteration"], c["mode"]) for b in s.bodies.values() for c in b.cracks())
    def build(core):
        s = ledger.build_collision(model, core=core)
        assert s.info["steps"] > 600  # the impact at ~260 steps
        return s
    old, new = run(runs, build, 400, cracks, check)
    assert len(new["probe"]) > 0
    if old is not None:
        assert_round_off(old, new)
        assert new["probe"] == old["probe"]  # the same joints break at the same steps


# compares the cores only: delete with the node-body core
@pytest.mark.parametrize("model", on_arrays(ledger.MODELS))
def test_ledger_drop_on_both_cores(scene, model):
    # The block leaves the slab at step 313: the collider erases the two bodies' interaction and its
    # contact table with it; FDemMeshContact books the table's shear springs as friction work, as
    # the node-body law books the pairs that end (7.7e-5 J/m of 2e-3).
    old, new = run_both(lambda core: ledger.build_drop(model, core=core), 400)
    assert old["energy"]["friction"] > 0
    assert_round_off(old, new)


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("mode", ["I", "II"])
def test_ledger_joint_breaks_once(scene, mode, runs):
    old, new = run(runs, lambda core: ledger.build_joint(mode, core=core), ledger.JOINT_STEPS[mode],
                   lambda s: [(c["iteration"], c["mode"]) for c in s["pair"].cracks()])
    if old is not None:
        assert_exact(old, new)  # bit for bit
    assert len(new["probe"]) == 1


@pytest.mark.parametrize("runs", RUNS)
def test_joint_compliance_square_pushes_its_rollers_down(scene, runs):
    def reaction(s):
        return s["square"].forces(s.info["bottom"])[:, 1].sum()
    old, new = run(runs, lambda core: joint_compliance.build(L_over_h=10, core=core), 400, reaction)
    if old is not None:
        assert_exact(old, new)  # bit for bit
        assert new["info"]["joints"] == old["info"]["joints"]
    assert new["info"]["joints"] > 0
    assert new["probe"] < 0  # the square, pressed from the top, pushes its rollers down


@pytest.mark.parametrize("runs", RUNS)
def test_joint_patch_is_stable_below_its_bound(scene, runs):
    def build(core):
        s = joint_patch.build(core=core)
        O.dt = 0.9 * s.info["time_steps"]["critical_combined"]
        s.info["e0"] = joint_patch.mechanical_energy()
        return s
    old, new = run(runs, build, 400, lambda s: joint_patch.mechanical_energy())
    if old is not None:
        assert_exact(old, new)  # bit for bit
    assert new["probe"] < 5 * new["info"]["e0"]
    assert joint_patch.grows(4 * new["info"]["time_steps"]["critical_combined"], core="arrays", steps=400)


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", on_arrays(rock_mass.MODELS))
def test_rock_mass_falls(scene, model, runs):
    """A 4 x 6 m rock mass of 1 m elements collapsing under gravity, friction 0.3."""
    def build(core):
        return rock_mass.build(model, mesh=1.0 / rock_mass.SIZE, size=(4.0, 6.0), mu=0.3, core=core)
    old, new = run(runs, build, 300, lambda s: sum(b.momentum() for b in rock_mass.blocks(s)))
    assert new["info"]["blocks"] > 1
    assert new["energy"]["contact"] > 0
    if old is not None:
        assert new["info"]["blocks"] == old["info"]["blocks"]
        assert_round_off(old, new)
    # the blocks fall: their momentum points down
    assert new["probe"][1] < 0


@pytest.mark.parametrize("runs", RUNS)
@pytest.mark.parametrize("model", on_arrays(vaiont.MODELS))
def test_vaiont_base_friction_slows_the_slide(scene, model, runs):
    """The quick build (573 one-triangle rocks: the pieces of one group, or node bodies) sliding for
    300 steps from rest; with 0.20 on the base (the base-friction runner) against 0.15 everywhere (the
    runner off), the array core sets it on the slide-base pair, which every element pair takes at once.
    Against node bodies: with one coefficient everywhere the two cores agree to round-off. With 0.20
    on the base, where the node-body runner sets it on each real contact after its first step (and a
    new one up to FRICTION_EVERY steps late), the slide's momentum and kinetic energy differ between
    the cores by that lag, far less than the base friction's own effect, which slows the slide."""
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
    old, new = run(runs, build(False), 300, momentum)
    if old is not None:
        assert_round_off(old, new)
    assert new["energy"]["friction"] > 0 and np.abs(new["v"]).max() > 0.1  # it slides, with friction
    on_old, on_new = run(runs, build(True), 300, momentum, base_pair)
    kinetic = [r["energy"]["kinetic"] for r in (new, on_old or on_new, on_new)]
    if on_old is not None:
        assert np.linalg.norm(on_new["probe"] - on_old["probe"]) < 0.05 * np.linalg.norm(on_new["probe"] - new["probe"])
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
