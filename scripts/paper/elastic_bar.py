"""Free longitudinal vibration of an undamped bar: the element law (paper section 2.2, Eq. 8) and
the explicit central-difference integration (Eqs. 3-7) against the analytical solution.

The case (geometry, the first-mode excitation, T = 2L/c and the end displacement) is
:mod:`fdem.cases.elastic_bar`. Prints the period and amplitude against the analytical ones, the
energy ledger's drift at three time steps (second order expected) and the momentum error.

Run: scripts/yade-fdem --python scripts/paper/elastic_bar.py [--quick] [--out DIR]
"""
import numpy as np

import fdem
from fdem import harness
from fdem.cases import elastic_bar as case

MODEL = "energy/paper"   # one body, no contact: the model does not matter


def simulate(mesh, periods, dt=1.0, samples_per_period=200):
    """Run the bar (element size ``mesh`` x case.SIZE, step ``dt`` x fdem.stable_dt()) for
    ``periods`` analytical periods; returns its time series (t, u_end, energy, momentum)."""
    from yade import O
    scene = case.build(MODEL, dt=dt, mesh=mesh)
    bar = scene["bar"]
    T = case.period()
    steps = int(round(periods * T / O.dt))
    every = max(1, int(T / O.dt / samples_per_period))
    right = np.isclose(bar.reference_nodes[:, 0], case.LENGTH)  # the free end's nodes
    series = {k: [] for k in ("t", "u_end", "kinetic", "strain", "dissipated", "total", "px", "py")}

    def sample():
        e = fdem.energy()
        p = bar.momentum()
        series["t"].append(O.time)
        series["u_end"].append(np.mean(bar.positions()[right, 0]) - case.LENGTH)
        for k in ("kinetic", "strain", "dissipated", "total"):
            series[k].append(e[k])
        series["px"].append(p[0])
        series["py"].append(p[1])

    fdem.run(1)
    sample()
    fdem.run(steps, every, sample)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(dt=scene.dt, mass=bar.mass(), triangles=scene.info["triangles"])
    return out


def measured_period(t, u):
    """Mean spacing of the downward zero crossings of u (linear interpolation)."""
    s = np.sign(u)
    idx = np.flatnonzero((s[:-1] > 0) & (s[1:] <= 0))
    crossings = t[idx] - u[idx] * (t[idx + 1] - t[idx]) / (u[idx + 1] - u[idx])
    if len(crossings) < 2:
        raise RuntimeError("fewer than two periods simulated")
    return float(np.mean(np.diff(crossings)))


def energy_drift(run):
    ledger = run["total"] + run["dissipated"]
    return float(np.max(np.abs(ledger - ledger[0])) / ledger[0])


def main():
    p = harness.parser(__doc__.splitlines()[0])
    args = harness.parse_args(p)
    mesh, periods = (2.0, 2.2) if args.quick else (1.0, 4.2)
    T = case.period()
    base = simulate(mesh, periods)
    T_num = measured_period(base["t"], base["u_end"])
    amp = float(np.max(np.abs(base["u_end"])))
    amp_ref = case.end_amplitude()
    p_scale = base["mass"] * case.V0
    momentum_error = float(np.max(np.hypot(base["px"] - base["px"][0], base["py"] - base["py"][0])))

    factors = (0.5, 0.25) if args.quick else (0.5, 0.25, 0.125)
    drift_runs = [(base["dt"], energy_drift(base))]
    for f in factors:
        r = simulate(mesh, 1.2, dt=f)
        drift_runs.append((r["dt"], energy_drift(r)))
    dts, drifts = np.array(drift_runs).T
    order = float(np.polyfit(np.log(dts), np.log(drifts), 1)[0])

    harness.report("Free vibration of a bar (plane strain, undamped)", [
        ("triangles", base["triangles"], "", ""),
        ("period [s]", T_num, T, f"relative error {T_num / T - 1:+.2e}"),
        ("end amplitude [m]", amp, amp_ref, f"relative error {amp / amp_ref - 1:+.2e}"),
        ("max |p(t) - p(0)| [kg m/s per m]", momentum_error, 0.0, f"relative to m v0: {momentum_error / p_scale:.1e}"),
        *[(f"energy drift, dt = {dt:.3g} s", d, "", "max |E(t) - E(0)| / E(0)") for dt, d in drift_runs],
        ("drift order in dt", order, 2.0, "slope of log drift against log dt"),
    ])
    metrics = {
        "triangles": int(base["triangles"]),
        "period": T_num, "period_analytical": T, "period_rel_error": T_num / T - 1,
        "amplitude_rel_error": amp / amp_ref - 1,
        "momentum_error_max": momentum_error, "momentum_error_rel": momentum_error / p_scale,
        "energy_drift": {f"{dt:.6g}": d for dt, d in drift_runs}, "energy_drift_order": order,
        "quick": bool(args.quick),
    }
    harness.write_metrics(args.out, metrics)
    plot(base, T, dts, drifts, args.out)


def plot(run, T, dts, drifts, out):
    plt = harness.pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    t = run["t"]
    ax[0].plot(t * 1e6, run["u_end"] * 1e6, label="FDEM")
    ax[0].plot(t * 1e6, case.end_displacement(t) * 1e6, "k--", label="analytical")
    ax[0].set(xlabel="t [us]", ylabel="u(L) [um]", title="End displacement")
    harness.legend_outside(ax[0])
    for k in ("kinetic", "strain", "total"):
        ax[1].plot(t * 1e6, run[k] * 1e3, label=k)
    ax[1].set(xlabel="t [us]", ylabel="energy [mJ/m]", title="Energy ledger")
    harness.legend_outside(ax[1])
    ax[2].loglog(dts, drifts, "o-", label="measured")
    ax[2].loglog(dts, drifts[0] * (dts / dts[0]) ** 2, "k--", label="dt^2")
    ax[2].set(xlabel="dt [s]", ylabel="max |dE|/E0", title="Energy drift")
    ax[2].legend()
    harness.save_figure(fig, out, "elastic_bar")


if __name__ == "__main__":
    main()
