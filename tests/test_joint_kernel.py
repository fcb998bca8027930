# Tests of the cohesive joint law and 4-node joint element (kernels/JointLaw.hpp, kernels/Joint.hpp)
# through the _fdem_kernels binding, without YADE. The law is restated in doc/notes/fracture.md
# section 1 and algorithms.md D; the expected values here are computed independently from those
# formulas (reference_law below), and the notes' printed numbers are checked as printed.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import _fdem_kernels as K
from kernel_helpers import assert_printed, cross, rot

# Table 2 of the paper; the contact's friction and tangential penalty of fdem.cases.uniaxial's sample,
# which the joint's slider takes where a test passes them (FRICTION).
FT, C, PHI, GI, GII, PF = 2e6, 18e6, math.radians(30), 8.0, 60.0, 125e9
MU, PS = 0.7, 62.5e9
FRICTION = dict(friction=MU, friction_penalty=PS)
H_NOTES_D = 1e-3  # algorithms.md D
H_TABLE2 = 0.714e-3  # fracture.md 2 (50 mm / 70, as printed)


def params(softening="codes", pf=PF, **kw):
    args = dict(tensile_strength=FT, cohesion=C, friction_angle=PHI, fracture_energy_I=GI, fracture_energy_II=GII, penalty=pf, softening=softening)
    args.update(kw)
    return K.JointParams(**args)


# ---------------------------------------------------------------------------------------------
# the law written out independently (mpmath for the integral of z, scipy for the rest)

A_, B_, C_ = 0.63, 1.8, 6.0


def z_ref(D):
    if D >= 1:
        return 0.0
    amp = (A_ + B_ - 1) / (A_ + B_)
    rate = (A_ + C_ * B_) / ((A_ + B_) * (1 - A_ - B_))
    return (1 - amp * math.exp(D * rate)) * (A_ * (1 - D) + B_ * (1 - D) ** C_)


def z_integral_mp():
    mpmath.mp.dps = 30
    a, b, c = mpmath.mpf("0.63"), mpmath.mpf("1.8"), mpmath.mpf(6)
    amp, rate = (a + b - 1) / (a + b), (a + c * b) / ((a + b) * (1 - a - b))
    return float(mpmath.quad(lambda D: (1 - amp * mpmath.exp(D * rate)) * (a * (1 - D) + b * (1 - D) ** c), [0, 1]))


IZ = quad(z_ref, 0, 1, epsabs=1e-14, epsrel=1e-14, limit=200)[0]


def limits_ref(h, o, softening="codes", pf=PF, ft=FT, c=C, phi=PHI, gI=GI, gII=GII):
    k = pf / h
    fs = c  # the cohesive part's strength: the compression acts through the slider (reference_law)
    op, sp = 2 * h * ft / pf, 2 * h * fs / pf
    if softening == "codes":
        ot, st_ = max(3 * gI / ft, 2 * op), max(3 * gII / fs, 2 * sp)
    else:
        ot, st_ = gI / (IZ * ft), gII / (IZ * fs)
    return dict(fs=fs, op=op, sp=sp, ot=ot, st=st_, k=k, compression=max(0.0, -k * o))


def reference_law(h, o, s, softening="codes", pf=PF, mu=0.0, ps=0.0):
    """(sigma, tau, D) of the envelope at (o, s), virgin point: the notes' cohesive law with f_s = c,
    plus, under compression, the slider from rest, clamp((P_s/h) s, +-mu(z) |sigma|),
    mu(z) = mu + (tan(phi) - mu) z (doc/notes/fracture.md section 9)."""
    L = limits_ref(h, o, softening, pf)
    D = math.hypot(max(0.0, (o - L["op"]) / L["ot"]), max(0.0, (abs(s) - L["sp"]) / L["st"]))
    z = z_ref(D)
    if o < 0:
        sigma = L["k"] * o
    elif o <= L["op"]:
        sigma = FT * (2 * o / L["op"] - (o / L["op"]) ** 2) * z
    else:
        sigma = FT * z
    a = abs(s)
    g = 2 * a / L["sp"] - (a / L["sp"]) ** 2 if a <= L["sp"] else 1.0
    cap = (mu + (math.tan(PHI) - mu) * z) * L["compression"]
    slider = max(-cap, min(cap, ps / h * s))
    return sigma, (math.copysign(L["fs"] * g * z, s) if s != 0 else 0.0) + slider, D


