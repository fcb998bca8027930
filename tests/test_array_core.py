# The array core (fdem.add_body: one YADE body whose FDemMesh holds the nodes and elements, stepped
# by FDemMeshStep): the ledger, independence of the number of threads, save/load, diagnostics,
# damping, contact between array bodies, what it refuses.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from yade import O  # noqa: E402
from thread_runs import run_with_threads  # noqa: E402

STEPS = 400


def build(pattern="delaunay", gravity=(0.0, -9.81), damping=2e3, half_step_start=False):
    """A 20 x 10 mm block of 1.5 mm elements, swinging and stretching under gravity, its left edge
    held and its top-right corner driven at a prescribed velocity: every part of the step (element
    law with viscosity, prescribed DOFs, gravity, boundary work) is exercised."""
    rock = fdem.material(young=10e9, poisson=0.3, density=2500, damping=damping)
    mesh = fdem.mesh.rectangle(0.02, 0.01, 0.0015, pattern=pattern)
    block = fdem.add_body(mesh, rock, velocity=(0.3, -0.2))
    block.fix(block.nodes_where(lambda x, y: x < 1e-9))
    block.set_velocity((0.0, 0.4), block.nodes_where(lambda x, y: (x > 0.02 - 1e-9) & (y > 0.01 - 1e-9)), axes="y")
    O.engines = fdem.engines(contact=None, gravity=gravity, dt="auto", half_step_start=half_step_start)
    return block


def state(block):
    return {"x": block.positions(), "v": block.velocities(), "stress": block.stresses(),
            "strain": block.strain_energy(), "energy": fdem.energy()}


def test_array_core_ledger_closes_to_second_order_in_dt(scene):
    """total + dissipated - boundary_work is conserved to O(dt^2): halving dt cuts the drift ~4x."""
    drift = []
    for scale in (1.0, 0.5):
        O.reset()
        block = build()
        O.dt *= scale
        e0 = fdem.energy()
        balance0 = e0["total"] + e0["dissipated"] - e0["boundary_work"]
        span = []
        for _ in range(10):
            fdem.run(int(round(40 / scale)))
            e = fdem.energy()
            span.append(e["total"] + e["dissipated"] - e["boundary_work"] - balance0)
        scale_energy = max(abs(e["boundary_work"]), e["kinetic"], e0["kinetic"])
        drift.append(np.abs(span).max() / scale_energy)
        assert block.strain_energy() > 0
    assert drift[0] < 1e-3
    assert 3.0 < drift[0] / drift[1] < 5.0, drift


def test_array_core_does_not_depend_on_the_number_of_threads(scene):
    """Forces are gathered per node in a fixed order, so 2 threads give the 1-thread run bit for bit."""
    body = ("import fdem, test_array_core as t\n"
            "block = t.build()\nfdem.run(t.STEPS)\n"
            "result({'x': block.positions().tolist(), 'v': block.velocities().tolist(), 'energy': fdem.energy()})\n")
    one, two = (run_with_threads(body, n) for n in (1, 2))
    assert one["x"] == two["x"]
    assert one["v"] == two["v"]
    assert one["energy"] == two["energy"]


