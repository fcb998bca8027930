// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemJoints.hpp"
#include "FDemContact.hpp"
#include "FDemElasticity.hpp"
#include "FDemMunjiza.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Ledger.hpp"
#include "kernels/Munjiza.hpp"
#include "kernels/Overlap.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace yade {

YADE_PLUGIN((FDemJoints));
CREATE_LOGGER(FDemJoints);

namespace {
	void removeFrom(vector<int>& ids, int id) { ids.erase(std::remove(ids.begin(), ids.end(), id), ids.end()); }
	FDemTriangle& triangleOf(Body* b) { return static_cast<FDemTriangle&>(*b->shape); }
}

void FDemJoints::rebuildCache()
{
	joints.clear();
	brokenJoints = 0;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape) continue;
		auto joint = dynamic_cast<FDemJoint*>(b->shape.get());
		if (!joint) continue;
		joint->validate();
		auto mat = dynamic_cast<const FDemJointMat*>(b->material.get());
		if (!mat) throw std::invalid_argument("FDemJoints: joint body #" + std::to_string(b->id) + " has no FDemJointMat material");
		mat->validate();
		Body* a  = Body::byId(std::min(joint->triangles[0], joint->triangles[1]), scene).get();
		Body* bb = Body::byId(std::max(joint->triangles[0], joint->triangles[1]), scene).get();
		if (!a || !bb || !dynamic_cast<FDemTriangle*>(a->shape.get()) || !dynamic_cast<FDemTriangle*>(bb->shape.get()))
			throw std::invalid_argument("FDemJoints: joint body #" + std::to_string(b->id) + " does not join two FDemTriangle bodies");
		fdem::JointParams<Real> params = mat->params();
		const auto*             ma     = dynamic_cast<const FDemMat*>(a->material.get());
		const auto*             mb     = dynamic_cast<const FDemMat*>(bb->material.get());
		if (ma && mb) {
			const FDemContactParameters c(*ma, *mb);
			params.friction        = c.friction;
			params.frictionPenalty = c.shearPenalty;
		}
		fdem::validateJointParams<Real>(params);
		joints.push_back({ joint, mat, params, a, bb });
		if (joint->broken) ++brokenJoints;
	}
	justBroken.assign(joints.size(), 0);
	// The triangles' per-corner cache of "a joint at this vertex has broken" (FDemTriangle.cornerOpen),
	// from the joints themselves (a loaded scene, joints added or broken before this engine ran).
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape) continue;
		auto tri = dynamic_cast<FDemTriangle*>(b->shape.get());
		if (!tri || tri->cornerJointsEnd.size() != 3) continue;
		tri->cornerOpen.assign(3, 0);
		for (int c = 0; c < 3; ++c)
			tri->cornerOpen[c] = tri->cornerJointsIntact(c) ? 0 : 1;
	}
	contactLaw      = findContactLaw();
	cachedBodyCount = scene->bodies->size();
	updateCriticalDt();
}

FDemJoints::ContactLaw FDemJoints::findContactLaw() const
{
	for (const auto& e : scene->engines) {
		auto loop = dynamic_cast<const InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& f : loop->lawDispatcher->functors) {
			if (auto ec = dynamic_cast<const Law2_FDemContactGeom_FDemContactPhys_EnergyConserving*>(f.get()))
				return ec->bodyLevel ? ContactLaw::EnergyBodyLevel : ContactLaw::EnergyPerPair;
			if (dynamic_cast<const Law2_FDemPairGeom_FDemMunjizaPhys_Munjiza*>(f.get())) return ContactLaw::Munjiza;
		}
	}
	return ContactLaw::None;
}

Real FDemJoints::elementsCriticalDt() const
{
	// A probe, never the scene's engine: recomputing the engine's step rebuilds its cache, which
	// restarts its trapezoidal energy sums (and the engines may not exist yet: fdem.engines(dt='auto')
	// asks before it builds them).
	FDemElasticity probe;
	probe.scene = scene;
	return probe.criticalTimeStep();
}

Real FDemJoints::jointsCriticalDt(bool movingOnly) const
{
	// Gershgorin over 2x2 blocks (spectral norms): a point's block is k_n n n^T + k_s t t^T, of norm
	// max(k_n, k_s) <= (P_f + P_s)/h0 (P_s: the slider, when it can carry friction), so the row sum
	// of one joint at any of its nodes is P_f + P_s (Simpson weights h0/6, 2h0/3, h0/6, the middle
	// point shared by both pairs); rows add over joints.
	std::unordered_map<Body::id_t, Real> rowSum;
	for (const auto& e : joints) {
		if (e.joint->broken) continue;
		const bool slider = e.params.friction > 0 || e.params.frictionAngle > 0;
		for (const auto& node : e.joint->nodes)
			rowSum[node->id] += e.params.penalty + (slider ? e.params.frictionPenalty : Real(0));
	}
	Real dt = std::numeric_limits<Real>::infinity();
	for (const auto& [id, k] : rowSum) {
		const State& s = *Body::byId(id, scene)->state;
		if (movingOnly && (s.blockedDOFs & (State::DOF_X | State::DOF_Y)) == (State::DOF_X | State::DOF_Y)) continue;
		dt = std::min(dt, 2 * std::sqrt(s.mass / k));
	}
	return dt;
}

