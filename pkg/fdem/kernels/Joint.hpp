// The 4-node cohesive joint element of the 2D FDEM (Munjiza 2004 ch. 7; doc/notes/algorithms.md
// D), with the law of kernels/JointLaw.hpp at three Simpson points.
//
// Conventions:
//   Nodes 0 -> 1 are an edge of triangle A in its counter-clockwise order; nodes 3 and 2 are the
//   facing nodes of triangle B (3 faces 0, 2 faces 1; B's edge runs 2 -> 3).
//   e = (x1 + x2 - x0 - x3)/2, e1 = e (1/|e|), n = zhat x e1 = (-e1_y, e1_x): A lies on the +n side.
//   Separations d_A = x0 - x3, d_B = x1 - x2 and their mean d_m; at each point o = d.n, s = d.e1.
//   Points 0, 1, 2 = end at pair 0-3, middle, end at pair 1-2, weights h0/6, 2 h0/3, h0/6 with h0
//   the reference length: tractions and energies are per unit reference length, so the element's
//   energy is Pi = sum w_k psi_k exactly and needs no line-tension term.
// Nodal forces, f = -dPi/dx for a law with a potential (derivation in the comment of
// jointNodalForces): with t_k = sigma_k n + tau_k e1, a = w_A t_A + w_m t_m/2,
// b = w_B t_B + w_m t_m/2 and the frame term g = n sum_k w_k (tau_k o_k - sigma_k s_k)/|e|:
//   f0 = -a + g/2,  f3 = a + g/2,  f1 = -b - g/2,  f2 = b - g/2.
// The first terms are the notes' Simpson forces; g comes from the turning of the frame with the
// nodes and balances their moment, so the four forces have zero sum and zero moment.
// Breakage: when 2 of the 3 points have failed (D_max >= 1) the element is broken for good and
// gives no force; the recoverable energy left at that moment is booked as released (and is part of
// the dissipation from then on). Under compression its points carry the contact's friction through
// their sliders (kernels/JointLaw.hpp), mu |sigma| once the cohesion is gone: the contact takes over
// the same traction at breakage.
// Arithmetic: the loops over the three points, four nodes and two components of a step are unrolled
// (#pragma GCC unroll): GCC at -O2 then keeps their small arrays in registers instead of the stack
// (the joint pass 5-8 % faster, bit for bit).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/JointLaw.hpp"
#include "kernels/Types.hpp"
#include <array>

