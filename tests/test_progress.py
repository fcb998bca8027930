# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.run(progress=...): plain lines off a terminal, quiet by default, the steps unchanged."""
import re

import pytest

fdem = pytest.importorskip("fdem")
pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")


def falling_block(scene):
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), fdem.material(young=1e9, poisson=0.2, density=1000))
    scene.engines = fdem.engines(gravity=(0, -9.81))
    scene.dt = 1e-6


def test_quiet_by_default_off_a_terminal(scene, capsys):
    falling_block(scene)
    calls = []
    t = fdem.run(10, every=5, callback=lambda: calls.append(scene.iter))
    assert capsys.readouterr().out == "" and calls == [5, 10] and t.steps == 10


def test_plain_lines_report_steps_time_and_balance(scene, capsys):
    falling_block(scene)
    calls = []
    t = fdem.run(1000, every=400, callback=lambda: calls.append(scene.iter), progress=True)
    assert calls == [400, 800, 1000] and t.steps == 1000 and scene.iter == 1000
    lines = capsys.readouterr().out.splitlines()
    last = lines[-1]
    m = re.fullmatch(r"\[fdem\.run\] step 1000/1000, t = (\S+) s, energy balance (\S+) J/m, wall \S+ s, ETA 0\.0 s",
                     last)
    assert m, last
    assert float(m.group(1)) == pytest.approx(scene.time, rel=1e-5)
    e = fdem.energy()
    assert float(m.group(2)) == pytest.approx(e["total"] + e["dissipated"] - e["boundary_work"], rel=1e-5)


def test_bad_progress_is_named(scene):
    falling_block(scene)
    with pytest.raises(ValueError, match="progress"):
        fdem.run(1, progress="yes")
