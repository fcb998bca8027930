# SPDX-License-Identifier: GPL-2.0-or-later
"""Whole-step throughput of a pile of touching deformable FDEM blocks with the energy-conserving
contact, against a pile of YADE's stock spheres on the same machine.

    scripts/yade-fdem scripts/bench/contact_scene.py [--quick] [--out DIR] [--sizes N,N,...]
        [--threads 1,2] [--rows R] [--cells K] [--contact-elements all|boundary]
        [--distributions paper,variational] [--seconds S] [--repeats R] [--settle-max K]
        [--settle-seconds S] [--munjiza] [--no-spheres] [--no-kernel]

For each size N (blocks; default 1e2, 1e3, 1e4; --quick: 1e2; 6250 and 62500 blocks are 1e5 and
1e6 triangles) and thread count, one worker
process (``scripts/yade-fdem -jT`` on this script with ``--worker``; OpenMP threads are fixed at
YADE's start) builds, settles and times

* FDEM: the brick pile of :mod:`fdem.cases.pile` (``pile.build('energy/paper', ...)``: N blocks
  of K x K 'cross' cells, default K = 2, in R rows, default min(20, round(sqrt N)), in running bond
  in a fixed container, pre-strained to gravity equilibrium; ``dt = fdem.stable_dt()``;
  ``--contact-elements`` as :func:`fdem.add_body`'s, default 'all': with K = 2 every triangle has
  a node on its block's boundary, so 'boundary' drops bounds only from K = 3 on). The blocks are
  the pieces of one group body (:func:`fdem.add_group`), the container three more bodies; real
  pairs are FDemMeshContact's element pairs in contact, candidates the element pairs of its Verlet
  lists (:func:`fdem.arrays.element_pair_counts`).
  Settling: NewtonIntegrator damping 0.5 and the energy ledger on, in chunks of 100 steps until
  the kinetic energy is below 1e-4 of (strain + contact) energy and the real-pair count changed by
  less than 0.2 % over the chunk (at least 200 steps, at most ``--settle-max`` steps or
  ``--settle-seconds``; ``--settle-max 0``: no settling, for the largest piles); then damping 0
  (fdem.engines' default) and the ledger off for the timed
  runs. Both distributions (``--distributions``) are timed one after the other on the same settled
  scene (the law's ``variational`` flag is switched).
* Munjiza (``--munjiza``): the same pile built again with ``pile.build('munjiza', ...)``, settled
  and timed the same way in the same worker (distribution 'munjiza' in the tables): the per-step
  cost of the two contacts in one scene, on the same machine and load, with their engine shares
  and kernel estimates, from which the uniaxial test's r_effi is explained.
* spheres: the stock-sphere pile of :func:`fdem.cases.pile.build_spheres` (the same R x N/R
  running bond of spheres r = A/2 between three stock walls, YADE's standard engine list),
  settled until utils.unbalancedForce() < 0.01 and a stable real-pair count.

Reported per case: contact-steps/s (real contact pairs x steps / wall s, the real count the mean
of its values before and after the timed runs), triangle-steps/s (all elements, the fixed
container's included), block-steps/s, ms per step, real and candidate (potential + real) pairs,
each engine's share of the loop from ``O.timingEnabled`` (FDemMeshContact, collider,
FDemMeshStep, NewtonIntegrator; the spheres' InteractionLoop), collider runs per 1000 steps (InsertionSortCollider.numAction
over all timed runs), the law's containedPairs per step (pairs with S > 0 but grad S = 0,
given no force: in this pile, round-off slivers where block corners meet), and the memory: the
worker's VmRSS after the timed runs less its VmRSS before the pile was built, per triangle
(bodies, shapes, bounds, interactions, contact tables and the Python side of the scene; nothing
else is built in between; the sphere pile comes after), and in brackets the same right after the
build, before the first step (the bodies alone: no bounds, collider arrays or contact tables yet); for the spheres
contact-steps/s and body-steps/s, and the FDEM/sphere ratios. Timing (:func:`fdem.harness.bench.measure`,
every step by :func:`fdem.run`): 5 warm-up steps, probes of doubling length to size the run to
``--seconds`` (default 2 s, 0.5 s with ``--quick``), ``--repeats`` (default 2) timed runs with
``O.timingEnabled = False`` (the fastest gives the rate: the machine may be shared), then one more
of the same length with timing on (the engine shares).

Kernel estimate (``--no-kernel`` to skip): up to 20000 of the scene's element pairs in contact (from
the contact tables) and as many candidates are handed, as they stand after the timed runs, to the
stand-alone kernels of ``_fdem_kernels`` (``overlap_benchmark``, one thread, no YADE). The Verlet
lists themselves are not exposed: the candidates sampled are element pairs of each table whose
boxes, enlarged by the collider's verletDist, overlap (of different pieces inside the group), drawn
in proportion to each table's candidatePairs, whose sum is the count used. The narrow phase on the
candidates ('screened': the separating-line pre-test, then the overlap geometry where it does not
settle the pair; the plain geometry is reported beside it; for Munjiza its separating-axis test)
and geometry + force law on the pairs in contact (for Munjiza the test + law less the test) give an
estimate of what the geometry (every candidate, every step: ``ig2_kernel_s_per_step``) and the law
(the pairs in contact: ``<distribution>_law_kernel_s_per_step``) cost per step, against
FDemMeshContact's measured time ("contact / kernels", the issue's goal <= 2); the rest is its
Verlet lists, the tables and the force accumulation. FDemMeshContact has no timing checkpoints of its own, so this is the only split of
it available.

Scaling: for each thread count, the slope of log(s per step) against log(triangles) over the sizes
(least squares; 1 is linear), with the collider's share of the step at each size.

The parent's own ``-j`` does not matter: the workers get ``--threads``.

Writes DIR/contact_scene.json (default results/bench) and prints markdown tables.
"""
import math
import os
import sys
import time

