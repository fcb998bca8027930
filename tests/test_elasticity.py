# Tests of the FDEM element law inside YADE: FDemMat, the bodies held as arrays (FDemMesh stepped by
# FDemMeshStep) and the fdem Python package (lumped masses, patch test, uniaxial stress, objectivity, balance of
# forces and moments, free vibration and the energy ledger, time-step control, inversion and bad
# input). Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# Law and numbers: doc/notes/algorithms.md, part C.
# SPDX-License-Identifier: GPL-2.0-or-later
import math
import re
import types

import numpy as np
import pytest
from scipy.optimize import brentq

import _fdem_kernels as K

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402  (after the importorskip)
from yade import O  # noqa: E402  (one Omega; the scene fixture resets it)
from yade.wrapper import FDemMat  # noqa: E402

E, NU, RHO = 30e9, 0.25, 2700.0
X1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


# ---------------------------------------------------------------------------------------------
# helpers


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def signed_areas(nodes, tris):
    p = np.asarray(nodes)[np.asarray(tris)]
    return 0.5 * cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def make(mesh, plane_stress=False, damping=0.0, **kw):
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=damping, plane_stress=plane_stress)
    return fdem.add_body(mesh, mat, **kw)


def elasticity():
    """The engine stepping the element law of the bodies held as arrays (its ledger and checks)."""
    return fdem.engine("mesh_step")


def set_positions(body, x):
    body.shape.setArray("pos", np.ascontiguousarray(x, dtype=np.float64))


def set_velocities(body, v):
    body.set_velocities(v)


def forces(body):
    return body.forces()


def one_step(scene, body, fix=True):
    """Evaluate the internal forces of the current configuration with one step. With fix, every node
    is held (prescribed DOFs, zero velocity), so nothing moves; either way FDemMeshStep sees the
    positions and velocities as set, and the mesh keeps its nodal forces after the step."""
    scene.engines = fdem.engines()
    scene.dt = 0.5 * fdem.time_steps()["critical_elements"]  # of the free body: held nodes set no limit
    if fix:
        body.fix()
    scene.step()


def kernel_stress(F, plane_stress=False):
    """The kernel's Cauchy stress for the homogeneous deformation gradient F."""
    lam, mu = K.lame_constants(E, NU, plane_stress)
    return K.cst_respond(X1, X1 @ np.asarray(F, float).T, np.zeros((3, 2)), lam, mu, 0.0)["sigma"]


def boundary_node_loads(mesh, x, sigma):
    """Per node, -sigma times half the outward normal x length of each adjacent boundary edge (current
    configuration): the internal nodal force a homogeneous stress sigma gives a CST mesh."""
    out = np.zeros((len(mesh.nodes), 2))
    for a, b in mesh.boundary_edges():  # counter-clockwise outer boundary: outward normal R(b - a)
        d = x[b] - x[a]
        t = sigma @ np.array([d[1], -d[0]]) / 2
        out[a] -= t
        out[b] -= t
    return out


# ---------------------------------------------------------------------------------------------
# lumped masses


@pytest.mark.parametrize("kind", ["delaunay", "diagonal", "cross", "holed"])
def test_lumped_masses(scene, kind):
    if kind == "holed":
        mesh = fdem.mesh.polygon([(0, 0), (0.03, 0), (0.03, 0.02), (0, 0.02)], 0.003,
                                 holes=[[(0.01, 0.005), (0.01, 0.012), (0.02, 0.012), (0.02, 0.005)]])
    else:
        mesh = fdem.mesh.rectangle(0.02, 0.012, 0.002, origin=(-0.003, 0.001), pattern=kind)
    body = make(mesh)
    A = signed_areas(mesh.nodes, mesh.triangles)
    expected = np.zeros(len(mesh.nodes))
    for t, a in zip(mesh.triangles, A):
        expected[t] += RHO * a / 3  # rho A/3 from every adjacent triangle
    # A sum of a few products: a few ulps.
    np.testing.assert_allclose(body.masses(), expected, rtol=1e-14)
    assert body.mass() == pytest.approx(RHO * A.sum(), rel=1e-13)
    if kind != "holed":
        assert body.mass() == pytest.approx(RHO * 0.02 * 0.012, rel=1e-13)  # the rectangle's area
    # The mesh's YADE body is massless and held (FDemMeshStep, not NewtonIntegrator, moves the nodes),
    # the nodes are 2D point masses.
    assert scene.bodies[body.body_id].state.mass == 0
    assert set("xyzXYZ") <= set(scene.bodies[body.body_id].state.blockedDOFs)
    assert body.positions().shape == (len(mesh.nodes), 2) and body.masses().shape == (len(mesh.nodes),)


