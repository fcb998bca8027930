# SPDX-License-Identifier: GPL-2.0-or-later
"""Throughput benchmarks: worker processes, timed measurements and the plumbing of a benchmark
script (``scripts/bench/*.py``).

A benchmark runs as a parent that launches one worker process per (size, thread count): OpenMP
threads are fixed when YADE starts, so each thread count needs its own ``scripts/yade-fdem -jN``.
The worker builds its scene (from :mod:`fdem.cases`), times it with :func:`measure` and prints its
record with :func:`emit`; the parent collects it with :func:`run_worker` and writes the JSON with
:func:`write_results`.

* :func:`emit`, :func:`launch_worker`, :func:`run_worker` -- the worker's one JSON line and its
  launch;
* :func:`measure` -- warm-up, :func:`calibrate_steps`, repeated timed runs with
  ``O.timingEnabled`` off (the fastest counts: the machine may be shared), one more with timing on
  for each engine's share (:func:`engine_times`, :func:`engine_entry`); :func:`median_wall`,
  :func:`timed_step`, :func:`run_lengths`, :func:`resident_bytes`;
* :func:`bench_parser`, :func:`add_timing_options`, :func:`add_worker_options`,
  :func:`parse_counts`, :func:`dispatch`, :func:`run_script`, :func:`write_results`.

Every step is taken by :func:`fdem.run` (in the calling thread; the engines' OpenMP threads work
inside each step; see :data:`WORKER_SPINCOUNT` for how they wait). Plain Python at import: YADE is
imported by the functions that step a scene.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

from . import REPO, command_line, parse_args, parser, write_json

#: Prefix of the single stdout line that carries a worker's JSON record.
RECORD_PREFIX = "BENCH_RECORD "
LAUNCHER = os.path.join(REPO, "scripts", "yade-fdem")
#: libgomp's spin count of the workers unless GOMP_SPINCOUNT is set: the count libgomp itself
#: uses when it manages more threads than CPUs (its default is 300000 spins, ~3 ms, before an idle
#: thread sleeps). At the default, the OpenMP threads of a scene stepped in the process's main
#: thread spin against the other processes of a shared machine: 2-thread rates measured 5-10 x
#: lower on the loaded 2-core CI machine. ``O.run``'s stepping thread had this count by accident
#: (its OpenMP team and the main thread's were more threads than CPUs).
WORKER_SPINCOUNT = "100"


# --- workers ----------------------------------------------------------------------------------
def emit(record):
    """Print a worker's result as the one JSON line its parent looks for."""
    sys.stdout.write(RECORD_PREFIX + json.dumps(record) + "\n")
    sys.stdout.flush()


def worker_env():
    """The environment of a worker: this one, GOMP_SPINCOUNT :data:`WORKER_SPINCOUNT` unless set."""
    return {**os.environ, "GOMP_SPINCOUNT": os.environ.get("GOMP_SPINCOUNT", WORKER_SPINCOUNT)}


def launch_worker(script, args, threads, timeout=None, launcher=LAUNCHER, prefix=()):
    """Run ``prefix launcher -j<threads> -n -x script args`` (environment :func:`worker_env`; a
    ``prefix`` such as ``mpiexec -n 3``) and return the record it :func:`emit`-ted. RuntimeError
    with the worker's output tail if it fails or prints no record."""
    cmd = [*prefix, launcher, f"-j{int(threads)}", "-n", "-x", script, *map(str, args)]
    proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout,
                          env=worker_env())
    records = [line[len(RECORD_PREFIX):] for line in proc.stdout.splitlines() if line.startswith(RECORD_PREFIX)]
    if proc.returncode != 0 or not records:
        tail = (proc.stdout + proc.stderr)[-4000:]
        raise RuntimeError(f"worker {' '.join(cmd)} failed (exit {proc.returncode}):\n{tail}")
    return json.loads(records[-1])


def run_worker(script, args, threads, timeout, prefix=()):
    """:func:`launch_worker` (with ``prefix``), with the worker's wall time [s], the load average
    right after it (contention) and its GOMP_SPINCOUNT added to its record as ``worker_wall_s``,
    ``loadavg`` and ``gomp_spincount``."""
    t = time.perf_counter()
    rec = launch_worker(script, args, threads, timeout=timeout, prefix=prefix)
    rec["worker_wall_s"] = time.perf_counter() - t
    rec["loadavg"] = os.getloadavg()
    rec["gomp_spincount"] = worker_env()["GOMP_SPINCOUNT"]
    return rec


