# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 4.2, the Vaiont landslide (1963): a slide mass meshed into Delaunay triangles of
~4.2 m (paper: 8750), each its own discrete body (no cohesion), sliding on a fixed base under
gravity (E = 10 GPa, nu = 0.3, rho = 2300 kg/m^3, P_n = P_s = 100 GPa, g = 9.8 m/s^2,
dt = 2e-4 s, friction 0.15 rock-rock and 0.20 rock-base, ~30 s, monitoring points MP-1..3).

The section is ``data/vaiont_profile.json`` (every number's source there: C. W. Boon's ground and
opposite flank as read, an inferred sliding surface fitted to the paper's slide-mass area). The
base is a fixed band ``BASE_THICKNESS`` elements thick under the sliding surface, the valley face
below the toe and the opposite flank: it never moves, so nothing below it matters.

With ``bounds=True`` (:data:`MESH_BOUNDS`, issue 20) the slide and the base are meshed with every
angle >= 25 deg and every edge >= 0.68 h (:func:`fdem.mesh.polygon`): the slide's 18.5 deg upper
tip and 38 deg toe are cut off (40 m^2 of 6.76e4, the boundary moved by up to 12.9 m at the upper
tip), 9122 triangles. Measured, 2e-4 s is not stable there (the ledger drifts by 10 % of the
energy scale in 0.12 s) and 1.75e-4 s is (``dt=0.875``: drift 4e-4): doc/notes/mesh_bounds.md.
:func:`fdem.capped_dt` caps 2e-4 s to 1.44e-4 s (0.9 of the contact bound, 1.60e-4 s: every rock is
a moving body, so a node may be pressed on two edges; Eq. 6 1.37e-4 s; without the bounds 3.57e-5 s
and 3.2e-5 s): doc/notes/stability.md.

Friction: the FDEM contact takes the smaller of the two materials' coefficients
(FDemContactParameters in pkg/fdem/FDemMat.hpp), so rock 0.15 and base 0.20 would give 0.15 on the
base too. The rock gets 0.15 and the base 0.20 (the rocks are the pieces of one group,
:func:`fdem.add_group`, the base one fixed body), and :func:`base_friction` (a PyRunner every
``FRICTION_EVERY`` steps, from the end of the first step) sets 0.20 on the slide-base body pair
(``FDemMeshPair.friction``), which every element pair of the two takes at once; the collider keeps
that interaction while the two boxes are within ``Bo1_FDemMesh_Aabb.margin`` (the slide always lies
on its base), so the runner sets it once, after the first step.

Known values for checks (notes/applications.md): mean slide speed up to ~20 m/s in published runs,
~30 s of sliding; energy ledger total + dissipated - boundary work = E(0).
"""
import json
import math
import os

import numpy as np

from .. import models
from . import Scene, check_model

SECTION = "4.2"
SIZE = 4.2
E, NU, RHO, PN, PS, ETA, DT, G = 10e9, 0.3, 2300.0, 100e9, 100e9, 0.0, 2e-4, 9.8
MU_ROCK, MU_BASE = 0.15, 0.20
DURATION = 30.0
SNAPSHOTS = (9.0, 15.0, 21.0, 30.0)
PAPER_TRIANGLES = 8750
PAPER_SPEED, PAPER_DURATION = 20.0, 30.0
BASE_THICKNESS = 2.0  # element sizes
FRICTION_EVERY = 10
#: The mesher's bounds with ``bounds=True`` (fdem.mesh.polygon's min_angle [deg], min_edge [of h]).
MESH_BOUNDS = {"min_angle": 25.0, "min_edge": 0.68}
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "vaiont_profile.json")

MODELS = ("energy/paper", "energy/variational", "munjiza")


def profile():
    """The section's data (the JSON file, with its sources)."""
    with open(DATA) as f:
        return json.load(f)


def _ground_between(x0, x1):
    g = profile()["ground_pre_slide"]["points"]
    return [tuple(p) for p in g if x0 < p[0] < x1]


def slide_polygon():
    """The slide mass: the sliding surface (upslope to toe) closed by the pre-slide ground,
    counter-clockwise [m]."""
    surf = [tuple(p) for p in profile()["sliding_surface"]["points"]]
    ground = _ground_between(surf[0][0], surf[-1][0])
    return surf + ground[::-1]


def base_top():
    """The base's surface from the top of the sliding surface to the end of the opposite flank."""
    d = profile()
    surf = [tuple(p) for p in d["sliding_surface"]["points"]]
    return surf + _ground_between(surf[-1][0], math.inf) + [tuple(p) for p in d["opposite_flank"]["points"]]


def base_polygon(h=SIZE):
    """The fixed base band: :func:`base_top` and the same line ``BASE_THICKNESS * h`` lower."""
    top = base_top()
    t = BASE_THICKNESS * h
    return [(x, y - t) for x, y in top] + top[::-1]


def polygon_area(points):
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(points, points[1:] + points[:1]))


