# SPDX-License-Identifier: GPL-2.0-or-later
"""The body-level and depth potentials on groups (FDemMeshContact.potential, arrays/BodyLevel.hpp,
arrays/Depth.hpp): the pieces of a group as bodies of their own (their own free boundary, their own
body pairs, their own depth data) against separate bodies, one and two threads, and the refusals.
Two bodies: tests/test_depth_contact.py, tests/test_contact.py; the cases: tests/test_array_cases.py."""

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
from yade import O  # noqa: E402

U = np.finfo(float).eps


def _bounce(potential, group=False):
    """tests/test_depth_contact.py's bounce (two deformable 1 x 1 blocks of 8 triangles meeting
    off-centre), with friction 0.3 and ``potential``, 400 steps at dt 4e-3 (through the impact), the
    blocks two bodies or (``group``) the pieces of one group; returns (max |dp|, whether they
    touched, the positions)."""
    O.reset()
    mat = fdem.material(young=2.5, poisson=0.25, density=1.0, normal_penalty=1.0, shear_penalty=1.0, friction=0.3)
    meshes = [fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"),
              fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal", origin=(0.3, 1.05))]
    v = [(0.0, 0.05), (0.0, -0.05)]
    bodies = [fdem.add_group(meshes, mat, velocities=v)] if group else \
        [fdem.add_body(m, mat, velocity=u) for m, u in zip(meshes, v)]
    O.engines = fdem.engines(contact="energy", potential=potential, depth_length=1.0 if potential == "depth" else None,
                             verlet_dist=0.0)
    O.dt = 4e-3
    contact = fdem.engine("mesh_contact")
    p0 = sum(b.momentum() for b in bodies)
    dp, touching = [], []

    def sample():
        dp.append(np.abs(sum(b.momentum() for b in bodies) - p0).max())
        touching.append(contact.contactPairs > 0)
    fdem.run(400, 10, sample)
    return max(dp), any(touching), np.vstack([b.positions() for b in bodies])


@pytest.mark.parametrize("potential", ["depth", "body"])
def test_group_pieces_are_bodies_of_their_own(scene, potential):
    """The two blocks as the pieces of one group (their pass with themselves) against two bodies:
    the same motion to the round-off of the summation order. Depth: each piece's free boundary its
    own (a piece measured to the other's would feel no contact where they meet); body: the piece
    pair is the body pair."""
    old, new = _bounce(potential), _bounce(potential, group=True)
    assert old[1] and new[1]  # they met
    assert np.abs(new[2] - old[2]).max() <= 64 * U * np.abs(old[2]).max()
    assert new[0] < 1e-15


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
