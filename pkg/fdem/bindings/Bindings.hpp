// Registration functions of the _fdem_kernels module, one per kernel family.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <pybind11/pybind11.h>

namespace fdem::bindings {
void bindCst(pybind11::module_& m);
void bindOverlap(pybind11::module_& m);
void bindMunjiza(pybind11::module_& m);
}
