# SPDX-License-Identifier: GPL-2.0-or-later
"""Depth data of a body's mesh for the overlap-integrated depth contact
(``fdem.engines(potential='depth')``, :attr:`FDemMeshContact.potential`; doc/notes/depth_potential.md),
computed by :func:`fdem.engines` from the reference mesh of every body in the scene and stored in
its :class:`FDemMesh` (per element and per node, :func:`set_mesh_depth_data`; saved with the scene).
Bodies added after ``fdem.engines`` have none (:class:`FDemMeshContact` raises on meeting them).

Per triangle: which edges are free (an edge of one triangle of the mesh: the body's boundary), per
node its two boundary neighbours (the node the boundary arrives from and the one it leaves to,
the body on its left), its vertex kind from the reference turn of the boundary there
(kernels/DepthField.hpp: 1 line where the boundary is straight, |sin| <= 1e-12; 2 reflex for a
right turn; 3 convex corner for a left turn; 0 not on the boundary), and the reference nodal
depths (the distance to the nearest free edge; it never exceeds the body's in-radius, half its
thickness, which bounds it: no further cap). The law recomputes the normals every step from the
neighbours' current positions; the free boundary itself is fixed, so a fracturable body (whose
boundary grows with its cracks) is refused.
"""
import numpy as np

STRAIGHT = 1e-12  # |sin| of the boundary turn below which a vertex is of the line kind


class NoDepthData(ValueError):
    """The mesh's boundary cannot be described for the depth contact (the reason in the message)."""


def mesh_depth_data(nodes, tris):
    """(free (M, 3) bool, neighbours (N, 2) int (-1: not on the boundary), kind (N,) int,
    depth (N,) float [m]) of the mesh (nodes (N, 2), counter-clockwise triangles (M, 3)).
    NoDepthData for a pinch vertex (a node where the boundary passes twice)."""
    nodes, tris = np.asarray(nodes, float), np.asarray(tris, int)
    half = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])  # row k*M + t: edge k of t
    key = np.sort(half, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    free_half = counts[inverse.ravel()] == 1
    M, N = len(tris), len(nodes)
    free = free_half.reshape(3, M).T.copy()
    neighbours = -np.ones((N, 2), int)
    for a, b in half[free_half]:
        if neighbours[a, 1] >= 0 or neighbours[b, 0] >= 0:
            raise NoDepthData(f"node {int(a if neighbours[a, 1] >= 0 else b)} is a pinch vertex (the boundary passes it twice); "
                              "the depth contact needs a boundary that is a simple closed curve at every node")
        neighbours[a, 1] = b
        neighbours[b, 0] = a
    kind = np.zeros(N, int)
    on = neighbours[:, 0] >= 0
    e_in = nodes[on] - nodes[neighbours[on, 0]]
    e_out = nodes[neighbours[on, 1]] - nodes[on]
    turn = (e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]) / (np.linalg.norm(e_in, axis=1) * np.linalg.norm(e_out, axis=1))
    kind[on] = np.where(turn < -STRAIGHT, 2, np.where(turn > STRAIGHT, 3, 1))
    a, b = half[free_half, 0], half[free_half, 1]
    pa, d = nodes[a], nodes[b] - nodes[a]
    depth = np.empty(N)
    dd = np.einsum("ij,ij->i", d, d)
    for start in range(0, N, 256):  # the distance to the nearest free edge, in blocks of nodes
        p = nodes[start:start + 256, None, :]
        t = np.clip(np.einsum("nij,ij->ni", p - pa, d) / dd, 0, 1)
        depth[start:start + 256] = np.sqrt(((pa + t[..., None] * d - p) ** 2).sum(-1)).min(1)
    depth[on] = 0.0
    return free, neighbours, kind, depth


def set_mesh_depth_data():
    """Give every mesh body (:class:`FDemMesh`) its depth data (``depthFreeEdges``,
    ``depthNeighbours``, ``depthKinds``, ``depthNodalDepths``), from its reference mesh, each piece
    of a group its own boundary (a node's depth is measured to its piece's free edges only).
    NoDepthData naming the body and piece whose mesh cannot be described."""
    from yade import O
    from yade.wrapper import FDemMesh
    for b in O.bodies:
        if b is None or not isinstance(b.shape, FDemMesh):
            continue
        m = b.shape
        nodes = np.frombuffer(m.getArray("refPos"), dtype=np.float64).reshape(-1, 2)
        tris = np.frombuffer(m.getArray("triangles"), dtype=np.int32).reshape(-1, 3)
        piece = np.frombuffer(m.getArray("elementPiece"), dtype=np.int32)
        free = np.zeros((len(tris), 3), bool)
        neighbours, kind, depth = -np.ones((len(nodes), 2), int), np.zeros(len(nodes), int), np.zeros(len(nodes))
        pieces = np.split(np.argsort(piece, kind="stable"), np.flatnonzero(np.diff(np.sort(piece))) + 1) if len(piece) \
            else [np.arange(len(tris))]
        for k, elements in enumerate(pieces):
            ids = np.unique(tris[elements])  # the piece's nodes (no node belongs to two pieces)
            local = np.searchsorted(ids, tris[elements])
            try:
                f, nb, kd, dp = mesh_depth_data(nodes[ids], local)
            except NoDepthData as e:
                where = f"piece {k} of " if len(piece) else ""
                raise NoDepthData(f"{where}mesh body #{b.id} (discrete body {m.discreteBody}): {e}") from None
            free[elements] = f
            neighbours[ids] = np.where(nb >= 0, ids[np.maximum(nb, 0)], -1)
            kind[ids], depth[ids] = kd, dp
        m.depthFreeEdges = [int(v) for v in free.astype(int) @ (1, 2, 4)]  # bit k: edge k
        m.depthNeighbours = [int(v) for v in neighbours.ravel()]
        m.depthKinds = [int(v) for v in kind]
        m.depthNodalDepths = [float(v) for v in depth]
