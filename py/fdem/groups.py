# SPDX-License-Identifier: GPL-2.0-or-later
"""Scenes from named parts: :func:`add_bodies` adds the meshes of :func:`fdem.mesh.read_groups`
(one per gmsh physical surface) as discrete bodies, with a material per name and the fixed parts
by name."""

from .mesh import Mesh
from .scene import FDemMat, add_body

SPLITS = ("surface", "region")


def add_bodies(meshes, materials, fixed=(), velocities=None, split="surface"):
    """Add every mesh of ``meshes`` ({name: Mesh}, e.g. :func:`fdem.mesh.read_groups`) as a body.

    Parameters
    ----------
    meshes : mapping of str to Mesh
        The parts by name; their node sets become the bodies' (:meth:`DiscreteBody.nodes_on`).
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
    dict of str to DiscreteBody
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
