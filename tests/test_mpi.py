"""Distributed runs on YADE's MPI module yade.mpy (fdem.mpi): a case split over 2 and 3 ranks
follows the serial run, with mirrors coming and going (tests/mpi_history.py runs the cases): whole
mesh bodies per rank, their node states shipped next to mpy's."""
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

# (case, ranks, driver options, the owner rank of each body, whether the mirrors change). A mirror
# comes when the bodies' bounds meet; on the incline the block and the incline are each other's
# mirrors throughout (never none), their node states shipped every step
RUNS = [
    ("collision", 2, (), {"block1": 1, "block2": 1}, True),
    ("collision", 3, (), {"block1": 1, "block2": 2}, True),                      # a pair of two workers
    ("collision", 3, ("--model", "munjiza"), {"block1": 1, "block2": 2}, True),  # six slides per pair on both ranks
    ("incline", 2, (), {"block": 1, "incline": 0}, False),                       # the master's incline
    ("incline", 3, ("--fixed-on-workers",), {"block": 2, "incline": 1}, False),  # the fixed incline on a worker
    ("fracture", 3, (), {"block1": 1, "block2": 2}, True),                       # joints breaking on two workers
    ("groups", 3, (), {"group1": 1, "group2": 2}, True),                         # pieces meeting inside and across
]


def _history(tmp_path, case, ranks=None, options=()):
    out = tmp_path / f"{case}-{'-'.join(options).replace('/', '')}-{ranks or 'serial'}.json"
    cmd = [os.path.join(REPO, "scripts", "yade-fdem"), "--python", DRIVER, case, str(out), *options]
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

    def get(case, model=()):
        if (case, model) not in cache:
            cache[case, model] = _history(tmp_path_factory.mktemp("serial"), case, options=model)
        return cache[case, model]
    return get


def _model(options):
    """The driver's model options among ``options`` (what the serial run must share)."""
    k = list(options).index("--model") if "--model" in options else -1
    return tuple(options[k:k + 2]) if k >= 0 else ()


@needs_mpiexec
@pytest.mark.parametrize("case, ranks, options, owners, mirrors_change", RUNS,
                         ids=["-".join([r[0], *_model(r[2])[1:], f"{r[1]}ranks"]) for r in RUNS])
def test_distributed_run_follows_the_serial_one(tmp_path, serial, case, ranks, options, owners, mirrors_change):
    ref, par = serial(case, _model(options)), _history(tmp_path, case, ranks, options)
    assert par["owners"] == owners
    assert par["steps"] == ref["steps"]
    mirrors = np.array(par["mirrors"])
    if len(set(owners.values())) > 1:
        if mirrors_change:
            assert mirrors.max() > mirrors.min(), "the mirrors must change during the run"
        else:
            assert mirrors.min() > 0, "the bodies in contact must be mirrored throughout"
    _assert_follows(par, ref, sorted(owners))


def _assert_follows(par, ref, bodies):
    """The distributed history ``par`` equals the serial ``ref`` to the round-off of the ranks' sums."""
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


@needs_mpiexec
def test_distributed_nodal_loads_act_once_on_the_owner(tmp_path, serial):
    """Nodal loads on the launched block (worker 1) and on the fixed incline (the master), each the
    other's mirror throughout: the owner adds a body's loads, its mirrors do not (else the master's
    resultant force, which gets the workers' forces on its mirrors, would count them twice)."""
    ref, par = _history(tmp_path, "incline", options=("--loads",)), _history(tmp_path, "incline", 2, ("--loads",))
    assert par["owners"] == {"block": 1, "incline": 0}
    assert min(par["mirrors"]) > 0
    _assert_follows(par, ref, ["block", "incline"])
    plain = serial("incline")
    for what in ("incline/resultant_force", "block/momentum"):  # the loads act (on the held incline: its reaction)
        assert np.abs(np.array(ref[what]) - np.array(plain[what])).max() > 1e-3 * np.abs(plain[what]).max(), what


def test_serial_histories_hold_the_physics(serial):
    """What the distributed runs are compared with: the collision conserves momentum and hands it
    over; the launched block slides down the incline; both ledgers close."""
    from fdem.cases import collision, incline
    c = serial("collision")
    p0 = collision.block_mass() * collision.V0
    total = np.array(c["block1/momentum"]) + np.array(c["block2/momentum"])
    np.testing.assert_allclose(total, [[p0, 0.0]] * len(total), rtol=0, atol=1e-13 * p0)
    assert c["block2/momentum"][-1][0] > 0.5 * p0, "the blocks must have collided"
    s = serial("incline")
    travel = (np.array(s["block/centroid"][-1]) - np.array(s["block/centroid"][0])) @ incline.TANGENT
    assert travel > 0
    # the impact's integration error (measured 4.7e-4 of the kinetic energy); the slide's 4.1e-9
    for h, bound in ((c, 1e-3), (s, 1e-7)):
        closed = [e["total"] + e["dissipated"] - e["boundary_work"] for e in h["ledger"]]
        assert np.ptp(closed) < bound * abs(h["ledger"][0]["kinetic"])