def test_saved_and_loaded_array_scene_continues_the_same_trajectory(scene, tmp_path):
    block = build()
    fdem.run(STEPS // 2)
    path = str(tmp_path / "scene.yade.gz")
    O.save(path)
    fdem.run(STEPS // 2)
    straight = state(block)
    O.load(path)
    fdem.run(STEPS // 2)
    resumed = state(block)
    np.testing.assert_array_equal(resumed["x"], straight["x"])
    np.testing.assert_array_equal(resumed["v"], straight["v"])
    assert resumed["energy"] == straight["energy"]


def test_array_body_diagnostics_are_the_sums_over_its_nodes(scene):
    """mass rho A, and the centroid, momentum and kinetic energy of the lumped node masses."""
    block = build()
    fdem.run(50)
    m, x, v = block.masses(), block.positions(), block.velocities()
    assert block.mass() == pytest.approx(2500 * 0.02 * 0.01, rel=1e-14)
    assert m.sum() == pytest.approx(block.mass(), rel=1e-14)
    np.testing.assert_allclose(block.centroid(), m @ x / m.sum(), rtol=1e-14)
    np.testing.assert_allclose(block.momentum(), m @ v, rtol=1e-14)
    assert block.kinetic_energy() == pytest.approx(0.5 * m @ (v ** 2).sum(axis=1), rel=1e-14)
    assert not block.fixed
    assert block.nodes_where(lambda x, y: y < 0.005) == [int(i) for i in np.flatnonzero(block.reference_nodes[:, 1] < 0.005)]


def damped(damping, damp_gravity):
    """The block of :func:`build`, without viscosity, under NewtonIntegrator's numerical damping:
    the damping's energy entry and the kinetic energy after STEPS."""
    O.reset()
    block = build(damping=0.0)
    newton = fdem.engine("newton")
    newton.damping, newton.dampGravity = damping, damp_gravity
    fdem.run(STEPS)
    return O.energy["nonviscDamp"] if damping else 0.0, block.kinetic_energy()


@pytest.mark.parametrize("damp_gravity", [True, False])
def test_numerical_damping_takes_out_the_kinetic_energy_on_arrays(scene, damp_gravity):
    new, free = damped(0.4, damp_gravity), damped(0.0, damp_gravity)
    assert new[0] > 0  # its energy entry
    assert new[1] < 0.5 * free[1]  # it took out most of the swinging block's kinetic energy


def test_a_step_over_the_critical_one_stops_the_run(scene):
    rock = fdem.material(young=10e9, poisson=0.3, density=2500)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.002), rock)
    O.engines = fdem.engines(contact=None)
    O.dt = 1.0
    with pytest.raises(RuntimeError, match="exceeds the critical step"):
        fdem.run(1)


def test_inconsistent_or_inverted_arrays_stop_the_run_with_the_element_named(scene):
    block = build()
    with pytest.raises(ValueError, match="expected int32"):
        block.shape.setArray("prescribed", np.zeros(3))
    with pytest.raises(ValueError, match="whole number of records"):
        block.shape.setArray("pos", np.zeros(3))
    x = block.positions().copy()
    t = block.triangles[7]
    x[t[0]], x[t[1]] = x[t[1]].copy(), x[t[0]].copy()  # turn element 7 inside out
    block.shape.setArray("pos", x)
    with pytest.raises(RuntimeError, match=r"element 7 .* has J = A/A0 = -"):
        fdem.run(1)
    block.shape.setArray("mass", block.masses()[:-1])
    with pytest.raises(ValueError, match="node arrays differ in length"):
        fdem.run(1)


def collide(friction=0.3, distribution="variational", gap=0.05e-3, contact="energy"):
    """Paper 3.1's blocks (10 mm, 1 mm elements, E 30 GPa, P_n = P_s = 90 GPa, eta 9e3), here with
    friction, ``gap`` [m] apart, meeting off-centre and obliquely at 5 m/s: contact, sticking and slip."""
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, damping=9e3, normal_penalty=90e9, shear_penalty=90e9,
                         friction=friction)
    a = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.001), rock, velocity=(5.0, 1.0))
    b = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.001, origin=(0.01 + gap, 0.003)), rock, velocity=(0.0, -1.0))
    O.engines = fdem.engines(contact=contact, dt="auto", distribution=distribution)
    return a, b


CONTACTS = [("energy", "variational"), ("energy", "paper"), ("munjiza", "variational")]


def collided(contact, distribution):
    """The blocks of :func:`collide` after 1600 steps: positions, velocities, momentum change, ledger
    and the largest contact energy on the way."""
    O.reset()
    a, b = collide(distribution=distribution, contact=contact)
    p0 = a.momentum() + b.momentum()
    peak = [0.0]

    def watch():
        peak[0] = max(peak[0], fdem.energy()["contact"])

    fdem.run(1600, every=20, callback=watch)
    return {"x": np.vstack([a.positions(), b.positions()]), "v": np.vstack([a.velocities(), b.velocities()]),
            "p": a.momentum() + b.momentum() - p0, "energy": fdem.energy(), "peak": peak[0]}


