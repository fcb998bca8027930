// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMat.hpp"
#include <sstream>
#include <stdexcept>

namespace yade {

FDemMat::~FDemMat() { }

namespace {
	void require(bool ok, const char* name, Real value, const char* rule)
	{
		if (ok) return;
		std::ostringstream msg;
		msg << "FDemMat." << name << " = " << value << " is invalid: " << rule;
		throw std::invalid_argument(msg.str());
	}
}

void FDemMat::validate() const
{
	// Written so that NaN fails every check.
	require(young > 0, "young", young, "Young's modulus must be positive");
	require(poisson > -1 && poisson < 0.5, "poisson", poisson, "Poisson's ratio must lie in (-1, 0.5)");
	require(density > 0, "density", density, "density must be positive");
	require(damping >= 0, "damping", damping, "the viscous coefficient must be >= 0");
	require(normalPenalty >= 0, "normalPenalty", normalPenalty, "the normal penalty must be >= 0");
	require(shearPenalty >= 0, "shearPenalty", shearPenalty, "the shear penalty must be >= 0");
	require(friction >= 0, "friction", friction, "the friction coefficient must be >= 0");
}

YADE_PLUGIN((FDemMat));

} // namespace yade
