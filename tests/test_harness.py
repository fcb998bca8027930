# SPDX-License-Identifier: GPL-2.0-or-later
"""The one harness (fdem.harness, fdem.harness.bench), the one stepping loop (fdem.run) and the
engines by label (fdem.engine), and the benchmark scenes' generators (fdem.cases.pile, grid)."""
import json
import math
import os
import time

import numpy as np
import pytest

from fdem import harness
from fdem.cases import grid, pile
from fdem.harness import bench


# --- pure functions -----------------------------------------------------------------------------
def test_markdown_table_right_aligns_numbers_and_left_aligns_text():
    table = harness.markdown_table(["name", "rate"], [["a", "1.5 M"], ["longer", "-"], ["b", "22 k"]])
    lines = table.split("\n")
    assert lines[0] == "| name   |  rate |"
    assert lines[1] == "|--------|------:|"  # text: plain rule; numbers: colon on the right
    assert lines[2] == "| a      | 1.5 M |"
    assert lines[3] == "| longer |     - |"
    assert lines[4] == "| b      |  22 k |"
    assert len({len(line) for line in lines}) == 1


def test_fmt_rate_engineering_notation():
    assert harness.fmt_rate(5.52e6) == "5.52 M"
    assert harness.fmt_rate(2e9) == "2 G"
    assert harness.fmt_rate(1234.0) == "1.23 k"
    assert harness.fmt_rate(-4.5e3) == "-4.5 k"
    assert harness.fmt_rate(12.5) == "12.5"
    assert harness.fmt_rate(999.0) == "999"
    assert harness.fmt_rate(None) == "-"
    assert harness.fmt_rate(math.inf) == "-"
    assert harness.fmt_rate(math.nan) == "-"
    assert harness.fmt_pct(0.1234) == "12.3 %"
    assert harness.fmt_pct(None) == "-"


def test_write_json_converts_numpy_and_creates_the_folder(tmp_path):
    path = harness.write_json(str(tmp_path / "a" / "b" / "x.json"),
                              {"f": np.float64(0.1), "i": np.int64(7), "v": np.arange(3), "m": np.eye(2)})
    with open(path) as f:
        back = json.load(f)
    assert back == {"f": 0.1, "i": 7, "v": [0, 1, 2], "m": [[1.0, 0.0], [0.0, 1.0]]}
    with pytest.raises(TypeError, match="object is not JSON serialisable"):
        harness.write_json(str(tmp_path / "y.json"), {"bad": object()})


def test_parse_args_default_out_is_results_of_the_script_and_is_created(tmp_path, monkeypatch):
    monkeypatch.setattr(harness, "REPO", str(tmp_path))
    monkeypatch.setattr("sys.argv", ["/somewhere/probe_script.py"])
    a = harness.parse_args("a probe", argv=[])
    assert a.out == os.path.join(str(tmp_path), "results", "probe_script")
    assert os.path.isdir(a.out) and a.quick is False
    out = tmp_path / "given" / "deeper"
    a = harness.parse_args("a probe", argv=["--quick", "--out", str(out)])
    assert a.out == str(out) and out.is_dir() and a.quick is True


def test_bench_parser_defaults_and_checks(tmp_path):
    p = bench.add_worker_options(bench.add_timing_options(bench.bench_parser("a bench", "sizes")))
    a = bench.parse_bench_args(p, ["--out", str(tmp_path)])
    assert a.threads == [1, 2] and a.repeats == 2 and a.sizes is None and a.worker is False
    assert bench.bench_parser("a bench", "sizes").get_default("out") == os.path.join(harness.REPO, "results", "bench")
    with pytest.raises(SystemExit, match="--repeats 0"):
        bench.parse_bench_args(p, ["--out", str(tmp_path), "--repeats", "0"])
    with pytest.raises(SystemExit, match="--threads"):
        bench.parse_bench_args(p, ["--out", str(tmp_path), "--threads", "0,2"])
    assert bench.parse_counts("1e3,20", (5,)) == [1000, 20]
    assert bench.parse_counts(None, (5,)) == [5]
    assert bench.run_lengths(None, True) == (0.5, 0.125) and bench.run_lengths(None, False) == (2.0, 0.2)


