// The bodies in contact on a fast clock (FDemMeshStep.substeps = k > 1): a multi-rate impulse
// scheme for the stiff, brief contacts that the global step resolves by a few steps only
// (doc/notes/ledger.md section 12). YADE-free.
//
// Conventions:
// - A mesh body is on the fast clock in a step when the contact pass found element pairs of it
//   within the Verlet margin of another body's (or of another piece of its own): every force on
//   its nodes then kicks every h = dt/k, the body stepping as the plain leapfrog at h. The others
//   step once by dt. Two bodies that may touch are on the same clock, so no contact, element or
//   node couples the two clocks: the only coupling is in time, where a body changes clock.
// - In the kick-drift form the leapfrog has: at whole step n every force F (gravity's m g
//   included) is known at x_n, and a node is kicked by the previous step's trailing half kick and
//   this step's leading one together, w_A F + w_B F, with w = h/2 on the fast clock and dt/2 on the
//   slow one, A the clock of the step before and B this one's (each half kick with its own step's
//   clock, which keeps a switch between clocks second order, ledger.md section 11); then it drifts
//   by h (fast) or dt (slow); a fast body then takes k - 1 more plain steps of h.
// - The ledger: kinetic energy at the whole-step velocity v_n = v + w_A F / m, and the works of the
//   viscous forces, the prescribed DOFs' reactions and the nodal loads booked per kick as
//   impulse . (velocity before + velocity after) / 2 (kernels/Ledger.hpp, kickNode), which
//   telescopes with the kinetic energy exactly (it changes by that much in each kick and not in a
//   drift); what is left is the potentials' own O(dt^2) and O(h^2) against their work.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "arrays/MeshPasses.hpp"
#include "kernels/Ledger.hpp"
#include <array>
#include <vector>

namespace fdem::arrays {

// What the whole step's two half kicks of a mesh give: the works of each (the trailing one's are
// the step before's), and the kinetic and gravity energy at the whole step.
template <class R> struct HalfKicks {
	KickWorks<R> trail, lead;
	R            kinetic = 0, gravity = 0;
};

// The whole step's kicks of a mesh's nodes (see the conventions): the trailing half kick of weight
// wA and the leading one of wB of the total force f + m g (load: the nodal loads' part of f), then
// the drift; trailMean and leadMean get each kick's mean velocities (the viscous works'). startNow:
// the given velocities are the whole step's (a half-step start).
template <class R>
HalfKicks<R> wholeStepKicks(const std::vector<R>& mass, const Vec2s<R>& f, const std::vector<int>& prescribed, const Vec2s<R>* load, const Vec2<R>& g, R wA,
                            R wB, R drift, bool startNow, Vec2s<R>& v, Vec2s<R>& x, Vec2s<R>& trailMean, Vec2s<R>& leadMean)
{
	HalfKicks<R> k;
	const long   n = (long)x.size();
	trailMean.resize(n);
	leadMean.resize(n);
	for (long i = 0; i < n; ++i) {
		const R                   mi    = mass[i];
		const std::array<bool, 2> held  = prescribedDofs(prescribed[i]);
		const Vec2<R>             F     = f[i] + mi * g;
		const Vec2<R>             loadI = load ? (*load)[i] : Vec2<R>::Zero();
		Vec2<R>                   before = v[i];
		if (startNow) // start where the trailing half kick lands on the given velocity
			for (int d = 0; d < 2; ++d)
				if (!held[d]) before[d] -= wA * F[d] / mi;
		const Vec2<R> whole = kickNode<R>(before, wA * F, wA * loadI, mi, held, k.trail);
		const Vec2<R> after = kickNode<R>(whole, wB * F, wB * loadI, mi, held, k.lead);
		trailMean[i]        = (before + whole) / 2;
		leadMean[i]         = (whole + after) / 2;
		k.kinetic += mi * whole.squaredNorm() / 2;
		k.gravity -= mi * g.dot(x[i]);
		v[i] = after;
		x[i] += drift * after;
	}
	return k;
}

// A fast step's kicks of weight h of the total force f + m g and drifts by h; mean gets each
// kick's mean velocities, works the boundary work.
template <class R>
void fastKicks(const std::vector<R>& mass, const Vec2s<R>& f, const std::vector<int>& prescribed, const Vec2s<R>* load, const Vec2<R>& g, R h, Vec2s<R>& v,
               Vec2s<R>& x, Vec2s<R>& mean, KickWorks<R>& works)
{
	const long n = (long)x.size();
	mean.resize(n);
	for (long i = 0; i < n; ++i) {
		const Vec2<R> after = kickNode<R>(v[i], h * (f[i] + mass[i] * g), load ? Vec2<R>(h * (*load)[i]) : Vec2<R>::Zero(), mass[i],
		                                  prescribedDofs(prescribed[i]), works);
		mean[i]             = (v[i] + after) / 2;
		v[i]                = after;
		x[i] += h * after;
	}
}

} // namespace fdem::arrays
