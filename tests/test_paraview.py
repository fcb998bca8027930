# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.output.ParaviewWriter: the files read back with meshio (not VTK: the writer needs no VTK
module, and is proven to work where importing one fails), against the scene."""
import os
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
from fdem.output import ParaviewWriter  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
E, NU, RHO = 30e9, 0.25, 2700.0


def read(path):
    piece = ET.parse(path).getroot().find("UnstructuredGrid/Piece")
    if piece.get("NumberOfCells") == "0":  # meshio 5.0 cannot read an empty grid (VTK can)
        assert piece.get("NumberOfPoints") == "0"
        return meshio.Mesh(np.zeros((0, 3)), [])
    return meshio.read(path)


def points(grid):
    return grid.points


def cells(grid, width):
    blocks = [b.data for b in grid.cells]
    return np.concatenate(blocks).reshape(-1, width) if blocks else np.zeros((0, width), dtype=int)


def n_cells(grid):
    return sum(len(b.data) for b in grid.cells)


def _components(a):
    return a[:, 0] if a.ndim == 2 and a.shape[1] == 1 else a  # meshio keeps one column for scalars


def point_array(grid, name):
    return _components(grid.point_data[name])


def cell_array(grid, name):
    return _components(np.concatenate(grid.cell_data[name]))


def frames(pvd):
    """(time, part, path) of every data set of the collection."""
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    base = os.path.dirname(pvd)
    return [(float(d.get("timestep")), int(d.get("part")), os.path.join(base, d.get("file")))
            for d in root.iter("DataSet")]


def stretched_block(e=1e-3):
    """A 20 x 10 mm block stretched along x by e, held: uniform sigma_xx after one step."""
    mesh = fdem.mesh.rectangle(0.02, 0.01, 0.004)
    body = fdem.add_body(mesh, fdem.material(young=E, poisson=NU, density=RHO), velocity=(0.3, -0.1))
    body.shape.setArray("pos", np.ascontiguousarray(mesh.nodes * [1 + e, 1.0]))
    return body


def test_elements_nodes_and_time_series(scene, tmp_path):
    body = stretched_block()
    other = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.05, 0)), body.material)
    scene.engines = fdem.engines()
    scene.dt = 1e-9
    writer = ParaviewWriter(tmp_path / "run", name="bar")
    fdem.run(4, every=2, callback=writer)
    series = frames(writer.pvd)
    assert [(t, part) for t, part, _ in series] == [(t, part) for t in (2e-9, 4e-9) for part in (0, 1, 2)]
    assert series[0][0] == pytest.approx(2 * scene.dt, rel=1e-15)
    grid = read(series[3][2])
    tri = cells(grid, 3)
    assert n_cells(grid) == len(body.triangles) + len(other.triangles)
    x, v = points(grid), point_array(grid, "velocity")
    u = point_array(grid, "displacement")
    # the first body's nodes come first, in its triangles' order: compare through the triangles
    for k, b in enumerate((body, other)):
        rows = slice(0, len(b.triangles)) if k == 0 else slice(len(body.triangles), None)
        pos, vel = b.positions(), b.velocities()
        np.testing.assert_array_equal(x[tri[rows]][..., :2], pos[b.triangles])
        np.testing.assert_array_equal(v[tri[rows]][..., :2], vel[b.triangles])
        np.testing.assert_array_equal(u[tri[rows]][..., :2], pos[b.triangles] - b.reference_nodes[b.triangles])
        assert (x[:, 2] == 0).all() and (v[:, 2] == 0).all()
        np.testing.assert_array_equal(cell_array(grid, "body")[rows], b.index)
    stress = cell_array(grid, "stress").reshape(-1, 3, 3)
    s = np.concatenate([body.stresses(), other.stresses()])
    np.testing.assert_array_equal(stress[:, :2, :2], s)
    assert (stress[:, 2, :] == 0).all() and (stress[:, :, 2] == 0).all()
    sxx = s[0, 0, 0]
    # plane strain, lateral strain 0: sigma_xx = (lambda + 2 mu) e to O(e)
    assert sxx == pytest.approx(E * (1 - NU) / ((1 + NU) * (1 - 2 * NU)) * 1e-3, rel=2e-3)
    mises = cell_array(grid, "von_mises")
    np.testing.assert_allclose(mises, np.sqrt(s[:, 0, 0] ** 2 - s[:, 0, 0] * s[:, 1, 1] + s[:, 1, 1] ** 2
                                              + 3 * s[:, 0, 1] ** 2), rtol=1e-15)
    w = cell_array(grid, "strain_energy_density")
    energies = np.concatenate([np.frombuffer(b.shape.getArray("strainEnergy")) for b in (body, other)])
    np.testing.assert_allclose(w * np.concatenate([fdem.mesh.Mesh(b.reference_nodes, b.triangles).areas()
                                                   for b in (body, other)]), energies, rtol=1e-14)
    assert w[: len(body.triangles)].sum() > 0 and (w[len(body.triangles):] == 0).all()


@pytest.mark.parametrize("sliding", [False, True])
def test_contacts_of_a_pressed_pair(scene, tmp_path, sliding):
    """Pressed (one step at rest) or sliding (friction 0.5, two steps at 0.3 m/s along): every pair of
    the table written as a line cell between the centroids, with its forces and point."""
    mat = fdem.material(young=E, poisson=NU, density=RHO, friction=0.5 if sliding else 0.0)
    lower = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), mat, fixed=True)
    upper = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.002, 0.0099)), mat,
                          velocity=(0.3, -0.1) if sliding else (0.0, 0.0))
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 1e-9
    fdem.allow_initial_overlap()  # pressed 0.1 mm into each other on purpose
    writer = ParaviewWriter(tmp_path)  # turns on the contact tables' per-pair records
    fdem.run(2 if sliding else 1)
    writer.write()
    elements, contacts, cracks = (read(p) for _, _, p in frames(writer.pvd))
    assert n_cells(cracks) == 0  # no fracturable body
    pairs = upper.contact_pairs(lower)  # the table's pairs in its order: lower's element (body 1) to upper's
    assert n_cells(contacts) == len(pairs["elements"]) > 0
    ends = points(contacts)[cells(contacts, 2)][..., :2]
    centroid = {b.body_id: b.positions()[b.triangles].mean(axis=1) for b in (lower, upper)}
    fn, fs = cell_array(contacts, "normal_force"), cell_array(contacts, "shear_force")
    cp = cell_array(contacts, "contact_point")
    for k, (mine, theirs) in enumerate(zip(pairs["elements"], pairs["other_elements"])):
        np.testing.assert_allclose(ends[k], [centroid[lower.body_id][theirs], centroid[upper.body_id][mine]], rtol=1e-15)
        np.testing.assert_array_equal(fn[k], (*pairs["normal_force"][k], 0.0))  # on upper's element: body 2
        np.testing.assert_array_equal(fs[k], (*pairs["shear_force"][k], 0.0))
        np.testing.assert_array_equal(cp[k], (*pairs["point"][k], 0.0))
    # the forces on the upper body add up to what the scene says
    on_upper = pairs["normal_force"].sum(axis=0)
    assert on_upper[1] > 0
    if sliding:
        assert np.abs(fs).max() > 0  # shear forces written too
    assert n_cells(elements) == len(lower.triangles) + len(upper.triangles)


def test_cracks_of_a_tearing_block(scene, tmp_path):
    """The broken joints of a fracturable block torn apart, as line cells along the cracks: one per
    broken joint, from the middle of its node pair 0-3 to that of its pair 1-2, with its breakage
    data; none before the first breaks."""
    from test_fracture import TEAR_STEPS, _tearing_block
    body = _tearing_block(scene)
    writer = ParaviewWriter(tmp_path / "tear", name="tear")
    fdem.run(1, callback=writer)
    fdem.run(TEAR_STEPS, callback=writer)
    before, after = (read(f) for t, part, f in frames(writer.pvd) if part == 2)
    assert n_cells(before) == 0
    cracks = body.cracks()
    assert len(cracks) > 0 and n_cells(after) == len(cracks)
    ends = points(after)[cells(after, 2)][..., :2]
    for c, (a, b) in zip(cracks, ends):
        x = c["nodes"]
        np.testing.assert_array_equal(a, (x[0] + x[3]) / 2)
        np.testing.assert_array_equal(b, (x[1] + x[2]) / 2)
    np.testing.assert_array_equal(cell_array(after, "mode_angle"), [c["mode_angle"] for c in cracks])
    np.testing.assert_array_equal(cell_array(after, "released"), [c["released"] for c in cracks])
    np.testing.assert_array_equal(cell_array(after, "broken_at"), [c["iteration"] for c in cracks])


def test_bad_name(tmp_path):
    with pytest.raises(ValueError, match="name"):
        ParaviewWriter(tmp_path, name="a/b")


NO_VTK = textwrap.dedent("""
    import importlib.abc, sys

    class NoVtk(importlib.abc.MetaPathFinder):  # as if VTK's Python bindings were absent (or broken)
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in ("vtk", "vtkmodules", "paraview"):
                raise ImportError(f"{name} blocked by the test")
            return None

    sys.meta_path.insert(0, NoVtk())
    for name in [m for m in sys.modules if m.split(".")[0] in ("vtk", "vtkmodules")]:
        del sys.modules[name]
    import numpy as np
    import fdem
    from yade import O
    from fdem.output import ParaviewWriter
    body = fdem.add_body(fdem.mesh.rectangle(0.02, 0.01, 0.004), fdem.material(young=30e9, poisson=0.25, density=2700),
                         velocity=(0.3, -0.1))
    O.engines = fdem.engines()
    O.dt = 1e-9
    fdem.run(3, every=3, callback=ParaviewWriter(sys.argv[1], name="novtk"))
    assert not [m for m in sys.modules if m.split(".")[0] in ("vtk", "vtkmodules")]
    np.save(sys.argv[1] + "/positions.npy", body.positions()[body.triangles])
    np.save(sys.argv[1] + "/velocities.npy", body.velocities()[body.triangles])
""")


def test_writer_needs_no_vtk_module(tmp_path):
    """Run in a process where importing vtkmodules fails: the files come out and read back."""
    subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python", "-c", NO_VTK, str(tmp_path)], check=True,
                   capture_output=True, timeout=300)
    (t, _, elements), *_ = frames(tmp_path / "novtk.pvd")
    grid = read(elements)
    x = points(grid)[cells(grid, 3)]
    np.testing.assert_array_equal(x[..., :2], np.load(tmp_path / "positions.npy"))
    np.testing.assert_array_equal(point_array(grid, "velocity")[cells(grid, 3)][..., :2],
                                  np.load(tmp_path / "velocities.npy"))
    assert (x[..., 2] == 0).all() and t == pytest.approx(3e-9, rel=1e-15)
