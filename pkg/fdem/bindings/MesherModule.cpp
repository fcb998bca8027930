// Python module _fdem_mesher: quality constrained Delaunay triangulation of a 2D polygonal domain
// (an outer boundary with optional holes) by CGAL's 2D mesher, for fdem.mesh.
//
// Pipeline of triangulate():
//   1. read and check the rings (finite coordinates, at least 3 distinct vertices, no zero-length edge);
//   2. validate the topology on a constrained triangulation of the rings as given: no two vertices
//      coincide, no vertex lies on an edge, no two edges cross (CGAL throws), the outer ring encloses
//      every hole and no hole lies inside another (checked by the nesting depth of the faces on either
//      side of every ring edge);
//   3. build the triangulation of the rings with every edge split into equal pieces no longer than
//      boundary_size, mark the domain as the faces of odd nesting depth (the even-odd rule, so no hole
//      seed points are needed), and refine it with Delaunay_mesher_2 under
//      Delaunay_mesh_size_criteria_2(shape_bound, size);
//   4. return the in-domain faces, counter-clockwise, over compactly numbered vertices.
// SPDX-License-Identifier: GPL-2.0-or-later
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using K     = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vbi   = CGAL::Triangulation_vertex_base_with_info_2<std::int64_t, K>; // info: output index
using Vb    = CGAL::Delaunay_mesh_vertex_base_2<K, Vbi>;
using Fb    = CGAL::Triangulation_face_base_with_info_2<int, K, CGAL::Delaunay_mesh_face_base_2<K>>; // info: nesting depth
using Tds   = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt   = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>; // default tag: crossing constraints throw
using Crit  = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;
using Mesher = CGAL::Delaunay_mesher_2<Cdt, Crit>;
using Point = K::Point_2;
using VH    = Cdt::Vertex_handle;
using FH    = Cdt::Face_handle;

using Ring = std::vector<Point>;

// A ring of the domain: index 0 is the outer boundary, index k >= 1 is hole k-1.
std::string ringName(std::size_t r)
{
	return r == 0 ? std::string("outer boundary") : "hole " + std::to_string(r - 1);
}

