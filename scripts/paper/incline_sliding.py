# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.2, frictional sliding (Figs. 4-6): a 10 mm square block (Block-1) on the 30 deg
incline of a fixed right-triangle block (Block-2), under gravity g = 9.8 m/s^2, from rest (the case
fdem.cases.incline: E = 30 GPa, nu = 0.2, rho = 2700 kg/m^3, P_n = P_s = 300 GPa, eta = 1.8e4 kg/(m s),
dt = 6e-8 s, unstructured Delaunay elements of 2.5 mm, 0.18 s simulated).

Analytical solution (Eqs. 33-36), psi = 30 deg, a = g (sin psi - mu cos psi) for mu < tan psi and
a = 0 otherwise: s(t) = a t^2 / 2 and v(t) = a t along the incline, F_n = m g cos psi,
F_s = mu F_n (sliding) or m g sin psi (mu >= tan psi, sticking), m = rho * (10 mm)^2 per metre.
Kinematics for mu = 0, 0.2, 0.4 (Fig. 5), contact forces for mu = 0.2 and 0.8 (Fig. 6).

Measured quantities:
- s(t): centroid displacement along the incline from the initial position (the block starts just
  touching the incline, zero overlap; it settles into the incline by ~2.5e-11 m, with a penalty
  penetration of ~1e-12 m, negligible against s).
