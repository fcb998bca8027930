# SPDX-License-Identifier: GPL-2.0-or-later
"""The jointed block of issue 19: ns per triangle-step and memory per triangle, both contacts.

    scripts/yade-fdem scripts/bench/jointed_block.py [--quick] [--out DIR] [--threads 1,2]
        [--models energy/paper,munjiza] [--cores bodies,arrays] [--warmup 20] [--steps 300]

For each model, core and thread count, one worker process (``scripts/yade-fdem -jT``) builds
:func:`fdem.cases.jointed_block.build` (100 x 130 cells, 26,000 triangles, a joint on every interior
edge; --quick: 20 x 26 cells) held by that core (``fdem.add_body(..., core=...)``), takes
``--warmup`` steps, then times ``--steps`` steps with :func:`fdem.run`. Reported: ns per
triangle-step from the wall time and from the process's CPU time (every thread), the resident
memory the build added per triangle and the process's resident memory per triangle after the
steps, the build time, each engine's share of a further timed run, and the ratio of the two
cores' times for each model and thread count.

Writes DIR/jointed_block.json (default results/bench) and prints a markdown table.
"""
import argparse
import os
import resource
import sys
import time

from fdem import harness
from fdem.cases import jointed_block
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
QUICK_CELLS = (20, 26)
CORES = ("bodies", "arrays")


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "unused (the scene's size is the issue's; --quick: 20 x 26 cells)")
    p.add_argument("--models", default=",".join(jointed_block.MODELS), help="comma-separated contact models")
    p.add_argument("--cores", default="bodies,arrays", help="comma-separated cores (fdem.scene.CORES)")
    p.add_argument("--core", help=argparse.SUPPRESS)
    p.add_argument("--warmup", type=int, default=20, help="steps before the timed ones (default 20)")
    p.add_argument("--steps", type=int, default=300, help="timed steps (default 300)")
    p.add_argument("--repeats", type=int, default=1, help="timed runs per case; the fastest counts")
    p.add_argument("--model", help=argparse.SUPPRESS)
    a = bench.parse_bench_args(bench.add_worker_options(p), argv)
    a.models = [m.strip() for m in a.models.split(",") if m.strip()]
    a.cores = [c.strip() for c in a.cores.split(",") if c.strip()]
    for c in a.cores:
        if c not in CORES:
            raise SystemExit(f"--cores: {c!r} is not one of {CORES}")
    for m in a.models:
        jointed_block.check_model(m, jointed_block.MODELS)
    if a.warmup < 0 or a.steps < 1:
        raise SystemExit(f"--warmup {a.warmup} must be >= 0 and --steps {a.steps} >= 1")
    return a


def _cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def worker(a):
    import fdem
    from yade import O

    rss0 = bench.resident_bytes()
    t = time.perf_counter()
    scene = jointed_block.build(a.model, *(QUICK_CELLS if a.quick else (jointed_block.NX, jointed_block.NY)), core=a.core)
    build_s = time.perf_counter() - t
    rss1 = bench.resident_bytes()
    n = scene.info["triangles"]
    fdem.run(a.warmup)
    best = None
    for _ in range(a.repeats):
        c0 = _cpu_s()
        wall = fdem.run(a.steps).wall
        cpu = _cpu_s() - c0
        best = (wall, cpu) if best is None or wall < best[0] else best
    bench.reset_engine_times()
    O.timingEnabled = True
    fdem.run(a.steps)
    O.timingEnabled = False
    engines = bench.engine_times()
    total = sum(e["time_s"] for e in engines)
    for e in engines:
        e["share"] = e["time_s"] / total if total > 0 else None
    bench.emit({"model": a.model, "core": a.core, "threads": O.numThreads, **scene.info, "dt": O.dt, "build_s": build_s,
                "steps": a.steps, "wall_s": best[0], "cpu_s": best[1],
                "ns_wall": best[0] / a.steps / n * 1e9, "ns_cpu": best[1] / a.steps / n * 1e9,
                "rss_build_bytes": rss1 - rss0, "rss_bytes": bench.resident_bytes(), "engines": engines})


def report(records):
    rows = []
    for r in records:
        top = sorted((e for e in r["engines"] if e["share"]), key=lambda e: -e["share"])[:3]
        rows.append([r["model"], r["core"], r["threads"], f"{r['triangles']:,}", f"{r['joints']:,}", f"{r['ns_wall']:.0f}",
                     f"{r['ns_cpu']:.0f}", f"{r['rss_build_bytes'] / r['triangles']:.0f}",
                     f"{r['rss_bytes'] / r['triangles']:.0f}", f"{r['build_s']:.1f}",
                     ", ".join(f"{e['name']} {harness.fmt_pct(e['share'])}" for e in top), f"{r['loadavg'][0]:.1f}"])
    return harness.markdown_table(["model", "core", "threads", "triangles", "joints", "ns/triangle-step (wall)", "CPU ns (all threads)",
                                   "build bytes/triangle", "process bytes/triangle", "build s", "largest shares", "load"], rows)


def parent(a):
    extra = ["--out", a.out, "--warmup", a.warmup, "--steps", a.steps, "--repeats", a.repeats] + (["--quick"] if a.quick else [])
    info = harness.machine_info()
    records = []
    t_all = time.perf_counter()
    for model in a.models:
        for core in a.cores:
            for j in a.threads:
                rec = bench.run_worker(SCRIPT, ["--worker", "--model", model, "--core", core, *extra], j, timeout=3600)
                records.append(rec)
                print(f"{model:>13} {core:>6} threads {j}: {rec['ns_wall']:7.0f} ns wall, {rec['ns_cpu']:7.0f} ns CPU per "
                      f"triangle-step ({rec['worker_wall_s']:.1f} s)", flush=True)
    ratios = _core_ratios(records)
    bench.write_results(a.out, "jointed_block", "ns per triangle-step and memory per triangle of the issue-19 jointed block",
                        {"quick": a.quick, "models": a.models, "threads": a.threads, "warmup": a.warmup, "steps": a.steps,
                         "repeats": a.repeats, "cores": a.cores}, info, t_all, records, core_ratios=ratios)
    print()
    print(report(records))
    for r in ratios:
        print(f"{r['model']}, {r['threads']} thread(s): bodies / arrays CPU time {r['cpu_ratio']:.2f}x, wall {r['wall_ratio']:.2f}x")


def _core_ratios(records):
    """bodies / arrays time per model and thread count, where both ran."""
    by = {(r["model"], r["core"], r["threads"]): r for r in records}
    out = []
    for (model, core, threads), r in by.items():
        other = by.get((model, "bodies", threads))
        if core == "arrays" and other:
            out.append({"model": model, "threads": threads, "cpu_ratio": other["cpu_s"] / r["cpu_s"],
                        "wall_ratio": other["wall_s"] / r["wall_s"]})
    return out


def main(argv):
    bench.dispatch(_args(argv), worker, parent)


if __name__ == "__main__":
    bench.run_script(main)
