// The depth field g of one triangle of a body: the distance to the body's free boundary as a
// piecewise-affine function on the element, for the overlap-integrated depth potential
// (kernels/DepthContact.hpp; doc/notes/depth_potential.md, doc/depth_potential.md).
//
// Conventions:
//   X[0..2]: the triangle's current nodes, counter-clockwise; edge k runs X[k] -> X[k+1].
//   Features of the element (DepthSpec says which):
//     - a free edge k (an edge of the body boundary): its supporting line, moving with X[k] and
//       X[k+1]: g = n_k.(X[k] - x), n_k = R(e_k)/|e_k| the outward unit normal, R(a) = (a_y, -a_x);
//     - a boundary node i, by the caller's vertexKind (the caller knows the neighbours; normals[i][0]
//       is the outward unit normal of the boundary edge arriving at node i, normals[i][1] of the one
//       leaving it, for the kinds that use two):
//       Line (the notes' rule): if node i is not an endpoint of a free edge of this element, the line
//         through X[i] with normal n = normals[i][0] (the normalised sum of the adjacent free-edge
//         normals), g = n.(X[i] - x);
//       Reflex: likewise, but the larger of the two edge lines' distances, max over s of
//         n_s.(X[i] - x) (the distance is >= both near a reflex vertex; the averaged normal would be
//         wrong on both sides);
//       Corner (a convex corner): the lines through X[i] of both adjacent boundary edges, each unless
//         it is a free edge of this element (then it is already there, moving with its nodes), even
//         when node i is on a free edge of the element. The notes' rule misses the other edge's line
//         in an element that holds one edge of a corner and reaches past the corner's bisector
//         (measured: -1.1e-2 of a flat punch's force with such corner elements, tests);
//     g = the minimum over the features (a max inside a reflex feature). With no boundary node at
//     all: g = sum_j N_j(x) d_j, the affine interpolation of the caller's reference nodal depths d_j.
//   A convex vertex or a free edge gives g >= 0 on the element; a reflex vertex given as two lines
//   too (max < 0 only outside the body). No clamp is applied.
//   Pieces: g is written as a set of pieces, each an affine function alpha + beta.x on a convex
//   region (an intersection of half-planes c + w.x >= 0, unbounded, not clipped to the triangle);
//   the regions tile the plane and g is continuous across them. Pieces whose region misses the
//   triangle are dropped.
//   Parameters p (the 18 quantities g depends on): p[2i + c] = X[i]_c (i = 0..2, c = x, y), and
//   p[6 + 4i + 2s + c] = component c of normal s (0, 1) of node i. Every piece carries
//   d g / d p_k at fixed x, which is affine in x: dA[k] + dB[k].x.
//   Derivatives of the features (fixed x):
//     free edge k, tau(x) = (x - X[k]).e/|e|^2:  dg/dX[k] = (1 - tau) n,  dg/dX[k+1] = tau n;
//     vertex line:  dg/dX[i] = n,  dg/dn = X[i] - x;
//     interpolation:  dg/dX[m] = -N_m(x) grad g  (the material point at fixed x moves).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/PolygonClip.hpp"
#include "kernels/Types.hpp"
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace fdem {

namespace DepthVertex {
	constexpr int Line = 1, Reflex = 2, Corner = 3;
}

// What the caller knows about one triangle of a body (from the body's boundary).
template <class R> struct DepthSpec {
	std::array<bool, 3>                   freeEdge {};     // edge k (X[k] -> X[k+1]) is on the body boundary
	std::array<bool, 3>                   boundaryNode {}; // node i is on the body boundary
	std::array<int, 3>                    vertexKind {};   // DepthVertex::Line, Reflex or Corner (boundary nodes)
	std::array<std::array<Vec2<R>, 2>, 3> normals {};      // outward unit normals: [0] the averaged one (Line) or the arriving edge's, [1] the leaving edge's
	std::array<R, 3>                      nodalDepth {};   // reference depths, used when no node is on the boundary
};

constexpr int depthParams = 18; // 6 nodal coordinates + 3 nodes x 2 normals x 2 components

// An affine function alpha + beta.x and its derivatives (affine in x) with respect to the 18 parameters.
template <class R> struct DepthAffine {
	R                                     alpha = 0;
	Vec2<R>                               beta  = Vec2<R>::Zero();
	std::array<R, depthParams>            dA {};
	std::array<Vec2<R>, depthParams>      dB;
	DepthAffine()
	{
		for (auto& b : dB)
			b = Vec2<R>::Zero();
	}
	R operator()(const Vec2<R>& x) const { return alpha + beta.dot(x); }
};

template <class R> struct DepthPiece {
	static constexpr int          maxCuts = 8; // reflex choices (<= 3) + other features (<= 5)
	DepthAffine<R>                g;
	std::array<HalfPlane<R>, maxCuts> cut;
	int                           nCuts = 0;
};

template <class R> struct DepthField {
	// Features: <= 3 free edges + 2 lines per node, a free edge removing one line at each of its ends:
	// at most 6. Pieces: (choices of the reflex lines, <= 2^3) x features; with r reflex nodes at most
	// 3 - r other nodes, so at most 8 x 3, 4 x 4 (two reflex, one corner), 2 x 5, 1 x 6: 24.
	static constexpr int maxFeatures = 6, maxPieces = 24;
	// The features (a reflex vertex: two lines, combined by max).
	std::array<std::array<DepthAffine<R>, 2>, maxFeatures> feature;
	std::array<int, maxFeatures>                            featureLines {};
	int                                                     nFeatures = 0;
	bool                                                    interpolated = false; // no boundary node
	std::array<DepthPiece<R>, maxPieces>                    piece;
	int                                                     nPieces = 0;
	// g(x) from the features themselves (not from the pieces).
	R operator()(const Vec2<R>& x) const
	{
		using std::max;
		using std::min;
		R g = 0;
		for (int f = 0; f < nFeatures; ++f) {
			const R v = featureLines[f] == 2 ? max(feature[f][0](x), feature[f][1](x)) : feature[f][0](x);
			g         = f == 0 ? v : min(g, v);
		}
		return g;
	}
};

namespace detail {
	template <class R> DepthAffine<R> edgeLine(const Tri2<R>& X, int k)
	{
		DepthAffine<R> a;
		const int      k1 = (k + 1) % 3;
		const Vec2<R>  e  = X[k1] - X[k];
		const R        l2 = e.squaredNorm(), l = std::sqrt(l2);
		const Vec2<R>  n(e.y() / l, -e.x() / l);
		a.beta           = -n;
		a.alpha          = n.dot(X[k]);
		const R tau0     = X[k].dot(e) / l2; // tau(x) = x.e/l2 - tau0
		for (int c = 0; c < 2; ++c) {
			a.dA[2 * k + c]  = (1 + tau0) * n[c];
			a.dB[2 * k + c]  = -n[c] * e / l2;
			a.dA[2 * k1 + c] = -tau0 * n[c];
			a.dB[2 * k1 + c] = n[c] * e / l2;
		}
		return a;
	}
	template <class R> DepthAffine<R> vertexLine(const Tri2<R>& X, int i, int s, const Vec2<R>& n)
	{
		DepthAffine<R> a;
		a.beta  = -n;
		a.alpha = n.dot(X[i]);
		for (int c = 0; c < 2; ++c) {
			a.dA[2 * i + c]             = n[c];
			a.dA[6 + 4 * i + 2 * s + c] = X[i][c];
			a.dB[6 + 4 * i + 2 * s + c] = -Vec2<R>::Unit(c);
		}
		return a;
	}
	template <class R> DepthAffine<R> interpolation(const Tri2<R>& X, const std::array<R, 3>& d)
	{
		// N_j(x) = (b x c + x.R(b - c)) / 2A with b = X[j+1], c = X[j+2].
		DepthAffine<R>   a;
		const R          twoA = twiceSignedArea<R>(X[0], X[1], X[2]);
		std::array<R, 3> aN;
		Tri2<R>          bN;
		for (int j = 0; j < 3; ++j) {
			const Vec2<R>& b = X[(j + 1) % 3];
			const Vec2<R>& c = X[(j + 2) % 3];
			aN[j]            = cross2<R>(b, c) / twoA;
			bN[j]            = Vec2<R>(b.y() - c.y(), c.x() - b.x()) / twoA;
			a.alpha += d[j] * aN[j];
			a.beta += d[j] * bN[j];
		}
		for (int m = 0; m < 3; ++m)
			for (int c = 0; c < 2; ++c) {
				a.dA[2 * m + c] = -a.beta[c] * aN[m];
				a.dB[2 * m + c] = -a.beta[c] * bN[m];
			}
		return a;
	}
	// Restrict piece pc to the half-plane a - b >= 0 (where the affine a is the larger). The same
	// line with the roles swapped is the exact complement (a - b = -(b - a) in floating point), so
	// the pieces tile. Where a and b are the same function the half-plane would be the whole plane
	// on both sides: the tie goes to one side only (winsTies), and false means: drop the piece.
	template <class R> bool addCut(DepthPiece<R>& pc, const DepthAffine<R>& a, const DepthAffine<R>& b, bool winsTies)
	{
		const HalfPlane<R> h { a.alpha - b.alpha, Vec2<R>(a.beta - b.beta) };
		if (h.c == 0 && h.w.x() == 0 && h.w.y() == 0) return winsTies;
		pc.cut[pc.nCuts++] = h;
		return true;
	}
}

// The depth field of triangle X (counter-clockwise) described by spec.
template <class R> DepthField<R> buildDepthField(const Tri2<R>& X, const DepthSpec<R>& spec)
{
	DepthField<R>       F;
	std::array<bool, 3> covered {}, onBoundary {};
	for (int k = 0; k < 3; ++k)
		if (spec.freeEdge[k]) {
			F.feature[F.nFeatures][0] = detail::edgeLine<R>(X, k);
			F.featureLines[F.nFeatures++] = 1;
			covered[k] = covered[(k + 1) % 3] = true;
		}
	for (int i = 0; i < 3; ++i) {
		onBoundary[i] = spec.boundaryNode[i] || covered[i];
		if (!onBoundary[i]) continue;
		if (spec.vertexKind[i] == DepthVertex::Corner) {
			// arriving edge: element edge i-1 (X[i-1] -> X[i]); leaving edge: element edge i
			const bool have[2] = { spec.freeEdge[(i + 2) % 3], spec.freeEdge[i] };
			for (int s = 0; s < 2; ++s)
				if (!have[s]) {
					F.feature[F.nFeatures][0]     = detail::vertexLine<R>(X, i, s, spec.normals[i][s]);
					F.featureLines[F.nFeatures++] = 1;
				}
			continue;
		}
		if (covered[i]) continue;
		const int nl = spec.vertexKind[i] == DepthVertex::Reflex ? 2 : 1;
		for (int s = 0; s < nl; ++s)
			F.feature[F.nFeatures][s] = detail::vertexLine<R>(X, i, s, spec.normals[i][s]);
		F.featureLines[F.nFeatures++] = nl;
	}
	if (F.nFeatures == 0) {
		F.interpolated               = true;
		F.feature[0][0]              = detail::interpolation<R>(X, spec.nodalDepth);
		F.featureLines[0]            = 1;
		F.nFeatures                  = 1;
	}
	// The triangle, to drop the pieces that miss it.
	TaggedPolygon<R> tri;
	for (int i = 0; i < 3; ++i)
		tri.v[i] = X[i];
	tri.n = 3;
	// Every choice of one line per reflex feature (its region: that line the larger), then the
	// minimum over the chosen lines split by the half-planes where each is the smallest.
	const int nf      = F.nFeatures;
	int       choices = 1;
	for (int f = 0; f < nf; ++f)
		choices *= F.featureLines[f];
	for (int ch = 0; ch < choices; ++ch) {
		std::array<int, DepthField<R>::maxFeatures> sel {};
		DepthPiece<R>                               base;
		bool                                        empty = false;
		for (int f = 0, rest = ch; f < nf; ++f) {
			sel[f] = rest % F.featureLines[f];
			rest /= F.featureLines[f];
			if (F.featureLines[f] == 2 && !detail::addCut<R>(base, F.feature[f][sel[f]], F.feature[f][1 - sel[f]], sel[f] == 0)) empty = true;
		}
		for (int p = 0; p < nf && !empty; ++p) {
			DepthPiece<R> pc = base;
			pc.g             = F.feature[p][sel[p]];
			bool drop        = false;
			for (int q = 0; q < nf && !drop; ++q)
				if (q != p) drop = !detail::addCut<R>(pc, F.feature[q][sel[q]], pc.g, p < q);
			if (drop) continue;
			TaggedPolygon<R> t = tri;
			for (int c = 0; c < pc.nCuts && t.n > 0; ++c)
				t = clipByHalfPlane(t, pc.cut[c], std::int16_t(-1));
			if (pc.nCuts > 0 && !(areaMoment(t).S > 0)) continue;
			assert(F.nPieces < DepthField<R>::maxPieces);
			F.piece[F.nPieces++] = pc;
		}
	}
	return F;
}

} // namespace fdem
