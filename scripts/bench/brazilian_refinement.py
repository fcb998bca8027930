# SPDX-License-Identifier: GPL-2.0-or-later
"""Brazilian disc against refinement: the splitting load, the centre stress against the elastic
solution, where the first joints fail and at what traction, the plates' contact width.

    scripts/yade-fdem --python scripts/bench/brazilian_refinement.py [--quick] [--out DIR]
        [--sizes 12,20,30,40] [--speeds 0.0625] [--dt 2] [--model energy/paper] [--jaws flat]
        [--seam] [--angles 0] [--joint-penalty 1]

fdem.cases.brazilian, one run per (D/h, plate speed, mesh turn), each to half its
splitting load (brazilian.splitting_peak) or MAX_CLOSURE. Sampled every SAMPLE_CLOSURE of plate
closure: the load P (mean of the plates), the mean sxx of the elements within D/8 of the centre
against brazilian.point_load_stress at the same centroids, the contact width, the damaged and
broken joints. At the first damaged (D_max > 0) joint, the first one away from the plates and the
first broken one: its midpoint (x/R, y/R) and angle, the largest o/o_p and |s|/s_p of its points
(which mode started it), the normal traction n.sigma.n of its two elements and the elastic
solution's at its midpoint for the same P, / f_t. At the splitting load: the opened joints' mean
elastic traction (crack_traction_factor). --quick: D/h = 12, 20 at 0.5 m/s. Prints a markdown
table and writes DIR/brazilian_refinement.json (default results/bench); doc/notes/fracture.md
section 10 has the measurements.
"""
import os
import time

import numpy as np

import fdem
from fdem import harness
from fdem.cases import brazilian, uniaxial as uc

SAMPLE_CLOSURE = 1e-6       # [m] of plate closure between samples
MAX_CLOSURE = 6e-4          # [m], a stop if the load never halves
POST_PEAK_DROP = 0.5
CENTRAL_BAND = 0.2          # a broken joint is 'central' within +-0.2 R of the loaded diameter
PLATE_BAND = 0.8            # and 'at a plate' beyond |y| = 0.8 R


def joint_event(disc, j, before, P_f):
    """Joint ``j``: position, mode, and its elements' normal traction n.sigma.n against the elastic
    solution's at its midpoint, / f_t, at the sample ``before`` (load, element stresses) the joint
    changed."""
    load, stresses = before
    x = disc.positions()
    n0, n1 = disc.joint_nodes()[j, :2]
    mid, t = 0.5 * (x[n0] + x[n1]), x[n1] - x[n0]
    n = np.array([-t[1], t[0]]) / np.hypot(*t)
    sxx, syy, sxy = brazilian.point_load_stress(mid[0], mid[1], load)
    elastic = np.array([[sxx, sxy], [sxy, syy]])
    h0 = disc.joint_lengths()[j]
    R = brazilian.DIAMETER / 2
    return {"joint": int(j), "x_over_R": mid[0] / R, "y_over_R": mid[1] / R,
            "angle_deg": float(np.degrees(np.arctan2(t[1], t[0])) % 180),
            "o_over_op": float(disc.joint_openings()[j].max() / (2 * h0 * uc.F_T / P_f)),
            "s_over_sp": float(np.abs(disc.joint_slips()[j]).max() / (2 * h0 * uc.COH / P_f)),
            "element_traction": float(np.mean([n @ si @ n for si in stresses[disc.joint_elements()[j]]]) / uc.F_T),
            "elastic_traction": float(n @ elastic @ n / uc.F_T)}


def opened_joints(disc, P_f):
    """Per joint, whether a point of it has opened past the tensile peak o_p = 2 h0 f_t / P_f."""
    return disc.joint_openings().max(axis=1) > 2 * disc.joint_lengths() * uc.F_T / P_f


def crack_traction_factor(disc, opened, half_length=0.5):
    """Over the ``opened`` joints (:func:`opened_joints` at the peak: the tensile crack) whose midpoint
    lies within |y| < ``half_length`` R (reference positions), the length-weighted mean of the
    elastic normal traction per unit centre tension, n.sigma.n / (2 P / (pi D)) (1 for a vertical
    joint on the loaded diameter, cos^2 - 3 sin^2 of its tilt at the centre), and their number."""
    x = disc.reference_nodes[disc.joint_nodes()[:, :2]]
    mid = x.mean(axis=1)
    w = opened * (np.abs(mid[:, 1]) < half_length * brazilian.DIAMETER / 2)
    t = x[:, 1] - x[:, 0]
    length = np.hypot(t[:, 0], t[:, 1])
    n = np.stack([-t[:, 1], t[:, 0]], axis=1) / length[:, None]
    sxx, syy, sxy = brazilian.point_load_stress(mid[:, 0], mid[:, 1], 1.0)
    tn = (n[:, 0] ** 2 * sxx + 2 * n[:, 0] * n[:, 1] * sxy + n[:, 1] ** 2 * syy) / brazilian.splitting_strength(1.0)
    w = w * length
    return (float(w @ tn / w.sum()) if w.sum() > 0 else float("nan")), int(np.count_nonzero(w))


