// Convex polygons with edge tags, clipped by half-planes, and their exact area and first moment:
// the building block of the depth potential (kernels/DepthField.hpp, kernels/DepthContact.hpp).
//
// Conventions:
//   A half-plane is {x : c + w.x >= 0} (w need not be unit). Vertices are counter-clockwise; edge
//   i runs from v[i] to v[(i+1) % n] and carries tag[i]. Clipping keeps the tags of the surviving
//   parts of the edges and tags the new edge on the clip line `cutTag`.
//   Area S = 1/2 sum v_i x v_{i+1}, first moment M = integral of x dA = 1/6 sum (v_i + v_{i+1})
//   (v_i x v_{i+1}); both are evaluated about v[0] and shifted, so that they keep their relative
//   accuracy when the polygon is small and far from the origin. Then the integral of an affine
//   function alpha + beta.x over the polygon is alpha S + beta.M, exactly.
//   A vertex is inside when c + w.x >= 0 exactly (no band): the same line used with (-c, -w)
//   on the complementary side then splits a polygon into two parts whose areas add up to the
//   whole to rounding.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <array>
#include <cstdint>

namespace fdem {

template <class R> struct HalfPlane {
	R       c = 0;
	Vec2<R> w = Vec2<R>::Zero();
	R       operator()(const Vec2<R>& x) const { return c + w.dot(x); }
	HalfPlane complement() const { return { -c, Vec2<R>(-w) }; }
};

// Capacity: a convex polygon gains at most one vertex per clip; 9 (an overlap of two triangles
// has at most 6, Overlap.hpp reserves 9) plus up to 2 x 8 clips by the depth pieces of two triangles.
template <class R, int Cap = 28> struct TaggedPolygon {
	static constexpr int         capacity = Cap;
	std::array<Vec2<R>, Cap>     v;
	std::array<std::int16_t, Cap> tag {};
	int                          n = 0;
};

// Sutherland-Hodgman clip of a convex polygon by one half-plane.
template <class R, int Cap> TaggedPolygon<R, Cap> clipByHalfPlane(const TaggedPolygon<R, Cap>& in, const HalfPlane<R>& h, std::int16_t cutTag)
{
	TaggedPolygon<R, Cap> out;
	if (in.n == 0) return out;
	std::array<R, Cap> s;
	bool               allIn = true, allOut = true;
	for (int i = 0; i < in.n; ++i) {
		s[i] = h(in.v[i]);
		allIn &= s[i] >= 0;
		allOut &= !(s[i] > 0);
	}
	if (allIn) return in;
	if (allOut) return out;
	for (int i = 0; i < in.n && out.n + 2 <= Cap; ++i) {
		const int  q   = (i + 1) % in.n;
		const bool inP = s[i] >= 0, inQ = s[q] >= 0;
		auto       crossing = [&]() {
			R f = s[i] / (s[i] - s[q]);
			f   = f < 0 ? R(0) : (f > 1 ? R(1) : f);
			return Vec2<R>(in.v[i] + f * (in.v[q] - in.v[i]));
		};
		if (inP) {
			out.v[out.n]   = in.v[i];
			out.tag[out.n] = in.tag[i];
			++out.n;
			if (!inQ) {
				out.v[out.n]   = crossing();
				out.tag[out.n] = cutTag;
				++out.n;
			}
		} else if (inQ) {
			out.v[out.n]   = crossing();
			out.tag[out.n] = in.tag[i];
			++out.n;
		}
	}
	return out;
}

// Area S and first moment M (about the coordinate origin) of a polygon.
template <class R> struct AreaMoment {
	R       S = 0;
	Vec2<R> M = Vec2<R>::Zero();
};

template <class R, int Cap> AreaMoment<R> areaMoment(const TaggedPolygon<R, Cap>& p)
{
	AreaMoment<R> am;
	if (p.n < 3) return am;
	const FanSums<R> f = fanSums<R>(p.v, p.n);
	am.S               = f.twoS / 2;
	am.M               = am.S * p.v[0] + f.m / 6;
	return am;
}

} // namespace fdem
