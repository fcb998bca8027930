"""Building FDEM scenes: materials and discrete deformable bodies."""
import math

import numpy as np
from yade import O
from yade.wrapper import Body, FDemMat, FDemNode, FDemTriangle
from yade.minieigenHP import Vector2, Vector3

from . import _preflight
from .body import LumpedNodes, pair_table
from .mesh import Mesh

# groupMask scheme. The collider pairs two bodies with a common bit, except equal masks holding a
# bit of its avoidSelfInteractionMask (SELF_MASK | NODE_MASK); NewtonIntegrator moves the bodies with
# a bit of NEWTON_MASK (YADE's default groupMask 1, and nodes), not the massless element and joint
# bodies, which it would visit every step for nothing.
#   ELEMENT_MASK (bit 29): every element; elements of different bodies share it and may pair.
#   SELF_MASK (bit 1): the elements of a non-fracturable body: one mask, so they never pair.
#   bits 2..28: the discrete body index k, which makes the masks of two bodies differ.
#   NODE_MASK (bit 30): nodes, bounded so that a node moving past the sweep distance triggers the
#       collider; equal masks in the avoid mask and no bit shared with anything else: they never pair.
SELF_MASK = 1 << 1
ELEMENT_MASK = 1 << 29
NODE_MASK = 1 << 30
NEWTON_MASK = 1 | NODE_MASK
AVOID_SELF_MASK = SELF_MASK | NODE_MASK
MAX_BODIES = 1 << 27
_NEXT_BODY_TAG = "fdem.nextBody"


def _finite_number(name, value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value} is not finite")
    return value


def elastic_parameters(young, poisson, density, friction):
    """(young, poisson, density, friction) as checked floats; ValueError names the first bad one."""
    young = _finite_number("young", young)
    poisson = _finite_number("poisson", poisson)
    density = _finite_number("density", density)
    friction = _finite_number("friction", friction)
    if young <= 0:
        raise ValueError(f"young = {young} must be positive")
    if not -1 < poisson < 0.5:
        raise ValueError(f"poisson = {poisson} must lie in (-1, 0.5)")
    if density <= 0:
        raise ValueError(f"density = {density} must be positive")
    if friction < 0:
        raise ValueError(f"friction = {friction} must be >= 0")
    return young, poisson, density, friction


def material(young, poisson, density, damping=0.0, normal_penalty=None, shear_penalty=None, friction=0.0,
             plane_stress=False, label=""):
    """Create and register an :class:`FDemMat`.

    Parameters
    ----------
    young : float
        Young's modulus E [Pa], > 0.
    poisson : float
        Poisson's ratio, in (-1, 0.5).
    density : float
        Mass density [kg/m^3], > 0.
    damping : float
        Viscous coefficient eta of the element law [Pa s], >= 0 (the paper's eta).
    normal_penalty, shear_penalty : float, optional
        Contact penalties P_n, P_s [Pa]; default 10 E and P_n (the paper recommends 1-100 E).
    friction : float
        Coulomb friction coefficient, >= 0.
    plane_stress : bool
        Plane stress instead of the default plane strain.

    Raises ValueError naming the first invalid value.
    """
    young, poisson, density, friction = elastic_parameters(young, poisson, density, friction)
    damping = _finite_number("damping", damping)
    if damping < 0:
        raise ValueError(f"damping = {damping} must be >= 0")
    normal_penalty = 10 * young if normal_penalty is None else _finite_number("normal_penalty", normal_penalty)
    shear_penalty = normal_penalty if shear_penalty is None else _finite_number("shear_penalty", shear_penalty)
    if normal_penalty < 0:
        raise ValueError(f"normal_penalty = {normal_penalty} must be >= 0")
    if shear_penalty < 0:
        raise ValueError(f"shear_penalty = {shear_penalty} must be >= 0")
    mat = FDemMat(young=young, poisson=poisson, density=density, damping=damping, normalPenalty=normal_penalty,
                  shearPenalty=shear_penalty, friction=friction, planeStress=bool(plane_stress), label=label)
    O.materials.append(mat)
    return mat


def _next_body_index():
    try:
        k = int(O.tags[_NEXT_BODY_TAG])
    except KeyError:
        k = 0
    if k >= MAX_BODIES:
        raise ValueError(f"too many discrete bodies ({k}); the collider mask holds at most {MAX_BODIES}")
    O.tags[_NEXT_BODY_TAG] = str(k + 1)
    return k