// Shortest round-trip text of a double, as Python's repr writes it (the GIL is held throughout).
std::string fmt(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

std::string fmt(const Point& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }

// Read one ring from an (K, 2) array; a closing vertex equal to the first one is dropped.
Ring readRing(const py::handle& obj, std::size_t r)
{
	py::array_t<double, py::array::c_style | py::array::forcecast> a;
	try {
		a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
	} catch (const py::error_already_set&) {
		a = {};
	}
	if (!a) throw py::value_error(ringName(r) + ": expected an array of (x, y) points convertible to float64");
	if (a.ndim() != 2 || a.shape(1) != 2) {
		std::ostringstream s;
		s << ringName(r) << ": expected shape (K, 2), got (";
		for (py::ssize_t d = 0; d < a.ndim(); ++d)
			s << (d ? ", " : "") << a.shape(d);
		s << (a.ndim() == 1 ? ",)" : ")");
		throw py::value_error(s.str());
	}
	const auto  n = static_cast<std::size_t>(a.shape(0));
	const auto* d = a.data();
	Ring        ring;
	ring.reserve(n);
	for (std::size_t i = 0; i < n; ++i) {
		const double x = d[2 * i], y = d[2 * i + 1];
		if (!std::isfinite(x) || !std::isfinite(y))
			throw py::value_error(ringName(r) + ": point " + std::to_string(i) + " has a non-finite coordinate (" + fmt(x) + ", " + fmt(y) + ")");
		ring.emplace_back(x, y);
	}
	if (ring.size() >= 2 && ring.front() == ring.back()) ring.pop_back();
	if (ring.size() < 3)
		throw py::value_error(ringName(r) + ": needs at least 3 distinct points, got " + std::to_string(ring.size()));
	for (std::size_t i = 0; i < ring.size(); ++i)
		if (ring[i] == ring[(i + 1) % ring.size()])
			throw py::value_error(ringName(r) + ": points " + std::to_string(i) + " and " + std::to_string((i + 1) % ring.size())
			                      + " coincide at " + fmt(ring[i]) + " (zero-length edge)");
	return ring;
}

// Nesting depth of every face of cdt (stored in face->info()): 0 for the unbounded component,
// +1 for every ring crossed. Valid once the constraints are simple and pairwise disjoint.
void computeDepths(Cdt& cdt)
{
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		f->info() = -1;
	std::vector<FH> current { cdt.infinite_face() }, next;
	cdt.infinite_face()->info() = 0;
	for (int depth = 0; !current.empty(); ++depth) {
		// flood the components of this depth without crossing constraints; faces across one are next.
		while (!current.empty()) {
			FH f = current.back();
			current.pop_back();
			for (int i = 0; i < 3; ++i) {
				FH n = f->neighbor(i);
				if (n->info() != -1) continue;
				if (f->is_constrained(i)) {
					next.push_back(n);
				} else {
					n->info() = depth;
					current.push_back(n);
				}
			}
		}
		for (FH f : next)
			if (f->info() == -1) {
				f->info() = depth + 1;
				current.push_back(f);
			}
		next.clear();
	}
}

// Insert the rings as constraints, checking that they are simple and pairwise disjoint.
// Returns the vertex handles of every ring.
std::vector<std::vector<VH>> insertRings(Cdt& cdt, const std::vector<Ring>& rings, bool check)
{
	std::map<VH, std::pair<std::size_t, std::size_t>> owner; // vertex -> (ring, index) that created it
	std::vector<std::vector<VH>>                       handles(rings.size());
	for (std::size_t r = 0; r < rings.size(); ++r) {
		handles[r].reserve(rings[r].size());
		for (std::size_t i = 0; i < rings[r].size(); ++i) {
			VH v = cdt.insert(rings[r][i]);
			if (check) {
				auto [it, fresh] = owner.emplace(v, std::make_pair(r, i));
				if (!fresh)
					throw py::value_error("the boundary touches itself: " + ringName(r) + " point " + std::to_string(i) + " "
					                      + fmt(rings[r][i]) + " coincides with " + ringName(it->second.first) + " point "
					                      + std::to_string(it->second.second));
			}
			handles[r].push_back(v);
		}
	}
	if (check && cdt.dimension() < 2) throw py::value_error("the outer boundary has zero area (all points are collinear)");
	for (std::size_t r = 0; r < rings.size(); ++r) {
		const auto& h = handles[r];
		for (std::size_t i = 0; i < h.size(); ++i) {
			try {
				cdt.insert_constraint(h[i], h[(i + 1) % h.size()]);
			} catch (const Cdt::Intersection_of_constraints_exception&) {
				throw py::value_error("the boundary intersects itself: " + ringName(r) + " edge " + std::to_string(i) + " "
				                      + fmt(rings[r][i]) + " - " + fmt(rings[r][(i + 1) % h.size()]) + " crosses another boundary edge");
			}
		}
	}
	if (!check) return handles;
	// A vertex lying on an edge (or two overlapping collinear edges) splits that edge: it is then no
	// edge of the triangulation.
	for (std::size_t r = 0; r < rings.size(); ++r) {
		const auto& h = handles[r];
		for (std::size_t i = 0; i < h.size(); ++i)
			if (!cdt.is_edge(h[i], h[(i + 1) % h.size()]))
				throw py::value_error("the boundary touches itself: " + ringName(r) + " edge " + std::to_string(i) + " "
				                      + fmt(rings[r][i]) + " - " + fmt(rings[r][(i + 1) % h.size()])
				                      + " passes through another boundary point or overlaps another edge");
	}
	// Nesting: the outer ring separates depths 0 and 1, every hole depths 1 and 2.
	computeDepths(cdt);
	for (std::size_t r = 0; r < rings.size(); ++r) {
		const auto& h = handles[r];
		FH          f;
		int         i;
		cdt.is_edge(h[0], h[1], f, i);
		const int lo = std::min(f->info(), f->neighbor(i)->info()), hi = std::max(f->info(), f->neighbor(i)->info());
		const int want = r == 0 ? 0 : 1;
		if (lo == want && hi == want + 1) continue;
		if (r == 0) throw py::value_error("the outer boundary must enclose every hole, but it lies inside a hole");
		if (lo == 0) throw py::value_error(ringName(r) + " is not inside the outer boundary");
		throw py::value_error(ringName(r) + " lies inside another hole");
	}
	return handles;
}

// Number of equal pieces, each no longer than h (to round-off), of the edge a-b (h <= 0: one).
double pieces(const Point& a, const Point& b, double h)
{
	if (!(h > 0)) return 1;
	const double L = std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
	return std::max(1.0, std::ceil(L / h * (1 - 1e-12))); // an edge of exactly k*h gives k pieces
}

// Split every edge of a ring into pieces(a, b, h) equal pieces.
Ring splitRing(const Ring& ring, double h)
{
	Ring out;
	for (std::size_t i = 0; i < ring.size(); ++i) {
		const Point& a = ring[i];
		const Point& b = ring[(i + 1) % ring.size()];
		const auto   n = static_cast<std::size_t>(pieces(a, b, h));
		out.push_back(a);
		for (std::size_t k = 1; k < n; ++k) {
			const double t = static_cast<double>(k) / static_cast<double>(n);
			out.emplace_back(a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()));
		}
	}
	return out;
}

