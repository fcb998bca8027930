// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMeshStep.hpp"
#include "FDemMeshContact.hpp"
#include "FDemMeshJoints.hpp"
#include "FDemRanks.hpp"
#include <core/Bound.hpp>
#include <core/Scene.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemMeshStep));
CREATE_LOGGER(FDemMeshStep);

namespace {
	fdem::Lame<Real> lameOf(const FDemMat& m) { return fdem::lameConstants<Real>(m.young, m.poisson, m.planeStress); }

	// The joints' and contacts' forces of the step, where the mesh has them (cleared by the element pass).
	std::vector<Vector2r>* interactionForces(FDemMesh& mesh) { return mesh.interactionForce.size() == mesh.force.size() ? &mesh.interactionForce : nullptr; }

	// A body's bound in the plane; none before the collider's first run.
	std::optional<fdem::arrays::Box<Real>> boundBox(const Body& b)
	{
		if (!b.bound) return std::nullopt;
		return fdem::arrays::Box<Real> { b.bound->min.head<2>(), b.bound->max.head<2>() };
	}

	// The critical step of one mesh's elements over the DOFs the integrator moves (kept on the mesh).
	Real meshCriticalDt(FDemMesh& mesh, const FDemMat& mat)
	{
		const std::array<Real, 5> material { mat.young, mat.poisson, mat.density, mat.damping, Real(mat.planeStress) };
		auto&                     cached = mesh.criticalStep;
		if (cached.revision == mesh.revision && cached.material == material) return cached.dt;
		Real dt = std::numeric_limits<Real>::infinity();
		for (long k = 0; k < mesh.elementCount(); ++k) {
			std::array<bool, 6> free;
			for (int c = 0; c < 3; ++c)
				for (int d = 0; d < 2; ++d)
					free[2 * c + d] = !(mesh.prescribed[mesh.triangles[3 * k + c]] & (1 << d));
			dt = std::min(
			        dt,
			        fdem::cstCriticalTimeStep<Real>(
			                fdem::arrays::cornerValues<Real>(mesh.refPos, mesh.triangles, k), lameOf(mat), mat.damping, mat.density, free));
		}
		cached = { mesh.revision, material, dt };
		return dt;
	}
}

int FDemMeshStep::substepsIn(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (auto s = dynamic_cast<const FDemMeshStep*>(e.get())) return std::max(1, s->substeps);
	return 1;
}

const NewtonIntegrator* FDemMeshStep::newton() const
{
	for (const auto& e : scene->engines)
		if (auto n = dynamic_cast<const NewtonIntegrator*>(e.get())) return n;
	return nullptr;
}

// fdem.engines gives NewtonIntegrator a mask of YADE's default bit and the mesh bodies' (which it
// leaves at rest: this engine moves their nodes). Any other body without one of its bits would
// silently stand still: refuse it, unless it is fully blocked and at rest (nothing to integrate).
void FDemMeshStep::requireIntegratorMoves(const Body& b, int mask)
{
	if (mask <= 0 || b.maskCompatible(mask)) return;
	const State& s = *b.state;
	if (s.blockedDOFs == State::DOF_ALL && s.vel == Vector3r::Zero() && s.angVel == Vector3r::Zero()) return;
	throw std::invalid_argument("FDemMeshStep: body #" + std::to_string(b.id) + " (groupMask " + std::to_string(b.groupMask)
	                            + ") has no bit of NewtonIntegrator.mask = " + std::to_string(mask)
	                            + ", so NewtonIntegrator would not move it. Set bit 0 of its groupMask (YADE's default groupMask is 1), "
	                              "or set NewtonIntegrator.mask = -1 to integrate every body.");
}

