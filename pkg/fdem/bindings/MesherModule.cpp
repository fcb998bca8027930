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
//
// Graded meshes (size_regions non-empty): the size bound becomes a field h(x) -- `size` outside the
// axis-aligned boxes of size_regions, the smallest bound of the boxes holding x inside them, and,
// with a finite gradation g, at most bound_i + g dist(x, box_i) for every box. The boundary edges
// are split so that the pieces follow boundary_size * h(x) / size (equal increments of
// int ds / h), and CGAL's size test is made at each triangle's centroid (GradedCriteria); the
// shape bound then grades the elements across the borders of the boxes.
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

#include <algorithm>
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

constexpr double inf = std::numeric_limits<double>::infinity();

// An axis-aligned box of a graded mesh and its size bound.
struct Region {
	double xmin, ymin, xmax, ymax, h;
};

// The size bound of a graded mesh as a function of position (see the header).
struct SizeField {
	double              base = 0;        // bound outside every box
	std::vector<Region> regions;         // empty: the uniform bound `base`
	double              gradation = inf; // slope of the spread of small bounds; inf: none

	bool uniform() const { return regions.empty(); }

	double at(double x, double y) const
	{
		double inside = inf;
		for (const auto& r : regions)
			if (x >= r.xmin && x <= r.xmax && y >= r.ymin && y <= r.ymax) inside = std::min(inside, r.h);
		double h = inside < inf ? inside : base;
		if (std::isfinite(gradation))
			for (const auto& r : regions) {
				const double dx = std::max({ r.xmin - x, 0.0, x - r.xmax }), dy = std::max({ r.ymin - y, 0.0, y - r.ymax });
				h = std::min(h, r.h + gradation * std::hypot(dx, dy));
			}
		return h;
	}
};

// Delaunay_mesh_size_criteria_2 with the size bound of a SizeField evaluated at the centroid of each
// face (the quality is normalised by the local bound, as CGAL's refinement queue expects).
class GradedCriteria : public CGAL::Delaunay_mesh_size_criteria_2<Cdt> {
	using SizeBase = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;
	const SizeField* field;

public:
	explicit GradedCriteria(double shapeBound = 0.125, const SizeField* f = nullptr)
	        : CGAL::Delaunay_mesh_criteria_2<Cdt>(shapeBound) // the virtual base: set by the most derived class
	        , SizeBase(shapeBound, f ? f->base : 0)
	        , field(f)
	{
	}

	class Is_bad : public SizeBase::Is_bad {
		const SizeField* field;

	public:
		Is_bad(double shapeBound, const SizeField* f, const Geom_traits& traits)
		        : SizeBase::Is_bad(shapeBound, f ? f->base : 0, traits)
		        , field(f)
		{
		}
		using SizeBase::Is_bad::operator(); // the Quality overload

		CGAL::Mesh_2::Face_badness operator()(const FH& fh, Quality& q) const
		{
			const Point& pa = fh->vertex(0)->point();
			const Point& pb = fh->vertex(1)->point();
			const Point& pc = fh->vertex(2)->point();
			double       l[3] = { CGAL::to_double(CGAL::squared_distance(pb, pc)), CGAL::to_double(CGAL::squared_distance(pc, pa)),
                                    CGAL::to_double(CGAL::squared_distance(pa, pb)) };
			std::sort(l, l + 3);
			q.second = 0;
			if (field) {
				const double h = field->at((pa.x() + pb.x() + pc.x()) / 3, (pa.y() + pb.y() + pc.y()) / 3);
				q.second       = l[2] / (h * h);
				if (q.size() > 1) {
					q.first = 1; // (the sine is not computed)
					return CGAL::Mesh_2::IMPERATIVELY_BAD;
				}
			}
			const double area2 = 2 * CGAL::to_double(CGAL::area(pa, pb, pc));
			q.first            = area2 * area2 / (l[2] * l[1]); // squared sine of the smallest angle
			return q.sine() < this->B ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
		}
	};

	Is_bad is_bad_object() const { return Is_bad(this->bound(), field, this->traits); }
};
using GradedMesher = CGAL::Delaunay_mesher_2<Cdt, GradedCriteria>;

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

