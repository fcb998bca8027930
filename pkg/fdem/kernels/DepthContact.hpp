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
//   Triangles counter-clockwise. The pair is evaluated in a canonical order (depthContact below),
//   in which a is the contactor of Overlap.hpp's polygon and b the target; the overlap is computed
//   relative to Xb[0], the integrals relative to the overlap's centroid (a translation of the pair
//   changes only the rounding of the inputs). R(a) = (a_y, -a_x).
//   Evaluation: the overlap polygon (Overlap.hpp, with its edge tags) is split by the half-planes
//   of every pair of pieces (piece of g_a) x (piece of g_b); on each part both g are affine, so
//   the integral of alpha + beta.x is alpha S + beta.M exactly (PolygonClip.hpp).
//   Gradient (Reynolds transport; internal piece boundaries cancel because g is continuous):
//     d phi / d p = P [ integral over the boundary of Omega moved by p of (w_a g_a + w_b g_b) V.n ds
//                       + integral over Omega of (w_a dg_a/dp + w_b dg_b/dp) dA ]
//   - moving node m of the edge of T_a (or T_b) that an overlap edge lies on moves the point y of
//     that edge by N_m(y) (linear along the edge), so the first term is R(p1 - p0) times the mean
//     of (w_a g_a + w_b g_b) N_m over the segment, exact by Simpson's rule (the product is
//     quadratic) on each stretch of the overlap edge between the crossings of two lines of one
//     field (where g may change slope), with g from the features themselves;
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
#include <algorithm>
#include <tuple>

namespace fdem {

namespace detail {
	// 0, 1 and the parameters t in (0, 1) of segment p0 -> p1 where two lines of field Fa or of Fb
	// cross, sorted: g_a and g_b are affine between consecutive ones (a superset of their kinks).
	template <class R> struct Kinks {
		static constexpr int lines = 2 * DepthField<R>::maxFeatures, capacity = 2 + lines * (lines - 1);
		std::array<R, capacity> t;
		int                     n = 0;
	};
	template <class R> Kinks<R> kinksAlong(const DepthField<R>& Fa, const DepthField<R>& Fb, const Vec2<R>& p0, const Vec2<R>& p1)
	{
		Kinks<R> k;
		k.t[k.n++] = 0;
		for (const DepthField<R>* F : { &Fa, &Fb }) {
			std::array<R, Kinks<R>::lines> v0, v1; // each line's value at p0 and p1
			int                            m = 0;
			for (int f = 0; f < F->nFeatures; ++f)
				for (int s = 0; s < F->featureLines[f]; ++s, ++m) {
					v0[m] = F->feature[f][s](p0);
					v1[m] = F->feature[f][s](p1);
				}
			for (int i = 0; i < m; ++i)
				for (int j = i + 1; j < m; ++j) {
					const R d0 = v0[i] - v0[j], d1 = v1[i] - v1[j];
					if ((d0 > 0 && d1 < 0) || (d0 < 0 && d1 > 0)) k.t[k.n++] = d0 / (d0 - d1);
				}
		}
		k.t[k.n++] = 1;
		std::sort(k.t.begin() + 1, k.t.begin() + k.n - 1);
		return k;
	}
}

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

namespace detail {
	// Whether (X, spec, w) comes before (Y, specY, wY) in the kernel's canonical order of a pair:
	// lexicographic in the coordinates, then the normals, the nodal depths, the flags and the weight.
	template <class R> bool comesFirst(const Tri2<R>& X, const DepthSpec<R>& s, R w, const Tri2<R>& Y, const DepthSpec<R>& t, R v)
	{
		std::array<R, 6 + 12 + 3 + 1> x, y;
		int                           n = 0;
		for (int i = 0; i < 3; ++i)
			for (int c = 0; c < 2; ++c, ++n) {
				x[n] = X[i][c];
				y[n] = Y[i][c];
			}
		for (int i = 0; i < 3; ++i)
			for (int k = 0; k < 2; ++k)
				for (int c = 0; c < 2; ++c, ++n) {
					x[n] = s.normals[i][k][c];
					y[n] = t.normals[i][k][c];
				}
		for (int i = 0; i < 3; ++i, ++n) {
			x[n] = s.nodalDepth[i];
			y[n] = t.nodalDepth[i];
		}
		x[n] = w;
		y[n] = v;
		if (x != y) return x < y;
		return std::tie(s.freeEdge, s.boundaryNode, s.vertexKind) < std::tie(t.freeEdge, t.boundaryNode, t.vertexKind);
	}

