# SPDX-License-Identifier: GPL-2.0-or-later
"""Artificial compliance of the cohesive joints: apparent modulus of a fully jointed square, Delaunay and structured.

    scripts/yade-fdem --python scripts/bench/joint_compliance.py [--quick] [--out DIR]

The square of fdem.cases.joint_compliance (50 mm, Table 2 rock and joints, plane strain,
uniaxial stress), meshed as the uniaxial case meshes its specimen (Delaunay) and structured
('diagonal'), at L/h = 10 and 20 (--quick: 10), plain and fully jointed: E_plain against
E / (1 - nu^2), E_app / E_plain against the notes' estimate 1 / (1 + 2.1 E / P_f) = 0.826, and
at L/h = 10 the same with twice the loading time (the fit's dynamic error).

Writes DIR/joint_compliance.json (default results/bench) and prints a markdown table.
"""
import os
import time

from fdem import harness
from fdem.cases import joint_compliance as jc


def measure(L_over_h, pattern, transits):
    """{plain, jointed} apparent moduli [Pa] and the case's size."""
    out = {}
    for fracture in (False, True):
        scene = jc.build(L_over_h, pattern, fracture, transits)
        out["jointed" if fracture else "plain"] = jc.apparent_modulus(scene)
        out.update(triangles=scene.info["triangles"], steps=scene.info["steps"], dt=scene.dt)
        if fracture:
            out["joints"] = scene.info["joints"]
    return out


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    args = harness.parse_args(p)
    runs = [(n, jc.TRANSITS) for n in ((10,) if args.quick else jc.L_OVER_H)]
    if not args.quick:
        runs.append((10, 2 * jc.TRANSITS))
    info = harness.machine_info()
    t_all = time.perf_counter()
    e_ps, estimate = jc.plane_strain_modulus(), jc.estimate_ratio()
    results = []
    for n, transits in runs:
        for pattern in jc.PATTERNS:
            m = measure(n, pattern, transits)
            results.append({"L_over_h": n, "pattern": pattern, "transits": transits, **m,
                            "plain_over_plane_strain": m["plain"] / e_ps, "ratio": m["jointed"] / m["plain"],
                            "estimate": estimate})
            print(f"L/h {n} {pattern} ({transits} transits): E_app / E_plain = {results[-1]['ratio']:.4f}", flush=True)
    print()
    print(harness.markdown_table(
        ["L/h", "mesh", "triangles", "joints", "transits", "E_plain / (E/(1-nu^2))", "E_app [GPa]", "E_app / E_plain",
         "estimate 1/(1+2.1 E/P_f)", "E_app / estimate"],
        [[r["L_over_h"], r["pattern"], r["triangles"], r["joints"], r["transits"], f"{r['plain_over_plane_strain']:.5f}",
          f"{r['jointed'] / 1e9:.3f}", f"{r['ratio']:.4f}", f"{r['estimate']:.4f}", f"{r['ratio'] / r['estimate']:.4f}"]
         for r in results]))
    path = harness.write_json(os.path.join(args.out, "joint_compliance.json"), {
        "benchmark": "joint_compliance", "command": harness.command_line(), "quick": args.quick,
        "configuration": f"fdem.cases.joint_compliance: {jc.SIDE} m square, top at {jc.SPEED} m/s, fit over the "
                         "second half", "plane_strain_modulus": e_ps, "machine": info,
        "total_wall_s": time.perf_counter() - t_all, "results": results})
    print(f"\nwrote {path} ({time.perf_counter() - t_all:.0f} s)")


if __name__ == "__main__":
    main()
