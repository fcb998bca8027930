# SPDX-License-Identifier: GPL-2.0-or-later
"""The fracture cases fdem.cases.uniaxial (paper 3.6) and .brazilian: analytical values, what a
build gives (the paper's dt uncapped, Table 2's joint law, plates at the plate speed), and the
models they refuse, by name."""
import math
import re

import pytest

from fdem.cases import brazilian, uniaxial


def test_mohr_coulomb_bound_and_splitting_strength():
    assert uniaxial.mohr_coulomb_ucs() == pytest.approx(2 * 18e6 * math.cos(math.pi / 6) / (1 - 0.5), rel=1e-15)
    assert uniaxial.mohr_coulomb_ucs() / 1e6 == pytest.approx(62.35, abs=0.01)
    assert brazilian.splitting_strength(math.pi * 0.05) == pytest.approx(2.0, rel=1e-15)
    assert uniaxial.strain(1e-3, 0.05) == pytest.approx(1e-3, rel=1e-15)  # 2 v t / H


@pytest.mark.parametrize("case", (uniaxial, brazilian), ids=("uniaxial", "brazilian"))
@pytest.mark.parametrize("model", ("energy/body", "polyhedra", "polyhedra/soft"))
def test_a_model_the_case_cannot_be_built_with_is_refused_by_name(scene, case, model):
    with pytest.raises(ValueError, match=re.escape(repr(model))):
        case.build(model)


def test_uniaxial_build_has_the_papers_dt_joint_law_and_plates(scene):
    import numpy as np
    sc = uniaxial.build("munjiza", L_over_h=10)
    assert sc.dt == uniaxial.DT and not sc.capped and scene.dt == uniaxial.DT
    assert sc.dt < sc.info["time_steps"]["critical_combined"]
    assert 400 < sc.info["triangles"] < 560 and sc.info["joints"] > sc.info["triangles"]
    law = sc["sample"].shape.jointLaw
    assert (law.tensileStrength, law.cohesion, law.penalty, law.softening) == (2e6, 18e6, 125e9, "codes")
    assert np.allclose(sc["top"].velocity(), (0, -0.05)) and np.allclose(sc["bottom"].velocity(), (0, 0.05))
    assert uniaxial.axial_stress(sc) == 0.0  # touching, no overlap before the first step


def test_brazilian_build_touches_the_disc_at_its_poles(scene):
    import numpy as np
    sc = brazilian.build("energy/paper", D_over_h=12)
    nodes = sc["disc"].positions()[:, 1]
    assert nodes.max() == pytest.approx(brazilian.DIAMETER / 2, rel=1e-12)
    assert sc.info["diameter_loaded"] == pytest.approx(brazilian.DIAMETER, rel=1e-12)


def test_brazilian_point_load_stress_is_the_elastic_disc_solution():
    """Frocht's field: the centre's (2P/(pi D), -6P/(pi D)), a traction-free rim, equilibrium
    (zero divergence, central differences), and the horizontal diameter carrying -P."""
    import numpy as np
    P, R = 1.3e5, brazilian.DIAMETER / 2
    sxx, syy, sxy = brazilian.point_load_stress(0.0, 0.0, P)
    assert (sxx, syy, sxy) == pytest.approx((2 * P / (math.pi * 2 * R), -6 * P / (math.pi * 2 * R), 0.0), rel=1e-13, abs=1e-6)
    th = np.linspace(0.05, 2 * math.pi - 0.05, 41)
    th = th[np.abs(np.cos(th)) < math.cos(0.05)]  # away from the poles
    x, y = R * np.sin(th), R * np.cos(th)
    sxx, syy, sxy = brazilian.point_load_stress(x, y, P)
    assert np.abs(np.stack([sxx * x + sxy * y, sxy * x + syy * y]) / R).max() < 1e-9 * P / R
    d, X, Y = 1e-6, np.array([0.007, -0.013, 0.002]), np.array([0.011, 0.004, -0.02])
    ds = [(np.array(brazilian.point_load_stress(X + d * (k == 0), Y + d * (k == 1), P))
           - np.array(brazilian.point_load_stress(X - d * (k == 0), Y - d * (k == 1), P))) / (2 * d) for k in (0, 1)]
    assert np.abs([ds[0][0] + ds[1][2], ds[0][2] + ds[1][1]]).max() < 1e-6 * P / R ** 2
    xs = np.linspace(-R, R, 200001)
    assert np.trapz(brazilian.point_load_stress(xs, 0 * xs, P)[1], xs) == pytest.approx(-P, rel=1e-6)


