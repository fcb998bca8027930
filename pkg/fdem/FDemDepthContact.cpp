// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemDepthContact.hpp"
#include "FDemRanks.hpp"
#include <core/Interaction.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <stdexcept>
#include <string>

namespace yade {

YADE_PLUGIN((Law2_FDemContactGeom_FDemContactPhys_Depth));
CREATE_LOGGER(Law2_FDemContactGeom_FDemContactPhys_Depth);

namespace {
	using V2 = fdem::Vec2<Real>;
	V2 position(Body::id_t id, const Scene* scene) { return Body::byId(id, const_cast<Scene*>(scene))->state->pos.head<2>(); }
	// Outward unit normal R(e)/|e| of the boundary edge a -> b (body on its left), R(e) = (e_y, -e_x).
	V2 edgeNormal(const V2& a, const V2& b)
	{
		const V2 e = b - a;
		return V2(e.y(), -e.x()) / e.norm();
	}
	[[noreturn]] void noDepthData(Body::id_t id, const FDemTriangle& t)
	{
		throw std::runtime_error("Law2_FDemContactGeom_FDemContactPhys_Depth: triangle body #" + std::to_string(id) + " (discrete body "
		                         + std::to_string(t.discreteBody) + ") has no depth data: build the engines with "
		                         "fdem.engines(potential='depth') after adding every body");
	}
}

fdem::DepthSpec<Real> Law2_FDemContactGeom_FDemContactPhys_Depth::currentDepthSpec(Body::id_t id, const FDemTriangle& t) const
{
	const size_t k0 = size_t(id);
	if (id < 0 || k0 >= freeEdges.size() || freeEdges[k0] < 0 || 6 * k0 + 6 > boundaryNeighbours.size() || 3 * k0 + 3 > vertexKinds.size()
	    || 3 * k0 + 3 > nodalDepths.size())
		noDepthData(id, t);
	fdem::DepthSpec<Real> spec;
	for (int k = 0; k < 3; ++k) {
		spec.freeEdge[k]   = (freeEdges[k0] >> k) & 1;
		spec.nodalDepth[k] = nodalDepths[3 * k0 + k];
	}
	for (int i = 0; i < 3; ++i) {
		const int kind = vertexKinds[3 * k0 + i];
		if (kind == 0) continue;
		spec.boundaryNode[i] = true;
		spec.vertexKind[i]   = kind;
		const V2 u = position(boundaryNeighbours[6 * k0 + 2 * i], scene), v = t.x(i), w = position(boundaryNeighbours[6 * k0 + 2 * i + 1], scene);
		const V2 nIn = edgeNormal(u, v), nOut = edgeNormal(v, w);
		if (kind == fdem::DepthVertex::Line) {
			const V2 s = nIn + nOut;
			spec.normals[i][0] = spec.normals[i][1] = s / s.norm();
		} else {
			spec.normals[i][0] = nIn;
			spec.normals[i][1] = nOut;
		}
	}
	return spec;
}

void Law2_FDemContactGeom_FDemContactPhys_Depth::applyNormalChain(Body::id_t id, const FDemTriangle& t, const std::array<std::array<V2, 2>, 3>& dphiDn)
{
	// A term vec . n of an edge normal n = R(e)/|e|, e = x_b - x_a: dn = (I - n n^T) R(de)/|e|, so its
	// gradient is z x w on b and -z x w on a, w = (I - n n^T) vec/|e| (tests/depth_helpers.py normal_chain).
	auto throughEdge = [&](Body::id_t a, const V2& xa, Body::id_t b, const V2& xb, const V2& vec) {
		const V2   e = xb - xa;
		const Real l = e.norm();
		const V2   n(e.y() / l, -e.x() / l);
		const V2   w  = (vec - n * n.dot(vec)) / l;
		const V2   zw(-w.y(), w.x());
		scene->forces.addForce(b, in3d(V2(-zw))); // force = -gradient
		scene->forces.addForce(a, in3d(zw));
	};
	const size_t k0 = size_t(id);
	for (int i = 0; i < 3; ++i) {
		const int kind = vertexKinds[3 * k0 + i];
		if (kind == 0) continue;
		if (dphiDn[i][0].isZero(0) && dphiDn[i][1].isZero(0)) continue; // normals unused (node on a free edge of t)
		const Body::id_t u = boundaryNeighbours[6 * k0 + 2 * i], v = t.nodeId(i), w = boundaryNeighbours[6 * k0 + 2 * i + 1];
		const V2         xu = position(u, scene), xv = t.x(i), xw = position(w, scene);
		if (kind == fdem::DepthVertex::Line) { // n = s/|s|, s = n_in + n_out: (I - n n^T) vec/|s| passed to both edge normals
			const V2 s  = edgeNormal(xu, xv) + edgeNormal(xv, xw);
			const Real ls = s.norm();
			const V2 n  = s / ls;
			const V2 q  = (dphiDn[i][0] - n * n.dot(dphiDn[i][0])) / ls;
			throughEdge(u, xu, v, xv, q);
			throughEdge(v, xv, w, xw, q);
		} else {
			throughEdge(u, xu, v, xv, dphiDn[i][0]);
			throughEdge(v, xv, w, xw, dphiDn[i][1]);
		}
	}
}

bool Law2_FDemContactGeom_FDemContactPhys_Depth::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	const auto& g    = static_cast<const FDemContactGeom&>(*ig);
	auto&       phys = static_cast<FDemContactPhys&>(*ip);
	if (!(g.overlap.area > 0)) { // separated: end the interaction (and its shear history)
		phys.shearScalar = 0;
		return false;
	}
	if (!(depthLength > 0))
		throw std::invalid_argument("Law2_FDemContactGeom_FDemContactPhys_Depth.depthLength = " + std::to_string(depthLength)
		                            + " m must be > 0 (fdem.engines(potential='depth') sets it)");
	const auto& con   = static_cast<const FDemTriangle&>(*Body::byId(I->getId1(), scene)->shape);
	const auto& tar   = static_cast<const FDemTriangle&>(*Body::byId(I->getId2(), scene)->shape);
	const auto  specA = currentDepthSpec(I->getId1(), con);
	const auto  specB = currentDepthSpec(I->getId2(), tar);
	const Real  P     = phys.normalPenalty / depthLength;
	const auto  r     = fdem::depthContact<Real>(con.currentNodes(), specA, tar.currentNodes(), specB, P, Real(0.5), Real(0.5));

