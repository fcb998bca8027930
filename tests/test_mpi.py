"""Distributed runs on YADE's MPI module yade.mpy (fdem.mpi): a case split over 2 and 3 ranks
follows the serial run, with mirrors coming and going (tests/mpi_history.py runs the cases)."""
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

# (case, ranks, driver options, the owner rank of each body)
RUNS = [
    ("collision", 2, (), {"block1": 1, "block2": 1}),
    ("collision", 3, (), {"block1": 1, "block2": 2}),                      # a pair of two workers
    ("incline", 2, (), {"block": 1, "incline": 0}),                        # a worker's block on the master's incline
    ("incline", 3, ("--fixed-on-workers",), {"block": 2, "incline": 1}),   # the fixed incline on a worker
]


def _history(tmp_path, case, ranks=None, options=()):
    out = tmp_path / f"{case}-{ranks or 'serial'}.json"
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

    def get(case):
        if case not in cache:
            cache[case] = _history(tmp_path_factory.mktemp("serial"), case)
        return cache[case]
    return get


@needs_mpiexec
@pytest.mark.parametrize("case, ranks, options, owners", RUNS, ids=[f"{r[0]}-{r[1]}ranks" for r in RUNS])
def test_distributed_run_follows_the_serial_one(tmp_path, serial, case, ranks, options, owners):
    ref, par = serial(case), _history(tmp_path, case, ranks, options)
    assert par["owners"] == owners
    assert par["steps"] == ref["steps"]
    mirrors = np.array(par["mirrors"])
    if len(set(owners.values())) > 1:
        assert mirrors.max() > mirrors.min(), "the mirrors must change during the run"
    bodies = sorted(owners)
    for what in ("momentum", "centroid"):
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
    load = [sum(len(b.triangle_ids) for b, r in zip(bodies, owners) if r == w) for w in range(1, ranks)]
    total, largest = sum(load), max(len(b.triangle_ids) for b in bodies[:-1])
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


def test_distribute_refuses_what_mpy_cannot_carry(scene):
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    bodies = _row_of_blocks(fdem, [0.005, 0.005])
    scene.engines = fdem.engines(contact="energy", potential="body")
    with pytest.raises(ValueError, match="potential = 'body'"):
        fdem.mpi.distribute(bodies)
    scene.engines = fdem.engines(contact="energy")
    with pytest.raises(ValueError, match=f"body #{bodies[-1].node_ids[0]} belongs to none"):
        fdem.mpi.distribute(bodies[:-1])


def test_a_mirror_triangle_is_pointed_at_the_scene_nodes(scene):
    """mpy delivers a triangle serialized with private copies of its node bodies; where its nodes
    were already held (mirrors of another triangle) the copies would never be updated. After
    mpy's collide, fdem.mpi points the mirror's nodes at the scene's bodies."""
    import pickle
    import types
    fdem = pytest.importorskip("fdem")
    import fdem.mpi
    block = _row_of_blocks(fdem, [0.005], base=False)[0]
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
