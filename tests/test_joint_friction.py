# Tests of the joint's frictional part (kernels/JointLaw.hpp, doc/notes/fracture.md section 9)
# through _fdem_kernels: under compression the cohesion softens and a Coulomb slider of the
# contact's friction mu and stiffness P_s/h0 persists, continuous with the broken interface; the law
# dissipates on every path. Expected values are written out here from the notes' formulas.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import _fdem_kernels as K

# Table 2 of the paper (joints; sample contact friction 0.7 and P_s 62.5 GPa of fdem.cases.uniaxial).
FT, C, PHI, GI, GII, PF = 2e6, 18e6, math.radians(30), 8.0, 60.0, 125e9
MU, PS = 0.7, 62.5e9
H = 1e-3
IZ = K.EVANS_MARATHE_INTEGRAL


def params(softening="exact", **kw):
    args = dict(tensile_strength=FT, cohesion=C, friction_angle=PHI, fracture_energy_I=GI, fracture_energy_II=GII, penalty=PF,
                softening=softening, friction=MU, friction_penalty=PS)
    args.update(kw)
    return K.JointParams(**args)


def advance(p, state, path):
    return [K.joint_point_advance(p, H, state, o, s) for o, s in path]


def line(a, b, n):
    return [tuple(np.asarray(a, float) + (np.asarray(b, float) - np.asarray(a, float)) * t) for t in np.linspace(0, 1, n + 1)[1:]]


def test_friction_parameters_are_validated():
    for name, bad in [("friction", -0.1), ("friction", float("nan")), ("friction_penalty", -1.0), ("friction_penalty", float("inf"))]:
        with pytest.raises(ValueError, match=name):
            params(**{name: bad})
    p = params()
    assert p.friction == MU and p.friction_penalty == PS
    # Without the contact's values there is no slider: the defaults of older callers.
    q = K.JointParams(FT, C, PHI, GI, GII, PF)
    assert q.friction == 0 and q.friction_penalty == 0


@pytest.mark.parametrize("softening", ["exact", "codes"])
def test_shear_under_constant_compression_through_failure(softening):
    # mu = tan(phi): the slider's cap F = mu |sigma| is constant along the path.
    p = params(softening, friction=math.tan(PHI))
    o1 = -1e-7
    sigma = PF / H * o1
    F = math.tan(PHI) * -sigma
    k = PS / H
    lim = K.joint_limits(p, H, o1)
    sp, st_ = lim["peak_slip"], lim["softening_slip"]
    assert lim["shear_strength"] == C and math.isclose(lim["compression"], -sigma, rel_tol=1e-15)
    assert math.isclose(sp, 2 * H * C / PF, rel_tol=1e-15)  # the cohesive part's, unmoved by the compression
    state = K.JointPointState()
    advance(p, state, line((0, 0), (o1, 0), 10))
    # Steps end at s_p and at failure (D = 1), where z has its kinks: Simpson is then O(step^5) per leg.
    s_end = sp + 1.2 * st_
    slips = np.concatenate([np.linspace(0, sp, 21)[1:], np.linspace(sp, sp + st_, 4001)[1:], np.linspace(sp + st_, s_end, 101)[1:]])
    tau = []
    for s in slips:
        r = K.joint_point_advance(p, H, state, o1, s)
        D = max(0.0, (s - sp) / st_)
        g = (2 - s / sp) * s / sp if s < sp else 1.0
        expected = C * g * K.evans_marathe_z(D) + min(k * s, F)
        assert math.isclose(r["tau"], expected, rel_tol=1e-12), (s, r["tau"], expected)
        assert r["sigma"] == sigma
        tau.append(r["tau"])
    # The peak is c + tan(phi) |sigma| to the envelope's resolution; the residual is mu |sigma|, exactly.
    assert max(tau) <= C + F and max(tau) > 0.99 * (C + F)
    failed = slips >= sp + st_
    assert r["branch"] == "failed" and all(t == F for t, f in zip(tau, failed) if f)
    # Energy: the cohesion dissipates its pre-peak and softening work, (2/3) c s_p + I_z c s_t (G_II with
    # the exact softening), the slider F (s_end - F/k), and the stored energy is the compression's and
    # the slider's.
    friction = F * (s_end - F / k)
    assert math.isclose(state.friction_work, friction, rel_tol=1e-12)
    cohesive = 2 / 3 * C * sp + IZ * C * st_
    if softening == "exact":
        assert math.isclose(IZ * C * st_, GII, rel_tol=1e-14)
    assert math.isclose(r["stored_energy"], PF / H * o1**2 / 2 + F**2 / (2 * k), rel_tol=1e-12)
    assert math.isclose(r["dissipated"] - state.friction_work, cohesive, rel_tol=1e-9)