void FDemMeshStep::rebuildCache()
{
	meshes.clear();
	const NewtonIntegrator* integrator = newton();
	const int               mask       = integrator ? integrator->mask : -1;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape) continue;
		auto mesh = dynamic_cast<FDemMesh*>(b->shape.get());
		if (!mesh) {
			requireIntegratorMoves(*b, mask);
			continue;
		}
		auto mat = dynamic_cast<const FDemMat*>(b->material.get());
		if (!mat) throw std::invalid_argument("FDemMeshStep: mesh body #" + std::to_string(b->id) + " has no FDemMat material");
		mat->validate();
		meshes.push_back({ b.get(), mesh, mat });
	}
	meshCount = (long)meshes.size();
	cachedBodies.remember(*scene->bodies);
}

void FDemMeshStep::refresh(Mesh& m)
{
	if (m.checkedRevision == m.shape->revision) return;
	try {
		m.shape->validate();
	} catch (const std::invalid_argument& e) {
		throw std::invalid_argument("mesh body #" + std::to_string(m.body->id) + ": " + e.what());
	}
	m.shape->force.assign(m.shape->nodeCount(), Vector2r::Zero());
	m.criticalDt      = meshCriticalDt(*m.shape, *m.mat);
	m.checkedRevision = m.shape->revision;
}

Real FDemMeshStep::criticalTimeStep()
{
	if (!scene) scene = Omega::instance().getScene().get();
	rebuildCache();
	criticalDt = std::numeric_limits<Real>::infinity();
	for (Mesh& m : meshes) {
		if (!fdemRanks::ownedHere(*scene, *m.body)) continue;
		m.checkedRevision = -1;
		refresh(m);
		criticalDt = std::min(criticalDt, m.criticalDt);
	}
	return criticalDt;
}

template <class BeforeKick>
void FDemMeshStep::stepElements(Mesh& m, bool ledger, Totals& t, const fdem::arrays::NodeMotion<Real>* motion, const BeforeKick* beforeKick)
{
	FDemMesh&   mesh    = *m.shape;
	const auto* corners = mesh.sharedCorners();
	mesh.elementOut.resize(mesh.elementCount(), ledger, corners != nullptr);
	const auto box = motion ? boundBox(*m.body) : std::nullopt;
	// with this step's joint and contact forces, then cleared for the next, and the nodal loads
	const auto r = fdem::arrays::meshStep<Real>(mesh.references(), lameOf(*m.mat), m.mat->damping, mesh.triangles, corners, motion, box ? &*box : nullptr,
	                                            mesh.pos, mesh.vel, mesh.force, interactionForces(mesh), mesh.loads(), mesh.elementOut, beforeKick);
	if (r.elements.badElement >= 0) throwInverted(m, r.elements.badElement, r.elements.minJacobian);
	t.strain += r.elements.strainEnergy;
	minJacobian = std::min(minJacobian, r.elements.minJacobian);
	// A node out of its body's (swept) bound: the collider must run before the next contact pass,
	// which it would not do by itself (NewtonIntegrator sees the mesh body at rest, not its nodes).
	if (!r.inside) scene->doSort = true;
}

void FDemMeshStep::throwInverted(const Mesh& m, long k, Real J) const
{
	const FDemMesh&    mesh = *m.shape;
	std::ostringstream msg;
	msg << "FDemMeshStep: element " << k << " (nodes " << mesh.triangles[3 * k] << ", " << mesh.triangles[3 * k + 1] << ", " << mesh.triangles[3 * k + 2];
	if (!mesh.elementPiece.empty()) msg << "; piece " << mesh.elementPiece[k]; // a group: which of its bodies
	msg << ") of mesh body #" << m.body->id << " (discrete body " << mesh.discreteBody << ") has J = A/A0 = " << J << " at iteration " << scene->iter
	    << ": the element inverted or the run went unstable (too large a time step or penetration?).";
	throw std::runtime_error(msg.str());
}

void FDemMeshStep::takeMirrorForces(FDemMesh& mesh)
{
	if (mesh.interactionForce.size() != mesh.pos.size()) mesh.interactionForce.assign(mesh.pos.size(), Vector2r::Zero());
	mesh.force.swap(mesh.interactionForce);
	mesh.interactionForce.assign(mesh.pos.size(), Vector2r::Zero());
}

