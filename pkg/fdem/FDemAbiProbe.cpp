// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemAbiProbe.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <stdexcept>

namespace yade {

boost::python::dict FDemAbiProbe::read(Body::id_t id) const
{
	const Scene* s = Omega::instance().getScene().get();
	if (id < 0 || (size_t)id >= s->bodies->size() || !(*s->bodies)[id]) throw std::out_of_range("FDemAbiProbe.read: no body #" + std::to_string(id));
	const Body&         b = *(*s->bodies)[id];
	boost::python::dict d;
	d["id"]          = b.id;
	d["groupMask"]   = b.groupMask;
	d["mass"]        = b.state->mass;
	d["pos"]         = b.state->pos;
	d["vel"]         = b.state->vel;
	d["blockedDOFs"] = b.state->blockedDOFs;
	d["dt"]          = s->dt;
	d["iter"]        = s->iter;
	return d;
}

YADE_PLUGIN((FDemAbiProbe));

} // namespace yade
