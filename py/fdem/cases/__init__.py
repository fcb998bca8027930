# SPDX-License-Identifier: GPL-2.0-or-later
"""The benchmark cases, each defined once and built for every contact model.

One module per case (``fdem.cases.incline``, ``fdem.cases.collision``, ...). Every case module has:

* its constants, at module level, in SI units with the paper's values (``E``, ``NU``, ``RHO``,
  ``PN``, ``PS``, ``ETA``, ``DT``, geometry), and the section of the paper it comes from;
* its meshes, as functions of the element size (``*_mesh(...)`` returning :class:`fdem.mesh.Mesh`);
* its analytical solution, as functions (e.g. ``acceleration(mu)``, ``analytical_forces(mu, m)``);
* ``MODELS``: the models of :mod:`fdem.models` it can be built with;
* ``build(model, dt=1.0, penalty=1.0, mesh=1.0, **options)``: resets the YADE scene, builds the
  case for ``model`` with the paper's time step, penalties and element size multiplied by the
  three factors, sets ``O.engines`` and ``O.dt``, and returns a :class:`Scene`. A model the case
  cannot be built with raises ValueError naming it (never a silent fallback).

Two cases measure the joints alone and need no contact model: ``joint_patch`` (the critical time
step) and ``joint_compliance`` (the apparent modulus). Their ``build`` takes the case's own
arguments, and their :class:`Scene` has ``model`` None.

Paper scripts and benchmarks are drivers over these modules: they build, step with
:func:`fdem.run`, measure and report. They define no geometry, constant or analytical value of
their own, and never import each other.
"""
import dataclasses

from .. import models

__all__ = ["Scene", "check_model"]


@dataclasses.dataclass
class Scene:
    """A built case: the ``model``, its ``bodies`` by name (:class:`fdem.arrays.ArrayBody` or
    :class:`fdem.polyhedra.Prism`, which share the body protocol of :mod:`fdem.body`), the time step
    ``dt`` [s] set as ``O.dt``, whether it was ``capped`` below the requested one by a stability
    bound (then 0.9 of the binding bound, see :func:`fdem.capped_dt`), and ``info``: facts of the
    build worth reporting (element counts, penalties, bounds, ...)."""
    model: str
    bodies: dict
    dt: float
    capped: bool = False
    info: dict = dataclasses.field(default_factory=dict)

    def __getitem__(self, name):
        return self.bodies[name]


def check_model(model, allowed):
    """``model`` if the case can be built with it (one of ``allowed``), else ValueError."""
    return models.check(model, allowed)

