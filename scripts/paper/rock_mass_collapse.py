# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 4.1, failure of a rock mass cut by random fractures (the case fdem.cases.rock_mass:
10 m x 20 m, Poisson fracture network P21 = 1.25 1/m seed 29, fixed ground, E = 30 GPa,
nu = 0.27, rho = 2700 kg/m^3, P_n = P_s = 90 GPa, eta = 2.1e6 kg/(m s), g = 9.8 m/s^2,
friction 0, 0.1, 0.2, 0.3, 2.1 s).

Kinetic energy against time per friction (Fig. 15), the scene coloured by velocity at 0.42,
0.63 and 0.84 s on one colour scale (Fig. 14), and each case's energy ledger: total + dissipated
- boundary work stays E(0); between cases the lost mechanical energy differs by the friction and
viscous works. The deposit at the end (fdem.deposit; a node within 0.1 h of the ground's top rests
on it): the run-out beyond the original footprint [0, 10] m on each side and the crest-to-toe angle
on each side (from the highest node to the outermost resting node), drawn in rock_mass_deposit.png;
the paper gives neither. While blocks still move they are the deposit's extent and envelope at the
end, not a final pile's. The ground margin is how close a block node came to the ground's ends.
The full run meshes the network with the case's quality bounds (``rock_mass.build(bounds=True)``,
:data:`fdem.cases.rock_mass.MESH_BOUNDS`: its slivers merged, every angle >= 25 deg and edge >= 0.6 h,
~5,300 triangles near the paper's 5,833), on which the paper's dt = 7e-6 s runs as given (on the
unbounded mesh it is above the elements' critical step at the paper's eta, and the case caps it at 0.9
of it and says so). --paraview writes a ParaView series per case.
--quick: elements of 1 m, no bounds, 0.06 s, friction 0 and 0.3 (snapshots at half, three quarters and the end).
--resume: continue from the checkpoint in OUT/checkpoint (fdem.checkpoint) to the same results.

