"""Paper section 3.3, sensitivity of the contact force to the mesh size (Figs. 7-8, Table 1): a 10 mm
square Block-1 of four triangles slides at a constant 5 m/s over a fixed 90 x 10 mm Block-2 whose
three 30 mm segments are meshed with the sizes of Table 1, with a small constant overlap. The paper:
Munjiza's force fluctuates in all six cases, the energy-conserving force "remains nearly constant".

The case (constants, the set-up not given in the paper: DEPTH, X_START, the prescribed motion;
the meshes; the flat-intrusion and body-level analytical forces) is fdem.cases.mesh_sensitivity.
Block-2's segments: fdem.mesh.rectangle(..., size_regions=...) (CGAL, the size bound evaluated at
each triangle's centroid, sizes graded across the segment borders by the angle bound), 284-295
elements against the paper's 275 (279 - 4). Also: structured Block-2 meshes (pattern 'diagonal',
h = 2 and 5 mm) in two runs each, Block-2 shifted by 0 and h/2 along x, for every model.

Three models run on every mesh: the paper's per-pair energy-conserving contact ("energy", model
energy/paper), its body-level variant ("energy-body", energy/body: one potential
P_n S_ab^2/(2 S_d,ab) of the summed overlap S_ab of all element pairs of the two bodies, S_d,ab the
mean of the two bodies' areas, so F = P_n S_ab |grad S_ab| / S_d,ab = 3 MN/m here whatever the
meshes), the overlap-integrated depth potential ("energy-depth", energy/depth: F = P DEPTH (SIDE -
DEPTH/2), P = P_n/DEPTH_LENGTH, whatever the meshes; doc/depth_potential.md) and Munjiza's ("munjiza").

Measured: the total normal force F_n, the y component of the contact force of Block-2 on Block-1;
the x component (F_x) is reported too. `fluctuation` = (max - min) / mean of F_n over the whole
slide; the segment means are taken while Block-1 lies wholly inside one segment. Per step, from the element
pairs in contact (block1.contact_pairs(block2): the FDemMeshPair records), the script also evaluates
- for "energy", the notes' flat-intrusion estimate (doc/notes/algorithms.md A3, caution 2):
  F = P_n DEPTH sum_i w_i^2 / S_d,i, w_i the part of target element i's top side under Block-1
  and S_d,i = (25 mm^2 + A_i)/2 (pairs are not additive, so F depends on how Block-1's side cuts
  Block-2's mesh);
- for "energy-body", P_n S_ab |grad S_ab| / S_d,ab from the pairs' S and grad S, against the
  plugin's force.

Findings of the full run (5.4 min on one core; forces in MN/m, EC = energy-conserving):
- No entry or exit transients (kinematic run, contact from the first step). The per-pair EC and
  Munjiza forces are mesh dependent: over the whole slide, fluctuation EC 0.72-0.87, Munjiza
  0.65-0.82. The body-level variant is not: 3.000 on all six cases and both structured meshes at
  both offsets, fluctuation 4.6e-11 (round-off: S_ab = 10 mm x DEPTH to 2e-11), equal to
  P_n S_ab |grad S_ab| / S_d,ab from the interactions to 1.1e-15.
- Segment means (Block-1 wholly inside one segment): EC 19.9 (2 mm), 26.8 (3 mm), 31.8-33.4
  (5 mm), i.e. rising with the size (F ~ sum w_i^2 / S_d,i); Munjiza 350-373 (2 mm),
  246-255 (3 mm), 171-187 (5 mm), falling with it (pressure ~ 3 p DEPTH / H_i).
- Within a segment EC oscillates with the position of Block-1's sides relative to the target
  nodes, with the period of the top-side nodes: 8-11 % (2-3 mm), 31-47 % (5 mm), as on the
  structured meshes (10.5 % and 30 %): the boundary pre-split spaces a segment's top nodes evenly.
  Munjiza's force is additive over the target elements (an integral over the overlap); it varies
  1-35 % within a segment, following the heights of the elements under Block-1 (most in the 5 mm
  middle segments, whose ends hold the graded transition elements).
- The flat-intrusion estimate follows the EC force to within 6.5 %.
- Structured 'diagonal' meshes reproduce the notes: EC F(t=0) 21.16/19.11 (h = 2 mm, offsets 0 and
  h/2) and 38.96/29.26 (h = 5 mm) against A-8's 21.15/19.11 and 38.97/29.25; Munjiza 303.5 and
  176.8, offset independent and constant during the slide (B-4: 303.5, 176.8; additive, over a
  window of a whole number of periods). Over the 60 mm slide
  (whole periods) the mean EC force is the same for both offsets (change < 3e-5).
- On a common axis, the EC swings (~21) are ten times smaller than Munjiza's (~210) since its
  level is ten times lower at this P_n; relative to its mean it fluctuates as much.

--quick: Case-1 and Case-4, a 12 mm slide from X_START = 22 mm (across the first segment border)
and the structured meshes over one element length each.

--resume: continue from the checkpoint in OUT/checkpoint (fdem.checkpoint): the cases already run are
not run again.

Run: scripts/yade-fdem --python scripts/paper/mesh_sensitivity.py [--quick] [--out DIR] [--resume]
"""
import os

