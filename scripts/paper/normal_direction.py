"""Paper section 3.4, direction of the normal contact force (Fig. 9): two overlapping equilateral
triangles of one element each, Block-1 (side 10 mm) fixed and Block-2 (side 5 mm) driven at a constant
0.1 m/s along x with its y held, so that the overlap stays constant while it slides
(E = 30 GPa, nu = 0.25, rho = 2700 kg/m^3, P_n = P_s = 300 GPa, eta = 7.8e4 kg/(m s), no friction,
no gravity, dt = 2.6e-7 s, 5.72e-2 s simulated, i.e. a 5.72 mm slide).

gamma is the angle of the total normal contact force on Block-1 (the fixed, larger triangle) from the
x axis, anticlockwise; Block-2 pokes up into Block-1 from below, so the exact value is 90 degrees
(the force on Block-2 points at -90). The paper gives gamma = 90 for its method throughout, while
Munjiza's potential drifts when the contact passes between the sub-triangles ABO, BOC and AOC of
Block-1 (centroid O). The paper does not give the overlap; we put Block-2 apex up with its apex
DEPTH = 2 mm above Block-1's base BC and slide it symmetrically about the middle of BC (apex
x from 2.14 to 7.86 mm), so that the apex crosses from ABO into BOC and from BOC into AOC at a quarter
and three quarters of the run, as in Fig. 9b; the overlap is then a constant equilateral triangle of
height DEPTH on BC. The same run is made with the plugin's Munjiza contact (contact='munjiza') for
the figure's second curve.

Both blocks have all their nodes prescribed (Block-1 fixed, Block-2 at (0.1, 0) m/s), so the run is
pure kinematics, and the elements set no limit on the step (FDemElasticity drops prescribed DOFs).

Run: scripts/yade-fdem --python scripts/paper/normal_direction.py [--quick] [--out DIR]
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0] if __name__ == "__main__" else __file__)))
import _common  # noqa: E402

SQ3 = math.sqrt(3.0)
L1, L2 = 0.01, 0.005             # sides of Block-1 (target, fixed) and Block-2 (driven) [m]
DEPTH = 0.002                    # height of Block-2's apex above Block-1's base [m] (not in the paper)
V0, DURATION, DT = 0.1, 5.72e-2, 2.6e-7
E, NU, RHO, PEN, ETA = 30e9, 0.25, 2700.0, 300e9, 7.8e4
X_START = L1 / 2 - V0 * DURATION / 2     # apex x at t = 0: the slide is centred on BC


def block1_nodes():
    """Block-1: B (0, 0), C (L1, 0), A (L1/2, L1 sqrt(3)/2), counter-clockwise."""
    return np.array([(0.0, 0.0), (L1, 0.0), (L1 / 2, L1 * SQ3 / 2)])


def block2_nodes(apex_x):
    """Block-2 apex up, apex at (apex_x, DEPTH)."""
    h = L2 * SQ3 / 2
    y0 = DEPTH - h
    return np.array([(apex_x - L2 / 2, y0), (apex_x + L2 / 2, y0), (apex_x, DEPTH)])


def sub_triangle(x, y):
    """Sub-triangle of Block-1 (ABO, BOC or AOC) holding the point (x, y)."""
    if y > x / SQ3 and x < L1 / 2:
        return "ABO"
    if y > (L1 - x) / SQ3 and x >= L1 / 2:
        return "AOC"
    return "BOC"


# --- simulation ---------------------------------------------------------------------------------
def simulate(contact="energy", duration=DURATION, velocity=V0, dt=DT, samples=600):
    import fdem
    from yade import O
    O.reset()
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PEN, shear_penalty=PEN, friction=0.0)
    tri = [(0, 1, 2)]
    x_start = L1 / 2 - velocity * duration / 2
    block1 = fdem.add_body(fdem.mesh.Mesh(block1_nodes(), tri), mat, fixed=True)
    block2 = fdem.add_body(fdem.mesh.Mesh(block2_nodes(x_start), tri), mat)
    block2.set_velocity((velocity, 0.0))          # x driven, y held: every DOF prescribed
    steps_info = fdem.time_steps()
    dt = min(dt, steps_info["critical_elements"])
    O.engines = fdem.engines(contact=contact, dt=dt)
    steps = int(round(duration / O.dt))
    keys = ("t", "apex_x", "fx", "fy", "fn", "gamma", "px", "py", "pairs")
    series = {k: [] for k in keys}

    def sample():
        f, p, n = np.zeros(2), np.zeros(2), 0
        for I, sign in block1.contacts_with(block2):
            f += sign * np.array([I.phys.normalForce[0], I.phys.normalForce[1]])
            if contact == "energy":
                p += np.array([I.geom.contactPoint[0], I.geom.contactPoint[1]])
            n += 1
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
    out.update(dt=O.dt, steps=steps, time_steps=steps_info, x_start=x_start,
               apex_x_end=float(block2.positions()[2][0]),
               triangles=len(block1.triangle_ids) + len(block2.triangle_ids))
    return out


def analytical_fn():
    """F_n = P_n S |GH| / S_d for the constant overlap: an equilateral triangle of height DEPTH."""
    S = DEPTH ** 2 / SQ3
    gh = 2 * DEPTH / SQ3
    Sd = SQ3 / 4 * (L1 ** 2 + L2 ** 2) / 2
    return PEN * S * gh / Sd


def main():
    args = _common.parse_args(__doc__.splitlines()[0])
    # quick: the same slide, ten times faster (frictionless, rigid: the path is all that counts)
    speed = dict(velocity=10 * V0, duration=DURATION / 10) if args.quick else {}
    run = simulate("energy", **speed)
    munjiza = simulate("munjiza", **speed)
    touching = run["pairs"] > 0
    if not touching.any():
        raise RuntimeError("the blocks never touched")
    gamma = run["gamma"][touching]
    dev = float(np.max(np.abs(gamma - 90.0)))
    fn = run["fn"][touching]
    fn_ref = analytical_fn()
    fn_dev = float(np.max(np.abs(fn / fn_ref - 1)))
    gm = munjiza["gamma"][munjiza["pairs"] > 0]
    dev_m = float(np.max(np.abs(gm - 90.0)))
    regions = [sub_triangle(x, DEPTH) for x in run["apex_x"]]
    visited = "-".join(dict.fromkeys(regions))
    ts = run["time_steps"]
    _common.report("Normal force direction (paper 3.4)", [
        ("triangles", run["triangles"], 2, ""),
        ("dt [s]", run["dt"], DT, "paper's dt"),
        ("critical step of the elements [s]", ts["critical_elements"], "", "every DOF prescribed: no limit"),
        ("Eq. 6 / Eq. 7 steps [s]", f"{ts['fem']:.3g}/{ts['dem']:.3g}", "", "fdem.time_steps(); all DOFs prescribed"),
        ("steps", run["steps"], int(round(DURATION / DT)), ""),
        ("apex x start -> end [mm]", f"{run['x_start'] * 1e3:.3f}->{run['apex_x_end'] * 1e3:.3f}", "", "along BC"),
        ("sub-triangles visited by the apex", visited, "ABO-BOC-AOC", "Munjiza's regions"),
        ("samples in contact", f"{int(touching.sum())}/{len(touching)}", "", "all of them: overlap from t = 0"),
        ("gamma mean [deg]", float(np.mean(gamma)), 90.0, "normal force on Block-1"),
        ("max |gamma - 90| [deg]", dev, 0.0, "paper: 90 throughout"),
        ("F_n mean [N/m]", float(np.mean(fn)), fn_ref, "P_n S |GH| / S_d"),
        ("max |F_n / F_ref - 1|", fn_dev, 0.0, "constant overlap"),
        ("contact point y [mm]", float(np.nanmax(np.abs(run["py"][touching]))) * 1e3, 0.0, "max |P_y|: on BC"),
        ("Munjiza max |gamma - 90| [deg]", dev_m, "", "contact='munjiza', same run"),
    ])
    _common.write_metrics(args.out, {
        "gamma_max_deviation_deg": dev, "gamma_mean_deg": float(np.mean(gamma)),
        "normal_force_mean": float(np.mean(fn)), "normal_force_analytical": fn_ref,
        "normal_force_max_rel_deviation": fn_dev, "munjiza_gamma_max_deviation_deg": dev_m,
        "dt": float(run["dt"]), "dt_paper": DT, "critical_dt_elements": float(ts["critical_elements"]),
        "time_steps": {k: float(v) for k, v in ts.items()}, "depth": DEPTH, "sub_triangles": visited,
        "quick": bool(args.quick),
    })
    plot(run, munjiza, args.out)


def plot(run, munjiza, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    a = ax[0]
    b1 = block1_nodes() * 1e3
    a.add_patch(Polygon(b1, closed=True, fc="#cfe0f3", ec="k", label="Block-1 (fixed)"))
    o = b1.mean(axis=0)
    for v, name in zip(b1, "BCA"):
        a.plot([o[0], v[0]], [o[1], v[1]], "k:", lw=0.8)
        a.annotate(name, v, textcoords="offset points", xytext=(-10 if name == "B" else 4, -12 if name != "A" else 4))
    a.annotate("O", o, textcoords="offset points", xytext=(4, 2))
    for x, ls, lab in ((run["x_start"], "-", "Block-2 at t = 0"), (run["apex_x_end"], "--", "Block-2 at the end")):
        a.add_patch(Polygon(block2_nodes(x) * 1e3, closed=True, fill=False, ec="r", ls=ls, label=lab))
    a.annotate("", xy=(run["apex_x_end"] * 1e3, DEPTH * 1e3 + 0.4), xytext=(run["x_start"] * 1e3, DEPTH * 1e3 + 0.4),
               arrowprops=dict(arrowstyle="->", color="r"))
    a.set(xlabel="x [mm]", ylabel="y [mm]", title="Model geometry (Fig. 9a)", aspect="equal")
    a.autoscale_view()
    a.legend(loc="upper right", fontsize=8)
    t = run["t"] * 1e3
    ax[1].plot(t, run["gamma"], label="this code (energy-conserving)")
    ax[1].plot(munjiza["t"] * 1e3, munjiza["gamma"], "--", label="Munjiza")
    ax[1].axhline(90, color="k", lw=0.5)
    ax[1].set(xlabel="t [ms]", ylabel="gamma [deg]", title="Normal force direction on Block-1 (Fig. 9b)")
    ax[1].legend()
    _common.save_figure(fig, out, "normal_direction")


if __name__ == "__main__":
    main()
