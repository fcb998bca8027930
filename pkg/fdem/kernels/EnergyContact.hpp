// Energy-conserving contact force law of Cai et al. (2023), Eqs. 14-32, on top of the overlap
// geometry of kernels/Overlap.hpp; see doc/notes/algorithms.md A3, A5, A6.
//   phi = Pn S^2 / (2 Sd),  Fn = phi' |grad S| = Pn S |grad S| / Sd,  force on C = Fn r + Fs t.
// Sd is a constant of the pair (from the reference areas, Eq. 23): with the current areas the force
// would miss the d phi / d Sd term and energy would drift (notes A3, caution 1).
// Incremental Coulomb shear (Eqs. 26-31): Fs is a scalar along the current t, so it turns with the
// contact; the caller stores it per pair and resets it when the contact opens.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Overlap.hpp"
#include <cmath>

namespace fdem {

template <class R> struct EcParams {
	R Pn; // normal penalty (Pa)
	R Ps; // tangential penalty (Pa per m of slip, i.e. N/m per m)
	R mu; // Coulomb friction coefficient
	R Sd; // (S_c + S_t)/2 of the reference areas, fixed for the pair
};

// How the total force reaches the six nodes.
enum class EcDistribution {
	Paper,       // F = Fn r + Fs t at P, spread by the shape functions (+ on C, - on T)
	Variational, // normal part -phi' dS/dx_a exactly on every node, shear part as Paper
};

template <class R> R ecPotential(R S, R Pn, R Sd) { return Pn * S * S / (2 * Sd); }

template <class R> struct EcShear {
	R    Fs        = 0;     // new tangential force on C along t (N/m)
	R    du        = 0;     // tangential relative displacement of the step, V_rp . t dt (Eq. 29)
	R    slipWork  = 0;     // energy dissipated by slip during the step (doc/notes/ledger.md section 4)
	R    energy    = 0;     // elastic energy Fs^2/(2 Ps) stored in the shear spring
	bool sliding   = false; // the Coulomb cap was active
};

// Relative velocity of C with respect to T at P (Eqs. 26-28).
template <class R> Vec2<R> ecRelativeVelocity(const OverlapRecord<R>& g, const Tri2<R>& vC, const Tri2<R>& vT)
{
	Vec2<R> v = Vec2<R>::Zero();
	for (int i = 0; i < 3; ++i)
		v += g.Ncon[i] * vC[i] - g.Ntar[i] * vT[i];
	return v;
}

// One step of the incremental shear law (Eqs. 29-31) as a return mapping: trial = FsPrev - Ps du,
// then |Fs| <= mu Fn. The slip is the part of du the spring did not take, (trial - Fs)/Ps, and the
// step dissipates it against the mean force of the step, (FsPrev + Fs)/2: with the spring's energy
// change that is exactly the work -(FsPrev + Fs)/2 du the force absorbs over the step, the trapezoid
// the leapfrog's kinetic energy sees (doc/notes/ledger.md section 4; the end value |Fs| missed the
// change of the cap, a first-order error). Negative only if the force reverses within one step
// while the cap shrinks. Without contact the force resets to zero.
template <class R> EcShear<R> ecShearUpdate(const OverlapRecord<R>& g, const Tri2<R>& vC, const Tri2<R>& vT, R dt, R Ps, R mu, R Fn, R FsPrev)
{
	using std::abs;
	EcShear<R> out;
	if (!(Fn > 0)) return out;
	out.du        = ecRelativeVelocity<R>(g, vC, vT).dot(g.tangent) * dt;
	const R trial = FsPrev - Ps * out.du;
	const R cap   = mu * Fn;
	out.Fs        = trial;
	if (abs(trial) > cap) {
		out.Fs      = trial > 0 ? cap : -cap;
		out.sliding = true;
		if (Ps > 0) out.slipWork = (FsPrev + out.Fs) / 2 * (trial - out.Fs) / Ps;
	}
	if (Ps > 0) out.energy = out.Fs * out.Fs / (2 * Ps);
	return out;
}

// The energy of a shear spring whose contact ends (the caller drops its history): the normal force,
// and with it the cap, has fallen to zero, so the spring slipped its force away and all of it is
// dissipated (doc/notes/ledger.md section 4). The glue books it when it ends the pair.
template <class R> R ecShearRelease(R FsPrev, R Ps) { return Ps > 0 ? FsPrev * FsPrev / (2 * Ps) : R(0); }

template <class R> struct EcForces {
	Tri2<R> con;              // forces on the contactor nodes
	Tri2<R> tar;              // forces on the target nodes
	R       Fn        = 0;    // normal force magnitude (on C along r)
	R       Fs        = 0;    // tangential force on C along t
	R       potential = 0;    // phi = Pn S^2/(2 Sd) (also reported for a contained pair, whose force is zero)
	R       slipWork  = 0;    // dissipated by slip in this step
	R       shearEnergy = 0;  // Fs^2/(2 Ps)
	bool    sliding   = false;
	bool    contained = false; // no force: the caller must fall back (notes A4)
};

// Paper scheme (notes A6): F at P, f_a = N_a^C(P) F on C and f_d = -N_d^T(P) F on T. The shape
// functions reproduce P, so the six forces have zero sum and zero moment about any point.
template <class R> void ecSpreadAtPoint(const OverlapRecord<R>& g, const Vec2<R>& F, Tri2<R>& con, Tri2<R>& tar)
{
	for (int i = 0; i < 3; ++i) {
		con[i] += g.Ncon[i] * F;
		tar[i] -= g.Ntar[i] * F;
	}
}

// Variationally exact normal part: f_a = -phi' dS/dx_a on all six nodes. The dS/dx sum to zero
// and their moment is the rotation of both bodies together, which leaves S unchanged, so this
// differs from the paper scheme only by a self-equilibrated part.
template <class R> void ecSpreadVariational(const OverlapRecord<R>& g, R dphi, Tri2<R>& con, Tri2<R>& tar)
{
	for (int i = 0; i < 3; ++i) {
		con[i] -= dphi * g.dSdxCon[i];
		tar[i] -= dphi * g.dSdxTar[i];
	}
}

// The forces of one pair for one step, given phi' = d phi/dS: Pn S/Sd for the pair's own potential
// (ecContactForces), or the derivative of a potential of a summed overlap of which this pair's S is
// one term (the body-level variant). F_n = phi' |grad S| along r; geometry g of (C, T), nodal
// velocities vC and vT, the shear force of the previous step FsPrev, time step dt. The potential
// itself is the caller's.
template <class R>
EcForces<R> ecPairForces(const OverlapRecord<R>& g, R dphi, const Tri2<R>& vC, const Tri2<R>& vT, R Ps, R mu, R FsPrev, R dt, EcDistribution dist)
{
	EcForces<R> out;
	for (int i = 0; i < 3; ++i)
		out.con[i] = out.tar[i] = Vec2<R>::Zero();
	if (!(g.area > 0)) return out;
	out.contained = g.contained;
	out.Fn        = (g.contained || !(dphi > 0)) ? R(0) : dphi * g.gradNorm;
	if (!(out.Fn > 0)) return out;
	const EcShear<R> sh = ecShearUpdate<R>(g, vC, vT, dt, Ps, mu, out.Fn, FsPrev);
	out.Fs          = sh.Fs;
	out.slipWork    = sh.slipWork;
	out.shearEnergy = sh.energy;
	out.sliding     = sh.sliding;
	if (dist == EcDistribution::Paper) ecSpreadAtPoint<R>(g, Vec2<R>(out.Fn * g.normal + out.Fs * g.tangent), out.con, out.tar);
	else {
		ecSpreadVariational<R>(g, dphi, out.con, out.tar);
		ecSpreadAtPoint<R>(g, Vec2<R>(out.Fs * g.tangent), out.con, out.tar);
	}
	return out;
}

// The whole force law of one pair with its own potential phi = Pn S^2/(2 Sd) (the paper's model).
template <class R> EcForces<R> ecContactForces(const OverlapRecord<R>& g, const Tri2<R>& vC, const Tri2<R>& vT, const EcParams<R>& p, R FsPrev, R dt, EcDistribution dist)
{
	EcForces<R> out = ecPairForces<R>(g, p.Pn * g.area / p.Sd, vC, vT, p.Ps, p.mu, FsPrev, dt, dist);
	if (g.area > 0) out.potential = ecPotential<R>(g.area, p.Pn, p.Sd);
	return out;
}

} // namespace fdem
