# SPDX-License-Identifier: GPL-2.0-or-later
"""The energy-ledger scenes of issue 21 (not in the paper), where friction and fracture work:

* ``collision``: two fracturable 10 x 10 mm blocks of the paper's Table 2 rock and joints
  (fdem.cases.uniaxial's constants), Delaunay elements of 1.5 mm, meeting off-centre (block 2
  raised by half a side) at 20 m/s each in free space, no gravity; the contact friction and the
  joints are options (friction 0.5 or 0, with or without joints).
* ``joint``: one cohesive joint of Table 2 between two triangles of h = 1 mm sharing the edge
  x = 0 (triangle A, left, held; B, right, free from rest), B pulled by a body force JOINT_LOAD[mode]
  (the integrator's gravity, which A's held nodes do not feel): away from A (mode I) or along the
  joint while pressing it (mode II, 7 MPa of compression, contact friction 0.7), to failure. The
  load grows the separation smoothly, by less than the law's peak separation per step at the
  recommended dt (a launch at a speed would jump past o_p in the first step); undamped.
* ``drop``: a 10 mm block (E 10 GPa, nu 0.25, rho 2500 kg/m^3, undamped, 2 mm 'cross' elements)
  launched at (0.2, -0.5) m/s from 10 um above a fixed 30 x 5 mm slab of the same material,
  under gravity, contact friction 0.3 (or 0), P_n = P_s = 100 GPa.

What they measure: the ledger, (total + dissipated - boundary_work) minus its initial value,
relative to the initial kinetic energy (the joint: to the fracture work), at dt = 'auto' and its
halves (fdem.energy()).
"""
from .. import models
from . import Scene, check_model
from . import uniaxial

SECTION = "issue 21"
MODELS = ("energy/variational", "energy/paper", "munjiza")

# collision
SIDE, SIZE, SPEED = 0.01, 1.5e-3, 20.0
GAP = 0.5e-3                 # between the blocks at t = 0 [m]: they meet at GAP / (2 SPEED)
OFFSET = SIDE / 2            # block 2 raised by [m]
MU_COLLISION = 0.5
COLLISION_TIME = 4e-5        # simulated [s]: the impact, the fragments' separation

# joint
JOINT_H = 1e-3
JOINT_LOAD = {"I": (4e6, 0.0), "II": (-6e6, 3e7)}  # body force on B [m/s^2]
JOINT_FRICTION = {"I": 0.0, "II": 0.7}
# steps at dt = 'auto': breakage at ~40 (I) and ~30 (II), then B's flight; in mode II B slides on A
# at up to 400 m/s by step 300, where the contact's geometry changes by 2 % per step
JOINT_STEPS = {"I": 300, "II": 60}

# drop
DROP_E, DROP_NU, DROP_RHO, DROP_PENALTY = 10e9, 0.25, 2500.0, 100e9
DROP_SIZE, DROP_GAP = 2e-3, 1e-5
DROP_VELOCITY = (0.2, -0.5)
SLAB_WIDTH, SLAB_HEIGHT = 0.03, 0.005
DROP_MU, DROP_G = 0.3, 9.81
DROP_STEPS = 2000            # at dt = 'auto'


def collision_mesh(origin):
    """One block of the collision: a Delaunay square of SIDE at SIZE, lower-left corner ``origin``."""
    from .. import mesh as fmesh
    return fmesh.rectangle(SIDE, SIDE, SIZE, pattern="delaunay", origin=origin)


