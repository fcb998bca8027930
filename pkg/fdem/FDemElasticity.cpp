// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemElasticity.hpp"
#include "FDemRanks.hpp"
#include "FDemJoint.hpp"
#include "FDemNode.hpp"
#include "kernels/Cst.hpp"
#include "kernels/Ledger.hpp"
#include <core/Scene.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <sstream>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemElasticity));
CREATE_LOGGER(FDemElasticity);

namespace {
	fdem::Lame<Real> lameOf(const FDemMat& m) { return fdem::lameConstants<Real>(m.young, m.poisson, m.planeStress); }

	const NewtonIntegrator* newtonOf(const Scene& scene)
	{
		for (const auto& e : scene.engines)
			if (auto newton = dynamic_cast<const NewtonIntegrator*>(e.get())) return newton;
		return nullptr;
	}

	fdem::Vec2<Real> gravityOf(const Scene& scene)
	{
		const NewtonIntegrator* newton = newtonOf(scene);
		return newton ? fdem::Vec2<Real>(newton->gravity.head<2>()) : fdem::Vec2<Real>::Zero();
	}

	fdem::LedgerNode<Real> ledgerNode(const State& s, const Vector3r& force)
	{
		return { s.mass, s.pos.head<2>(), s.vel.head<2>(), force.head<2>(), { bool(s.blockedDOFs & State::DOF_X), bool(s.blockedDOFs & State::DOF_Y) } };
	}
}

struct FDemElasticity::LedgerTotals {
	Real                     kinetic = 0, gravity = 0;
	fdem::LedgerPowers<Real> powers { 0, 0 };
};

bool FDemElasticity::unchanged(const Element& e)
{
	if (!e.evaluated) return false;
	for (int i = 0; i < 3; ++i) {
		const State& s = e.shape->nodeState(i);
		if ((s.blockedDOFs & (State::DOF_X | State::DOF_Y)) != (State::DOF_X | State::DOF_Y) || s.vel[0] != 0 || s.vel[1] != 0
		    || s.pos[0] != e.evaluatedAt[i].x() || s.pos[1] != e.evaluatedAt[i].y())
			return false;
	}
	return true;
}

void FDemElasticity::rebuildCache()
{
	elements.clear();
	meshNodes.clear();
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape || !fdemRanks::ownedHere(*scene, *b)) continue; // mirrors are their owner's to evaluate
		if (auto tri = dynamic_cast<FDemTriangle*>(b->shape.get())) {
			tri->validate();
			auto mat = dynamic_cast<const FDemMat*>(b->material.get());
			if (!mat) throw std::invalid_argument("FDemElasticity: element body #" + std::to_string(b->id) + " has no FDemMat material");
			mat->validate();
			elements.push_back({ b.get(), tri, mat });
		} else if (dynamic_cast<const FDemNode*>(b->shape.get())) {
			meshNodes.push_back(b.get());
		}
	}
	elementsCriticalDt = std::numeric_limits<Real>::infinity();
	for (const auto& e : elements)
		elementsCriticalDt = std::min(
		        elementsCriticalDt, fdem::cstCriticalTimeStep<Real>(e.shape->referenceNodes(), lameOf(*e.mat), e.mat->damping, e.mat->density));
	criticalDt    = elementsCriticalDt;
	maskSignature = 0;
	requireIntegratorMovesBodies();
	cachedBodies.remember(*scene->bodies);
}

