# Fracturable bodies (fdem.add_body(..., fracture=...): the joints in the FDemMesh, stepped by
# FDemMeshJoints; the pieces meet through FDemMeshContact): breakage, momentum, threads, save/load,
# time steps and bad arrays. Run with scripts/yade-fdem --python -m pytest (the `scene` fixture
# gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from yade import O  # noqa: E402
from thread_runs import run_with_threads  # noqa: E402

ROCK = dict(young=30e9, poisson=0.25, density=2700, normal_penalty=300e9, shear_penalty=30e9)
LAW = dict(f_t=3e6, c=10e6, phi=0.5, G_I=10.0, G_II=50.0, P_f=300e9)
SIDE, H = 0.006, 0.0015
SPEED = 20.0
COLLISION_STEPS = 600  # through the impact: ~50 joints broken, pieces in contact
BREAK_STEPS = 300  # 42 (energy) and 50 (Munjiza) joints broken by then


def collision(friction=0.5, contact="energy", track_energy=True):
    """Two fracturable 6 mm blocks of 1.5 mm elements meeting off-centre at 20 m/s each in free space:
    joints break under the impact, the pieces of each block meet each other and the other block."""
    rock = fdem.material(friction=friction, **ROCK)
    law = fdem.joints(**LAW)
    a = fdem.add_body(fdem.mesh.rectangle(SIDE, SIDE, H), rock, velocity=(SPEED, 0.0), fracture=law)
    b = fdem.add_body(fdem.mesh.rectangle(SIDE, SIDE, H, origin=(SIDE + 0.05e-3, 0.4 * SIDE)), rock, velocity=(-SPEED, 0.0),
                      fracture=law)
    O.engines = fdem.engines(contact=contact, dt="auto", track_energy=track_energy)
    return a, b


def pulled_bar():
    """A fracturable 12 x 3 mm bar, its left end held and its right end pulled at 2 m/s, no contact:
    the joints open in mode I until the bar breaks."""
    rock = fdem.material(**ROCK)
    bar = fdem.add_body(fdem.mesh.rectangle(0.012, 0.003, H), rock, fracture=fdem.joints(**LAW))
    bar.fix(bar.nodes_where(lambda x, y: x < 1e-9))
    bar.set_velocity((2.0, 0.0), bar.nodes_where(lambda x, y: x > 0.012 - 1e-9))
    O.engines = fdem.engines(contact=None, dt="auto")
    return bar


def outcome(bodies):
    e = fdem.energy()
    return {"x": np.vstack([b.positions() for b in bodies]), "v": np.vstack([b.velocities() for b in bodies]),
            "energy": e, "cracks": [sorted((c["iteration"], c["mode"]) for c in b.cracks()) for b in bodies]}


def test_pulled_bar_breaks_in_mode_I_on_arrays(scene):
    bar = pulled_bar()
    fdem.run(3000)
    assert bar.joint_broken().sum() > 0 and fdem.energy()["fracture"] > 0  # the bar broke
    assert {c["mode"] for c in bar.cracks()} == {"I"}  # pulled apart: in tension


@pytest.mark.parametrize("contact", ["energy", "munjiza"])
def test_fracturing_collision_on_arrays_breaks_both_blocks_and_keeps_momentum(scene, contact):
    a, b = collision(contact=contact)
    p0 = a.momentum() + b.momentum()
    fdem.run(BREAK_STEPS)
    broken = [int(body.joint_broken().sum()) for body in (a, b)]
    assert sum(broken) >= 10 and all(n > 0 for n in broken)  # the impact broke joints in both blocks
    e = fdem.energy()
    assert e["friction"] > 0 and e["handover"] >= 0
    assert np.abs(a.momentum() + b.momentum() - p0).max() < 1e-14 * a.mass() * SPEED  # free space: round-off