Run: scripts/yade-fdem --python scripts/paper/rock_mass_collapse.py [--quick] [--out DIR] [--paraview] [--resume]
"""
import os
import time

import numpy as np

import fdem
import fdem.plot
from fdem import checkpoint, deposit, harness
from fdem.cases import rock_mass

QUICK_MESH, QUICK_DURATION, QUICK_FRICTIONS = 1.0 / rock_mass.SIZE, 0.06, (0.0, 0.3)
REST_TOLERANCE = 0.1  # of the element size: a node this close to the ground's top rests on it


def simulate(mu, duration, mesh, snapshot_times, run, samples=200, paraview=None, bounds=False):
    """One friction case, resumable (:mod:`fdem.checkpoint`); its snapshots are velocity pictures;
    ``bounds``: the bounded mesh of ``rock_mass.build``."""
    from yade import O
    key = f"mu={mu}"
    if run.finished(key) is not None:
        return run.finished(key)
    scene = rock_mass.build(mu=mu, mesh=mesh, bounds=bounds)
    blocks = rock_mass.blocks(scene)
    keys = ("t", "kinetic", "gravity", "total", "dissipated", "friction", "boundary_work",
            "vmax", "ymin", "xmin", "xmax")

    def sample():
        e = fdem.energy()
        series = st["series"]
        series["t"].append(O.time)
        for k in keys[1:7]:
            series[k].append(e[k])
        series["vmax"].append(float(max(np.linalg.norm(b.velocities(), axis=1).max() for b in blocks)))
        x = np.vstack([b.positions() for b in blocks])
        series["ymin"].append(float(x[:, 1].min()))
        series["xmin"].append(float(x[:, 0].min()))
        series["xmax"].append(float(x[:, 0].max()))
        if O.iter - st["iter0"] in snap_marks:
            st["snaps"].append((O.time, fdem.plot.velocity_picture(), (series["xmin"][-1], series["xmax"][-1])))
        now = time.perf_counter()
        st["wall"] += now - clock[0]
        clock[0] = now
        run.boundary(st)

    writer = None
    if paraview:
        from fdem.output import ParaviewWriter
        writer = ParaviewWriter(paraview, name=f"rock_mass_mu{mu}")
    snap_marks = {int(round(t / O.dt)) for t in snapshot_times}
    clock = [time.perf_counter()]
    st = run.start(key)
    if st is None:
        fdem.run(1)  # touching blocks: the ledger starts after the first step
        st = {"e0": fdem.energy(), "iter0": O.iter, "series": {k: [] for k in keys}, "snaps": [], "wall": 0.0}
        sample()
    steps = int(round(duration / O.dt))
    stride = max(1, steps // samples)
    callback = (lambda: (sample(), writer and writer())) if writer else sample
    for mark in sorted(snap_marks | {steps}):
        done = O.iter - st["iter0"]
        if mark > done:  # else done before the checkpoint
            fdem.run(mark - done, stride, callback)
    out = {k: np.array(v) for k, v in st["series"].items()}
    out["final_positions"] = np.vstack([b.positions() for b in blocks])
    out["final_picture"] = fdem.plot.velocity_picture()
    e0 = st["e0"]
    drift = out["total"] + out["dissipated"] - out["boundary_work"] - (e0["total"] + e0["dissipated"])
    released = float(np.max(e0["gravity"] - out["gravity"]))
    out.update(mu=mu, e0=e0, drift=drift, released=released, snapshots=st["snaps"], dt=scene.dt, capped=scene.capped,
               steps=steps, wall=st["wall"], step_cost=st["wall"] / steps, info=scene.info,
               snapshot_times=list(snapshot_times))
    run.finish(key, out)
    return out


def main():
    p = harness.parser(__doc__.splitlines()[0])
    p.add_argument("--paraview", action="store_true", help="write a ParaView series per case under OUT/paraview")
    checkpoint.add_option(p)
    args = harness.parse_args(p)
    if args.quick:
        duration, mesh, frictions = QUICK_DURATION, QUICK_MESH, QUICK_FRICTIONS
        times = tuple(f * QUICK_DURATION for f in (0.5, 0.75, 1.0))
    else:
        duration, mesh, frictions, times = rock_mass.DURATION, 1.0, rock_mass.FRICTIONS, rock_mass.SNAPSHOTS
    if args.resume and args.paraview:
        raise SystemExit("error: --resume with --paraview: a resumed ParaView series would have a gap; run it afresh")
    run = checkpoint.from_args(args)
    paraview = os.path.join(args.out, "paraview") if args.paraview else None
    runs = [simulate(mu, duration, mesh, times, run, paraview=paraview, bounds=not args.quick) for mu in frictions]
    run.close()
    plt = harness.pyplot()
    vmax = rock_mass.G * max(times)  # free fall from rest: one colour scale for every picture
    fig, axes = plt.subplots(len(frictions), len(times), figsize=(3 * len(times), 4 * len(frictions)), squeeze=False,
                             constrained_layout=True)
    for row, r in zip(axes, runs):
        pictures = [fdem.plot.draw_velocity(ax, picture, vmax=vmax) for ax, (_, picture, _) in zip(row, r["snapshots"])]
        for ax, (t, _, (x0, x1)) in zip(row, r["snapshots"]):
            ax.set_title(f"mu = {r['mu']}, t = {t:.3g} s", fontsize=9)
            ax.set_xlim(x0 - 2, x1 + 2)  # the blocks, not the whole ground
    fig.colorbar(pictures[0], ax=axes, label="velocity [m/s] (scale: g t)")
    harness.save_figure(fig, args.out, "rock_mass_snapshots", dpi=100, tight=False)
    base = runs[0]
    cases, rows = {}, []
    for r in runs:
        lost = (r["e0"]["total"] - r["total"][-1])
        pile = r["deposit"] = deposit_metrics(r)
        cases[f"mu={r['mu']}"] = {
            "kinetic_final": float(r["kinetic"][-1]), "kinetic_max": float(r["kinetic"].max()),
            "friction_work": float(r["friction"][-1]), "viscous_work": float(r["dissipated"][-1] - r["friction"][-1]),
            "mechanical_energy_lost": float(lost), "released_potential": r["released"],
            "ledger_drift_max": float(np.max(np.abs(r["drift"]))),
            "ledger_drift_rel": float(np.max(np.abs(r["drift"])) / r["released"]),
            "vmax_final": float(r["vmax"][-1]), "lowest_node_y": float(r["ymin"].min()),
            "finite": bool(np.all(np.isfinite(r["total"])) and np.all(np.isfinite(r["vmax"]))),
            "dt": r["dt"], "dt_capped": bool(r["capped"]), "steps": r["steps"], "step_cost_s": r["step_cost"],
            "simulated_time_s": float(r["t"][-1]), **pile}
        rows.append((f"mu={r['mu']}: kinetic energy at end [J/m]", float(r["kinetic"][-1]), "", "Fig. 15: falls with mu"))
        rows.append((f"mu={r['mu']}: friction work [J/m]", float(r["friction"][-1]), "", ""))
        rows.append((f"mu={r['mu']}: ledger drift / released PE", cases[f"mu={r['mu']}"]["ledger_drift_rel"], 0.0, ""))
        for side in ("left", "right"):
            rows.append((f"mu={r['mu']}: run-out {side} [m]", pile[f"run_out_{side}"], "", "not given in the paper"))
        for side in ("left", "right"):
            rows.append((f"mu={r['mu']}: crest-to-toe angle {side} [deg]", pile[f"pile_angle_{side}"], "",
                         "not given in the paper"))
        rows.append((f"mu={r['mu']}: ground margin, min over the run [m]", pile["ground_margin_min"], "",
                     "> 0: the ground holds every block"))
    for r in runs[1:]:
        c, c0 = cases[f"mu={r['mu']}"], cases[f"mu={base['mu']}"]
        dlost = c["mechanical_energy_lost"] - c0["mechanical_energy_lost"]
        dwork = (c["friction_work"] + c["viscous_work"]) - (c0["friction_work"] + c0["viscous_work"])
        c["vs_first"] = {"lost_difference": dlost, "work_difference": dwork,
                         "friction_work_difference": c["friction_work"] - c0["friction_work"],
                         "mismatch_rel": abs(dlost - dwork) / max(abs(dlost), 1e-300)}
        rows.append((f"mu={r['mu']} - mu={base['mu']}: lost mech. energy [J/m]", dlost, dwork,
                     "reference: difference of friction + viscous work"))
    info = base["info"]
    full_steps = rock_mass.DURATION / runs[0]["dt"] if not args.quick else None
    rows = [("blocks", info["blocks"], "", "not given in the paper"), ("triangles", info["triangles"],
             rock_mass.PAPER_TRIANGLES if not args.quick else "", "at the run's element size"),
            ("dt [s]", base["dt"], rock_mass.DT, "capped" if base["capped"] else ""),
            ("step cost [ms]", 1e3 * base["step_cost"], "", "wall, this machine")] + rows
    harness.report("Rock mass collapse (paper 4.1)", rows)
    harness.write_metrics(args.out, {"quick": bool(args.quick), "mesh_bounds": not args.quick, "blocks": info["blocks"], "triangles": info["triangles"],
                                     "intensity": info["intensity"], "seed": rock_mass.SEED, "dt": base["dt"],
                                     "dt_paper": rock_mass.DT, "time_steps": info["time_steps"], "cases": cases,
                                     "full_run_steps_per_case": full_steps})
    plot(runs, args.out)
    plot_deposit(runs, args.out)


def deposit_metrics(r):
    """The deposit at the run's end (fdem.deposit) and how close the blocks came to the ground's ends."""
    h, (g0, g1) = r["info"]["h"], r["info"]["ground_x"]
    x, tol = r["final_positions"], REST_TOLERANCE * h
    left, right = deposit.run_out(x, (0.0, rock_mass.WIDTH), 0.0, tol)
    a_left, a_right = deposit.crest_to_toe_angles(x, 0.0, tol)
    return {"run_out_left": left, "run_out_right": right, "pile_angle_left": a_left, "pile_angle_right": a_right,
            "crest": list(deposit.crest(x)), "toes": list(deposit.toes(x, 0.0, tol)),
            "rest_tolerance_m": tol,
            "ground_margin_min": float(min((r["xmin"] - g0).min(), (g1 - r["xmax"]).min())),
            "held_by_ground": bool((r["xmin"] > g0).all() and (r["xmax"] < g1).all() and r["ymin"].min() > -h)}


def plot_deposit(runs, out):
    """The deposit at the end per case (its ``deposit``, :func:`deposit_metrics`), with its crest-to-toe lines."""
    plt = harness.pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 3.2 * len(runs)), squeeze=False, constrained_layout=True)
    for ax, r in zip(axes[:, 0], runs):
        picture = fdem.plot.draw_velocity(ax, r["final_picture"])
        p = r["deposit"]
        (cx, cy), toes = p["crest"], p["toes"]
        ax.plot([toes[0], cx, toes[1]], [0, cy, 0], "k--", lw=1, label="crest to toe")
        ax.set_xlim(min(toes[0], r["xmin"][-1]) - 2, max(toes[1], r["xmax"][-1]) + 2)
        ax.set_ylim(-1, max(p["crest"][1], 1.0) + 1)
        ax.set_aspect("equal", adjustable="datalim")  # fill the row: a low pile is wide
        ax.set_title(f"mu = {r['mu']}, t = {r['t'][-1]:.3g} s: run-out {p['run_out_left']:.1f} / "
                     f"{p['run_out_right']:.1f} m,\nangle {p['pile_angle_left']:.0f} / {p['pile_angle_right']:.0f} deg "
                     "(left / right)", fontsize=9)
        fig.colorbar(picture, ax=ax, label="velocity [m/s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    harness.save_figure(fig, out, "rock_mass_deposit", dpi=100, tight=False)


def plot(runs, out):
    plt = harness.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for r in runs:
        ax[0].plot(r["t"], r["kinetic"] / 1e3, label=f"mu = {r['mu']}")
        ax[1].plot(r["t"], r["drift"] / r["released"] if r["released"] > 0 else r["drift"], label=f"mu = {r['mu']}")
    ax[0].set(xlabel="t [s]", ylabel="kinetic energy [kJ/m]", title="Kinetic energy (Fig. 15)")
    ax[1].set(xlabel="t [s]", ylabel="ledger drift / released PE", title="Energy ledger")
    ax[0].legend()
    ax[1].legend()
    harness.save_figure(fig, out, "rock_mass_kinetic_energy")


if __name__ == "__main__":
    main()
