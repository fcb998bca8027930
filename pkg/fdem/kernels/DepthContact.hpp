// The overlap-integrated depth potential of one element pair and its exact gradient
// (doc/notes/depth_potential.md; derivation in doc/depth_potential.md):
//
//   phi_ab = P * integral over Omega_ab of [w_a g_a(x) + w_b g_b(x)] dA,  Omega_ab = T_a ∩ T_b,
//
// g_a, g_b the depth fields of kernels/DepthField.hpp. The symmetric form w_a = w_b = 1/2 is the
// project's choice: phi is then the same whichever triangle the collider makes the contactor
// (tested), and both bodies' free boundaries enter; the one-sided form (w_a = 0, w_b = 1: the
// target's depth only) gives a flat punch exactly P delta L, but needs a rule for which body is
// the target. Both are this one kernel.
//
// Conventions:
//   Triangles counter-clockwise; a is the contactor of Overlap.hpp's polygon, b the target. The
//   overlap is computed relative to Xb[0], the integrals relative to the overlap's centroid (a
//   translation of the pair changes only the rounding of the inputs). R(a) = (a_y, -a_x).
//   Evaluation: the overlap polygon (Overlap.hpp, with its edge tags) is split by the half-planes
//   of every pair of pieces (piece of g_a) x (piece of g_b); on each part both g are affine, so
//   the integral of alpha + beta.x is alpha S + beta.M exactly (PolygonClip.hpp).
//   Gradient (Reynolds transport; internal piece boundaries cancel because g is continuous):
//     d phi / d p = P [ integral over the boundary of Omega moved by p of (w_a g_a + w_b g_b) V.n ds
//                       + integral over Omega of (w_a dg_a/dp + w_b dg_b/dp) dA ]
//   - moving node m of the edge of T_a (or T_b) that an overlap edge lies on moves the point y of
//     that edge by N_m(y) (linear along the edge), so the first term is R(p1 - p0) times the mean
//     of (w_a g_a + w_b g_b) N_m over the segment, exact by Simpson's rule (the product is
//     quadratic) on each part of the split polygon;
//   - the second term is dA S + dB.M per part, dA + dB.x being dg/dp at fixed x (DepthField.hpp).
//   The gradient is with respect to the 6 nodal coordinates of each triangle and the components of
//   the vertex normals of DepthSpec (dphiDnormal). The kernel treats the normals as given; if the
//   caller computes a normal from neighbouring nodes (n = normalised sum of the adjacent free-edge
//   normals), it must add dphi/dn . dn/dx to those nodes, which may lie outside the pair (one
//   ring). Normals fixed in the body frame (a rigid body) need nothing beyond the rotation of n.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/DepthField.hpp"
#include "kernels/Overlap.hpp"
#include "kernels/PolygonClip.hpp"

