# SPDX-License-Identifier: GPL-2.0-or-later
"""Brazilian disc (not in the paper; the case fdem.cases.brazilian): a 50 mm disc of the paper's
Table 2 rock between two rigid plates closing at 0.05 m/s each; the splitting strength
sigma_t = 2 P / (pi D t) (t = 1) against the tensile strength f_t = 2 MPa, and the central
vertical crack (broken joints near the loaded diameter), for two mesh sizes (D/h = 20, 40).

--quick: D/h = 12 and 20, plates at QUICK_SPEED = 0.5 m/s each (the literature's bound for FDEM
lab tests, but not quasi-static here: it raises sigma_t by 1.35 x at D/h = 12 and 1.18 x at 20 over
0.0625 m/s, doc/notes/fracture.md section 10) and 2 x the paper's dt (3e-8 s), the
energy-conserving contact only. sigma_t is the splitting load (brazilian.splitting_peak), not the
largest load: between flat plates the split halves can carry more.
--seam: the loaded diameter meshed as a line of joints (brazilian.disc_mesh): without it the crack
zigzags across edges inclined to the load, and sigma_t depends on the mesh (1.35-2.10 f_t at D/h =
12-40); with it sigma_t = 1.07-1.08 f_t at every D/h (section 10). --jaws curved: the ISRM jaws.
--resume: continue from the checkpoint in OUT/checkpoint (fdem.checkpoint) to the same results.

--sizes, --speed, --models: other D/h, plate speeds and contacts than the mode's (the convergence runs
of doc/results/brazilian_disc).

Run: scripts/yade-fdem --python scripts/paper/brazilian_disc.py [--quick] [--out DIR] [--resume]
     [--seam] [--jaws curved] [--sizes D/h,...] [--speed V] [--models MODEL,...]
"""
import numpy as np

import fdem
from fdem import checkpoint, harness
from fdem.cases import brazilian, uniaxial

QUICK_SPEED = 0.5
QUICK_DT_FACTOR = 2.0       # quick: 3e-8 s (below fdem.time_steps()['recommended'] at D/h = 20)
QUICK_SIZES = (12, 20)
POST_PEAK_DROP = 0.5
MAX_CLOSURE = 5e-4          # [m], a stop if the load never drops
SAMPLES_PER_UM = 1          # load samples per micrometre of closure
CENTRAL_BAND = 0.2          # a crack is 'central' within +-0.2 D/2 of the loaded diameter


def simulate(model, D_over_h, plate_speed, dt_factor, run, seam=False, jaws="flat"):
    """One disc to past the splitting load, resumable (:mod:`fdem.checkpoint`)."""
    from yade import O
    key = f"{model} D/h={D_over_h}"
    if run.finished(key) is not None:
        return run.finished(key)
    scene = brazilian.build(model, dt=dt_factor, D_over_h=D_over_h, plate_speed=plate_speed, seam=seam,
                            jaws=jaws)
    recommended = scene.info["time_steps"]["recommended"]
    every = max(1, int(round(1e-6 / SAMPLES_PER_UM / (2 * plate_speed * O.dt))))
    st = run.start(key)
    if st is None:
        fdem.run(1)
        e0 = fdem.energy()
        st = {"ledger0": e0["total"] + e0["dissipated"] - e0["boundary_work"], "peak": {"load": -np.inf},
              "s": {k: [] for k in ("closure", "load", "broken", "ledger")}, "wall": 0.0}
    s, ledger0 = st["s"], st["ledger0"]
    while True:
        st["wall"] += fdem.run(every).wall
        peak = st["peak"]
        p = brazilian.load(scene)
        e = fdem.energy()
        s["closure"].append(2 * plate_speed * O.time)
        s["load"].append(p)
        s["broken"].append(int(fdem.fracture.joints_engine().brokenJoints))
        s["ledger"].append(e["total"] + e["dissipated"] - e["boundary_work"] - ledger0)
        if p > peak["load"] and not st.get("split"):  # the splitting load (brazilian.splitting_peak)
            peak = st["peak"] = {"load": p, "closure": s["closure"][-1], "iter": O.iter, "broken": s["broken"][-1]}
        st["split"] = st.get("split") or p < (1 - brazilian.SPLIT_DROP) * peak["load"]
        if (peak["load"] > 0 and p < POST_PEAK_DROP * peak["load"]) or s["closure"][-1] > MAX_CLOSURE:
            break
        run.boundary(st)
    cracks = scene["disc"].cracks()
    mids = np.array([c["nodes"][:2].mean(axis=0) for c in cracks]).reshape(-1, 2)
    central = int(np.sum(np.abs(mids[:, 0]) < CENTRAL_BAND * brazilian.DIAMETER / 2)) if len(mids) else 0
    nodes = scene["disc"].positions()
    out = {k: np.array(v) for k, v in s.items()}
    out.update(model=model, D_over_h=D_over_h, triangles=scene.info["triangles"], joints=scene.info["joints"],
               peak=peak, sigma_t=brazilian.splitting_strength(peak["load"]), cracks=cracks, central=central,
               nodes=nodes, wall=st["wall"], boundary_work=fdem.energy()["boundary_work"], dt=scene.dt,
               recommended_dt=recommended)
    run.finish(key, out)
    return out


