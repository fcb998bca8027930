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

namespace fdem::arrays {

// The work the elements' viscous corner forces (3 per element) do in a kick of `weight` [s] at the
// nodes' mean velocities of the kick (positive while they dissipate).
template <class R> R viscousKickWork(const Vec2s<R>& viscous, const std::vector<int>& triangles, R weight, const Vec2s<R>& mean)
{
	R w = 0;
	for (size_t k = 0; k < triangles.size() / 3; ++k)
		w += viscousPower<R>({ viscous[3 * k], viscous[3 * k + 1], viscous[3 * k + 2] }, cornerValues<R>(mean, triangles, k));
	return weight * w;
}

} // namespace fdem::arrays