def inner_joints(disc):
    """Per joint, whether its midpoint lies within |y| < PLATE_BAND R (away from the plates)."""
    x = disc.positions()[disc.joint_nodes()[:, :2]].mean(axis=1)
    return np.abs(x[:, 1]) < PLATE_BAND * brazilian.DIAMETER / 2


def measure(model, D_over_h, speed, dt_factor, jaws, seam, turn, joint_penalty):
    from yade import O
    scene = brazilian.build(model, dt=dt_factor, D_over_h=D_over_h, plate_speed=speed, track_energy=False,
                            jaws=jaws, seam=seam, turn=turn, joint_penalty=joint_penalty)
    P_f = uc.P_F * joint_penalty
    disc = scene["disc"]
    every = max(1, int(round(SAMPLE_CLOSURE / (2 * speed * O.dt))))
    s = {k: [] for k in ("closure", "load", "top", "bottom", "centre", "centre_elastic", "width", "damaged", "broken")}
    events, peak, split, cpu = {}, -np.inf, False, 0.0
    inner = inner_joints(disc)
    before = (0.0, disc.stresses().copy())
    while True:
        cpu += fdem.run(every).cpu
        p = brazilian.load(scene)
        damaged, broken = disc.joint_damage().max(axis=1) > 0, disc.joint_broken()
        for name, flags in (("first_damage", damaged), ("first_break", broken),
                            ("first_inner_damage", damaged & inner), ("first_inner_break", broken & inner)):
            if name not in events and flags.any():
                events[name] = {"load": p, "closure": 2 * speed * O.time, "count": int(flags.sum()),
                                **joint_event(disc, int(np.flatnonzero(flags)[0]), before, P_f)}
        before = (p, disc.stresses().copy())
        model_c, elastic_c = brazilian.centre_stress(scene)
        for k, v in (("closure", 2 * speed * O.time), ("load", p), ("top", scene["top"].contact_force(disc)[1]),
                     ("bottom", -scene["bottom"].contact_force(disc)[1]), ("centre", model_c),
                     ("centre_elastic", elastic_c), ("width", brazilian.plate_contact_width(scene)),
                     ("damaged", int(damaged.sum())), ("broken", int(broken.sum()))):
            s[k].append(v)
        if p > peak and not split:
            peak, opened_at_peak = p, opened_joints(disc, P_f)
        split = split or p < (1 - brazilian.SPLIT_DROP) * peak
        if (peak > 0 and p < POST_PEAK_DROP * peak) or s["closure"][-1] > MAX_CLOSURE:
            break
    s = {k: np.array(v) for k, v in s.items()}
    k = brazilian.splitting_peak(s["load"])
    R = brazilian.DIAMETER / 2
    mids = np.array([c["nodes"][:2].mean(axis=0) for c in disc.cracks()]).reshape(-1, 2) / R
    E_star = uc.E / (1 - uc.NU ** 2)
    factor, central = crack_traction_factor(disc, opened_at_peak)

    def at(load):  # the sample closest below a load on the rising branch
        i = max(0, int(np.searchsorted(s["load"][:k + 1], load)) - 1)
        return {"centre_over_elastic": s["centre"][i] / s["centre_elastic"][i] if s["centre_elastic"][i] else float("nan"),
                "width_mm": 1e3 * s["width"][i], "hertz_width_mm": 1e3 * brazilian.hertz_contact_width(max(s["load"][i], 0), E_star),
                "top_over_bottom": s["top"][i] / s["bottom"][i] if s["bottom"][i] else float("nan")}

    first = events.get("first_inner_damage", {"load": s["load"][k]})
    f_t_load = np.pi * brazilian.DIAMETER * uc.F_T / 2
    return {"D_over_h": D_over_h, "plate_speed": speed, "dt": scene.dt, "jaws": jaws, "seam": seam, "turn": turn, "joint_penalty": joint_penalty,
            "turn_deg": 360 * turn / brazilian.rim_vertices(D_over_h),
            "model": model,            "triangles": scene.info["triangles"], "joints": scene.info["joints"], "cpu_s": cpu,
            "peak_load": s["load"][k], "peak_closure": s["closure"][k], "broken_at_peak": int(s["broken"][k]),
            "sigma_t_over_f_t": brazilian.splitting_strength(s["load"][k]) / uc.F_T, "events": events,
            "largest_load_over_splitting": float(s["load"].max() / s["load"][k]),
            "at_half_f_t": at(0.5 * f_t_load), "at_f_t": at(f_t_load), "at_first_inner_damage": at(first["load"]),
            "at_peak": at(s["load"][k]),
            "broken_at_end": len(mids), "broken_central": int(np.sum(np.abs(mids[:, 0]) < CENTRAL_BAND)),
            "broken_at_plates": int(np.sum(np.abs(mids[:, 1]) > PLATE_BAND)),
            "crack_traction_factor": factor, "crack_central_joints": central,
            "series": {k2: v.tolist() for k2, v in s.items()}}


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--sizes", default=None, help="D/h values, comma-separated (default 12,20,30,40)")
    p.add_argument("--speeds", default=None, help="plate speeds [m/s], comma-separated (default 0.5)")
    p.add_argument("--dt", type=float, default=2.0, help="dt / the paper's 1.5e-8 s (default 2)")
    p.add_argument("--model", default="energy/paper", choices=brazilian.MODELS)
    p.add_argument("--jaws", default="flat", choices=brazilian.JAWS)
    p.add_argument("--seam", action="store_true", help="the loaded diameter a line of joints (brazilian.disc_mesh)")
    p.add_argument("--joint-penalty", type=float, default=1.0, help="the joints' P_f / Table 2's (default 1)")
    p.add_argument("--angles", default="0",
                   help="the disc's mesh turned by these angles [deg], comma-separated, each rounded to rim steps "
                        "(brazilian.disc_mesh's turn; default 0)")
    args = harness.parse_args(p)
    sizes = [int(x) for x in (args.sizes or ("12,20" if args.quick else "12,20,30,40")).split(",")]
    speeds = [float(x) for x in (args.speeds or ("0.5" if args.quick else "0.0625")).split(",")]
    t0 = time.perf_counter()
    results = []
    for v in speeds:
        for n in sizes:
            for angle in (float(x) for x in args.angles.split(",")):
                k = int(round(angle / 360 * brazilian.rim_vertices(n)))
                results.append(measure(args.model, n, v, args.dt, args.jaws, args.seam, k, args.joint_penalty))
                r = results[-1]
                print(f"D/h {n}, {v} m/s, turned {r['turn_deg']:.1f} deg: sigma_t {r['sigma_t_over_f_t']:.3f} f_t, "
                      f"{r['cpu_s']:.0f} s CPU", flush=True)
    print()
    print(table(results))
    path = harness.write_json(os.path.join(args.out, "brazilian_refinement.json"), {
        "benchmark": "brazilian_refinement", "command": harness.command_line(), "f_t": uc.F_T,
        "machine": harness.machine_info(), "total_wall_s": time.perf_counter() - t0, "results": results})
    print(f"\nwrote {path}")


