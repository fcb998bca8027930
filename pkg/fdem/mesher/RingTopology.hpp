// Checks that the rings of a domain (conventions: mesher/CdtTypes.hpp) bound a valid polygon with
// holes, on a constrained triangulation of the rings as given: every ring has finite coordinates,
// at least 3 distinct vertices and no zero-length edge; no two vertices coincide, no vertex lies on
// an edge, no two edges cross; the outer ring encloses every hole and no hole lies inside another
// (by the nesting depths of the faces on either side of every ring edge). A failed check throws
// std::invalid_argument naming the ring, its point or edge index and the coordinates.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "mesher/CdtTypes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace fdem::mesher {

// Ring r from its points; a closing point equal to the first one is dropped.
inline Ring checkedRing(const std::vector<std::array<double, 2>>& points, std::size_t r)
{
	Ring ring;
	ring.reserve(points.size());
	for (std::size_t i = 0; i < points.size(); ++i) {
		const double x = points[i][0], y = points[i][1];
		if (!std::isfinite(x) || !std::isfinite(y))
			throw std::invalid_argument(ringName(r) + ": point " + std::to_string(i) + " has a non-finite coordinate (" + reprDouble(x)
			                            + ", " + reprDouble(y) + ")");
		ring.emplace_back(x, y);
	}
	if (ring.size() >= 2 && ring.front() == ring.back()) ring.pop_back();
	if (ring.size() < 3) throw std::invalid_argument(ringName(r) + ": needs at least 3 distinct points, got " + std::to_string(ring.size()));
	for (std::size_t i = 0; i < ring.size(); ++i)
		if (ring[i] == ring[(i + 1) % ring.size()])
			throw std::invalid_argument(ringName(r) + ": points " + std::to_string(i) + " and " + std::to_string((i + 1) % ring.size())
			                            + " coincide at " + reprPoint(ring[i]) + " (zero-length edge)");
	return ring;
}

// Nesting depth of every face of cdt (into face->info()). Valid once the constraints are simple and
// pairwise disjoint.
inline void computeDepths(Cdt& cdt)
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

// Insert the rings into cdt as constraints; with `check`, also check their topology (see the header).
inline void insertRings(Cdt& cdt, const std::vector<Ring>& rings, bool check)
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
					throw std::invalid_argument("the boundary touches itself: " + ringName(r) + " point " + std::to_string(i) + " "
					                            + reprPoint(rings[r][i]) + " coincides with " + ringName(it->second.first) + " point "
					                            + std::to_string(it->second.second));
			}
			handles[r].push_back(v);
		}
	}
	if (check && cdt.dimension() < 2) throw std::invalid_argument("the outer boundary has zero area (all points are collinear)");
	for (std::size_t r = 0; r < rings.size(); ++r) {
		const auto& h = handles[r];
		for (std::size_t i = 0; i < h.size(); ++i) {
			try {
				cdt.insert_constraint(h[i], h[(i + 1) % h.size()]);
			} catch (const Cdt::Intersection_of_constraints_exception&) {
				throw std::invalid_argument("the boundary intersects itself: " + ringName(r) + " edge " + std::to_string(i) + " "
				                            + reprPoint(rings[r][i]) + " - " + reprPoint(rings[r][(i + 1) % h.size()])
				                            + " crosses another boundary edge");
			}
		}
	}
	if (!check) return;
	// A vertex lying on an edge (or two overlapping collinear edges) splits that edge: it is then no
	// edge of the triangulation.
	for (std::size_t r = 0; r < rings.size(); ++r) {
		const auto& h = handles[r];
		for (std::size_t i = 0; i < h.size(); ++i)
			if (!cdt.is_edge(h[i], h[(i + 1) % h.size()]))
				throw std::invalid_argument("the boundary touches itself: " + ringName(r) + " edge " + std::to_string(i) + " "
				                            + reprPoint(rings[r][i]) + " - " + reprPoint(rings[r][(i + 1) % h.size()])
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
		if (r == 0) throw std::invalid_argument("the outer boundary must enclose every hole, but it lies inside a hole");
		if (lo == 0) throw std::invalid_argument(ringName(r) + " is not inside the outer boundary");
		throw std::invalid_argument(ringName(r) + " lies inside another hole");
	}
}

// Check the topology of the rings on a scratch triangulation.
inline void checkRingTopology(const std::vector<Ring>& rings)
{
	Cdt scratch;
	insertRings(scratch, rings, true);
}

} // namespace fdem::mesher
