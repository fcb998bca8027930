# SPDX-License-Identifier: GPL-2.0-or-later
"""The named physical groups of a gmsh file read by meshio, for :func:`fdem.mesh.read_groups`:
the triangles of every physical surface and the nodes of every physical curve and point, all over
the file's point numbering. Both of meshio's gmsh readers are handled: format 4.1 lists the
members of each name in ``cell_sets`` (an entity may be in several groups), format 2.2 tags every
element with one physical number in ``cell_data['gmsh:physical']`` (gmsh writes an element once
per group)."""

import numpy as np

#: Linear cell types by dimension of the physical group they can belong to.
CELL_TYPE = {0: "vertex", 1: "line", 2: "triangle"}
KIND = {0: "point", 1: "curve", 2: "surface"}


def groups(m, path):
    """``({surface name: (T, 3) triangles}, {curve or point name: node indices})`` of the meshio
    mesh ``m`` read from ``path``, in the file's order of names; two empty dicts when it names no
    group. ValueError for an unnamed physical group (its elements would be lost) or a named
    surface, curve or point without linear cells."""
    names = {name: (int(v[0]), int(v[1])) for name, v in m.field_data.items()}
    _check_named(m, names, path)
    in_sets = any(name in m.cell_sets for name in names)  # format 4.1
    physical = m.cell_data.get("gmsh:physical")
    surfaces, node_sets = {}, {}
    for name, (tag, dim) in names.items():
        if dim not in CELL_TYPE:
            continue  # volumes: none in 2D
        parts = []
        for k, block in enumerate(m.cells):
            if block.type != CELL_TYPE[dim]:
                continue
            rows = m.cell_sets[name][k] if in_sets else np.flatnonzero(physical[k] == tag)
            parts.append(np.asarray(block.data)[np.asarray(rows, dtype=np.int64)])
        cells = np.concatenate(parts).astype(np.int64) if parts else np.zeros((0, dim + 1), np.int64)
        if not len(cells):
            raise ValueError(f"{path}: physical {KIND[dim]} {name!r} has no {CELL_TYPE[dim]} cells "
                             f"(higher-order elements are not read: mesh with order 1)")
        if dim == 2:
            surfaces[name] = cells
        else:
            node_sets[name] = np.unique(cells)
    return surfaces, node_sets


def _check_named(m, names, path):
    """ValueError for a physical number on cells of a dimension that no name carries."""
    named = {(tag, dim) for tag, dim in names.values()}
    for block, tags in zip(m.cells, m.cell_data.get("gmsh:physical", ())):
        dim = next((d for d, t in CELL_TYPE.items() if t == block.type), None)
        unnamed = sorted({int(t) for t in np.unique(tags) if t > 0 and (int(t), dim) not in named})
        if dim is not None and unnamed:
            raise ValueError(f"{path}: physical {KIND[dim]} {unnamed[0]} has no name; name it in gmsh, e.g. "
                             f"Physical {KIND[dim].capitalize()}(\"rock\", {unnamed[0]}) = {{...}};")
