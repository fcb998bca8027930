// Registration functions of the _fdem_kernels module, one per kernel family.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <pybind11/pybind11.h>

namespace fdem::bindings {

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