def build_collision(model="energy/variational", dt=1.0, friction=MU_COLLISION, joints=True, damping=uniaxial.ETA,
                    track_energy=True):
    """The off-centre collision for ``model`` (one of :data:`MODELS`) at dt = fdem's recommended
    step times ``dt``, contact ``friction``, Table 2's joints on every interior edge if ``joints``,
    viscosity ``damping`` [Pa s]. Bodies
    'block1' (moving at +SPEED), 'block2' (at -SPEED)."""
    check_model(model, MODELS)
    import fdem
    from yade import O
    O.reset()
    mat = fdem.material(young=uniaxial.E, poisson=uniaxial.NU, density=uniaxial.RHO, damping=damping,
                        normal_penalty=uniaxial.PN, shear_penalty=uniaxial.PS, friction=friction)
    law = uniaxial.joint_law() if joints else None
    block1 = fdem.add_body(collision_mesh((0.0, 0.0)), mat, velocity=(SPEED, 0.0), fracture=law)
    block2 = fdem.add_body(collision_mesh((SIDE + GAP, OFFSET)), mat, velocity=(-SPEED, 0.0), fracture=law)
    O.engines = fdem.engines(dt="auto", track_energy=track_energy, **models.engine_options(model))
    O.dt *= dt
    info = {"triangles": len(block1.triangles) + len(block2.triangles),
            "joints": block1.joint_count + block2.joint_count, "friction": friction,
            "steps": int(round(COLLISION_TIME / O.dt))}
    return Scene(model, {"block1": block1, "block2": block2}, O.dt, False, info)


def build_drop(model="energy/variational", dt=1.0, friction=DROP_MU, velocity=DROP_VELOCITY, track_energy=True):
    """The dropped block for ``model`` at dt = fdem's recommended step times ``dt``, contact
    ``friction``, launched at ``velocity``. Bodies 'block', 'slab'
    (fixed); info ``steps``: DROP_STEPS / dt, the same time at every dt."""
    check_model(model, MODELS)
    import fdem
    from yade import O
    from .. import mesh as fmesh
    O.reset()
    mat = fdem.material(young=DROP_E, poisson=DROP_NU, density=DROP_RHO, damping=0.0, normal_penalty=DROP_PENALTY,
                        shear_penalty=DROP_PENALTY, friction=friction)
    slab = fdem.add_body(fmesh.rectangle(SLAB_WIDTH, SLAB_HEIGHT, DROP_SIZE, pattern="cross",
                                         origin=(-SLAB_WIDTH / 2, -SLAB_HEIGHT)), mat, fixed=True)
    block = fdem.add_body(fmesh.rectangle(SIDE, SIDE, DROP_SIZE, pattern="cross", origin=(-SIDE / 2, DROP_GAP)), mat,
                          velocity=velocity)
    O.engines = fdem.engines(dt="auto", gravity=(0.0, -DROP_G), track_energy=track_energy,
                             **models.engine_options(model))
    O.dt *= dt
    info = {"triangles": len(block.triangles) + len(slab.triangles), "friction": friction,
            "steps": int(round(DROP_STEPS / dt))}
    return Scene(model, {"block": block, "slab": slab}, O.dt, False, info)


def build_joint(mode="I", model="energy/variational", dt=1.0, track_energy=True):
    """The single joint loaded to failure in ``mode`` ('I' or 'II') for ``model`` at dt = fdem's
    recommended step times ``dt``. Body 'pair' (its first three nodes, A's, held;
    the other three, B's, loaded); info ``joint``: the joint's index in
    the body, ``steps``: JOINT_STEPS[mode] / dt, the same time at every dt."""
    check_model(model, MODELS)
    if mode not in JOINT_LOAD:
        raise ValueError(f"mode = {mode!r}: use 'I' or 'II'")
    import numpy as np
    import fdem
    from yade import O
    from ..mesh import Mesh
    O.reset()
    h = JOINT_H
    mat = fdem.material(young=uniaxial.E, poisson=uniaxial.NU, density=uniaxial.RHO, normal_penalty=uniaxial.PN,
                        shear_penalty=uniaxial.PS, friction=JOINT_FRICTION[mode])
    mesh = Mesh(np.array([[0.0, 0.0], [0.0, h], [-h, h / 2], [h, h / 2]]), np.array([[2, 0, 1], [3, 1, 0]]))
    pair = fdem.add_body(mesh, mat, fracture=uniaxial.joint_law())
    pair.fix(pair.node_ids[:3])
    O.engines = fdem.engines(dt="auto", gravity=JOINT_LOAD[mode], track_energy=track_energy,
                             **models.engine_options(model))
    O.dt *= dt
    return Scene(model, {"pair": pair}, O.dt, False,
                 {"joint": 0, "mode": mode,
                  "steps": int(round(JOINT_STEPS[mode] / dt))})
