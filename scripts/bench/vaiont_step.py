# SPDX-License-Identifier: GPL-2.0-or-later
"""What one step of the Vaiont scene (paper 4.2, fdem.cases.vaiont) costs, where it goes, and what
the 30 s run would take: the time-step bounds that cap the paper's dt, the contact pairs, each
engine's share, and the wall time of 30 s against a target of minutes.

    scripts/yade-fdem [-jN] scripts/bench/vaiont_step.py [--quick] [--out DIR] [--mesh M] [--seconds S]

Builds the case at element size 4.2 m x M (default 1: 9074 rock triangles, the pieces of one group
body; --quick: M = 4),
steps WARMUP steps from rest (the slide's first settling on its base), then times it with
:func:`fdem.harness.bench.measure` (the fastest of two runs of ~S s with timing off, one more with
``O.timingEnabled`` for the engine shares) and reports the stepping thread's CPU time per step
too (the cost on an unloaded core with one thread). YADE's -j sets the OpenMP threads. Writes
DIR/vaiont_step.json (default results/bench) and prints a markdown table.
"""
import os
import time

from fdem import harness
from fdem.cases import vaiont
from fdem.harness import bench

WARMUP = 200
TARGET_WALL_S = 600.0  # "in minutes": ten


def main():
    p = harness.parser(__doc__.split("\n\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--mesh", type=float, help="element size factor (default 1; --quick: 4)")
    p.add_argument("--seconds", type=float, default=3.0, help="target length of each timed run [s] (default 3)")
    a = harness.parse_args(p)
    mesh = a.mesh if a.mesh is not None else (4.0 if a.quick else 1.0)
    if not mesh > 0 or not a.seconds > 0:
        raise SystemExit(f"--mesh {mesh} and --seconds {a.seconds} must be > 0")
    import fdem
    from fdem.arrays import element_pair_counts, meshes
    from yade import O

    t = time.perf_counter()
    scene = vaiont.build(mesh=mesh)
    build_s = time.perf_counter() - t
    fdem.run(WARMUP)
    real, candidates = element_pair_counts()  # element pairs: in contact, in the Verlet lists
    record = bench.measure(a.seconds, min(0.5, a.seconds / 4), repeats=2, warmup=0)[0]
    # the stepping thread's CPU time: what a step costs whatever the machine's load (all of it
    # with one thread; with more, the other threads' share is not in it)
    cpu = fdem.run(record["steps"]).cpu / record["steps"]
    steps_30 = vaiont.DURATION / scene.dt
    steps_paper = vaiont.DURATION / vaiont.DT
    wall_30 = steps_30 * record["step_s"]
    info = scene.info
    out = {"benchmark": "vaiont_step", "command": harness.command_line(), "mesh": mesh, "threads": O.numThreads,
           "triangles": info["triangles"], "base_triangles": info["base_triangles"],
           "nodes": sum(len(m.shape.pos) for m in meshes()),
           "build_s": build_s, "warmup_steps": WARMUP, "dt": scene.dt, "dt_paper": vaiont.DT, "capped": scene.capped,
           "time_steps": info["time_steps"], "real_pairs": real, "interactions": candidates,
           "steps_30s": steps_30, "steps_30s_paper_dt": steps_paper, "wall_30s_s": wall_30,
           "step_s_for_target": TARGET_WALL_S / steps_30, "speedup_for_target": wall_30 / TARGET_WALL_S,
           "speedup_for_target_at_paper_dt": steps_paper * record["step_s"] / TARGET_WALL_S,
           "cpu_step_s": cpu, "wall_30s_cpu_s": steps_30 * cpu, **record, "machine": harness.machine_info()}
    harness.write_json(os.path.join(a.out, "vaiont_step.json"), out)
    ts = info["time_steps"]
    rows = [["triangles (+ base)", f"{info['triangles']} (+ {info['base_triangles']})"],
            ["OpenMP threads", O.numThreads],
            ["dt [s]", f"{scene.dt:.3g} (paper {vaiont.DT:g}{', capped' if scene.capped else ''})"],
            ["critical steps: contact, elements [s]", f"{ts['critical_contact']:.3g}, {ts['critical_elements']:.3g}"],
            ["real contact pairs / candidates", f"{real} / {candidates}"],
            ["ms per step: wall, CPU of the stepping thread", f"{1e3 * record['step_s']:.3g}, {1e3 * cpu:.3g}"]]
    rows += [[f"  {e['name']}", f"{100 * e['share']:.1f} %"] for e in record["engines"] if e["share"]]
    rows += [["steps for 30 s (at the paper's dt)", f"{steps_30:.4g} ({steps_paper:.4g})"],
             ["wall for 30 s (at the CPU time per step)", f"{wall_30 / 3600:.3g} h ({steps_30 * cpu / 3600:.3g} h)"],
             [f"speed-up for {TARGET_WALL_S / 60:g} min (at the paper's dt)",
              f"{out['speedup_for_target']:.3g} x ({out['speedup_for_target_at_paper_dt']:.3g} x)"]]
    print(harness.markdown_table(["quantity", "value"], rows))


if __name__ == "__main__":
    main()
