# SPDX-License-Identifier: GPL-2.0-or-later
"""Artificial compliance of the cohesive joints (fdem.cases.joint_compliance): a 50 mm plane-strain
square under uniaxial stress at L/h = 10, meshed as the uniaxial case meshes its specimen
(Delaunay) and structured. The plain square has E / (1 - nu^2) (measured to 1.3e-4 and 3.7e-4);
fully jointed, E_app / E_plain is the notes' 1 / (1 + 2.1 E / P_f) = 0.826 plus a boundary term
(the boundary edges carry no joint): measured 0.8448 (Delaunay) and 0.8358 (structured) at
L/h = 10, 0.8400 and 0.8314 at L/h = 20 (scripts/bench/joint_compliance.py), tending to ~0.835
and ~0.827 as h / L -> 0; tests/test_fracture.py's structured 4 x 1 mm bar: 0.8385."""
import pytest

from fdem.cases import joint_compliance as jc

ESTIMATE_ABS = 0.025   # the fit's neglect of the jointless boundary: +0.018 (Delaunay) at L/h = 10
MESHES_ABS = 0.015     # Delaunay against structured: measured 0.009


def _moduli(pattern):
    plain = jc.apparent_modulus(jc.build(10, pattern, fracture=False))
    jointed = jc.apparent_modulus(jc.build(10, pattern, fracture=True))
    return plain, jointed


@pytest.fixture(scope="module")
def moduli():
    yade = pytest.importorskip("yade", reason="YADE tests need scripts/yade-fdem --python -m pytest")
    out = {pattern: _moduli(pattern) for pattern in jc.PATTERNS}
    yade.O.reset()
    return out


@pytest.mark.parametrize("pattern", jc.PATTERNS)
def test_plain_square_has_the_plane_strain_modulus(moduli, pattern):
    plain, _ = moduli[pattern]
    assert plain / jc.plane_strain_modulus() == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("pattern", jc.PATTERNS)
def test_jointed_square_is_softened_by_the_joint_compliance_estimate(moduli, pattern):
    plain, jointed = moduli[pattern]
    ratio = jointed / plain
    assert ratio == pytest.approx(jc.estimate_ratio(), abs=ESTIMATE_ABS)
    assert jc.estimate_ratio() < ratio < 1  # the jointless boundary edges stiffen a finite square


def test_delaunay_and_structured_meshes_have_the_same_compliance(moduli):
    (p_d, j_d), (p_s, j_s) = moduli["delaunay"], moduli["diagonal"]
    assert j_d / p_d == pytest.approx(j_s / p_s, abs=MESHES_ABS)


def test_square_rejects_an_unknown_pattern():
    with pytest.raises(ValueError, match="'cross'"):
        jc.square_mesh(10, "cross")
