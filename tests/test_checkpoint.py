# SPDX-License-Identifier: GPL-2.0-or-later
"""Checkpoint and resume (fdem.checkpoint): a paper script killed half-way and resumed ends with
the uninterrupted run's metrics and figures, bit for bit; a checkpoint that does not match is
refused and left as it is."""
import filecmp
import json
import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(REPO, "scripts", "yade-fdem")
# metrics that time the run (wall and CPU clocks, the machine, the command): not results
TIMING = {"step_cost_s", "machine", "command", "wall_to_peak_s", "cpu_to_peak_s", "step_s", "engine_shares", "r_effi",
          "r_effi_cpu", "full_mode_estimate_s", "wall_s", "estimated_wall_s", "wall_time_s", "wall_per_simulated_s"}


def _script(name):
    return os.path.join(REPO, "scripts", "paper", name + ".py")


def _start(name, out, *extra):
    env = {**os.environ, "FDEM_CHECKPOINT_INTERVAL": "0"}  # write at every reset point
    return subprocess.Popen([LAUNCHER, "--python", _script(name), "--quick", "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)


def _finish(proc, timeout=600):
    text = proc.communicate(timeout=timeout)[0]
    return proc.returncode, text


def _current_case(out):
    try:
        with open(os.path.join(out, "checkpoint", "state.pkl"), "rb") as f:
            current = pickle.load(f)["current"]
    except (OSError, EOFError, pickle.UnpicklingError):
        return None
    return current and current["key"]


def _results(out):
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in TIMING}
        return [strip(v) for v in x] if isinstance(x, list) else x

    return strip(m), sorted(f for f in os.listdir(out) if f.endswith(".png"))


def _interrupted_run_matches(name, key, sig, tmp_path):
    """Run ``name --quick`` straight, and again killed with ``sig`` once its checkpoint is in case
    ``key`` (the second half), then resumed: the same metrics (clocks aside) and the same PNGs."""
    straight, broken = tmp_path / "straight", tmp_path / "broken"
    code, text = _finish(_start(name, straight))
    assert code == 0, text[-3000:]
    proc = _start(name, broken)
    while proc.poll() is None and _current_case(broken) != key:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before its checkpoint reached " + key
    proc.send_signal(sig)
    code, text = _finish(proc)
    assert code == (128 + sig if sig != signal.SIGKILL else -signal.SIGKILL), text[-3000:]
    if sig != signal.SIGKILL:
        assert "continue with the same arguments and --resume" in text
    assert not os.path.exists(broken / "metrics.json")
    code, text = _finish(_start(name, broken, "--resume"))
    assert code == 0, text[-3000:]
    assert f"resumed {key} at step" in text
    (m1, png1), (m2, png2) = _results(straight), _results(broken)
    assert m2 == m1
    assert png2 == png1 and png1
    for png in png1:
        assert filecmp.cmp(straight / png, broken / png, shallow=False), png


def test_rock_mass_killed_with_sigkill_resumes_to_the_same_metrics(tmp_path):
    _interrupted_run_matches("rock_mass_collapse", "mu=0.3", signal.SIGKILL, tmp_path)


def test_uniaxial_stopped_with_sigterm_resumes_to_the_same_metrics(tmp_path):
    """The fracturing specimen: joints' damage, broken joints and contacts go through the checkpoint."""
    _interrupted_run_matches("uniaxial_compression", "munjiza L/h=10", signal.SIGTERM, tmp_path)


def test_polyhedra_baseline_killed_with_sigkill_resumes_to_the_same_metrics(tmp_path):
    """YADE's stock polyhedra scenes (rigid prisms, the stock law's shear history) through the checkpoint."""
    _interrupted_run_matches("baseline_polyhedra", "paper mu=0.4", signal.SIGKILL, tmp_path)


def _finished_cases(out):
    try:
        with open(os.path.join(out, "checkpoint", "state.pkl"), "rb") as f:
            return len(pickle.load(f)["done"])
    except (OSError, EOFError, pickle.UnpicklingError):
        return 0


def test_mesh_sensitivity_killed_with_sigkill_resumes_to_the_same_metrics(tmp_path):
    """Its cases take seconds each: the checkpoint keeps the finished ones, a resumed run does the rest."""
    straight, broken = tmp_path / "straight", tmp_path / "broken"
    code, text = _finish(_start("mesh_sensitivity", straight))
    assert code == 0, text[-3000:]
    proc = _start("mesh_sensitivity", broken)
    while proc.poll() is None and _finished_cases(broken) < 3:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before three cases were recorded"
    proc.send_signal(signal.SIGKILL)
    _finish(proc)
    done = _finished_cases(broken)
    assert not os.path.exists(broken / "metrics.json")
    code, text = _finish(_start("mesh_sensitivity", broken, "--resume"))
    assert code == 0, text[-3000:]
    (m1, png1), (m2, png2) = _results(straight), _results(broken)
    assert m2 == m1 and done >= 3
    assert png2 == png1 and png1
    for png in png1:
        assert filecmp.cmp(straight / png, broken / png, shallow=False), png


# --- refused checkpoints: a clear error, the checkpoint left as it is -------------------------------
def _run_script(name, out, *extra):
    run = subprocess.run([LAUNCHER, "--python", _script(name), "--quick", "--out", str(out), *extra],
                         capture_output=True, text=True, timeout=120)
    return run.returncode, run.stdout + run.stderr


def test_resume_without_a_checkpoint_is_refused(tmp_path):
    code, text = _run_script("vaiont", tmp_path, "--resume")
    assert code != 0
    assert "no checkpoint" in text and str(tmp_path / "checkpoint" / "state.pkl") in text
    assert not os.path.exists(tmp_path / "metrics.json")


@pytest.fixture
def checkpoint(scene):
    return pytest.importorskip("fdem.checkpoint")


def _written(checkpoint, out, script, arguments):
    run = checkpoint.Run(str(out), arguments, script=script)
    run.finish("case", {"x": 1.0})
    run.close()
    path = out / "checkpoint" / "state.pkl"
    return path, path.read_bytes()


def test_checkpoint_of_other_arguments_script_or_code_is_refused(checkpoint, tmp_path):
    path, saved = _written(checkpoint, tmp_path, _script("vaiont"), {"quick": True})
    with pytest.raises(checkpoint.CheckpointError, match=r"another arguments.*\{'quick': True\}.*\{'quick': False\}"):
        checkpoint.Run(str(tmp_path), {"quick": False}, resume=True, script=_script("vaiont"))
    with pytest.raises(checkpoint.CheckpointError, match=r"another script.*'vaiont.py'.*'rock_mass_collapse.py'"):
        checkpoint.Run(str(tmp_path), {"quick": True}, resume=True, script=_script("rock_mass_collapse"))
    edited = tmp_path / "other" / "vaiont.py"  # the same script's name, another content
    edited.parent.mkdir()
    edited.write_text(open(_script("vaiont")).read() + "\n# edited\n")
    with pytest.raises(checkpoint.CheckpointError, match="another code version"):
        checkpoint.Run(str(tmp_path), {"quick": True}, resume=True, script=str(edited))
    assert path.read_bytes() == saved  # nothing lost
    run = checkpoint.Run(str(tmp_path), {"quick": True}, resume=True, script=_script("vaiont"))
    assert run.finished("case") == {"x": 1.0}
    run.close()


def test_unreadable_checkpoint_is_refused(checkpoint, tmp_path):
    (tmp_path / "checkpoint").mkdir()
    (tmp_path / "checkpoint" / "state.pkl").write_bytes(b"not a pickle")
    with pytest.raises(checkpoint.CheckpointError, match="not a readable checkpoint"):
        checkpoint.Run(str(tmp_path), {}, resume=True, script=_script("vaiont"))


def test_a_kill_while_writing_leaves_the_previous_checkpoint(checkpoint, scene, tmp_path):
    """The new scene file is written first and state.pkl replaced after: a write that dies before
    the replace leaves the previous state and the scene file it names."""
    import fdem
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025), fdem.material(young=30e9, poisson=0.25, density=2700),
                  velocity=(1.0, 0.0))
    scene.engines = fdem.engines(dt="auto")
    run = checkpoint.Run(str(tmp_path), {}, script=_script("vaiont"), span=10)
    run.start("case")
    fdem.run(10)
    run.boundary({"n": 1})
    run._write()
    before = (tmp_path / "checkpoint" / "state.pkl").read_bytes()
    fdem.run(10)
    run.boundary({"n": 2})
    real_replace = os.replace

    def dies(src, dst):  # the kill: after the scene file, before state.pkl
        if dst.endswith("state.pkl"):
            raise KeyboardInterrupt
        real_replace(src, dst)

    os.replace = dies
    try:
        with pytest.raises(KeyboardInterrupt):
            run._write()
    finally:
        os.replace = real_replace
    run.close()
    assert (tmp_path / "checkpoint" / "state.pkl").read_bytes() == before
    resumed = checkpoint.Run(str(tmp_path), {}, resume=True, script=_script("vaiont"), span=10)
    state = resumed.start("case")
    resumed.close()
    assert state == {"n": 1} and scene.iter == 10


