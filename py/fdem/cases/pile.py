# SPDX-License-Identifier: GPL-2.0-or-later
"""A brick pile: a benchmark scene of many touching deformable blocks, and its stock-sphere
counterpart (``scripts/bench/contact_scene.py``). Not a case of the paper; a benchmark scene, so it
has no analytical solution: what it gives is a realistic load of contacts per step.

FDEM (:func:`build`, :func:`build_blocks`): N square blocks (side ``A`` = 10 mm, the 'cross'
pattern of K x K cells, default K = 2: 16 triangles and 13 nodes each) in R rows
(:func:`layout`: default min(20, round(sqrt N))) of N/R blocks, laid in running bond (every other
row shifted by ``ROW_OFFSET`` A, so that no block edge or mesh line of one row lines up with the
row below: 6 neighbours per block, as in a hexagonal packing) in a container of three fixed FDEM
bodies (a base and two side walls; the walls stop A/10 above the base so that they never pair with
it). The paper's rock (E = 30 GPa, nu = 0.25, rho = 2700 kg/m^3, eta = 1.8e4 Pa s,
P_n = P_s = 10 E), friction 0.3, gravity -9.81 y. Neighbours in a row and the walls overlap by
``LATERAL_OVERLAP``; the nodes start pre-strained to the gravity equilibrium of a laterally
confined column (plane-strain uniaxial compression plus a contact overlap p A / (8 P_n) at each
interface), so that every block touches its neighbours from the first step.

Spheres (:func:`build_spheres`, YADE's stock spheres, not a model of :mod:`fdem.models`): N spheres
(r = A/2, FrictMat with the same E, nu, rho, friction angle atan 0.3) in the same R x N/R running
bond (a hexagonal packing, rows sqrt(3) r apart) in the x-z plane (y and the rotations about x, z
blocked) between three stock walls (floor and sides), YADE's standard engine list
(InsertionSortCollider with its default verletDist, Ig2_Sphere_Sphere_ScGeom,
Ig2_Wall_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
NewtonIntegrator with its usual damping ``SPHERE_DAMPING``), gravity -9.81 z,
``O.dt = 0.5 PWaveTimeStep()``.
"""
import math
import time

import numpy as np

from .. import models
from . import Scene, check_model

A = 0.01                 # block side [m]; sphere radius A/2
ROW_OFFSET = 0.37        # shift of every other row [A]
LATERAL_OVERLAP = 1e-11  # overlap of neighbours in a row and of the walls [m]
E, NU, RHO, ETA, MU, G = 30e9, 0.25, 2700.0, 1.8e4, 0.3, 9.81
PN = PS = 10 * E         # contact penalties [Pa]
CELLS = 2                # cells per block side
SPHERE_DAMPING = 0.2     # NewtonIntegrator damping of the sphere pile (YADE's usual)

MODELS = models.FDEM_MODELS


def layout(blocks, rows=None):
    """(rows, columns) of a pile of ``blocks``: ``rows`` (default min(20, round(sqrt N)), at least
    2) by round(N / rows) columns."""
    if int(blocks) < 1:
        raise ValueError(f"blocks = {blocks} must be >= 1")
    if rows is not None and int(rows) < 1:
        raise ValueError(f"rows = {rows} must be >= 1")
    r = rows if rows else min(20, max(2, int(round(math.sqrt(blocks)))))
    r = max(1, min(r, blocks))
    return r, max(1, int(round(blocks / r)))


def block_mesh(size):
    """One block: the A x A square in the 'cross' pattern of element size ``size`` [m]."""
    import fdem

    return fdem.mesh.rectangle(A, A, size, pattern="cross")


