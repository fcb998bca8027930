// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemNode.hpp"
#include <core/Aabb.hpp>

namespace yade {

FDemNode::~FDemNode() { }

void Bo1_FDemNode_Aabb::go(const shared_ptr<Shape>&, shared_ptr<Bound>& bv, const Se3r& se3, const Body*)
{
	if (!bv) bv = shared_ptr<Bound>(new Aabb);
	bv->min = se3.position;
	bv->max = se3.position;
}

YADE_PLUGIN((FDemNode)(Bo1_FDemNode_Aabb));

} // namespace yade
