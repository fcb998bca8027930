"""The energy-conserving contact inside YADE: force balance, energy, momentum, friction, robustness."""
import math

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")


def total_contact_force_on(scene, body):
    """Sum of the contact forces acting on `body` (normalForce/shearForce are the force on id2)."""
    mine = set(int(i) for i in body.triangle_ids)
    f = np.zeros(2)
    for i in scene.interactions:
        if not i.isReal:
            continue
        sign = 1.0 if i.id2 in mine else (-1.0 if i.id1 in mine else 0.0)
        f += sign * (np.array(i.phys.normalForce)[:2] + np.array(i.phys.shearForce)[:2])
    return f


def test_resting_block_carries_its_weight(scene):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e4, normal_penalty=300e9)
    fdem.add_body(fdem.mesh.rectangle(0.03, 0.005, 0.0025, origin=(-0.01, -0.005)), mat, fixed=True)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), mat)
    scene.engines = fdem.engines(contact="energy", gravity=(0, -9.81), dt="auto")
    weight = block.mass() * 9.81
    forces = []
    fdem.run(20000, 100, lambda: forces.append(total_contact_force_on(scene, block)))
    settled = np.array(forces[len(forces) // 2:])
    # Once the damped bounce has died out the contact carries the weight exactly; 1e-6 leaves room
    # for the residual oscillation (measured mean error 6e-10, scatter 5e-8).
    np.testing.assert_allclose(settled[:, 1].mean(), weight, rtol=1e-6)
    assert np.abs(settled[:, 0]).max() < 1e-9 * weight  # frictionless: no lateral force


def _two_triangle_impact(scene, dt, distribution):
    """Notes A-7: two deformable CST triangles collide head on, lambda = mu = rho = P_n = 1."""
    scene.reset()
    mat = fdem.material(young=2.5, poisson=0.25, density=1.0, normal_penalty=1.0, shear_penalty=1.0)
    a = fdem.add_body(fdem.mesh.Mesh([[0, 0], [1, 0], [0.4, 0.9]], [[0, 1, 2]]), mat, velocity=(0, 0.1))
    b = fdem.add_body(fdem.mesh.Mesh([[0.1, 1.3], [0.9, 1.1], [0.7, 2.0]], [[0, 1, 2]]), mat, velocity=(0, -0.1))
    scene.engines = fdem.engines(contact="energy", distribution=distribution, verlet_dist=0.0)
    scene.dt = dt
    p0 = a.momentum() + b.momentum()
    totals, dp, touching = [], [], []

    def sample():
        totals.append(fdem.energy()["total"])
        dp.append(np.abs(a.momentum() + b.momentum() - p0).max())
        touching.append(any(i.isReal for i in scene.interactions))

    fdem.run(int(12.0 / dt), 1, sample)
    totals = np.array(totals)
    assert any(touching) and not touching[-1], "the triangles must meet and separate again"
    return np.abs(totals - totals[0]).max() / totals[0], max(dp)


def test_variational_distribution_conserves_energy_to_second_order(scene):
    d1, p1 = _two_triangle_impact(scene, 4e-3, "variational")
    d2, p2 = _two_triangle_impact(scene, 2e-3, "variational")
    assert 3.5 < d1 / d2 < 4.5  # O(dt^2): measured 2.27e-6 -> 5.68e-7, ratio 4.00
    assert d1 < 5e-6
    assert max(p1, p2) < 1e-15  # momentum to round-off (|p| of each body is 0.04)


def test_paper_distribution_drifts_independently_of_dt(scene):
    """The paper's scheme (whole force at P, spread by shape functions) is exact for rigid motions
    only: on deforming triangles it does work of its own, whatever the time step (notes A6/A7)."""
    d1, p1 = _two_triangle_impact(scene, 4e-3, "paper")
    d2, p2 = _two_triangle_impact(scene, 2e-3, "paper")
    assert abs(d1 / d2 - 1) < 0.01  # measured 5.273e-3 and 5.275e-3
    assert d2 > 1000 * 5.7e-7  # three orders above the variational drift at this dt
    assert max(p1, p2) < 1e-15  # but it conserves momentum just as well


def _block_impact(scene, distribution, angle=0.0, damping=0.0):
    scene.reset()
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=damping, normal_penalty=90e9)
    c, s = math.cos(angle), math.sin(angle)
    m1 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross").rotated(angle)
    m2 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(0.01002, 0.002)).rotated(angle)
    a = fdem.add_body(m1, mat, velocity=(0.5 * c, 0.5 * s))
    b = fdem.add_body(m2, mat)
    scene.engines = fdem.engines(contact="energy", distribution=distribution)
    scene.dt = 1e-8
    p0 = a.momentum() + b.momentum()
    totals, dp = [], []
    fdem.run(8000, 20, lambda: (totals.append(fdem.energy()["total"]),
                                dp.append(np.abs(a.momentum() + b.momentum() - p0).max())))
    totals = np.array(totals)
    return a, b, np.abs(totals - totals[0]).max() / totals[0], max(dp) / np.abs(p0).max()


