# SPDX-License-Identifier: GPL-2.0-or-later
"""Shared helpers for the benchmarks in scripts/bench.

Plain Python (no YADE import at module level), so a benchmark's parent process and its YADE
workers can both use it:

* :func:`machine_info` -- CPU model, core count, date, git revision, Python/YADE versions;
* :func:`launch_worker` -- run ``scripts/yade-fdem -jN SCRIPT ARGS`` and collect the JSON record
  the worker prints with :func:`emit` (one line prefixed by :data:`RECORD_PREFIX`);
* :func:`timed_run` -- advance a YADE scene a given number of steps and time it, without the 40 ms
  polling granularity of ``O.run(n, True)``;
* :func:`engine_times` -- the engines' ``execTime``/``execCount`` (with ``O.timingEnabled``);
* :func:`measure` -- the timed measurement both throughput benchmarks make: warm-up, sized run,
  repeated timed runs (the fastest counts), one more with timing on for the engine shares;
  :func:`engine` picks one engine's entry from its record; :func:`timed_step` times one step;
* :func:`bench_parser`, :func:`add_timing_options`, :func:`add_worker_options`,
  :func:`run_lengths`, :func:`parse_counts`, :func:`run_worker`, :func:`command_line`,
  :func:`write_results`, :func:`dispatch`, :func:`run_script` -- the plumbing the benchmark
  scripts share (their common options, worker run lengths, option lists, launching a worker, the
  command line and the JSON file, worker or parent, failing instead of YADE's shell);
* :func:`markdown_table`, :func:`fmt_rate`, :func:`write_json`.

A benchmark script run by ``scripts/yade-fdem`` imports this with
``sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))`` (``__file__`` is the YADE
binary there, and ``__name__`` is rebound by ``from yade import *``).
"""
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time

#: Prefix of the single stdout line that carries a worker's JSON record.
RECORD_PREFIX = "BENCH_RECORD "

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCHER = os.path.join(REPO, "scripts", "yade-fdem")


# --- machine and revision -------------------------------------------------------------------------
def cpu_model():
    """The CPU model name from /proc/cpuinfo (None if unreadable)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def git_revision(repo=REPO):
    """``{'commit': sha or None, 'dirty': bool or None}`` of ``repo`` (None when git has no answer)."""
    def git(*args):
        try:
            out = subprocess.run(["git", "-C", repo, *args], capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def machine_info():
    """Facts about the machine and the code under test, for a benchmark's JSON output."""
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cpu_model": cpu_model(),
        "nproc": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "loadavg_at_start": load,
        "hostname": platform.node(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "git": git_revision(),
    }


# --- workers --------------------------------------------------------------------------------------
def emit(record):
    """Print a worker's result as the one JSON line its parent looks for."""
    sys.stdout.write(RECORD_PREFIX + json.dumps(record) + "\n")
    sys.stdout.flush()


def launch_worker(script, args, threads, timeout=None, launcher=LAUNCHER):
    """Run ``launcher -j<threads> -n -x script args`` and return the record it :func:`emit`-ted.

    Raises RuntimeError with the worker's output tail if it fails or prints no record.
    """
    cmd = [launcher, f"-j{int(threads)}", "-n", "-x", script, *map(str, args)]
    proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout)
    records = [line[len(RECORD_PREFIX):] for line in proc.stdout.splitlines() if line.startswith(RECORD_PREFIX)]
    if proc.returncode != 0 or not records:
        tail = (proc.stdout + proc.stderr)[-4000:]
        raise RuntimeError(f"worker {' '.join(cmd)} failed (exit {proc.returncode}):\n{tail}")
    return json.loads(records[-1])


# --- timing YADE runs -----------------------------------------------------------------------------
def timed_run(steps, poll=0.001):
    """Run ``steps`` iterations of the current YADE scene in its own thread and return the wall
    time [s]. Polls every ``poll`` seconds instead of ``O.run(n, True)``'s 40 ms, then calls
    ``O.wait()`` so that an engine's error is raised here."""
    from yade import O

    steps = int(steps)
    if steps <= 0:
        return 0.0
    t0 = time.perf_counter()
    O.run(steps)
    while O.running:
        time.sleep(poll)
    dt = time.perf_counter() - t0
    O.wait()
    return dt


def calibrate_steps(target_s, min_probe_s=0.2, start=4, max_steps=10_000_000):
    """Run probes of doubling length until one takes ``min_probe_s`` and return the number of
    steps expected to take ``target_s`` (at least 1)."""
    n = max(1, int(start))
    while True:
        t = timed_run(n)
        if t >= min_probe_s or n >= max_steps:
            return max(1, min(max_steps, int(math.ceil(target_s * n / max(t, 1e-9))))), n, t
        n *= 2 if t > min_probe_s / 8 else 8


def engine_times():
    """Per engine of ``O.engines``: ``{'name', 'class', 'time_s', 'count'}`` (execTime is in ns;
    it grows only while ``O.timingEnabled``)."""
    from yade import O

    out = []
    for e in O.engines:
        out.append({"name": e.label or type(e).__name__, "class": type(e).__name__,
                    "time_s": e.execTime * 1e-9, "count": int(e.execCount)})
    return out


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
    from yade import O

    O.timingEnabled = False
    timed_run(warmup)
    before = counters() if counters else None
    it0 = O.iter
    steps, probe_steps, probe_t = calibrate_steps(target_s, min_probe_s=probe_s)
    walls = []
    for _ in range(repeats):
        i0 = O.iter
        walls.append(timed_run(steps))
        assert O.iter - i0 == steps, (O.iter, i0, steps)
    wall = min(walls)  # the least disturbed run on a shared machine

    reset_engine_times()
    O.timingEnabled = True
    wall_timed = timed_run(steps)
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


