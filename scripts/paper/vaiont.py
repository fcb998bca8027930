# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 4.2, the Vaiont landslide (the case fdem.cases.vaiont: the section of
py/fdem/cases/data/vaiont_profile.json, the slide mass meshed into one-triangle bodies of ~4.2 m
sliding on a fixed base under gravity, friction 0.15 rock-rock and 0.20 rock-base, 30 s).

Resultant velocity of the monitoring points MP-1..3 against time (Fig. 17), the slide coloured by
velocity at 9, 15, 21 and 30 s on one colour scale (Fig. 18), the deposit's outline against the
pre-slide profile (no numeric post-slide profile is known, so only the picture and the deposit's
height on the opposite flank are given), the run-out (travel of the slide mass's front and
centroid) and the peak speeds against the published values (mean slide speed up to ~20 m/s,
~30 s of sliding: the case module's PAPER_SPEED and PAPER_DURATION), and the energy ledger: total +
dissipated - boundary work stays E(0), its drift measured against the released potential energy,
with the friction work. The full run meshes the slide and the base with the case's quality bounds
(``vaiont.build(bounds=True)``, :data:`fdem.cases.vaiont.MESH_BOUNDS`: ~9,100 rocks, near the paper's
8,750, whose shortest edges no longer set the step): the paper's dt = 2e-4 s is still above that
mesh's contact bound and is capped to it (~1.44e-4 s; the case says so). --paraview DIR writes a
ParaView series. --quick: the case's coarse mesh (elements x4, no bounds), QUICK_DURATION s of
simulated time, the snapshot times scaled down to that span. The full run (30 s) takes about an hour
here: the script prints its estimate, from the first timed steps, before going on. --resume: continue from the checkpoint in OUT/checkpoint
(fdem.checkpoint) to the same results.

The rocks are the pieces of one group (fdem.add_group), the base one more body (fdem.cases.vaiont's
notes).

Run: scripts/yade-fdem --python scripts/paper/vaiont.py [--quick] [--out DIR] [--paraview DIR] [--resume]
    
"""
import math
import time

import numpy as np

import fdem
import fdem.plot
from fdem import checkpoint, harness
from fdem.cases import vaiont

QUICK_MESH, QUICK_DURATION = 4.0, 1.5
SAMPLES, PARAVIEW_FRAMES, PROBE_STEPS = 300, 100, 20
STOPPED = 0.05  # sliding has ended when the mean speed is back below this fraction of its peak


class Slide:
    """The rock triangles' nodes as arrays (the case's helpers): masses, positions,
    velocities, and the measures built on them."""

    def __init__(self, scene):
        self.scene = scene
        self.rocks = vaiont.rocks(scene)
        self.mass = vaiont.rock_masses(scene)
        self.tris = np.arange(len(self.mass)).reshape(-1, 3)

    def pos(self):
        return vaiont.rock_positions(self.scene)

    def vel(self):
        return vaiont.rock_velocities(self.scene)

    def centroid(self, pos):
        return self.mass @ pos / self.mass.sum()


def base_depth(points, h):
    """The deepest of ``points`` (rock nodes) inside the fixed base polygon: (depth [m], the
    point); (0, None) if none is inside."""
    from matplotlib.path import Path
    import shapely.geometry as sg
    base = vaiont.base_polygon(h)
    inside = Path(np.array(base)).contains_points(points)
    if not inside.any():
        return 0.0, None
    ring = sg.Polygon(base).exterior
    depth = [ring.distance(sg.Point(p)) for p in points[inside]]
    k = int(np.argmax(depth))
    return float(depth[k]), points[inside][k].tolist()


def in_base(points, tris, h):
    """How many triangles have their centroid inside the fixed base polygon (below its surface)."""
    from matplotlib.path import Path
    return int(Path(np.array(vaiont.base_polygon(h))).contains_points(points[tris].mean(axis=1)).sum())


def outlines(points, tris):
    """The outer rings of the union of the triangles (the deposit's outline)."""
    import shapely.geometry as sg
    from shapely.ops import unary_union
    u = unary_union([sg.Polygon(points[t]) for t in tris]).buffer(0.5).buffer(-0.5)  # closes the slits
    parts = getattr(u, "geoms", [u])
    return [np.array(p.exterior.coords) for p in parts]


def simulate(mesh, duration, snapshot_times, run, paraview=None, progress=None, bounds=False):
    """The slide, resumable (:mod:`fdem.checkpoint`); its snapshots are velocity pictures of the rocks;
    ``bounds``: the bounded mesh of ``vaiont.build``."""
    from yade import O
    if run.finished("slide") is not None:
        return run.finished("slide")
    scene = vaiont.build(mesh=mesh, bounds=bounds)
    slide = Slide(scene)
    monitors = list(scene.info["monitors"])
    keys = ("t", "kinetic", "gravity", "total", "dissipated", "friction", "boundary_work")
    writer = None
    if paraview:
        from fdem.output import ParaviewWriter
        writer = ParaviewWriter(paraview, name="vaiont")

    def sample():
        e = fdem.energy()
        series = st["series"]
        series["t"].append(O.time)
        for k in keys[1:]:
            series[k].append(e[k])
        x, v = slide.pos(), slide.vel()
        speed = np.linalg.norm(v, axis=1)
        series["mean_speed"].append(float(slide.mass @ speed / slide.mass.sum()))
        series["vmax"].append(float(speed.max()))
        series["front"].append(float(x[:, 0].max()))
        c = slide.centroid(x)
        series["cx"].append(float(c[0]))
        series["cy"].append(float(c[1]))
        series["depth"].append(base_depth(x, scene.info["h"])[0])
        for name in monitors:
            series[name].append(float(np.linalg.norm(vaiont.monitor(scene, name)[1])))

    steps = int(round(duration / O.dt)) - 1
    probe = min(PROBE_STEPS, steps)
    clock = [time.perf_counter()]
    st = run.start("slide")
    if st is None:
        fdem.run(1)  # touching triangles: the ledger starts after the first step
        x0 = slide.pos()
        st = {"e0": fdem.energy(), "x0": x0, "c0": slide.centroid(x0), "front0": float(x0[:, 0].max()),
              "series": {k: [] for k in keys + ("mean_speed", "vmax", "front", "cx", "cy", "depth") + tuple(monitors)},
              "snaps": [], "count": 0, "iter0": O.iter}
        sample()
        if writer:
            writer()
        r = fdem.run(probe)
        st["wall"] = r.wall
        st["estimate"] = r.wall / max(probe, 1) * steps
        print(f"{scene.info['triangles']} triangles, dt = {scene.dt:.4g} s{' (capped)' if scene.capped else ''}, "
              f"{steps + 1} steps for {duration:g} s: {1e3 * r.wall / max(probe, 1):.3g} ms/step over the first {probe} "
              f"steps, estimated {st['estimate'] / 3600:.3g} h ({st['estimate']:.0f} s) of stepping", flush=True)
        sample()
        clock[0] = time.perf_counter()
    start = st["iter0"] + probe  # the chunks count from the end of the probe
    snap_steps = [int(round(t / O.dt)) - start for t in snapshot_times]
    stride = max(1, steps // SAMPLES)
    pv_every = max(1, SAMPLES // PARAVIEW_FRAMES)
    rest = steps - probe
    marks = sorted({min(s, rest) for s in snap_steps if s > 0} | set(range(stride, rest, stride)) | {rest})
    wanted = set(min(s, rest) for s in snap_steps)

    def callback():
        at = O.iter - start
        st["count"] += 1
        sample()
        if writer and (st["count"] % pv_every == 0 or at == rest):
            writer()
        if at in wanted:
            st["snaps"].append((O.time, fdem.plot.velocity_picture(bodies=slide.rocks)))
        now = time.perf_counter()
        st["wall"] += now - clock[0]
        clock[0] = now
        run.boundary(st)

    at = O.iter - start
    ends = [m for m in marks if m > at]  # those before the checkpoint are done
    fdem.run(chunks=[b - a for a, b in zip([at] + ends[:-1], ends)], callback=callback, progress=progress)
    out = {k: np.array(v) for k, v in st["series"].items()}
    e0 = st["e0"]
    drift = out["total"] + out["dissipated"] - out["boundary_work"] - (e0["total"] + e0["dissipated"] - e0["boundary_work"])
    x = slide.pos()
    out.update(e0=e0, drift=drift, released=float(np.max(e0["gravity"] - out["gravity"])), snapshots=st["snaps"],
               dt=scene.dt, capped=scene.capped, steps=steps + 1, wall=st["wall"], step_cost=st["wall"] / (steps + 1),
               info=scene.info, x0=st["x0"], x=x, tris=slide.tris, c0=st["c0"], front0=st["front0"],
               monitors=monitors, base_depth=base_depth(x, scene.info["h"]),
               base_depth0=base_depth(st["x0"], scene.info["h"]),
               in_base=in_base(x, slide.tris, scene.info["h"]), estimate=st["estimate"],
               base_contact=vaiont.deepest_base_contact(scene))
    run.finish("slide", out)
    return out


def main():
    p = harness.parser(__doc__.splitlines()[0])
    p.add_argument("--paraview", metavar="DIR", help="write a ParaView series (vaiont.pvd) under DIR")
    checkpoint.add_option(p)
    args = harness.parse_args(p)
    if args.quick:
        mesh, duration = QUICK_MESH, QUICK_DURATION
    else:
        mesh, duration = 1.0, vaiont.DURATION
    times = tuple(t * duration / vaiont.DURATION for t in vaiont.SNAPSHOTS)
    if args.resume and args.paraview:
        raise SystemExit("error: --resume with --paraview: a resumed ParaView series would have a gap; run it afresh")
    run = checkpoint.from_args(args)
    r = simulate(mesh, duration, times, run, paraview=args.paraview, progress=None if args.quick else True,
                 bounds=not args.quick)
    run.close()
    plt = harness.pyplot()
    fig, axes = plt.subplots(len(times), 1, figsize=(10, 2.6 * len(times)), squeeze=False,
                             constrained_layout=True)
    base = np.array(vaiont.base_top())
    pictures = []
    for ax, (when, picture) in zip(axes[:, 0], r["snapshots"]):
        pictures.append(fdem.plot.draw_velocity(ax, picture))
        ax.plot(base[:, 0], base[:, 1], "k-", lw=0.8)
        ax.set_title(f"t = {when:.3g} s", fontsize=9)
    vmax = max(float(s.get_array().max()) for s in pictures) or 1.0  # one colour scale for all
    for s in pictures:
        s.set_clim(0.0, vmax)
    fig.colorbar(pictures[0], ax=axes, label="velocity [m/s]")
    fig.suptitle("Vaiont: velocity (Fig. 18)" + (" -- quick: snapshot times scaled to the run" if args.quick else ""))
    harness.save_figure(fig, args.out, "vaiont_snapshots", dpi=100, tight=False)

    t = r["t"]
    peak = {name: float(r[name].max()) for name in r["monitors"]}
    i_peak = int(r["mean_speed"].argmax())
    after = np.nonzero(r["mean_speed"][i_peak:] < STOPPED * r["mean_speed"][i_peak])[0]
    duration_sliding = float(t[i_peak + after[0]]) if len(after) and i_peak > 0 else None
    flank_x = vaiont.profile()["ground_pre_slide"]["points"][-1][0]  # the valley face reaches the floor
    on_flank = r["x"][:, 0] > flank_x
    flank_height = float(r["x"][on_flank, 1].max()) if on_flank.any() else None
    released = r["released"]
    drift_rel = float(np.max(np.abs(r["drift"])) / released) if released > 0 else float("nan")
    finite = all(np.all(np.isfinite(r[k])) for k in ("total", "mean_speed", "vmax", *r["monitors"]))
    metrics = {
        "quick": bool(args.quick), "mesh_factor": mesh, "mesh_bounds": not args.quick, "triangles": r["info"]["triangles"],
        "triangles_paper": vaiont.PAPER_TRIANGLES, "base_triangles": r["info"]["base_triangles"],
        "dt": r["dt"], "dt_paper": vaiont.DT, "dt_capped": bool(r["capped"]), "time_steps": r["info"]["time_steps"],
        "duration": duration, "steps": r["steps"], "step_cost_s": r["step_cost"],
        "estimated_wall_s": r["estimate"], "full_run_steps": math.ceil(vaiont.DURATION / r["dt"]) if not args.quick else None,
        "snapshot_times": list(times),
        "monitors": r["info"]["monitors"],
        "mp_speed": {name: {"t": t, "v": r[name], "initial": float(r[name][0]), "final": float(r[name][-1]),
                            "peak": peak[name]} for name in r["monitors"]},
        "mean_speed_peak": float(r["mean_speed"].max()), "mean_speed_final": float(r["mean_speed"][-1]),
        "node_speed_max": float(r["vmax"].max()),
        "paper_mean_speed": vaiont.PAPER_SPEED, "paper_duration": vaiont.PAPER_DURATION,
        "sliding_duration": duration_sliding,
        "front_travel": float(r["front"][-1] - r["front0"]),
        "centroid_travel": [float(r["cx"][-1] - r["c0"][0]), float(r["cy"][-1] - r["c0"][1])],
        "centroid_travel_length": float(math.hypot(r["cx"][-1] - r["c0"][0], r["cy"][-1] - r["c0"][1])),
        "deposit_height_on_opposite_flank": flank_height,
        "post_slide_profile": None, "post_slide_note": vaiont.profile()["post_slide_note"],
        "base_penetration_max": r["base_depth"][0], "base_penetration_at": r["base_depth"][1],
        "base_penetration_initial": r["base_depth0"][0], "base_penetration_series_max": float(r["depth"].max()),
        "deepest_base_contact": r["base_contact"],
        "element_size": r["info"]["h"], "triangles_below_base": r["in_base"],
        "released_potential": released, "friction_work": float(r["friction"][-1]),
        "dissipated": float(r["dissipated"][-1]), "kinetic_final": float(r["kinetic"][-1]),
        "ledger_drift_max": float(np.max(np.abs(r["drift"]))), "ledger_drift_rel": drift_rel,
        "finite": bool(finite)}
    rows = [("triangles", r["info"]["triangles"], vaiont.PAPER_TRIANGLES, "paper's mesh" if args.quick else "the case's mesh"),
            ("dt [s]", r["dt"], vaiont.DT, "capped to the critical step" if r["capped"] else ""),
            ("step cost [ms]", 1e3 * r["step_cost"], "", "wall, this machine"),
            ("simulated time [s]", float(t[-1]), vaiont.DURATION, "quick: reduced" if args.quick else "")]
    rows += [(f"{n}: peak resultant velocity [m/s]", peak[n], "", "Fig. 17 (no values given)") for n in r["monitors"]]
    rows += [("mean slide speed, peak [m/s]", metrics["mean_speed_peak"], vaiont.PAPER_SPEED, "published: up to ~20"),
             ("largest node speed [m/s]", metrics["node_speed_max"], "", ""),
             ("sliding duration [s]", duration_sliding if duration_sliding is not None else "not ended",
              vaiont.PAPER_DURATION, f"mean speed back below {STOPPED:g} x peak"),
             ("front travel [m]", metrics["front_travel"], "", "x of the most downstream rock node"),
             ("centroid travel [m]", metrics["centroid_travel_length"], "",
              f"dx {metrics['centroid_travel'][0]:.3g}, dy {metrics['centroid_travel'][1]:.3g}"),
             ("deposit height on opposite flank [m]", flank_height if flank_height is not None else "none there", "",
              "no numeric post-slide profile known"),
             ("released potential energy [J/m]", released, "", ""),
             ("friction work [J/m]", metrics["friction_work"], "", ""),
             ("ledger drift / released PE", drift_rel, 0.0, "total + dissipated - boundary work - E(0)"),
             ("deepest rock node in the base [m]", r["base_depth"][0], 0.0,
              f"at {r['base_depth'][1]}" if r["base_depth"][1] else ""),
             ("rock triangles with centroid in the base", r["in_base"], 0, "")]
    contact = r["base_contact"]
    if contact:  # the per-pair law at a corner: force cubic in depth (doc/notes/applications.md)
        rows += [("deepest base contact: depth [m]", contact["depth"], "",
                  f"{contact['nodes_below']} rock node(s) below the base edge, F = {contact['force']:.3g} N/m"),
                 ("  corner law (2 F S_d / (P_n c^2))^(1/3) [m]", contact["corner_depth"], contact["depth"],
                  f"c = {contact['c']:.3g}, S_d = {contact['reference_area']:.3g} m^2"),
                 ("  a flat edge under F: F S_d / (P_n L^2) [m]", contact["flat_depth"], "", "")]
    harness.report("Vaiont landslide (paper 4.2)", rows)
    print("No numeric post-slide profile is known (" + vaiont.profile()["post_slide_note"] + "): the deposit is "
          "shown against the pre-slide profile, not compared.")
    harness.write_metrics(args.out, metrics)
    plot(r, args.out)


def plot(r, out):
    plt = harness.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for name in r["monitors"]:
        ax[0].plot(r["t"], r[name], label=name)
    ax[0].plot(r["t"], r["mean_speed"], "k--", label="mass-weighted mean")
    ax[0].axhline(vaiont.PAPER_SPEED, color="grey", lw=0.8, ls=":", label=f"published mean speed ~{vaiont.PAPER_SPEED:g}")
    ax[0].set(xlabel="t [s]", ylabel="resultant velocity [m/s]", title="Monitoring points (Fig. 17)")
    ax[0].legend(fontsize=8)
    rel = r["drift"] / r["released"] if r["released"] > 0 else r["drift"]
    ax[1].plot(r["t"], rel)
    ax[1].set(xlabel="t [s]", ylabel="ledger drift / released PE", title="Energy ledger")
    depth = ax[1].twinx()
    depth.plot(r["t"], r["depth"], color="tab:red", lw=0.8)
    depth.set_ylabel("deepest rock node in the base [m]", color="tab:red")
    harness.save_figure(fig, out, "vaiont_velocity")

    d = vaiont.profile()
    fig, ax = plt.subplots(figsize=(11, 4.5))
    ground = np.array(d["ground_pre_slide"]["points"] + d["opposite_flank"]["points"])
    surf = np.array(d["sliding_surface"]["points"])
    base = np.array(vaiont.base_top())
    ax.plot(ground[:, 0], ground[:, 1], "k-", lw=1, label="pre-slide profile")
    ax.plot(surf[:, 0], surf[:, 1], "k--", lw=0.8, label="sliding surface (inferred)")
    ax.plot(base[:, 0], base[:, 1], color="grey", lw=0.6)
    for k, ring in enumerate(outlines(r["x"], r["tris"])):
        ax.fill(ring[:, 0], ring[:, 1], color="tab:orange", alpha=0.5, lw=0.8, ec="tab:red",
                label=f"slide mass at t = {r['t'][-1]:.3g} s" if k == 0 else None)
    ax.set(xlabel="x [m]", ylabel="y [m]", aspect="equal",
           title=f"Slide mass at t = {r['t'][-1]:.3g} s against the pre-slide profile (no numeric post-slide profile known)")
    ax.legend(fontsize=8)
    harness.save_figure(fig, out, "vaiont_deposit")


if __name__ == "__main__":
    main()
