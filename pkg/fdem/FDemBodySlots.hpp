// The body container as an engine's cache last saw it. An engine that caches per-body data must
// rebuild it when any slot changes, not only the size: a body erased and another inserted at its
// id (yade.mpy does that with mirrors, a script may too) keeps the size. Holding the bodies also
// keeps raw pointers into them valid until the next rebuild.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/BodyContainer.hpp>
#include <vector>

namespace yade {

class FDemBodySlots {
public:
	bool changed(const BodyContainer& bodies) const
	{
		if (seen.size() != bodies.size()) return true;
		for (size_t id = 0; id < seen.size(); ++id)
			if (seen[id] != bodies[id]) return true;
		return false;
	}
	void remember(const BodyContainer& bodies)
	{
		seen.resize(bodies.size());
		for (size_t id = 0; id < bodies.size(); ++id)
			seen[id] = bodies[id];
	}
	void forget() { seen.clear(); }

private:
	std::vector<shared_ptr<Body>> seen;
};

} // namespace yade
