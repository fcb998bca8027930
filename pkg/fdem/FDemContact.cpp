// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemContact.hpp"
#include "FDemRanks.hpp"
#include <core/Interaction.hpp>
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((FDemContactGeom)(FDemContactPhys)(Ig2_FDemTriangle_FDemTriangle_FDemContactGeom)(Ip2_FDemMat_FDemMat_FDemContactPhys)(
        Law2_FDemContactGeom_FDemContactPhys_EnergyConserving));
CREATE_LOGGER(Law2_FDemContactGeom_FDemContactPhys_EnergyConserving);

FDemContactGeom::~FDemContactGeom() { }
FDemContactPhys::~FDemContactPhys() { }

bool Ig2_FDemTriangle_FDemTriangle_FDemContactGeom::go(
        const shared_ptr<Shape>& s1, const shared_ptr<Shape>& s2, const State&, const State&, const Vector3r&, const bool&, const shared_ptr<Interaction>& I)
{
	const auto& con = static_cast<const FDemTriangle&>(*s1);
	const auto& tar = static_cast<const FDemTriangle&>(*s2);
	if (!con.hasNodes() || !tar.hasNodes()) return false;
	if (con.heldTo(I->getId2())) return false; // held by intact joints (joinedWith, vertexNeighbours): no contact
	const fdem::Tri2<Real> xc = con.currentNodes(), xt = tar.currentNodes();
	// most of the collider's candidates do not touch: a separating line settles them (S = 0 for sure)
	if (!I->isReal() && fdem::separatedForOverlap<Real>(xc, xt)) return false;
	const auto overlap = fdem::triangleOverlap<Real>(xc, xt);
	if (!(overlap.area > 0) && !I->isReal()) return false;
	if (!I->geom) I->geom = shared_ptr<IGeom>(new FDemContactGeom);
	auto& g   = static_cast<FDemContactGeom&>(*I->geom);
	g.overlap = overlap; // the record only: the polygon and the other runs stay in this frame
	g.pointG  = overlap.nRuns > 0 ? overlap.G[0] : Vector2r::Zero();
	g.pointH  = overlap.nRuns > 0 ? overlap.H[0] : Vector2r::Zero();
	return true;
}

void Ip2_FDemMat_FDemMat_FDemContactPhys::go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return; // called every step: keep the shear history
	const FDemContactParameters c(static_cast<const FDemMat&>(*m1), static_cast<const FDemMat&>(*m2));
	auto                        phys = shared_ptr<FDemContactPhys>(new FDemContactPhys);
	phys->normalPenalty          = c.normalPenalty;
	phys->shearPenalty           = c.shearPenalty;
	phys->tangensOfFrictionAngle = c.friction;
	const Scene* scene           = Omega::instance().getScene().get();
	const auto&  t1              = static_cast<const FDemTriangle&>(*(*scene->bodies)[I->getId1()]->shape);
	const auto&  t2              = static_cast<const FDemTriangle&>(*(*scene->bodies)[I->getId2()]->shape);
	phys->referenceArea          = (t1.referenceArea() + t2.referenceArea()) / 2;
	I->phys                      = phys;
}

void applyPairForces(Scene* scene, const FDemContactGeom& g, FDemContactPhys& phys, const FDemTriangle& con, const FDemTriangle& tar,
                     const fdem::EcForces<Real>& f)
{
	phys.shearScalar     = f.Fs;
	phys.normalMagnitude = f.Fn;
	phys.potential       = f.potential;
	phys.sliding         = f.sliding;
	phys.normalForce     = -f.Fn * in3d(g.overlap.normal);
	phys.shearForce      = -f.Fs * in3d(g.overlap.tangent);
	for (int i = 0; i < 3; ++i) {
		scene->forces.addForce(con.nodeId(i), in3d(f.con[i]));
		scene->forces.addForce(tar.nodeId(i), in3d(f.tar[i]));
	}
}

bool Law2_FDemContactGeom_FDemContactPhys_EnergyConserving::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	const auto& g    = static_cast<const FDemContactGeom&>(*ig);
	auto&       phys = static_cast<FDemContactPhys&>(*ip);
	if (!(g.overlap.area > 0)) { // separated: end the interaction; its shear spring's energy is dissipated
		if (scene->trackEnergy && fdemRanks::pairCountedHere(*scene, *Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene)))
			scene->energy->add(fdem::ecShearRelease<Real>(phys.shearScalar, phys.shearPenalty), "fdemFriction", frictionWorkIndex, false);
		phys.shearScalar = 0;
		return false;
	}
	if (bodyLevel) return true; // FDemBodyLevelContact applies the forces once every pair is known
	const auto& con = static_cast<const FDemTriangle&>(*Body::byId(I->getId1(), scene)->shape);
	const auto& tar = static_cast<const FDemTriangle&>(*Body::byId(I->getId2(), scene)->shape);
	const fdem::EcParams<Real> params { phys.normalPenalty, phys.shearPenalty, phys.tangensOfFrictionAngle, phys.referenceArea };
	const auto                 f = fdem::ecContactForces<Real>(g.overlap, con.currentVelocities(), tar.currentVelocities(), params, phys.shearScalar, scene->dt,
                                               variational ? fdem::EcDistribution::Variational : fdem::EcDistribution::Paper);
	if (f.contained) {
#pragma omp atomic
		++containedPairs;
	}
	applyPairForces(scene, g, phys, con, tar, f);
	if (scene->trackEnergy && fdemRanks::pairCountedHere(*scene, *Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene))) {
		scene->energy->add(f.potential + f.shearEnergy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
		scene->energy->add(f.slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
	}
	return true;
}

} // namespace yade
