# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.6 (Figs. 11-12, Table 2), uniaxial compression: a 50 x 100 mm rock specimen
(fracturable: a cohesive joint on every interior edge of a Delaunay mesh of average size L/h)
between two rigid loading plates moving inwards at 0.05 m/s each, plane strain, no gravity,
dt = 1.5e-8 s.

Table 2: E = 12.5 GPa, rho = 2400 kg/m^3, nu = 0.25, eta = 4300 kg/(m s), f_t = 2 MPa,
c = 18 MPa, phi = 30 deg, G_I = 8 J/m^2, G_II = 60 J/m^2, P_n = 18 GPa, P_s = 62.5 GPa,
P_f = 125 GPa, plate-sample friction 0.1, sample friction 0.7.

The plates are FDEM bodies (a structured rectangle each) of the rock's elastic constants and
penalties with friction 0.1, every node prescribed at the plate speed: rigid, fixed-velocity
plates. The contact takes the smaller friction of the two materials, so plate-sample pairs have
0.1 and sample-sample pairs (fragments after breakage) 0.7. The plates touch the specimen at the
start (zero overlap).

Analytical bound, not a target: the Mohr-Coulomb strength of the joints' envelope,
UCS = 2 c cos(phi) / (1 - sin(phi)) = 62.4 MPa; the notes (doc/notes/fracture.md, section 3)
expect the shear process zone to be under-resolved at these meshes, so the peak moves with h.
"""
import math

from .. import models
from . import Scene, check_model

SECTION = "3.6"
WIDTH, HEIGHT = 0.05, 0.10           # specimen L x H [m]
L_OVER_H = 50                        # the paper's Fig. 11b mesh
L_OVER_H_SERIES = (10, 20, 30, 50, 70)
PAPER_TRIANGLES_70 = 26152           # Fig. 11c, L/h = 70
PAPER_R_EFFI_70 = 1.8                # r_effi at L/h = 70 (Fig. 11c, read off)
E, NU, RHO, ETA = 12.5e9, 0.25, 2400.0, 4300.0
F_T, COH, PHI, G_I, G_II, P_F = 2e6, 18e6, math.radians(30.0), 8.0, 60.0, 125e9
PN, PS = 18e9, 62.5e9
MU_PLATE, MU_SAMPLE = 0.1, 0.7
PLATE_SPEED = 0.05                   # each plate [m/s]
DT = 1.5e-8
PLATE_THICKNESS = 0.005
PLATE_OVERHANG = 0.01                # each side beyond the specimen [m]

MODELS = ("energy/paper", "energy/variational", "munjiza")


# --- analytical -----------------------------------------------------------------------------------
def mohr_coulomb_ucs(c=COH, phi=PHI):
    """2 c cos(phi) / (1 - sin(phi)) [Pa]: 62.35 MPa for Table 2."""
    return 2 * c * math.cos(phi) / (1 - math.sin(phi))


def impact_stress(plate_speed=PLATE_SPEED):
    """rho c v [Pa]: the compression wave a plate closing at v sends into the specimen at rest, c
    the plane-strain P-wave speed sqrt((lambda + 2 mu)/rho) (2500 m/s for Table 2: 3.0 MPa at
    0.5 m/s, 0.3 MPa at the paper's 0.05 m/s). The stress climbs from it in steps of the wave's
    transits before the rock's own response takes over."""
    lam, mu = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
    return RHO * math.sqrt((lam + 2 * mu) / RHO) * plate_speed


def element_size(L_over_h):
    """The average element size h = L / (L/h) [m]."""
    return WIDTH / L_over_h


def strain(time, plate_speed=PLATE_SPEED):
    """Nominal axial strain 2 v t / H of the closing plates."""
    return 2 * plate_speed * time / HEIGHT


# --- meshes ---------------------------------------------------------------------------------------
def specimen_mesh(L_over_h=L_OVER_H):
    """Delaunay mesh (CGAL) of the specimen [0, L] x [0, H] at h = L / (L/h)."""
    from .. import mesh as fmesh
    return fmesh.rectangle(WIDTH, HEIGHT, element_size(L_over_h), pattern="delaunay")


def plate_mesh(top):
    """A loading plate: WIDTH + 2 PLATE_OVERHANG wide, PLATE_THICKNESS thick, on the specimen's top
    (``top``) or under its bottom, structured ('cross')."""
    from .. import mesh as fmesh
    y0 = HEIGHT if top else -PLATE_THICKNESS
    return fmesh.rectangle(WIDTH + 2 * PLATE_OVERHANG, PLATE_THICKNESS, PLATE_THICKNESS / 2, pattern="cross",
                           origin=(-PLATE_OVERHANG, y0))


def rock(friction=MU_SAMPLE, penalty=1.0):
    """Table 2's rock as an :func:`fdem.material`, contact penalties times ``penalty`` (plates:
    ``friction=MU_PLATE``)."""
    import fdem
    return fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                         shear_penalty=PS * penalty, friction=friction)


def joint_law(softening="codes", penalty=1.0):
    """Table 2's joint law (:func:`fdem.joints`), P_f times ``penalty``."""
    import fdem
    return fdem.joints(f_t=F_T, c=COH, phi=PHI, G_I=G_I, G_II=G_II, P_f=P_F * penalty, softening=softening)


# --- build ----------------------------------------------------------------------------------------
def build(model, dt=1.0, penalty=1.0, mesh=1.0, L_over_h=L_OVER_H, plate_speed=PLATE_SPEED, softening="codes",
          track_energy=True):
    """The UC test for ``model`` (one of :data:`MODELS`): specimen at h = L / ``L_over_h`` times
    ``mesh``, contact penalties times ``penalty`` (P_f is the joint law's, unscaled), the paper's
    dt times ``dt`` (capped by :func:`fdem.capped_dt` when above the combined bound of elements,
    joints and contact), plates closing at ``plate_speed`` each. Bodies 'sample', 'top', 'bottom'; info: h, triangles, joints,
    time-step bounds (``time_steps``)."""
    check_model(model, MODELS)
    import fdem
    from yade import O
    O.reset()
    h = element_size(L_over_h) * mesh
    plate_mat = rock(MU_PLATE, penalty)
    specimen = specimen_mesh(L_over_h / mesh)
    sample = fdem.add_body(specimen, rock(MU_SAMPLE, penalty), fracture=joint_law(softening))
    top = fdem.add_body(plate_mesh(True), plate_mat)
    bottom = fdem.add_body(plate_mesh(False), plate_mat)
    top.set_velocity((0.0, -plate_speed))
    bottom.set_velocity((0.0, plate_speed))
    step, capped = fdem.capped_dt(DT * dt)
    O.engines = fdem.engines(dt=step, track_energy=track_energy, **models.engine_options(model))
    bounds = fdem.time_steps()
    info = {"h": h, "L_over_h": WIDTH / h, "triangles": len(sample.triangles), "joints": sample.joint_count,
            "plate_speed": plate_speed, "softening": softening, "time_steps": bounds}
    return Scene(model, {"sample": sample, "top": top, "bottom": bottom}, step, capped, info)


def axial_stress(scene):
    """Mean axial stress on the specimen [Pa], compression positive: the plates' contact forces on
    it (the mean of top and bottom) over the width L (per unit thickness)."""
    f_top = scene["top"].contact_force(scene["sample"])[1]      # pushes the plate up: > 0
    f_bottom = scene["bottom"].contact_force(scene["sample"])[1]  # < 0
    return 0.5 * (f_top - f_bottom) / WIDTH