// Graded splitting of the edge a-b: piece lengths follow ratio * field.at(x). The edge is cut at its
// crossings with the boxes' sides (between them the field without gradation is constant) and, with
// a gradation, each part into 64 sub-intervals; 1/h is taken at the middle of each. The pieces are
// equal increments of int ds / (ratio h): their number is ceil of that integral, so a piece inside
// one box is no longer than ratio * h there. With `out`, appends the interior split points.
double gradedPieces(const Point& a, const Point& b, const SizeField& field, double ratio, Ring* out = nullptr)
{
	if (!(ratio > 0)) return 1;
	const double ax = CGAL::to_double(a.x()), ay = CGAL::to_double(a.y());
	const double dx = CGAL::to_double(b.x()) - ax, dy = CGAL::to_double(b.y()) - ay;
	const double L = std::hypot(dx, dy);
	std::vector<double> cuts { 0.0, 1.0 };
	auto cross = [&](double start, double delta, double value) {
		if (delta == 0) return;
		const double t = (value - start) / delta;
		if (t > 0 && t < 1) cuts.push_back(t);
	};
	for (const auto& r : field.regions) {
		cross(ax, dx, r.xmin);
		cross(ax, dx, r.xmax);
		cross(ay, dy, r.ymin);
		cross(ay, dy, r.ymax);
	}
	std::sort(cuts.begin(), cuts.end());
	cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
	const int sub = std::isfinite(field.gradation) ? 64 : 1;
	// the parts [t0, t1] of the edge with their weight w = 1/(ratio h) per unit length
	std::vector<std::pair<double, double>> parts; // (t1, w); t0 is the previous t1
	double                                 total = 0;
	for (std::size_t c = 0; c + 1 < cuts.size(); ++c)
		for (int k = 0; k < sub; ++k) {
			const double t0 = cuts[c] + (cuts[c + 1] - cuts[c]) * k / sub, t1 = cuts[c] + (cuts[c + 1] - cuts[c]) * (k + 1) / sub;
			const double tm = 0.5 * (t0 + t1);
			const double w  = 1 / (ratio * field.at(ax + tm * dx, ay + tm * dy));
			parts.emplace_back(t1, w);
			total += w * (t1 - t0) * L;
		}
	const double n = std::max(1.0, std::ceil(total * (1 - 1e-12)));
	if (!out || n < 2) return n;
	if (n > 1e9) throw py::value_error("_fdem_mesher: internal error, graded split of " + fmt(n) + " pieces");
	double      t0 = 0, acc = 0; // acc: integral up to t0
	std::size_t j  = 0;
	for (std::int64_t k = 1; k < static_cast<std::int64_t>(n); ++k) {
		const double target = total * static_cast<double>(k) / n;
		for (;;) {
			const double seg = parts[j].second * (parts[j].first - t0) * L;
			if (acc + seg >= target || j + 1 == parts.size()) break;
			acc += seg;
			t0 = parts[j].first;
			++j;
		}
		const double t = std::min(parts[j].first, t0 + (target - acc) / (parts[j].second * L));
		out->emplace_back(ax + t * dx, ay + t * dy);
	}
	return n;
}

// Split every edge of a ring by gradedPieces.
Ring splitRingGraded(const Ring& ring, const SizeField& field, double ratio)
{
	Ring out;
	for (std::size_t i = 0; i < ring.size(); ++i) {
		out.push_back(ring[i]);
		gradedPieces(ring[i], ring[(i + 1) % ring.size()], field, ratio, &out);
	}
	return out;
}

// size_regions: a sequence of ((xmin, ymin, xmax, ymax), bound).
std::vector<Region> readRegions(const py::object& obj)
{
	std::vector<Region> regions;
	if (obj.is_none()) return regions;
	std::size_t i = 0;
	for (const py::handle& item : obj) {
		const std::string name = "size_regions[" + std::to_string(i++) + "]";
		std::vector<double> box;
		double              h = 0;
		try {
			auto pair = item.cast<std::pair<py::object, double>>();
			box       = pair.first.cast<std::vector<double>>();
			h         = pair.second;
		} catch (const py::cast_error&) {
			throw py::value_error(name + ": expected ((xmin, ymin, xmax, ymax), size)");
		}
		if (box.size() != 4) throw py::value_error(name + ": the box must be (xmin, ymin, xmax, ymax), got " + std::to_string(box.size()) + " numbers");
		for (double v : box)
			if (!std::isfinite(v)) throw py::value_error(name + ": the box has a non-finite coordinate " + fmt(v));
		if (!(box[0] < box[2]) || !(box[1] < box[3]))
			throw py::value_error(name + ": the box needs xmin < xmax and ymin < ymax, got (" + fmt(box[0]) + ", " + fmt(box[1]) + ", "
			                      + fmt(box[2]) + ", " + fmt(box[3]) + ")");
		if (!std::isfinite(h) || !(h > 0)) throw py::value_error(name + ": the size must be a positive finite length, got " + fmt(h));
		regions.push_back({ box[0], box[1], box[2], box[3], h });
	}
	return regions;
}

