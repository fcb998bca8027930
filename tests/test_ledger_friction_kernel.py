# The slip work of the contacts' Coulomb return mappings telescopes exactly with the work the
# friction force does over the step (doc/notes/ledger.md section 4), through _fdem_kernels: for a
# fixed geometry the force absorbs -(F_{n-1} + F_n)/2 . du_n over step n (the trapezoid the leapfrog's
# kinetic energy sees), and the kernels' spring energy change plus slip work must be exactly that,
# in stick, in slip, through stick-slip transitions and under a cap that changes every step.
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import _fdem_kernels as K

T1 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
C1 = T1 + 0.25  # overlaps T1 (notes A-1's geometry)
REST = np.zeros((3, 2))
FLAT_C = np.array([[-1.0, -0.05], [1.0, -0.05], [0.0, 1.0]])  # flat base 0.05 into the top edge of TOP_T
TOP_T = np.array([[-3.0, 0.0], [0.0, -3.0], [3.0, 0.0]])


def ec_step(Pn, Ps, mu, Fs_prev, v, dt):
    return K.ec_contact_forces(C1, T1, np.tile(v, (3, 1)), REST, Pn, Ps, mu, 0.5, Fs_prev, dt, "variational")


# one step: tangential speed (m/s), normal penalty scale (the cap), dt
steps = st.lists(st.tuples(st.floats(-3.0, 3.0), st.floats(0.2, 5.0), st.floats(0.2, 2.0)), min_size=1, max_size=40)


@settings(max_examples=150, deadline=None)
@given(steps, st.floats(0.0, 1.0), st.floats(-60.0, 60.0))
def test_energy_contact_slip_work_is_the_trapezoid_of_the_force(path, mu, Fs0):
    Ps, dt0 = 1e9, 1e-8
    t = K.ec_contact_forces(C1, T1, REST, REST, 1.0, Ps, mu, 0.5)["tangent"]
    Fs, absorbed, booked, scale = Fs0, 0.0, 0.0, 0.0
    e_prev = Fs0 * Fs0 / (2 * Ps)
    for speed, pn, dtf in path:
        dt = dt0 * dtf
        f = ec_step(pn * 400.0, Ps, mu, Fs, speed * t, dt)
        du = speed * dt  # the relative displacement along t over the step (rigid translation of C)
        absorbed += -(Fs + f["Fs"]) / 2 * du
        booked += f["shear_energy"] - e_prev + f["slip_work"]
        scale = max(scale, abs(Fs) * abs(du), e_prev, f["shear_energy"], abs(f["Fs"]) * abs(du))
        if not f["sliding"]:
            assert f["slip_work"] == 0
        elif Fs * (Fs - Ps * du) >= 0:  # the trial force keeps the sign of the last: the slip dissipates
            assert f["slip_work"] >= 0
        Fs, e_prev = f["Fs"], f["shear_energy"]
        assert booked == pytest.approx(absorbed, rel=1e-9, abs=1e-12 * scale * len(path))


def test_energy_contact_sliding_under_a_changing_cap():
    # Sliding at constant speed while the normal force doubles each step: the end-value |F_n| slip
    # (the former booking) overstates the work by (F_n - F_{n-1})/2 slip; the trapezoid is exact.
    Ps, mu, dt, speed = 1e9, 0.5, 1e-8, 1.0
    g1 = K.ec_contact_forces(C1, T1, REST, REST, 1.0, Ps, mu, 0.5)
    t, pn0 = g1["tangent"], 1.0 / (mu * g1["Fn"])  # the penalty at which the cap is 1 N/m, 1/10 of P_s du
    f = ec_step(pn0, Ps, mu, 0.0, speed * t, dt)
    for pn in (2 * pn0, 4 * pn0, 8 * pn0):
        g = ec_step(pn, Ps, mu, f["Fs"], speed * t, dt)
        assert g["sliding"]
        absorbed = -(f["Fs"] + g["Fs"]) / 2 * speed * dt
        assert g["shear_energy"] - f["shear_energy"] + g["slip_work"] == pytest.approx(absorbed, rel=1e-12)
        end_value = abs(g["Fs"]) * abs(g["Fs"] - (f["Fs"] - Ps * speed * dt)) / Ps
        assert g["slip_work"] < end_value  # the cap grew: the mean force over the slip is smaller
        f = g


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.floats(-3.0, 3.0), st.floats(0.3, 3.0)), min_size=1, max_size=30), st.floats(0.05, 1.0))
def test_munjiza_slip_work_is_the_trapezoid_of_the_force(path, mu):
    # C translates rigidly over the fixed T: the tangential nodal forces' work on C over the step is
    # (Ft_{n-1} + Ft_n)/2 . v dt (Ft the resultant on C), whatever edges and passes carry it.
    pt, dt = 1e9, 1e-6
    slide = np.zeros((2, 3))
    Ft_prev, e_prev, absorbed, booked, scale = np.zeros(2), 0.0, 0.0, 0.0, 0.0
    for speed, p in path:
        v = np.array([speed * 0.01, 0.0])
        f = K.munjiza_contact(FLAT_C, TOP_T, np.tile(v, (3, 1)), REST, p * 1e4, pt, mu, slide, dt)
        absorbed += -np.dot(Ft_prev + f["Ft"], v) * dt / 2
        booked += f["spring_energy"] - e_prev + f["slip_work"]
        scale = max(scale, np.abs(f["Ft"]).sum() * abs(v[0]) * dt, f["spring_energy"])
        slide, Ft_prev, e_prev = f["slide"], f["Ft"], f["spring_energy"]
        assert booked == pytest.approx(absorbed, rel=1e-9, abs=1e-12 * scale * len(path))
