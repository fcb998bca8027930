"""The paper scripts' --quick runs reproduce the analytical or paper values they print."""
import json
import math
import os
import re
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Uniaxial compression, quick (L/h = 10, 0.5 m/s, dt 6e-8 s): peak / Mohr-Coulomb bound measured
# 0.866 (energy-conserving) and 0.870 (Munjiza) at 0.50 % strain. The bound of the joints' envelope
# is an upper estimate (the shear process zone is under-resolved and cracks start in tension at
# the stress concentrations), so the band is wide below it and tight above it.
UC_PEAK_BAND = (0.7, 1.05)
# E + D - W_boundary drifts by 6.1e-4 of W_boundary (quick UC), 3.2e-4 (quick Brazilian), all of
# it at breakage: the integration error of the joints' breakage, first order in dt (measured at
# L/h = 5: 6.4e-4 at dt = 6e-8 s, 1.67e-4 at 1.5e-8 s).
UC_LEDGER_REL = 1.5e-3
# Brazilian splitting strength / f_t, measured 1.83 (D/h = 12) and 2.13 (D/h = 20): the quick 0.5 m/s
# adds 22-43 % to the quasi-static strength and the crack's zigzag along the Delaunay mesh's edges the
# rest (doc/notes/fracture.md section 10); "of the order of f_t".
BRAZILIAN_BAND = (0.8, 3.0)


def quick_metrics(name, tmp_path):
    out = tmp_path / name
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                          os.path.join(REPO, "scripts", "paper", name + ".py"), "--quick", "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    assert any(f.endswith(".png") for f in os.listdir(out)), "the script must write its figure"
    check_figures(out)
    with open(out / "metrics.json") as f:
        return json.load(f)


def readme_numbers(pattern):
    """The numbers the README quotes where ``pattern`` (a regex with one group per number) matches
    it: the quick runs below check them, so that the README cannot go stale."""
    with open(os.path.join(REPO, "README.md")) as f:
        found = re.search(pattern, f.read())
    assert found, f"README.md no longer has {pattern!r}: update the test with the README"
    return [float(g) for g in found.groups()]


def check_figures(out):
    """Every figure the script wrote (fdem.harness.save_figure records its axes in figures.json):
    each plotting axes has an x and a y label, and its legend hides no data point."""
    with open(out / "figures.json") as f:
        figures = json.load(f)
    pngs = {f[:-4] for f in os.listdir(out) if f.endswith(".png")}
    assert set(figures) == pngs, "every PNG must come from fdem.harness.save_figure"
    for name, axes in figures.items():
        assert axes, f"{name}: no plotting axes"
        for k, ax in enumerate(axes):
            where = f"{name}, axes {k} ({ax['title']!r})"
            assert ax["xlabel"].strip() and ax["ylabel"].strip(), f"{where}: unlabelled axis"
            assert ax["legend_covers"] == 0, f"{where}: its legend hides {ax['legend_covers']} data points"


def test_elastic_bar(tmp_path):
    m = quick_metrics("elastic_bar", tmp_path)
    assert abs(m["period_rel_error"]) < 0.02  # measured +1.7e-3 on the coarse quick mesh
    assert 1.8 < m["energy_drift_order"] < 2.2  # central differences: second order
    assert m["momentum_error_rel"] < 1e-13


def test_block_collision_3_1(tmp_path):
    m = quick_metrics("block_collision", tmp_path)
    assert m["momentum_error_rel"] < 1e-13  # round-off; the paper reports 2.7e-9 relative
    # At the paper's dt (0.73 x the contact's critical step, 0.6 x its stiffest edge's alone) the ledger
    # closes to 2.7e-3: the integration error, which falls to 1.5e-5 at dt/4 (measured); a model error would not.
    assert m["energy_ledger_error"] < 4e-3
    # the blocks in contact on a clock of dt/8 (substeps 8): 4.27e-5, what the whole scene at dt/8 gives
    assert m["substeps"] == 8 and m["energy_ledger_error_substeps"] < 1e-4


