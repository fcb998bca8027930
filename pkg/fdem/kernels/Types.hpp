// Small fixed-size Eigen types shared by the YADE-free kernels.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <Eigen/Core>
#include <array>

namespace fdem {

template <class R> using Vec2 = Eigen::Matrix<R, 2, 1>;
template <class R> using Mat2 = Eigen::Matrix<R, 2, 2>;
// The three vertices (or nodal vectors) of a triangle, counter-clockwise.
template <class R> using Tri2 = std::array<Vec2<R>, 3>;

// z-component of the 2D cross product a x b.
template <class R> inline R cross2(const Vec2<R>& a, const Vec2<R>& b) { return a.x() * b.y() - a.y() * b.x(); }

// Twice the signed area of triangle (a, b, c): positive when counter-clockwise.
template <class R> inline R twiceSignedArea(const Vec2<R>& a, const Vec2<R>& b, const Vec2<R>& c) { return cross2<R>(b - a, c - a); }

// The shoelace sums of polygon v[0..n) as a fan about its first vertex: twoS = sum w_i and
// m = sum (a_i + b_i) w_i, a_i = v[i] - v[0], b_i = v[i+1] - v[0], w_i = a_i x b_i. Area S = twoS/2,
// first moment S v[0] + m/6, centroid v[0] + m/(3 twoS). About v[0], the terms scale with the size
// of the polygon, not with its distance from the origin (a thin polygon keeps its relative accuracy).
template <class R> struct FanSums {
	R       twoS = 0;
	Vec2<R> m    = Vec2<R>::Zero();
};

template <class R, class Vertices> FanSums<R> fanSums(const Vertices& v, int n)
{
	FanSums<R> f;
	for (int i = 1; i + 1 < n; ++i) {
		const Vec2<R> a = v[i] - v[0], b = v[i + 1] - v[0];
		const R       w = cross2<R>(a, b);
		f.twoS += w;
		f.m += (a + b) * w;
	}
	return f;
}

} // namespace fdem
