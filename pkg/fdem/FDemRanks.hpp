// What one process of a distributed run counts. YADE's yade.mpy gives every MPI rank its own Scene
// with the bodies whose Body::subdomain is that rank, plus mirrors (copies kept up to date) of the
// other ranks' bodies near it; NewtonIntegrator moves only the first. A serial run has every body
// and the scene in subdomain 0, so everything counts.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/Body.hpp>
#include <core/Scene.hpp>
#include <algorithm>

namespace yade { namespace fdemRanks {

	// The bodies this process integrates (NewtonIntegrator's rule); the others are mirrors.
	inline bool ownedHere(const Scene& scene, const Body& b)
	{
#ifdef YADE_MPI
		return b.subdomain == scene.subdomain;
#else
		(void)scene, (void)b;
		return true;
#endif
	}

	// A pair of bodies of two ranks is evaluated on each rank holding one of them (each keeps the
	// forces on its own nodes); its energy counts once, on the higher rank. Rank 0 holds no mirrors,
	// so its pairs with other ranks are evaluated, and counted, on those.
	inline bool pairCountedHere(const Scene& scene, const Body& b1, const Body& b2)
	{
#ifdef YADE_MPI
		return std::max(b1.subdomain, b2.subdomain) == scene.subdomain;
#else
		(void)scene, (void)b1, (void)b2;
		return true;
#endif
	}

}} // namespace yade::fdemRanks