def close(a, b, rel=1e-12, abs_=0.0):
    return abs(a - b) <= rel * abs(b) + abs_


# ---------------------------------------------------------------------------------------------
# z(D)


def test_z_values():
    assert K.evans_marathe_z(0.0) == 1.0 and K.evans_marathe_z(1.0) == 0.0 and K.evans_marathe_z(1.5) == 0.0
    for D, text in [(0.1, "0.878317"), (0.25, "0.587842"), (0.5, "0.304138"), (0.75, "0.150054")]:
        assert_printed([K.evans_marathe_z(D)], [text])  # algorithms.md D
    for D in np.linspace(1e-6, 1 - 1e-6, 101):
        assert close(K.evans_marathe_z(D), z_ref(D), 1e-14)
    # The formula itself reaches 1 at 0 to rounding (the kernel returns the exact 1 there).
    assert close(z_ref(0.0), 1.0, 4e-16)


def test_z_integral_and_slope():
    mp = z_integral_mp()
    assert abs(IZ - mp) < 1e-14
    assert abs(K.EVANS_MARATHE_INTEGRAL - mp) < 1e-15
    assert abs(mp - 0.38631) < 1e-5  # the notes' 0.38631
    # z'(0) = 0: the analytic derivative, mpmath's, and one-sided differences, which are then
    # z''(0) d/2 (z''(0) = -37.48): no linear term.
    assert abs(K.evans_marathe_dz(0.0)) < 1e-14
    a, b, c = mpmath.mpf("0.63"), mpmath.mpf("1.8"), mpmath.mpf(6)
    amp, rate = (a + b - 1) / (a + b), (a + c * b) / ((a + b) * (1 - a - b))
    z_mp = lambda D: (1 - amp * mpmath.exp(D * rate)) * (a * (1 - D) + b * (1 - D) ** c)
    assert abs(mpmath.diff(z_mp, 0)) < 1e-25
    z2 = float(mpmath.diff(z_mp, 0, 2))
    assert_printed([z2], ["-37.499"])
    for d in (1e-3, 1e-4):
        assert close((K.evans_marathe_z(d) - 1) / d, z2 * d / 2, 20 * d)
    for D in (0.1, 0.3, 0.6, 0.9):
        d = 1e-6
        fd = (K.evans_marathe_z(D + d) - K.evans_marathe_z(D - d)) / (2 * d)
        assert close(K.evans_marathe_dz(D), fd, 1e-8)
    # Monotone decreasing on [0, 1].
    zs = [K.evans_marathe_z(D) for D in np.linspace(0, 1, 1001)]
    assert all(b < a for a, b in zip(zs, zs[1:]))


# ---------------------------------------------------------------------------------------------
# parameters


@pytest.mark.parametrize("name, bad", [("tensile_strength", 0.0), ("cohesion", -1.0), ("fracture_energy_I", 0.0), ("fracture_energy_II", float("nan")),
                                       ("penalty", -5.0), ("friction_angle", math.pi / 2), ("friction_angle", -0.1), ("tensile_strength", float("inf"))])
def test_bad_parameters_raise_named_errors(name, bad):
    with pytest.raises(ValueError, match=name):
        params(**{name: bad})


def test_bad_softening_and_length():
    with pytest.raises(ValueError, match="softening"):
        params(softening="y2d")
    p = params()
    for h in (0.0, -1e-3):
        with pytest.raises(ValueError, match="length"):
            K.joint_traction(p, h, 0.0, 0.0)
        with pytest.raises(ValueError, match="length"):
            K.joint_limits(p, h)
    assert p.softening == "codes" and params("exact").softening == "exact"


