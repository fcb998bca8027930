# SPDX-License-Identifier: GPL-2.0-or-later
"""A block resting on a slab: the 10 mm square of paper 3.2 (its material, penalties, time step and
2.5 mm Delaunay elements) on a fixed 20 x 5 mm slab under g = 9.8 m/s^2, from rest, friction 0.2.

Analytical solution: nothing moves, and the contact force is the weight m g, vertical. The FDEM
block starts just touching (it settles by its penalty penetration and elastic compression); the
rigid prism of the polyhedra models at the stock contact's static penetration (a flat
:func:`fdem.polyhedra.equilibrium_square`).
"""
import numpy as np

from .. import models
from . import Scene, check_model
from .incline import DT, E, ETA, G, MU, NU, PN, PS, RHO, SIDE, SIZE, SOFT_PENETRATION_FACTOR

SLAB = (2 * SIDE, 0.5 * SIDE)               # the slab's width and depth [m]
SLAB_ORIGIN = (-0.5 * SIDE, -0.5 * SIDE)    # its lower left corner: the block sits on y = 0 [m]
TANGENT = np.array([1.0, 0.0])              # along the slab's top face
NORMAL = np.array([0.0, 1.0])               # its outward normal

MODELS = models.MODELS


def block_mass():
    """The block's mass rho L^2 [kg/m]."""
    return RHO * SIDE * SIDE


def analytical_force(mass):
    """The slab's force on the resting block, its weight (0, m g) [N/m]."""
    return np.array([0.0, mass * G])


def meshes(size=SIZE):
    """(block, slab): Delaunay meshes of the square (lower left corner at the origin) and the slab."""
    from .. import mesh as fmesh
    block = fmesh.rectangle(SIDE, SIDE, size, pattern="delaunay")
    slab = fmesh.rectangle(*SLAB, size, origin=SLAB_ORIGIN, pattern="delaunay")
    return block, slab


def _slab_outline():
    return [(-0.5 * SIDE, -0.5 * SIDE), (1.5 * SIDE, -0.5 * SIDE), (1.5 * SIDE, 0.0), (-0.5 * SIDE, 0.0)]


def build(model, dt=1.0, penalty=1.0, mesh=1.0, mu=MU, track_energy=True):
    """Build the resting block for ``model`` (any of :data:`MODELS`) with the paper's (3.2) dt,
    P_n = P_s and element size times ``dt``, ``penalty``, ``mesh``, friction ``mu``; a requested
    step above a stability bound is capped. Bodies 'block' and 'slab' (fixed). 'polyhedra': kn =
    P_n / l, l the penalty length of the FDEM meshes' contact edges, ks = (L / h) P_s;
    'polyhedra/soft': kn such that the static penetration is 100 x CGAL's DISTANCE_LIMIT (times
    ``penalty``). Returns a :class:`fdem.cases.Scene`; ``info`` as :func:`fdem.cases.incline.build`."""
    check_model(model, MODELS)
    from yade import O
    O.reset()
    h = SIZE * mesh
    block_mesh, slab_mesh = meshes(h)
    if models.is_polyhedra(model):
        return _build_polyhedra(model, dt, penalty, h, mu, block_mesh, slab_mesh, track_energy)
    import fdem
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                        shear_penalty=PS * penalty, friction=mu)
    block = fdem.add_body(block_mesh, mat)
    slab = fdem.add_body(slab_mesh, mat, fixed=True)
    step, capped = fdem.capped_dt(DT * dt)
    bounds = fdem.time_steps()  # critical_contact: over the elements that move, the block's
    O.engines = fdem.engines(gravity=(0.0, -G), dt=step, track_energy=track_energy, **models.engine_options(model))
    info = {"h": h, "mass": block.mass(), "triangles": len(block.triangle_ids) + len(slab.triangle_ids),
            "triangles_moving": len(block.triangle_ids),
            "critical_elements": bounds["critical_elements"], "critical_contact": bounds["critical_contact"]}
    return Scene(model, {"block": block, "slab": slab}, step, capped, info)


def _build_polyhedra(model, dt, penalty, h, mu, block_mesh, slab_mesh, track_energy):
    from yade import O
    from .. import polyhedra as ph
    weight = analytical_force(block_mass())[1]
    if model == "polyhedra/soft":
        pn, ell = penalty * weight / (SIDE * SOFT_PENETRATION_FACTOR * ph.DISTANCE_LIMIT), 1.0
    else:
        pn = PN * penalty
        ell = ph.mesh_penalty_length(block_mesh, slab_mesh, select=lambda m: np.abs(m[:, 1]) < 1e-9)
    mat = ph.material(young=E, poisson=NU, density=RHO, normal_penalty=pn, shear_penalty=PS * penalty, friction=mu,
                      penalty_length=ell, shear_pairs=SIDE / h)
    slab = ph.add_prism(_slab_outline(), mat, fixed=True, thickness=SIDE)
    kn, ks = ph.stiffness(mat)
    outline, depths = ph.equilibrium_square((0.0, 0.0), TANGENT, SIDE, weight, 0.0, kn)
    block = ph.add_prism(outline, mat)
    step, capped = ph.capped_dt(DT * dt)
    critical = ph.time_steps()["critical_contact"]
    O.engines = ph.engines(gravity=(0.0, -G), dt=step, track_energy=track_energy)
    info = {"h": h, "mass": block.mass(), "penalty_length": ell, "kn": kn, "ks": ks, "critical_dt": critical,
            "static_penetration": ph.static_penetration(mat, weight, SIDE), "start_depths": list(depths)}
    return Scene(model, {"block": block, "slab": slab}, step, capped, info)
