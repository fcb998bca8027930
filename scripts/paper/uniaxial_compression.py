# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.6, uniaxial compression (Figs. 11-12, Table 2): stress-strain curves of a
fracturable 50 x 100 mm specimen between two rigid plates closing at 0.05 m/s each (the case
fdem.cases.uniaxial), for the energy-conserving and Munjiza contacts; the peak strength against the
Mohr-Coulomb bound 2 c cos(phi) / (1 - sin(phi)) = 62.4 MPa (a bound, not a target); the crack
pattern at the peak and after; r_effi = wall time to the peak with Munjiza / with the
energy-conserving contact for L/h = 10, 20, 30, 50, 70 (paper: ~1.8 at L/h = 70), and the same
ratio of the stepping thread's CPU time (which the other processes of a shared machine do not
inflate), with each engine's share of the step (O.timingEnabled); the energy ledger E + D - W_boundary.

The curve starts with a flat ~2.5 MPa up to 0.04 % strain (--quick): the plates' impact, not the
rock. Plates that start at v against the specimen at rest send a compression wave of stress
~rho c v into it (c = sqrt((lambda + 2 mu)/rho) = 2500 m/s: 3.0 MPa at 0.5 m/s; measured 2.5-2.8 MPa),
and each plate feels its own wave alone until the other plate's arrives, H/c = 40 us later, at
the nominal strain 2 v / c = 0.04 %; the stress then climbs in steps of that period. It scales
with v (measured 0.25-0.28 MPa up to 0.004 % at the paper's 0.05 m/s). So the run stops past the
peak (the stress below POST_PEAK_DROP of it) only for a peak above POST_PEAK_FLOOR x rho c v
(fdem.cases.uniaxial.impact_stress): a dip of the wave's steps is not the rock's peak.

--quick: L/h = 10 only, plates at QUICK_SPEED = 0.5 m/s each (the upper end of the quasi-static
range for FDEM UC tests, Liu & Deng 2019) and 4 x the paper's dt (6e-8 s, under the
recommended step of fdem.time_steps() at that mesh, 7.7e-8 s). The full mode runs every L/h at the
paper's 0.05 m/s and dt; its wall time is estimated (printed) before it starts. ``--ratios 10,20``
runs only those L/h (in either mode). --resume continues from the checkpoint in OUT/checkpoint
(fdem.checkpoint) to the same results.

``--models energy/paper`` (or ``munjiza``) runs one contact only: two processes, one per core, make
a sweep in half the wall time, and --collect merges their directories.

