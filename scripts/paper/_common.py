"""Shared plumbing of the paper scripts: options, result files, and the comparison table."""
import argparse
import json
import os
import sys


def parse_args(description, argv=None):
    """--quick (a reduced run, under a minute) and --out DIR (metrics.json and PNG figures)."""
    p = argparse.ArgumentParser(description=description, prog=os.path.basename(sys.argv[0]))
    p.add_argument("--quick", action="store_true", help="reduced run that finishes in under a minute")
    p.add_argument("--out", default=None, help="directory for metrics.json and PNG figures (default results/<script>)")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    if args.out is None:
        repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))
        args.out = os.path.join(repo, "results", os.path.splitext(os.path.basename(sys.argv[0]))[0])
    os.makedirs(args.out, exist_ok=True)
    return args


def report(title, rows):
    """Print rows of (quantity, ours, reference, note) as an aligned table."""
    print(f"\n== {title} ==")
    width = max(len(r[0]) for r in rows)
    print(f"{'quantity':<{width}}  {'this code':>14}  {'reference':>14}  note")
    for name, ours, ref, note in rows:
        fmt = lambda v: f"{v:14.6g}" if isinstance(v, (int, float)) else f"{str(v):>14}"
        print(f"{name:<{width}}  {fmt(ours)}  {fmt(ref)}  {note}")


def write_metrics(out, metrics):
    path = os.path.join(out, "metrics.json")
    with open(path, "w") as f:
        json.dump(metrics, f, indent=2, sort_keys=True)
    print(f"wrote {path}")
    return path


def save_figure(fig, out, name, dpi=120):
    """Lay out ``fig``, write it as OUT/NAME.png, close it and say so; returns the path."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    print(f"wrote {path}")
    return path
