# SPDX-License-Identifier: GPL-2.0-or-later
"""Stability measured: each paper scene (its --quick form) run at dt = 0.5, 1, 1.5, 2, 3 x the
recommended step of fdem.time_steps(), against the bounds it estimates.

    scripts/yade-fdem --python scripts/bench/dt_sweep.py [--quick] [--out DIR] [--scenes NAME,...]
        [--factors F,...] [--adaptive]

Each trial builds the scene, sets O.dt = factor x recommended with the engines' time-step checks
off (FDemMeshStep, FDemMeshJoints: they would refuse a step above their bound before it could go
unstable), and runs the same simulated time, STEPS steps of the recommended dt (--quick: a third).
A trial is unstable if an engine stops it (an inverted element, a contained contact pair), a value
turns non-finite, or the ledger total + dissipated - boundary work drifts by more than DRIFT of the
run's energy scale (the largest kinetic + strain + contact + joint energy, plus the boundary work
and the change of the potential energy); a stable run drifts by 1e-3 of it or less. Printed: the
table of trials and per scene the first unstable factor against recommended, critical_elements,
critical_contact, critical_combined and critical_linearised (the current state's linearised step: at
the start, and its smallest value over LINEARISED_SAMPLES states along each stable trial, with the
contacts and compressions the run made). --adaptive: each trial takes factor x the linearised step
re-evaluated along the run instead (fdem.adaptive_time_step(safety=factor), which turns the engines'
checks off itself), printed with its mean, smallest and largest step. Each trial's wall time counts
its time steps and the adaptive step's evaluations, not this script's samples. Writes DIR/dt_sweep.json (default results/bench).
"""
import math
import os
import time

import numpy as np

import fdem
from fdem import harness
from fdem.cases import brazilian, collision, incline, rock_mass, uniaxial, vaiont

FACTORS = (0.5, 1.0, 1.5, 2.0, 3.0)
STEPS = 3000
SAMPLES = 60
LINEARISED_SAMPLES = 10  # of the SAMPLES, how many also take critical_linearised
DRIFT = 0.05
#: the paper scenes as their --quick scripts build them
SCENES = {
    "block_collision": lambda: collision.build("energy/paper", gap=1e-6),  # touching within ~100 steps
    "incline_sliding": lambda: incline.build("energy/paper", mu=0.2),
    "uniaxial_compression": lambda: uniaxial.build("energy/paper", L_over_h=10, plate_speed=0.5),
    "brazilian_disc": lambda: brazilian.build("energy/paper", D_over_h=12, plate_speed=0.5),
    "rock_mass_collapse": lambda: rock_mass.build(mu=0.3, mesh=1.0 / rock_mass.SIZE),
    "vaiont": lambda: vaiont.build(mesh=4.0),
}


def _checks_off():
    """The engines' time-step checks off (the elements' and the joints')."""
    fdem.engine("mesh_step").checkTimeStep = False
    try:
        fdem.fracture.joints_engine().checkTimeStep = False
    except (RuntimeError, AttributeError):  # no fracturable body
        pass


