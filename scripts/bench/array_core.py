# SPDX-License-Identifier: GPL-2.0-or-later
"""The array core's cost per triangle-step and memory per triangle of one deformable body
(elements and integration, no contact) over sizes and thread counts.

    scripts/yade-fdem scripts/bench/array_core.py [--quick] [--out DIR] [--sizes N,N,...]
        [--threads 1,2] [--seconds S] [--repeats R]

For each size N (triangles; default 1e3, 1e4, 1e5, 1e6; --quick 1e3, 1e4), and thread count,
one worker process (``scripts/yade-fdem -jT``) builds the grid of :func:`fdem.cases.grid.build`
(a structured 'diagonal' rectangle of 1 mm cells, no contact, no ledger, ``O.dt = fdem.stable_dt()``;
one YADE body with an FDemMesh, stepped by FDemMeshStep), gives it :func:`fdem.cases.grid.stretch`'s velocity field, and times it with
:func:`fdem.harness.bench.measure` (the fastest of ``--repeats`` runs of ~``--seconds``). Reported:
ns per triangle-step of the whole step (wall, and CPU time of the process: the OpenMP threads'
too), the resident memory the build added per triangle, the build time, and the speed-up over one
thread at the same size.

Writes DIR/array_core.json (default results/bench) and prints a markdown table.
"""
import os
import resource
import sys
import time

from fdem import harness
from fdem.cases import grid
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
FULL_SIZES = (1000, 10000, 100000, 1000000)
QUICK_SIZES = (1000, 10000)
WARMUP_STEPS = 5


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "comma-separated triangle counts (default 1e3,1e4,1e5,1e6; "
                                                      "--quick: 1e3,1e4, shorter runs)")
    bench.add_timing_options(p)
    return bench.parse_bench_args(bench.add_worker_options(p), argv)


def _process_cpu_s():
    """CPU time of this process, every thread [s]."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


# --- worker ---------------------------------------------------------------------------------------------
def worker(a):
    import fdem
    from yade import O

    target, probe = bench.run_lengths(a.seconds, a.quick)
    rss0 = bench.resident_bytes()
    t = time.perf_counter()
    scene = grid.build(a.size)
    grid.stretch(scene["grid"])
    build_s = time.perf_counter() - t
    rss1 = bench.resident_bytes()
    n = scene.info["triangles"]
    m, _ = bench.measure(target, probe, a.repeats, WARMUP_STEPS)
    c0 = _process_cpu_s()
    fdem.run(m["steps"])
    cpu_step_s = (_process_cpu_s() - c0) / m["steps"]
    bench.emit({"size": a.size, "threads": O.numThreads, "triangles": n, "nodes": scene.info["nodes"],
                "bodies": len(O.bodies), "dt": O.dt, "build_s": build_s, "rss_build_bytes": rss1 - rss0,
                "rss_bytes": bench.resident_bytes(), "cpu_step_s": cpu_step_s, **m})


# --- parent ---------------------------------------------------------------------------------------------
def _ns(rec, key="step_s"):
    return rec[key] / rec["triangles"] * 1e9


def report(records):
    by = {(r["size"], r["threads"]): r for r in records}
    rows = []
    for r in records:
        one = by.get((r["size"], 1))
        speedup = f"{one['step_s'] / r['step_s']:.2f}" if one is not None and r["threads"] != 1 else "-"
        rows.append([f"{r['triangles']:,}", r["threads"], f"{_ns(r):.0f}", f"{_ns(r, 'cpu_step_s'):.0f}", speedup,
                     f"{r['rss_build_bytes'] / r['triangles']:.0f}", f"{r['build_s']:.2f}", f"{r['loadavg'][0]:.1f}"])
    return harness.markdown_table(
        ["triangles", "threads", "ns per triangle-step (wall)", "CPU ns per triangle-step (all threads)", "speed-up vs 1 thread",
         "build bytes per triangle", "build s", "load"], rows)


def parent(a):
    sizes = bench.parse_counts(a.sizes, QUICK_SIZES if a.quick else FULL_SIZES)
    extra = ["--out", a.out, "--repeats", a.repeats] + (["--quick"] if a.quick else []) + (
        ["--seconds", a.seconds] if a.seconds else [])
    info = harness.machine_info()
    records = []
    t_all = time.perf_counter()
    for n in sizes:
        for j in a.threads:
            rec = bench.run_worker(SCRIPT, ["--worker", "--size", n, *extra], j, timeout=3600)
            records.append(rec)
            print(f"size {n:>8} threads {j}: {_ns(rec):8.0f} ns per triangle-step, "
                  f"{rec['rss_build_bytes'] / rec['triangles']:6.0f} B per triangle ({rec['worker_wall_s']:.1f} s)",
                  flush=True)
    bench.write_results(a.out, "array_core", "ns per triangle-step and memory per triangle of the array core",
                        {"quick": a.quick, "repeats": a.repeats, "sizes": sizes, "threads": a.threads,
                         "seconds": a.seconds}, info, t_all, records)
    print()
    print(report(records))


def main(argv):
    bench.dispatch(_args(argv), worker, parent)


if __name__ == "__main__":
    bench.run_script(main)