def test_limits_notes_d_and_table2():
    l = K.joint_limits(params(), H_NOTES_D)  # algorithms.md D: 3.2e-8, 2.88e-7, 1.2e-5, 1.0e-5
    assert close(l["peak_opening"], 3.2e-8) and close(l["peak_slip"], 2.88e-7)
    assert close(l["softening_opening"], 1.2e-5) and close(l["softening_slip"], 1.0e-5)
    l = K.joint_limits(params(), H_TABLE2)  # fracture.md 2: 22.8 nm, 12.0 um, 0.206 um, 10.0 um
    assert_printed([l["peak_opening"] * 1e9, l["softening_opening"] * 1e6, l["peak_slip"] * 1e6, l["softening_slip"] * 1e6], ["22.8", "12.0", "0.206", "10.0"])
    # With h = 50 mm / 70 exactly o_p is 22.857 nm: it prints 22.9, not 22.8.
    assert_printed([K.joint_limits(params(), 0.05 / 70)["peak_opening"] * 1e9], ["22.9"])
    # Exact softening: the softening area I_z f o_t is G.
    l = K.joint_limits(params("exact"), H_TABLE2)
    assert close(IZ * FT * l["softening_opening"], GI) and close(IZ * C * l["softening_slip"], GII)
    # The codes' floors 2 o_p, 2 s_p when 3 G/f is shorter.
    l = K.joint_limits(params(fracture_energy_I=1e-6, fracture_energy_II=1e-6), H_TABLE2)
    assert l["softening_opening"] == 2 * l["peak_opening"] and l["softening_slip"] == 2 * l["peak_slip"]
    # Compression leaves the cohesive limits where they are (the former law raised f_s = c - sigma tan(phi)
    # and with it s_p, which made the friction soften with the cohesion); it sets the slider's cap.
    o = -1e-7
    l, l0 = K.joint_limits(params(**FRICTION), H_NOTES_D, o), K.joint_limits(params(**FRICTION), H_NOTES_D)
    assert all(l[key] == l0[key] for key in ("shear_strength", "peak_slip", "softening_slip", "peak_opening", "softening_opening"))
    assert l["shear_strength"] == C and close(l["shear_strength"] * l["softening_slip"], 3 * GII)
    assert close(l["compression"], PF / H_NOTES_D * 1e-7) and l0["compression"] == 0
    assert close(l["friction_stiffness"], PS / H_NOTES_D) and K.joint_limits(params(), H_NOTES_D)["friction_stiffness"] == 0


# ---------------------------------------------------------------------------------------------
# the stress table of algorithms.md D (h = 1 mm)


def law(o, s, h=H_NOTES_D, state=None, softening="codes"):
    return K.joint_traction(params(softening, **FRICTION), h, o, s, state)


@pytest.mark.parametrize("softening", ["codes", "exact"])
def test_stress_table(softening):
    L = limits_ref(H_NOTES_D, 0.0, softening)
    op, sp, ot, st_ = L["op"], L["sp"], L["ot"], L["st"]
    Lc = limits_ref(H_NOTES_D, -1e-7, softening)
    cases = [(op / 2, 0.0), (op, 0.0), (op + ot / 2, 0.0), (-1e-7, 0.0), (-1e-7, Lc["sp"] / 2), (0.0, sp / 2), (0.0, -sp), (0.0, sp + st_ / 2),
             (op + 0.3 * ot, sp + 0.3 * st_), (op + 0.3 * ot, -(sp + 0.3 * st_)), (op / 3, sp / 4), (-2e-8, sp + 0.5 * Lc["st"]),
             (op + 0.8 * ot, sp + 0.8 * st_)]
    for o, s in cases:
        r = law(o, s, softening=softening)
        sigma, tau, D = reference_law(H_NOTES_D, o, s, softening, mu=MU, ps=PS)
        assert close(r["sigma"], sigma) and close(r["tau"], tau, abs_=1e-12 * C) and close(r["damage"], D, abs_=1e-15), (o, s)
    if softening != "codes":
        return
    # The printed values (MPa).
    assert_printed([law(op / 2, 0)["sigma"] / 1e6, law(op, 0)["sigma"] / 1e6, law(op + ot / 2, 0)["sigma"] / 1e6], ["1.5", "2.0", "0.60828"])
    assert law(op, 0)["sigma"] == FT  # the peak, exactly
    assert law(op + ot / 2, 0)["damage"] == 0.5
    # algorithms.md D prints tau = 18.913 MPa at (-1e-7, s_p/2) for the former law (f_s = c - sigma tan(phi)
    # = 25.22 MPa, s_p with it); now the cohesive parabola at s_p/2, 0.75 c = 13.5 MPa, plus the slider at its
    # cap tan(phi) 12.5 MPa = 7.217 MPa (P_s s / h = 9.0 MPa > cap).
    assert_printed([law(-1e-7, 0)["sigma"] / 1e6, law(-1e-7, Lc["sp"] / 2)["tau"] / 1e6], ["-12.5", "20.717"])
    assert law(-1e-7, Lc["sp"] / 2)["friction_stress"] == law(-1e-7, Lc["sp"] / 2)["friction_limit"]
    m = law(op + 0.3 * ot, sp + 0.3 * st_)
    assert_printed([m["damage"], m["sigma"] / 1e6, m["tau"] / 1e6], ["0.42426", "0.73168", "6.5852"])
    # The notes print z = 0.36581 there; it is 0.365842 (sigma/f_t and tau/c agree with that).
    assert_printed([m["z"]], ["0.365842"]) and not abs(m["z"] - 0.36581) <= 0.5e-5
    f = law(op + 0.8 * ot, sp + 0.8 * st_)
    assert_printed([f["damage"]], ["1.131"]) and f["sigma"] == 0 and f["tau"] == 0 and f["branch"] == "failed"
    # A failed point still resists closing: the compression penalty has no damage.
    st_failed = K.JointPointState()
    K.joint_point_advance(params(), H_NOTES_D, st_failed, op + 1.1 * ot, 0.0)
    r = law(-1e-8, sp, state=st_failed)
    assert r["sigma"] == PF / H_NOTES_D * -1e-8 and r["cohesive_shear"] == 0 and r["branch"] == "failed"
    # ... and the contact's friction: the slider at its residual cap mu |sigma| (z = 0).
    assert r["tau"] == r["friction_stress"] == MU * PF / H_NOTES_D * 1e-8