# ---------------------------------------------------------------------------------------------
# patch test, uniaxial stress


@pytest.mark.parametrize("plane_stress", [False, True])
def test_patch_test_homogeneous_deformation(scene, plane_stress):
    mesh = fdem.mesh.rectangle(0.012, 0.008, 0.0015, origin=(0.002, -0.001))
    body = make(mesh, plane_stress=plane_stress)
    F = np.array([[1.04, 0.03], [-0.02, 0.97]])
    c = np.array([0.0011, -0.0023])
    x = mesh.nodes @ F.T + c
    set_positions(body, x)
    one_step(scene, body)
    sigma = kernel_stress(F, plane_stress)
    s = body.stresses()
    # Every element has the kernel's stress for F: F rebuilt from nodes carries relative round-off
    # ~1e-15 times |x|/h ~ 10, and the stress round-off is that times the moduli: 1e-13 E = 3e-3 Pa
    # bounds it (|sigma| ~ 1e9 Pa here). A non-homogeneous response is O(1) off.
    rnd = 1e-13 * E
    np.testing.assert_allclose(s, np.broadcast_to(sigma, s.shape), rtol=0, atol=rnd)
    f = forces(body)
    h = mesh.min_edge_length()
    tol = rnd * h  # nodal forces are ~|sigma| h; their cancellation is exact up to round-off
    boundary = np.unique(mesh.boundary_edges())
    interior = np.setdiff1d(np.arange(len(mesh.nodes)), boundary)
    assert len(interior) > 5
    assert np.abs(f[interior]).max() <= tol
    # Boundary nodes: exactly -sigma . n/2 per adjacent boundary edge (current normal x length).
    np.testing.assert_allclose(f, boundary_node_loads(mesh, x, sigma), rtol=0, atol=tol)
    # Per side S of the rectangle: its nodes (corners included) carry -sigma n_S |S| in total (n_S |S|
    # its current outward normal x length), plus, at the two corners, the half-segment loads of the
    # neighbouring sides.
    X = mesh.nodes
    x0, y0, w, ht = 0.002, -0.001, 0.012, 0.008
    sides = {"left": (np.isclose(X[:, 0], x0), [-1, 0]), "right": (np.isclose(X[:, 0], x0 + w), [1, 0]),
             "bottom": (np.isclose(X[:, 1], y0), [0, -1]), "top": (np.isclose(X[:, 1], y0 + ht), [0, 1])}
    for name, (on, n_ref) in sides.items():
        # Nanson: n da = J F^-T N dA, so the current normal x length of side S is J F^-T N |S_ref|.
        length = w if name in ("bottom", "top") else ht
        nl = np.linalg.det(F) * np.linalg.inv(F).T @ np.array(n_ref, float) * length
        corner_part = 0
        for a, b in mesh.boundary_edges():
            if on[a] != on[b]:  # a segment of a neighbouring side that touches a corner of S
                d = x[b] - x[a]
                corner_part = corner_part - sigma @ np.array([d[1], -d[0]]) / 2
        np.testing.assert_allclose(f[on].sum(axis=0), -sigma @ nl + corner_part, rtol=0, atol=10 * tol)
        assert np.abs(sigma @ nl).max() > 1e3 * tol  # the traction is not negligible
    # Every element has the same J = det F and the strain energy is A0 W(F).
    J = np.linalg.det(F)
    for j in body.jacobians():
        assert j == pytest.approx(J, rel=1e-13)
    lam, mu = K.lame_constants(E, NU, plane_stress)
    W = mu / 2 * (np.trace(F @ F.T) - 2 - 2 * math.log(J)) + lam / 4 * (J * J - 1 - 2 * math.log(J))
    assert body.strain_energy() == pytest.approx(W * mesh.area(), rel=1e-10)
    assert elasticity().strainEnergy == pytest.approx(W * mesh.area(), rel=1e-10)


def uniaxial_lateral_stretch(e, plane_stress):
    """Lateral stretch b - 1 that makes sigma_yy = 0 for F = diag(1 + e, b), from the law itself:
    lambda/2 (J - 1/J) + mu/J (b^2 - 1) = 0 with J = (1 + e) b."""
    lam, mu = K.lame_constants(E, NU, plane_stress)

    def syy(ey):
        b = 1 + ey
        J = (1 + e) * b
        return lam / 2 * (J - 1 / J) + mu / J * (b * b - 1)

    return brentq(syy, -e, 0.0, xtol=1e-22, rtol=1e-15)


