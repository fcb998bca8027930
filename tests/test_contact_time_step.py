# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.time_steps()['critical_contact'] (doc/notes/stability.md, "The contact bound"): 2 sqrt(m_node /
k_node) with k_e = P_n L_e^2 / A the full-edge flat punch of each edge; k_node the stiffest edge's where
the moving elements meet fixed ones only, the two stiffest edges' sum where a moving element can meet
another moving piece. Checked against the exact critical step 2 / omega_max of the linearised contact
stiffness of a confined patch (fdem._contact_modes: P_n / S_d grad S grad S^T per pair, grad S the
kernel's exact overlap gradient, eigenvalues): the old bound, the stiffest edge's alone, lies above it."""
import math
import types

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")

from fdem._contact_modes import linearised_contact_step  # noqa: E402

PN, RHO, E = 1e9, 1000.0, 1e8
S3 = math.sqrt(3.0)


def _material():
    return fdem.material(young=E, poisson=0.25, density=RHO, normal_penalty=PN)


def _triangle(points, mat, **kw):
    x = np.asarray(points, float)
    if (x[1, 0] - x[0, 0]) * (x[2, 1] - x[0, 1]) - (x[1, 1] - x[0, 1]) * (x[2, 0] - x[0, 0]) < 0:
        x = x[[0, 2, 1]]
    return fdem.add_body(types.SimpleNamespace(nodes=x, triangles=np.array([[0, 1, 2]])), mat, **kw)


def _confined_patch(eps=0.01):
    """A side-2 equilateral triangle cut into 4 free one-triangle bodies (the corners 1 + eps larger
    about their centroids, so every edge is pressed), in a frame of 6 fixed triangles mirrored across
    its outer edges: the centre element's nodes each sit on two edges pressed by moving elements."""
    mat = _material()
    a, b, c = np.array([0.0, 0.0]), np.array([2.0, 0.0]), np.array([1.0, S3])
    ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
    centroid = (a + b + c) / 3
    for k, t in enumerate([(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]):
        t = np.array(t)
        m = t.mean(axis=0)
        _triangle(m + (1 + (eps if k < 3 else 0.0)) * (t - m), mat)
    for p, q in [(a, ab), (ab, b), (b, bc), (bc, c), (c, ca), (ca, a)]:
        out = (p + q) / 2 - centroid
        _triangle([p, q, (p + q) / 2 + out / np.linalg.norm(out) * S3 / 2], mat, fixed=True)


def test_contact_bound_of_moving_elements_that_meet_is_safe_and_tight(scene):
    _confined_patch()
    steps = fdem.time_steps()
    m_node, k = RHO * S3 / 4 / 3, PN * 1.0 / (S3 / 4)  # unit equilateral elements: every k_e = P_n L^2 / A
    assert steps["critical_contact"] == pytest.approx(2 * math.sqrt(m_node / (2 * k)), rel=1e-12)
    tris = [(b.id, 0) for b in fdem.arrays.meshes()]  # one element per body
    every_pair = [(a, b) for k, a in enumerate(tris) for b in tris[k + 1:]]  # not the collider's
    exact = linearised_contact_step(every_pair)["dt"]  # 4.68e-4 s against the bound's 3.54e-4 s
    assert steps["critical_contact"] <= exact < 1.5 * steps["critical_contact"]
    assert 2 * math.sqrt(m_node / k) > exact  # the stiffest edge alone (the bound before): not safe here
    # by default, the pairs of the contact tables: after a step, those of every pair that overlap
    from yade import O
    O.engines = fdem.engines(contact="energy", dt=steps["critical_contact"] / 10)
    fdem.allow_initial_overlap()  # the patch pressed on purpose
    fdem.run(1)
    tables, every = linearised_contact_step(), linearised_contact_step(every_pair)
    assert tables["pairs"] == every["pairs"] == fdem.engine("mesh_contact").contactPairs
    assert tables["dt"] == pytest.approx(every["dt"], rel=1e-12)


def _two_edge_bound(nodes, triangles):
    """min over the elements of 2 sqrt(m_node / (k_1 + k_2)), the two stiffest edges' k_e = P_n L_e^2 / A."""
    x = np.asarray(nodes)[np.asarray(triangles)]
    edges = np.linalg.norm(x[:, [1, 2, 0]] - x, axis=2)
    area = np.abs(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])) / 2
    k = np.sort(PN * edges ** 2 / area[:, None], axis=1)
    return float(np.min(2 * np.sqrt(RHO * area / 3 / (k[:, 2] + k[:, 1]))))


@pytest.mark.parametrize("second", ["fixed", "free"])
def test_contact_bound_takes_two_edges_only_where_moving_bodies_can_meet(scene, second):
    """A free 3-4-5 triangle (A = 6, k_e = P_n L_e^2 / A) beside a second one: fixed, it meets fixed
    elements only (the 5 m edge's k); free, a node may be pressed on its 5 m and 4 m edges by moving
    elements."""
    mat = _material()
    _triangle([(0, 0), (4, 0), (0, 3)], mat)
    _triangle([(10, 0), (14, 0), (10, 3)], mat, fixed=second == "fixed")
    m_node, k5, k4 = RHO * 6.0 / 3, PN * 25 / 6, PN * 16 / 6
    expected = 2 * math.sqrt(m_node / (k5 if second == "fixed" else k5 + k4))
    assert fdem.time_steps()["critical_contact"] == pytest.approx(expected, rel=1e-12)


def test_a_fracturable_body_alone_meets_its_own_pieces(scene):
    """Its elements come apart as its joints break: moving pieces that can meet each other."""
    mesh = fdem.mesh.rectangle(2.0, 1.0, 0.5)
    fdem.add_body(mesh, _material(), fracture=fdem.joints(f_t=2e6, c=18e6, phi=math.radians(30), G_I=8.0, G_II=60.0,
                                                          P_f=1e9))
    assert fdem.time_steps()["critical_contact"] == pytest.approx(_two_edge_bound(mesh.nodes, mesh.triangles), rel=1e-12)
    scene.reset()
    fdem.add_body(mesh, _material())  # the same body, not fracturable: alone, nothing moving to meet
    x = np.asarray(mesh.nodes)[np.asarray(mesh.triangles)]
    edges = np.linalg.norm(x[:, [1, 2, 0]] - x, axis=2)
    area = np.abs(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])) / 2
    one_edge = float(np.min(2 * np.sqrt(RHO * area / 3 / (PN * edges.max(axis=1) ** 2 / area))))
    assert fdem.time_steps()["critical_contact"] == pytest.approx(one_edge, rel=1e-12)