# ---------------------------------------------------------------------------------------------
# the 4-node element in quasi-static displacement control


def joint_nodes(h, d, angle=0.0, origin=(0.0, 0.0)):
    """Nodes of a joint of length h along x (A above, B below), nodes 0 and 1 moved by d = (slip, opening),
    then rotated by `angle` about `origin`."""
    x = np.array([[0.0, 0.0], [h, 0.0], [h, 0.0], [0.0, 0.0]])
    x[0] += d
    x[1] += d
    return rot(x, angle) + origin


def run_path(p, h, path):
    """Advance one element along the list of (slip, opening); per-unit-length dissipated, stored, work
    and the sigma at each step."""
    st_ = K.JointElementState()
    out = []
    for s, o in path:
        r = K.joint_element_advance(p, h, st_, joint_nodes(h, (s, o)))
        out.append((r["dissipated"] / h, r["stored_energy"] / h, r["work"] / h, r["points"][1]["sigma"] if r["points"] else 0.0, r["broken"]))
    return st_, out


def segment(a, b, n):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return [tuple(a + (b - a) * t) for t in np.linspace(0, 1, n + 1)[1:]]


def mode_one_path(L, n_pre=20, n_soft=2000):
    op, ot = L["op"], L["ot"]
    return segment((0, 0), (0, op), n_pre) + segment((0, op), (0, op + ot), n_soft) + segment((0, op + ot), (0, op + 1.1 * ot), 10)


@pytest.mark.parametrize("softening, printed", [("codes", "9.30"), ("exact", "8.03")])
@pytest.mark.parametrize("h", [H_TABLE2, 1e-3])
@pytest.mark.parametrize("pf", [PF, 2 * PF])
def test_mode_one_dissipation(softening, printed, h, pf):
    p = params(softening, pf)
    L = limits_ref(h, 0.0, softening, pf)
    path = mode_one_path(L)
    st_, out = run_path(p, h, path)
    sig = np.array([r[3] for r in out])
    k = int(np.argmax(sig))
    assert sig[k] == FT and path[k][1] == L["op"]  # peak sigma = f_t, at o_p
    assert out[-1][4] and st_.broken  # all three points fail together
    expected = 2 / 3 * FT * L["op"] + IZ * FT * L["ot"]
    assert close(out[-1][0], expected, 1e-9)
    assert out[-1][1] == 0
    # Per point: each of the three carries the same history, so the same dissipation per length.
    r = K.joint_forces(p, h, joint_nodes(h, path[-1]), st_)
    assert all(close(d, expected, 1e-9) for d in r["point_dissipated"])
    # Until the peak the joint is elastic: nothing dissipated (Simpson is exact on the parabola).
    assert abs(out[19][0]) <= 1e-12 * out[19][1]
    # The printed value holds at the paper's h and P_f; elsewhere the pre-peak term (4/3) h f_t^2/P_f moves it.
    if h == H_TABLE2 and pf == PF:
        assert_printed([out[-1][0]], [printed])
    assert abs(out[-1][0] / float(printed) - 1) < 3.5e-3


