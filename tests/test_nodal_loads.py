# Permanent nodal loads on the array core (FDemMesh.load, ArrayBody.set_loads): a free body
# accelerates at sum F / m, a held bar settles to the static elongation, the ledger books the loads'
# work to second order in dt (doc/notes/ledger.md, "Nodal loads"), save/load continues bit for bit,
# bad input is refused by name.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from yade import O  # noqa: E402

ROCK = dict(young=10e9, poisson=0.3, density=2500)


def free_block(damping=2e3):
    """A free 20 x 10 mm block (no gravity), pulled and sheared on its right edge and pushed at one
    left corner: it deforms as it accelerates."""
    block = fdem.add_body(fdem.mesh.rectangle(0.02, 0.01, 0.0015), fdem.material(damping=damping, **ROCK), velocity=(0.3, -0.2))
    O.engines = fdem.engines(contact=None, dt="auto")
    right = block.nodes_where(lambda x, y: x > 0.02 - 1e-9)
    block.set_loads((2e3, -5e2), right)
    block.set_loads((0.0, 3e3), block.nodes_where(lambda x, y: (x < 1e-9) & (y < 1e-9)))
    return block


def test_free_body_accelerates_at_the_sum_of_the_loads_over_its_mass(scene):
    """The element forces are internal (they sum to zero per element), so the momentum grows by
    dt sum F per step exactly, and the centre of mass follows YADE's leapfrog of a = sum F / m:
    x_c(n) = x_c(0) + n dt v_c(0) + dt^2 a n (n + 1) / 2 (v(0) is v_{-1/2})."""
    block = free_block()
    m, total = block.masses(), block.loads().sum(axis=0)
    p0, xc0 = m @ block.velocities(), m @ block.positions() / m.sum()
    n = 300
    fdem.run(n)
    dt, a = O.dt, total / m.sum()
    assert np.abs(block.positions() - block.reference_nodes).max() > 1e-6  # it moved and deformed
    assert block.strain_energy() > 0
    dp = m @ block.velocities() - p0
    np.testing.assert_allclose(dp, n * dt * total, rtol=1e-12, atol=1e-12 * np.abs(n * dt * total).max())
    xc = m @ block.positions() / m.sum()
    expected = xc0 + n * dt * p0 / m.sum() + dt**2 * a * n * (n + 1) / 2
    np.testing.assert_allclose(xc, expected, rtol=0, atol=1e-12 * np.abs(expected - xc0).max())
    np.testing.assert_array_equal(block.loads().sum(axis=0), total)  # the loads stay


def homogeneous_stretches(young, poisson, load_per_height):
    """The stretches (lambda_x, lambda_y) of a uniform stretch under the law of kernels/Cst.hpp
    (sigma = lambda/2 (J - 1/J) I + mu/J (B - I)) with sigma_yy = 0 and the dead load carried by
    the current height: sigma_xx lambda_y = P / H (Newton's method)."""
    mu, lam = young / (2 * (1 + poisson)), young * poisson / ((1 + poisson) * (1 - 2 * poisson))

    def residual(z):
        J = z[0] * z[1]
        s = lam / 2 * (J - 1 / J) + mu / J * (z**2 - 1)
        return np.array([s[0] * z[1] - load_per_height, s[1]]) / young

    z = np.ones(2)
    for _ in range(20):
        r = residual(z)
        jac = np.stack([(residual(z + 1e-7 * e) - r) / 1e-7 for e in np.eye(2)], axis=1)
        z = z - np.linalg.solve(jac, r)
    return z


