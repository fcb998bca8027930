"""The energy-conserving contact inside YADE: force balance, energy, momentum, friction, robustness."""
import math

import numpy as np
import pytest
from pair_runs import record_impact

fdem = pytest.importorskip("fdem")


def test_resting_block_carries_its_weight(scene):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e4, normal_penalty=300e9)
    fdem.add_body(fdem.mesh.rectangle(0.03, 0.005, 0.0025, origin=(-0.01, -0.005)), mat, fixed=True)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), mat)
    scene.engines = fdem.engines(contact="energy", gravity=(0, -9.81), dt="auto")
    weight = block.mass() * 9.81
    forces = []
    fdem.run(20000, 100, lambda: forces.append(block.contact_force()))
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
    drift, dp, touching = record_impact(scene, a, b, int(12.0 / dt), 1)
    assert any(touching) and not touching[-1], "the triangles must meet and separate again"
    return drift, dp


def test_variational_distribution_conserves_energy_to_second_order(scene):
    d1, p1 = _two_triangle_impact(scene, 4e-3, "variational")
    d2, p2 = _two_triangle_impact(scene, 2e-3, "variational")
    assert 3.5 < d1 / d2 < 4.5  # O(dt^2): measured 2.27e-6 -> 5.68e-7, ratio 4.00
    assert d1 < 5e-6
    assert max(p1, p2) < 1e-15  # momentum to round-off (|p| of each body is 0.04)


def test_paper_distribution_drifts_independently_of_dt(scene):
    """The paper's scheme (whole force at P, spread by shape functions) is exact for rigid motions
    only: on deforming triangles it does work of its own, whatever the time step (notes A6, A-7)."""
    d1, p1 = _two_triangle_impact(scene, 4e-3, "paper")
    d2, p2 = _two_triangle_impact(scene, 2e-3, "paper")
    assert abs(d1 / d2 - 1) < 0.01  # measured 5.273e-3 and 5.275e-3
    assert d2 > 1000 * 5.7e-7  # three orders above the variational drift at this dt
    assert max(p1, p2) < 1e-15  # but it conserves momentum just as well


def _block_impact(scene, distribution, angle=0.0, damping=0.0, potential="pair", dt=1e-8):
    scene.reset()
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=damping, normal_penalty=90e9)
    c, s = math.cos(angle), math.sin(angle)
    m1 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross").rotated(angle)
    m2 = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(0.01002, 0.002)).rotated(angle)
    a = fdem.add_body(m1, mat, velocity=(0.5 * c, 0.5 * s))
    b = fdem.add_body(m2, mat)
    scene.engines = fdem.engines(contact="energy", distribution=distribution, potential=potential)
    scene.dt = dt
    p0 = np.abs(a.momentum() + b.momentum()).max()
    drift, dp, _ = record_impact(scene, a, b, int(round(8e-5 / dt)), 20)
    return a, b, drift, dp / p0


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
    v = block.velocities().copy()
    v[:, 0] = v0
    block.set_velocities(v)
    t0, x0 = scene.time, block.centroid()[0]
    fdem.run(30000)
    t = scene.time - t0
    # Coulomb: v = v0 - mu g t while sliding; the mean velocity over the run tells the deceleration.
    decel = (v0 - block.velocity()[0]) / t
    np.testing.assert_allclose(decel, mu * g, rtol=5e-3)
    np.testing.assert_allclose(block.centroid()[0] - x0, v0 * t - mu * g * t * t / 2, rtol=2e-3)
    assert fdem.energy()["friction"] > 0


def test_contained_triangle_is_counted_not_a_nan(scene):
    named = r"element 0 of mesh body #0 and element 0 of mesh body #1 at x = \(0\.333333, 0\.333333\)"
    mat = fdem.material(young=1e9, poisson=0.25, density=1000, normal_penalty=1e9)
    fdem.add_body(fdem.mesh.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]]), mat, fixed=True)
    small = fdem.add_body(fdem.mesh.Mesh([[0.2, 0.2], [0.4, 0.2], [0.2, 0.4]], [[0, 1, 2]]), mat)
    scene.engines = fdem.engines(contact="energy", verlet_dist=0.0)
    scene.dt = 1e-6
    fdem.allow_initial_overlap()  # the contained triangle under test
    with pytest.raises(RuntimeError, match=named + ".*wholly inside"):
        fdem.run(5)  # fdem.run stops at the first contained pair (tunnelling), naming it
    assert scene.iter == 1
    fdem.run(4, allow_contained=True)
    assert fdem.contained_pairs() == 5
    assert np.all(np.isfinite(small.positions()))
    assert np.all(small.velocities() == 0)  # no force: the fallback is documented as none


