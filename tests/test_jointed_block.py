# The jointed block of the array-core issue (fdem.cases.jointed_block) and its benchmark: a joint on
# every interior edge, the loading as stated, and the benchmark's records.
# SPDX-License-Identifier: GPL-2.0-or-later
import json
import os
import subprocess

import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from fdem.cases import jointed_block  # noqa: E402
from yade import O  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_every_interior_edge_is_a_joint_and_the_top_is_pressed_at_the_stated_speed(scene):
    s = jointed_block.build("energy/paper", nx=4, ny=5)
    assert s.info["triangles"] == 2 * 4 * 5
    assert s.info["joints"] == s.info["interior_edges"] == 4 * 6 + 5 * 5 + 4 * 5 - 2 * (4 + 5)
    block = s["block"]
    x0 = block.positions()
    fdem.run(100)
    dy = block.positions()[:, 1] - x0[:, 1]
    top = np.isin(block.node_ids, block.nodes_where(lambda x, y: y > 5 * jointed_block.CELL - 1e-12))
    bottom = np.isin(block.node_ids, block.nodes_where(lambda x, y: y < 1e-12))
    # 100 steps of x += v dt at y ~ 2.5 mm: each rounds by up to half an ulp of y (2.2e-19 m)
    ulp = np.spacing(5 * jointed_block.CELL)
    np.testing.assert_allclose(dy[top], -jointed_block.SPEED * O.time, rtol=0, atol=100 * ulp)
    assert np.all(dy[bottom] == 0)
    assert fdem.fracture.joints_engine().brokenJoints == 0


def test_jointed_block_benchmark_reports_both_contacts(tmp_path):
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), os.path.join(REPO, "scripts", "bench", "jointed_block.py"),
                          "--quick", "--threads", "1,2", "--warmup", "2", "--steps", "5", "--rounds", "2", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    data = json.loads((tmp_path / "jointed_block.json").read_text())
    records = data["results"]
    assert [(r["model"], r["threads"]) for r in records] == [(m, j) for m in jointed_block.MODELS for j in (1, 2)]
    for r in records:
        assert r["triangles"] == 2 * 20 * 26 and r["joints"] == r["interior_edges"]
        assert r["ns_wall"] > 0 and r["ns_cpu"] > 0 and r["rss_bytes"] > 0 and r["rss_running_bytes"] > 0
        assert len(r["round_ns_wall"]) == 2 and r["ns_wall"] == min(r["round_ns_wall"])  # the fastest round counts
    assert [(r["model"], r["threads"]) for r in data["speedups"]] == [(m, 2) for m in jointed_block.MODELS]
    assert all(r["wall_speedup"] > 0 for r in data["speedups"])
