# SPDX-License-Identifier: GPL-2.0-or-later
"""Speed against accuracy of the contact models on the paper's analytical cases.

    scripts/yade-fdem scripts/bench/speed_vs_error.py [--quick] [--out DIR] [--models M,M,...]
        [--cases C,C,...] [--sweeps S,S,...] [--scale X]

(or ``scripts/yade-fdem --python scripts/bench/speed_vs_error.py ...``; one OpenMP thread either way:
the script refuses more).

Models (``--models``, default all):

* ``energy/paper``: FDEM, the paper's energy-conserving contact, the paper's nodal distribution;
* ``energy/variational``: the same with the variationally exact nodal forces -phi' dS/dx;
* ``energy/body``: the body-level variant (fdem.engines(potential='body')): one potential of the
  summed overlap of the two bodies, S_d the mean of the bodies' areas, the paper's distribution;
* ``munjiza``: FDEM with Munjiza's potential contact and its edge-slide friction;
* ``energy/depth``: the overlap-integrated depth potential per element pair (fdem.engines(potential='depth'),
  doc/depth_potential.md), P = P_n / l_ref with l_ref = the element size h, the per-pair Coulomb shear;
* ``polyhedra``: YADE's stock rigid polyhedra through fdem.polyhedra (rigid prisms 10 mm thick,
  ``Law2_PolyhedraGeom_PolyhedraPhys_Volumetric``, volumePower 1), the penalty mapped as that module
  does: kn = P_n / l, l = S_d / L of the FDEM meshes' contact edges at the same element size h (so
  the element size enters the rigid model only through kn), ks = (L / h) P_s;
* ``polyhedra/soft``: the same with kn such that the static penetration is 2e-9 m = 100 x CGAL's
  DISTANCE_LIMIT (scripts/paper/baseline_polyhedra.py's "soft" variant: at the paper's penalties the
  resting penetration, ~1e-12 m, is below what the stock intersection resolves and the contact
  flickers); the penalty factor multiplies that kn. Not run for the collision (no weight sets its
  kn) nor for the element-size sweep (its kn has no mesh).

Cases (``--cases``, default all; the case modules of fdem.cases build them for every model, this
script steps, measures and reports), each a few ms of simulated time at most:

* ``incline`` (paper 3.2, mu = 0.2): a 10 mm square (Delaunay, element size h = 2.5 mm) on the 30 deg
  incline of a fixed right triangle, from rest, g = 9.8 m/s^2 (E = 30 GPa, nu = 0.2, rho = 2700,
  P_n = P_s = 300 GPa, eta = 1.8e4, dt = 6e-8 s), 3 ms: fdem.cases.incline (meshes, constants and
  analytical values, Eqs. 33-36) with its short Block-2 (vertical leg 10 mm, incline 20 mm) meshed uniformly at h (its fine-band +
  coarse-core layout needs a leg longer than 2 h / cos psi, i.e. fails at h = 5 mm). Errors at the
  end T: displacement and velocity along the incline against Eqs. 33-34, |x(T) - x_a(T)| / x_a(T)
  (s: centroid displacement, v: mass-weighted mean velocity); normal and tangential contact force of
  Block-2 on Block-1, the mean of the samples over t >= 1 ms against Eqs. 35-36. The FDEM block
  starts just touching (it settles by ~1e-11 m); the rigid prism at rest in the stock contact's
  static equilibrium (penetrated and tilted: fdem.polyhedra.wedge(); the undamped rigid
  contact rocks forever if started flat).
* ``collision`` (paper 3.1, fdem.cases.collision): two 10 mm squares ('cross' pattern, h = 1 mm), Block-1 at 0.5 m/s into
  Block-2 at rest, frictionless, no gravity (E = 30 GPa, nu = 0.25, rho = 2700, P_n = P_s = 90 GPa,
  eta = 9e3, dt = 3e-8 s); a 20 um gap (touch at 40 us), 100 us in all (the elastic blocks' contact
  lasts ~2 L / c = 6 us, the rigid prisms' 0.6 us). Errors: momentum max_t |p(t) - p0| / |p0|;
  energy ledger max_t |L(t) - L(0)| / L(0), FDEM: L = total + dissipated - boundary work
  (fdem.energy(), whole steps; only this case tracks the ledger, and pays for it), prisms: the
  whole-step kinetic energy (mean of the half-step velocities either side) + the flat-face
  potential kn L d^2 / 2 (d from the positions). Sampled every step from 5 us before the touch to
  25 us after, where the ledger peaks.
* ``resting`` (fdem.cases.resting): a 10 mm square (3.2's material and mesh) on a fixed 20 x 5 mm slab under g = 9.8,
  from rest (FDEM: just touching; prisms: at the static penetration), 2 ms. Error: the normal
  (vertical) contact force, the mean of the samples over t >= 1 ms, against the weight m g.

Contact forces: the total force on the block's nodes (``resultant_force()``: the internal elastic
and viscous forces cancel and gravity is not there; equal to the sum over the block's element
pairs' normal and shear forces to round-off), or on the prism. Besides the sampled mean, the exact time mean over the
same window from the block's impulse balance, (P(T) - P(t_s)) / (T - t_s) - m g, is reported
(``*_impulse_error``): they differ where the force history is spiky (a flickering contact).

Sweeps (``--sweeps``, default all), one parameter at a time from the paper's values: ``dt`` x 1,
1/2, 1/4; ``penalty`` (P_n and P_s together) x 0.3, 1, 3; ``mesh`` (element size h) x 2, 1, 0.5. The
requested step is used unless it exceeds a stability bound (fdem.capped_dt): for FDEM the elements'
critical step (fdem.time_steps()['critical_elements'], which FDemMeshStep enforces) or the
full-edge contact bound 2 sqrt(m_node / k) over the moving bodies' elements
(fdem.time_steps()['critical_contact']); for the prisms fdem.polyhedra.time_steps()'s estimate
(fdem.polyhedra.capped_dt). It is then
0.9 x the binding bound, and the row says "(capped)": the cost of a stiffer penalty or a finer mesh
includes the smaller step.

Timing: one OpenMP thread; the steps run by fdem.run in the calling thread in chunks between
samples, and only the chunks are timed (building, the first step, sampling excluded): wall seconds
and the thread's CPU seconds (time.thread_time, which does not grow while other processes hold the
core) per simulated second. The 1-min load average is recorded before and after each run.

--quick: every model on every case at the paper's parameters and at dt / 2 (polyhedra/soft: the
paper's only), shorter runs; under a minute. ``--scale X`` multiplies the simulated durations and
settling windows (the collision's touch time stays 40 us: the script refuses an X that ends it
less than 10 us after).

Writes DIR/speed_vs_error.json, DIR/speed_vs_error.md (the tables) and DIR/speed_vs_error.png
(Pareto plot: wall s per simulated s against the error, log-log, one colour and marker per model,
each model's Pareto front, one panel per case and error measure); prints the tables. DIR defaults
to results/bench.
"""
import argparse
import contextlib
import inspect
import math
import os
import sys
import tempfile
import time
import traceback

