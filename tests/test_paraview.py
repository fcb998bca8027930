# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.output.ParaviewWriter: the files read back with VTK's own reader, against the scene."""
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # noqa: E402

from fdem.output import ParaviewWriter  # noqa: E402

E, NU, RHO = 30e9, 0.25, 2700.0


def read(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def points(grid):
    return vtk_to_numpy(grid.GetPoints().GetData())


def cells(grid, width):
    return vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, width)


def array(data, name):
    return vtk_to_numpy(data.GetArray(name))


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
    from yade import O
    for i, p in zip(body.node_ids, mesh.nodes):
        O.bodies[i].state.pos = (p[0] * (1 + e), p[1], 0.0)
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
    assert grid.GetNumberOfCells() == len(body.triangle_ids) + len(other.triangle_ids)
    x, v = points(grid), array(grid.GetPointData(), "velocity")
    u = array(grid.GetPointData(), "displacement")
    # the first body's nodes come first, in its triangles' order: compare through the triangles
    for k, b in enumerate((body, other)):
        rows = slice(0, len(b.triangle_ids)) if k == 0 else slice(len(body.triangle_ids), None)
        pos, vel = b.positions(), b.velocities()
        np.testing.assert_array_equal(x[tri[rows]][..., :2], pos[b.triangles])
        np.testing.assert_array_equal(v[tri[rows]][..., :2], vel[b.triangles])
        np.testing.assert_array_equal(u[tri[rows]][..., :2], pos[b.triangles] - b.reference_nodes[b.triangles])
        assert (x[:, 2] == 0).all() and (v[:, 2] == 0).all()
        np.testing.assert_array_equal(array(grid.GetCellData(), "body")[rows], b.index)
    stress = array(grid.GetCellData(), "stress").reshape(-1, 3, 3)
    s = np.concatenate([body.stresses(), other.stresses()])
    np.testing.assert_array_equal(stress[:, :2, :2], s)
    assert (stress[:, 2, :] == 0).all() and (stress[:, :, 2] == 0).all()
    sxx = s[0, 0, 0]
    # plane strain, lateral strain 0: sigma_xx = (lambda + 2 mu) e to O(e)
    assert sxx == pytest.approx(E * (1 - NU) / ((1 + NU) * (1 - 2 * NU)) * 1e-3, rel=2e-3)
    mises = array(grid.GetCellData(), "von_mises")
    np.testing.assert_allclose(mises, np.sqrt(s[:, 0, 0] ** 2 - s[:, 0, 0] * s[:, 1, 1] + s[:, 1, 1] ** 2
                                              + 3 * s[:, 0, 1] ** 2), rtol=1e-15)
    w = array(grid.GetCellData(), "strain_energy_density")
    from yade import O
    energies = np.array([O.bodies[i].shape.strainEnergy for b in (body, other) for i in b.triangle_ids])
    np.testing.assert_allclose(w * np.concatenate([fdem.mesh.Mesh(b.reference_nodes, b.triangles).areas()
                                                   for b in (body, other)]), energies, rtol=1e-14)
    assert w[: len(body.triangle_ids)].sum() > 0 and (w[len(body.triangle_ids):] == 0).all()


def test_contacts_of_a_pressed_pair(scene, tmp_path):
    mat = fdem.material(young=E, poisson=NU, density=RHO)
    lower = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), mat, fixed=True)
    upper = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.002, 0.0099)), mat)
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 1e-9
    fdem.run(1)
    writer = ParaviewWriter(tmp_path)
    writer.write()
    elements, contacts, cracks = (read(p) for _, _, p in frames(writer.pvd))
    assert cracks.GetNumberOfCells() == 0  # no fracturable body
    real = [I for I in scene.interactions if I.isReal]
    assert contacts.GetNumberOfCells() == len(real) > 0
    ends = points(contacts)[cells(contacts, 2)][..., :2]
    centroid = {i: np.mean([(n.state.pos[0], n.state.pos[1]) for n in scene.bodies[i].shape.nodes], axis=0)
                for i in lower.triangle_ids + upper.triangle_ids}
    fn, fs = array(contacts.GetCellData(), "normal_force"), array(contacts.GetCellData(), "shear_force")
    cp = array(contacts.GetCellData(), "contact_point")
    for k, I in enumerate(real):
        np.testing.assert_allclose(ends[k], [centroid[I.id1], centroid[I.id2]], rtol=1e-15)
        np.testing.assert_array_equal(fn[k], tuple(I.phys.normalForce))
        np.testing.assert_array_equal(fs[k], tuple(I.phys.shearForce))
        np.testing.assert_array_equal(cp[k], tuple(I.geom.contactPoint))
    # the forces on the upper body add up to what the scene says
    on_upper = sum(sign * np.array(I.phys.normalForce)[:2] for I, sign in upper.contacts_with(lower))
    assert on_upper[1] > 0
    assert elements.GetNumberOfCells() == len(lower.triangle_ids) + len(upper.triangle_ids)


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
    assert before.GetNumberOfCells() == 0
    cracks = body.cracks()
    assert len(cracks) > 0 and after.GetNumberOfCells() == len(cracks)
    ends = points(after)[cells(after, 2)][..., :2]
    for c, (a, b) in zip(cracks, ends):
        x = c["nodes"]
        np.testing.assert_array_equal(a, (x[0] + x[3]) / 2)
        np.testing.assert_array_equal(b, (x[1] + x[2]) / 2)
    data = after.GetCellData()
    np.testing.assert_array_equal(array(data, "mode_angle"), [c["mode_angle"] for c in cracks])
    np.testing.assert_array_equal(array(data, "released"), [c["released"] for c in cracks])
    np.testing.assert_array_equal(array(data, "broken_at"), [c["iteration"] for c in cracks])


def test_bad_name(tmp_path):
    with pytest.raises(ValueError, match="name"):
        ParaviewWriter(tmp_path, name="a/b")
