"""The plugin inside YADE: binary compatibility, collider masks and stride, save/load, YADE's own tests."""
import os
import subprocess

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_plugin_reads_what_python_wrote(scene):
    """Guards the ABI: class layouts of the plugin must match Debian's YADE (cmake/YadeAbi.cmake)."""
    from yade.wrapper import Body, FDemAbiProbe, FDemNode
    from yade.minieigenHP import Vector3
    b = Body(shape=FDemNode(), groupMask=0b1011)
    b.state.mass = 1.2345
    b.state.pos = Vector3(1.5, -2.25, 3.125)
    b.state.vel = Vector3(-0.5, 0.75, 6.0)
    b.state.blockedDOFs = "zXY"
    scene.dt = 3.5e-7
    bid = scene.bodies.append(b)
    got = FDemAbiProbe().read(bid)
    assert got["id"] == bid
    assert got["mass"] == 1.2345
    assert tuple(got["pos"]) == (1.5, -2.25, 3.125)
    assert tuple(got["vel"]) == (-0.5, 0.75, 6.0)
    # State::DOF_Z | DOF_RX | DOF_RY as bits (x=1, y=2, z=4, rx=8, ry=16, rz=32)
    assert got["blockedDOFs"] == 4 | 8 | 16
    assert got["groupMask"] == 0b1011
    assert got["dt"] == 3.5e-7


def _overlapping_blocks(fdem):
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    a = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.25, pattern="diagonal"), mat)
    b = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.25, pattern="diagonal", origin=(0.9, 0.0)), mat)
    return a, b


def test_triangles_of_one_body_never_become_interactions(scene):
    import fdem
    a, b = _overlapping_blocks(fdem)
    scene.engines = fdem.engines(verlet_dist=0.0)
    scene.dt = 1e-7
    fdem.allow_initial_overlap()  # overlapping blocks on purpose
    fdem.run(1)
    body_of = {int(i): 0 for i in a.triangle_ids} | {int(i): 1 for i in b.triangle_ids}
    pairs = [(i.id1, i.id2) for i in scene.interactions.all()]
    assert pairs, "the overlapping strip of the two bodies must give candidate pairs"
    for id1, id2 in pairs:
        assert id1 in body_of and id2 in body_of, "nodes (mask 0) must never pair"
        assert body_of[id1] != body_of[id2], "triangles of one body must never pair"
    # Every pair of triangles of different bodies whose boxes overlap is found.
    def box(i):
        x = np.array([[v[0], v[1]] for v in (n.state.pos for n in scene.bodies[i].shape.nodes)])
        return x.min(axis=0), x.max(axis=0)
    expected = set()
    for i in a.triangle_ids:
        lo1, hi1 = box(int(i))
        for j in b.triangle_ids:
            lo2, hi2 = box(int(j))
            if np.all(lo1 <= hi2) and np.all(lo2 <= hi1):
                expected.add((min(int(i), int(j)), max(int(i), int(j))))
    assert {(min(p), max(p)) for p in pairs} == expected


def test_deforming_triangle_with_fixed_centroid_gets_fresh_bounds(scene):
    """A body that expands about its centroid hardly moves its elements' bodies, but its nodes
    trigger the collider, so when contacts are detected every element box contains its nodes."""
    import __main__
    import fdem
    from yade.minieigenHP import Vector3
    from yade.wrapper import PyRunner
    mat = fdem.material(young=1e6, poisson=0.2, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="cross", origin=(-0.5, -0.5)), mat)
    engines = fdem.engines(verlet_dist=0.01)
    outside = []

    def check():  # runs right after the collider, where the interaction loop relies on the boxes
        for i in body.triangle_ids:
            aabb = scene.bodies[int(i)].bound
            for n in scene.bodies[int(i)].shape.nodes:
                p = n.state.pos
                if not (aabb.min[0] <= p[0] <= aabb.max[0] and aabb.min[1] <= p[1] <= aabb.max[1]):
                    outside.append((scene.iter, int(i)))

    __main__._fdem_bound_check = check
    scene.engines = engines[:2] + [PyRunner(command="_fdem_bound_check()", iterPeriod=1)] + engines[2:]
    for nid in body.node_ids:
        s = scene.bodies[int(nid)].state
        s.vel = Vector3(s.pos[0], s.pos[1], 0)  # radial expansion at 1/s
        s.blockedDOFs = "xyzXYZ"  # keep the expansion going
    scene.dt = 1e-3
    fdem.run(60)  # grows by 6 %: six times the 0.01 m sweep distance
    del __main__._fdem_bound_check
    assert scene.iter == 60
    assert not outside