@pytest.mark.parametrize("softening, printed", [("codes", "72.0"), ("exact", "62.5")])
def test_mode_two_dissipation(softening, printed):
    h = H_TABLE2
    p = params(softening)
    L = limits_ref(h, 0.0, softening)
    path = segment((0, 0), (L["sp"], 0), 20) + segment((L["sp"], 0), (L["sp"] + L["st"], 0), 2000) + segment((L["sp"] + L["st"], 0), (L["sp"] + 1.1 * L["st"], 0), 10)
    st_, out = run_path(p, h, path)
    expected = 2 / 3 * C * L["sp"] + IZ * C * L["st"]
    assert close(out[-1][0], expected, 1e-9) and st_.broken
    assert_printed([out[-1][0]], [printed])  # 72.00 / 62.47
    # Not independent of h: the pre-peak (4/3) h c^2/P_f is 2.47 J/m^2 here, 3.46 at h = 1 mm.
    L1 = limits_ref(1e-3, 0.0, softening)
    _, out1 = run_path(p, 1e-3, segment((0, 0), (L1["sp"], 0), 20) + segment((L1["sp"], 0), (L1["sp"] + L1["st"], 0), 2000))
    assert close(out1[-1][0], 2 / 3 * C * L1["sp"] + IZ * C * L1["st"], 1e-9)
    assert out1[-1][0] - out[-1][0] > 0.95  # about 1 J/m^2 (1.4 %), not 1e-3


def mixed_path(L, n_soft=2000, cycles=()):
    """(0,0) -> (s_p, o_p), then along (s_t, o_t)/sqrt(2) per unit D to D = 1.05; at each D in
    `cycles` unload to the origin and reload."""
    peak = np.array([L["sp"], L["op"]])
    dirn = np.array([L["st"], L["ot"]]) / math.sqrt(2)
    path = segment((0, 0), peak, 20)
    Ds = np.linspace(0, 1.05, n_soft + 1)[1:]
    for D in Ds:
        path.append(tuple(peak + D * dirn))
        if any(abs(D - c) < 0.5 / n_soft for c in cycles):
            here = path[-1]
            path += segment(here, (0, 0), 7) + segment((0, 0), here, 7)
    return path


def test_mixed_45_degrees():
    h = H_TABLE2
    L = limits_ref(h, 0.0)
    st_, out = run_path(params(), h, mixed_path(L))
    pre = 2 / 3 * (FT * L["op"] + C * L["sp"])
    soft = IZ * (FT * L["ot"] + C * L["st"]) / math.sqrt(2)
    assert close(out[-1][0], pre + soft, 1e-8) and st_.broken
    # The notes' 1.159 (G_I cos + G_II sin) = 55.7 J/m^2 is the softening part alone; the total adds the
    # pre-peak work 2/3 (f_t o_p + c s_p) = 2.50 J/m^2: 58.2 J/m^2.
    assert_printed([soft, 3 * IZ * (GI + GII) / math.sqrt(2), out[-1][0]], ["55.7", "55.7", "58.2"])


# ---------------------------------------------------------------------------------------------
# irreversibility


@pytest.mark.parametrize("mode", ["I", "II", "mixed"])
def test_unload_reload_dissipates_nothing_more(mode):
    h = H_TABLE2
    p = params()
    L = limits_ref(h, 0.0)
    if mode == "mixed":
        mono, cyc = mixed_path(L), mixed_path(L, cycles=(0.1, 0.4, 0.7, 0.95))
    else:
        peak, end = ((0, L["op"]), (0, L["op"] + L["ot"])) if mode == "I" else ((L["sp"], 0), (L["sp"] + L["st"], 0))
        pts = segment(peak, end, 2000)
        mono = segment((0, 0), peak, 20) + pts + [(end[0] * 1.05, end[1] * 1.05)]
        cyc = segment((0, 0), peak, 20)
        for i, q in enumerate(pts):
            cyc.append(q)
            if i in (200, 800, 1400, 1900):  # unload to the origin (and into compression in mode I), reload
                back = (0.0, -L["op"]) if mode == "I" else (-q[0] / 2, 0.0)
                cyc += segment(q, back, 9) + segment(back, q, 9)
        cyc.append(mono[-1])
    _, m = run_path(p, h, mono)
    _, c = run_path(p, h, cyc)
    assert c[-1][4] and m[-1][4]
    assert close(c[-1][0], m[-1][0], 1e-12)  # the same envelope points: the same dissipation
    # The dissipation never decreases and stays constant (to rounding) on every elastic excursion.
    d = np.array([r[0] for r in c])
    assert np.all(np.diff(d) >= -1e-12 * d.max())
    assert d.min() >= -1e-15


