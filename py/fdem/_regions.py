# SPDX-License-Identifier: GPL-2.0-or-later
"""The connected regions of a triangle mesh, for :meth:`fdem.mesh.Mesh.regions`: two triangles are
connected when they share an edge (two nodes); triangles touching only at a vertex are not, since a
single node holds no moment and the body would hinge or fall apart there."""

import numpy as np


def edge_regions(triangles, node_count):
    """Region label of every triangle, shape (M,): 0, 1, ... in the order of each region's first
    triangle. Triangles are linked through their shared undirected edges, and the labels are
    propagated (minimum label, then pointer jumping) until no link joins two labels."""
    m = len(triangles)
    half = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    n = np.int64(node_count)
    key = np.minimum(half[:, 0], half[:, 1]) * n + np.maximum(half[:, 0], half[:, 1])
    order = np.argsort(key, kind="stable")
    same = np.flatnonzero(key[order][1:] == key[order][:-1])
    links = np.column_stack([order[same] % m, order[same + 1] % m])
    label = np.arange(m)
    while len(links):
        a, b = label[links[:, 0]], label[links[:, 1]]
        if (a == b).all():
            break
        low = np.minimum(a, b)
        np.minimum.at(label, links[:, 0], low)
        np.minimum.at(label, links[:, 1], low)
        np.minimum.at(label, a, low)  # the roots too, so that whole regions relabel at once
        np.minimum.at(label, b, low)
        while True:  # pointer jumping: every label to its root
            nxt = label[label]
            if (nxt == label).all():
                break
            label = nxt
    _, first, inverse = np.unique(label, return_index=True, return_inverse=True)
    rank = np.empty(len(first), np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    return rank[inverse.reshape(-1)]