@pytest.mark.parametrize("plane_stress", [False, True])
def test_uniaxial_stretch_of_block(scene, plane_stress):
    e = 1e-4
    w, ht = 0.02, 0.01
    mesh = fdem.mesh.rectangle(w, ht, 0.002)
    body = make(mesh, plane_stress=plane_stress)
    ey = uniaxial_lateral_stretch(e, plane_stress)
    x = mesh.nodes * np.array([1 + e, 1 + ey])
    set_positions(body, x)
    one_step(scene, body)
    s = body.stresses()
    modulus = E / (1 - NU**2) if not plane_stress else E
    # sigma_xx = E' e to O(e): the finite-strain terms are e^2 against e, relative gap < 2e.
    np.testing.assert_allclose(s[:, 0, 0], modulus * e, rtol=2 * e)
    sxx = s[0, 0, 0]
    # Uniform, and uniaxial: sigma_yy and sigma_xy vanish. Round-off scales with the moduli, not
    # with sigma: B - I from positions ~2 cm over edges ~2 mm carries ~1e-15 x 10, times E.
    rnd = 1e-13 * E  # 3e-3 Pa, 1e-9 of sigma_xx here
    np.testing.assert_allclose(s[:, 0, 0], sxx, rtol=0, atol=rnd)
    assert np.abs(s[:, 1, 1]).max() <= rnd and np.abs(s[:, 0, 1]).max() <= rnd
    # Plane strain: lateral strain -nu/(1 - nu) e; plane stress: -nu e (to O(e)).
    assert ey / e == pytest.approx(-NU / (1 - NU) if not plane_stress else -NU, rel=2 * e)
    f = forces(body)
    right = np.isclose(mesh.nodes[:, 0], w)
    left = np.isclose(mesh.nodes[:, 0], 0)
    height = ht * (1 + ey)
    # The internal (restoring) forces of the right edge add up to -sigma_xx times the current
    # height; the left edge to +sigma_xx h; the y-resultants vanish. Exact for a homogeneous
    # stress, so round-off only (nodal forces ~ sigma_xx * edge).
    tol = rnd * ht
    assert f[right, 0].sum() == pytest.approx(-sxx * height, abs=tol)
    assert f[left, 0].sum() == pytest.approx(sxx * height, abs=tol)
    assert abs(f[right, 1].sum()) <= tol and abs(f[left, 1].sum()) <= tol


# ---------------------------------------------------------------------------------------------
# objectivity, balance


def rigid_motion(X, angle, center, shift):
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return (X - center) @ R.T + center + shift


def test_large_rigid_rotation_gives_no_stress(scene):
    mesh = fdem.mesh.rectangle(0.015, 0.01, 0.0015, origin=(0.001, 0.002))
    body = make(mesh, damping=1e4)
    center, shift = np.array([0.0123, -0.0047]), np.array([0.0031, 0.0072])
    x = rigid_motion(mesh.nodes, 1.2, center, shift)
    set_positions(body, x)
    one_step(scene, body)
    # Round-off only: B - I from positions of size ~0.03 m over edges ~1.5 mm is ~1e-15 x 20
    # relative, times E (measured 3e-15 E). Linear Hooke on F would give ~E (1 - cos 1.2) ~ 2e10 Pa.
    assert np.abs(body.stresses()).max() <= 1e-13 * E
    h = mesh.min_edge_length()
    assert np.abs(forces(body)).max() <= 1e-13 * E * h
    assert abs(body.strain_energy()) <= 1e-13 * E * mesh.area()  # W's own round-off ~eps mu per area
    assert elasticity().minJacobian == pytest.approx(1.0, abs=1e-12)


