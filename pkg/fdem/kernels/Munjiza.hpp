// Munjiza's potential contact of two triangles (Munjiza 2004; doc/notes/algorithms.md part B),
// written from the equations, the reference law against which Cai et al. (2023) compare.
//
// Potential of a triangle X: phi_X(x) = 3 min_k lambda_k(x) (lambda: barycentric coordinates), 0 on
// the boundary, 1 at the centroid, linear on each of the sub-triangles (centroid, X_j, X_j+1).
// Force on C (Green's theorem, each phi vanishing on its own boundary):
//   f_C = p int_S (grad phi_C - grad phi_T) dA = -p int_{dC in T} phi_T n_C dG + p int_{dT in C} phi_C n_T dG.
// A "pass" computes the first term: the edges of a contactor in the potential of a target. The pair
// force is the sum of the two passes with the roles swapped (each triangle once contactor, once target).
//
// One pass, contactor edge A -> B, x(s) = (1 - s) A + s B, nL = R(B - A) = (B_y - A_y, A_x - B_x)
// (outward normal x length, so dG = L ds is inside nL):
//   lambda_d(s) is affine in s; the part inside T is where all lambda_d >= 0 (clip [sMin, sMax]);
//   phi(s) = 3 min_d lambda_d(s) is linear between the s where two lambda_d are equal, so
//   IA = int phi (1 - s) ds and IB = int phi s ds are integrated exactly segment by segment;
//   contactor nodes: fA = -p IA nL, fB = -p IB nL;
//   target nodes:    f_d -= lambda_d(A) fA + lambda_d(B) fB.
// The target term is exactly -p nL int phi(s) lambda_d(x(s)) ds (lambda_d is affine along the edge),
// i.e. the reaction of the distributed load spread by the target's shape functions where it acts,
// all weights in [0, 1] even when A or B lie outside T. Since sum_d lambda_d = 1 and
// sum_d lambda_d x_d = x, force and moment of the six nodal forces vanish to rounding.
//
// Energy. For rigid motions of either triangle the pass force is the gradient of
//   E_pass = p int_{C cap T} phi_T dA
// (moving C by u changes the integral by int_{dC in T} phi_T n_C . u dG; moving T moves phi_T, whose
// integral changes by -int_S grad phi_T . u dA, the same with the opposite sign; rotations likewise), so
// the pair force and moment on each triangle derive from E = p int_S (phi_C + phi_T) dA. Node by node
// it is not a potential: in a pass the contactor's nodal forces are exactly -dE_pass/dx (a node moves
// its two edges by its shape function), but moving a target node also deforms phi_T
// (d lambda_k(x)/dx_d = -lambda_d(x) grad lambda_k), so -dE_pass/dx_d = f_d - E_pass grad lambda_d:
// the law differs from a conservative one by that self-equilibrated term (checked by finite
// differences in tests/test_munjiza_kernel.py), and does work on a deforming pair.
//
// All arithmetic is relative to the local origin T[0], so a translation of the pair changes nothing
// but the rounding of the inputs.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Overlap.hpp"
#include "kernels/Types.hpp"
#include <array>
#include <cmath>

namespace fdem {

// What one contactor edge (X[k] -> X[k+1]) sees of the target's potential in one pass.
template <class R> struct MunjizaEdge {
	bool active = false;   // a part of positive length lies inside the target
	R    sMin = 0, sMax = 0; // that part, in the edge parameter s
	R    IA = 0, IB = 0;   // int phi (1 - s) ds and int phi s ds over it (dimensionless)
	R    length = 0;       // L = |X[k+1] - X[k]|
	R    normalForce() const { return IA + IB; } // |fA + fB| / (p L)
};

// One pass: the edges of contactor X in the potential of target Y (normal forces only).
template <class R> struct MunjizaPass {
	Tri2<R>                        con, tar;  // forces on X's nodes and on Y's nodes
	std::array<MunjizaEdge<R>, 3>  edge;      // contactor edge k: X[k] -> X[k+1]
	std::array<std::array<R, 3>, 3> lam {};   // lam[i][d]: barycentric d of contactor node i in Y
	bool                           valid = false; // both triangles have positive (CCW) area
	Vec2<R>                        resultant() const { return con[0] + con[1] + con[2]; }
};

namespace detail {
	template <class R> Tri2<R> zeroTri() { return { Vec2<R>::Zero(), Vec2<R>::Zero(), Vec2<R>::Zero() }; }