CONTACT_ELEMENTS = ("all", "boundary")


CORES = ("bodies", "arrays")


def add_body(mesh, material, velocity=(0.0, 0.0), fixed=False, allow_disconnected=False, fracture=None,
             contact_elements="all", core="arrays"):
    """Add a deformable discrete body meshed by ``mesh`` (an :class:`fdem.mesh.Mesh` or any object
    with ``nodes`` (N x 2) and counter-clockwise ``triangles`` (M x 3)).

    Every node gets the lumped mass rho A0/3 from each adjacent triangle (2D: z and rotations
    blocked). ``velocity`` is the initial velocity of every node; ``fixed=True`` blocks all nodes.
    The mesh must be conforming (:meth:`fdem.mesh.Mesh.check_conforming`: no coincident or hanging
    nodes); ValueError otherwise, naming the nodes. It must also be one region of triangles sharing
    edges (:meth:`fdem.mesh.Mesh.check_connected`), unless ``allow_disconnected``: separate parts of
    one body never contact each other. The mesh's ``node_sets`` become the body's (``nodes_on``).
    ``fracture``: the joint law (:func:`fdem.joints`) of a fracturable body, whose triangles get their
    own nodes and a cohesive joint on every interior edge (see :mod:`fdem.fracture`); a node set then
    holds every copy of its nodes.

    ``core``: how the body is held. 'arrays' (default): one YADE body whose :class:`FDemMesh` holds
    the nodes and elements as arrays, stepped by :class:`FDemMeshStep`, its joints (``fracture``) by
    :class:`FDemMeshJoints`; returns an :class:`fdem.arrays.ArrayBody` (node ids are the body's node
    indices). 'bodies': the former core, a YADE body per node (:class:`FDemNode`) and per triangle
    (:class:`FDemTriangle`), returning a :class:`DiscreteBody`; kept until every test reads the
    arrays, then removed.

    ``contact_elements``: which triangles take part in collision detection. 'all' (default): every
    one. 'boundary' (a body without ``fracture`` only): those with a node on the mesh boundary; the
    others take no part in the contact's broad phase (arrays: :attr:`FDemMesh.elementContact`, saved
    with the scene; node bodies: no collider bound), so they make no candidate pairs and cost
    nothing. Exact while no other body reaches past the boundary layer.
    """
    register_material(material)
    vx = _finite_number("velocity[0]", velocity[0])
    vy = _finite_number("velocity[1]", velocity[1])
    if contact_elements not in CONTACT_ELEMENTS:
        raise ValueError(f"contact_elements = {contact_elements!r} must be one of {CONTACT_ELEMENTS}")
    if core not in CORES:
        raise ValueError(f"core = {core!r} must be one of {CORES}")
    _require_one_core_in_contact(core)
    if contact_elements == "boundary" and fracture is not None:
        raise ValueError("contact_elements = 'boundary' needs a body without fracture: a crack makes interior "
                         "triangles boundary ones")
    mesh = Mesh(mesh.nodes, mesh.triangles, getattr(mesh, "node_sets", None))  # validates the arrays
    mesh.check_conforming()  # duplicate or hanging nodes would let the body fall apart
    if not allow_disconnected:
        mesh.check_connected()
    nodes, tris, areas = mesh.nodes, mesh.triangles, mesh.areas()
    if fracture is not None:  # after the mesh checks, which reject the coincident nodes made here
        from . import fracture as _fracture
        _fracture.require_joint_law(fracture)
        nodes, tris = _fracture.separate_triangles(nodes, tris)
    k = _next_body_index()

    lumped = lumped_masses(nodes, tris, material.density * areas)

    # node i of the mesh is node copies[i] of the body (a fracturable body has several copies of it)
    copies = [[i] for i in range(len(mesh.nodes))]
    if fracture is not None:
        copies = [[] for _ in range(len(mesh.nodes))]
        for j, i in enumerate(mesh.triangles.ravel()):  # separate_triangles: node 3 t + c is triangles[t, c]
            copies[i].append(j)
    touchable = None  # every triangle
    if contact_elements == "boundary":
        touchable = np.isin(tris, mesh.boundary_edges()).any(axis=1)
    if core == "arrays":
        from . import arrays
        body = arrays.build(k, nodes, tris, lumped, material, (vx, vy), fixed, fracture, mesh.triangles,
                            in_contact=touchable)
        body.node_sets = {name: [j for i in ids for j in copies[i]] for name, ids in mesh.node_sets.items()}
        return body

    node_bodies = []
    for (x, y), m in zip(nodes, lumped):
        b = Body(shape=FDemNode(), material=material, groupMask=NODE_MASK)
        b.state.pos = Vector3(x, y, 0)
        b.state.mass = m
        b.state.vel = Vector3(vx, vy, 0) if not fixed else Vector3(0, 0, 0)
        b.state.blockedDOFs = "xyzXYZ" if fixed else "zXYZ"
        node_bodies.append(b)
    node_ids = [int(i) for i in O.bodies.append(node_bodies)]

    # A fracturable body's triangles lack the self bit: they meet each other once their joints break.
    mask = (ELEMENT_MASK | (k << 2)) if fracture is not None else (ELEMENT_MASK | SELF_MASK | (k << 2))
    if touchable is None:
        touchable = np.ones(len(tris), dtype=bool)
    tri_bodies = []
    for t, bounded in zip(tris, touchable):
        ref = [Vector2(*nodes[i]) for i in t]
        shape = FDemTriangle(nodes=[node_bodies[i] for i in t], refNodes=ref, discreteBody=k)
        b = Body(shape=shape, material=material, groupMask=mask)
        c = nodes[t].mean(axis=0)
        b.state.pos = Vector3(c[0], c[1], 0)
        b.state.mass = 0
        b.state.blockedDOFs = "xyzXYZ"
        b.bounded = bool(bounded)
        tri_bodies.append(b)
    tri_ids = [int(i) for i in O.bodies.append(tri_bodies)]
    body = DiscreteBody(k, node_ids, tri_ids, nodes, tris, material)
    body.node_sets = {name: [node_ids[j] for i in ids for j in copies[i]] for name, ids in mesh.node_sets.items()}
    if fracture is not None:
        _fracture.add_joints(body, mesh.triangles, fracture)
    return body


