# SPDX-License-Identifier: GPL-2.0-or-later
"""Meshes that cost what the physics needs (issue 20, item 3): the 4.1 rock mass and the 4.2 Vaiont
slide at the paper's element size, meshed without and with the mesher's bounds (the cases'
``bounds=True``: fdem.mesh.polygon's min_angle / min_edge), their element counts, worst elements,
geometry deviation and fdem.time_steps() against the paper's dt, and short runs of each.

    scripts/yade-fdem --python scripts/bench/mesh_bounds.py [--quick] [--out DIR]

Each scene runs for SIMULATED[scene] seconds (--quick: a third, too short to show the bounded
Vaiont slide's instability at 2e-4 s, which takes ~0.1 s to grow) at dt = each of FACTORS x the
paper's dt, the engines' time-step checks off (the paper's dt is above the unbounded meshes'
critical steps), and, when the case caps the paper's dt, at the capped step too (at most
MAX_STEPS steps). A run is unstable if an engine stops it (an inverted element), a value turns
non-finite, or the ledger total + dissipated - boundary work drifts by more than DRIFT of the
run's energy scale (the largest kinetic + strain + contact energy, boundary work and change of
the potential energy). Writes DIR/mesh_bounds.json (default results/bench).
"""
import math
import os
import time

import numpy as np

import fdem
from fdem import harness
from fdem.cases import rock_mass, vaiont

FACTORS = (1.0, 0.875)
SIMULATED = {"rock_mass_collapse": 0.0105, "vaiont": 0.12}  # 1500 and 600 steps of the paper's dt
MAX_STEPS = 900  # the bounded Vaiont scene capped to 1.44e-4 s: its whole 0.12 s
DRIFT = 0.05
SCENES = {"rock_mass_collapse": (rock_mass, {"mu": 0.3}), "vaiont": (vaiont, {})}


def _run(steps):
    """Run ``steps`` steps; (reason it went unstable or None, ledger drift relative to the energy scale)."""
    ledger, scale, g0 = [], [0.0], [None]

    def sample():
        e = fdem.energy()
        if g0[0] is None:
            g0[0] = e["gravity"]
        ledger.append(e["total"] + e["dissipated"] - e["boundary_work"])
        scale[0] = max(scale[0], e["kinetic"] + e["strain"] + e["contact"] + abs(e["boundary_work"]) + abs(e["gravity"] - g0[0]))

    reason = None
    try:
        fdem.run(1)
        sample()
        fdem.run(steps - 1, max(1, steps // 30), sample)
    except RuntimeError as e:
        reason = str(e).split(": the")[0][:160]
    drift = float(np.max(np.abs(np.array(ledger) - ledger[0]))) / scale[0] if ledger and scale[0] else math.nan
    if reason is None and not math.isfinite(drift):
        reason = "non-finite energy"
    elif reason is None and drift > DRIFT:
        reason = f"ledger drift {drift:.2g} of the energy scale"
    return reason, drift


def trial(name, bounds, duration):
    from yade import O
    case, options = SCENES[name]
    t0 = time.perf_counter()
    scene = case.build(bounds=bounds, **options)
    build_s = time.perf_counter() - t0
    out = {"scene": name, "bounds": bounds, "triangles": scene.info["triangles"], "paper_triangles": case.PAPER_TRIANGLES,
           "paper_dt": case.DT, "dt": scene.dt, "capped": scene.capped, "time_steps": scene.info["time_steps"],
           "mesh_quality": scene.info.get("mesh_quality"), "build_s": build_s, "runs": []}
    dts = [(f"{f:g} x paper dt", f * case.DT) for f in FACTORS] + ([("case dt (capped)", scene.dt)] if scene.capped else [])
    for k, (label, dt) in enumerate(dts):
        if k:
            case.build(bounds=bounds, **options)
        fdem.engine("mesh_step").checkTimeStep = False
        O.dt = dt
        steps = math.ceil(duration / dt)
        if label.startswith("case"):
            steps = min(MAX_STEPS, steps)
        t0 = time.perf_counter()
        reason, drift = _run(steps)
        out["runs"].append({"run": label, "dt": dt, "steps": steps, "simulated_s": steps * dt, "unstable": reason is not None,
                            "reason": reason, "drift_rel": drift, "wall_s": time.perf_counter() - t0})
    return out


def _quality(r, key):
    """The worst ``key`` of a bounded scene's mesh reports ('-' without bounds)."""
    q = r["mesh_quality"]
    if q is None:
        return "-"
    if "slide" in q:  # vaiont: the slide's and the base's reports
        return f"{min(p[key] for p in q.values()):.3g}"
    return f"{q['min_edge'] / rock_mass.SIZE:.3g}" if key == "min_edge_ratio" else f"{q[key]:.3g}"


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    args = harness.parse_args(p)
    t0 = time.perf_counter()
    results = []
    for name in SCENES:
        for bounds in (False, True):
            r = trial(name, bounds, SIMULATED[name] / (3 if args.quick else 1))
            results.append(r)
            ts = r["time_steps"]
            print(f"{name} bounds={bounds}: {r['triangles']} triangles (paper {r['paper_triangles']}), case dt {r['dt']:.4g} s"
                  f"{' (capped)' if r['capped'] else ''}, recommended {ts['recommended']:.4g} s ({ts['binding']})", flush=True)
            for run in r["runs"]:
                verdict = "UNSTABLE: " + run["reason"] if run["unstable"] else f"stable (drift {run['drift_rel']:.2g})"
                print(f"    {run['run']:18s} dt {run['dt']:.4g} s, {run['steps']} steps ({run['simulated_s']:.3g} s): {verdict}",
                      flush=True)
    keys = ("fem", "dem", "critical_elements", "critical_contact", "recommended")
    print()
    print(harness.markdown_table(
        ["scene", "bounds", "triangles", "min edge / h", "min angle [deg]"] + [f"paper dt / {k}" for k in keys]
        + ["binding", "case dt [s]"] + [f"at {f:g} x paper dt" for f in FACTORS],
        [[r["scene"], str(r["bounds"]), str(r["triangles"]), _quality(r, "min_edge_ratio"), _quality(r, "min_angle")]
         + [f"{r['paper_dt'] / r['time_steps'][k]:.2f}" for k in keys]
         + [r["time_steps"]["binding"], f"{r['dt']:.4g}" + (" (capped)" if r["capped"] else "")]
         + ["UNSTABLE" if run["unstable"] else f"stable ({run['drift_rel']:.1g})" for run in r["runs"][:len(FACTORS)]]
         for r in results]))
    path = harness.write_json(os.path.join(args.out, "mesh_bounds.json"),
                              {"factors": FACTORS, "simulated_s": SIMULATED, "max_steps": MAX_STEPS, "drift_threshold": DRIFT,
                               "results": results, "wall_s": time.perf_counter() - t0, "command": harness.command_line(),
                               "machine": harness.machine_info()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