	fdem::Tri2<Real> fCon, fTar;
	V2               Fa = V2::Zero(); // the depth force on body 1 (the normals' share sums to zero)
	for (int i = 0; i < 3; ++i) {
		fCon[i] = -r.dphiDxA[i];
		fTar[i] = -r.dphiDxB[i];
		Fa += fCon[i];
	}
	applyNormalChain(I->getId1(), con, r.dphiDnormalA);
	applyNormalChain(I->getId2(), tar, r.dphiDnormalB);
	if (g.overlap.contained) {
#pragma omp atomic
		++containedPairs;
	}
	// Shear: the per-pair law's incremental Coulomb update, capped at mu F_n.
	const Real Fn = g.overlap.contained ? Real(0) : std::max(Real(0), Fa.dot(g.overlap.normal));
	const auto sh = fdem::ecShearUpdate<Real>(g.overlap, con.currentVelocities(), tar.currentVelocities(), scene->dt, phys.shearPenalty,
	                                          phys.tangensOfFrictionAngle, Fn, phys.shearScalar);
	if (sh.Fs != 0) fdem::ecSpreadAtPoint<Real>(g.overlap, V2(sh.Fs * g.overlap.tangent), fCon, fTar);
	phys.shearScalar     = sh.Fs;
	phys.normalMagnitude = Fn;
	phys.potential       = r.phi;
	phys.sliding         = sh.sliding;
	phys.normalForce     = -in3d(Fa);
	phys.shearForce      = -sh.Fs * in3d(g.overlap.tangent);
	for (int i = 0; i < 3; ++i) {
		scene->forces.addForce(con.nodeId(i), in3d(fCon[i]));
		scene->forces.addForce(tar.nodeId(i), in3d(fTar[i]));
	}
	if (scene->trackEnergy && fdemRanks::pairCountedHere(*scene, *Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene))) {
		scene->energy->add(r.phi + sh.energy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
		scene->energy->add(sh.slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
	}
	return true;
}

} // namespace yade
