# SPDX-License-Identifier: GPL-2.0-or-later
"""Comparison baseline for paper sections 3.1 and 3.2: YADE's stock rigid polyhedra contact
(Ig2_Polyhedra_Polyhedra_PolyhedraGeom + Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys +
Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, see fdem.polyhedra) on the same 2D scenes, as rigid
prisms with blocked out-of-plane DOFs, at the FDEM runs' time steps: the cases fdem.cases.collision
and fdem.cases.incline built with the models 'polyhedra' and 'polyhedra/soft'.

3.1 block collision: two 10 mm squares, Block-1 at 0.5 m/s into Block-2 at rest, frictionless, no
gravity, 1 mm gap (as scripts/paper/block_collision.py), dt = 3e-8 s, 6e-3 s. Rigid elastic bodies
exchange their velocities: v1 = 0, v2 = 0.5 m/s, kinetic energy conserved; the paper reports a
momentum error of ~3.7e-10 kg m/s per m. The contact is a linear spring k = kn L (L = 10 mm), so it
lasts pi sqrt(m_r / k) with a peak force v0 sqrt(k m_r) (m_r = m / 2).

3.2 incline: the 10 mm square on the 30 deg incline of a fixed right triangle (vertical leg 60 mm as
in scripts/paper/incline_sliding.py, incline 120 mm), g = 9.8 m/s^2, from rest, its up-slope lower
corner 2.5 mm down from the top vertex, dt = 6e-8 s, 0.18 s. Analytical (Eqs. 33-36), a =
g (sin psi - mu cos psi): s = a t^2 / 2, v = a t for mu = 0, 0.2, 0.4; mu = 0.8 sticks (creep s(T)
should be 0); F_n = m g cos psi, F_s = mu F_n (sliding) or m g sin psi (sticking).

Mapping of the paper's parameters (fdem.polyhedra.material): kn = P_n / l, l = S_d / L the penalty
length of the FDEM meshes' contact edges (1 mm 'cross' squares: l = 0.25 mm; 2.5 mm Delaunay block
and incline band: l = 1.23 mm), so that a rigid face contact has the FDEM contact stiffness and
penetration; ks = n P_s with n = 4 couples along the 10 mm face (2.5 mm edges). Two variants:
- "paper": that mapping. The resting penetration m g cos psi / (kn L) ~ 1e-12 m is below the
  ~4e-11 m that CGAL's intersection can resolve (DISTANCE_LIMIT = 2e-11 m): the contact flickers.
- "soft": kn lowered so that the static penetration is 100 DISTANCE_LIMIT = 2e-9 m (kn/2000); ks
  kept. This deviation is what the stock law needs to hold the block steadily.
The collision (peak penetration ~1e-7 m) uses the paper mapping only.

Initial state of the incline block: at rest in the rigid contact's static equilibrium
(fdem.polyhedra.wedge()):
penetrated so that kn x overlap area = m g cos psi, and tilted so that the overlap centroid, where
the law applies its force, sits e = (F_s / F_n) L / 2 down-slope of the centre and balances the
friction torque (a triangular overlap with the up-slope corner lifted once e > L / 6, i.e. for
mu = 0.4 and the sticking mu = 0.8). Neither the law nor the rigid block has any damping, so a block
started flat rocks forever: measured at mu = 0.4 (soft), F_n between 0.66 and 1.64 m g cos psi and
an acceleration 2.9 % high over 1.5 ms. The kinematics are compared with the integrator's exact
answer for a constant acceleration from rest, v = a t and s = a t (t + dt) / 2 (YADE's first kick
is a full a dt), which differs from Eqs. 33-34 by dt / t.

Measured, besides the analytical comparisons: force statistics (sampled every step: fraction of
steps in contact, peak / analytical), the impulse-averaged contact force over the run
(m dv/T - m g, exact for a rigid body), the contact normal's deviation from the incline normal,
the block's rotation, and the wall time per step and per simulated second. Energies: the stock law
reports F_n^2 / (2 kn), not the contact potential; the collision shows both against the flat-contact
potential kn L d^2 / 2 (d from the block positions).

--quick: collision with a 0.1 mm gap over 1.2e-3 s; incline 1.2e-3 s per case (both variants).
--resume: continue from the checkpoint in OUT/checkpoint (fdem.checkpoint) to the same results.

Run: scripts/yade-fdem --python scripts/paper/baseline_polyhedra.py [--quick] [--out DIR] [--resume]
"""
import math