// Refine cdt (domain already marked) with mesher type M; max_nodes guard.
template <class M, class C> void refine(Cdt& cdt, const C& criteria, std::int64_t maxNodes, double size)
{
	M mesher(cdt, criteria);
	mesher.init(true); // keep our marks: the domain is the odd-depth faces
	for (std::size_t step = 1; mesher.step_by_step_refine_mesh(); ++step) {
		if (step % 4096 != 0) continue;
		if (PyErr_CheckSignals() != 0) throw py::error_already_set();
		if (static_cast<std::int64_t>(cdt.number_of_vertices()) > maxNodes)
			throw py::value_error("the mesh exceeds max_nodes=" + std::to_string(maxNodes) + " vertices; size " + fmt(size)
			                      + " is too small for this domain");
	}
}

py::tuple triangulate(const py::object& outer, const py::object& holes, double size, double shapeBound, double boundarySize, std::int64_t maxNodes,
                      const py::object& sizeRegions, double gradation)
{
	if (!std::isfinite(size) || !(size > 0)) throw py::value_error("size must be a positive finite length, got " + fmt(size));
	if (!std::isfinite(shapeBound) || shapeBound < 0 || shapeBound > 0.125)
		throw py::value_error("shape_bound must lie in [0, 0.125] (0.125: minimum angle ~20.7 deg; larger values may not terminate), got "
		                      + fmt(shapeBound));
	if (!std::isfinite(boundarySize) || boundarySize < 0)
		throw py::value_error("boundary_size must be a finite length >= 0 (0: do not split the boundary), got " + fmt(boundarySize));
	if (maxNodes < 3) throw py::value_error("max_nodes must be at least 3, got " + std::to_string(maxNodes));
	if (std::isnan(gradation) || !(gradation > 0))
		throw py::value_error("gradation must be a positive length ratio (inf: none), got " + fmt(gradation));
	SizeField field;
	field.base      = size;
	field.regions   = readRegions(sizeRegions);
	field.gradation = gradation;
	const double ratio = boundarySize / size; // boundary piece length / size bound

	std::vector<Ring> rings;
	rings.push_back(readRing(outer, 0));
	if (!holes.is_none())
		for (const py::handle& h : holes)
			rings.push_back(readRing(h, rings.size()));

	double splitPoints = 0; // counted before splitting: a tiny boundary_size must not exhaust memory
	for (const auto& ring : rings)
		for (std::size_t i = 0; i < ring.size(); ++i)
			splitPoints += field.uniform() ? pieces(ring[i], ring[(i + 1) % ring.size()], boundarySize)
			                               : gradedPieces(ring[i], ring[(i + 1) % ring.size()], field, ratio);
	if (splitPoints > static_cast<double>(maxNodes))
		throw py::value_error("the split boundary alone has " + fmt(splitPoints) + " points, more than max_nodes="
		                      + std::to_string(maxNodes) + "; boundary_size " + fmt(boundarySize) + " is too small");

	{
		Cdt check;
		insertRings(check, rings, true);
	}

	std::vector<Ring> meshed;
	for (const auto& ring : rings)
		meshed.push_back(field.uniform() ? splitRing(ring, boundarySize) : splitRingGraded(ring, field, ratio));
	Cdt cdt;
	insertRings(cdt, meshed, false);
	computeDepths(cdt);
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		f->set_in_domain(!cdt.is_infinite(f) && f->info() % 2 == 1);

	if (field.uniform()) refine<Mesher>(cdt, Crit(shapeBound, size), maxNodes, size);
	else
		refine<GradedMesher>(cdt, GradedCriteria(shapeBound, &field), maxNodes, size);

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
	      py::arg("size_regions") = py::list(), py::arg("gradation") = inf,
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