namespace fdem {

template <class R> using Quad2 = std::array<Vec2<R>, 4>;

constexpr int jointPoints = 3;

template <class R> struct JointGeometry {
	Vec2<R>                   tangent; // e1
	Vec2<R>                   normal;  // n
	R                         length;  // |e|, the current length
	std::array<Vec2<R>, 3>    separation; // d_A, d_m, d_B
	std::array<R, jointPoints> opening, slip;
};

// Fills g (in place: a copy of the struct costs as much as its arithmetic).
template <class R> void jointGeometryAt(JointGeometry<R>& g, const Quad2<R>& x)
{
	const Vec2<R> e = (x[1] + x[2] - x[0] - x[3]) / 2;
	g.length          = e.norm();
	g.tangent         = e * (1 / g.length); // one division
	g.normal          = Vec2<R>(-g.tangent.y(), g.tangent.x());
	g.separation[0]   = x[0] - x[3];
	g.separation[2]   = x[1] - x[2];
	g.separation[1]   = (g.separation[0] + g.separation[2]) / 2;
#pragma GCC unroll 4
	for (int k = 0; k < jointPoints; ++k) {
		g.opening[k] = g.separation[k].dot(g.normal);
		g.slip[k]    = g.separation[k].dot(g.tangent);
	}
}

// Simpson weights of the three points, for reference length h0.
template <class R> std::array<R, jointPoints> jointWeights(R h0) { return { h0 / 6, 2 * h0 / 3, h0 / 6 }; }

// History of one joint: its points' (the law's) and whether it broke.
template <class R> struct JointElementState {
	std::array<JointPointState<R>, jointPoints> points;
	bool                                        broken = false;
};

// The works of one joint (a scene with the energy ledger; kept apart from the history, so that a
// scene without holds none).
template <class R> struct JointElementWorks {
	std::array<JointPointWorks<R>, jointPoints> points;
	R                                           released = 0; // recoverable energy lost at breakage (J/m)
	// The work of the tractions as the leapfrog's nodes receive it (J/m): per step the trapezoid
	// sum_k w_k ((sigma_{n-1} + sigma_n)/2 do + (tau_{n-1} + tau_n)/2 ds), and in the step the element
	// breaks (no force) the half trapezoid of the last tractions. It telescopes with the nodes'
	// kinetic energy (doc/notes/ledger.md section 5), where the law's own integral `work` (Simpson
	// on the straight path) differs from it where a step does not resolve the law (its peak).
	R ledgerWork = 0;
};

template <class R> struct JointElementResponse {
	Quad2<R>                                       force;
	JointGeometry<R>                               geometry;
	std::array<JointPointResponse<R>, jointPoints> points;
	R    storedEnergy = 0; // sum w_k psi_k (J/m)
	R    work         = 0; // sum w_k (work of the tractions), from the point states (J/m)
	R    dissipated   = 0; // work - storedEnergy (J/m)
	std::array<R, jointPoints> pointDissipated {}; // per point, work - psi (J/m^2)
	R    frictionDissipated = 0; // sum w_k (the sliders' dissipation), part of dissipated (J/m)
	R    ledgerDissipated   = 0; // ledgerWork - storedEnergy (J/m): what the energy ledger books
	bool broken       = false;
};

// Derivation of the forces. With d_k fixed, o = d.n and s = d.e1 change with the frame:
//   de1 = n (n.de)/|e|, dn = -e1 (n.de)/|e|, so d.de1 = o (n.de)/|e| and d.dn = -s (n.de)/|e|.
// Then dPi = sum w_k [t_k.dd_k + (tau_k o_k - sigma_k s_k)(n.de)/|e|] with dd_A = dx0 - dx3,
// dd_B = dx1 - dx2, dd_m = (dd_A + dd_B)/2, de = (dx1 + dx2 - dx0 - dx3)/2, which gives the forces
// of the header. For a dissipative state they are the same expression of the current tractions.
// Fills f in place, component by component: a returned Quad2 copied into the response costs a
// store-forwarding stall per node (its scalar stores read back as 16-byte moves), 15 % of the
// joint's step.
template <class R> void jointNodalForces(Quad2<R>& f, const JointGeometry<R>& g, const std::array<R, jointPoints>& w, const std::array<R, jointPoints>& sigma, const std::array<R, jointPoints>& tau)
{
	std::array<Vec2<R>, jointPoints> t;
	R                                frame = 0;
#pragma GCC unroll 4
	for (int k = 0; k < jointPoints; ++k) {
		t[k] = sigma[k] * g.normal + tau[k] * g.tangent;
		frame += w[k] * (tau[k] * g.opening[k] - sigma[k] * g.slip[k]);
	}
	const Vec2<R> a  = w[0] * t[0] + w[1] * t[1] / 2;
	const Vec2<R> b  = w[2] * t[2] + w[1] * t[1] / 2;
	const Vec2<R> gh = (frame / g.length) * g.normal / 2;
#pragma GCC unroll 4
	for (int c = 0; c < 2; ++c) {
		f[0][c] = -a[c] + gh[c];
		f[1][c] = -b[c] - gh[c];
		f[2][c] = b[c] - gh[c];
		f[3][c] = a[c] + gh[c];
	}
}

namespace detail {
	// The sums of out (its points' responses set) and its forces at geometry out.geometry; w the
	// jointWeights, wk the works (null: none kept, the works 0). energy = false: the forces alone (the
	// energies stay 0, wk unread).
	template <class R, bool energy> void assemble(JointElementResponse<R>& out, const std::array<R, jointPoints>& w, const JointElementWorks<R>* wk)
	{
		std::array<R, jointPoints> sigma, tau;
#pragma GCC unroll 4
		for (int k = 0; k < jointPoints; ++k) {
			const JointPointResponse<R>& q = out.points[k];
			sigma[k]                       = q.sigma;
			tau[k]                         = q.tau;
			if (!energy) continue;
			const R work = wk ? wk->points[k].work : R(0);
			out.storedEnergy += w[k] * q.storedEnergy;
			out.work += w[k] * work;
			out.frictionDissipated += w[k] * (wk ? wk->points[k].frictionWork : R(0));
			out.pointDissipated[k] = work - q.storedEnergy;
		}
		jointNodalForces<R>(out.force, out.geometry, w, sigma, tau);
		if (!energy) return;
		out.dissipated       = out.work - out.storedEnergy;
		out.ledgerDissipated = (wk ? wk->ledgerWork : R(0)) - out.storedEnergy;
	}

