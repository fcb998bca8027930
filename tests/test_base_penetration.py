# SPDX-License-Identifier: GPL-2.0-or-later
"""Why rock nodes of the Vaiont scene sink ~1000x deeper into the fixed base than weight over
penalty says (doc/notes/applications.md, 'Rock nodes in the base'): the paper's per-pair potential
P_n S^2 / (2 S_d) gives a corner pressed d into an edge the force P_n c^2 d^3 / (2 S_d), cubic in
d, where a flat edge gets one linear in d. Checked on the kernel against the wedge's closed form,
and on the quick Vaiont scene: its deepest rock node is such a corner, at the depth the cubic law
gives for the force its contact carries, not a missed or gradient-less contact (a contained
pair would have stopped fdem.run)."""
import numpy as np
import pytest

import _fdem_kernels as K

PN, SD = 1e11, 10.0
BASE = np.array([(-10.0, 0.0), (0.0, -10.0), (10.0, 0.0)])  # its top edge is y = 0
REST = np.zeros((3, 2))


def normal_force(C):
    return K.ec_contact_forces(np.array(C), BASE, REST, REST, PN, PN, 0.2, SD)["Fn"]


@pytest.mark.parametrize("d", [1e-4, 1e-3, 1e-2, 1e-1])
def test_a_corner_in_an_edge_pushes_back_with_the_cube_of_its_depth(d):
    a, b = np.array([2.7, 4.0 + d]), np.array([-2.3, 5.0 + d])  # the corner's edges
    corner = np.array([0.3, -d])
    c = a[0] / a[1] - b[0] / b[1]  # cot of the two edges' angles with y = 0: the wedge S = c d^2 / 2
    assert normal_force([corner, corner + a, corner + b]) == pytest.approx(PN * c * c * d ** 3 / (2 * SD), rel=1e-9)


@pytest.mark.parametrize("d", [1e-4, 1e-3, 1e-2, 1e-1])
def test_a_flat_edge_pushes_back_linearly(d):
    L, top = 4.0, 3.0
    k = 2 * (L / 2) / (top + d)  # cot of both base angles: the width at y = 0 is L - k d
    w = L - k * d
    S = d * (L + w) / 2
    assert normal_force([(-L / 2, -d), (L / 2, -d), (0.0, top)]) == pytest.approx(PN * S * w / SD, rel=1e-9)


@pytest.fixture
def vaiont_deepest():
    """The quick Vaiont scene (elements x4) after 2000 steps (0.32 s), its deepest rock node."""
    pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
    from yade import O
    import fdem
    from fdem.cases import vaiont
    scene = vaiont.build(mesh=4.0)
    fdem.run(2000)
    found = vaiont.deepest_base_contact(scene)
    O.reset()
    return found


def test_the_deepest_vaiont_node_is_a_corner_on_the_cubic_law(vaiont_deepest):
    r = vaiont_deepest
    assert r["nodes_below"] == 1 and r["runs"] == 1  # a corner, its two edges crossing the base edge
    assert r["penalty"] == 1e11  # the paper's P_n on the base pairs
    assert r["area"] == pytest.approx(r["width"] * r["depth"] / 2, rel=1e-9)  # the overlap is the wedge
    assert r["width"] == pytest.approx(r["c"] * r["depth"], rel=1e-9)  # |grad S| = c d
    assert r["corner_depth"] == pytest.approx(r["depth"], rel=1e-9)  # the force it carries puts it there
    assert r["depth"] > 1e3 * r["flat_depth"]  # an edge would carry that force three decades higher