import numpy as np

import fdem
from fdem import harness, models
from fdem.cases import collision, incline, resting

SCRIPT = os.path.abspath(sys.argv[0])  # __file__ is the YADE binary under scripts/yade-fdem

MODELS = models.MODELS + ("energy/depth",)
POLYHEDRA = models.POLYHEDRA_MODELS
CASES = ("incline", "collision", "resting")
CASE_MODULES = {"incline": incline, "collision": collision, "resting": resting}
SWEEPS = {"dt": (1.0, 0.5, 0.25), "penalty": (0.3, 1.0, 3.0), "mesh": (2.0, 1.0, 0.5)}
QUICK_POINTS = (("paper", 1.0), ("dt", 0.5))  # polyhedra/soft: the paper point only

MU = incline.MU       # incline and resting friction (the paper's Fig. 6a case)
GAP31 = 2e-5          # collision gap: the blocks touch at 40 us
# the cases' options here: the incline's short Block-2 meshed uniformly at h (the banded layout
# needs a leg longer than 2 h / cos psi); only the collision tracks the energy ledger
CASE_OPTIONS = {"incline": dict(mu=MU, height=incline.HEIGHT_QUICK, layout="uniform", track_energy=False),
                "resting": dict(mu=MU, track_energy=False),
                "collision": dict(gap=GAP31, track_energy=True)}

# durations [s]: (simulated time, settling interval left out of the force means, samples)
FULL = {"incline": (3e-3, 1e-3, 150), "collision": (1e-4, 0.0, 200), "resting": (2e-3, 1e-3, 150)}
QUICK = {"incline": (5e-4, 2e-4, 50), "collision": (5e-5, 0.0, 50), "resting": (3e-4, 1e-4, 50)}

ERRORS = {  # per case: (key, column title, plotted)
    "incline": (("displacement_error_integrator", "s err (model)", True), ("velocity_error", "v err (Eq. 34)", True),
                ("normal_force_error", "F_n err (Eq. 35)", True), ("shear_force_error", "F_s err (Eq. 36)", True),
                ("normal_force_impulse_error", "F_n impulse err", False),
                ("shear_force_impulse_error", "F_s impulse err", False)),
    "collision": (("momentum_error", "momentum err", True), ("energy_ledger_error", "ledger err", True)),
    "resting": (("normal_force_error", "F_n err vs m g", True), ("normal_force_impulse_error", "F_n impulse err", False)),
}
IMPULSE = {"normal_force_error": "normal_force_impulse_error", "shear_force_error": "shear_force_impulse_error"}


