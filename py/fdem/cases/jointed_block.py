# SPDX-License-Identifier: GPL-2.0-or-later
"""The benchmark scene of the array core (issue 19; not a case of the paper): a jointed block of
NX x NY squares of CELL (100 x 130 of 0.5 mm: 50 x 65 mm, 26,000 triangles), each cut by one
diagonal ('diagonal' pattern), a cohesive joint on every interior edge; the bottom row of nodes
fixed, the top row pressed down at SPEED; no gravity, no damping.

Rock E 35 GPa, nu 0.3, rho 2500 kg/m^3; joints f_t 5 MPa, c 8 MPa, phi = atan 0.6, G_I 20,
G_II 100 J/m^2, P_f = 10 E; contact P_n = P_s = 10 E, friction 0.6; dt 1e-8 s. The issue times
300 steps after 20: the top moves 16 nm, no joint breaks, every triangle is in the step.
"""
import math

from . import Scene, check_model
from .. import models

SECTION = "issue 19 (benchmark)"
NX, NY, CELL = 100, 130, 0.5e-3
E, NU, RHO = 35e9, 0.3, 2500.0
F_T, COH, PHI, G_I, G_II = 5e6, 8e6, math.atan(0.6), 20.0, 100.0
P_F = PN = PS = 10 * E
MU = 0.6
SPEED = 0.05  # top nodes [m/s]
DT = 1e-8
MODELS = ("energy/paper", "munjiza")


def build(model="energy/paper", nx=NX, ny=NY):
    """The block of ``nx`` x ``ny`` cells of CELL for ``model`` (one of :data:`MODELS`). Body
    'block'; info: triangles, joints, interior_edges (of the mesh, which the joints must match)."""
    check_model(model, MODELS)
    import fdem
    from yade import O

    for name, n in (("nx", nx), ("ny", ny)):
        if int(n) != n or n < 1:
            raise ValueError(f"{name} = {n!r} must be a whole number >= 1")
    O.reset()
    mat = fdem.material(young=E, poisson=NU, density=RHO, normal_penalty=PN, shear_penalty=PS, friction=MU)
    law = fdem.joints(f_t=F_T, c=COH, phi=PHI, G_I=G_I, G_II=G_II, P_f=P_F)
    mesh = fdem.mesh.rectangle(nx * CELL, ny * CELL, CELL, pattern="diagonal")
    block = fdem.add_body(mesh, mat, fracture=law)
    eps = 1e-9 * CELL
    block.fix(block.nodes_where(lambda x, y: y < eps))
    block.set_velocity((0.0, -SPEED), block.nodes_where(lambda x, y: y > ny * CELL - eps))
    O.engines = fdem.engines(dt=DT, track_energy=False, **models.engine_options(model))
    edges = 3 * len(mesh.triangles)  # each interior edge counted twice, each boundary edge once
    boundary = 2 * (nx + ny)
    info = {"cells": [int(nx), int(ny)], "triangles": len(block.triangles), "joints": block.joint_count,
            "interior_edges": (edges - boundary) // 2}
    return Scene(model, {"block": block}, O.dt, False, info)
