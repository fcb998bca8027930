# Groups (fdem.add_group: many deformable bodies as the pieces of one FDemMesh, meeting through the
# mesh's own contact list) against the same bodies held one per FDemMesh: the same trajectory bit
# for bit, the ledger to round-off; momentum across pieces; save/load; the pieces' diagnostics; what
# it refuses. Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from yade import O  # noqa: E402
from thread_runs import run_with_threads  # noqa: E402

STEPS = 1200
GAP = 0.05e-3


def rock(friction=0.3):
    """Paper 3.1's material (E 30 GPa, P_n = P_s = 90 GPa, eta 9e3), with friction."""
    return fdem.material(young=30e9, poisson=0.25, density=2700, damping=9e3, normal_penalty=90e9, shear_penalty=90e9,
                         friction=friction)


def blocks():
    """Two 10 mm blocks of 1 mm elements ``GAP`` apart, meeting off-centre and obliquely at 5 m/s,
    and a third one above the second, touching nothing until the second is pushed into it."""
    return [fdem.mesh.rectangle(0.01, 0.01, 0.001), fdem.mesh.rectangle(0.01, 0.01, 0.001, origin=(0.01 + GAP, 0.003)),
            fdem.mesh.rectangle(0.01, 0.01, 0.002, pattern="cross", origin=(0.01 + GAP, 0.013 + GAP))]


VELOCITIES = [(5.0, 1.0), (0.0, -1.0), (0.0, -3.0)]


def build(grouped, contact="energy"):
    mat = rock()
    if grouped:
        bodies = [fdem.add_group(blocks(), mat, velocities=VELOCITIES)]
    else:
        bodies = [fdem.add_body(m, mat, velocity=v) for m, v in zip(blocks(), VELOCITIES)]
    O.engines = fdem.engines(contact=contact, dt="auto")
    return bodies


def positions(bodies):
    return np.vstack([b.positions() for b in bodies]), np.vstack([b.velocities() for b in bodies])


@pytest.mark.parametrize("contact", ["energy", "munjiza"])
def test_group_moves_its_pieces_exactly_as_separate_array_bodies(scene, contact):
    out = {}
    for grouped in (False, True):
        O.reset()
        bodies = build(grouped, contact)
        peak = [0.0]

        def watch():
            peak[0] = max(peak[0], fdem.energy()["contact"])

        fdem.run(STEPS, every=20, callback=watch)
        out[grouped] = positions(bodies) + (fdem.energy(), peak[0])
    (x0, v0, e0, peak0), (x1, v1, e1, peak1) = out[False], out[True]
    assert peak0 > 1e-3 * 0.5 * 2700 * 1e-4 * 26  # the blocks met
    assert e0["friction"] > 0  # and slid
    # The same element pairs in the same order with the same roles (a piece's elements come in the
    # order of the pieces, as the bodies' ids do), so the same forces bit for bit.
    np.testing.assert_array_equal(x1, x0)
    np.testing.assert_array_equal(v1, v0)
    # The ledger sums the nodes of all pieces in one pass instead of body by body: round-off.
    for k in e0:
        assert abs(e1[k] - e0[k]) <= 1e-12 * max(1.0, abs(e0["total"])), k


def test_pieces_exchange_momentum_and_keep_the_total(scene):
    group, = build(True)
    p0 = group.piece_momenta().sum(axis=0)
    m = group.piece_masses()
    np.testing.assert_allclose(m, [2700 * 1e-4] * 3, rtol=1e-12)
    assert group.piece_count == 3 and len(group.piece_nodes(2)) == len(blocks()[2].nodes)
    fdem.run(STEPS)
    p = group.piece_momenta()
    # each piece changed its momentum by the contact, the total kept to round-off (no gravity)
    assert abs(p[0, 0] - m[0] * 5.0) > 0.05 * m[0] * 5.0
    np.testing.assert_allclose(p.sum(axis=0), p0, atol=1e-12 * np.abs(p0).sum())
    np.testing.assert_allclose(group.piece_velocities(), p / m[:, None], rtol=1e-14)
    np.testing.assert_allclose(group.momentum(), p.sum(axis=0), rtol=1e-12)
    np.testing.assert_allclose(group.piece_kinetic_energies().sum(), group.kinetic_energy(), rtol=1e-12)


