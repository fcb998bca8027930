"""Paper section 3.5, tangential contact force under a pure normal approach (Fig. 10): Block-1, a 10 mm
square of two triangles, driven down at a constant 0.01 m/s with x held, into the fixed Block-2, a
20 mm wide x 5 mm high rectangle of two triangles.

There is no relative tangential motion, so the tangential force must stay zero: the paper's method
gives 0 throughout, Munjiza's grows with time (its friction tangent is the contactor edge, and the
diagonal of Block-1's upper triangle enters Block-2 at 45 degrees); both are run here. The case
(constants, the gap and cut not given in the paper, the rigid and deformable drives, their time
steps and the rigid normal force) is fdem.cases.tangential.

Run: scripts/yade-fdem --python scripts/paper/tangential_force.py [--quick] [--out DIR]
"""
import numpy as np

import fdem
from fdem import harness
from fdem.cases import tangential as case


def simulate(model="energy/paper", duration=case.DURATION, velocity=case.V0, deformable=False, samples=800):
    """Drive Block-1 into Block-2 with ``model``; returns the sampled normal and tangential
    forces on Block-1 and diagnostics."""
    from yade import O
    scene = case.build(model, deformable=deformable, velocity=velocity)
    fdem.record_pairs()
    block1, block2 = scene["block1"], scene["block2"]
    energy_model = model.startswith("energy")
    steps = int(round(duration / O.dt))
    keys = ("t", "y1", "fnx", "fny", "fsx", "fsy", "fs_pair_max", "pairs", "sliding", "area")
    series = {k: [] for k in keys}

    def sample():
        p = block1.contact_pairs(block2)
        fn, fs = p["normal_force"].sum(axis=0), p["shear_force"].sum(axis=0)
        fs_pair = float(np.linalg.norm(p["shear_force"], axis=1).max(initial=0.0))
        sliding = int(p["sliding"].sum()) if energy_model else 0
        area = float(p["area"].sum()) if energy_model else 0.0
        n = len(p["elements"])
        series["t"].append(O.time)
        series["y1"].append(float(block1.positions()[:, 1].min()))
        series["fnx"].append(fn[0])
        series["fny"].append(fn[1])
        series["fsx"].append(fs[0])
        series["fsy"].append(fs[1])
        series["fs_pair_max"].append(fs_pair)
        series["pairs"].append(n)
        series["sliding"].append(sliding)
        series["area"].append(area)

    fdem.run(1)
    sample()
    fdem.run(steps - 1, max(1, steps // samples), sample)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(dt=scene.dt, steps=steps, velocity=velocity, time_steps=scene.info["time_steps"],
               critical_block1=scene.info["critical_block1"],
               triangles=len(block1.triangles) + len(block2.triangles),
               contained=fdem.contained_pairs())
    return out


def summarise(run):
    fs = np.hypot(run["fsx"], run["fsy"])
    touch = run["pairs"] > 0
    first = float(run["t"][np.argmax(touch)]) if touch.any() else float("nan")
    return dict(shear_max=float(fs.max()), shear_pair_max=float(run["fs_pair_max"].max()),
                fn_final=float(run["fny"][-1]), fnx_max=float(np.max(np.abs(run["fnx"]))),
                first_touch=first, depth_final=float(case.H2 - run["y1"][-1]), sliding=int(run["sliding"].max()),
                pairs_max=int(run["pairs"].max()), area_final=float(run["area"][-1]))


def main():
    p = harness.parser(__doc__.splitlines()[0])
    args = harness.parse_args(p)
    # quick: the same approach ten times faster (the rigid drive is pure kinematics)
    kw = dict(velocity=10 * case.V0, duration=case.DURATION / 10) if args.quick else {}
    rigid = simulate(**kw)
    soft = simulate(deformable=True, **kw)
    munjiza = simulate("munjiza", **kw)
    depth = simulate("energy/depth", **kw)
    r, s, m, d = summarise(rigid), summarise(soft), summarise(munjiza), summarise(depth)
    # the force of the last step was computed before the integrator's last move (v dt)
    fn_ref = float(case.rigid_normal_force(r["depth_final"] - rigid["velocity"] * rigid["dt"]))
    fn_ref_depth = float(case.depth_rigid_normal_force(d["depth_final"] - depth["velocity"] * depth["dt"]))
    ts = rigid["time_steps"]
    harness.report("Tangential force under pure normal approach (paper 3.5)", [
        ("triangles", rigid["triangles"], 4, ""),
        ("dt [s]", rigid["dt"], case.DT, "paper's dt" if rigid["dt"] == case.DT else "limited by the critical step"),
        ("critical step, whole scene [s]", ts["critical_elements"], "", "prescribed DOFs set no limit"),
        ("critical step, Block-1 free [s]", rigid["critical_block1"], "", "eta = 2.5e5 included"),
        ("Eq. 6 / Eq. 7 steps [s]", f"{ts['fem']:.3g}/{ts['dem']:.3g}", "", "fdem.time_steps()"),
        ("steps", rigid["steps"], int(round(case.DURATION / case.DT)), ""),
        ("first touch [ms]", r["first_touch"] * 1e3, case.GAP / rigid["velocity"] * 1e3, "gap / v (first sample)"),
        ("pairs in contact (max)", r["pairs_max"], 2, "base and 45-degree corner"),
        ("final depth [mm]", r["depth_final"] * 1e3, "", "rigid drive"),
        ("final normal force [N/m]", r["fn_final"], fn_ref, f"P_n/S_d sum S |GH|, rel. error {r['fn_final'] / fn_ref - 1:+.1e}"),
        ("max |F_x| of normal force [N/m]", r["fnx_max"], 0.0, ""),
        ("max |total tangential force| [N/m]", r["shear_max"], 0.0, "paper: 0 (Munjiza grows)"),
        ("max per-pair |F_s| [N/m]", r["shear_pair_max"], 0.0, ""),
        ("deformable: final normal force [N/m]", s["fn_final"], "", "top nodes driven"),
        ("deformable: final depth [mm]", s["depth_final"] * 1e3, "", "lowest node of Block-1"),
        ("deformable: max |F_x| of normal force", s["fnx_max"], 0.0, ""),
        ("deformable: max |total tangential| [N/m]", s["shear_max"], 0.0, ""),
        ("deformable: max per-pair |F_s| [N/m]", s["shear_pair_max"], 0.0, ""),
        ("pairs sliding (max)", max(r["sliding"], s["sliding"]), 0, "Coulomb cap never reached"),
        ("Munjiza: max |total tangential| [N/m]", m["shear_max"], "", "rigid drive, contact='munjiza': grows"),
        ("Munjiza: final normal force [N/m]", m["fn_final"], "", ""),
        ("depth: max |total tangential| [N/m]", d["shear_max"], 0.0, "rigid drive, energy/depth"),
        ("depth: final normal force [N/m]", d["fn_final"], fn_ref_depth,
         f"P d (L - d/2), rel. error {d['fn_final'] / fn_ref_depth - 1:+.1e}"),
        ("depth: max |F_x| of normal force [N/m]", d["fnx_max"], 0.0, ""),
        ("contained pair-steps", rigid["contained"] + soft["contained"] + depth["contained"], 0, ""),
    ])
    harness.write_metrics(args.out, {
        "shear_force_max": r["shear_max"], "shear_force_pair_max": r["shear_pair_max"],
        "normal_force_final": r["fn_final"], "normal_force_final_rigid_analytical": fn_ref,
        "depth_final": r["depth_final"], "first_touch": r["first_touch"],
        "deformable_shear_force_max": s["shear_max"], "deformable_normal_force_final": s["fn_final"],
        "deformable_depth_final": s["depth_final"],
        "munjiza_shear_force_max": m["shear_max"], "munjiza_normal_force_final": m["fn_final"],
        "depth_shear_force_max": d["shear_max"], "depth_normal_force_final": d["fn_final"],
        "depth_normal_force_final_analytical": fn_ref_depth, "depth_normal_force_x_max": d["fnx_max"],
        "dt": float(rigid["dt"]), "dt_paper": case.DT, "critical_dt_elements": float(ts["critical_elements"]),
        "critical_dt_block1": float(rigid["critical_block1"]),
        "time_steps": dict(ts), "gap": case.GAP, "quick": bool(args.quick),
    })
    plot(rigid, soft, munjiza, depth, args.out)


def plot(rigid, soft, munjiza, depth_run, out):
    plt = harness.pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    a = ax[0]
    y1 = case.H2 + case.GAP
    for mesh, color in ((case.block1_mesh(), "tab:red"), (case.block2_mesh(), "tab:blue")):
        fdem.mesh.Mesh(mesh.nodes * 1e3, mesh.triangles).plot(a, color=color)
    a.annotate("", xy=(7, y1 * 1e3 + 4.5), xytext=(7, y1 * 1e3 + 7.5), arrowprops=dict(arrowstyle="->", color="r"))
    a.text(7.3, y1 * 1e3 + 5.8, "v", color="r")
    a.text(case.X1 * 1e3 + 0.5, y1 * 1e3 + 8.5, "Block-1", color="tab:red")
    a.text(1, 4, "Block-2 (fixed)", color="tab:blue")
    a.set(xlabel="x [mm]", ylabel="y [mm]", title="Geometry (Fig. 10a)")
    for run, style, lab in ((rigid, "-", "energy-conserving, rigid drive"), (soft, "--", "energy-conserving, deformable"),
                            (munjiza, ":", "Munjiza, rigid drive"), (depth_run, "-.", "depth potential, rigid drive")):
        t = run["t"] * 1e3
        ax[1].plot(t, np.hypot(run["fsx"], run["fsy"]), style, label=lab)
        ax[2].plot(t, run["fny"] / 1e6, style, label=lab)
    depth = case.H2 - rigid["y1"] - rigid["velocity"] * rigid["dt"]
    ax[2].plot(rigid["t"] * 1e3, case.rigid_normal_force(depth) / 1e6, "k:", label="rigid, analytical")
    ax[1].set(xlabel="t [ms]", ylabel="|tangential force| [N/m]", title="Tangential contact force (Fig. 10b)")
    ax[1].set_yscale("symlog", linthresh=1e-6)
    ax[1].legend()
    ax[2].set(xlabel="t [ms]", ylabel="normal force on Block-1 [MN/m]", title="Normal contact force")
    ax[2].legend()
    harness.save_figure(fig, out, "tangential_force")


if __name__ == "__main__":
    main()