def test_rigid_spin_gives_no_viscous_stress(scene):
    mesh = fdem.mesh.rectangle(0.015, 0.01, 0.0015)
    eta, omega = 1e4, 2e3  # eta*omega = 2e7 Pa: the scale of a viscous stress at this rate
    body = make(mesh, damping=eta)
    center, shift = np.array([0.004, 0.009]), np.array([-0.002, 0.001])
    x = rigid_motion(mesh.nodes, 1.2, center, shift)
    set_positions(body, x)
    one_step(scene, body)  # held at rest: the elastic round-off of the rotated mesh alone
    s_rest = body.stresses()
    assert np.abs(s_rest).max() <= 1e-13 * E  # (previous test)
    # Now spin it: the nodes stay blocked, so the next step sees the same x, with these velocities.
    vt = np.array([0.7, -1.3])
    v = vt + omega * np.column_stack([-(x[:, 1] - center[1]), x[:, 0] - center[0]])  # w z x (x - c)
    set_velocities(body, v)
    scene.step()
    np.testing.assert_array_equal(body.velocities(), v)  # blocked DOFs kept the prescribed velocity
    # The viscous stress is the change: D of a rigid spin is 0; its round-off is eps * omega * |x|/h
    # ~ 1e-14 omega, times eta. A viscous term on L instead of sym(L) gives eta omega = 2e7 Pa.
    assert np.abs(body.stresses() - s_rest).max() <= 1e-12 * eta * omega
    # So is the dissipation of the step, A eta D:D dt/2 with D ~ 1e-14 omega (1e-24: ample margin).
    assert abs(elasticity().viscousDissipation) <= 1e-24 * eta * omega**2 * mesh.area() * scene.dt

    # Control: the same mesh sheared at rate gdot has the viscous stress eta gdot/2 everywhere.
    scene.reset()
    body = make(mesh, damping=eta)
    set_velocities(body, np.column_stack([omega * mesh.nodes[:, 1], np.zeros(len(mesh.nodes))]))
    one_step(scene, body, fix=False)
    s = body.stresses()
    np.testing.assert_allclose(s[:, 0, 1], eta * omega / 2, rtol=1e-12)
    # D_xx = D_yy = 0: only the elastic round-off of the reference mesh (~1e-15 E) remains.
    floor = 1e-13 * E + 1e-12 * eta * omega
    assert np.abs(s[:, 0, 0]).max() <= floor and np.abs(s[:, 1, 1]).max() <= floor


@pytest.mark.parametrize("damping", [0.0, 3e4])
def test_total_force_and_moment_vanish(scene, damping):
    mesh = fdem.mesh.rectangle(0.02, 0.01, 0.002, origin=(0.05, -0.02))
    body = make(mesh, damping=damping)
    rng = np.random.default_rng(42)
    h = mesh.min_edge_length()
    F = np.eye(2) + rng.uniform(-0.1, 0.1, (2, 2))
    x = mesh.nodes @ F.T + rng.uniform(-0.15 * h, 0.15 * h, mesh.nodes.shape)
    assert (signed_areas(x, mesh.triangles) > 0).all()
    set_positions(body, x)
    set_velocities(body, rng.normal(0, 5, x.shape))
    one_step(scene, body, fix=False)
    J = body.jacobians()
    assert np.ptp(J) > 0.05  # a genuinely non-uniform, finite deformation
    f = forces(body)
    fabs = np.abs(f).sum()
    # Each element's forces balance exactly in exact arithmetic (symmetric Cauchy stress); the sums
    # over the mesh are round-off of size eps * sum |f|.
    assert np.abs(f.sum(axis=0)).max() <= 1e-13 * fabs
    arm = np.abs(x).max()
    assert abs(cross(x, f).sum()) <= 1e-13 * fabs * arm
    assert abs(cross(x - x.mean(axis=0), f).sum()) <= 1e-13 * fabs * arm
    assert np.abs(f).max() > 1e-3 * E * h  # strains ~0.1: the forces are far from trivially zero


# ---------------------------------------------------------------------------------------------
# free vibration of a bar, energy ledger

BAR_L, BAR_H, V0 = 0.1, 0.01, 0.1


