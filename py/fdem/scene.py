"""Building FDEM scenes: materials and discrete deformable bodies."""
import numpy as np
from yade import O
from yade.wrapper import FDemMat, FDemMesh

from . import _preflight
from . import arrays
from ._engine_scheme import ELEMENT_MASK, NEWTON_MASK  # noqa: F401 (the scheme of fdem.scene)
from ._numbers import finite_number as _finite_number
from .mesh import Mesh

_NEXT_BODY_TAG = "fdem.nextBody"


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
    O.tags[_NEXT_BODY_TAG] = str(k + 1)
    return k


CONTACT_ELEMENTS = ("all", "boundary")


def node_copies(triangles, node_count):
    """For a fracturable body (:func:`fdem.fracture.separate_triangles`: its node 3 t + c is the
    mesh's node triangles[t, c]): the function giving, for mesh nodes ``ids``, their body nodes as a
    list, node by node in the order of ``ids``, each node's copies in increasing order."""
    source = np.asarray(triangles).ravel()
    order = np.argsort(source, kind="stable")  # the copies, mesh node by mesh node
    bounds = np.searchsorted(source[order], np.arange(node_count + 1))

    def copies(ids):
        ids = np.asarray(ids, dtype=int)
        first, count = bounds[ids], bounds[ids + 1] - bounds[ids]
        within = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        return order[np.repeat(first, count) + within].tolist()
    return copies


def add_body(mesh, material, velocity=(0.0, 0.0), fixed=False, allow_disconnected=False, fracture=None,
             contact_elements="all"):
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

    The body is one YADE body whose :class:`FDemMesh` holds the nodes and elements as arrays, stepped
    by :class:`FDemMeshStep`, its joints (``fracture``) by :class:`FDemMeshJoints`; returns an
    :class:`fdem.arrays.ArrayBody` (node ids are the body's node indices).

    ``contact_elements``: which triangles take part in collision detection. 'all' (default): every
    one. 'boundary' (a body without ``fracture`` only): those with a node on the mesh boundary; the
    others take no part in the contact's broad phase (:attr:`FDemMesh.elementContact`, saved with
    the scene), so they make no candidate pairs and cost nothing. Exact while no other body reaches
    past the boundary layer.
    """
    register_material(material)
    vx = _finite_number("velocity[0]", velocity[0])
    vy = _finite_number("velocity[1]", velocity[1])
    if contact_elements not in CONTACT_ELEMENTS:
        raise ValueError(f"contact_elements = {contact_elements!r} must be one of {CONTACT_ELEMENTS}")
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

    touchable = None  # every triangle
    if contact_elements == "boundary":
        touchable = np.isin(tris, mesh.boundary_edges()).any(axis=1)
    body = arrays.build(k, nodes, tris, lumped, material, (vx, vy), fixed, fracture, mesh.triangles,
                        in_contact=touchable)
    copies = node_copies(mesh.triangles, len(mesh.nodes)) if fracture is not None else None
    body.node_sets = {name: (np.asarray(ids, dtype=int).tolist() if copies is None else copies(ids)) for name, ids in mesh.node_sets.items()}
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


def bodies():
    """Indices of the discrete bodies in the scene (the meshes' ``discreteBody``)."""
    return sorted({b.shape.discreteBody for b in O.bodies if isinstance(b.shape, FDemMesh)})