def test_workers_launch_from_the_repository_with_a_short_spin(monkeypatch):
    assert os.access(bench.LAUNCHER, os.X_OK) and bench.LAUNCHER == os.path.join(harness.REPO, "scripts", "yade-fdem")
    monkeypatch.delenv("GOMP_SPINCOUNT", raising=False)
    assert bench.worker_env()["GOMP_SPINCOUNT"] == bench.WORKER_SPINCOUNT == "100"
    monkeypatch.setenv("GOMP_SPINCOUNT", "300000")
    assert bench.worker_env()["GOMP_SPINCOUNT"] == "300000"  # the user's setting wins


def test_stopwatch_measures_wall_and_cpu():
    with harness.Stopwatch() as idle:
        time.sleep(0.05)
    assert idle.wall >= 0.05 and idle.cpu < 0.5 * idle.wall  # sleeping costs no CPU
    with harness.Stopwatch() as busy:
        t = time.perf_counter()
        while time.perf_counter() - t < 0.05:
            pass
    assert busy.wall >= 0.05 and 0 < busy.cpu <= busy.wall * 1.01


def test_bench_records():
    rec = {"wall_s_all": [3.0, 1.0, 2.0, 4.0],
           "engines": [{"class": "NewtonIntegrator", "share": 0.5}, {"class": "FDemMeshStep", "share": 0.5}]}
    assert bench.median_wall(rec) == 3.0  # the upper median of an even count
    assert bench.engine_entry(rec, "FDemMeshStep")["share"] == 0.5
    assert bench.engine_entry(rec, "InteractionLoop") is None


# --- fdem.run, fdem.engine ----------------------------------------------------------------------
def _tiny_scene(fdem, **engine_options):
    mat = fdem.material(young=1e7, poisson=0.25, density=1000)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, pattern="diagonal"), mat, velocity=(0.1, 0))
    fdem.add_body(fdem.mesh.rectangle(0.03, 0.01, 0.01, origin=(-0.01, -0.0101), pattern="diagonal"), mat,
                  fixed=True)
    return fdem.engines(dt="auto", **engine_options)


def test_run_steps_every_and_callback(scene):
    import fdem

    scene.engines = _tiny_scene(fdem)
    seen = []
    t = time.perf_counter()
    rt = fdem.run(10, every=3, callback=lambda: (seen.append(scene.iter), time.sleep(0.02)))
    elapsed = time.perf_counter() - t
    assert seen == [3, 6, 9, 10]  # after every 3 steps and after the last
    assert rt.steps == 10 and scene.iter == 10
    assert 0 <= rt.cpu and 0 <= rt.wall < elapsed - 4 * 0.02  # the callbacks' time is not the steps'
    seen.clear()
    rt = fdem.run(5, callback=lambda: seen.append(scene.iter))  # every=0: once, after the last
    assert seen == [15] and rt.steps == 5
    rt = fdem.run(4, every=2)  # no callback: one chunk
    assert rt.steps == 4 and scene.iter == 19
    rt = fdem.run(0, every=2, callback=lambda: seen.append("never"))
    assert rt.steps == 0 and seen == [15] and scene.iter == 19


def test_run_chunks(scene):
    import fdem

    scene.engines = _tiny_scene(fdem)
    seen = []
    rt = fdem.run(chunks=[2, 0, 5], callback=lambda: seen.append(scene.iter))
    assert seen == [2, 2, 7] and rt.steps == 7 and scene.iter == 7  # a callback after each chunk, empty ones too
    rt = fdem.run(3, chunks=(1, 2))
    assert rt.steps == 3 and scene.iter == 10


@pytest.mark.parametrize("kwargs, message", [
    (dict(), "give steps"),
    (dict(steps=-1), "steps = -1"),
    (dict(steps=5, every=-2), "every = -2"),
    (dict(chunks=[3, -1]), r"chunks = \[3, -1\]"),
    (dict(steps=4, chunks=[1, 2]), "steps = 4 but the chunks add up to 3"),
])
def test_run_rejects_bad_input(scene, kwargs, message):
    import fdem

    scene.engines = _tiny_scene(fdem)
    with pytest.raises(ValueError, match=message):
        fdem.run(**kwargs)
    assert scene.iter == 0


