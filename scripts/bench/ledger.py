# SPDX-License-Identifier: GPL-2.0-or-later
"""The energy ledger of issue 21's scenes (fdem.cases.ledger) at dt = 'auto', /2, /4.

    scripts/yade-fdem --python scripts/bench/ledger.py [--quick] [--out DIR] [--variants a,b,...] [--substeps 1,8]

For each variant and step, the largest |C(t) - C(0)| over the run, C = total + dissipated -
boundary_work (fdem.energy(), sampled every step), relative to the larger of the initial kinetic
energy E0 and the fracture work at the end (the joints start from rest), and the booked friction
and fracture works at the end (J/m). Variants: collision (energy contact,
friction 0.5, fracture), collision_munjiza, collision_nojoints (friction 0.5), collision_frictionless
(fracture), collision_elastic (no joints, frictionless), joint_I and joint_II (one joint to failure),
drop (friction 0.3), drop_frictionless.
--substeps k,...: each run also with the bodies in contact on a clock of dt/k (FDemMeshStep.substeps),
with its CPU time.
--quick: dt = 'auto' and /2 only. Writes DIR/ledger.json (default results/bench).
"""
import os
import time

import fdem
from fdem import harness
from fdem.cases import ledger as cases
from yade import O

VARIANTS = {
    "collision": lambda dt: cases.build_collision("energy/variational", dt),
    "collision_munjiza": lambda dt: cases.build_collision("munjiza", dt),
    "collision_nojoints": lambda dt: cases.build_collision("energy/variational", dt, joints=False),
    "collision_frictionless": lambda dt: cases.build_collision("energy/variational", dt, friction=0.0),
    "collision_elastic": lambda dt: cases.build_collision("energy/variational", dt, friction=0.0, joints=False),
    "joint_I": lambda dt: cases.build_joint("I", "energy/variational", dt),
    "joint_II": lambda dt: cases.build_joint("II", "energy/variational", dt),
    "drop": lambda dt: cases.build_drop("energy/variational", dt),
    "drop_frictionless": lambda dt: cases.build_drop("energy/variational", dt, friction=0.0),
}


def conserved(e):
    return e["total"] + e["dissipated"] - e["boundary_work"]


def measure(variant, factor, substeps=1):
    scene = VARIANTS[variant](1.0 / factor)
    fdem.engine("mesh_step").substeps = substeps
    fdem.run(1)  # the ledger of t = 0 (the contact laws have run once)
    e0 = fdem.energy()
    c0, k0 = conserved(e0), e0["kinetic"]
    worst = [0.0]

    def sample():
        worst[0] = max(worst[0], abs(conserved(fdem.energy()) - c0))

    with harness.Stopwatch() as w:
        fdem.run(scene.info["steps"], every=1, callback=sample)
    e = fdem.energy()
    ref = max(k0, e["fracture"])  # the joint starts from rest: its fracture work
    broken = sum(1 for b in O.bodies if b and hasattr(b.shape, "broken") and b.shape.broken)
    return {"variant": variant, "dt_factor": 1.0 / factor, "substeps": substeps, "dt": O.dt, "steps": scene.info["steps"],
            "ledger": worst[0] / ref, "final": (conserved(e) - c0) / ref, "E_ref": ref, "friction": e["friction"],
            "fracture": e["fracture"], "viscous": e["dissipated"] - e["friction"] - e["fracture"] + e["handover"],
            "handover": e["handover"], "broken": broken, "cpu_s": w.cpu}


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--variants", default=",".join(VARIANTS))
    p.add_argument("--substeps", default="1", help="comma-separated FDemMeshStep.substeps values (default 1)")
    args = harness.parse_args(p)
    factors = (1, 2) if args.quick else (1, 2, 4)
    substeps = [int(k) for k in args.substeps.split(",")]
    t0 = time.perf_counter()
    results = []
    for v in args.variants.split(","):
        if v not in VARIANTS:
            raise SystemExit(f"unknown variant {v!r}; choose from {', '.join(VARIANTS)}")
        for k in substeps:
            for f in factors:
                r = measure(v, f, k)
                results.append(r)
                print(f"{v} dt/{f} substeps {k}: ledger {r['ledger']:.3e} of E_ref (final {r['final']:+.3e}), friction {r['friction']:.4e}, "
                      f"fracture {r['fracture']:.4e} J/m, {r['broken']} broken, {r['cpu_s']:.2f} s CPU", flush=True)
    print()
    rows = []
    for v, k in dict.fromkeys((r["variant"], r["substeps"]) for r in results):
        by = {round(1 / r["dt_factor"]): r for r in results if r["variant"] == v and r["substeps"] == k}
        rows.append([v, k] + [f"{by[f]['ledger']:.2e} ({by[f]['cpu_s']:.2f} s)" if f in by else "-" for f in (1, 2, 4)])
    print(harness.markdown_table(["variant", "substeps", "auto dt (CPU)", "dt/2", "dt/4"], rows))
    path = harness.write_json(os.path.join(args.out, "ledger.json"), {
        "benchmark": "ledger", "command": harness.command_line(), "quick": args.quick,
        "machine": harness.machine_info(), "total_wall_s": time.perf_counter() - t0, "results": results})
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
