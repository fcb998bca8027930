// Quality constrained Delaunay triangulation of a polygonal domain (rings: mesher/CdtTypes.hpp) by
// CGAL's 2D mesher. triangulate():
//   1. checks the options and the rings' topology (mesher/RingTopology.hpp);
//   2. splits every ring edge into pieces -- equal pieces no longer than boundarySize for a uniform
//      size field, equal increments of int ds / h(x) scaled by boundarySize / size for a graded one
//      (mesher/SizeField.hpp) -- and inserts them as constraints;
//   3. marks the domain as the faces of odd nesting depth (even-odd rule: no hole seeds needed) and
//      refines it with Delaunay_mesher_2 under CGAL's size criteria (shape bound, edge bound size
//      or, graded, h at each triangle's centroid);
//   4. returns the in-domain faces counter-clockwise over compactly numbered vertices.
// Lengths in metres. Bad options or rings throw std::invalid_argument naming the value; broken
// internal invariants throw std::runtime_error. `poll` is called every 4096 refinement steps (the
// caller's chance to abort, e.g. on Ctrl-C).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "mesher/CdtTypes.hpp"
#include "mesher/RingTopology.hpp"
#include "mesher/SizeField.hpp"

#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace fdem::mesher {

struct MeshOptions {
	double       shapeBound   = 0.125; // CGAL's B = sin^2 of the smallest angle; <= 0.125 terminates
	double       boundarySize = 0;     // > 0: split the rings into pieces no longer than this
	std::int64_t maxNodes     = 10000000;
	SizeField    field;                // field.base: CGAL's edge bound outside the boxes
};

struct TriangleMesh {
	std::vector<std::array<double, 2>>       nodes;
	std::vector<std::array<std::int64_t, 3>> triangles; // counter-clockwise
};

// Delaunay_mesh_size_criteria_2 with the edge bound of a SizeField at the centroid of each face (the
// quality is normalised by the local bound, as CGAL's refinement queue expects).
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

// Number of equal pieces, each no longer than h (to round-off), of the edge a-b (h <= 0: one).
inline double pieces(const Point& a, const Point& b, double h)
{
	if (!(h > 0)) return 1;
	const double L = std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
	return std::max(1.0, std::ceil(L / h * (1 - 1e-12))); // an edge of exactly k*h gives k pieces
}

// Split every edge of a ring into pieces(a, b, h) equal pieces.
inline Ring splitRing(const Ring& ring, double h)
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
inline double gradedPieces(const Point& a, const Point& b, const SizeField& field, double ratio, Ring* out = nullptr)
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
	if (n > 1e9) throw std::runtime_error("_fdem_mesher: internal error, graded split of " + reprDouble(n) + " pieces");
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
inline Ring splitRingGraded(const Ring& ring, const SizeField& field, double ratio)
{
	Ring out;
	for (std::size_t i = 0; i < ring.size(); ++i) {
		out.push_back(ring[i]);
		gradedPieces(ring[i], ring[(i + 1) % ring.size()], field, ratio, &out);
	}
	return out;
}

// Refine cdt (domain already marked) with mesher type M, stopping beyond maxNodes vertices.
template <class M, class C> void refine(Cdt& cdt, const C& criteria, std::int64_t maxNodes, double size, const std::function<void()>& poll)
{
	M mesher(cdt, criteria);
	mesher.init(true); // keep our marks: the domain is the odd-depth faces
	for (std::size_t step = 1; mesher.step_by_step_refine_mesh(); ++step) {
		if (step % 4096 != 0) continue;
		if (poll) poll();
		if (static_cast<std::int64_t>(cdt.number_of_vertices()) > maxNodes)
			throw std::invalid_argument("the mesh exceeds max_nodes=" + std::to_string(maxNodes) + " vertices; size " + reprDouble(size)
			                            + " is too small for this domain");
	}
}