def test_normal_direction_3_4(tmp_path):
    m = quick_metrics("normal_direction", tmp_path)
    assert m["gamma_max_deviation_deg"] < 1e-9  # exactly 90 degrees: G and H lie on the target edge
    assert m["normal_force_max_rel_deviation"] < 1e-11  # P_n S |GH| / S_d throughout (measured 7.5e-13)
    assert m["munjiza_gamma_max_deviation_deg"] > 1.0  # Munjiza's law does deviate (measured 4.64 deg)


def test_tangential_force_3_5(tmp_path):
    m = quick_metrics("tangential_force", tmp_path)
    assert m["shear_force_max"] < 1e-12 * m["normal_force_final"]  # no spurious friction under pure approach
    # the rigid drive's force is the two pairs' P_n S |GH| / S_d (measured 1.7e-15)
    assert abs(m["normal_force_final"] / m["normal_force_final_rigid_analytical"] - 1) < 1e-12
    assert m["munjiza_shear_force_max"] > 1e-3 * m["munjiza_normal_force_final"]  # Munjiza's grows (Fig. 10)


def test_incline_sliding_3_2(tmp_path):
    cases = quick_metrics("incline_sliding", tmp_path)["cases"]
    for mu in ("0.0", "0.2", "0.4"):  # sliding: Eqs. 33-34 within 1 % (measured <= 4e-4 at t = T)
        c = cases[f"mu={mu}"]
        assert abs(c["displacement_rel_error"]) < 0.01
        assert abs(c["velocity_rel_error"]) < 0.01
    for mu in ("0.2", "0.8"):  # forces: Eqs. 35-36 within 1 % (measured ~1e-9)
        c = cases[f"mu={mu}"]
        assert abs(c["normal_force_rel_error"]) < 0.01
        assert abs(c["shear_force_rel_error"]) < 0.01
    assert abs(cases["mu=0.8"]["creep"]) < 1e-8  # sticks: only the elastic settling (1.6e-10 m) moves it


def test_mesh_sensitivity_3_3(tmp_path):
    """The issue's test, on the body-level variant: its energy-conserving force fluctuates less than
    Munjiza's on the same mesh (in fact not at all), at the analytical P_n S |grad S| / S_d,ab
    whatever the mesh. Measured honestly too: the per-pair force is NOT mesh independent (notes A3,
    caution 2: F_i = P_n delta w_i^2 / S_d per target element; quick case 4 fluctuates 0.49 against
    Munjiza's 0.27); the structured cases reproduce the notes' A-8 (EC) and B-4 (Munjiza) values."""
    m = quick_metrics("mesh_sensitivity", tmp_path)
    for case in m["cases"].values():
        body, pair, munjiza = case["energy-body"], case["energy"], case["munjiza"]
        assert body["fluctuation"] < munjiza["fluctuation"]
        # round-off: measured 7.7e-13, 5.1e-15, 8.9e-16 and 6.1e-15
        assert body["fluctuation"] < 1e-11
        assert abs(body["mean"] / m["body_level_force_analytical"] - 1) < 1e-12
        assert body["python_check_max_rel_error"] < 1e-14  # = P_n S |grad S| / S_d,ab from the interactions
        assert body["summed_overlap_rel_error"] < 1e-12    # S_ab = L x depth while Block-1 slides
        assert pair["flat_estimate_max_rel_error"] < 0.1  # the per-pair force follows sum w_i^2 (measured 4-6 %)
        assert pair["fluctuation"] > 0.05  # ... and so fluctuates with the mesh (measured 0.28-0.49)
        assert body["shear_max"] == pair["shear_max"] == 0.0
        # the depth potential: local per pair and still mesh independent, P DEPTH (SIDE - DEPTH/2) on every
        # mesh (fluctuation measured 3.9e-13 and 3.7e-13 on quick cases 1 and 4)
        depth = case["energy-depth"]
        assert depth["fluctuation"] < 1e-11
        assert abs(depth["mean"] / m["depth_force_analytical"] - 1) < 1e-12
    s = m["structured"]
    assert abs(s["h=2mm,offset=0mm"]["energy"]["initial"] / 2.115e7 - 1) < 2e-3    # notes A-8: 0.0705 in units P_n = 1, mm
    assert abs(s["h=5mm,offset=2.5mm"]["energy"]["initial"] / 2.925e7 - 1) < 2e-3  # notes A-8: 0.0975
    assert abs(s["h=2mm,offset=0mm"]["munjiza"]["initial"] / 3.035e8 - 1) < 2e-3   # notes B-4: 1.0117
    assert s["h=5mm,offset=0mm"]["munjiza"]["fluctuation"] < 1e-10  # additive over a whole number of elements
    for mesh in s.values():  # the body-level force does not see the element size or the offset
        assert abs(mesh["energy-body"]["initial"] / m["body_level_force_analytical"] - 1) < 1e-12  # measured 1.2e-14