void FDemMeshStep::addLedger(Mesh& m, const fdem::Vec2<Real>& g, bool velocitiesAreWholeStep, Totals& t)
{
	FDemMesh&  mesh = *m.shape;
	const auto s    = fdem::arrays::ledgerSums<Real>(
                mesh.mass,
                mesh.pos,
                mesh.vel,
                mesh.force,
                mesh.prescribed,
                g,
                scene->dt,
                velocitiesAreWholeStep,
                mesh.triangles,
                mesh.elementOut.cornerViscousForce,
                mesh.wholeStepVelocity,
                mesh.loads());
	t.kinetic += s.kinetic;
	t.gravity += s.gravity;
	t.powers.viscous += s.powers.viscous;
	t.powers.boundary += s.powers.boundary;
}

void FDemMeshStep::bookLedger(const Totals& t)
{
	if (havePrevPower) {
		const auto w = fdem::workIncrements<Real>({ prevViscousPower, prevBoundaryPower }, t.powers, scene->dt);
		viscousDissipation += w.dissipation + pendingDissipation; // pending: after substepped steps (0 otherwise)
		boundaryWork += w.boundaryWork + pendingBoundaryWork;
	}
	pendingDissipation  = 0;
	pendingBoundaryWork = 0;
	prevViscousPower  = t.powers.viscous;
	prevBoundaryPower = t.powers.boundary;
	havePrevPower     = true;
	kineticEnergy     = t.kinetic;
	gravityEnergy     = t.gravity;
}

void FDemMeshStep::action()
{
	if (cachedBodies.changed(*scene->bodies)) rebuildCache();
	if (meshes.empty()) return;
	const NewtonIntegrator* integrator = newton();
	const fdem::Vec2<Real>  g          = integrator ? fdem::Vec2<Real>(integrator->gravity.head<2>()) : fdem::Vec2<Real>::Zero();
	// NewtonIntegrator's numerical damping on the nodes too, as it damps YADE's bodies (a settling aid:
	// the element law's viscosity eta is the FDEM damping).
	fdem::arrays::NumericalDamping<Real> damping;
	if (integrator) damping = { integrator->damping, integrator->dampGravity };
	criticalDt               = std::numeric_limits<Real>::infinity();
	for (Mesh& m : meshes) {
		if (!fdemRanks::ownedHere(*scene, *m.body)) continue;
		refresh(m);
		criticalDt = std::min(criticalDt, m.criticalDt);
	}
	if (checkTimeStep && scene->dt > criticalDt) {
		std::ostringstream msg;
		msg << "FDemMeshStep: time step O.dt = " << scene->dt << " s exceeds the critical step " << criticalDt
		    << " s of the meshes' elements (central differences with lumped masses and viscosity); the run would go unstable. "
		       "Use O.dt = fdem.stable_dt(), or fdem.engines(dt='auto').";
		throw std::runtime_error(msg.str());
	}
	checkSubstepsApply(integrator);
	const bool track    = trackEnergy;
	const bool startNow = halfStepStart && !firstStepDone && scene->iter == 0;
	minJacobian         = std::numeric_limits<Real>::infinity();
	if (substeps > 1) {
		stepSubstepped(g, startNow);
		return;
	}
	Totals t;
	for (Mesh& m : meshes) {
		FDemMesh& mesh = *m.shape;
		if (!fdemRanks::ownedHere(*scene, *m.body)) { // a mirror (fdem.mpi): its owner steps it
			takeMirrorForces(mesh);
			continue;
		}
		mesh.fastClock = false; // a plain step after substepped ones
		// the ledger's sums and the half-step start read the forces before the kick
		const bool dampingWork = damping.damping != 0 && scene->trackEnergy;
		const auto beforeKick  = [&] {
			if (track) addLedger(m, g, startNow, t);
			if (startNow) fdem::arrays::startAtHalfStep<Real>(mesh.mass, mesh.force, mesh.prescribed, g, scene->dt, mesh.vel);
			if (dampingWork)
				scene->energy->add(fdem::arrays::numericalDampingWork<Real>(mesh.mass, mesh.force, mesh.vel, g, scene->dt, damping.damping), "nonviscDamp",
				                   nonviscDampIndex, /*cumulative*/ false);
		};
		const fdem::arrays::NodeMotion<Real> motion { mesh.mass, mesh.prescribed, g, scene->dt, damping };
		stepElements(m, track, t, &motion, track || startNow || dampingWork ? &beforeKick : nullptr);
	}
	strainEnergy = t.strain;
	if (track) bookLedger(t);
	firstStepDone = true;
}

