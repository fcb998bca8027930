# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.2, frictional sliding (Figs. 4-6): a 10 mm square block (Block-1) on the 30 deg
incline of a fixed right-triangle block (Block-2), under gravity g = 9.8 m/s^2, from rest
(E = 30 GPa, nu = 0.2, rho = 2700 kg/m^3, P_n = P_s = 300 GPa, eta = 1.8e4 kg/(m s), dt = 6e-8 s,
unstructured Delaunay elements of 2.5 mm, 0.18 s simulated).

Analytical solution (Eqs. 33-36), psi = 30 deg: a = g (sin psi - mu cos psi) for mu < tan psi and
0 otherwise, s(t) = a t^2 / 2 and v(t) = a t along the incline, F_n = m g cos psi, F_s = mu F_n
(sliding) or m g sin psi (sticking).

Geometry, read from the paper where it is silent:

- "The lateral length of Block-2 is 60 mm" is read as the vertical leg (``HEIGHT``), giving a
  120 mm incline: a 60 mm horizontal leg (69 mm incline) cannot hold the mu = 0 run (s = 79 mm in
  0.18 s). ``HEIGHT_QUICK`` is the short Block-2 of the quick runs (20 mm incline).
- Block-2 is fixed, so its interior mesh affects only the cost: ``layout='banded'`` meshes a band
  of depth ``BAND`` under the incline at the element size and the rest at ``CORE``, conforming on
  their interface (337 elements instead of the uniform 1222); ``layout='uniform'`` meshes it all at
  the element size (the banded layout needs a leg longer than 2 h / cos psi).
- Block-1 starts just touching, its up-slope lower corner ``START`` down the incline from Block-2's
  top vertex. The rigid prisms of the polyhedra models start at rest in the stock contact's static
  equilibrium (:func:`fdem.polyhedra.equilibrium_square`): the undamped rigid contact rocks forever
  if started flat.
"""
import math

import numpy as np

from .. import models
from . import _block_on_support as support
from . import check_model
from ._section32 import DT, E, ETA, G, NU, PN, PS, RHO, SIDE, SOFT_PENETRATION_FACTOR  # noqa: F401 (the case's constants)

SECTION = "3.2"
SIZE = 0.0025                       # the element size [m]
PSI = math.radians(30.0)
MU = 0.2                            # the friction of Fig. 6a, the default of build()
HEIGHT, HEIGHT_QUICK = 0.06, 0.01   # vertical leg of Block-2 [m]
BAND, CORE = 2 * SIZE, 0.02         # fine band under the incline, coarse rest of Block-2 [m]
START = SIZE                        # Block-1's up-slope lower corner below Block-2's top vertex [m]
DURATION = 0.18
PAPER_TRIANGLES = 1352
LAYOUTS = ("banded", "uniform")

TANGENT = np.array([math.cos(PSI), -math.sin(PSI)])  # down-slope unit vector along the incline
NORMAL = np.array([math.sin(PSI), math.cos(PSI)])    # outward normal of the incline

MODELS = models.MODELS + ("energy/depth",)   # energy/depth: l_ref = the element size


# --- analytical solution ------------------------------------------------------------------------
def acceleration(mu):
    """Analytical acceleration along the incline (Eqs. 33-34): zero when the block sticks."""
    return max(0.0, G * (math.sin(PSI) - mu * math.cos(PSI)))


def displacement(mu, t):
    """Eq. 33: s(t) = a t^2 / 2 along the incline [m]."""
    return 0.5 * acceleration(mu) * t ** 2


def velocity(mu, t):
    """Eq. 34: v(t) = a t along the incline [m/s]."""
    return acceleration(mu) * t


def leapfrog_displacement(mu, t, dt):
    """The integrator's exact answer for a constant acceleration from rest, s = a t (t + dt) / 2 at
    O.time = t: YADE's first kick is a full a dt (v = a t is exact), a relative offset dt / t from
    Eq. 33."""
    return 0.5 * acceleration(mu) * t * (t + dt)


def analytical_forces(mu, mass):
    """Eqs. 35-36: (F_n, F_s) of Block-2 on Block-1 [N/m], F_s positive up the slope."""
    fn = mass * G * math.cos(PSI)
    return fn, (mass * G * math.sin(PSI) if mu >= math.tan(PSI) else mu * fn)


def block_mass():
    """Block-1's mass rho L^2 [kg/m]."""
    return RHO * SIDE * SIDE


# --- meshes -------------------------------------------------------------------------------------
def _split(p, q, h):
    """Points splitting segment p -> q into equal pieces <= h, p included and q excluded."""
    from ..mesh import split_segment
    return list(split_segment(p, q, h)[:-1])