def test_polyhedra_baseline_3_1_3_2(tmp_path):
    """The stock rigid-polyhedra baseline: exact momentum, the analytical contact time of a rigid
    face impact, and (softened so the stock intersection resolves the overlap) Eqs. 33-34."""
    m = quick_metrics("baseline_polyhedra", tmp_path)
    c = m["collision"]
    assert c["momentum_error_max"] < 1e-13
    assert abs(c["contact_time"] / c["contact_time_analytical"] - 1) < 0.05  # one-step resolution (dt/T = 5 %)
    inc = m["incline"]
    for mu in ("0.0", "0.2", "0.4"):  # measured 1e-10, 2e-4, 1e-3 in the quick run
        assert abs(inc[f"soft/mu={mu}"]["displacement_rel_error"]) < 1e-2
        assert abs(inc[f"soft/mu={mu}"]["velocity_rel_error"]) < 1e-2
    assert abs(inc["soft/mu=0.8"]["creep"]) < 1e-9  # sticks (measured 3e-12 m)


def test_rock_mass_collapse_4_1(tmp_path):
    """Quick 4.1 (1 m elements, 0.06 s, mu = 0 and 0.3): each ledger closes, friction takes
    kinetic energy, the lost mechanical energy differs between the cases by exactly the
    difference of the friction and viscous works, and the deposit has not spread yet."""
    m = quick_metrics("rock_mass_collapse", tmp_path)
    c0, c3 = m["cases"]["mu=0.0"], m["cases"]["mu=0.3"]
    for c in (c0, c3):
        assert c["finite"]
        assert c["ledger_drift_rel"] < 1e-4  # of the released potential energy (measured 5.6e-7, 9.5e-6)
        assert c["lowest_node_y"] > -1e-3  # no block sinks into the ground (penetration << 1 mm)
        # 0.06 s after release nothing has spread yet (nodes at < 1 m/s): the deposit is the footprint
        assert c["run_out_left"] < 0.1 and c["run_out_right"] < 0.1  # measured 0.025 m at most
    assert c0["friction_work"] == 0.0  # frictionless: no friction work at all
    assert c3["friction_work"] > 0.05 * c3["mechanical_energy_lost"]  # friction dissipates
    assert c3["kinetic_final"] < 0.8 * c0["kinetic_final"]  # measured 34 against 56 kJ/m
    d = c3["vs_first"]
    assert d["mismatch_rel"] < 1e-3  # the friction + viscous works account for the difference
    assert d["friction_work_difference"] > 0.5 * d["lost_difference"]  # and friction is most of it


