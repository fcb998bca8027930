// Overlap geometry of a contactor triangle C and a target triangle T (both counter-clockwise) for
// the energy-conserving contact of Cai et al. (2023), Eqs. 13-25; derivations and checked numbers
// in doc/notes/algorithms.md, part A.
//
// Conventions (all derived in notes A2):
//   R(a) = (a_y, -a_x): outward normal x length of a CCW edge vector a; zhat x a = (-a_y, a_x).
//   grad  = d S / d(translation of C) = sum over c-edges of b n = sum over c-runs of R(H_k - G_k);
//           the gradient with respect to a translation of T is -grad.
//   r     = -grad/|grad|: direction of the normal force on C (T gets the opposite).
//   t     = (r_y, -r_x): for one run this is (H - G)/|GH|, the paper's "line GH" of Eq. 29.
//   dS/dtheta: rate of change of S when C alone rotates counter-clockwise about a point x0,
//           = sum_k (|G_k - x0|^2 - |H_k - x0|^2)/2.
// All arithmetic is done relative to the local origin T[0], so a translation of the pair changes
// nothing but the rounding of the inputs themselves.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace fdem {

// The boundary an overlap edge lies on: a piece of contactor edge k (C[k] -> C[k+1]), or a piece
// created on the clip line of target edge j (T[j] -> T[j+1]). No default values: the clip sets the
// tag of every vertex it writes (initialising a polygon's nine tags for every pair cost a few % of
// the contact pass).
struct OverlapEdgeTag {
	bool         onContactor;
	std::uint8_t edge;
};

template <class R> struct OverlapPolygon {
	// Each clip adds at most one vertex per in->out crossing, i.e. floor(n/2): 3 -> 4 -> 6 -> 9
	// whatever the rounding, so this capacity can never overflow.
	static constexpr int                 capacity = 9;
	std::array<Vec2<R>, capacity>        v;       // vertices, CCW; edge i runs from v[i] to v[(i+1) % n]
	std::array<OverlapEdgeTag, capacity> tag;     // what edge i lies on
	int                                  n = 0;
};

// What a force law reads of a pair's overlap: all a contact keeps from one step's geometry to its
// law (232 of the 576 bytes of the whole OverlapGeometry below, in double).
template <class R> struct OverlapRecord {
	R                area = 0;      // S
	Vec2<R>          grad;          // grad_{x_C} S
	R                gradNorm = 0;
	Vec2<R>          normal;        // r (zero when grad = 0)
	Vec2<R>          tangent;       // t (zero when grad = 0)
	Vec2<R>          point;         // contact point P
	int              nRuns     = 0;     // maximal chains of consecutive c-edges
	bool             contained = false; // S > 0 with no crossing: one triangle inside the other, grad = 0
	std::array<R, 3> Ncon {}, Ntar {};  // barycentric coordinates of P in C and in T
	Tri2<R>          dSdxCon, dSdxTar;  // exact dS/dx of the six nodes (they sum to zero); set where asked (triangleOverlap)
	bool             touching() const { return area > 0; }
};

// The whole result of triangleOverlap: the record plus the clipped polygon and every run.
template <class R> struct OverlapGeometry : OverlapRecord<R> {
	static constexpr int maxRuns = 4; // a run needs a c-edge and a t-edge: at most 9/2
	OverlapPolygon<R>    polygon;     // absolute coordinates
	Vec2<R>              origin;      // local origin of the arithmetic (T[0])
	Vec2<R>              centroid;    // of S (origin when S = 0); this, the polygon and G, H set where asked
	std::array<Vec2<R>, maxRuns> G, H; // ends of run k, G_k -> H_k in CCW order along the boundary of S
	int                  nIntersections = 0; // crossings of the two boundaries (= 2 nRuns)
	R                    dSdThetaOrigin = 0; // dS/dtheta about `origin`
};

