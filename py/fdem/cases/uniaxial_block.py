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
joints carry it under compression, doc/notes/fracture.md section 9). :func:`residual_estimate`
sets the stress beside the Mohr-Coulomb limit of the band that slides (section 9.1).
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


def run_curve(scene, strain_end, samples=200, on_sample=None):
    """Load ``scene`` to ``strain_end``; arrays of strain and stress, sampled ``samples`` times,
    and the iteration of the first broken joint (-1: none). ``on_sample(scene)``, if given, is
    called at every sample (after the stress is read)."""
    import fdem
    from yade import O
    steps = int(math.ceil(strain_end * HEIGHT / scene.info["speed"] / O.dt))
    eps, sig = [], []

    def record():
        eps.append(strain(scene))
        sig.append(axial_stress(scene))
        if on_sample is not None:
            on_sample(scene)
    fdem.run(steps, every=max(1, steps // samples), callback=record)
    return np.array(eps), np.array(sig), broken_joints(scene)[1]


BAND_SHARE = 0.5     # a diagonal joint belongs to the sliding band when its D_max is >= this share of the largest
SIMPSON = np.array([1.0, 4.0, 1.0]) / 6.0


def band_axial_stress(theta, friction, cohesion=0.0, confinement=0.0):
    """Mohr-Coulomb limit of a straight band inclined at ``theta`` [rad] to the lateral axis (its
    normal at theta to the load): the axial stress sigma_1 [Pa, compression positive] at which it
    slides, tau = cohesion + friction sigma_n, under the lateral stress ``confinement`` sigma_3
    (sigma_n = sigma_1 cos^2 + sigma_3 sin^2, tau = (sigma_1 - sigma_3) sin cos of theta):

        sigma_1 = [cohesion (1 + t^2) + sigma_3 t (1 + friction t)] / (t - friction),  t = tan(theta).

    +inf where t <= friction (the band locks). ValueError naming a bad argument."""
    for name, v in (("theta", theta), ("friction", friction), ("cohesion", cohesion), ("confinement", confinement)):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
            raise ValueError(f"band_axial_stress: {name} = {v!r} is not a finite number")
    if not 0.0 < theta < math.pi / 2:
        raise ValueError(f"band_axial_stress: theta = {theta!r} rad must lie in (0, pi/2)")
    if friction < 0.0 or cohesion < 0.0:
        raise ValueError(f"band_axial_stress: friction = {friction!r} and cohesion = {cohesion!r} must be >= 0")
    t = math.tan(theta)
    if t <= friction:
        return math.inf
    return (cohesion * (1.0 + t * t) + confinement * t * (1.0 + friction * t)) / (t - friction)


def band(scene, share=BAND_SHARE):
    """The band that slides now: the joints on the mesh's diagonals (the only straight lines of
    joints across the block besides its rows and columns) whose D_max reaches ``share`` of the
    largest among them. A dict: ``joints`` (indices), ``theta`` (their mean angle to the lateral
    axis, reference configuration, rad), ``z`` (Evans-Marathe z(D_max) over their Simpson points,
    length-weighted), and, from the mean stress of each joint's two elements resolved on it
    (compression positive, length-weighted), ``normal`` sigma_n, ``shear`` |tau|, ``lateral``
    sigma_xx [Pa]. ValueError for a ``share`` outside (0, 1]; RuntimeError before the first step
    (no element stress yet)."""
    import _fdem_kernels
    if not (isinstance(share, (int, float)) and 0.0 < share <= 1.0):
        raise ValueError(f"band: share = {share!r} must be a number in (0, 1]")
    b = scene["block"]
    x0, nodes = b.reference_nodes, b.joint_nodes()
    d = x0[nodes[:, 1]] - x0[nodes[:, 0]]
    length = np.hypot(d[:, 0], d[:, 1])
    diagonal = np.abs(np.abs(d[:, 0]) - np.abs(d[:, 1])) < 1e-9 * length
    damage, stress = b.joint_damage(), b.stresses()
    if len(stress) != len(b.triangles):
        raise RuntimeError("band: the block has not been stepped yet (no element stress): run a step first")
    top = damage.max(axis=1)
    j = np.flatnonzero(diagonal & (top >= share * top[diagonal].max()))
    w = length[j] / length[j].sum()
    z = np.vectorize(_fdem_kernels.evans_marathe_z)(damage[j]) @ SIMPSON
    t, s = d[j] / length[j, None], -stress[b.joint_elements()[j]].mean(axis=1)
    n = np.column_stack([-t[:, 1], t[:, 0]])
    sn = np.einsum("ki,kij,kj->k", n, s, n)
    tau = np.einsum("ki,kij,kj->k", t, s, n)
    return {"joints": j, "theta": float(w @ np.arctan(np.abs(d[j, 1] / d[j, 0]))), "z": float(w @ z),
            "normal": float(w @ sn), "shear": float(w @ np.abs(tau)), "lateral": float(w @ s[:, 0, 0])}


def residual_estimate(scene, share=BAND_SHARE):
    """Mohr-Coulomb estimate of the block's axial stress [Pa] from its band now (:func:`band`), as
    doc/notes/fracture.md section 9.1 derives it: the band at its angle, the cohesion left on it
    c z and the joints' friction mu(z) = mu + (tan(phi) - mu) z (section 9; mu the contact's,
    ``scene.info['friction']``), unconfined (the band runs from free side to free side). It is the
    band's strength: the stress while the band slides, above it before the peak. A dict:
    ``estimate``, ``residual`` (the same with z = 0: c z = 0, mu(z) = mu), ``friction`` mu(z),
    ``mobilised`` (|tau| - c z) / sigma_n of the resolved element stress (mu(z) where the band
    slides; None where the band carries no compression) and :func:`band`'s entries."""
    bd = band(scene, share)
    mu = scene.info["friction"]
    mu_z = mu + (math.tan(PHI) - mu) * bd["z"]
    return dict(bd, friction=mu_z, estimate=band_axial_stress(bd["theta"], mu_z, COH * bd["z"]),
                residual=band_axial_stress(bd["theta"], mu),
                mobilised=(bd["shear"] - COH * bd["z"]) / bd["normal"] if bd["normal"] > 0 else None)
