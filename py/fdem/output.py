# SPDX-License-Identifier: GPL-2.0-or-later
"""ParaView output: a time series of the scene as one PVD collection over VTU files.

Each :meth:`ParaviewWriter.write` adds one time step with two parts: ``<name>_elements_<k>.vtu``
(the triangles: cell data ``body``, ``stress`` (3 x 3 tensor, in-plane block), ``von_mises`` (of
the in-plane stress, sigma_zz = 0), ``strain_energy_density`` [J/m^3]; point data ``velocity`` and
``displacement`` from the reference configuration) and ``<name>_contacts_<k>.vtu`` (one line cell
per contact, from the centroid of the interaction's body-1 triangle to its body-2 triangle's, with
``normal_force`` and ``shear_force`` on the body-2 triangle [N/m] and ``contact_point``) and
``<name>_cracks_<k>.vtu`` (one line cell per broken cohesive joint, from the middle of its node
pair 0-3 to the middle of its pair 1-2, i.e. along the crack, with ``mode_angle`` atan2(D_II, D_I)
at breakage [rad], ``released`` [J/m] and ``broken_at`` (the iteration)). The
``.pvd`` file is rewritten after every step, so a run can be opened while it goes. Use it as the
callback of :func:`fdem.run`: ``fdem.run(steps, every=n, callback=ParaviewWriter("out"))``.
"""
import os
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_LINE, VTK_TRIANGLE, vtkCellArray, vtkUnstructuredGrid
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

from . import _snapshot

__all__ = ["ParaviewWriter"]


class ParaviewWriter:
    """Writes ``directory/<name>.pvd`` and its VTU files; ``bodies`` (a list of
    :class:`fdem.DiscreteBody`, None: every element of the scene) chooses what is written."""

    def __init__(self, directory, name="fdem", bodies=None):
        if not isinstance(name, str) or not name or os.sep in name:
            raise ValueError(f"name must be a non-empty file name without {os.sep!r}, got {name!r}")
        self.directory = os.fspath(directory)
        self.name = name
        self.bodies = bodies
        self.steps = []  # (time, elements file, contacts file, cracks file)
        os.makedirs(self.directory, exist_ok=True)

    @property
    def pvd(self):
        return os.path.join(self.directory, self.name + ".pvd")

    def __call__(self):
        self.write()

    def write(self):
        """Write the scene now as the next time step (at ``O.time``)."""
        snap = _snapshot.take(self.bodies)
        k = len(self.steps)
        files = tuple(f"{self.name}_{part}_{k:06d}.vtu" for part in ("elements", "contacts", "cracks"))
        _write(_elements(snap), os.path.join(self.directory, files[0]))
        _write(_contacts(snap), os.path.join(self.directory, files[1]))
        _write(_cracks(self.bodies), os.path.join(self.directory, files[2]))
        self.steps.append((snap.time, *files))
        self._write_pvd()

    def _write_pvd(self):
        root = ET.Element("VTKFile", type="Collection", version="0.1")
        collection = ET.SubElement(root, "Collection")
        for t, *files in self.steps:
            for part, f in enumerate(files):
                ET.SubElement(collection, "DataSet", timestep=repr(float(t)), part=str(part), file=f)
        tmp = self.pvd + ".tmp"
        ET.ElementTree(root).write(tmp, xml_declaration=True, encoding="utf-8")
        os.replace(tmp, self.pvd)  # a reader never sees a half-written collection


def _grid(points2d, cells, cell_type):
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.column_stack([points2d, np.zeros(len(points2d))]), deep=True))
    grid.SetPoints(pts)
    k = cells.shape[1]
    flat = np.column_stack([np.full(len(cells), k), cells]).astype(np.int64).ravel()
    array = vtkCellArray()
    array.SetCells(len(cells), numpy_to_vtkIdTypeArray(flat, deep=True))
    grid.SetCells(cell_type, array)
    return grid


def _add(data, name, values):
    array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    array.SetName(name)
    data.AddArray(array)


def _vectors(v2):
    return np.column_stack([v2, np.zeros(len(v2))])


def _elements(snap):
    grid = _grid(snap.points, snap.triangles, VTK_TRIANGLE)
    _add(grid.GetPointData(), "velocity", _vectors(snap.velocity))
    _add(grid.GetPointData(), "displacement", _vectors(snap.displacement))
    tensor = np.zeros((len(snap.stress), 3, 3))
    tensor[:, :2, :2] = snap.stress
    cells = grid.GetCellData()
    _add(cells, "body", snap.body)
    _add(cells, "stress", tensor.reshape(-1, 9))
    _add(cells, "von_mises", _snapshot.von_mises(snap.stress))
    _add(cells, "strain_energy_density", snap.strain_energy_density)
    return grid


def _contacts(snap):
    centroids = snap.points[snap.triangles].mean(axis=1)
    ends = centroids[snap.pairs].reshape(-1, 2)
    grid = _grid(ends, np.arange(len(ends)).reshape(-1, 2), VTK_LINE)
    cells = grid.GetCellData()
    _add(cells, "normal_force", _vectors(snap.normal_force))
    _add(cells, "shear_force", _vectors(snap.shear_force))
    _add(cells, "contact_point", _vectors(snap.contact_point))
    return grid


def _cracks(bodies):
    from yade import O
    from yade.wrapper import FDemJoint
    if bodies is None:
        joints = [b.shape for b in O.bodies if isinstance(b.shape, FDemJoint)]
    else:
        joints = [O.bodies[i].shape for body in bodies for i in getattr(body, "joint_ids", [])]
    broken = [j for j in joints if j.broken]
    x = np.array([[(n.state.pos[0], n.state.pos[1]) for n in j.nodes] for j in broken]).reshape(-1, 4, 2)
    ends = np.stack([(x[:, 0] + x[:, 3]) / 2, (x[:, 1] + x[:, 2]) / 2], axis=1).reshape(-1, 2)
    grid = _grid(ends, np.arange(len(ends)).reshape(-1, 2), VTK_LINE)
    cells = grid.GetCellData()
    _add(cells, "mode_angle", np.array([np.arctan2(j.modeII, j.modeI) for j in broken], dtype=float))
    _add(cells, "released", np.array([j.released for j in broken], dtype=float))
    _add(cells, "broken_at", np.array([j.brokenAt for j in broken], dtype=np.int64))
    return grid


def _write(grid, path):
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(path)
    writer.SetInputData(grid)
    writer.SetDataModeToBinary()
    if not writer.Write():
        raise OSError(f"VTK could not write {path}")