def register_material(material):
    """Check ``material`` (an :class:`FDemMat`) and register it in the scene (ValueError otherwise)."""
    if not isinstance(material, FDemMat):
        raise ValueError(f"material must be an FDemMat (see fdem.material), not {type(material).__name__}")
    material.validate()
    if material.id < 0:
        O.materials.append(material)
    _preflight.remember_material(material)  # fdem.run refuses a density changed after this


def lumped_masses(nodes, triangles, masses):
    """Per node, a third of the mass (``masses``, per triangle) of every triangle at it; ValueError
    naming a node that belongs to no triangle."""
    lumped = np.zeros(len(nodes))
    np.add.at(lumped, np.asarray(triangles).ravel(), np.repeat(np.asarray(masses) / 3, 3))
    if np.any(lumped == 0):
        raise ValueError(f"mesh node {int(np.flatnonzero(lumped == 0)[0])} belongs to no triangle")
    return lumped


def _require_one_core_in_contact(core):
    """ValueError if a body of ``core`` would share a scene that has contact engines with bodies of the
    other core (the two cores do not touch each other)."""
    from yade.wrapper import FDemMesh, FDemMeshContact, InteractionLoop
    laws = [type(f).__name__ for e in O.engines if isinstance(e, InteractionLoop) for f in e.lawDispatcher.functors
            if type(f).__name__.startswith("Law2_FDem")]
    contact = bool(laws) or any(isinstance(e, FDemMeshContact) for e in O.engines)
    if not contact:
        return
    other = "bodies" if core == "arrays" else "arrays"
    held = any(isinstance(b.shape, FDemMesh) for b in O.bodies) if other == "arrays" else \
        any(isinstance(b.shape, FDemTriangle) for b in O.bodies)
    if held:
        raise ValueError(f"core = {core!r}: the scene has contact and bodies of core = {other!r}; bodies of the two cores "
                         "do not touch each other: build every body with one core")


def _munjiza_contact():
    """Whether O.engines holds Munjiza's contact law (whose interactions have no overlap record)."""
    from yade.wrapper import InteractionLoop, Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza
    return any(isinstance(f, Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza)
               for e in O.engines if isinstance(e, InteractionLoop) for f in e.lawDispatcher.functors)


