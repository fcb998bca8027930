// Python module _fdem_mesher, for fdem.mesh: converts arrays and Python sequences to and from the
// YADE- and Python-free mesher of pkg/fdem/mesher/ (ConstrainedMesher.hpp: the CGAL driver,
// RingTopology.hpp: the checks of the rings, SizeField.hpp: the size field of graded meshes).
// Their std::invalid_argument reaches Python as ValueError (pybind11's default translation).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "mesher/ConstrainedMesher.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

namespace py = pybind11;
using namespace fdem::mesher;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (K, 2) float64 array from obj; `what` names obj in the error.
DoubleArray pointArray(const py::handle& obj, const std::string& what)
{
	DoubleArray a;
	try {
		a = DoubleArray::ensure(obj);
	} catch (const py::error_already_set&) {
		a = {};
	}
	if (!a) throw py::value_error(what + ": expected an array of (x, y) points convertible to float64");
	if (a.ndim() != 2 || a.shape(1) != 2) {
		std::ostringstream s;
		s << what << ": expected shape (K, 2), got (";
		for (py::ssize_t d = 0; d < a.ndim(); ++d)
			s << (d ? ", " : "") << a.shape(d);
		s << (a.ndim() == 1 ? ",)" : ")");
		throw py::value_error(s.str());
	}
	return a;
}

Ring readRing(const py::handle& obj, std::size_t r)
{
	const DoubleArray                  a = pointArray(obj, ringName(r));
	std::vector<std::array<double, 2>> points;
	for (py::ssize_t i = 0; i < a.shape(0); ++i)
		points.push_back({ a.at(i, 0), a.at(i, 1) });
	return checkedRing(points, r);
}

// size_regions: a sequence of ((xmin, ymin, xmax, ymax), bound).
std::vector<SizeBox> readRegions(const py::object& obj)
{
	std::vector<SizeBox> regions;
	if (obj.is_none()) return regions;
	std::size_t i = 0;
	for (const py::handle& item : obj) {
		std::vector<double> box;
		double              h = 0;
		try {
			auto pair = item.cast<std::pair<py::object, double>>();
			box       = pair.first.cast<std::vector<double>>();
			h         = pair.second;
		} catch (const py::cast_error&) {
			throw py::value_error("size_regions[" + std::to_string(i) + "]: expected ((xmin, ymin, xmax, ymax), size)");
		}
		regions.push_back(checkedSizeBox(box, h, i++));
	}
	return regions;
}

// Ctrl-C during a long refinement: leave with Python's KeyboardInterrupt.
void pollSignals()
{
	if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

py::tuple triangulatePy(const py::object& outer, const py::object& holes, double size, double shapeBound, double boundarySize,
                        std::int64_t maxNodes, const py::object& sizeRegions, double gradation)
{
	MeshOptions o;
	o.shapeBound      = shapeBound;
	o.boundarySize    = boundarySize;
	o.maxNodes        = maxNodes;
	o.field.base      = size;
	o.field.gradation = gradation;
	checkOptions(o); // before reading the regions and rings, as the messages' order always was
	o.field.regions = readRegions(sizeRegions);
	std::vector<Ring> rings { readRing(outer, 0) };
	if (!holes.is_none())
		for (const py::handle& h : holes)
			rings.push_back(readRing(h, rings.size()));

	const TriangleMesh        mesh = triangulate(rings, o, pollSignals);
	py::array_t<double>       nodes({ static_cast<py::ssize_t>(mesh.nodes.size()), py::ssize_t(2) });
	py::array_t<std::int64_t> tris({ static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t(3) });
	auto                      X = nodes.mutable_unchecked<2>();
	auto                      T = tris.mutable_unchecked<2>();
	for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
		for (int k = 0; k < 2; ++k)
			X(i, k) = mesh.nodes[i][k];
	for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
		for (int k = 0; k < 3; ++k)
			T(i, k) = mesh.triangles[i][k];
	return py::make_tuple(nodes, tris);
}

py::array_t<double> localSizePy(const py::object& points, double size, const py::object& sizeRegions, double gradation)
{
	if (!std::isfinite(size) || !(size > 0)) throw std::invalid_argument("size must be a positive finite length, got " + reprDouble(size));
	checkGradation(gradation);
	SizeField field;
	field.base      = size;
	field.gradation = gradation;
	field.regions   = readRegions(sizeRegions);
	const DoubleArray   p = pointArray(points, "points");
	const auto          n = p.shape(0);
	py::array_t<double> h(n);
	for (py::ssize_t i = 0; i < n; ++i)
		h.mutable_at(i) = field.at(p.at(i, 0), p.at(i, 1));
	return h;
}

} // namespace

