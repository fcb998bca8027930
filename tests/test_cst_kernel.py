# Tests of the constant-strain triangle law (kernels/Cst.hpp) through the _fdem_kernels binding,
# without YADE. Reference numbers: doc/notes/algorithms.md, part C (vectors C-1..C-7):
#   sigma = lambda/2 (J - 1/J) I + mu/J (B - I) + eta D,   f_i = sigma n_i / 2,
#   W = mu/2 (tr B - 2 - 2 ln J) + lambda/4 (J^2 - 1 - 2 ln J) per unit reference area.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import _fdem_kernels as K
from kernel_helpers import assert_printed, cross

EPS = np.finfo(float).eps  # 2.2e-16
E, NU = 30e9, 0.25  # the notes' material: lambda = mu = 12 GPa, lambda* = 8 GPa
X1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # the notes' reference triangle
Z = np.zeros((3, 2))


# ---------------------------------------------------------------------------------------------
# helpers


def lame(plane_stress):
    return K.lame_constants(E, NU, plane_stress)


def respond(X, x, v=Z, plane_stress=False, eta=0.0):
    lam, mu = lame(plane_stress)
    return K.cst_respond(np.asarray(X, float), np.asarray(x, float), np.asarray(v, float), lam, mu, eta)


def deform(F, X=X1, c=(0.0, 0.0)):
    """x = F X + c, node by node."""
    return np.asarray(X, float) @ np.asarray(F, float).T + np.asarray(c, float)


def area(x):
    return 0.5 * cross(x[1] - x[0], x[2] - x[0])


def reference_stress(F, lam, mu):
    """The notes' law written out independently of the kernel (numpy)."""
    J = np.linalg.det(F)
    B = F @ F.T
    return lam / 2 * (J - 1 / J) * np.eye(2) + mu / J * (B - np.eye(2))


def random_state(rng, scale=0.3):
    """A random non-degenerate reference triangle and a random deformation of it (J > 0.3)."""
    while True:
        X = rng.uniform(-1, 1, (3, 2))
        if area(X) < 0:
            X = X[[0, 2, 1]]
        e = np.linalg.norm(X[[1, 2, 0]] - X, axis=1)
        if area(X) < 0.1 * e.max() ** 2:  # keep the reference well shaped
            continue
        F = np.eye(2) + rng.uniform(-scale, scale, (2, 2))
        if np.linalg.det(F) < 0.3:
            continue
        x = deform(F, X, rng.uniform(-2, 2, 2)) + rng.uniform(-0.02, 0.02, (3, 2))
        return X, x


# ---------------------------------------------------------------------------------------------
# Lame constants


def test_lame_constants():
    # The notes: lambda = mu = 12 GPa in plane strain, lambda* = E nu/(1 - nu^2) = 8 GPa in plane stress.
    lam, mu = K.lame_constants(E, NU, False)
    assert lam == pytest.approx(12e9, rel=1e-15) and mu == pytest.approx(12e9, rel=1e-15)
    lam, mu = K.lame_constants(E, NU, True)
    assert lam == pytest.approx(8e9, rel=1e-15) and mu == pytest.approx(12e9, rel=1e-15)
    # Other Poisson ratios against the closed forms (exact up to a few roundings).
    for nu in (-0.5, 0.0, 0.1, 0.3, 0.45):
        lam, mu = K.lame_constants(2.0, nu, False)
        assert lam == pytest.approx(2 * nu / ((1 + nu) * (1 - 2 * nu)), rel=1e-14, abs=1e-300)
        assert mu == pytest.approx(1 / (1 + nu), rel=1e-14)
        lam_s, mu_s = K.lame_constants(2.0, nu, True)
        assert lam_s == pytest.approx(2 * nu / (1 - nu * nu), rel=1e-14, abs=1e-300)
        assert mu_s == mu


# ---------------------------------------------------------------------------------------------
# Vectors C-1 .. C-7 of the notes


