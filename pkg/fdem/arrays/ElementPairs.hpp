// Broad phase between the elements of two meshes held as arrays, or of one mesh with itself: the
// candidate element pairs whose boxes, enlarged by a Verlet margin, overlap. YADE-free.
//
// Sort and sweep on the axis along which B's boxes spread the most (x or y: a tall mesh swept on x
// would test each box against a whole column): B's boxes sorted by their low edge on that axis; for
// each box of A, the boxes of B whose low edge lies in [a.lo - widest B box, a.hi] are tested on
// both axes. The pairs found do not depend on the axis. O(N log N + pairs).
// The list holds for as long as no node of either mesh has moved more than margin/2 since it was
// built (then no pair outside it can have come to touch): VerletPairs keeps the positions of the
// build and says when to rebuild. For the same reason a listed pair whose triangles were more than
// the margin apart at the build cannot touch before the next one: VerletPairs lists the others as
// `near`, and the contact pass walks those alone (the boxes of a mesh's diagonal neighbours touch at
// a corner while their triangles are a whole diagonal apart).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "arrays/MeshPasses.hpp"
#include "kernels/Overlap.hpp"
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace fdem::arrays {

// The box of element k, enlarged by `margin` on every side.
template <class R> Box<R> elementBox(const Vec2s<R>& x, const std::vector<int>& triangles, long k, R margin)
{
	const Tri2<R> t  = cornerValues<R>(x, triangles, k);
	Box<R>        b  = { t[0].cwiseMin(t[1]).cwiseMin(t[2]), t[0].cwiseMax(t[1]).cwiseMax(t[2]) };
	const Vec2<R> dm = Vec2<R>::Constant(margin);
	return { b.lo - dm, b.hi + dm };
}

// Which elements of a mesh take part: null (every one) or one flag per element (0: none of its
// pairs is a candidate, and it costs the broad phase nothing).
inline bool takesPart(const std::vector<int>* inContact, long k) { return !inContact || (*inContact)[k] != 0; }

// Candidate pairs (element of A, element of B), in increasing order of A's element, then B's;
// only elements that take part (inContactA, inContactB: see takesPart).
template <class R>
std::vector<std::pair<int, int>> candidatePairs(
        const Vec2s<R>& xA, const std::vector<int>& trianglesA, const Vec2s<R>& xB, const std::vector<int>& trianglesB, R margin,
        const std::vector<int>* inContactA = nullptr, const std::vector<int>* inContactB = nullptr)
{
	const long       nA = (long)trianglesA.size() / 3, nB = (long)trianglesB.size() / 3;
	std::vector<Box<R>> boxesB(nB);
	std::vector<int>    order;
	order.reserve(nB);
	Box<R> span { Vec2<R>::Constant(std::numeric_limits<R>::infinity()), Vec2<R>::Constant(-std::numeric_limits<R>::infinity()) };
	for (long k = 0; k < nB; ++k) {
		if (!takesPart(inContactB, k)) continue;
		boxesB[k] = elementBox<R>(xB, trianglesB, k, margin);
		order.push_back((int)k);
		span.lo = span.lo.cwiseMin(boxesB[k].lo);
		span.hi = span.hi.cwiseMax(boxesB[k].hi);
	}
	const int axis   = order.empty() || span.hi.x() - span.lo.x() >= span.hi.y() - span.lo.y() ? 0 : 1;
	R         widest = 0;
	for (int k : order)
		widest = std::max(widest, boxesB[k].hi[axis] - boxesB[k].lo[axis]);
	std::sort(order.begin(), order.end(), [&](int i, int j) { return boxesB[i].lo[axis] < boxesB[j].lo[axis] || (boxesB[i].lo[axis] == boxesB[j].lo[axis] && i < j); });
	std::vector<R> low(order.size());
	for (size_t k = 0; k < order.size(); ++k)
		low[k] = boxesB[order[k]].lo[axis];
	std::vector<std::pair<int, int>> pairs;
	std::vector<int>                 hits;
	for (long a = 0; a < nA; ++a) {
		if (!takesPart(inContactA, a)) continue;
		const Box<R> boxA  = elementBox<R>(xA, trianglesA, a, margin);
		auto         first = std::lower_bound(low.begin(), low.end(), boxA.lo[axis] - widest);
		auto         last  = std::upper_bound(first, low.end(), boxA.hi[axis]);
		hits.clear();
		for (auto it = first; it != last; ++it) {
			const int b = order[it - low.begin()];
			if (boxA.overlaps(boxesB[b])) hits.push_back(b);
		}
		std::sort(hits.begin(), hits.end());
		for (int b : hits)
			pairs.emplace_back((int)a, b);
	}
	return pairs;
}

namespace detail {
	template <class R> R pointSegmentSquared(const Vec2<R>& p, const Vec2<R>& a, const Vec2<R>& b)
	{
		const Vec2<R> d = b - a, q = p - a;
		const R       l = d.squaredNorm();
		const R       t = l > 0 ? std::min(R(1), std::max(R(0), q.dot(d) / l)) : R(0);
		return (q - t * d).squaredNorm();
	}
}

// Whether CCW triangles P and Q are farther apart than `gap`: an edge line of one leaves the other
// outside (separatedForOverlap), and no vertex of either lies within gap of an edge of the other
// (two disjoint convex polygons are as far apart as their nearest vertex and edge). Rounding counts
// as near: only a distance above gap (1 + 1e-9) is far.
template <class R> bool fartherThan(const Tri2<R>& P, const Tri2<R>& Q, R gap)
{
	if (!separatedForOverlap<R>(P, Q)) return false;
	const R near2 = gap * gap * R(1 + 2e-9);
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			if (detail::pointSegmentSquared<R>(P[i], Q[j], Q[(j + 1) % 3]) <= near2 || detail::pointSegmentSquared<R>(Q[i], P[j], P[(j + 1) % 3]) <= near2)
				return false;
	return true;
}

// The indices, increasing, of the pairs whose elements of A and B are not farther apart than `gap`
// (fartherThan).
template <class R>
std::vector<int> nearPairs(const std::vector<std::pair<int, int>>& pairs, const Vec2s<R>& xA, const std::vector<int>& trianglesA, const Vec2s<R>& xB, const std::vector<int>& trianglesB, R gap)
{
	std::vector<char> far(pairs.size());
	const long        n = (long)pairs.size();
#pragma omp parallel for schedule(static)
	for (long k = 0; k < n; ++k)
		far[k] = fartherThan<R>(cornerValues<R>(xA, trianglesA, pairs[k].first), cornerValues<R>(xB, trianglesB, pairs[k].second), gap) ? 1 : 0;
	std::vector<int> near;
	for (long k = 0; k < n; ++k)
		if (!far[k]) near.push_back((int)k);
	return near;
}

// Largest squared displacement of any node from where it was.
template <class R> R maxSquaredDisplacement(const Vec2s<R>& x, const Vec2s<R>& was)
{
	const long n = (long)x.size();
	R          m = 0;
#pragma omp parallel for schedule(static) reduction(max : m) // a maximum: the same for any split
	for (long i = 0; i < n; ++i)
		m = std::max(m, (x[i] - was[i]).squaredNorm());
	return m;
}

// The candidate list of two meshes and the node positions it was built at.
template <class R> struct VerletPairs {
	std::vector<std::pair<int, int>> pairs;
	std::vector<int>                 near; // the pairs (indices, increasing) whose triangles were within the margin at the build
	Vec2s<R>                         builtA, builtB;
	R                                margin = 0;
	long                             builds = 0;

	// Rebuild if never built, if the margin or a mesh's size changed, or if a node of either mesh
	// has moved more than margin/2 since the build. Returns whether it rebuilt. inContactA, B: which
	// elements take part (takesPart; a change of them must come with a fresh list).
	bool update(const Vec2s<R>& xA, const std::vector<int>& trianglesA, const Vec2s<R>& xB, const std::vector<int>& trianglesB, R newMargin,
	            const std::vector<int>* inContactA = nullptr, const std::vector<int>* inContactB = nullptr)
	{
		const R limit = margin * margin / 4;
		if (builds > 0 && newMargin == margin && builtA.size() == xA.size() && builtB.size() == xB.size()
		    && maxSquaredDisplacement<R>(xA, builtA) <= limit && maxSquaredDisplacement<R>(xB, builtB) <= limit)
			return false;
		margin = newMargin;
		pairs  = candidatePairs<R>(xA, trianglesA, xB, trianglesB, margin, inContactA, inContactB);
		near   = nearPairs<R>(pairs, xA, trianglesA, xB, trianglesB, margin);
		builtA = xA;
		builtB = xB;
		++builds;
		return true;
	}

	// The list of one mesh with itself: the pairs a < b that allowed(a, b) admits, rebuilt when
	// update() would rebuild it or when the rules of `allowed` changed.
	template <class Allowed> bool updateSelf(const Vec2s<R>& x, const std::vector<int>& triangles, R newMargin, bool rulesChanged, Allowed allowed)
	{
		const R limit = margin * margin / 4;
		if (builds > 0 && !rulesChanged && newMargin == margin && builtA.size() == x.size() && maxSquaredDisplacement<R>(x, builtA) <= limit)
			return false;
		margin = newMargin;
		pairs.clear();
		for (const auto& [a, b] : candidatePairs<R>(x, triangles, x, triangles, margin))
			if (a < b && allowed(a, b)) pairs.emplace_back(a, b);
		near   = nearPairs<R>(pairs, x, triangles, x, triangles, margin);
		builtA = x;
		builtB.clear();
		++builds;
		return true;
	}
};

} // namespace fdem::arrays
