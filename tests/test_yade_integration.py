"""The plugin inside YADE: binary compatibility, collider masks and stride, save/load, YADE's own tests."""
import os
import subprocess

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_plugin_reads_what_python_wrote(scene):
    """Guards the ABI: class layouts of the plugin must match Debian's YADE (cmake/YadeAbi.cmake)."""
    from yade.wrapper import Body, FDemAbiProbe, FDemMesh
    from yade.minieigenHP import Vector3
    b = Body(shape=FDemMesh(), groupMask=0b1011)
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
    from yade.wrapper import FDemMeshPair
    a, b = _overlapping_blocks(fdem)
    scene.engines = fdem.engines(verlet_dist=0.0, contact="energy")
    scene.dt = 1e-7
    fdem.allow_initial_overlap()  # overlapping blocks on purpose

    def boxes(body):  # of the elements where the list was built, before the step
        x = body.positions()[body.triangles]
        return x.min(axis=1), x.max(axis=1)
    (lo1, hi1), (lo2, hi2) = boxes(a), boxes(b)
    fdem.run(1)
    pairs = [(i.id1, i.id2) for i in scene.interactions.all()]
    # one interaction, of the two mesh bodies: a body never pairs with itself
    assert pairs == [(a.body_id, b.body_id)], pairs
    # a body without fracture holds no contact table of its elements with each other
    assert not scene.bodies[a.body_id].shape.hasSelfContact and scene.bodies[a.body_id].shape.selfContact is None
    assert not scene.bodies[b.body_id].shape.hasSelfContact and scene.bodies[b.body_id].shape.selfContact is None
    table = scene.interactions[a.body_id, b.body_id].phys
    assert isinstance(table, FDemMeshPair)
    assert table.candidatePairs > 0, "the overlapping strip of the two bodies must give candidate pairs"

    # Every pair of triangles of different bodies whose boxes overlap is found (margin 0), and no other.
    expected = {(i, j) for i in range(len(lo1)) for j in range(len(lo2))
                if np.all(lo1[i] <= hi2[j]) and np.all(lo2[j] <= hi1[i])}
    assert table.candidatePairs == len(expected)
    assert set(table.candidateElements) == expected


def test_deforming_triangle_with_fixed_centroid_gets_fresh_bounds(scene):
    """A body that expands about its centroid does not move its YADE body (the mesh's), but its
    nodes trigger the collider, so when contacts are detected the mesh's box contains its nodes."""
    import __main__
    import fdem
    from yade.wrapper import PyRunner
    mat = fdem.material(young=1e6, poisson=0.2, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="cross", origin=(-0.5, -0.5)), mat)
    engines = fdem.engines(verlet_dist=0.01)
    outside = []

    def check():  # runs right after the collider, where the contact relies on the boxes
        aabb = scene.bodies[body.body_id].bound
        for i, p in enumerate(body.positions()):
            if not (aabb.min[0] <= p[0] <= aabb.max[0] and aabb.min[1] <= p[1] <= aabb.max[1]):
                outside.append((scene.iter, i))

    __main__._fdem_bound_check = check
    scene.engines = engines[:2] + [PyRunner(command="_fdem_bound_check()", iterPeriod=1)] + engines[2:]
    body.fix()  # keep the expansion going
    body.set_velocities(body.positions())  # radial expansion at 1/s
    scene.dt = 1e-3
    fdem.run(60)  # grows by 6 %: six times the 0.01 m sweep distance
    del __main__._fdem_bound_check
    assert scene.iter == 60
    assert np.abs(body.positions() - 1.06 * body.reference_nodes).max() < 1e-12  # it did expand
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
    mat = fdem.material(young=1e9, poisson=0.25, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(0.1, 0.1, 0.05, pattern="diagonal"), mat, fixed=True)
    x = body.positions() * (1.01, 1.0)  # pre-stretch by 1 % in x, then hold
    body.shape.setArray("pos", np.ascontiguousarray(x))
    scene.engines = fdem.engines(dt="auto")
    fdem.run(1)
    first = body.strain_energy()
    assert first > 0
    fdem.run(5)
    assert body.strain_energy() == first
    x = body.positions().copy()
    x[-1, 0] += 1e-4  # a held node teleported: re-evaluate
    body.shape.setArray("pos", x)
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
    """ArrayBody's ids are plain ints: YADE's containers refuse numpy integers."""
    import fdem
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, pattern="diagonal"), mat)
    left = body.nodes_where(lambda x, y: x < 1e-9)
    assert len(left) == 3
    for ids in (body.node_ids, left):
        assert all(type(i) is int for i in ids)
    assert type(body.body_id) is int
    assert body.masses()[body.node_ids[0]] > 0
    assert scene.bodies[body.body_id].shape.discreteBody == body.index
    assert body.positions()[left[0], 0] == 0.0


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


@pytest.mark.parametrize("size, origin", [((2.0, 0.5), (0.0, 0.4)), ((0.5, 2.0), (0.4, 0.0))], ids=["wide", "tall"])
def test_candidate_pairs_are_the_overlapping_boxes_whichever_way_the_bodies_extend(scene, size, origin):
    """The element broad phase sweeps along the axis the elements spread along most (y for the tall
    blocks): every pair of elements of two bodies whose boxes overlap (margin 0) is a candidate, and
    no other."""
    import fdem
    mat = fdem.material(young=1e9, poisson=0.2, density=1000)
    a = fdem.add_body(fdem.mesh.rectangle(*size, 0.25, pattern="diagonal"), mat)
    b = fdem.add_body(fdem.mesh.rectangle(*size, 0.25, pattern="diagonal", origin=origin), mat)
    scene.engines = fdem.engines(verlet_dist=0.0, contact="energy")
    scene.dt = 1e-7
    fdem.allow_initial_overlap()
    x1, x2 = (body.positions()[body.triangles] for body in (a, b))
    lo1, hi1, lo2, hi2 = x1.min(axis=1), x1.max(axis=1), x2.min(axis=1), x2.max(axis=1)
    fdem.run(1)
    table = scene.interactions[a.body_id, b.body_id].phys
    expected = {(i, j) for i in range(len(lo1)) for j in range(len(lo2))
                if np.all(lo1[i] <= hi2[j]) and np.all(lo2[j] <= hi1[i])}
    assert expected and set(table.candidateElements) == expected and table.candidatePairs == len(expected)
