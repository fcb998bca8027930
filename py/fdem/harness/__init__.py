# SPDX-License-Identifier: GPL-2.0-or-later
"""The one harness of the paper scripts and benchmarks: options, timing, tables, metrics, figures.

Plain Python (YADE is imported only by the functions that step a scene), so a benchmark's parent
process and its YADE workers can both use it.

* :func:`parser` / :func:`parse_args` -- every script's ``--quick`` and ``--out DIR`` (default
  ``results/<script>``), plus what the script adds;
* :class:`Stopwatch` -- wall and CPU seconds of a block; :func:`fdem.run` returns the same pair for
  the steps alone;
* :func:`report` -- the printed table of (quantity, ours, reference, note);
* :func:`write_metrics` / :func:`write_json` -- ``metrics.json`` (and any JSON) with the machine and
  the command that made it; :func:`save_figure` -- a PNG;
* :func:`markdown_table`, :func:`fmt_rate`, :func:`fmt_pct`; :func:`machine_info`;
* :func:`sampling_chunks` -- the chunks of :func:`fdem.run` for evenly spaced samples plus every
  step of a window.

Benchmark workers and throughput measurement live in :mod:`fdem.harness.bench`.
"""
import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time

# realpath: YADE loads the package through the .prefix symlink
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))))


def script_name(argv0=None):
    """The running script's name without extension (``__file__`` is YADE's binary under
    ``scripts/yade-fdem``, so the script is ``sys.argv[0]``)."""
    return os.path.splitext(os.path.basename(argv0 or sys.argv[0]))[0]


def parser(description, default_out=None):
    """An ArgumentParser with ``--quick`` (a reduced run, under a minute) and ``--out DIR``
    (metrics.json, JSON and PNG figures; default ``default_out`` or ``results/<script>``)."""
    p = argparse.ArgumentParser(description=description, prog=os.path.basename(sys.argv[0]))
    p.add_argument("--quick", action="store_true", help="reduced run that finishes in under a minute")
    p.add_argument("--out", default=default_out,
                   help="directory for metrics.json and PNG figures (default results/<script>)")
    return p


def parse_integers(option, text, default, minimum, what, example):
    """The comma-separated integers ``text`` of command-line ``option`` (``what`` they are, e.g.
    'L/h'; ``example`` a valid value), each >= ``minimum``, or ``default`` when ``text`` is None;
    SystemExit naming the option and the bad value otherwise."""
    if text is None:
        return tuple(default)
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise SystemExit(f"{option} {text!r}: expected comma-separated integers {what} such as {example}") from None
    bad = [v for v in values if v < minimum]
    if bad:
        raise SystemExit(f"{option} {text!r}: {what} must be >= {minimum}, got {bad[0]}")
    return values


def parse_args(description_or_parser, argv=None):
    """Parse the command line (``argv``: default ``sys.argv[1:]``) with :func:`parser` (given a
    description) or the given parser; fills in and creates ``args.out``."""
    p = description_or_parser if isinstance(description_or_parser, argparse.ArgumentParser) \
        else parser(description_or_parser)
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    if args.out is None:
        args.out = os.path.join(REPO, "results", script_name())
    os.makedirs(args.out, exist_ok=True)
    return args


class Stopwatch:
    """``with Stopwatch() as w: ...`` then ``w.wall`` and ``w.cpu`` [s]: wall-clock and the calling
    thread's CPU time (which does not grow while other processes hold the core)."""

    def __enter__(self):
        self._wall, self._cpu = time.perf_counter(), time.thread_time()
        self.wall = self.cpu = 0.0
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self._wall
        self.cpu = time.thread_time() - self._cpu
        return False


def report(title, rows):
    """Print rows of (quantity, ours, reference, note) as an aligned table."""
    print(f"\n== {title} ==")
    width = max(len(r[0]) for r in rows)
    print(f"{'quantity':<{width}}  {'this code':>14}  {'reference':>14}  note")

    def fmt(v):
        return f"{v:14.6g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{str(v):>14}"

    for name, ours, ref, note in rows:
        print(f"{name:<{width}}  {fmt(ours)}  {fmt(ref)}  {note}")


def command_line(argv=None):
    """The command as run, ``scripts/yade-fdem --python SCRIPT ARGS``, relative to the repository."""
    args = sys.argv[1:] if argv is None else list(argv)
    script = os.path.relpath(os.path.abspath(sys.argv[0]), REPO)
    return " ".join(["scripts/yade-fdem", "--python", script] + args)