// Barycentric coordinates (linear shape functions) of p in triangle X; exact for any p (also
// outside). The largest one is taken as 1 minus the other two, so they sum to 1 to rounding
// whatever the shape: forces spread with them then balance to rounding even on a sliver.
// The three cases are written out: storing N[k] at a computed index, then copying the array,
// stalled the copy on that store (3 % of the contact pass).
template <class R> std::array<R, 3> barycentric(const Tri2<R>& X, const Vec2<R>& p)
{
	using std::abs;
	const R twoA = twiceSignedArea<R>(X[0], X[1], X[2]);
	const R n0 = twiceSignedArea<R>(p, X[1], X[2]) / twoA, n1 = twiceSignedArea<R>(X[0], p, X[2]) / twoA, n2 = twiceSignedArea<R>(X[0], X[1], p) / twoA;
	const bool first = !(abs(n1) > abs(n0)); // the largest: n0 unless n1 is larger, then n2 if larger still
	const R    kept  = first ? abs(n0) : abs(n1);
	if (abs(n2) > kept) return { n0, n1, 1 - n0 - n1 };
	if (first) return { 1 - n1 - n2, n1, n2 };
	return { n0, 1 - n2 - n0, n2 };
}

namespace detail {
	template <class R> Vec2<R> perpR(const Vec2<R>& a) { return Vec2<R>(a.y(), -a.x()); }
	template <class R> R       maxEdge(const Tri2<R>& X)
	{
		using std::max;
		return max(max((X[1] - X[0]).norm(), (X[2] - X[1]).norm()), (X[0] - X[2]).norm());
	}
	// dS/dtheta of C rotating about x0: sum over the contactor edges of (|p0 - x0|^2 - |p1 - x0|^2)/2,
	// which telescopes to the run ends (notes A2).
	template <class R> R dSdThetaAbout(const OverlapPolygon<R>& p, const Vec2<R>& x0)
	{
		R s = 0;
		for (int i = 0; i < p.n; ++i)
			if (p.tag[i].onContactor) s += ((p.v[i] - x0).squaredNorm() - (p.v[(i + 1) % p.n] - x0).squaredNorm()) / 2;
		return s;
	}
}

// Sutherland-Hodgman clip of C by the three edge lines of T, with the edge tags of notes A1. The
// inside test is s >= -eps (s: signed distance to the line), so a vertex lying on a target edge
// up to rounding does not spawn a spurious pair of crossings. A contactor edge lying on a target
// edge line (within eps) therefore stays a contactor edge. S is only one-sided differentiable
// there; this side is the right one when the target body continues across that line (a block
// whose side is aligned with an inner mesh line of the body below it), the other side would be
// right when the contactor body continues instead, which a single pair cannot know.
// No vertex is removed here: dropping a short edge moves the boundary and changes S by up to
// (its length) x (the length of its neighbour), a first-order jump; triangleOverlap ignores short
// edges only where they would change the topology (the runs).
template <class R> OverlapPolygon<R> clipTriangles(const Tri2<R>& C, const Tri2<R>& T, R eps)
{
	OverlapPolygon<R> a, b;
	for (int k = 0; k < 3; ++k) {
		a.v[k]   = C[k];
		a.tag[k] = { true, std::uint8_t(k) };
	}
	a.n = 3;
	OverlapPolygon<R>* in  = &a;
	OverlapPolygon<R>* out = &b;
	for (int j = 0; j < 3 && in->n > 0; ++j) {
		const Vec2<R>& o   = T[j];
		const Vec2<R>  e   = T[(j + 1) % 3] - o;
		const R        len = e.norm();
		// Signed distance x |e|: positive on the inner (left) side of the CCW target edge.
		std::array<R, OverlapPolygon<R>::capacity> s;
		for (int i = 0; i < in->n; ++i)
			s[i] = cross2<R>(e, in->v[i] - o);
		const R band = eps * len;
		out->n       = 0;
		for (int i = 0; i < in->n; ++i) {
			const int      q   = (i + 1) % in->n;
			const R        sP  = s[i], sQ = s[q];
			const bool     inP = sP >= -band, inQ = sQ >= -band;
			const Vec2<R>& P   = in->v[i];
			const Vec2<R>& Q   = in->v[q];
			// Where the edge meets the line itself (Eqs. 24-25); clamped because a vertex inside
			// the tolerance band can sit on the wrong side of the exact line.
			auto crossing = [&]() {
				R f = sP / (sP - sQ);
				f   = f < 0 ? R(0) : (f > 1 ? R(1) : f);
				return Vec2<R>(P + f * (Q - P));
			};
			if (inP) {
				out->v[out->n]   = P;
				out->tag[out->n] = in->tag[i];
				++out->n;
				if (!inQ) {
					out->v[out->n]   = crossing();
					out->tag[out->n] = { false, std::uint8_t(j) };
					++out->n;
				}
			} else if (inQ) {
				out->v[out->n]   = crossing();
				out->tag[out->n] = in->tag[i];
				++out->n;
			}
		}
		std::swap(in, out);
	}
	return *in;
}

