// Registration functions of the _fdem_kernels module, one per kernel family.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdem::bindings {

// M triangles given as an (M, 3, 2) array; `name` goes into the error message.
using TriangleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

inline std::vector<Tri2<double>> toTris(const TriangleArray& a, const char* name)
{
	if (a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != 2) throw pybind11::value_error(std::string(name) + " must be an (M, 3, 2) array");
	std::vector<Tri2<double>> out(a.shape(0));
	const double*             p = a.data();
	for (size_t e = 0; e < out.size(); ++e)
		for (int i = 0; i < 3; ++i)
			out[e][i] = Vec2<double>(p[6 * e + 2 * i], p[6 * e + 2 * i + 1]);
	return out;
}

// A batch of M triangle pairs (C[e], T[e]) given as two (M, 3, 2) arrays.
struct TrianglePairs {
	std::vector<Tri2<double>> C, T;
};

inline TrianglePairs toTrianglePairs(const TriangleArray& C, const TriangleArray& T)
{
	TrianglePairs p { toTris(C, "C"), toTris(T, "T") };
	if (p.C.size() != p.T.size()) throw pybind11::value_error("C and T must hold the same number of triangles");
	return p;
}

// Micro-benchmark of a pair kernel: evaluate(C, T) over every pair, `repeats` times; returns pair
// evaluations per second. The results are summed so that the compiler keeps the work.
template <class Evaluate> double pairEvaluationsPerSecond(const TrianglePairs& p, int repeats, Evaluate evaluate)
{
	if (repeats < 1) throw pybind11::value_error("repeats must be >= 1");
	double     sink = 0;
	const auto t0   = std::chrono::steady_clock::now();
	for (int r = 0; r < repeats; ++r)
		for (size_t e = 0; e < p.C.size(); ++e)
			sink += evaluate(p.C[e], p.T[e]);
	const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	if (!std::isfinite(sink)) throw std::runtime_error("non-finite result in benchmark input");
	return double(p.C.size()) * repeats / seconds;
}

// The same velocity on all three nodes (a rigid translation).
inline Tri2<double> translating(double vx, double vy) { return { Vec2<double>(vx, vy), Vec2<double>(vx, vy), Vec2<double>(vx, vy) }; }

// A triangle's three nodes as a 3x2 numpy-compatible matrix, one node per row.
using Nodes = Eigen::Matrix<double, 3, 2, Eigen::RowMajor>;

inline Tri2<double> toTri(const Nodes& m) { return { Vec2<double>(m.row(0).transpose()), Vec2<double>(m.row(1).transpose()), Vec2<double>(m.row(2).transpose()) }; }

inline Nodes fromTri(const Tri2<double>& t)
{
	Nodes m;
	for (int i = 0; i < 3; ++i)
		m.row(i) = t[i].transpose();
	return m;
}

void bindCst(pybind11::module_& m);
void bindOverlap(pybind11::module_& m);
void bindMunjiza(pybind11::module_& m);
void bindJoint(pybind11::module_& m);
void bindLedger(pybind11::module_& m);
void bindDepth(pybind11::module_& m);
}