// fdem.engines gives NewtonIntegrator a mask that skips the massless element and joint bodies. Any
// other body without one of its bits would silently stand still: refuse it, unless it is fully
// blocked and at rest (nothing to integrate).
void FDemElasticity::requireIntegratorMovesBodies() const
{
	const NewtonIntegrator* newton = newtonOf(*scene);
	const int               mask   = newton ? newton->mask : -1;
	if (mask <= 0) return;
	for (const auto& b : *scene->bodies) {
		if (!b || b->maskCompatible(mask)) continue;
		if (b->shape && (dynamic_cast<const FDemTriangle*>(b->shape.get()) || dynamic_cast<const FDemJoint*>(b->shape.get()))) continue;
		const State& s = *b->state;
		if (s.blockedDOFs == State::DOF_ALL && s.vel == Vector3r::Zero() && s.angVel == Vector3r::Zero()) continue;
		throw std::invalid_argument("FDemElasticity: body #" + std::to_string(b->id) + " (groupMask " + std::to_string(b->groupMask)
		                            + ") has no bit of NewtonIntegrator.mask = " + std::to_string(mask)
		                            + ", so NewtonIntegrator would not move it. Set bit 0 of its groupMask (YADE's default groupMask is 1; the "
		                              "nodes of fdem.add_body have a bit of their own), or set NewtonIntegrator.mask = -1 to integrate every body.");
	}
}

size_t FDemElasticity::blockedSignature() const
{
	size_t h = 1469598103934665603ull;
	for (const Body* node : meshNodes)
		h = (h ^ size_t(node->state->blockedDOFs & (State::DOF_X | State::DOF_Y))) * 1099511628211ull;
	return h | 1; // never 0, the "not computed" value
}

Real FDemElasticity::computeMaskedCriticalDt() const
{
	Real dt = std::numeric_limits<Real>::infinity();
	for (const auto& e : elements) {
		std::array<bool, 6> free;
		for (int i = 0; i < 3; ++i)
			for (int d = 0; d < 2; ++d)
				free[2 * i + d] = !(e.shape->nodes[i]->state->blockedDOFs & State::axisDOF(d, false));
		dt = std::min(dt, fdem::cstCriticalTimeStep<Real>(e.shape->referenceNodes(), lameOf(*e.mat), e.mat->damping, e.mat->density, free));
	}
	return dt;
}

Real FDemElasticity::criticalTimeStep()
{
	if (!scene) scene = Omega::instance().getScene().get();
	rebuildCache();
	maskedCriticalDt = computeMaskedCriticalDt();
	maskSignature    = blockedSignature();
	criticalDt       = maskedCriticalDt;
	return criticalDt;
}

void FDemElasticity::requireStableTimeStep()
{
	// Cheap test first: the all-free bound holds whatever is prescribed.
	if (!checkTimeStep || elements.empty() || scene->dt <= elementsCriticalDt) return;
	const size_t signature = blockedSignature();
	if (signature != maskSignature) {
		maskedCriticalDt = computeMaskedCriticalDt();
		maskSignature    = signature;
		criticalDt       = maskedCriticalDt;
	}
	if (scene->dt <= maskedCriticalDt) return;
	std::ostringstream msg;
	msg << "FDemElasticity: time step O.dt = " << scene->dt << " s exceeds the critical step " << maskedCriticalDt
	    << " s of the elements (central differences with lumped masses and viscosity); the run would go unstable. "
	       "Use O.dt = fdem.stable_dt(), or fdem.engines(dt='auto').";
	throw std::runtime_error(msg.str());
}