// Full overlap geometry of contactor C and target T (absolute coordinates, both CCW). Besides the
// record's area, gradient, frame, contact point and shape functions it computes, where asked:
//   nodalDerivatives: dSdxCon, dSdxTar (the variational distribution's normal forces);
//   wholeGeometry: the polygon, the runs' ends G, H and the centroid (absolute) and dSdThetaOrigin
//   (the bindings' and the notes' checks).
// What is left out is not set (the polygon stays empty, n = 0; the derivatives, runs and centroid
// undefined), the rest is the same bit for bit: setting them for every pair cost a few % of the
// contact pass. A contact law asks only for what it reads (FDemMeshContact).
template <class R, bool nodalDerivatives = true, bool wholeGeometry = true> OverlapGeometry<R> triangleOverlap(const Tri2<R>& Cabs, const Tri2<R>& Tabs)
{
	using std::max;
	OverlapGeometry<R> g;
	g.origin = Tabs[0];
	const Vec2<R> zero = Vec2<R>::Zero();
	g.point = g.origin;
	g.grad = g.normal = g.tangent = zero;
	if (nodalDerivatives)
		for (int i = 0; i < 3; ++i)
			g.dSdxCon[i] = g.dSdxTar[i] = zero;
	if (wholeGeometry) {
		g.centroid = g.origin;
		for (int k = 0; k < OverlapGeometry<R>::maxRuns; ++k)
			g.G[k] = g.H[k] = g.origin;
	}

	Tri2<R> C, T;
	for (int i = 0; i < 3; ++i) {
		C[i] = Cabs[i] - g.origin;
		T[i] = Tabs[i] - g.origin;
	}
	// A flat or inverted triangle has no inside: no contact (the shape functions of P would divide
	// by its zero area). A scene never gets here with one, FDemMeshStep stops at an inversion.
	if (!(twiceSignedArea<R>(C[0], C[1], C[2]) > 0) || !(twiceSignedArea<R>(T[0], T[1], T[2]) > 0)) {
		g.polygon.n = 0;
		return g;
	}
	const R scale = max(detail::maxEdge(C), detail::maxEdge(T));
	const R ulp   = std::numeric_limits<R>::epsilon() * scale;
	// Inside band of the clip: the rounding of s, no more. A vertex kept inside the band while it
	// is outside by d adds about d x (length of the next target edge) to S, a first-order jump,
	// so a wide band would cost accuracy; topology is protected by `tol` below instead.
	OverlapPolygon<R> poly = clipTriangles<R>(C, T, R(16) * ulp);
	const R           tol  = R(1e4) * ulp; // shortest edge that counts for the runs (~2e-12 of the size)
	const int         n    = poly.n;

	const FanSums<R> fan  = fanSums<R>(poly.v, n);
	const R          twoS = fan.twoS;
	if (!(twoS > 0)) { // empty, or collapsed onto a line: no contact at all
		g.polygon.n = 0;
		return g;
	}
	g.area = twoS / 2;
	const Vec2<R> cen = poly.v[0] + fan.m / (3 * twoS);

	// c-runs: maximal chains of consecutive contactor edges, from G (where the chain enters T) to
	// H (where it leaves). Edges shorter than tol neither start nor split a run: a vertex a hair
	// outside a target edge must not turn one contact into two.
	std::array<int, OverlapPolygon<R>::capacity> sig; // indices of the edges longer than tol
	int                                          m = 0;
	for (int i = 0; i < n; ++i)
		if ((poly.v[(i + 1) % n] - poly.v[i]).squaredNorm() > tol * tol) sig[m++] = i;
	std::array<Vec2<R>, OverlapGeometry<R>::maxRuns> Gr, Hr;
	int                                              nRuns = 0;
	for (int p = 0; p < m; ++p) {
		if (!poly.tag[sig[p]].onContactor || poly.tag[sig[(p + m - 1) % m]].onContactor) continue;
		int q = p, last = sig[p];
		while (poly.tag[sig[q]].onContactor) {
			last = sig[q];
			q    = (q + 1) % m;
		}
		if (nRuns < OverlapGeometry<R>::maxRuns) { // always: a run needs a c-edge and a t-edge
			Gr[nRuns] = poly.v[sig[p]];
			Hr[nRuns] = poly.v[(last + 1) % n];
			++nRuns;
		}
	}
	if (nRuns == 0 && g.area <= tol * scale) { // a round-off sliver (e.g. where two corners meet): no contact
		g.area      = 0;
		if (wholeGeometry) g.centroid = g.origin;
		g.polygon.n = 0;
		return g;
	}
	g.nRuns          = nRuns;
	g.nIntersections = 2 * nRuns;
	g.contained      = nRuns == 0; // a real containment: S is a whole triangle, far above tol x scale
	// grad S = sum of b n over the contactor edges (notes A2), all of them, so that it is the exact
	// derivative of the S computed here and equals the sum of dSdxCon. Per run it telescopes to
	// R(H - G) up to the short edges ignored above.
	Vec2<R> grad = zero;
	if (!g.contained)
		for (int i = 0; i < n; ++i)
			if (poly.tag[i].onContactor) grad += detail::perpR<R>(poly.v[(i + 1) % n] - poly.v[i]);
	const R gn = grad.norm();
	g.grad     = grad;
	g.gradNorm = gn;
	if (wholeGeometry && !g.contained) g.dSdThetaOrigin = detail::dSdThetaAbout<R>(poly, zero);

	// Contact point: Eq. 17, x_P = x0 + (dS/dtheta(x0)/|grad|) zhat x r + lambda r, the line of
	// action of the force fixed by the moment (the phi' cancels). One run: x0 = midpoint of GH,
	// where dS/dtheta vanishes, so P is that midpoint (notes A2; the correction only absorbs the
	// short edges ignored in the runs). Several runs: x0 = centroid of S and lambda = 0, i.e. the
	// projection of the centroid onto the line (notes A4).
	Vec2<R> P = cen;
	if (gn > 0) {
		g.normal         = -grad / gn;
		g.tangent        = Vec2<R>(g.normal.y(), -g.normal.x());
		const Vec2<R> x0 = nRuns == 1 ? Vec2<R>((Gr[0] + Hr[0]) / 2) : cen;
		const Vec2<R> zr(-g.normal.y(), g.normal.x());
		P = x0 + (detail::dSdThetaAbout<R>(poly, x0) / gn) * zr;
	}
	g.Ncon = barycentric<R>(C, P);
	g.Ntar = barycentric<R>(T, P);

	// Exact nodal derivatives (notes A6): moving node a of an edge moves the point y of the edge
	// by N_a(y) delta, so a piece of that edge inside the other triangle contributes b n N_a(mid).
	// Contactor pieces change S with their own outward normal, target pieces likewise.
	for (int i = 0; nodalDerivatives && i < n; ++i) {
		const Vec2<R>& p0  = poly.v[i];
		const Vec2<R>& p1  = poly.v[(i + 1) % n];
		const Vec2<R>  bn  = detail::perpR<R>(p1 - p0);
		const Vec2<R>  mid = (p0 + p1) / 2;
		const int      k   = poly.tag[i].edge;
		const Tri2<R>& X   = poly.tag[i].onContactor ? C : T;
		Tri2<R>&       dS  = poly.tag[i].onContactor ? g.dSdxCon : g.dSdxTar;
		const Vec2<R>  e   = X[(k + 1) % 3] - X[k];
		const R        tau = (mid - X[k]).dot(e) / e.squaredNorm();
		dS[k] += (1 - tau) * bn;
		dS[(k + 1) % 3] += tau * bn;
	}

	g.point = P + g.origin;
	if (!wholeGeometry) return g;
	g.polygon = poly;
	for (int i = 0; i < n; ++i)
		g.polygon.v[i] += g.origin;
	for (int k = 0; k < nRuns && k < OverlapGeometry<R>::maxRuns; ++k) {
		g.G[k] = Gr[k] + g.origin;
		g.H[k] = Hr[k] + g.origin;
	}
	g.centroid = cen + g.origin;
	return g;
}