def _mesh_name(r):
    return r["jaws"] + (", seam" if r["seam"] else "") + (f", turned {r['turn_deg']:.0f} deg" if r["turn"] else "") + \
        (f", P_f x {r['joint_penalty']:g}" if r["joint_penalty"] != 1 else "")


def table(results):
    """The markdown table of the runs: loads / P(f_t) (the load at which 2 P / (pi D) = f_t), centre
    stress / elastic, the first damaged and broken joints away from the plates, contact widths."""
    f_t_load = np.pi * brazilian.DIAMETER * uc.F_T / 2

    def event(r, name):
        e = r["events"].get(name)
        if e is None:
            return ["-", "-", "-"]
        return [f"{e['load'] / f_t_load:.3f}",
                f"{e['x_over_R']:+.2f}, {e['y_over_R']:+.2f}, {e['angle_deg']:.0f}; {e['o_over_op']:.2f}, {e['s_over_sp']:.2f}",
                f"{e['element_traction']:.2f} / {e['elastic_traction']:.2f}"]

    rows = []
    for r in results:
        d = r["events"].get("first_damage")
        rows.append([r["D_over_h"], r["plate_speed"], f"{r['dt']:.3g}", _mesh_name(r), r["triangles"],
                     f"{d['load'] / f_t_load:.3f} ({d['y_over_R']:+.2f})" if d else "-",
                     *event(r, "first_inner_damage"), *event(r, "first_inner_break"),
                     f"{r['sigma_t_over_f_t']:.3f} ({r['largest_load_over_splitting']:.2f})",
                     ", ".join(f"{r[k]['centre_over_elastic']:.3f}" for k in ("at_half_f_t", "at_f_t", "at_peak")),
                     f"{r['at_f_t']['width_mm']:.2f}, {r['at_peak']['width_mm']:.2f} / {r['at_f_t']['hertz_width_mm']:.2f}, "
                     f"{r['at_peak']['hertz_width_mm']:.2f}",
                     f"{r['broken_at_peak']} / {r['broken_at_end']} ({r['broken_central']}, {r['broken_at_plates']})",
                     f"{r['crack_traction_factor']:.2f} ({r['crack_central_joints']})",
                     f"{r['cpu_s']:.0f}"])
    return harness.markdown_table(
        ["D/h", "v [m/s]", "dt [s]", "mesh", "triangles", "P first damage / P(f_t) (y/R)",
         "P first inner damage / P(f_t)", "its x/R, y/R, angle; o/o_p, s/s_p", "its traction elements / elastic / f_t",
         "P first inner break / P(f_t)", "its x/R, y/R, angle; o/o_p, s/s_p", "its traction elements / elastic / f_t",
         "sigma_t / f_t (largest load / splitting)", "centre sxx / elastic at 0.5 P(f_t), P(f_t), peak",
         "contact width at P(f_t), peak / Hertz [mm]", "broken at peak / end (central, at plates)",
         "opened joints' elastic traction / centre tension at peak, |y| < R/2 (joints)", "CPU [s]"], rows)


if __name__ == "__main__":
    main()