import numpy as np

import fdem
from fdem import checkpoint, harness
from fdem import polyhedra as ph
from fdem.cases import collision as c31
from fdem.cases import incline as c32
from fdem.cases.incline import NORMAL, TANGENT, acceleration, analytical_forces

SIDE = c31.SIDE
DURATION31_QUICK, GAP_QUICK = 1.2e-3, 1e-4
DURATION32_QUICK = 1.2e-3
CASES = (0.0, 0.2, 0.4, 0.8)
KINEMATIC_MU, FORCE_MU = (0.0, 0.2, 0.4), (0.2, 0.8)
MODELS = {"paper": "polyhedra", "soft": "polyhedra/soft"}
CHUNK = 500  # steps between the checkpoint's boundaries (its reset points come every SPAN steps)


def _uncapped(scene, what):
    if scene.capped:
        raise RuntimeError(f"{what}: the FDEM run's dt is above the stock contact's estimated critical step "
                           f"{scene.info['critical_dt']:.4g} s")
    return scene


# --- 3.1 ---------------------------------------------------------------------------------------
def _run_chunks(steps, sample, st, run):
    """Take the case's remaining steps (``st['done']`` of ``steps`` taken) with ``sample`` after
    each, in chunks that end at the checkpoint's boundaries (resumable, :mod:`fdem.checkpoint`)."""
    while st["done"] < steps:
        n = min(CHUNK, steps - st["done"])
        st["wall"] += fdem.run(n, 1, sample).wall
        st["done"] += n
        run.boundary(st)


