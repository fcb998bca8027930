# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.time_steps(linearised=True)['critical_linearised'] (fdem._linearised, doc/notes/stability.md): the critical
step of central differences for the current state's assembled linearisation. Checked against the
dense eigenvalues of stiffness matrices built here by finite differences of the kernels' own forces
(a free CST, a jointed pair open and pressed, two soft triangles pressed flat), against the exact
spectral radius of the damped scheme's amplification matrix, and dynamically: the free jointed
patch of fdem.cases.joint_patch and a heavily damped elastic patch stay bounded at 0.95 x the
estimate and blow up at 1.05 x it."""
import math
import types

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
import _fdem_kernels  # noqa: E402

from fdem.cases import joint_patch  # noqa: E402

E, NU, RHO = 1e9, 0.25, 2000.0
EPS = 1e-7  # finite-difference step, as a fraction of the element size


def _cst_stiffness(X, x, lam, mu):
    """-d f / d x (6 x 6) of the kernel's CST forces at nodes x (reference X), central differences."""
    K = np.zeros((6, 6))
    h = EPS * np.ptp(X)
    for j in range(6):
        dx = np.zeros(6)
        dx[j] = h
        fp = _fdem_kernels.cst_respond(X, x + dx.reshape(3, 2), np.zeros((3, 2)), lam, mu)["forces"]
        fm = _fdem_kernels.cst_respond(X, x - dx.reshape(3, 2), np.zeros((3, 2)), lam, mu)["forces"]
        K[:, j] = -(fp - fm).ravel() / (2 * h)
    return (K + K.T) / 2


def _joint_stiffness(params, h0, x):
    """-d f / d x (8 x 8) of the kernel's joint forces at nodes x (4 x 2), intact state, central differences."""
    K = np.zeros((8, 8))
    h = EPS * h0 * 1e-3  # well inside the slider's cap where the joint is pressed
    for j in range(8):
        dx = np.zeros(8)
        dx[j] = h
        fp = _fdem_kernels.joint_forces(params, h0, x + dx.reshape(4, 2))["forces"]
        fm = _fdem_kernels.joint_forces(params, h0, x - dx.reshape(4, 2))["forces"]
        K[:, j] = -(fp - fm).ravel() / (2 * h)
    return (K + K.T) / 2


def _critical(K, mass, free):
    """2 / sqrt(lambda_max(M^-1 K)) over the free DOFs (lumped masses per node)."""
    m = np.repeat(mass, 2)[free]
    lam = np.linalg.eigvalsh(K[np.ix_(free, free)] / np.sqrt(np.outer(m, m)))[-1]
    return 2 / math.sqrt(lam)


def _dense_body(body, joint_params=None):
    """The dense stiffness of a body's elements (and intact joints) at its current positions."""
    lam, mu = _fdem_kernels.lame_constants(E, NU)
    x, X = body.positions(), body.reference_nodes
    K = np.zeros((2 * len(X),) * 2)
    for t in body.triangles:
        d = np.stack([2 * t, 2 * t + 1], axis=1).ravel()
        K[np.ix_(d, d)] += _cst_stiffness(X[t], x[t], lam, mu)
    if joint_params is not None:
        for nodes, h0 in zip(body.joint_nodes(), body.joint_lengths()):
            d = np.stack([2 * nodes, 2 * nodes + 1], axis=1).ravel()
            K[np.ix_(d, d)] += _joint_stiffness(joint_params, h0, x[nodes])
    return K


def _free(body):
    held = body.prescribed()
    return np.stack([held & 1 == 0, held & 2 == 0], axis=1).ravel()


def _one_triangle(points, mat, **kw):
    return fdem.add_body(types.SimpleNamespace(nodes=np.asarray(points, float), triangles=np.array([[0, 1, 2]])), mat, **kw)


def test_free_element_is_its_dense_eigenvalue_and_the_element_bound_turned_or_not(scene):
    """One free CST: the dense eigenvalue of the kernel's tangent, the elements' own step (one element:
    the same), and unchanged when the element is turned (the tangent turns with it)."""
    X = np.array([[0, 0], [1.0, 0.1], [0.3, 0.8]])
    body = _one_triangle(X, fdem.material(young=E, poisson=NU, density=RHO))
    steps = fdem.time_steps(linearised=True)
    exact = _critical(_dense_body(body), body.masses(), _free(body))
    assert steps["critical_linearised"] == pytest.approx(exact, rel=1e-5)
    assert steps["critical_linearised"] == pytest.approx(steps["critical_elements"], rel=1e-5)
    c, s = math.cos(0.7), math.sin(0.7)
    body.shape.setArray("pos", np.ascontiguousarray(X @ np.array([[c, s], [-s, c]]) + [3.0, -1.0]))
    assert fdem.time_steps(linearised=True)["critical_linearised"] == pytest.approx(exact, rel=1e-5)