void FDemElasticity::action()
{
	if (cachedBodies.changed(*scene->bodies)) rebuildCache();
	requireStableTimeStep();
	const bool track = trackEnergy;
	if (track) viscousForces.resize(elements.size());

	Real      strain = 0, minJ = std::numeric_limits<Real>::infinity();
	long      badElement = -1, staleElement = -1;
	const long n         = (long)elements.size();
#pragma omp parallel for schedule(static) reduction(+ : strain) reduction(min : minJ)
	for (long k = 0; k < n; ++k) {
		Element&      e   = elements[k];
		FDemTriangle& tri = *e.shape;
		// The node cache the contact functors read on the next step (here no functor reads it).
		if (!tri.refreshNodeCache()) {
#pragma omp critical
			staleElement = (staleElement < 0 || k < staleElement) ? k : staleElement;
			continue;
		}
		if (unchanged(e)) {
			if (track) viscousForces[k] = { fdem::Vec2<Real>::Zero(), fdem::Vec2<Real>::Zero(), fdem::Vec2<Real>::Zero() };
			strain += tri.strainEnergy;
			minJ = std::min(minJ, tri.jacobian);
			continue;
		}
		const auto     ref = fdem::cstReference<Real>(tri.referenceNodes());
		const auto     x   = tri.currentNodes();
		const auto     v   = fdem::Tri2<Real> { tri.v(0), tri.v(1), tri.v(2) };
		const Real     J   = fdem::twiceSignedArea<Real>(x[0], x[1], x[2]) / (2 * ref.area);
		if (!(J > 0)) { // inverted, degenerate or NaN: stop below, outside the parallel loop
#pragma omp critical
			badElement = (badElement < 0 || k < badElement) ? k : badElement;
			minJ = std::min(minJ, J);
			continue;
		}
		const auto r = fdem::cstRespond<Real>(ref, lameOf(*e.mat), e.mat->damping, x, v);
		for (int i = 0; i < 3; ++i)
			scene->forces.addForce(tri.nodeId(i), Vector3r(r.force[i].x(), r.force[i].y(), 0));
		if (track) viscousForces[k] = r.viscousForce;
		tri.stress.setZero();
		tri.stress.topLeftCorner<2, 2>() = r.sigma;
		tri.strainEnergy                 = r.strainEnergy;
		tri.jacobian                     = r.J;
		e.evaluatedAt                    = x;
		e.evaluated                      = true;
		e.body->state->pos               = Vector3r((x[0].x() + x[1].x() + x[2].x()) / 3, (x[0].y() + x[1].y() + x[2].y()) / 3, 0);
		strain += r.strainEnergy;
		minJ = std::min(minJ, r.J);
	}
	minJacobian = minJ;
	if (staleElement >= 0) {
		const Element&     e = elements[staleElement];
		std::ostringstream msg;
		msg << "FDemElasticity: a node body of element body #" << e.body->id << " (nodes " << e.shape->nodes[0]->id << ", " << e.shape->nodes[1]->id
		    << ", " << e.shape->nodes[2]->id << ") was replaced at iteration " << scene->iter
		    << " (its State object or its id changed: O.bodies[i].state assigned, or the body erased and added again), so this step's "
		       "contact functors read the old one. Set the node's state attributes instead (state.pos, state.vel), or assign the "
		       "triangle's nodes list again (FDemTriangle.nodes), which refreshes its node cache.";
		throw std::runtime_error(msg.str());
	}
	if (badElement >= 0) {
		const Element&     e = elements[badElement];
		std::ostringstream msg;
		msg << "FDemElasticity: element body #" << e.body->id << " (nodes " << e.shape->nodes[0]->id << ", " << e.shape->nodes[1]->id << ", "
		    << e.shape->nodes[2]->id << ") has J = A/A0 = " << minJ << " at iteration " << scene->iter
		    << ": the element inverted or the run went unstable (too large a time step or penetration?).";
		throw std::runtime_error(msg.str());
	}
	strainEnergy = strain;
	// The half-step start happens once, on the scene's first step (not when engines are replaced mid-run).
	const bool startNow = halfStepStart && !firstStepDone && scene->iter == 0;
	if (track) updateEnergy(startNow);
	if (startNow) startAtHalfStep();
	firstStepDone = true;
}

void FDemElasticity::startAtHalfStep()
{
	scene->forces.sync();
	const fdem::Vec2<Real> g = gravityOf(*scene);
	for (Body* node : meshNodes) {
		State& s        = *node->state;
		s.vel.head<2>() = fdem::halfStepStartVelocity<Real>(ledgerNode(s, scene->forces.getForce(node->id)), g, scene->dt);
	}
}

