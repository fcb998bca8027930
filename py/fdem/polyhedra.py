# SPDX-License-Identifier: GPL-2.0-or-later
"""The comparison baseline: YADE's stock rigid polyhedra contact for the same 2D scenes.

A 2D convex body becomes a rigid convex *prism* (z from -t/2 to t/2) handled by the stock YADE
2023.02a functors ``Ig2_Polyhedra_Polyhedra_PolyhedraGeom`` +
``Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys`` + ``Law2_PolyhedraGeom_PolyhedraPhys_Volumetric``
(``volumePower = 1``: F_n = kn x overlap area per unit thickness); out-of-plane motion is blocked.
All prisms of a scene share one thickness t, and every diagnostic is per unit thickness (kg/m, N/m,
J/m), like :mod:`fdem`; keep t of the order of the bodies' width (the default), or CGAL misses thin
overlaps. The names follow :mod:`fdem`: :func:`material` (the FDEM penalty mapped onto the stock
law: kn = P_n / l, l the FDEM meshes' :func:`mesh_penalty_length`), :func:`add_prism` returning a
:class:`Prism` (the body protocol of :mod:`fdem.body`), :func:`engines` (labelled as
:func:`fdem.engine` expects), :func:`time_steps` / :func:`stable_dt` / :func:`capped_dt`,
:func:`energy`, and :func:`fdem.run` for stepping.

Typical use, inside ``scripts/yade-fdem --python script.py`` (one OpenMP thread)::

    import fdem
    from fdem import polyhedra as ph
    from yade import O
    mat = ph.material(young=30e9, poisson=0.25, density=2700, normal_penalty=90e9,
                      penalty_length=fdem.mesh.rectangle(0.01, 0.01, 0.001, pattern="cross"))
    a = ph.add_prism([(0, 0), (0.01, 0), (0.01, 0.01), (0, 0.01)], mat, velocity=(0.5, 0))
    b = ph.add_prism([(0.011, 0), (0.021, 0), (0.021, 0.01), (0.011, 0.01)], mat)
    O.engines = ph.engines(dt=3e-8)
    fdem.run(1000)
    print(a.momentum() + b.momentum(), ph.energy(), a.contact_force(b))

How the FDEM penalty is mapped, and what the stock law cannot do (no deformation or damping, tiny
overlaps lost, its reported elastic energy is not its potential, one shear force shared by all
contacts): doc/polyhedra_baseline.md.
"""
import math
import warnings

import numpy as np
from yade import O, log
from yade.wrapper import (Body, Bo1_Polyhedra_Aabb, ForceResetter, Ig2_Polyhedra_Polyhedra_PolyhedraGeom,
                          InsertionSortCollider, InteractionLoop, Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys,
                          Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, NewtonIntegrator, Polyhedra, PolyhedraMat)
from yade.minieigenHP import Vector3

from .mesh import Mesh
from ._numbers import finite_number as _finite
from .scene import elastic_parameters
from .simulation import ENGINE_LABELS, engine, run  # noqa: F401  (run: the same stepping loop as fdem.run)

# CGAL's intersection ignores overlaps thinner than this (Polyhedra_support.cpp:22) [m]
DISTANCE_LIMIT = 2e-11
_THICKNESS_TAG = "fdem.polyhedra.thickness"
_SHEAR_TAG = "fdem.polyhedra.ks."


# --- outlines -----------------------------------------------------------------------------------
def _mesh_outline(mesh):
    """The boundary loop of a Mesh, counter-clockwise, as an (N, 2) array (one loop, no holes)."""
    edges = mesh.boundary_edges()
    nxt = {}
    for a, b in edges:
        a, b = int(a), int(b)
        if a in nxt:
            raise ValueError(f"the mesh boundary branches at node {a}: it is not a single closed outline")
        nxt[a] = b
    start = int(edges[0, 0])
    loop = [start]
    while True:
        b = nxt[loop[-1]]
        if b == start:
            break
        if len(loop) > len(edges):
            raise ValueError("the mesh boundary does not close into one loop")
        loop.append(b)
    if len(loop) != len(edges):
        raise ValueError(f"the mesh boundary has {len(edges) - len(loop) and 'more than one'} loop "
                         f"({len(loop)} of {len(edges)} boundary edges in the first): holes or several "
                         f"pieces cannot be a convex prism")
    return np.array(mesh.nodes[loop], dtype=np.float64)


