"""Distributed runs on YADE's MPI module yade.mpy (fdem.mpi): a case split over 2 and 3 ranks
follows the serial run, with mirrors coming and going (tests/mpi_history.py runs the cases), on
node bodies and on bodies held as arrays (whole mesh bodies per rank, their node states shipped
next to mpy's)."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DRIVER = os.path.join(REPO, "tests", "mpi_history.py")
MPIEXEC = shutil.which("mpiexec")
needs_mpiexec = pytest.mark.skipif(MPIEXEC is None, reason="no mpiexec (Debian: openmpi-bin python3-mpi4py)")

# (core, case, ranks, driver options, the owner rank of each body, whether the mirrors change)
RUNS = [
    # node bodies: delete with the node-body core (the array rows below cover each case)
    ("bodies", "collision", 2, (), {"block1": 1, "block2": 1}, True),
    ("bodies", "collision", 3, (), {"block1": 1, "block2": 2}, True),                      # a pair of two workers
    ("bodies", "incline", 2, (), {"block": 1, "incline": 0}, True),                       # the master's incline
    ("bodies", "incline", 3, ("--fixed-on-workers",), {"block": 2, "incline": 1}, True),   # the fixed incline on a worker
    # whole mesh bodies: a mirror comes when the bodies' bounds meet; on the incline the block and the
    # incline are each other's mirrors throughout (never none), their node states shipped every step
    ("arrays", "collision", 2, (), {"block1": 1, "block2": 1}, True),
    ("arrays", "collision", 3, (), {"block1": 1, "block2": 2}, True),
    ("arrays", "collision", 3, ("--model", "munjiza"), {"block1": 1, "block2": 2}, True),  # six slides per pair on both ranks
    ("arrays", "incline", 2, (), {"block": 1, "incline": 0}, False),
    ("arrays", "incline", 3, ("--fixed-on-workers",), {"block": 2, "incline": 1}, False),
    ("arrays", "fracture", 3, (), {"block1": 1, "block2": 2}, True),                       # joints breaking on two workers
    ("arrays", "groups", 3, (), {"group1": 1, "group2": 2}, True),                          # pieces meeting inside and across
]


def _history(tmp_path, case, core, ranks=None, options=()):
    out = tmp_path / f"{case}-{core}-{'-'.join(options).replace('/', '')}-{ranks or 'serial'}.json"
    cmd = [os.path.join(REPO, "scripts", "yade-fdem"), "--python", DRIVER, case, str(out), "--core", core, *options]
    if ranks:
        cmd = [MPIEXEC, "-n", str(ranks), "--oversubscribe", *cmd, "--mpi"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    with open(out) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    cache = {}

    def get(case, core, model=()):
        if (case, core, model) not in cache:
            cache[case, core, model] = _history(tmp_path_factory.mktemp("serial"), case, core, options=model)
        return cache[case, core, model]
    return get


def _model(options):
    """The driver's model options among ``options`` (what the serial run must share)."""
    k = list(options).index("--model") if "--model" in options else -1
    return tuple(options[k:k + 2]) if k >= 0 else ()


@needs_mpiexec
@pytest.mark.parametrize("core, case, ranks, options, owners, mirrors_change", RUNS,
                         ids=["-".join([r[0], r[1], *_model(r[3])[1:], f"{r[2]}ranks"]) for r in RUNS])
def test_distributed_run_follows_the_serial_one(tmp_path, serial, core, case, ranks, options, owners, mirrors_change):
    ref, par = serial(case, core, _model(options)), _history(tmp_path, case, core, ranks, options)
    assert par["owners"] == owners
    assert par["steps"] == ref["steps"]
    mirrors = np.array(par["mirrors"])
    if len(set(owners.values())) > 1:
        if mirrors_change:
            assert mirrors.max() > mirrors.min(), "the mirrors must change during the run"
        else:
            assert mirrors.min() > 0, "the bodies in contact must be mirrored throughout"
    bodies = sorted(owners)
    for what in ("momentum", "centroid", "resultant_force"):
        got = np.array([par[f"{b}/{what}"] for b in bodies])
        want = np.array([ref[f"{b}/{what}"] for b in bodies])
        scale = np.abs(want).max()
        # the ranks sum a node's contact forces in another order: round-off, measured in the report
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14 * scale, err_msg=what)
    keys = sorted(ref["ledger"][0])
    got = np.array([[e[k] for k in keys] for e in par["ledger"]])
    want = np.array([[e[k] for k in keys] for e in ref["ledger"]])
    # the reduction sums the ranks' entries in another order: round-off (measured <= 4.6e-16)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max(), err_msg=str(keys))