def main():
    p = harness.parser(__doc__.splitlines()[0])
    p.add_argument("--seam", action="store_true", help="the loaded diameter a line of joints (brazilian.disc_mesh)")
    p.add_argument("--jaws", choices=brazilian.JAWS, default="flat", help="the loading plates (brazilian.jaw_mesh)")
    p.add_argument("--sizes", metavar="D/h,...", help="run these D/h (default: quick 12,20; full 20,40)")
    p.add_argument("--speed", type=float, help="plate speed [m/s], each plate (default: quick 0.5; full 0.05)")
    p.add_argument("--models", metavar="MODEL,...", help="contact models (default: quick energy/paper; full energy/paper,munjiza)")
    args = harness.parse_args(checkpoint.add_option(p))
    speed = QUICK_SPEED if args.quick else brazilian.PLATE_SPEED
    if args.speed is not None:
        if not (np.isfinite(args.speed) and args.speed > 0):
            raise SystemExit(f"--speed {args.speed}: the plate speed must be a positive number of m/s")
        speed = args.speed
    sizes = harness.parse_integers("--sizes", args.sizes, QUICK_SIZES if args.quick else brazilian.D_OVER_H_SERIES, 4,
                                   "D/h", "20,40")
    models = ("energy/paper",) if args.quick else ("energy/paper", "munjiza")
    if args.models:
        try:
            models = tuple(fdem.models.check(m, brazilian.MODELS) for m in args.models.split(","))
        except ValueError as e:
            raise SystemExit(f"--models {args.models!r}: {e}") from None
    run = checkpoint.from_args(args)
    runs = [simulate(m, n, speed, QUICK_DT_FACTOR if args.quick else 1.0, run, seam=args.seam, jaws=args.jaws)
            for n in sizes for m in models]
    run.close()
    rows = []
    for r in runs:
        rows += [(f"D/h={r['D_over_h']} {r['model']}: sigma_t [MPa]", r["sigma_t"] / 1e6, uniaxial.F_T / 1e6,
                  "2 P / (pi D) against f_t"),
                 (f"D/h={r['D_over_h']} {r['model']}: broken joints", len(r["cracks"]), "", f"{r['central']} central"),
                 (f"D/h={r['D_over_h']} {r['model']}: ledger drift / W_b",
                  float(np.max(np.abs(r["ledger"]))) / r["boundary_work"], 0.0, "")]
    harness.report("Brazilian disc", rows)
    harness.write_metrics(args.out, {
        "quick": bool(args.quick), "plate_speed": speed, "f_t": uniaxial.F_T, "dt": runs[0]["dt"], "seam": args.seam,
        "jaws": args.jaws,
        "recommended_dt": [r["recommended_dt"] for r in runs],
        "runs": [{"model": r["model"], "D_over_h": r["D_over_h"], "triangles": r["triangles"], "joints": r["joints"],
                  "peak_load": r["peak"]["load"], "sigma_t": r["sigma_t"], "sigma_t_over_f_t": r["sigma_t"] / uniaxial.F_T,
                  "peak_closure": r["peak"]["closure"], "broken_at_peak": r["peak"]["broken"],
                  "broken_at_end": len(r["cracks"]), "central_cracks": r["central"],
                  "ledger_drift": float(np.max(np.abs(r["ledger"]))), "boundary_work": r["boundary_work"],
                  "wall_s": r["wall"]} for r in runs]})
    plt = harness.pyplot()
    from matplotlib.collections import LineCollection
    fig, ax = plt.subplots(1, 1 + len(runs), figsize=(4 + 4 * len(runs), 4))
    for r in runs:
        ax[0].plot(r["closure"] * 1e6, r["load"] / 1e3, label=f"D/h = {r['D_over_h']} {r['model']}")
    ax[0].axhline(np.pi * brazilian.DIAMETER * uniaxial.F_T / 2 / 1e3, color="k", ls="--", label="P at sigma_t = f_t")
    ax[0].set(xlabel="plate closure [um]", ylabel="load P [kN/m]", title="Load")
    ax[0].legend(fontsize=7)
    for a, r in zip(ax[1:], runs):
        tri = np.arange(len(r["nodes"])).reshape(-1, 3)
        a.triplot(r["nodes"][:, 0] * 1e3, r["nodes"][:, 1] * 1e3, tri, color="0.8", lw=0.3)
        a.add_collection(LineCollection([c["nodes"][:2] * 1e3 for c in r["cracks"]], colors="r", linewidths=1.2))
        a.set(aspect="equal", title=f"D/h = {r['D_over_h']}: {len(r['cracks'])} broken", xlabel="x [mm]", ylabel="y [mm]")
    harness.save_figure(fig, args.out, "brazilian_disc")


if __name__ == "__main__":
    main()