def convex_outline(outline, tolerance=1e-9):
    """Check and normalise a 2D convex outline: an (N, 2) array of vertices (either orientation),
    or an :class:`fdem.mesh.Mesh` whose boundary is used. Returns the vertices counter-clockwise
    with collinear (and repeated) ones removed.

    Raises ValueError naming the problem: fewer than 3 vertices, a non-finite coordinate, zero area,
    a reflex (non-convex) vertex, a self-intersecting (multiply winding) outline, a mesh with holes.
    ``tolerance`` is relative to the outline's size."""
    if isinstance(outline, Mesh) or (hasattr(outline, "nodes") and hasattr(outline, "triangles")):
        pts = _mesh_outline(outline if isinstance(outline, Mesh) else Mesh(outline.nodes, outline.triangles))
    else:
        pts = np.array(outline, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f"an outline must have shape (N, 2), got {pts.shape}")
    if len(pts) < 3:
        raise ValueError(f"an outline needs at least 3 vertices, got {len(pts)}")
    bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
    if bad.size:
        raise ValueError(f"outline vertex {bad[0]} has a non-finite coordinate {tuple(pts[bad[0]])}")
    size = float(np.ptp(pts, axis=0).max())
    if size == 0:
        raise ValueError("the outline has zero extent")
    # drop repeated vertices
    keep = np.linalg.norm(pts - np.roll(pts, 1, axis=0), axis=1) > tolerance * size
    pts = pts[keep]
    x, y = pts[:, 0], pts[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    if abs(area) <= (tolerance * size) ** 2 or len(pts) < 3:
        d = pts - pts[0]
        spread = np.abs(d[:, None, 0] * d[None, :, 1] - d[:, None, 1] * d[None, :, 0]).max() if len(pts) >= 3 else 0.0
        if spread > (tolerance * size) ** 2:
            raise ValueError("the outline is not convex: it crosses itself (zero signed area)")
        raise ValueError(f"the outline has zero area ({area:.3g} m^2): its vertices are collinear")
    if area < 0:
        pts = pts[::-1]
    # turn at every vertex, relative: cross(e_in, e_out) / (|e_in| |e_out|)
    while True:
        e_in = pts - np.roll(pts, 1, axis=0)
        e_out = np.roll(pts, -1, axis=0) - pts
        cross = (e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]) / (
            np.linalg.norm(e_in, axis=1) * np.linalg.norm(e_out, axis=1))
        dot = np.einsum("ij,ij->i", e_in, e_out)
        collinear = (np.abs(cross) <= tolerance) & (dot > 0)
        if not collinear.any():
            break
        pts = pts[~collinear]
        if len(pts) < 3:
            raise ValueError("the outline is degenerate (all vertices collinear)")
    reflex = np.flatnonzero((cross < 0) | ((np.abs(cross) <= tolerance) & (dot <= 0)))
    if reflex.size:
        i = int(reflex[0])
        raise ValueError(f"the outline is not convex: vertex {i} at ({pts[i, 0]:.6g}, {pts[i, 1]:.6g}) is a reflex "
                         f"vertex (turns clockwise in a counter-clockwise outline; {reflex.size} in all); "
                         f"the stock polyhedra contact handles convex bodies only")
    turning = float(np.sum(np.arctan2(cross, dot / (np.linalg.norm(e_in, axis=1) * np.linalg.norm(e_out, axis=1)))))
    if abs(turning - 2 * math.pi) > 1e-6:
        raise ValueError(f"the outline is not convex: it winds {turning / (2 * math.pi):.3g} times "
                         f"(self-intersecting)")
    return pts