# --- running and timing -----------------------------------------------------------------------------
def _run_sampled(chunks, sample):
    """fdem.run over ``chunks``, ``sample()`` after each; returns (wall s of the chunks, CPU s of
    this thread in them, steps, per-chunk wall per step). A chunk's wall time is taken between the
    end of one sample and the start of the next (fdem.run's timers, ~1 us, included)."""
    marks = [time.perf_counter()]

    def timed_sample():
        marks.append(time.perf_counter())
        sample()
        marks.append(time.perf_counter())

    spent = fdem.run(chunks=chunks, callback=timed_sample)
    rates = [(marks[2 * k + 1] - marks[2 * k]) / n for k, n in enumerate(chunks)]
    return spent.wall, spent.cpu, spent.steps, rates


class Setup:
    """The scene parameters of one run: factors on the paper's dt, penalty and element size."""

    def __init__(self, case, dt=1.0, penalty=1.0, mesh=1.0, durations=FULL, scale=1.0):
        self.case = case
        self.f_dt, self.f_pen, self.f_mesh = dt, penalty, mesh
        duration, settle, samples = durations[case]
        self.duration, self.settle, self.samples = duration * scale, settle * scale, samples


def _build(model, s):
    return CASE_MODULES[s.case].build(model, dt=s.f_dt, penalty=s.f_pen, mesh=s.f_mesh, **CASE_OPTIONS[s.case])


def _frame(case):
    """(tangent, normal) of the contact face: along the incline (down-slope) and its outward normal,
    or along the slab's top and its normal for the resting block."""
    mod = CASE_MODULES[case]
    return mod.TANGENT, mod.NORMAL


def _kinematic_sampler(series, frame, block):
    tangent, normal = frame
    x0 = block.centroid()

    def sample():
        f = block.resultant_force()  # the contact force of Block-2 on Block-1
        p = block.momentum()
        series["t"].append(_O().time)
        series["s"].append(float((block.centroid() - x0) @ tangent))
        series["v"].append(float(block.velocity() @ tangent))
        series["fn"].append(float(f @ normal))
        series["fs"].append(float(-f @ tangent))
        series["pn"].append(float(p @ normal))
        series["pt"].append(float(p @ tangent))
        return 0

    return sample


def _O():
    from yade import O
    return O


def _new_series(keys=("t", "s", "v", "fn", "fs", "pn", "pt")):
    return {k: [] for k in keys}


def _run_info(scene, steps, timing, keys):
    wall, cpu, timed, rates = timing
    info = {"dt": scene.dt, "dt_capped": scene.capped}
    if models.is_polyhedra(scene.model):
        info["critical_dt"] = scene.info["critical_dt"]
    else:
        info.update(critical_elements=scene.info["critical_elements"],
                    critical_contact_moving=scene.info["critical_contact"])  # over the moving elements
    info.update(steps=steps, timed_steps=timed, wall_s=wall, cpu_s=cpu, chunk_step_s=rates)
    info.update({k: scene.info[k] for k in keys})
    return info


def _gravity_case(model, s):
    """incline or resting: a deformable FDEM block (just touching) or a rigid prism (at rest in the
    stock contact's static equilibrium); returns the time series and run facts."""
    scene = _build(model, s)
    block = scene["block"]
    series = _new_series()
    sample = _kinematic_sampler(series, _frame(s.case), block)
    steps = int(round(s.duration / scene.dt))
    fdem.run(1)  # the first step (the collider's first run) untimed
    timing = _run_sampled(harness.sampling_chunks(steps - 1, s.samples), sample)
    if models.is_polyhedra(model):
        info = _run_info(scene, steps, timing, ("h", "penalty_length", "kn", "ks", "mass", "static_penetration",
                                                "start_depths"))
        info.update(started_at_equilibrium=True,
                    samples_in_contact=int(np.count_nonzero(np.array(series["fn"]) != 0.0)))
    else:
        info = _run_info(scene, steps, timing, ("h", "triangles", "triangles_moving", "mass"))
    return {k: np.array(v) for k, v in series.items()}, info


def _collision_dense(dt):
    """Step indices sampled every step: from 5 us before the first touch to 25 us after."""
    t_touch = collision.touch_time(GAP31)
    return int((t_touch - 5e-6) / dt), int((t_touch + 25e-6) / dt)


def _collision_fdem(model, s):
    O = _O()
    scene = _build(model, s)
    b1, b2 = scene["block1"], scene["block2"]
    p0 = b1.momentum() + b2.momentum()
    series = _new_series(("t", "dp", "ledger"))

    def sample():
        e = fdem.energy()
        series["t"].append(O.time)
        series["dp"].append(float(np.hypot(*(b1.momentum() + b2.momentum() - p0))))
        series["ledger"].append(e["total"] + e["dissipated"] - e["boundary_work"])
        return 0

    steps = int(round(s.duration / scene.dt))
    fdem.run(1)  # the energy ledger starts after the first step
    sample()
    timing = _run_sampled(harness.sampling_chunks(steps - 1, s.samples, _collision_dense(scene.dt)), sample)
    info = _run_info(scene, steps, timing, ("h", "triangles"))
    info.update(p0=float(np.hypot(*p0)), v_final=[float(b1.velocity()[0]), float(b2.velocity()[0])])
    return {k: np.array(v) for k, v in series.items()}, info


