# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.5, tangential contact force under a pure normal approach (Fig. 10).

Block-1, a 10 mm square of two triangles, is driven down at a constant 0.01 m/s with x held, into
the fixed Block-2, a 20 mm wide x 5 mm high rectangle of two triangles (E = 30 GPa, nu = 0.2,
rho = 2700 kg/m^3, eta = 2.5e5 kg/(m s), P_n = P_s = 30 GPa, mu = 0.2, no gravity, dt = 4e-7 s,
0.032 s). With no relative tangential motion the tangential force must stay zero.

Not in the paper: both blocks are cut by the diagonal from their lower-left corner; Block-1 is
centred over Block-2 (x from 5 to 15 mm) with its base GAP = 0.02 mm above Block-2's top, so that
it touches at t = 2 ms and ends 0.30 mm deep. Two pairs then touch: Block-1's lower triangle (its
whole base) and the 45-degree corner of its upper triangle, both against Block-2's upper triangle.

Two drives: the paper's rigid one (every node of Block-1 prescribed: no DOF is free, and the
elements set no limit on the step), and a deformable one (only Block-1's top nodes driven, x held
on all its nodes), whose elements' critical step, 4.1e-7 s, still admits the paper's. A wholly
free Block-1 would be limited to 2.36e-7 s by its viscosity (eta = 2.5e5).

Analytical value: the rigid drive's normal force at penetration delta (:func:`rigid_normal_force`;
energy/depth, l_ref = DEPTH_LENGTH: :func:`depth_rigid_normal_force`).
"""
import numpy as np

from .. import models
from . import Scene, check_model

SIDE, W2, H2 = 0.01, 0.02, 0.005          # Block-1 side; Block-2 width and height [m]
X1, GAP = 0.005, 2e-5                      # Block-1's left edge; initial gap [m] (not in the paper)
V0, DURATION, DT = 0.01, 0.032, 4e-7
E, NU, RHO, PN, ETA, MU = 30e9, 0.2, 2700.0, 30e9, 2.5e5, 0.2   # P_s = P_n

MODELS = models.FDEM_MODELS + ("energy/depth",)
DEPTH_LENGTH = SIDE                        # l_ref of energy/depth [m] (not in the paper)


def block1_mesh():
    """Block-1, two triangles cut by the diagonal from its lower-left corner, base at H2 + GAP."""
    from .. import mesh
    return mesh.rectangle(SIDE, SIDE, SIDE, origin=(X1, H2 + GAP), pattern="diagonal")


def block2_mesh():
    """Block-2, two triangles cut by the diagonal from its lower-left corner, top at H2."""
    from .. import mesh
    return mesh.rectangle(W2, H2, W2, pattern="diagonal")


def rigid_normal_force(delta, pn=PN):
    """Total normal force [N/m] on the rigidly driven Block-1 at penetration ``delta`` [m]: the
    base pair (trapezoid S = d(2w - d)/2, |GH| = w - d) plus the corner pair (triangle S = d^2/2,
    |GH| = d), S_d = 50 mm^2 for both."""
    d = np.maximum(delta, 0.0)
    w = SIDE
    sd = (SIDE * SIDE / 2 + W2 * H2 / 2) / 2
    return pn / sd * (d * (2 * w - d) / 2 * (w - d) + d ** 3 / 2)


def depth_rigid_normal_force(delta, pn=PN):
    """energy/depth's force [N/m] on the rigidly driven Block-1 at penetration ``delta`` [m]: the flat
    punch's P d (SIDE - d/2), P = P_n/DEPTH_LENGTH, over both pairs together (Block-2's depth is the
    distance to its top there, Block-1's to its base, less its two bottom corners' P d^2/4 each)."""
    d = np.maximum(delta, 0.0)
    return pn / DEPTH_LENGTH * d * (SIDE - d / 2)


def build(model, dt=1.0, penalty=1.0, mesh=1.0, deformable=False, velocity=V0):
    """Block-1 driven down at ``velocity`` into the fixed Block-2: every node (``deformable``
    False, the paper's test) or only its top nodes, x held on all; step DT x ``dt``
    (:func:`fdem.capped_dt`); P_n = P_s = PN x ``penalty``. Two elements per block: ``mesh``
    must be 1. Bodies: 'block1',
    'block2'; info: the time-step bounds and Block-1's critical step when free."""
    import fdem
    from yade import O
    if model in models.POLYHEDRA_MODELS:
        raise ValueError(f"model = {model!r}: the tangential-force case needs deformable bodies "
                         "(its deformable drive, the FDEM laws' shear), not rigid prisms")
    check_model(model, MODELS)
    if mesh != 1.0:
        raise ValueError(f"mesh = {mesh!r}: the tangential-force case is two elements per block, "
                         "it has no element size")
    O.reset()
    pn = PN * penalty
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=pn, shear_penalty=pn,
                        friction=MU)
    block1 = fdem.add_body(block1_mesh(), mat, velocity=(0.0, -velocity))
    critical1 = fdem.time_steps()["critical_elements"]   # Block-1 alone and free, for the report
    block2 = fdem.add_body(block2_mesh(), mat, fixed=True)
    if deformable:
        block1.set_velocity((0.0, 0.0), axes="x")
        block1.set_velocity((0.0, -velocity), nodes=block1.nodes_where(lambda x, y: y > H2 + GAP + SIDE / 2),
                            axes="xy")
    else:
        block1.set_velocity((0.0, -velocity))
    step, capped = fdem.capped_dt(DT * dt, **models.step_options(model, DEPTH_LENGTH))
    steps = fdem.time_steps(**models.step_options(model, DEPTH_LENGTH))
    O.engines = fdem.engines(dt=step, **models.engine_options(model, DEPTH_LENGTH))
    return Scene(model, {"block1": block1, "block2": block2}, O.dt, capped=capped,
                 info={"time_steps": steps, "critical_block1": critical1, "penalty": pn})