def _polygon_properties(pts):
    """Area, centroid (2,) and polar second moment about the centroid of a CCW polygon."""
    x, y = pts[:, 0], pts[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    a = 0.5 * c.sum()
    cx = ((x + x1) * c).sum() / (6 * a)
    cy = ((y + y1) * c).sum() / (6 * a)
    # second moments about the origin, then shifted to the centroid
    ixx = ((y * y + y * y1 + y1 * y1) * c).sum() / 12
    iyy = ((x * x + x * x1 + x1 * x1) * c).sum() / 12
    polar = ixx + iyy - a * (cx * cx + cy * cy)
    return float(a), np.array([cx, cy]), float(polar)


def mesh_penalty_length(*meshes, select=None):
    """The FDEM "penalty length" l = S_d / L of the contact boundary of one or more
    :class:`fdem.mesh.Mesh` (mean over the meshes of sum(A_e) / sum(L_e) over the boundary edges,
    A_e the area of the triangle owning edge e, L_e its length) [m]; ``kn = P_n / l`` then gives a
    rigid face contact the stiffness of the FDEM energy-conserving contact between these meshes
    (exact for aligned boundary edges of equal length). ``select(midpoints) -> bool mask`` restricts
    each mesh to its contact edges (midpoints an (E, 2) array); a list gives one per mesh."""
    if not meshes:
        raise ValueError("mesh_penalty_length needs at least one mesh")
    selects = list(select) if isinstance(select, (list, tuple)) else [select] * len(meshes)
    if len(selects) != len(meshes):
        raise ValueError(f"{len(selects)} select functions for {len(meshes)} meshes")
    lengths = []
    for mesh, pick in zip(meshes, selects):
        mesh = Mesh(mesh.nodes, mesh.triangles)
        edges = mesh.boundary_edges()
        if pick is not None:
            mid = 0.5 * (mesh.nodes[edges[:, 0]] + mesh.nodes[edges[:, 1]])
            edges = edges[np.asarray(pick(mid), dtype=bool)]
            if len(edges) == 0:
                raise ValueError("select() kept no boundary edge of a mesh")
        # the triangle owning each directed boundary edge (a, b): the one containing a -> b
        t = mesh.triangles
        half = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        owner = np.tile(np.arange(len(t)), 3)
        n = np.int64(len(mesh.nodes))
        lookup = dict(zip((half[:, 0] * n + half[:, 1]).tolist(), owner.tolist()))
        areas = mesh.areas()[[lookup[int(a) * int(n) + int(b)] for a, b in edges]]
        lens = np.linalg.norm(mesh.nodes[edges[:, 1]] - mesh.nodes[edges[:, 0]], axis=1)
        lengths.append(float(areas.sum() / lens.sum()))
    return float(np.mean(lengths))


# --- materials ------------------------------------------------------------------------------
def material(young, poisson, density, *, normal_penalty=None, shear_penalty=None, friction=0.0, penalty_length=None,
             shear_pairs=1, label=""):
    """Create and register a :class:`PolyhedraMat` carrying the FDEM contact penalties mapped onto
    the stock law (see the module notes):

    - kn = P_n / penalty_length [N/m per m^2 of overlap area, per metre of thickness],
      PolyhedraMat.young = 2 kn (Ip2 halves it for two equal materials);
    - ks = shear_pairs * P_s [N/m per m], PolyhedraMat.poisson = ks t / kn (Ip2's ks acts on the
      whole prism of thickness t; :func:`add_prism` sets t);
    - frictionAngle = atan(friction); density as given.

    ``young``, ``poisson``, ``density``, ``normal_penalty``, ``shear_penalty`` and ``friction`` are
    those of :func:`fdem.material`: the solid's ``young`` and ``poisson`` (the rigid prism ignores
    them; ``young`` sets the default P_n = 10 E), the paper's P_n, P_s [Pa] (default P_s = P_n), the
    Coulomb coefficient. The stock law's own: ``penalty_length`` [m], required: a number, or an
    :class:`fdem.mesh.Mesh` (or a tuple of them) passed to :func:`mesh_penalty_length` -- the FDEM
    contact stiffness depends on the boundary elements, so no mesh-free value is honest;
    ``shear_pairs``, the contact couples whose P_s act in parallel.
    Raises ValueError naming the first invalid value."""
    young, poisson, density, friction = elastic_parameters(young, poisson, density, friction)
    pn = 10 * young if normal_penalty is None else _finite("normal_penalty", normal_penalty)
    ps = pn if shear_penalty is None else _finite("shear_penalty", shear_penalty)
    if pn <= 0:
        raise ValueError(f"normal_penalty = {pn} must be positive")
    if ps < 0:
        raise ValueError(f"shear_penalty = {ps} must be >= 0")
    if penalty_length is None:
        raise ValueError("penalty_length is required: the FDEM contact stiffness is P_n L^2 / S_d per couple of "
                         "boundary elements; give S_d / L [m] or the FDEM mesh(es) (see fdem.polyhedra.mesh_penalty_length)")
    if isinstance(penalty_length, Mesh):
        penalty_length = mesh_penalty_length(penalty_length)
    elif isinstance(penalty_length, (tuple, list)):
        penalty_length = mesh_penalty_length(*penalty_length)
    ell = _finite("penalty_length", penalty_length)
    if ell <= 0:
        raise ValueError(f"penalty_length = {ell} must be positive")
    shear_pairs = _finite("shear_pairs", shear_pairs)
    if shear_pairs <= 0:
        raise ValueError(f"shear_pairs = {shear_pairs} must be positive")
    kn = pn / ell
    ks = shear_pairs * ps
    # Ip2's ks is a force per displacement of the whole prism, while F_n = kn V scales with the
    # thickness by itself: add_prism rescales poisson to ks t / kn once the thickness is known
    t = scene_thickness() or 1.0
    mat = PolyhedraMat(young=2 * kn, poisson=ks * t / kn, density=density, frictionAngle=math.atan(friction),
                       IsSplitable=False, label=label)
    O.materials.append(mat)
    O.tags[_SHEAR_TAG + str(mat.id)] = repr(ks)
    return mat


def _scale_shear(mat, t):
    try:
        ks = float(O.tags[_SHEAR_TAG + str(mat.id)])
    except KeyError:  # a PolyhedraMat made elsewhere: left as it is
        return
    mat.poisson = ks * t / (mat.young / 2)


def stiffness(mat):
    """(kn, ks) of a contact between two prisms of material ``mat`` per unit thickness: kn [N/m per
    m^2 of overlap area] and ks [N/m per m of shear displacement]. Ip2 computes kn = young / 2 and
    ks = young poisson / 2, the latter for the whole prism (of the scene's thickness t): ks / t."""
    return mat.young / 2, mat.young * mat.poisson / 2 / (scene_thickness() or 1.0)


# --- bodies ---------------------------------------------------------------------------------
class Prism:  # follows fdem.body.Body
    """Handle on one rigid prism: its body id and 2D diagnostics **per unit thickness** (kg/m, N/m,
    J/m, like :mod:`fdem`), i.e. the YADE values divided by the prism thickness. Velocities are the
    integrator's (leapfrog half-step) values."""

    def __init__(self, body_id, outline, thickness):
        self.id = int(body_id)
        self.outline = outline
        self.thickness = float(thickness)
        self._ori0 = O.bodies[self.id].state.ori

    def __repr__(self):
        n = len(self.body.shape.v) // 2
        return f"<fdem.polyhedra.Prism {self.id}: {n} vertices, t = {self.thickness:g} m>"

    @property
    def body(self):
        return O.bodies[self.id]

    @property
    def state(self):
        return O.bodies[self.id].state

    @property
    def fixed(self):
        return self.state.blockedDOFs == "xyzXYZ"

    def mass(self):
        """Mass per unit thickness [kg/m]."""
        return float(self.state.mass) / self.thickness

    def centroid(self):
        """Centre of mass (2,) [m]."""
        p = self.state.pos
        return np.array([p[0], p[1]])

    def velocity(self):
        """Centre-of-mass velocity (2,) [m/s]."""
        v = self.state.vel
        return np.array([v[0], v[1]])

    def angular_velocity(self):
        """In-plane angular velocity [rad/s]."""
        return float(self.state.angVel[2])

    def rotation(self):
        """In-plane rotation from the initial orientation [rad]."""
        axis, angle = (self.state.ori * self._ori0.conjugate()).toAxisAngle()
        return float(angle * axis[2])

    def momentum(self):
        """Linear momentum per unit thickness (2,) [kg m/s per m]."""
        return self.mass() * self.velocity()

    def kinetic_energy(self):
        """Translational + in-plane rotational kinetic energy per unit thickness [J/m]."""
        s = self.state
        e = 0.5 * s.mass * (s.vel[0] ** 2 + s.vel[1] ** 2) + 0.5 * s.inertia[2] * s.angVel[2] ** 2
        return float(e) / self.thickness

    def contact_force(self, other=None):
        """Total contact force (2,) of prism ``other`` (None: every other prism) on this prism, from
        the stock law's forces of its real interactions, per unit thickness [N/m]."""
        partners = [other] if other is not None else [
            i.id2 if i.id1 == self.id else i.id1 for i in O.interactions.withBody(self.id) if i.isReal]
        f = np.zeros(2)
        for partner in partners:
            c = contact(self, partner)
            if c is not None:
                f += c["force"]
        return f

    def resultant_force(self):
        """Total force (2,) on the prism in ``O.forces`` after the last step, gravity (added by the
        integrator) excluded, per unit thickness [N/m]: for a rigid prism, the contact force."""
        f = O.forces.f(self.id)
        return np.array([f[0], f[1]]) / self.thickness

    def vertices(self):
        """Current 2D vertex positions (N, 2) [m]."""
        s = self.state
        return np.array([(w[0], w[1]) for w in (s.pos + s.ori * v for v in self.body.shape.v) if w[2] > 0])


def scene_thickness():
    """The prism thickness of the current scene [m], or None before the first :func:`add_prism`."""
    try:
        return float(O.tags[_THICKNESS_TAG])
    except KeyError:
        return None


def add_prism(outline, material, thickness=None, velocity=(0.0, 0.0), fixed=False, mask=1):
    """Add a rigid convex prism built from a 2D convex outline (N x 2 vertices, or an
    :class:`fdem.mesh.Mesh` whose boundary is convex), z from -thickness/2 to thickness/2.

    Mass rho A t, in-plane moment of inertia rho t J (J the polar second moment of the outline about
    its centroid), ``blockedDOFs = 'zXY'`` (``'xyzXYZ'`` when ``fixed``); ``velocity`` the initial
    in-plane velocity [m/s].

    All prisms of a scene share one thickness (overlap volumes are S t only then, and the
    diagnostics are per unit thickness): ``thickness=None`` takes the scene's, or for the first prism
    its smallest in-plane extent. The thickness changes no per-metre result, but CGAL's overlap
    search does not find thin overlaps of prisms much thicker (or thinner) than wide: with t = 1 m
    and 10 mm blocks it misses overlaps below ~5e-6 m (the blocks of a 0.5 m/s collision then pass
    into each other and fly apart with 1600 times the energy); with t ~ the width, ~3e-10 m. A
    warning is given beyond a factor 10. Raises ValueError for a non-convex outline (see
    :func:`convex_outline`) or a thickness other than the scene's. Returns a :class:`Prism`."""
    if not isinstance(material, PolyhedraMat):
        raise ValueError(f"material must be a PolyhedraMat (see fdem.polyhedra.material), "
                         f"not {type(material).__name__}")
    pts = convex_outline(outline)
    extent = np.ptp(pts, axis=0)
    scene_t = scene_thickness()
    if thickness is None:
        t = scene_t if scene_t is not None else float(extent.min())
    else:
        t = _finite("thickness", thickness)
        if t <= 0:
            raise ValueError(f"thickness = {t} must be positive")
        if scene_t is not None and abs(t - scene_t) > 1e-12 * scene_t:
            raise ValueError(f"thickness = {t} m differs from the scene's prism thickness {scene_t} m: all prisms of a "
                             f"scene share one thickness")
    if not 0.1 * extent.min() <= t <= 10 * extent.max():
        warnings.warn(f"prism thickness {t:g} m against an in-plane extent of {extent.min():g}-{extent.max():g} m: the "
                      f"stock polyhedra intersection misses thin overlaps of such prisms", stacklevel=2)
    vx = _finite("velocity[0]", velocity[0])
    vy = _finite("velocity[1]", velocity[1])
    if material.id < 0:
        O.materials.append(material)
    _scale_shear(material, t)
    area, centroid, polar = _polygon_properties(pts)
    shape = Polyhedra(v=[Vector3(x, y, z) for z in (-0.5 * t, 0.5 * t) for x, y in pts])
    c = shape.GetCentroid()
    if np.hypot(c[0] - centroid[0], c[1] - centroid[1]) > 1e-9 * extent.max() or abs(c[2]) > 1e-9 * t:
        raise RuntimeError(f"the Polyhedra centroid {c} differs from the outline's {centroid}")
    if len(shape.v) != 2 * len(pts):
        raise RuntimeError(f"the Polyhedra kept {len(shape.v)} of the prism's {2 * len(pts)} vertices")
    b = Body()
    b.shape = shape
    b.material = material
    b.aspherical = False  # blocked rotations use the spherical integrator: inertia[2] about global z
    b.state.pos = c
    b.state.ori = shape.GetOri()  # the Polyhedra's vertices are stored in its principal frame
    b.state.mass = material.density * area * t
    izz = material.density * t * polar
    b.state.inertia = Vector3(izz, izz, izz)
    b.groupMask = int(mask)
    if fixed:
        b.state.blockedDOFs = "xyzXYZ"
    else:
        b.state.blockedDOFs = "zXY"
        b.state.vel = Vector3(vx, vy, 0)
    bid = O.bodies.append(b)
    O.tags[_THICKNESS_TAG] = repr(t)
    return Prism(bid, pts, t)


def prisms():
    """Every Polyhedra body of the scene, as :class:`Prism` handles (``outline``: the current
    vertices; ``rotation()`` counts from now)."""
    t = scene_thickness()
    out = []
    for b in O.bodies:
        if isinstance(b.shape, Polyhedra):
            p = Prism(b.id, None, t)
            p.outline = p.vertices()
            out.append(p)
    return out


# --- engines and time steps ---------------------------------------------------------------------
def _polyhedra_bodies():
    return [b for b in O.bodies if isinstance(b.shape, Polyhedra)]


def time_steps():
    """Time-step bounds of the current scene [s], as a dict with the keys of
    :func:`fdem.time_steps` that a rigid scene has:

    - ``critical_contact``: an estimate of the critical step, the smallest over pairs of prisms (one
      movable) of 2 sqrt(m / k), k the larger of kn D t (a face contact as long as the movable
      prism's widest in-plane extent D) and the shear stiffness ks, m its mass (the reduced mass
      when both move); +inf with fewer than two prisms;
    - ``recommended``: 0.9 critical_contact.
    """
    crit = math.inf
    bodies = _polyhedra_bodies()
    for b in bodies:
        if b.state.blockedDOFs == "xyzXYZ" or b.state.mass <= 0:
            continue
        ext = np.ptp(np.array([(p[0], p[1], p[2]) for p in b.shape.v]), axis=0)
        d, t = float(np.linalg.norm(ext[:2])), float(ext[2])
        for o in bodies:
            if o.id == b.id:
                continue
            y1, y2 = b.material.young, o.material.young
            kn = y1 * y2 / (y1 + y2)
            s1, s2 = y1 * b.material.poisson, y2 * o.material.poisson
            ks = s1 * s2 / (s1 + s2) if s1 + s2 > 0 else 0.0
            m = b.state.mass
            if o.state.blockedDOFs != "xyzXYZ" and o.state.mass > 0:
                m = m * o.state.mass / (m + o.state.mass)
            crit = min(crit, 2 * math.sqrt(m / max(kn * d * t, ks)))
    return {"critical_contact": crit, "recommended": 0.9 * crit}


def stable_dt():
    """0.9 x the estimated critical step of the current scene [s]; see :func:`time_steps`."""
    return time_steps()["recommended"]


def capped_dt(requested, fraction=0.9):
    """``(dt, capped)``, as :func:`fdem.capped_dt`: the requested step [s] if it is not above the
    estimated critical step of :func:`time_steps`, else ``fraction`` of that step."""
    bound = time_steps()["critical_contact"]
    return (float(requested), False) if requested <= bound else (fraction * bound, True)


def engines(gravity=(0.0, 0.0), dt=None, verlet_dist=None, track_energy=True, volume_power=1.0):
    """The standard stock engine list, labelled as :func:`fdem.engines` labels its own (so that
    :func:`fdem.engine` finds 'collider', 'interactions', 'contact_law' and 'newton'):
    ForceResetter, InsertionSortCollider([Bo1_Polyhedra_Aabb()]),
    InteractionLoop([Ig2_Polyhedra_Polyhedra_PolyhedraGeom()], [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],
    [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric(volumePower=volume_power)]), NewtonIntegrator(damping=0, gravity).

    ``gravity`` (gx, gy) [m/s^2]; ``dt``: None leaves ``O.dt``, a number [s] is checked against the
    estimated critical step (:func:`time_steps`) and set; ``verlet_dist``: the collider's sweep
    distance [m], default 1e-3 of the smallest prism's extent (YADE's default -0.5 is relative to
    sphere radii, of which there are none); ``track_energy``: keep the friction work that
    :func:`energy` reports as dissipated (the law's ``traceEnergy``); ``volume_power``: the stock
    law's exponent (1: linear in the overlap, the only one the penalty mapping holds for)."""
    gx, gy = (_finite("gravity", g) for g in gravity)
    if verlet_dist is None:
        sizes = [float(np.ptp(np.array([(p[0], p[1]) for p in b.shape.v]), axis=0).max()) for b in _polyhedra_bodies()]
        verlet_dist = 1e-3 * min(sizes) if sizes else 0.0
    verlet_dist = _finite("verlet_dist", verlet_dist)
    if verlet_dist < 0:
        raise ValueError(f"verlet_dist = {verlet_dist} must be >= 0")
    if dt is not None:
        dt = _finite("dt", dt)
        crit = time_steps()["critical_contact"]
        if not 0 < dt <= crit:
            raise ValueError(f"dt = {dt} s is not in (0, {crit:.4g}], the estimated critical step "
                             f"(fdem.polyhedra.time_steps)")
        O.dt = dt
    O.trackEnergy = bool(track_energy)
    loop = InteractionLoop([Ig2_Polyhedra_Polyhedra_PolyhedraGeom()], [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],
                           [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric(volumePower=float(volume_power),
                                                                         traceEnergy=bool(track_energy),
                                                                         label=ENGINE_LABELS["contact_law"])])
    loop.label = ENGINE_LABELS["interactions"]
    # do_intersect warns "Unhandled switch case:0" for every pair without a cached separating plane
    # (sep_plane[0] == 0, most new pairs) and then runs its regular test: tens of thousands of lines
    # of noise in a run. YADE's levels are per file: its two other warnings (a failed linear solve,
    # a failed line-plane intersection) go too; the contact law's own stay.
    log.setLevel("Polyhedra_support.cpp", log.ERROR)
    return [
        ForceResetter(),
        InsertionSortCollider([Bo1_Polyhedra_Aabb()], verletDist=verlet_dist, label=ENGINE_LABELS["collider"]),
        loop,
        NewtonIntegrator(damping=0.0, gravity=(gx, gy, 0.0), label=ENGINE_LABELS["newton"]),
    ]


# --- diagnostics ----------------------------------------------------------------------------
def momentum(bodies):
    """Total linear momentum (2,) of a list of :class:`Prism` [kg m/s per m]."""
    return np.sum([p.momentum() for p in bodies], axis=0)


def kinetic_energy(bodies):
    """Total kinetic energy of a list of :class:`Prism` [J/m]."""
    return float(sum(p.kinetic_energy() for p in bodies))


def energy():
    """The scene's energies per unit thickness [J/m], with the keys of :func:`fdem.energy`:
    ``kinetic`` (translation and in-plane rotation of the prisms), ``strain`` (0: rigid),
    ``contact``, ``gravity`` (potential -m g.x of the movable prisms), ``dissipated`` (the friction
    work the law traces, also as ``friction``), ``boundary_work`` (0: fixed prisms do no work) and
    ``total`` = kinetic + strain + contact + gravity.

    ``contact`` is the stock law's sum over the contacts of F_n^2 / (2 kn) + F_s^2 / (2 ks) (divided
    by the thickness), which is NOT the potential of its force F_n = kn V (for a flat contact that
    is F_n^2 / (2 kn L t), and no potential exists unless the chord stays constant; see
    doc/polyhedra_baseline.md): ``total`` is therefore not conserved through a contact, only
    between contacts. RuntimeError unless the engines track energy."""
    law = engine("contact_law")
    if not (law.traceEnergy and O.trackEnergy):
        raise RuntimeError("energy tracking is off: use fdem.polyhedra.engines(track_energy=True)")
    g3 = engine("newton").gravity
    g = np.array([g3[0], g3[1]])
    t = scene_thickness() or 1.0
    moving = [Prism(b.id, None, t) for b in _polyhedra_bodies()]
    moving = [p for p in moving if not p.fixed]
    friction = float(law.plasticDissipation()) / t
    out = {
        "kinetic": kinetic_energy(moving),
        "strain": 0.0,
        "contact": float(law.elasticEnergy()) / t,
        "gravity": float(sum(-p.mass() * g @ p.centroid() for p in moving)),
        "dissipated": friction,
        "friction": friction,
        "boundary_work": 0.0,
    }
    out["total"] = out["kinetic"] + out["strain"] + out["contact"] + out["gravity"]
    return out


def contact(a, b):
    """The contact between prisms ``a`` and ``b`` (handles or ids), per unit thickness, as a dict:
    ``force`` (2,) the total force of b on a [N/m], ``normal_force``/``shear_force`` (2,) its parts,
    ``normal`` (2,) the unit contact normal pointing from a to b, ``area`` the overlap area
    (volume / thickness) [m^2], ``point`` (2,) the contact point [m]; None when the pair has no real
    interaction (``force`` is zero while a real one has no overlap)."""
    ia = a.id if isinstance(a, Prism) else int(a)
    ib = b.id if isinstance(b, Prism) else int(b)
    i = O.interactions[ia, ib] if O.interactions.has(ia, ib) else None
    if i is None or not i.isReal:
        return None
    t = scene_thickness() or 1.0
    # the law adds F = -(normalForce + shearForce) to id1; geom.normal points from id1 to id2
    sign = -1.0 if i.id1 == ia else 1.0
    fn, fs, n = i.phys.normalForce, i.phys.shearForce, i.geom.normal
    nn = -sign * np.array([n[0], n[1]])
    nrm = np.linalg.norm(nn)
    touching = i.geom.equivalentPenetrationDepth > 0
    return {"force": sign * np.array([fn[0] + fs[0], fn[1] + fs[1]]) / t,
            "normal_force": sign * np.array([fn[0], fn[1]]) / t, "shear_force": sign * np.array([fs[0], fs[1]]) / t,
            "normal": nn / nrm if nrm > 0 else nn,
            "area": float(i.geom.penetrationVolume) / t if touching else 0.0,
            "point": np.array([i.geom.contactPoint[0], i.geom.contactPoint[1]])}


# --- rigid bodies at rest on the stock contact ------------------------------------------------------
def static_penetration(mat, weight, length):
    """Penetration d [m] of a rigid face of length ``length`` [m] pressed by ``weight`` [N/m] with
    the stock law of material ``mat``: d = weight / (kn length)."""
    return weight / (stiffness(mat)[0] * length)


def wedge(normal_force, friction_ratio, kn, length, lever):
    """Static equilibrium of a rigid block's flat face on the stock contact (F = kn x overlap area,
    applied at the overlap centroid: a linear Winkler foundation): the depths (trailing, leading)
    [m] of the face's up-slope and down-slope ends that carry ``normal_force`` [N/m] with a friction
    force ``friction_ratio`` x normal_force along the face, whose torque about the block's centre
    (at ``lever`` [m] from the face) the normal force balances by acting e = friction_ratio x lever
    down-slope of the face's middle. e <= length / 6: a trapezoidal overlap; beyond, a triangular
    one over 3 (length / 2 - e), the trailing end lifted (a negative depth). ValueError when the
    friction tips the block over (e >= length / 2)."""
    e = friction_ratio * lever
    if e <= length / 6:
        mean = normal_force / (kn * length)
        half = 6 * e * mean / length
        return mean - half, mean + half
    c = 3 * (0.5 * length - e)
    if c <= 0:
        raise ValueError(f"friction_ratio = {friction_ratio} tips the block over (lever {lever} m, face {length} m)")
    lead = 2 * normal_force / (kn * c)
    return lead * (1 - length / c), lead


def equilibrium_square(corner, tangent, side, normal_force, friction_ratio, kn):
    """The outline (4, 2) of a rigid square of ``side`` [m] resting on a flat face in the stock
    contact's static equilibrium (:func:`wedge`), and its (trailing, leading) depths: its trailing
    lower corner sinks from ``corner`` (on the face) along the face's inward normal, ``tangent``
    the unit vector down the face (the outward normal is ``tangent`` turned 90 degrees
    counter-clockwise), and the square is tilted so that its leading corner is at its depth."""
    tangent = np.asarray(tangent, dtype=np.float64)
    normal = np.array([-tangent[1], tangent[0]])
    trailing, leading = wedge(normal_force, friction_ratio, kn, side, side / 2)
    p0 = np.asarray(corner, dtype=np.float64) - trailing * normal
    u = side * tangent - (leading - trailing) * normal
    u *= side / np.linalg.norm(u)
    w = np.array([-u[1], u[0]])
    return np.array([p0, p0 + u, p0 + u + w, p0 + w]), (trailing, leading)