Real FDemJoints::updateCriticalDt()
{
	if (!scene) scene = Omega::instance().getScene().get();
	if (cachedBodyCount != scene->bodies->size()) rebuildCache(); // calls back here
	criticalDt            = jointsCriticalDt(true);
	const Real dtElements = elementsCriticalDt();
	combinedCriticalDt    = 1 / std::sqrt(1 / (dtElements * dtElements) + 1 / (criticalDt * criticalDt));
	return combinedCriticalDt;
}

void FDemJoints::requireStableTimeStep()
{
	if (!checkTimeStep || joints.empty() || scene->dt <= combinedCriticalDt) return;
	updateCriticalDt(); // the prescribed DOFs may have changed since
	if (scene->dt <= combinedCriticalDt) return;
	std::ostringstream msg;
	msg << "FDemJoints: time step O.dt = " << scene->dt << " s exceeds the critical step " << combinedCriticalDt
	    << " s of the joints and elements together (joints alone: " << criticalDt
	    << " s); the run would go unstable. Use O.dt = fdem.stable_dt(), or fdem.engines(dt='auto').";
	throw std::runtime_error(msg.str());
}

// The energy the contact of a pair starts with when a break releases it at this step: its force
// acts from x_n on, which the leapfrog's balance sees from the half step, so the mean of its
// potential at x_n and x_{n-1} (kernels/Ledger.hpp, switchOnEnergy; doc/notes/ledger.md section 5).
Real FDemJoints::contactPotentialAtOnset(Body* ba, Body* bb) const
{
	const FDemTriangle& a = triangleOf(ba);
	const FDemTriangle& b = triangleOf(bb);
	const auto*         ma = dynamic_cast<const FDemMat*>(ba->material.get());
	const auto*         mb = dynamic_cast<const FDemMat*>(bb->material.get());
	if (!ma || !mb) return 0;
	const FDemContactParameters c(*ma, *mb);
	const auto potential = [&](const fdem::Tri2<Real>& xa, const fdem::Tri2<Real>& xb) -> Real {
		switch (contactLaw) {
			case ContactLaw::EnergyPerPair: {
				// The same call and order (id1 the contactor) as Ig2_FDemTriangle_FDemTriangle_FDemContactGeom.
				const auto overlap = fdem::triangleOverlap<Real>(xa, xb);
				if (!(overlap.area > 0)) return 0;
				return fdem::ecPotential<Real>(overlap.area, c.normalPenalty, (a.referenceArea() + b.referenceArea()) / 2);
			}
			case ContactLaw::Munjiza: return fdem::munjizaEnergy<Real>(xa, xb, c.normalPenalty);
			default: return 0;
		}
	};
	const fdem::Tri2<Real> xa = a.currentNodes(), xb = b.currentNodes();
	return fdem::switchOnEnergy<Real>(potential(xa, xb),
	                                  potential(fdem::previousPositions<Real>(xa, a.currentVelocities(), scene->dt),
	                                            fdem::previousPositions<Real>(xb, b.currentVelocities(), scene->dt)));
}

void FDemJoints::breakJoint(Entry& e)
{
	FDemJoint& j = *e.joint;
	removeFrom(triangleOf(e.a).joinedWith, e.b->id);
	removeFrom(triangleOf(e.b).joinedWith, e.a->id);
	j.brokenAt = scene->iter;
	const auto modes = fdem::jointBreakageModes<Real>(e.params, j.length, j.kernelState());
	j.modeI          = modes[0];
	j.modeII         = modes[1];
	handoverEnergy += contactPotentialAtOnset(e.a, e.b);
	++brokenJoints;
}

