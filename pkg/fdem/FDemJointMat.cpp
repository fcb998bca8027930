// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemJointMat.hpp"
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemJointMat));

FDemJointMat::~FDemJointMat() { }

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

} // namespace yade
