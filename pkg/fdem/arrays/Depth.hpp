// The overlap-integrated depth potential on the array core (the physics of
// doc/notes/depth_potential.md): per element pair in
// contact, phi = (P/2) integral over the overlap of [g_a + g_b] dA with its exact gradient
// (kernels/DepthContact.hpp), on each element's depth description (kernels/DepthField.hpp) built
// from the mesh's depth data and the current positions of its boundary nodes' neighbours; the
// share of the boundary normals in the gradient (the normal chain) goes to those neighbours, which
// may be nodes of neither element. Friction: the per-pair law's incremental Coulomb shear
// (kernels/EnergyContact.hpp), capped at mu F_n with F_n the depth force on the contactor along
// the overlap's normal. YADE-free.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "arrays/MeshPasses.hpp"
#include "kernels/DepthContact.hpp"
#include "kernels/EnergyContact.hpp"
#include <algorithm>
#include <array>
#include <vector>

namespace fdem::arrays {

// A mesh's nodes and elements with its depth data (fdem.depth, from the reference mesh): per
// element the free edges (bit k: edge k, node k -> k + 1, on the free boundary); per node its two
// boundary neighbours (2 i: the node the boundary arrives from, 2 i + 1: the one it leaves to; -1
// off the boundary), its vertex kind (DepthVertex, 0 off the boundary) and reference depth [m].
template <class R> struct DepthMesh {
	const Vec2s<R>&         x;
	const std::vector<int>& triangles;
	const std::vector<int>& freeEdges;
	const std::vector<int>& neighbours;
	const std::vector<int>& kinds;
	const std::vector<R>&   nodalDepths;

	bool complete() const
	{
		return 3 * freeEdges.size() == triangles.size() && neighbours.size() == 2 * x.size() && kinds.size() == x.size()
		        && nodalDepths.size() == x.size();
	}
};

// Outward unit normal R(e)/|e| of the boundary edge a -> b (body on its left), R(e) = (e_y, -e_x).
template <class R> Vec2<R> boundaryEdgeNormal(const Vec2<R>& a, const Vec2<R>& b)
{
	const Vec2<R> e = b - a;
	return Vec2<R>(e.y(), -e.x()) / e.norm();
}

// The depth description of element k at the current positions: its boundary nodes' normals from
// their neighbours (a line vertex: the normalised sum of its two edges' normals).
template <class R> DepthSpec<R> currentDepthSpec(const DepthMesh<R>& m, long k)
{
	DepthSpec<R> spec;
	for (int i = 0; i < 3; ++i) {
		const int v        = m.triangles[3 * k + i];
		spec.freeEdge[i]   = (m.freeEdges[k] >> i) & 1;
		spec.nodalDepth[i] = m.nodalDepths[v];
		const int kind     = m.kinds[v];
		if (kind == 0) continue;
		spec.boundaryNode[i] = true;
		spec.vertexKind[i]   = kind;
		const Vec2<R> nIn = boundaryEdgeNormal<R>(m.x[m.neighbours[2 * v]], m.x[v]), nOut = boundaryEdgeNormal<R>(m.x[v], m.x[m.neighbours[2 * v + 1]]);
		if (kind == DepthVertex::Line) {
			const Vec2<R> s    = nIn + nOut;
			spec.normals[i][0] = spec.normals[i][1] = s / s.norm();
		} else {
			spec.normals[i][0] = nIn;
			spec.normals[i][1] = nOut;
		}
	}
	return spec;
}

// -(d phi/dn . dn/dx) of element k's boundary normals (dphiDn: the kernel's dphiDnormal), as
// add(node, force). An edge normal n = R(e)/|e|, e = x_b - x_a, moves by dn = (I - n n^T) R(de)/|e|,
// so a term vec . n has the gradient z x w on b and -z x w on a, w = (I - n n^T) vec/|e|; a line
// vertex's n = s/|s|, s = n_in + n_out, passes (I - n n^T) vec/|s| to both edge normals.
template <class R, class Add> void addNormalChain(const DepthMesh<R>& m, long k, const std::array<std::array<Vec2<R>, 2>, 3>& dphiDn, Add add)
{
	const auto throughEdge = [&](int a, int b, const Vec2<R>& vec) {
		const Vec2<R> e = m.x[b] - m.x[a];
		const R       l = e.norm();
		const Vec2<R> n(e.y() / l, -e.x() / l);
		const Vec2<R> w = (vec - n * n.dot(vec)) / l;
		const Vec2<R> zw(-w.y(), w.x());
		add(b, Vec2<R>(-zw)); // force = -gradient
		add(a, zw);
	};
	for (int i = 0; i < 3; ++i) {
		const int v    = m.triangles[3 * k + i];
		const int kind = m.kinds[v];
		if (kind == 0) continue;
		if (dphiDn[i][0].isZero(0) && dphiDn[i][1].isZero(0)) continue; // normals unused (node on a free edge of the element)
		const int u = m.neighbours[2 * v], w = m.neighbours[2 * v + 1];
		if (kind == DepthVertex::Line) {
			const Vec2<R> s  = boundaryEdgeNormal<R>(m.x[u], m.x[v]) + boundaryEdgeNormal<R>(m.x[v], m.x[w]);
			const R       ls = s.norm();
			const Vec2<R> n  = s / ls;
			const Vec2<R> q  = (dphiDn[i][0] - n * n.dot(dphiDn[i][0])) / ls;
			throughEdge(u, v, q);
			throughEdge(v, w, q);
		} else {
			throughEdge(u, v, dphiDn[i][0]);
			throughEdge(v, w, dphiDn[i][1]);
		}
	}
}

// One element pair's depth contact (a of A the contactor, b of B): the forces on its six nodes
// (depth and shear), what the normal chains need, the shear history and the energies.
template <class R> struct DepthPairForces {
	Tri2<R>                               con, tar;      // forces on the contactor's and the target's nodes
	std::array<std::array<Vec2<R>, 2>, 3> dphiDnA, dphiDnB; // for addNormalChain of each element
	Vec2<R>                               depthOnA;      // the depth force on the contactor (the chains' share sums to zero)
	R                                     Fn = 0, Fs = 0; // the shear's cap force, and its force on the contactor along t
	R                                     phi = 0, shearEnergy = 0, slipWork = 0;
	bool                                  sliding = false;
};

// overlap: the pair's geometry (kernels/Overlap.hpp, S > 0), whose normal, tangent and contact
// point the shear takes; P = P_n/depthLength; the shear as ecShearUpdate (no shear on a pair with
// one element inside the other: no tangent).
template <class R>
DepthPairForces<R> depthPairForces(const DepthMesh<R>& A, long a, const DepthMesh<R>& B, long b, const OverlapRecord<R>& overlap, const Tri2<R>& va,
                                   const Tri2<R>& vb, R P, R Ps, R mu, R FsPrev, R dt)
{
	DepthPairForces<R> out;
	const auto r = depthContact<R>(cornerValues<R>(A.x, A.triangles, a), currentDepthSpec<R>(A, a), cornerValues<R>(B.x, B.triangles, b),
	                               currentDepthSpec<R>(B, b), P, R(0.5), R(0.5));
	out.depthOnA = Vec2<R>::Zero();
	for (int i = 0; i < 3; ++i) {
		out.con[i] = -r.dphiDxA[i];
		out.tar[i] = -r.dphiDxB[i];
		out.depthOnA += out.con[i];
	}
	out.dphiDnA    = r.dphiDnormalA;
	out.dphiDnB    = r.dphiDnormalB;
	out.phi        = r.phi;
	out.Fn         = overlap.contained ? R(0) : std::max(R(0), out.depthOnA.dot(overlap.normal));
	const auto sh  = ecShearUpdate<R>(overlap, va, vb, dt, Ps, mu, out.Fn, FsPrev);
	if (sh.Fs != 0) ecSpreadAtPoint<R>(overlap, Vec2<R>(sh.Fs * overlap.tangent), out.con, out.tar);
	out.Fs          = sh.Fs;
	out.shearEnergy = sh.energy;
	out.slipWork    = sh.slipWork;
	out.sliding     = sh.sliding;
	return out;
}

} // namespace fdem::arrays