inline void checkOptions(const MeshOptions& o)
{
	const double size = o.field.base;
	if (!std::isfinite(size) || !(size > 0)) throw std::invalid_argument("size must be a positive finite length, got " + reprDouble(size));
	if (!std::isfinite(o.shapeBound) || o.shapeBound < 0 || o.shapeBound > 0.125)
		throw std::invalid_argument("shape_bound must lie in [0, 0.125] (0.125: minimum angle ~20.7 deg; larger values may not terminate), got "
		                            + reprDouble(o.shapeBound));
	if (!std::isfinite(o.boundarySize) || o.boundarySize < 0)
		throw std::invalid_argument("boundary_size must be a finite length >= 0 (0: do not split the boundary), got " + reprDouble(o.boundarySize));
	if (o.maxNodes < 3) throw std::invalid_argument("max_nodes must be at least 3, got " + std::to_string(o.maxNodes));
	checkGradation(o.field.gradation);
}

// The rings' vertices and split points must not exceed maxNodes (counted before splitting, so that
// a tiny boundarySize cannot exhaust memory).
inline void checkSplitCount(const std::vector<Ring>& rings, const MeshOptions& o)
{
	const double ratio       = o.boundarySize / o.field.base;
	double       splitPoints = 0;
	for (const auto& ring : rings)
		for (std::size_t i = 0; i < ring.size(); ++i)
			splitPoints += o.field.uniform() ? pieces(ring[i], ring[(i + 1) % ring.size()], o.boundarySize)
			                                 : gradedPieces(ring[i], ring[(i + 1) % ring.size()], o.field, ratio);
	if (splitPoints > static_cast<double>(o.maxNodes))
		throw std::invalid_argument("the split boundary alone has " + reprDouble(splitPoints) + " points, more than max_nodes="
		                            + std::to_string(o.maxNodes) + "; boundary_size " + reprDouble(o.boundarySize) + " is too small");
}

// The in-domain faces of cdt, counter-clockwise, over compactly numbered vertices.
inline TriangleMesh domainMesh(Cdt& cdt)
{
	TriangleMesh out;
	for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
		v->info() = -1;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (!f->is_in_domain()) continue;
		// CGAL stores finite faces counter-clockwise; keep the check, it is cheap.
		if (CGAL::orientation(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()) != CGAL::LEFT_TURN)
			throw std::runtime_error("_fdem_mesher: internal error, a domain face is not counter-clockwise");
		std::array<std::int64_t, 3> t;
		for (int i = 0; i < 3; ++i) {
			const VH v = f->vertex(i);
			if (v->info() < 0) {
				v->info() = static_cast<std::int64_t>(out.nodes.size());
				out.nodes.push_back({ CGAL::to_double(v->point().x()), CGAL::to_double(v->point().y()) });
			}
			t[i] = v->info();
		}
		out.triangles.push_back(t);
	}
	return out;
}

inline TriangleMesh triangulate(const std::vector<Ring>& rings, const MeshOptions& o, const std::function<void()>& poll = {})
{
	checkOptions(o);
	checkSplitCount(rings, o);
	checkRingTopology(rings);

	const double      ratio = o.boundarySize / o.field.base; // boundary piece length / size bound
	std::vector<Ring> split;
	for (const auto& ring : rings)
		split.push_back(o.field.uniform() ? splitRing(ring, o.boundarySize) : splitRingGraded(ring, o.field, ratio));
	Cdt cdt;
	insertRings(cdt, split, false);
	computeDepths(cdt);
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		f->set_in_domain(!cdt.is_infinite(f) && f->info() % 2 == 1);

	if (o.field.uniform())
		refine<CGAL::Delaunay_mesher_2<Cdt, CGAL::Delaunay_mesh_size_criteria_2<Cdt>>>(
		        cdt, CGAL::Delaunay_mesh_size_criteria_2<Cdt>(o.shapeBound, o.field.base), o.maxNodes, o.field.base, poll);
	else
		refine<CGAL::Delaunay_mesher_2<Cdt, GradedCriteria>>(cdt, GradedCriteria(o.shapeBound, &o.field), o.maxNodes, o.field.base, poll);

	// Sanity: refinement keeps the domain, i.e. in-domain faces are exactly the odd-depth ones.
	computeDepths(cdt);
	bool any = false;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (f->is_in_domain() != (f->info() % 2 == 1)) throw std::runtime_error("_fdem_mesher: internal error, domain marks changed in refinement");
		any = any || f->is_in_domain();
	}
	if (!any) throw std::invalid_argument("the domain has no area");
	return domainMesh(cdt);
}

} // namespace fdem::mesher