def test_engine_finds_each_labelled_engine(scene):
    import fdem
    from fdem import polyhedra
    from yade.wrapper import (FDemMeshContact, FDemMeshStep, InsertionSortCollider, InteractionLoop,
                              Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, NewtonIntegrator)

    scene.engines = _tiny_scene(fdem, contact="energy", potential="body")
    expected = {"collider": InsertionSortCollider, "interactions": InteractionLoop, "mesh_step": FDemMeshStep,
                "mesh_contact": FDemMeshContact, "newton": NewtonIntegrator}
    assert set(expected) | {"contact_law"} == set(fdem.simulation.ENGINE_LABELS)
    for name, cls in expected.items():
        e = fdem.engine(name)
        assert type(e) is cls and e.label == fdem.simulation.ENGINE_LABELS[name]
    assert fdem.engine("mesh_contact").potential == "body"
    scene.engines = polyhedra.engines(verlet_dist=1e-4)  # 'contact_law': the stock polyhedra's law
    assert type(fdem.engine("contact_law")) is Law2_PolyhedraGeom_PolyhedraPhys_Volumetric


def test_engine_raises_for_unknown_or_absent_names(scene):
    import fdem

    scene.engines = _tiny_scene(fdem)  # no contact: no contact engine
    with pytest.raises(ValueError, match="'integrator' is not one of"):
        fdem.engine("integrator")
    with pytest.raises(RuntimeError, match="fdemMeshContact"):
        fdem.engine("mesh_contact")
    with pytest.raises(RuntimeError, match="fdemContactLaw"):
        fdem.engine("contact_law")


def test_measure_times_the_scene(scene):
    import fdem

    scene.engines = _tiny_scene(fdem, contact="energy")
    rec, counts = bench.measure(0.02, 0.005, 2, 3, counters=lambda: scene.iter)
    assert len(rec["wall_s_all"]) == 2 and rec["wall_s"] == min(rec["wall_s_all"])
    assert rec["step_s"] == rec["wall_s"] / rec["steps"]
    before, after, steps = counts
    assert before == 3 and after - before == steps >= rec["probe"]["steps"] + 3 * rec["steps"]
    assert sum(e["share"] for e in rec["engines"]) == pytest.approx(1.0)
    assert {e["name"] for e in rec["engines"]} >= {"collider", "fdemMeshStep", "fdemNewton"}
    counted = {e["name"]: e["count"] for e in rec["engines"]}
    assert counted["fdemMeshStep"] == counted["fdemNewton"] == rec["steps"]  # the timed-on run only


# --- the benchmark scenes -------------------------------------------------------------------------
def test_layouts():
    assert pile.layout(100) == (10, 10) and pile.layout(1000) == (20, 50) and pile.layout(3) == (2, 2)
    assert pile.layout(12, rows=3) == (3, 4)
    with pytest.raises(ValueError, match="blocks = 0"):
        pile.layout(0)
    for n in (1, 7, 1000, 10000):
        nx, ny = grid.fdem_grid(n)
        assert 2 * nx * ny == n + n % 2
    assert grid.fdem_grid(1000) == (25, 20)
    for n in (1000, 10000, 97):
        assert math.prod(grid.sphere_grid(n)) == n
    with pytest.raises(ValueError, match="triangles = 0"):
        grid.fdem_grid(0)


def _touching(s):
    """The pairs of a pile's container parts ('base', 'left_wall', 'right_wall') and blocks ('block<k>',
    piece k of the group 'pile') in contact at the last step, each pair in the order the pile lists them."""
    group = s["pile"]
    parts = [name for name in s.bodies if name != "pile"]
    order = parts + [f"block{k}" for k in range(group.piece_count)]
    pairs = set()
    for i, a in enumerate(parts):
        pairs |= {(a, b) for b in parts[i + 1:] if len(s[a].contact_elements(s[b])[0])}
        pairs |= {(a, f"block{k}") for k in group.element_pieces[s[a].contact_elements(group)[1]]}
    e1, e2 = group.contact_elements(group)
    pairs |= {(f"block{p}", f"block{q}") for p, q in zip(group.element_pieces[e1], group.element_pieces[e2]) if p != q}
    return {tuple(sorted(pair, key=order.index)) for pair in pairs}