	// out (its geometry set) as the response of a broken element with works wk (null: none kept, 0):
	// no force, no stored energy.
	template <class R> void brokenResponse(JointElementResponse<R>& out, R h0, const JointElementWorks<R>* wk)
	{
		const auto w = jointWeights<R>(h0);
		for (int i = 0; i < 4; ++i)
			out.force[i] = Vec2<R>::Zero();
		for (int k = 0; k < jointPoints; ++k) {
			out.points[k] = JointPointResponse<R> {};
			if (!wk) continue;
			out.work += w[k] * wk->points[k].work;
			out.frictionDissipated += w[k] * wk->points[k].frictionWork;
			out.pointDissipated[k] = wk->points[k].work;
		}
		out.storedEnergy     = 0;
		out.dissipated       = out.work;
		out.ledgerDissipated = wk ? wk->ledgerWork : R(0);
		out.broken           = true;
	}

	// A point's committed separation and tractions at the start of a step: what the trapezoid needs.
	template <class R> struct JointPointStart {
		R opening, slip, normalStress, shearStress;
	};

	// The trapezoid of the tractions from the step's start to geometry g (tractions pts; none: the
	// element broke, no force at g), sum over the points with their weights (J/m).
	template <class R>
	R trapezoidWork(const std::array<JointPointStart<R>, jointPoints>& before, const JointGeometry<R>& g, const std::array<R, jointPoints>& w, const std::array<JointPointResponse<R>, jointPoints>* pts)
	{
		R W = 0;
#pragma GCC unroll 4
		for (int k = 0; k < jointPoints; ++k) {
			const JointPointStart<R>& b     = before[k];
			const R                   sigma = pts ? (*pts)[k].sigma : R(0), tau = pts ? (*pts)[k].tau : R(0);
			W += w[k] * ((b.normalStress + sigma) * (g.opening[k] - b.opening) + (b.shearStress + tau) * (g.slip[k] - b.slip)) / 2;
		}
		return W;
	}
}

// Forces and energies of the element at nodes x with history st and works wk (null: none kept, the
// works 0), changing nothing.
template <class R> JointElementResponse<R> jointElementForces(const JointParams<R>& p, R h0, const JointElementState<R>& st, const JointElementWorks<R>* wk, const Quad2<R>& x)
{
	JointElementResponse<R> out;
	jointGeometryAt<R>(out.geometry, x);
	if (st.broken) {
		detail::brokenResponse<R>(out, h0, wk);
		return out;
	}
	const JointLimits<R> base = jointBaseLimits<R>(p, h0); // once for the three points
	for (int k = 0; k < jointPoints; ++k)
		out.points[k] = jointTractionAt<R>(p, base, st.points[k], out.geometry.opening[k], out.geometry.slip[k]);
	detail::assemble<R, true>(out, jointWeights<R>(h0), wk);
	return out;
}

// One step to nodes x: every point advances along its straight path (jointPointAdvance), then the
// element breaks if 2 of the 3 points have failed. u: jointLawScales(p), computed once for a pass.
// energy: the works wk advanced too (the ledgerWork's trapezoid, the points' works, the released
// energy). energy = false (a scene without an energy ledger; wk null): the same forces and history,
// bit for bit, without the works and the response's energies (storedEnergy, work, dissipated 0).
template <class R, bool energy> JointElementResponse<R> jointElementAdvance(const JointParams<R>& p, const JointLawScales<R>& u, R h0, JointElementState<R>& st, JointElementWorks<R>* wk, const Quad2<R>& x)
{
	JointElementResponse<R> out;
	jointGeometryAt<R>(out.geometry, x);
	const JointGeometry<R>& g = out.geometry;
	if (st.broken) {
		detail::brokenResponse<R>(out, h0, wk);
		return out;
	}
	std::array<detail::JointPointStart<R>, jointPoints> before;
	if (energy)
#pragma GCC unroll 4
		for (int k = 0; k < jointPoints; ++k) {
			const JointPointState<R>& q = st.points[k];
			before[k]                   = { q.opening, q.slip, wk->points[k].normalStress, wk->points[k].shearStress };
		}
	const JointLimits<R>             base   = jointBaseLimits<R>(p, u, h0); // once for the three points
	const std::array<R, jointPoints> w      = jointWeights<R>(h0);
	int                              failed = 0;
#pragma GCC unroll 4
	for (int k = 0; k < jointPoints; ++k) {
		out.points[k] = jointPointAdvanceAt<R, energy>(p, base, st.points[k], energy ? &wk->points[k] : nullptr, g.opening[k], g.slip[k]);
		failed += st.points[k].failed() ? 1 : 0;
	}
	if (failed >= 2) {
		st.broken = true;
		if (energy) {
			// The glue applies no force in the step the element breaks: the nodes felt the last step's
			// tractions and then none, the half trapezoid of the last tractions.
			R stored = 0;
			for (int k = 0; k < jointPoints; ++k)
				stored += w[k] * out.points[k].storedEnergy;
			wk->released = stored;
			wk->ledgerWork += detail::trapezoidWork<R>(before, g, w, nullptr);
		}
		detail::brokenResponse<R>(out, h0, energy ? wk : nullptr);
		return out;
	}
	if (energy) wk->ledgerWork += detail::trapezoidWork<R>(before, g, w, &out.points);
	detail::assemble<R, energy>(out, w, wk);
	return out;
}

template <class R> JointElementResponse<R> jointElementAdvance(const JointParams<R>& p, R h0, JointElementState<R>& st, JointElementWorks<R>& wk, const Quad2<R>& x)
{
	return jointElementAdvance<R, true>(p, jointLawScales<R>(p), h0, st, &wk, x);
}

// A joint's works restarted at its history st (restartPointWorks per point).
template <class R> void restartJointWorks(const JointParams<R>& p, R h0, const JointElementState<R>& st, JointElementWorks<R>& wk)
{
	const JointLimits<R> base = jointBaseLimits<R>(p, h0);
	for (int k = 0; k < jointPoints; ++k)
		restartPointWorks<R>(p, base, st.points[k], wk.points[k]);
}

// The mode of a breakage: the sums over the points of the damage components D_I, D_II of their
// last separations (st as committed by the step that broke the element).
template <class R> std::array<R, 2> jointBreakageModes(const JointParams<R>& p, R h0, const JointElementState<R>& st)
{
	std::array<R, 2> m { 0, 0 };
	for (int k = 0; k < jointPoints; ++k) {
		const auto& q = st.points[k];
		const auto  l = jointLimits<R>(p, h0, q.opening);
		m[0] += std::max(R(0), (q.opening - l.peakOpening) / l.softeningOpening);
		m[1] += std::max(R(0), (std::abs(q.slip) - l.peakSlip) / l.softeningSlip);
	}
	return m;
}

} // namespace fdem