@pytest.mark.parametrize("contact", ["energy", "munjiza"])
def test_joints_move_the_same_without_the_energy_ledger(scene, contact):
    # Without O.trackEnergy the joints skip their works (kernels/Joint.hpp, energy = false): the
    # forces, damage, sliders and breakage must not change by a bit.
    runs = []
    for track in (True, False):
        O.reset()
        a, b = collision(contact=contact, track_energy=track)
        fdem.run(COLLISION_STEPS)
        runs.append({"x": np.vstack([a.positions(), b.positions()]), "v": np.vstack([a.velocities(), b.velocities()]),
                     "damage": np.concatenate([a.joint_damage(), b.joint_damage()]),
                     "slips": np.concatenate([a.joint_slips(), b.joint_slips()]),
                     "cracks": [sorted((c["iteration"], c["mode"]) for c in body.cracks()) for body in (a, b)],
                     "stored": [j["stored_energy"] for body in (a, b) for j in body.joints()],
                     "engine": fdem.fracture.joints_engine().jointEnergy})
    tracked, untracked = runs
    assert tracked["engine"] > 0 and any(e > 0 for e in tracked["stored"])
    assert untracked["engine"] == 0 and not any(untracked["stored"])  # not computed, and no stale values
    assert sum(len(c) for c in tracked["cracks"]) >= 10  # joints broke, pieces in contact
    for key in ("x", "v", "damage", "slips"):
        np.testing.assert_array_equal(untracked[key], tracked[key], err_msg=key)
    assert untracked["cracks"] == tracked["cracks"]


def joint_works(bodies):
    """The joints' works so far (the energy ledger's, kernels/Joint.hpp JointElementWorks)."""
    return {"ledger": np.concatenate([b.joint_ledger_work() for b in bodies]),
            "law": np.concatenate([b.joint_work() for b in bodies]),
            "released": np.concatenate([b._array("jointReleased") for b in bodies]),
            "broken": np.concatenate([b.joint_broken() for b in bodies])}


def test_a_ledger_started_mid_run_books_the_joints_works_from_then_on(scene):
    # A scene without the ledger keeps no joint works; when O.trackEnergy comes on they start from
    # the tractions of the joints' history (arrays/JointPasses.hpp, restartJointWorks), so from then
    # on every joint's ledger work, law work and released energy grow by what a run tracked from
    # the start adds over the same steps, to rounding.
    half = COLLISION_STEPS // 2
    a, b = collision(track_energy=True)
    fdem.run(half)
    start = joint_works((a, b))
    fdem.run(COLLISION_STEPS - half)
    tracked = joint_works((a, b))
    O.reset()
    a, b = collision(track_energy=False)
    fdem.run(half)
    untracked = joint_works((a, b))
    assert not (untracked["ledger"].any() or untracked["law"].any() or untracked["released"].any())  # none kept
    with pytest.raises(ValueError, match="jointNormalStress"):
        a.shape.getArray("jointNormalStress")  # the last tractions: kept with the ledger only
    O.trackEnergy = True
    fdem.run(COLLISION_STEPS - half)
    late = joint_works((a, b))
    np.testing.assert_array_equal(late["broken"], tracked["broken"])
    assert (tracked["broken"] & ~start["broken"]).sum() >= 5  # joints broke after the switch
    assert np.count_nonzero(start["ledger"]) > 0.9 * len(start["ledger"])  # and nearly all were loaded at it
    for key in ("ledger", "law", "released"):
        grown = tracked[key] - start[key]
        assert np.abs(grown).max() > 0, key
        np.testing.assert_allclose(late[key], grown, rtol=0, atol=1e-12 * np.abs(tracked[key]).max(), err_msg=key)
    assert a.shape.getArray("jointNormalStress")  # kept again


def test_array_joints_do_not_depend_on_the_number_of_threads(scene):
    body = ("import fdem, test_array_joints as t\n"
            "a, b = t.collision()\nfdem.run(t.COLLISION_STEPS)\n"
            "result({'x': [a.positions().tolist(), b.positions().tolist()], 'energy': fdem.energy(),"
            " 'broken': [int(a.joint_broken().sum()), int(b.joint_broken().sum())]})\n")
    one, two = (run_with_threads(body, n) for n in (1, 2))
    assert sum(one["broken"]) > 0
    for key in ("x", "energy", "broken"):
        assert one[key] == two[key], key