PYBIND11_MODULE(_fdem_mesher, m)
{
	m.doc() = "Quality constrained Delaunay triangulation of 2D polygonal domains (CGAL 2D mesher), for fdem.mesh.";
	m.def("local_size", &localSizePy, py::arg("points"), py::arg("size"), py::arg("size_regions") = py::list(),
	      py::arg("gradation") = std::numeric_limits<double>::infinity(),
	      R"doc(local_size(points, size, size_regions=[], gradation=inf)

The size field h(x) of a graded mesh at each of the (P, 2) ``points``: ``size`` outside every
closed box of ``size_regions`` (a sequence of ((xmin, ymin, xmax, ymax), bound)), the smallest bound
of the boxes holding x inside them, and at most ``bound_i + gradation * dist(x, box_i)`` for every
box (``inf``: no spreading). The field ``triangulate`` meshes to. Returns a (P,) float64 ndarray;
raises ValueError on a non-positive size or gradation or a malformed box.
)doc");
	m.def("triangulate", &triangulatePy, py::arg("outer"), py::arg("holes") = py::list(), py::kw_only(), py::arg("size"),
	      py::arg("shape_bound") = 0.125, py::arg("boundary_size") = 0.0, py::arg("max_nodes") = std::int64_t(10000000),
	      py::arg("size_regions") = py::list(), py::arg("gradation") = std::numeric_limits<double>::infinity(),
	      R"doc(triangulate(outer, holes=[], *, size, shape_bound=0.125, boundary_size=0.0, max_nodes=10000000, size_regions=[], gradation=inf)

Quality triangulation of the polygon ``outer`` minus the polygons ``holes``.

Parameters
----------
outer : (K, 2) array_like of float
    Outer boundary, either orientation; a closing point equal to the first is ignored.
holes : sequence of (K_i, 2) array_like
    Hole boundaries, each strictly inside ``outer`` and outside the other holes.
size : float
    Upper bound on the length of every edge of the output [m] (CGAL's size bound).
shape_bound : float
    CGAL's shape bound B = sin^2 of the smallest angle allowed; 0.125 gives ~20.7 deg (the largest
    value with guaranteed termination), 0 disables the angle criterion.
boundary_size : float
    If > 0, every boundary edge is first split into equal pieces no longer than this [m].
max_nodes : int
    Refinement stops with ValueError beyond this many vertices.
size_regions : sequence of ((xmin, ymin, xmax, ymax), bound)
    Graded mesh: inside each axis-aligned box the size bound is ``bound`` (the smallest of the boxes
    holding a point), outside all of them ``size``; CGAL tests it at each triangle's centroid. The
    boundary is then split into pieces following ``boundary_size * bound(x) / size``.
gradation : float
    With size_regions: the bound at x is also at most ``bound_i + gradation * dist(x, box_i)`` for
    every box (the small sizes spread with this slope); ``inf`` (default): no spreading, a piecewise
    constant bound.

Returns
-------
nodes : (N, 2) float64 ndarray
    Vertex coordinates, each used by at least one triangle.
triangles : (M, 3) int64 ndarray
    Node indices of the triangles inside the domain, counter-clockwise.

Raises
------
ValueError
    On non-finite coordinates, rings with fewer than 3 distinct points, zero-length edges, rings
    that touch or cross each other or themselves, holes not nested in the outer boundary, or a
    non-positive/non-finite ``size``, or malformed ``size_regions`` (empty or non-finite box,
    non-positive size) or a non-positive ``gradation``.
)doc");
}
