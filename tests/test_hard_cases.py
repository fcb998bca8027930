"""Hard cases of the contact in a running scene: fast corner-first impacts (the default nodal
distribution), impacts fast for the step, deep penetration, element inversion, a collision far from
the origin, a long rest, save/load in contact, and one against two threads."""
import math
import os

import numpy as np
import pytest
from thread_runs import run_with_threads

fdem = pytest.importorskip("fdem")

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _rock(**kw):
    return fdem.material(young=30e9, poisson=0.25, density=2700, **kw)


def _corner_block(v, origin=(0.0, 0.0), angle=math.pi / 4 + 0.1, gap=2e-4, friction=0.0):
    """A 10 mm square block turned so that a corner points down, its lowest corner ``gap`` above
    the top of a 40 x 10 mm slab (free, not fixed), falling at v m/s; both meshed at 2.5 mm."""
    x0, y0 = origin
    m = fdem.mesh.rectangle(0.01, 0.01, 0.0025).translated(-0.005, -0.005).rotated(angle)
    m = m.translated(x0, y0 + gap - m.nodes[:, 1].min())
    block = fdem.add_body(m, _rock(friction=friction), velocity=(0, -v))
    slab = fdem.add_body(fdem.mesh.rectangle(0.04, 0.01, 0.0025, origin=(x0 - 0.02, y0 - 0.01)), _rock(friction=friction))
    return block, slab


def _ledger():
    e = fdem.energy()
    return e["total"] + e["dissipated"] - e["boundary_work"]


def _corner_impact(scene, duration=4e-5, **engine_options):
    scene.reset()
    block, slab = _corner_block(50.0)
    scene.engines = fdem.engines(contact="energy", dt="auto", **engine_options)
    ledger, touching = [], []
    fdem.run(int(round(duration / scene.dt)), 1,
             lambda: (ledger.append(_ledger()), touching.append(len(block.contact_elements(slab)[0]) > 0)))
    ledger = np.array(ledger)
    return block, slab, np.abs(ledger - ledger[0]).max() / ledger[0], touching


def test_default_distribution_conserves_energy_in_a_corner_first_impact(scene):
    """fdem.engines(contact='energy') is the variational distribution: its nodal forces are the
    gradient of the contact potential, so the ledger closes to the integrator's O(dt^2) even while
    the corner crushes into the slab and the block bounces back at 15 m/s (measured 1.12e-5 of the
    energy at dt = 'auto', 2.81e-6 at dt/2). The paper's scheme, one flag away, does work of its own
    on the deforming triangles whatever the step (measured 4.752e-3 at dt = 'auto', 4.754e-3 at dt/2)."""
    block, slab, drift, touching = _corner_impact(scene)
    assert any(touching) and block.velocity()[1] > 10, "the block must have hit the slab and bounced"
    assert drift < 2e-5  # measured 1.12e-5: the integrator's O(dt^2) error of the stiff contact
    block, slab, paper, touching = _corner_impact(scene, distribution="paper")
    assert any(touching) and block.velocity()[1] > 10
    # measured 4.75e-3, the same at dt/2 to 4 digits: the scheme's own work, not the integrator's;
    # the bounds leave a factor 2 either way for another mesh rounding, not for a fix of the scheme
    assert 2.4e-3 < paper < 9.5e-3
    assert paper > 100 * drift


def _head_on(scene, x0=0.0, v=0.5, steps=8000):
    """Block a (10 mm, cross pattern, P_n = 90 GPa) at v m/s along x into block b at rest (2 mm
    higher), both moved by x0 along x; dt = 1e-8 s, ``steps`` steps."""
    mat = _rock(normal_penalty=90e9)
    m1 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(x0, 0.0))
    m2 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(x0 + 0.01002, 0.002))
    a = fdem.add_body(m1, mat, velocity=(v, 0))
    b = fdem.add_body(m2, mat)
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 1e-8
    fdem.run(steps)
    return a, b


def test_collision_far_from_the_origin_exchanges_the_same_momentum(scene):
    """The same collision at x = 0 and moved by x0. The momentum exchanged differs by about
    1e5 ulp(x0)/h (measured after the impact, h = 2.5 mm: 1.4e-8 at x0 = 1 m, 5.3e-7 at 1e2 m,
    5.17e-5 at 1e4 m): the rounding of the coordinates (ulp(1e4) = 1.8e-12 m) against the contact's
    penetration, ~1e-5 h here, which sets the force. The bounds are twice the measured."""
    a, b = _head_on(scene, steps=20000)
    near = b.momentum().copy()
    assert near[0] > 0.1 and len(a.contact_elements(b)[0]) == 0, "collided and separated"
    for x0, bound in ((1.0, 3e-8), (1e4, 1e-4)):
        scene.reset()
        a, b = _head_on(scene, x0=x0, steps=20000)
        assert np.abs(b.momentum() - near).max() <= bound * np.abs(near).max(), x0