def test_element_breaks_with_the_contact_traction():
    # The 4-node element sheared uniformly under constant compression: the three points fail together and
    # the element breaks; the shear traction of the step before is mu |sigma| to within one step's change
    # (the contact then carries mu |sigma| on the broken interface: no jump).
    p = params()
    o1 = -1e-7
    F = MU * PF / H * -o1  # z = 0 at failure: mu(0) = mu
    lim = K.joint_limits(p, H, o1)
    st_ = K.JointElementState()
    x0 = np.array([[0.0, 0.0], [H, 0.0], [H, 0.0], [0.0, 0.0]])
    taus = []
    for o, s in line((0, 0), (o1, 0), 10) + line((o1, 0), (o1, lim["peak_slip"] + 1.1 * lim["softening_slip"]), 4000):
        x = x0.copy()
        x[:2] += (s, o)
        r = K.joint_element_advance(p, H, st_, x)
        if r["broken"]:
            break
        taus.append(r["points"][1]["tau"])
        forces = r["forces"]
    assert st_.broken
    last, before = taus[-1], taus[-2]
    assert 0 < last - F <= 1.01 * (before - last)
    assert (last - F) / F < 2e-4
    # The nodes of A feel the traction over the length: -h tau along the slip.
    assert math.isclose(-(forces[0, 0] + forces[1, 0]), H * last, rel_tol=1e-9)
    # The element's friction dissipation is the slider's, per unit length times h0.
    assert r["friction_dissipated"] > 0 and math.isclose(r["friction_dissipated"], H * st_.points[1].friction_work, rel_tol=1e-12)


STEPS = 50  # per leg of the cycles; each step evaluates the law at its midpoint and end


def cycle_work(p, path):
    state = K.JointPointState()
    for a, b in zip([(0.0, 0.0)] + path[:-1], path):
        r = advance(p, state, line(a, b, STEPS))[-1]
    return state, r


def release_dissipation(T, F, k, n=2 * STEPS):
    """What the slider dissipates while the compression is released linearly in n evaluations, from
    the cap F to 0, starting at traction T <= F: each evaluation that binds slides by
    (min(F_prev, T) - F_i)/k at F_i (the return mapping's tau_n ds_f); T^2/(2k) as n grows."""
    caps = F * (1 - np.arange(n + 1) / n)
    return sum(f * (min(f0, T) - f) / k for f0, f in zip(caps[:-1], caps[1:]) if f < T)


@pytest.mark.parametrize("order", ["slip first", "compress first"])
@pytest.mark.parametrize("s_scale", [0.9, 0.02])
def test_compression_shear_cycles_dissipate(order, s_scale):
    # The cycle that returned 0.36 J/m^2 with the former law (f_s = c - sigma tan(phi) softening with z)
    # now dissipates what the slider slid. Cap F = tan(phi) |sigma_1| (no damage), slider stiffness k:
    # it slides by s1 - F/k at F if k s1 > F, and the release lets its traction T = min(k s1, F) go:
    # W = F max(0, s1 - F/k) + T^2/(2k), which is F s1 - F^2/(2k) or k s1^2/2. The release is the one
    # leg where the cap moves while the slider slides: there the return mapping books tau_n ds_f per
    # evaluation, a right Riemann sum of the continuum's T^2/(2k) (release_dissipation). The cohesive
    # part, below its peak and independent of o, does no work over the cycle.
    p = params()
    o1 = -1e-7
    s1 = s_scale * 2 * H * C / PF
    F = math.tan(PHI) * PF / H * -o1
    k = PS / H
    T = min(k * s1, F)
    path = [(0.0, s1), (o1, s1), (o1, 0.0), (0.0, 0.0)] if order == "slip first" else [(o1, 0.0), (o1, s1), (0.0, s1), (0.0, 0.0)]
    state, r = cycle_work(p, path)
    assert r["max_damage"] == 0 and r["stored_energy"] == 0
    expected = F * max(0.0, s1 - F / k) + release_dissipation(T, F, k)
    assert expected > 0 and math.isclose(r["work"], expected, rel_tol=1e-9)
    continuum = F * s1 - F**2 / (2 * k) if k * s1 > F else k * s1**2 / 2
    # The Riemann sum's error: (dF)^2/(2k) per binding evaluation, dF = F/n, at most T/dF + 1 of them.
    dF = F / (2 * STEPS)
    assert 0 < continuum - expected <= (T + dF) * dF / (2 * k)
    assert math.isclose(r["dissipated"], r["work"], rel_tol=1e-12) and math.isclose(state.friction_work, r["work"], rel_tol=1e-9)
    # Without friction (P_s = 0) the same cycle does no work at all.
    _, r0 = cycle_work(params(friction_penalty=0.0), path)
    assert abs(r0["work"]) <= 1e-12 * C * s1


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.floats(-10.0, 1.1), st.floats(-1.1, 1.1)), min_size=2, max_size=12),
       st.sampled_from([0.0, 0.3, 0.7]), st.sampled_from(["codes", "exact"]), st.sampled_from([0.0, PHI]))