def trial(name, factor, steps, adaptive=False):
    """One run of scene ``name`` at ``factor`` x its recommended step (``adaptive``: at ``factor`` x
    the linearised step re-evaluated along the run, fdem.adaptive_time_step) for the simulated time of
    ``steps`` recommended steps: its bounds and verdict."""
    from yade import O
    SCENES[name]()
    t0 = time.perf_counter()
    bounds = fdem.time_steps()
    end = steps * bounds["recommended"]
    if adaptive:
        fdem.adaptive_time_step(safety=factor)
    else:
        _checks_off()
        O.dt = factor * bounds["recommended"]
    n = int(round(steps / factor))
    ledger, scale, g0, reason, linearised, dts = [], [0.0], [None], None, [], [O.dt]
    t0s = [t0]

    def sample():  # its time is left out of the trial's wall time
        ts = time.perf_counter()
        _sample()
        t0s[0] += time.perf_counter() - ts

    def _sample():
        if not adaptive and len(ledger) % (SAMPLES // LINEARISED_SAMPLES) == 0:
            linearised.append(fdem.time_steps(linearised=True)["critical_linearised"])
        dts.append(O.dt)
        e = fdem.energy()
        if g0[0] is None:
            g0[0] = e["gravity"]
        ledger.append(e["total"] + e["dissipated"] - e["boundary_work"])
        scale[0] = max(scale[0], e["kinetic"] + e["strain"] + e["contact"] + e["joint"] + abs(e["boundary_work"])
                       + abs(e["gravity"] - g0[0]))

    try:
        fdem.run(1)
        sample()
        if adaptive:  # to the same simulated time, in chunks of a SAMPLES-th of it at the recommended step
            while O.time < end * (1 - 1e-12):
                fdem.run(max(1, min(steps // SAMPLES, math.ceil((end - O.time) / O.dt))))
                sample()
        else:
            fdem.run(n - 1, max(1, n // SAMPLES), sample)
    except RuntimeError as e:
        reason = str(e).split(": the")[0][:160]  # the engine's message up to its advice
    drift = float(np.max(np.abs(np.array(ledger) - ledger[0]))) if ledger else math.nan
    if reason is None and not (math.isfinite(drift) and math.isfinite(scale[0])):
        reason = "non-finite energy"
    elif reason is None and drift > DRIFT * scale[0]:
        reason = f"ledger drift {drift / scale[0]:.2g} of the energy scale"
    wall = time.perf_counter() - t0s[0]
    if reason is None and not adaptive:  # and the state the trial ends in
        linearised.append(fdem.time_steps(linearised=True)["critical_linearised"])
    return {"factor": factor, "dt": O.time / max(O.iter, 1) if adaptive else O.dt, "steps": O.iter if adaptive else n,
            "dt_min": min(dts), "dt_max": max(dts), "adaptive": adaptive, "wall_s": wall,
            "drift_rel": drift / scale[0] if scale[0] else math.nan,
            "unstable": reason is not None, "reason": reason, "bounds": bounds,
            "linearised_min": min(linearised) if reason is None and linearised else math.nan}


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--scenes", help="comma-separated scene names (default all: " + ",".join(SCENES) + ")")
    p.add_argument("--factors", default=",".join(f"{f:g}" for f in FACTORS),
                   help="comma-separated multiples of the recommended step (default %(default)s); "
                        "with --adaptive, the fractions of the linearised step taken")
    p.add_argument("--adaptive", action="store_true",
                   help="each trial re-evaluates its step along the run (fdem.adaptive_time_step(safety=factor))")
    args = harness.parse_args(p)
    try:
        factors = sorted(float(f) for f in args.factors.split(","))
    except ValueError:
        raise SystemExit(f"--factors: {args.factors!r} is not a comma-separated list of numbers") from None
    if not factors or factors[0] <= 0:
        raise SystemExit(f"--factors: {args.factors!r} must be positive numbers")
    names = args.scenes.split(",") if args.scenes else list(SCENES)
    bad = [n for n in names if n not in SCENES]
    if bad:
        raise SystemExit(f"--scenes: unknown scene {bad[0]!r}; choose from {', '.join(SCENES)}")
    steps = STEPS // 3 if args.quick else STEPS
    t0 = time.perf_counter()
    results = []
    for name in names:
        trials = [trial(name, f, steps, args.adaptive) for f in factors]
        for t in trials:
            ratio = (f" (mean {t['dt'] / t['bounds']['recommended']:.2f} x rec., {t['dt_min'] / t['bounds']['recommended']:.2f}"
                     f"-{t['dt_max'] / t['bounds']['recommended']:.2f})") if args.adaptive else ""
            print(f"{name:22s} x{t['factor']:<4g} dt {t['dt']:.3e} s{ratio}, {t['steps']:6d} steps, {t['wall_s']:.2f} s wall: "
                  f"{'UNSTABLE: ' + t['reason'] if t['unstable'] else 'stable'} (drift {t['drift_rel']:.2g})", flush=True)
        b = trials[0]["bounds"]
        first = next((t["factor"] for t in trials if t["unstable"]), None)
        along = [t["linearised_min"] for t in trials if not t["unstable"]]
        results.append({"scene": name, "first_unstable_factor": first, "recommended": b["recommended"],
                        "linearised_min": min(along) if along else None,
                        "binding": b["binding"], "bounds": {k: v for k, v in b.items() if k != "binding"},
                        "trials": [{k: v for k, v in t.items() if k != "bounds"} for t in trials]})
    print()
    print(harness.markdown_table(
        ["scene", "recommended [s]", "binding", "critical_elements / rec.", "critical_contact / rec.",
         "critical_combined / rec.", "critical_linearised / rec.", "smallest along the runs / rec.", "first unstable factor"],
        [[r["scene"], f"{r['recommended']:.3e}", r["binding"]]
         + [f"{r['bounds'][k] / r['recommended']:.2f}" if k in r["bounds"] else "-"
            for k in ("critical_elements", "critical_contact", "critical_combined", "critical_linearised")]
         + [f"{r['linearised_min'] / r['recommended']:.2f}" if r["linearised_min"] else "-"]
         + [f"{r['first_unstable_factor']:g}" if r["first_unstable_factor"] else f"> {factors[-1]:g}"] for r in results]))
    path = harness.write_json(os.path.join(args.out, "dt_sweep.json"),
                              {"factors": factors, "adaptive": args.adaptive, "steps": steps, "drift_threshold": DRIFT, "results": results,
                               "wall_s": time.perf_counter() - t0, "command": harness.command_line(),
                               "machine": harness.machine_info()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