# --- timing a YADE scene ------------------------------------------------------------------------
def calibrate_steps(target_s, min_probe_s=0.2, start=4, max_steps=10_000_000):
    """Run probes of doubling length until one takes ``min_probe_s`` and return ``(steps, probe
    steps, probe wall s)``: the steps expected to take ``target_s`` (at least 1) and the last probe."""
    import fdem

    n = max(1, int(start))
    while True:
        t = fdem.run(n).wall
        if t >= min_probe_s or n >= max_steps:
            return max(1, min(max_steps, int(math.ceil(target_s * n / max(t, 1e-9))))), n, t
        n *= 2 if t > min_probe_s / 8 else 8


def engine_times():
    """Per engine of ``O.engines``: ``{'name' (label, else class), 'class', 'time_s', 'count'}``
    (execTime is in ns; it grows only while ``O.timingEnabled``)."""
    from yade import O

    return [{"name": e.label or type(e).__name__, "class": type(e).__name__, "time_s": e.execTime * 1e-9,
             "count": int(e.execCount)} for e in O.engines]


def reset_engine_times():
    from yade import O

    for e in O.engines:
        e.execTime = 0
        e.execCount = 0


def measure(target_s, probe_s, repeats, warmup, counters=None, rates=None):
    """Time the current YADE scene: ``warmup`` steps, then :func:`calibrate_steps` sizes the run to
    ``target_s`` (probes of at least ``probe_s``), ``repeats`` timed runs of that many steps with
    ``O.timingEnabled`` off (the fastest gives the rate: the machine may be shared), then one more
    of the same length with timing on (the engine shares).

    Returns ``(record, counts)``. ``record``: steps, probe, wall_s, wall_s_all, step_s, the
    entries of ``rates(record so far)`` if given (rates derived from the timed runs), then
    timed_wall_s, timing_overhead, engines_total_s and engines (:func:`engine_times`, each with its
    ``share`` of the loop and ``per_call_s``). ``counts`` is None without ``counters``; with it,
    ``(counters() after the warm-up, counters() after the timed-on run, steps run in between)``."""
    import fdem
    from yade import O

    if repeats < 1:
        raise ValueError(f"repeats = {repeats} must be >= 1")
    O.timingEnabled = False
    fdem.run(warmup)
    before = counters() if counters else None
    it0 = O.iter
    steps, probe_steps, probe_t = calibrate_steps(target_s, min_probe_s=probe_s)
    walls = [fdem.run(steps).wall for _ in range(repeats)]
    wall = min(walls)  # the least disturbed run on a shared machine

    reset_engine_times()
    O.timingEnabled = True
    wall_timed = fdem.run(steps).wall
    O.timingEnabled = False
    after = counters() if counters else None
    engines = engine_times()
    loop = sum(e["time_s"] for e in engines)
    for e in engines:
        e["share"] = e["time_s"] / loop if loop > 0 else None
        e["per_call_s"] = e["time_s"] / e["count"] if e["count"] else None
    record = {
        "steps": steps,
        "probe": {"steps": probe_steps, "wall_s": probe_t},
        "wall_s": wall,
        "wall_s_all": walls,
        "step_s": wall / steps,
    }
    if rates:
        record.update(rates(record))
    record.update({
        "timed_wall_s": wall_timed,
        "timing_overhead": wall_timed / wall - 1,
        "engines_total_s": loop,
        "engines": engines,
    })
    return record, (None if counters is None else (before, after, O.iter - it0))


def median_wall(record):
    """The median (the upper one of an even count) of a :func:`measure` record's timed runs [s]."""
    walls = sorted(record["wall_s_all"])
    return walls[len(walls) // 2]


def engine_entry(record, cls):
    """The entry of engine class ``cls`` in a :func:`measure` record's ``engines`` (None if absent)."""
    found = [e for e in record["engines"] if e["class"] == cls]
    return found[0] if found else None


def timed_step(build, key="first_step_s"):
    """Run one step of the current YADE scene and store its wall time [s] as ``build[key]``."""
    import fdem

    build[key] = fdem.run(1).wall


def resident_bytes():
    """This process's resident set size (VmRSS of /proc/self/status) [bytes]; None where there is
    no /proc."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def heap_bytes():
    """Bytes the C heap holds in use (glibc's ``mallinfo2``: in-use arena chunks plus mmapped
    ones), after a garbage collection; None without glibc. Unlike the resident size it does not
    move with what the allocator keeps of freed memory, so the memory of two scenes compares to the
    byte; it leaves out Python's own small-object arenas (what Python objects hold, not the arrays)."""
    import ctypes
    import gc

    class MallInfo2(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                                           "fsmblks", "uordblks", "fordblks", "keepcost")]

    gc.collect()
    process = ctypes.CDLL(None)
    if not hasattr(process, "mallinfo2"):
        return None
    process.mallinfo2.restype = MallInfo2
    info = process.mallinfo2()
    return info.uordblks + info.hblkhd