@pytest.mark.parametrize("plane_stress, sxx, syy", [(False, "3.59982e6", "1.19994e6"), (True, "3.19984e6", "7.9996e5")])
def test_c1_stretch_in_x(plane_stress, sxx, syy):
    e = 1e-4
    r = respond(X1, deform([[1 + e, 0], [0, 1]]), plane_stress=plane_stress)
    s = r["sigma"]
    assert_printed([s[0, 0], s[1, 1]], [sxx, syy])
    # Symmetric stress, no shear for a diagonal F: round-off of O(1e-16) in the F entries times mu.
    assert abs(s[0, 1]) <= 1e-15 * abs(s[0, 0]) and s[0, 1] == s[1, 0]
    assert r["J"] == pytest.approx(1 + e, rel=1e-15)
    assert r["area0"] == 0.5
    np.testing.assert_allclose(r["F"], [[1 + e, 0], [0, 1]], rtol=0, atol=1e-15)
    f = r["forces"]
    if not plane_stress:
        assert_printed(f[0], ["1.79991e6", "6.0003e5"])
        assert_printed(f[1], ["-1.79991e6", "0"])
        assert_printed(f[2], ["0", "-6.0003e5"])
        # The printed zeros are exact zeros up to round-off of sigma_xy (see above) times an edge.
        assert abs(f[1, 1]) <= 1e-15 * abs(f[1, 0]) and abs(f[2, 0]) <= 1e-15 * abs(f[1, 0])
    # Linear theory (3.6e6 / 1.2e6 in plane strain) is matched to O(e): relative gap < 2e.
    lam, mu = lame(plane_stress)
    assert s[0, 0] == pytest.approx((lam + 2 * mu) * e, rel=2 * e)
    assert s[1, 1] == pytest.approx(lam * e, rel=2 * e)


@pytest.mark.parametrize("plane_stress, ratio, modulus", [(False, "-0.333333", "3.19989e10"), (True, "-0.250003", "2.99990e10")])
def test_c2_uniaxial_stress(plane_stress, ratio, modulus):
    e = 1e-4

    def syy(ey):
        return respond(X1, deform([[1 + e, 0], [0, 1 + ey]]), plane_stress=plane_stress)["sigma"][1, 1]

    ey = brentq(syy, -e, 0.0, xtol=1e-22, rtol=4 * EPS)
    s = respond(X1, deform([[1 + e, 0], [0, 1 + ey]]), plane_stress=plane_stress)["sigma"]
    # The root leaves sigma_yy at round-off of mu * eps, far below sigma_xx.
    assert abs(s[1, 1]) <= 1e-12 * s[0, 0]
    assert_printed([ey / e, s[0, 0] / e], [ratio, modulus])
    # Approx. E/(1 - nu^2) (plane strain) and E (plane stress), to O(e).
    assert s[0, 0] / e == pytest.approx(E / (1 - NU**2) if not plane_stress else E, rel=2 * e)


@pytest.mark.parametrize("plane_stress", [False, True])
def test_c3_rigid_rotation_and_translation(plane_stress):
    a = math.radians(30)
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    r = respond(X1, deform(R, c=(0.37, -1.21)), plane_stress=plane_stress)
    # The notes report |sigma| ~ 1e-5 Pa: round-off of B - I (O(eps)) times mu. 1e-13 E = 3e-3 Pa
    # bounds that with margin, while any non-objective law is off by GPa (linear Hooke on F: -6.43 GPa).
    assert np.abs(r["sigma"]).max() <= 1e-13 * E
    assert np.abs(r["forces"]).max() <= 1e-13 * E
    assert abs(r["strain_energy"]) <= 1e-13 * E
    assert r["J"] == pytest.approx(1.0, abs=1e-15)
    # The counter-example of the notes: linear Hooke on eps = sym(F) - I.
    lam, mu = lame(False)
    eps = (R + R.T) / 2 - np.eye(2)
    hooke = lam * np.trace(eps) * np.eye(2) + 2 * mu * eps
    assert_printed(hooke[0, 0] / 1e9, ["-6.43"])


