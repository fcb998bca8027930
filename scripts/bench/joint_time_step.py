# SPDX-License-Identifier: GPL-2.0-or-later
"""Critical time step with cohesive joints, measured by bisection, against the bound the code enforces.

    scripts/yade-fdem --python scripts/bench/joint_time_step.py [--quick] [--out DIR]

The patch of fdem.cases.joint_patch (3 x 3 h at h = 0.714 mm, Table 2 rock and joints, free,
randomly perturbed) for the structured right-triangle and the Delaunay pattern, undamped and with
eta = 4300 Pa s: each trial dt runs joint_patch.STEPS steps and is unstable if the energy grows
joint_patch.GROWTH-fold. Printed: the bisection table (every trial) and per case the measured
critical step dt_c, the code's bounds (fdem.time_steps(): critical_joints, critical_combined),
bound / dt_c, the notes' estimates, and whether the paper's dt = 1.5e-8 s is stable. --quick
bisects to 1 % instead of 0.1 %.

Writes DIR/joint_time_step.json (default results/bench).
"""
import os
import time

from fdem import harness
from fdem.cases import joint_patch, uniaxial

CASES = [(pattern, eta) for pattern in joint_patch.PATTERNS for eta in (0.0, joint_patch.ETA)]


def estimate(pattern, eta, h_min):
    """The notes' estimate for the structured patch (none for Delaunay's)."""
    if pattern != "diagonal":
        return None
    return joint_patch.ESTIMATE_DAMPED if eta else joint_patch.estimate_undamped(h_min)


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    args = harness.parse_args(p)
    rel_tol = 1e-2 if args.quick else 1e-3
    info = harness.machine_info()
    t_all = time.perf_counter()
    results = []
    for pattern, eta in CASES:
        built = joint_patch.build(eta, pattern).info
        dt_c, trials = joint_patch.critical_dt(eta, pattern, rel_tol)
        ts = built["time_steps"]
        results.append({
            "pattern": pattern, "damping": eta, "triangles": built["triangles"], "joints": built["joints"],
            "h_min": built["h_min"], "critical_dt": dt_c, "rel_tol": rel_tol,
            "critical_joints": ts["critical_joints"], "critical_elements": ts["critical_elements"],
            "critical_combined": ts["critical_combined"], "bound_over_critical": ts["critical_combined"] / dt_c,
            "estimate": estimate(pattern, eta, built["h_min"]),
            "paper_dt_stable": not joint_patch.grows(uniaxial.DT, eta, pattern),
            "trials": [{"dt": dt, "unstable": bool(u)} for dt, u in trials]})
    print("bisection trials (dt / critical_combined: s stable, U unstable)")
    for r in results:
        seq = " ".join(f"{t['dt'] / r['critical_combined']:.4f}{'U' if t['unstable'] else 's'}" for t in r["trials"])
        print(f"  {r['pattern']:8s} eta {r['damping']:6g}: {seq}")
    print()
    print(harness.markdown_table(
        ["pattern", "eta [Pa s]", "triangles", "joints", "h_min [mm]", "measured dt_c [s]", "critical_joints [s]",
         "critical_combined [s]", "bound / dt_c", "notes' estimate [s]", "paper's 1.5e-8 s"],
        [[r["pattern"], f"{r['damping']:g}", r["triangles"], r["joints"], f"{r['h_min'] * 1e3:.4f}",
          f"{r['critical_dt']:.4e}", f"{r['critical_joints']:.4e}", f"{r['critical_combined']:.4e}",
          f"{r['bound_over_critical']:.3f}", "-" if r["estimate"] is None else f"{r['estimate']:.3e}",
          "stable" if r["paper_dt_stable"] else "UNSTABLE"] for r in results]))
    path = harness.write_json(os.path.join(args.out, "joint_time_step.json"), {
        "benchmark": "joint_time_step", "command": harness.command_line(), "quick": args.quick,
        "configuration": f"fdem.cases.joint_patch: {joint_patch.CELLS} x {joint_patch.CELLS} h patch, h = "
                         f"{joint_patch.H:.6g} m, {joint_patch.STEPS} steps per trial, growth {joint_patch.GROWTH:g}",
        "machine": info, "total_wall_s": time.perf_counter() - t_all, "results": results})
    print(f"\nwrote {path} ({time.perf_counter() - t_all:.0f} s)")


if __name__ == "__main__":
    main()