import numpy as np

import fdem
from fdem import checkpoint, harness
from fdem.cases import mesh_sensitivity as case

# the runs' names (metrics.json keys) and their models
MODELS = {"energy": "energy/paper", "energy-body": "energy/body", "energy-depth": "energy/depth", "munjiza": "munjiza"}
PAPER_SAYS = {"energy": "nearly constant", "energy-body": "(not in the paper)", "energy-depth": "(not in the paper)",
              "munjiza": "fluctuates"}
EVERY = 20                       # sample every EVERY steps (6 um of slide)


def simulate(run, key, name, duration, x_start, every=EVERY, **mesh_options):
    """Slide Block-1 over Block-2 (``mesh_options``: case or structured and offset of
    case.build) with the model of run ``name``; returns the sampled forces (on Block-1) and
    diagnostics, recorded as case ``key`` of the checkpoint ``run`` (each case takes seconds: a
    resumed run repeats at most the one it was in)."""
    from yade import O
    if run.finished(key) is not None:
        return run.finished(key)
    scene = case.build(MODELS[name], x_start=x_start, **mesh_options)
    fdem.record_pairs()
    block1, block2 = scene["block1"], scene["block2"]
    energy_model = name.startswith("energy")
    edges = scene.info["block2_top_edges"]
    steps = int(round(duration / O.dt))
    keys = ("t", "x_left", "fx", "fy", "fs", "pairs", "s_total", "gx_total", "gy_total", "flat")
    series = {k: [] for k in keys}

    def sample():
        p = block1.contact_pairs(block2)
        n = len(p["elements"])
        fs = float(np.hypot(*p["shear_force"].T).max(initial=0.0))
        # S and its gradient with respect to a translation of Block-1
        s_tot, gs = (float(p["area"].sum()), p["gradient"].sum(axis=0)) if energy_model else (0.0, np.zeros(2))
        f = block1.contact_force(block2)   # no friction: the normal force
        x_left = float(block1.positions()[:, 0].min())
        series["t"].append(O.time)
        series["x_left"].append(x_left)
        series["fx"].append(f[0])
        series["fy"].append(f[1])
        series["fs"].append(fs)
        series["pairs"].append(n)
        series["s_total"].append(s_tot)
        series["gx_total"].append(gs[0])
        series["gy_total"].append(gs[1])
        series["flat"].append(case.flat_estimate(edges, x_left))

    with harness.Stopwatch() as watch:
        fdem.run(1)
        sample()
        fdem.run(steps - 1, every, sample)
    out = {k: np.array(v) for k, v in series.items()}
    out["wall"] = watch.wall
    out["steps"] = steps
    out["triangles2"] = scene.info["block2_triangles"]
    out["contained"] = fdem.contained_pairs()
    if energy_model:  # the body-level force from the interactions' S and grad S, evaluated here
        g = np.hypot(out["gx_total"], out["gy_total"])
        out["body_level"] = case.PN * out["s_total"] * g / case.BODY_AREAS_MEAN
    run.finish(key, out)
    return out