template <class ForceOn> FDemElasticity::LedgerTotals FDemElasticity::ledgerTotals(const ForceOn& forceOn, bool velocitiesAreWholeStep)
{
	const fdem::Vec2<Real> g  = gravityOf(*scene);
	const Real             dt = scene->dt;
	LedgerTotals           t;
	std::vector<Vector3r>& vWhole = wholeStepVelocities;
	vWhole.resize(scene->bodies->size());
	for (Body* node : meshNodes) {
		const auto             n = ledgerNode(*node->state, forceOn(node->id));
		const fdem::Vec2<Real> v = velocitiesAreWholeStep ? n.velocity : fdem::wholeStepVelocity<Real>(n, g, dt);
		const auto             e = fdem::nodeEnergy<Real>(n, v, g);
		vWhole[node->id]         = Vector3r(v.x(), v.y(), 0);
		t.kinetic += e.kinetic;
		t.gravity += e.gravity;
		t.powers.boundary += e.boundaryPower;
	}
	if (viscousForces.size() == elements.size())
		for (size_t k = 0; k < elements.size(); ++k) {
			const auto& nodes = elements[k].shape->nodes;
			t.powers.viscous += fdem::viscousPower<Real>(
			        viscousForces[k], { vWhole[nodes[0]->id].head<2>(), vWhole[nodes[1]->id].head<2>(), vWhole[nodes[2]->id].head<2>() });
		}
	return t;
}

void FDemElasticity::updateEnergy(bool velocitiesAreWholeStep)
{
	// Whole-step velocities v_n = v_{n-1/2} + dt/2 a_n need the total force on each node:
	// contact forces from the InteractionLoop are already in the container, ours were just added.
	scene->forces.sync();
	const LedgerTotals t = ledgerTotals([this](Body::id_t id) { return scene->forces.getForce(id); }, velocitiesAreWholeStep);
	if (havePrevPower) {
		const auto w = fdem::workIncrements<Real>({ prevViscousPower, prevBoundaryPower }, t.powers, scene->dt);
		viscousDissipation += w.dissipation;
		boundaryWork += w.boundaryWork;
	}
	prevViscousPower  = t.powers.viscous;
	prevBoundaryPower = t.powers.boundary;
	havePrevPower     = true;
	kineticEnergy     = t.kinetic;
	gravityEnergy     = t.gravity;
}

void FDemElasticity::evaluateLedger()
{
	if (!scene) scene = Omega::instance().getScene().get();
	if (firstStepDone || scene->iter != 0)
		throw std::runtime_error("FDemElasticity.evaluateLedger: only before the first step (the steps keep the ledger themselves)");
	rebuildCache();
	std::vector<Vector3r> forces(scene->bodies->size(), Vector3r::Zero());
	Real                  strain = 0;
	for (const Element& e : elements) {
		const FDemTriangle& tri = *e.shape;
		const auto          ref = fdem::cstReference<Real>(tri.referenceNodes());
		const auto          x   = tri.currentNodes();
		if (!(fdem::twiceSignedArea<Real>(x[0], x[1], x[2]) > 0))
			throw std::runtime_error("FDemElasticity.evaluateLedger: element body #" + std::to_string(e.body->id) + " is inverted or degenerate");
		const auto r = fdem::cstRespond<Real>(ref, lameOf(*e.mat), e.mat->damping, x, { tri.v(0), tri.v(1), tri.v(2) });
		for (int i = 0; i < 3; ++i)
			forces[tri.nodes[i]->id] += Vector3r(r.force[i].x(), r.force[i].y(), 0);
		strain += r.strainEnergy;
	}
	viscousForces.clear(); // no powers: the ledger's works start with the first step
	const LedgerTotals t = ledgerTotals([&forces](Body::id_t id) { return forces[id]; }, halfStepStart);
	strainEnergy         = strain;
	kineticEnergy        = t.kinetic;
	gravityEnergy        = t.gravity;
}

} // namespace yade
