# Helpers of the depth-potential tests (test_depth_kernel.py): the depth descriptions (specs of
# _fdem_kernels.depth_contact) of every triangle of a mesh from its boundary, the potential of two
# meshes summed over all their element pairs with its nodal gradient, and the meshes of the flat
# punch tests. Not a test module.
#
# Conventions: a mesh is (nodes (N, 2), triangles (M, 3) counter-clockwise). Free edges are the
# edges of one triangle; oriented as in their triangle, they run along the boundary with the body
# on their left, outward normal R(e)/|e|, R(a) = (a_y, -a_x). A boundary node's kind (spec
# 'vertex', kernels/DepthField.hpp) follows the turn of the boundary there, e_in x e_out: a right
# turn is a reflex vertex (2: both edge normals, the kernel takes the larger line distance); a left
# turn a convex corner (3: both edge normals, the kernel adds the line of each one that is not an
# edge of the element; with corners=False the notes' rule instead, 1 with the averaged normal);
# straight on (|sin| <= 1e-12), 1 with the normalised sum of the two normals. Reference nodal
# depth: the distance of the node to the nearest free edge.
# SPDX-License-Identifier: GPL-2.0-or-later
import types

import numpy as np

import _fdem_kernels as K


def _perp(e):
    return np.array([e[1], -e[0]]) / np.linalg.norm(e)


def boundary_edges(tris):
    """(edge counts by sorted node pair, free edges as (start, end) along the boundary, the node each
    boundary node's free edge leaves to, the node its free edge arrives from)."""
    count = {}
    for t in tris:
        for k in range(3):
            key = tuple(sorted((t[k], t[(k + 1) % 3])))
            count[key] = count.get(key, 0) + 1
    free_dir = [(t[k], t[(k + 1) % 3]) for t in tris for k in range(3) if count[tuple(sorted((t[k], t[(k + 1) % 3])))] == 1]
    return count, free_dir, {a: b for a, b in free_dir}, {b: a for a, b in free_dir}


def mesh_specs(nodes, tris, corners=True, depths=None):
    """One spec dict per triangle, and per node its normals (N, 2, 2) and vertex kind (N,).
    depths: the reference nodal depths (default: those of these nodes)."""
    nodes, tris = np.asarray(nodes, float), np.asarray(tris, int)
    count, free_dir, out_edge, in_edge = boundary_edges(tris)
    N = len(nodes)
    normals = np.zeros((N, 2, 2))
    kind = np.ones(N, int)
    boundary = np.zeros(N, bool)
    for v in out_edge:
        boundary[v] = True
        e_in, e_out = nodes[v] - nodes[in_edge[v]], nodes[out_edge[v]] - nodes[v]
        n_in, n_out = _perp(e_in), _perp(e_out)
        turn = (e_in[0] * e_out[1] - e_in[1] * e_out[0]) / (np.linalg.norm(e_in) * np.linalg.norm(e_out))
        if turn < -1e-12:
            normals[v] = [n_in, n_out]
            kind[v] = 2
        elif turn > 1e-12 and corners:
            normals[v] = [n_in, n_out]
            kind[v] = 3
        else:
            s = n_in + n_out
            normals[v] = [s / np.linalg.norm(s), s / np.linalg.norm(s)]
    a = nodes[[e[0] for e in free_dir]]
    d = nodes[[e[1] for e in free_dir]] - a
    depth = np.empty(N)
    for i, p in enumerate(nodes):
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
        depth[i] = np.sqrt(((a + t[:, None] * d - p) ** 2).sum(1)).min()
    if depths is not None:
        depth = np.asarray(depths, float)
    specs = []
    for t in tris:
        specs.append({"free": [count[tuple(sorted((t[k], t[(k + 1) % 3])))] == 1 for k in range(3)],
                      "boundary": [bool(boundary[i]) for i in t], "normals": normals[t].copy(),
                      "vertex": [int(kind[i]) for i in t], "depths": depth[t].copy()})
    return specs, normals, kind