# Measured drift at dt = 1e-8 s: 6.72e-5 (paper), 6.83e-5 (variational). At this stiffness the
# integration error of the contact dominates, so both schemes show the same bound; the two-triangle
# impacts above separate them.
@pytest.mark.parametrize("distribution, bound", [("paper", 1e-4), ("variational", 1e-4)])
def test_meshed_block_impact_conserves_momentum_and_bounds_energy(scene, distribution, bound):
    a, b, drift, dp = _block_impact(scene, distribution)
    assert b.velocity()[0] > 0.2, "the blocks must have collided"
    # Round-off: every step's forces sum to zero to ~1e-16 of their size; 8000 steps accumulate it.
    assert dp < 1e-13
    assert drift < bound


def test_impact_is_invariant_under_rotation_of_the_scene(scene):
    a, b, _, _ = _block_impact(scene, "variational")
    v1, v2 = a.velocity(), b.velocity()
    angle = 0.7
    a, b, _, _ = _block_impact(scene, "variational", angle=angle)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    # Same physics in a turned frame: only rounding differs (velocities ~0.5 m/s).
    np.testing.assert_allclose(a.velocity(), rot @ v1, atol=1e-9)
    np.testing.assert_allclose(b.velocity(), rot @ v2, atol=1e-9)


def test_shear_history_belongs_to_each_contact(scene):
    """One block slides on a base while another rests on it: the resting block must not pick up the
    sliding block's shear force (the stock polyhedra law keeps it in a shared functor member)."""
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e4, normal_penalty=300e9, friction=0.5)
    fdem.add_body(fdem.mesh.rectangle(0.06, 0.005, 0.0025, origin=(0, -0.005)), mat, fixed=True)
    slider = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, origin=(0.0, 0.0)), mat, velocity=(0.3, 0))
    rester = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, origin=(0.045, 0.0)), mat)
    scene.engines = fdem.engines(contact="energy", gravity=(0, -9.81), dt="auto")
    fdem.run(20000)
    assert slider.velocity()[0] < 0.3  # friction slowed it
    assert abs(rester.velocity()[0]) < 1e-6
    assert abs(rester.centroid()[0] - 0.05) < 1e-7


def test_sliding_block_decelerates_at_mu_g(scene):
    mu, g, v0 = 0.3, 9.81, 0.2
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e4, normal_penalty=300e9, friction=mu)
    fdem.add_body(fdem.mesh.rectangle(0.06, 0.005, 0.0025, origin=(-0.01, -0.005)), mat, fixed=True)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), mat)
    scene.engines = fdem.engines(contact="energy", gravity=(0, -g), dt="auto")
    fdem.run(5000)  # settle onto the base
    for nid in block.node_ids:
        v = scene.bodies[int(nid)].state.vel
        scene.bodies[int(nid)].state.vel = type(v)(v0, v[1], 0)
    t0, x0 = scene.time, block.centroid()[0]
    fdem.run(30000)
    t = scene.time - t0
    # Coulomb: v = v0 - mu g t while sliding; the mean velocity over the run tells the deceleration.
    decel = (v0 - block.velocity()[0]) / t
    np.testing.assert_allclose(decel, mu * g, rtol=5e-3)
    np.testing.assert_allclose(block.centroid()[0] - x0, v0 * t - mu * g * t * t / 2, rtol=2e-3)
    assert fdem.energy()["friction"] > 0


def test_contained_triangle_is_counted_not_a_nan(scene):
    mat = fdem.material(young=1e9, poisson=0.25, density=1000, normal_penalty=1e9)
    fdem.add_body(fdem.mesh.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]]), mat, fixed=True)
    small = fdem.add_body(fdem.mesh.Mesh([[0.2, 0.2], [0.4, 0.2], [0.2, 0.4]], [[0, 1, 2]]), mat)
    scene.engines = fdem.engines(contact="energy", verlet_dist=0.0)
    scene.dt = 1e-6
    fdem.run(5)
    law = [e for e in scene.engines if type(e).__name__ == "InteractionLoop"][0].lawDispatcher.functors[0]
    assert law.containedPairs == 5
    assert np.all(np.isfinite(small.positions()))
    assert np.all(small.velocities() == 0)  # no force: the fallback is documented as none


def test_penetration_deep_enough_to_invert_an_element_stops_the_run(scene):
    mat = fdem.material(young=1e6, poisson=0.25, density=1000, normal_penalty=1e12)
    fdem.add_body(fdem.mesh.rectangle(1.0, 0.2, 0.2, pattern="diagonal", origin=(0, -0.2)), mat, fixed=True)
    fdem.add_body(fdem.mesh.rectangle(0.2, 0.2, 0.2, pattern="diagonal", origin=(0.4, 0.0)), mat, velocity=(0, -50))
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 1e-5
    scene.engines[3].checkTimeStep = False  # provoke it: far too stiff a penalty for this step
    with pytest.raises(RuntimeError, match="J = A/A0"):
        fdem.run(2000)