def test_penetration_deep_enough_to_invert_an_element_stops_the_run(scene):
    mat = fdem.material(young=1e6, poisson=0.25, density=1000, normal_penalty=1e12)
    fdem.add_body(fdem.mesh.rectangle(1.0, 0.2, 0.2, pattern="diagonal", origin=(0, -0.2)), mat, fixed=True)
    fdem.add_body(fdem.mesh.rectangle(0.2, 0.2, 0.2, pattern="diagonal", origin=(0.4, 0.0)), mat, velocity=(0, -50))
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 1e-5
    fdem.engine("mesh_step").checkTimeStep = False  # provoke it: far too stiff a penalty for this step
    with pytest.raises(RuntimeError, match="J = A/A0"):
        fdem.run(2000)


# The body-level variant (potential='body', arrays/BodyLevel.hpp): one potential P_n S_ab^2/(2 S_d,ab) of the summed
# overlap of two bodies, S_d,ab the mean of the bodies' areas.

def _oblique_triangles(scene, potential):
    scene.reset()
    mat = fdem.material(young=2.5, poisson=0.25, density=1.0, normal_penalty=1.0, shear_penalty=1.0, friction=0.3)
    a = fdem.add_body(fdem.mesh.Mesh([[0, 0], [1, 0], [0.4, 0.9]], [[0, 1, 2]]), mat, velocity=(0.05, 0.1))
    b = fdem.add_body(fdem.mesh.Mesh([[0.1, 1.3], [0.9, 1.1], [0.7, 2.0]], [[0, 1, 2]]), mat, velocity=(-0.05, -0.1))
    scene.engines = fdem.engines(contact="energy", potential=potential, verlet_dist=0.0)
    scene.dt = 4e-3
    fdem.run(3000)
    assert fdem.energy()["friction"] > 0, "the triangles must have slid on each other"
    return np.vstack([a.positions(), b.positions()])


def test_body_level_potential_of_one_triangle_bodies_is_the_pair_potential(scene):
    """With one element per body, S_ab = S_ij and S_d,ab = S_d,ij: the same law, step for step."""
    np.testing.assert_array_equal(_oblique_triangles(scene, "body"), _oblique_triangles(scene, "pair"))  # bit for bit


PUNCH_DEPTH, PUNCH_SIDE, BASE_W, BASE_H, PUNCH_PEN = 5e-5, 0.01, 0.03, 0.01, 300e9
PUNCH_BASES = {
    "diagonal h=2mm": dict(size=2e-3, pattern="diagonal"),
    "diagonal h=2mm, offset h/2": dict(size=2e-3, pattern="diagonal", origin=(-1e-3, 0.0)),
    "delaunay 3mm": dict(size=3e-3),
    "graded 2/5 mm": dict(size=5e-3, size_regions=[((0.0, 0.0, 0.015, BASE_H), 2e-3)]),
}


def _flat_punch(scene, potential, distribution, base, tilt=0.0, then=None):
    """A 10 mm square pressed PUNCH_DEPTH into a fixed 30 mm base (turned by ``tilt`` about the
    middle of its bottom side c): the total contact force on it and its moment about c, after one
    step (and, given ``then``, after ``then(scene)`` and a second step)."""
    scene.reset()
    mat = fdem.material(young=30e9, poisson=0.1, density=2700, normal_penalty=PUNCH_PEN)
    fdem.add_body(fdem.mesh.rectangle(BASE_W, BASE_H, **PUNCH_BASES[base]), mat, fixed=True)
    c = np.array([0.015, BASE_H - PUNCH_DEPTH])
    punch = fdem.add_body(fdem.mesh.rectangle(PUNCH_SIDE, PUNCH_SIDE, PUNCH_SIDE, pattern="cross", origin=(0.01, c[1]))
                          .rotated(tilt, center=c), mat, fixed=True)
    scene.engines = fdem.engines(contact="energy", potential=potential, distribution=distribution)
    scene.dt = 1e-8
    fdem.allow_initial_overlap()  # the punch pressed in on purpose
    fdem.run(1)
    if then is not None:
        then(scene)
        fdem.run(1)
    # the punch is unstrained, so its nodes carry the contact forces only
    arm = punch.positions() - c
    f = punch.forces()
    return punch.contact_force(), float(np.sum(arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0]))