def _amplification_critical(K, C, mass, free):
    """The largest h at which central differences with the lagged viscous force,
    x+ = 2 x - x- - h^2 A x - h B (x - x-), keep every eigenvalue of their amplification matrix in
    the unit disc (bisection to 1e-9; no rigid mode: its eigenvalue 1 is defective)."""
    m = np.repeat(mass, 2)[free]
    s = 1 / np.sqrt(np.outer(m, m))
    A, B = K[np.ix_(free, free)] * s, C[np.ix_(free, free)] * s
    identity = np.eye(len(m))

    def radius(h):
        G = np.block([[2 * identity - h * h * A - h * B, -(identity - h * B)], [identity, 0 * identity]])
        return np.max(np.abs(np.linalg.eigvals(G)))

    lo, hi = 0.0, 4 / math.sqrt(np.linalg.eigvalsh(A)[-1])
    while hi - lo > 1e-9 * hi:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if radius(mid) <= 1 + 1e-12 else (lo, mid)
    return lo


@pytest.mark.parametrize("xi_scale", [0.1, 1.0, 5.0])
def test_damped_element_is_safe_and_tight_against_the_amplification_matrix(scene, xi_scale):
    """The viscous step lambda_max(h^2 A + 2 h B) = 4 against the exact stability of the scheme, for
    light to heavy viscosity (eta = xi_scale x sqrt(rho E) x size); critical_elements (omega_max and
    gamma_max of the element taken together) is below both."""
    eta = xi_scale * math.sqrt(RHO * E) * 1.0
    X = [[0, 0], [1.0, 0.1], [0.3, 0.8]]
    body = _one_triangle(X, fdem.material(young=E, poisson=NU, density=RHO, damping=eta))
    body.fix([0])
    body.set_velocity((0.0, 0.0), [1], axes="y")
    lam, mu = _fdem_kernels.lame_constants(E, NU)
    K, C = _dense_body(body), np.zeros((6, 6))
    for j in range(6):  # the viscous forces, linear in the velocities
        dv = np.zeros(6)
        dv[j] = 1e-6
        f = [_fdem_kernels.cst_respond(np.array(X), np.array(X), sgn * dv.reshape(3, 2), lam, mu, eta)["forces"] for sgn in (1, -1)]
        C[:, j] = -(f[0] - f[1]).ravel() / 2e-6
    exact = _amplification_critical(K, (C + C.T) / 2, body.masses(), _free(body))
    steps = fdem.time_steps(linearised=True)
    assert steps["critical_linearised"] <= exact * (1 + 1e-6)
    assert steps["critical_linearised"] > 0.999 * exact  # exact to 1e-10 here: one element's A and B
    assert steps["critical_elements"] <= steps["critical_linearised"] * (1 + 1e-9)


def test_jointed_pair_is_its_dense_eigenvalue_open_and_pressed(scene):
    """A unit square cut along its diagonal into two free elements held by one joint, its law with
    friction: at rest (o = 0, the slider carries nothing) and pressed (o < 0, well inside the slider's
    cap: P_f + P_s in slip), the kernel's joint forces assembled with the elements'."""
    pf, ps, mu = 10 * E, 20 * E, 0.7
    mat = fdem.material(young=E, poisson=NU, density=RHO, normal_penalty=E, shear_penalty=ps, friction=mu)
    mesh = types.SimpleNamespace(nodes=np.array([[0, 0], [1.0, 0], [1, 1], [0, 1]]), triangles=np.array([[0, 1, 2], [0, 2, 3]]))
    body = fdem.add_body(mesh, mat, fracture=fdem.joints(f_t=2e6, c=5e6, phi=0.5, G_I=8.0, G_II=60.0, P_f=pf))
    without_slider = _fdem_kernels.JointParams(2e6, 5e6, 0.5, 8.0, 60.0, pf)
    with_slider = _fdem_kernels.JointParams(2e6, 5e6, 0.5, 8.0, 60.0, pf, friction=mu, friction_penalty=ps)
    at_rest = _critical(_dense_body(body, without_slider), body.masses(), _free(body))
    steps = fdem.time_steps(linearised=True)
    assert steps["critical_linearised"] == pytest.approx(at_rest, rel=1e-5)
    assert steps["critical_linearised"] >= steps["critical_combined"]  # Gershgorin's bound (with P_s) is below
    x = body.positions().copy()
    x[3:] += 1e-6 * np.array([1.0, -1.0]) / math.sqrt(2)  # element 1 moved rigidly into element 0
    body.shape.setArray("pos", np.ascontiguousarray(x))
    pressed = _critical(_dense_body(body, with_slider), body.masses(), _free(body))
    assert fdem.time_steps(linearised=True)["critical_linearised"] == pytest.approx(pressed, rel=1e-4)
    assert pressed < 0.9 * at_rest


