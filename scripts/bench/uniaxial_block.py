# SPDX-License-Identifier: GPL-2.0-or-later
"""The uniaxial block of issue 24 with contact friction 0 and 0.6: peak, first broken joint, post-peak stress.

    scripts/yade-fdem --python scripts/bench/uniaxial_block.py [--quick] [--out DIR] [--speed V]
        [--strain EPS] [--frictions 0,0.6] [--model energy/paper] [--softening codes]

fdem.cases.uniaxial_block (1,040 triangles, 1,514 joints, dt 1e-8 s), loaded to --strain (default
0.2 %) at --speed (default 0.05 m/s; --quick: 0.5 m/s to 0.15 %). Prints per friction the peak
stress and its strain, the strain of the first broken joint, the stress at 0.15 % strain and the
broken joints at the end; then, at 0.15, 0.2, 0.25, 0.3, 0.4, 0.5 % strain (those reached), the
stress beside the Mohr-Coulomb estimate of its sliding band (ub.residual_estimate,
doc/notes/fracture.md section 9.1) and the band's z, friction and resolved stress. Writes
DIR/uniaxial_block.json (default results/bench), the estimate at every sample.
"""
import math
import os
import time

import numpy as np

from fdem import harness
from fdem.cases import uniaxial_block as ub

AT_STRAIN = 0.0015
BESIDE = (0.0015, 0.002, 0.0025, 0.003, 0.004, 0.005)  # strains of the table of estimates


def measure(model, friction, speed, strain_end, softening):
    scene = ub.build(model, friction=friction, speed=speed, softening=softening, track_energy=False)
    est = []
    with harness.Stopwatch() as w:
        eps, sig, first = ub.run_curve(scene, strain_end, on_sample=lambda sc: est.append(ub.residual_estimate(sc)))
    k = int(np.argmax(sig))
    broken = ub.broken_joints(scene)[0]
    at = float(np.interp(AT_STRAIN, eps, sig)) if eps[-1] >= AT_STRAIN else float("nan")
    return {"friction": friction, "peak": float(sig[k]), "peak_strain": float(eps[k]),
            "first_broken_strain": first * scene.dt * speed / ub.HEIGHT if first >= 0 else None,
            "stress_at_0.15%": at, "broken": broken, "cpu_s": w.cpu, "wall_s": w.wall,
            "triangles": scene.info["triangles"], "joints": scene.info["joints"],
            "strain": eps.tolist(), "stress": sig.tolist(), "residual": est[-1]["residual"],
            "band_angle_deg": math.degrees(est[-1]["theta"]),
            **{f"band_{k}": [e[k] for e in est] for k in ("estimate", "z", "friction", "mobilised", "normal", "shear", "lateral")},
            "band_joints": [len(e["joints"]) for e in est]}


def beside(r):
    """Table rows at the strains of BESIDE that the run reached: the stress against the band's estimate."""
    eps = np.array(r["strain"])
    rows = []
    for at in (a for a in BESIDE if a <= eps[-1] + 1e-12):
        k = int(np.argmin(np.abs(eps - at)))
        mob = r["band_mobilised"][k]
        rows.append([r["friction"], f"{100 * eps[k]:.3f}", f"{r['stress'][k] / 1e6:.2f}", f"{r['band_estimate'][k] / 1e6:.2f}",
                     f"{r['band_z'][k]:.3f}", f"{r['band_friction'][k]:.3f}", "-" if mob is None else f"{mob:.3f}",
                     f"{r['band_lateral'][k] / 1e6:.2f}", r["band_joints"][k]])
    return rows


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--speed", type=float, default=None)
    p.add_argument("--strain", type=float, default=None)
    p.add_argument("--frictions", default="0,0.6")
    p.add_argument("--model", default="energy/paper", choices=ub.MODELS)
    p.add_argument("--softening", default="codes", choices=("codes", "exact"))
    args = harness.parse_args(p)
    speed = args.speed or (0.5 if args.quick else ub.SPEED)
    strain_end = args.strain or (AT_STRAIN if args.quick else 0.002)
    t0 = time.perf_counter()
    results = []
    for mu in (float(x) for x in args.frictions.split(",")):
        results.append(measure(args.model, mu, speed, strain_end, args.softening))
        r = results[-1]
        print(f"friction {mu}: peak {r['peak'] / 1e6:.2f} MPa at {100 * r['peak_strain']:.4f} %", flush=True)
    print()
    fmt = lambda x: "-" if x is None else f"{100 * x:.4f}"
    print(harness.markdown_table(
        ["friction", "peak [MPa]", "strain at peak [%]", "first broken [%]", "stress at 0.15 % [MPa]", "broken", "CPU [s]"],
        [[r["friction"], f"{r['peak'] / 1e6:.2f}", fmt(r["peak_strain"]), fmt(r["first_broken_strain"]),
          f"{r['stress_at_0.15%'] / 1e6:.2f}", r["broken"], f"{r['cpu_s']:.0f}"] for r in results]))
    residuals = ", ".join(f"{r['residual'] / 1e6:.2f}" for r in results)
    print(f"\nThe stress beside the Mohr-Coulomb estimate of its sliding band (at {results[0]['band_angle_deg']:.1f} deg; "
          f"the residual, z = 0: {residuals} MPa):")
    print(harness.markdown_table(
        ["friction", "strain [%]", "stress [MPa]", "estimate [MPa]", "band z", "band mu(z)", "mobilised", "lateral [MPa]",
         "band joints"], [row for r in results for row in beside(r)]))
    path = harness.write_json(os.path.join(args.out, "uniaxial_block.json"), {
        "benchmark": "uniaxial_block", "command": harness.command_line(), "quick": args.quick, "model": args.model,
        "speed": speed, "strain_end": strain_end, "softening": args.softening, "dt": ub.DT,
        "machine": harness.machine_info(), "total_wall_s": time.perf_counter() - t0, "results": results})
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
