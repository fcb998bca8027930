# SPDX-License-Identifier: GPL-2.0-or-later
"""The time step re-evaluated along a run: ``O.dt`` set to ``safety`` x the current state's linearised
critical step (:func:`fdem.time_steps` ``linearised=True``, fdem._linearised, doc/notes/stability.md),
again every ``every`` steps and as soon as the number of element pairs in contact has grown by more
than ``growth`` (a first contact, an impact, joints breaking into contact), the moments at which the
stiffest mode can change fast.

Why: a step set once before the run must hold for every contact, compression and breakage to come,
so it is a worst-case bound (``recommended``, ``critical_contact``, ``critical_combined``), 1.5-4.5 x
below where the paper scenes go unstable; the linearised step of the states a run goes through lies
within 1.0-1.75 x of the onset of instability (doc/notes/stability.md).

What it costs and changes:

- each evaluation is a few Lanczos iterations over the assembled linearisation, 0.02-1 s on the
  paper scenes; the check between evaluations is a PyRunner call per step, ~30 us (14 of them
  YADE's PyRunner itself, measured with the command 'pass'): 45 % of the quick block collision's
  66 us step, under 3 % of a step of a millisecond or more;
- the engines' own checks of ``O.dt`` (:attr:`FDemMeshStep.checkTimeStep`,
  :attr:`FDemMeshJoints.checkTimeStep`) are turned off: they hold the step below bounds taken
  element by element and joint by joint (``critical_elements``, ``critical_combined``), which lie
  below the assembled linearisation's step that replaces them (the block collision: 1.47 x
  ``recommended`` against a first instability at 1.9 x). Their other checks (an inverted element, a
  non-finite force) stay;
- central differences with a changing step: the leapfrog takes v += dt a with the new dt, so each
  change of dt adds an O(change of dt) error to the trajectory and to the energy ledger
  (doc/notes/stability.md measures it on the paper scenes).

The runner is a ``PyRunner`` labelled :data:`LABEL` at the end of ``O.engines`` (it sets the step
the next step takes); its state (the step and contact count of the last evaluation) is kept in
``O.tags``, so ``O.save`` / ``O.load`` and :mod:`fdem.checkpoint` resume it exactly.
"""
import math

from yade import O

LABEL = "fdemAdaptiveDt"
TAG = "fdem.adaptive_dt"  # O.tags entry: "<iteration> <contact pairs>" of the last evaluation


def adaptive_time_step(safety=0.9, every=500, growth=0.25, max_dt=None):
    """Re-evaluate ``O.dt`` along the run (see the module's doc) and set it now; returns the step [s].

    ``safety`` > 0: the fraction of the linearised critical step taken (above 1 the run steps past the
    current state's linear stability limit: for measurements, scripts/bench/dt_sweep.py --adaptive); ``every`` >= 1 steps
    between evaluations; ``growth`` >= 0: re-evaluate once the number of element pairs in contact
    exceeds (1 + growth) x that of the last evaluation (so at the first contact); ``max_dt`` [s]:
    never a larger step (e.g. the paper's), None: no cap. Call it after ``O.engines =
    fdem.engines(...)``; a second call replaces the first's runner."""
    safety, growth = float(safety), float(growth)
    if not (math.isfinite(safety) and safety > 0):
        raise ValueError(f"safety = {safety} must be finite and > 0: the fraction of the linearised critical step")
    if int(every) != every or every < 1:
        raise ValueError(f"every = {every!r} must be a whole number of steps >= 1")
    if not (math.isfinite(growth) and growth >= 0):
        raise ValueError(f"growth = {growth} must be finite and >= 0")
    if max_dt is not None:
        max_dt = float(max_dt)
        if not (math.isfinite(max_dt) and max_dt > 0):
            raise ValueError(f"max_dt = {max_dt} s must be finite and > 0, or None")
    from yade import PyRunner
    from . import fracture, simulation

    simulation.engine("mesh_step").checkTimeStep = False  # RuntimeError for O.engines not made by fdem.engines
    try:
        fracture.joints_engine().checkTimeStep = False
    except RuntimeError:  # no fracturable body
        pass
    command = f"__import__('fdem.adaptive').adaptive._update({safety!r}, {int(every)}, {growth!r}, {max_dt!r})"
    O.engines = [e for e in O.engines if e.label != LABEL] + [
        PyRunner(iterPeriod=1, command=command, label=LABEL, updateGlobals=False)]
    _evaluate(safety, max_dt)
    return O.dt


def _contact_pairs():
    from yade.wrapper import FDemMeshContact
    return sum(e.contactPairs for e in O.engines if isinstance(e, FDemMeshContact))


def _evaluate(safety, max_dt):
    """O.dt = min(safety x critical_linearised, max_dt); the tag updated."""
    from .simulation import time_steps
    dt = safety * time_steps(linearised=True)["critical_linearised"]
    if max_dt is not None:
        dt = min(dt, max_dt)
    if not (math.isfinite(dt) and dt > 0):
        raise RuntimeError(f"adaptive time step: no finite critical step to take a fraction of (dt = {dt}); "
                           "every DOF is prescribed, or the scene has no mesh")
    O.dt = dt
    O.tags[TAG] = f"{O.iter} {_contact_pairs()}"


def _update(safety, every, growth, max_dt):
    """The runner's step: evaluate when ``every`` steps have passed or the contacts have grown."""
    try:
        last_iter, last_pairs = (int(v) for v in O.tags[TAG].split())
    except (KeyError, ValueError):
        raise RuntimeError(f"adaptive time step: O.tags[{TAG!r}] is missing or not '<iteration> <pairs>' "
                           f"({O.tags[TAG] if TAG in O.tags.keys() else None!r}); call fdem.adaptive.adaptive_time_step() again") from None
    if O.iter - last_iter >= every or _contact_pairs() > (1 + growth) * last_pairs:
        _evaluate(safety, max_dt)
