# SPDX-License-Identifier: GPL-2.0-or-later
"""The body-level and depth potentials on the array core (FDemMeshContact.potential, arrays/BodyLevel.hpp,
arrays/Depth.hpp): the depth potential's flat punch on graded and random meshes, a bounce that keeps
momentum to round-off and energy to second order (the normal chain is the exact gradient's part),
the pieces of a group as bodies of their own (their own free boundary, their own body pairs)
against separate bodies, save/load, and the refusals. The cases themselves:
tests/test_array_cases.py."""

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
from depth_helpers import FLAT_TARGETS, H_P, L_P, as_mesh, named_target, punch_mesh  # noqa: E402
from yade import O  # noqa: E402

U = np.finfo(float).eps
TARGETS = FLAT_TARGETS


@pytest.mark.parametrize("name", sorted(TARGETS))
@pytest.mark.parametrize("punch", [(3, 1), (3, 3)])
def test_depth_flat_punch_on_arrays_is_P_delta_L_less_the_corners(scene, name, punch):
    """tests/test_depth_contact.py's punch on the array core: force P delta (L - delta/2) to round-off,
    no lateral force, the normals' share summing to zero on each body, the potential
    (P/2)(delta^2 L - delta^3/3)."""
    delta, pn, l_ref = 0.01, 3.0, 1.5
    P = pn / l_ref
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0, normal_penalty=pn)
    slab = fdem.add_body(as_mesh(named_target(name)), mat, fixed=True)
    block = fdem.add_body(as_mesh(punch_mesh(L_P, H_P, *punch, x0=0.37, y0=-delta)), mat, fixed=True)
    O.engines = fdem.engines(contact="energy", potential="depth", depth_length=l_ref, dt=1e-3)
    fdem.allow_initial_overlap()  # the punch pressed delta deep on purpose
    fdem.run(1)
    f = block.contact_force(slab)
    expected = P * delta * (L_P - delta / 2)
    assert abs(f[1] / expected - 1) <= 64 * U
    assert abs(f[0]) <= 64 * U * expected
    assert np.abs(block.resultant_force() - f).max() <= 64 * U * expected
    assert np.abs(slab.resultant_force() + f).max() <= 64 * U * expected
    assert abs(fdem.energy()["contact"] / (P / 2 * (delta**2 * L_P - delta**3 / 3)) - 1) <= 64 * U


BOUNCE_TIME = 8.0


def _bounce(dt, friction=0.0, steps=None, group=False, potential="depth"):
    """tests/test_depth_contact.py's bounce (two deformable 1 x 1 blocks of 8 triangles meeting
    off-centre) with ``potential``, the blocks two bodies or (``group``) the pieces of
    one group; returns (ledger drift / initial total, max |dp|, whether they touched and parted,
    the positions)."""
    O.reset()
    mat = fdem.material(young=2.5, poisson=0.25, density=1.0, normal_penalty=1.0, shear_penalty=1.0, friction=friction)
    meshes = [fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"),
              fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal", origin=(0.3, 1.05))]
    v = [(0.0, 0.05), (0.0, -0.05)]
    bodies = [fdem.add_group(meshes, mat, velocities=v)] if group else \
        [fdem.add_body(m, mat, velocity=u) for m, u in zip(meshes, v)]
    O.engines = fdem.engines(contact="energy", potential=potential, depth_length=1.0 if potential == "depth" else None,
                             verlet_dist=0.0)
    O.dt = dt
    contact = fdem.engine("mesh_contact")
    p0 = sum(b.momentum() for b in bodies)
    totals, dp, touching = [], [], []

    def sample():
        totals.append(fdem.energy()["total"])
        dp.append(np.abs(sum(b.momentum() for b in bodies) - p0).max())
        touching.append(contact.contactPairs > 0)
    fdem.run(int(round(BOUNCE_TIME / dt)) if steps is None else steps, 10, sample)
    totals = np.array(totals)
    met = any(touching) and not touching[-1]
    return np.abs(totals - totals[0]).max() / totals[0], max(dp), any(touching), met, np.vstack([b.positions() for b in bodies])


def test_depth_bounce_on_arrays_conserves_energy_to_second_order_and_momentum_to_round_off(scene):
    """As tests/test_depth_contact.py's bounce (drift 2.19e-5, 5.05e-6, 1.26e-6 at dt = 8e-3,
    4e-3, 2e-3; |dp| < 1e-15): a wrong or missing normal chain is no gradient, and the drift would
    not fall as dt^2."""
    out = [_bounce(dt) for dt in (8e-3, 4e-3, 2e-3)]
    drift = [o[0] for o in out]
    assert all(o[3] for o in out), "the blocks must meet and separate again"
    assert 3.5 < drift[0] / drift[1] < 4.5 and 3.5 < drift[1] / drift[2] < 4.5
    assert max(o[1] for o in out) < 1e-15  # |p| of each block is 0.05


@pytest.mark.parametrize("potential", ["depth", "body"])
def test_group_pieces_are_bodies_of_their_own(scene, potential):
    """The two blocks as the pieces of one group (their pass with themselves) against two bodies:
    the same motion to the round-off of the summation order, with friction (400 steps at
    dt 4e-3, through the impact). Depth: each piece's free boundary its own (a piece measured to
    the other's would feel no contact where they meet); body: the piece pair is the body pair."""
    old = _bounce(4e-3, friction=0.3, steps=400, potential=potential)
    new = _bounce(4e-3, friction=0.3, steps=400, group=True, potential=potential)
    assert old[2] and new[2]  # they met
    assert np.abs(new[4] - old[4]).max() <= 64 * U * np.abs(old[4]).max()
    assert new[1] < 1e-15


def test_depth_on_arrays_saves_and_loads_bit_for_bit(scene, tmp_path):
    _bounce(4e-3, friction=0.3, steps=400)
    assert fdem.engine("mesh_contact").contactPairs > 0, "the blocks must be in contact when saved"
    path = str(tmp_path / "bounce.yade.gz")
    O.save(path)
    fdem.run(300)
    straight = np.vstack([b.shape.getArray("pos") for b in O.bodies])
    e_straight = fdem.energy()
    O.load(path)
    fdem.run(300)
    assert np.vstack([b.shape.getArray("pos") for b in O.bodies]).tobytes() == straight.tobytes()
    assert fdem.energy() == e_straight


def test_array_potentials_refuse_what_they_cannot_do(scene):
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0, normal_penalty=1.0)
    fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5), mat)
    O.engines = fdem.engines(contact="energy", potential="depth", depth_length=1.0, dt=1e-3)
    fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, origin=(2.0, 0.0)), mat)  # after the engines: no depth data
    with pytest.raises(RuntimeError, match=r"mesh body #1 has no depth data"):
        fdem.run(1)
    O.reset()
    fdem.add_body(fdem.mesh.rectangle(2e-3, 1e-3, 0.5e-3), fdem.material(young=12.5e9, poisson=0.25, density=2400),
                  fracture=fdem.joints(f_t=2e6, c=18e6, phi=0.5, G_I=8.0, G_II=60.0, P_f=125e9))
    for potential in ("body", "depth"):
        with pytest.raises(ValueError, match=f"potential = '{potential}' does not support fracturable bodies"):
            fdem.engines(contact="energy", potential=potential)


