# SPDX-License-Identifier: GPL-2.0-or-later
"""scripts/paper/uniaxial_compression.py --collect: the runs of a sweep done in parts merged into
Fig. 11c and the peak against L/h (r_effi the ratio of the CPU times to the peak, a later directory
winning for the same contact and L/h), and a clear error for a directory that holds no run."""
import json
import os
import subprocess

import pytest

from test_paper_quick import REPO, check_figures

SHARES = {"fdemMeshJoints": 0.5, "fdemMeshContact": 0.3, "fdemMeshStep": 0.19, "collider": 0.01}


def _run(model, n, cpu, peak, shares=SHARES):
    return {"model": model, "L_over_h": n, "triangles": 10 * n, "steps_to_peak": 1000, "cpu_to_peak_s": cpu,
            "peak_stress": peak, "engine_shares": shares}


def _write(path, runs):
    path.mkdir()
    with open(path / "metrics.json", "w") as f:
        json.dump({"quick": False, "plate_speed": 0.05, "runs": runs}, f)
    return str(path)


def _collect(dirs, out):
    return subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                           os.path.join(REPO, "scripts", "paper", "uniaxial_compression.py"),
                           "--collect", ",".join(dirs), "--out", str(out)], capture_output=True, text=True, timeout=300)


def test_collect_merges_the_parts_of_a_sweep_into_r_effi_per_L_over_h(tmp_path):
    heavier_contact = dict(SHARES, fdemMeshContact=0.6, fdemMeshJoints=0.2)
    first = _write(tmp_path / "a", [_run("energy/paper", 10, 100.0, 55e6), _run("munjiza", 10, 130.0, 54e6, heavier_contact),
                                    _run("energy/paper", 20, 999.0, 1e6)])  # L/h 20 redone below
    second = _write(tmp_path / "b", [_run("energy/paper", 20, 200.0, 56e6), _run("munjiza", 20, 220.0, 55e6),
                                     _run("energy/paper", 70, 900.0, 57e6)])  # Munjiza 70 not done yet
    run = _collect([first, second], tmp_path / "out")
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    with open(tmp_path / "out" / "metrics.json") as f:
        m = json.load(f)
    assert m["r_effi_cpu"] == {"10": 1.3, "20": 1.1}  # 70 has one contact only: no ratio
    # the contact pass alone, its share x the CPU time: 130 x 0.6 / (100 x 0.3) at L/h 10; at 20 the
    # same share for both, so the whole step's ratio
    assert m["r_effi_contact_cpu"] == pytest.approx({"10": 2.6, "20": 1.1}, rel=1e-12)
    assert {(r["model"], r["L_over_h"]): r["source"] for r in m["runs"]}[("energy/paper", 20)] == second
    check_figures(tmp_path / "out")


def test_collect_names_a_directory_without_metrics(tmp_path):
    run = _collect([str(tmp_path / "missing")], tmp_path / "out")
    assert run.returncode != 0 and "missing/metrics.json does not exist" in run.stdout + run.stderr


def test_collect_draws_fig_12_with_each_curves_fluctuation_at_the_largest_recorded_L_over_h(tmp_path):
    # A curve with one drop of 10 MPa on the way to its peak of 50: total variation 70, rise 50, so
    # its fluctuation is (70 - 50) / 50 = 0.4; a monotone one has none. L/h 10 recorded no curves.
    strain = [0, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3]
    bumpy = dict(_run("munjiza", 20, 130.0, 50e6), strain=strain, stress=[0, 1e7, 3e7, 2e7, 4e7, 5e7, 3e7])
    smooth = dict(_run("energy/paper", 20, 100.0, 50e6), strain=strain, stress=[0, 1e7, 2e7, 3e7, 4e7, 5e7, 3e7])
    parts = _write(tmp_path / "a", [_run("energy/paper", 10, 100.0, 55e6), _run("munjiza", 10, 130.0, 54e6), bumpy, smooth])
    run = _collect([parts], tmp_path / "out")
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    with open(tmp_path / "out" / "metrics.json") as f:
        m = json.load(f)
    assert m["fluctuation"] == {"munjiza L/h=20": 0.4, "energy/paper L/h=20": 0.0}
    # simulated time from the last strain 2 v t / H (6e-3 at 0.05 m/s on 0.1 m: 6 ms); none without a curve
    times = {(r["model"], r["L_over_h"]): r["simulated_time_s"] for r in m["runs"]}
    assert times[("munjiza", 20)] == pytest.approx(6e-3, rel=1e-12) and times[("munjiza", 10)] is None
    assert (tmp_path / "out" / "uniaxial_stress_strain_L20.png").is_file()
    check_figures(tmp_path / "out")


def test_models_option_names_an_unknown_contact(tmp_path):
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python",
                          os.path.join(REPO, "scripts", "paper", "uniaxial_compression.py"),
                          "--models", "energy/paper,hertz", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert run.returncode != 0 and "'hertz' is not one of" in run.stdout + run.stderr