from fdem import harness
from fdem.cases import pile
from fdem.harness import bench

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem
FULL_SIZES = (100, 1000, 10000)
QUICK_SIZES = (100,)
WARMUP_STEPS = 5
SETTLE_CHUNK = 100
SETTLE_MIN = 200
SETTLE_DAMPING = 0.5  # NewtonIntegrator damping while the FDEM pile settles
KERNEL_PAIRS = 20000


def _args(argv):
    p = bench.bench_parser(__doc__.split("\n\n")[0], "comma-separated block (= sphere) counts (default 1e2,1e3,1e4; "
                                                      "--quick: 1e2, shorter runs)")
    p.add_argument("--rows", type=int, help="rows of the pile (default min(20, round(sqrt N)))")
    p.add_argument("--cells", type=int, default=2, help="cells per block side ('cross' pattern: 4 K^2 triangles)")
    p.add_argument("--contact-elements", default="all", choices=("all", "boundary"),
                   help="triangles with a collider bound (fdem.add_body's contact_elements)")
    p.add_argument("--distributions", default="paper,variational", help="force distributions to time, in order")
    bench.add_timing_options(p)
    p.add_argument("--settle-max", type=int, help="most settling steps (default 3000; quick 1000)")
    p.add_argument("--settle-seconds", type=float, help="most settling wall time per pile [s] (default 300; quick 15)")
    p.add_argument("--munjiza", action="store_true", help="also build, settle and time the pile with Munjiza's contact")
    p.add_argument("--no-spheres", action="store_true", help="skip the sphere reference")
    p.add_argument("--no-kernel", action="store_true", help="skip the stand-alone kernel estimate")
    return bench.parse_bench_args(bench.add_worker_options(p), argv)


# --- worker: measurements -------------------------------------------------------------------------
def _measure(target_s, probe_s, repeats, counters, warmup=WARMUP_STEPS):
    """:func:`bench.measure` (warm-up, sized run, ``repeats`` timed runs with timing off: the best
    gives the rate; one more with ``O.timingEnabled``: the engine shares) with the pair counts.
    ``counters()`` returns (real pairs, candidate pairs, collider runs so far); it is read after the
    warm-up and after the last run. Returns a dict."""
    m, ((real0, cand0, col0), (real1, cand1, col1), total_steps) = bench.measure(
        target_s, probe_s, repeats, warmup, counters, rates=lambda m: {"step_s_median": bench.median_wall(m) / m["steps"]})
    steps, wall = m["steps"], m["wall_s"]
    for e in m["engines"]:
        e["per_step_s"] = e["time_s"] / steps
    real = 0.5 * (real0 + real1)
    m.update({
        "real_pairs": real,
        "real_pairs_before_after": [real0, real1],
        "candidate_pairs": 0.5 * (cand0 + cand1),
        "candidate_pairs_before_after": [cand0, cand1],
        "contact_steps_per_s": real * steps / wall,
        "measured_steps": total_steps,
        "collider_runs": col1 - col0,
        "collider_runs_per_1000_steps": 1000.0 * (col1 - col0) / total_steps if total_steps else None,
    })
    return m


