// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemJoint.hpp"
#include <core/State.hpp>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemJointMat)(FDemJoint));

FDemJointMat::~FDemJointMat() { }
FDemJoint::~FDemJoint() { }

fdem::JointParams<Real> FDemJointMat::params() const
{
	fdem::JointSoftening mode;
	if (softening == "codes") mode = fdem::JointSoftening::Codes;
	else if (softening == "exact")
		mode = fdem::JointSoftening::Exact;
	else
		throw std::invalid_argument("FDemJointMat.softening must be 'codes' or 'exact', got '" + softening + "'");
	const fdem::JointParams<Real> p { tensileStrength, cohesion, frictionAngle, fractureEnergyI, fractureEnergyII, penalty, mode };
	fdem::validateJointParams<Real>(p);
	return p;
}

fdem::Quad2<Real> FDemJoint::currentNodes() const
{
	fdem::Quad2<Real> x;
	for (int i = 0; i < 4; ++i)
		x[i] = nodes[i]->state->pos.head<2>();
	return x;
}

fdem::JointElementState<Real> FDemJoint::kernelState() const
{
	fdem::JointElementState<Real> st;
	for (int k = 0; k < fdem::jointPoints; ++k) {
		auto& p        = st.points[k];
		p.maxDamage    = maxDamage[k];
		p.normalSecant = normalSecant[k];
		p.shearSecant  = shearSecant[k];
		p.failed       = failed[k] != 0;
		p.branch       = fdem::JointBranch(branch[k]);
		p.opening      = opening[k];
		p.slip         = slip[k];
		p.normalStress = normalStress[k];
		p.shearStress  = shearStress[k];
		p.work         = work[k];
		p.frictionSlip   = frictionSlip[k];
		p.frictionStress = frictionStress[k];
		p.frictionWork   = frictionWork[k];
	}
	st.broken     = broken;
	st.released   = released;
	st.ledgerWork = ledgerWork;
	return st;
}

void FDemJoint::setKernelState(const fdem::JointElementState<Real>& st)
{
	for (int k = 0; k < fdem::jointPoints; ++k) {
		const auto& p   = st.points[k];
		maxDamage[k]    = p.maxDamage;
		normalSecant[k] = p.normalSecant;
		shearSecant[k]  = p.shearSecant;
		failed[k]       = p.failed ? 1 : 0;
		branch[k]       = int(p.branch);
		opening[k]      = p.opening;
		slip[k]         = p.slip;
		normalStress[k] = p.normalStress;
		shearStress[k]  = p.shearStress;
		work[k]         = p.work;
		frictionSlip[k]   = p.frictionSlip;
		frictionStress[k] = p.frictionStress;
		frictionWork[k]   = p.frictionWork;
	}
	broken     = st.broken;
	released   = st.released;
	ledgerWork = st.ledgerWork;
}

void FDemJoint::validate() const
{
	if (!hasNodes()) throw std::invalid_argument("FDemJoint: needs exactly 4 node bodies");
	if (triangles.size() != 2) throw std::invalid_argument("FDemJoint: needs the body ids of its 2 triangles");
	fdem::validateJointLength<Real>(length);
	for (const auto* v : { &maxDamage, &normalSecant, &shearSecant, &opening, &slip, &normalStress, &shearStress, &work, &frictionSlip, &frictionStress, &frictionWork })
		if (v->size() != 3) throw std::invalid_argument("FDemJoint: per-point state lists must have 3 entries");
	if (failed.size() != 3 || branch.size() != 3) throw std::invalid_argument("FDemJoint: per-point state lists must have 3 entries");
}

boost::python::tuple FDemJoint::pyNodeIds() const
{
	if (!hasNodes()) return boost::python::tuple();
	return boost::python::make_tuple(nodes[0]->id, nodes[1]->id, nodes[2]->id, nodes[3]->id);
}

} // namespace yade
