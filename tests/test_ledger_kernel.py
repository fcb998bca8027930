# Tests of the whole-step energy ledger (kernels/Ledger.hpp) through the _fdem_kernels binding,
# without YADE: point masses stepped by leapfrog here, as NewtonIntegrator does,
#   v_{n+1/2} = v_{n-1/2} + dt a_n,   x_{n+1} = x_n + dt v_{n+1/2},
# with the ledger evaluated at the whole steps n.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import _fdem_kernels as K

EPS = np.finfo(float).eps
ZERO = np.zeros(2)


def leapfrog(mass, x0, v0, force_of, gravity, dt, steps, half_step_start=True, prescribed=(False, False)):
    """Whole-step ledger rows (t, x, v_whole, kinetic, gravity, boundary_power) of one node."""
    x, g = np.array(x0, float), np.asarray(gravity, float)
    node = K.LedgerNode(mass, x, v0, force_of(x, 0.0), prescribed)
    v = K.half_step_start_velocity(node, g, dt) if half_step_start else np.array(v0, float)
    rows = []
    for n in range(steps + 1):
        t = n * dt
        node = K.LedgerNode(mass, x, v, force_of(x, t), prescribed)
        # as FDemMeshStep: after a half-step start the given velocity is the one at t = 0
        w = np.array(v0, float) if (n == 0 and half_step_start) else K.whole_step_velocity(node, g, dt)
        e = K.node_energy(node, w, g)
        rows.append((t, x.copy(), w, e["kinetic"], e["gravity"], e["boundary_power"]))
        for d in range(2):
            if not prescribed[d]:
                v[d] += dt * (node.force[d] / mass + g[d])
        x = x + dt * v
    return rows


def test_whole_step_velocity_is_the_half_kick_on_free_dofs_only():
    node = K.LedgerNode(2.0, ZERO, [1.0, -3.0], [4.0, 6.0], (False, True))
    v = K.whole_step_velocity(node, [0.0, -10.0], 0.5)
    assert v[0] == 1.0 + 0.25 * (4.0 / 2.0) and v[1] == -3.0  # prescribed y keeps its velocity


def test_half_step_start_then_half_kick_returns_the_initial_velocity():
    node = K.LedgerNode(2.0, ZERO, [1.0, -3.0], [4.0, 6.0])
    v_half = K.half_step_start_velocity(node, [0.0, -10.0], 0.5)
    np.testing.assert_array_equal(v_half, [1.0 - 0.25 * 2.0, -3.0 - 0.25 * (3.0 - 10.0)])
    back = K.whole_step_velocity(K.LedgerNode(2.0, ZERO, v_half, [4.0, 6.0]), [0.0, -10.0], 0.5)
    np.testing.assert_array_equal(back, [1.0, -3.0])  # exact here: every number is a short binary fraction


def test_node_energy_terms():
    node = K.LedgerNode(3.0, [2.0, 5.0], [7.0, -1.0], [4.0, 6.0], (True, False))
    e = K.node_energy(node, np.array([7.0, 2.0]), np.array([0.0, -10.0]))
    assert e["kinetic"] == 3.0 * (49.0 + 4.0) / 2
    assert e["gravity"] == 3.0 * 10.0 * 5.0  # -m g . x
    assert e["boundary_power"] == -(4.0 + 0.0) * 7.0  # -(f + m g) v on the prescribed x only


@settings(max_examples=60, deadline=None)
@given(mass=st.floats(1e-3, 1e3), gy=st.floats(-20.0, 20.0), vx=st.floats(-5.0, 5.0), vy=st.floats(-5.0, 5.0),
       dt=st.floats(1e-4, 1e-1), half=st.booleans())