@pytest.mark.parametrize("distribution", ["paper", "variational"])
def test_body_level_force_of_a_flat_punch_is_analytical_on_every_mesh(scene, distribution):
    """S_ab = L d, |grad S_ab| = L, S_d,ab = (L^2 + W H)/2 whatever the meshes: F = P_n L^2 d / S_d,ab."""
    expected = PUNCH_PEN * PUNCH_SIDE ** 2 * PUNCH_DEPTH / ((PUNCH_SIDE ** 2 + BASE_W * BASE_H) / 2)
    per_pair = []
    for base in PUNCH_BASES:
        f, _ = _flat_punch(scene, "body", distribution, base)
        # round-off: measured within 5.1e-15 (normal) and 2.2e-16 (lateral) of the force
        np.testing.assert_allclose(f, [0.0, expected], rtol=1e-13, atol=1e-14 * expected, err_msg=base)
        per_pair.append(_flat_punch(scene, "pair", distribution, base)[0][1])
    # ... while the per-pair force depends on how the base is meshed (notes A3, caution 2)
    assert (max(per_pair) - min(per_pair)) / min(per_pair) > 0.05


@pytest.mark.parametrize("distribution", ["paper", "variational"])
def test_body_level_contact_resists_a_tilt_only_through_the_side_faces(scene, distribution):
    """A limit of the body-level potential, exactly: turning the punch about c leaves the bottom
    side's share of S_ab unchanged (its pressure is uniform, phi'), so the only moment comes from
    the two side faces inside the base, dS_ab/dtheta = (s_l^2 - s_r^2)/2 = d L sin(theta)/cos^2(theta)
    (s_l, s_r: their lengths below the base's top): M = -phi' dS_ab/dtheta, ~d/L of the per-pair
    model's restoring moment."""
    tilt, d, L = PUNCH_DEPTH / PUNCH_SIDE, PUNCH_DEPTH, PUNCH_SIDE
    c = np.array([0.015, BASE_H - d])
    turn = np.array([[math.cos(tilt), -math.sin(tilt)], [math.sin(tilt), math.cos(tilt)]])
    s_l, s_r = (d + L / 2 * math.sin(tilt)) / math.cos(tilt), (d - L / 2 * math.sin(tilt)) / math.cos(tilt)
    corners = [c + turn @ p for p in ([-L / 2, 0], [L / 2, 0], [L / 2, s_r], [-L / 2, s_l])]
    x, y = np.array(corners).T
    overlap = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    dphi = PUNCH_PEN * overlap / ((L ** 2 + BASE_W * BASE_H) / 2)
    _, moment = _flat_punch(scene, "body", distribution, "delaunay 3mm", tilt=tilt)
    # a residual ~2e-7 of F L: round-off of the nodal moments leaves 7.7e-12 of it
    np.testing.assert_allclose(moment, -dphi * d * L * math.sin(tilt) / math.cos(tilt) ** 2, rtol=1e-10)
    _, moment_pair = _flat_punch(scene, "pair", distribution, "delaunay 3mm", tilt=tilt)
    assert moment_pair < 1000 * moment  # both clockwise, against the tilt; measured -15507 and -1.875 N m/m


def test_body_level_impact_conserves_momentum_and_energy_to_second_order(scene):
    drifts = []
    for dt in (2e-8, 1e-8):
        a, b, drift, dp = _block_impact(scene, "variational", potential="body", dt=dt)
        assert b.velocity()[0] > 0.2, "the blocks must have collided"
        assert dp < 1e-13
        drifts.append(drift)
    assert 3.5 < drifts[0] / drifts[1] < 4.5, drifts


def test_body_level_needs_the_energy_model(scene):
    with pytest.raises(ValueError, match="potential = 'body' needs contact = 'energy'"):
        fdem.engines(contact="munjiza", potential="body")
    with pytest.raises(ValueError, match="potential = 'bodies'"):
        fdem.engines(contact="energy", potential="bodies")


def test_body_level_contact_survives_save_and_load_mid_impact(scene, tmp_path):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, normal_penalty=90e9, friction=0.3)
    a = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross"), mat, velocity=(0.5, 0.1))
    b = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross", origin=(0.00999, 0.002)), mat)
    scene.engines = fdem.engines(contact="energy", potential="body")
    scene.dt = 1e-8
    fdem.allow_initial_overlap()  # 10 um into each other on purpose
    fdem.run(200)
    assert len(a.contact_elements(b)[0]) > 0, "the blocks must be in contact when saved"
    path = str(tmp_path / "impact.yade.gz")
    scene.save(path)
    fdem.run(300)
    straight = a.positions()
    scene.load(path)
    fdem.run(300)
    np.testing.assert_array_equal(a.positions(), straight)


