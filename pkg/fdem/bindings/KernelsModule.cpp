// Python module _fdem_kernels: the YADE-free geometry and force kernels, for exact unit tests
// and micro-benchmarks. Each kernel family registers itself from its own Bind*.cpp file.
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"

PYBIND11_MODULE(_fdem_kernels, m)
{
	m.doc() = "YADE-free FDEM kernels (CST law, contact geometry, depth potential, cohesive joints, energy ledger) on double precision.";
	fdem::bindings::bindCst(m);
	fdem::bindings::bindOverlap(m);
	fdem::bindings::bindMunjiza(m);
	fdem::bindings::bindDepth(m);
	fdem::bindings::bindJoint(m);
	fdem::bindings::bindLedger(m);
}
