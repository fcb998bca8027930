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