void FDemMeshStep::checkSubstepsApply(const NewtonIntegrator* integrator) const
{
	if (substeps < 1) throw std::invalid_argument("FDemMeshStep.substeps = " + std::to_string(substeps) + " must be >= 1 (1: the plain leapfrog)");
	if (substeps == 1) return;
	const std::string what = "FDemMeshStep.substeps = " + std::to_string(substeps) + ": ";
	if (integrator && integrator->damping != 0)
		throw std::invalid_argument(what + "not with NewtonIntegrator.damping = " + std::to_string(integrator->damping)
		                            + " (numerical damping has no fast clock); set substeps = 1 or the damping to 0");
	for (const Mesh& m : meshes) {
		if (!fdemRanks::ownedHere(*scene, *m.body))
			throw std::invalid_argument(what + "not in a distributed run (mesh body #" + std::to_string(m.body->id) + " is another rank's)");
	}
}

// arrays/Substeps.hpp's step: the whole scene's forces at x_n (the engines before this one and the
// element pass), the combined half kicks of the two steps' clocks, the drifts, then the fast bodies'
// k - 1 more steps of h.
void FDemMeshStep::stepSubstepped(const fdem::Vec2<Real>& g, bool startNow)
{
	const Real       dt = scene->dt, h = dt / substeps;
	const bool       track     = trackEnergy;
	const bool       afterStep = havePrevPower; // a step before: its trailing half kick's works are this step's to book
	FDemMeshContact* contact   = nullptr;
	FDemMeshJoints*  joints    = nullptr;
	for (const auto& e : scene->engines) {
		if (auto c = dynamic_cast<FDemMeshContact*>(e.get())) contact = c;
		if (auto j = dynamic_cast<FDemMeshJoints*>(e.get())) joints = j;
	}
	Totals t;
	// The ledger is of whole step n: the works up to x_n are booked now (the step before's pending
	// ones: a plain step's trapezoid half, or a substepped step's kicks after its whole step; and
	// this step's trailing half kicks), those of this step's leading half kicks and fast steps at
	// the next whole step (pendingDissipation, pendingBoundaryWork).
	fdem::KickWorks<Real> booked, pending;
	booked.dissipation = dt / 2 * prevViscousPower + pendingDissipation;
	booked.boundary    = dt / 2 * prevBoundaryPower + pendingBoundaryWork;
	bool anyFast       = false;
	for (Mesh& m : meshes) {
		FDemMesh& mesh = *m.shape;
		stepElements(m, track, t);
		const bool fast = mesh.contactNear;
		const Real wA = (mesh.fastClock ? h : dt) / 2, wB = (fast ? h : dt) / 2; // the two half kicks' weights
		auto       k  = fdem::arrays::wholeStepKicks<Real>(mesh.mass, mesh.force, mesh.prescribed, mesh.loads(), g, wA, wB, fast ? h : dt, startNow, mesh.vel,
                                                        mesh.pos, trailMean, leadMean);
		t.kinetic += k.kinetic;
		t.gravity += k.gravity;
		if (track && !mesh.elementOut.cornerViscousForce.empty()) {
			k.trail.dissipation += wA * fdem::arrays::elementsViscousPower<Real>(mesh.elementOut.cornerViscousForce, mesh.triangles, trailMean);
			k.lead.dissipation += wB * fdem::arrays::elementsViscousPower<Real>(mesh.elementOut.cornerViscousForce, mesh.triangles, leadMean);
		}
		pending.dissipation += k.lead.dissipation;
		pending.boundary += k.lead.boundary;
		if (afterStep) {
			booked.dissipation += k.trail.dissipation;
			booked.boundary += k.trail.boundary;
		}
		mesh.fastClock = fast;
		anyFast        = anyFast || fast;
	}
	for (int j = 1; j < substeps && anyFast; ++j) {
		if (joints) joints->substepPass(); // in the engines' order: joints, contact, then the elements
		if (contact) contact->substepPass(h);
		for (Mesh& m : meshes)
			fastStep(m, g, h, pending);
	}
	for (Mesh& m : meshes) // the collider's run, as the plain step asks for it
		if (const auto box = boundBox(*m.body); box && !fdem::arrays::insideBox<Real>(m.shape->pos, *box)) scene->doSort = true;
	strainEnergy = t.strain;
	if (track) {
		viscousDissipation += booked.dissipation;
		boundaryWork += booked.boundary;
		pendingDissipation  = pending.dissipation; // the next step books them, substepped or plain
		pendingBoundaryWork = pending.boundary;
		prevViscousPower    = 0; // booked per kick: no trapezoid half is left
		prevBoundaryPower   = 0;
		havePrevPower       = true;
		kineticEnergy       = t.kinetic;
		gravityEnergy       = t.gravity;
	}
	firstStepDone = true;
}