def _nodes(name):
    """The named node array ('pos', 'vel') of every mesh body of the scene, stacked (N x 2)."""
    import fdem
    return np.vstack([np.frombuffer(b.shape.getArray(name)).reshape(-1, 2) for b in fdem.arrays.meshes()])


def test_reset_points_keep_the_trajectory_of_a_loaded_scene(checkpoint, scene, tmp_path):
    """With reset points every 100 steps, a run of the rock mass resumed from a checkpoint gives the
    straight run's positions and ledger bit for bit over 600 steps. (Reset points were introduced
    for the node-body core, whose scene continued after O.load left the straight run at round-off
    within ~30 steps, the reloaded collider; the array core's continues bit for bit even without.)"""
    import fdem
    from fdem.cases import rock_mass

    def straight(span, resume_at=None):
        rock_mass.build(mu=0.3, mesh=1 / 0.3)
        run = checkpoint.Run(str(tmp_path / str(resume_at)), {}, resume=resume_at == "resume",
                             script=_script("rock_mass_collapse"), span=span)
        state = run.start("case") or {"n": 0}
        while state["n"] < 12:
            fdem.run(50)
            state["n"] += 1
            run.boundary(state)
            if resume_at == "write" and state["n"] == 4:
                run._write()
                run.close()
                return None
        run.close()
        return np.hstack([_nodes("pos"), _nodes("vel")]), fdem.energy()

    pos, ledger = straight(span=100)
    assert straight(span=100, resume_at="write") is None
    os.rename(tmp_path / "write", tmp_path / "resume")
    pos2, ledger2 = straight(span=100, resume_at="resume")
    np.testing.assert_array_equal(pos2, pos)
    assert ledger2 == ledger

    def plain(load):  # no reset points: a save and load half-way changes nothing on arrays either
        rock_mass.build(mu=0.3, mesh=1 / 0.3)
        fdem.run(200)
        if load:
            scene.save(str(tmp_path / "plain.yade"))
            scene.load(str(tmp_path / "plain.yade"))
        fdem.run(400)
        return _nodes("pos")

    np.testing.assert_array_equal(plain(True), plain(False))


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
