// The step of the FDEM bodies held as arrays (FDemMesh): element law, nodal forces, energy ledger
// and central differences, one pass over contiguous arrays each.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <core/GlobalEngine.hpp>
#include "FDemBodySlots.hpp"
#include "FDemMat.hpp"
#include "FDemMesh.hpp"
#include "arrays/Substeps.hpp"

namespace yade {

class NewtonIntegrator;

class FDemMeshStep : public GlobalEngine {
public:
	void action() override;
	// Smallest critical step of the meshes' elements over the DOFs the integrator moves [s].
	Real criticalTimeStep();
	// Ledger of the current state without stepping, for fdem.energy() before the first step.
	void evaluateLedger();
	void postLoad(FDemMeshStep&) { cachedBodies.forget(); }
	// The scene's FDemMeshStep.substeps (1 without that engine): the contact and the joints kick every dt/k on the fast clock.
	static int substepsIn(const Scene& scene);

private:
	struct Mesh {
		Body*          body;
		FDemMesh*      shape;
		const FDemMat* mat;
		long           checkedRevision = -1; // shape->revision when validated and its critical step computed
		Real           criticalDt      = 0;
	};
	std::vector<Mesh> meshes;
	FDemBodySlots     cachedBodies;
	int               nonviscDampIndex = -1; // NewtonIntegrator's ledger entry of its numerical damping