def test_block_resting_on_a_slab_does_not_drift(scene):
    """The resting case (paper 3.2's block, damped, on a fixed slab under gravity) settles for 20000
    steps, then rests for 50000 (3 ms): measured over 1e5 steps, its centroid did not move at all
    (0.0 to the bit; residual velocities 5e-13 m/s) and the contact force stayed m g to 4.3e-8.
    Bounds: 1e-12 m (2e-10 of the block, what those residual velocities could move it in 3 ms) and
    1e-7 of m g (twice the measured)."""
    from fdem.cases import resting
    built = resting.build("energy/variational")
    block = built["block"]
    weight = block.mass() * 9.8
    fdem.run(20000)
    c0 = block.centroid().copy()
    forces = []
    fdem.run(50000, 1000, lambda: forces.append(block.contact_force()[1]))
    assert np.abs(block.centroid() - c0).max() < 1e-12
    assert np.abs(np.array(forces) / weight - 1).max() < 1e-7


def test_save_load_in_contact_resumes_bit_for_bit(scene, tmp_path):
    """Saved while the corner is in the slab (interactions with overlap and, friction 0.3, loaded
    shear springs), the loaded run gives the same positions, velocities and ledger (shear
    energy included) as the straight run, bit for bit."""
    block, slab = _corner_block(50.0, friction=0.3)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.record_pairs()  # the pairs' shear forces
    steps = int(round(1.5e-5 / scene.dt))  # mid-impact
    fdem.run(steps)
    assert np.any(block.contact_pairs(slab)["shear_force"] != 0), "save in contact, shear loaded"
    path = str(tmp_path / "contact.yade.gz")
    scene.save(path)
    fdem.run(100)
    straight = (block.positions(), block.velocities(), slab.positions(), fdem.energy())
    scene.load(path)
    fdem.run(100)
    resumed = (block.positions(), block.velocities(), slab.positions(), fdem.energy())
    for s, r in zip(straight[:3], resumed[:3]):
        np.testing.assert_array_equal(r, s)
    assert resumed[3] == straight[3]


_THREADS_SCRIPT = """
import fdem
import test_hard_cases as h
block, slab = h._corner_block(50.0)
O.engines = fdem.engines(contact="energy", dt="auto")
fdem.run(int(round(2e-5 / O.dt)))
result(dict(pos=block.positions().tolist(), vel=block.velocities().tolist(), slab=slab.positions().tolist(),
            ledger=fdem.energy()))
"""


def test_one_and_two_threads_give_the_same_impact():
    """The corner impact (357 steps, mid-contact) with OMP_NUM_THREADS = 1 and 2, each in its own
    process (scripts/yade-fdem --python; O.numThreads has no setter in yade 2023.02a). Not bit for bit:
    two threads add the nodal forces in another order. Measured differences: positions 5.5e-18 m
    (4e-16 of their size), velocities 1.6e-11 m/s (6e-13 of 28 m/s), ledger 3e-15. The bounds,
    100x those, still catch a race, whose errors are of the forces' own size."""
    one, two = run_with_threads(_THREADS_SCRIPT, 1), run_with_threads(_THREADS_SCRIPT, 2)
    for key, rel in (("pos", 4e-14), ("slab", 4e-14), ("vel", 6e-11)):
        a, b = np.array(one[key]), np.array(two[key])
        assert np.abs(a - b).max() <= rel * np.abs(a).max(), key
    for key, value in one["ledger"].items():
        assert abs(two["ledger"][key] - value) <= 3e-13 * one["ledger"]["total"], key


@pytest.mark.parametrize("depth", [0.1, 0.5, 0.9, 0.99])
def test_deep_penetration_gives_finite_separating_forces(scene, depth):
    """Block a overlaps block b (both 10 mm squares, b offset by 2 mm in y) by ``depth`` of its
    width: after one step the contact forces are finite, push a to -x and b to +x, and balance."""
    mat = _rock()
    a = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), mat)
    b = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, origin=(0.01 * (1 - depth), 0.002)), mat)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.allow_initial_overlap()  # the penetration under test
    fdem.run(1)
    fa, fb = a.contact_force(b), b.contact_force(a)
    assert np.isfinite(fa).all() and np.isfinite(fb).all()
    assert fa[0] < 0 and fb[0] > 0, (fa, fb)
    if depth <= 0.9:  # mostly along x (measured |F_y/F_x| = 0.31-0.37: the 2 mm offset corners)
        assert abs(fa[1]) < 0.5 * abs(fa[0])
    np.testing.assert_allclose(fa, -fb, rtol=0, atol=1e-12 * abs(fa[0]))
    assert np.isfinite(a.forces()).all() and np.isfinite(b.forces()).all()


