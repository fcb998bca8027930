# SPDX-License-Identifier: GPL-2.0-or-later
"""The jointed block of issue 19: ns per triangle-step and memory per triangle, both contacts.

    scripts/yade-fdem scripts/bench/jointed_block.py [--quick] [--out DIR] [--threads 1,2]
        [--models energy/paper,munjiza] [--cells 100x130,...] [--warmup 20] [--steps 300] [--repeats 1] [--rounds 1]

For each model and thread count, one worker process (``scripts/yade-fdem -jT``) builds
:func:`fdem.cases.jointed_block.build` (100 x 130 cells, 26,000 triangles, a joint on every interior
edge; --quick: 20 x 26 cells; one FDemMesh body, its joints stepped by FDemMeshJoints), takes
``--warmup`` steps, then times ``--steps`` steps with :func:`fdem.run`. Reported: ns per
triangle-step from the wall time and from the process's CPU time (every thread), the resident
memory the build added per triangle, the memory the scene holds running (after the steps, less
before the build, both with the heap trimmed: :func:`fdem.harness.bench.trimmed_resident_bytes`;
the worker first builds and steps a 4 x 4 block and resets, so that what a first build pays once,
the modules it imports and YADE's first allocations, is not counted per triangle), the C heap the
scene holds in use running (:func:`fdem.harness.bench.heap_bytes`: to the byte, where the resident
figures move by ~+-50 bytes per triangle with what the allocator keeps), the process's resident
memory per triangle after the steps, the build time, each engine's
share of a further timed run, and for each model the speed-up of each thread count over one
thread. With ``--rounds N`` the whole set of workers runs N
times, the cases taking turns, and each case's fastest round counts (the table shows every round's
ns): this machine's speed changes by up to 2x within minutes, so a ratio is fair only between cases
that each had a chance at the same speed. The speed-ups are given of the fastest rounds and round by
round (a model's thread counts follow each other in a round), with the rounds' median.

Writes DIR/jointed_block.json (default results/bench) and prints a markdown table.
"""
import argparse
import os
import resource
import statistics
import sys
import time

from fdem import harness
from fdem.cases import jointed_block
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
QUICK_CELLS = (20, 26)


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "unused (the scene's size is the issue's; --quick: 20 x 26 cells)")
    p.add_argument("--models", default=",".join(jointed_block.MODELS), help="comma-separated contact models")
    p.add_argument("--warmup", type=int, default=20, help="steps before the timed ones (default 20)")
    p.add_argument("--steps", type=int, default=300, help="timed steps (default 300)")
    p.add_argument("--repeats", type=int, default=1, help="timed runs per case; the fastest counts")
    p.add_argument("--rounds", type=int, default=1, help="runs of every case, taking turns; the fastest round counts")
    p.add_argument("--cells", help="comma-separated block sizes NXxNY in cells (default the issue's 100x130; --quick: 20x26), "
                   "e.g. 71x71,100x130,632x791 for the memory from 1e4 to 1e6 triangles")
    p.add_argument("--model", help=argparse.SUPPRESS)
    a = bench.parse_bench_args(bench.add_worker_options(p), argv)
    a.models = [m.strip() for m in a.models.split(",") if m.strip()]
    for m in a.models:
        jointed_block.check_model(m, jointed_block.MODELS)
    default = QUICK_CELLS if a.quick else (jointed_block.NX, jointed_block.NY)
    a.cells = [_cells(c) for c in a.cells.split(",") if c.strip()] if a.cells else [default]
    if a.warmup < 0 or a.steps < 1 or a.rounds < 1:
        raise SystemExit(f"--warmup {a.warmup} must be >= 0, --steps {a.steps} >= 1 and --rounds {a.rounds} >= 1")
    return a


def _cells(text):
    """(nx, ny) of 'NXxNY'; SystemExit naming the text otherwise."""
    try:
        nx, ny = (int(v) for v in text.strip().lower().split("x"))
    except ValueError:
        raise SystemExit(f"--cells {text!r}: give NXxNY, e.g. 100x130") from None
    if nx < 1 or ny < 1:
        raise SystemExit(f"--cells {text!r}: both counts must be >= 1")
    return nx, ny