def test_constant_force_ledger_is_exact(mass, gy, vx, vy, dt, half):
    """Under a constant force leapfrog's whole-step velocities are linear in t and its positions
    quadratic, so kinetic + gravity potential is constant to round-off, at any dt and either start."""
    g = np.array([0.0, gy])
    rows = leapfrog(mass, [0.3, -0.2], [vx, vy], lambda x, t: ZERO, g, dt, 50, half)
    total = np.array([r[3] + r[4] for r in rows])
    scale = mass * (vx * vx + vy * vy + (gy * 50 * dt) ** 2 + abs(gy) * (1 + 50 * dt * (5 + 50 * dt * abs(gy))))
    assert np.abs(total - total[0]).max() <= 200 * EPS * scale
    if half:  # the half-step start: x(t) = x0 + v0 t + g t^2 / 2
        t, x = rows[-1][:2]
        # 50 roundings of x += v dt, each up to an ulp of the coordinate: the bound scales with |x| in each axis
        exact = np.array([0.3 + vx * t, -0.2 + vy * t + gy * t * t / 2])
        scale = 1 + np.array([abs(vx) * t, abs(vy) * t + abs(gy) * t * t])
        assert np.all(np.abs(x - exact) <= 100 * EPS * scale), (x - exact, scale)


def test_prescribed_dof_boundary_work_balances_gravity_exactly():
    """A node pulled up at a prescribed 0.5 m/s against gravity: the trapezoid of the constant
    boundary power -(f + m g) v equals the gain of potential energy to round-off."""
    mass, g, dt, steps = 2.0, np.array([0.0, -9.81]), 1e-3, 400
    rows = leapfrog(mass, ZERO, [0.0, 0.5], lambda x, t: ZERO, g, dt, steps, prescribed=(False, True))
    work = sum(K.work_increments(0.0, a[5], 0.0, b[5], dt)[1] for a, b in zip(rows, rows[1:]))
    gain = rows[-1][4] - rows[0][4]
    assert gain == pytest.approx(mass * 9.81 * 0.5 * steps * dt, rel=1e-12)
    assert abs(work - gain) <= 1e-12 * gain


def test_harmonic_oscillator_ledger_closes_to_second_order():
    """m = k = 1 from x = 0, v = 1 over 10 periods: velocity Verlet keeps
    H~ = v^2/2 + x^2 (1 - dt^2/4)/2 exactly, so E = v^2/2 + x^2/2 deviates by at most
    (dt^2/4)/(1 - dt^2/4) of E(0): the order is 2, and the bound is attained."""
    def drift(dt):
        steps = int(round(20 * math.pi / dt))
        rows = leapfrog(1.0, ZERO, [1.0, 0.0], lambda x, t: -x, ZERO, dt, steps)
        E = np.array([r[3] + 0.5 * r[1] @ r[1] for r in rows])
        return np.abs(E - E[0]).max() / E[0]

    d1, d2 = drift(0.02), drift(0.01)
    for d, dt in ((d1, 0.02), (d2, 0.01)):
        bound = (dt * dt / 4) / (1 - dt * dt / 4)
        assert bound * (1 - 1e-3) < d <= bound * (1 + 1e-9)
    assert math.log2(d1 / d2) == pytest.approx(2.0, abs=1e-3)  # measured order


def test_half_step_velocities_would_leave_first_order():
    """The same oscillator with the kinetic energy of v_{n-1/2}: its error is O(dt), which is why
    the ledger synchronises to whole steps."""
    def drift(dt):
        x, v, worst = 0.0, 1.0 - 0.0, 0.0  # x0 = 0: a0 = 0, so v_{-1/2} = v0
        for _ in range(int(round(2 * math.pi / dt))):
            worst = max(worst, abs(0.5 * v * v + 0.5 * x * x - 0.5))
            v -= dt * x
            x += dt * v
        return worst / 0.5

    assert math.log2(drift(0.02) / drift(0.01)) == pytest.approx(1.0, abs=0.02)


def test_trapezoid_work_of_a_linear_power_is_exact():
    a, b, dt, steps = 3.0, -2.5, 0.125, 64  # P(t) = a + b t over [0, 8]
    P = [a + b * n * dt for n in range(steps + 1)]
    diss, bound = 0.0, 0.0
    for p0, p1 in zip(P, P[1:]):
        d, w = K.work_increments(p0, -p0, p1, -p1, dt)
        diss, bound = diss + d, bound + w
    T = steps * dt
    assert diss == a * T + b * T * T / 2 and bound == -diss  # binary fractions: exact