	// Integrals of phi(s) = 3 max(0, min_d (a_d + s b_d)) over the part of [0, 1] where all the
	// affine a_d + s b_d are >= 0, against (1 - s) and s. The max(0, .) only absorbs the rounding at
	// the clip ends, where phi is zero.
	template <class R> MunjizaEdge<R> munjizaEdgeIntegrals(const std::array<R, 3>& a, const std::array<R, 3>& b)
	{
		using std::max;
		using std::min;
		MunjizaEdge<R> e;
		R              lo = 0, hi = 1;
		for (int d = 0; d < 3; ++d) { // Cyrus-Beck: a + s b >= 0
			if (b[d] > 0) lo = max(lo, -a[d] / b[d]);
			else if (b[d] < 0) hi = min(hi, -a[d] / b[d]);
			else if (a[d] < 0) return e;
		}
		if (!(lo < hi)) return e;
		e.active = true;
		e.sMin   = lo;
		e.sMax   = hi;
		// Breakpoints: where two coordinates are equal the edge crosses a sub-triangle boundary and
		// the minimum may switch. Three pairs, so at most five points in all.
		std::array<R, 5> s { lo, 0, 0, 0, 0 };
		int              n = 1;
		for (int i = 0; i < 3; ++i) {
			const int j  = (i + 1) % 3;
			const R   db = b[i] - b[j];
			if (db == 0) continue;
			const R t = -(a[i] - a[j]) / db;
			if (t > lo && t < hi) s[n++] = t;
		}
		s[n++] = hi;
		for (int i = 2; i < n - 1; ++i) // insertion sort of the interior points (at most three)
			for (int j = i; j > 1 && s[j] < s[j - 1]; --j) {
				const R t = s[j];
				s[j]      = s[j - 1];
				s[j - 1]  = t;
			}
		auto phi = [&](R t) { return R(3) * max(R(0), min(min(a[0] + t * b[0], a[1] + t * b[1]), a[2] + t * b[2])); };
		R    p0  = phi(s[0]);
		for (int i = 0; i + 1 < n; ++i) {
			const R s0 = s[i], s1 = s[i + 1], p1 = phi(s1), h = s1 - s0;
			// exact for linear phi and linear weight: (h/6)[phi0 (2 w0 + w1) + phi1 (w0 + 2 w1)]
			const R iB = h / 6 * (p0 * (2 * s0 + s1) + p1 * (s0 + 2 * s1));
			e.IB += iB;
			e.IA += h * (p0 + p1) / 2 - iB;
			p0 = p1;
		}
		return e;
	}

	// A pass on coordinates already relative to a common origin.
	template <class R> MunjizaPass<R> munjizaPassLocal(const Tri2<R>& X, const Tri2<R>& Y, R p)
	{
		MunjizaPass<R> out;
		out.con = out.tar = zeroTri<R>();
		if (!(twiceSignedArea<R>(X[0], X[1], X[2]) > 0) || !(twiceSignedArea<R>(Y[0], Y[1], Y[2]) > 0)) return out;
		out.valid = true;
		for (int i = 0; i < 3; ++i)
			out.lam[i] = barycentric<R>(Y, X[i]);
		for (int k = 0; k < 3; ++k) {
			const int             k1 = (k + 1) % 3;
			const std::array<R, 3>& la = out.lam[k];
			const std::array<R, 3>& lb = out.lam[k1];
			MunjizaEdge<R>        e  = munjizaEdgeIntegrals<R>(la, { lb[0] - la[0], lb[1] - la[1], lb[2] - la[2] });
			const Vec2<R>         ev = X[k1] - X[k];
			e.length                 = ev.norm();
			out.edge[k]              = e;
			if (!e.active) continue;
			const Vec2<R> nL(ev.y(), -ev.x());
			const Vec2<R> fA = (-p * e.IA) * nL, fB = (-p * e.IB) * nL;
			out.con[k] += fA;
			out.con[k1] += fB;
			for (int d = 0; d < 3; ++d)
				out.tar[d] -= la[d] * fA + lb[d] * fB;
		}
		return out;
	}

