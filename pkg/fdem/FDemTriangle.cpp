// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemTriangle.hpp"
#include "FDemJoint.hpp"
#include <core/Aabb.hpp>
#include <core/State.hpp>
#include <sstream>
#include <stdexcept>

namespace yade {

FDemTriangle::~FDemTriangle() { }

bool FDemTriangle::cornerJointsIntact(int c) const
{
	if (cornerJointsEnd.size() != 3) return false;
	const int begin = c == 0 ? 0 : cornerJointsEnd[c - 1];
	for (int k = begin; k < cornerJointsEnd[c]; ++k)
		if (static_cast<const FDemJoint&>(*cornerJoints[k]->shape).broken) return false;
	return true;
}

bool FDemTriangle::heldTo(Body::id_t other) const
{
	if (joinedTo(other)) return true;
	for (size_t k = 0; k < vertexNeighbours.size(); ++k)
		if (vertexNeighbours[k] == other) return cornerIntact(vertexNeighbourCorner[k]);
	return false;
}

bool FDemTriangle::refreshNodeCache()
{
	if (!hasNodes()) {
		clearNodeCache();
		return true;
	}
	for (int i = 0; i < 3; ++i)
		if (cachedStates[i] && (cachedStates[i] != nodes[i]->state || cachedIds[i] != nodes[i]->id)) return false;
	for (int i = 0; i < 3; ++i)
		if (!cachedStates[i]) {
			cachedStates[i] = nodes[i]->state;
			cachedIds[i]    = nodes[i]->id;
		}
	return true;
}

void FDemTriangle::clearNodeCache()
{
	for (int i = 0; i < 3; ++i) {
		cachedStates[i].reset();
		cachedIds[i] = -1;
	}
}

Real FDemTriangle::referenceArea() const { return fdem::twiceSignedArea<Real>(refNodes[0], refNodes[1], refNodes[2]) / 2; }

void FDemTriangle::validate() const
{
	if (!hasNodes()) throw std::invalid_argument("FDemTriangle: needs exactly 3 node bodies");
	if (refNodes.size() != 3) throw std::invalid_argument("FDemTriangle: needs exactly 3 reference nodes");
	for (const auto& X : refNodes)
		if (!X.allFinite()) throw std::invalid_argument("FDemTriangle: non-finite reference node coordinates");
	const Real area = referenceArea();
	if (!(area > 0)) {
		std::ostringstream msg;
		msg << "FDemTriangle with nodes (" << nodes[0]->id << ", " << nodes[1]->id << ", " << nodes[2]->id << ") has reference area " << area
		    << (area < 0 ? ": inverted (clockwise)" : ": degenerate (zero area)");
		throw std::invalid_argument(msg.str());
	}
}

boost::python::tuple FDemTriangle::pyNodeIds() const
{
	if (!hasNodes()) return boost::python::tuple();
	return boost::python::make_tuple(nodes[0]->id, nodes[1]->id, nodes[2]->id);
}

void Bo1_FDemTriangle_Aabb::go(const shared_ptr<Shape>& shape, shared_ptr<Bound>& bv, const Se3r& se3, const Body*)
{
	if (!bv) bv = shared_ptr<Bound>(new Aabb);
	const auto& tri = static_cast<const FDemTriangle&>(*shape);
	if (!tri.hasNodes()) { // a default-constructed shape: bound its body position
		bv->min = bv->max = se3.position;
		return;
	}
	Vector3r lo = tri.nodeState(0).pos, hi = lo;
	for (int i = 1; i < 3; ++i) {
		lo = lo.cwiseMin(tri.nodeState(i).pos);
		hi = hi.cwiseMax(tri.nodeState(i).pos);
	}
	bv->min = lo;
	bv->max = hi;
}

YADE_PLUGIN((FDemTriangle)(Bo1_FDemTriangle_Aabb));

} // namespace yade
