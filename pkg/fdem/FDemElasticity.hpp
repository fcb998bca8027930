// Internal forces of the FDEM constant-strain triangles, and the energy ledger of the mesh.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemMat.hpp"
#include "FDemTriangle.hpp"
#include "kernels/Types.hpp"

namespace yade {

class FDemElasticity : public GlobalEngine {
public:
	void action() override;
	// Smallest critical time step of the elements (recomputed when the mesh changes).
	Real criticalTimeStep();
	void postLoad(FDemElasticity&) { cachedBodyCount = 0; }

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
	std::vector<fdem::Tri2<Real>> viscousForces;       // per element, filled only while tracking energy
	std::vector<Vector3r>         wholeStepVelocities; // per body id, filled only while tracking energy
	size_t                   cachedBodyCount = 0;
	Real                     elementsCriticalDt = 0; // all DOFs free: a bound that holds whatever is prescribed
	Real                     maskedCriticalDt   = 0; // only the DOFs the integrator moves
	size_t                   maskSignature      = 0; // of the nodes' blocked x/y DOFs when maskedCriticalDt was computed
	size_t                   blockedSignature() const;
	Real                     computeMaskedCriticalDt() const;
	Real                     prevViscousPower = 0, prevBoundaryPower = 0;
	bool                     havePrevPower = false;

	void rebuildCache();
	void requireStableTimeStep();
	void updateEnergy();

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
		((Real, minJacobian, 1, Attr::readonly, "Smallest J = A/A0 over the elements at the last step."))
		((Real, criticalDt, 0, Attr::readonly, "Critical step of the elements (lumped masses, viscosity included) used by the time-step check [s]: "
		                                       "first the bound with every DOF free; once O.dt exceeds it, the bound over the DOFs the integrator "
		                                       "moves (prescribed node DOFs drop out, +inf when all are prescribed), recomputed whenever the set of "
		                                       "blocked DOFs changes. :yref:`updateCriticalDt<FDemElasticity.updateCriticalDt>` gives the latter.")),
		/* ctor */,
		/* py */ .def("updateCriticalDt", &FDemElasticity::criticalTimeStep, "Recompute and return :yref:`criticalDt<FDemElasticity.criticalDt>` for the current scene.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemElasticity);

} // namespace yade