def _collision_polyhedra(model, s):
    O = _O()
    scene = _build(model, s)
    a, b = scene["block1"], scene["block2"]
    kn, side = scene.info["kn"], collision.SIDE
    masses = np.array([a.mass(), b.mass()])
    p0 = a.momentum() + b.momentum()
    e0 = 0.5 * masses @ np.array([collision.V0, 0.0]) ** 2
    raw = _new_series(("t", "iter", "gap", "v1", "v2", "dp"))

    def sample():
        raw["t"].append(O.time)
        raw["iter"].append(O.iter)
        raw["gap"].append(b.centroid()[0] - a.centroid()[0] - side)
        raw["v1"].append(a.velocity()[0])
        raw["v2"].append(b.velocity()[0])
        raw["dp"].append(float(np.hypot(*(a.momentum() + b.momentum() - p0))))
        return 0

    steps = int(round(s.duration / scene.dt))
    fdem.run(1)
    timing = _run_sampled(harness.sampling_chunks(steps - 1, s.samples, _collision_dense(scene.dt)), sample)
    # whole-step energy at the positions x_k of the sample after step k: the kinetic energy of the
    # mean of the half-step velocities v_(k-1/2) (that sample) and v_(k+1/2) (the next one, one step
    # later: every step is sampled around the contact; elsewhere no force acts and v_(k+1/2) =
    # v_(k-1/2)), plus the flat-face potential kn L d^2 / 2 at x_k
    r = {k: np.array(v) for k, v in raw.items()}
    nxt = np.append(r["iter"][1:] - r["iter"][:-1] == 1, False)
    v1 = np.where(nxt, 0.5 * (r["v1"] + np.roll(r["v1"], -1)), r["v1"])
    v2 = np.where(nxt, 0.5 * (r["v2"] + np.roll(r["v2"], -1)), r["v2"])
    d = np.maximum(0.0, -r["gap"])
    ledger = 0.5 * (masses[0] * v1 ** 2 + masses[1] * v2 ** 2) + collision.flat_potential(kn, d)
    info = _run_info(scene, steps, timing, ("h", "penalty_length", "kn"))
    info.update(p0=float(np.hypot(*p0)), e0=float(e0), v_final=[float(a.velocity()[0]), float(b.velocity()[0])],
                contact_samples=int(np.count_nonzero(d > 0)),
                unpaired_samples_in_contact=int(np.count_nonzero((d > 0) & ~nxt)))
    return {"t": r["t"], "dp": r["dp"], "ledger": ledger}, info


# --- errors -----------------------------------------------------------------------------------------
def _force_errors(r, info, s, fn_a, fs_a):
    t = r["t"]
    w = t >= s.settle - 1e-15
    out = {"normal_force_mean": float(r["fn"][w].mean()), "normal_force_analytical": fn_a,
           "normal_force_error": float(abs(r["fn"][w].mean() - fn_a) / fn_a),
           "normal_force_fluctuation_std": float(r["fn"][w].std() / fn_a),
           "window_samples": int(w.sum())}
    # exact time mean over (t_s, T] from the impulse balance of the block
    i0 = int(np.flatnonzero(w)[0])
    span = t[-1] - t[i0]
    m = info["mass"]
    grav_n = -incline.G * (math.cos(incline.PSI) if s.case == "incline" else 1.0)  # gravity along the normal
    if span > 0:
        fn_imp = (r["pn"][-1] - r["pn"][i0]) / span - m * grav_n
        out["normal_force_impulse_mean"] = float(fn_imp)
        out["normal_force_impulse_error"] = float(abs(fn_imp - fn_a) / fn_a)
    if fs_a is not None:
        out.update(shear_force_mean=float(r["fs"][w].mean()), shear_force_analytical=fs_a,
                   shear_force_error=float(abs(r["fs"][w].mean() - fs_a) / fs_a),
                   shear_force_fluctuation_std=float(r["fs"][w].std() / fs_a))
        if span > 0:
            # force up the slope: -(dp_t/dt - m g sin psi)
            fs_imp = -((r["pt"][-1] - r["pt"][i0]) / span - m * incline.G * math.sin(incline.PSI))
            out["shear_force_impulse_mean"] = float(fs_imp)
            out["shear_force_impulse_error"] = float(abs(fs_imp - fs_a) / fs_a)
    return out


