"""Paper section 3.4, direction of the normal contact force (Fig. 9): two overlapping equilateral
triangles of one element each, Block-1 (side 10 mm) fixed and Block-2 (side 5 mm) driven at a constant
0.1 m/s along x with its y held, so that the overlap stays constant while it slides.

gamma is the angle of the total normal contact force on Block-1 (the fixed, larger triangle) from the
x axis, anticlockwise; Block-2 pokes up into Block-1 from below, so the exact value is 90 degrees
(the force on Block-2 points at -90). The paper gives gamma = 90 for its method throughout, while
Munjiza's potential drifts when the contact passes between the sub-triangles ABO, BOC and AOC of
Block-1 (centroid O). The case (constants, the overlap not given in the paper, the analytical force)
is fdem.cases.normal_direction. The same run is made with the plugin's Munjiza contact for the
figure's second curve.

Run: scripts/yade-fdem --python scripts/paper/normal_direction.py [--quick] [--out DIR]
"""
import math

import numpy as np

import fdem
from fdem import harness
from fdem.cases import normal_direction as case


def simulate(model, velocity=case.V0, duration=case.DURATION, samples=600):
    """Slide Block-2 at ``velocity`` for ``duration`` with ``model``; returns the sampled force
    on Block-1, its direction and the contact points."""
    from yade import O
    scene = case.build(model, velocity=velocity, duration=duration)
    fdem.record_pairs()
    block1, block2 = scene["block1"], scene["block2"]
    energy_model = model.startswith("energy")
    steps = int(round(duration / O.dt))
    keys = ("t", "apex_x", "fx", "fy", "fn", "gamma", "px", "py", "pairs")
    series = {k: [] for k in keys}

    def sample():
        pairs = block1.contact_pairs(block2)
        n = len(pairs["elements"])
        p = pairs["point"].sum(axis=0) if energy_model else np.zeros(2)
        f = block1.contact_force(block2)   # no friction: the normal force
        apex = block2.positions()[2]
        series["t"].append(O.time)
        series["apex_x"].append(apex[0])
        series["fx"].append(f[0])
        series["fy"].append(f[1])
        series["fn"].append(float(np.hypot(*f)))
        series["gamma"].append(math.degrees(math.atan2(f[1], f[0])) if n else math.nan)
        series["px"].append(p[0] / n if n else math.nan)
        series["py"].append(p[1] / n if n else math.nan)
        series["pairs"].append(n)

    fdem.run(1)
    sample()
    fdem.run(steps - 1, max(1, steps // samples), sample)
    out = {k: np.array(v) for k, v in series.items()}
    out.update(dt=scene.dt, steps=steps, time_steps=scene.info["time_steps"], x_start=scene.info["x_start"],
               apex_x_end=float(block2.positions()[2][0]),
               triangles=len(block1.triangles) + len(block2.triangles))
    return out


def main():
    p = harness.parser(__doc__.splitlines()[0])
    args = harness.parse_args(p)
    # quick: the same slide, ten times faster (frictionless, rigid: the path is all that counts)
    speed = dict(velocity=10 * case.V0, duration=case.DURATION / 10) if args.quick else {}
    run = simulate("energy/paper", **speed)
    munjiza = simulate("munjiza", **speed)
    depth = simulate("energy/depth", **speed)
    touching = run["pairs"] > 0
    if not touching.any():
        raise RuntimeError("the blocks never touched")
    gamma = run["gamma"][touching]
    dev = float(np.max(np.abs(gamma - case.GAMMA)))
    fn = run["fn"][touching]
    fn_ref = case.normal_force()
    fn_dev = float(np.max(np.abs(fn / fn_ref - 1)))
    gm = munjiza["gamma"][munjiza["pairs"] > 0]
    dev_m = float(np.max(np.abs(gm - case.GAMMA)))
    # energy/depth: exact while the overlap lies in BOC, tilted outside (fdem.cases.normal_direction)
    boc = np.array([case.overlap_in_boc(x) for x in depth["apex_x"]]) & (depth["pairs"] > 0)
    dev_d_boc = float(np.max(np.abs(depth["gamma"][boc] - case.GAMMA)))
    dev_d = float(np.nanmax(np.abs(depth["gamma"] - case.GAMMA)))
    fn_dev_d = float(np.max(np.abs(depth["fn"][boc] / case.depth_normal_force() - 1)))
    regions = [case.sub_triangle(x, case.DEPTH) for x in run["apex_x"]]
    visited = "-".join(dict.fromkeys(regions))
    ts = run["time_steps"]
    harness.report("Normal force direction (paper 3.4)", [
        ("triangles", run["triangles"], 2, ""),
        ("dt [s]", run["dt"], case.DT, "paper's dt"),
        ("critical step of the elements [s]", ts["critical_elements"], "", "every DOF prescribed: no limit"),
        ("Eq. 6 / Eq. 7 steps [s]", f"{ts['fem']:.3g}/{ts['dem']:.3g}", "", "fdem.time_steps(); all DOFs prescribed"),
        ("steps", run["steps"], int(round(case.DURATION / case.DT)), ""),
        ("apex x start -> end [mm]", f"{run['x_start'] * 1e3:.3f}->{run['apex_x_end'] * 1e3:.3f}", "", "along BC"),
        ("sub-triangles visited by the apex", visited, "-".join(case.REGIONS), "Munjiza's regions"),
        ("samples in contact", f"{int(touching.sum())}/{len(touching)}", "", "all of them: overlap from t = 0"),
        ("gamma mean [deg]", float(np.mean(gamma)), case.GAMMA, "normal force on Block-1"),
        ("max |gamma - 90| [deg]", dev, 0.0, "paper: 90 throughout"),
        ("F_n mean [N/m]", float(np.mean(fn)), fn_ref, "P_n S |GH| / S_d"),
        ("max |F_n / F_ref - 1|", fn_dev, 0.0, "constant overlap"),
        ("contact point y [mm]", float(np.nanmax(np.abs(run["py"][touching]))) * 1e3, 0.0, "max |P_y|: on BC"),
        ("Munjiza max |gamma - 90| [deg]", dev_m, "", "contact='munjiza', same run"),
        ("depth: max |gamma - 90| in BOC [deg]", dev_d_boc, 0.0, f"energy/depth, {int(boc.sum())} samples"),
        ("depth: max |F_n / F_ref - 1| in BOC", fn_dev_d, 0.0, "(sqrt 3/4) P d^2"),
        ("depth: max |gamma - 90| [deg]", dev_d, "", "outside BOC Block-1's depth follows AB, AC"),
    ])
    harness.write_metrics(args.out, {
        "gamma_max_deviation_deg": dev, "gamma_mean_deg": float(np.mean(gamma)),
        "normal_force_mean": float(np.mean(fn)), "normal_force_analytical": fn_ref,
        "normal_force_max_rel_deviation": fn_dev, "munjiza_gamma_max_deviation_deg": dev_m,
        "depth_gamma_max_deviation_boc_deg": dev_d_boc, "depth_normal_force_max_rel_deviation_boc": fn_dev_d,
        "depth_gamma_max_deviation_deg": dev_d,
        "dt": float(run["dt"]), "dt_paper": case.DT, "critical_dt_elements": float(ts["critical_elements"]),
        "time_steps": dict(ts), "depth": case.DEPTH, "sub_triangles": visited,
        "quick": bool(args.quick),
    })
    plot(run, munjiza, depth, args.out)


def plot(run, munjiza, depth, out):
    plt = harness.pyplot()
    from matplotlib.patches import Polygon
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    a = ax[0]
    b1 = case.block1_nodes() * 1e3
    a.add_patch(Polygon(b1, closed=True, fc="#cfe0f3", ec="k", label="Block-1 (fixed)"))
    o = b1.mean(axis=0)
    for v, name in zip(b1, "BCA"):
        a.plot([o[0], v[0]], [o[1], v[1]], "k:", lw=0.8)
        a.annotate(name, v, textcoords="offset points", xytext=(-10 if name == "B" else 4, -12 if name != "A" else 4))
    a.annotate("O", o, textcoords="offset points", xytext=(4, 2))
    for x, ls, lab in ((run["x_start"], "-", "Block-2 at t = 0"), (run["apex_x_end"], "--", "Block-2 at the end")):
        a.add_patch(Polygon(case.block2_nodes(x) * 1e3, closed=True, fill=False, ec="r", ls=ls, label=lab))
    a.annotate("", xy=(run["apex_x_end"] * 1e3, case.DEPTH * 1e3 + 0.4),
               xytext=(run["x_start"] * 1e3, case.DEPTH * 1e3 + 0.4), arrowprops=dict(arrowstyle="->", color="r"))
    a.set(xlabel="x [mm]", ylabel="y [mm]", title="Model geometry (Fig. 9a)", aspect="equal")
    a.autoscale_view()
    a.legend(loc="upper right", fontsize=8)
    t = run["t"] * 1e3
    ax[1].plot(t, run["gamma"], label="this code (energy-conserving)")
    ax[1].plot(munjiza["t"] * 1e3, munjiza["gamma"], "--", label="Munjiza")
    ax[1].plot(depth["t"] * 1e3, depth["gamma"], ":", label="depth potential (90 while the overlap is in BOC)")
    ax[1].axhline(case.GAMMA, color="k", lw=0.5)
    ax[1].set(xlabel="t [ms]", ylabel="gamma [deg]", title="Normal force direction on Block-1 (Fig. 9b)")
    ax[1].legend()
    harness.save_figure(fig, out, "normal_direction")


if __name__ == "__main__":
    main()