def fluctuation(f):
    return float((f.max() - f.min()) / f.mean())


def segment_stats(run):
    """Mean, min and max of F_n while Block-1 lies wholly inside each segment (None if never)."""
    out = []
    for k in range(3):
        sel = (run["x_left"] >= case.SEG * k - 1e-12) & (run["x_left"] + case.SIDE <= case.SEG * (k + 1) + 1e-12)
        f = run["fy"][sel]
        out.append(None if sel.sum() < 2 else {"mean": float(f.mean()), "min": float(f.min()), "max": float(f.max()),
                                               "fluctuation": fluctuation(f), "samples": int(sel.sum())})
    return out


def summarise(run, name):
    fy = run["fy"]
    s = {"mean": float(fy.mean()), "min": float(fy.min()), "max": float(fy.max()), "range": float(fy.max() - fy.min()),
         "fluctuation": fluctuation(fy),
         "fx_max_over_mean": float(np.abs(run["fx"]).max() / fy.mean()), "shear_max": float(run["fs"].max()),
         "segments": segment_stats(run), "wall_s": float(run["wall"]), "steps": int(run["steps"]),
         "block2_triangles": int(run["triangles2"]), "pairs_max": int(run["pairs"].max()),
         "initial": float(fy[0])}
    if name == "energy-body":
        s["python_check_max_rel_error"] = float(np.max(np.abs(run["body_level"] / fy - 1)))
    if name.startswith("energy"):
        s["summed_overlap_rel_error"] = float(np.max(np.abs(run["s_total"] / (case.SIDE * case.DEPTH) - 1)))
    if name == "energy":
        s["flat_estimate_max_rel_error"] = float(np.max(np.abs(run["flat"] / fy - 1)))
        s["flat_estimate_fluctuation"] = fluctuation(run["flat"])
        s["contained_pair_steps"] = int(run["contained"])
    return s