@pytest.mark.parametrize("grouped", [False, True])
def test_element_inversion_stops_the_run_naming_the_element(scene, grouped):
    """A node driven through the opposite edge of its triangle (a sliver, then inverted): the run
    stops with an error naming the element (its index, nodes, body and, in a group, piece), before
    any NaN reaches the state."""
    mat = fdem.material(young=1e6, poisson=0.25, density=1000)
    sliver = fdem.mesh.Mesh([[0, 0], [1, 0], [0.5, 1], [1.5, 1]], [[0, 1, 2], [1, 3, 2]])
    if grouped:  # the same mesh as piece 1 of a group, after a triangle of its own: element 1, nodes 3 ..
        body = fdem.add_group([fdem.mesh.Mesh([[-3, 0], [-2, 0], [-3, 1]], [[0, 1, 2]]), sliver], mat)
    else:
        body = fdem.add_body(sliver, mat)
    first = 3 if grouped else 0
    scene.engines = fdem.engines(dt="auto")
    body.fix([first, first + 1])  # the base of the sliver's first triangle held
    body.set_velocity((0, -1.0 / (20 * scene.dt)), [first + 2])  # its apex prescribed: through the base in ~20 steps
    # the first triangle inverts (the second, node 2 going down, would at y < -1)
    named = (rf"element {first // 3} \(nodes {first}, {first + 1}, {first + 2}{'; piece 1' if grouped else ''}\) "
             rf"of mesh body #{body.body_id} \(discrete body {body.index}\) has J = A/A0")
    with pytest.raises(RuntimeError, match=named):
        fdem.run(200)
    assert np.isfinite(body.positions()).all()


def _thin_slab(scene, v, thickness, slab_material):
    """A 5 mm rock block (2.5 mm elements) at v m/s onto a fixed 10 mm slab ``thickness`` thick,
    meshed with elements as thick as the slab; dt = 'auto'."""
    rock = _rock()
    block = fdem.add_body(fdem.mesh.rectangle(0.005, 0.005, 0.0025), rock, velocity=(0, -v))
    fdem.add_body(fdem.mesh.rectangle(0.01, thickness, thickness, origin=(-0.0025, -thickness - 1e-6), pattern="diagonal"),
                  slab_material, fixed=True)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    return block, int(4 * (thickness + 0.005) / (v * scene.dt)) + 50


@pytest.mark.parametrize("v, thickness, soft", [(500, 1e-5, True), (100, 1e-5, True), (500, 2e-4, False)])
def test_fast_block_does_not_tunnel_silently_through_a_thin_slab(scene, v, thickness, soft):
    """Measured without the check: a rock block at 100 or 500 m/s passes through a fixed 10 um
    rubber film (dt = 'auto' = 3.2e-8 s, 3.2 and 16 um per step) and at 500 m/s through a fixed
    0.2 mm rock slab (3 um per step), keeping its speed (-100, -500, -465 m/s): the slab's small
    triangles end up wholly inside the block's, where grad S = 0 and the contact has no force.
    fdem.run now stops at the first such pair and names it; with allow_contained=True the run goes
    on as before and the block does come out below the slab (which documents the failure)."""
    slab = fdem.material(young=1e6, poisson=0.25, density=1000) if soft else _rock()
    block, steps = _thin_slab(scene, v, thickness, slab)
    with pytest.raises(RuntimeError, match=r"wholly inside.*tunnelling"):
        fdem.run(steps)
    assert block.positions()[:, 1].min() > -thickness - 0.0025  # stopped in the slab, not below it
    if v == 500:  # (the 100 m/s run takes 5x the steps)
        fdem.run(steps, allow_contained=True)
        assert block.positions()[:, 1].max() < -thickness  # through: what the check prevents


def test_fast_block_bounces_off_a_slab_thick_for_the_step(scene):
    """At 100 m/s on the fixed 0.2 mm rock slab (0.6 um per step) the contact holds: the block
    bounces (measured +82.5 m/s) with no contained pair."""
    block, steps = _thin_slab(scene, 100, 2e-4, _rock())
    fdem.run(steps)
    assert block.velocity()[1] > 50
    assert fdem.engine("mesh_contact").containedPairs == 0