def test_pile_starts_touching(scene):
    import fdem

    s = pile.build("energy/paper", blocks=4, rows=2)
    assert s.info["blocks"] == 4 and (s.info["rows"], s.info["columns"]) == (2, 2)
    assert s.info["triangles"] == 4 * 16 + s.info["container_triangles"] and s.dt == scene.dt and not s.capped
    assert s.dt == fdem.stable_dt()
    fdem.run(1)
    # running bond in 2 rows of 2 (the upper row shifted right by 0.37 A): every neighbour in a row,
    # below and at a wall touches from the first step
    assert _touching(s) == {("base", "block0"), ("base", "block1"), ("left_wall", "block0"), ("block0", "block1"),
                        ("block0", "block2"), ("block1", "block2"), ("block1", "block3"), ("block2", "block3"),
                        ("right_wall", "block3")}
    s = pile.build("munjiza", mesh=2.0, penalty=0.5, blocks=4)  # one 'cross' cell per block, half the penalty
    assert s.info["triangles_per_block"] == 4 and s.info["normal_penalty"] == 0.5 * pile.PN
    assert fdem.engine("mesh_contact").law == "munjiza"
    with pytest.raises(ValueError, match="'polyhedra' is not one of"):
        pile.build("polyhedra", blocks=4)
    with pytest.raises(ValueError, match="penalty = 0"):
        pile.build("energy/paper", penalty=0, blocks=4)


def test_grid_and_sphere_scenes(scene):
    import fdem

    s = grid.build(200)
    assert s.info["triangles"] == 200 and s.info["grid"] == [10, 10] and s.dt == fdem.stable_dt()
    grid.stretch(s["grid"], drift=0.5)
    v = s["grid"].velocity()
    assert v[0] == pytest.approx(0.5) and abs(v[1]) < 1e-12  # the stretch is symmetric: only the drift moves it
    info = grid.build_spheres(27)
    assert info["grid"] == [3, 3, 3] and len(scene.bodies) == 27 and fdem.engine("collider").label == "collider"
    info = pile.build_spheres(blocks=6, rows=2)
    assert info["spheres"] == 6 and len(scene.bodies) == 6 + 3  # and the three walls
    grid.build_sphere_plane(9, 1e-4, 1e-6, 0.2)
    assert len(scene.bodies) == 9 and scene.dt == 1e-6 and fdem.engine("collider").verletDist == 1e-4


def test_save_figure_records_labels_and_legends_over_data(tmp_path):
    """figures.json, which tests/test_paper_quick.py checks for every paper figure: an unlabelled
    axis shows as '', a legend over a curve counts its hidden points, one beside the frame none."""
    plt = harness.pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(9, 3))
    x = np.linspace(0, 1, 200)
    for a in ax:
        a.plot(x, 0.5 + 0 * x, label="flat")  # through the middle, where loc='center' puts the legend
    ax[0].set(xlabel="t [s]", ylabel="F [N/m]")
    ax[0].legend(loc="center")
    ax[1].set(xlabel="t [s]")
    twin = ax[1].twinx()
    twin.set_ylabel("depth [m]")
    ax[2].set(xlabel="t [s]", ylabel="F [N/m]")
    harness.legend_outside(ax[2])
    fig.colorbar(ax[0].scatter([0.5], [0.5], c=[1.0]), ax=ax[0])
    harness.save_figure(fig, str(tmp_path), "probe")
    with open(tmp_path / "figures.json") as f:
        axes = json.load(f)["probe"]
    assert len(axes) == 4  # the colorbar is not a plotting axes
    assert axes[0]["legend_covers"] > 100 and axes[2]["legend_covers"] == 0
    assert (axes[1]["xlabel"], axes[1]["ylabel"]) == ("t [s]", "")
    assert (axes[3]["xlabel"], axes[3]["ylabel"]) == ("t [s]", "depth [m]")  # the twin: x label of its sibling