def test_contact_elements_inside_a_group_are_its_pieces_meeting(scene):
    """ArrayBody.contact_elements(itself): the element pairs of the group's own table, each once (its
    lower element first), every one between two pieces; all the pairs in contact in the scene."""
    group, = build(True)
    fdem.run(STEPS // 2)  # the first two pieces in contact
    mine, theirs = group.contact_elements(group)
    assert mine.dtype == theirs.dtype == np.int64 and len(mine) == fdem.engine("mesh_contact").contactPairs > 0
    assert (mine < theirs).all()
    pieces = group.element_pieces
    assert (pieces[mine] != pieces[theirs]).all()
    assert (0, 1) in set(zip(pieces[mine], pieces[theirs]))


def test_one_piece_never_touches_itself(scene):
    mat = rock()
    group = fdem.add_group([fdem.mesh.rectangle(0.01, 0.01, 0.001)], mat, velocities=(1.0, 0.0))
    O.engines = fdem.engines(contact="energy", dt="auto")
    fdem.run(10)
    pair = O.bodies[group.body_id].shape.selfContact
    assert pair.candidatePairs == 0  # every element pair of the block is one piece's
    assert fdem.energy()["contact"] == 0


def test_saved_and_loaded_group_continues_the_same_trajectory(scene, tmp_path):
    group, = build(True)
    fdem.run(STEPS // 2)  # the pieces in contact
    path = str(tmp_path / "group.yade.gz")
    O.save(path)
    fdem.run(STEPS // 2)
    straight = positions([group]), fdem.energy()
    O.load(path)
    fdem.run(STEPS // 2)
    resumed = positions([group]), fdem.energy()
    np.testing.assert_array_equal(resumed[0][0], straight[0][0])
    np.testing.assert_array_equal(resumed[0][1], straight[0][1])
    assert resumed[1] == straight[1]


def test_group_time_steps_are_those_of_the_separate_bodies(scene):
    build(True)
    grouped = fdem.time_steps()
    O.reset()
    build(False)
    separate = fdem.time_steps()
    for k in ("critical_elements", "critical_contact", "recommended"):
        assert grouped[k] == pytest.approx(separate[k], rel=1e-12), k


def test_group_refuses_bad_pieces_and_velocities(scene):
    mat = rock()
    two_regions = fdem.mesh.Mesh(np.vstack([blocks()[0].nodes, blocks()[0].nodes + 0.02]),
                                 np.vstack([blocks()[0].triangles, blocks()[0].triangles + len(blocks()[0].nodes)]))
    with pytest.raises(ValueError, match="piece 1: the mesh has 2 disconnected regions"):
        fdem.add_group([blocks()[0], two_regions], mat)
    split = fdem.mesh.Mesh([(0, 0), (1e-3, 0), (1e-3, 1e-3), (0, 0), (1e-3, 1e-3), (0, 1e-3)], [(0, 1, 2), (3, 4, 5)])
    with pytest.raises(ValueError, match="piece 2: nodes 0 and 3 coincide"):  # the diagonal's nodes doubled
        fdem.add_group(blocks()[:2] + [split], mat)
    with pytest.raises(ValueError, match=r"one per piece \(3 x 2\)"):
        fdem.add_group(blocks(), mat, velocities=[(1.0, 0.0)] * 2)
    with pytest.raises(ValueError, match="piece 1 has the velocity"):
        fdem.add_group(blocks(), mat, velocities=[(1.0, 0.0), (np.nan, 0.0), (0.0, 0.0)])
    with pytest.raises(ValueError, match="at least one piece"):
        fdem.add_group([], mat)
    assert len(O.bodies) == 0  # nothing added by a refused group
    group = fdem.add_group(blocks(), mat)
    shape = O.bodies[group.body_id].shape
    pieces = np.frombuffer(shape.getArray("elementPiece"), dtype=np.int32).copy()
    pieces[0] = 1  # element 0's nodes are also piece 0's
    shape.setArray("elementPiece", pieces)
    with pytest.raises(ValueError, match="belongs to pieces"):
        shape.validate()
    shape.setArray("elementPiece", pieces[:-1].copy())
    with pytest.raises(ValueError, match="elementPiece holds"):
        shape.validate()


def test_a_pile_as_a_group_does_not_depend_on_the_number_of_threads(scene):
    # 60 blocks in touch (> 2,000 element pairs: the contact pass evaluates them in parallel blocks)
    body = ("import fdem\nfrom fdem.cases import pile\n"
            "s = pile.build('energy/paper', blocks=60)\nfdem.run(300)\n"
            "g = s.bodies['pile']\n"
            "result({'x': g.positions().tolist(), 'v': g.velocities().tolist(), 'energy': fdem.energy(),"
            " 'pairs': fdem.engine('mesh_contact').contactPairs})\n")
    one, two = (run_with_threads(body, n) for n in (1, 2))
    assert one["pairs"] > 1000
    for key in ("x", "v", "energy", "pairs"):
        assert one[key] == two[key], key