def bar_run(dt, damping, periods=3.0):
    """First longitudinal mode of a free bar (plane strain): v_x = v0 cos(pi x/L), with the lateral
    Poisson velocity of the mode v_y = nu' v0 (pi/L) sin(pi x/L) (y - H/2), nu' = nu/(1 - nu), so
    that the initial field is (nearly) the pure mode. Returns the time series."""
    O.reset()
    mesh = fdem.mesh.rectangle(BAR_L, BAR_H, 0.0025, pattern="diagonal")
    body = make(mesh, damping=damping)
    k = math.pi / BAR_L
    X, Y = mesh.nodes[:, 0], mesh.nodes[:, 1]
    set_velocities(body, np.column_stack([V0 * np.cos(k * X), NU / (1 - NU) * V0 * k * np.sin(k * X) * (Y - BAR_H / 2)]))
    O.engines = fdem.engines()
    O.dt = dt
    end = body.nodes_where(lambda x, y: np.isclose(x, BAR_L))
    end0 = body.positions()[end, 0].mean()
    c = math.sqrt(E / (1 - NU**2) / RHO)
    T = 2 * BAR_L / c
    p0 = body.momentum()
    t, u, total, dissipated = [], [], [], []
    el = elasticity()

    def sample():
        t.append(O.time - O.dt)  # the ledger and positions of this step are those before its move
        u.append(body.positions()[end, 0].mean() - end0)
        total.append(el.kineticEnergy + el.strainEnergy + el.gravityEnergy)
        dissipated.append(el.viscousDissipation)

    fdem.run(int(periods * T / dt), 1, sample)
    assert fdem.energy()["total"] == pytest.approx(total[-1], rel=1e-15)  # the sampled ledger is fdem's
    return types.SimpleNamespace(T=T, t=np.array(t), u=np.array(u), total=np.array(total), dissipated=np.array(dissipated),
                                 p0=p0, p=body.momentum(), mass=body.mass(), ledger=fdem.energy())


def zero_crossings(t, u):
    i = np.flatnonzero(np.sign(u[1:]) * np.sign(u[:-1]) < 0)
    return t[i] - u[i] * (t[i + 1] - t[i]) / (u[i + 1] - u[i])


@pytest.fixture(scope="module")
def bar():
    """The bar at dt and dt/2, undamped and damped; dt = 0.9 x the damped critical step, so that
    all four runs share the same two steps."""
    O.reset()
    eta = 1e4  # damping ratio of mode 1 ~ eta omega_1/(2 E') ~ 0.017: half the energy in 3 periods
    make(fdem.mesh.rectangle(BAR_L, BAR_H, 0.0025, pattern="diagonal"), damping=eta)
    dt = 0.9 * fdem.time_steps()["critical_elements"]
    runs = {(d, s): bar_run(dt / s, d) for d in (0.0, eta) for s in (1, 2)}
    O.reset()
    return dt, runs


def test_bar_period(scene, bar):
    dt, runs = bar
    for s in (1, 2):
        r = runs[(0.0, s)]
        periods = 2 * np.diff(zero_crossings(r.t, r.u))  # zero crossings of the end displacement every T/2
        assert len(periods) >= 4
        err = periods / r.T - 1
        # T = 2L/c, c = sqrt(E'/rho), E' = E/(1 - nu^2) in plane strain. The bar's own dispersion
        # (Love: nu'^2 (k r)^2/2 ~ 5e-4 for H/L = 0.1) and the mesh's ((k h)^2 / 24 ~ 3e-5) keep the
        # period within a few 1e-4 (measured +6.5e-4); 0.5 % (stricter than the brief's 2 %) still
        # catches a wrong modulus or density, or a plane-strain/stress mix-up (3.3 %).
        assert np.abs(err).max() < 5e-3, err


def test_bar_energy_is_second_order_and_momentum_conserved(scene, bar):
    dt, runs = bar
    drift = {}
    for s in (1, 2):
        r = runs[(0.0, s)]
        E0 = r.total[0]
        # KE of the mode, m v0^2/4: the lumped sum of cos^2 is a trapezoid rule, O((h/L)^2), and
        # the lateral part adds (nu' k)^2 H^2/12 / 2 ~ 5e-4.
        assert E0 == pytest.approx(r.mass * V0**2 / 4, rel=0.01)
        drift[s] = np.abs(r.total - E0).max() / E0
        # Velocity Verlet on a mode of frequency w: KE + PE at whole steps swings between H and
        # H / (1 - (w dt)^2/4), so the drift is (w dt)^2/4 for the (nearly pure) first mode; the
        # small content of higher modes adds a little (measured: 0.1 %). 2 % covers that, and an
        # energy error of any other order or size fails.
        w = 2 * math.pi / r.T
        assert drift[s] == pytest.approx((w * dt / s) ** 2 / 4, rel=0.02)
        assert r.dissipated.max() == 0.0 and r.ledger["boundary_work"] == 0.0
        # Internal forces sum to zero: momentum is conserved to round-off.
        assert np.abs(r.p - r.p0).max() <= 1e-12 * r.mass * V0
    # Second order: halving dt divides the drift by 4.
    assert 3 < drift[1] / drift[2] < 5, drift


