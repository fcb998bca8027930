# SPDX-License-Identifier: GPL-2.0-or-later
"""Throughput of the FDEM elasticity step, against YADE's stock sphere scene on the same machine.

    scripts/yade-fdem scripts/bench/elasticity.py [--quick] [--out DIR] [--sizes N,N,...]
        [--threads 1,2] [--seconds S] [--repeats R] [--collide-every K] [--collider-probe K,R]

For each size N (triangles; default 1e3, 1e4, 1e5) and thread count, one worker process
(``scripts/yade-fdem -jT`` on this script with ``--worker``; OpenMP threads are fixed at YADE's
start) builds and times

* FDEM: the grid of :func:`fdem.cases.grid.build` (a structured 'diagonal' rectangle of N
  triangles, 1 mm cells, no contact, ``O.dt = fdem.stable_dt()``) with :func:`fdem.cases.grid.stretch`'s
  velocity field (0.1 m/s at the edges), so the elements carry stress, and optionally a uniform
  drift that makes the collider re-run about every K steps (``--collide-every``, default 0: none).
  Reported: triangle-steps/s of the whole engine loop, and each engine's share of the loop from
  ``O.timingEnabled`` (FDemMeshStep, collider, NewtonIntegrator).
* spheres: N stock spheres on the simple cubic grid of :func:`fdem.cases.grid.build_spheres`
  (touching, bottom layer fixed, gravity, YADE's standard engine list). Reported: body-steps/s.

Timing (:func:`fdem.harness.bench.measure`, every step by :func:`fdem.run`): a few warm-up steps (with a drift: past the collider's first re-run, which is slow),
probes of doubling length to size the run to ``--seconds`` (default 2 s, 0.5 s with
``--quick``), ``--repeats`` (default 2) timed runs with
``O.timingEnabled = False`` (the fastest gives the throughput: the machine may be shared), then
one more of the same length with timing on (the engine shares). Build times
(mesh, add_body, engines(), stable_dt(), first step) are reported too.

Collider probe (``--collider-probe K,R``, first thread count only): the cost of R collider
re-runs, one every K steps, for the FDEM body drifting by verletDist every K steps, and as many
drifting stock spheres on a plane grid with 0.1 r gaps (:func:`fdem.cases.grid.build_sphere_plane`).

The parent's own ``-j`` does not matter: the workers get ``--threads``.

Writes DIR/elasticity.json (default results/bench) and prints markdown tables.
"""
import os
import sys
import time

from fdem import harness
from fdem.cases import grid
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
FULL_SIZES = (1000, 10000, 100000)
QUICK_SIZES = (1000, 10000)
WARMUP_STEPS = 5


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "comma-separated triangle (= sphere) counts (default "
                                                      "1e3,1e4,1e5; --quick: 1e3,1e4, shorter runs)")
    bench.add_timing_options(p)
    p.add_argument("--collide-every", type=int, default=0,
                   help="in the throughput runs, the FDEM nodes drift so that the collider re-runs about every "
                        "K steps (default 0: no drift, no re-runs)")
    p.add_argument("--collider-probe", metavar="K,R",
                   help="collider re-run probe (first thread count only): R re-runs, one every K steps; "
                        "default 50,8 (quick: 50,4); 0 to skip")
    p.add_argument("--no-spheres", action="store_true", help="skip the sphere reference")
    return bench.parse_bench_args(bench.add_worker_options(p), argv)


# --- worker: the measurements -------------------------------------------------------------------------
def _measure(target_s, probe_s, bodies_per_step, repeats, warmup=WARMUP_STEPS):
    """:func:`bench.measure` (warm-up, sized run, ``repeats`` timed runs with timing off: the best
    gives the rate; one more with ``O.timingEnabled``: the engine shares), with the rates of
    ``bodies_per_step`` (best and median run). Returns a dict."""
    def rates(m):
        return {"rate": bodies_per_step * m["steps"] / m["wall_s"],
                "rate_median": bodies_per_step * m["steps"] / bench.median_wall(m)}

    return bench.measure(target_s, probe_s, repeats, warmup, rates=rates)[0]


def _drift(collider, every):
    """The velocity [m/s] that covers the collider's verletDist in ``every`` steps (0: none)."""
    from yade import O

    return collider.verletDist / (every * O.dt) if every > 0 else 0.0