def build_blocks(material, blocks, rows=None, size=A / CELLS, overlap=LATERAL_OVERLAP, contact_elements="all"):
    """Add the pile of ``blocks`` FDEM blocks (:func:`block_mesh` of element ``size`` [m]) in
    ``rows`` rows (None: :func:`layout`'s default), neighbours in a row and the walls overlapping by
    ``overlap`` [m], and its fixed container to the current scene, of ``material``
    (:func:`fdem.material`), the nodes pre-strained; ``contact_elements`` as
    :func:`fdem.add_body`'s, for every body of the container; the blocks the pieces of one group
    (:func:`fdem.add_group`). Returns (bodies by name: 'base', 'left_wall', 'right_wall', 'pile' (the
    group); info: the pile's facts and ``build`` times [s] of its parts)."""
    import fdem

    nrow, ncol = layout(blocks, rows)
    if not (math.isfinite(overlap) and 0 <= overlap < A / 2):
        raise ValueError(f"overlap = {overlap!r} m must be in [0, A/2)")
    dh = overlap
    build = {}
    t = time.perf_counter()
    pn = material.normalPenalty
    c_uni = (1 + NU) * (1 - 2 * NU) / (1 - NU) / E  # vertical compliance of a laterally confined column (plane strain)

    def sigma(y):  # vertical stress at reference height y (weight of what lies above)
        return RHO * G * max(nrow * A - y, 0.0)

    # settlement at the bottom of each row: contact overlaps below it and compression of the rows below
    bottom = [0.0] * nrow
    u = 0.0
    for j in range(nrow):
        u += sigma(j * A) * A / (8 * pn)
        bottom[j] = u
        u += c_uni * sigma((j + 0.5) * A) * A

    def xs(j):
        return [i * (A - dh) + (ROW_OFFSET * A if j % 2 else 0.0) for i in range(ncol)]

    right = max(xs(j)[-1] for j in range(min(2, nrow))) + A
    base = fdem.add_body(fdem.mesh.rectangle(right + 2 * A, A / 2, A / 2, origin=(-A, -A / 2), pattern="diagonal"),
                         material, fixed=True, contact_elements=contact_elements)
    wall_h = nrow * A - A / 10
    walls = [fdem.add_body(fdem.mesh.rectangle(A / 2, wall_h, A / 2, origin=(x, A / 10), pattern="diagonal"),
                           material, fixed=True, contact_elements=contact_elements) for x in (-A / 2 + dh, right - dh)]
    build["container_s"] = time.perf_counter() - t
    t = time.perf_counter()
    template = block_mesh(size)
    placed = [template.translated(x, j * A) for j in range(nrow) for x in xs(j)]
    rows_of = np.repeat(np.arange(len(placed)) // ncol, len(template.nodes))  # per node of the pile, its row
    pile = fdem.add_group(placed, material)
    build["add_body_s"] = time.perf_counter() - t
    t = time.perf_counter()
    ref = np.vstack([m.nodes for m in placed])
    row_bottom = np.asarray(bottom)[rows_of]
    strain = c_uni * np.array([sigma((j + 0.5) * A) for j in range(nrow)])[rows_of]
    x = np.stack([ref[:, 0], ref[:, 1] - row_bottom - strain * (ref[:, 1] - rows_of * A)], axis=1)
    pile.shape.setArray("pos", np.ascontiguousarray(x))
    build["prestrain_s"] = time.perf_counter() - t
    fdem.allow_initial_overlap()  # the lateral overlap and the preload's contact overlap, on purpose
    container = [base, *walls]
    info = {"rows": nrow, "columns": ncol, "blocks": len(placed),
            "triangles_per_block": int(len(template.triangles)), "nodes_per_block": int(len(template.nodes)),
            "block_triangles": int(len(template.triangles)) * len(placed),
            "container_triangles": int(sum(len(b.triangles) for b in container)),
            "normal_penalty": pn, "settlement_bottom_row_m": bottom[0], "settlement_top_row_m": bottom[-1]}
    info["triangles"] = info["block_triangles"] + info["container_triangles"]
    info["contact_elements"] = contact_elements
    info["bounded_triangles"] = info["triangles"]
    info["build"] = build
    bodies = {"base": base, "left_wall": walls[0], "right_wall": walls[1]}
    bodies["pile"] = pile
    return bodies, info


def build(model, dt=1.0, penalty=1.0, mesh=1.0, blocks=100, rows=None, cells=CELLS, overlap=LATERAL_OVERLAP,
          track_energy=True, contact_elements="all"):
    """Reset the scene and build the FDEM pile of ``blocks`` blocks (:func:`build_blocks`, with
    ``contact_elements``) for ``model`` (one of ``MODELS``), penalties ``penalty`` x 10 E, element
    size ``mesh`` x A / ``cells``, the energy ledger on (``track_energy``); ``O.dt`` = ``dt`` x :func:`fdem.stable_dt` (capped by
    :func:`fdem.capped_dt`). ``info`` holds :func:`build_blocks`'s facts, its ``build`` times
    with ``engines_s`` (the engine list and the time step) added."""
    import fdem
    from yade import O

    check_model(model, MODELS)
    for name, value in (("dt", dt), ("penalty", penalty), ("mesh", mesh)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} must be a positive factor")
    if int(cells) < 1:
        raise ValueError(f"cells = {cells} must be >= 1")
    O.reset()
    material = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, friction=MU,
                             normal_penalty=penalty * PN, shear_penalty=penalty * PS)
    bodies, info = build_blocks(material, blocks, rows, mesh * A / cells, overlap, contact_elements)
    t = time.perf_counter()
    O.engines = fdem.engines(gravity=(0, -G), track_energy=track_energy, **models.engine_options(model))
    O.dt, capped = fdem.capped_dt(dt * fdem.stable_dt())
    info["build"]["engines_s"] = time.perf_counter() - t
    return Scene(model, bodies, O.dt, capped, info)


def build_spheres(blocks=100, rows=None):
    """Reset the scene and build the stock-sphere pile of ``blocks`` spheres in ``rows`` rows (see
    the module notes), with its engines (the collider labelled 'collider') and ``O.dt``. Returns
    info: spheres, rows, columns and the ``build`` time [s] of the bodies."""
    from yade import O, utils
    from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter, FrictMat, Ig2_Sphere_Sphere_ScGeom,
                              Ig2_Wall_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                              Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator)

    O.reset()
    nrow, ncol = layout(blocks, rows)
    r = A / 2
    t = time.perf_counter()
    mat = FrictMat(young=E, poisson=NU, density=RHO, frictionAngle=math.atan(MU))
    O.materials.append(mat)
    spheres = []
    for j in range(nrow):
        z = r + j * math.sqrt(3) * r
        for i in range(ncol):
            s = utils.sphere((2 * r * i + (2 * r if j % 2 else r), 0, z), r, material=mat)
            s.state.blockedDOFs = "yXZ"
            spheres.append(s)
    ids = O.bodies.append(spheres)
    right = 2 * r * ncol + (r if nrow > 1 else 0)
    O.bodies.append([utils.wall(0.0, axis=2, material=mat), utils.wall(0.0, axis=0, material=mat),
                     utils.wall(right, axis=0, material=mat)])
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], label="collider"),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(damping=SPHERE_DAMPING, gravity=(0, 0, -G)),
    ]
    O.dt = 0.5 * utils.PWaveTimeStep()
    return {"spheres": len(ids), "rows": nrow, "columns": ncol, "build": {"bodies_s": time.perf_counter() - t}}
