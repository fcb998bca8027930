// Registration functions of the _fdem_kernels module, one per kernel family.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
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
}