def fdem_case(triangles, target_s, probe_s, repeats, collide_every):
    import fdem
    from yade import O

    scene = grid.build(triangles)
    build = scene.info["build"]
    collider = fdem.engine("collider")
    drift = _drift(collider, collide_every)
    t = time.perf_counter()
    grid.stretch(scene["grid"], drift)
    build["set_velocity_s"] = time.perf_counter() - t
    bench.timed_step(build)
    build["total_s"] = sum(build.values())

    # With a drift, warm up past the collider's first re-run, which costs several times the later
    # ones (with stock spheres too).
    n = scene.info["triangles"]
    m = _measure(target_s, probe_s, n, repeats, WARMUP_STEPS + (collide_every + 1 if collide_every else 0))
    el = bench.engine_entry(m, "FDemMeshStep")
    col = bench.engine_entry(m, "InsertionSortCollider")
    return {
        "scene": "fdem",
        "triangles": n,
        "nodes": scene.info["nodes"],
        "bodies": len(O.bodies),
        "grid": scene.info["grid"],
        "dt": O.dt,
        "drift_velocity": drift,
        "verlet_dist": collider.verletDist,
        "build": build,
        **m,
        "elasticity_share": el["share"],
        "elasticity_ns_per_triangle": el["per_call_s"] / n * 1e9 if el["per_call_s"] else None,
        "collider_share": col["share"],
        "collider_runs": col["count"],
        "collider_per_run_s": col["per_call_s"],
        "min_jacobian": fdem.engine("mesh_step").minJacobian,
    }


def _collider_reruns(collider, every, reruns):
    """Advance ``reruns`` chunks of ``every`` steps (timing on) and return the collider's time
    [s] in each chunk (one re-run per chunk when the drift is tuned to ``every``)."""
    import fdem
    from yade import O

    costs, counts = [], []
    last = [collider.execTime, collider.execCount]

    def chunk_done():
        costs.append((collider.execTime - last[0]) * 1e-9)
        counts.append(collider.execCount - last[1])
        last[:] = [collider.execTime, collider.execCount]

    O.timingEnabled = True
    fdem.run(chunks=[every] * reruns, callback=chunk_done)
    O.timingEnabled = False
    return costs, counts


