# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.1, momentum conservation: two identical 10 mm square blocks, Block-1 moving at
0.5 m/s into Block-2 at rest, frictionless, no gravity (E = 30 GPa, nu = 0.25, rho = 2700 kg/m^3,
P_n = P_s = 90 GPa, eta = 9e3 kg/(m s), dt = 3e-8 s, 800 triangles of 1 mm ('cross' pattern),
6e-3 s simulated).

Analytical solution: the total momentum stays m v0 (the paper reports a largest deviation of
~3.7e-10 kg m/s per m) and, without damping, so does the energy. Rigid elastic blocks (the polyhedra
model) exchange their velocities, through a linear spring k = kn L that lasts pi sqrt(m_r / k) with
a peak force v0 sqrt(k m_r) (m_r = m / 2). The gap between the blocks is not given in the paper:
``GAP`` = 1 mm, so that they meet at t = 2 ms.
"""
import math

from .. import models
from . import Scene, check_model

SECTION = "3.1"
SIDE, SIZE = 0.01, 0.001
V0, GAP = 0.5, 0.001
E, NU, RHO, PN, PS, ETA, DT = 30e9, 0.25, 2700.0, 90e9, 90e9, 9e3, 3e-8
DURATION = 6e-3
PAPER_MOMENTUM_ERROR = 3.7e-10
PAPER_TRIANGLES = 800

#: polyhedra/soft sets kn from a resting weight, and two colliding blocks have none; energy/depth
#: with l_ref = the element size
MODELS = tuple(m for m in models.MODELS if m != "polyhedra/soft") + ("energy/depth",)


# --- analytical solution ------------------------------------------------------------------------
def block_mass():
    """One block's mass rho L^2 [kg/m]."""
    return RHO * SIDE * SIDE


def touch_time(gap=GAP):
    """When the blocks meet [s]."""
    return gap / V0


def rigid_final_velocities():
    """(v1, v2) after the collision of two equal rigid elastic blocks [m/s]: exchanged."""
    return 0.0, V0


def rigid_contact_time(kn, mass):
    """Duration pi sqrt(m_r / (kn L)) of the face contact of two rigid blocks of ``mass`` [kg/m] on
    the stock law's linear spring kn L [s]."""
    return math.pi * math.sqrt(0.5 * mass / (kn * SIDE))


def rigid_peak_force(kn, mass):
    """Peak force v0 sqrt(kn L m_r) of that contact [N/m]."""
    return V0 * math.sqrt(kn * SIDE * (0.5 * mass))


def flat_potential(kn, depth):
    """The potential kn L d^2 / 2 of a flat face contact of depth ``depth`` [m] on the stock law
    [J/m] (not what the law reports, see fdem.polyhedra.energy)."""
    return 0.5 * kn * SIDE * depth * depth


# --- meshes -------------------------------------------------------------------------------------
def block_mesh(size=SIZE, origin=(0.0, 0.0)):
    """One block: the 'cross'-pattern square with its lower left corner at ``origin``."""
    from .. import mesh as fmesh
    return fmesh.rectangle(SIDE, SIDE, size, pattern="cross", origin=origin)


def penalty_length(size=SIZE):
    """The FDEM penalty length S_d / L of Block-1's contact edge (its right side) [m]."""
    from .. import polyhedra as ph
    return ph.mesh_penalty_length(block_mesh(size), select=lambda m: m[:, 0] > SIDE - 1e-9)


def _square(x0):
    return [(x0, 0), (x0 + SIDE, 0), (x0 + SIDE, SIDE), (x0, SIDE)]


# --- build --------------------------------------------------------------------------------------
def build(model, dt=1.0, penalty=1.0, mesh=1.0, gap=GAP, track_energy=True, substeps=1):
    """Build the collision for ``model`` (any of :data:`MODELS`; 'polyhedra/soft' raises
    ValueError: its kn is set by a resting weight) with the paper's dt, P_n = P_s and element size
    times ``dt``, ``penalty``, ``mesh``, the blocks ``gap`` [m] apart; ``track_energy`` keeps the
    energy ledger. A requested step above a stability bound is capped. Bodies 'block1' (moving at
    v0) and 'block2'. 'polyhedra': rigid prisms, kn = P_n / l (l the FDEM meshes' penalty length at
    that element size). ``substeps``: the blocks in contact on a clock of dt/substeps
    (:func:`fdem.engines`; FDEM models only). Returns a :class:`fdem.cases.Scene`."""
    if model == "polyhedra/soft":
        raise ValueError("model = 'polyhedra/soft' cannot be built for the collision: its kn is set by the static "
                         "penetration of a resting weight, and colliding blocks without gravity have none")
    check_model(model, MODELS)
    from yade import O
    O.reset()
    h = SIZE * mesh
    if models.is_polyhedra(model):
        if substeps != 1:
            raise ValueError(f"substeps = {substeps!r}: the polyhedra model steps with YADE's NewtonIntegrator, which has no fast clock")
        return _build_polyhedra(model, dt, penalty, h, gap, track_energy)
    import fdem
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                        shear_penalty=PS * penalty)
    block1 = fdem.add_body(block_mesh(h), mat, velocity=(V0, 0))
    block2 = fdem.add_body(block_mesh(h, origin=(SIDE + gap, 0)), mat)
    step, capped = fdem.capped_dt(DT * dt, **models.step_options(model, h))
    bounds = fdem.time_steps(**models.step_options(model, h))
    O.engines = fdem.engines(dt=step, track_energy=track_energy, substeps=substeps, **models.engine_options(model, h))
    info = {"h": h, "triangles": len(block1.triangles) + len(block2.triangles),
            "critical_elements": bounds["critical_elements"], "critical_contact": bounds["critical_contact"]}
    return Scene(model, {"block1": block1, "block2": block2}, step, capped, info)


def _build_polyhedra(model, dt, penalty, h, gap, track_energy):
    from yade import O
    from .. import polyhedra as ph
    ell = penalty_length(h)
    mat = ph.material(young=E, poisson=NU, density=RHO, normal_penalty=PN * penalty, shear_penalty=PS * penalty,
                      penalty_length=ell)
    block1 = ph.add_prism(_square(0.0), mat, velocity=(V0, 0), thickness=SIDE)
    block2 = ph.add_prism(_square(SIDE + gap), mat, thickness=SIDE)
    step, capped = ph.capped_dt(DT * dt)
    critical = ph.time_steps()["critical_contact"]
    O.engines = ph.engines(dt=step, track_energy=track_energy)
    info = {"h": h, "penalty_length": ell, "kn": ph.stiffness(mat)[0], "critical_dt": critical}
    return Scene(model, {"block1": block1, "block2": block2}, step, capped, info)
