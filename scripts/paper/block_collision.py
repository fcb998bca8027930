# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.1, momentum conservation: two identical 10 mm square blocks, Block-1 moving at
0.5 m/s into Block-2 at rest, frictionless, no gravity (the case fdem.cases.collision: E = 30 GPa,
nu = 0.25, rho = 2700 kg/m^3, P_n = P_s = 90 GPa, eta = 9e3 kg/(m s), dt = 3e-8 s, 800 triangles of
1 mm, 6e-3 s simulated).

The total momentum must stay m v0 (the paper reports a maximum deviation of ~3.7e-10 kg m/s);
the energy ledger E(t) + dissipated(t) must stay E(0). The gap between the blocks is not given in
the paper; we take 1 mm, so that they meet at t = 2 ms.

Run: scripts/yade-fdem --python scripts/paper/block_collision.py [--quick] [--out DIR] [--substeps K]

The paper's scheme resolves the stiff contact (P_n = 3 E) at its dt by a few steps only, which
leaves 2.7e-3 of E0 out of the ledger. The run is repeated with the blocks in contact on a clock of
dt/K (fdem.engines(substeps=K), default K = 8; 1 skips it), which closes it to ~4e-5
(doc/notes/ledger.md section 12); the figures are the paper scheme's.
"""
import numpy as np

import fdem
from fdem import harness
from fdem.cases import collision

QUICK_GAP, QUICK_DURATION = 1e-4, 1.2e-3  # quick: 0.1 mm apart, stopped after the rebound


def simulate(duration, gap=collision.GAP, model="energy/paper", samples=600, substeps=1):
    from yade import O
    scene = collision.build(model, gap=gap, substeps=substeps)
    block1, block2 = scene["block1"], scene["block2"]
    p0 = block1.momentum() + block2.momentum()
    steps = int(round(duration / O.dt))
    keys = ("t", "p1", "p2", "dp", "kinetic", "strain", "contact", "dissipated", "total")
    series = {k: [] for k in keys}

    def sample():
        e = fdem.energy()
        p1, p2 = block1.momentum(), block2.momentum()
        series["t"].append(O.time)
        series["p1"].append(p1[0])
        series["p2"].append(p2[0])
        series["dp"].append(float(np.hypot(*(p1 + p2 - p0))))
        for k in ("kinetic", "strain", "contact", "dissipated", "total"):
            series[k].append(e[k])

    fdem.run(1)  # the energy ledger starts after the first step
    sample()
    fdem.run(steps, max(1, steps // samples), sample)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(p0=float(np.hypot(*p0)), triangles=scene.info["triangles"],
               v1=block1.velocity()[0], v2=block2.velocity()[0])
    return out


def max_ledger_error(run):
    """max |E + D - E0| / E0 over a run of :func:`simulate`."""
    ledger = run["total"] + run["dissipated"]
    return float(np.max(np.abs(ledger - ledger[0])) / ledger[0])


def main():
    p = harness.parser(__doc__.splitlines()[0])
    p.add_argument("--substeps", type=int, default=8,
                   help="the second run's clock dt/K for the blocks in contact (default 8; 1: no second run)")
    args = harness.parse_args(p)
    duration, gap = (QUICK_DURATION, QUICK_GAP) if args.quick else (collision.DURATION, collision.GAP)
    run = simulate(duration, gap=gap)
    ledger_error = max_ledger_error(run)
    fast_error = max_ledger_error(simulate(duration, gap=gap, substeps=args.substeps)) if args.substeps > 1 else None
    dp_max = float(run["dp"].max())
    harness.report("Block collision (paper 3.1)", [
        ("triangles", run["triangles"], collision.PAPER_TRIANGLES, ""),
        ("max |p(t) - p0| [kg m/s per m]", dp_max, collision.PAPER_MOMENTUM_ERROR, "paper: ~3.7e-10"),
        ("relative momentum error", dp_max / run["p0"], collision.PAPER_MOMENTUM_ERROR / run["p0"], ""),
        ("final velocity block 1 [m/s]", run["v1"], "", "momentum exchanged, damped collision"),
        ("final velocity block 2 [m/s]", run["v2"], "", ""),
        ("energy ledger error", ledger_error, 0.0, "max |E + D - E0| / E0, the paper's scheme; goal 1e-4 (issue 21)"),
        *([(f"same, substeps {args.substeps}", fast_error, 0.0, "the blocks in contact on a clock of dt/K")] if fast_error is not None else []),
        ("dissipated fraction", float(run["dissipated"][-1] / (run["total"][0] + run["dissipated"][0])), "", "viscous eta D"),
    ])
    harness.write_metrics(args.out, {
        "triangles": int(run["triangles"]), "momentum_error_max": dp_max, "momentum_error_rel": dp_max / run["p0"],
        "momentum_error_paper": collision.PAPER_MOMENTUM_ERROR, "energy_ledger_error": ledger_error,
        "energy_ledger_error_substeps": fast_error, "substeps": args.substeps,
        "dissipated_fraction": float(run["dissipated"][-1] / (run["total"][0] + run["dissipated"][0])),
        "final_velocities": [float(run["v1"]), float(run["v2"])], "quick": bool(args.quick),
    })
    plot(run, args.out)


def plot(run, out):
    plt = harness.pyplot()
    t = run["t"] * 1e3
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    ax[0].plot(t, run["p1"], label="Block-1")
    ax[0].plot(t, run["p2"], label="Block-2")
    ax[0].plot(t, run["p1"] + run["p2"], label="total")
    ax[0].axhline(run["p0"], color="k", ls="--", label="analytical")
    ax[0].set(xlabel="t [ms]", ylabel="momentum [kg m/s per m]", title="Momentum (Fig. 3b)")
    ax[0].legend()
    ax[1].semilogy(t, np.maximum(run["dp"], 1e-20))
    ax[1].axhline(collision.PAPER_MOMENTUM_ERROR, color="r", ls="--", label="paper's max error")
    ax[1].set(xlabel="t [ms]", ylabel="|p(t) - p0| [kg m/s per m]", title="Momentum error")
    ax[1].legend()
    for k in ("kinetic", "strain", "contact", "dissipated"):
        ax[2].plot(t, run[k] * 1e6, label=k)
    ax[2].plot(t, (run["total"] + run["dissipated"]) * 1e6, "k--", label="total + dissipated")
    ax[2].set(xlabel="t [ms]", ylabel="energy [uJ/m]", title="Energy ledger")
    harness.legend_outside(ax[2])
    harness.save_figure(fig, out, "block_collision")


if __name__ == "__main__":
    main()