def _summary(costs, bodies):
    s = sorted(costs)
    return {"per_rerun_s": costs, "median_s": s[len(s) // 2], "max_s": s[-1],
            "median_us_per_body": s[len(s) // 2] / bodies * 1e6}


def collider_probe(triangles, every, reruns):
    """Cost of InsertionSortCollider re-runs: the FDEM body drifting by verletDist every ``every``
    steps, and a stock reference of as many spheres on a plane grid
    with 0.1 r gaps (no contact, swept bounds overlapping the neighbours') drifting alike (same verletDist and dt). The first re-run after the
    initial sort is left out (it is slow for all three)."""
    import fdem
    from yade import O

    out = {"every": every, "reruns": reruns}
    scene = grid.build(triangles)
    collider = fdem.engine("collider")
    grid.stretch(scene["grid"], _drift(collider, every))
    fdem.run(every + 2)  # the first step and the first re-run
    costs, counts = _collider_reruns(collider, every, reruns)
    out["fdem"] = {"bodies": len(O.bodies), "collider_runs": counts, **_summary(costs, len(O.bodies))}
    n, dt, verlet = len(O.bodies), O.dt, collider.verletDist

    grid.build_sphere_plane(n, verlet, dt, verlet / (every * dt))
    collider = fdem.engine("collider")
    fdem.run(every + 2)  # the first step and the first re-run
    costs, counts = _collider_reruns(collider, every, reruns)
    out["spheres"] = {"bodies": len(O.bodies), "collider_runs": counts, "interactions": len(O.interactions),
                      **_summary(costs, len(O.bodies))}
    return out


def sphere_case(count, target_s, probe_s, repeats):
    from yade import O

    info = grid.build_spheres(count)
    build = info["build"]
    bench.timed_step(build)
    build["total_s"] = sum(build.values())
    m = _measure(target_s, probe_s, len(O.bodies), repeats)
    return {
        "scene": "spheres",
        "bodies": len(O.bodies),
        "grid": info["grid"],
        "dt": O.dt,
        "build": build,
        **m,
        "interactions": len(O.interactions),
        "real_interactions": O.interactions.countReal(),
    }


def worker(a):
    from yade import O

    target, probe = bench.run_lengths(a.seconds, a.quick)
    rec = {"size": a.size, "threads": O.numThreads,
           "fdem": fdem_case(a.size, target, probe, a.repeats, a.collide_every)}
    if not a.no_spheres:
        rec["spheres"] = sphere_case(a.size, target, probe, a.repeats)
    if a.collider_probe:
        every, reruns = (int(v) for v in a.collider_probe.split(","))
        rec["collider_probe"] = collider_probe(a.size, every, reruns)
    bench.emit(rec)


# --- parent: launch, collect, report ------------------------------------------------------------------
def _row(rec):
    f, s = rec["fdem"], rec.get("spheres")
    return [
        f"{f['triangles']:,}", rec["threads"], harness.fmt_rate(f["rate"]), harness.fmt_pct(f["elasticity_share"]),
        harness.fmt_rate(s["rate"]) if s else "-", f"{f['rate'] / s['rate']:.2f}" if s else "-",
    ]


def _detail_row(rec):
    f, s = rec["fdem"], rec.get("spheres")
    b = f["build"]
    newton = bench.engine_entry(f, "NewtonIntegrator")
    return [
        f"{f['triangles']:,}", rec["threads"], f"{f['step_s'] * 1e3:.3f}", f"{f['elasticity_ns_per_triangle']:.0f}",
        harness.fmt_pct(newton["share"]), harness.fmt_pct(f["collider_share"]),
        f"{f['collider_runs']}" + (f" x {f['collider_per_run_s'] * 1e3:.1f} ms" if f["collider_runs"] else ""),
        f"{b['mesh_s'] * 1e3:.1f}", f"{b['add_body_s']:.2f}", f"{b['engines_s']:.2f}", f"{b['stable_dt_s']:.2f}",
        f"{b['first_step_s']:.3f}", f"{s['build']['total_s']:.2f}" if s else "-",
        f"{s['step_s'] * 1e3:.3f}" if s else "-", f"{rec['loadavg'][0]:.1f}",
    ]


def report(records):
    main = harness.markdown_table(
        ["triangles", "threads", "triangle-steps/s", "FDemMeshStep share", "sphere body-steps/s", "ratio FDEM/sphere"],
        [_row(r) for r in records])
    detail = harness.markdown_table(
        ["triangles", "threads", "FDEM ms/step", "elasticity ns/tri", "Newton share", "collider share",
         "collider runs", "mesh ms", "add_body s", "engines() s", "stable_dt s", "1st step s", "sphere build s",
         "sphere ms/step", "load"],
        [_detail_row(r) for r in records])
    probes = [r for r in records if "collider_probe" in r]
    collider = harness.markdown_table(
        ["triangles", "threads", "FDEM bodies", "FDEM ms/re-run", "max", "spheres ms/re-run", "max", "FDEM us/body",
         "spheres us/body"],
        [_probe_row(r) for r in probes]) if probes else None
    return main, detail, collider


def _probe_row(rec):
    p = rec["collider_probe"]
    f, s = p["fdem"], p["spheres"]
    ms = lambda x: f"{x * 1e3:.1f}"  # noqa: E731
    return [f"{rec['fdem']['triangles']:,}", rec["threads"], f"{f['bodies']:,}", ms(f["median_s"]), ms(f["max_s"]),
            ms(s["median_s"]), ms(s["max_s"]),
            f"{f['median_us_per_body']:.2f}", f"{s['median_us_per_body']:.2f}"]


def parent(a):
    sizes = bench.parse_counts(a.sizes, QUICK_SIZES if a.quick else FULL_SIZES)
    threads = a.threads
    info = harness.machine_info()
    extra = ["--out", a.out]
    if a.quick:
        extra.append("--quick")
    if a.seconds:
        extra += ["--seconds", a.seconds]
    if a.no_spheres:
        extra.append("--no-spheres")
    extra += ["--collide-every", a.collide_every, "--repeats", a.repeats]
    probe = a.collider_probe or ("50,4" if a.quick else "50,8")
    probe = None if probe.strip() == "0" else probe
    if probe:
        every, reruns = (int(v) for v in probe.split(","))
        if every < 1 or reruns < 1:
            raise SystemExit("--collider-probe K,R needs K >= 1 and R >= 1")
    records = []
    t_all = time.perf_counter()
    for n in sizes:
        for j in threads:
            args = ["--worker", "--size", n, *extra] + (["--collider-probe", probe] if probe and j == threads[0] else [])
            rec = bench.run_worker(SCRIPT, args, j, timeout=1800)
            records.append(rec)
            f = rec["fdem"]
            print(f"size {n:>7} threads {j}: FDEM {harness.fmt_rate(f['rate'])} triangle-steps/s"
                  + (f", spheres {harness.fmt_rate(rec['spheres']['rate'])} body-steps/s" if "spheres" in rec else "")
                  + f" ({rec['worker_wall_s']:.1f} s)", flush=True)
    main, detail, collider = report(records)
    out, path = bench.write_results(
        a.out, "elasticity",
        "triangle-steps/s of the FDEM elasticity-only engine loop (no contact) vs YADE sphere body-steps/s",
        {"quick": a.quick, "repeats": a.repeats, "sizes": sizes, "threads": threads, "seconds": a.seconds,
         "collide_every": a.collide_every, "collider_probe": probe, "spheres": not a.no_spheres},
        info, t_all, records)
    print()
    print(main)
    print()
    print(detail)
    drift = (f"FDEM nodes drift so that the collider re-runs about every {a.collide_every} steps"
             if a.collide_every else "FDEM body still but for a small stretch (no collider re-runs)")
    print(f"\n{drift}; best of {a.repeats} timed runs; shares from one more run with O.timingEnabled; "
          f"load = 1-min load average after each worker ({info['nproc']} CPUs)")
    if collider:
        every, reruns = probe.split(",")
        print(f"\nCollider re-runs (median and max of {reruns}, one every {every} steps, the first after the "
              "initial sort left out; the same body count of stock spheres on a plane grid with 0.1 r gaps "
              "(no contact, overlapping swept bounds) as reference):\n")
        print(collider)
    print(f"\nwrote {path} ({info['cpu_model']}, {info['nproc']} CPUs, {out['total_wall_s']:.0f} s)")


def main(argv):
    a = _args(argv)
    if a.collide_every < 0:
        raise SystemExit("--collide-every must be >= 0")
    bench.dispatch(a, worker, parent)


bench.run_script(main)