- v(t): mass-weighted mean node velocity along the incline (the integrator's half-step values).
- F_n, F_s: the total force of Block-2 on Block-1, the vector sum of the normal and shear forces of
  every element pair in contact (block1.contact_pairs(block2): the FDemMeshPair records), projected on the incline's outward normal and on
  its up-slope tangent.
- Errors: `*_rel_error` at the final time, |x(T) - x_a(T)| / x_a(T); `*_rel_error_max` the largest
  |x(t) - x_a(t)| / x_a(t) over the samples after the settling interval T_SETTLE; forces the mean
  over the window t >= T_SETTLE against the analytical value, and the fluctuation (standard
  deviation and largest deviation, both relative to the analytical value). At mu = 0.8 `creep` is
  s(T) [m].
- Energy ledger (fdem.energy()): total + dissipated - boundary_work, friction work included in
  dissipated; its largest drift is given in J/m and relative to the gravity energy released.
- At mu = 0.4 the first ~6 us (contact forming, elastic waves, some pairs briefly below the Coulomb
  cap) leave a constant velocity offset of ~3.5e-6 m/s, hence relative errors decaying as 1/t.

Deviations from the paper (stated in metrics.json too):
- "The lateral length of Block-2 is 60 mm": we read it as the vertical leg (60 mm), giving a 120 mm
  incline and a 103.9 mm base. A 60 mm horizontal leg (69 mm incline) cannot hold the mu = 0 run
  (s = 79 mm in 0.18 s), and meshed at 2.5 mm it would give ~430 elements, not the paper's 1352;
  the vertical-leg reading meshed uniformly at 2.5 mm gives 1186 + 36 = 1222 elements.
- Block-2 is fixed (all nodes blocked), so its interior mesh affects nothing but the cost: a band of
  depth BAND = 5 mm under the incline is meshed at 2.5 mm (contact triangles of the paper's size
  and shape), the rest coarsely (20 mm), the two meshes conforming on their interface: 337
  elements instead of 1222, ~2.6 min per friction case, ~11 min for the full mode.
- The paper's dt = 6e-8 s is above the unconstrained critical step of some small elements of the
  fixed Block-2 (lumped masses, viscosity included); the plugin checks it against the DOFs the
  integrator moves, i.e. Block-1's elements (critical step 1.04e-7 s), so dt is the paper's.
- Block-1 starts with its up-slope lower corner 2.5 mm down the incline from Block-2's top vertex.
- --quick: 0.012 s per friction case on a shorter Block-2 (10 mm vertical leg, 20 mm incline),
  same element size at the contact. The full mode simulates the paper's 0.18 s (3e6 steps per case).

Run: scripts/yade-fdem --python scripts/paper/incline_sliding.py [--quick] [--out DIR]
"""
import math

import numpy as np

import fdem
from fdem import harness
from fdem.cases import incline
from fdem.cases.incline import DT, PSI, TANGENT, NORMAL, SIDE, acceleration, analytical_forces

DURATION_QUICK = 0.012
T_SETTLE = 1e-3                     # settling interval left out of the error windows [s]
KINEMATIC_MU, FORCE_MU = (0.0, 0.2, 0.4), (0.2, 0.8)


def simulate(mu, duration, height=incline.HEIGHT, samples=1500, model="energy/paper"):
    """One friction case; returns the time series (t, s, v, fn, fs, pairs, sliding, energies) and
    the run's sizes and timings."""
    from yade import O
    scene = incline.build(model, mu=mu, height=height)
    fdem.record_pairs()
    if scene.capped:
        raise RuntimeError(f"the paper's dt = {DT} s is above a stability bound: {scene.info}")
    block1, block2 = scene["block"], scene["incline"]
    critical = scene.info["critical_elements"]  # of the DOFs the integrator moves: Block-1's elements
    x0 = block1.centroid()
    keys = ("t", "s", "v", "fn", "fs", "pairs", "sliding", "overlap", "settlement",
            "kinetic", "strain", "contact", "gravity", "dissipated", "friction", "boundary_work", "total")
    series = {k: [] for k in keys}

    def sample():
        p = block1.contact_pairs(block2)
        force = (p["normal_force"] + p["shear_force"]).sum(axis=0)  # force of Block-2 on Block-1
        e = fdem.energy()
        series["t"].append(O.time)
        series["s"].append(float((block1.centroid() - x0) @ TANGENT))
        series["v"].append(float(block1.velocity() @ TANGENT))
        series["fn"].append(float(force @ NORMAL))
        series["fs"].append(float(-force @ TANGENT))
        series["pairs"].append(len(p["elements"]))
        series["sliding"].append(int(p["sliding"].sum()))
        series["overlap"].append(float(p["area"].sum()))
        series["settlement"].append(float(-(block1.centroid() - x0) @ NORMAL))
        for k in keys[9:]:
            series[k].append(e[k])

    steps = int(round(duration / DT))
    with harness.Stopwatch() as clock:
        fdem.run(1)  # the energy ledger (gravity potential included) starts after the first step
        sample()
        fdem.run(steps - 1, max(1, steps // samples), sample)
    wall = clock.wall
    out = {k: np.array(v) for k, v in series.items()}
    out.update(mu=mu, mass=block1.mass(), steps=steps, wall=wall, step_cost=wall / steps,
               triangles=len(block1.triangles) + len(block2.triangles),
               triangles_block1=len(block1.triangles), triangles_block2=len(block2.triangles),
               incline_length=height / math.sin(PSI), block1_critical_dt=critical,
               contained_pairs=fdem.contained_pairs())
    return out


def _ledger(run):
    return run["total"] + run["dissipated"] - run["boundary_work"]


def analyse(run):
    """Errors and checks of one friction case (see the module notes for their definitions)."""
    mu, t = run["mu"], run["t"]
    acc = acceleration(mu)
    s_a, v_a = incline.displacement(mu, t), incline.velocity(mu, t)
    fn_a, fs_a = analytical_forces(mu, run["mass"])
    w = t >= T_SETTLE
    ledger = _ledger(run)
    released = float(np.max(np.abs(run["gravity"] - run["gravity"][0])))
    drift = float(np.max(np.abs(ledger - ledger[0])))
    m = {
        "mu": mu, "acceleration_analytical": acc, "final_time": float(t[-1]),
        "displacement_final": float(run["s"][-1]), "displacement_analytical_final": float(s_a[-1]),
        "velocity_final": float(run["v"][-1]), "velocity_analytical_final": float(v_a[-1]),
        "normal_force_mean": float(run["fn"][w].mean()), "normal_force_analytical": fn_a,
        "shear_force_mean": float(run["fs"][w].mean()), "shear_force_analytical": fs_a,
        "normal_force_rel_error": float(abs(run["fn"][w].mean() - fn_a) / fn_a),
        "normal_force_fluctuation_std": float(run["fn"][w].std() / fn_a),
        "normal_force_fluctuation_max": float(np.max(np.abs(run["fn"][w] - fn_a)) / fn_a),
        "shear_force_abs_max": float(np.max(np.abs(run["fs"][w]))),
        "contact_pairs_mean": float(run["pairs"][w].mean()),
        # penalty penetration: total overlap area over the block's side; settlement: the centroid's
        # motion into the incline (penetration + the block's elastic compression)
        "penetration_mean": float(run["overlap"][w].mean() / SIDE),
        "settlement_final": float(run["settlement"][-1]),
        "sliding_pair_fraction": float(run["sliding"][w].sum() / max(1, run["pairs"][w].sum())),
        "energy_ledger_drift": drift, "gravity_energy_released": released,
        # relative to the gravity energy released; only meaningful for a sliding block (a sticking
        # one releases ~1e-10 J/m, at the round-off floor of the strain energy)
        "energy_ledger_error": drift / released if acc > 0 else None,
        "friction_work": float(run["friction"][-1]),
        "wall_time_s": run["wall"], "step_cost_s": run["step_cost"], "steps": run["steps"],
        "contained_pairs": run["contained_pairs"],
    }
    if fs_a > 0:
        m["shear_force_rel_error"] = float(abs(run["fs"][w].mean() - fs_a) / fs_a)
        m["shear_force_fluctuation_std"] = float(run["fs"][w].std() / fs_a)
        m["shear_force_fluctuation_max"] = float(np.max(np.abs(run["fs"][w] - fs_a)) / fs_a)
    if acc > 0:
        # a constant offset left by the first microseconds (contact forming, elastic waves, some
        # pairs briefly sticking) shows as v - v_a = const, a relative error decaying as 1/t
        m["velocity_offset"] = float(np.mean(run["v"][w] - v_a[w]))
        m["displacement_rel_error"] = float(abs(run["s"][-1] - s_a[-1]) / s_a[-1])
        m["velocity_rel_error"] = float(abs(run["v"][-1] - v_a[-1]) / v_a[-1])
        m["displacement_rel_error_max"] = float(np.max(np.abs(run["s"][w] - s_a[w]) / s_a[w]))
        m["velocity_rel_error_max"] = float(np.max(np.abs(run["v"][w] - v_a[w]) / v_a[w]))
        # friction work against its analytical value mu F_n s(T)
        m["friction_work_analytical"] = mu * fn_a * float(s_a[-1])
    else:
        m["creep"] = float(run["s"][-1])
        late = t >= 0.5 * t[-1]
        m["creep_rate"] = float(np.polyfit(t[late], run["s"][late], 1)[0])
        m["creep_velocity_max"] = float(np.max(np.abs(run["v"][w])))
    return m


def main():
    p = harness.parser(__doc__.splitlines()[0])
    args = harness.parse_args(p)
    duration = DURATION_QUICK if args.quick else incline.DURATION
    height = incline.HEIGHT_QUICK if args.quick else incline.HEIGHT
    cases = sorted(set(KINEMATIC_MU) | set(FORCE_MU))
    with harness.Stopwatch() as clock:
        runs = {mu: simulate(mu, duration, height=height) for mu in cases}
    total_wall = clock.wall
    res = {mu: analyse(r) for mu, r in runs.items()}
    r0 = runs[cases[0]]
    full_steps = int(round(incline.DURATION / DT))
    rows = [
        ("triangles (Block-1 + Block-2)", r0["triangles"], incline.PAPER_TRIANGLES,
         f"{r0['triangles_block1']} + {r0['triangles_block2']}; Block-2 fine band + coarse core"),
        ("incline length [mm]", r0["incline_length"] * 1e3, "", "paper: 'lateral length 60 mm'"),
        ("simulated time [s]", duration, incline.DURATION, f"{r0['steps']} steps of {DT:g} s"),
        ("critical dt, moving DOFs [s]", r0["block1_critical_dt"], DT, "Block-1's elements, viscosity included"),
    ]
    for mu in KINEMATIC_MU:
        m = res[mu]
        rows += [
            (f"mu={mu}: s(T) [mm]", m["displacement_final"] * 1e3, m["displacement_analytical_final"] * 1e3, "Eq. 33"),
            (f"mu={mu}: v(T) [m/s]", m["velocity_final"], m["velocity_analytical_final"], "Eq. 34"),
            (f"mu={mu}: s rel. error (T / max)", m["displacement_rel_error"], "",
             f"max over t >= {T_SETTLE:g} s: {m['displacement_rel_error_max']:.3g}"),
            (f"mu={mu}: v rel. error (T / max)", m["velocity_rel_error"], "",
             f"max over t >= {T_SETTLE:g} s: {m['velocity_rel_error_max']:.3g}; "
             f"mean v - v_a {m['velocity_offset']:.2g} m/s"),
        ]
    for mu in FORCE_MU:
        m = res[mu]
        rows += [
            (f"mu={mu}: mean F_n [N/m]", m["normal_force_mean"], m["normal_force_analytical"],
             f"Eq. 35; rel. err {m['normal_force_rel_error']:.2g}, std {m['normal_force_fluctuation_std']:.2g}, "
             f"max {m['normal_force_fluctuation_max']:.2g}"),
            (f"mu={mu}: mean F_s [N/m]", m["shear_force_mean"], m["shear_force_analytical"],
             f"Eq. 36; rel. err {m['shear_force_rel_error']:.2g}, std {m['shear_force_fluctuation_std']:.2g}, "
             f"max {m['shear_force_fluctuation_max']:.2g}"),
        ]
    for mu in FORCE_MU:
        rows.append((f"mu={mu}: penetration / settlement [m]", res[mu]["penetration_mean"], "",
                     f"overlap area / side; centroid settlement {res[mu]['settlement_final']:.2g} m"))
    m8 = res[0.8]
    rows.append(("mu=0.8: creep s(T) [m]", m8["creep"], 0.0,
                 f"rate over 2nd half {m8['creep_rate']:.2g} m/s, max |v| {m8['creep_velocity_max']:.2g} m/s, "
                 f"{100 * m8['sliding_pair_fraction']:.0f}% of pairs at the cap"))
    for mu in cases:
        m = res[mu]
        rel = m["energy_ledger_error"]
        rows.append((f"mu={mu}: energy ledger drift [J/m]", m["energy_ledger_drift"], 0.0,
                     f"/ gravity released: {rel:.2g}" if rel is not None
                     else f"gravity released only {m['gravity_energy_released']:.2g} J/m"))
    for mu in cases:
        if mu > 0 and "friction_work_analytical" in res[mu]:
            rows.append((f"mu={mu}: friction work [J/m]", res[mu]["friction_work"], res[mu]["friction_work_analytical"],
                         "mu m g cos(psi) s(T)"))
    cost = float(np.mean([r["step_cost"] for r in runs.values()]))
    rows += [
        ("wall time, all cases [s]", total_wall, "", ", ".join(f"mu={mu}: {runs[mu]['wall']:.0f} s" for mu in cases)),
        ("cost per step [s]", cost, "", f"full 0.18 s run at this mesh: {full_steps * cost / 60:.1f} min per case"),
    ]
    harness.report("Frictional sliding on an incline (paper 3.2)", rows)
    harness.write_metrics(args.out, {
        "quick": bool(args.quick), "duration": duration, "dt": DT, "settling_interval": T_SETTLE,
        "triangles": int(r0["triangles"]), "triangles_block1": int(r0["triangles_block1"]),
        "triangles_block2": int(r0["triangles_block2"]), "triangles_paper": incline.PAPER_TRIANGLES,
        "incline_length": r0["incline_length"], "block2_vertical_leg": height,
        "block1_critical_dt": r0["block1_critical_dt"],
        "wall_time_s": total_wall, "step_cost_s": cost, "full_run_estimate_s_per_case": full_steps * cost,
        "cases": {f"mu={mu}": res[mu] for mu in cases},
        "definitions": {
            "displacement_rel_error": "|s(T) - s_a(T)| / s_a(T), s the centroid displacement along the incline "
                                      "from the initial position, T the final time",
            "displacement_rel_error_max": f"max over samples with t >= {T_SETTLE} s of |s - s_a| / s_a",
            "velocity_rel_error": "|v(T) - v_a(T)| / v_a(T), v the mass-weighted mean velocity along the incline",
            "velocity_rel_error_max": f"max over samples with t >= {T_SETTLE} s of |v - v_a| / v_a",
            "normal_force_rel_error": f"|mean F_n - m g cos psi| / (m g cos psi), mean over t >= {T_SETTLE} s",
            "shear_force_rel_error": f"|mean F_s - F_s,a| / F_s,a (Eq. 36), mean over t >= {T_SETTLE} s",
            "*_fluctuation_std / _max": "standard deviation / largest deviation over that window, "
                                        "over the analytical value",
            "creep": "s(T) [m] at mu = 0.8 (analytically 0)",
            "energy_ledger_error": "max |L(t) - L(0)| / max |E_grav(t) - E_grav(0)|, "
                                   "L = total + dissipated - boundary_work (sliding cases only)",
            "velocity_offset": f"mean of v - v_a over t >= {T_SETTLE} s [m/s]",
            "penetration_mean": "total overlap area of the pairs / block side [m], mean over the window",
            "settlement_final": "centroid displacement into the incline at T [m]",
        },
        "deviations": [
            "Block-2 vertical leg 60 mm (incline 120 mm): 'lateral length 60 mm' read as the vertical leg"
            + ("; --quick: vertical leg 10 mm, incline 20 mm" if args.quick else ""),
            f"Block-2 fixed; meshed at {incline.SIZE} m in a {incline.BAND} m band under the incline, "
            f"{incline.CORE} m elsewhere",
            f"Block-1's up-slope lower corner starts {incline.START} m down the incline from Block-2's top vertex",
        ] + ([f"--quick: {DURATION_QUICK} s per case instead of {incline.DURATION} s"] if args.quick else []),
    })
    plot(runs, args.out)


def plot(runs, out):
    plt = harness.pyplot()
    # Fig. 4b: the mesh
    height = runs[min(runs)]["incline_length"] * math.sin(PSI)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    incline.incline_mesh(height).plot(ax, color="tab:blue", lw=0.5)
    incline.block_mesh(height).plot(ax, color="tab:red", lw=0.6)
    ax.set(xlabel="x [m]", ylabel="y [m]", title="Block-1 on the incline of Block-2 (Fig. 4b)")
    harness.save_figure(fig, out, "incline_sliding_mesh")
    # Fig. 5: displacement and velocity along the incline
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for mu in KINEMATIC_MU:
        r = runs[mu]
        t = r["t"]
        every = max(1, len(t) // 25)
        line, = ax[0].plot(t, incline.displacement(mu, t) * 1e3, label=f"Eq. 33, mu = {mu}")
        ax[0].plot(t, r["s"] * 1e3, "o", mfc="none", markevery=every, color=line.get_color(), label=f"FDEM, mu = {mu}")
        ax[1].plot(t, incline.velocity(mu, t), color=line.get_color(), label=f"Eq. 34, mu = {mu}")
        ax[1].plot(t, r["v"], "o", mfc="none", markevery=every, color=line.get_color(), label=f"FDEM, mu = {mu}")
    ax[0].set(xlabel="t [s]", ylabel="displacement s [mm]", title="(a) Displacement of Block-1 (Fig. 5a)")
    ax[1].set(xlabel="t [s]", ylabel="velocity v [m/s]", title="(b) Velocity of Block-1 (Fig. 5b)")
    for a in ax:
        a.legend(fontsize=8)
    harness.save_figure(fig, out, "incline_sliding_kinematics")
    # Fig. 6: contact forces (top) and their relative deviation from Eqs. 35-36 (bottom)
    fig, ax = plt.subplots(2, 2, figsize=(12, 8), sharex="col")
    for k, (mu, tag) in enumerate(zip(FORCE_MU, "ab")):
        r = runs[mu]
        t = r["t"]
        fn_a, fs_a = analytical_forces(mu, r["mass"])
        ax[0, k].plot(t, r["fn"], lw=1.5, label="FDEM normal")
        ax[0, k].plot(t, r["fs"], lw=1.5, label="FDEM tangential")
        ax[0, k].axhline(fn_a, color="k", ls=":", lw=1, label="Eq. 35")
        ax[0, k].axhline(fs_a, color="r", ls=":", lw=1, label="Eq. 36")
        ax[0, k].set(ylabel="contact force [N/m]", title=f"({tag}) mu = {mu} (Fig. 6{tag})", ylim=(0, 1.6 * fn_a))
        ax[0, k].legend(fontsize=8)
        w = t >= T_SETTLE
        ax[1, k].plot(t[w], (r["fn"][w] - fn_a) / fn_a, lw=0.6, label="(F_n - Eq. 35) / Eq. 35")
        ax[1, k].plot(t[w], (r["fs"][w] - fs_a) / fs_a, lw=0.6, label="(F_s - Eq. 36) / Eq. 36")
        ax[1, k].set(xlabel="t [s]", ylabel="relative deviation", title=f"after the settling interval ({T_SETTLE:g} s)")
        ax[1, k].legend(fontsize=8)
    harness.save_figure(fig, out, "incline_sliding_forces")
    # energy ledger of every case
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for mu, r in runs.items():
        ledger = _ledger(r)
        ax.plot(r["t"], (ledger - ledger[0]) * 1e12, lw=0.8, label=f"mu = {mu}")
    ax.set(xlabel="t [s]", ylabel="L(t) - L(0) [pJ/m]",
           title="Energy ledger L = total + dissipated - boundary work")
    ax.legend(fontsize=8)
    harness.save_figure(fig, out, "incline_sliding_energy")


if __name__ == "__main__":
    main()
