# SPDX-License-Identifier: GPL-2.0-or-later
"""Throughput of the FDEM elasticity step, against YADE's stock sphere scene on the same machine.

    scripts/yade-fdem scripts/bench/elasticity.py [--quick] [--out DIR] [--sizes N,N,...]
        [--threads 1,2] [--seconds S] [--repeats R] [--collide-every K] [--collider-probe K,R]

For each size N (triangles; default 1e3, 1e4, 1e5) and thread count, one worker process
(``scripts/yade-fdem -jT`` on this script with ``--worker``; OpenMP threads are fixed at YADE's
start) builds and times

* FDEM: a structured 'diagonal' rectangle of N triangles (1 mm cells; E = 30 GPa, nu = 0.25,
  rho = 2700), ``fdem.engines(track_energy=False)``, ``O.dt = fdem.stable_dt()``. The nodes get
  a small stretching velocity field (0.1 m/s at the edges), so the elements carry stress, and
  optionally a uniform drift that makes the collider re-run about every K steps
  (``--collide-every``, default 0: none). Reported: triangle-steps/s of the whole engine loop,
  and each engine's share of the loop from ``O.timingEnabled`` (FDemElasticity, collider,
  NewtonIntegrator).
* spheres: N spheres (r = 1 mm, FrictMat) on a simple cubic grid of touching spheres, bottom layer
  fixed, gravity -9.81 z, YADE's standard engine list (InsertionSortCollider with its default
  verletDist, Ig2_Sphere_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys,
  Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator), ``O.dt = 0.5 PWaveTimeStep()``.
  Reported: body-steps/s.

Timing: a few warm-up steps (with a drift: past the collider's first re-run, which is slow),
probes of doubling length to size the run to ``--seconds`` (default 2 s, 0.5 s with
``--quick``), ``--repeats`` (default 2) timed runs with
``O.timingEnabled = False`` (the fastest gives the throughput: the machine may be shared), then
one more of the same length with timing on (the engine shares). Build times
(mesh, add_body, engines(), stable_dt(), first step) are reported too.

Collider probe (``--collider-probe K,R``, first thread count only): the cost of R collider
re-runs, one every K steps, for the FDEM body drifting by verletDist every K steps, the same
without node bounds (Bo1_FDemNode_Aabb dropped), and as many drifting stock spheres on a plane
grid with 0.1 r gaps (no contacts; their swept bounds overlap the neighbours', as the elements' do).

The parent's own ``-j`` does not matter: the workers get ``--threads``.

Writes DIR/elasticity.json (default results/bench) and prints markdown tables.
"""
import math
import os
import sys
import time

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
sys.path.insert(0, os.path.dirname(SCRIPT))
import _common  # noqa: E402

FULL_SIZES = (1000, 10000, 100000)
QUICK_SIZES = (1000, 10000)
CELL = 1e-3  # FDEM cell size and sphere radius [m]
WARMUP_STEPS = 5


def _args(argv):
    p = _common.bench_parser("elasticity.py", __doc__.split("\n\n")[0], "only 1e3 and 1e4 triangles, shorter runs",
                             "comma-separated triangle (= sphere) counts")
    _common.add_timing_options(p)
    p.add_argument("--collide-every", type=int, default=0,
                   help="in the throughput runs, the FDEM nodes drift so that the collider re-runs about every "
                        "K steps (default 0: no drift, no re-runs)")
    p.add_argument("--collider-probe", metavar="K,R",
                   help="collider re-run probe (first thread count only): R re-runs, one every K steps; "
                        "default 50,8 (quick: 50,4); 0 to skip")
    p.add_argument("--no-spheres", action="store_true", help="skip the sphere reference")
    return _common.add_worker_options(p).parse_args(argv)


# --- sizes ------------------------------------------------------------------------------------------
def _near_factor(n, target):
    """The divisor of n closest to ``target`` from below (1 at worst)."""
    for d in range(max(1, int(round(target))), 0, -1):
        if n % d == 0:
            return d
    return 1


