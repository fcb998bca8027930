# SPDX-License-Identifier: GPL-2.0-or-later
"""scripts/paper/uniaxial_compression.py --collect: the runs of a sweep done in parts merged into
Fig. 11c and the peak against L/h (r_effi the ratio of the CPU times to the peak, a later directory
winning for the same contact and L/h), and a clear error for a directory that holds no run."""
import json
import os
import subprocess

from test_paper_quick import REPO, check_figures

SHARES = {"fdemMeshJoints": 0.5, "fdemMeshContact": 0.3, "fdemMeshStep": 0.19, "collider": 0.01}


def _run(model, n, cpu, peak):
    return {"model": model, "L_over_h": n, "triangles": 10 * n, "steps_to_peak": 1000, "cpu_to_peak_s": cpu,
            "peak_stress": peak, "engine_shares": SHARES}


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
    first = _write(tmp_path / "a", [_run("energy/paper", 10, 100.0, 55e6), _run("munjiza", 10, 130.0, 54e6),
                                    _run("energy/paper", 20, 999.0, 1e6)])  # L/h 20 redone below
    second = _write(tmp_path / "b", [_run("energy/paper", 20, 200.0, 56e6), _run("munjiza", 20, 220.0, 55e6),
                                     _run("energy/paper", 70, 900.0, 57e6)])  # Munjiza 70 not done yet
    run = _collect([first, second], tmp_path / "out")
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    with open(tmp_path / "out" / "metrics.json") as f:
        m = json.load(f)
    assert m["r_effi_cpu"] == {"10": 1.3, "20": 1.1}  # 70 has one contact only: no ratio
    assert {(r["model"], r["L_over_h"]): r["source"] for r in m["runs"]}[("energy/paper", 20)] == second
    check_figures(tmp_path / "out")


def test_collect_names_a_directory_without_metrics(tmp_path):
    run = _collect([str(tmp_path / "missing")], tmp_path / "out")
    assert run.returncode != 0 and "missing/metrics.json does not exist" in run.stdout + run.stderr
