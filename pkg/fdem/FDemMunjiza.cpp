// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMunjiza.hpp"
#include "FDemRanks.hpp"
#include "kernels/Munjiza.hpp"
#include "kernels/Separation.hpp"
#include <core/Interaction.hpp>
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((FDemPairGeom)(FDemMunjizaPhys)(Ig2_FDemTriangle_FDemTriangle_FDemPairGeom)(Ip2_FDemMat_FDemMat_FDemMunjizaPhys)(
        Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza));

FDemPairGeom::~FDemPairGeom() { }
FDemMunjizaPhys::~FDemMunjizaPhys() { }

bool Ig2_FDemTriangle_FDemTriangle_FDemPairGeom::go(
        const shared_ptr<Shape>& s1, const shared_ptr<Shape>& s2, const State&, const State&, const Vector3r&, const bool&, const shared_ptr<Interaction>& I)
{
	const auto& a = static_cast<const FDemTriangle&>(*s1);
	const auto& b = static_cast<const FDemTriangle&>(*s2);
	if (!a.hasNodes() || !b.hasNodes()) return false;
	if (a.heldTo(I->getId2())) return false; // held by intact joints (joinedWith, vertexNeighbours): no contact
	const bool overlapping = fdem::trianglesOverlap<Real>(a.currentNodes(), b.currentNodes());
	if (!overlapping && !I->isReal()) return false;
	if (!I->geom) I->geom = shared_ptr<IGeom>(new FDemPairGeom);
	static_cast<FDemPairGeom&>(*I->geom).overlapping = overlapping;
	return true;
}

void Ip2_FDemMat_FDemMat_FDemMunjizaPhys::go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return; // called every step: keep the friction history
	const FDemContactParameters c(static_cast<const FDemMat&>(*m1), static_cast<const FDemMat&>(*m2));
	auto                        phys = shared_ptr<FDemMunjizaPhys>(new FDemMunjizaPhys);
	phys->penalty                = c.normalPenalty;
	phys->shearPenalty           = c.shearPenalty;
	phys->tangensOfFrictionAngle = c.friction;
	I->phys                      = phys;
}

bool Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	auto& phys = static_cast<FDemMunjizaPhys&>(*ip);
	if (!static_cast<const FDemPairGeom&>(*ig).overlapping) { // separated: end it; its springs' energy is dissipated
		if (scene->trackEnergy && fdemRanks::pairCountedHere(*scene, *Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene))) {
			fdem::MunjizaHistory<Real> last;
			for (int q = 0; q < 2; ++q)
				for (int k = 0; k < 3; ++k)
					last.slide[q][k] = phys.slides[3 * q + k];
			scene->energy->add(fdem::munjizaSpringEnergy<Real>(last, phys.shearPenalty), "fdemFriction", frictionWorkIndex, false);
		}
		return false;
	}
	const auto& t1 = static_cast<const FDemTriangle&>(*Body::byId(I->getId1(), scene)->shape);
	const auto& t2 = static_cast<const FDemTriangle&>(*Body::byId(I->getId2(), scene)->shape);
	fdem::MunjizaHistory<Real> history;
	for (int q = 0; q < 2; ++q)
		for (int k = 0; k < 3; ++k)
			history.slide[q][k] = phys.slides[3 * q + k];
	const fdem::Tri2<Real> x1 = t1.currentNodes(), x2 = t2.currentNodes();
	const auto             f  = fdem::munjizaContact<Real>(
                x1, x2, t1.currentVelocities(), t2.currentVelocities(), { phys.penalty, phys.shearPenalty, phys.tangensOfFrictionAngle }, history, scene->dt);
	for (int q = 0; q < 2; ++q)
		for (int k = 0; k < 3; ++k)
			phys.slides[3 * q + k] = f.history.slide[q][k];
	// YADE's convention: the force sustained by body 2.
	phys.normalForce = -in3d(f.Fn);
	phys.shearForce  = -in3d(f.Ft);
	for (int i = 0; i < 3; ++i) {
		scene->forces.addForce(t1.nodeId(i), in3d(f.con[i]));
		scene->forces.addForce(t2.nodeId(i), in3d(f.tar[i]));
	}
	if (scene->trackEnergy) {
		phys.potential = fdem::munjizaEnergy<Real>(x1, x2, phys.penalty);
		if (fdemRanks::pairCountedHere(*scene, *Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene))) {
			scene->energy->add(phys.potential + f.springEnergy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
			scene->energy->add(f.slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
		}
	}
	return true;
}

} // namespace yade
