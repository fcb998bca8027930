# SPDX-License-Identifier: GPL-2.0-or-later
"""The paper's cases 3.1, 3.2, 3.4 and 3.5 built with the depth potential (model energy/depth,
doc/depth_potential.md), each against its analytical value: momentum and a second-order ledger in
the collision, Eqs. 34-35 on the incline, the force (sqrt 3/4) P d^2 at 90 degrees while the
overlap of 3.4 lies in Block-1's sub-triangle BOC (and its mirror symmetry outside it), and the
flat punch's P delta (L - delta/2) with no tangential force under 3.5's pure normal approach."""
import math

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
from fdem import models  # noqa: E402
from fdem.cases import collision, incline, normal_direction, tangential  # noqa: E402

MODEL = "energy/depth"


@pytest.mark.parametrize("case", (collision, incline, normal_direction, tangential), ids=lambda c: c.__name__)
def test_the_case_lists_the_depth_model(case):
    assert MODEL in case.MODELS and MODEL in models.OPT_IN_MODELS


# --- 3.1 collision ------------------------------------------------------------------------------
def _collision(dt, steps):
    """The collision on 2 mm elements, 20 um apart (they meet after 40 us): (max |p - p0| / |p0|,
    max |ledger - ledger0| / ledger0, v1, v2 at the end)."""
    built = collision.build(MODEL, dt=dt, mesh=2.0, gap=2e-5)
    b1, b2 = built["block1"], built["block2"]
    p0 = b1.momentum() + b2.momentum()
    fdem.run(1)
    e0 = fdem.energy()
    dp, ledger = [], []

    def sample():
        e = fdem.energy()
        dp.append(np.abs(b1.momentum() + b2.momentum() - p0).max())
        ledger.append(e["total"] + e["dissipated"] - e0["total"] - e0["dissipated"])

    fdem.run(int(round(steps / dt)), 20, sample)
    p = np.linalg.norm(p0)
    return max(dp) / p, max(np.abs(ledger)) / (e0["total"] + e0["dissipated"]), b1.velocity()[0], b2.velocity()[0]


def test_collision_conserves_momentum_and_closes_its_ledger_to_second_order(scene):
    """Measured: momentum 6.2e-16 of m v0 at both steps; ledger 3.34e-4 at the paper's dt and 8.38e-5 at
    dt/2 (ratio 3.98: the integrator's O(dt^2), no error of the model's own); v1 = 0.091, v2 = 0.409 m/s."""
    full, half = _collision(1.0, COLLISION_STEPS), _collision(0.5, COLLISION_STEPS)
    assert full[0] < 1e-14 and half[0] < 1e-14
    assert 3.0 < full[1] / half[1] < 5.0
    assert full[2] < full[3]   # the blocks separated: block 2 ahead of block 1


COLLISION_STEPS = 3000


# --- 3.2 incline --------------------------------------------------------------------------------
INCLINE_DURATION, INCLINE_SETTLE = 1e-3, 3e-4


def _incline(mu, duration=INCLINE_DURATION, settle=INCLINE_SETTLE):
    """The quick incline with friction mu: (|v/v_a - 1| at the end, v_a = Eq. 34's a T, or for a block
    that sticks its speed over g sin psi T; the relative errors of the mean F_n and F_s over the
    samples after ``settle`` against Eqs. 35-36)."""
    from yade import O
    built = incline.build(MODEL, mu=mu, height=incline.HEIGHT_QUICK)
    block, base = built["block"], built["incline"]
    fn_a, fs_a = incline.analytical_forces(mu, block.mass())
    forces = []

    def sample():
        if O.time >= settle:
            forces.append(block.contact_force(base))

    fdem.run(int(round(duration / built.dt)), 20, sample)
    v, v_a = block.velocity() @ incline.TANGENT, incline.velocity(mu, O.time)
    f = np.mean(forces, axis=0)
    v_err = abs(v / v_a - 1) if v_a > 0 else abs(v) / (incline.G * math.sin(incline.PSI) * O.time)
    return v_err, abs(f @ incline.NORMAL / fn_a - 1), abs(-(f @ incline.TANGENT) / fs_a - 1)


