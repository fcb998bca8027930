# The joint's ledger work (kernels/Joint.hpp, JointElementState.ledger_work; doc/notes/ledger.md
# section 5) through _fdem_kernels: it is exactly the work the leapfrog's nodes do on the joint, the
# trapezoid of the nodal forces over each step's displacement (zero force from the step it breaks),
# on any path and through breakage; and it converges to the law's own integral at second order in
# the step once the steps resolve the law.
# SPDX-License-Identifier: GPL-2.0-or-later
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import _fdem_kernels as K

FT, C, PHI, GI, GII, PF = 2e6, 18e6, math.radians(30), 8.0, 60.0, 125e9
MU, PS = 0.7, 62.5e9
H = 1e-3


def params(softening="codes"):
    return K.JointParams(tensile_strength=FT, cohesion=C, friction_angle=PHI, fracture_energy_I=GI, fracture_energy_II=GII,
                         penalty=PF, softening=softening, friction=MU, friction_penalty=PS)


def nodes(slip, opening):
    """Joint along x of length H: A's nodes 0 and 1 translated by (slip, opening) over B's 3 and 2
    (a translation keeps the joint's frame, so the nodes' work is the points' traction work)."""
    x = np.array([[0.0, 0.0], [H, 0.0], [H, 0.0], [0.0, 0.0]])
    x[:2] += (slip, opening)
    return x


def walk(p, path):
    """Advance one element along `path` of (slip, opening); returns the state, the last response
    and the nodes' work: the trapezoid of the applied forces (none from the breaking step on)."""
    state = K.JointElementState()
    x_prev, f_prev, nodal, r = nodes(0.0, 0.0), np.zeros((4, 2)), 0.0, None
    for s, o in path:
        x = nodes(s, o)
        r = K.joint_element_advance(p, H, state, x)
        f = np.zeros((4, 2)) if r["broken"] else r["forces"]
        nodal += -np.sum((f_prev + f) * (x - x_prev)) / 2  # the work the nodes do on the joint
        x_prev, f_prev = x, f
    return state, r, nodal


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1.2, 1.2), st.floats(-0.5, 1.3)), min_size=1, max_size=8),
       st.integers(1, 40), st.sampled_from(["codes", "exact"]))
def test_ledger_work_is_the_nodes_trapezoid_on_any_path(waypoints, per_leg, softening):
    p = params(softening)
    lim = K.joint_limits(p, H, 0.0)
    s_scale, o_scale = lim["peak_slip"] + lim["softening_slip"], lim["peak_opening"] + lim["softening_opening"]
    path, prev = [], np.zeros(2)
    for u, v in waypoints:
        target = np.array([u * s_scale, v * o_scale if v > 0 else v * lim["peak_opening"]])
        path += [tuple(prev + (target - prev) * t) for t in np.linspace(0, 1, per_leg + 1)[1:]]
        prev = target
    state, r, nodal = walk(p, path)
    scale = max(abs(nodal), FT * H * o_scale)
    assert state.ledger_work == pytest.approx(nodal, rel=1e-12, abs=1e-13 * scale)
    assert r["ledger_dissipated"] == pytest.approx(state.ledger_work - r["stored_energy"], rel=1e-12, abs=1e-14 * scale)


@pytest.mark.parametrize("mode", ["I", "II"])
def test_ledger_work_converges_to_the_law_at_second_order(mode):
    # Loaded into the softening branch (to 0.8 of the failure separation, D ~ 0.8) in steps that
    # resolve the law's peak: the nodes' trapezoid and the law's Simpson integral agree to O(step^2),
    # by >= 3x per halving (measured 3.9-4.0x). (The breaking step adds a local O(step^2) term whose
    # sign depends on where in the step the points fail.)
    p = params("exact")
    lim = K.joint_limits(p, H, 0.0)
    end = 0.8 * (lim["peak_opening"] + lim["softening_opening"] if mode == "I" else lim["peak_slip"] + lim["softening_slip"])
    gaps = []
    for n in (200, 400, 800, 1600):
        ts = np.linspace(0, 1, n + 1)[1:] ** 2  # a smooth start: steps below o_p (s_p) at the peak
        path = [(0.0, end * t) if mode == "I" else (end * t, 0.0) for t in ts]
        state, r, nodal = walk(p, path)
        assert not state.broken and r["points"][1]["max_damage"] > 0.7
        gaps.append(abs(state.ledger_work - r["work"]) / r["work"])
    assert all(a / b >= 3 for a, b in zip(gaps, gaps[1:])), gaps
