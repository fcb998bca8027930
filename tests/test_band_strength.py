# The Mohr-Coulomb strength of a straight band (fdem.cases.uniaxial_block.band_axial_stress,
# doc/notes/fracture.md section 9.1): the stress it returns puts the band exactly on its Coulomb
# line, and its limiting cases are the textbook ones (frictionless: the confinement; the optimal
# angle 45 deg + phi/2: the passive ratio and 2 c cos(phi) / (1 - sin(phi)); locked below phi).
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fdem.cases import uniaxial_block as ub

angles = st.floats(0.05, math.pi / 2 - 0.05)
frictions = st.floats(0.0, 1.5)
stresses = st.floats(0.0, 50e6)


@given(angles, frictions, stresses, stresses)
def test_the_limit_stress_puts_the_band_on_its_coulomb_line(theta, mu, c, s3):
    s1 = ub.band_axial_stress(theta, mu, c, s3)
    if math.tan(theta) <= mu:
        assert s1 == math.inf
        return
    sn = s1 * math.cos(theta) ** 2 + s3 * math.sin(theta) ** 2
    tau = (s1 - s3) * math.sin(theta) * math.cos(theta)
    assert tau == pytest.approx(c + mu * sn, rel=1e-9, abs=1e-6)


@given(angles, stresses, stresses)
def test_a_frictionless_band_carries_its_confinement_plus_its_cohesion(theta, c, s3):
    # tau = c at sigma_n of any size: sigma_1 - sigma_3 = 2 c / sin(2 theta).
    assert ub.band_axial_stress(theta, 0.0, c, s3) == pytest.approx(s3 + 2 * c / math.sin(2 * theta), rel=1e-12, abs=1e-6)


@pytest.mark.parametrize("mu", [0.2, 0.6, 1.0])
def test_the_weakest_angle_is_45_deg_plus_half_phi_with_the_textbook_strengths(mu):
    phi = math.atan(mu)
    best = math.pi / 4 + phi / 2
    kp = (1 + math.sin(phi)) / (1 - math.sin(phi))
    assert ub.band_axial_stress(best, mu, 0.0, 1e6) == pytest.approx(kp * 1e6, rel=1e-12)
    assert ub.band_axial_stress(best, mu, 8e6) == pytest.approx(2 * 8e6 * math.cos(phi) / (1 - math.sin(phi)), rel=1e-12)
    grid = np.linspace(phi + 1e-3, math.pi / 2 - 1e-3, 2001)
    for c, s3 in ((0.0, 1e6), (8e6, 0.0), (8e6, 2e6)):
        assert min(ub.band_axial_stress(t, mu, c, s3) for t in grid) >= ub.band_axial_stress(best, mu, c, s3) * (1 - 1e-9)


def test_the_blocks_45_degree_band_by_hand():
    # c = 8 MPa, mu = tan(phi) = 0.6 at 45 deg: 2 c / (1 - mu) = 40 MPa (the block's peak, 39.8 MPa);
    # unconfined and cohesionless it carries nothing, whatever mu < 1.
    assert ub.band_axial_stress(math.pi / 4, 0.6, ub.COH) == pytest.approx(40e6, rel=1e-12)
    assert ub.band_axial_stress(math.pi / 4, 0.6) == 0.0 and ub.band_axial_stress(math.pi / 4, 0.0) == 0.0
    assert ub.band_axial_stress(math.pi / 4, 0.6, 0.0, 1e6) == pytest.approx(4e6, rel=1e-12)  # (1 + mu) / (1 - mu)
    assert ub.band_axial_stress(math.pi / 4, 1.0, 0.0, 1e6) == math.inf  # tan(45 deg) = mu: locked


@pytest.mark.parametrize("args, name", [((0.0, 0.6), "theta"), ((math.pi / 2, 0.6), "theta"), ((0.5, -0.1), "friction"),
                                        ((0.5, 0.6, -1.0), "cohesion"), ((0.5, 0.6, 0.0, math.nan), "confinement"),
                                        (("45", 0.6), "theta")])
def test_bad_arguments_are_named(args, name):
    with pytest.raises(ValueError, match=name):
        ub.band_axial_stress(*args)