@pytest.mark.parametrize("case, a, b", [("fracture", "block1", "block2"), ("groups", "group1", "group2")])
def test_serial_free_histories_conserve_momentum_and_meet(serial, case, a, b):
    """The free cases compared distributed: the fracturing collision (equal and opposite
    blocks, joints break: fracture work booked) and the two groups (the left driven into the right,
    which takes momentum): the total momentum stays its initial value."""
    h = serial(case)
    p = np.array(h[f"{a}/momentum"]) + np.array(h[f"{b}/momentum"])
    p0 = np.abs(h[f"{a}/momentum"][0]).max()
    np.testing.assert_allclose(p, p[:1].repeat(len(p), axis=0), rtol=0, atol=1e-13 * p0)
    assert h[f"{a}/momentum"][-1][0] < 0.9 * h[f"{a}/momentum"][0][0], "the bodies must have met"
    if case == "fracture":
        assert h["ledger"][-1]["fracture"] > 0, "joints must have broken"


# --- the split and what is refused (no MPI needed) ------------------------------------------------
def _row_of_blocks(fdem, sizes, base=True):
    """Blocks of 10 mm side meshed at ``sizes`` in a row along x (shuffled), on a fixed slab."""
    mat = fdem.material(young=1e9, poisson=0.25, density=1000)
    order = [k for k in (3, 0, 5, 1, 4, 2) if k < len(sizes)]  # not added in x order
    blocks = [fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, sizes[k], origin=(0.012 * k, 0.0)), mat) for k in order]
    if base:
        blocks.append(fdem.add_body(fdem.mesh.rectangle(0.08, 0.01, 0.01, origin=(0.0, -0.0101)), mat, fixed=True))
    return blocks


@pytest.mark.parametrize("ranks", [2, 3, 4])
def test_split_gives_workers_contiguous_whole_bodies_balanced_by_triangles(scene, ranks):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.002, 0.005, 0.0025, 0.01, 0.004, 0.003])
    owners = fdem.mpi.split(bodies, ranks)
    assert owners[-1] == 0 and all(1 <= r < ranks for r in owners[:-1])  # the fixed slab on the master
    x = [b.centroid()[0] for b in bodies[:-1]]
    along = [r for _, r in sorted(zip(x, owners[:-1]))]
    assert along == sorted(along) and set(along) == set(range(1, ranks))  # contiguous runs, every worker busy
    load = [sum(len(b.triangles) for b, r in zip(bodies, owners) if r == w) for w in range(1, ranks)]
    total, largest = sum(load), max(len(b.triangles) for b in bodies[:-1])
    assert max(load) <= total / (ranks - 1) + largest  # balanced to within one body


def test_split_on_one_rank_and_with_too_few_bodies(scene):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.005, 0.005])
    assert fdem.mpi.split(bodies, 1) == [0, 0, 0]
    with pytest.raises(ValueError, match="2 bodies for 3 workers"):
        fdem.mpi.split(bodies, 4)
    assert sorted(fdem.mpi.split(bodies, 4, fixed_on_master=False)) == [1, 2, 3]
    with pytest.raises(ValueError, match="ranks = 0"):
        fdem.mpi.split(bodies, 0)
    bodies[-1].set_velocity((0.1, 0.0))  # held, but moving: mpy would not ship its states from the master
    assert bodies[-1].fixed and fdem.mpi.split(bodies, 3)[-1] != 0


def test_distribute_refuses_what_it_cannot_carry(scene):
    """The body-level and depth potentials, a body not given and another shape in the scene are
    refused by name, before mpy is touched."""
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    from yade import utils
    bodies = _row_of_blocks(fdem, [0.005, 0.005])
    for potential in ("body", "depth"):
        scene.engines = fdem.engines(contact="energy", potential=potential)
        with pytest.raises(ValueError, match=f"potential = '{potential}'"):
            fdem.mpi.distribute(bodies)
    scene.engines = fdem.engines(contact="energy")
    with pytest.raises(ValueError, match=f"body #{bodies[-1].body_id} belongs to none"):
        fdem.mpi.distribute(bodies[:-1])
    sphere = scene.bodies.append(utils.sphere((0.2, 0.0, 0.0), 0.001))
    with pytest.raises(ValueError, match=rf"body #{sphere} is a Sphere: fdem.mpi distributes FDEM mesh bodies"):
        fdem.mpi.distribute(bodies)


def test_mirror_node_states_and_master_forces(scene):
    """What fdem.mpi ships of a mesh body: its node positions and velocities set on a mirror
    without counting as an assignment (the revision, hence the Verlet lists and element data, stay),
    and forces added to the last step's; a buffer of another size is refused by name."""
    fdem = pytest.importorskip("fdem")
    block = _row_of_blocks(fdem, [0.005], base=False)[0]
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