@pytest.mark.parametrize("plane_stress, sxx, syy", [(False, 27e9, 9e9), (True, 24e9, 6e9)])
def test_c4_doubling_in_x(plane_stress, sxx, syy):
    # Plane strain: the notes' 27 / 9 GPa. Plane stress: the same formula with lambda* = 8 GPa:
    # lambda*/2 (2 - 1/2) + mu/2 (4 - 1) = 6 + 18 = 24 GPa and lambda*/2 (3/2) = 6 GPa.
    s = respond(X1, deform([[2, 0], [0, 1]]), plane_stress=plane_stress)["sigma"]
    # Exact binary arithmetic but for a couple of roundings.
    np.testing.assert_allclose(s, [[sxx, 0], [0, syy]], rtol=1e-15, atol=1e-15 * sxx)


@pytest.mark.parametrize("plane_stress", [False, True])
def test_c5_simple_shear(plane_stress):
    g = 0.01
    s = respond(X1, deform([[1, g], [0, 1]]), plane_stress=plane_stress)["sigma"]
    # J = 1 exactly, so sigma = mu (B - I) = mu [[g^2, g], [g, 0]] whatever lambda: 1.2e8, 1.2e6, 0.
    np.testing.assert_allclose([s[0, 1], s[1, 0]], [1.2e8, 1.2e8], rtol=1e-14)
    assert s[0, 0] == pytest.approx(1.2e6, rel=1e-12)  # g^2 computed as (1 + g*g) - 1: 1e-12 relative
    assert abs(s[1, 1]) <= 1e-15 * 1.2e8


@pytest.mark.parametrize("plane_stress", [False, True])
def test_c6_viscous_stress(plane_stress):
    eta = 9e3
    v = np.column_stack([X1[:, 0] * 1.0, np.zeros(3)])  # v_x = x * (1 1/s)
    r = respond(X1, X1, v, plane_stress=plane_stress, eta=eta)
    expected = np.array([[9e3, 0], [0, 0]])  # eta D with D = diag(1, 0); no elastic stress at x = X
    np.testing.assert_allclose(r["sigma"], expected, rtol=1e-15, atol=1e-15 * 9e3)
    np.testing.assert_allclose(r["sigma_viscous"], expected, rtol=1e-15, atol=1e-15 * 9e3)
    assert r["viscous_power"] == pytest.approx(0.5 * eta * 1.0, rel=1e-15)  # A eta D:D with A = 1/2
    assert r["strain_energy"] == 0.0


def test_c7_zero_total_force_and_moment_random_states():
    rng = np.random.default_rng(7)
    for k in range(300):
        X, x = random_state(rng, scale=0.5)
        v = rng.normal(0, 50, (3, 2))
        ps = bool(k % 2)
        r = respond(X, x, v, plane_stress=ps, eta=rng.uniform(0, 1e7))
        f = r["forces"]
        fscale = np.abs(f).sum()
        # Each sum cancels terms of size |f|: round-off is a few eps of the sum of magnitudes.
        assert np.abs(f.sum(axis=0)).max() <= 1e-14 * fscale
        arm = np.abs(x).max()
        assert abs(cross(x, f).sum()) <= 1e-14 * fscale * arm
        # About another point too (follows from the force sum, checked for completeness).
        p = rng.uniform(-3, 3, 2)
        assert abs(cross(x - p, f).sum()) <= 1e-14 * fscale * (arm + np.abs(p).max())
        # The stress is symmetric (Cauchy) exactly: it is built from symmetric parts.
        s = r["sigma"]
        assert s[0, 1] == s[1, 0]


# ---------------------------------------------------------------------------------------------
# Properties