// One more step of h of a body on the fast clock at its current positions: its elements and the
// contact forces of the pass just made, every free DOF kicked by h and drifted by h. Its outputs
// (forces, stresses) stay the whole step's.
void FDemMeshStep::fastStep(Mesh& m, const fdem::Vec2<Real>& g, Real h, fdem::KickWorks<Real>& works)
{
	FDemMesh&  mesh = *m.shape;
	const long N    = mesh.nodeCount();
	// a body on the slow clock has no pair (both bodies of a pair within the margin are fast) nor
	// joint in the fast passes
	if (!mesh.fastClock) return;
	const bool ledger = trackEnergy;
	const auto* corners = mesh.sharedCorners();
	fastOut.resize(mesh.elementCount(), ledger, corners != nullptr);
	fastForce.resize(N);
	const auto r = fdem::arrays::elementForces<Real>(mesh.references(), lameOf(*m.mat), m.mat->damping, mesh.pos, mesh.vel, mesh.triangles, corners, fastOut,
	                                                 fastForce, &mesh.interactionForce, mesh.loads());
	if (r.badElement >= 0) throwInverted(m, r.badElement, r.minJacobian);
	fdem::arrays::fastKicks<Real>(mesh.mass, fastForce, mesh.prescribed, mesh.loads(), g, h, mesh.vel, mesh.pos, leadMean, works);
	if (ledger) works.dissipation += h * fdem::arrays::elementsViscousPower<Real>(fastOut.cornerViscousForce, mesh.triangles, leadMean);
}

void FDemMeshStep::evaluateLedger()
{
	if (!scene) scene = Omega::instance().getScene().get();
	if (firstStepDone || scene->iter != 0)
		throw std::runtime_error("FDemMeshStep.evaluateLedger: only before the first step (the steps keep the ledger themselves)");
	rebuildCache();
	const NewtonIntegrator* integrator = newton();
	const fdem::Vec2<Real>  g          = integrator ? fdem::Vec2<Real>(integrator->gravity.head<2>()) : fdem::Vec2<Real>::Zero();
	Totals                  t;
	minJacobian = std::numeric_limits<Real>::infinity();
	for (Mesh& m : meshes) {
		if (!fdemRanks::ownedHere(*scene, *m.body)) continue;
		refresh(m);
		stepElements(m, false, t); // no viscous power: the works start with the first step
		addLedger(m, g, halfStepStart, t);
	}
	strainEnergy  = t.strain;
	kineticEnergy = t.kinetic;
	gravityEnergy = t.gravity;
}

} // namespace yade
