"""Munjiza's potential contact inside YADE: action-reaction, invariance, a resting block, the defect."""
import math

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")


def _impact(scene, angle=0.0):
    scene.reset()
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, normal_penalty=90e9)
    c, s = math.cos(angle), math.sin(angle)
    a = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross").rotated(angle), mat,
                      velocity=(0.5 * c, 0.5 * s))
    b = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(0.01002, 0.002)).rotated(angle), mat)
    scene.engines = fdem.engines(contact="munjiza")
    scene.dt = 1e-8
    p0 = a.momentum() + b.momentum()
    dp = []
    fdem.run(8000, 20, lambda: dp.append(np.abs(a.momentum() + b.momentum() - p0).max()))
    return a, b, max(dp) / np.abs(p0).max()


def test_collision_conserves_momentum(scene):
    a, b, dp = _impact(scene)
    assert b.velocity()[0] > 0.2, "the blocks must have collided"
    assert dp < 1e-13  # action-reaction on the six nodes of every pair: round-off over 8000 steps


def test_collision_is_invariant_under_rotation(scene):
    a, b, _ = _impact(scene)
    v1, v2 = a.velocity(), b.velocity()
    angle = 0.7
    a, b, _ = _impact(scene, angle)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    np.testing.assert_allclose(a.velocity(), rot @ v1, atol=1e-9)
    np.testing.assert_allclose(b.velocity(), rot @ v2, atol=1e-9)


def test_resting_block_carries_its_weight(scene):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e4, normal_penalty=300e9)
    fdem.add_body(fdem.mesh.rectangle(0.03, 0.005, 0.0025, origin=(-0.01, -0.005)), mat, fixed=True)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), mat)
    scene.engines = fdem.engines(contact="munjiza", gravity=(0, -9.81), dt="auto")
    forces = []
    fdem.run(20000, 100, lambda: forces.append(block.contact_force()))
    settled = np.array(forces[len(forces) // 2:])
    np.testing.assert_allclose(settled[:, 1].mean(), block.mass() * 9.81, rtol=1e-6)


def test_corner_pushed_into_a_face_gets_spurious_friction(scene):
    """The original's friction slides along the contactor edge: a corner driven straight into a face
    builds a tangential force (paper Fig. 10), where the energy-conserving law gives none."""
    shear = {}
    for model in ("munjiza", "energy"):
        scene.reset()
        mat = fdem.material(young=30e9, poisson=0.2, density=2700, normal_penalty=30e9, friction=0.2)
        face = fdem.add_body(fdem.mesh.rectangle(0.02, 0.005, 0.02, pattern="diagonal"), mat, fixed=True)
        # apex 1 um into the face already, driven straight down
        corner = fdem.add_body(fdem.mesh.Mesh([[0.008, 0.004999], [0.012, 0.008999], [0.004, 0.008999]], [[0, 1, 2]]), mat)
        corner.set_velocity((0.0, -0.01))
        scene.engines = fdem.engines(contact=model)
        scene.dt = 1e-6
        fdem.allow_initial_overlap()  # the corner pushed into the face
        fdem.record_pairs()  # the pairs' forces of the last step
        fdem.run(300)
        pairs = corner.contact_pairs(face)
        assert len(pairs["elements"]) > 0, "the corner must be in the face"
        shear[model] = np.linalg.norm(pairs["shear_force"], axis=1).max()
    assert shear["munjiza"] > 1e-3
    assert shear["energy"] < 1e-9