def analyse(case, r, info, s):
    if case == "incline":
        fn_a, fs_a = incline.analytical_forces(MU, info["mass"])
        t = r["t"][-1]
        s_a, v_a = incline.displacement(MU, t), incline.velocity(MU, t)
        s_int = incline.leapfrog_displacement(MU, t, info["dt"])
        m = {"final_time": float(t), "displacement_final": float(r["s"][-1]), "displacement_analytical": s_a,
             "velocity_final": float(r["v"][-1]), "velocity_analytical": v_a,
             "displacement_error": float(abs(r["s"][-1] - s_a) / s_a),
             # against the integrator's exact answer for a constant acceleration from rest (YADE's
             # first kick is a full a dt): what is left is the model's error
             "displacement_error_integrator": float(abs(r["s"][-1] - s_int) / s_int),
             "velocity_error": float(abs(r["v"][-1] - v_a) / v_a)}
        m.update(_force_errors(r, info, s, fn_a, fs_a))
        return m
    if case == "resting":
        return {"final_time": float(r["t"][-1]), "drift_final": float(r["s"][-1]),
                **_force_errors(r, info, s, resting.analytical_force(info["mass"])[1], None)}
    # collision
    ledger = r["ledger"]
    l0 = info.get("e0", ledger[0])
    return {"momentum_error": float(r["dp"].max() / info["p0"]),
            "momentum_error_abs": float(r["dp"].max()),
            "energy_ledger_error": float(np.max(np.abs(ledger - l0)) / l0),
            "final_velocities": info["v_final"]}


@contextlib.contextmanager
def _stderr_to_file():
    """Send file descriptor 2 (YADE's C++ warnings) to a temporary file; the dict it yields gets
    the captured text as 'text' on exit."""
    box = {}
    sys.stderr.flush()
    saved = os.dup(2)
    tmp = tempfile.TemporaryFile()
    os.dup2(tmp.fileno(), 2)
    try:
        yield box
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
        tmp.seek(0)
        box["text"] = tmp.read().decode(errors="replace")
        tmp.close()


CGAL_WARNING = "Unhandled switch case"


def run_one(model, setup):
    from yade import O
    load0 = os.getloadavg()[0]
    with harness.Stopwatch() as clock, _stderr_to_file() as err:
        if setup.case == "collision":
            r, info = (_collision_polyhedra if model in POLYHEDRA else _collision_fdem)(model, setup)
        else:
            r, info = _gravity_case(model, setup)
    total = clock.wall
    lines = err["text"].splitlines()
    info["stderr_lines"] = len(lines)
    # the stock polyhedra intersection's 'Unhandled switch case' warning (Polyhedra_support.cpp):
    # counted, not echoed
    info["cgal_warnings"] = sum(CGAL_WARNING in ln for ln in lines)
    other = [ln for ln in lines if CGAL_WARNING not in ln]
    if other:
        info["stderr_sample"] = other[:20]
        sys.stderr.write("\n".join(other[:20]) + "\n")
    m = analyse(setup.case, r, info, setup)
    rates = np.array(info.pop("chunk_step_s"))
    step_s = info["wall_s"] / info["timed_steps"]
    rec = {"model": model, "case": setup.case, "factors": {"dt": setup.f_dt, "penalty": setup.f_pen,
                                                           "mesh": setup.f_mesh},
           "duration": setup.duration, "settle": setup.settle, **info, "step_s": step_s,
           "wall_per_simulated_s": step_s / info["dt"],
           "cpu_per_simulated_s": info["cpu_s"] / info["timed_steps"] / info["dt"],
           # the same from the median chunk (less sensitive to other processes; the collision's
           # chunks differ in cost, contact or not, so there it is no estimate of the whole run)
           "wall_per_simulated_s_median_chunk": float(np.median(rates)) / info["dt"] if rates.size else None,
           "run_total_s": total, "loadavg": [load0, os.getloadavg()[0]], "threads": int(O.numThreads), "errors": m}
    O.reset()
    return rec


# --- output -----------------------------------------------------------------------------------------
def _fmt_err(x):
    if x is None or not isinstance(x, (int, float)) or not math.isfinite(x):
        return "-"
    return f"{x:.2e}"


def tables(records, failures):
    out = {}
    for case in CASES:
        rows = []
        for rec in records:
            if rec["case"] != case:
                continue
            dt_note = f"{rec['dt']:.3g}" + (" (capped)" if rec["dt_capped"] else "")
            rows.append([rec["model"], rec["varied"], f"{rec['value']:g}x", dt_note, f"{rec['wall_per_simulated_s']:.4g}",
                         f"{rec['cpu_per_simulated_s']:.4g}", *[_fmt_err(rec["errors"].get(k)) for k, _, _ in ERRORS[case]]])
        for f in failures:
            if f["case"] == case:
                rows.append([f["model"], f["varied"], f"{f['value']:g}x", "-", "-", "-",
                             *(["failed"] + ["-"] * (len(ERRORS[case]) - 1))])
        if rows:
            out[case] = harness.markdown_table(
                ["model", "parameter varied", "value", "dt [s]", "wall s / simulated s", "CPU s / simulated s",
                 *[title for _, title, _ in ERRORS[case]]], rows)
    return out