def _share(record, cls):
    e = bench.engine_entry(record, cls)
    return e["share"] if e else None


def _counters(collider, fdem_scene=True):
    """(real pairs, candidate pairs, collider runs so far): the FDEM scene's element pairs in contact
    and in the Verlet lists (:func:`fdem.arrays.element_pair_counts`), or the spheres' interactions."""
    from yade import O

    if fdem_scene:
        from fdem.arrays import element_pair_counts
        return lambda: (*element_pair_counts(), collider.numAction)
    return lambda: (O.interactions.countReal(), len(O.interactions), collider.numAction)


def _settle(max_steps, max_seconds, done):
    """Run chunks of SETTLE_CHUNK steps until ``done()`` (after SETTLE_MIN steps), ``max_steps``
    or ``max_seconds``; returns (steps, wall s, settled?, trace)."""
    import fdem
    from yade import O

    it0, t0, trace = O.iter, time.perf_counter(), []
    settled = False
    while True:
        fdem.run(SETTLE_CHUNK)
        ok, info = done()
        trace.append({"iter": O.iter - it0, **info})
        if ok and O.iter - it0 >= SETTLE_MIN:
            settled = True
            break
        if O.iter - it0 >= max_steps or time.perf_counter() - t0 >= max_seconds:
            break
    return O.iter - it0, time.perf_counter() - t0, settled, trace