def test_bar_damped_energy_decays_and_ledger_balances(scene, bar):
    dt, runs = bar
    ledger_err = {}
    for s in (1, 2):
        r, r0 = runs[(1e4, s)], runs[(0.0, s)]
        E0 = r.total[0]
        # Decays monotonically, sampled every 1/40 of a period (the O(dt^2) swing of the
        # whole-step ledger could only show between samples much closer than that).
        every = max(1, int(r.T / 40 / (dt / s)))
        assert (np.diff(r.total[::every]) < 0).all()
        assert r.total[-1] < 0.8 * E0  # and appreciably (mode-1 damping ratio ~0.017 over 3 periods)
        # total + dissipated = E0 to the same order as the undamped drift at this step.
        ledger_err[s] = np.abs(r.total + r.dissipated - E0).max() / E0
        undamped = np.abs(r0.total - r0.total[0]).max() / r0.total[0]
        assert ledger_err[s] <= 2 * undamped
        assert r.ledger["dissipated"] == pytest.approx(r.dissipated[-1], rel=1e-15)
        assert r.ledger["dissipated"] > 0.2 * E0
    assert 3 < ledger_err[1] / ledger_err[2] < 5, ledger_err  # second order too


# ---------------------------------------------------------------------------------------------
# time step


def test_time_step_control(scene):
    body = make(fdem.mesh.rectangle(0.01, 0.01, 0.002))
    scene.engines = fdem.engines()
    crit = fdem.time_steps()["critical_elements"]
    scene.dt = 1.01 * crit
    with pytest.raises(RuntimeError, match="time step"):
        fdem.run(1)
    with pytest.raises(RuntimeError, match="time step"):
        scene.step()
    np.testing.assert_array_equal(body.positions(), body.reference_nodes)  # stopped before any move
    assert elasticity().criticalDt == pytest.approx(crit, rel=1e-15)
    scene.dt = 0.99 * crit
    fdem.run(2)  # below the critical step it runs
    for bad in (1.01 * crit, 10 * crit, 0.0, -crit, float("nan")):
        with pytest.raises(ValueError, match="dt"):
            fdem.engines(dt=bad)
    with pytest.raises(ValueError, match="dt"):
        fdem.engines(dt="fast")
    scene.engines = fdem.engines(dt="auto")
    assert scene.dt == fdem.stable_dt()
    assert scene.dt <= crit
    scene.engines = fdem.engines(dt=0.5 * crit)
    assert scene.dt == 0.5 * crit


def test_auto_time_step_respects_damped_critical_step(scene):
    make(fdem.mesh.rectangle(0.1, 0.01, 0.0025, pattern="diagonal"), damping=1e5)
    scene.engines = fdem.engines(dt="auto")
    assert scene.dt <= fdem.time_steps()["critical_elements"]
    fdem.run(2)


def single_triangle_growth(scene, factor, steps, speed):
    """(Whole-step) total energy over its initial value, step by step, for `steps` steps of a free
    triangle with random nodal velocities of size `speed`, at O.dt = factor x criticalDt (time-step
    check off)."""
    scene.reset()
    mesh = fdem.mesh.Mesh([[0.0, 0.0], [0.01, 0.001], [0.003, 0.008]], [[0, 1, 2]])
    body = make(mesh)
    set_velocities(body, np.random.default_rng(1).normal(0, speed, (3, 2)))
    scene.engines = fdem.engines()
    el = elasticity()
    el.checkTimeStep = False
    scene.dt = factor * fdem.time_steps()["critical_elements"]
    energies = []
    fdem.run(steps, 1, lambda: energies.append(el.kineticEnergy + el.strainEnergy))
    energies = np.array(energies)
    assert np.isfinite(energies).all()
    return energies / energies[0]


