# SPDX-License-Identifier: GPL-2.0-or-later
"""What distributing the Vaiont scene (fdem.mpi on yade.mpy) costs: its slide and base over the ranks.

    scripts/yade-fdem --python scripts/bench/mpi_scaling.py [--quick] [--out DIR] [--ranks 1,2,3]
        [--steps N] [--mesh F]

For each rank count R, one ``mpiexec -n R --oversubscribe`` run of this script (``--worker``)
builds :func:`fdem.cases.vaiont.build` (element size times F: default 4, the quick paper run's
573 rock triangles; --quick: 6): its rocks one group body (``fdem.add_group``), the base one body.
A whole body is the unit of distribution (:func:`fdem.mpi.distribute`), so there is nothing to
share out: R = 1 is the serial run, R = 2 puts the slide on the worker and the base on the master,
R = 3 the base on worker 1 and the slide on worker 2 (``fixed_on_master=False``). Each run takes
WARMUP_STEPS steps (the split), then times N steps (default 400; --quick 100). Reported per R:
the wall time per step on rank 0 (the ranks step in lockstep), the speedup against R = 1 measured
in the same invocation (what the distribution costs: mpy's steps, the slide's and the base's node
states shipped every step; not a speedup), the CPU seconds of every rank (MPI waits by polling, so
a rank waiting for another still burns CPU), the rock triangles per worker, the mirrors all ranks
hold, and the kinetic energy at the end against R = 1's (a distributed run must give the serial
one).

Writes DIR/mpi_scaling.json (default results/bench) and prints a markdown table. The numbers of
a machine with fewer cores than ranks measure the contention, not the method: see the table's note.
"""
import argparse
import os
import shutil
import sys
import time

from fdem import harness
from fdem.cases import vaiont
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
WARMUP_STEPS = 10
MESH, QUICK_MESH = 4.0, 6.0
STEPS, QUICK_STEPS = 400, 100
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def _args(argv):
    p = harness.parser(__doc__.split("\n\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--ranks", default="1,2,3", help="comma-separated MPI rank counts")
    p.add_argument("--steps", type=int, help="timed steps per run")
    p.add_argument("--mesh", type=float, help="element size factor of the Vaiont case")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = harness.parse_args(p, argv)
    a.ranks = bench.parse_counts(a.ranks, ())
    if not a.ranks or min(a.ranks) < 1:
        raise SystemExit(f"--ranks {a.ranks}: give rank counts >= 1")
    a.steps = a.steps or (QUICK_STEPS if a.quick else STEPS)
    a.mesh = a.mesh or (QUICK_MESH if a.quick else MESH)
    if a.steps < 1 or not a.mesh > 0:
        raise SystemExit(f"--steps {a.steps} must be >= 1 and --mesh {a.mesh} > 0")
    return a


def _worker(a):
    import fdem
    import fdem.mpi
    from yade import O
    scene = vaiont.build(mesh=a.mesh)
    from yade import mpy
    on_master = mpy.numThreads <= 2  # two bodies: one per worker on 3 ranks
    owners = dict(zip(scene.bodies, fdem.mpi.distribute(list(scene.bodies.values()), fixed_on_master=on_master)))
    fdem.mpi.run(WARMUP_STEPS)
    comm = fdem.mpi.communicator()
    comm.barrier()
    t, c = time.perf_counter(), time.process_time()
    fdem.mpi.run(a.steps)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    cpus = comm.gather(cpu)
    mirrors = fdem.mpi.mirrors()
    kinetic = fdem.mpi.energy()["kinetic"]
    if fdem.mpi.rank() == 0:
        rocks = {n: len(b.triangles) for n, b in scene.bodies.items() if n != "base"}
        per_worker = [sum(t for n, t in rocks.items() if owners[n] == w) for w in sorted({owners[n] for n in rocks})]
        bench.emit({"ranks": comm.Get_size(), "steps": a.steps, "wall_s": wall,
                    "ms_per_step": 1e3 * wall / a.steps,
                    "cpu_s": cpus, "rock_triangles": sum(rocks.values()), "triangles_per_worker": per_worker,
                    "mirrors": mirrors, "kinetic": kinetic, "dt": O.dt})


def _parent(a):
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        raise SystemExit("mpi_scaling needs mpiexec (Debian: openmpi-bin python3-mpi4py; scripts/setup installs them)")
    os.environ.update(MPI_ENV)
    machine, t0 = harness.machine_info(), time.perf_counter()
    results = []
    for r in a.ranks:
        rec = bench.run_worker(SCRIPT, ["--worker", "--steps", a.steps, "--mesh", a.mesh], 1, timeout=1800,
                               prefix=(mpiexec, "-n", str(r), "--oversubscribe"))
        results.append(rec)
        print(f"  {r} ranks: {rec['ms_per_step']:.2f} ms/step", flush=True)
    base = next((x for x in results if x["ranks"] == 1), None)
    rows = []
    for x in results:
        speedup = base["ms_per_step"] / x["ms_per_step"] if base else None
        x["speedup"] = speedup
        x["kinetic_vs_serial"] = x["kinetic"] / base["kinetic"] - 1 if base and base["kinetic"] else None
        rows.append([x["ranks"], "/".join(map(str, x["triangles_per_worker"])), x["mirrors"], f"{x['ms_per_step']:.2f}",
                     "-" if speedup is None else f"{speedup:.2f}", " ".join(f"{c:.1f}" for c in x["cpu_s"]),
                     "-" if x["kinetic_vs_serial"] is None else f"{x['kinetic_vs_serial']:.1e}",
                     f"{x['loadavg'][0]:.1f}"])
    print(harness.markdown_table(["ranks", "rock triangles per worker", "mirrors", "ms/step (rank 0 wall)",
                                  "speedup vs 1", "CPU s per rank", "kinetic vs 1 rank", "load"], rows))
    cores = os.cpu_count()
    print(f"\n{cores} cores here: with more ranks than free cores the ranks share them (and MPI's polling burns "
          "the waiting ranks' CPU), so the speedup measures the contention, not the method.")
    _, path = bench.write_results(a.out, "mpi_scaling", __doc__.split("\n\n")[0], vars(a), machine, t0, results,
                                  cores=cores)
    print(f"wrote {path}")


def main(argv):
    a = _args(argv)
    bench.dispatch(a, _worker, _parent)


if __name__ == "__main__":
    bench.run_script(main)