	template <class R>
	DepthContactResult<R> depthContactInOrder(const Tri2<R>& XaAbs, const DepthSpec<R>& specA, const Tri2<R>& XbAbs, const DepthSpec<R>& specB, R P, R wa, R wb);
}

// The kernel evaluates a pair in one canonical order (detail::comesFirst), so that swapping the
// roles of a and b (with their weights) swaps the results bit for bit: the clipping, its origin
// and the order of the sums depend on the order, by rounding, and where an edge of one triangle
// lies on an edge line of the other the one-sided derivative the tags pick would too.
template <class R>
DepthContactResult<R> depthContact(const Tri2<R>& Xa, const DepthSpec<R>& specA, const Tri2<R>& Xb, const DepthSpec<R>& specB, R P, R wa, R wb)
{
	if (!detail::comesFirst(Xb, specB, wb, Xa, specA, wa)) return detail::depthContactInOrder(Xa, specA, Xb, specB, P, wa, wb);
	DepthContactResult<R> r = detail::depthContactInOrder(Xb, specB, Xa, specA, P, wb, wa);
	std::swap(r.Ia, r.Ib);
	std::swap(r.dphiDxA, r.dphiDxB);
	std::swap(r.dphiDnormalA, r.dphiDnormalB);
	return r;
}

template <class R>
DepthContactResult<R> detail::depthContactInOrder(const Tri2<R>& XaAbs, const DepthSpec<R>& specA, const Tri2<R>& XbAbs, const DepthSpec<R>& specB, R P, R wa, R wb)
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
		}
	}
	// Boundary term on the overlap's own edges, each split where g_a or g_b changes slope along it.
	// Not on the parts of the split polygon: a cut along an overlap edge (the bisector of a right-angled
	// corner element is its diagonal) leaves that edge to a part of zero area, whose term was lost
	// with it (a one-sided force of the whole gradient's size at first touch, tests).
	auto G = [&](const Vec2<R>& y) { return wa * Fa(y) + wb * Fb(y); };
	for (int i = 0; i < poly.n; ++i) {
		const Vec2<R>& p0 = poly.v[i];
		const Vec2<R>& p1 = poly.v[(i + 1) % poly.n];
		const bool     onA = poly.tag[i] < 3;
		const int      k = poly.tag[i] % 3, k1 = (k + 1) % 3;
		const Tri2<R>& X = onA ? Xa : Xb;
		const Vec2<R>  e = X[k1] - X[k];
		const R        l2 = e.squaredNorm();
		auto tau = [&](const Vec2<R>& y) { return (y - X[k]).dot(e) / l2; };
		const detail::Kinks<R> t = detail::kinksAlong<R>(Fa, Fb, p0, p1);
		R iG = 0, iTau = 0; // means over the edge of G and of G tau (Simpson: exact on each linear stretch)
		for (int j = 0; j + 1 < t.n; ++j) {
			const R       h = t.t[j + 1] - t.t[j];
			const Vec2<R> y0 = p0 + t.t[j] * (p1 - p0), y1 = p0 + t.t[j + 1] * (p1 - p0), ym = (y0 + y1) / 2;
			const R       g0 = G(y0), gm = G(ym), g1 = G(y1);
			iG += h * (g0 + 4 * gm + g1) / 6;
			iTau += h * (g0 * tau(y0) + 4 * gm * tau(ym) + g1 * tau(y1)) / 6;
		}
		const Vec2<R> bn(p1.y() - p0.y(), p0.x() - p1.x());
		auto&         b = onA ? bA : bB;
		b[k] += (iG - iTau) * bn;
		b[k1] += iTau * bn;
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