def test_random_paths_never_decrease_the_dissipation(waypoints, mu, softening, phi):
    # Random piecewise-linear paths in tension and deep compression (down to sigma = -20 f_t, where the
    # slider's cap exceeds the cohesion), 30 steps per leg: the cumulative dissipation, the slider's
    # share of it and the damage never decrease.
    p = params(softening, friction=mu, friction_angle=phi)
    lim = K.joint_limits(p, H, 0.0)
    op, ot, sp, st_ = lim["peak_opening"], lim["softening_opening"], lim["peak_slip"], lim["softening_slip"]
    state = K.JointPointState()
    prev = (0.0, 0.0)
    last_d = last_f = max_d = scale = 0.0
    for u, v in waypoints:
        target = (u * (op + ot) if u > 0 else u * op, v * (sp + st_))
        for t in np.linspace(0, 1, 31)[1:]:
            r = K.joint_point_advance(p, H, state, prev[0] + t * (target[0] - prev[0]), prev[1] + t * (target[1] - prev[1]))
            scale = max(scale, abs(r["work"]), r["stored_energy"])
            tol = 1e-12 * scale + 1e-290  # rounding; subnormal products below 1e-290 (test_joint_kernel.py)
            assert r["max_damage"] >= max_d and state.friction_work >= last_f - tol
            assert r["dissipated"] >= last_d - tol, (r, last_d)
            assert abs(r["friction_stress"]) <= r["friction_limit"]
            max_d, last_d, last_f = r["max_damage"], r["dissipated"], state.friction_work
        prev = target
    assert last_d >= -1e-12 * scale - 1e-290


@settings(max_examples=80, deadline=None)
@given(st.floats(0.0, 1.5), st.floats(0.0, 1.5), st.sampled_from(["codes", "exact"]),
       st.lists(st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)), min_size=2, max_size=10), st.integers(1, 30))
def test_single_evaluation_legs_are_the_simpson_legs(pre_o, pre_s, softening, waypoints, steps):
    # A leg inside the peaks whose slider the midpoint does not move takes one evaluation (kernels/
    # JointLaw.hpp, advanceLeg), its work the potential's difference: the same tractions and state as
    # Simpson's two evaluations, bit for bit, and the same work to rounding. Intact (pre = 0) or damaged
    # first (pre > 1: past a peak, then inside the peaks on the secants), in tension and compression.
    p = params(softening)
    lim = K.joint_limits(p, H)
    op, sp = lim["peak_opening"], lim["peak_slip"]
    a, b = K.JointPointState(), K.JointPointState()
    for st_ in (a, b):
        r = K.joint_point_advance(p, H, st_, pre_o * op, pre_s * sp, simpson=True)
    prev = (a.opening, a.slip)
    scale = max(abs(r["work"]), r["stored_energy"])  # the work's round-off is relative to the largest energy on the path
    for u, v in waypoints:
        target = (u * op * (1 if u > 0 else 5), v * sp)
        for t in np.linspace(0, 1, steps + 1)[1:]:
            o, s = prev[0] + t * (target[0] - prev[0]), prev[1] + t * (target[1] - prev[1])
            ra = K.joint_point_advance(p, H, a, o, s)
            rb = K.joint_point_advance(p, H, b, o, s, simpson=True)
            for key in ("sigma", "tau", "friction_stress", "friction_slip", "max_damage", "normal_secant", "shear_secant",
                        "stored_energy", "friction_work", "branch"):
                assert ra[key] == rb[key], (key, ra[key], rb[key])
            for name in ("max_damage", "normal_secant", "shear_secant", "opening", "slip", "friction_slip", "friction_stress"):
                assert getattr(a, name) == getattr(b, name), name
            scale = max(scale, abs(rb["work"]), rb["stored_energy"], abs(ra["sigma"] * o), abs(ra["tau"] * s))
            assert abs(ra["work"] - rb["work"]) <= 1e-13 * scale, (ra["work"], rb["work"], scale)
        prev = target
