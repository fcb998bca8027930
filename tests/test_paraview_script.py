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
    assert len(grid.cells_dict["triangle"]) == sum(len(b.triangle_ids) for b in bodies)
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
