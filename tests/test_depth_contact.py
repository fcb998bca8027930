# SPDX-License-Identifier: GPL-2.0-or-later
"""The overlap-integrated depth contact inside YADE (FDemMeshContact, arrays/Depth.hpp,
fdem.engines(contact='energy', potential='depth'); doc/depth_potential.md): the flat punch's force
P delta (L - delta/2) on graded and random meshes, a block sliding with friction without chatter,
energy O(dt^2) and momentum in a bounce of deformable blocks, save/load, one and two threads, and
the refusals."""
import os

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
from depth_helpers import FLAT_TARGETS, H_P, L_P, as_mesh, named_target, punch_mesh  # noqa: E402
from pair_runs import record_impact  # noqa: E402
from thread_runs import run_with_threads  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
U = np.finfo(float).eps

TARGETS = FLAT_TARGETS


def _target(name):
    return as_mesh(named_target(name))


@pytest.mark.parametrize("name", sorted(TARGETS))
@pytest.mark.parametrize("punch", [(3, 1), (3, 3)])
@pytest.mark.parametrize("x0", [0.0, 0.37, -1.91])
def test_flat_punch_force_is_P_delta_L_less_the_corners_on_every_mesh(scene, name, punch, x0):
    """Punch and slab with every node prescribed (no element deformation enters: the bound is the
    round-off of the sum over pairs), punch pressed delta = 0.01 into the flat top: the force on
    the punch is P delta (L - delta/2), P = P_n/depth_length, its potential (P/2)(delta^2 L -
    delta^3/3), no lateral force, and the slab gets the opposite force."""
    delta, pn, l_ref = 0.01, 3.0, 1.5
    P = pn / l_ref
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0, normal_penalty=pn)
    slab = fdem.add_body(_target(name), mat, fixed=True)
    block = fdem.add_body(as_mesh(punch_mesh(L_P, H_P, *punch, x0=x0, y0=-delta)), mat, fixed=True)
    scene.engines = fdem.engines(contact="energy", potential="depth", depth_length=l_ref, dt=1e-3)
    fdem.allow_initial_overlap()  # the punch pressed delta deep on purpose
    fdem.run(1)
    f, r = block.contact_force(slab), slab.resultant_force()
    expected = P * delta * (L_P - delta / 2)
    assert abs(f[1] / expected - 1) <= 64 * U
    assert abs(f[0]) <= 64 * U * expected
    assert np.abs(block.resultant_force() - f).max() <= 64 * U * expected   # the normals' share sums to zero
    assert np.abs(r + f).max() <= 64 * U * expected
    assert abs(fdem.energy()["contact"] / (P / 2 * (delta**2 * L_P - delta**3 / 3)) - 1) <= 64 * U


def _triangle_punch(scene, delta, l_ref, pn, rho):
    """A free one-triangle punch, its longest edge (width L_P) pressed delta into the fixed uniform
    slab; (body, force on it after one step at those positions, time-step bounds)."""
    scene.reset()
    mat = fdem.material(young=1.0, poisson=0.25, density=rho, normal_penalty=pn)
    slab = fdem.add_body(_target("uniform"), mat, fixed=True)
    nodes = np.array([[-L_P / 2, -delta], [L_P / 2, -delta], [0.0, H_P - delta]])
    punch = fdem.add_body(as_mesh((nodes, np.array([[0, 1, 2]]))), mat)
    scene.engines = fdem.engines(contact="energy", potential="depth", depth_length=l_ref, dt=1e-3)
    fdem.allow_initial_overlap()  # the punch pressed delta deep on purpose
    fdem.run(1)
    return punch, punch.contact_force(slab)[1], fdem.time_steps()