def fdem_case(a, target_s, probe_s, model="energy/paper"):
    import fdem
    from yade import O

    rss0 = bench.resident_bytes()
    scene = pile.build(model, blocks=a.size, rows=a.rows, cells=a.cells, contact_elements=a.contact_elements)
    info = dict(scene.info)
    rss_built = bench.resident_bytes()  # the scene's bodies, before the collider made any interaction
    build = info.pop("build")
    collider, newton = fdem.engine("collider"), fdem.engine("newton")
    elastic, law = fdem.engine("mesh_step"), fdem.engine("mesh_contact")
    counters = _counters(collider)
    O.timingEnabled = True  # for the cost of the collider's initial sort
    bench.timed_step(build)
    O.timingEnabled = False
    build["first_collider_run_s"] = collider.execTime * 1e-9
    bench.reset_engine_times()
    build["total_s"] = sum(v for k, v in build.items() if k != "first_collider_run_s")
    real_first = counters()[0]

    # settle
    newton.damping = SETTLE_DAMPING
    last = [real_first]

    def done():
        e = fdem.energy()
        real = counters()[0]
        ratio = e["kinetic"] / max(e["strain"] + e["contact"], 1e-300)
        change = abs(real - last[0]) / max(last[0], 1)
        last[0] = real
        return ratio < 1e-4 and change < 2e-3, {"kinetic_ratio": ratio, "real_pairs": real, "strain_J": e["strain"],
                                                  "contact_J": e["contact"]}

    max_steps = a.settle_max if a.settle_max is not None else (1000 if a.quick else 3000)
    max_seconds = a.settle_seconds if a.settle_seconds else (15.0 if a.quick else 300.0)
    steps, wall, settled, trace = _settle(max_steps, max_seconds, done) if max_steps > 0 else (0, 0.0, False, [])
    newton.damping = 0.0
    elastic.trackEnergy = False
    O.trackEnergy = False
    settle = {"steps": steps, "wall_s": wall, "settled": settled, "final": trace[-1] if trace else None,
              "trace": trace[:: max(1, len(trace) // 10)], "newton_damping": SETTLE_DAMPING,
              "real_pairs_first_step": real_first}

    out = {"scene": "fdem", "model": model, **info, "bodies": len(O.bodies), "dt": O.dt, "verlet_dist": collider.verletDist,
           "build": build, "settle": settle, "cases": [],
           "rss_bytes_per_triangle_built": (rss_built - rss0) / info["triangles"] if rss_built and rss0 else None}
    energy = model != "munjiza"
    contained = lambda: law.containedPairs  # noqa: E731
    for dist in [d.strip() for d in a.distributions.split(",") if d.strip()] if energy else ["munjiza"]:
        if energy:
            law.variational = dist == "variational"
        contained0, iter0 = contained(), O.iter
        m = _measure(target_s, probe_s, a.repeats, counters)
        # pairs with S > 0 but no force direction (grad S = 0), given no force: round-off slivers here
        m["contained_pairs_per_step"] = (contained() - contained0) / max(O.iter - iter0, 1)
        m["distribution"] = dist
        m["triangle_steps_per_s"] = info["triangles"] * m["steps"] / m["wall_s"]
        m["block_steps_per_s"] = info["blocks"] * m["steps"] / m["wall_s"]
        m["min_jacobian"] = elastic.minJacobian
        rss = bench.resident_bytes()
        m["rss_bytes"] = rss
        m["rss_bytes_per_triangle"] = (rss - rss0) / info["triangles"] if rss and rss0 else None
        out["cases"].append(m)
    if not a.no_kernel:
        out["kernel_estimate"] = kernel_estimate(energy, collider.verletDist)
    return out


def _element_xy(shape):
    """(E,3,2) node coordinates of the elements of FDemMesh ``shape``."""
    import numpy as np
    pos = np.frombuffer(shape.getArray("pos"), dtype=np.float64).reshape(-1, 2)
    return pos[np.frombuffer(shape.getArray("triangles"), dtype=np.int32).reshape(-1, 3)]


def _tables():
    """(table, body 1's element xy, body 2's (None: body 1 itself), the FDemMesh of a table inside
    one body (else None)) of every contact table: each interaction of two mesh bodies (body 1 the
    lower id, whose elements are ``elements1``), each group's or fracturable body's ``selfContact``."""
    from yade import O
    from yade.wrapper import FDemMeshPair
    from fdem.arrays import meshes

    out = []
    for I in O.interactions.all(onlyReal=False):
        if isinstance(I.phys, FDemMeshPair):
            lo, hi = sorted((I.id1, I.id2))
            out.append((I.phys, _element_xy(O.bodies[lo].shape), _element_xy(O.bodies[hi].shape), None))
    for b in meshes():
        if b.shape.selfContact:
            out.append((b.shape.selfContact, _element_xy(b.shape), None, b.shape))
    return out


def _candidates(x1, x2, shape, margin, count, rng, chunk_cells=4_000_000):
    """Up to ``count`` element pairs (i, j) of ``x1`` and ``x2`` (or, ``x2`` None, of ``x1`` with
    itself, i < j, of different pieces of group ``shape``) whose boxes enlarged by ``margin``
    overlap, from the elements of ``x1`` in random order."""
    import numpy as np

    same = x2 is None
    x2 = x1 if same else x2
    lo1, hi1 = x1.min(axis=1) - margin, x1.max(axis=1) + margin
    lo2, hi2 = x2.min(axis=1), x2.max(axis=1)
    piece = np.frombuffer(shape.getArray("elementPiece"), dtype=np.int32) if same else None
    order = rng.permutation(len(x1))
    step = max(1, chunk_cells // max(len(x2), 1))
    found = []
    for k in range(0, len(order), step):
        c = order[k:k + step]
        hit = np.all((lo1[c, None] <= hi2[None]) & (hi1[c, None] >= lo2[None]), axis=2)
        if same:
            hit &= c[:, None] < np.arange(len(x2))[None]
            if len(piece):
                hit &= piece[c, None] != piece[None]
        a, b = np.nonzero(hit)
        found.append(np.stack([c[a], b], axis=1))
        if sum(len(f) for f in found) >= count:
            break
    pairs = np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)
    return pairs[:count]


def _sample_pairs(margin, max_pairs, seed=0):
    """The kernels' input: (candidates' contactor and target xy, their count in the Verlet lists,
    contact pairs' xy, their count), each sample at most ``max_pairs`` pairs."""
    import numpy as np

    rng = np.random.default_rng(seed)
    tables = _tables()
    n_cand = sum(t.candidatePairs for t, *_ in tables)
    n_real = sum(len(t.elements1) for t, *_ in tables)
    stride = max(1, int(math.ceil(n_real / max_pairs)))
    Cc, Tc, Cr, Tr = [], [], [], []
    for t, x1, x2, shape in tables:
        if t.candidatePairs:
            pairs = _candidates(x1, x2, shape, margin, int(math.ceil(max_pairs * t.candidatePairs / n_cand)), rng)
            Cc.append(x1[pairs[:, 0]])
            Tc.append((x1 if x2 is None else x2)[pairs[:, 1]])
        e1, e2 = np.asarray(t.elements1, dtype=np.int64), np.asarray(t.elements2, dtype=np.int64)
        Cr.append(x1[e1])
        Tr.append((x1 if x2 is None else x2)[e2])
    empty = np.zeros((0, 3, 2))
    join = lambda xs: np.ascontiguousarray(np.concatenate(xs)) if xs else empty  # noqa: E731
    return join(Cc)[:max_pairs], join(Tc)[:max_pairs], n_cand, join(Cr)[::stride], join(Tr)[::stride], n_real


def _kernel_rate(K, C, T, dist, seconds=0.15):
    """Evaluations per second of ``overlap_benchmark`` (best of 5, each about ``seconds``)."""
    if len(C) == 0:
        return None
    t = time.perf_counter()
    K.overlap_benchmark(C, T, 1, dist)
    once = max(time.perf_counter() - t, 1e-7)
    reps = max(1, int(seconds / once))
    return max(K.overlap_benchmark(C, T, reps, dist) for _ in range(5))


def kernel_estimate(energy, margin, max_pairs=KERNEL_PAIRS):
    """The stand-alone kernels' cost on a sample of the scene's element pairs (see the module notes;
    candidates within ``margin`` [m]), of the energy-conserving contact or (``energy`` False) of
    Munjiza's."""
    import _fdem_kernels as K

    t0 = time.perf_counter()
    Cc, Tc, n_cand, Cr, Tr, n_real = _sample_pairs(margin, max_pairs)
    if not energy:
        test_cand = _kernel_rate(K, Cc, Tc, "overlap-test")
        test_real = _kernel_rate(K, Cr, Tr, "overlap-test")
        full = _kernel_rate(K, Cr, Tr, "munjiza-screened")
        return {"real_pairs": n_real, "candidate_pairs": n_cand, "sampled_candidates": len(Cc), "sampled_real": len(Cr),
                "overlap_test_ns_per_candidate": 1e9 / test_cand if test_cand else None,
                "munjiza_ns_per_real": 1e9 / full if full else None,
                "ig2_kernel_s_per_step": n_cand / test_cand if test_cand else 0.0,
                "munjiza_law_kernel_s_per_step": n_real * (1 / full - 1 / test_real) if full and test_real else 0.0,
                "wall_s": time.perf_counter() - t0}
    geom_cand = _kernel_rate(K, Cc, Tc, "geometry")
    screened_cand = _kernel_rate(K, Cc, Tc, "screened")
    geom_real = _kernel_rate(K, Cr, Tr, "geometry")
    out = {"real_pairs": n_real, "candidate_pairs": n_cand, "sampled_candidates": len(Cc), "sampled_real": len(Cr),
           "geometry_ns_per_candidate": 1e9 / geom_cand if geom_cand else None,
           "screened_ns_per_candidate": 1e9 / screened_cand if screened_cand else None,
           "geometry_ns_per_real": 1e9 / geom_real if geom_real else None}
    geom_step = n_cand / screened_cand if screened_cand else 0.0  # the narrow phase: pre-test, then the geometry
    out["ig2_kernel_s_per_step"] = geom_step
    for dist in ("paper", "variational"):
        full = _kernel_rate(K, Cr, Tr, dist)
        out[f"{dist}_ns_per_real"] = 1e9 / full if full else None
        law = n_real * (1 / full - 1 / geom_real) if full and geom_real else 0.0
        out[f"{dist}_law_kernel_s_per_step"] = law
    out["wall_s"] = time.perf_counter() - t0
    return out


def sphere_case(a, target_s, probe_s):
    import fdem
    from yade import O, utils

    info = pile.build_spheres(a.size, a.rows)
    collider = fdem.engine("collider")
    build = info["build"]
    bench.timed_step(build)
    build["total_s"] = sum(build.values())

    last = [O.interactions.countReal()]

    def done():
        unb = utils.unbalancedForce()
        real = O.interactions.countReal()
        change = abs(real - last[0]) / max(last[0], 1)
        last[0] = real
        return unb < 1e-2 and change < 2e-3, {"unbalanced_force": unb, "real_pairs": real}

    max_steps = a.settle_max if a.settle_max is not None else (1000 if a.quick else 3000)
    max_seconds = a.settle_seconds if a.settle_seconds else (15.0 if a.quick else 300.0)
    steps, wall, settled, trace = _settle(max_steps, max_seconds, done) if max_steps > 0 else (0, 0.0, False, [])
    settle = {"steps": steps, "wall_s": wall, "settled": settled, "final": trace[-1] if trace else None,
              "trace": trace[:: max(1, len(trace) // 10)], "newton_damping": pile.SPHERE_DAMPING}
    m = _measure(target_s, probe_s, a.repeats, _counters(collider, fdem_scene=False))
    return {
        "scene": "spheres",
        "spheres": info["spheres"],
        "bodies": len(O.bodies),
        "rows": info["rows"],
        "columns": info["columns"],
        "dt": O.dt,
        "verlet_dist": collider.verletDist,
        "build": build,
        "settle": settle,
        **m,
        "body_steps_per_s": info["spheres"] * m["steps"] / m["wall_s"],
    }


def worker(a):
    from yade import O

    target, probe = bench.run_lengths(a.seconds, a.quick)
    load0 = os.getloadavg()
    rec = {"size": a.size, "threads": O.numThreads, "loadavg_worker_start": load0,
           "fdem": fdem_case(a, target, probe)}
    if a.munjiza:
        rec["munjiza"] = fdem_case(a, target, probe, "munjiza")
    if not a.no_spheres:
        rec["spheres"] = sphere_case(a, target, probe)
    rec["loadavg_worker_end"] = os.getloadavg()
    bench.emit(rec)


# --- parent: launch, collect, report ------------------------------------------------------------------
def _ratio(x, y):
    return f"{x / y:.2f}" if x and y else "-"


def _piles(rec):
    """The FDEM piles of a worker's record: energy-conserving, then Munjiza's if timed."""
    return [rec[k] for k in ("fdem", "munjiza") if k in rec]


def _cases(rec):
    """(pile, case) of every timed FDEM case of a worker's record."""
    return [(f, c) for f in _piles(rec) for c in f["cases"]]


def _rows(rec):
    s = rec.get("spheres")
    out = []
    for f, c in _cases(rec):
        out.append([
            f"{f['blocks']:,}", rec["threads"], c["distribution"], f"{c['real_pairs']:,.0f}",
            f"{c['candidate_pairs']:,.0f}", harness.fmt_rate(c["contact_steps_per_s"]),
            harness.fmt_rate(c["triangle_steps_per_s"]), f"{c['step_s'] * 1e3:.3f}",
            harness.fmt_rate(c["block_steps_per_s"]),
            harness.fmt_rate(s["contact_steps_per_s"]) if s else "-",
            harness.fmt_rate(s["body_steps_per_s"]) if s else "-",
            _ratio(c["contact_steps_per_s"], s["contact_steps_per_s"] if s else None),
            _ratio(c["block_steps_per_s"], s["body_steps_per_s"] if s else None),
            f"{rec['loadavg'][0]:.1f}",
        ])
    return out


def _detail_rows(rec):
    out = []
    for f, c in _cases(rec):
        k = f.get("kernel_estimate")
        contact_engine, element_engine = "FDemMeshContact", "FDemMeshStep"
        il = bench.engine_entry(c, contact_engine)
        geo = law = over = "-"
        if k and rec["threads"] == 1 and il and il["per_step_s"]:
            kern = k["ig2_kernel_s_per_step"] + k[f"{c['distribution']}_law_kernel_s_per_step"]
            geo = harness.fmt_pct(k["ig2_kernel_s_per_step"] / il["per_step_s"])
            law = harness.fmt_pct(k[f"{c['distribution']}_law_kernel_s_per_step"] / il["per_step_s"])
            over = f"{il['per_step_s'] / kern:.2f}" if kern > 0 else "-"
        elif k:
            geo = f"({k['ig2_kernel_s_per_step'] * 1e3:.2f} ms)"
            law = f"({k[c['distribution'] + '_law_kernel_s_per_step'] * 1e3:.2f} ms)"
        out.append([
            f"{f['blocks']:,}", rec["threads"], c["distribution"],
            harness.fmt_pct(_share(c, contact_engine)), harness.fmt_pct(_share(c, "InsertionSortCollider")),
            harness.fmt_pct(_share(c, element_engine)), harness.fmt_pct(_share(c, "NewtonIntegrator")),
            f"{f['bounded_triangles']:,}/{f['triangles']:,}",
            (f"{c['rss_bytes_per_triangle']:.0f}" if c.get("rss_bytes_per_triangle") else "-")
            + (f" ({f['rss_bytes_per_triangle_built']:.0f})" if f.get("rss_bytes_per_triangle_built") else ""),
            f"{c['collider_runs_per_1000_steps']:.2f}", f"{il['per_step_s'] / c['candidate_pairs'] * 1e9:.0f}" if il else "-",
            geo, law, over, f"{c['steps']}", f"{f['settle']['steps']}" + ("" if f["settle"]["settled"] else " (cut)"),
            f"{f['build']['total_s']:.1f}", f"{f['build']['first_collider_run_s'] * 1e3:.1f}",
            f"{c['real_pairs_before_after'][0]:,}->{c['real_pairs_before_after'][1]:,}",
            f"{c['contained_pairs_per_step']:.1f}",
        ])
    return out


def _sphere_rows(rec):
    s = rec.get("spheres")
    if not s:
        return []
    return [[f"{s['spheres']:,}", rec["threads"], f"{s['real_pairs']:,.0f}", f"{s['candidate_pairs']:,.0f}",
             f"{s['step_s'] * 1e3:.3f}", harness.fmt_pct(_share(s, "InteractionLoop")),
             harness.fmt_pct(_share(s, "InsertionSortCollider")), harness.fmt_pct(_share(s, "NewtonIntegrator")),
             f"{s['collider_runs_per_1000_steps']:.2f}",
             f"{s['settle']['steps']}" + ("" if s["settle"]["settled"] else " (cut)"), f"{s['dt']:.3g}",
             f"{rec['fdem']['dt']:.3g}"]]


def _kernel_rows(rec):
    k = rec["fdem"].get("kernel_estimate")
    if not k or rec["threads"] != rec.get("_first_threads"):
        return []
    f = lambda x: f"{x:.0f}" if x else "-"  # noqa: E731
    return [[f"{rec['fdem']['blocks']:,}", f"{k['candidate_pairs']:,}", f"{k['real_pairs']:,}",
             f(k["geometry_ns_per_candidate"]), f(k["screened_ns_per_candidate"]), f(k["geometry_ns_per_real"]), f(k["paper_ns_per_real"]),
             f(k["variational_ns_per_real"]), f"{k['ig2_kernel_s_per_step'] * 1e3:.3f}",
             f"{k['paper_law_kernel_s_per_step'] * 1e3:.3f}", f"{k['variational_law_kernel_s_per_step'] * 1e3:.3f}"]]


def report(records):
    main = harness.markdown_table(
        ["blocks", "threads", "distribution", "real pairs", "candidates", "contact-steps/s", "triangle-steps/s",
         "ms/step", "block-steps/s", "sphere contact-steps/s", "sphere body-steps/s", "ratio contact", "ratio body",
         "load"],
        [row for r in records for row in _rows(r)])
    detail = harness.markdown_table(
        ["blocks", "threads", "distribution", "contact (FDemMeshContact)", "collider", "elements (FDemMeshStep)", "Newton",
         "bounded/triangles", "RSS bytes/triangle (built)", "collider runs /1000 steps", "contact ns/candidate", "geometry kernel est.", "law kernel est.", "contact / kernels", "timed steps",
         "settle steps", "build s", "1st collider ms", "real pairs before->after", "contained /step"],
        [row for r in records for row in _detail_rows(r)])
    spheres = harness.markdown_table(
        ["spheres", "threads", "real pairs", "candidates", "ms/step", "InteractionLoop", "collider", "Newton",
         "collider runs /1000 steps", "settle steps", "dt s", "FDEM dt s"],
        [row for r in records for row in _sphere_rows(r)])
    krows = [row for r in records for row in _kernel_rows(r)]
    kernel = harness.markdown_table(
        ["blocks", "candidates", "real", "geometry ns/candidate", "screened ns/candidate", "geometry ns/real", "paper ns/real",
         "variational ns/real", "geometry kernel ms/step", "paper law ms/step", "variational law ms/step"],
        krows) if krows else None
    return main, detail, spheres, kernel, harness.markdown_table(
        ["threads", "distribution", "triangles", "ms/step", "collider share", "slope log(s/step) vs log(triangles)"],
        _scaling_rows(records))


def _slope(xs, ys):
    """Least-squares slope of log y against log x (None with fewer than two sizes)."""
    if len(xs) < 2:
        return None
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((x - mx) ** 2 for x in lx)
    return sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx if sxx > 0 else None


def scaling(records):
    """{(threads, distribution): (triangles, s per step, collider share) per size, and the slope}."""
    out = {}
    for r in records:
        for f, c in _cases(r):
            out.setdefault((r["threads"], c["distribution"]), []).append(
                (f["triangles"], c["step_s"], _share(c, "InsertionSortCollider")))
    return {k: (sorted(v), _slope([t for t, _, _ in v], [s for _, s, _ in v])) for k, v in out.items()}


def _scaling_rows(records):
    rows = []
    for (threads, dist), (points, slope) in scaling(records).items():
        for k, (tri, step, col) in enumerate(points):
            rows.append([threads, dist, f"{tri:,}", f"{step * 1e3:.3f}", harness.fmt_pct(col),
                         (f"{slope:.3f}" if slope is not None else "-") if k == len(points) - 1 else ""])
    return rows


def parent(a):
    sizes = bench.parse_counts(a.sizes, QUICK_SIZES if a.quick else FULL_SIZES)
    threads = a.threads
    info = harness.machine_info()
    extra = ["--out", a.out, "--cells", a.cells, "--contact-elements", a.contact_elements,
             "--distributions", a.distributions, "--repeats", a.repeats]
    for flag, value in (("--rows", a.rows), ("--seconds", a.seconds), ("--settle-max", a.settle_max),
                        ("--settle-seconds", a.settle_seconds)):
        if value is not None:
            extra += [flag, value]
    for flag, on in (("--quick", a.quick), ("--munjiza", a.munjiza), ("--no-spheres", a.no_spheres), ("--no-kernel", a.no_kernel)):
        if on:
            extra.append(flag)
    records = []
    t_all = time.perf_counter()
    for n in sizes:
        for j in threads:
            rec = bench.run_worker(SCRIPT, ["--worker", "--size", n, *extra], j, timeout=3600)
            rec["_first_threads"] = threads[0]
            records.append(rec)
            rates = ", ".join(f"{c['distribution']} {harness.fmt_rate(c['contact_steps_per_s'])}" for _, c in _cases(rec))
            print(f"blocks {n:>6} threads {j}: FDEM contact-steps/s {rates}"
                  + (f"; spheres {harness.fmt_rate(rec['spheres']['contact_steps_per_s'])}" if "spheres" in rec else "")
                  + f" ({rec['worker_wall_s']:.1f} s)", flush=True)
    main, detail, spheres, kernel, scale = report(records)
    for r in records:
        r.pop("_first_threads", None)
    out, path = bench.write_results(
        a.out, "contact_scene",
        "whole-step throughput of a settled pile of touching FDEM blocks (energy-conserving contact) "
        "vs a pile of stock YADE spheres: contact-steps/s, triangle-steps/s, body-steps/s",
        {"quick": a.quick, "sizes": sizes, "threads": threads, "rows": a.rows, "cells": a.cells,
         "contact_elements": a.contact_elements, "munjiza": a.munjiza,
         "distributions": a.distributions.split(","), "seconds": a.seconds, "repeats": a.repeats,
         "settle_max": a.settle_max, "settle_seconds": a.settle_seconds, "spheres": not a.no_spheres,
         "kernel_estimate": not a.no_kernel},
        info, t_all, records,
        scaling=[{"threads": t, "distribution": d, "triangles": [p[0] for p in pts], "step_s": [p[1] for p in pts],
                  "collider_share": [p[2] for p in pts], "slope": sl} for (t, d), (pts, sl) in scaling(records).items()],
        scene={"block_side_m": pile.A, "row_offset": pile.ROW_OFFSET, "lateral_overlap_m": pile.LATERAL_OVERLAP,
               "young": pile.E, "poisson": pile.NU, "density": pile.RHO, "damping_eta": pile.ETA, "friction": pile.MU,
               "gravity": pile.G})
    print()
    print(main)
    print(f"\nreal pairs: mean of the counts before and after the timed runs; triangles: all elements (the fixed "
          f"container's too); ratios FDEM/sphere; best of {a.repeats} timed runs; load = 1-min load average after "
          f"each worker ({info['nproc']} CPUs)\n")
    print(detail)
    print("\nshares from one more run with O.timingEnabled; kernel estimates: the stand-alone kernels (one thread) on "
          "the scene's pairs, as a share of the 1-thread FDemMeshContact time (ms per step in brackets for other "
          "thread counts)\n")
    if spheres.count("\n") > 1:
        print(spheres)
        print()
    if kernel:
        print(kernel)
        print()
    print(scale)
    print()
    print(f"wrote {path} ({info['cpu_model']}, {info['nproc']} CPUs, {out['total_wall_s']:.0f} s)")


def main(argv):
    a = _args(argv)
    if a.cells < 1:
        raise SystemExit("--cells must be >= 1")
    bad = [d for d in a.distributions.split(",") if d.strip() not in ("paper", "variational")]
    if bad or not a.distributions.strip():
        raise SystemExit(f"--distributions: use paper and/or variational, not {bad}")
    bench.dispatch(a, worker, parent)


bench.run_script(main)