def main():
    p = checkpoint.add_option(harness.parser(__doc__.splitlines()[0]))
    args = harness.parse_args(p)
    run = checkpoint.from_args(args)
    if args.quick:
        cases, duration, x_start = (1, 4), 0.0024, 0.022
        structured_duration = {h: h / case.V0 for h in case.STRUCTURED}      # one element length
    else:
        cases, duration, x_start = tuple(case.CASES), case.DURATION, case.X_START
        structured_duration = {h: case.DURATION for h in case.STRUCTURED}
    body_force = case.body_level_force()
    depth_force = case.depth_force()
    runs, metrics = {}, {"cases": {}, "structured": {}}
    with harness.Stopwatch() as watch:
        for c in cases:
            entry = metrics["cases"][f"case{c}"] = {"sizes_mm": list(case.CASES[c]),
                                                    "block2_triangles": len(case.block2_mesh(c))}
            for name in MODELS:
                r = simulate(run, f"case{c} {name}", name, duration, x_start, case=c)
                runs[(c, name)] = r
                entry[name] = summarise(r, name)
                print(f"case {c} {name}: mean {r['fy'].mean():.4g} N/m, fluctuation {fluctuation(r['fy']):.3f}, "
                      f"{r['wall']:.1f} s")
        for h in case.STRUCTURED:
            for k, offset in enumerate((0.0, h / 2)):
                entry = metrics["structured"][f"h={h * 1e3:g}mm,offset={offset * 1e3:g}mm"] = {"h": h, "offset": offset}
                for name in MODELS:
                    # start with Block-1's left side on a node of Block-2 (offset 0) or mid-element (offset h/2)
                    r = simulate(run, f"h={h} offset={k} {name}", name, structured_duration[h], case.X_START,
                                 structured=h, offset=offset)
                    runs[("structured", h, k, name)] = r
                    entry[name] = summarise(r, name)
    run.close()
    wall = watch.wall

    rows = []
    for c in cases:
        for name in MODELS:
            s = metrics["cases"][f"case{c}"][name]
            seg = "/".join("-" if g is None else f"{g['mean']:.3g}" for g in s["segments"])
            rows.append((f"case {c} {case.CASES[c]} {name}: mean [N/m]", s["mean"],
                         {"energy-body": body_force, "energy-depth": depth_force}.get(name, ""), f"segment means {seg}"))
            rows.append((f"case {c} {name}: fluctuation", s["fluctuation"], 0.0 if name in ("energy-body", "energy-depth") else "",
                         f"(max - min)/mean, max - min = {s['range']:.3g} N/m; paper: {PAPER_SAYS[name]}"))
        s = metrics["cases"][f"case{c}"]
        rows.append((f"case {c} energy: flat-intrusion estimate error", s["energy"]["flat_estimate_max_rel_error"], 0.0,
                     "notes A3 caution 2"))
        rows.append((f"case {c} energy-body: plugin vs P_n S|grad S|/S_d here", s["energy-body"]["python_check_max_rel_error"], 0.0,
                     "from the interactions' S, grad S"))
    for h in case.STRUCTURED:
        for name in MODELS:
            a = metrics["structured"][f"h={h * 1e3:g}mm,offset=0mm"][name]
            b = metrics["structured"][f"h={h * 1e3:g}mm,offset={h * 500:g}mm"][name]
            ref = {"energy": f"{case.scale_notes(case.NOTES_A8[(h, 0)]):.4g}/{case.scale_notes(case.NOTES_A8[(h, 1)]):.4g}",
                   "energy-body": f"{body_force:.4g}", "energy-depth": f"{depth_force:.4g}", "munjiza": f"{case.scale_notes(case.NOTES_B4[h]):.4g}"}[name]
            rows.append((f"structured h={h * 1e3:g} mm {name}: F(t=0) offset 0/h/2", f"{a['initial']:.4g}/{b['initial']:.4g}", ref,
                         "notes A-8 (EC) / analytical / B-4 (Munjiza)"))
            rows.append((f"structured h={h * 1e3:g} mm {name}: mean offset 0/h/2", f"{a['mean']:.4g}/{b['mean']:.4g}",
                         "", f"change {b['mean'] / a['mean'] - 1:+.2e}; fluct {a['fluctuation']:.3f}/{b['fluctuation']:.3f}"))
    rows.append(("wall time [s]", wall, "", "quick" if args.quick else "full"))
    harness.report("Mesh-size sensitivity (paper 3.3)", rows)
    metrics.update(quick=bool(args.quick), depth=case.DEPTH, body_level_force_analytical=body_force,
                   depth_force_analytical=depth_force, depth_length=case.DEPTH_LENGTH,
                   x_start=x_start, duration=duration, dt=case.DT, velocity=case.V0,
                   wall_s=wall, paper_triangles=case.PAPER_TRIANGLES,
                   notes={"A8_scaled": {f"h={h * 1e3:g}mm,offset={k}": case.scale_notes(v)
                                        for (h, k), v in case.NOTES_A8.items()},
                          "B4_scaled": {f"h={h * 1e3:g}mm": case.scale_notes(v) for h, v in case.NOTES_B4.items()}})
    harness.write_metrics(args.out, metrics)
    np.savez_compressed(os.path.join(args.out, "mesh_sensitivity_series.npz"),
                        **{"_".join(str(p) for p in key) + "_" + k: v for key, r in runs.items()
                           for k, v in r.items() if isinstance(v, np.ndarray)})
    plot(runs, cases, x_start, args.out)