def test_elastic_cycle_exact_and_secant_to_origin():
    h = H_NOTES_D
    p = params()
    L = limits_ref(h, 0.0)
    st_ = K.JointPointState()
    o_star = L["op"] + 0.4 * L["ot"]
    for o in np.linspace(0, o_star, 400)[1:]:  # the legs are split at o_p
        r = K.joint_point_advance(p, h, st_, o, 0.0)
    sigma_star, diss = r["sigma"], r["dissipated"]
    assert r["branch"] == "loading" and close(sigma_star, FT * z_ref(0.4))
    assert close(r["normal_secant"], sigma_star / o_star)
    # Expected dissipation: envelope work minus the secant energy sigma* o*/2.
    env = 2 / 3 * FT * L["op"] + FT * L["ot"] * quad(z_ref, 0, 0.4, epsabs=1e-15)[0]
    assert close(diss, env - sigma_star * o_star / 2, 1e-9)
    for o in (o_star / 2, 0.0, -L["op"], o_star * 0.9, o_star):
        r = K.joint_point_advance(p, h, st_, o, 0.0)
        assert r["branch"] == "elastic"
        assert close(r["sigma"], sigma_star / o_star * o if o >= 0 else PF / h * o)
        assert abs(r["dissipated"] - diss) <= 1e-14 * diss
    assert close(r["sigma"], sigma_star)  # back on the envelope exactly where it left
    # The codes' law would climb back up the envelope: at o*/2 it gives f_t z(0.2) > sigma*/2.
    assert reference_law(h, o_star / 2, 0)[0] > 2 * sigma_star / 2


def test_damage_onset_dissipates_parabola_minus_chord():
    h = H_NOTES_D
    p = params()
    op = limits_ref(h, 0.0)["op"]
    st_ = K.JointPointState()
    for o in np.linspace(0, op, 11)[1:]:
        r = K.joint_point_advance(p, h, st_, o, 0.0)
    assert r["branch"] == "intact" and abs(r["dissipated"]) <= 1e-14 * r["stored_energy"]
    assert close(r["stored_energy"], 2 / 3 * FT * op)
    r = K.joint_point_advance(p, h, st_, op * (1 + 1e-9), 0.0)
    assert r["branch"] == "loading" and close(r["dissipated"], FT * op / 6, 1e-6)


# ---------------------------------------------------------------------------------------------
# element: forces as the gradient of the energy, balance, invariance, breakage


def stored(p, h, x, state=None):
    return K.joint_forces(p, h, x, state)["stored_energy"]


def fd_gradient(p, h, x, state, delta):
    g = np.zeros((4, 2))
    for i in range(4):
        for j in range(2):
            xp, xm = x.copy(), x.copy()
            xp[i, j] += delta
            xm[i, j] -= delta
            g[i, j] = (stored(p, h, xp, state) - stored(p, h, xm, state)) / (xp[i, j] - xm[i, j])
    return g


def notes_forces(r, h):
    """The notes' Simpson forces alone (no frame term)."""
    n, t = np.asarray(r["normal"]), np.asarray(r["tangent"])
    tr = [q["sigma"] * n + q["tau"] * t for q in r["points"]]
    a, b = h / 6 * tr[0] + h / 3 * tr[1], h / 6 * tr[2] + h / 3 * tr[1]
    return np.array([-a, -b, b, a])


def damaged_state(p, h, d):
    st_ = K.JointElementState()
    K.joint_element_advance(p, h, st_, joint_nodes(h, d))
    return st_