def test_incline_slides_and_sticks_by_eqs_34_to_36(scene):
    """mu = 0.2 slides with a = g (sin psi - mu cos psi), F_n = m g cos psi, F_s = mu F_n; mu = 0.8
    sticks, F_s = m g sin psi (1 ms, forces averaged over t >= 0.3 ms, the block settling from just
    touching). Measured: mu = 0.2: v 2.8e-11, F_n 1.3e-9, F_s 1.3e-9; mu = 0.8: creep 1.8e-7 of
    g sin psi T, F_n 9.5e-7, F_s 2.8e-6 (the settling oscillation, undamped by the sticking contact)."""
    v_err, fn_err, fs_err = _incline(0.2)
    assert v_err < 1e-9 and fn_err < 1e-8 and fs_err < 1e-8
    creep, fn_err, fs_err = _incline(0.8)
    assert creep < 1e-6 and fn_err < 1e-5 and fs_err < 3e-5


# --- 3.4 normal direction -----------------------------------------------------------------------
def _force_at_apex(x):
    """Block-1's contact force with the apex of Block-2 at x (one step, every DOF prescribed)."""
    v = normal_direction.V0
    built = normal_direction.build(MODEL, velocity=v, duration=2 * (normal_direction.L1 / 2 - x) / v)
    fdem.run(1)
    return built["block1"].contact_force(built["block2"])


def test_normal_direction_is_exact_while_the_overlap_lies_in_boc(scene):
    """Inside BOC the force is (sqrt 3/4) P d^2 along +y to round-off; outside it Block-1's depth
    follows its sloped edge AB (or AC), the force tilts, and mirror positions give mirror forces."""
    d, L1 = normal_direction.DEPTH, normal_direction.L1
    f0 = normal_direction.depth_normal_force()
    for x in np.linspace(math.sqrt(3) * d, L1 - math.sqrt(3) * d, 7):
        assert normal_direction.overlap_in_boc(x)
        fx, fy = _force_at_apex(x)
        assert fy == pytest.approx(f0, rel=1e-13)
        assert abs(fx) < 1e-13 * f0
    x = normal_direction.start_apex_x()
    assert not normal_direction.overlap_in_boc(x)
    left, right = _force_at_apex(x), _force_at_apex(L1 - x)
    assert abs(math.degrees(math.atan2(left[1], left[0])) - 90) > 1.0
    assert right == pytest.approx([-left[0], left[1]], rel=1e-12, abs=1e-12 * f0)


# --- 3.5 tangential force -----------------------------------------------------------------------
def test_rigid_approach_gives_the_flat_punch_force_and_no_tangential_force(scene):
    """Rigid drive at ten times the paper's speed: after the gap is closed the force is the flat
    punch's P delta (L - delta/2), P = P_n/DEPTH_LENGTH, on the two element pairs together (the
    base pair and the upper triangle's corner), and there is no tangential force."""
    v = 10 * tangential.V0
    built = tangential.build(MODEL, velocity=v)
    block1, block2 = built["block1"], built["block2"]
    assert built.dt == tangential.DT and not built.capped
    fdem.record_pairs()  # the pairs' shear forces
    fdem.run(3000)   # 1.2 ms: 0.1 mm past the first touch
    depth = tangential.H2 - block1.positions()[:, 1].min() - v * built.dt
    fx, fy = block1.contact_force(block2)
    assert fy == pytest.approx(float(tangential.depth_rigid_normal_force(depth)), rel=1e-12)
    assert abs(fx) < 1e-12 * fy
    pairs = block1.contact_pairs(block2)
    assert len(pairs["elements"]) == 2  # the base pair and the upper triangle's corner
    shear = np.linalg.norm(pairs["shear_force"], axis=1).sum()
    assert shear < 1e-12 * fy