@pytest.mark.parametrize("core", ["arrays", "bodies"])  # 'bodies': delete with the node-body core
def test_serial_histories_hold_the_physics(serial, core):
    """What the distributed runs are compared with: the collision conserves momentum and hands it
    over; the launched block slides down the incline; both ledgers close."""
    from fdem.cases import collision, incline
    c = serial("collision", core)
    p0 = collision.block_mass() * collision.V0
    total = np.array(c["block1/momentum"]) + np.array(c["block2/momentum"])
    np.testing.assert_allclose(total, [[p0, 0.0]] * len(total), rtol=0, atol=1e-13 * p0)
    assert c["block2/momentum"][-1][0] > 0.5 * p0, "the blocks must have collided"
    s = serial("incline", core)
    travel = (np.array(s["block/centroid"][-1]) - np.array(s["block/centroid"][0])) @ incline.TANGENT
    assert travel > 0
    # the impact's integration error (measured 4.7e-4 of the kinetic energy); the slide's 4.1e-9
    for h, bound in ((c, 1e-3), (s, 1e-7)):
        closed = [e["total"] + e["dissipated"] - e["boundary_work"] for e in h["ledger"]]
        assert np.ptp(closed) < bound * abs(h["ledger"][0]["kinetic"])


@pytest.mark.parametrize("case, a, b", [("fracture", "block1", "block2"), ("groups", "group1", "group2")])
def test_serial_free_histories_conserve_momentum_and_meet(serial, case, a, b):
    """The free cases compared distributed (arrays): the fracturing collision (equal and opposite
    blocks, joints break: fracture work booked) and the two groups (the left driven into the right,
    which takes momentum): the total momentum stays its initial value."""
    h = serial(case, "arrays")
    p = np.array(h[f"{a}/momentum"]) + np.array(h[f"{b}/momentum"])
    p0 = np.abs(h[f"{a}/momentum"][0]).max()
    np.testing.assert_allclose(p, p[:1].repeat(len(p), axis=0), rtol=0, atol=1e-13 * p0)
    assert h[f"{a}/momentum"][-1][0] < 0.9 * h[f"{a}/momentum"][0][0], "the bodies must have met"
    if case == "fracture":
        assert h["ledger"][-1]["fracture"] > 0, "joints must have broken"


# --- the split and what is refused (no MPI needed) ------------------------------------------------
def _row_of_blocks(fdem, sizes, core, base=True):
    """Blocks of 10 mm side meshed at ``sizes`` in a row along x (shuffled), on a fixed slab."""
    mat = fdem.material(young=1e9, poisson=0.25, density=1000)
    order = [k for k in (3, 0, 5, 1, 4, 2) if k < len(sizes)]  # not added in x order
    blocks = [fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, sizes[k], origin=(0.012 * k, 0.0)), mat, core=core) for k in order]
    if base:
        blocks.append(fdem.add_body(fdem.mesh.rectangle(0.08, 0.01, 0.01, origin=(0.0, -0.0101)), mat, fixed=True, core=core))
    return blocks


@pytest.mark.parametrize("core", ["arrays", "bodies"])  # 'bodies': delete with the node-body core
@pytest.mark.parametrize("ranks", [2, 3, 4])
def test_split_gives_workers_contiguous_whole_bodies_balanced_by_triangles(scene, ranks, core):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.002, 0.005, 0.0025, 0.01, 0.004, 0.003], core=core)
    owners = fdem.mpi.split(bodies, ranks)
    assert owners[-1] == 0 and all(1 <= r < ranks for r in owners[:-1])  # the fixed slab on the master
    x = [b.centroid()[0] for b in bodies[:-1]]
    along = [r for _, r in sorted(zip(x, owners[:-1]))]
    assert along == sorted(along) and set(along) == set(range(1, ranks))  # contiguous runs, every worker busy
    load = [sum(len(b.triangles) for b, r in zip(bodies, owners) if r == w) for w in range(1, ranks)]
    total, largest = sum(load), max(len(b.triangles) for b in bodies[:-1])
    assert max(load) <= total / (ranks - 1) + largest  # balanced to within one body


@pytest.mark.parametrize("core", ["arrays", "bodies"])  # 'bodies': delete with the node-body core
def test_split_on_one_rank_and_with_too_few_bodies(scene, core):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.005, 0.005], core=core)
    assert fdem.mpi.split(bodies, 1) == [0, 0, 0]
    with pytest.raises(ValueError, match="2 bodies for 3 workers"):
        fdem.mpi.split(bodies, 4)
    assert sorted(fdem.mpi.split(bodies, 4, fixed_on_master=False)) == [1, 2, 3]
    with pytest.raises(ValueError, match="ranks = 0"):
        fdem.mpi.split(bodies, 0)
    bodies[-1].set_velocity((0.1, 0.0))  # held, but moving: mpy would not ship its states from the master
    assert bodies[-1].fixed and fdem.mpi.split(bodies, 3)[-1] != 0


