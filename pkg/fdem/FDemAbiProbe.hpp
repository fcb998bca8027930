// ABI guard: reads body and state members through the plugin's own view of YADE's class layouts.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>

namespace yade {

class FDemAbiProbe : public GlobalEngine {
public:
	// Members of body `id` as this plugin's compiled code sees them.
	boost::python::dict read(Body::id_t id) const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemAbiProbe, GlobalEngine,
		"Diagnostic of the plugin's binary compatibility with the installed YADE: :yref:`read<FDemAbiProbe.read>` returns "
		"a body's mass, pos, vel, blockedDOFs and groupMask as read by the plugin's compiled code. If they differ from "
		"the values Python reads through YADE's own wrappers, the plugin was built with other feature macros than YADE "
		"and its class layouts disagree (see cmake/YadeAbi.cmake). Does nothing as an engine.",
		/* attrs */,
		/* ctor */,
		/* py */ .def("read", &FDemAbiProbe::read, (boost::python::arg("id")), "Dict of the body's members as the plugin reads them.")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(FDemAbiProbe);

} // namespace yade