def _cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def worker(a):
    import fdem
    from yade import O

    jointed_block.build(a.model, 4, 4)  # the one-time costs of a first build and step
    fdem.run(2)
    O.reset()
    rss0 = bench.trimmed_resident_bytes()  # the baseline of both figures below
    heap0 = bench.heap_bytes()
    t = time.perf_counter()
    scene = jointed_block.build(a.model, *a.cells[0])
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
    running = bench.trimmed_resident_bytes() - rss0
    heap = bench.heap_bytes()
    heap_running = None if heap is None or heap0 is None else heap - heap0
    engines = bench.engine_times()
    total = sum(e["time_s"] for e in engines)
    for e in engines:
        e["share"] = e["time_s"] / total if total > 0 else None
    bench.emit({"model": a.model, "threads": O.numThreads, **scene.info, "dt": O.dt, "build_s": build_s,
                "steps": a.steps, "wall_s": best[0], "cpu_s": best[1],
                "ns_wall": best[0] / a.steps / n * 1e9, "ns_cpu": best[1] / a.steps / n * 1e9,
                "rss_build_bytes": rss1 - rss0, "rss_running_bytes": running, "heap_running_bytes": heap_running, "rss_bytes": bench.resident_bytes(),
                "engines": engines})


def report(records):
    rows = []
    for r in records:
        top = sorted((e for e in r["engines"] if e["share"]), key=lambda e: -e["share"])[:3]
        rows.append([r["model"], r["threads"], f"{r['triangles']:,}", f"{r['joints']:,}", f"{r['ns_wall']:.0f}",
                     f"{r['ns_cpu']:.0f}", f"{r['rss_build_bytes'] / r['triangles']:.0f}",
                     f"{r['rss_running_bytes'] / r['triangles']:.0f}",
                     "-" if r.get("heap_running_bytes") is None else f"{r['heap_running_bytes'] / r['triangles']:.0f}",
                     f"{r['rss_bytes'] / r['triangles']:.0f}", f"{r['build_s']:.1f}",
                     ", ".join(f"{e['name']} {harness.fmt_pct(e['share'])}" for e in top), f"{r['loadavg'][0]:.1f}",
                     ", ".join(f"{ns:.0f}" for ns in r["round_ns_wall"])])
    return harness.markdown_table(["model", "threads", "triangles", "joints", "ns/triangle-step (wall)", "CPU ns (all threads)",
                                   "build bytes/triangle", "running bytes/triangle", "heap bytes/triangle (running)", "process bytes/triangle", "build s", "largest shares", "load",
                                   "each round's ns (wall)"], rows)


def parent(a):
    extra = ["--out", a.out, "--warmup", a.warmup, "--steps", a.steps, "--repeats", a.repeats] + (["--quick"] if a.quick else [])
    info = harness.machine_info()
    rounds = {(cells, model, j): [] for cells in a.cells for model in a.models for j in a.threads}
    t_all = time.perf_counter()
    for _ in range(a.rounds):
        for (cells, model, j), runs in rounds.items():
            rec = bench.run_worker(SCRIPT, ["--worker", "--model", model, "--cells", "%dx%d" % cells, *extra], j, timeout=3600)
            runs.append(rec)
            print(f"{model:>13} threads {j}: {rec['ns_wall']:7.0f} ns wall, {rec['ns_cpu']:7.0f} ns CPU per "
                  f"triangle-step ({rec['worker_wall_s']:.1f} s)", flush=True)
    records = [{**min(runs, key=lambda r: r["wall_s"]), "round_ns_wall": [r["ns_wall"] for r in runs]} for runs in rounds.values()]
    speedups = _speedups(records)
    bench.write_results(a.out, "jointed_block", "ns per triangle-step and memory per triangle of the issue-19 jointed block",
                        {"quick": a.quick, "models": a.models, "threads": a.threads, "warmup": a.warmup, "steps": a.steps,
                         "repeats": a.repeats, "rounds": a.rounds, "cells": a.cells}, info, t_all, records, speedups=speedups)
    print()
    print(report(records))
    for r in speedups:
        print(f"{r['model']}, {r['triangles']:,} triangles, {r['threads']} threads: {r['wall_speedup']:.2f}x the wall speed of one thread (fastest rounds); "
              f"round by round {', '.join(f'{x:.2f}' for x in r['round_speedups'])}x, median {r['median_round_speedup']:.2f}x")


def _speedups(records):
    """One thread's wall time / T threads', per model and thread count T > 1, where one thread ran:
    of the fastest rounds, and round by round (a model's thread counts run one after the other in a
    round, so a round's ratio is the one least touched by this machine's changes of speed), with
    their median."""
    by = {(r["triangles"], r["model"], r["threads"]): r for r in records}
    out = []
    for (triangles, model, threads), r in by.items():
        one = by.get((triangles, model, 1))
        if threads == 1 or one is None:
            continue
        rounds = [a / b for a, b in zip(one["round_ns_wall"], r["round_ns_wall"])]
        out.append({"model": model, "triangles": triangles, "threads": threads, "wall_speedup": one["wall_s"] / r["wall_s"],
                    "round_speedups": rounds, "median_round_speedup": statistics.median(rounds)})
    return out


def main(argv):
    bench.dispatch(_args(argv), worker, parent)


if __name__ == "__main__":
    bench.run_script(main)
