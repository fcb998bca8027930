// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMeshJoints.hpp"
#include "FDemMeshContact.hpp"
#include "FDemMeshStep.hpp"
#include "FDemRanks.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Ledger.hpp"
#include "kernels/Munjiza.hpp"
#include "kernels/Overlap.hpp"
#include <core/Scene.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((FDemMeshJoints));
CREATE_LOGGER(FDemMeshJoints);

void FDemMeshJoints::rebuildCache()
{
	meshes.clear();
	brokenJoints = 0;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape) continue;
		auto mesh = dynamic_cast<FDemMesh*>(b->shape.get());
		if (!mesh || mesh->jointCount() == 0) continue;
		auto mat = dynamic_cast<const FDemMat*>(b->material.get());
		if (!mat) throw std::invalid_argument("FDemMeshJoints: mesh body #" + std::to_string(b->id) + " has no FDemMat material");
		meshes.push_back({ b.get(), mesh, mat, {} });
	}
	contactLaw.clear();
	for (const auto& e : scene->engines)
		if (auto c = dynamic_cast<const FDemMeshContact*>(e.get())) contactLaw = c->law;
	cachedBodies.remember(*scene->bodies);
}

void FDemMeshJoints::refresh(Mesh& m)
{
	if (m.checkedRevision == m.shape->revision) return;
	try {
		m.shape->validate();
		m.params = m.shape->jointLaw->params();
		const FDemContactParameters c(*m.mat, *m.mat);
		m.params.friction        = c.friction;
		m.params.frictionPenalty = c.shearPenalty;
		fdem::validateJointParams<Real>(m.params);
	} catch (const std::invalid_argument& e) {
		throw std::invalid_argument("mesh body #" + std::to_string(m.body->id) + ": " + e.what());
	}
	m.checkedRevision = m.shape->revision;
}

Real FDemMeshJoints::updateCriticalDt()
{
	if (!scene) scene = Omega::instance().getScene().get();
	rebuildCache();
	criticalDt = std::numeric_limits<Real>::infinity();
	for (Mesh& m : meshes) {
		m.checkedRevision = -1;
		refresh(m);
		const FDemMesh& s = *m.shape;
		criticalDt        = std::min(criticalDt, fdem::arrays::jointsCriticalDt<Real>(m.params, s.joints, s.jointStates, s.mass, s.prescribed));
	}
	// A probe, never the scene's engine, whose cache the recomputation would reset.
	FDemMeshStep probe;
	probe.scene             = scene;
	const Real dtElements   = probe.criticalTimeStep();
	combinedCriticalDt      = 1 / std::sqrt(1 / (dtElements * dtElements) + 1 / (criticalDt * criticalDt));
	brokenJoints            = 0;
	for (const Mesh& m : meshes)
		for (const auto& st : m.shape->jointStates)
			brokenJoints += st.broken ? 1 : 0;
	return combinedCriticalDt;
}

void FDemMeshJoints::requireStableTimeStep()
{
	if (!checkTimeStep || meshes.empty() || scene->dt <= combinedCriticalDt) return;
	std::ostringstream msg;
	msg << "FDemMeshJoints: time step O.dt = " << scene->dt << " s exceeds the critical step " << combinedCriticalDt
	    << " s of the meshes' joints and elements together (joints alone: " << criticalDt
	    << " s); the run would go unstable. Use O.dt = fdem.stable_dt(), or fdem.engines(dt='auto').";
	throw std::runtime_error(msg.str());
}

Real FDemMeshJoints::contactPotential(Mesh& m, int a, int b) const
{
	if (contactLaw != "munjiza" && contactLaw != "energy") return 0;
	FDemMesh&                   mesh = *m.shape;
	const FDemContactParameters c(*m.mat, *m.mat);
	const auto&                 refs      = mesh.references();
	const auto                  potential = [&](const fdem::Tri2<Real>& xa, const fdem::Tri2<Real>& xb) -> Real {
                if (contactLaw == "munjiza") return fdem::munjizaEnergy<Real>(xa, xb, c.normalPenalty);
                const auto overlap = fdem::triangleOverlap<Real, false, false>(xa, xb);
                if (!(overlap.area > 0)) return 0;
                return fdem::ecPotential<Real>(overlap.area, c.normalPenalty, (refs[a].area + refs[b].area) / 2);
	};
	// Its force acts from x_n on, which the leapfrog's balance sees from the half step: the mean of
	// the potential at x_n and x_{n-1} (kernels/Ledger.hpp, switchOnEnergy).
	const fdem::Tri2<Real> xa = fdem::arrays::cornerValues<Real>(mesh.pos, mesh.triangles, a);
	const fdem::Tri2<Real> xb = fdem::arrays::cornerValues<Real>(mesh.pos, mesh.triangles, b);
	const fdem::Tri2<Real> va = fdem::arrays::cornerValues<Real>(mesh.vel, mesh.triangles, a);
	const fdem::Tri2<Real> vb = fdem::arrays::cornerValues<Real>(mesh.vel, mesh.triangles, b);
	// x_{n-1}: before the body's last drift, by dt/substeps after a step on the fast clock (FDemMeshStep)
	const Real drift = mesh.fastClock ? scene->dt / FDemMeshStep::substepsIn(*scene) : scene->dt;
	return fdem::switchOnEnergy<Real>(potential(xa, xb),
	                                  potential(fdem::previousPositions<Real>(xa, va, drift), fdem::previousPositions<Real>(xb, vb, drift)));
}