def monitoring_points():
    return {k: tuple(v) for k, v in profile()["monitoring_points"].items() if k.startswith("MP")}


def base_friction(scene, mu=MU_BASE):
    """Set ``mu`` on the slide-base body pair where it lacks it (module notes); returns how many
    pairs it set (0 or 1)."""
    from yade import O
    from yade.wrapper import FDemMeshPair
    slide, base = scene["slide"].body_id, scene["base"].body_id
    if O.bodies[slide] is None or O.bodies[base] is None:
        return 0  # a rank of a distributed run (fdem.mpi) without the other body (interactions.has would abort)
    I = O.interactions[slide, base] if O.interactions.has(slide, base) else None
    if I is None or not isinstance(I.phys, FDemMeshPair) or I.phys.friction == mu:
        return 0
    I.phys.friction = mu
    return 1


def build(model="energy/paper", dt=1.0, penalty=1.0, mesh=1.0, track_energy=True, bounds=False):
    """Build the landslide for ``model`` (:data:`MODELS`) with the paper's dt, P_n = P_s and element
    size times ``dt``, ``penalty``, ``mesh``; ``bounds``: slide and base meshed with
    :data:`MESH_BOUNDS` (``info['mesh_quality']``: the slide's and the base's reports). Bodies 'base' (fixed) and 'slide' (the group whose piece k is
    rock k).
    ``info['monitors']``: {MP name: k, the rock triangle holding it} (:func:`monitor`)."""
    check_model(model, MODELS)
    from yade import O, PyRunner
    import fdem
    from .. import mesh as fmesh
    O.reset()
    h = SIZE * mesh
    options = MESH_BOUNDS if bounds else {}
    slide = fmesh.polygon(slide_polygon(), h, **options)
    base = fmesh.polygon(base_polygon(h), h, **options)
    rock = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                         shear_penalty=PS * penalty, friction=MU_ROCK)
    ground = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                           shear_penalty=PS * penalty, friction=MU_BASE)
    pieces = [fmesh.Mesh(slide.nodes[t], [[0, 1, 2]]) for t in slide.triangles]
    bodies = {"slide": fdem.add_group(pieces, rock)}
    bodies["base"] = fdem.add_body(base, ground, fixed=True)
    centroids = slide.nodes[slide.triangles].mean(axis=1)
    monitors = {name: int(((centroids - p) ** 2).sum(axis=1).argmin()) for name, p in monitoring_points().items()}
    step, capped = fdem.capped_dt(DT * dt)
    steps = fdem.time_steps()
    info = {"h": h, "triangles": len(slide.triangles), "base_triangles": len(base.triangles),
            "slide_area": float(slide.areas().sum()), "monitors": monitors, "time_steps": steps}
    if bounds:
        info["mesh_quality"] = {"slide": slide.quality, "base": base.quality}
    scene = Scene(model, bodies, step, capped, info)
    import __main__
    __main__._fdem_vaiont_base_friction = lambda: base_friction(scene)
    O.engines = fdem.engines(gravity=(0, -G), dt=step, track_energy=track_energy, **models.engine_options(model)) + [
        # updateGlobals=False: YADE's default copies the stepping frame's locals (fdem.run's) into __main__
        PyRunner(iterPeriod=FRICTION_EVERY, initRun=True, command="_fdem_vaiont_base_friction()", label="baseFriction",
                 updateGlobals=False)]
    return scene


def rocks(scene):
    """The bodies holding the rocks (the group)."""
    return [b for n, b in scene.bodies.items() if n != "base"]


def rock_masses(scene):
    """The rock nodes' masses (3 K,): rock k's nodes are 3 k .. 3 k + 2 [kg/m]."""
    return np.concatenate([b.masses() for b in rocks(scene)])


def rock_positions(scene):
    """The rock nodes' positions (3 K x 2), as :func:`rock_masses` [m]."""
    return np.vstack([b.positions() for b in rocks(scene)])


def rock_velocities(scene):
    """The rock nodes' velocities (3 K x 2), as :func:`rock_masses` [m/s]."""
    return np.vstack([b.velocities() for b in rocks(scene)])


def monitor(scene, name):
    """Monitoring point ``name``: the centre of mass (2,) [m] and the mass-weighted velocity (2,)
    [m/s] of the rock triangle holding it (``info['monitors']``)."""
    k = scene.info["monitors"][name]
    group = scene["slide"]
    nodes = group.piece_nodes(k)
    m = group.masses()[nodes]
    return m @ group.positions()[nodes] / m.sum(), m @ group.velocities()[nodes] / m.sum()