def test_held_bar_settles_to_the_static_elongation(scene):
    """A 100 x 10 mm bar on rollers at x = 0 (x held, the middle node held in y too: symmetric, no
    bending), pulled by a total load P on its right end, distributed as a uniform traction's
    consistent nodal loads (P h/H per node, half at the corners), damped by NewtonIntegrator's
    numerical damping. Plane strain, small strain: delta = (1 - nu^2) P L / (E H). A uniform stretch
    is exactly representable by constant-strain triangles, so the discretisation adds no error:
    the difference from the formula is the finite-strain law's, O(eps) relative (eps = delta / L =
    9.1e-5; measured 0.76 eps), bounded by 2 eps; against the law's own homogeneous solution the
    difference is the settling residual, bounded by 1e-8 relative."""
    L, H, h, P = 0.1, 0.01, 0.0025, 1e4  # P/H = 1 MPa
    bar = fdem.add_body(fdem.mesh.rectangle(L, H, h, pattern="cross"), fdem.material(**ROCK))
    O.engines = fdem.engines(contact=None, dt="auto")
    fdem.engine("newton").damping = 0.5
    left = bar.nodes_where(lambda x, y: x < 1e-9)
    bar.set_velocity((0.0, 0.0), left, axes="x")
    middle = bar.nodes_where(lambda x, y: (x < 1e-9) & (abs(y - H / 2) < 1e-9))
    bar.fix(middle)
    right = bar.nodes_where(lambda x, y: x > L - 1e-9)
    y = bar.reference_nodes[right, 1]
    share = np.where((y < 1e-9) | (y > H - 1e-9), 0.5, 1.0)
    share /= share.sum()
    bar.set_loads(np.stack([P * share, np.zeros(len(right))], axis=1), right)
    bar.set_loads((5e3, 0.0), middle)  # on a held DOF: it moves nothing
    nu, E = ROCK["poisson"], ROCK["young"]
    delta = (1 - nu**2) * P * L / (E * H)
    eps = delta / L
    fdem.run(20000)
    u = bar.positions() - bar.reference_nodes
    assert np.abs(bar.velocities()).max() < 1e-7  # settled: v dt ~ 1e-15 m
    assert np.abs(u[left, 0]).max() == 0.0
    elongation = u[right, 0].mean()
    np.testing.assert_allclose(u[right, 0], elongation, rtol=1e-5)  # a uniform stretch
    assert abs(elongation / delta - 1) < 2 * eps, (elongation, delta)
    stretch = homogeneous_stretches(E, nu, P / H)
    assert abs(elongation / ((stretch[0] - 1) * L) - 1) < 1e-8, (elongation, (stretch[0] - 1) * L)
    # the rollers' reaction -sum f holds the pull P and the load on the pinned node itself
    np.testing.assert_allclose(bar.forces(left)[:, 0].sum(), P + 5e3, rtol=1e-8)


def loaded_block(scale=1.0):
    """test_array_core's block (gravity, viscosity, left edge held, a corner driven) with loads on
    its free right edge and on held nodes of its left edge, at O.dt * scale."""
    block = fdem.add_body(fdem.mesh.rectangle(0.02, 0.01, 0.0015), fdem.material(damping=2e3, **ROCK), velocity=(0.3, -0.2))
    left = block.nodes_where(lambda x, y: x < 1e-9)
    block.fix(left)
    block.set_velocity((0.0, 0.4), block.nodes_where(lambda x, y: (x > 0.02 - 1e-9) & (y > 0.01 - 1e-9)), axes="y")
    O.engines = fdem.engines(contact=None, gravity=(0.0, -9.81), dt="auto")
    O.dt *= scale
    block.set_loads((3e3, -1e3), block.nodes_where(lambda x, y: (x > 0.02 - 1e-9) & (y < 0.01 - 1e-9)))
    block.set_loads((-4e3, 2e3), left)
    return block


def balance():
    e = fdem.energy()
    return e["total"] + e["dissipated"] - e["boundary_work"], e