void FDemMeshJoints::breakJoints(Mesh& m, const std::vector<int>& broken)
{
	FDemMesh&   mesh = *m.shape;
	const auto& topo = mesh.jointTopology();
	auto&       open = mesh.openVertices();
	for (int j : broken) {
		const auto modes = fdem::jointBreakageModes<Real>(m.params, mesh.jointLength[j], mesh.jointStates[j]);
		mesh.crackJoints.push_back(j);
		mesh.crackIterations.push_back((int)scene->iter);
		mesh.crackModes.insert(mesh.crackModes.end(), { modes[0], modes[1] });
		const int a = mesh.jointElements[2 * j], b = mesh.jointElements[2 * j + 1];
		handoverEnergy += contactPotential(m, std::min(a, b), std::max(a, b));
		++brokenJoints;
	}
	// The vertices these breaks open: their pairs of elements that share only that vertex join contact.
	for (int j : broken)
		for (int v : fdem::arrays::jointEnds(mesh.triangles, mesh.elementVertex, mesh.joints, mesh.jointElements, j)) {
			if (open[v]) continue; // opened at an earlier step, or by an earlier joint of this one
			open[v]            = 1;
			const auto& fan    = topo.vertexElements;
			for (int e = fan.begin[v]; e < fan.begin[v + 1]; ++e)
				for (int f = e + 1; f < fan.begin[v + 1]; ++f) {
					const int x = fan.items[e], y = fan.items[f];
					if (fdem::arrays::sharedVertices(mesh.elementVertex, x, y).count == 1) handoverEnergy += contactPotential(m, x, y);
				}
		}
	++mesh.contactRulesRevision;
}

FDemMeshJoints::PassTotals FDemMeshJoints::stepJoints(bool fastOnly)
{
	PassTotals t;
	for (Mesh& m : meshes) {
		if (!fdemRanks::ownedHere(*scene, *m.body)) continue; // a mirror (fdem.mpi): its joints are its owner's
		FDemMesh& mesh = *m.shape;
		if (fastOnly && !mesh.fastClock) continue;
		if (mesh.interactionForce.size() != mesh.pos.size()) mesh.interactionForce.assign(mesh.pos.size(), Vector2r::Zero());
		// The works' tractions start from the history where the last step kept none.
		if (scene->trackEnergy && !mesh.jointWorksCurrent) fdem::arrays::restartJointWorks<Real>(m.params, mesh.jointLength, mesh.jointStates, mesh.jointWorks);
		mesh.jointWorksCurrent = scene->trackEnergy;
		const auto r           = fdem::arrays::jointPass<Real>(m.params, mesh.jointLength, mesh.joints, mesh.pos, mesh.jointStates, mesh.jointWorks, mesh.jointOut,
                                                     mesh.jointTopology().colorChunks, mesh.interactionForce, scene->trackEnergy);
		if (r.nonFinite >= 0)
			throw std::runtime_error("FDemMeshJoints: non-finite force of joint " + std::to_string(r.nonFinite) + " of mesh body #" + std::to_string(m.body->id)
			                         + " at iteration " + std::to_string(scene->iter) + ": the run went unstable.");
		if (!r.broken.empty()) breakJoints(m, r.broken);
		t.stored += r.stored;
		t.dissipated += r.dissipated;
		t.friction += r.friction;
		t.booked += r.booked;
	}
	return t;
}

void FDemMeshJoints::action()
{
	if (cachedBodies.changed(*scene->bodies)) rebuildCache();
	if (meshes.empty()) return;
	bool changed = false;
	for (Mesh& m : meshes)
		changed = changed || m.checkedRevision != m.shape->revision;
	if (changed) updateCriticalDt();
	requireStableTimeStep();
	const PassTotals t  = stepJoints(false);
	jointEnergy         = t.stored;
	fractureDissipation = t.dissipated;
	frictionDissipation = t.friction;
	if (scene->trackEnergy) {
		scene->energy->add(t.stored, "fdemJoint", jointEnergyIndex, /*reset every step*/ true);
		// the work the nodes did on the joints less what they store: exact against the leapfrog's kinetic energy
		scene->energy->add(t.booked, "fdemFracture", fractureIndex, /*a cumulative total, re-added every step*/ true);
		scene->energy->add(handoverEnergy, "fdemHandover", handoverIndex, true);
	}
}

// The joints' works are cumulative in their states, and the hand-over in handoverEnergy: the next
// whole step's pass books them.
void FDemMeshJoints::substepPass()
{
	if (!meshes.empty()) stepJoints(true);
}

} // namespace yade
