# SPDX-License-Identifier: GPL-2.0-or-later
"""Critical time step of the cohesive joints (issue 9; doc/notes/fracture.md section 3): a small,
free, fully jointed square patch of the paper's Table 2 rock (fdem.cases.uniaxial's constants and
joint law) at the paper's finest mesh, h = 50 mm / 70 = 0.714 mm, every node given a small random
velocity, stepped by central differences at a trial dt: stable if its mechanical energy (kinetic
+ strain + joint) stays bounded, unstable if it grows. Bisection on dt gives the measured
critical step, to be compared with the bound the code enforces, fdem.time_steps()['critical_combined'].

The perturbation (PERTURBATION_SPEED) gives the highest mode an amplitude of ~2.5e-14 m, 1e-6 of
the joints' peak opening o_p = 2 h f_t / P_f = 23 nm: the joints stay on the linear part of their
pre-peak law (stiffness P_f / h) and in compression on the penalty P_f o / h, so the patch is a
linear system whose highest mode sets the step. Why so small: beyond the critical step the
unstable mode grows only until its joints open by a few % of o_p, where the parabola's softer
tangent brings it back under the limit (a bounded limit cycle, measured at 1e-3 m/s): a
perturbation near that scale moves the measured step. An unstable step raises the energy by
GROWTH within a few hundred steps from 0.1 % above the critical one (|lambda| ~ 1 + sqrt(8 eps)
per step at eps above it); a stable one keeps it within a few times its initial value (the
half-step kinetic energy of a mode near the limit is overstated by 1/(1 - (omega dt/2)^2)).
No contact engine: the intact joints hold every pair of the patch. The rock's shear penalty is 0,
so the joints have no frictional slider (doc/notes/fracture.md section 9): at rest, o ~ 0, its cap
mu |sigma| vanishes and the patch would not mobilise the stiffness P_s / h0 that the code's bound
adds for it (FDemMeshJoints: P_f + P_s per joint and node).

Estimates of the notes (section 3), structured right-triangle mesh, lumped masses:
~0.58 h_min sqrt(rho / P_f) = 5.7e-8 s undamped, 4.5e-8 s with eta = 4300 Pa s (the elements'
viscous term is velocity-lagged, which shortens the step). The paper's dt = 1.5e-8 s must be
stable.
"""
import math

import numpy as np

from . import Scene
from . import uniaxial as uc

H = uc.element_size(70)               # 0.714 mm, the paper's finest mesh
CELLS = 3                             # patch side in h
PATTERNS = ("diagonal", "delaunay")   # structured right triangles (the notes' estimate); CGAL's Delaunay
ETA = uc.ETA                          # damped case [Pa s]
PERTURBATION_SPEED = 1e-6             # rms nodal speed of the perturbation [m/s]
STEPS = 2000                          # steps per trial dt
GROWTH = 100.0                        # unstable: the energy exceeds GROWTH x its initial value
ESTIMATE_DAMPED = 4.5e-8              # the notes' estimate at eta = 4300 Pa s [s]


def estimate_undamped(h_min=H):
    """The notes' estimate 0.58 h_min sqrt(rho / P_f) [s] (structured mesh, P_f >~ 10 E)."""
    return 0.58 * h_min * math.sqrt(uc.RHO / uc.P_F)


def patch_mesh(pattern="diagonal", h=H, cells=CELLS):
    """The square patch [0, cells h]^2 at element size ``h`` (``pattern``: one of :data:`PATTERNS`)."""
    from .. import mesh as fmesh
    if pattern not in PATTERNS:
        raise ValueError(f"pattern = {pattern!r} is not one of {PATTERNS}")
    return fmesh.rectangle(cells * h, cells * h, h, pattern=pattern)


def build(damping=0.0, pattern="diagonal", h=H, seed=0):
    """The free, fully jointed patch (Table 2 rock with viscosity ``damping`` [Pa s], Table 2
    joints), every node at a random velocity (``seed``; zero mean, rms PERTURBATION_SPEED), the
    engines without contact and with their time-step checks off (the trials step beyond the
    bound on purpose); O.dt is left for the caller. Body 'patch'; info: triangles, joints, the smallest edge ``h_min``
    and ``time_steps`` (fdem.time_steps(linearised=True))."""
    import fdem
    from yade import O
    O.reset()
    mat = fdem.material(young=uc.E, poisson=uc.NU, density=uc.RHO, damping=damping, shear_penalty=0.0)
    patch = fdem.add_body(patch_mesh(pattern, h), mat, fracture=uc.joint_law())
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((len(patch.reference_nodes), 2))
    v -= v.mean(axis=0)
    v *= PERTURBATION_SPEED / np.sqrt(np.mean(np.sum(v ** 2, axis=1)))
    patch.set_velocities(v)
    O.engines = fdem.engines(contact=None)
    fdem.engine("mesh_step").checkTimeStep = False  # the elements' check
    fdem.fracture.joints_engine().checkTimeStep = False
    mesh = patch_mesh(pattern, h)
    info = {"triangles": len(patch.triangles), "joints": patch.joint_count, "h_min": _shortest_edge(mesh),
            "damping": damping, "pattern": pattern, "time_steps": fdem.time_steps(linearised=True)}
    return Scene(None, {"patch": patch}, O.dt, False, info)


def _shortest_edge(mesh):
    t = mesh.triangles
    p = mesh.nodes
    return float(min(np.linalg.norm(p[t[:, (i + 1) % 3]] - p[t[:, i]], axis=1).min() for i in range(3)))


def mechanical_energy():
    """Kinetic + strain + joint energy of the scene [J/m]."""
    import fdem
    e = fdem.energy()
    return e["kinetic"] + e["strain"] + e["joint"]


def grows(dt, damping=0.0, pattern="diagonal", steps=STEPS, seed=0):
    """True if the patch is unstable at ``dt`` [s]: within ``steps`` its
    mechanical energy exceeds GROWTH x the initial one (stops there)."""
    import fdem
    from yade import O
    build(damping, pattern, seed=seed)
    O.dt = dt
    e0 = mechanical_energy()
    for _ in range(steps):
        fdem.run(1)
        if mechanical_energy() > GROWTH * e0:
            return True
    return False


def critical_dt(damping=0.0, pattern="diagonal", rel_tol=1e-3, steps=STEPS):
    """The measured critical step [s] of the patch, by bisection between half and
    four times the code's bound (each end checked), to ``rel_tol``; returns (dt_c, trials) with
    trials the list of (dt, unstable) in the order tried."""
    bound = build(damping, pattern).info["time_steps"]["critical_combined"]
    lo, hi = 0.5 * bound, 4.0 * bound
    trials = [(lo, grows(lo, damping, pattern, steps)), (hi, grows(hi, damping, pattern, steps))]
    if trials[0][1] or not trials[1][1]:
        raise RuntimeError(f"the patch ({pattern}, eta = {damping} Pa s) is not stable at {lo:.3e} s and unstable at "
                           f"{hi:.3e} s: no bracket for the bisection ({trials})")
    while hi - lo > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        unstable = grows(mid, damping, pattern, steps)
        trials.append((mid, unstable))
        lo, hi = (lo, mid) if unstable else (mid, hi)
    return 0.5 * (lo + hi), trials
