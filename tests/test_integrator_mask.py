"""NewtonIntegrator's mask (fdem.scene's groupMask scheme): it moves ordinary YADE bodies and visits
the massless, blocked mesh bodies without moving them (FDemMeshStep moves their nodes), so that the
collider runs only when a node leaves its body's bound, with the same physics, bit for bit, as when
it skips them and the collider runs every step; a body it would leave standing stops the run, naming it."""
import math

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")


def _fracturable_impact(scene, gap=1e-6, velocity=(1.0, -2.0), duration=1e-5):
    """A fracturable 10 mm block (joints) at ``gap`` [m] above a plain slab, moving at ``velocity``
    [m/s] (obliquely into it), friction 0.3; the steps of ``duration`` [s]."""
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, friction=0.3)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025).translated(0, gap), rock, velocity=velocity,
                          fracture=fdem.joints(f_t=2e6, c=18e6, phi=math.radians(30), G_I=8.0, G_II=60.0, P_f=125e9))
    slab = fdem.add_body(fdem.mesh.rectangle(0.04, 0.01, 0.0025, origin=(-0.015, -0.01)), rock)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    return block, slab, int(round(duration / scene.dt))


def _state(block, slab):
    return (block.positions(), block.velocities(), slab.positions(), slab.velocities(), fdem.energy())


@pytest.mark.parametrize("gap, velocity, duration", [(1e-6, (1.0, -2.0), 1e-5),  # in contact from the start
                                                    (1e-3, (1.0, -50.0), 3e-5)])  # 5 margins of flight first
def test_the_collider_skips_the_steps_no_node_leaves_its_bound_changing_nothing(scene, gap, velocity, duration):
    from yade.wrapper import FDemMesh
    block, slab, steps = _fracturable_impact(scene, gap, velocity, duration)
    newton, contact, collider = fdem.engine("newton"), fdem.engine("mesh_contact"), fdem.engine("collider")
    meshes = [b for b in scene.bodies if isinstance(b.shape, FDemMesh)]
    assert len(meshes) == 2 and block.joint_count > 0
    assert all(b.groupMask & newton.mask for b in meshes)  # visited at rest: the collider's stride sees them
    real = []
    fdem.run(steps, 1, lambda: real.append(contact.contactPairs))
    assert sum(n > 0 for n in real) > 50, "in contact over many steps"
    strided, strided_runs = _state(block, slab), collider.numAction
    # the first step's run, then one per margin (the collider's verletDist) the nodes fly out of their bound
    assert strided_runs == (1 if gap < 1e-4 else pytest.approx(1 + gap / collider.verletDist, abs=1)), (strided_runs, steps)

    scene.reset()
    block, slab, steps = _fracturable_impact(scene, gap, velocity, duration)
    fdem.engine("newton").mask = 1  # YADE's default bit only: it sees no body, the collider runs every step
    fdem.run(steps)
    assert fdem.engine("collider").numAction >= steps
    for a, b in zip(strided[:4], _state(block, slab)[:4]):
        np.testing.assert_array_equal(a, b)
    assert strided[4] == fdem.energy()


def test_an_ordinary_body_falls_beside_an_fdem_body(scene):
    from yade import utils
    rock = fdem.material(young=30e9, poisson=0.25, density=2700)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), rock, fixed=True)
    ball = utils.sphere((0.1, 0.1, 0), 0.005)
    scene.bodies.append(ball)
    scene.engines = fdem.engines(contact="energy", gravity=(0, -9.81), dt="auto")
    fdem.run(100)
    t = scene.time
    assert ball.state.vel[1] == pytest.approx(-9.81 * t, rel=1e-14)  # 100 additions of g dt: measured 2.2e-16


def test_a_free_body_outside_the_integrators_mask_stops_the_run_naming_it(scene):
    from yade import utils
    rock = fdem.material(young=30e9, poisson=0.25, density=2700)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), rock)
    wall = utils.sphere((0.1, 0.1, 0), 0.005, fixed=True)  # blocked and at rest: nothing to integrate
    wall.groupMask = 4
    scene.bodies.append(wall)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.run(2)
    ball = utils.sphere((0.2, 0.1, 0), 0.005)
    ball.groupMask = 4
    bid = scene.bodies.append(ball)
    with pytest.raises(ValueError, match=rf"body #{bid} \(groupMask 4\) has no bit of NewtonIntegrator.mask"):
        fdem.run(1)
