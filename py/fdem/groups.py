# SPDX-License-Identifier: GPL-2.0-or-later
"""Scenes of many bodies: :func:`add_bodies` adds the meshes of :func:`fdem.mesh.read_groups`
(one per gmsh physical surface) as discrete bodies, with a material per name and the fixed parts
by name; :func:`add_group` holds many bodies (a pile of blocks, a slope's rocks) in one YADE body
(one :class:`FDemMesh`)."""
import numpy as np

from .mesh import Mesh
from .scene import FDemMat, _next_body_index, add_body, lumped_masses, register_material

SPLITS = ("surface", "region")


def add_bodies(meshes, materials, fixed=(), velocities=None, split="surface"):
    """Add every mesh of ``meshes`` ({name: Mesh}, e.g. :func:`fdem.mesh.read_groups`) as a body.

    Parameters
    ----------
    meshes : mapping of str to Mesh
        The parts by name; their node sets become the bodies' (:meth:`fdem.arrays.ArrayBody.nodes_on`).
    materials : FDemMat or mapping of str to FDemMat
        One material for all, or one per name (every name needs one).
    fixed : iterable of str
        Names of the parts whose nodes are all held (a single name may be given as a string).
    velocities : mapping of str to (vx, vy), optional
        Initial velocities by name [m/s]; the others start at rest.
    split : {'surface', 'region'}
        'surface': one body per name, which must be one region (triangles sharing edges; touching
        at a vertex is not connected). 'region': one body per region, named ``'name/k'``,
        k = 0, 1, ... in the order of the regions' first triangles (``'name/0'`` when it is one).

    Returns
    -------
    dict of str to fdem.arrays.ArrayBody
        In the order of ``meshes`` (and of the regions).

    Raises
    ------
    ValueError
        Naming the part, for a name in ``materials``, ``fixed`` or ``velocities`` that is not
        in ``meshes``, a part without material, an unknown ``split``, or (split='surface') a part
        of several regions; and as :func:`fdem.add_body` for a mesh that is not conforming.
    """
    if split not in SPLITS:
        raise ValueError(f"split = {split!r}: use one of {SPLITS}")
    meshes = dict(meshes)
    fixed = {fixed} if isinstance(fixed, str) else set(fixed)
    velocities = dict(velocities or {})
    if not isinstance(materials, FDemMat):
        materials = dict(materials)
        _known("materials", materials, meshes)
        missing = [name for name in meshes if name not in materials]
        if missing:
            raise ValueError(f"materials: no material for part {missing[0]!r} (parts: {', '.join(map(repr, meshes))})")
    _known("fixed", fixed, meshes)
    _known("velocities", velocities, meshes)
    pieces = []  # (name, label, mesh), all checked before any body is added: an error leaves the scene as it was
    for name, mesh in meshes.items():
        mesh = Mesh(mesh.nodes, mesh.triangles, getattr(mesh, "node_sets", None))
        try:
            mesh.check_conforming()
            if split == "surface":
                mesh.check_connected()
        except ValueError as err:
            raise ValueError(f"part {name!r}: {err}") from None
        regions = [mesh] if split == "surface" else mesh.split_regions()
        pieces += [(name, name if split == "surface" else f"{name}/{k}", part) for k, part in enumerate(regions)]
    bodies = {}
    for name, label, mesh in pieces:
        mat = materials if isinstance(materials, FDemMat) else materials[name]
        bodies[label] = add_body(mesh, mat, velocity=velocities.get(name, (0.0, 0.0)), fixed=name in fixed)
    return bodies


def _known(argument, names, meshes):
    unknown = [name for name in names if name not in meshes]
    if unknown:
        raise ValueError(f"{argument}: {unknown[0]!r} is not a part (parts: {', '.join(map(repr, meshes))})")