class DiscreteBody(LumpedNodes):  # follows fdem.body.Body
    """Handle on one deformable body of the scene: its node and triangle body ids (lists of plain
    ints, which YADE's containers take: ``O.bodies[body.node_ids[0]]``) and diagnostics.

    Velocities are the integrator's (leapfrog half-step) values; :func:`fdem.energy` gives the
    whole-step energy ledger of the scene.
    """

    def __init__(self, index, node_ids, triangle_ids, reference_nodes, triangles, material):
        self.index = index
        self.node_ids = node_ids
        self.triangle_ids = triangle_ids
        self.reference_nodes = reference_nodes
        self.triangles = triangles
        self.material = material
        self._triangle_set = frozenset(int(i) for i in triangle_ids)
        self.node_sets = {}  # name -> node ids, from the mesh's node sets (add_body)

    def __repr__(self):
        return f"<fdem.DiscreteBody {self.index}: {len(self.node_ids)} nodes, {len(self.triangle_ids)} triangles>"

    def _states(self, ids=None):
        return [O.bodies[int(i)].state for i in (self.node_ids if ids is None else ids)]  # int(): numpy ids too

    def cracks(self):
        """The broken joints of a fracturable body (see :func:`fdem.fracture.cracks`)."""
        from . import fracture
        return fracture.cracks(self)

    def joints(self):
        """The state of every joint of a fracturable body (see :func:`fdem.fracture.joint_states`)."""
        from . import fracture
        return fracture.joint_states(self)

    def masses(self):
        return np.array([s.mass for s in self._states()])

    def positions(self):
        """Current node positions (N x 2) [m]."""
        return np.array([(s.pos[0], s.pos[1]) for s in self._states()])

    def velocities(self):
        """Node velocities (N x 2) [m/s]."""
        return np.array([(s.vel[0], s.vel[1]) for s in self._states()])

    def strain_energy(self):
        """Strain energy of the body's elements at the last step [J/m]."""
        return float(sum(O.bodies[int(i)].shape.strainEnergy for i in self.triangle_ids))

    def stresses(self):
        """Cauchy stress of every element (M x 2 x 2) at the last step [Pa]."""
        return np.array([[[s[0][0], s[0][1]], [s[1][0], s[1][1]]]
                         for s in (O.bodies[int(i)].shape.stress for i in self.triangle_ids)])

    def contacts_with(self, other=None):
        """The real contact interactions between this body's triangles and ``other``'s (a
        :class:`DiscreteBody`; None: any other body's), as pairs (interaction, sign): sign times
        ``interaction.phys.normalForce`` (or ``shearForce``) is the force on this body, since YADE's
        contact physics holds the force on the interaction's body 2."""
        mine = self._triangle_set
        theirs = None if other is None else other._triangle_set
        for I in O.interactions:
            if not I.isReal:
                continue
            if I.id2 in mine and I.id1 not in mine:
                sign, partner = 1.0, I.id1
            elif I.id1 in mine and I.id2 not in mine:
                sign, partner = -1.0, I.id2
            else:
                continue
            if theirs is None or partner in theirs:
                yield I, sign

    def contact_force(self, other=None):
        """Total contact force, normal + shear, of ``other`` (None: every other body) on this body
        (2,) [N/m]."""
        f = np.zeros(2)
        for I, sign in self.contacts_with(other):
            g = I.phys.normalForce + I.phys.shearForce
            f += sign * np.array([g[0], g[1]])
        return f

    def contact_pairs(self, other):
        """The element pairs of this body and ``other`` (a :class:`DiscreteBody`) in contact at the
        last step, one row each, from their interactions: a dict of numpy arrays as
        :func:`fdem.body.pair_table` describes (element indices into ``triangles``; forces of
        ``other`` on this body; with the energy-conserving contact, the overlap's area, gradient,
        contact point and sliding flag)."""
        index = {int(t): k for k, t in enumerate(self.triangle_ids)}
        theirs = {int(t): k for k, t in enumerate(other.triangle_ids)}
        rows = [(I, sign > 0) for I, sign in self.contacts_with(other)]
        mine = [index[I.id2 if is2 else I.id1] for I, is2 in rows]
        partner = [theirs[I.id1 if is2 else I.id2] for I, is2 in rows]
        normal = [tuple(I.phys.normalForce)[:2] for I, _ in rows]
        shear = [tuple(I.phys.shearForce)[:2] for I, _ in rows]
        overlap = {}
        if not _munjiza_contact():  # the energy-conserving contact's geometry and sliding flag
            overlap = dict(area=[I.geom.area for I, _ in rows], gradient=[tuple(I.geom.gradient)[:2] for I, _ in rows],
                           point=[tuple(I.geom.contactPoint)[:2] for I, _ in rows],
                           sliding=[bool(I.phys.sliding) for I, _ in rows])
        return pair_table(mine, partner, normal, shear, [is2 for _, is2 in rows], **overlap)

    @property
    def joint_count(self):
        """Number of cohesive joints (0 unless the body is fracturable)."""
        return len(getattr(self, "joint_ids", []))

    def forces(self, nodes=None):
        """The last step's total force on each of ``nodes`` (node ids; default all) in ``O.forces``,
        gravity excluded (len x 2) [N/m]."""
        ids = self.node_ids if nodes is None else nodes
        return np.array([tuple(O.forces.f(int(i)))[:2] for i in ids]).reshape(-1, 2)

    def resultant_force(self):
        """Total force (2,) on the body's nodes in ``O.forces`` after the last step, gravity (added
        by the integrator) excluded [N/m]: the internal elastic and viscous forces cancel, so it is
        the contact force (equal to :meth:`contact_force` to round-off)."""
        f = np.zeros(2)
        for i in self.node_ids:
            v = O.forces.f(i)
            f += (v[0], v[1])
        return f

    @property
    def fixed(self):
        """True when every node is held in x and y."""
        return all({"x", "y"} <= set(s.blockedDOFs) for s in self._states())

    def nodes_where(self, condition):
        """Ids (a list of ints) of the nodes whose reference position satisfies ``condition(x, y)``
        (numpy-vectorised)."""
        x, y = self.reference_nodes[:, 0], self.reference_nodes[:, 1]
        return [i for i, keep in zip(self.node_ids, np.asarray(condition(x, y), dtype=bool)) if keep]

    def nodes_on(self, name):
        """Ids (a list of ints) of the nodes of the named node set (a gmsh physical curve or point
        on this body, :func:`fdem.mesh.read_groups`); ValueError naming the body's sets otherwise."""
        if name not in self.node_sets:
            raise ValueError(f"{self!r} has no node set {name!r}; its node sets: "
                             f"{', '.join(map(repr, self.node_sets)) or 'none'}")
        return list(self.node_sets[name])

    def set_velocity(self, velocity, nodes=None, axes="xy"):
        """Prescribe a constant velocity on ``nodes`` (ids; default all): the DOFs in ``axes`` are
        blocked and keep the given velocity components."""
        if axes not in ("x", "y", "xy"):
            raise ValueError(f"axes = {axes!r}: use 'x', 'y' or 'xy'")
        v = (_finite_number("velocity[0]", velocity[0]), _finite_number("velocity[1]", velocity[1]))
        for s in self._states(nodes):
            vel = s.vel
            if "x" in axes:
                vel[0] = v[0]
            if "y" in axes:
                vel[1] = v[1]
            s.vel = vel
            s.blockedDOFs = axes + "zXYZ"

    def set_velocities(self, velocities):
        """Set every node's velocity (N x 2) [m/s], prescribed DOFs included (their held value)."""
        v = np.asarray(velocities, dtype=float)
        if v.shape != (len(self.node_ids), 2) or not np.isfinite(v).all():
            raise ValueError(f"{self!r}: velocities must be {len(self.node_ids)} x 2 finite values, not {v.shape}")
        for s, (vx, vy) in zip(self._states(), v):
            s.vel = Vector3(vx, vy, 0)

    def fix(self, nodes=None):
        """Hold ``nodes`` (default all) in place."""
        self.set_velocity((0.0, 0.0), nodes)

    def release(self, nodes=None):
        """Free the in-plane DOFs of ``nodes`` (default all)."""
        for s in self._states(nodes):
            s.blockedDOFs = "zXYZ"


def bodies():
    """Indices of the discrete bodies in the scene (from the elements' ``discreteBody``)."""
    return sorted({b.shape.discreteBody for b in O.bodies if isinstance(b.shape, FDemTriangle)})