@pytest.mark.parametrize("core", ["arrays", "bodies"])  # 'bodies': delete with the node-body core
def test_distribute_refuses_what_mpy_cannot_carry(scene, core):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.005, 0.005], core=core)
    for potential in ("body", "depth"):
        scene.engines = fdem.engines(contact="energy", potential=potential)
        with pytest.raises(ValueError, match=f"potential = '{potential}'"):
            fdem.mpi.distribute(bodies)
    scene.engines = fdem.engines(contact="energy")
    first = bodies[-1].node_ids[0] if core == "bodies" else bodies[-1].body_id  # a YADE body of the slab
    with pytest.raises(ValueError, match=f"body #{first} belongs to none"):
        fdem.mpi.distribute(bodies[:-1])


def test_distribute_refuses_what_it_cannot_carry_on_arrays(scene):
    """Bodies held as arrays: a body not given, another shape in the scene and a mix of the two
    cores are refused by name, before mpy is touched."""
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    from yade import utils
    bodies = _row_of_blocks(fdem, [0.005, 0.005], core="arrays")
    node_body = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.1, 0.0)), bodies[0].material,
                              core="bodies")  # no contact yet
    with pytest.raises(ValueError, match="bodies of both cores"):
        fdem.mpi.distribute(bodies + [node_body])
    for i in list(node_body.node_ids) + list(node_body.triangle_ids):
        scene.bodies.erase(int(i))
    scene.engines = fdem.engines(contact="energy")
    with pytest.raises(ValueError, match=f"body #{bodies[-1].body_id} belongs to none"):
        fdem.mpi.distribute(bodies[:-1])
    sphere = scene.bodies.append(utils.sphere((0.2, 0.0, 0.0), 0.001))
    with pytest.raises(ValueError, match=rf"body #{sphere} is a Sphere: fdem.mpi distributes FDEM bodies held as arrays"):
        fdem.mpi.distribute(bodies)


def test_mirror_node_states_and_master_forces(scene):
    """What fdem.mpi ships of a mesh body: its node positions and velocities set on a mirror
    without counting as an assignment (the revision, hence the Verlet lists and element data, stay),
    and forces added to the last step's; a buffer of another size is refused by name."""
    fdem = pytest.importorskip("fdem")
    block = _row_of_blocks(fdem, [0.005], base=False, core="arrays")[0]
    mesh, n = block.shape, len(block.node_ids)
    x, v = block.positions() + 1e-4, np.random.default_rng(1).normal(size=(n, 2))
    revision = mesh.revision
    mesh.setNodeStates(np.concatenate([x.ravel(), v.ravel()]))
    assert mesh.revision == revision
    np.testing.assert_array_equal(block.positions(), x)
    np.testing.assert_array_equal(block.velocities(), v)
    np.testing.assert_array_equal(np.frombuffer(mesh.nodeStates()), np.concatenate([x.ravel(), v.ravel()]))
    mesh.addForces(v.ravel().copy())
    mesh.addForces(v.ravel().copy())
    np.testing.assert_array_equal(block.forces(), 2 * v)
    with pytest.raises(ValueError, match=f"setNodeStates: {4 * n - 2} values, expected {4 * n}"):
        mesh.setNodeStates(np.zeros(4 * n - 2))
    with pytest.raises(ValueError, match=f"addForces: {2 * n + 2} values, expected {2 * n}"):
        mesh.addForces(np.zeros(2 * n + 2))
    with pytest.raises(ValueError, match=r"^FDemMesh\.setNodeStates: items of format 'i'.*expected float64"):
        mesh.setNodeStates(np.zeros(4 * n, dtype=np.int32))
    with pytest.raises(ValueError, match=r"^FDemMesh\.setArray\('vel'\): items of format 'i'"):
        mesh.setArray("vel", np.zeros(2 * n, dtype=np.int32))


# node bodies' own mechanism (a triangle's private node copies): delete with the node-body core
def test_a_mirror_triangle_is_pointed_at_the_scene_nodes(scene):
    """mpy delivers a triangle serialized with private copies of its node bodies; where its nodes
    were already held (mirrors of another triangle) the copies would never be updated. After
    mpy's collide, fdem.mpi points the mirror's nodes at the scene's bodies."""
    import pickle
    import types
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    block = _row_of_blocks(fdem, [0.005], "bodies", base=False)[0]
    t = int(block.triangle_ids[0])
    mirror = pickle.loads(pickle.dumps(scene.bodies[t]))  # what a serialized body brings: its own node copies
    mirror.subdomain = 1  # another rank's
    scene.bodies.erase(t)
    scene.bodies.insertAtId(mirror, t)
    ids = [n.id for n in scene.bodies[t].shape.nodes]

    def held(k):  # the mass the triangle sees at its node k, after the scene's node k changes it
        scene.bodies[ids[k]].state.mass = 1.0 + k
        return scene.bodies[t].shape.nodes[k].state.mass

    assert [held(k) for k in range(3)] != [1.0, 2.0, 3.0]  # the private copies do not follow
    fdem.mpi._then_repoint(lambda: None, types.SimpleNamespace(rank=0))()
    assert [n.id for n in scene.bodies[t].shape.nodes] == ids
    assert [held(k) for k in range(3)] == [1.0, 2.0, 3.0]