def add_group(meshes, material, velocities=None, fixed=False, fracture=None):
    """Add the deformable bodies meshed by ``meshes`` as the pieces of one YADE body of the array
    core (an :class:`FDemMesh`): every piece its own nodes and elements, as :func:`fdem.add_body`
    would give it, pieces meeting each other through :class:`FDemMeshContact` as separate bodies do,
    the elements of one piece never. One body for a whole pile or slope costs the collider and the
    engines one entry instead of one per piece; its broad phase inside is the Verlet list of the
    array core.

    Parameters
    ----------
    meshes : sequence of Mesh
        The pieces, each conforming and one region (as :func:`fdem.add_body` checks); pieces may
        touch or overlap each other.
    material : FDemMat
        The material of every piece.
    velocities : (vx, vy) or sequence of them, optional
        The initial velocity of every piece, or one per piece [m/s]; default at rest.
    fixed : bool
        Hold every node.
    fracture : optional
        The joint law (:func:`fdem.joints`) of pieces that may crack: a joint on every interior edge
        of each piece, the rules of :mod:`fdem.fracture` inside it.

    Returns
    -------
    fdem.arrays.ArrayGroup
        Node and element indices of the pieces in their order; ``piece_*`` diagnostics per piece.

    Raises
    ------
    ValueError
        Naming the piece, for a mesh that is not conforming or not one region, a velocity that is
        not finite or a count of velocities other than the pieces'; as :func:`fdem.add_body` for
        the material.
    """
    from . import arrays
    register_material(material)
    pieces = [Mesh(m.nodes, m.triangles) for m in meshes]
    if not pieces:
        raise ValueError("meshes: a group needs at least one piece")
    node_counts = np.array([len(m.nodes) for m in pieces])
    nodes = np.vstack([m.nodes for m in pieces])
    triangles = np.vstack([m.triangles + o for m, o in zip(pieces, np.cumsum(node_counts) - node_counts)])
    element_piece = np.repeat(np.arange(len(pieces)), [len(m.triangles) for m in pieces])
    _check_pieces(pieces, nodes, triangles, np.repeat(np.arange(len(pieces)), node_counts), element_piece)
    v = np.zeros((len(pieces), 2)) if velocities is None else np.asarray(velocities, dtype=np.float64)
    if v.shape == (2,):
        v = np.tile(v, (len(pieces), 1))
    if v.shape != (len(pieces), 2):
        raise ValueError(f"velocities: one (vx, vy) or one per piece ({len(pieces)} x 2), not an array of shape {v.shape}")
    bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
    if len(bad):
        raise ValueError(f"velocities: piece {int(bad[0])} has the velocity {tuple(v[bad[0]])}, not finite")
    areas = np.concatenate([m.areas() for m in pieces])
    node_velocity = np.repeat(v, node_counts, axis=0)
    mesh_triangles = triangles
    if fracture is not None:
        from . import fracture as _fracture
        _fracture.require_joint_law(fracture)
        node_velocity = node_velocity[triangles.ravel()]
        nodes, triangles = _fracture.separate_triangles(nodes, triangles)
    lumped = lumped_masses(nodes, triangles, material.density * areas)
    return arrays.build(_next_body_index(), nodes, triangles, lumped, material, node_velocity, fixed, fracture,
                        mesh_triangles, pieces=element_piece)


def _check_pieces(pieces, nodes, triangles, node_piece, element_piece):
    """ValueError naming the first piece that is not conforming or not one region (as
    :func:`fdem.add_body` checks a body); ``nodes``, ``triangles``: the pieces' together, with each
    node's and element's piece. All pieces are checked at once, laid apart on a grid so that none can
    meet another, with the smallest piece's tolerance; only where that finds something are they
    checked one by one, each with its own (the message then names the piece and its nodes)."""
    from ._conformity import default_tolerance
    lo = np.array([m.nodes.min(axis=0) for m in pieces])
    cell = 2 * np.array([np.ptp(m.nodes, axis=0) for m in pieces]).max() + 1e-300
    side = int(np.ceil(np.sqrt(len(pieces))))
    slot = cell * np.stack([np.arange(len(pieces)) % side, np.arange(len(pieces)) // side], axis=1)
    laid = Mesh(nodes + (slot - lo)[node_piece], triangles)
    regions = laid.regions()
    try:
        laid.check_conforming(tolerance=min(default_tolerance(m.nodes) for m in pieces))
        # one region per piece: the labels run over the pieces in order, so label == piece
        if (regions == element_piece).all():
            return
    except ValueError:
        pass
    for k, m in enumerate(pieces):
        try:
            m.check_conforming()
            m.check_connected()
        except ValueError as err:
            raise ValueError(f"piece {k}: {err}") from None
