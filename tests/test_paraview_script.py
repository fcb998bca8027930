# SPDX-License-Identifier: GPL-2.0-or-later
"""scripts/paraview/velocity.py (a pvpython script; pvpython is not installed here): it compiles, and
the collection it opens holds what fdem.output.ParaviewWriter writes as the triangles, with the
point array it colours by, at every time step of the run."""
import os
import py_compile
import re
import runpy
import xml.etree.ElementTree as ET

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
import meshio  # noqa: E402

from fdem.output import ParaviewWriter  # noqa: E402

SCRIPT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts", "paraview", "velocity.py")


@pytest.fixture
def script():
    """The script's functions and constants, without running its main (which needs pvpython)."""
    return runpy.run_path(SCRIPT, run_name="velocity_script")


def test_the_script_compiles(tmp_path):
    py_compile.compile(SCRIPT, cfile=str(tmp_path / "velocity.pyc"), doraise=True)


def test_it_opens_the_writers_triangles_with_their_velocities(scene, tmp_path, script):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    bodies = [fdem.add_body(fdem.mesh.rectangle(0.02, 0.01, 0.004), mat, velocity=(0.3, -0.1)),
              fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.0, 0.0099)), mat)]  # in contact
    scene.engines = fdem.engines(contact="energy", gravity=(0, -9.81))
    scene.dt = 1e-7
    writer = ParaviewWriter(tmp_path / "run", name="slide")
    fdem.allow_initial_overlap()  # 0.1 mm into each other on purpose
    fdem.run(30, every=10, callback=writer)

    path = script["element_collection"](writer.pvd)
    assert path == str(tmp_path / "run" / "slide_elements.pvd")
    run = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(writer.pvd).getroot().iter("DataSet")
           if int(d.get("part")) == script["ELEMENTS_PART"]]
    opened = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]
    assert opened == run and len(opened) == 3  # every step, the triangles only
    assert all(re.fullmatch(r"slide_elements_\d{6}\.vtu", f) for _, f in opened)
    grid = meshio.read(os.path.join(os.path.dirname(path), opened[-1][1]))
    assert len(grid.cells_dict["triangle"]) == sum(len(b.triangles) for b in bodies)
    v = grid.point_data[script["VELOCITY"]]
    assert v.shape[1] == 3
    speeds = np.sort(np.linalg.norm(v, axis=1))
    nodes = np.sort(np.concatenate([np.linalg.norm(b.velocities(), axis=1)[b.triangles].ravel() for b in bodies]))
    np.testing.assert_array_equal(np.unique(speeds), np.unique(nodes))  # the magnitude it colours by
    assert speeds.max() > 0.3  # the moving block


def test_a_file_that_is_not_a_collection_is_named(tmp_path, script):
    bad = tmp_path / "x.pvd"
    bad.write_text('<?xml version="1.0"?><VTKFile type="UnstructuredGrid"/>')
    with pytest.raises(ValueError, match="x.pvd is not a PVD collection"):
        script["element_collection"](str(bad))
    empty = tmp_path / "e.pvd"
    empty.write_text('<?xml version="1.0"?><VTKFile type="Collection"><Collection/></VTKFile>')
    with pytest.raises(ValueError, match="e.pvd has no data set of part 0"):
        script["element_collection"](str(empty))


# A stand-in for paraview.simple that holds the script to the documented API of ParaView 5.11's
# proxies: a single-valued property takes one number or string, never a list (the error the script
# met without --time: "This property requires 1 values"), WindowLocation one of 5.11's names.
FAKE_SIMPLE = '''
import json, os, sys
CALLS = []
SINGLE = {"AnimationTime", "Title", "ComponentTitle", "Orientation", "WindowLocation", "ScalarBarLength",
          "InteractionMode"}
LOCATIONS = {"Any Location", "Lower Left Corner", "Lower Right Corner", "Lower Center", "Upper Left Corner",
             "Upper Right Corner", "Upper Center"}

class VectorProperty:  # what a multi-valued property reads as: a sequence, not a list
    def __init__(self, values):
        self._values = list(values)
    def __len__(self):
        return len(self._values)
    def __getitem__(self, i):
        return self._values[i]

class Proxy:
    def __init__(self, name):
        object.__setattr__(self, "_name", name)
    def __setattr__(self, key, value):
        if key in SINGLE and not isinstance(value, (int, float, str)):
            raise ValueError(f"{self._name}.{key}: This property requires 1 values.")
        if key == "WindowLocation" and value not in LOCATIONS:
            raise ValueError(f"{self._name}.WindowLocation = {value!r} is not a ParaView 5.11 location")
        CALLS.append((self._name + "." + key, value))
        object.__setattr__(self, key, value)
    def __getattr__(self, key):
        if key == "TimestepValues":
            return VectorProperty([0.5])
        return lambda *a, **k: CALLS.append((self._name + "." + key + "()", [repr(x) for x in a]))

def PVDReader(FileName):
    CALLS.append(("PVDReader", FileName))
    return Proxy("reader")
def _make(name):
    return lambda *a, **k: Proxy(name)
GetActiveViewOrCreate, Show, GetColorTransferFunction = _make("view"), _make("display"), _make("lut")
GetScalarBar, GetAnimationScene, GetActiveCamera = _make("bar"), _make("scene"), _make("camera")
def ColorBy(display, value):
    CALLS.append(("ColorBy", list(value)))
def SaveScreenshot(path, view, ImageResolution):
    open(path, "w").write("png")
    json.dump(CALLS, open(path + ".calls.json", "w"))
def Interact(view):
    raise AssertionError("--png must not open a window")
'''


def test_main_with_defaults_against_the_paraview_api(tmp_path, script):
    """``pvbatch velocity.py RUN.pvd --png OUT.png`` with no --time: the last step, by
    AnimationScene.GoToLast (no TimestepValues arithmetic), the colour bar titled with its unit."""
    import subprocess
    import sys
    (tmp_path / "paraview").mkdir()
    (tmp_path / "paraview" / "__init__.py").write_text("")
    (tmp_path / "paraview" / "simple.py").write_text(FAKE_SIMPLE)
    pvd = tmp_path / "run.pvd"
    pvd.write_text('<?xml version="1.0"?><VTKFile type="Collection"><Collection>'
                   '<DataSet timestep="0.5" part="0" file="a.vtu"/><DataSet timestep="0.5" part="1" file="b.vtu"/>'
                   '</Collection></VTKFile>')
    png = tmp_path / "out.png"
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    subprocess.run([sys.executable, SCRIPT, str(pvd), "--png", str(png)], check=True, env=env, timeout=60)
    import json
    calls = json.loads((tmp_path / "out.png.calls.json").read_text())
    names = [c[0] for c in calls]
    assert "scene.GoToLast()" in names and "scene.AnimationTime" not in names
    assert ["bar.Title", "speed [m/s]"] in calls and ["bar.WindowLocation", "Upper Right Corner"] in calls
    assert ["ColorBy", ["POINTS", script["VELOCITY"], "Magnitude"]] in calls
    subprocess.run([sys.executable, SCRIPT, str(pvd), "--png", str(png), "--time", "0.5"], check=True, env=env,
                   timeout=60)
    calls = json.loads((tmp_path / "out.png.calls.json").read_text())
    assert ["scene.AnimationTime", 0.5] in calls