def test_critical_step_is_sharp_for_a_single_triangle(scene):
    # Below the limit the run is bounded: for each mode the whole-step energy swings between H and
    # H/(1 - (w dt)^2/4) <= H/(1 - 0.98^2) = 25.3 H, the rigid modes being constant.
    # Strains ~ v/c ~ 1e-4 keep the response linear (frequency shifts ~1e-4) while the strain energy,
    # whose round-off is ~eps mu A0 (W = mu/2 (tr B - 2 - 2 ln J) cancels to O(strain^2)), stays
    # accurate to ~1e-8.
    stable = single_triangle_growth(scene, 0.98, 2000, speed=0.3)
    assert stable.max() < 1 / (1 - 0.98**2)
    # Above it the highest mode grows: central differences at w dt = a = 2 x 1.05 have the root
    # lambda = 1 - a^2/2 - sqrt((1 - a^2/2)^2 - 1) = -1.8775, so the energy grows by lambda^4 = 12.4
    # every two steps once that mode dominates. 20 steps take strains from ~3e-7 to ~5e-3 (still
    # linear, far from inversion). The measured rate equals lambda^4 only if criticalDt = 2/w_max.
    unstable = single_triangle_growth(scene, 1.05, 20, speed=1e-3)
    assert unstable.max() > 1e6
    a = 2 * 1.05
    lam = 1 - a * a / 2 - math.sqrt((1 - a * a / 2) ** 2 - 1)
    rate = unstable[-1] / unstable[-3]
    assert rate == pytest.approx(lam**4, rel=0.02), rate


# ---------------------------------------------------------------------------------------------
# inversion


@pytest.mark.parametrize("where", ["through", "onto", "nan"])
def test_inverted_element_raises(scene, where):
    mesh = fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="diagonal")
    body = make(mesh)
    tri = mesh.triangles[5]  # (n00, n10, n11) of a cell: the edge opposite node n00 is vertical
    x = mesh.nodes.copy()
    a, b, c = x[tri]
    assert b[0] == c[0]
    mid = (b + c) / 2
    if where == "through":  # node a pushed through its opposite edge b-c: J < 0
        x[tri[0]] = mid + 0.5 * (mid - a)
    elif where == "onto":  # onto the (vertical) edge line: the signed area is exactly 0
        x[tri[0]] = (b[0], mid[1])
    else:
        x[tri[0]] = (float("nan"), 0.0)
    scene.engines = fdem.engines()
    scene.dt = 0.5 * fdem.time_steps()["critical_elements"]  # of the mesh as made
    set_positions(body, x)
    # a non-finite position is refused before any element is evaluated, naming the node
    error, match = (ValueError, f"node {tri[0]} has a non-finite position") if where == "nan" else (RuntimeError, "J = ")
    with pytest.raises(error, match=match):
        fdem.run(1)
    with pytest.raises(error, match=match):
        scene.step()


def test_inversion_by_motion_raises_not_nan(scene):
    mesh = fdem.mesh.Mesh([[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]], [[0, 1, 2]])
    body = make(mesh)
    scene.engines = fdem.engines()
    scene.dt = 0.5 * fdem.time_steps()["critical_elements"]
    # Node 0 flies at the opposite edge (distance 7 mm) fast enough to reach (0.02, 0.02) in one
    # step: the signed area becomes (1e-4 - 4e-4)/2, J = -3, seen by the second step.
    v = 0.02 / scene.dt
    set_velocities(body, [[v, v], [0, 0], [0, 0]])
    with pytest.raises(RuntimeError, match=r"J = A/A0 = -3 at iteration 1"):
        fdem.run(5)
    assert scene.iter == 1
    assert np.isfinite(body.positions()).all() and np.isfinite(forces(body)).all()


# ---------------------------------------------------------------------------------------------
# bad input


@pytest.mark.parametrize("kw, name", [
    (dict(young=0.0), "young"), (dict(young=-1.0), "young"), (dict(young=float("nan")), "young"),
    (dict(young=float("inf")), "young"), (dict(density=0.0), "density"), (dict(density=-2700.0), "density"),
    (dict(poisson=0.5), "poisson"), (dict(poisson=-1.0), "poisson"), (dict(poisson=0.7), "poisson"),
    (dict(poisson=float("nan")), "poisson"), (dict(damping=-1.0), "damping"), (dict(friction=-0.1), "friction"),
])
def test_material_rejects_bad_values(scene, kw, name):
    args = dict(young=E, poisson=NU, density=RHO)
    args.update(kw)
    n = len(scene.materials)
    with pytest.raises(ValueError, match=re.escape(f"{name} = {kw[name]}")):  # names the value
        fdem.material(**args)
    assert len(scene.materials) == n  # nothing registered


def test_material_unknown_keyword(scene):
    with pytest.raises(TypeError):
        fdem.material(young=E, poisson=NU, density=RHO, stiffness=1)


@pytest.mark.parametrize("attr, value", [("young", -1.0), ("young", 0.0), ("poisson", 0.5), ("poisson", -1.0),
                                         ("density", 0.0), ("damping", -1.0), ("young", float("nan"))])