``--collect DIR,...`` runs nothing: it merges the metrics.json of earlier runs (a full sweep done in
parts, e.g. --ratios 10, then 20,30, then 50,70; a later directory wins for the same contact and L/h)
into Fig. 11c over every L/h they hold (r_effi from CPU time to the peak beside the paper's value,
with each engine's share of the step), the peak strength against L/h (its convergence) and Fig. 12
at the largest L/h both contacts' curves are recorded for, with the fluctuation of each: the
figures a run of several L/h writes of its own.

Run: scripts/yade-fdem --python scripts/paper/uniaxial_compression.py [--quick] [--out DIR] [--ratios L/h,...]
         [--models MODEL,...] [--resume]
     scripts/yade-fdem --python scripts/paper/uniaxial_compression.py --collect DIR,DIR,... [--out DIR]
"""
import json
import os
import time

import numpy as np

import fdem
from fdem import checkpoint, harness
from fdem.cases import uniaxial

QUICK_SPEED = 0.5
QUICK_DT_FACTOR = 4.0         # quick: 6e-8 s, below fdem.time_steps()['recommended'] (7.7e-8 s at L/h = 10)
MODELS = (("energy/paper", "energy-conserving"), ("munjiza", "Munjiza"))
SAMPLES_PER_MM = 400          # stress samples per mm of plate closure
POST_PEAK_DROP = 0.7          # stop once the stress falls below this fraction of the peak ...
POST_PEAK_FLOOR = 5           # ... of a peak above this many times the plates' impact wave (rho c v): below,
                              # the stress is the wave's, stepping up and down with its transits
MAX_STRAIN = 0.02             # ... or at this nominal strain
FLUCTUATION_NOTE = "Fig. 12: 2 x the drops / peak"


def simulate(model, L_over_h, plate_speed, dt_factor, run, max_strain=MAX_STRAIN):
    """One UC run to past the peak, resumable (:mod:`fdem.checkpoint`); returns its series, peak,
    timings and crack snapshots."""
    from yade import O
    from fdem.harness import bench
    key = f"{model} L/h={L_over_h}"
    if run.finished(key) is not None:
        return run.finished(key)
    scene = uniaxial.build(model, dt=dt_factor, L_over_h=L_over_h, plate_speed=plate_speed)
    sample = scene["sample"]
    closure_per_step = 2 * plate_speed * O.dt
    every = max(1, int(round(1e-3 / SAMPLES_PER_MM / closure_per_step)))
    floor = POST_PEAK_FLOOR * uniaxial.impact_stress(plate_speed)
    O.timingEnabled = True
    st = run.start(key)
    if st is None:
        bench.reset_engine_times()
        fdem.run(1)
        e0 = fdem.energy()
        st = {"ledger0": e0["total"] + e0["dissipated"] - e0["boundary_work"], "peak": {"stress": -np.inf},
              "s": {k: [] for k in ("t", "strain", "stress", "broken", "ledger", "wall")}, "wall": 0.0, "cpu": 0.0}
    s, ledger0 = st["s"], st["ledger0"]
    while True:
        spent = fdem.run(every)
        st["wall"] += spent.wall
        st["cpu"] += spent.cpu
        wall, cpu, peak = st["wall"], st["cpu"], st["peak"]
        sigma = uniaxial.axial_stress(scene)
        e = fdem.energy()
        s["t"].append(O.time)
        s["strain"].append(uniaxial.strain(O.time, plate_speed))
        s["stress"].append(sigma)
        s["broken"].append(int(fdem.fracture.joints_engine().brokenJoints))
        s["ledger"].append(e["total"] + e["dissipated"] - e["boundary_work"] - ledger0)
        s["wall"].append(wall)
        if sigma > peak["stress"]:
            peak = st["peak"] = {"stress": sigma, "strain": s["strain"][-1], "iter": O.iter, "wall": wall, "cpu": cpu,
                                 "time": O.time, "engines": bench.engine_times(), "broken": s["broken"][-1]}
        past_peak = peak["stress"] > floor and sigma < POST_PEAK_DROP * peak["stress"]
        if past_peak or s["strain"][-1] > max_strain:
            break
        run.boundary(st)
    cracks = sample.cracks()
    nodes = sample.positions()
    tri = np.arange(len(nodes)).reshape(-1, 3)
    engines = peak["engines"]
    loop = sum(x["time_s"] for x in engines)
    shares = {x["name"]: x["time_s"] / loop for x in engines} if loop > 0 else {}
    out = {k: np.array(v) for k, v in s.items()}
    out.update(model=model, L_over_h=L_over_h, triangles=scene.info["triangles"], joints=scene.info["joints"],
               dt=scene.dt, capped=scene.capped, peak=peak, shares=shares, steps_to_peak=peak["iter"],
               step_s=peak["wall"] / max(1, peak["iter"]), cracks=cracks, nodes=nodes, tri=tri,
               time_steps=scene.info["time_steps"], ledger_scale=float(np.max(np.abs(
                   np.array([fdem.energy()["boundary_work"]])))))
    run.finish(key, out)
    return out


def crack_lines(run, up_to_iter=None):
    """Broken joints as segments (A's edge, current positions), those broken by ``up_to_iter``."""
    return [c["nodes"][:2] for c in run["cracks"] if up_to_iter is None or c["iteration"] <= up_to_iter]


#: CPU cost per triangle-step of the pre-run estimate: measured 0.95 us at L/h = 10, the paper's
#: conditions, energy-conserving contact (doc/results/uniaxial_compression).
STEP_S_PER_TRIANGLE = 1e-6


def estimate_full_wall(step_s_per_triangle, L_over_h_list, peak_strain=0.0057, plate_speed=uniaxial.PLATE_SPEED,
                       dt=uniaxial.DT):
    """Estimated wall time [s] from a cost per triangle-step: every L/h of ``L_over_h_list`` for
    both models to ~1.3x the peak strain (default: the paper's speed and dt, the full mode)."""
    total = 0.0
    for n in L_over_h_list:
        tri = 2.3 * (uniaxial.WIDTH * uniaxial.HEIGHT) / uniaxial.element_size(n) ** 2
        steps = 1.3 * peak_strain * uniaxial.HEIGHT / (2 * plate_speed * dt)
        total += 2 * tri * steps * step_s_per_triangle
    return total


def main():
    p = harness.parser(__doc__.splitlines()[0])
    p.add_argument("--ratios", metavar="L/h,...", help="run only these L/h (default: quick 10; full 10,20,30,50,70)")
    p.add_argument("--models", metavar="MODEL,...", help="run only these contacts, of "
                   + ", ".join(m for m, _ in MODELS) + " (default both; --collect merges runs made apart)")
    p.add_argument("--collect", metavar="DIR,...", help="run nothing: merge these runs' metrics.json into Fig. 11c and "
                                                        "the peak against L/h")
    checkpoint.add_option(p)
    args = harness.parse_args(p)
    if args.collect:
        return collect([d for d in args.collect.split(",") if d], args.out)
    speed = QUICK_SPEED if args.quick else uniaxial.PLATE_SPEED
    series = harness.parse_integers("--ratios", args.ratios, (10,) if args.quick else uniaxial.L_OVER_H_SERIES, 1, "L/h",
                                    "10,20")
    dt_factor = QUICK_DT_FACTOR if args.quick else 1.0
    models = parse_models(args.models)
    print(f"L/h {', '.join(map(str, series))} at {speed:g} m/s: estimated "
          f"{estimate_full_wall(STEP_S_PER_TRIANGLE, series, plate_speed=speed, dt=dt_factor * uniaxial.DT) / 3600:.2f} h "
          f"at {STEP_S_PER_TRIANGLE * 1e6:g} us per triangle-step", flush=True)
    ucs = uniaxial.mohr_coulomb_ucs()
    runs = {}
    t_start = time.perf_counter()
    run = checkpoint.from_args(args)
    for n in series:
        for model, _name in models:
            r = simulate(model, n, speed, dt_factor, run)
            runs[(model, n)] = r
            print(f"L/h = {n} {model}: {r['triangles']} triangles, peak {r['peak']['stress'] / 1e6:.2f} MPa at strain "
                  f"{r['peak']['strain'] * 100:.3f} %, {r['steps_to_peak']} steps to peak, {r['peak']['wall']:.1f} s wall, "
                  f"{r['peak']['cpu']:.1f} s CPU "
                  f"({r['step_s'] * 1e3:.3f} ms/step), {len(r['cracks'])} broken joints at the end", flush=True)
    run.close()
    first = runs[(models[0][0], series[0])]
    per_tri = first["peak"]["cpu"] / max(1, first["steps_to_peak"]) / first["triangles"]  # CPU: load-independent
    full_estimate = estimate_full_wall(per_tri, uniaxial.L_OVER_H_SERIES, first["peak"]["strain"])
    r_effi = ratios(runs, lambda r: r["peak"]["wall"])
    r_effi_cpu = ratios(runs, lambda r: r["peak"]["cpu"])
    rows = [("Mohr-Coulomb bound [MPa]", ucs / 1e6, 62.4, "2 c cos(phi)/(1 - sin(phi)), a bound, not a target")]
    for n in series:
        for model, name in models:
            r = runs[(model, n)]
            rows += [(f"L/h={n} {name}: peak [MPa]", r["peak"]["stress"] / 1e6, "", "Fig. 12"),
                     (f"L/h={n} {name}: peak strain [%]", r["peak"]["strain"] * 100, 0.57, "notes' estimate"),
                     (f"L/h={n} {name}: ledger drift / W_b", float(np.max(np.abs(r["ledger"]))) / r["ledger_scale"], 0.0,
                      "max |E + D - W - E0| / W_b"),
                     (f"L/h={n} {name}: fluctuation to peak", fluctuation(r["stress"]), "", FLUCTUATION_NOTE)]
        if n in r_effi:
            rows.append((f"L/h={n}: r_effi", r_effi[n], uniaxial.PAPER_R_EFFI_70 if n == 70 else "",
                         "wall to peak, Munjiza / energy-conserving"))
            rows.append((f"L/h={n}: r_effi (CPU)", r_effi_cpu[n], "", "stepping thread's CPU time to peak, same ratio"))
    rows += [("dt [s]", first["dt"], uniaxial.DT, "capped" if first["capped"] else (f"{QUICK_DT_FACTOR:g} x the paper's" if args.quick else "paper's")),
             ("critical_combined [s]", first["time_steps"].get("critical_combined", float("nan")), "", "fdem.time_steps"),
             ("plate speed [m/s]", speed, uniaxial.PLATE_SPEED, "quick: faster" if args.quick else ""),
             ("full mode estimate [h]", full_estimate / 3600, "", "from this run's CPU cost per triangle-step (an unloaded core)")]
    harness.report("Uniaxial compression (paper 3.6)", rows)
    for (model, n), r in runs.items():
        print(f"engine shares to peak, L/h = {n} {model}: " + ", ".join(f"{k} {v:.1%}" for k, v in r["shares"].items()))
    metrics = {"quick": bool(args.quick), "plate_speed": speed, "mohr_coulomb_ucs": ucs, "dt": first["dt"],
               "time_steps": first["time_steps"], "r_effi": {str(n): v for n, v in r_effi.items()},
               "r_effi_cpu": {str(n): v for n, v in r_effi_cpu.items()},
               "r_effi_paper_70": uniaxial.PAPER_R_EFFI_70, "full_mode_estimate_s": full_estimate,
               "wall_s": time.perf_counter() - t_start, "runs": []}
    for (model, n), r in runs.items():
        metrics["runs"].append({
            "model": model, "L_over_h": n, "triangles": r["triangles"], "joints": r["joints"],
            "simulated_time_s": float(r["t"][-1]),
            "peak_stress": r["peak"]["stress"], "peak_strain": r["peak"]["strain"], "steps_to_peak": r["steps_to_peak"],
            "wall_to_peak_s": r["peak"]["wall"], "cpu_to_peak_s": r["peak"]["cpu"], "step_s": r["step_s"], "broken_at_peak": r["peak"]["broken"],
            "broken_at_end": len(r["cracks"]), "final_stress": float(r["stress"][-1]),
            "ledger_drift": float(np.max(np.abs(r["ledger"]))), "boundary_work": r["ledger_scale"],
            "engine_shares": r["shares"], "strain": r["strain"].tolist(), "stress": r["stress"].tolist(),
            "modes": {m: sum(1 for c in r["cracks"] if c["mode"] == m) for m in ("I", "II", "mixed")}})
    harness.write_metrics(args.out, metrics)
    plot(runs, series, models, ucs, args.out)
    if len(series) > 1:
        sweep_figures({(r["model"], r["L_over_h"]): r for r in metrics["runs"]}, args.out)


#: the engines of a run's shares (O.timingEnabled labels) as Fig. 11c groups them
SHARE_GROUPS = (("joints", ("fdemMeshJoints",)), ("contact", ("fdemMeshContact", "fdemInteractions")),
                ("elements and integration", ("fdemMeshStep", "fdemNewton", "ForceResetter")), ("collider", ("collider",)))


def collect(dirs, out):
    """Merge the runs of ``dirs`` (their metrics.json) into Fig. 11c and the peak against L/h."""
    if not dirs:
        raise SystemExit("--collect: give one or more run directories, comma-separated")
    runs = {}
    for d in dirs:
        path = os.path.join(d, "metrics.json")
        if not os.path.isfile(path):
            raise SystemExit(f"--collect: {path} does not exist (a directory written by this script's --out)")
        with open(path) as f:
            m = json.load(f)
        if "runs" not in m:
            raise SystemExit(f"--collect: {path} has no 'runs': not this script's metrics")
        for r in m["runs"]:
            runs[(r["model"], r["L_over_h"])] = dict(r, source=d, quick=bool(m["quick"]), plate_speed=m["plate_speed"],
                                                     simulated_time_s=simulated_time(r, m["plate_speed"]))
    sizes = sorted({n for _, n in runs})
    r_effi, r_contact = cpu_ratios(runs), contact_ratios(runs)
    ucs = uniaxial.mohr_coulomb_ucs()
    rows = []
    for n in sizes:
        for model, name in MODELS:
            if (model, n) in runs:
                r = runs[(model, n)]
                rows += [(f"L/h={n} {name}: peak [MPa]", r["peak_stress"] / 1e6, "", f"{r['triangles']} triangles, {r['source']}"),
                         (f"L/h={n} {name}: CPU to peak [s]", r["cpu_to_peak_s"], "", f"{r['steps_to_peak']} steps")]
                if "stress" in r:
                    rows.append((f"L/h={n} {name}: fluctuation to peak", fluctuation(r["stress"]), "", FLUCTUATION_NOTE))
        if n in r_effi:
            rows.append((f"L/h={n}: r_effi (CPU)", r_effi[n], uniaxial.PAPER_R_EFFI_70 if n == 70 else "", "Munjiza / energy-conserving"))
            rows.append((f"L/h={n}: r_effi of the contact pass", r_contact[n], uniaxial.PAPER_R_EFFI_70 if n == 70 else "",
                         "its share x CPU time, same ratio"))
    harness.report("Uniaxial compression (paper 3.6), collected", rows)
    harness.write_metrics(out, {"collected_from": dirs, "quick": any(r["quick"] for r in runs.values()),
                                "mohr_coulomb_ucs": ucs, "r_effi_cpu": {str(n): v for n, v in r_effi.items()},
                                "r_effi_contact_cpu": {str(n): v for n, v in r_contact.items()},
                                "r_effi_paper_70": uniaxial.PAPER_R_EFFI_70,
                                "fluctuation": {f"{model} L/h={n}": fluctuation(r["stress"])
                                                for (model, n), r in runs.items() if "stress" in r},
                                "runs": list(runs.values())})
    sweep_figures(runs, out)


def ratios(runs, cost):
    """r_effi, {L/h: cost(Munjiza's run) / cost(the energy-conserving run)}, for each L/h that ``runs``
    ({(model, L/h): run}) holds both contacts of."""
    sizes = sorted({n for _, n in runs})
    return {n: cost(runs[("munjiza", n)]) / cost(runs[("energy/paper", n)])
            for n in sizes if all((model, n) in runs for model, _ in MODELS)}


def simulated_time(run, plate_speed):
    """A metrics.json run's simulated time [s]: recorded, or from its last strain (strain = 2 v t / H)
    where it recorded its curve but not the time (the runs before the time was recorded), else None."""
    if "simulated_time_s" in run:
        return run["simulated_time_s"]
    if "strain" in run:
        return run["strain"][-1] * uniaxial.HEIGHT / (2 * plate_speed)
    return None


def cpu_ratios(runs):
    """r_effi from CPU time to the peak of metrics.json runs."""
    return ratios(runs, lambda r: r["cpu_to_peak_s"])


def contact_ratios(runs):
    """The same ratio of the contact pass's CPU time alone (its share of the step x the CPU time to
    the peak): the cost of the contact algorithm, which the paper's claim is about, without the
    joints and elements both contacts share."""
    labels = dict(SHARE_GROUPS)["contact"]
    return ratios(runs, lambda r: r["cpu_to_peak_s"] * sum(r["engine_shares"].get(e, 0.0) for e in labels))


def fluctuation(stress):
    """The stress-strain curve's fluctuation up to its peak (Fig. 12): its total variation less its
    net rise, over the peak, i.e. 2 x the sum of its drops / peak (summed as drops: exactly 0 for a
    curve that only rises)."""
    rising = np.asarray(stress[:int(np.argmax(stress)) + 1], dtype=float)
    if len(rising) < 2 or rising[-1] <= 0:
        return 0.0
    return float(2 * np.sum(np.maximum(0.0, -np.diff(rising))) / rising[-1])


def parse_models(text):
    """The MODELS entries that --models names (None: both); SystemExit naming a bad one."""
    if text is None:
        return MODELS
    try:
        wanted = {fdem.models.check(m, tuple(dict(MODELS))) for m in text.split(",")}
    except ValueError as e:
        raise SystemExit(f"--models {text!r}: {e}") from None
    return tuple(m for m in MODELS if m[0] in wanted)


def sweep_figures(runs, out):
    """Fig. 11c over the L/h of ``runs`` ({(model, L/h): a metrics.json run}): r_effi from CPU time to
    the peak beside the paper's value, with each engine's share; the peak against L/h; and Fig. 12,
    both contacts' stress-strain curves at the largest L/h whose runs recorded them."""
    plt = harness.pyplot()
    sizes = sorted({n for _, n in runs})
    r_effi, r_contact = cpu_ratios(runs), contact_ratios(runs)
    ucs = uniaxial.mohr_coulomb_ucs()
    fig, (ax, bars) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax.plot(list(r_effi), list(r_effi.values()), "o-", label="this code, CPU time to the peak")
    ax.plot(list(r_contact), list(r_contact.values()), "s--", label="this code, the contact pass alone")
    ax.plot([70], [uniaxial.PAPER_R_EFFI_70], "k*", ms=12, label="paper, L/h = 70")
    ax.axhline(1, color="0.6", lw=0.8)
    ax.set(xlabel="L/h", ylabel="r_effi (Munjiza / energy-conserving)", title="Efficiency (Fig. 11c)")
    ax.legend(fontsize=8)
    keys = [(model, n) for n in sizes for model, _ in MODELS if (model, n) in runs]
    bottom = np.zeros(len(keys))
    for group, labels in SHARE_GROUPS:
        share = np.array([sum(runs[k]["engine_shares"].get(e, 0.0) for e in labels) for k in keys])
        bars.bar(range(len(keys)), share * 100, bottom=bottom, label=group)
        bottom += share * 100
    bars.set_xticks(range(len(keys)), [f"{n}\n{'E' if model == 'energy/paper' else 'M'}" for model, n in keys], fontsize=8)
    bars.set_ylim(0, 135)
    bars.set(xlabel="L/h (E: energy-conserving, M: Munjiza)", ylabel="share of the step [%]", title="Each engine's share")
    bars.legend(fontsize=8, ncol=2, loc="upper center")
    harness.save_figure(fig, out, "uniaxial_r_effi")
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    for model, name in MODELS:
        ns = [n for n in sizes if (model, n) in runs]
        ax.plot(ns, [runs[(model, n)]["peak_stress"] / 1e6 for n in ns], "o-", label=name)
    ax.axhline(ucs / 1e6, color="k", ls="--", label="Mohr-Coulomb bound")
    ax.set(xlabel="L/h", ylabel="peak stress [MPa]", title="Peak strength against the mesh")
    ax.set_ylim(0, 1.3 * ucs / 1e6)
    ax.legend(fontsize=8, loc="lower right")
    harness.save_figure(fig, out, "uniaxial_peaks")
    recorded = [n for n in sizes if all("stress" in runs.get((model, n), {}) for model, _ in MODELS)]
    if recorded:
        n = recorded[-1]
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for model, name in MODELS:
            r = runs[(model, n)]
            ax.plot(np.array(r["strain"]) * 100, np.array(r["stress"]) / 1e6,
                    label=f"{name} (fluctuation to peak {fluctuation(r['stress']):.3f})")
        ax.axhline(ucs / 1e6, color="k", ls="--", label="Mohr-Coulomb bound")
        ax.set(xlabel="axial strain [%]", ylabel="axial stress [MPa]", title=f"Stress-strain at L/h = {n} (Fig. 12)")
        ax.legend(fontsize=8)
        harness.save_figure(fig, out, f"uniaxial_stress_strain_L{n}")


def plot(runs, series, models, ucs, out):
    plt = harness.pyplot()
    from matplotlib.collections import LineCollection
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (model, n), r in runs.items():
        ax.plot(r["strain"] * 100, r["stress"] / 1e6, label=f"{dict(MODELS)[model]}, L/h = {n}")
    ax.axhline(ucs / 1e6, color="k", ls="--", label="Mohr-Coulomb bound")
    ax.set(xlabel="axial strain [%]", ylabel="axial stress [MPa]", title="Stress-strain (Fig. 12)")
    ax.legend(fontsize=8)
    harness.save_figure(fig, out, "uniaxial_stress_strain")
    n = series[-1]
    fig, axes = plt.subplots(1, 2 * len(models), figsize=(6 * len(models), 6), squeeze=False)
    axes = axes[0]
    for k, (model, name) in enumerate(models):
        r = runs[(model, n)]
        for j, (when, it) in enumerate((("at peak", r["peak"]["iter"]), ("end", None))):
            a = axes[2 * k + j]
            a.triplot(r["nodes"][:, 0] * 1e3, r["nodes"][:, 1] * 1e3, r["tri"], color="0.8", lw=0.3)
            lines = [seg * 1e3 for seg in crack_lines(r, it)]
            a.add_collection(LineCollection(lines, colors="r", linewidths=1.2))
            a.set(aspect="equal", title=f"{name} {when}\n({len(lines)} broken)", xlabel="x [mm]", ylabel="y [mm]")
    harness.save_figure(fig, out, "uniaxial_cracks")


if __name__ == "__main__":
    main()