def test_contact_time_step_follows_the_depth_potentials_stiffness(scene):
    """fdem.time_steps()['critical_contact'] = 2 sqrt(m_node/k) with the depth potential's k = P L,
    P = P_n/depth_length, L the element's longest edge: the stiffness of a flat punch at first touch,
    measured here. The punch's force is F = P L delta - c delta^2 exactly (its two corners cut the
    overlap strip in triangles similar for every delta), so two depths give P L."""
    pn, l_ref, rho = 3.0, 1.5, 2.0
    (punch, f1, steps), (_, f2, _) = (_triangle_punch(scene, d, l_ref, pn, rho) for d in (0.01, 0.02))
    k = pn / l_ref * L_P
    assert abs((f1 * 0.02**2 - f2 * 0.01**2) / (0.01 * 0.02 * (0.02 - 0.01)) / k - 1) < 1e-10
    m_node = punch.mass() / 3
    assert steps["critical_contact"] == pytest.approx(2 * np.sqrt(m_node / k), rel=1e-14)
    # the same bound asked for before the engines exist, and the per-pair potential's P_n L^2/A
    assert fdem.time_steps(potential="depth", depth_length=l_ref)["critical_contact"] == steps["critical_contact"]
    area = L_P * H_P / 2
    assert fdem.time_steps(potential="pair")["critical_contact"] == pytest.approx(
        2 * np.sqrt(m_node / (pn * L_P**2 / area)), rel=1e-14)
    with pytest.raises(ValueError, match="depth_length = 1.0 applies to potential = 'depth' only"):
        fdem.time_steps(potential="pair", depth_length=1.0)


def test_default_depth_length_is_the_mean_reference_edge(scene):
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0, normal_penalty=1.0)
    b = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat)
    scene.engines = fdem.engines(contact="energy", potential="depth")
    x = b.reference_nodes[b.triangles]
    edges = np.linalg.norm(x[:, [1, 2, 0]] - x, axis=2)
    assert fdem.engine("mesh_contact").depthLength == pytest.approx(np.mean(edges), rel=1e-15)


def test_depth_data_of_a_block(scene):
    """A 2 x 1 block of 4 triangles: 6 free edges, kinds (4 corners 3, the 2 straight mid-edge nodes 1),
    neighbours along the counter-clockwise boundary (left turns or straight on a convex block)."""
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0)
    b = fdem.add_body(fdem.mesh.rectangle(2.0, 1.0, 1.0, pattern="diagonal"), mat)
    scene.engines = fdem.engines(contact="energy", potential="depth")
    free_edges, kinds = np.array(b.shape.depthFreeEdges), np.array(b.shape.depthKinds)
    neighbours, x = np.array(b.shape.depthNeighbours).reshape(-1, 2), b.positions()
    assert len(free_edges) == len(b.triangles) and len(kinds) == len(x)  # per element, per node
    for n in np.flatnonzero(kinds):
        u, w = neighbours[n]
        e_in, e_out = x[n] - x[u], x[w] - x[n]
        assert e_in[0] * e_out[1] - e_in[1] * e_out[0] >= 0
    assert sum(bin(f).count("1") for f in free_edges) == 6 and sorted(kinds) == [1, 1, 3, 3, 3, 3]


def test_refusals(scene):
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0)
    fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5), mat)
    with pytest.raises(ValueError, match="potential = 'depth' needs contact = 'energy'"):
        fdem.engines(contact="munjiza", potential="depth")
    with pytest.raises(ValueError, match="depth_length"):
        fdem.engines(contact="energy", potential="pair", depth_length=1.0)
    with pytest.raises(ValueError, match="depth_length = -1.0"):
        fdem.engines(contact="energy", potential="depth", depth_length=-1.0)
    with pytest.raises(ValueError, match="exact gradient"):
        fdem.engines(contact="energy", potential="depth", distribution="paper")
    scene.reset()
    mat = fdem.material(young=12.5e9, poisson=0.25, density=2400)
    fdem.add_body(fdem.mesh.rectangle(2e-3, 1e-3, 0.5e-3), mat,
                  fracture=fdem.joints(f_t=2e6, c=18e6, phi=0.5, G_I=8.0, G_II=60.0, P_f=125e9))
    with pytest.raises(ValueError, match="potential = 'depth' does not support fracturable bodies"):
        fdem.engines(contact="energy", potential="depth")


# --- a block sliding with friction: no chatter -------------------------------------------------------

def test_sliding_block_does_not_chatter(scene):
    """Paper 3.2's block sliding down the incline with mu = 0.2 (tests/test_contact.py's scene). The
    depth potential resists the friction moment by its depth gradient (rotational stiffness ~ P
    L^3/12): every pair stays in, tilt and normal force steady, against the body-level variant,
    whose uniform pressure lets the back lift and chatter. Measured: depth 16 pairs throughout, force
    scatter 1.2e-7, tilt -3.37e-10 rad with scatter 7.4e-16 (1.4e-7 and 7.3e-16 before the kernel's fix of
    the corner-bisector case); body-level 12-16 pairs, scatter 6.7 %,
    tilt -3.6e-9 rad with scatter 2.7e-11."""
    from test_contact import _block_on_incline
    tilt, pairs, fn = _block_on_incline(scene, "depth")
    scene.reset()
    tilt_body, pairs_body, fn_body = _block_on_incline(scene, "body")
    assert pairs.min() == pairs.max()
    assert fn.std() < SLIDE_FN_SCATTER * fn.mean()
    assert tilt.std() < SLIDE_TILT_SCATTER
    assert fn_body.std() > 1e-2 * fn_body.mean()