SUMMARY = {"incline": ("velocity_error", "normal_force_error"), "collision": ("momentum_error", "energy_ledger_error"),
           "resting": ("normal_force_error",)}


def summary_table(records):
    """One row per model at the paper's parameters: the cost and the main errors of every case."""
    head, cols = ["model"], []
    for case, keys in SUMMARY.items():
        if any(r["case"] == case for r in records):
            titles = {k: t for k, t, _ in ERRORS[case]}
            head += [f"{case}: wall s / sim s"] + [f"{case}: {titles[k]}" for k in keys]
            cols.append((case, keys))
    rows = []
    for model in MODELS:
        at_paper = {r["case"]: r for r in records if r["model"] == model and r["varied"] == "paper"}
        if not at_paper:
            continue
        row = [model]
        for case, keys in cols:
            r = at_paper.get(case)
            row += ([f"{r['wall_per_simulated_s']:.4g}"] + [_fmt_err(r["errors"].get(k)) for k in keys] if r
                    else ["-"] * (1 + len(keys)))
        rows.append(row)
    return harness.markdown_table(head, rows) if rows else None


MARKERS = {"energy/paper": ("tab:blue", "o"), "energy/variational": ("tab:green", "s"), "energy/body": ("tab:cyan", "P"),
           "munjiza": ("tab:red", "^"), "polyhedra": ("tab:purple", "D"), "polyhedra/soft": ("tab:orange", "v"),
           "energy/depth": ("tab:brown", "X")}
ERROR_FLOOR = 1e-17  # plotted in place of an exact zero


def _front(x, y):
    """Indices of the points no other point beats in both x and y, by increasing x."""
    front, best = [], math.inf
    for i in np.argsort(x, kind="stable"):
        if y[i] < best:
            front.append(i)
            best = y[i]
    return front