def test_brazilian_seam_mesh_has_the_loaded_diameter_as_edges():
    """disc_mesh(seam=True): a straight line of edges from pole to pole at x = 0, no longer than
    h; the rim's polygon area either way."""
    import numpy as np
    n, R = 12, brazilian.DIAMETER / 2
    plain, seam = brazilian.disc_mesh(n), brazilian.disc_mesh(n, seam=True)
    assert seam.areas().sum() == pytest.approx(plain.areas().sum(), rel=1e-12)
    assert (plain.areas() > 0).all() and (seam.areas() > 0).all()
    for m in (plain, seam):
        assert np.abs(m.nodes[np.argmax(m.nodes[:, 1])]).tolist() == pytest.approx([0, R], abs=1e-15)
    k = 4 * math.ceil(math.pi * n / 4)  # the rim's vertices
    assert seam.areas().sum() == pytest.approx(0.5 * k * R ** 2 * math.sin(2 * math.pi / k), rel=1e-12)
    on = np.flatnonzero(np.abs(seam.nodes[:, 0]) < 1e-12 * R)
    on = on[np.argsort(seam.nodes[on, 1])]
    assert seam.nodes[on[[0, -1]], 1] == pytest.approx([-R, R], rel=1e-12)
    assert np.diff(seam.nodes[on, 1]).max() <= brazilian.DIAMETER / n * (1 + 1e-12)
    edges = {tuple(sorted(e)) for t in seam.triangles for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert all(tuple(sorted(p)) in edges for p in zip(on[:-1], on[1:]))
    assert len(np.flatnonzero(np.abs(plain.nodes[:, 0]) < 1e-12 * R)) < len(on)


@pytest.mark.parametrize("turn", (1, 10))
def test_brazilian_turned_mesh_keeps_its_rim_and_poles_and_a_seam_refuses_a_turn(turn):
    """A turn by rim steps (10 of the 40 at D/h = 12: a quarter turn) is a rotation: the same
    areas (no reflection), the rim's vertices onto the rim's, a vertex at each pole."""
    import numpy as np
    m, R = brazilian.disc_mesh(12), brazilian.DIAMETER / 2
    t = brazilian.disc_mesh(12, turn=turn)
    assert t.areas() == pytest.approx(m.areas(), rel=1e-12) and (t.areas() > 0).all()
    k = np.arctan2(t.nodes[:, 1], t.nodes[:, 0])[np.abs(np.hypot(*t.nodes.T) - R) < 1e-12 * R] / (2 * math.pi / 40)
    assert np.abs(k - np.round(k)).max() < 1e-9 and sorted(np.round(k).astype(int) % 40) == list(range(40))
    for pole in (1, -1):
        p = t.nodes[np.argmax(pole * t.nodes[:, 1])]
        assert abs(p[0]) < 1e-15 and pole * p[1] == pytest.approx(R, rel=1e-15)
    assert not np.allclose(np.sort(t.nodes[:, 0]), np.sort(m.nodes[:, 0]))  # another realisation
    with pytest.raises(ValueError, match=f"turn = {turn} with seam"):
        brazilian.disc_mesh(12, seam=True, turn=turn)


def test_brazilian_curved_jaws_touch_the_poles_with_the_isrm_radius(scene):
    import numpy as np
    sc = brazilian.build("energy/paper", D_over_h=12, jaws="curved")
    R, Rj = brazilian.DIAMETER / 2, brazilian.JAW_RADIUS
    assert Rj == pytest.approx(1.5 * R)
    for name, side in (("top", 1.0), ("bottom", -1.0)):
        x = sc[name].positions()
        assert np.min(side * x[:, 1]) == pytest.approx(R, rel=1e-12)  # its face touches the pole
        face = np.abs(np.hypot(x[:, 0], x[:, 1] - side * (R + Rj)) - Rj) < 1e-9 * Rj
        assert face.sum() == brazilian.JAW_ARC_SEGMENTS + 1      # the arc's vertices
        assert np.ptp(x[face, 0]) == pytest.approx(brazilian.PLATE_WIDTH, rel=1e-12)
        assert (np.hypot(x[:, 0], x[:, 1] - side * (R + Rj)) <= Rj * (1 + 1e-12)).all()  # no node below the face
    assert brazilian.load(sc) == 0.0 and brazilian.plate_contact_width(sc) == 0.0
    with pytest.raises(ValueError, match="'round'"):
        brazilian.build("energy/paper", D_over_h=12, jaws="round")


def test_brazilian_centre_stress_follows_the_elastic_solution_before_the_first_break(scene):
    """The seam disc at D/h = 12 loaded to ~0.6 P(f_t) at 0.5 m/s: no joint broken, the centre's
    mean sxx within 8 % of Frocht's (0.93-0.94 measured on this mesh: doc/notes/fracture.md), the
    two plates' loads equal within 3 %, and the contact wider than a point, of the order of the
    Hertz width."""
    import fdem
    sc = brazilian.build("energy/paper", dt=2.0, D_over_h=12, plate_speed=0.5, seam=True,
                         track_energy=False)
    fdem.run(int(round(140e-6 / (2 * 0.5 * sc.dt))))  # 140 um of closure
    P = brazilian.load(sc)
    assert 0.4 < brazilian.splitting_strength(P) / uniaxial.F_T < 0.9
    assert not sc["disc"].joint_broken().any()
    model, elastic = brazilian.centre_stress(sc)
    assert model / elastic == pytest.approx(1.0, abs=0.08)
    top, bottom = sc["top"].contact_force(sc["disc"])[1], -sc["bottom"].contact_force(sc["disc"])[1]
    assert top / bottom == pytest.approx(1.0, abs=0.03)
    hertz = brazilian.hertz_contact_width(P, uniaxial.E / (1 - uniaxial.NU ** 2))
    assert 0.5 * hertz < brazilian.plate_contact_width(sc) < 3 * hertz


def test_brazilian_splitting_peak_is_the_load_before_the_first_drop_not_the_largest():
    """A split disc between flat plates reloads (the halves crush) past the splitting load: the
    splitting peak is the largest load before the first 5 % drop; noise under 5 % is no split."""
    import numpy as np
    rise = np.linspace(0, 1, 50)
    noisy = rise * (1 + 0.02 * np.sin(np.arange(50)))                       # < 5 % wiggles: no split
    loads = np.concatenate([noisy, [0.8, 0.7], np.linspace(0.75, 1.6, 20)])  # split, then reload higher
    k = brazilian.splitting_peak(loads)
    assert k == int(np.argmax(noisy)) and loads.max() > loads[k]
    assert brazilian.splitting_peak(rise) == 49 and brazilian.splitting_peak([]) == 0


def test_brazilian_joint_penalty_scales_p_f_and_with_it_the_joints_time_step(scene):
    """joint_penalty = 4: the law's P_f is 4 x Table 2's, and the joints' critical step, ~ h sqrt(rho / k)
    with k = P_f + P_s per joint (the cohesive penalty and the frictional slider, section 9), falls
    by sqrt((P_f + P_s) / (4 P_f + P_s)) = 1 / sqrt(3) for Table 2's P_s = P_f / 2."""
    import fdem
    steps = []
    for factor in (1.0, 4.0):
        sc = brazilian.build("energy/paper", D_over_h=12, joint_penalty=factor)
        assert sc["disc"].shape.jointLaw.penalty == pytest.approx(uniaxial.P_F * factor, rel=1e-15)
        steps.append(fdem.time_steps()["critical_joints"])
    ps = uniaxial.PS
    assert steps[1] / steps[0] == pytest.approx(math.sqrt((uniaxial.P_F + ps) / (4 * uniaxial.P_F + ps)), rel=1e-9)