def engine(record, cls):
    """The entry of engine class ``cls`` in ``record['engines']`` (None if absent)."""
    found = [e for e in record["engines"] if e["class"] == cls]
    return found[0] if found else None


def timed_step(build, key="first_step_s"):
    """Run one step of the current YADE scene and store its wall time [s] as ``build[key]``."""
    from yade import O

    t = time.perf_counter()
    O.step()
    build[key] = time.perf_counter() - t


def run_lengths(seconds, quick):
    """(target, probe) [s] of a worker's timed runs: ``seconds`` or 0.5 (quick) or 2; probes of a
    quarter of that, at most 0.2 s."""
    target = seconds if seconds else (0.5 if quick else 2.0)
    return target, min(0.2, target / 4)


# --- benchmark scripts ----------------------------------------------------------------------------
def bench_parser(prog, description, quick_help, sizes_help):
    """An ArgumentParser with the options every throughput benchmark has first: --quick, --out
    (default REPO/results/bench), --sizes, --threads (default 1,2)."""
    import argparse

    p = argparse.ArgumentParser(prog=prog, description=description)
    p.add_argument("--quick", action="store_true", help=quick_help)
    p.add_argument("--out", default=os.path.join(REPO, "results", "bench"), help="output folder")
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
    import argparse

    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--size", type=int, help=argparse.SUPPRESS)
    return p


def parse_counts(text, default):
    """Comma-separated integers (``1e3`` allowed) from ``text``, or ``list(default)`` without it."""
    return [int(float(s)) for s in text.split(",")] if text else list(default)


def run_worker(script, args, threads, timeout):
    """:func:`launch_worker`, with the worker's wall time [s] and the load average right after it
    (contention) added to its record as ``worker_wall_s`` and ``loadavg``."""
    t = time.perf_counter()
    rec = launch_worker(script, args, threads, timeout=timeout)
    rec["worker_wall_s"] = time.perf_counter() - t
    rec["loadavg"] = os.getloadavg()  # 1-minute load right after the worker: contention
    return rec


def command_line(script, argv=None):
    """``scripts/yade-fdem SCRIPT ARGS`` as run (``argv``: default ``sys.argv[1:]``), for the JSON."""
    args = sys.argv[1:] if argv is None else list(argv)
    return " ".join(["scripts/yade-fdem", os.path.relpath(script, REPO)] + args)


def write_results(out_dir, name, description, script, options, machine, t_start, results, **sections):
    """Write a benchmark's ``out_dir/<name>.json``: benchmark (``name``), description, command
    (:func:`command_line` of ``script``), options, the further ``sections`` in their order, machine,
    total_wall_s (``time.perf_counter()`` seconds since ``t_start``) and results.
    Returns (that dict, the path)."""
    out = {
        "benchmark": name,
        "description": description,
        "command": command_line(script),
        "options": options,
        **sections,
        "machine": machine,
        "total_wall_s": time.perf_counter() - t_start,
        "results": results,
    }
    return out, write_json(os.path.join(out_dir, name + ".json"), out)


def dispatch(a, worker, parent):
    """Check the options every benchmark has (--repeats >= 1, else SystemExit), then run
    ``worker(a)`` in a worker process (--worker) and ``parent(a)`` otherwise."""
    if a.repeats < 1:
        raise SystemExit("--repeats must be >= 1")
    (worker if a.worker else parent)(a)


def run_script(main, argv=None):
    """Run ``main(argv)`` (default ``sys.argv[1:]``) as a benchmark script under YADE and exit: 0
    when it returns, its own code on SystemExit, 1 after printing the traceback on any other error
    (YADE would print it and open its interactive shell instead)."""
    try:
        main(sys.argv[1:] if argv is None else argv)
    except Exception:
        import traceback
        traceback.print_exc()
        sys.stdout.flush()
        os._exit(1)
    sys.exit(0)  # without this, YADE would open its interactive shell


# --- output ---------------------------------------------------------------------------------------
def fmt_rate(x, digits=3):
    """A rate in engineering notation: 5.52e6 -> '5.52 M'."""
    if x is None or not math.isfinite(x):
        return "-"
    for scale, unit in ((1e9, " G"), (1e6, " M"), (1e3, " k")):
        if abs(x) >= scale:
            return f"{x / scale:.{digits}g}{unit}"
    return f"{x:.{digits}g}"


def fmt_pct(x):
    return "-" if x is None else f"{100 * x:.1f} %"


def markdown_table(headers, rows):
    """A GitHub markdown table; cells are str()-ed, numbers right-aligned."""
    cells = [[str(c) for c in r] for r in rows]
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(headers)]
    numeric = [all(_looks_numeric(r[i]) for r in cells) if cells else False for i in range(len(headers))]

    def line(vals):
        return "| " + " | ".join(v.rjust(w) if num else v.ljust(w) for v, w, num in zip(vals, widths, numeric)) + " |"

    sep = "|" + "|".join(("-" * (w + 1) + ":") if num else ("-" * (w + 2)) for w, num in zip(widths, numeric)) + "|"
    return "\n".join([line(headers), sep] + [line(r) for r in cells])


def _looks_numeric(s):
    s = s.replace(",", "").replace("%", "").replace(" G", "").replace(" M", "").replace(" k", "").replace("x", "").strip()
    try:
        float(s)
        return True
    except ValueError:
        return s == "-"


def write_json(path, obj):
    """Write ``obj`` as indented JSON, creating the folder; returns the path."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, indent=2)
        f.write("\n")
    return path