def test_viscous_dissipation_matches_the_kinetic_energy_lost_to_second_order():
    """A mass on a dashpot f = -c v, its force from the whole-step velocity lagged by half a step
    as FDemMeshStep's (it sees v_{n-1/2}): KE(0) - KE(T) - dissipation = O(dt^2)."""
    def residual(dt):
        m, c, v, diss, prev, T = 1.0, 2.0, 1.0, 0.0, None, 1.0
        ke0 = None
        for n in range(int(round(T / dt)) + 1):
            f = -c * v  # the viscous force, from the velocity the engine sees
            w = K.whole_step_velocity(K.LedgerNode(m, ZERO, [v, 0.0], [f, 0.0]), ZERO, dt)
            p = K.viscous_power(np.array([[f, 0.0], [0, 0], [0, 0]]), np.array([w, [0, 0], [0, 0]]))
            if prev is not None:
                diss += K.work_increments(prev, 0.0, p, 0.0, dt)[0]
            prev, ke = p, 0.5 * m * w @ w
            ke0 = ke if ke0 is None else ke0
            v += dt * f / m
        return abs(ke0 - ke - diss)

    r1, r2 = residual(0.01), residual(0.005)
    assert r1 < 1e-4 and math.log2(r1 / r2) == pytest.approx(2.0, abs=0.05)


def test_viscous_power_is_minus_force_dot_velocity():
    f = np.array([[1.0, 2.0], [-3.0, 0.5], [0.0, -1.0]])
    v = np.array([[0.5, 0.25], [2.0, -4.0], [8.0, 1.0]])
    assert K.viscous_power(f, v) == -(0.5 + 0.5 - 6.0 - 2.0 + 0.0 - 1.0)


def test_bad_input_raises():
    with pytest.raises(ValueError, match="mass"):
        K.LedgerNode(0.0, ZERO, ZERO, ZERO)
    node = K.LedgerNode(1.0, ZERO, ZERO, ZERO)
    with pytest.raises(ValueError, match="dt"):
        K.whole_step_velocity(node, ZERO, 0.0)
    with pytest.raises(ValueError, match="dt"):
        K.half_step_start_velocity(node, ZERO, -1.0)
    with pytest.raises(ValueError, match="dt"):
        K.work_increments(0.0, 0.0, 0.0, 0.0, float("nan"))


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-3, 1e3), finite, finite, finite, finite)
def test_a_kicks_booked_work_is_the_kinetic_energy_it_changes(mass, vx, vy, jx, jy):
    # kernels/Ledger.hpp kickNode: m/2 (|v'|^2 - |v|^2) = J . (v + v')/2 exactly in real numbers;
    # here to round-off of the energies involved
    v, J = np.array([vx, vy]), np.array([jx, jy])
    after, boundary = K.kick(mass, v, J)
    np.testing.assert_array_equal(after, v + J / mass)
    assert boundary == 0.0
    dK = mass / 2 * (after @ after - v @ v)
    work = J @ (v + after) / 2
    scale = mass / 2 * (after @ after + v @ v) + abs(J) @ (abs(v) + abs(after))
    assert abs(dK - work) <= 8 * EPS * scale


def test_a_prescribed_dof_keeps_its_velocity_and_its_reaction_does_the_work():
    after, boundary = K.kick(2.0, [1.5, -3.0], [4.0, 6.0], prescribed=(True, False))
    np.testing.assert_array_equal(after, [1.5, -3.0 + 6.0 / 2.0])
    assert boundary == -4.0 * 1.5  # the reaction -J holds x at its velocity


def test_a_loads_work_is_its_impulse_at_the_kicks_mean_velocity():
    # the load's impulse (1, 0) is part of J: its work (1, 0) . (v + v')/2 joins the boundary work
    after, boundary = K.kick(2.0, [1.0, 0.0], [3.0, 0.0], load_impulse=[1.0, 0.0])
    assert after[0] == 2.5 and boundary == 1.0 * (1.0 + 2.5) / 2
    with pytest.raises(ValueError, match="mass"):
        K.kick(0.0, [0.0, 0.0], [1.0, 0.0])
