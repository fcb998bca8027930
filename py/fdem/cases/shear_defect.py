# SPDX-License-Identifier: GPL-2.0-or-later
"""The smallest scene showing the shared shear force of YADE's stock polyhedra law
(Polyhedra.hpp:286; doc/polyhedra_baseline.md): a fixed base slab and two 10 mm blocks resting on
it at their static penetration, A sliding at ``SPEED`` along +x, B at rest, friction ``MU``,
gravity ``G``, kn = ``KN`` per unit thickness (overlaps well above CGAL's resolution), ks = kn.

Analytical solution: B stays at rest (friction only resists motion) and A decelerates at mu g. The
stock law instead starts each contact from the shear force of the contact handled before it, so B
inherits A's friction mu F_n every step and is dragged along -x at the speed v = mu F_n / (ks dt)
at which its own increment ks v dt cancels it (:func:`defect_creep_velocity`).
"""
from . import Scene, check_model

SIDE, RHO, G = 0.01, 2700.0, 9.81
E, NU = 30e9, 0.25
MU, SPEED = 0.5, 0.1
KN = 2.5e10     # [N/m per m^2 of overlap area]
DT = 1e-6

#: a scene of the stock law's own defect
MODELS = ("polyhedra",)


def weight():
    """A block's weight rho L^2 g [N/m]."""
    return RHO * SIDE * SIDE * G


def deceleration(mu=MU):
    """Block A's deceleration mu g while it slides [m/s^2]."""
    return mu * G


def defect_creep_velocity(ks, dt, mu=MU):
    """The stock law's drag on block B, v = -mu F_n / (ks dt) along x [m/s] (physically 0)."""
    return -mu * weight() / (ks * dt)


def build(model="polyhedra", dt=1.0, penalty=1.0, mesh=1.0, mu=MU):
    """Build the scene (``model`` 'polyhedra' only) with ``DT``, ``KN`` times ``dt``, ``penalty``;
    ``mesh`` must be 1 (the rigid blocks have no mesh). Bodies 'base' (fixed), 'a' (sliding) and
    'b' (at rest). Returns a :class:`fdem.cases.Scene`."""
    check_model(model, MODELS)
    if mesh != 1.0:
        raise ValueError(f"mesh = {mesh}: the shear-defect scene has no mesh to refine")
    from yade import O
    from .. import polyhedra as ph
    O.reset()
    mat = ph.material(young=E, poisson=NU, density=RHO, normal_penalty=KN * penalty, friction=mu, penalty_length=1.0)
    d = ph.static_penetration(mat, weight(), SIDE)
    s = SIDE
    base = ph.add_prism([(-6 * s, -s), (6 * s, -s), (6 * s, 0), (-6 * s, 0)], mat, fixed=True, thickness=s)
    a = ph.add_prism([(-4 * s, -d), (-3 * s, -d), (-3 * s, s - d), (-4 * s, s - d)], mat, velocity=(SPEED, 0))
    b = ph.add_prism([(3 * s, -d), (4 * s, -d), (4 * s, s - d), (3 * s, s - d)], mat)
    step, capped = ph.capped_dt(DT * dt)
    O.engines = ph.engines(gravity=(0, -G), dt=step)
    kn, ks = ph.stiffness(mat)
    return Scene(model, {"base": base, "a": a, "b": b}, step, capped,
                 {"kn": kn, "ks": ks, "static_penetration": d})