def test_vaiont_4_2(tmp_path):
    """Quick 4.2 (the case's x4 coarse mesh, 1.5 s from rest): the ledger closes, friction works,
    the monitoring points start from rest and speed up, the slide mass moves down-slope (towards
    the valley and down) and stays on its fixed base."""
    from fdem.cases import vaiont
    m = quick_metrics("vaiont", tmp_path)
    assert m["finite"]
    assert m["dt_capped"] and m["dt"] < m["dt_paper"]  # the paper's 2e-4 s is above the critical step
    # total + dissipated - boundary work - E(0), of the released potential (measured 3.6e-5, drifting
    # with t: O(dt^2) integration error plus the stiff contacts' round-off)
    assert m["ledger_drift_rel"] < 1e-4
    assert m["friction_work"] > 0.2 * m["released_potential"]  # friction takes a large share (measured 0.45)
    quoted = readme_numbers(r"quick, (\d+) triangles, ([\d.]+) s: drift (\d\.\de-\d) of the released potential, "
                            r"friction work ([\d.]+) of it; the deepest rock node ([\d.]+) m into the base")
    assert quoted == [m["triangles"], m["duration"], float(f"{m['ledger_drift_rel']:.1e}"),
                      round(m["friction_work"] / m["released_potential"], 2), round(m["base_penetration_series_max"], 2)]
    for name, mp in m["mp_speed"].items():
        v = mp["v"]
        assert all(map(math.isfinite, v)), name
        # from rest: the first sample follows the first step, at most g dt (measured 1.59e-3 m/s for MP-1)
        assert mp["initial"] <= 1.001 * vaiont.G * m["dt"], name
        assert mp["final"] > 1.0, name  # speeding up (measured 3.0-4.3 m/s at 1.5 s)
        n = len(v)
        assert v[n // 2] > v[n // 10] and v[-1] > v[n // 2], name  # rising
    dx, dy = m["centroid_travel"]
    assert dx > 1.0 and dy < -0.5  # down-slope: towards the valley and down (measured 1.85, -1.02 m)
    assert m["front_travel"] > 1.0  # the front advances (measured 3.6 m)
    assert m["triangles_below_base"] == 0  # no triangle passes into the fixed base
    # and no node sinks deeper than 5 % of the element (measured 0.37 m = 2.2 % of 16.8 m, on the seat)
    assert m["base_penetration_series_max"] < 0.05 * m["element_size"]
    # that node is a rock corner, as deep as the per-pair law's cubic corner force puts it
    # (tests/test_base_penetration.py); the pair's depth is one step earlier than the node's position
    c = m["deepest_base_contact"]
    assert c["nodes_below"] == 1 and c["corner_depth"] == pytest.approx(c["depth"], rel=1e-9)
    assert c["depth"] == pytest.approx(m["base_penetration_max"], rel=1e-2)
    assert c["depth"] > 1e3 * c["flat_depth"]  # measured 0.368 m against 7.0e-5 m for a flat edge


def test_uniaxial_compression_3_6(tmp_path):
    """Quick 3.6 (L/h = 10, plates at 0.5 m/s each, the paper's dt), both contacts: the stress
    peaks and falls, the peak lies in BAND (measured, see the comments) below the Mohr-Coulomb
    bound, joints break, and the ledger E + D - W_boundary closes to the integration error."""
    m = quick_metrics("uniaxial_compression", tmp_path)
    ucs = m["mohr_coulomb_ucs"]
    assert abs(ucs - 62.35e6) < 0.01e6
    for r in m["runs"]:
        assert r["final_stress"] < 0.75 * r["peak_stress"]  # a peak exists: the stress falls after it
        assert UC_PEAK_BAND[0] * ucs < r["peak_stress"] < UC_PEAK_BAND[1] * ucs, r
        assert r["broken_at_peak"] > 0 and r["broken_at_end"] > r["broken_at_peak"]  # cracks form and grow
        assert r["ledger_drift"] < UC_LEDGER_REL * r["boundary_work"], r
    assert m["r_effi"]["10"] > 0 and m["r_effi_cpu"]["10"] > 0
    ec, mz = (next(r for r in m["runs"] if r["model"] == k) for k in ("energy/paper", "munjiza"))
    quoted = readme_numbers(r"quick, L/h = 10, 0\.5 m/s, dt 6e-8 s: ([\d.]+) MPa energy-conserving, ([\d.]+) Munjiza, "
                            r"at ([\d.]+) %")
    assert quoted == [round(ec["peak_stress"] / 1e6, 1), round(mz["peak_stress"] / 1e6, 1), round(100 * ec["peak_strain"], 2)]
    assert readme_numbers(r"ledger (\de-\d) of the boundary work") == [float(f"{ec['ledger_drift'] / ec['boundary_work']:.0e}")]


def test_uniaxial_compression_stops_past_the_rocks_peak_not_the_plates_impact_wave(tmp_path):
    """The plates' impact wave rho c v (3.0 MPa at 0.5 m/s: c = 2500 m/s in plane strain) dips as it
    steps up; at L/h = 5 under Munjiza's contact that dip once stopped the run after 85 steps at
    2.78 MPa as if past the peak. The stop now waits for a peak above 5 x rho c v: the rock's, at
    ~0.9 x the Mohr-Coulomb bound (measured 54.75 MPa, 41 broken joints)."""
    from fdem.cases import uniaxial
    assert uniaxial.impact_stress(0.5) == pytest.approx(2400 * 2500 * 0.5, rel=1e-12)
    out = tmp_path / "uc5"
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                          os.path.join(REPO, "scripts", "paper", "uniaxial_compression.py"), "--quick", "--ratios", "5",
                          "--models", "munjiza", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    with open(out / "metrics.json") as f:
        (r,) = json.load(f)["runs"]
    assert r["peak_stress"] > 0.7 * uniaxial.mohr_coulomb_ucs() and r["broken_at_end"] > 0, r
    assert r["final_stress"] < 0.75 * r["peak_stress"]


def test_uniaxial_compression_refuses_bad_ratios(tmp_path):
    """--ratios names the bad value and stops before building anything."""
    for bad, says in (("0", "must be >= 1, got 0"), ("10,x", "expected comma-separated integers")):
        run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                              os.path.join(REPO, "scripts", "paper", "uniaxial_compression.py"), "--ratios", bad,
                              "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
        assert run.returncode != 0 and f"--ratios {bad!r}" in run.stderr and says in run.stderr, run.stderr[-2000:]
        assert not os.path.exists(tmp_path / "metrics.json")


def test_brazilian_disc(tmp_path):
    """Quick Brazilian disc (D/h = 12, 20; 0.5 m/s): the splitting strength 2 P / (pi D) is of the
    order of f_t, the disc cracks near its loaded diameter (most broken joints within 0.2 R of it:
    measured 16 of 25, 47 of 54), and the ledger closes."""
    m = quick_metrics("brazilian_disc", tmp_path)
    for r in m["runs"]:
        assert BRAZILIAN_BAND[0] < r["sigma_t_over_f_t"] < BRAZILIAN_BAND[1], r
        assert r["broken_at_end"] > 0 and r["central_cracks"] > 0.5 * r["broken_at_end"], r
        assert r["ledger_drift"] < UC_LEDGER_REL * r["boundary_work"], r
    quoted = readme_numbers(r"quick, D/h = 12 and 20: ([\d.]+) and ([\d.]+) MPa")
    assert quoted == [round(r["sigma_t"] / 1e6, 2) for r in sorted(m["runs"], key=lambda r: r["D_over_h"])]


def test_brazilian_disc_refuses_bad_sizes_speeds_and_models(tmp_path):
    """--sizes, --speed and --models name the bad value and stop before building anything."""
    for option, bad, says in (("--sizes", "2", "must be >= 4, got 2"), ("--sizes", "20,x", "expected comma-separated"),
                              ("--speed", "-1", "must be a positive number"),
                              ("--models", "energy/paper,foo", "'foo' is not one of")):
        run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                              os.path.join(REPO, "scripts", "paper", "brazilian_disc.py"), option, bad,
                              "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
        assert run.returncode != 0 and says in run.stderr, run.stderr[-2000:]
        assert not os.path.exists(tmp_path / "metrics.json")
