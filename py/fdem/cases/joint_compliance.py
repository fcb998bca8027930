# SPDX-License-Identifier: GPL-2.0-or-later
"""Artificial compliance of the cohesive joints (issue 9; doc/notes/fracture.md section 3): a
square of the paper's Table 2 rock (fdem.cases.uniaxial's constants and joint law), side L = 50 mm
(the uniaxial specimen's width), meshed as the uniaxial case meshes its specimen (CGAL's Delaunay
mesh at h = L / (L/h)) or structured ('diagonal' right triangles), fully jointed or plain, under
uniaxial stress in plane strain: the bottom on rollers (y held, x free; its left corner held in
x too), the top pulled down at SPEED in y (x free), the sides free.

Measured: the apparent modulus E_app, the slope of the mean axial stress on the bottom against the
nominal strain u / L over the second half of the loading (as tests/test_fracture.py does for its
structured bar). Analytical: the plain square's is the plane-strain uniaxial-stress modulus
E / (1 - nu^2) (constant-strain triangles are exact under uniform stress); the notes' estimate for
the jointed one is E_app / E_plain ~ 1 / (1 + 2.1 E / P_f), 0.826 at Table 2's P_f = 10 E
(structured right-triangle meshes). Each joint adds the jump sigma h_e / P_f over its edge length
h_e, and the joints per unit length scale as 1 / h_e, so the ratio does not depend on h.

The stresses stay ~1e-6 of f_t and c: every joint is on the linear part of its law (stiffness
P_f / h_e, normal and shear). The rock's shear penalty is 0 (there is no contact): the joints have
no frictional slider (doc/notes/fracture.md section 9), which in compression adds P_s / h_e to the
shear stiffness while it sticks (with P_s = P_f, the material's default: E_app / E_plain = 0.861
instead of 0.845, Delaunay, L/h = 10). Undamped, the load starts abruptly; the force oscillates with a
relative amplitude of ~1 / (the wave transits of the loading), which the fit over TRANSITS / 2
transits averages out.
"""
import math

import numpy as np

from . import Scene
from . import uniaxial as uc

SIDE = uc.WIDTH
L_OVER_H = (10, 20)
PATTERNS = ("delaunay", "diagonal")
SPEED = 1e-4          # top edge [m/s]
TRANSITS = 75         # loading time in wave transits L / c
SAMPLES = 400


def plane_strain_modulus():
    """E / (1 - nu^2) [Pa]: uniaxial stress in plane strain."""
    return uc.E / (1 - uc.NU ** 2)


def estimate_ratio(P_f=uc.P_F, E=uc.E):
    """The notes' fit E_app / E ~ 1 / (1 + 2.1 E / P_f) (0.826 at P_f = 10 E)."""
    return 1 / (1 + 2.1 * E / P_f)


def square_mesh(L_over_h=L_OVER_H[0], pattern="delaunay"):
    """The square [0, L]^2 at h = L / ``L_over_h`` (``pattern``: one of :data:`PATTERNS`)."""
    from .. import mesh as fmesh
    if pattern not in PATTERNS:
        raise ValueError(f"pattern = {pattern!r} is not one of {PATTERNS}")
    return fmesh.rectangle(SIDE, SIDE, SIDE / L_over_h, pattern=pattern)


def build(L_over_h=L_OVER_H[0], pattern="delaunay", fracture=True, transits=TRANSITS):
    """The square, fully jointed (``fracture``: Table 2's joint law) or plain, undamped, no contact,
    supported and loaded as the module says, dt = fdem.stable_dt().
    Body 'square'; info: triangles, joints, the ``bottom`` and ``top``
    node ids, ``steps`` (``transits`` wave transits)."""
    import fdem
    from yade import O
    O.reset()
    mat = fdem.material(young=uc.E, poisson=uc.NU, density=uc.RHO, shear_penalty=0.0)
    square = fdem.add_body(square_mesh(L_over_h, pattern), mat, fracture=uc.joint_law() if fracture else None)
    eps = 1e-9 * SIDE
    bottom = square.nodes_where(lambda x, y: y < eps)
    top = square.nodes_where(lambda x, y: y > SIDE - eps)
    square.set_velocity((0.0, 0.0), bottom, axes="y")
    square.fix(square.nodes_where(lambda x, y: (y < eps) & (x < eps))[:1])
    square.set_velocity((0.0, -SPEED), top, axes="y")
    O.engines = fdem.engines(contact=None, dt="auto")
    transit = SIDE / math.sqrt(uc.E / uc.RHO)
    info = {"L_over_h": L_over_h, "pattern": pattern, "fracture": fracture,
            "triangles": len(square.triangles), "joints": square.joint_count, "bottom": bottom, "top": top,
            "steps": int(math.ceil(transits * transit / O.dt))}
    return Scene(None, {"square": square}, O.dt, False, info)


def apparent_modulus(scene):
    """Load ``scene`` (a :func:`build`) for its steps; the slope of the mean axial stress on the
    bottom (compression positive) against the nominal strain, over the second half [Pa]."""
    import fdem
    from yade import O
    square, bottom = scene["square"], scene.info["bottom"]
    strain, stress = [], []

    def record():
        strain.append(O.iter * O.dt * SPEED / SIDE)
        stress.append(-sum(square.forces(bottom)[:, 1]) / SIDE)  # the square pushes its rollers down
    fdem.run(scene.info["steps"], every=max(1, scene.info["steps"] // SAMPLES), callback=record)
    half = len(strain) // 2
    return float(np.polyfit(strain[half:], stress[half:], 1)[0])
