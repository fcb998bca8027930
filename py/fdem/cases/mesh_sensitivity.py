# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.3, sensitivity of the contact force to the mesh size (Figs. 7-8, Table 1).

A 10 mm square Block-1 of four equal triangles (its diagonals) slides at a constant 5 m/s along x,
its vertical position held, over a fixed 90 x 10 mm Block-2 whose three 30 mm segments are meshed
unstructured (Delaunay) with the sizes of Table 1 (Case-1..6: permutations of 2, 3 and 5 mm), with
a small constant overlap (E = 30 GPa, nu = 0.1, rho = 2700 kg/m^3, P_n = P_s = 300 GPa,
eta = 9e4 kg/(m s), dt = 6e-8 s, no gravity, no friction, 0.012 s, i.e. a 60 mm slide).

Not in the paper: Block-1's bottom lies DEPTH = 0.05 mm below Block-2's top (the depth of the
notes' test A-8) and starts with its left side at X_START = 10 mm, so that it is always wholly over
Block-2. Both blocks have every DOF prescribed: the run is pure kinematics, the force a function
of Block-1's position only. Block-2 may also be meshed structured (pattern 'diagonal', size h),
shifted by an offset along x.

Analytical values: the per-pair model's flat-intrusion estimate F = P_n DEPTH sum_i w_i^2/S_d,i
(notes A3, caution 2: w_i the part of target element i's top side under Block-1, S_d,i the mean
of the two elements' areas), which depends on the target mesh; and the body-level model's
F = P_n S_ab |grad S_ab|/S_d,ab = P_n DEPTH SIDE^2/S_d,ab, S_d,ab the mean of the two bodies'
areas, which does not; and the depth potential's flat punch F = P DEPTH (SIDE - DEPTH/2),
P = P_n/DEPTH_LENGTH, which does not either (model energy/depth, opt-in: doc/depth_potential.md).
"""
import numpy as np

from .. import models
from . import Scene, check_model

SIDE = 0.01                      # Block-1 [m]
W2, H2, SEG = 0.09, 0.01, 0.03   # Block-2 and its segments [m]
DEPTH = 5e-5                     # overlap of Block-1 into Block-2 [m] (not in the paper)
X_START = 0.01                   # Block-1's left side at t = 0 [m] (not in the paper)
V0, DURATION, DT = 5.0, 0.012, 6e-8
E, NU, RHO, PN, ETA = 30e9, 0.1, 2700.0, 300e9, 9e4   # P_s = P_n, no friction
CASES = {1: (2, 3, 5), 2: (2, 5, 3), 3: (3, 2, 5), 4: (3, 5, 2), 5: (5, 2, 3), 6: (5, 3, 2)}  # Table 1 [mm]
STRUCTURED = (2e-3, 5e-3)        # sizes h of the structured Block-2 meshes [m]
PAPER_TRIANGLES = 279            # the paper's element count (275 of Block-2 + 4)
AREA_CONTACTOR = SIDE ** 2 / 4   # Block-1's bottom triangle [m^2]
BODY_AREAS_MEAN = (SIDE ** 2 + W2 * H2) / 2   # S_d,ab of the body-level model [m^2]
# notes A-8 and B-4 (P_n = 1, lengths in mm, DEPTH 0.05 mm): F_y of the flat punch on structured
# right triangles, by (h, offset in half elements) and h
NOTES_A8 = {(2e-3, 0): 0.0705, (2e-3, 1): 0.0637, (5e-3, 0): 0.1299, (5e-3, 1): 0.0975}
NOTES_B4 = {2e-3: 1.0117, 5e-3: 0.5893}

DEPTH_LENGTH = SIDE             # l_ref of energy/depth [m], one for every mesh (not in the paper)

MODELS = models.FDEM_MODELS + ("energy/depth",)


def scale_notes(value, pn=PN):
    """A force of notes A-8/B-4 (units P_n = 1, mm) in N/m at penalty ``pn`` [Pa]."""
    return value * pn * 1e-3


def case_regions(sizes_mm):
    """Table 1's size regions: the three segments with their sizes [mm], as fdem.mesh size_regions."""
    return [((SEG * i, 0.0, SEG * (i + 1), H2), s * 1e-3) for i, s in enumerate(sizes_mm)]


def block2_mesh(case=None, structured=None, offset=0.0, mesh=1.0):
    """Block-2 for Table 1's ``case`` (1-6; Delaunay, sizes times ``mesh``) or, with ``structured``
    = h [m], pattern 'diagonal' of size h x ``mesh`` shifted by ``offset`` [m] along x."""
    from .. import mesh as meshing
    if (case is None) == (structured is None):
        raise ValueError(f"give one of case = {case!r} and structured = {structured!r}")
    if structured is not None:
        return meshing.rectangle(W2, H2, structured * mesh, origin=(offset, 0.0), pattern="diagonal")
    if case not in CASES:
        raise ValueError(f"case = {case!r} is not one of Table 1's cases {tuple(CASES)}")
    sizes = [s * mesh for s in CASES[case]]
    return meshing.rectangle(W2, H2, max(sizes) * 1e-3, size_regions=case_regions(sizes))


def block1_mesh(x_left=X_START):
    """Block-1, four triangles (its diagonals), left side at ``x_left``, DEPTH into Block-2."""
    from .. import mesh as meshing
    return meshing.rectangle(SIDE, SIDE, SIDE, origin=(x_left, H2 - DEPTH), pattern="cross")


def top_edges(mesh, y_top=H2):
    """Boundary edges of ``mesh`` on y = y_top, sorted: rows (x_lo, x_hi, area of the element
    owning it)."""
    t = mesh.triangles
    half = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    owner = np.tile(np.arange(len(t)), 3)
    b = {tuple(e) for e in mesh.boundary_edges().tolist()}
    rows = []
    for (i, j), k in zip(half.tolist(), owner):
        if (i, j) in b and abs(mesh.nodes[i, 1] - y_top) < 1e-12 and abs(mesh.nodes[j, 1] - y_top) < 1e-12:
            x0, x1 = sorted((mesh.nodes[i, 0], mesh.nodes[j, 0]))
            rows.append((x0, x1, mesh.areas()[k]))
    return np.array(sorted(rows))


def flat_estimate(edges, x_left, pn=PN):
    """The per-pair model's force on Block-1 with its left side at ``x_left`` over the top edges
    ``edges`` (:func:`top_edges`): F = P_n DEPTH sum_i w_i^2/S_d,i [N/m] (notes A3, caution 2)."""
    w = np.clip(np.minimum(edges[:, 1], x_left + SIDE) - np.maximum(edges[:, 0], x_left), 0, None)
    return float(pn * DEPTH * np.sum(w ** 2 / (0.5 * (AREA_CONTACTOR + edges[:, 2]))))


def body_level_force(pn=PN):
    """The body-level model's force F = P_n S_ab |grad S_ab|/S_d,ab = P_n DEPTH SIDE^2/S_d,ab
    [N/m], whatever the meshes."""
    return pn * DEPTH * SIDE ** 2 / BODY_AREAS_MEAN


def depth_force(pn=PN):
    """The depth potential's force on Block-1, F = P DEPTH (SIDE - DEPTH/2), P = P_n/DEPTH_LENGTH
    [N/m], whatever the meshes (its bottom corners take P DEPTH^2/2 off P DEPTH SIDE)."""
    return pn / DEPTH_LENGTH * DEPTH * (SIDE - DEPTH / 2)


def build(model, dt=1.0, penalty=1.0, mesh=1.0, case=1, structured=None, offset=0.0, x_start=X_START,
          velocity=V0):
    """Block-1 at ``x_start`` driven at (``velocity``, 0) over the fixed Block-2 of Table 1's
    ``case`` or, with ``structured`` = h [m], the structured mesh shifted by ``offset`` [m] (then
    ``case`` is ignored); step DT x ``dt`` (:func:`fdem.capped_dt`), P_n = P_s = PN x ``penalty``,
    Block-2's sizes x ``mesh``.
    Bodies: 'block1', 'block2'; info: Block-2's triangle count and top edges (:func:`top_edges`)."""
    import fdem
    from yade import O
    if model in models.POLYHEDRA_MODELS:
        raise ValueError(f"model = {model!r}: the mesh-sensitivity case compares meshes of deformable bodies, "
                         "rigid prisms have none")
    check_model(model, MODELS)
    mesh2 = block2_mesh(case=None if structured is not None else case, structured=structured, offset=offset,
                        mesh=mesh)
    O.reset()
    pn = PN * penalty
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=pn, shear_penalty=pn,
                        friction=0.0)
    block2 = fdem.add_body(mesh2, mat, fixed=True)
    block1 = fdem.add_body(block1_mesh(x_start), mat)
    fdem.allow_initial_overlap()  # Block-1 pressed DEPTH into Block-2 from the start
    block1.set_velocity((velocity, 0.0))               # every DOF prescribed: x driven, y held
    step, capped = fdem.capped_dt(DT * dt, **models.step_options(model, DEPTH_LENGTH))
    O.engines = fdem.engines(dt=step, **models.engine_options(model, DEPTH_LENGTH))
    return Scene(model, {"block1": block1, "block2": block2}, O.dt, capped=capped,
                 info={"block2_triangles": len(mesh2), "block2_top_edges": top_edges(mesh2), "penalty": pn})