@pytest.mark.parametrize("contact, distribution", CONTACTS)
def test_array_contact_keeps_momentum_through_impact_sticking_and_slip(scene, contact, distribution):
    new = collided(contact, distribution)
    assert new["peak"] > 1e-3 * 0.5 * 2700 * 1e-4 * 26  # the blocks met: contact energy of a fair part of the kinetic
    assert new["energy"]["friction"] > 0  # and slid
    assert np.abs(new["p"]).max() < 1e-15 * 2700 * 2e-4 * 5  # momentum kept to round-off


def test_a_pair_of_array_bodies_takes_its_own_friction_coefficient(scene):
    runs = []
    for friction, own in ((0.0, None), (0.3, 0.0)):
        O.reset()
        a, b = collide(friction=friction)

        def set_own():  # FDemMeshPair.friction over the materials' 0.3, on the pair the collider made
            for I in O.interactions.withBodyAll(a.body_id):
                I.phys.friction = own

        # the interaction of the two bodies comes and goes with their boxes before they meet; a new
        # one steps with the materials' friction until this sets it, before any element pair touches
        fdem.run(1600, every=1, callback=set_own if own is not None else None)
        runs.append((np.vstack([a.positions(), b.positions()]), fdem.energy()))
    (x0, e0), (x1, e1) = runs
    np.testing.assert_array_equal(x1, x0)  # exactly the frictionless materials' run
    assert e1 == e0  # (with the materials' 0.3 the blocks slide: friction work > 0, the test above)


@pytest.mark.parametrize("apart", [True, False])
def test_a_contact_table_erased_with_its_interaction_books_its_springs(scene, apart):
    a, b = collide()
    fdem.run(800)  # the blocks in contact, sticking and slipping
    springs = sum(fdem.engine("mesh_contact").heldSpringEnergy)
    assert springs > 0
    before = fdem.energy()["friction"]
    O.interactions.erase(a.body_id, b.body_id)  # its table, with the pairs' shear springs, goes with it
    if apart:  # nothing else happens in the step: b is taken away
        b.shape.setArray("pos", np.ascontiguousarray(b.positions() + (1.0, 0.0)))
    fdem.run(1)
    booked = fdem.energy()["friction"] - before
    if apart:
        assert booked == pytest.approx(springs, rel=1e-12)
    else:  # the collider pairs the bodies again at once: a new table, whose pairs' shear starts from zero
        assert booked >= springs * (1 - 1e-12)  # the old springs and the new table's slip work (>= 0)


def test_array_bodies_meet_while_newton_moves_a_sphere_elsewhere(scene):
    """A YADE sphere moving far away makes the collider run only when the bodies it integrates have
    moved past the sweep distance; the meshes' nodes, which it does not see, must still trigger it,
    or the approaching blocks would never be paired and would pass through each other."""
    from yade import utils
    runs = {}
    for with_sphere in (False, True):
        O.reset()
        a, b = collide(gap=1e-3)  # 10 sweep distances: the bodies' first bounds do not meet
        if with_sphere:
            O.bodies.append(utils.sphere((1.0, 1.0, 0.0), 0.01))
            O.bodies[-1].state.vel = (0.01, 0.0, 0.0)
        fdem.run(12000)
        runs[with_sphere] = (np.vstack([a.positions(), b.positions()]), fdem.energy()["friction"])
    assert runs[False][1] > 0  # the blocks met and slid
    np.testing.assert_array_equal(runs[True][0], runs[False][0])
    assert runs[True][1] == runs[False][1]


def test_array_contact_force_is_the_resultant_and_opposite_on_the_other_body(scene):
    a, b = collide()
    fdem.run(700)  # in contact
    f = a.contact_force(b)
    assert np.linalg.norm(f) > 1e3  # N/m: the blocks press on each other
    np.testing.assert_allclose(a.contact_force(), f, rtol=0, atol=1e-12 * np.linalg.norm(f))
    np.testing.assert_allclose(b.contact_force(a), -f, rtol=0, atol=1e-12 * np.linalg.norm(f))
    np.testing.assert_allclose(a.resultant_force(), f, rtol=0, atol=1e-9 * np.linalg.norm(f))  # elements cancel
    assert isinstance(a, fdem.body.Body)