@pytest.mark.parametrize("which", ["intact", "damaged"])
def test_forces_are_the_gradient_of_the_energy(which):
    h = H_NOTES_D
    # phi > 0 in both: the cohesive part no longer depends on o (the former law's did, through f_s, and
    # had no potential with phi > 0); no slider here (its path dependence: test_joint_friction.py).
    p = params()
    L = limits_ref(h, 0.0)
    state = None if which == "intact" else damaged_state(p, h, (L["sp"] + 0.3 * L["st"], L["op"] + 0.3 * L["ot"]))
    rng = np.random.default_rng(7)
    for _ in range(5):
        # Separations below the elastic limits (intact: below the peaks; damaged: inside the secant
        # domain), partly compressive, set in the joint's frame; then the joint is turned and moved.
        scale = np.array([[0.3 * L["sp"], 0.4 * L["op"]]]) if which == "intact" else np.array([[0.3 * L["sp"], 0.4 * (L["op"] + 0.3 * L["ot"])]])
        x = joint_nodes(h, (0, 0)) + rng.uniform(-1, 1, (4, 2)) * scale
        x = rot(x, rng.uniform(0, 2 * math.pi)) + rng.uniform(-0.05, 0.05, 2)
        r = K.joint_forces(p, h, x, state)
        assert all(q["branch"] == ("intact" if which == "intact" else "elastic") for q in r["points"])
        f = r["forces"]
        # Steps where truncation (cubic energy) and rounding (its size) both stay below 1e-10.
        g = fd_gradient(p, h, x, state, (1e-5 if which == "intact" else 1e-3) * L["op"])
        scale_f = np.abs(f).max()
        np.testing.assert_allclose(f, -g, rtol=0, atol=1e-9 * scale_f)
        # The frame term is far above this tolerance (5e-7 intact, 7e-4 damaged): the notes' forces
        # alone are not the gradient.
        assert np.abs(notes_forces(r, h) + g).max() > 100 * 1e-9 * scale_f
        assert np.abs(f.sum(axis=0)).max() <= 1e-12 * scale_f
        c = x.mean(axis=0)
        assert abs(float(np.sum(cross(x - c, f)))) <= 1e-12 * scale_f * h


def test_force_power_is_the_traction_power_on_the_envelope():
    # For a dissipative (loading) state there is no energy to differentiate; the forces must still
    # deliver the power of the tractions, -sum f.v = sum w_k (sigma_k do_k + tau_k ds_k), for any
    # node velocity v (turning and stretching included), and balance forces and moments.
    h = H_NOTES_D
    p = params()
    L = limits_ref(h, 0.0)
    rng = np.random.default_rng(3)
    w = np.array([h / 6, 2 * h / 3, h / 6])
    for _ in range(5):
        x = joint_nodes(h, (0, 0)) + rng.uniform(0.2, 0.6, (4, 2)) * np.array([[L["sp"] + L["st"], L["op"] + L["ot"]]]) * np.array([[1], [1], [0], [0]])
        x = rot(x, rng.uniform(0, 2 * math.pi)) + rng.uniform(-0.05, 0.05, 2)
        r = K.joint_forces(p, h, x)
        assert all(q["branch"] == "loading" for q in r["points"])
        v = rng.uniform(-1, 1, (4, 2)) * 1e-3 * h
        eps = 1e-2  # moves of 1e-8 m: rounding of the coordinates (7e-18 m) stays below 1e-9
        rp, rm = K.joint_forces(p, h, x + eps * v), K.joint_forces(p, h, x - eps * v)
        do = (np.array(rp["opening"]) - np.array(rm["opening"])) / (2 * eps)
        ds = (np.array(rp["slip"]) - np.array(rm["slip"])) / (2 * eps)
        sig = np.array([q["sigma"] for q in r["points"]])
        tau = np.array([q["tau"] for q in r["points"]])
        traction_power = float(np.sum(w * (sig * do + tau * ds)))
        f = r["forces"]
        assert close(-float(np.sum(f * v)), traction_power, 1e-9)
        assert np.abs(f.sum(axis=0)).max() <= 1e-12 * np.abs(f).max()
        assert abs(float(np.sum(cross(x - x.mean(axis=0), f)))) <= 1e-12 * np.abs(f).max() * h


def test_frame_and_translation_invariance():
    h = H_TABLE2
    p = params()
    L = limits_ref(h, 0.0)
    x0 = joint_nodes(h, (0.4 * L["sp"], 0.5 * L["op"])) + np.array([[0, 1e-9], [3e-9, -2e-9], [0, 0], [1e-9, 0]])
    r0 = K.joint_forces(p, h, x0)
    for a in (0.3, 2.0, -2.7):
        for c in ((0, 0), (0.05, -0.03)):  # within a specimen: the nm separations keep their digits
            x = rot(x0, a) + c
            r = K.joint_forces(p, h, x)
            np.testing.assert_allclose(r["forces"], rot(r0["forces"], a), rtol=0, atol=1e-7 * np.abs(r0["forces"]).max())
            assert close(r["stored_energy"], r0["stored_energy"], 1e-6)
            np.testing.assert_allclose(r["opening"], r0["opening"], rtol=1e-6)