void FDemJoints::releaseVertexPairs(const Entry& e, std::set<std::pair<int, int>>& seen)
{
	// Triangle A of the joint (triangles[0]) owns its nodes 0 and 1, the copies of the edge's two vertices.
	const FDemJoint&    j  = *e.joint;
	const FDemTriangle& ta = triangleOf(Body::byId(j.triangles[0], scene).get());
	if (ta.vertexIndex.size() != 3 || ta.cornerJointsEnd.size() != 3) return;
	for (int n = 0; n < 2; ++n) {
		int c = 0;
		while (c < 3 && ta.nodes[c].get() != j.nodes[n].get())
			++c;
		if (c == 3) continue;
		const int v = ta.vertexIndex[c];
		if (!seen.insert({ ta.discreteBody, v }).second) continue; // this vertex's fan is done this step
		const int        begin = c == 0 ? 0 : ta.cornerJointsEnd[c - 1];
		std::set<Body::id_t> fan;
		bool             intactBefore = true; // every joint at v intact at the start of the step
		for (int k = begin; k < ta.cornerJointsEnd[c]; ++k) {
			const auto& jk = static_cast<const FDemJoint&>(*ta.cornerJoints[k]->shape);
			if (jk.broken && jk.brokenAt != scene->iter) intactBefore = false;
			fan.insert(jk.triangles[0]);
			fan.insert(jk.triangles[1]);
		}
		if (!intactBefore) continue; // released at an earlier step
		for (Body::id_t x : fan) {
			Body*         bx = Body::byId(x, scene).get();
			FDemTriangle& tx = triangleOf(bx);
			for (int cx = 0; cx < 3 && tx.cornerOpen.size() == 3 && tx.vertexIndex.size() == 3; ++cx)
				if (tx.vertexIndex[cx] == v) tx.cornerOpen[cx] = 1;
			for (size_t m = 0; m < tx.vertexNeighbours.size(); ++m) {
				const int y = tx.vertexNeighbours[m];
				if (y <= x || tx.vertexIndex.size() != 3 || tx.vertexIndex[tx.vertexNeighbourCorner[m]] != v) continue;
				handoverEnergy += contactPotentialAtOnset(bx, Body::byId(y, scene).get());
			}
		}
	}
}

void FDemJoints::action()
{
	if (cachedBodyCount != scene->bodies->size()) rebuildCache();
	requireStableTimeStep();
	Real       stored = 0, dissipated = 0, friction = 0, booked = 0; // booked: the ledger's fracture work (ledgerWork - stored)
	bool       anyBroken = false, nonFinite = false;
	const long n         = (long)joints.size();
#pragma omp parallel for schedule(static) reduction(+ : stored, dissipated, friction, booked) reduction(|| : anyBroken, nonFinite)
	for (long k = 0; k < n; ++k) {
		FDemJoint& j = *joints[k].joint;
		if (j.broken) {
			dissipated += j.dissipated;
			booked += j.ledgerWork;
			for (int p = 0; p < fdem::jointPoints; ++p)
				friction += fdem::jointWeights<Real>(j.length)[p] * j.frictionWork[p];
			continue;
		}
		auto       st = j.kernelState();
		const auto r  = fdem::jointElementAdvance<Real>(joints[k].params, j.length, st, j.currentNodes());
		j.setKernelState(st);
		j.storedEnergy = r.broken ? 0 : r.storedEnergy;
		j.dissipated   = r.dissipated;
		stored += j.storedEnergy;
		dissipated += j.dissipated;
		booked += r.ledgerDissipated;
		friction += r.frictionDissipated;
		if (r.broken) {
			justBroken[k] = 1;
			anyBroken     = true;
			continue;
		}
		for (int i = 0; i < 4; ++i) {
			if (!r.force[i].allFinite()) nonFinite = true;
			scene->forces.addForce(j.nodes[i]->id, in3d(r.force[i]));
		}
	}
	if (nonFinite) throw std::runtime_error("FDemJoints: non-finite joint force at iteration " + std::to_string(scene->iter) + ": the run went unstable.");
	if (anyBroken) {
		for (long k = 0; k < n; ++k)
			if (justBroken[k]) {
				breakJoint(joints[k]);
			}
		// After every breakJoint (brokenAt set): the vertex-neighbour pairs these breaks release.
		std::set<std::pair<int, int>> seen;
		for (long k = 0; k < n; ++k)
			if (justBroken[k]) {
				releaseVertexPairs(joints[k], seen);
				justBroken[k] = 0;
			}
	}
	jointEnergy         = stored;
	fractureDissipation = dissipated;
	frictionDissipation = friction;
	if (scene->trackEnergy) {
		scene->energy->add(stored, "fdemJoint", jointEnergyIndex, /*reset every step*/ true);
		// the work the nodes did on the joints less what they store: exact against the leapfrog's kinetic energy
		scene->energy->add(booked, "fdemFracture", fractureIndex, /*a cumulative total, re-added every step*/ true);
		scene->energy->add(handoverEnergy, "fdemHandover", handoverIndex, true);
	}
}

} // namespace yade
