# SPDX-License-Identifier: GPL-2.0-or-later
"""Brazilian disc (not in the paper): a disc of the paper's Table 2 rock (fdem.cases.uniaxial's
constants and joint law), diameter D = 50 mm, fracturable, between two rigid flat plates closing
at the plate speed each (plate friction 0.1), plane strain, no gravity, the paper's dt.

Analytical: the elastic solution of a disc under two diametral point loads P (per unit
thickness) has a uniform horizontal tension 2 P / (pi D) across the loaded diameter, so the
splitting (indirect tensile) strength is sigma_t = 2 P_peak / (pi D t) with t = 1; for a brittle
material it is of the order of the tensile strength f_t (2 MPa): the disc splits along the loaded
diameter (a central vertical crack). Flat plates spread the load over a contact width, and the
FDEM joints' mixed-mode law and the mesh bias the crack, so sigma_t / f_t is of order 1, not 1.
"""
import math

from .. import models
from . import Scene, check_model
from . import uniaxial as uc

DIAMETER = 0.05
D_OVER_H = 30
D_OVER_H_SERIES = (20, 40)
PLATE_SPEED = 0.05
PLATE_THICKNESS = 0.005
PLATE_WIDTH = 0.03
MODELS = uc.MODELS


def splitting_strength(force):
    """2 P / (pi D) [Pa] for a load ``force`` [N/m]."""
    return 2 * force / (math.pi * DIAMETER)


def disc_mesh(D_over_h=D_OVER_H):
    """Delaunay mesh of the disc centred at the origin, boundary polygon at h = D / (D/h)."""
    from .. import mesh as fmesh
    h = DIAMETER / D_over_h
    n = 4 * max(3, int(math.ceil(math.pi * DIAMETER / h / 4)))  # a multiple of 4: vertices at the poles
    pts = [(0.5 * DIAMETER * math.cos(2 * math.pi * k / n), 0.5 * DIAMETER * math.sin(2 * math.pi * k / n))
           for k in range(n)]
    return fmesh.polygon(pts, h)


def build(model, dt=1.0, penalty=1.0, mesh=1.0, D_over_h=D_OVER_H, plate_speed=PLATE_SPEED, softening="codes",
          track_energy=True, core="bodies"):
    """The Brazilian test for ``model`` (one of :data:`MODELS`) at h = D / ``D_over_h`` times
    ``mesh``, every body held by ``core`` (:data:`fdem.scene.CORES`). Bodies 'disc', 'top',
    'bottom'; info: h, triangles, joints, time-step bounds."""
    check_model(model, MODELS)
    import numpy as np
    import fdem
    from yade import O
    from .. import mesh as fmesh
    O.reset()
    m = disc_mesh(D_over_h / mesh)
    plate_mat = uc.rock(uc.MU_PLATE, penalty)
    disc = fdem.add_body(m, uc.rock(uc.MU_SAMPLE, penalty), fracture=uc.joint_law(softening), core=core)
    y_top, y_bottom = float(np.max(m.nodes[:, 1])), float(np.min(m.nodes[:, 1]))
    top = fdem.add_body(fmesh.rectangle(PLATE_WIDTH, PLATE_THICKNESS, PLATE_THICKNESS / 2, pattern="cross",
                                        origin=(-PLATE_WIDTH / 2, y_top)), plate_mat, core=core)
    bottom = fdem.add_body(fmesh.rectangle(PLATE_WIDTH, PLATE_THICKNESS, PLATE_THICKNESS / 2, pattern="cross",
                                           origin=(-PLATE_WIDTH / 2, y_bottom - PLATE_THICKNESS)), plate_mat, core=core)
    top.set_velocity((0.0, -plate_speed))
    bottom.set_velocity((0.0, plate_speed))
    step, capped = fdem.capped_dt(uc.DT * dt)
    O.engines = fdem.engines(dt=step, track_energy=track_energy, **models.engine_options(model))
    info = {"h": DIAMETER / D_over_h * mesh, "D_over_h": D_over_h / mesh, "core": core,
            "triangles": len(disc.triangles), "joints": disc.joint_count, "plate_speed": plate_speed, "time_steps": fdem.time_steps(),
            "diameter_loaded": y_top - y_bottom}
    return Scene(model, {"disc": disc, "top": top, "bottom": bottom}, step, capped, info)


def load(scene):
    """The plates' mean contact force on the disc [N/m], compression positive."""
    f_top = scene["top"].contact_force(scene["disc"])[1]
    f_bottom = scene["bottom"].contact_force(scene["disc"])[1]
    return 0.5 * (f_top - f_bottom)
