# SPDX-License-Identifier: GPL-2.0-or-later
"""The build shared by the gravity cases (:mod:`~fdem.cases.incline`, :mod:`~fdem.cases.resting`):
paper 3.2's 10 mm block, from rest under gravity on a fixed support, with 3.2's material."""
from .. import models
from . import Scene
from ._section32 import DT, E, ETA, G, NU, PN, PS, RHO, SIDE, SOFT_PENETRATION_FACTOR


def build_fdem(model, block_mesh, support_mesh, support, dt, penalty, mu, track_energy, h):
    """The deformable block on the fixed deformable support (named ``support``), 3.2's dt and
    penalties times ``dt`` and ``penalty`` (a step above a stability bound capped); energy/depth
    with l_ref = ``h``, the element size, whatever the support's coarser core."""
    import fdem
    from yade import O
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                        shear_penalty=PS * penalty, friction=mu)
    block = fdem.add_body(block_mesh, mat)
    base = fdem.add_body(support_mesh, mat, fixed=True)
    step, capped = fdem.capped_dt(DT * dt, **models.step_options(model, h))
    bounds = fdem.time_steps(**models.step_options(model, h))  # critical_contact: over the elements that move, the block's
    O.engines = fdem.engines(gravity=(0.0, -G), dt=step, track_energy=track_energy, **models.engine_options(model, h))
    info = {"h": h, "mass": block.mass(), "triangles": len(block.triangles) + len(base.triangles),
            "triangles_moving": len(block.triangles), f"triangles_{support}": len(base.triangles),
            "critical_elements": bounds["critical_elements"], "critical_contact": bounds["critical_contact"]}
    return Scene(model, {"block": block, support: base}, step, capped, info)


def build_polyhedra(model, support_outline, corner, tangent, normal_force, friction_ratio, penalty_length, support,
                    dt, penalty, mu, track_energy, h):
    """The rigid square prism at rest in the stock contact's static equilibrium (its up-slope lower
    corner at ``corner``, its lower face along ``tangent``, pressed by ``normal_force`` with the
    friction force ``friction_ratio`` times it) on the fixed prism ``support_outline``.
    'polyhedra': kn = P_n / ``penalty_length``, ks = (L / h) P_s; 'polyhedra/soft': kn such that
    the static penetration is SOFT_PENETRATION_FACTOR x CGAL's DISTANCE_LIMIT, both times
    ``penalty``."""
    from yade import O
    from .. import polyhedra as ph
    if model == "polyhedra/soft":
        pn, ell = penalty * normal_force / (SIDE * SOFT_PENETRATION_FACTOR * ph.DISTANCE_LIMIT), 1.0
    else:
        pn, ell = PN * penalty, penalty_length
    mat = ph.material(young=E, poisson=NU, density=RHO, normal_penalty=pn, shear_penalty=PS * penalty, friction=mu,
                      penalty_length=ell, shear_pairs=SIDE / h)
    base = ph.add_prism(support_outline, mat, fixed=True, thickness=SIDE)
    kn, ks = ph.stiffness(mat)
    outline, depths = ph.equilibrium_square(corner, tangent, SIDE, normal_force, friction_ratio, kn)
    block = ph.add_prism(outline, mat)
    step, capped = ph.capped_dt(DT * dt)
    critical = ph.time_steps()["critical_contact"]
    O.engines = ph.engines(gravity=(0.0, -G), dt=step, track_energy=track_energy)
    info = {"h": h, "mass": block.mass(), "penalty_length": ell, "kn": kn, "ks": ks, "critical_dt": critical,
            "static_penetration": ph.static_penetration(mat, normal_force, SIDE), "start_depths": list(depths)}
    return Scene(model, {"block": block, support: base}, step, capped, info)