def test_saved_and_loaded_fracturing_scene_continues_the_same_run(scene, tmp_path):
    a, b = collision()
    fdem.run(COLLISION_STEPS // 2)
    assert a.joint_broken().any() or b.joint_broken().any()  # saved with joints broken and pieces in contact
    path = str(tmp_path / "scene.yade.gz")
    O.save(path)
    fdem.run(COLLISION_STEPS // 2)
    straight = outcome((a, b))
    O.load(path)
    fdem.run(COLLISION_STEPS // 2)
    resumed = outcome((a, b))
    np.testing.assert_array_equal(resumed["x"], straight["x"])
    np.testing.assert_array_equal(resumed["v"], straight["v"])
    assert resumed["energy"] == straight["energy"]
    assert resumed["cracks"] == straight["cracks"]


def test_a_step_above_the_combined_bound_stops_the_run_on_arrays(scene):
    collision()
    O.dt = 1.05 * fdem.time_steps()["critical_combined"]
    with pytest.raises(RuntimeError, match="exceeds the critical step .* joints and elements"):
        fdem.run(1)


def test_pieces_of_an_array_body_meet_only_where_joints_broke(scene):
    """Contact inside a fracturable body acts on the pairs its broken joints released: none while
    every joint is intact, however the joints deform."""
    a, b = collision(friction=0.0)
    fdem.run(20)  # the blocks have not met yet
    assert fdem.energy()["contact"] == 0 and not a.joint_broken().any()
    pairs = a.shape.selfContact
    assert pairs.listBuilds == 1  # built at the first step, at the reference positions
    # the candidates: pairs of elements whose boxes, grown by the margin, overlap and that share no
    # vertex of the mesh (pairs sharing an edge or a vertex are held by intact joints)
    x = a.reference_nodes[np.arange(3 * len(a.triangles)).reshape(-1, 3)]
    margin = fdem.engine("collider").verletDist
    lo, hi = x.min(axis=1) - margin, x.max(axis=1) + margin
    vertex = np.frombuffer(a.shape.getArray("elementVertex"), dtype=np.int32).reshape(-1, 3)
    free = [(i, j) for i in range(len(x)) for j in range(i + 1, len(x))
            if (lo[i] <= hi[j]).all() and (lo[j] <= hi[i]).all() and not set(vertex[i]) & set(vertex[j])]
    assert pairs.candidatePairs == len(free)
    assert len(pairs.elements1) == 0
    fdem.run(COLLISION_STEPS - 20)
    assert a.joint_broken().any()
    assert a.shape.selfContact.candidatePairs > 0


def test_bad_joint_arrays_stop_the_run_naming_the_joint(scene):
    a, _ = collision()
    joints = a.joint_nodes().copy()
    joints[3, [0, 1]] = joints[3, [1, 0]]  # joint 3's edge run clockwise
    a.shape.setArray("joints", np.ascontiguousarray(joints.ravel()))
    with pytest.raises(ValueError, match="joint 3: nodes 0 -> 1 must be an edge of element"):
        fdem.run(1)
    a.shape.setArray("joints", np.ascontiguousarray(joints[:-1].ravel()))
    with pytest.raises(ValueError, match="joint arrays differ in length"):
        fdem.run(1)


def _flat(records):
    return np.ascontiguousarray(records).ravel()


def test_joints_given_again_keep_their_history(scene):
    """FDemMesh.setArray('joints') keeps the history of each joint whose four nodes are those of a
    joint before it (a broken joint stays broken: nothing heals); only a new joint starts intact."""
    a, b = collision()
    fdem.run(COLLISION_STEPS // 2)
    before = {"broken": a.joint_broken(), "damage": a.joint_damage(), "work": a.joint_ledger_work(),
              "at": a._array("jointBrokenAt", dtype=np.int32), "modes": a._array("jointModes", columns=2),
              "cracks": sorted((c["iteration"], c["mode"]) for c in a.cracks())}
    assert before["broken"].any() and (before["damage"] > 0).sum() > before["broken"].sum()
    assert ((before["at"] >= 0) == before["broken"]).all() and (before["modes"][before["broken"]].sum(axis=1) > 0).all()
    order = np.arange(a.joint_count)[::-1]  # the same joints, listed backwards
    nodes, elements, lengths = a.joint_nodes(), a.joint_elements(), a.joint_lengths()
    a.shape.setArray("jointElements", _flat(elements[order]))
    a.shape.setArray("jointLength", _flat(lengths[order]))
    a.shape.setArray("joints", _flat(nodes[order]))
    np.testing.assert_array_equal(a.joint_broken(), before["broken"][order])
    np.testing.assert_array_equal(a.joint_damage(), before["damage"][order])
    np.testing.assert_array_equal(a.joint_ledger_work(), before["work"][order])
    np.testing.assert_array_equal(a._array("jointBrokenAt", dtype=np.int32), before["at"][order])  # the crack records follow
    np.testing.assert_array_equal(a._array("jointModes", columns=2), before["modes"][order])
    assert sorted((c["iteration"], c["mode"]) for c in a.cracks()) == before["cracks"]
    renamed = nodes[order].copy()
    renamed[0] = renamed[0][[1, 0, 3, 2]]  # joint 0's nodes in another order: not a joint before
    a.shape.setArray("joints", _flat(renamed))
    assert not a.joint_broken()[0] and (a.joint_damage()[0] == 0).all()
    np.testing.assert_array_equal(a.joint_broken()[1:], before["broken"][order][1:])
    assert a._array("jointBrokenAt", dtype=np.int32)[0] == -1 and (a._array("jointModes", columns=2)[0] == 0).all()
    np.testing.assert_array_equal(a._array("jointBrokenAt", dtype=np.int32)[1:], before["at"][order][1:])


def test_without_the_vertex_rule_elements_sharing_a_vertex_are_contact_candidates(scene):
    """FDemMesh.vertexRule = False: the pairs of an intact fracturable body that share one vertex
    of the mesh (and no edge) are candidates like the pairs that share none; those sharing an edge
    stay the joints'."""
    a, b = collision(friction=0.0)
    a.shape.vertexRule = False
    fdem.run(20)  # the blocks have not met yet, no joint broken
    assert not a.joint_broken().any()
    x = a.reference_nodes[np.arange(3 * len(a.triangles)).reshape(-1, 3)]
    margin = fdem.engine("collider").verletDist
    lo, hi = x.min(axis=1) - margin, x.max(axis=1) + margin
    vertex = np.frombuffer(a.shape.getArray("elementVertex"), dtype=np.int32).reshape(-1, 3)
    shared = [[len(set(vertex[i]) & set(vertex[j])) for j in range(len(x))] for i in range(len(x))]
    near = [(i, j) for i in range(len(x)) for j in range(i + 1, len(x)) if (lo[i] <= hi[j]).all() and (lo[j] <= hi[i]).all()]
    candidates = [p for p in near if shared[p[0]][p[1]] < 2]
    assert sum(1 for i, j in candidates if shared[i][j] == 1) > 0
    assert a.shape.selfContact.candidatePairs == len(candidates)
    assert fdem.energy()["contact"] == 0  # vertex neighbours touch at a point: no overlap


def test_a_joint_of_zero_length_stops_the_run_naming_it(scene):
    bar = pulled_bar()
    fdem.run(10)
    x = bar.positions().copy()
    x[bar.joint_nodes()[0]] = x[bar.joint_nodes()[0][0]]  # its four nodes at one point: no frame, no finite force
    bar.shape.setArray("pos", np.ascontiguousarray(x))
    with pytest.raises(RuntimeError, match="FDemMeshJoints: non-finite force of joint 0 "):
        fdem.run(1)