def incline_mesh(height=HEIGHT, size=SIZE, layout="banded", band=BAND, core=CORE):
    """Block-2: the right triangle (0, 0), (height / tan psi, 0), (0, height), its incline split into
    pieces <= size. ``layout='banded'``: a band of depth ``band`` under the incline meshed at
    ``size`` and the rest at ``core``, the two meshes sharing the interface nodes;
    ``layout='uniform'``: all of it at ``size``."""
    from .. import mesh as fmesh
    if layout not in LAYOUTS:
        raise ValueError(f"layout = {layout!r} is not one of {LAYOUTS}")
    lx = height / math.tan(PSI)
    a, b, c = np.array([0.0, 0.0]), np.array([lx, 0.0]), np.array([0.0, height])
    if layout == "uniform":
        return fmesh.polygon([a] + _split(b, c, size) + [c], size)
    bp = np.array([lx - band / math.sin(PSI), 0.0])
    cp = np.array([0.0, height - band / math.cos(PSI)])
    if not (bp[0] > 0 and cp[1] > 0):
        raise ValueError(f"height = {height} m is too short for a band of {band} m: use layout='uniform'")
    fine = fmesh.polygon(_split(bp, b, size) + _split(b, c, size) + _split(c, cp, size) + _split(cp, bp, size), size)
    u = (bp - cp) / np.linalg.norm(bp - cp)
    across = np.array([-u[1], u[0]])
    on = np.abs((fine.nodes - cp) @ across) < 1e-9 * height
    iface = fine.nodes[on][np.argsort((fine.nodes[on] - cp) @ u)]  # cp ... bp
    rest = fmesh.polygon([a] + _split(a, bp, core)[1:] + list(iface[::-1][:-1]) + _split(cp, a, core), core)
    mesh = fmesh.merge(fine, rest)  # raises if the coarse part split the interface (a seam)
    return mesh


def top(height=HEIGHT):
    """Block-2's top vertex (2,) [m]."""
    return np.array([0.0, height])


def start_corner(height=HEIGHT):
    """Block-1's up-slope lower corner at the start, on the incline (2,) [m]."""
    return top(height) + START * TANGENT


def block_mesh(height=HEIGHT, size=SIZE):
    """Block-1: the Delaunay-meshed square, its lower edge on the incline from :func:`start_corner`."""
    from .. import mesh as fmesh
    q = start_corner(height)
    return fmesh.rectangle(SIDE, SIDE, size, pattern="delaunay").rotated(-PSI).translated(*q)


def penalty_length(height=HEIGHT, size=SIZE, layout="banded"):
    """The FDEM penalty length S_d / L of the contact edges of :func:`block_mesh` and
    :func:`incline_mesh` [m], which maps P_n onto the stock polyhedra law."""
    from .. import polyhedra as ph
    q, t = start_corner(height), top(height)
    return ph.mesh_penalty_length(block_mesh(height, size), incline_mesh(height, size, layout),
                                  select=[lambda m: np.abs((m - q) @ NORMAL) < 1e-9,
                                          lambda m: np.abs((m - t) @ NORMAL) < 1e-9])


# --- build --------------------------------------------------------------------------------------
def build(model, dt=1.0, penalty=1.0, mesh=1.0, mu=MU, height=HEIGHT, layout="banded", track_energy=True):
    """Build the incline for ``model`` (any of :data:`MODELS`) with the paper's dt, P_n = P_s and
    element size times ``dt``, ``penalty``, ``mesh``; friction ``mu``, Block-2's vertical leg
    ``height`` [m] and mesh ``layout`` (see the module notes); ``track_energy`` keeps the energy
    ledger. A requested step above a stability bound is capped (:func:`fdem.capped_dt`).

    FDEM models: bodies 'block' (Block-1, just touching) and 'incline' (Block-2, fixed).
    'polyhedra': rigid prisms, kn = P_n / l with l the penalty length of the FDEM meshes at that
    element size (:func:`penalty_length`), ks = (L / h) P_s; 'polyhedra/soft': kn such that the
    static penetration is 100 x CGAL's DISTANCE_LIMIT (times ``penalty``), ks the same; the block
    starts at rest in the stock contact's static equilibrium. Returns a :class:`fdem.cases.Scene`
    whose ``info`` holds the element size ``h``, the mass and the bounds (FDEM) or the stiffnesses,
    the penalty length and the start depths (polyhedra)."""
    check_model(model, MODELS)
    from yade import O
    O.reset()
    h = SIZE * mesh
    if models.is_polyhedra(model):
        ell = None if model == "polyhedra/soft" else penalty_length(height, h, layout)
        return support.build_polyhedra(model, [(0, 0), (height / math.tan(PSI), 0), (0, height)], start_corner(height),
                                       TANGENT, analytical_forces(mu, block_mass())[0], min(mu, math.tan(PSI)), ell,
                                       "incline", dt, penalty, mu, track_energy, h)
    return support.build_fdem(model, block_mesh(height, h), incline_mesh(height, h, layout), "incline", dt, penalty, mu,
                              track_energy, h)