def normal_chain(nodes, tris, dn, corners=True):
    """The nodal gradient that the normals' dependence on the nodes adds, given d phi/dn (N, 2, 2) of
    a mesh-pair potential: what the caller of the kernel must add (doc/depth_potential.md). An edge
    normal n = R(e)/|e| changes by (I - n n^T) R(de)/|e|, so a term v.n gives zhat x w on the edge's
    end node and -zhat x w on its start node, w = (I - n n^T) v/|e|; the averaged normal
    n = s/|s|, s = n_in + n_out, passes (I - n n^T) v/|s| on to both edge normals."""
    nodes = np.asarray(nodes, float)
    _, _, out_edge, in_edge = boundary_edges(np.asarray(tris, int))
    _, normals, kind = mesh_specs(nodes, tris, corners)
    g = np.zeros_like(nodes)

    def through_edge(a, b, v):  # v . d n(edge a -> b)
        e = nodes[b] - nodes[a]
        n = _perp(e)
        w = (v - n * (n @ v)) / np.linalg.norm(e)
        zw = np.array([-w[1], w[0]])
        g[b] += zw
        g[a] -= zw

    for v in out_edge:
        u, x = in_edge[v], out_edge[v]
        if kind[v] in (2, 3):
            through_edge(u, v, dn[v, 0])
            through_edge(v, x, dn[v, 1])
        else:  # only normal 0 is used (kind 1); normal 1 is a copy the kernel ignores
            s = _perp(nodes[v] - nodes[u]) + _perp(nodes[x] - nodes[v])
            n = s / np.linalg.norm(s)
            w = (dn[v, 0] - n * (n @ dn[v, 0])) / np.linalg.norm(s)
            through_edge(u, v, w)
            through_edge(v, x, w)
    return g


def mesh_potential(mesh_a, mesh_b, P=1.0, wa=0.5, wb=0.5, corners=True, depths_a=None, depths_b=None, signature=None):
    """phi summed over all element pairs (triangle of a as contactor), its gradient with respect to
    the nodes of a and of b, and with respect to the node normals of a and of b (N, 2, 2), the
    normals held fixed (add normal_chain for the normals' dependence on the nodes). signature, a
    list: receives (i, j, parts, vertices) of every touching pair (a change marks a kink)."""
    (na, ta), (nb, tb) = mesh_a, mesh_b
    na, nb = np.asarray(na, float), np.asarray(nb, float)
    sa, _, _ = mesh_specs(na, ta, corners, depths_a)
    sb, _, _ = mesh_specs(nb, tb, corners, depths_b)
    lo_a, hi_a = na[ta].min(1), na[ta].max(1)
    lo_b, hi_b = nb[tb].min(1), nb[tb].max(1)
    phi = 0.0
    ga, gb = np.zeros_like(na), np.zeros_like(nb)
    dna, dnb = np.zeros((len(na), 2, 2)), np.zeros((len(nb), 2, 2))
    for i, t in enumerate(ta):
        near = np.nonzero(np.all(lo_b <= hi_a[i], 1) & np.all(hi_b >= lo_a[i], 1))[0]
        for j in near:
            r = K.depth_contact(na[t], sa[i], nb[tb[j]], sb[j], P, wa, wb)
            if r["area"] <= 0:
                continue
            phi += r["phi"]
            if signature is not None:
                signature.append((i, int(j), r["parts"], r["vertices"]))
            np.add.at(ga, t, r["dphi_dx_a"])
            np.add.at(gb, tb[j], r["dphi_dx_b"])
            np.add.at(dna, t, r["dphi_dn_a"])
            np.add.at(dnb, tb[j], r["dphi_dn_b"])
    return phi, ga, gb, dna, dnb


# ---------------------------------------------------------------------------------------------
# meshes