@pytest.mark.parametrize("friction, slide", [(0.0, False), (0.5, False), (0.5, True)])
def test_two_soft_triangles_pressed_flat_give_the_flat_punch(scene, friction, slide):
    """Two free equilateral triangles pressed across a common edge of length L (soft elements, E = 1e-6
    P_n): the top mode is the punch between the edges' four nodes, omega^2 = P_n L^2 / (S_d m_node)
    (normal), or P_s / m_node for the shear spring at the edge's middle where friction acts, the pair
    sticks and P_s > P_n L^2 / S_d; sliding along the edge (at the Coulomb cap) the spring drops out."""
    pn, L, depth = 1e9, 1.0, 1e-6
    ps = 5 * pn
    mat = fdem.material(young=1e-6 * pn, poisson=NU, density=RHO, normal_penalty=pn, shear_penalty=ps, friction=friction)
    h = L * math.sqrt(3) / 2
    lower = _one_triangle([[0, -depth / 2], [L, -depth / 2], [L / 2, h]], mat)
    _one_triangle([[0, depth / 2], [L / 2, -h], [L, depth / 2]], mat)
    if slide:  # 1e-7 m a step along the edge: the spring reaches its cap mu F_n (2.3e-7 m of slip) in 3 steps
        lower.set_velocities(np.tile([10.0, 0.0], (3, 1)))
    from yade import O
    O.engines = fdem.engines(contact="energy", dt=1e-8)
    fdem.allow_initial_overlap()
    fdem.run(10 if slide else 1)
    area = L * h / 2
    m_node = RHO * area / 3
    k = max(pn * L ** 2 / area, ps if friction and not slide else 0.0)
    assert fdem.time_steps(linearised=True)["critical_linearised"] == pytest.approx(2 * math.sqrt(m_node / k), rel=1e-3)


def test_a_law_not_linearised_adds_its_worst_case_bound(scene):
    """Munjiza's law is not linearised: its critical_contact adds (2 / critical_contact)^2 to every
    omega^2 (here two apart, free triangles: the element's dense eigenvalue plus that)."""
    mat = fdem.material(young=E, poisson=NU, density=RHO, normal_penalty=10 * E)
    X = np.array([[0, 0], [1.0, 0.1], [0.3, 0.8]])
    body = _one_triangle(X, mat)
    _one_triangle(X + [5.0, 0.0], mat)
    from yade import O
    O.engines = fdem.engines(contact="munjiza")
    steps = fdem.time_steps(linearised=True)
    m = np.repeat(body.masses(), 2)
    omega2 = np.linalg.eigvalsh(_dense_body(body) / np.sqrt(np.outer(m, m)))[-1]
    expected = 2 / math.sqrt(omega2 + (2 / steps["critical_contact"]) ** 2)
    assert steps["critical_linearised"] == pytest.approx(expected, rel=1e-5)


def _elastic_patch(eta, seed=0):
    """A free 4 x 4 Delaunay patch of the elastic material with viscosity eta, random nodal velocities
    of rms 1e-6 m/s, no contact, the elements' time-step check off."""
    from yade import O
    O.reset()
    mat = fdem.material(young=E, poisson=NU, density=RHO, damping=eta)
    body = fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.25, pattern="delaunay"), mat)
    v = np.random.default_rng(seed).standard_normal((len(body.reference_nodes), 2))
    body.set_velocities(1e-6 * (v - v.mean(axis=0)))
    O.engines = fdem.engines(contact=None)
    fdem.engine("mesh_step").checkTimeStep = False
    return body


def _elastic_grows(dt, eta, steps=2000):
    from yade import O
    _elastic_patch(eta)
    O.dt = dt
    e0 = None
    for _ in range(steps):
        fdem.run(1)
        e = fdem.energy()
        e = e["kinetic"] + e["strain"]
        e0 = e if e0 is None else e0
        if not e < 100 * e0:
            return True
    return False


@pytest.mark.parametrize("pattern, eta", [(p, eta) for p in joint_patch.PATTERNS for eta in (0.0, joint_patch.ETA)])
def test_jointed_patch_is_stable_just_below_the_estimate_and_not_just_above(scene, pattern, eta):
    """The free jointed patch (linear regime, issue 9's critical-step case), undamped and at the paper's
    eta: bounded at 0.95 x critical_linearised, growing at 1.05 x it."""
    estimate = joint_patch.build(eta, pattern).info["time_steps"]["critical_linearised"]
    assert not joint_patch.grows(0.95 * estimate, eta, pattern)
    assert joint_patch.grows(1.05 * estimate, eta, pattern)


@pytest.mark.parametrize("xi_scale", [0.0, 0.1])
def test_damped_elastic_patch_is_stable_just_below_the_estimate_and_not_just_above(scene, xi_scale):
    """Elements alone, undamped and with a viscosity that shortens the step by 40 %; the assembled
    mesh's step is longer than the elements' own bound (a node's mass is that of all its elements)."""
    eta = xi_scale * math.sqrt(RHO * E) * 1.0
    _elastic_patch(eta)
    steps = fdem.time_steps(linearised=True)
    estimate = steps["critical_linearised"]
    assert estimate > 1.2 * steps["critical_elements"]  # the assembled mesh: heavier nodes than one element's
    assert not _elastic_grows(0.95 * estimate, eta)
    assert _elastic_grows(1.05 * estimate, eta)