def _trajectory_scene(fdem):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=50.0)
    body = fdem.add_body(fdem.mesh.rectangle(0.1, 0.02, 0.01), mat, velocity=(0.3, -0.1))
    body.fix(body.nodes_where(lambda x, y: x < 1e-9))
    return body


def test_save_load_mid_run_continues_bit_for_bit(scene, tmp_path):
    import fdem
    body = _trajectory_scene(fdem)
    scene.engines = fdem.engines(dt="auto")
    fdem.run(50)
    path = str(tmp_path / "mid.yade.gz")
    scene.save(path)
    fdem.run(80)
    straight = body.positions()
    scene.load(path)
    assert scene.iter == 50
    fdem.run(80)
    np.testing.assert_array_equal(body.positions(), straight)


def test_yade_own_test_suite_passes_with_plugin(tmp_path):
    out = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--test"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert "ALL TESTS PASSED" in out.stdout + out.stderr, (out.stdout + out.stderr)[-3000:]


def test_held_still_elements_keep_their_state_and_wake_up_when_released(scene):
    """Elements whose nodes are all held still are not re-evaluated; the stored state must be the
    one they would have, and releasing or moving a node brings them back."""
    import fdem
    from yade.minieigenHP import Vector3
    mat = fdem.material(young=1e9, poisson=0.25, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(0.1, 0.1, 0.05, pattern="diagonal"), mat, fixed=True)
    for nid in body.node_ids:  # pre-stretch by 1 % in x, then hold
        s = scene.bodies[int(nid)].state
        s.pos = Vector3(1.01 * s.pos[0], s.pos[1], 0)
    scene.engines = fdem.engines(dt="auto")
    fdem.run(1)
    first = body.strain_energy()
    assert first > 0
    fdem.run(5)
    assert body.strain_energy() == first
    moved = scene.bodies[int(body.node_ids[-1])].state
    moved.pos = Vector3(moved.pos[0] + 1e-4, moved.pos[1], 0)  # a held node teleported: re-evaluate
    fdem.run(1)
    assert body.strain_energy() != first
    body.release()
    fdem.run(20)
    assert body.kinetic_energy() > 0  # the stretched body springs back


def test_prescribed_dofs_do_not_limit_the_time_step_until_released(scene):
    import fdem
    mat = fdem.material(young=30e9, poisson=0.25, density=2700, damping=1e4)
    base = fdem.add_body(fdem.mesh.rectangle(0.02, 0.005, 0.0025, pattern="diagonal"), mat, fixed=True)
    scene.engines = fdem.engines()
    assert fdem.time_steps()["critical_elements"] == float("inf")  # nothing moves: no dynamics, no limit
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="diagonal", origin=(0, 0.01)), mat)
    free_limit = fdem.time_steps()["critical_elements"]
    block.set_velocity((0.0, -0.01))  # driven: no longer limits the step either
    assert fdem.time_steps()["critical_elements"] == float("inf")
    scene.dt = 3 * free_limit
    fdem.run(3)
    block.release()  # now it is dynamic again, and the same step would blow up
    with pytest.raises(RuntimeError, match="exceeds the critical step"):
        fdem.run(1)
    assert base.mass() > 0


def test_body_ids_index_yade_containers_directly(scene):
    """DiscreteBody's ids are plain ints: YADE's containers refuse numpy integers."""
    import fdem
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat)
    left = body.nodes_where(lambda x, y: x < 1e-9)
    assert len(left) == 3
    for ids in (body.node_ids, body.triangle_ids, left):
        assert all(type(i) is int for i in ids)
    assert scene.bodies[body.node_ids[0]].state.mass > 0
    assert scene.bodies[body.triangle_ids[-1]].shape.discreteBody == body.index
    assert scene.bodies[left[0]].state.pos[0] == 0.0


def test_fixed_body_reports_fixed_and_a_released_one_not(scene):
    import fdem
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat, fixed=True)
    assert body.fixed
    body.release(body.node_ids[:1])
    assert not body.fixed


def test_standard_engines_carry_the_labels_yade_expects(scene):
    """yade.mpy (and YADE users) look the collider up by the label 'collider'."""
    import fdem
    from yade.wrapper import InsertionSortCollider, NewtonIntegrator
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat)
    scene.engines = fdem.engines(contact="energy")
    assert isinstance(fdem.engine("collider"), InsertionSortCollider)
    assert fdem.engine("collider").label == "collider"
    assert isinstance(fdem.engine("newton"), NewtonIntegrator)