def test_ledger_with_loads_closes_to_second_order_in_dt(scene):
    """total + dissipated - boundary_work stays constant to O(dt^2) with loads that a script changes
    between runs (the trapezoid of the loads' power F.v_n at whole steps telescopes with the
    leapfrog's kinetic energy for any load history): halving dt cuts the drift >= 3x."""
    drift = []
    for scale in (1.0, 0.5):
        O.reset()
        block = loaded_block(scale)
        c0, e0 = balance()
        span, work = [], []
        for k in range(10):
            if k == 5:  # a script changes the loads mid-run
                right = block.nodes_where(lambda x, y: x > 0.02 - 1e-9)
                block.set_loads((-2e3, 4e3), right[:-1])
            fdem.run(int(round(40 / scale)))
            c, e = balance()
            span.append(c - c0)
            work.append(abs(e["boundary_work"]))
        drift.append(np.abs(span).max() / max(max(work), e["kinetic"], e0["kinetic"]))
    assert drift[0] < 1e-3, drift
    assert drift[0] / drift[1] >= 3.0, drift


def test_loads_work_is_the_potential_of_a_constant_load_to_the_scheme_s_end_terms(scene):
    """On the free block under constant loads F (no prescribed DOF) boundary_work is the loads' work
    alone. The trapezoid of the whole-step powers F.v_n over steps 0 .. N equals the potential
    form F.(x_N - x_0) plus the end terms dt^2/4 F.(a_N - a_0) (doc/notes/ledger.md, "Nodal
    loads"), exactly: asserted to round-off. The ledger after run(k) is that of step k - 1."""
    block = free_block()
    x0, F, m = block.positions().copy(), block.loads(), block.masses()[:, None]
    fdem.run(1)
    assert fdem.energy()["boundary_work"] == 0.0  # no increment before a second whole step
    a0 = block.forces() / m
    fdem.run(298)
    xN = block.positions().copy()
    fdem.run(1)
    aN = block.forces() / m
    potential = float(np.sum(F * (xN - x0)))
    ends = O.dt**2 / 4 * float(np.sum(F * (aN - a0)))
    w = fdem.energy()["boundary_work"]
    assert abs(ends) > 1e-9 * abs(potential)  # the end terms are visible above round-off ...
    assert abs(w - potential - ends) < 1e-12 * abs(potential), (w, potential, ends)  # ... and exact


def test_saved_and_loaded_loads_continue_bit_for_bit(scene, tmp_path):
    block = loaded_block()
    fdem.run(200)
    path = str(tmp_path / "scene.yade.gz")
    O.save(path)
    fdem.run(200)
    straight = (block.positions(), block.velocities(), block.loads(), fdem.energy())
    O.load(path)
    np.testing.assert_array_equal(block.loads(), straight[2])
    fdem.run(200)
    np.testing.assert_array_equal(block.positions(), straight[0])
    np.testing.assert_array_equal(block.velocities(), straight[1])
    assert fdem.energy() == straight[3]


def test_bad_loads_are_refused_by_name(scene):
    block = free_block()
    n = len(block.reference_nodes)
    before = block.loads().copy()
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        block.set_loads((1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match=r"shape \(2, 2\).*\(3, 2\)"):
        block.set_loads([[1.0, 2.0], [3.0, 4.0]], [0, 1, 2])
    with pytest.raises(ValueError, match=r"load \[nan, 1\.0\] on node 4 is not finite"):
        block.set_loads([[0.0, 0.0], [np.nan, 1.0]], [3, 4])
    with pytest.raises(ValueError, match=rf"node index {n} is not in 0 \.\. {n - 1}"):
        block.set_loads((1.0, 0.0), [0, n])
    with pytest.raises(ValueError, match="'abc' is not an array of numbers"):
        block.set_loads("abc")
    np.testing.assert_array_equal(block.loads(), before)  # nothing half-set
    with pytest.raises(ValueError, match=rf"load holds 2 loads, not 1 per node \({n}\)"):
        block.shape.setArray("load", np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"node 1 has the non-finite load \(inf, 0\)"):
        block.shape.setArray("load", np.array([[0.0, 0.0], [np.inf, 0.0]] + [[0.0, 0.0]] * (n - 2)))
    np.testing.assert_array_equal(block.loads(), before)
    block.shape.setArray("load", np.zeros((0, 2)))  # empty: no loads
    np.testing.assert_array_equal(block.loads(), np.zeros((n, 2)))
