// Whole-step energy ledger of point masses integrated by leapfrog (YADE's NewtonIntegrator:
// v_{n+1/2} = v_{n-1/2} + dt a_n, x_{n+1} = x_n + dt v_{n+1/2}).
//
// Conventions:
// - 2D, per unit thickness. A node's state at whole step n: mass m, position x_n, the velocity it
//   holds before the integrator moves it (v_{n-1/2}; the prescribed velocity on a prescribed DOF),
//   total force f_n without gravity, gravity g as an acceleration.
// - Free DOF: v_n = v_{n-1/2} + dt/2 (f_n/m + g) (velocity Verlet's half kick). Prescribed DOF: the
//   integrator keeps its velocity, so v_n = v; holding it against f + m g injects the power
//   -(f + m g) v (the boundary power).
// - Kinetic energy m |v_n|^2 / 2, gravity potential -m g . x_n.
// - Viscous power of an element: -sum_i f_visc,i . v_n,i (positive while it dissipates).
// - Cumulative works (dissipation, boundary work) by the trapezoid of the powers at whole steps.
//
// Why the ledger closes to O(dt^2): leapfrog is velocity Verlet, whose whole-step velocities are
// second-order accurate and whose energy at whole steps stays within O(dt^2) of a conserved one,
// with no secular drift; the trapezoid of powers at whole steps integrates work to O(dt^2) over a
// fixed time. Half-step velocities would leave O(dt) (m v . a dt/2 in the kinetic energy).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <array>

namespace fdem {

template <class R> struct LedgerNode {
	R                   mass;
	Vec2<R>             position; // x_n
	Vec2<R>             velocity; // v_{n-1/2} on a free DOF, the prescribed velocity on a prescribed one
	Vec2<R>             force;    // f_n, total, gravity excluded
	std::array<bool, 2> prescribed;
};

namespace detail {
	// Component d of v + dt/2 (f/m + g) (forward) or v - dt/2 (f/m + g), or v where d is prescribed.
	template <class R> R halfKick(const LedgerNode<R>& n, const Vec2<R>& gravity, R dt, int d, bool forward)
	{
		if (n.prescribed[d]) return n.velocity[d];
		const R kick = dt / 2 * (n.force[d] / n.mass + gravity[d]);
		return forward ? n.velocity[d] + kick : n.velocity[d] - kick;
	}
}

// v_n, from the node's state at step n. Built from its two components at once: set component by
// component, the vector's 16-byte copy into the caller's array waited on the two 8-byte stores (a
// store-forwarding stall, half of the ledger's pass over the nodes).
template <class R> Vec2<R> wholeStepVelocity(const LedgerNode<R>& n, const Vec2<R>& gravity, R dt)
{
	return Vec2<R>(detail::halfKick<R>(n, gravity, dt, 0, true), detail::halfKick<R>(n, gravity, dt, 1, true));
}

// The v_{-1/2} that makes the integrator's first kick land on v(dt/2) = v0 + dt/2 a0 (a half-step
// start) rather than v0 + dt a0 (YADE's, which takes v0 as v_{-1/2}); n.velocity is v0.
template <class R> Vec2<R> halfStepStartVelocity(const LedgerNode<R>& n, const Vec2<R>& gravity, R dt)
{
	return Vec2<R>(detail::halfKick<R>(n, gravity, dt, 0, false), detail::halfKick<R>(n, gravity, dt, 1, false));
}

template <class R> struct NodeEnergy {
	R kinetic;
	R gravity;       // potential
	R boundaryPower; // through the prescribed DOFs
};

// The node's energies at step n, given its whole-step velocity v_n.
template <class R> NodeEnergy<R> nodeEnergy(const LedgerNode<R>& n, const Vec2<R>& wholeVelocity, const Vec2<R>& gravity)
{
	R boundaryPower = 0;
	for (int d = 0; d < 2; ++d)
		if (n.prescribed[d]) boundaryPower -= (n.force[d] + n.mass * gravity[d]) * n.velocity[d];
	return { n.mass * wholeVelocity.squaredNorm() / 2, -n.mass * gravity.dot(n.position), boundaryPower };
}

// Power dissipated by an element's viscous nodal forces at its nodes' whole-step velocities.
template <class R> R viscousPower(const Tri2<R>& viscousForce, const Tri2<R>& wholeVelocity)
{
	R p = 0;
	for (int i = 0; i < 3; ++i)
		p -= viscousForce[i].dot(wholeVelocity[i]);
	return p;
}

template <class R> struct LedgerPowers {
	R viscous;
	R boundary;
};

template <class R> struct WorkIncrements {
	R dissipation;
	R boundaryWork;
};

// Works done from the previous whole step to this one (trapezoid of the powers).
template <class R> WorkIncrements<R> workIncrements(const LedgerPowers<R>& previous, const LedgerPowers<R>& now, R dt)
{
	return { dt / 2 * (previous.viscous + now.viscous), dt / 2 * (previous.boundary + now.boundary) };
}

// The ledger of a kick (the multi-rate scheme of arrays/Substeps.hpp books every kick so): a node of
// mass m kicked by impulse J (all its forces', gravity's m g too, over the kick's weight) from
// velocity v to v' = v + J/m on a free DOF changes its kinetic energy by J . (v + v')/2 exactly, so a
// force's part of J does the work (its impulse) . (v + v')/2; a prescribed DOF keeps v, and the
// reaction that holds it does -J v. A nodal load's impulse Jload (part of J) does Jload . (v + v')/2
// on every DOF (on a prescribed one it cancels its share of the reaction's).
template <class R> struct KickWorks {
	R dissipation = 0; // by the viscous forces (positive while they dissipate; the caller books them)
	R boundary    = 0; // by the prescribed DOFs' reactions and the nodal loads
};

// The node's velocity after the kick, its boundary work added to w.boundary.
template <class R> Vec2<R> kickNode(const Vec2<R>& v, const Vec2<R>& J, const Vec2<R>& Jload, R mass, std::array<bool, 2> prescribed, KickWorks<R>& w)
{
	Vec2<R> after = v;
	for (int d = 0; d < 2; ++d) {
		if (prescribed[d]) w.boundary -= J[d] * v[d];
		else after[d] = v[d] + J[d] / mass;
	}
	w.boundary += Jload.dot((v + after) / 2);
	return after;
}

// A force that switches on at step n (the contact of a pair whose joint breaks, doc/notes/ledger.md
// section 5) enters the leapfrog's balance at the half step: over step n the nodes feel it with
// weight 1/2, so the energy its potential starts with is phi(x_n) + f_n . (x_n - x_{n-1})/2, the
// mean of the potential at the step's two configurations to O(dx^2). x_{n-1} = x_n - dt v_{n-1/2}
// from the velocities the nodes hold during step n.
template <class R> Tri2<R> previousPositions(const Tri2<R>& x, const Tri2<R>& v, R dt)
{
	return { Vec2<R>(x[0] - dt * v[0]), Vec2<R>(x[1] - dt * v[1]), Vec2<R>(x[2] - dt * v[2]) };
}

template <class R> R switchOnEnergy(R potentialNow, R potentialBefore) { return (potentialNow + potentialBefore) / 2; }

} // namespace fdem
