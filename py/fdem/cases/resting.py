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
from . import _block_on_support as support
from . import check_model
from .incline import G, MU, RHO, SIDE, SIZE

SLAB = (2 * SIDE, 0.5 * SIDE)               # the slab's width and depth [m]
SLAB_ORIGIN = (-0.5 * SIDE, -0.5 * SIDE)    # its lower left corner: the block sits on y = 0 [m]
TANGENT = np.array([1.0, 0.0])              # along the slab's top face
NORMAL = np.array([0.0, 1.0])               # its outward normal

MODELS = models.MODELS + ("energy/depth",)   # energy/depth: l_ref = the element size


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
    ``penalty``). Returns a
    :class:`fdem.cases.Scene`; ``info`` as :func:`fdem.cases.incline.build`."""
    check_model(model, MODELS)
    from yade import O
    O.reset()
    h = SIZE * mesh
    block_mesh, slab_mesh = meshes(h)
    if models.is_polyhedra(model):
        from .. import polyhedra
        ell = None if model == "polyhedra/soft" else polyhedra.mesh_penalty_length(
            block_mesh, slab_mesh, select=lambda m: np.abs(m[:, 1]) < 1e-9)
        return support.build_polyhedra(model, _slab_outline(), (0.0, 0.0), TANGENT, analytical_force(block_mass())[1],
                                       0.0, ell, "slab", dt, penalty, mu, track_energy, h)
    return support.build_fdem(model, block_mesh, slab_mesh, "slab", dt, penalty, mu, track_energy, h)