def plot(runs, cases, x_start, out):
    plt = harness.pyplot()
    # Fig. 8: F_n(t) per case, both models
    rows = 1 if len(cases) <= 3 else 2
    cols = len(cases) if rows == 1 else 3
    fig, axes = plt.subplots(rows, cols, figsize=(5.4 * cols, 4 * rows), squeeze=False)
    for ax, c in zip(axes.ravel(), cases):
        ax2 = ax.twinx()
        e, eb, m = runs[(c, "energy")], runs[(c, "energy-body")], runs[(c, "munjiza")]
        ed = runs[(c, "energy-depth")]
        ax.plot(e["t"] * 1e3, e["fy"] / 1e6, color="tab:blue", label="proposed (energy-conserving, per pair)")
        ax.plot(eb["t"] * 1e3, eb["fy"] / 1e6, color="tab:green", label="body-level variant (summed overlap)")
        ax.plot(ed["t"] * 1e3, ed["fy"] / 1e6, color="tab:purple", ls="--", label="depth potential (per pair)")
        ax2.plot(m["t"] * 1e3, m["fy"] / 1e6, color="tab:red", lw=0.8, label="Munjiza (right axis)")
        for k in (1, 2):   # Block-1's right side reaches the border / its left side leaves it
            for xb in (case.SEG * k - case.SIDE, case.SEG * k):
                tb = (xb - x_start) / case.V0
                if 0 < tb < e["t"][-1]:
                    ax.axvline(tb * 1e3, color="0.7", lw=0.6)
        ax.set(xlabel="t [ms]", ylabel="F_n, proposed [MN/m]",
               title=f"({'abcdef'[c - 1]}) Case-{c}: {'/'.join(map(str, case.CASES[c]))} mm")
        ax2.set_ylabel("F_n, Munjiza [MN/m]", color="tab:red")
        ax.set_ylim(0, None)
        ax2.set_ylim(0, None)
        if c == cases[0]:  # the legend in headroom above the curves
            for a in (ax, ax2):
                a.set_ylim(0, 1.5 * a.get_ylim()[1])
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper center", ncol=2)
    for ax in axes.ravel()[len(cases):]:
        ax.axis("off")
    harness.save_figure(fig, out, "mesh_sensitivity")
    # Fig. 7b: the meshes, and the structured offset runs
    fig, ax = plt.subplots(len(cases) + 1, 1, figsize=(10, 1.9 * len(cases) + 3.5),
                           gridspec_kw={"height_ratios": [1] * len(cases) + [2.2]})
    for a, c in zip(ax, cases):
        mesh2 = case.block2_mesh(c)
        mesh2.plot(a, color="tab:blue", lw=0.5)
        case.block1_mesh(x_start).plot(a, color="tab:red", lw=0.8)
        a.set_xlim(-1e-3, case.W2 + 1e-3)
        a.set_title(f"Case-{c} ({'/'.join(map(str, case.CASES[c]))} mm): {len(mesh2)} + 4 triangles", fontsize=9)
        a.set(xlabel="x [m]", ylabel="y [m]")
    a = ax[-1]
    for h, col in zip(case.STRUCTURED, ("tab:blue", "tab:orange")):
        for k, ls in ((0, "-"), (1, "--")):
            r = runs[("structured", h, k, "energy")]
            a.plot((r["x_left"] - case.X_START) * 1e3, r["fy"] / 1e6, color=col, ls=ls,
                   label=f"EC, diagonal h = {h * 1e3:g} mm, offset {'0' if k == 0 else 'h/2'}")
    a.set(xlabel="slide [mm]", ylabel="F_n [MN/m]", title="Structured Block-2: energy-conserving force vs. mesh offset")
    a.legend(fontsize=7)
    harness.save_figure(fig, out, "mesh_sensitivity_meshes")


if __name__ == "__main__":
    main()