def write_json(path, obj):
    """Write ``obj`` as indented JSON (numpy scalars and arrays converted), creating the folder;
    returns the path."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=False, default=_json_default)
        f.write("\n")
    return path


def _json_default(x):
    if hasattr(x, "tolist"):  # numpy scalars and arrays
        return x.tolist()
    raise TypeError(f"{type(x).__name__} is not JSON serialisable")


def write_metrics(out, metrics):
    """Write ``OUT/metrics.json``: the metrics, the command that made them and the machine."""
    path = write_json(os.path.join(out, "metrics.json"),
                      {**metrics, "command": command_line(), "machine": machine_info()})
    print(f"wrote {path}")
    return path


def save_figure(fig, out, name, dpi=120, tight=True):
    """Lay out ``fig`` (``tight``: matplotlib's tight layout; False for a figure with a colorbar
    over several axes, which it cannot place), write it as OUT/NAME.png, record its axes in
    OUT/figures.json (:func:`figure_axes`, which tests/test_paper_quick.py checks), close it and
    say so; returns the path."""
    import matplotlib.pyplot as plt
    if tight:
        fig.tight_layout()
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=dpi)
    record = os.path.join(out, "figures.json")
    try:
        with open(record) as f:
            figures = json.load(f)
    except FileNotFoundError:
        figures = {}
    figures[name] = figure_axes(fig)
    write_json(record, figures)
    plt.close(fig)
    print(f"wrote {path}")
    return path


def legend_outside(ax, **kw):
    """``ax``'s legend to the right of its frame, where it can hide no data (for curves that fill
    the whole frame)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _drawn_points(line):
    """Display coordinates of a line's points, and of 7 more on each segment it draws."""
    import numpy as np
    p = line.get_transform().transform(np.column_stack(line.get_data()).astype(float))
    if line.get_linestyle() in ("None", "", " ") or len(p) < 2:
        return p
    t = np.linspace(0.0, 1.0, 9)[:-1, None]
    return np.concatenate([(p[:-1, None] + t * (p[1:] - p[:-1])[:, None]).reshape(-1, 2), p[-1:]])


def _shared_label(ax, which):
    """``ax``'s x or y label, else that of an axes sharing that axis with it (a twin, stacked
    panels with one label at the bottom)."""
    group = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()
    labels = [getattr(a, f"get_{which}label")() for a in [ax, *group.get_siblings(ax)]]
    return next((label for label in labels if label), "")


def figure_axes(fig):
    """Per plotting axes of a drawn ``fig`` (colorbars and axes turned off excluded): its
    ``xlabel``, ``ylabel`` (or those of axes sharing it), ``title`` and ``legend_covers``, the number
    of data points of its lines (and points along their segments) and scatter collections that its
    legend's box hides."""
    import numpy as np
    from matplotlib.collections import PathCollection
    renderer = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        if not ax.axison or ax.get_label() == "<colorbar>":
            continue
        legend, covered = ax.get_legend(), 0
        if legend is not None:
            box = legend.get_window_extent(renderer)
            xy = [_drawn_points(line) for line in ax.get_lines()]
            xy += [c.get_offset_transform().transform(c.get_offsets()) for c in ax.collections
                   if isinstance(c, PathCollection)]  # scatter points
            for p in xy:
                covered += int(np.sum((p[:, 0] > box.x0) & (p[:, 0] < box.x1) & (p[:, 1] > box.y0) & (p[:, 1] < box.y1)))
        out.append({"xlabel": _shared_label(ax, "x"), "ylabel": _shared_label(ax, "y"), "title": ax.get_title(),
                    "legend_covers": covered})
    return out


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def sampling_chunks(steps, samples, dense=None):
    """Chunk lengths for ``fdem.run(chunks=...)``: ``steps`` steps with ``samples`` samples evenly
    spaced, and one after every step inside ``dense = (first, last)`` (step counts from the start
    of the chunks), if given."""
    stride = max(1, steps // samples)
    out, done = [], 0
    while done < steps:
        if dense is not None and dense[0] <= done < dense[1]:
            n = 1
        else:
            n = min(stride, steps - done)
            if dense is not None and done < dense[0]:
                n = min(n, dense[0] - done)
        out.append(n)
        done += n
    return out


# --- machine and revision ---------------------------------------------------------------------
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
    """Facts about the machine and the code under test, for JSON output."""
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cpu_model": cpu_model(),
        "nproc": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "loadavg": load,
        "hostname": platform.node(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "git": git_revision(),
    }


# --- tables -------------------------------------------------------------------------------------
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