def fdem_grid(triangles):
    """(nx, ny) cells of a 'diagonal' rectangle with 2 nx ny = ``triangles`` (rounded up to even)."""
    cells = max(1, (triangles + 1) // 2)
    ny = _near_factor(cells, math.sqrt(cells))
    return cells // ny, ny


def sphere_grid(count):
    """(nx, ny, nz) with nx ny nz = ``count``, as near a cube as the factors allow (nz smallest)."""
    nz = _near_factor(count, count ** (1 / 3))
    ny = _near_factor(count // nz, math.sqrt(count // nz))
    return count // nz // ny, ny, nz


# --- worker: the measurements -------------------------------------------------------------------------
def _measure(target_s, probe_s, bodies_per_step, repeats, warmup=WARMUP_STEPS):
    """:func:`_common.measure` (warm-up, sized run, ``repeats`` timed runs with timing off: the best
    gives the rate; one more with ``O.timingEnabled``: the engine shares), with the rates of
    ``bodies_per_step`` (best and median run). Returns a dict."""
    def rates(m):
        return {"rate": bodies_per_step * m["steps"] / m["wall_s"],
                "rate_median": bodies_per_step * m["steps"] / _common.median_wall(m)}

    return _common.measure(target_s, probe_s, repeats, warmup, rates=rates)[0]


def _build_fdem(triangles, node_bounds=True):
    """A still 'diagonal' rectangle of ``triangles`` elements with the standard engines; returns
    (mesh, body, collider, build times). ``node_bounds=False`` drops Bo1_FDemNode_Aabb from the
    collider (a variant for the collider probe; the nodes then have no bounds)."""
    import fdem
    from yade import O
    from yade.wrapper import Bo1_FDemNode_Aabb

    O.reset()
    nx, ny = fdem_grid(triangles)
    build = {}
    t = time.perf_counter()
    mesh = fdem.mesh.rectangle(nx * CELL, ny * CELL, CELL, pattern="diagonal")
    build["mesh_s"] = time.perf_counter() - t
    mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    t = time.perf_counter()
    body = fdem.add_body(mesh, mat)
    build["add_body_s"] = time.perf_counter() - t
    t = time.perf_counter()
    O.engines = fdem.engines(track_energy=False)
    build["engines_s"] = time.perf_counter() - t
    t = time.perf_counter()
    O.dt = fdem.stable_dt()
    build["stable_dt_s"] = time.perf_counter() - t
    collider = [e for e in O.engines if type(e).__name__ == "InsertionSortCollider"][0]
    if not node_bounds:
        disp = collider.boundDispatcher
        disp.functors = [f for f in disp.functors if not isinstance(f, Bo1_FDemNode_Aabb)]
    return mesh, body, collider, build


def _set_fdem_velocity(body, drift, stretch=0.1):
    """Node velocities: a uniform drift along x plus a stretching field of ``stretch`` m/s at the
    edges, so the elements carry (small, growing) strain."""
    import numpy as np
    from yade import O

    ref = body.reference_nodes
    centre = ref.mean(axis=0)
    half = np.maximum(np.abs(ref - centre).max(axis=0), 1e-30)
    for i, (x, y) in zip(body.node_ids, ref):
        O.bodies[int(i)].state.vel = (drift + stretch * (x - centre[0]) / half[0], stretch * (y - centre[1]) / half[1], 0)


def _drift(collider, every):
    """The velocity [m/s] that covers the collider's verletDist in ``every`` steps (0: none)."""
    from yade import O

    return collider.verletDist / (every * O.dt) if every > 0 else 0.0


def fdem_case(triangles, target_s, probe_s, repeats, collide_every):
    from yade import O

    mesh, body, collider, build = _build_fdem(triangles)
    drift = _drift(collider, collide_every)
    t = time.perf_counter()
    _set_fdem_velocity(body, drift)
    build["set_velocity_s"] = time.perf_counter() - t
    _common.timed_step(build)
    build["total_s"] = sum(build.values())

    # With a drift, warm up past the collider's first re-run, which costs several times the later
    # ones (with stock spheres too).
    m = _measure(target_s, probe_s, len(mesh.triangles), repeats,
                 WARMUP_STEPS + (collide_every + 1 if collide_every else 0))
    el = _common.engine(m, "FDemElasticity")
    col = _common.engine(m, "InsertionSortCollider")
    return {
        "scene": "fdem",
        "triangles": int(len(mesh.triangles)),
        "nodes": int(len(mesh.nodes)),
        "bodies": len(O.bodies),
        "grid": list(fdem_grid(triangles)),
        "dt": O.dt,
        "drift_velocity": drift,
        "verlet_dist": collider.verletDist,
        "build": build,
        **m,
        "elasticity_share": el["share"],
        "elasticity_ns_per_triangle": el["per_call_s"] / len(mesh.triangles) * 1e9 if el["per_call_s"] else None,
        "collider_share": col["share"],
        "collider_runs": col["count"],
        "collider_per_run_s": col["per_call_s"],
        "min_jacobian": [e for e in O.engines if type(e).__name__ == "FDemElasticity"][0].minJacobian,
    }


def _collider_reruns(collider, every, reruns):
    """Advance ``reruns`` chunks of ``every`` steps (timing on) and return the collider's time
    [s] in each chunk (one re-run per chunk when the drift is tuned to ``every``)."""
    from yade import O

    O.timingEnabled = True
    costs, counts = [], []
    for _ in range(reruns):
        t0, c0 = collider.execTime, collider.execCount
        _common.timed_run(every)
        costs.append((collider.execTime - t0) * 1e-9)
        counts.append(collider.execCount - c0)
    O.timingEnabled = False
    return costs, counts


def _summary(costs, bodies):
    s = sorted(costs)
    return {"per_rerun_s": costs, "median_s": s[len(s) // 2], "max_s": s[-1],
            "median_us_per_body": s[len(s) // 2] / bodies * 1e6}


def collider_probe(triangles, every, reruns):
    """Cost of InsertionSortCollider re-runs: the FDEM body drifting by verletDist every ``every``
    steps, with and without node bounds, and a stock reference of as many spheres on a plane grid
    with 0.1 r gaps (no contact, swept bounds overlapping the neighbours') drifting alike (same verletDist and dt). The first re-run after the
    initial sort is left out (it is slow for all three)."""
    from yade import O, utils
    from yade.wrapper import (Bo1_Sphere_Aabb, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
                              InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                              NewtonIntegrator)

    out = {"every": every, "reruns": reruns}
    for key, node_bounds in (("fdem", True), ("fdem_no_node_bounds", False)):
        mesh, body, collider, _ = _build_fdem(triangles, node_bounds)
        _set_fdem_velocity(body, _drift(collider, every))
        O.step()
        _common.timed_run(every + 1)  # the first re-run
        costs, counts = _collider_reruns(collider, every, reruns)
        out[key] = {"bodies": len(O.bodies), "collider_runs": counts, **_summary(costs, len(O.bodies))}
    n, dt, verlet = len(O.bodies), O.dt, collider.verletDist

    O.reset()
    side = int(math.ceil(math.sqrt(n)))
    mat = FrictMat(young=1e8, poisson=0.3, density=2600)
    O.materials.append(mat)
    # 0.1 r gaps: the swept bounds overlap the 8 neighbours' (as the elements' do), no contact.
    ids = O.bodies.append([utils.sphere((2.1 * CELL * (k % side), 2.1 * CELL * (k // side), 0), CELL, material=mat)
                           for k in range(n)])
    collider = InsertionSortCollider([Bo1_Sphere_Aabb()], verletDist=verlet)
    O.engines = [ForceResetter(), collider,
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 NewtonIntegrator()]
    O.dt = dt
    v = _drift(collider, every)
    for i in ids:
        O.bodies[i].state.vel = (v, 0, 0)
    O.step()
    _common.timed_run(every + 1)
    costs, counts = _collider_reruns(collider, every, reruns)
    out["spheres"] = {"bodies": len(O.bodies), "collider_runs": counts, "interactions": len(O.interactions),
                      **_summary(costs, len(O.bodies))}
    return out


def sphere_case(count, target_s, probe_s, repeats):
    from yade import O, utils
    from yade.wrapper import (Bo1_Sphere_Aabb, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
                              InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                              NewtonIntegrator)

    O.reset()
    nx, ny, nz = sphere_grid(count)
    r = CELL
    t = time.perf_counter()
    mat = FrictMat(young=1e8, poisson=0.3, density=2600, frictionAngle=0.5)
    O.materials.append(mat)
    O.bodies.append([utils.sphere((2 * r * i, 2 * r * j, 2 * r * k + r), r, material=mat, fixed=(k == 0))
                     for i in range(nx) for j in range(ny) for k in range(nz)])
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(gravity=(0, 0, -9.81)),
    ]
    O.dt = 0.5 * utils.PWaveTimeStep()
    build = {"bodies_s": time.perf_counter() - t}
    _common.timed_step(build)
    build["total_s"] = sum(build.values())
    m = _measure(target_s, probe_s, len(O.bodies), repeats)
    return {
        "scene": "spheres",
        "bodies": len(O.bodies),
        "grid": [nx, ny, nz],
        "dt": O.dt,
        "build": build,
        **m,
        "interactions": len(O.interactions),
        "real_interactions": O.interactions.countReal(),
    }


def worker(a):
    from yade import O

    target, probe = _common.run_lengths(a.seconds, a.quick)
    rec = {"size": a.size, "threads": O.numThreads,
           "fdem": fdem_case(a.size, target, probe, a.repeats, a.collide_every)}
    if not a.no_spheres:
        rec["spheres"] = sphere_case(a.size, target, probe, a.repeats)
    if a.collider_probe:
        every, reruns = (int(v) for v in a.collider_probe.split(","))
        rec["collider_probe"] = collider_probe(a.size, every, reruns)
    _common.emit(rec)


# --- parent: launch, collect, report ------------------------------------------------------------------
def _row(rec):
    f, s = rec["fdem"], rec.get("spheres")
    return [
        f"{f['triangles']:,}", rec["threads"], _common.fmt_rate(f["rate"]), _common.fmt_pct(f["elasticity_share"]),
        _common.fmt_rate(s["rate"]) if s else "-", f"{f['rate'] / s['rate']:.2f}" if s else "-",
    ]


def _detail_row(rec):
    f, s = rec["fdem"], rec.get("spheres")
    b = f["build"]
    newton = _common.engine(f, "NewtonIntegrator")
    return [
        f"{f['triangles']:,}", rec["threads"], f"{f['step_s'] * 1e3:.3f}", f"{f['elasticity_ns_per_triangle']:.0f}",
        _common.fmt_pct(newton["share"]), _common.fmt_pct(f["collider_share"]),
        f"{f['collider_runs']}" + (f" x {f['collider_per_run_s'] * 1e3:.1f} ms" if f["collider_runs"] else ""),
        f"{b['mesh_s'] * 1e3:.1f}", f"{b['add_body_s']:.2f}", f"{b['engines_s']:.2f}", f"{b['stable_dt_s']:.2f}",
        f"{b['first_step_s']:.3f}", f"{s['build']['total_s']:.2f}" if s else "-",
        f"{s['step_s'] * 1e3:.3f}" if s else "-", f"{rec['loadavg'][0]:.1f}",
    ]


def report(records):
    main = _common.markdown_table(
        ["triangles", "threads", "triangle-steps/s", "FDemElasticity share", "sphere body-steps/s", "ratio FDEM/sphere"],
        [_row(r) for r in records])
    detail = _common.markdown_table(
        ["triangles", "threads", "FDEM ms/step", "elasticity ns/tri", "Newton share", "collider share",
         "collider runs", "mesh ms", "add_body s", "engines() s", "stable_dt s", "1st step s", "sphere build s",
         "sphere ms/step", "load"],
        [_detail_row(r) for r in records])
    probes = [r for r in records if "collider_probe" in r]
    collider = _common.markdown_table(
        ["triangles", "threads", "FDEM bodies", "FDEM ms/re-run", "max", "no node bounds ms/re-run", "max",
         "spheres ms/re-run", "max", "FDEM us/body", "spheres us/body"],
        [_probe_row(r) for r in probes]) if probes else None
    return main, detail, collider


def _probe_row(rec):
    p = rec["collider_probe"]
    f, nn, s = p["fdem"], p["fdem_no_node_bounds"], p["spheres"]
    ms = lambda x: f"{x * 1e3:.1f}"  # noqa: E731
    return [f"{rec['fdem']['triangles']:,}", rec["threads"], f"{f['bodies']:,}", ms(f["median_s"]), ms(f["max_s"]),
            ms(nn["median_s"]), ms(nn["max_s"]), ms(s["median_s"]), ms(s["max_s"]),
            f"{f['median_us_per_body']:.2f}", f"{s['median_us_per_body']:.2f}"]


def parent(a):
    sizes = _common.parse_counts(a.sizes, QUICK_SIZES if a.quick else FULL_SIZES)
    threads = [int(t) for t in a.threads.split(",")]
    info = _common.machine_info()
    extra = []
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
            rec = _common.run_worker(SCRIPT, args, j, timeout=1800)
            records.append(rec)
            f = rec["fdem"]
            print(f"size {n:>7} threads {j}: FDEM {_common.fmt_rate(f['rate'])} triangle-steps/s"
                  + (f", spheres {_common.fmt_rate(rec['spheres']['rate'])} body-steps/s" if "spheres" in rec else "")
                  + f" ({rec['worker_wall_s']:.1f} s)", flush=True)
    main, detail, collider = report(records)
    out, path = _common.write_results(
        a.out, "elasticity",
        "triangle-steps/s of the FDEM elasticity-only engine loop (no contact) vs YADE sphere body-steps/s", SCRIPT,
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
    _common.dispatch(a, worker, parent)


_common.run_script(main)
