# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.4, direction of the normal contact force (Fig. 9).

Two overlapping equilateral triangles of one element each: Block-1 (side 10 mm) fixed and Block-2
(side 5 mm) driven at a constant 0.1 m/s along x with its y held, so that the overlap stays
constant while it slides (E = 30 GPa, nu = 0.25, rho = 2700 kg/m^3, P_n = P_s = 300 GPa,
eta = 7.8e4 kg/(m s), no friction, no gravity, dt = 2.6e-7 s, 5.72e-2 s, i.e. a 5.72 mm slide).

Not in the paper: the overlap. Block-2 is apex up with its apex DEPTH = 2 mm above Block-1's base
BC and slides symmetrically about the middle of BC, so that the apex crosses from Block-1's
sub-triangle ABO into BOC and from BOC into AOC (O its centroid) at a quarter and three quarters
of the run, as in Fig. 9b; the overlap is a constant equilateral triangle of height DEPTH on BC.
Both blocks have every DOF prescribed: pure kinematics, and the elements set no limit on the step.

Analytical values: the normal force on Block-1 points along +y, GAMMA = 90 degrees from the x axis
(the overlap's G and H lie on BC), of magnitude P_n S |GH|/S_d; with energy/depth (l_ref =
DEPTH_LENGTH) the same direction and (sqrt 3/4) P DEPTH^2 while the overlap lies in BOC
(:func:`depth_normal_force`), tilted outside it.
"""
import math

import numpy as np

from .. import models
from . import Scene, check_model

SQ3 = math.sqrt(3.0)
L1, L2 = 0.01, 0.005             # sides of Block-1 (target, fixed) and Block-2 (driven) [m]
DEPTH = 0.002                    # height of Block-2's apex above Block-1's base [m] (not in the paper)
V0, DURATION, DT = 0.1, 5.72e-2, 2.6e-7
E, NU, RHO, PN, ETA = 30e9, 0.25, 2700.0, 300e9, 7.8e4   # P_s = P_n, no friction
GAMMA = 90.0                     # direction of the normal force on Block-1 [degrees from x]
REGIONS = ("ABO", "BOC", "AOC")  # Block-1's sub-triangles in the order the apex visits them

MODELS = models.FDEM_MODELS + ("energy/depth",)
DEPTH_LENGTH = L2                # l_ref of energy/depth [m] (not in the paper)


def block1_nodes():
    """Block-1: B (0, 0), C (L1, 0), A (L1/2, L1 sqrt(3)/2), counter-clockwise."""
    return np.array([(0.0, 0.0), (L1, 0.0), (L1 / 2, L1 * SQ3 / 2)])


def block2_nodes(apex_x):
    """Block-2 apex up, apex at (apex_x, DEPTH)."""
    h = L2 * SQ3 / 2
    y0 = DEPTH - h
    return np.array([(apex_x - L2 / 2, y0), (apex_x + L2 / 2, y0), (apex_x, DEPTH)])


def start_apex_x(velocity=V0, duration=DURATION):
    """The apex's x at t = 0 that centres a slide of ``velocity`` x ``duration`` on BC [m]."""
    return L1 / 2 - velocity * duration / 2


def sub_triangle(x, y):
    """Sub-triangle of Block-1 (ABO, BOC or AOC) holding the point (x, y)."""
    if y > x / SQ3 and x < L1 / 2:
        return "ABO"
    if y > (L1 - x) / SQ3 and x >= L1 / 2:
        return "AOC"
    return "BOC"


def normal_force(pn=PN):
    """F_n = P_n S |GH|/S_d [N/m] for the constant overlap, an equilateral triangle of height
    DEPTH (S = DEPTH^2/sqrt 3, |GH| = 2 DEPTH/sqrt 3), S_d the mean of the two elements' areas."""
    S = DEPTH ** 2 / SQ3
    gh = 2 * DEPTH / SQ3
    Sd = SQ3 / 4 * (L1 ** 2 + L2 ** 2) / 2
    return pn * S * gh / Sd


def overlap_in_boc(apex_x):
    """The overlap (Block-2's apex, on BC) lies in Block-1's sub-triangle BOC, where BC is Block-1's
    nearest edge: its three vertices do, sqrt(3) DEPTH <= apex_x <= L1 - sqrt(3) DEPTH."""
    return SQ3 * DEPTH <= apex_x <= L1 - SQ3 * DEPTH


def depth_normal_force(pn=PN):
    """energy/depth's force on Block-1 while :func:`overlap_in_boc`: (sqrt 3/4) P DEPTH^2 along +y
    [N/m], P = P_n/DEPTH_LENGTH. The overlap is Block-2's apex, a triangle of height d and half-angle
    30 deg, on which Block-2's depth is the distance to its nearer sloped edge and Block-1's the
    height above BC: phi = (P/2)(sqrt3 d^3/18 + d^3/(3 sqrt3)) = sqrt3 P d^3/12, whatever the apex's
    x, and Block-1 is pushed by d phi/d d. Outside BOC Block-1's depth follows AB (or AC) near the
    apex and the force tilts: this potential's direction is not the paper's 90 degrees there."""
    return SQ3 / 4 * pn / DEPTH_LENGTH * DEPTH ** 2


def build(model, dt=1.0, penalty=1.0, mesh=1.0, velocity=V0, duration=DURATION):
    """Block-1 fixed and Block-2 driven at (``velocity``, 0) from :func:`start_apex_x`, so that
    its apex slides over the middle of BC in ``duration`` [s]; step DT x ``dt``
    (:func:`fdem.capped_dt`: no bound, every DOF is prescribed), P_n = P_s = PN x ``penalty``.
    One element per block: ``mesh`` must be 1. Bodies: 'block1', 'block2'; info: the time-step bounds, the
    apex's start x."""
    import fdem
    from yade import O
    if model in models.POLYHEDRA_MODELS:
        raise ValueError(f"model = {model!r}: the normal-direction case is not defined for rigid prisms "
                         "(it compares the FDEM contact laws on two elements)")
    check_model(model, MODELS)
    if mesh != 1.0:
        raise ValueError(f"mesh = {mesh!r}: the normal-direction case is one element per block, it has no element size")
    O.reset()
    pn = PN * penalty
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=pn, shear_penalty=pn,
                        friction=0.0)
    x_start = start_apex_x(velocity, duration)
    tri = [(0, 1, 2)]
    block1 = fdem.add_body(fdem.mesh.Mesh(block1_nodes(), tri), mat, fixed=True)
    block2 = fdem.add_body(fdem.mesh.Mesh(block2_nodes(x_start), tri), mat)
    fdem.allow_initial_overlap()  # the constant overlap of the test, from the start
    block2.set_velocity((velocity, 0.0))          # x driven, y held: every DOF prescribed
    step, capped = fdem.capped_dt(DT * dt, **models.step_options(model, DEPTH_LENGTH))
    steps = fdem.time_steps(**models.step_options(model, DEPTH_LENGTH))
    O.engines = fdem.engines(dt=step, **models.engine_options(model, DEPTH_LENGTH))
    return Scene(model, {"block1": block1, "block2": block2}, O.dt, capped=capped,
                 info={"time_steps": steps, "x_start": x_start, "penalty": pn})