def _block_on_incline(scene, potential, psi=math.radians(30.0), h=0.0025, side=0.01, height=0.01):
    """Paper 3.2's block (mu = 0.2) sliding down a fixed right-triangle incline for 1.2 ms: the tilt of
    its bottom side (rad), the number of pairs in contact and the normal force, sampled late."""
    mat = fdem.material(young=30e9, poisson=0.2, density=2700, damping=1.8e4, normal_penalty=300e9,
                        shear_penalty=300e9, friction=0.2)
    tangent, normal = np.array([math.cos(psi), -math.sin(psi)]), np.array([math.sin(psi), math.cos(psi)])
    incline = fdem.add_body(fdem.mesh.polygon([(0, 0), (height / math.tan(psi), 0), (0, height)], h), mat, fixed=True)
    corner = np.array([0.0, height]) + h * tangent
    block = fdem.add_body(fdem.mesh.rectangle(side, side, h).rotated(-psi).translated(*corner), mat)
    local = (block.positions() - corner) @ np.column_stack([tangent, normal])
    bottom = np.flatnonzero(np.abs(local[:, 1]) < 1e-12)
    back, front = bottom[np.argmin(local[bottom, 0])], bottom[np.argmax(local[bottom, 0])]
    scene.engines = fdem.engines(contact="energy", potential=potential, gravity=(0, -9.8), dt=6e-8)
    tilt, pairs, fn = [], [], []

    def sample():
        d = block.positions()[front] - block.positions()[back]
        tilt.append(float(d @ normal / (d @ tangent)))
        pairs.append(len(block.contact_elements(incline)[0]))
        fn.append(float(block.contact_force(incline) @ normal))

    fdem.run(20000, 100, sample)
    return np.array(tilt[100:]), np.array(pairs[100:]), np.array(fn[100:])


def test_body_level_contact_carries_a_moment_by_lifting_part_of_the_face(scene):
    """Friction at the face and gravity at the centroid tilt the block forward. Per pair, the deeper
    front pairs push harder and the whole face stays in; the body-level pressure is uniform, so the
    block tilts until its back lifts off and the moment is carried by a shorter contact, which
    chatters. Measured: tilt 2.4e-10 vs 3.6e-9 rad, 16 vs 12-16 pairs, force scatter 3e-7 vs 6 %."""
    tilt_pair, pairs_pair, fn_pair = _block_on_incline(scene, "pair")
    scene.reset()
    tilt_body, pairs_body, fn_body = _block_on_incline(scene, "body")
    assert pairs_pair.min() == pairs_pair.max()
    assert fn_pair.std() < 1e-5 * fn_pair.mean()
    assert abs(tilt_body.mean()) > 5 * abs(tilt_pair.mean())
    assert pairs_body.min() < pairs_body.max() == pairs_pair.max()
    assert fn_body.std() > 1e-2 * fn_body.mean()


def test_pair_records_are_the_kernels_overlap_of_the_nodes_the_step_saw(scene):
    """The contact table's records of each element pair in contact (fdem.record_pairs) are the overlap
    kernel's result on the nodes the step's contact pass saw, bit for bit; they are saved with the
    scene, and the next step recomputes them."""
    import _fdem_kernels as K

    mat = fdem.material(young=30e9, poisson=0.25, density=2700, normal_penalty=300e9)
    base = fdem.add_body(fdem.mesh.rectangle(0.03, 0.005, 0.0025, origin=(-0.01, -0.005)), mat, fixed=True)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, origin=(0.0003, -2e-7)), mat, velocity=(0.3, -0.2))
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.allow_initial_overlap()  # 0.2 um into the base on purpose
    fdem.record_pairs()
    fdem.run(30)
    seen = base.positions().copy(), block.positions().copy()  # the nodes the next step's contact pass sees
    scene.step()
    pairs = base.contact_pairs(block)  # the base has the lower id: its elements are the contactors
    assert len(pairs["elements"]) >= 4
    for k, (i, j) in enumerate(zip(pairs["elements"], pairs["other_elements"])):
        o = K.triangle_overlap(seen[0][base.triangles[i]], seen[1][block.triangles[j]])
        assert pairs["area"][k] == o["area"]
        assert tuple(pairs["gradient"][k]) == tuple(float(c) for c in o["grad"])
        assert tuple(pairs["point"][k]) == tuple(float(c) for c in o["point"])
    scene.saveTmp("geom")
    scene.loadTmp("geom")
    loaded = base.contact_pairs(block)
    for key, value in pairs.items():
        np.testing.assert_array_equal(loaded[key], value, err_msg=key)
    fdem.run(1)
    assert (base.contact_pairs(block)["area"] > 0).all()