	struct Totals {
		Real                     kinetic = 0, gravity = 0, strain = 0;
		fdem::LedgerPowers<Real> powers { 0, 0 };
	};
	void                    rebuildCache();
	static void             requireIntegratorMoves(const Body& b, int mask); // throws naming a body no engine would move
	void                    refresh(Mesh& m); // validate and recompute the critical step after an array change
	const NewtonIntegrator* newton() const;
	// The element pass of mesh m with its nodal forces and strain energy (into t), and where `motion`
	// is given the kick and drift after `*beforeKick` (null: nothing before it), in one parallel
	// region (arrays/MeshPasses.hpp meshStep); a node out of the body's bound asks for the collider.
	template <class BeforeKick = fdem::arrays::NothingBeforeKick>
	void stepElements(Mesh& m, bool ledger, Totals& t, const fdem::arrays::NodeMotion<Real>* motion = nullptr, const BeforeKick* beforeKick = nullptr);
	// A mirror of another rank's mesh (fdem.mpi): 'force' becomes the contact forces this rank's
	// pairs put on it this step (what a master's body gets back), not integrated here.
	static void             takeMirrorForces(FDemMesh& mesh);
	void                    addLedger(Mesh& m, const fdem::Vec2<Real>& g, bool velocitiesAreWholeStep, Totals& t);
	void                    bookLedger(const Totals& t);
	[[noreturn]] void       throwInverted(const Mesh& m, long element, Real J) const;
	// substeps > 1 (arrays/Substeps.hpp): the step with the bodies in contact on the fast clock.
	void                    checkSubstepsApply(const NewtonIntegrator* integrator) const;
	void                    stepSubstepped(const fdem::Vec2<Real>& g, bool startNow);
	void                    fastStep(Mesh& m, const fdem::Vec2<Real>& g, Real h, fdem::KickWorks<Real>& works);
	// the scheme's scratch (not saved): the nodes' mean velocities of the two half kicks, and a fast
	// step's element outputs and nodal forces (a mesh's own stay those of the whole step)
	std::vector<Vector2r>              trailMean, leadMean, fastForce;
	fdem::arrays::ElementOutputs<Real> fastOut;

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FDemMeshStep, GlobalEngine,
		"Steps every :yref:`FDemMesh` of the scene: the element law of Cai et al. 2023, Eq. 8 with viscous damping "
		"(kernels/Cst.hpp) on every element, the nodal forces gathered per node in a fixed order (the same for any number of "
		"threads) with the meshes' nodal loads (:yref:`FDemMesh.load`), the energy ledger at whole steps, and central differences exactly as :yref:`NewtonIntegrator`'s (its "
		"gravity, and its numerical damping with its energy entry 'nonviscDamp', a settling aid the FDEM ledger leaves out). In a distributed run (fdem.mpi) it steps only this rank's meshes. Each is one pass over the mesh's arrays (arrays/MeshPasses.hpp), parallel over "
		"elements and nodes. Place it before :yref:`NewtonIntegrator`. It stops the run with an error when an element inverts "
		"(J <= 0), when O.dt exceeds the critical step of the elements, when a mesh's arrays are inconsistent, or when a "
		"body that is neither a mesh nor blocked at rest has no bit of NewtonIntegrator.mask (nothing would move it).\n\n"
		"With :yref:`trackEnergy<FDemMeshStep.trackEnergy>` it keeps the meshes' energy ledger, evaluated at whole steps "
		"(velocities synchronised from the leapfrog half steps with the current total nodal forces), so kinetic + strain + "
		"gravity (+ contact) - boundary work + dissipation stays constant to O(dt^2); fdem.energy() reads it.",
		((bool, trackEnergy, true, , "Keep the energy ledger."))
		((bool, checkTimeStep, true, , "Stop with an error when O.dt exceeds the critical step of the elements."))
		((int, substeps, 1, , "k >= 1: the mesh bodies in contact on a clock k times faster than O.dt (a multi-rate scheme, arrays/Substeps.hpp, doc/notes/ledger.md section 12). A body with element pairs within the Verlet margin of another body's (or of another piece of itself) steps k times by O.dt/k in the step, its joints (FDemMeshJoints), its contact pairs (FDemMeshContact, their shear increments over O.dt/k) and its elements evaluated each time; the others step once by O.dt. Resolves stiff, brief contacts that O.dt resolves by a few steps only (the paper's 3.1 collision at P_n = 3 E: omega dt ~ 0.8) at k times the cost of the steps and bodies in contact. The ledger books its works per kick, those after the whole step at the next (pendingDissipation, pendingBoundaryWork). 1 (default): the plain leapfrog, bit for bit. Not with NewtonIntegrator's numerical damping or fdem.mpi mirrors."))
		((bool, halfStepStart, false, , "Start the leapfrog at a half step: on the first step (O.iter = 0) set each free DOF of the meshes' nodes to "
		                                 "v0 - dt/2 a0, so that the kick gives v(dt/2) = v0 + dt/2 a0 and the given velocities are those at t = 0. Off, "
		                                 "YADE's convention: the given velocity is v(-dt/2), so v(dt/2) = v0 + dt a0, and displacements carry an O(dt) "
		                                 "offset (a block from rest under a constant acceleration a moves a t (t + dt)/2 instead of a t^2/2)."))
		((Real, strainEnergy, 0, Attr::readonly, "Total strain energy of the meshes at the last step [J/m]."))
		((Real, kineticEnergy, 0, Attr::readonly, "Kinetic energy of the meshes' nodes at the last whole step [J/m] (tracked only)."))
		((Real, gravityEnergy, 0, Attr::readonly, "Gravitational potential -sum m g.x of the meshes' nodes [J/m] (tracked only)."))
		((Real, viscousDissipation, 0, Attr::readonly, "Cumulative work dissipated by eta D [J/m] (tracked only)."))
		((Real, boundaryWork, 0, Attr::readonly, "Cumulative work done through prescribed DOFs and by the nodal loads (:yref:`FDemMesh.load`) [J/m] (tracked only)."))
		((Real, prevViscousPower, 0, Attr::readonly, "Viscous power at the last whole step [W/m] (saved: a resumed run loses no increment)."))
		((Real, prevBoundaryPower, 0, Attr::readonly, "Boundary power (nodal loads' included) at the last whole step [W/m]."))
		((bool, havePrevPower, false, Attr::readonly, "Whether the powers of a previous whole step are known."))
		((Real, pendingDissipation, 0, Attr::readonly, ":yref:`substeps<FDemMeshStep.substeps>` > 1: the viscous work of the kicks after the last whole step [J/m], booked at the next one (saved)."))
		((Real, pendingBoundaryWork, 0, Attr::readonly, "The same for the boundary work [J/m]."))
		((bool, firstStepDone, false, Attr::readonly, "Whether this engine has stepped (the half-step start happens once)."))
		((Real, minJacobian, 1, Attr::readonly, "Smallest J = A/A0 over the meshes' elements at the last step."))
		((Real, criticalDt, 0, Attr::readonly, "Critical step of the meshes' elements over the moving DOFs [s] (+inf if none), as last computed."))
		((long, meshCount, 0, Attr::readonly, "Number of FDemMesh bodies stepped.")),
		/* ctor */,
		/* py */
		.def("criticalTimeStep", &FDemMeshStep::criticalTimeStep, "Recompute and return :yref:`criticalDt<FDemMeshStep.criticalDt>`.")
		.def("evaluateLedger", &FDemMeshStep::evaluateLedger, "Fill the ledger of the current state without stepping (before the first step only).")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(FDemMeshStep);

} // namespace yade
