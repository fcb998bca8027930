# SPDX-License-Identifier: GPL-2.0-or-later
"""scripts/reproduce: its plan (every paper script once, the runs of hours reduced by default, the
default's estimated total within 30 minutes), --only, and the plan printed before the runs."""
import glob
import json
import os
import re
import subprocess

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPRODUCE = os.path.join(REPO, "scripts", "reproduce")
PAPER = sorted(os.path.basename(p)[:-3] for p in glob.glob(os.path.join(REPO, "scripts", "paper", "[!_]*.py")))
UNITS = {"s": 1, "min": 60, "h": 3600}


def _plan(*args):
    run = subprocess.run([REPRODUCE, "--plan", *args], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    rows = [line.split() for line in run.stdout.splitlines()[1:] if line.startswith("  ") and "total" not in line]
    return {r[0]: (r[1], float(r[2]) * UNITS[r[3]]) for r in rows}


def test_default_plan_runs_every_script_within_30_minutes():
    plan = _plan()
    assert sorted(plan) == PAPER
    quick = {n for n, (mode, _) in plan.items() if mode == "quick"}
    assert {"uniaxial_compression", "rock_mass_collapse", "vaiont"} <= quick  # full runs of hours
    assert sum(t for _, t in plan.values()) <= 30 * 60


def test_long_plan_runs_every_script_in_full():
    plan, default = _plan("--long"), _plan()
    assert sorted(plan) == PAPER and {m for m, _ in plan.values()} == {"full"}
    # what the default holds back at --quick is what costs the most in full: ten times its quick run or more
    held = [n for n, (mode, _) in default.items() if mode == "quick"]
    assert held and all(plan[n][1] >= 10 * default[n][1] for n in held), {n: (plan[n][1], default[n][1]) for n in held}


def test_only_picks_scripts_and_refuses_unknown_names(tmp_path):
    assert sorted(_plan("--only", "vaiont,elastic_bar")) == ["elastic_bar", "vaiont"]
    run = subprocess.run([REPRODUCE, "--only", "elastic_bar,nosuch"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "nosuch" in run.stderr
    run = subprocess.run([REPRODUCE, "--only", "elastic_bar", "--quick", "--out", str(tmp_path)], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert run.stdout.index("plan (quick") < run.stdout.index("### elastic_bar --quick")
    assert os.path.exists(tmp_path / "elastic_bar" / "metrics.json")


def test_resume_starts_afresh_without_a_checkpoint_and_redraws_a_finished_run(tmp_path):
    def reproduce():
        run = subprocess.run([REPRODUCE, "--only", "rock_mass_collapse", "--quick", "--resume", "--out", str(tmp_path)],
                             capture_output=True, text=True, timeout=900)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        with open(tmp_path / "rock_mass_collapse" / "metrics.json") as f:
            return run.stdout, json.load(f)

    text, first = reproduce()
    assert "no checkpoint of rock_mass_collapse yet: it starts afresh" in text
    text, again = reproduce()  # finished: the checkpoint holds every case's result
    assert "### rock_mass_collapse --quick --resume" in text
    assert again["cases"] == first["cases"]
