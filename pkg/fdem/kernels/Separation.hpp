// Do two triangles overlap with positive area? Separating-axis test on the six edge normals: the
// cheap narrow-phase check for contact laws that need no overlap polygon (Munjiza's).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <algorithm>

namespace fdem {

// True when the interiors of the CCW triangles A and B intersect (touching boundaries do not count).
// For convex shapes the edge normals are the only candidate separating axes.
template <class R> bool trianglesOverlap(const Tri2<R>& A, const Tri2<R>& B)
{
	auto separatedByAnEdgeOf = [](const Tri2<R>& P, const Tri2<R>& Q) {
		for (int i = 0; i < 3; ++i) { // the interior of CCW P lies left of each edge: cross(e, x - a) > 0
			const Vec2<R> a = P[i], e = P[(i + 1) % 3] - a;
			R             leftmost = cross2<R>(e, Q[0] - a);
			for (int k = 1; k < 3; ++k)
				leftmost = std::max(leftmost, cross2<R>(e, Q[k] - a));
			if (leftmost <= 0) return true; // all of Q on or right of this edge's line
		}
		return false;
	};
	return !separatedByAnEdgeOf(A, B) && !separatedByAnEdgeOf(B, A);
}

} // namespace fdem
