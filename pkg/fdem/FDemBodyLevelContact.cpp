// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemBodyLevelContact.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemBodyLevelContact));
CREATE_LOGGER(FDemBodyLevelContact);

Law2_FDemContactGeom_FDemContactPhys_EnergyConserving* FDemBodyLevelContact::deferringLaw() const
{
	for (const auto& e : scene->engines) {
		if (e.get() == this) break; // the law must run before this engine
		auto loop = dynamic_cast<InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& f : loop->lawDispatcher->functors) {
			auto law = dynamic_cast<Law2_FDemContactGeom_FDemContactPhys_EnergyConserving*>(f.get());
			if (law && law->bodyLevel) return law;
		}
	}
	throw std::runtime_error("FDemBodyLevelContact: no InteractionLoop before it with Law2_FDemContactGeom_FDemContactPhys_EnergyConserving"
	                         "(bodyLevel=True); use O.engines = fdem.engines(contact='energy', potential='body')");
}

void FDemBodyLevelContact::updateBodyAreas()
{
	if (!cachedBodies.changed(*scene->bodies)) return;
	bodyAreas.clear();
	for (const auto& b : *scene->bodies) {
		if (!b) continue;
		auto t = dynamic_cast<const FDemTriangle*>(b->shape.get());
		if (!t) continue;
		if (t->discreteBody < 0)
			throw std::invalid_argument("FDemBodyLevelContact: element body #" + std::to_string(b->id)
			                            + " has discreteBody = " + std::to_string(t->discreteBody) + "; give every element its body's index");
		if (bodyAreas.size() <= size_t(t->discreteBody)) bodyAreas.resize(t->discreteBody + 1, 0);
		bodyAreas[t->discreteBody] += t->referenceArea();
	}
	cachedBodies.remember(*scene->bodies);
}

void FDemBodyLevelContact::action()
{
	const auto* law = deferringLaw();
	updateBodyAreas();
	const auto dist = law->variational ? fdem::EcDistribution::Variational : fdem::EcDistribution::Paper;

	// Pass 1: the summed overlap of every pair of bodies.
	pairs.clear();
	elementPairs.clear();
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		auto geom = dynamic_cast<const FDemContactGeom*>(I->geom.get());
		auto phys = dynamic_cast<const FDemContactPhys*>(I->phys.get());
		if (!geom || !phys) continue;
		const auto* con = static_cast<const FDemTriangle*>(Body::byId(I->getId1(), scene)->shape.get());
		const auto* tar = static_cast<const FDemTriangle*>(Body::byId(I->getId2(), scene)->shape.get());
		const auto  key = std::minmax(con->discreteBody, tar->discreteBody);
		BodyPair&   bp  = pairs[key];
		if (bp.penalty < 0) {
			bp.penalty       = phys->normalPenalty;
			bp.referenceArea = (bodyAreas[key.first] + bodyAreas[key.second]) / 2;
		} else if (bp.penalty != phys->normalPenalty)
			throw std::invalid_argument("FDemBodyLevelContact: bodies " + std::to_string(key.first) + " and " + std::to_string(key.second)
			                            + " touch with different normal penalties (" + std::to_string(bp.penalty) + " and "
			                            + std::to_string(phys->normalPenalty) + " Pa); one potential needs one penalty");
		bp.overlap += geom->overlap.area;
		elementPairs.push_back({ I.get(), con, tar, &bp });
	}

	// Pass 2: each element pair's share of -d phi_ab/dx, and its shear.
	Real shearEnergy = 0, slipWork = 0;
	const long n = long(elementPairs.size());
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(guided) reduction(+ : shearEnergy, slipWork)
#endif
	for (long k = 0; k < n; ++k) {
		const ElementPair& ep   = elementPairs[k];
		const auto&        g    = static_cast<const FDemContactGeom&>(*ep.interaction->geom);
		auto&              phys = static_cast<FDemContactPhys&>(*ep.interaction->phys);
		const Real         dphi = ep.bodies->penalty * ep.bodies->overlap / ep.bodies->referenceArea;
		const auto         f    = fdem::ecPairForces<Real>(
                        g.overlap, dphi, ep.con->currentVelocities(), ep.tar->currentVelocities(), phys.shearPenalty, phys.tangensOfFrictionAngle,
                        phys.shearScalar, scene->dt, dist);
		applyPairForces(scene, g, phys, *ep.con, *ep.tar, f);
		shearEnergy += f.shearEnergy;
		slipWork += f.slipWork;
	}

	potential = 0;
	for (const auto& kv : pairs)
		potential += fdem::ecPotential<Real>(kv.second.overlap, kv.second.penalty, kv.second.referenceArea);
	bodyPairs = int(pairs.size());
	if (scene->trackEnergy) {
		scene->energy->add(potential + shearEnergy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
		scene->energy->add(slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
	}
}

} // namespace yade