@pytest.mark.parametrize("plane_stress", [False, True])
def test_forces_are_minus_strain_energy_gradient(plane_stress):
    """Hyperelasticity: f = -d(A0 W)/dx, by central differences, for random deformations."""
    rng = np.random.default_rng(11 + plane_stress)
    for _ in range(40):
        X, x = random_state(rng, scale=0.4)
        r = respond(X, x, plane_stress=plane_stress)
        f = r["forces"]
        h = 1e-5 * np.linalg.norm(x[[1, 2, 0]] - x, axis=1).min()
        grad = np.zeros((3, 2))
        for i in range(3):
            for d in range(2):
                xp, xm = x.copy(), x.copy()
                xp[i, d] += h
                xm[i, d] -= h
                grad[i, d] = (respond(X, xp, plane_stress=plane_stress)["strain_energy"]
                              - respond(X, xm, plane_stress=plane_stress)["strain_energy"]) / (2 * h)
        # Central differences with h = 1e-5 of the shortest edge: truncation (h/edge)^2 |W'''| ~ 1e-9
        # relative at most (measured 7e-6 at h = 1e-3 edge, falling as h^2), round-off ~ eps edge/h
        # ~ 1e-11. 1e-8 leaves margin; a wrong force (e.g. the notes' pitfall of a dropped 1/2 on
        # the lambda term) is off by O(1).
        assert np.abs(-grad - f).max() <= 1e-8 * np.abs(f).max()


