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

} // namespace fdem