def test_fdemmat_direct(scene, attr, value):
    message = re.escape(f"FDemMat.{attr} = {value:g}")  # C++ prints the value as %g does
    with pytest.raises(ValueError, match=message):
        FDemMat(**{attr: value})
    if attr != "density":  # density is Material's own attribute: no postLoad check on assignment
        m = FDemMat()
        with pytest.raises(ValueError, match=message):
            setattr(m, attr, value)


@pytest.mark.parametrize("density", [0.0, -2700.0, float("nan")])
def test_density_set_after_creation_is_caught_by_the_engine(scene, density):
    mat = fdem.material(young=E, poisson=NU, density=RHO)
    mesh = fdem.mesh.rectangle(0.01, 0.01, 0.005, pattern="diagonal")
    body = fdem.add_body(mesh, mat)
    mat.density = density  # not validated on assignment (YADE's Material attribute) ...
    scene.engines = fdem.engines()
    scene.dt = 1e-9
    with pytest.raises(ValueError, match="density"):  # ... but the first step refuses the material
        scene.step()
    np.testing.assert_array_equal(body.positions(), mesh.nodes)


@pytest.mark.parametrize("density", [0.0, -2700.0, float("nan")])
def test_add_body_rejects_material_with_bad_density(scene, density):
    mat = fdem.material(young=E, poisson=NU, density=RHO)
    mat.density = density
    with pytest.raises(ValueError, match="density"):
        fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, pattern="diagonal"), mat)


@pytest.mark.parametrize("nodes, tris, match", [
    ([[0, 0], [1, float("nan")], [0, 1]], [[0, 1, 2]], "node 1 has a non-finite"),
    ([[0, 0], [1, 0], [0, 1]], [[0, 2, 1]], "triangle 0 .*clockwise"),
    ([[0, 0], [1, 0], [2, 0]], [[0, 1, 2]], "triangle 0 .*zero"),
    # the square as two triangles not sharing their diagonal's nodes: two pieces passing through each other
    ([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [1, 1]], [[0, 1, 2], [4, 5, 3]], r"nodes 0 and 4 coincide at \(0.0, 0.0\)"),
    ([[0, 0], [2, 0], [1, 1], [1, 0], [1, -1]], [[0, 1, 2], [0, 4, 3], [3, 4, 1]], r"node 3 at \(1.0, 0.0\) lies inside edge 0-1"),
    ([[0, 0], [1, 0], [0, 1], [1, 1]], [[0, 1, 2], [1, 2, 3]], "triangle 1 .*clockwise"),  # one of two bad
])
def test_add_body_rejects_bad_mesh(scene, nodes, tris, match):
    mat = fdem.material(young=E, poisson=NU, density=RHO)
    n0 = len(scene.bodies)
    # A plain object with nodes/triangles, so add_body itself must check (not only Mesh()).
    with pytest.raises(ValueError, match=match):
        fdem.add_body(types.SimpleNamespace(nodes=np.array(nodes, float), triangles=np.array(tris)), mat)
    assert len(scene.bodies) == n0  # nothing half-added


def test_add_body_rejects_bad_material_and_velocity(scene):
    mesh = fdem.mesh.rectangle(0.01, 0.01, 0.005, pattern="diagonal")
    with pytest.raises(ValueError, match="FDemMat"):
        fdem.add_body(mesh, object())
    mat = fdem.material(young=E, poisson=NU, density=RHO)
    with pytest.raises(ValueError, match="velocity"):
        fdem.add_body(mesh, mat, velocity=(float("nan"), 0))
    with pytest.raises(TypeError):
        fdem.add_body(mesh, mat, colour="red")


def test_engines_reject_bad_arguments(scene):
    make(fdem.mesh.rectangle(0.01, 0.01, 0.005, pattern="diagonal"))
    with pytest.raises(ValueError, match="nonsense"):
        fdem.engines(contact="nonsense")
    with pytest.raises(ValueError, match="gravity"):
        fdem.engines(gravity=(0, float("nan")))
    for bad in (9.81, (0, -9.81, 0), ("down", 0)):  # a scalar, a 3D vector, a word: named, not a TypeError
        with pytest.raises(ValueError, match="gravity"):
            fdem.engines(gravity=bad)
    with pytest.raises(TypeError):
        fdem.engines(contacts=None)
    with pytest.raises(TypeError):
        fdem.engines(damping=0.1)