// Pre-test of a pair that is not in contact yet: true only when an edge line of C or of T leaves
// the whole other triangle outside by more than 1e4 ulp of the pair's longest edge. The clip of
// triangleOverlap keeps points at most 16 ulp outside T, so its polygon is then empty and S = 0:
// the test never changes a result, it only skips the clip (square roots, the whole geometry) for
// the collider's candidates that do not overlap. Differences of node coordinates only, so a pair
// far from the origin is judged on the same doubles as triangleOverlap's local coordinates.
template <class R> bool separatedForOverlap(const Tri2<R>& C, const Tri2<R>& T)
{
	using std::max;
	// the six edges and their squared lengths once, for the scale and for the tests
	Tri2<R>          eC, eT;
	std::array<R, 3> nC, nT;
	R                longest2 = 0;
	for (int i = 0; i < 3; ++i) {
		eC[i]    = C[(i + 1) % 3] - C[i];
		eT[i]    = T[(i + 1) % 3] - T[i];
		nC[i]    = eC[i].squaredNorm();
		nT[i]    = eT[i].squaredNorm();
		longest2 = max(longest2, max(nC[i], nT[i]));
	}
	const R margin  = R(1e4) * std::numeric_limits<R>::epsilon();
	const R margin2 = margin * margin * longest2; // (margin x longest edge)^2
	// an edge a -> a + e of CCW P whose line has all of Q outside: cross(e, q - a) < -margin |e| |longest|
	auto separates = [margin2](const Tri2<R>& P, const Tri2<R>& e, const std::array<R, 3>& n, const Tri2<R>& Q) {
		for (int i = 0; i < 3; ++i) {
			const Vec2<R>& a = P[i];
			const R        s = max(max(cross2<R>(e[i], Q[0] - a), cross2<R>(e[i], Q[1] - a)), cross2<R>(e[i], Q[2] - a));
			if (s < 0 && s * s > margin2 * n[i]) return true;
		}
		return false;
	};
	return separates(T, eT, nT, C) || separates(C, eC, nC, T);
}

// dS/dtheta of rotating C about x0 (absolute), from the value about the local origin: the sum of
// (p0 - p1) over the contactor edges is (grad_y, -grad_x), so the shift is (origin - x0) . that.
template <class R> R overlapDSdTheta(const OverlapGeometry<R>& g, const Vec2<R>& x0)
{
	const Vec2<R> d = g.origin - x0;
	return g.dSdThetaOrigin + d.x() * g.grad.y() - d.y() * g.grad.x();
}

} // namespace fdem
