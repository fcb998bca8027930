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
``.pvd`` file is rewritten after every step, so a run can be opened while it goes. The contacts
come from the per-pair records of the last step, which the writer turns on
(:func:`fdem.record_pairs`: a few per cent of the contact pass; a frame written before any step
with them has no contacts). Use it as the
callback of :func:`fdem.run`: ``fdem.run(steps, every=n, callback=ParaviewWriter("out"))``.
"""
import base64
import os
import xml.etree.ElementTree as ET

import numpy as np

from . import _snapshot

__all__ = ["ParaviewWriter"]

VTK_LINE, VTK_TRIANGLE = 3, 5  # VTK's cell type numbers
_VTK_TYPES = {"f8": "Float64", "i8": "Int64", "u1": "UInt8"}


class ParaviewWriter:
    """Writes ``directory/<name>.pvd`` and its VTU files; ``bodies`` (a list of
    :class:`fdem.arrays.ArrayBody`, None: every element of the scene) chooses what is written."""

    def __init__(self, directory, name="fdem", bodies=None):
        if not isinstance(name, str) or not name or os.sep in name:
            raise ValueError(f"name must be a non-empty file name without {os.sep!r}, got {name!r}")
        self.directory = os.fspath(directory)
        self.name = name
        self.bodies = bodies
        self.steps = []  # (time, elements file, contacts file, cracks file)
        os.makedirs(self.directory, exist_ok=True)
        if _snapshot.array_bodies(bodies):
            from .simulation import record_pairs
            record_pairs(True)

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


class _Grid:
    """An unstructured grid of one cell type, as the VTU file holds it: points (N x 2, z = 0), cells
    (M x nodes per cell) and named point and cell arrays (N or M rows)."""

    def __init__(self, points2d, cells, cell_type):
        self.points = np.column_stack([points2d, np.zeros(len(points2d))]).astype(np.float64)
        self.cells = np.asarray(cells, dtype=np.int64)  # M x nodes per cell
        self.cell_type = cell_type
        self.point_data, self.cell_data = {}, {}


def _vectors(v2):
    return np.column_stack([v2, np.zeros(len(v2))])


def _elements(snap):
    grid = _Grid(snap.points, snap.triangles, VTK_TRIANGLE)
    grid.point_data.update(velocity=_vectors(snap.velocity), displacement=_vectors(snap.displacement))
    tensor = np.zeros((len(snap.stress), 3, 3))
    tensor[:, :2, :2] = snap.stress
    grid.cell_data.update(body=snap.body, stress=tensor.reshape(-1, 9), von_mises=_snapshot.von_mises(snap.stress),
                          strain_energy_density=snap.strain_energy_density)
    return grid


def _contacts(snap):
    centroids = snap.points[snap.triangles].mean(axis=1)
    ends = centroids[snap.pairs].reshape(-1, 2)
    grid = _Grid(ends, np.arange(len(ends)).reshape(-1, 2), VTK_LINE)
    grid.cell_data.update(normal_force=_vectors(snap.normal_force), shear_force=_vectors(snap.shear_force),
                          contact_point=_vectors(snap.contact_point))
    return grid


def _cracks(bodies):
    records = [c for b in _snapshot.array_bodies(bodies) for c in b.cracks()]
    x = np.array([c["nodes"] for c in records]).reshape(-1, 4, 2)
    ends = np.stack([(x[:, 0] + x[:, 3]) / 2, (x[:, 1] + x[:, 2]) / 2], axis=1).reshape(-1, 2)
    grid = _Grid(ends, np.arange(len(ends)).reshape(-1, 2), VTK_LINE)
    grid.cell_data.update(mode_angle=np.array([c["mode_angle"] for c in records], dtype=float),
                          released=np.array([c["released"] for c in records], dtype=float),
                          broken_at=np.array([c["iteration"] for c in records], dtype=np.int64))
    return grid


def _data_array(parent, name, values):
    """A binary DataArray of ``values`` (rows x components): base64 of a UInt64 byte count and the
    little-endian data; floats as Float64, integers as Int64, bytes as UInt8."""
    values = np.ascontiguousarray(values)
    dtype = np.dtype("u1") if values.dtype == np.uint8 else np.dtype("<f8" if values.dtype.kind == "f" else "<i8")
    raw = values.astype(dtype).tobytes()
    array = ET.SubElement(parent, "DataArray", type=_VTK_TYPES[dtype.str.lstrip("<|")], Name=name,
                          NumberOfComponents=str(values.shape[1] if values.ndim > 1 else 1), format="binary")
    array.text = base64.b64encode(len(raw).to_bytes(8, "little") + raw).decode("ascii")


def _write(grid, path):
    """``grid`` as a VTK XML unstructured grid (.vtu), written in plain Python: no VTK module is
    needed (ParaView's own vtkmodules, where installed, crash inside YADE's process)."""
    root = ET.Element("VTKFile", type="UnstructuredGrid", version="1.0", byte_order="LittleEndian",
                      header_type="UInt64")
    piece = ET.SubElement(ET.SubElement(root, "UnstructuredGrid"), "Piece", NumberOfPoints=str(len(grid.points)),
                          NumberOfCells=str(len(grid.cells)))
    _data_array(ET.SubElement(piece, "Points"), "Points", grid.points)
    cells = ET.SubElement(piece, "Cells")
    width = grid.cells.shape[1]
    _data_array(cells, "connectivity", grid.cells.ravel())
    _data_array(cells, "offsets", np.arange(1, len(grid.cells) + 1, dtype=np.int64) * width)
    _data_array(cells, "types", np.full(len(grid.cells), grid.cell_type, dtype=np.uint8))
    for tag, data in (("PointData", grid.point_data), ("CellData", grid.cell_data)):
        section = ET.SubElement(piece, tag)
        for name, values in data.items():
            _data_array(section, name, values)
    tmp = path + ".tmp"
    ET.ElementTree(root).write(tmp, xml_declaration=True, encoding="utf-8")
    os.replace(tmp, path)