SLIDE_FN_SCATTER = 1e-5
SLIDE_TILT_SCATTER = 1e-9


# --- a frictionless bounce of deformable blocks ------------------------------------------------------

def _bounce(scene, dt, friction=0.0, steps=None, every=10):
    """Two deformable 1 x 1 blocks (8 triangles each), lambda = mu = rho = P = 1, meeting off-centre at
    a relative speed 0.1 and separating again; returns (ledger drift / initial total, max |dp|)."""
    scene.reset()
    mat = fdem.material(young=2.5, poisson=0.25, density=1.0, normal_penalty=1.0, shear_penalty=1.0, friction=friction)
    a = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat, velocity=(0.0, 0.05))
    b = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal", origin=(0.3, 1.05)), mat, velocity=(0.0, -0.05))
    scene.engines = fdem.engines(contact="energy", potential="depth", depth_length=1.0, verlet_dist=0.0)
    scene.dt = dt
    drift, dp, touching = record_impact(scene, a, b, int(round(BOUNCE_TIME / dt)) if steps is None else steps, every)
    return drift, dp, touching, a, b


BOUNCE_TIME = 8.0


def test_bounce_conserves_energy_to_second_order(scene):
    """Measured: drift 2.19e-5, 5.05e-6, 1.26e-6 of the initial energy at dt = 8e-3, 4e-3, 2e-3
    (ratios 4.34, 4.00)."""
    out = [_bounce(scene, dt) for dt in (8e-3, 4e-3, 2e-3)]
    d = [o[0] for o in out]
    for drift, dp, touching, _, _ in out:
        assert any(touching) and not touching[-1], "the blocks must meet and separate again"
    assert 3.5 < d[0] / d[1] < 4.5 and 3.5 < d[1] / d[2] < 4.5


@pytest.mark.parametrize("dt", [8e-3, 4e-3, 2e-3])
def test_bounce_conserves_momentum_to_round_off(scene, dt):
    """Measured: |dp| 2.8e-17, 4.2e-17, 7.6e-17 at dt = 8e-3, 4e-3, 2e-3. At dt = 2e-3 the blocks' corners
    first touch on the bisector of a corner element (its diagonal): |dp| was 4.0e-11 there (1.6e-16 and
    7.4e-16 at the larger steps) until the kernel's boundary term left the split overlap's zero-area
    parts (tests/test_depth_kernel.py, test_corner_touched_on_its_bisector_feels_balanced_forces)."""
    _, dp, _, _, _ = _bounce(scene, dt)
    assert dp < 1e-15  # |p| of each block is 0.05


def test_save_and_load_continue_bit_for_bit(scene, tmp_path):
    *_, a, b = _bounce(scene, 4e-3, friction=0.3, steps=400)
    assert len(a.contact_elements(b)[0]) > 0, "the blocks must be in contact when saved"
    path = str(tmp_path / "bounce.yade.gz")
    scene.save(path)
    fdem.run(300)
    straight = np.vstack([a.positions(), b.positions()])
    e_straight = fdem.energy()
    scene.load(path)
    fdem.run(300)
    np.testing.assert_array_equal(np.vstack([a.positions(), b.positions()]), straight)
    assert fdem.energy() == e_straight


THREADS_SCRIPT = """
import fdem
import numpy as np
import test_depth_contact as T
*_, a, b = T._bounce(O, 4e-3, friction=0.3, steps=400, every=400)
result(dict(pos=np.vstack([a.positions(), b.positions()]).tolist(), contacts=len(a.contact_elements(b)[0])))
"""


def test_one_and_two_threads_agree_to_round_off():
    one, two = run_with_threads(THREADS_SCRIPT, 1), run_with_threads(THREADS_SCRIPT, 2)
    assert one["contacts"] == two["contacts"] > 0
    np.testing.assert_allclose(np.array(two["pos"]), np.array(one["pos"]), rtol=0, atol=1e-15)