def trimmed_resident_bytes():
    """:func:`resident_bytes` after a garbage collection and glibc's ``malloc_trim(0)`` (where there
    is one), so that heap a build freed but kept does not count as the scene's memory."""
    import ctypes
    import gc
    gc.collect()
    process = ctypes.CDLL(None)  # the symbols the process has loaded, glibc's among them
    if hasattr(process, "malloc_trim"):
        process.malloc_trim(0)
    return resident_bytes()


def run_lengths(seconds, quick):
    """(target, probe) [s] of a worker's timed runs: ``seconds`` or 0.5 (quick) or 2; probes of a
    quarter of that, at most 0.2 s."""
    target = seconds if seconds else (0.5 if quick else 2.0)
    return target, min(0.2, target / 4)


# --- benchmark scripts --------------------------------------------------------------------------
def bench_parser(description, sizes_help):
    """:func:`fdem.harness.parser` (--quick, --out, here by default REPO/results/bench) with the
    options every throughput benchmark has: --sizes and --threads (default 1,2)."""
    p = parser(description, default_out=os.path.join(REPO, "results", "bench"))
    p.add_argument("--sizes", help=sizes_help)
    p.add_argument("--threads", default="1,2", help="comma-separated OpenMP thread counts")
    return p


def add_timing_options(p):
    """--seconds (target length of each timed run) and --repeats (default 2) for :func:`measure`."""
    p.add_argument("--seconds", type=float, help="target length of each timed run [s]")
    p.add_argument("--repeats", type=int, default=2, help="timed runs per case; the fastest counts")
    return p


def add_worker_options(p):
    """The hidden --worker and --size with which a benchmark's parent launches its workers."""
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--size", type=int, help=argparse.SUPPRESS)
    return p


def parse_bench_args(p, argv):
    """Parse ``argv`` with the benchmark parser ``p`` (:func:`fdem.harness.parse_args`: creates
    --out) and check what every benchmark has: --repeats >= 1 and --threads >= 1 each, else
    SystemExit naming the value."""
    a = parse_args(p, argv)
    if a.repeats < 1:
        raise SystemExit(f"--repeats {a.repeats}: must be >= 1")
    a.threads = parse_counts(a.threads, ())
    if not a.threads or min(a.threads) < 1:
        raise SystemExit(f"--threads {a.threads}: give thread counts >= 1")
    return a


def parse_counts(text, default):
    """Comma-separated integers (``1e3`` allowed) from ``text``, or ``list(default)`` without it."""
    return [int(float(s)) for s in text.split(",")] if text else list(default)


def write_results(out_dir, name, description, options, machine, t_start, results, **sections):
    """Write a benchmark's ``out_dir/<name>.json``: benchmark (``name``), description, command
    (:func:`fdem.harness.command_line`), options, the further ``sections`` in their order, machine
    (:func:`fdem.harness.machine_info`, taken at the start), total_wall_s (``time.perf_counter()``
    seconds since ``t_start``) and results. Returns (that dict, the path)."""
    out = {
        "benchmark": name,
        "description": description,
        "command": command_line(),
        "options": options,
        **sections,
        "machine": machine,
        "total_wall_s": time.perf_counter() - t_start,
        "results": results,
    }
    return out, write_json(os.path.join(out_dir, name + ".json"), out)


def dispatch(a, worker, parent):
    """Run ``worker(a)`` in a worker process (--worker), ``parent(a)`` otherwise."""
    (worker if a.worker else parent)(a)


def run_script(main, argv=None):
    """Run ``main(argv)`` (default ``sys.argv[1:]``) as a benchmark script and exit: 0 when it
    returns, its own code on SystemExit, 1 after printing the traceback on any other error (under
    YADE's shell the error would be printed and the interactive shell opened instead)."""
    try:
        main(sys.argv[1:] if argv is None else argv)
    except Exception:
        import traceback
        traceback.print_exc()
        sys.stdout.flush()
        os._exit(1)
    sys.exit(0)  # without this, YADE would open its interactive shell


__all__ = ["RECORD_PREFIX", "LAUNCHER", "WORKER_SPINCOUNT", "worker_env", "emit", "launch_worker", "run_worker", "calibrate_steps", "engine_times",
           "reset_engine_times", "measure", "median_wall", "engine_entry", "timed_step", "run_lengths",
           "bench_parser", "add_timing_options", "add_worker_options", "parse_bench_args", "parse_counts",
           "write_results", "dispatch", "run_script"]
