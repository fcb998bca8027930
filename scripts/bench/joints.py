# SPDX-License-Identifier: GPL-2.0-or-later
"""Throughput of the cohesive joints and the step split of the uniaxial compression test.

    scripts/yade-fdem scripts/bench/joints.py [--quick] [--out DIR] [--sizes L/h,...]
        [--threads 1,2] [--seconds S] [--repeats R] [--models energy/paper,munjiza]

For each L/h (default 10, 20, 30; --quick: 10, 20), model and thread count, one worker process
(``scripts/yade-fdem -jT`` on this script with ``--worker``) builds :func:`fdem.cases.uniaxial.build`
(the paper's dt, plates at 0.5 m/s), loads it for PRELOAD_STRAIN of nominal strain (the plates
in contact, the specimen stressed, no joint broken yet), then times it with
:func:`fdem.harness.bench.measure` twice: as built ('vertex rule': pairs of elements that share only
a vertex of the original mesh whose joints are all intact take no contact), and with the specimen's
``FDemMesh.vertexRule`` off ('no rule': those pairs are contact candidates every step). Reported: joint-steps/s of FDemMeshJoints
(joints x calls / its time), ms/step, the step split (elements: FDemMeshStep; joints:
FDemMeshJoints; contact: FDemMeshContact; YADE's loop: collider, Newton and the rest), the element
pairs in FDemMeshContact's Verlet lists ('interactions') and in contact ('real').

Writes DIR/joints.json (default results/bench) and prints markdown tables.
"""
import argparse
import os
import sys
import time

from fdem import harness
from fdem.cases import uniaxial
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
FULL_SIZES = (10, 20, 30)
QUICK_SIZES = (10, 20)
SPEED = 0.5
PRELOAD_STRAIN = 1e-3
WARMUP_STEPS = 5


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "comma-separated L/h (default 10,20,30; --quick: 10,20)")
    bench.add_timing_options(p)
    p.add_argument("--models", default="energy/paper,munjiza", help="comma-separated contact models")
    p.add_argument("--model", help=argparse.SUPPRESS)
    return bench.parse_bench_args(bench.add_worker_options(p), argv)


def _split(m):
    by_class = {}
    for e in m["engines"]:
        by_class[e["class"]] = by_class.get(e["class"], 0.0) + (e["share"] or 0.0)
    elements = by_class.pop("FDemMeshStep", 0.0)
    joints = by_class.pop("FDemMeshJoints", 0.0)
    contact = by_class.pop("FDemMeshContact", 0.0)
    return {"elements": elements, "joints": joints, "contact": contact, "yade_loop": sum(by_class.values())}


def _case(target_s, probe_s, repeats, n_joints):
    from fdem.arrays import element_pair_counts
    m = bench.measure(target_s, probe_s, repeats, WARMUP_STEPS)[0]
    j = bench.engine_entry(m, "FDemMeshJoints")
    real, candidates = element_pair_counts()
    return {**m, "split": _split(m), "joint_steps_per_s": n_joints * j["count"] / j["time_s"] if j["time_s"] else None,
            "interactions": candidates, "real_interactions": real}


def worker(a):
    import fdem
    from yade import O
    target, probe = bench.run_lengths(a.seconds, a.quick)
    scene = uniaxial.build(a.model, L_over_h=a.size, plate_speed=SPEED)
    steps = int(PRELOAD_STRAIN * uniaxial.HEIGHT / (2 * SPEED * O.dt))
    fdem.run(steps)
    rec = {"L_over_h": a.size, "model": a.model, "threads": O.numThreads, "triangles": scene.info["triangles"],
           "joints": scene.info["joints"], "dt": O.dt, "preload_steps": steps,
           "broken": int(fdem.fracture.joints_engine().brokenJoints)}
    rec["rule"] = _case(target, probe, a.repeats, scene.info["joints"])
    for b in O.bodies:
        if b is not None and getattr(b.shape, "jointCount", 0) > 0:
            b.shape.vertexRule = False
    rec["no_rule"] = _case(target, probe, a.repeats, scene.info["joints"])
    bench.emit(rec)


def _row(rec, key):
    c = rec[key]
    s = c["split"]
    return [rec["L_over_h"], f"{rec['triangles']:,}", f"{rec['joints']:,}", rec["model"], rec["threads"],
            "vertex rule" if key == "rule" else "no rule", f"{c['step_s'] * 1e3:.3f}",
            harness.fmt_rate(c["joint_steps_per_s"]), harness.fmt_pct(s["elements"]), harness.fmt_pct(s["joints"]),
            harness.fmt_pct(s["contact"]), harness.fmt_pct(s["yade_loop"]), f"{c['interactions']:,}",
            f"{c['real_interactions']:,}"]


def parent(a):
    sizes = bench.parse_counts(a.sizes, QUICK_SIZES if a.quick else FULL_SIZES)
    model_list = [m for m in a.models.split(",") if m]
    info = harness.machine_info()
    extra = ["--out", a.out, "--repeats", a.repeats] + (["--quick"] if a.quick else []) \
        + (["--seconds", a.seconds] if a.seconds else [])
    records = []
    t_all = time.perf_counter()
    for n in sizes:
        for model in model_list:
            for j in a.threads:
                rec = bench.run_worker(SCRIPT, ["--worker", "--size", n, "--model", model, *extra], j, timeout=1800)
                records.append(rec)
                print(f"L/h {n} {model} threads {j}: {rec['rule']['step_s'] * 1e3:.3f} ms/step with the vertex rule, "
                      f"{rec['no_rule']['step_s'] * 1e3:.3f} without, "
                      f"{harness.fmt_rate(rec['rule']['joint_steps_per_s'])} joint-steps/s ({rec['worker_wall_s']:.1f} s)",
                      flush=True)
    table = harness.markdown_table(
        ["L/h", "triangles", "joints", "model", "threads", "contact rule", "ms/step", "joint-steps/s", "elements",
         "joints", "contact", "YADE loop", "element pairs listed", "in contact"],
        [_row(r, k) for r in records for k in ("rule", "no_rule")])
    out, path = bench.write_results(
        a.out, "joints", "joint-steps/s and the uniaxial-compression step split, with and without the vertex rule",
        {"quick": a.quick, "repeats": a.repeats, "sizes": sizes, "threads": a.threads, "models": model_list,
         "seconds": a.seconds, "plate_speed": SPEED, "preload_strain": PRELOAD_STRAIN}, info, t_all, records)
    print()
    print(table)
    print(f"\nbest of {a.repeats} timed runs; split from one more run with O.timingEnabled; "
          f"load = see joints.json ({info['nproc']} CPUs)")
    print(f"\nwrote {path} ({info['cpu_model']}, {info['nproc']} CPUs, {out['total_wall_s']:.0f} s)")


def main(argv):
    a = _args(argv)
    bench.dispatch(a, worker, parent)


bench.run_script(main)