def plot(records, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [(case, key, label) for case in CASES for key, label, plotted in ERRORS[case]
              if plotted and any(r["case"] == case for r in records)]
    if not panels:
        return None
    ncol = 4
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.3 * ncol, 3.7 * nrow), squeeze=False)
    for ax, (case, key, label) in zip(axes.flat, panels):
        for model, (colour, marker) in MARKERS.items():
            recs = [r for r in records if r["case"] == case and r["model"] == model and r["errors"].get(key) is not None]
            if not recs:
                continue
            x = np.array([r["wall_per_simulated_s"] for r in recs])
            y = np.maximum(np.array([r["errors"][key] for r in recs]), ERROR_FLOOR)
            ax.scatter(x, y, c=colour, marker=marker, s=32, label=model, alpha=0.85, edgecolors="k", linewidths=0.4,
                       zorder=3)
            if key in IMPULSE:  # the exact time mean (impulse balance): open markers
                yi = np.array([r["errors"].get(IMPULSE[key], np.nan) for r in recs], dtype=float)
                ax.scatter(x, np.maximum(yi, ERROR_FLOOR), facecolors="none", edgecolors=colour, marker=marker, s=32,
                           linewidths=0.9, zorder=2)
            for xi, yv, r in zip(x, y, recs):
                if r["varied"] != "paper":
                    ax.annotate(f"{r['varied'][0]}{r['value']:g}", (xi, yv), fontsize=5.5, alpha=0.75,
                                xytext=(2, 2), textcoords="offset points")
            front = _front(x, y)
            if len(front) > 1:
                ax.plot(x[front], y[front], color=colour, lw=0.8, alpha=0.6, drawstyle="steps-post", zorder=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{case}: {label}" + (" (open: impulse mean)" if key in IMPULSE else ""), fontsize=9)
        ax.set_xlabel("wall s per simulated s (1 thread)", fontsize=8)
        ax.set_ylabel("relative error", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="major", alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles, labels = [], []
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower right", fontsize=9, frameon=False)
    fig.suptitle(title + "\nlabels: d = dt, p = penalty, m = element size factor (unlabelled: the paper's values); "
                 f"lines: each model's Pareto front; errors of 0 drawn at {ERROR_FLOOR:g}", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


# --- driver -----------------------------------------------------------------------------------------
def _args(argv):
    p = argparse.ArgumentParser(prog="speed_vs_error.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="paper parameters and dt/2 only, shorter runs (< 1 min)")
    p.add_argument("--out", default=os.path.join(harness.REPO, "results", "bench"), help="output folder")
    p.add_argument("--models", default=",".join(MODELS), help="comma-separated subset of " + ", ".join(MODELS))
    p.add_argument("--cases", default=",".join(CASES), help="comma-separated subset of " + ", ".join(CASES))
    p.add_argument("--sweeps", default=",".join(SWEEPS), help="comma-separated subset of " + ", ".join(SWEEPS))
    p.add_argument("--scale", type=float, default=1.0, help="factor on the simulated durations")
    return p.parse_args(argv)


def _split(text, valid, what):
    items = [x.strip() for x in text.split(",") if x.strip()]
    for x in items:
        if x not in valid:
            raise SystemExit(f"unknown {what} {x!r}; choose from {', '.join(valid)}")
    return items


def _points(a):
    if a.quick:
        return list(QUICK_POINTS)
    pts = [("paper", 1.0)]
    for name in _split(a.sweeps, tuple(SWEEPS), "sweep"):
        pts += [(name, f) for f in SWEEPS[name] if f != 1.0]
    return pts


def _applies(model, case, varied, quick=False):
    """The case is built with the model (polyhedra/soft: not the collision, its kn is set by a
    resting weight); polyhedra/soft: no element size (its kn does not depend on a mesh), and with
    --quick only the paper point (it is the slowest model)."""
    if model not in CASE_MODULES[case].MODELS:
        return False
    if model == "polyhedra/soft":
        return varied != "mesh" and not (quick and varied != "paper")
    return True


NOTES = [
    "s err (model): against a t (t + dt) / 2, what the integrator gives exactly for Eq. 33's constant "
    "acceleration from YADE's start (its first kick is a full a dt, every model's runs start so), so that the "
    "column measures the model; against Eq. 33 itself every model is off by dt / T (2e-5 at the paper's dt and "
    "T = 3 ms; displacement_error in the JSON; fdem.engines(half_step_start=True) removes it). v = a t is exact "
    "at O.time.",
    "F_n / F_s err: mean of the sampled contact force over t >= T_settle; impulse err: the exact time mean over the "
    "same window from the block's momentum balance. A contact that flickers (stock polyhedra at the paper's "
    "penalty: the static penetration ~1e-12 m is below CGAL's ~4e-11 m) has a sampled mean far off and an "
    "impulse mean close.",
    "dt '(capped)': the requested step exceeded a stability bound (FDEM: the elements' critical step, or the "
    "full-edge contact bound of the moving elements, fdem.capped_dt; prisms: fdem.polyhedra.capped_dt); it is "
    "then 0.9 x that bound.",
    "energy/body: its pressure is uniform along a contact, so on the incline friction's overturning moment is carried "
    "by lifting part of the face off and the contact chatters (normal-force scatter ~6 %): its sampled force errors "
    "measure that scatter; the impulse means stay within ~2e-6.",
    "energy/depth: P = P_n / l_ref with l_ref = h, so a flat contact's stiffness per unit length is P_n / h against the "
    "per-pair law's P_n L / S_d (2-4 P_n / h): its contact bound (fdem.time_steps) is longer, and at 3x the penalty its "
    "step is not capped where the per-pair models' is. Its collision ledger error is the stiff contact's integration "
    "error (second order in dt), like the others'.",
    "polyhedra: kn = P_n / l with l = S_d / L of the FDEM meshes at the same element size, so 'mesh' changes only "
    "kn (and ks = (L / h) P_s). polyhedra/soft: kn giving a static penetration of 2e-9 m (penalty factor applied "
    "to it), not run for the collision or the mesh sweep.",
]


def main(argv):
    a = _args(argv)
    from yade import O
    if O.numThreads != 1:
        raise SystemExit(f"{O.numThreads} OpenMP threads: this benchmark is single-threaded (run with -j1)")
    models = _split(a.models, MODELS, "model")
    cases = _split(a.cases, CASES, "case")
    if not a.scale > 0:
        raise SystemExit("--scale must be positive")
    points = _points(a)
    info = harness.machine_info()
    notes = []
    durations = QUICK if a.quick else FULL
    if "collision" in cases and durations["collision"][0] * a.scale < collision.touch_time(GAP31) + 1e-5:
        raise SystemExit(f"--scale {a.scale:g}: the collision run would end before the blocks separate "
                         f"(they touch at {collision.touch_time(GAP31):g} s)")
    records, failures = [], []
    t_all = time.perf_counter()
    for case in cases:
        for model in models:
            for varied, value in points:
                if not _applies(model, case, varied, a.quick):
                    continue
                factors = {"dt": 1.0, "penalty": 1.0, "mesh": 1.0}
                if varied != "paper":
                    factors[varied] = value
                setup = Setup(case, durations=durations, scale=a.scale, **factors)
                try:
                    rec = run_one(model, setup)
                except Exception as exc:  # noqa: BLE001 -- record and go on
                    failures.append({"model": model, "case": case, "varied": varied, "value": value,
                                     "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()[-3000:]})
                    print(f"FAILED {case:9s} {model:18s} {varied} x{value:g}: {type(exc).__name__}: {exc}", flush=True)
                    O.reset()
                    continue
                rec["varied"], rec["value"] = varied, value
                records.append(rec)
                errs = ", ".join(f"{k.replace('_error', '')} {_fmt_err(rec['errors'].get(k))}"
                                 for k, _, _ in ERRORS[case])
                print(f"{case:9s} {model:18s} {varied:7s} x{value:<4g} dt {rec['dt']:.3g}"
                      f"{'*' if rec['dt_capped'] else ' '} {rec['wall_per_simulated_s']:9.4g} wall s/sim s "
                      f"({rec['timed_steps']} steps, {rec['run_total_s']:.1f} s, load {rec['loadavg'][1]:.1f}): {errs}",
                      flush=True)
    total = time.perf_counter() - t_all
    loads = [r["loadavg"][1] for r in records]
    load_text = f"1-min load average {info['loadavg'][0]:.2f} at start" + (
        f", {min(loads):.2f}-{max(loads):.2f} after the runs" if loads else "")
    mode = "quick" if a.quick else "full"
    md = [f"# Speed against accuracy ({mode})", "",
          f"{info['cpu_model']}, {info['nproc']} CPUs, 1 OpenMP thread; {load_text}; {total:.1f} s in all.", ""]
    md += [f"- {n}" for n in notes] + ([""] if notes else [])
    summary = summary_table(records)
    if summary:
        md += ["## At the paper's parameters", "", summary, ""]
    for case, tab in tables(records, failures).items():
        d, settle, samples = durations[case]
        md += [f"## {case} ({d * a.scale:g} s simulated" + (f", forces over t >= {settle * a.scale:g} s" if settle else "")
               + ")", "", tab, ""]
    md += [f"- {n}" for n in NOTES]
    text = "\n".join(md) + "\n"
    os.makedirs(a.out, exist_ok=True)
    md_path = os.path.join(a.out, "speed_vs_error.md")
    with open(md_path, "w") as f:
        f.write(text)
    png = plot(records, os.path.join(a.out, "speed_vs_error.png"),
               f"Speed vs error ({mode}; {info['cpu_model']}, 1 thread; {load_text})")
    out = {
        "benchmark": "speed_vs_error",
        "description": "wall time per simulated second (1 thread) against the error on analytical cases, "
                       "per contact model, sweeping dt, penalty and element size",
        "command": " ".join(["scripts/yade-fdem", os.path.relpath(SCRIPT, harness.REPO)] + list(argv)),
        "options": {"quick": a.quick, "models": models, "cases": cases, "points": points, "scale": a.scale,
                    "durations": {c: dict(zip(("duration", "settle", "samples"), durations[c])) for c in cases},
                    "dt_cap": inspect.signature(fdem.capped_dt).parameters["fraction"].default},
        "machine": info,
        "loadavg_after_runs": {"min": min(loads) if loads else None, "max": max(loads) if loads else None},
        "total_wall_s": total,
        "notes": notes + NOTES,
        "definitions": {
            "wall_per_simulated_s": "wall time of the timed chunks / timed steps / dt (1 OpenMP thread)",
            "cpu_per_simulated_s": "the same with the calling thread's CPU time (time.thread_time)",
            "displacement_error": "|s(T) - a T^2/2| / (a T^2/2), Eq. 33, a = g (sin psi - mu cos psi), mu = 0.2",
            "displacement_error_integrator": "|s(T) - a T (T + dt)/2| / (a T (T + dt)/2): against the integrator's "
                                             "exact answer for a constant acceleration from rest",
            "velocity_error": "|v(T) - a T| / (a T), Eq. 34",
            "normal_force_error": "|mean F_n - F_n,a| / F_n,a, samples with t >= settle; F_n,a = m g cos psi "
                                  "(incline, Eq. 35) or m g (resting)",
            "shear_force_error": "|mean F_s - mu F_n,a| / (mu F_n,a), Eq. 36",
            "*_impulse_error": "the same with the exact time mean over the window from the block's impulse balance",
            "momentum_error": "max_t |p(t) - p0| / |p0|",
            "energy_ledger_error": "max_t |L(t) - L(0)| / L(0); FDEM L = total + dissipated - boundary work; "
                                   "prisms L = whole-step kinetic + kn L d^2 / 2; sampled every step from 5 us "
                                   "before the touch to 25 us after",
        },
        "results": records,
        "failures": failures,
    }
    path = harness.write_json(os.path.join(a.out, "speed_vs_error.json"), out)
    print()
    print(text)
    print(f"wrote {path}, {md_path}" + (f", {png}" if png else ""))
    print(f"total {total:.1f} s; {load_text} ({info['nproc']} CPUs)")
    if failures:
        print(f"{len(failures)} run(s) failed: see 'failures' in the JSON")


# Run at import: under scripts/yade-fdem, __name__ is rebound by YADE.
try:
    main(sys.argv[1:])
except SystemExit as exc:
    if exc.code not in (None, 0):
        print(exc, file=sys.stderr)
        sys.stdout.flush()
        os._exit(2)
except Exception:  # YADE would print it and open its interactive shell: fail instead
    traceback.print_exc()
    sys.stdout.flush()
    os._exit(1)
sys.stdout.flush()
sys.exit(0)  # without this, YADE would open its interactive shell