namespace fdem {

template <class R> struct DepthContactResult {
	R                                     phi   = 0; // P (w_a Ia + w_b Ib)
	R                                     Ia    = 0; // integral of g_a over the overlap
	R                                     Ib    = 0; // integral of g_b over the overlap
	R                                     area  = 0; // S of the overlap
	bool                                  contained = false;
	Tri2<R>                               dphiDxA, dphiDxB;           // d phi / d nodal coordinates
	std::array<std::array<Vec2<R>, 2>, 3> dphiDnormalA, dphiDnormalB; // d phi / d (normal s of node i)
	int                                   nParts = 0;                 // parts of the split polygon with S > 0
	int                                   nVertices = 0;              // their vertices, all together (a change marks a kink of phi)
};

template <class R>
DepthContactResult<R> depthContact(const Tri2<R>& XaAbs, const DepthSpec<R>& specA, const Tri2<R>& XbAbs, const DepthSpec<R>& specB, R P, R wa, R wb)
{
	DepthContactResult<R> out;
	const Vec2<R>         zero = Vec2<R>::Zero();
	for (int i = 0; i < 3; ++i) {
		out.dphiDxA[i] = out.dphiDxB[i] = zero;
		for (int s = 0; s < 2; ++s)
			out.dphiDnormalA[i][s] = out.dphiDnormalB[i][s] = zero;
	}
	const Vec2<R> o = XbAbs[0];
	Tri2<R>       Xa, Xb;
	for (int i = 0; i < 3; ++i) {
		Xa[i] = XaAbs[i] - o;
		Xb[i] = XbAbs[i] - o;
	}
	const OverlapGeometry<R> g = triangleOverlap<R>(Xa, Xb);
	if (!(g.area > 0)) return out;
	out.area      = g.area;
	out.contained = g.contained;

	// From here on the origin is the overlap's centroid: the integrals of dg/dp = dA + dB.x are then
	// dA S + dB.M with M ~ 0, i.e. dg/dp at the centroid times S, instead of the difference of two
	// terms that grow with the distance of the overlap from Xb[0] (divided by an edge length).
	const Vec2<R> cen = g.centroid;
	for (int i = 0; i < 3; ++i) {
		Xa[i] -= cen;
		Xb[i] -= cen;
	}
	// Tags: 0..2 edge k of a, 3..5 edge k of b, -1 a cut between pieces.
	TaggedPolygon<R> poly;
	for (int i = 0; i < g.polygon.n; ++i) {
		poly.v[i]   = g.polygon.v[i] - cen;
		poly.tag[i] = std::int16_t(g.polygon.tag[i].onContactor ? g.polygon.tag[i].edge : 3 + g.polygon.tag[i].edge);
	}
	poly.n = g.polygon.n;

	const DepthField<R> Fa = buildDepthField<R>(Xa, specA);
	const DepthField<R> Fb = buildDepthField<R>(Xb, specB);
	std::array<R, depthParams> dA {}, dB {};  // interior terms of Ia and Ib
	std::array<Vec2<R>, 3>     bA, bB;        // boundary terms on the nodes of a and b
	for (int i = 0; i < 3; ++i)
		bA[i] = bB[i] = zero;

	for (int pa = 0; pa < Fa.nPieces; ++pa) {
		const DepthPiece<R>& A = Fa.piece[pa];
		TaggedPolygon<R>     sa = poly;
		for (int c = 0; c < A.nCuts && sa.n > 0; ++c)
			sa = clipByHalfPlane(sa, A.cut[c], std::int16_t(-1));
		if (sa.n < 3) continue;
		for (int pb = 0; pb < Fb.nPieces; ++pb) {
			const DepthPiece<R>& B = Fb.piece[pb];
			TaggedPolygon<R>     s = sa;
			for (int c = 0; c < B.nCuts && s.n > 0; ++c)
				s = clipByHalfPlane(s, B.cut[c], std::int16_t(-1));
			if (s.n < 3) continue;
			const AreaMoment<R> am = areaMoment(s);
			if (!(am.S > 0)) continue;
			++out.nParts;
			out.nVertices += s.n;
			out.Ia += A.g.alpha * am.S + A.g.beta.dot(am.M);
			out.Ib += B.g.alpha * am.S + B.g.beta.dot(am.M);
			for (int k = 0; k < depthParams; ++k) {
				dA[k] += A.g.dA[k] * am.S + A.g.dB[k].dot(am.M);
				dB[k] += B.g.dA[k] * am.S + B.g.dB[k].dot(am.M);
			}
			// Boundary term on the parts of the overlap's own edges.
			for (int i = 0; i < s.n; ++i) {
				if (s.tag[i] < 0) continue;
				const Vec2<R>& p0 = s.v[i];
				const Vec2<R>& p1 = s.v[(i + 1) % s.n];
				const Vec2<R>  pm = (p0 + p1) / 2;
				const Vec2<R>  bn(p1.y() - p0.y(), p0.x() - p1.x());
				const bool     onA = s.tag[i] < 3;
				const int      k = s.tag[i] % 3, k1 = (k + 1) % 3;
				const Tri2<R>& X = onA ? Xa : Xb;
				const Vec2<R>  e = X[k1] - X[k];
				const R        l2 = e.squaredNorm();
				auto G = [&](const Vec2<R>& y) { return wa * A.g(y) + wb * B.g(y); };
				auto tau = [&](const Vec2<R>& y) { return (y - X[k]).dot(e) / l2; };
				const R g0 = G(p0), gm = G(pm), g1 = G(p1);
				const R t0 = tau(p0), tm = tau(pm), t1 = tau(p1);
				const R iTau = (g0 * t0 + 4 * gm * tm + g1 * t1) / 6; // mean of G tau
				const R iG   = (g0 + 4 * gm + g1) / 6;                  // mean of G
				auto&   b    = onA ? bA : bB;
				b[k] += (iG - iTau) * bn;
				b[k1] += iTau * bn;
			}
		}
	}
	out.phi = P * (wa * out.Ia + wb * out.Ib);
	for (int i = 0; i < 3; ++i) {
		for (int c = 0; c < 2; ++c) {
			out.dphiDxA[i][c] = P * (wa * dA[2 * i + c] + bA[i][c]);
			out.dphiDxB[i][c] = P * (wb * dB[2 * i + c] + bB[i][c]);
		}
		for (int s = 0; s < 2; ++s)
			for (int c = 0; c < 2; ++c) {
				out.dphiDnormalA[i][s][c] = P * wa * dA[6 + 4 * i + 2 * s + c];
				out.dphiDnormalB[i][s][c] = P * wb * dB[6 + 4 * i + 2 * s + c];
			}
	}
	return out;
}

} // namespace fdem
