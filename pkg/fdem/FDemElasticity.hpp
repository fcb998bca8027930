// Internal forces of the FDEM constant-strain triangles, and the energy ledger of the mesh.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemBodySlots.hpp"
#include "FDemMat.hpp"
#include "FDemTriangle.hpp"
#include "kernels/Types.hpp"

namespace yade {

class FDemElasticity : public GlobalEngine {
public:
	void action() override;
	// Smallest critical time step of the elements (recomputed when the mesh changes).
	Real criticalTimeStep();
	// Ledger of the current state without stepping, for fdem.energy() before the first step.
	void evaluateLedger();
	void postLoad(FDemElasticity&) { cachedBodies.forget(); }

private:
	struct Element {
		Body*            body;
		FDemTriangle*    shape;
		const FDemMat*   mat;
		fdem::Tri2<Real> evaluatedAt; // node positions of the last evaluation
		bool             evaluated = false;
	};
	// Nodes held still (x and y blocked, zero velocity) at the positions of the last evaluation:
	// the element's state cannot have changed, so it need not be evaluated again.
	static bool unchanged(const Element& e);
	std::vector<Element>     elements;   // every FDemTriangle of the scene
	std::vector<Body*>       meshNodes;  // every FDemNode body of the scene
	FDemBodySlots                 cachedBodies; // the container the cache was built from (keeps the pointers above valid)
	std::vector<fdem::Tri2<Real>> viscousForces;       // per element, filled only while tracking energy
	std::vector<Vector3r>         wholeStepVelocities; // per body id, filled only while tracking energy
	Real                     elementsCriticalDt = 0; // all DOFs free: a bound that holds whatever is prescribed
	Real                     maskedCriticalDt   = 0; // only the DOFs the integrator moves
	size_t                   maskSignature      = 0; // of the nodes' blocked x/y DOFs when maskedCriticalDt was computed
	size_t                   blockedSignature() const;
	Real                     computeMaskedCriticalDt() const;

	struct LedgerTotals;
	template <class ForceOn> LedgerTotals ledgerTotals(const ForceOn& forceOn, bool velocitiesAreWholeStep);
	void rebuildCache();
	void requireIntegratorMovesBodies() const;
	void requireStableTimeStep();
	void updateEnergy(bool velocitiesAreWholeStep);
	void startAtHalfStep();

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemElasticity, GlobalEngine,
		"Adds the internal nodal forces of every :yref:`FDemTriangle` (finite-strain law of Cai et al. 2023, Eq. 8, with "
		"viscous damping eta D) and moves each element body to its centroid. Runs in parallel over elements. Place it "
		"after the :yref:`InteractionLoop` and before :yref:`NewtonIntegrator`. It stops the simulation with an error "
		"when an element inverts (J <= 0), when forces become non-finite, or when :yref:`O.dt<Omega.dt>` exceeds the "
		"critical step of the elements (see :yref:`criticalDt<FDemElasticity.criticalDt>`).\n\n"
		"With :yref:`trackEnergy<FDemElasticity.trackEnergy>` it also keeps the mesh's energy ledger, evaluated at whole "
		"steps (velocities synchronised from the leapfrog half steps with the current total nodal forces), so "
		"kinetic + strain + gravity (+ contact) - boundary work + dissipation stays constant to O(dt^2).\n\n"
		"Elements whose three nodes are held still (x and y blocked, zero velocity) where they were at the element's last "
		"evaluation are not evaluated again: their stress and energy cannot change, and forces on fully blocked nodes move "
		"nothing. A fixed base thus costs (almost) nothing per step; its internal forces are then not re-added to the "
		"nodes' force totals (contact forces are).",
		((bool, trackEnergy, true, , "Keep the energy ledger (costs one pass over the nodes per step)."))
		((bool, checkTimeStep, true, , "Stop with an error when O.dt exceeds the critical step of the elements."))
		((Real, strainEnergy, 0, Attr::readonly, "Total strain energy of the elements at the last step [J/m]."))
		((Real, kineticEnergy, 0, Attr::readonly, "Kinetic energy of the nodes at the last whole step [J/m] (tracked only)."))
		((Real, gravityEnergy, 0, Attr::readonly, "Gravitational potential -sum m g.x of the nodes [J/m], g from NewtonIntegrator (tracked only)."))
		((Real, viscousDissipation, 0, Attr::readonly, "Cumulative work dissipated by the viscous term eta D [J/m] (tracked only)."))
		((Real, boundaryWork, 0, Attr::readonly, "Cumulative work done on the mesh through blocked (prescribed) node DOFs [J/m] (tracked only)."))
		((Real, prevViscousPower, 0, Attr::readonly, "Viscous power at the last whole step [W/m], the trapezoid's left end for the next (saved, so a resumed run loses no increment)."))
		((Real, prevBoundaryPower, 0, Attr::readonly, "Boundary power at the last whole step [W/m], as :yref:`prevViscousPower<FDemElasticity.prevViscousPower>`."))
		((bool, havePrevPower, false, Attr::readonly, "Whether the powers of a previous whole step are known (false only before the first tracked step)."))
		((bool, halfStepStart, false, , "Start the leapfrog at a half step: on the first step (O.iter = 0) set each free DOF of the mesh nodes to "
		                                 "v0 - dt/2 a0, so that NewtonIntegrator's kick gives v(dt/2) = v0 + dt/2 a0 and the given velocities are "
		                                 "those at t = 0. Off, YADE's convention: the given velocity is v(-dt/2), so v(dt/2) = v0 + dt a0, and "
		                                 "displacements carry an O(dt) offset (a block from rest under a constant acceleration a moves "
		                                 "a t (t + dt)/2 instead of a t^2/2). Only the FDemNode bodies are shifted; gravity is NewtonIntegrator's."))
		((bool, firstStepDone, false, Attr::readonly, "Set by the first step; saved, so a loaded scene does not start (half step) again."))
		((Real, minJacobian, 1, Attr::readonly, "Smallest J = A/A0 over the elements at the last step."))
		((Real, criticalDt, 0, Attr::readonly, "Critical step of the elements (lumped masses, viscosity included) used by the time-step check [s]: "
		                                       "first the bound with every DOF free; once O.dt exceeds it, the bound over the DOFs the integrator "
		                                       "moves (prescribed node DOFs drop out, +inf when all are prescribed), recomputed whenever the set of "
		                                       "blocked DOFs changes. :yref:`updateCriticalDt<FDemElasticity.updateCriticalDt>` gives the latter.")),
		/* ctor */,
		/* py */ .def("updateCriticalDt", &FDemElasticity::criticalTimeStep, "Recompute and return :yref:`criticalDt<FDemElasticity.criticalDt>` for the current scene.")
		.def("evaluateLedger", &FDemElasticity::evaluateLedger, "Set :yref:`strainEnergy<FDemElasticity.strainEnergy>`, :yref:`kineticEnergy<FDemElasticity.kineticEnergy>` "
		     "and :yref:`gravityEnergy<FDemElasticity.gravityEnergy>` to the ledger of the current state at t = O.time, as the next step will report it "
		     "(whole-step velocities by :yref:`halfStepStart<FDemElasticity.halfStepStart>`'s convention, from the elastic forces and gravity: contact "
		     "forces are not known before the contact laws run), without stepping or touching forces. Only before the first step.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemElasticity);

} // namespace yade