@pytest.mark.parametrize("plane_stress", [False, True])
def test_forces_equal_minus_area_sigma_grad_n(plane_stress):
    """f_i = -A sigma grad N_i in the current configuration, with the kernel's own sigma."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        X, x = random_state(rng)
        r = respond(X, x, rng.normal(0, 1, (3, 2)), plane_stress=plane_stress, eta=1e8)
        A = area(x)
        for i in range(3):
            xj, xk = x[(i + 1) % 3], x[(i + 2) % 3]
            gradN = -np.array([xk[1] - xj[1], xj[0] - xk[0]]) / (2 * A)  # points from edge j-k to node i
            np.testing.assert_allclose(r["forces"][i], -A * r["sigma"] @ gradN, rtol=1e-13,
                                       atol=1e-13 * np.abs(r["forces"]).max())
        # J = A / A0, F maps reference edges to current edges.
        assert r["J"] == pytest.approx(A / area(X), rel=1e-13)
        Dm = np.column_stack([X[1] - X[0], X[2] - X[0]])
        Ds = np.column_stack([x[1] - x[0], x[2] - x[0]])
        np.testing.assert_allclose(r["F"] @ Dm, Ds, rtol=0, atol=1e-13 * np.abs(Ds).max())
        assert r["area0"] == pytest.approx(area(X), rel=1e-15)


@pytest.mark.parametrize("plane_stress", [False, True])
def test_stress_matches_independent_formula(plane_stress):
    rng = np.random.default_rng(3)
    lam, mu = lame(plane_stress)
    for _ in range(50):
        X, _x = random_state(rng, scale=0.5)
        F = np.eye(2) + rng.uniform(-0.5, 0.5, (2, 2))
        if np.linalg.det(F) < 0.2:
            continue
        r = respond(X, deform(F, X, (0.3, 0.1)), plane_stress=plane_stress)
        # F reconstructed from nodes: relative round-off ~1e-15 times the conditioning of X.
        np.testing.assert_allclose(r["sigma"], reference_stress(F, lam, mu), rtol=0, atol=1e-12 * E)
        J = np.linalg.det(F)
        W = mu / 2 * (np.trace(F @ F.T) - 2 - 2 * math.log(J)) + lam / 4 * (J * J - 1 - 2 * math.log(J))
        assert r["strain_energy"] == pytest.approx(area(X) * W, rel=1e-10, abs=1e-12 * E * area(X))


@pytest.mark.parametrize("plane_stress", [False, True])
def test_small_strain_limit_is_linear_elasticity(plane_stress):
    """sigma -> lambda tr(eps) I + 2 mu eps as F -> I; the gap is O(|H|^2), i.e. O(|H|) relative."""
    rng = np.random.default_rng(17)
    lam, mu = lame(plane_stress)
    X, _ = random_state(rng)
    H0 = rng.uniform(-1, 1, (2, 2))
    gaps = []
    for size in (1e-3, 1e-4, 1e-5):
        H = size * H0
        s = respond(X, deform(np.eye(2) + H, X, (1.0, -2.0)), plane_stress=plane_stress)["sigma"]
        eps = (H + H.T) / 2
        lin = lam * np.trace(eps) * np.eye(2) + 2 * mu * eps
        gap = np.abs(s - lin).max() / np.abs(lin).max()
        # The second-order terms are of size |H|^2 (lambda + mu) against |H| (lambda + 2 mu):
        # relative gap at most a few |H| (H0 entries <= 1).
        assert gap <= 4 * size
        gaps.append(gap)
    # It really is first order in |H| until round-off (eps/|H| ~ 1e-11 at 1e-5) takes over.
    assert gaps[0] / gaps[1] == pytest.approx(10, rel=0.2)
    assert gaps[1] / gaps[2] == pytest.approx(10, rel=0.2)


@pytest.mark.parametrize("plane_stress", [False, True])
def test_viscous_power_and_forces(plane_stress):
    rng = np.random.default_rng(23)
    for _ in range(50):
        X, x = random_state(rng)
        v = rng.normal(0, 3, (3, 2))
        eta = rng.uniform(1e2, 1e6)
        r = respond(X, x, v, plane_stress=plane_stress, eta=eta)
        r0 = respond(X, x, Z, plane_stress=plane_stress, eta=eta)
        # D computed independently from the nodal velocities.
        Ds = np.column_stack([x[1] - x[0], x[2] - x[0]])
        L = np.column_stack([v[1] - v[0], v[2] - v[0]]) @ np.linalg.inv(Ds)
        D = (L + L.T) / 2
        P = area(x) * eta * np.sum(D * D)
        assert r["viscous_power"] == pytest.approx(P, rel=1e-12)
        np.testing.assert_allclose(r["sigma_viscous"], eta * D, rtol=0, atol=1e-12 * eta * np.abs(D).max())
        # Elastic + viscous split: sigma(v) - sigma(0) is the viscous part.
        np.testing.assert_allclose(r["sigma"] - r0["sigma"], r["sigma_viscous"], rtol=0,
                                   atol=1e-12 * (np.abs(r0["sigma"]).max() + np.abs(r["sigma_viscous"]).max()))
        # The viscous nodal forces do exactly -P of work: -sum f_v . v = A sigma_v : L = A eta D:D.
        fv = r["forces"] - r0["forces"]
        scale = (np.abs(r["forces"]).max() + np.abs(r0["forces"]).max()) * np.abs(v).max()
        assert -np.sum(fv * v) == pytest.approx(P, abs=1e-11 * scale + 1e-12 * P)
        assert r["viscous_power"] >= 0
        # Viscosity does not change the strain energy.
        assert r["strain_energy"] == r0["strain_energy"]


def test_rigid_velocity_gives_no_viscous_stress():
    rng = np.random.default_rng(29)
    for _ in range(20):
        X, x = random_state(rng)
        w, vt = rng.normal(0, 100), rng.normal(0, 10, 2)
        v = vt + w * np.column_stack([-x[:, 1], x[:, 0]])  # v = vt + w z x r
        r = respond(X, x, v, eta=1e6)
        # D of a rigid motion is exactly 0; round-off of L is ~eps times the velocity-gradient
        # scale |w| + |vt| / |edge|, and sigma_v = eta D.
        rate = abs(w) + np.abs(vt).max() / np.linalg.norm(x[1:] - x[0], axis=1).min()
        assert np.abs(r["sigma_viscous"]).max() <= 1e-13 * 1e6 * rate
        assert r["viscous_power"] <= 4 * area(x) * 1e6 * (1e-13 * rate) ** 2


def test_reference_triangle_must_be_counter_clockwise():
    with pytest.raises(ValueError, match="area"):
        respond(X1[[0, 2, 1]], X1[[0, 2, 1]])
    with pytest.raises(ValueError, match="area"):
        respond([[0, 0], [1, 0], [2, 0]], X1)