def grid_mesh(xs, ys, diagonal):
    """Structured mesh on the grid xs x ys (rows of nodes); diagonal(i, j) True: the cell (i, j)
    is split along (i, j)-(i+1, j+1), else along (i+1, j)-(i, j+1). Counter-clockwise."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    nx, ny = xs.shape[-1], len(ys)
    X = np.broadcast_to(xs, (ny, nx)) if xs.ndim == 1 else xs
    nodes = np.array([[X[j, i], ys[j] if np.ndim(ys[j]) == 0 else ys[j][i]] for j in range(ny) for i in range(nx)])
    idx = lambda i, j: j * nx + i
    tris = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            tris += [[a, b, c], [a, c, d]] if diagonal(i, j) else [[a, b, d], [b, c, d]]
    tris = np.array(tris)
    P = nodes[tris]
    cw = (P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1]) - (P[:, 2, 0] - P[:, 0, 0]) * (P[:, 1, 1] - P[:, 0, 1]) < 0
    tris[cw] = tris[cw][:, ::-1]  # rows running downwards
    return nodes, tris


def punch_mesh(L, H, nx, ny, x0=0.0, y0=0.0, split_corners=False):
    """Rectangle [x0 - L/2, x0 + L/2] x [y0, y0 + H] in nx x ny cells. The diagonals are chosen so
    that each bottom corner lies in one triangle, which then holds both of the corner's edges; with
    split_corners, in two triangles holding one edge each, both reaching past the corner's bisector
    when the cells are wider than high (the case the notes' rule gets wrong)."""
    xs = x0 + np.linspace(-L / 2, L / 2, nx + 1)
    ys = y0 + np.linspace(0, H, ny + 1)
    return grid_mesh(xs, ys, (lambda i, j: i < nx / 2) if split_corners else (lambda i, j: i >= nx / 2))


def flat_target(W, D, top_layers, rng, nx, jitter=0.3, grade=1.0):
    """A body [-W/2, W/2] x [-D, 0] with a flat top y = 0: rows at the depths `top_layers` (the
    first element layers), then graded by `grade` down to -D; columns graded by `grade` away from
    x = 0 (grade 1: uniform), every node jittered by `jitter` of its cell (x only on the top and
    bottom rows, y only on the side columns), cells split along a random diagonal."""
    ys = [0.0]
    for t in top_layers:
        ys.append(ys[-1] - t)
    step = top_layers[-1]
    while ys[-1] > -D:
        step *= grade
        ys.append(ys[-1] - step)
    ys[-1] = -D
    ys = np.array(ys)
    half = [0.0]
    step = W / 2 / sum(grade**k for k in range(nx // 2))
    while half[-1] < W / 2 - 1e-12:
        half.append(half[-1] + step)
        step *= grade
    half[-1] = W / 2
    xs = np.concatenate([-np.array(half[:0:-1]), half])
    ny, nxx = len(ys), len(xs)
    X = np.tile(xs, (ny, 1))
    Y = np.tile(ys[:, None], (1, nxx))
    dx = np.diff(xs).min()
    dy = np.abs(np.diff(ys))
    for j in range(ny):
        for i in range(nxx):
            if 0 < i < nxx - 1:
                X[j, i] += jitter * dx * (rng.random() - 0.5)
            if 0 < j < ny - 1:
                Y[j, i] += jitter * min(dy[j - 1], dy[j]) * (rng.random() - 0.5)
    flips = rng.random((ny, nxx)) < 0.5
    nodes, tris = grid_mesh(X, [Y[j] for j in range(ny)], lambda i, j: flips[j, i])
    return nodes, tris


# The flat-punch scenes of the depth tests: punch width and height, target width and depth [m],
# and the targets by name (flat_target's keyword arguments, seeded by the name's rank).
L_P, H_P, W_T, D_T = 4.0, 1.0, 10.0, 3.0
FLAT_TARGETS = {
    "uniform": dict(top_layers=[0.25], nx=24, jitter=0.0),
    "random": dict(top_layers=[0.25], nx=24, jitter=0.4),
    "graded": dict(top_layers=[0.05], nx=30, jitter=0.3, grade=1.08),
}


def named_target(name, targets=FLAT_TARGETS):
    """(nodes, triangles) of target ``name`` of ``targets``."""
    return flat_target(W_T, D_T, rng=np.random.default_rng(sorted(targets).index(name)), **targets[name])


def as_mesh(nodes_tris):
    """(nodes, triangles) as the mesh object fdem.add_body takes."""
    nodes, tris = nodes_tris
    return types.SimpleNamespace(nodes=nodes, triangles=tris)
