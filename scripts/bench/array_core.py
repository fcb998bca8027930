# SPDX-License-Identifier: GPL-2.0-or-later
"""The array core against the node-body core: cost per triangle-step and memory per triangle of
the same deformable body (elements and integration, no contact), in one run.

    scripts/yade-fdem scripts/bench/array_core.py [--quick] [--out DIR] [--sizes N,N,...]
        [--threads 1,2] [--cores bodies,arrays] [--seconds S] [--repeats R]

For each size N (triangles; default 1e3, 1e4, 1e5, 1e6; --quick 1e3, 1e4), thread count and core,
one worker process (``scripts/yade-fdem -jT``) builds the grid of :func:`fdem.cases.grid.build`
(a structured 'diagonal' rectangle of 1 mm cells, no contact, no ledger, ``O.dt = fdem.stable_dt()``)
held by ``core`` ('bodies': a YADE body per node and per triangle; 'arrays': one FDemMesh body),
gives it :func:`fdem.cases.grid.stretch`'s velocity field, and times it with
:func:`fdem.harness.bench.measure` (the fastest of ``--repeats`` runs of ~``--seconds``). Reported:
ns per triangle-step of the whole step (wall, and CPU time of the process: the OpenMP threads'
too), the resident memory the build added per triangle, the build time, and the ratio of the two
cores measured in the same run.

Writes DIR/array_core.json (default results/bench) and prints a markdown table.
"""
import argparse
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
CORES = ("bodies", "arrays")
WARMUP_STEPS = 5


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "comma-separated triangle counts (default 1e3,1e4,1e5,1e6; "
                                                      "--quick: 1e3,1e4, shorter runs)")
    bench.add_timing_options(p)
    p.add_argument("--cores", default=",".join(CORES), help="comma-separated cores to time (default bodies,arrays)")
    p.add_argument("--core", help=argparse.SUPPRESS)
    a = bench.parse_bench_args(bench.add_worker_options(p), argv)
    a.cores = [c.strip() for c in a.cores.split(",") if c.strip()]
    bad = [c for c in a.cores if c not in CORES]
    if bad or not a.cores:
        raise SystemExit(f"--cores {','.join(a.cores)}: choose from {','.join(CORES)}")
    return a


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
    scene = grid.build(a.size, core=a.core)
    grid.stretch(scene["grid"])
    build_s = time.perf_counter() - t
    rss1 = bench.resident_bytes()
    n = scene.info["triangles"]
    m, _ = bench.measure(target, probe, a.repeats, WARMUP_STEPS)
    c0 = _process_cpu_s()
    fdem.run(m["steps"])
    cpu_step_s = (_process_cpu_s() - c0) / m["steps"]
    bench.emit({"size": a.size, "threads": O.numThreads, "core": a.core, "triangles": n, "nodes": scene.info["nodes"],
                "bodies": len(O.bodies), "dt": O.dt, "build_s": build_s, "rss_build_bytes": rss1 - rss0,
                "rss_bytes": bench.resident_bytes(), "cpu_step_s": cpu_step_s, **m})


# --- parent ---------------------------------------------------------------------------------------------
def _ns(rec, key="step_s"):
    return rec[key] / rec["triangles"] * 1e9


def report(records):
    by = {(r["size"], r["threads"], r["core"]): r for r in records}
    rows = []
    for r in records:
        base = by.get((r["size"], r["threads"], "bodies"))
        ratio = f"{_ns(base) / _ns(r):.1f}" if base is not None and r["core"] != "bodies" else "-"
        one = by.get((r["size"], 1, r["core"]))
        speedup = f"{one['step_s'] / r['step_s']:.2f}" if one is not None and r["threads"] != 1 else "-"
        rows.append([f"{r['triangles']:,}", r["threads"], r["core"], f"{_ns(r):.0f}", f"{_ns(r, 'cpu_step_s'):.0f}", ratio, speedup,
                     f"{r['rss_build_bytes'] / r['triangles']:.0f}", f"{r['build_s']:.2f}", f"{r['loadavg'][0]:.1f}"])
    return harness.markdown_table(
        ["triangles", "threads", "core", "ns per triangle-step (wall)", "CPU ns per triangle-step (all threads)", "bodies / this", "speed-up vs 1 thread",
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
            for core in a.cores:
                rec = bench.run_worker(SCRIPT, ["--worker", "--size", n, "--core", core, *extra], j, timeout=3600)
                records.append(rec)
                print(f"size {n:>8} threads {j} {core:>6}: {_ns(rec):8.0f} ns per triangle-step, "
                      f"{rec['rss_build_bytes'] / rec['triangles']:6.0f} B per triangle ({rec['worker_wall_s']:.1f} s)",
                      flush=True)
    bench.write_results(a.out, "array_core", "ns per triangle-step and memory per triangle, node-body vs array core",
                        {"quick": a.quick, "repeats": a.repeats, "sizes": sizes, "threads": a.threads, "cores": a.cores,
                         "seconds": a.seconds}, info, t_all, records)
    print()
    print(report(records))


def main(argv):
    bench.dispatch(_args(argv), worker, parent)


if __name__ == "__main__":
    bench.run_script(main)
