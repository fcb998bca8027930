"""Free longitudinal vibration of an undamped bar: the element law (paper section 2.2, Eq. 8) and
the explicit central-difference integration (Eqs. 3-7) against the analytical solution.

The first longitudinal mode of a free-free bar is excited by v_x = v0 cos(pi x/L). In plane strain
a slender bar vibrates with c = sqrt(E'/rho), E' = E/(1 - nu^2), so the period is T = 2L/c and the
end displacement u(L, t) = -(v0/omega) sin(omega t). Prints the period and amplitude against these,
the energy ledger's drift at three time steps (second order expected) and the momentum error.

Run: scripts/yade-fdem --python scripts/paper/elastic_bar.py [--quick] [--out DIR]
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0] if __name__ == "__main__" else __file__)))
import _common  # noqa: E402

E, NU, RHO = 30e9, 0.25, 2700.0
LENGTH, HEIGHT, V0 = 0.1, 0.01, 0.1


def analytical_period():
    return 2 * LENGTH / math.sqrt(E / (1 - NU ** 2) / RHO)


def simulate(size, periods, dt_factor=1.0, damping=0.0, samples_per_period=200):
    """Run the bar; returns dict of time series (t, u_end, energy components, momentum)."""
    import fdem
    from yade import O
    from yade.minieigenHP import Vector3
    O.reset()
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=damping)
    bar = fdem.add_body(fdem.mesh.rectangle(LENGTH, HEIGHT, size), mat)
    for nid, (x, _) in zip(bar.node_ids, bar.reference_nodes):
        O.bodies[int(nid)].state.vel = Vector3(V0 * math.cos(math.pi * x / LENGTH), 0, 0)
    O.engines = fdem.engines()
    O.dt = dt_factor * fdem.stable_dt()
    period = analytical_period()
    steps = int(round(periods * period / O.dt))
    every = max(1, int(period / O.dt / samples_per_period))
    right = bar.nodes_where(lambda x, y: np.isclose(x, LENGTH))
    series = {k: [] for k in ("t", "u_end", "kinetic", "strain", "dissipated", "total", "px", "py")}

    def sample():
        e = fdem.energy()
        p = bar.momentum()
        series["t"].append(O.time)
        series["u_end"].append(np.mean([O.bodies[int(i)].state.pos[0] for i in right]) - LENGTH)
        for k in ("kinetic", "strain", "dissipated", "total"):
            series[k].append(e[k])
        series["px"].append(p[0])
        series["py"].append(p[1])

    fdem.run(1)
    sample()
    fdem.run(steps, every, sample)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(dt=O.dt, mass=bar.mass(), triangles=len(bar.triangle_ids))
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
    args = _common.parse_args(__doc__.splitlines()[0])
    size, periods = (0.005, 2.2) if args.quick else (0.0025, 4.2)
    T = analytical_period()
    base = simulate(size, periods)
    T_num = measured_period(base["t"], base["u_end"])
    amp = float(np.max(np.abs(base["u_end"])))
    amp_ref = V0 * T / (2 * math.pi)
    p_scale = base["mass"] * V0
    momentum_error = float(np.max(np.hypot(base["px"] - base["px"][0], base["py"] - base["py"][0])))

    factors = (0.5, 0.25) if args.quick else (0.5, 0.25, 0.125)
    drift_runs = [(base["dt"], energy_drift(base))]
    for f in factors:
        r = simulate(size, 1.2, dt_factor=f)
        drift_runs.append((r["dt"], energy_drift(r)))
    dts, drifts = np.array(drift_runs).T
    order = float(np.polyfit(np.log(dts), np.log(drifts), 1)[0])

    _common.report("Free vibration of a bar (plane strain, undamped)", [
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
    _common.write_metrics(args.out, metrics)
    plot(base, T, amp_ref, dts, drifts, args.out)


def plot(run, T, amp_ref, dts, drifts, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    t = run["t"]
    ax[0].plot(t * 1e6, run["u_end"] * 1e6, label="FDEM")
    ax[0].plot(t * 1e6, -amp_ref * np.sin(2 * math.pi * t / T) * 1e6, "k--", label="analytical")
    ax[0].set(xlabel="t [us]", ylabel="u(L) [um]", title="End displacement")
    ax[0].legend()
    for k in ("kinetic", "strain", "total"):
        ax[1].plot(t * 1e6, run[k] * 1e3, label=k)
    ax[1].set(xlabel="t [us]", ylabel="energy [mJ/m]", title="Energy ledger")
    ax[1].legend()
    ax[2].loglog(dts, drifts, "o-", label="measured")
    ax[2].loglog(dts, drifts[0] * (dts / dts[0]) ** 2, "k--", label="dt^2")
    ax[2].set(xlabel="dt [s]", ylabel="max |dE|/E0", title="Energy drift")
    ax[2].legend()
    _common.save_figure(fig, out, "elastic_bar")


if __name__ == "__main__":
    main()