def deepest_base_contact(scene):
    """The rock-base contact whose rock node lies deepest below the base's surface, and what the
    per-pair contact law makes of it (doc/notes/applications.md, 'Rock nodes in the base').

    The overlap S of a rock corner d below a base edge is the wedge c d^2 / 2, with
    c = cot(beta_1) + cot(beta_2) of the corner's two edges against that edge, and |grad S| = c d:
    the normal force P_n S |grad S| / S_d = P_n c^2 d^3 / (2 S_d) is cubic in d, so a corner
    carrying F sinks ``corner_depth`` = (2 F S_d / (P_n c^2))^(1/3), where a flat edge of length L
    carrying the same F sinks ``flat_depth`` = F S_d / (P_n L^2). Returns a dict: ``depth`` (the
    node's distance below the line GH of the pair's boundary crossings [m], both where they were
    when the last step's forces were computed), ``nodes_below`` (how many rock nodes lie below it:
    1 for a corner), ``area`` S [m^2], ``width`` |GH| [m], ``c`` (from
    the rock triangle's edges), ``force`` F [N/m], ``reference_area`` S_d [m^2], ``penalty`` P_n
    [Pa], ``corner_depth`` and ``flat_depth`` [m] (L: the mean edge of the rock triangle),
    ``runs`` of the pair, ``point`` (the node); None without a rock-base contact. Pairs without a
    run (one triangle inside the other) have no line GH and are left out: :func:`fdem.run` stops
    at the first one. The pairs are the element pairs of the slide-base contact table, their
    geometry from the overlap kernel at the nodes of the last step's forces, F the energy-conserving
    law's P_n S |grad S| / S_d (the script's model; Munjiza's law has no overlap: None)."""
    pairs = _base_pairs(scene)
    best = None
    for p in pairs:
        if p["area"] <= 0 or p["runs"] == 0:
            continue
        x, g, h = p["rock"], p["G"], p["H"]
        t = (h - g) / np.linalg.norm(h - g)
        n = np.array([-t[1], t[0]])
        n = n if n @ (x.mean(axis=0) - g) > 0 else -n  # from the base into the rock
        below = -(x - g) @ n
        k = int(below.argmax())
        if best is None or below[k] > best[0]:
            best = (below[k], p, k, t, n, int((below > 0).sum()))
    if best is None:
        return None
    d, p, k, t, n, nodes_below = best
    x = p["rock"]
    edges = [x[(k + j) % 3] - x[k] for j in (1, 2)]
    c = abs(sum(s * (e @ t) / (e @ n) for s, e in zip((1, -1), edges)))
    F, sd, pn = p["force"], p["reference_area"], p["penalty"]
    mean_edge = float(np.mean([np.linalg.norm(x[j] - x[j - 1]) for j in range(3)]))
    return {"depth": float(d), "nodes_below": nodes_below, "area": p["area"],
            "width": float(np.linalg.norm(p["H"] - p["G"])),
            "c": float(c), "force": F, "reference_area": sd, "penalty": pn,
            "corner_depth": float((2 * F * sd / (pn * c * c)) ** (1 / 3)) if c > 0 else math.inf,
            "flat_depth": F * sd / (pn * mean_edge ** 2), "runs": p["runs"],
            "point": x[k].tolist()}


def _base_pairs(scene):
    """The rock-base contacts as :func:`deepest_base_contact` reads them: per element pair of the
    slide-base table (those in contact at the last step) the rock triangle's nodes (3 x 2) where the
    last step's forces were computed, the overlap's G, H, runs and area from the overlap kernel,
    F_n, S_d and P_n."""
    import _fdem_kernels
    from yade import O
    from yade.wrapper import FDemMeshPair
    from ..simulation import engine
    slide, base = scene["slide"], scene["base"]
    I = O.interactions[slide.body_id, base.body_id] if O.interactions.has(slide.body_id, base.body_id) else None
    law = engine("mesh_contact").law
    if I is None or not isinstance(I.phys, FDemMeshPair) or law != "energy":
        return
    # the slide is body 1 of the table (the lower id: built first), the contactor of its pairs
    rocks, bases = np.array(I.phys.elements1, dtype=np.int64), np.array(I.phys.elements2, dtype=np.int64)
    at_forces = [b.positions() - O.dt * b.velocities() for b in (slide, base)]
    corners = [x[b.triangles] for x, b in zip(at_forces, (slide, base))]
    ref_areas = [_reference_areas(b) for b in (slide, base)]
    penalty = min(slide.material.normalPenalty, base.material.normalPenalty)
    for r, b in zip(rocks, bases):
        C, T = corners[0][r], corners[1][b]
        g = _fdem_kernels.triangle_overlap(C, T)
        if g["runs"] == 0:
            continue  # no line GH (one triangle inside the other)
        sd = (ref_areas[0][r] + ref_areas[1][b]) / 2
        yield {"rock": C, "G": g["G"][0], "H": g["H"][0], "runs": g["runs"],  # the first run
               "area": g["area"], "force": penalty * g["area"] * np.linalg.norm(g["grad"]) / sd,
               "reference_area": sd, "penalty": penalty}


def _reference_areas(body):
    """The reference area of each triangle of ``body`` [m^2]."""
    x = body.reference_nodes[body.triangles]
    e1, e2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    return 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
