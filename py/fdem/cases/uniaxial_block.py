# SPDX-License-Identifier: GPL-2.0-or-later
"""The small uniaxial block of issue 24: 20 x 26 squares of 0.5 mm (10 x 13 mm), each cut into
two triangles by alternating diagonals ((i + j) % 2), 1,040 triangles, a cohesive joint on each of
the 1,514 interior edges; the bottom nodes fixed, the top nodes pressed down at SPEED (x held),
plane strain, no gravity. Stress = reaction of the fixed nodes / width; strain = top travel / height.

Rock E 37.02 GPa, nu 0.375, rho 2500 kg/m^3, eta 9,354 Pa s; joints f_t 5 MPa, c 8 MPa,
phi = atan 0.6, G_I 20, G_II 100 J/m^2, P_f 3.5e11 Pa; contact P_n 3.5e11, P_s 3.5e10 Pa,
friction 0.6; dt 1e-8 s.

What it measures: the peak, the strain of the first broken joint and the post-peak stress; with
the joint law of kernels/JointLaw.hpp the post-peak stress depends on the contact friction (the
joints carry it under compression, doc/notes/fracture.md section 9).
"""
import math

import numpy as np

from . import Scene, check_model
from .. import models

SECTION = "issue 24"
NX, NY, CELL = 20, 26, 0.5e-3
WIDTH, HEIGHT = NX * CELL, NY * CELL
E, NU, RHO, ETA = 37.02e9, 0.375, 2500.0, 9354.0
F_T, COH, PHI, G_I, G_II, P_F = 5e6, 8e6, math.atan(0.6), 20.0, 100.0, 3.5e11
PN, PS, MU = 3.5e11, 3.5e10, 0.6
SPEED = 0.05                          # top nodes [m/s]
DT = 1e-8
MODELS = ("energy/paper", "munjiza")


def block_mesh(nx=NX, ny=NY, cell=CELL):
    """The block [0, nx cell] x [0, ny cell], cell (i, j) cut by the diagonal from its lower-left
    corner where (i + j) is even, from its lower-right corner where odd."""
    from .. import mesh as fmesh
    xs, ys = np.arange(nx + 1) * cell, np.arange(ny + 1) * cell
    gx, gy = np.meshgrid(xs, ys)
    nodes = np.column_stack([gx.ravel(), gy.ravel()])
    jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    n00 = (jj * (nx + 1) + ii).ravel()
    n10, n01 = n00 + 1, n00 + nx + 1
    n11 = n01 + 1
    even = ((ii + jj) % 2 == 0).ravel()
    tris = np.concatenate([np.column_stack([n00, n10, n11])[even], np.column_stack([n00, n11, n01])[even],
                           np.column_stack([n00, n10, n01])[~even], np.column_stack([n10, n11, n01])[~even]])
    return fmesh.Mesh(nodes, tris)


def build(model="energy/paper", dt=1.0, penalty=1.0, mesh=1.0, friction=MU, speed=SPEED, softening="codes",
          track_energy=True):
    """The block for ``model`` (one of :data:`MODELS`), contact penalties times ``penalty``, the
    issue's dt times ``dt``, cells of CELL times ``mesh`` (the block's size kept: NX / mesh and
    NY / mesh must be whole numbers, e.g. mesh = 2 for 10 x 13 cells), contact
    ``friction``, top pressed at ``speed``. Body
    'block'; info: triangles, joints, the ``bottom`` and ``top`` node ids, ``speed``, ``friction``."""
    check_model(model, MODELS)
    import fdem
    from yade import O
    O.reset()
    nx, ny = NX / mesh, NY / mesh
    if not (nx >= 1 and ny >= 1 and nx == round(nx) and ny == round(ny)):
        raise ValueError(f"mesh = {mesh!r}: NX / mesh = {nx} and NY / mesh = {ny} must be whole numbers >= 1")
    nx, ny = int(nx), int(ny)
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                        shear_penalty=PS * penalty, friction=friction)
    law = fdem.joints(f_t=F_T, c=COH, phi=PHI, G_I=G_I, G_II=G_II, P_f=P_F, softening=softening)
    block = fdem.add_body(block_mesh(nx, ny, WIDTH / nx), mat, fracture=law)
    eps = 1e-9 * HEIGHT
    bottom = block.nodes_where(lambda x, y: y < eps)
    top = block.nodes_where(lambda x, y: y > HEIGHT - eps)
    block.fix(bottom)
    block.set_velocity((0.0, -speed), top)
    O.engines = fdem.engines(dt=DT * dt, track_energy=track_energy, **models.engine_options(model))
    info = {"triangles": len(block.triangles), "joints": block.joint_count, "bottom": bottom, "top": top,
            "speed": speed, "friction": friction, "softening": softening}
    return Scene(model, {"block": block}, O.dt, False, info)


def strain(scene):
    """Nominal axial strain, top travel / HEIGHT."""
    from yade import O
    return O.time * scene.info["speed"] / HEIGHT


def axial_stress(scene):
    """Compression positive [Pa]: the reaction of the fixed bottom nodes over the width."""
    return -scene["block"].forces(scene.info["bottom"])[:, 1].sum() / WIDTH


def broken_joints(scene):
    """Number of broken joints and the iteration of the first (-1: none)."""
    at = [c["iteration"] for c in scene["block"].cracks()]
    return len(at), (min(at) if at else -1)


def run_curve(scene, strain_end, samples=200):
    """Load ``scene`` to ``strain_end``; arrays of strain and stress, sampled ``samples`` times,
    and the iteration of the first broken joint (-1: none)."""
    import fdem
    from yade import O
    steps = int(math.ceil(strain_end * HEIGHT / scene.info["speed"] / O.dt))
    eps, sig = [], []

    def record():
        eps.append(strain(scene))
        sig.append(axial_stress(scene))
    fdem.run(steps, every=max(1, steps // samples), callback=record)
    return np.array(eps), np.array(sig), broken_joints(scene)[1]