def test_breakage_needs_two_failed_points():
    h = H_NOTES_D
    p = params()
    L = limits_ref(h, 0.0)
    st_ = K.JointElementState()
    # Open node 0 by o and node 1 by o/10: point 0 fails first, then the middle (0.55 o), point 2 (o/10) last.
    o_end = L["op"] + 1.2 * L["ot"]
    for o in np.linspace(0, o_end, 300)[1:]:
        x = joint_nodes(h, (0, 0))
        x[0, 1] += o
        x[1, 1] += o / 10
        r = K.joint_element_advance(p, h, st_, x)
    assert [q.failed for q in st_.points] == [True, False, False] and not st_.broken
    assert np.abs(r["forces"]).max() > 0
    for o in np.linspace(o_end, 2.5 * o_end, 300)[1:]:
        x = joint_nodes(h, (0, 0))
        x[0, 1] += o
        x[1, 1] += o / 10
        r = K.joint_element_advance(p, h, st_, x)
    assert st_.broken and r["broken"] and [q.failed for q in st_.points][:2] == [True, True]
    assert np.all(r["forces"] == 0) and r["stored_energy"] == 0 and r["dissipated"] == r["work"]
    assert st_.released > 0  # point 2 still held some energy when the joint broke
    # Broken for good: closing the joint gives no force either.
    assert np.all(K.joint_element_advance(p, h, st_, joint_nodes(h, (0, -1e-8)))["forces"] == 0)


# ---------------------------------------------------------------------------------------------
# random states


@settings(max_examples=300, deadline=None)
@given(st.floats(-2.0, 1.2), st.floats(-1.2, 1.2), st.sampled_from(["codes", "exact"]), st.sampled_from([H_TABLE2, H_NOTES_D]))
def test_random_virgin_points_match_the_notes(u, v, softening, h):
    L = limits_ref(h, 0.0, softening)
    o = u * (L["op"] + L["ot"]) if u > 0 else u * L["op"]
    s = v * (L["sp"] + L["st"])
    r = K.joint_traction(params(softening, **FRICTION), h, o, s)
    sigma, tau, D = reference_law(h, o, s, softening, mu=MU, ps=PS)
    fs = C + max(MU, math.tan(PHI)) * limits_ref(h, o, softening)["compression"]  # the most the shear can carry
    # Near failure z ~ (1 - D): one ulp of D moves z by ulp / (1 - D) relative, i.e. the tractions by
    # |z'| ulp(D) f ~ 1e-16 f whatever their value (D = 0.9999974: 2.5e-9 Pa of tau = 29 Pa), so the
    # absolute bound is a few ulps of the law's strength f_t, f_s.
    assert close(r["sigma"], sigma, 1e-12, 1e-15 * FT) and close(r["tau"], tau, 1e-12, 1e-15 * fs)
    assert close(r["damage"], D, 1e-12, 1e-15)
    assert r["sigma"] <= FT and abs(r["tau"]) <= fs * (1 + 1e-15)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.3, 1.1), st.floats(-1.1, 1.1)), min_size=2, max_size=12))
def test_random_paths_never_create_energy(waypoints):
    # Random piecewise-linear paths in tension and compression, 40 steps per leg (phi > 0: the former law
    # needed phi = 0 here; with the slider: test_joint_friction.py).
    h = H_NOTES_D
    p = params()
    L = limits_ref(h, 0.0)
    st_ = K.JointPointState()
    prev = (0.0, 0.0)
    last_d, max_d, scale = 0.0, 0.0, 0.0
    for u, v in waypoints:
        o = u * (L["op"] + L["ot"]) if u > 0 else u * 10 * L["op"]
        target = (o, v * (L["sp"] + L["st"]))
        for t in np.linspace(0, 1, 41)[1:]:
            r = K.joint_point_advance(p, h, st_, prev[0] + t * (target[0] - prev[0]), prev[1] + t * (target[1] - prev[1]))
            assert r["max_damage"] >= max_d
            max_d = r["max_damage"]
            scale = max(scale, abs(r["work"]), r["stored_energy"])
            # 1e-290 J/m: energies of separations ~1e-150 of the law's are products in the subnormal
            # range of doubles, where round-off is no longer relative (hypothesis found s = 2.4e-150)
            assert r["dissipated"] >= last_d - 1e-12 * scale - 1e-290, (r, last_d)
            last_d = r["dissipated"]
        prev = target