py::tuple triangulate(const py::object& outer, const py::object& holes, double size, double shapeBound, double boundarySize, std::int64_t maxNodes)
{
	if (!std::isfinite(size) || !(size > 0)) throw py::value_error("size must be a positive finite length, got " + fmt(size));
	if (!std::isfinite(shapeBound) || shapeBound < 0 || shapeBound > 0.125)
		throw py::value_error("shape_bound must lie in [0, 0.125] (0.125: minimum angle ~20.7 deg; larger values may not terminate), got "
		                      + fmt(shapeBound));
	if (!std::isfinite(boundarySize) || boundarySize < 0)
		throw py::value_error("boundary_size must be a finite length >= 0 (0: do not split the boundary), got " + fmt(boundarySize));
	if (maxNodes < 3) throw py::value_error("max_nodes must be at least 3, got " + std::to_string(maxNodes));

	std::vector<Ring> rings;
	rings.push_back(readRing(outer, 0));
	if (!holes.is_none())
		for (const py::handle& h : holes)
			rings.push_back(readRing(h, rings.size()));

	double splitPoints = 0; // counted before splitting: a tiny boundary_size must not exhaust memory
	for (const auto& ring : rings)
		for (std::size_t i = 0; i < ring.size(); ++i)
			splitPoints += pieces(ring[i], ring[(i + 1) % ring.size()], boundarySize);
	if (splitPoints > static_cast<double>(maxNodes))
		throw py::value_error("the split boundary alone has " + fmt(splitPoints) + " points, more than max_nodes="
		                      + std::to_string(maxNodes) + "; boundary_size " + fmt(boundarySize) + " is too small");

	{
		Cdt check;
		insertRings(check, rings, true);
	}

	std::vector<Ring> meshed;
	for (const auto& ring : rings)
		meshed.push_back(splitRing(ring, boundarySize));
	Cdt cdt;
	insertRings(cdt, meshed, false);
	computeDepths(cdt);
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		f->set_in_domain(!cdt.is_infinite(f) && f->info() % 2 == 1);

	Mesher mesher(cdt, Crit(shapeBound, size));
	mesher.init(true); // keep our marks: the domain is the odd-depth faces
	for (std::size_t step = 1; mesher.step_by_step_refine_mesh(); ++step) {
		if (step % 4096 != 0) continue;
		if (PyErr_CheckSignals() != 0) throw py::error_already_set();
		if (static_cast<std::int64_t>(cdt.number_of_vertices()) > maxNodes)
			throw py::value_error("the mesh exceeds max_nodes=" + std::to_string(maxNodes) + " vertices; size " + fmt(size)
			                      + " is too small for this domain");
	}

	// Sanity: refinement keeps the domain, i.e. in-domain faces are exactly the odd-depth ones.
	computeDepths(cdt);
	std::size_t nFaces = 0;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (f->is_in_domain() != (f->info() % 2 == 1)) throw std::runtime_error("_fdem_mesher: internal error, domain marks changed in refinement");
		if (f->is_in_domain()) ++nFaces;
	}
	if (nFaces == 0) throw py::value_error("the domain has no area");

	for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
		v->info() = -1;
	std::int64_t nNodes = 0;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (!f->is_in_domain()) continue;
		for (int i = 0; i < 3; ++i)
			if (f->vertex(i)->info() < 0) f->vertex(i)->info() = nNodes++;
	}

	py::array_t<double>       nodes({ static_cast<py::ssize_t>(nNodes), py::ssize_t(2) });
	py::array_t<std::int64_t> tris({ static_cast<py::ssize_t>(nFaces), py::ssize_t(3) });
	auto                      X = nodes.mutable_unchecked<2>();
	auto                      T = tris.mutable_unchecked<2>();
	for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
		if (v->info() < 0) continue;
		X(v->info(), 0) = CGAL::to_double(v->point().x());
		X(v->info(), 1) = CGAL::to_double(v->point().y());
	}
	py::ssize_t m = 0;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (!f->is_in_domain()) continue;
		// CGAL stores finite faces counter-clockwise; keep the check, it is cheap.
		if (CGAL::orientation(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()) != CGAL::LEFT_TURN)
			throw std::runtime_error("_fdem_mesher: internal error, a domain face is not counter-clockwise");
		for (int i = 0; i < 3; ++i)
			T(m, i) = f->vertex(i)->info();
		++m;
	}
	return py::make_tuple(nodes, tris);
}

} // namespace

PYBIND11_MODULE(_fdem_mesher, m)
{
	m.doc() = "Quality constrained Delaunay triangulation of 2D polygonal domains (CGAL 2D mesher), for fdem.mesh.";
	m.def("triangulate", &triangulate, py::arg("outer"), py::arg("holes") = py::list(), py::kw_only(), py::arg("size"),
	      py::arg("shape_bound") = 0.125, py::arg("boundary_size") = 0.0, py::arg("max_nodes") = std::int64_t(10000000),
	      R"doc(triangulate(outer, holes=[], *, size, shape_bound=0.125, boundary_size=0.0, max_nodes=10000000)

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
    non-positive/non-finite ``size``.
)doc");
}