def collision(duration, gap, run):
    from yade import O
    key = "collision"
    if run.finished(key) is not None:
        return run.finished(key)
    scene = _uncapped(c31.build("polyhedra", gap=gap), "3.1")
    a, b = scene["block1"], scene["block2"]
    kn = scene.info["kn"]
    steps = int(round(duration / O.dt))
    stride = max(1, steps // 2000)
    masses = np.array([a.mass(), b.mass()])
    st = run.start(key)
    if st is None:
        keys = ("t", "p1", "p2", "dp", "kinetic", "stock", "flat", "force")
        # after step n the positions are x_{n+1}, the velocities v_{n+1/2} and the law's forces those of
        # x_n: the ledger of x_n takes the previous call's positions and velocities
        st = {"p0": ph.momentum([a, b]), "e0": ph.kinetic_energy([a, b]), "series": {k: [] for k in keys},
              "stats": {"contact_steps": 0, "peak": 0.0, "first": None, "max_vy": 0.0, "max_w": 0.0},
              "prev": {"x": np.array([a.centroid()[0], b.centroid()[0]]), "v": np.array([a.velocity()[0], b.velocity()[0]]),
                       "t": 0.0}, "done": 0, "wall": 0.0}
    series, stats, prev, p0 = st["series"], st["stats"], st["prev"], st["p0"]

    def sample():
        f = b.contact_force(a)[0]
        if f != 0.0:
            stats["contact_steps"] += 1
            stats["peak"] = max(stats["peak"], abs(f))
            stats["first"] = stats["first"] if stats["first"] is not None else O.time
        stats["max_vy"] = max(stats["max_vy"], abs(a.velocity()[1]), abs(b.velocity()[1]))
        stats["max_w"] = max(stats["max_w"], abs(a.angular_velocity()), abs(b.angular_velocity()))
        v = np.array([a.velocity()[0], b.velocity()[0]])
        if f != 0.0 or O.iter % stride == 0:
            p = ph.momentum([a, b])
            d = max(0.0, SIDE - (prev["x"][1] - prev["x"][0]))
            series["t"].append(prev["t"])
            series["p1"].append(a.momentum()[0])
            series["p2"].append(b.momentum()[0])
            series["dp"].append(float(np.hypot(*(p - p0))))
            series["kinetic"].append(float(0.5 * masses @ (0.5 * (v + prev["v"])) ** 2))
            series["stock"].append(ph.energy()["contact"])
            series["flat"].append(c31.flat_potential(kn, d))
            series["force"].append(f)
        prev.update(x=np.array([a.centroid()[0], b.centroid()[0]]), v=v, t=O.time)

    _run_chunks(steps, sample, st, run)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(p0=float(np.hypot(*p0)), e0=st["e0"], v1=float(a.velocity()[0]), v2=float(b.velocity()[0]),
               e_final=ph.kinetic_energy([a, b]), kn=kn, steps=steps, wall=st["wall"], duration=duration, gap=gap,
               contact_time=stats["contact_steps"] * c31.DT, contact_time_analytical=c31.rigid_contact_time(kn, a.mass()),
               peak=stats["peak"], peak_analytical=c31.rigid_peak_force(kn, a.mass()), max_vy=stats["max_vy"],
               max_w=stats["max_w"], critical_dt=scene.info["critical_dt"], first_contact=stats["first"])
    run.finish(key, out)
    return out


def analyse_collision(run):
    e0 = run["e0"]
    return {
        "duration": run["duration"], "gap": run["gap"], "dt": c31.DT, "kn": run["kn"],
        "momentum_error_max": float(run["dp"].max()), "momentum_error_rel": float(run["dp"].max() / run["p0"]),
        "momentum_error_paper": c31.PAPER_MOMENTUM_ERROR,
        "final_velocities": [run["v1"], run["v2"]], "final_velocities_analytical": list(c31.rigid_final_velocities()),
        "kinetic_energy_ratio": run["e_final"] / e0,
        "energy_ledger_error_flat": float(np.max(np.abs(run["kinetic"] + run["flat"] - e0)) / e0),
        "energy_ledger_error_stock": float(np.max(np.abs(run["kinetic"] + run["stock"] - e0)) / e0),
        "contact_time": run["contact_time"], "contact_time_analytical": run["contact_time_analytical"],
        "peak_force": run["peak"], "peak_force_analytical": run["peak_analytical"],
        "spurious_vy_max": run["max_vy"], "spurious_angular_velocity_max": run["max_w"],
        "critical_dt_estimate": run["critical_dt"], "wall_time_s": run["wall"], "steps": run["steps"],
        "wall_per_simulated_s": run["wall"] / run["duration"],
    }


# --- 3.2 ---------------------------------------------------------------------------------------
def incline(mu, duration, variant, run):
    from yade import O
    key = f"{variant} mu={mu}"
    if run.finished(key) is not None:
        return run.finished(key)
    # at rest in the rigid contact's static equilibrium: penetrated and tilted (fdem.polyhedra.wedge)
    scene = _uncapped(c32.build(MODELS[variant], mu=mu, height=c32.HEIGHT), f"3.2 {variant} mu = {mu}")
    blk, base = scene["block"], scene["incline"]
    mass = c32.block_mass()
    kn, ks, d = (scene.info[k] for k in ("kn", "ks", "static_penetration"))
    steps = int(round(duration / O.dt))
    stride = max(1, steps // 3000)
    n = steps // stride + 2
    st = run.start(key)
    if st is None:
        st = {"x0": blk.centroid(), "series": {k: np.zeros(n) for k in ("t", "s", "v", "fn", "fs")},
              "acc": {"i": 0, "contact": 0, "peak": 0.0, "normal_dev": 0.0}, "done": 0, "wall": 0.0}
    series, acc, x0 = st["series"], st["acc"], st["x0"]

    def sample():
        c = ph.contact(blk, base)
        f = np.zeros(2) if c is None else c["force"]
        fn = float(f @ NORMAL)
        if fn != 0.0:
            acc["contact"] += 1
            acc["peak"] = max(acc["peak"], fn)
            dev = math.degrees(math.acos(min(1.0, abs(float(c["normal"] @ NORMAL)))))
            acc["normal_dev"] = max(acc["normal_dev"], dev)
        if O.iter % stride == 0 or O.iter == steps:
            i = acc["i"]
            series["t"][i] = O.time
            series["s"][i] = float((blk.centroid() - x0) @ TANGENT)
            series["v"][i] = float(blk.velocity() @ TANGENT)
            series["fn"][i] = fn
            series["fs"][i] = float(-f @ TANGENT)
            acc["i"] = i + 1

    _run_chunks(steps, sample, st, run)
    out = {k: v[:acc["i"]] for k, v in series.items()}
    # impulse balance of the rigid block over the run: the first kick is a full dt, so the velocity
    # at O.time = T carries the impulse of the T / dt steps
    v_end = blk.velocity()
    t_v = steps * c32.DT
    g = np.array([0.0, -c32.G])
    mean_force = mass * v_end / t_v - mass * g
    out.update(mu=mu, variant=variant, mass=mass, kn=kn, ks=ks, static_penetration=d, steps=steps, wall=st["wall"],
               duration=duration, contact_fraction=acc["contact"] / steps, peak_fn=acc["peak"],
               normal_deviation_deg=acc["normal_dev"], rotation=blk.rotation(),
               fn_impulse=float(mean_force @ NORMAL), fs_impulse=float(-mean_force @ TANGENT),
               critical_dt=scene.info["critical_dt"])
    run.finish(key, out)
    return out


def analyse_incline(run):
    mu, t = run["mu"], run["t"]
    a = acceleration(mu)
    fn_a, fs_a = analytical_forces(mu, run["mass"])
    # the integrator's exact answer for a constant acceleration from rest: YADE's leapfrog kicks the
    # first velocity by a full a dt, so v = a t and s = a t (t + dt) / 2 at O.time = t
    s_a, v_a = c32.leapfrog_displacement(mu, t, c32.DT), c32.velocity(mu, t)
    m = {
        "mu": mu, "variant": run["variant"], "kn": run["kn"], "ks": run["ks"],
        "static_penetration": run["static_penetration"], "acceleration_analytical": a, "final_time": float(t[-1]),
        "displacement_final": float(run["s"][-1]), "displacement_analytical_final": float(s_a[-1]),
        "velocity_final": float(run["v"][-1]), "velocity_analytical_final": float(v_a[-1]),
        "normal_force_analytical": fn_a, "shear_force_analytical": fs_a,
        "normal_force_impulse_mean": run["fn_impulse"], "shear_force_impulse_mean": run["fs_impulse"],
        "normal_force_impulse_rel_error": abs(run["fn_impulse"] - fn_a) / fn_a,
        "normal_force_sampled_min": float(run["fn"].min()), "normal_force_peak": run["peak_fn"],
        "shear_force_sampled_min": float(run["fs"].min()), "shear_force_sampled_max": float(run["fs"].max()),
        "normal_force_peak_ratio": run["peak_fn"] / fn_a,
        "contact_fraction": run["contact_fraction"], "normal_deviation_deg_max": run["normal_deviation_deg"],
        "rotation_final": run["rotation"], "critical_dt_estimate": run["critical_dt"],
        "wall_time_s": run["wall"], "steps": run["steps"], "step_cost_s": run["wall"] / run["steps"],
        "wall_per_simulated_s": run["wall"] / run["duration"],
    }
    if fs_a > 0:
        m["shear_force_impulse_rel_error"] = abs(run["fs_impulse"] - fs_a) / fs_a
    if a > 0:
        m["displacement_rel_error"] = abs(run["s"][-1] - s_a[-1]) / s_a[-1]
        m["velocity_rel_error"] = abs(run["v"][-1] - v_a[-1]) / v_a[-1]
        w = t >= 0.1 * t[-1]
        m["displacement_rel_error_max"] = float(np.max(np.abs(run["s"][w] - s_a[w]) / s_a[w]))
        m["velocity_rel_error_max"] = float(np.max(np.abs(run["v"][w] - v_a[w]) / v_a[w]))
    else:
        m["creep"] = float(run["s"][-1])
        late = t >= 0.5 * t[-1]
        m["creep_rate"] = float(np.polyfit(t[late], run["s"][late], 1)[0]) if late.sum() > 2 else float("nan")
    return m


def main():
    args = harness.parse_args(checkpoint.add_option(harness.parser(__doc__.splitlines()[0])))
    from yade import O
    if O.numThreads != 1:
        print(f"warning: {O.numThreads} OpenMP threads; the stock law's shared shear force races (run with 1)")
    l31, l32, l32_source = c31.penalty_length(), c32.penalty_length(), "fdem.cases.incline meshes"
    with harness.Stopwatch() as clock:
        run = checkpoint.from_args(args)
        if args.quick:
            c = collision(DURATION31_QUICK, GAP_QUICK, run)
        else:
            c = collision(c31.DURATION, c31.GAP, run)
        cm = analyse_collision(c)
        duration = DURATION32_QUICK if args.quick else c32.DURATION
        runs = {(v, mu): incline(mu, duration, v, run) for v in ("soft", "paper") for mu in CASES}
        run.close()
        res = {k: analyse_incline(r) for k, r in runs.items()}
    total_wall = clock.wall

    harness.report("Stock polyhedra: block collision (paper 3.1)", [
        ("penalty length l [mm]", l31 * 1e3, 0.25, f"kn = P_n / l = {cm['kn']:.3g} N/m^3; 1 mm 'cross' mesh"),
        ("max |p(t) - p0| [kg m/s per m]", cm["momentum_error_max"], c31.PAPER_MOMENTUM_ERROR, "paper (FDEM): ~3.7e-10"),
        ("relative momentum error", cm["momentum_error_rel"], c31.PAPER_MOMENTUM_ERROR / (c31.block_mass() * c31.V0), ""),
        ("final velocity block 1 [m/s]", cm["final_velocities"][0], c31.rigid_final_velocities()[0],
         "rigid elastic collision"),
        ("final velocity block 2 [m/s]", cm["final_velocities"][1], c31.rigid_final_velocities()[1], ""),
        ("kinetic energy after / before", cm["kinetic_energy_ratio"], 1.0, ""),
        ("ledger error, KE + kn L d^2/2", cm["energy_ledger_error_flat"], 0.0, "max over the run / E0, whole steps"),
        ("ledger error, KE + stock F^2/2kn", cm["energy_ledger_error_stock"], 0.0, "the law's 'elastPotential'"),
        ("contact time [s]", cm["contact_time"], cm["contact_time_analytical"], "pi sqrt(m_r / (kn L))"),
        ("peak force [N/m]", cm["peak_force"], cm["peak_force_analytical"], "v0 sqrt(kn L m_r)"),
        ("spurious |v_y| max [m/s]", cm["spurious_vy_max"], 0.0,
         f"|omega| max {cm['spurious_angular_velocity_max']:.2g} rad/s"),
        ("dt / critical dt estimate", c31.DT / cm["critical_dt_estimate"], "", f"dt = {c31.DT:g} s (the FDEM run's)"),
        ("wall time [s]", cm["wall_time_s"], "",
         f"{cm['steps']} steps; {cm['wall_per_simulated_s']:.3g} s per simulated s"),
    ])
    rows = [("penalty length l [mm]", l32 * 1e3, "", f"from {l32_source}"),
            ("simulated time per case [s]", duration, c32.DURATION,
             f"{runs[('soft', 0.0)]['steps']} steps of {c32.DT:g} s")]
    for v in ("soft", "paper"):
        r0 = res[(v, 0.0)]
        rows.append((f"[{v}] kn [N/m^3] / static penetration [m]", r0["kn"], r0["static_penetration"],
                     f"ks = {r0['ks']:.3g} N/m^2; dt / critical = {c32.DT / r0['critical_dt_estimate']:.2g}"))
        for mu in KINEMATIC_MU:
            m = res[(v, mu)]
            rows += [
                (f"[{v}] mu={mu}: s(T) [mm]", m["displacement_final"] * 1e3, m["displacement_analytical_final"] * 1e3,
                 f"Eq. 33; rel. err {m['displacement_rel_error']:.2g}, "
                 f"max over t >= T/10 {m['displacement_rel_error_max']:.2g}"),
                (f"[{v}] mu={mu}: v(T) [m/s]", m["velocity_final"], m["velocity_analytical_final"],
                 f"Eq. 34; rel. err {m['velocity_rel_error']:.2g}, "
                 f"max over t >= T/10 {m['velocity_rel_error_max']:.2g}"),
            ]
        for mu in FORCE_MU:
            m = res[(v, mu)]
            rows += [
                (f"[{v}] mu={mu}: mean F_n [N/m]", m["normal_force_impulse_mean"], m["normal_force_analytical"],
                 f"Eq. 35, impulse mean; peak/F_n {m['normal_force_peak_ratio']:.3g}, in contact "
                 f"{100 * m['contact_fraction']:.3g}% of steps"),
                (f"[{v}] mu={mu}: mean F_s [N/m]", m["shear_force_impulse_mean"], m["shear_force_analytical"],
                 f"Eq. 36, impulse mean; rel. err {m['shear_force_impulse_rel_error']:.2g}; sampled "
                 f"{m['shear_force_sampled_min']:.3g}..{m['shear_force_sampled_max']:.3g}"),
            ]
        m8 = res[(v, 0.8)]
        rows.append((f"[{v}] mu=0.8: creep s(T) [m]", m8["creep"], 0.0,
                     f"rate over 2nd half {m8['creep_rate']:.2g} m/s"))
        rows.append((f"[{v}] normal deviation max [deg]",
                     max(res[(v, mu)]["normal_deviation_deg_max"] for mu in CASES), 0.0,
                     "contact normal vs incline normal, all cases"))
        rows.append((f"[{v}] wall per simulated s [s]",
                     float(np.mean([res[(v, mu)]["wall_per_simulated_s"] for mu in CASES])),
                     "", ", ".join(f"mu={mu}: {res[(v, mu)]['wall_time_s']:.1f} s" for mu in CASES)
                     + f"; {1e6 * np.mean([res[(v, mu)]['step_cost_s'] for mu in CASES]):.0f} us/step"))
    rows.append(("wall time, whole script [s]", total_wall, "", ""))
    harness.report("Stock polyhedra: frictional sliding on an incline (paper 3.2)", rows)

    harness.write_metrics(args.out, {
        "quick": bool(args.quick), "threads": int(O.numThreads), "wall_time_s": total_wall,
        "collision": cm, "penalty_length_3_1": l31, "penalty_length_3_2": l32, "penalty_length_3_2_source": l32_source,
        "incline": {f"{v}/mu={mu}": res[(v, mu)] for v, mu in res},
        "incline_dt": c32.DT, "incline_duration": duration,
        "mapping": {
            "kn": "P_n / l, l = S_d / L of the FDEM contact edges (fdem.polyhedra.penalty_length); volumePower = 1",
            "ks": "n P_s, n = contact length / boundary edge (4 for the incline; frictionless collision)",
            "soft": f"kn = m g cos(psi) / (L {c32.SOFT_PENETRATION_FACTOR} DISTANCE_LIMIT): static penetration "
                    f"{c32.SOFT_PENETRATION_FACTOR} x 2e-11 m, ks unchanged",
        },
        "deviations": [
            "rigid prisms of thickness 10 mm (per-metre results): CGAL misses thin overlaps of prisms much "
            "thicker than wide",
            "blocks start at their static penetration (no drop), at rest",
            "incline Block-2 vertical leg 60 mm (as scripts/paper/incline_sliding.py, fdem.cases.incline.HEIGHT)",
        ] + ([f"--quick: collision gap {GAP_QUICK} m over {DURATION31_QUICK} s; incline {DURATION32_QUICK} s per case"]
             if args.quick else []),
    })
    plot(c, runs, args.out)


def plot(c, runs, out):
    plt = harness.pyplot()
    fig, ax = plt.subplots(2, 3, figsize=(17, 9))
    t = c["t"] * 1e3
    ax[0, 0].plot(t, c["p1"], ".", ms=2, label="Block-1")
    ax[0, 0].plot(t, c["p2"], ".", ms=2, label="Block-2")
    ax[0, 0].plot(t, c["p1"] + c["p2"], ".", ms=2, label="total")
    ax[0, 0].axhline(c["p0"], color="k", ls="--", label="analytical")
    ax[0, 0].set(xlabel="t [ms]", ylabel="momentum [kg m/s per m]", title="3.1 momentum (stock polyhedra)")
    ax[0, 0].legend(fontsize=8)
    w = c["force"] != 0
    if w.any():
        tc = (c["t"][w] - c["t"][w][0]) * 1e6
        ax[0, 1].plot(tc, c["kinetic"][w] * 1e6, "o-", ms=3, label="kinetic")
        ax[0, 1].plot(tc, (c["kinetic"][w] + c["flat"][w]) * 1e6, "s-", ms=3, label="kinetic + kn L d^2/2")
        ax[0, 1].plot(tc, (c["kinetic"][w] + c["stock"][w]) * 1e6, "^-", ms=3, label="kinetic + stock F^2/(2 kn)")
    ax[0, 1].set(xlabel="t from first contact [us]", ylabel="energy [uJ/m]", title="3.1 energy during the contact")
    harness.legend_outside(ax[0, 1], fontsize=7)
    for v, style in (("soft", "-"), ("paper", ":")):
        for mu in KINEMATIC_MU:
            r = runs[(v, mu)]
            line, = ax[0, 2].plot(r["t"] * 1e3, (r["s"] - c32.leapfrog_displacement(mu, r["t"], c32.DT)) * 1e9, style,
                                  label=f"{v}, mu={mu}")
            ax[1, 0].plot(r["t"] * 1e3, r["v"], style, color=line.get_color(), label=f"{v}, mu={mu}")
    for mu in KINEMATIC_MU:
        tt = runs[("soft", mu)]["t"]
        ax[1, 0].plot(tt * 1e3, acceleration(mu) * tt, "k--", lw=0.6)
    ax[0, 2].set(xlabel="t [ms]", ylabel="s - a t (t + dt) / 2 [nm]", title="3.2 displacement error (Eq. 33)")
    ax[0, 2].legend(fontsize=7)
    ax[1, 0].set(xlabel="t [ms]", ylabel="v [m/s]", title="3.2 velocity along the incline (dashed: Eq. 34)")
    ax[1, 0].legend(fontsize=7)
    for mu in FORCE_MU:
        r = runs[("soft", mu)]
        fn_a, fs_a = analytical_forces(mu, r["mass"])
        line, = ax[1, 1].plot(r["t"] * 1e3, r["fn"], lw=0.7, zorder=3, label=f"F_n, mu = {mu}")
        # a sticking block's shear force oscillates over a band: translucent and underneath, so that
        # the other curves show through it
        band = np.std(r["fs"]) > 0.1 * abs(np.mean(r["fs"]))
        ax[1, 1].plot(r["t"] * 1e3, r["fs"], lw=0.7, alpha=0.35 if band else 1.0, zorder=1 if band else 3,
                      label=f"F_s, mu = {mu}")
        ax[1, 1].axhline(fs_a, color="r", ls="--", lw=0.8, zorder=2)
    ax[1, 1].axhline(fn_a, color="k", ls="--", lw=0.8, zorder=2, label="Eqs. 35-36")
    ax[1, 1].set(xlabel="t [ms]", ylabel="contact force [N/m]", title="3.2 contact forces, soft kn")
    harness.legend_outside(ax[1, 1], fontsize=7)
    for mu in FORCE_MU:
        r = runs[("paper", mu)]
        ax[1, 2].semilogy(r["t"] * 1e3, np.maximum(r["fn"], 1e-3), lw=0.5, label=f"F_n, mu = {mu}")
    ax[1, 2].axhline(analytical_forces(0.2, runs[("paper", 0.2)]["mass"])[0], color="k", ls="--", label="Eq. 35")
    ax[1, 2].set(xlabel="t [ms]", ylabel="F_n [N/m] (1e-3: no contact)",
                 title=f"3.2 paper kn: flickering contact (every {max(1, runs[('paper', 0.2)]['steps'] // 3000)} "
                       f"steps)")
    harness.legend_outside(ax[1, 2], fontsize=7)
    harness.save_figure(fig, out, "baseline_polyhedra", dpi=110)


if __name__ == "__main__":
    main()