	template <class R> bool boxesOverlap(const Tri2<R>& X, const Tri2<R>& Y)
	{
		using std::max;
		using std::min;
		for (int c = 0; c < 2; ++c) {
			const R xl = min(min(X[0][c], X[1][c]), X[2][c]), xh = max(max(X[0][c], X[1][c]), X[2][c]);
			const R yl = min(min(Y[0][c], Y[1][c]), Y[2][c]), yh = max(max(Y[0][c], Y[1][c]), Y[2][c]);
			if (xh < yl || yh < xl) return false;
		}
		return true;
	}

	template <class R> Tri2<R> shifted(const Tri2<R>& X, const Vec2<R>& o) { return { Vec2<R>(X[0] - o), Vec2<R>(X[1] - o), Vec2<R>(X[2] - o) }; }
}

// One pass in absolute coordinates: contactor C in the potential of target T, penalty p (Pa).
// Zero forces (valid = false) when either triangle is degenerate or clockwise.
template <class R> MunjizaPass<R> munjizaPass(const Tri2<R>& C, const Tri2<R>& T, R p) { return detail::munjizaPassLocal<R>(detail::shifted<R>(C, T[0]), detail::shifted<R>(T, T[0]), p); }

// Normal forces of the pair (both passes) on C's and T's nodes.
template <class R> struct MunjizaNormal {
	Tri2<R>                         con, tar;
	std::array<MunjizaPass<R>, 2>   pass; // [0]: C's edges in phi_T (con = C); [1]: T's edges in phi_C (con = T)
	bool                            valid = false;
	Vec2<R>                         resultant() const { return con[0] + con[1] + con[2]; } // on C
};

template <class R> MunjizaNormal<R> munjizaNormal(const Tri2<R>& Cabs, const Tri2<R>& Tabs, R p)
{
	MunjizaNormal<R> out;
	out.con = out.tar = detail::zeroTri<R>();
	const Tri2<R> C = detail::shifted<R>(Cabs, Tabs[0]), T = detail::shifted<R>(Tabs, Tabs[0]);
	out.valid = twiceSignedArea<R>(C[0], C[1], C[2]) > 0 && twiceSignedArea<R>(T[0], T[1], T[2]) > 0;
	if (!out.valid || !detail::boxesOverlap<R>(C, T)) {
		for (auto& q : out.pass) {
			q.con = q.tar = detail::zeroTri<R>();
			q.valid       = out.valid;
		}
		return out;
	}
	out.pass[0] = detail::munjizaPassLocal<R>(C, T, p);
	out.pass[1] = detail::munjizaPassLocal<R>(T, C, p);
	for (int i = 0; i < 3; ++i) {
		out.con[i] = out.pass[0].con[i] + out.pass[1].tar[i];
		out.tar[i] = out.pass[0].tar[i] + out.pass[1].con[i];
	}
	return out;
}

// ------------------------------------------------------------------------------------------------
// Friction (the Y/Y-Geo addition, notes B "Friction"), per contactor edge of each pass:
//   v_rel = velocity of the contactor point x(s_m) minus the target's velocity interpolated there,
//           s_m = (sMin + sMax)/2 the middle of the part of the edge inside the target (our reading
//           of the notes' "mean breakpoint": the mean of the two clip ends);
//   slide += v_rel . e dt, e = (B - A)/L the edge's current unit tangent;
//   f_t = -p_t slide e, capped by mu |f_n| with f_n = p L (IA + IB) the normal force of that edge;
//   split over A and B in the ratio IA : IB of the normal parts; the target gets the reaction,
//   spread at A and B by its shape functions as the normal part, so balance stays exact.
// The cap is a return mapping: when |p_t slide| > mu f_n the stored slide is set to +-mu f_n / p_t,
// so reversing the motion unloads the spring at once, and the step dissipates the slip trial - slide
// against the mean spring force of the step, p_t (slide_prev + slide)/2: with the spring's energy
// change exactly the work the edge force absorbs over the step (doc/notes/ledger.md section 4).
// An edge with no part inside the target forgets its slide.
// Known defect ([S] Fig. 10): the tangent is the contactor edge's, not the contact surface's. A corner
// pushed straight into a face has its two edges inside the target at an angle to the approach, so
// v_rel . e != 0 and slide grows with the penetration: a spurious "friction" along those edges, whose
// face-parallel part does not cancel unless the corner is symmetric about the approach.
template <class R> struct MunjizaHistory {
	// slide[q][k]: elastic sliding (m) of contactor edge k (X[k] -> X[k+1]) in pass q, along that
	// edge's unit tangent; q = 0: edges of C in T's potential, q = 1: edges of T in C's potential.
	// Tied to the order (C, T) of the pair: the caller must keep it fixed for the pair's life.
	std::array<std::array<R, 3>, 2> slide {};
};

template <class R> struct MunjizaParams {
	R p;  // normal penalty (Pa); for two materials the caller passes min(p_i, p_j)
	R pt; // tangential penalty (N/m per m of slide)
	R mu; // Coulomb coefficient
};

template <class R> struct MunjizaForces {
	Tri2<R>                         con, tar; // total nodal forces (normal + tangential)
	Vec2<R>                         Fn, Ft;   // resultants on C of the normal and of the tangential parts
	std::array<std::array<R, 3>, 2> edgeFn {}; // normal force magnitude of each contactor edge, p L (IA + IB)
	std::array<std::array<R, 3>, 2> edgeFt {}; // tangential force on each contactor edge along its tangent e
	MunjizaHistory<R>               history;  // updated slides
	R                               slipWork     = 0; // dissipated by slip this step (< 0 only if a spring reverses within it)
	R                               springEnergy = 0; // sum p_t slide^2 / 2 held in the tangential springs
	bool                            valid        = false;
};

// The energy p_t sum slide^2 / 2 the tangential springs of a history hold: what a pair that ends
// dissipates (its springs slip their force away as the normal force vanishes, doc/notes/ledger.md
// section 4).
template <class R> R munjizaSpringEnergy(const MunjizaHistory<R>& h, R pt)
{
	R e = 0;
	for (int q = 0; q < 2; ++q)
		for (int k = 0; k < 3; ++k)
			e += pt * h.slide[q][k] * h.slide[q][k] / 2;
	return e;
}

// One step of the pair: positions C, T (CCW), nodal velocities vC, vT, previous history, step dt.
template <class R> MunjizaForces<R> munjizaContact(const Tri2<R>& Cabs, const Tri2<R>& Tabs, const Tri2<R>& vC, const Tri2<R>& vT, const MunjizaParams<R>& par, const MunjizaHistory<R>& prev, R dt)
{
	using std::abs;
	MunjizaForces<R>       out;
	const MunjizaNormal<R> nrm = munjizaNormal<R>(Cabs, Tabs, par.p);
	out.valid                  = nrm.valid;
	out.con                    = nrm.con;
	out.tar                    = nrm.tar;
	out.Fn                     = nrm.resultant();
	out.Ft                     = Vec2<R>::Zero();
	const Tri2<R> Xs[2] = { detail::shifted<R>(Cabs, Tabs[0]), detail::shifted<R>(Tabs, Tabs[0]) };
	const Tri2<R>* V[2] = { &vC, &vT };
	for (int q = 0; q < 2; ++q) {
		const MunjizaPass<R>& ps = nrm.pass[q];
		const Tri2<R>&        X  = Xs[q];
		const Tri2<R>&        vX = *V[q];
		const Tri2<R>&        vY = *V[1 - q];
		Tri2<R>&              fX = q == 0 ? out.con : out.tar; // contactor of this pass
		Tri2<R>&              fY = q == 0 ? out.tar : out.con; // its target
		for (int k = 0; k < 3; ++k) {
			const MunjizaEdge<R>& e = ps.edge[k];
			R&                    slide = out.history.slide[q][k];
			slide                       = 0;
			if (!e.active || !(e.length > 0)) continue;
			const R fn       = par.p * e.length * e.normalForce();
			out.edgeFn[q][k] = fn;
			if (!(fn > 0) || !(par.pt > 0) || !(par.mu > 0)) continue; // no friction: no spring either
			const int     k1 = (k + 1) % 3;
			const Vec2<R> t  = (X[k1] - X[k]) / e.length;
			const R       sm = (e.sMin + e.sMax) / 2;
			Vec2<R>       vrel = (1 - sm) * vX[k] + sm * vX[k1];
			for (int d = 0; d < 3; ++d) // target velocity at x(sm): lambda_d is affine along the edge
				vrel -= ((1 - sm) * ps.lam[k][d] + sm * ps.lam[k1][d]) * vY[d];
			const R trial = prev.slide[q][k] + vrel.dot(t) * dt;
			const R cap   = par.mu * fn;
			slide         = trial;
			if (par.pt * abs(trial) > cap) {
				slide = (trial > 0 ? cap : -cap) / par.pt;
				out.slipWork += par.pt * (prev.slide[q][k] + slide) / 2 * (trial - slide);
			}
			const R ft       = -par.pt * slide;
			out.edgeFt[q][k] = ft;
			const R       wA = e.IA / e.normalForce(), wB = e.IB / e.normalForce();
			const Vec2<R> fA = (ft * wA) * t, fB = (ft * wB) * t;
			fX[k] += fA;
			fX[k1] += fB;
			for (int d = 0; d < 3; ++d)
				fY[d] -= ps.lam[k][d] * fA + ps.lam[k1][d] * fB;
			// resultant on C: the edge force itself in pass 0, its reaction in pass 1
			out.Ft += q == 0 ? Vec2<R>(fA + fB) : Vec2<R>(-(fA + fB));
		}
	}
	out.springEnergy = munjizaSpringEnergy<R>(out.history, par.pt);
	return out;
}

// ------------------------------------------------------------------------------------------------
// Energy of one pass, p int_{C cap T} phi_T dA: C clipped by each sub-triangle (centroid, T_j, T_j+1)
// of T, where phi_T = 3 lambda_{j+2} is linear, so area x value at the piece's centroid is exact.
// Not in the force path (three clips); for energy bookkeeping and tests.
template <class R> R munjizaPassEnergy(const Tri2<R>& Cabs, const Tri2<R>& Tabs, R p)
{
	const Tri2<R> C = detail::shifted<R>(Cabs, Tabs[0]), T = detail::shifted<R>(Tabs, Tabs[0]);
	const R       twoA = twiceSignedArea<R>(T[0], T[1], T[2]);
	if (!(twoA > 0) || !(twiceSignedArea<R>(C[0], C[1], C[2]) > 0) || !detail::boxesOverlap<R>(C, T)) return R(0);
	const Vec2<R> G = (T[0] + T[1] + T[2]) / 3;
	R             sum = 0;
	for (int j = 0; j < 3; ++j) {
		const Vec2<R>&          a = T[j];
		const Vec2<R>&          b = T[(j + 1) % 3];
		const OverlapPolygon<R> poly = clipTriangles<R>(C, Tri2<R> { G, a, b }, R(0));
		const FanSums<R>        fan  = fanSums<R>(poly.v, poly.n);
		const R                 twoS = fan.twoS;
		if (!(twoS > 0)) continue;
		const Vec2<R> cen = poly.v[0] + fan.m / (3 * twoS);
		sum += twoS / 2 * 3 * cross2<R>(b - a, cen - a) / twoA; // phi_T = 3 x (distance to edge j)/(height)
	}
	return p * sum;
}

// E = p int_S (phi_C + phi_T) dA: the pair's potential for rigid motions of the two triangles.
template <class R> R munjizaEnergy(const Tri2<R>& C, const Tri2<R>& T, R p) { return munjizaPassEnergy<R>(C, T, p) + munjizaPassEnergy<R>(T, C, p); }

} // namespace fdem