def test_group_pieces_have_their_own_depth_data(scene):
    """Two squares as the pieces of one group, the second overlapping the first (its bottom edge 0.1
    above the first's centre node, which is 0.5 from its own boundary): each piece's depth data is
    that of the piece as a body of its own (depths measured to its own free edges only), its node
    indices shifted."""
    mat = fdem.material(young=1.0, poisson=0.25, density=1.0, normal_penalty=1.0)
    meshes = [fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"),
              fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal", origin=(0.0, 0.6))]
    group = fdem.add_group(meshes, mat)
    alone = [fdem.add_body(m, mat) for m in meshes]
    O.engines = fdem.engines(contact="energy", potential="depth", depth_length=1.0)
    g = O.bodies[group.body_id].shape
    shift = np.repeat([0, len(meshes[0].nodes)], [len(m.nodes) for m in meshes])
    parts = [O.bodies[b.body_id].shape for b in alone]
    cat = lambda name: np.concatenate([np.asarray(getattr(p, name)) for p in parts])  # noqa: E731
    np.testing.assert_array_equal(np.asarray(g.depthFreeEdges), cat("depthFreeEdges"))
    np.testing.assert_array_equal(np.asarray(g.depthKinds), cat("depthKinds"))
    np.testing.assert_array_equal(np.asarray(g.depthNodalDepths), cat("depthNodalDepths"))
    neighbours = cat("depthNeighbours").reshape(-1, 2)
    np.testing.assert_array_equal(np.asarray(g.depthNeighbours).reshape(-1, 2), np.where(neighbours >= 0, neighbours + shift[:, None], -1))
    assert np.asarray(g.depthNodalDepths).max() == pytest.approx(0.5)  # the centre node, 0.5 from its own boundary


THREADS_SCRIPT = """
import fdem, numpy as np
mat = fdem.material(young=1e6, poisson=0.25, density=1.0, normal_penalty=1e7, shear_penalty=1e7, friction=0.3)
meshes = [fdem.mesh.rectangle(2.0, 0.5, 0.04, pattern="diagonal"),
          fdem.mesh.rectangle(2.0, 0.5, 0.04, pattern="diagonal", origin=(0.013, 0.499))]
g = fdem.add_group(meshes, mat, velocities=[(0.0, 0.0), (0.1, -1.0)])
O.engines = fdem.engines(contact="energy", potential={potential!r}, dt="auto")
fdem.allow_initial_overlap()
pairs = []
fdem.run(50, 1, lambda: pairs.append(fdem.engine("mesh_contact").contactPairs))
result(dict(x=g.positions().tolist(), v=g.velocities().tolist(), energy=fdem.energy(), pairs=pairs,
            candidates=O.bodies[g.body_id].shape.selfContact.candidatePairs))
"""


@pytest.mark.parametrize("potential", ["body", "depth"])
def test_array_potentials_do_not_depend_on_the_number_of_threads(potential):
    """Two finely meshed blocks pressed into each other as the pieces of a group (> 256 candidates:
    the pass evaluates them in parallel): positions, velocities and ledger equal on 1 and 2 threads."""
    from thread_runs import run_with_threads
    one, two = (run_with_threads(THREADS_SCRIPT.format(potential=potential), n) for n in (1, 2))
    assert one["candidates"] > 256 and max(one["pairs"]) > 100
    for key in ("x", "v", "energy", "pairs"):
        assert one[key] == two[key], key
