// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMeshContact.hpp"
#include "FDemMat.hpp"
#include "FDemMeshStep.hpp"
#include "FDemRanks.hpp"
#include "arrays/BodyLevel.hpp"
#include "arrays/Depth.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Munjiza.hpp"
#include "kernels/Overlap.hpp"
#include "kernels/Separation.hpp"
#include <core/Interaction.hpp>
#include <core/Scene.hpp>
#include <pkg/common/InsertionSortCollider.hpp>
#include <algorithm>
#include <utility>

namespace yade {

YADE_PLUGIN((FDemMeshPair)(FDemMeshContact));
CREATE_LOGGER(FDemMeshContact);

FDemMeshPair::~FDemMeshPair() { }

namespace {
	FDemMesh* meshOf(const shared_ptr<Body>& b) { return b && b->shape ? dynamic_cast<FDemMesh*>(b->shape.get()) : nullptr; }

	Real colliderVerletDist(const Scene& scene)
	{
		for (const auto& e : scene.engines)
			if (auto c = dynamic_cast<const InsertionSortCollider*>(e.get())) return std::max(Real(0), c->verletDist);
		return 0;
	}

	struct PairTotals {
		Real energy = 0, slipWork = 0;
		Real springs = 0; // the energy the new table's shear springs hold (with law.track)
		long contained = 0, contacts = 0;
		int  containedA = -1, containedB = -1; // the elements of the first pair with one inside the other
	};

	// The Verlet list of a pair of meshes, or of one mesh with itself (&A == &B: a fracturable
	// mesh, the pairs its joints leave to contact, arrays/JointPasses.hpp; a group, the pairs of
	// elements of different pieces).
	void updateCandidates(FDemMesh& A, FDemMesh& B, FDemMeshPair& pair, Real margin)
	{
		const bool arraysChanged = pair.revisionA != A.revision || pair.revisionB != B.revision;
		if (arraysChanged) pair.candidates = {};
		pair.revisionA = A.revision;
		pair.revisionB = B.revision;
		if (&A != &B) {
			pair.candidates.update(A.pos, A.triangles, B.pos, B.triangles, margin, A.contactFlags(), B.contactFlags());
			return;
		}
		const bool rulesChanged = pair.rulesRevision != A.contactRulesRevision;
		pair.rulesRevision      = A.contactRulesRevision;
		if (A.jointCount() == 0) { // a group body: its pieces meet, a piece never meets itself
			const auto& piece = A.elementPiece;
			pair.candidates.updateSelf(A.pos, A.triangles, margin, rulesChanged, [&](int a, int b) { return piece[a] != piece[b]; });
			return;
		}
		const auto& topology = A.jointTopology();
		const auto& open     = A.openVertices();
		pair.candidates.updateSelf(A.pos, A.triangles, margin, rulesChanged, [&](int a, int b) {
			return fdem::arrays::selfContactAllowed<Real>(topology, A.jointStates, open, A.elementVertex, A.jointElements, A.vertexRule, a, b);
		});
	}

	// The law of the pairs and what it needs besides the nodes.
	struct PairLaw {
		bool munjiza;     // else the energy-conserving contact
		bool variational; // energy-conserving: the normal force's distribution
		enum class Potential { Pair, Body, Depth };
		Potential potential; // energy-conserving: per element pair, per pair of bodies (arrays/BodyLevel.hpp) or the depth potential (arrays/Depth.hpp)
		Real      depthLength; // depth: l_ref, P = P_n/l_ref
		bool track;       // Munjiza: evaluate its potential (three clips) for the ledger
		bool record;      // keep each pair's forces and overlap in the table (recordPairs)
		Real dt;
		int  historyLength() const { return munjiza ? 6 : 1; } // per pair: the six edge slides, or Fs
	};

	// The energy the springs of a pair's history hold (dissipated when its contact ends).
	Real releasedSpringEnergy(const Real* history, const FDemContactParameters& c, const PairLaw& law)
	{
		if (!law.munjiza) return fdem::ecShearRelease<Real>(history[0], c.shearPenalty);
		fdem::MunjizaHistory<Real> h;
		for (int q = 0; q < 2; ++q)
			for (int k = 0; k < 3; ++k)
				h.slide[q][k] = history[3 * q + k];
		return fdem::munjizaSpringEnergy<Real>(h, c.shearPenalty);
	}

	// The record of a pair in contact (recordPairs): its forces on body 2's element and the
	// energy-conserving law's overlap.
	void recordForces(FDemMeshPair& p, const Vector2r& normalOn2, const Vector2r& shearOn2)
	{
		p.normalForces.insert(p.normalForces.end(), { normalOn2.x(), normalOn2.y() });
		p.shearForces.insert(p.shearForces.end(), { shearOn2.x(), shearOn2.y() });
	}

	void clearRecords(FDemMeshPair& p)
	{
		for (auto* v : { &p.normalForces, &p.shearForces, &p.areas, &p.gradients, &p.contactPoints })
			v->clear();
		p.sliding.clear();
	}

	using PairResult = FDemMeshContact::PairResult;
	using Potential  = PairLaw::Potential;

	fdem::arrays::DepthMesh<Real> depthMesh(const FDemMesh& m)
	{
		return { m.pos, m.triangles, m.depthFreeEdges, m.depthNeighbours, m.depthKinds, m.depthNodalDepths };
	}

	// An energy-conserving or depth pair's forces (kernels' Fs, con, tar, slipWork, sliding) into its result.
	template <class Forces> void takeForces(PairResult& r, const Forces& f, bool contained, Real energy, const Vector2r& normalOn2)
	{
		r.contained  = contained;
		r.history[0] = f.Fs;
		r.con        = f.con;
		r.tar        = f.tar;
		r.energy     = energy;
		r.slipWork   = f.slipWork;
		r.sliding    = f.sliding;
		r.normalOn2  = normalOn2;
	}

	// A depth-potential pair in contact (a of A, b of B at their overlap): its forces into r, its
	// normal terms into `normals`. Not inlined into evaluateElementPair: the depth fields' and their
	// clipper's arrays made that function's stack frame 100 KB for every candidate of every law.
	[[gnu::noinline, gnu::flatten]] void depthPair(const FDemMesh& A, int a, const FDemMesh& B, int b, const fdem::OverlapRecord<Real>& overlap,
	                                               const fdem::Tri2<Real>& va, const fdem::Tri2<Real>& vb, const FDemContactParameters& c, const PairLaw& law,
	                                               Real Fs0, FDemMeshContact::DepthNormals& normals, PairResult& r)
	{
		const auto f = fdem::arrays::depthPairForces<Real>(depthMesh(A), a, depthMesh(B), b, overlap, va, vb, c.normalPenalty / law.depthLength, c.shearPenalty,
		                                                   c.friction, Fs0, law.dt);
		normals = { f.dphiDnA, f.dphiDnB };
		takeForces(r, f, overlap.contained, f.phi + f.shearEnergy, -f.depthOnA); // the whole depth force on body 2
	}

	// One candidate pair (a of A the contactor, b of B), changing nothing: whether it is in contact
	// and, if so, its forces, new history (prev: the last step's, null if new), energies and record.
	// The potentials' scratch: the pass's body-pair sums (candidate number `candidate` there) and the
	// depth potential's normal terms (`inBlock`: the pair's slot in the block). Flattened: GCC at -O2
	// leaves the kernels' small functions (and Eigen's) as calls.
	[[gnu::flatten]] void evaluateElementPair(const FDemMesh& A, const FDemMesh& B, const std::vector<fdem::CstReference<Real>>& refsA,
	                         const std::vector<fdem::CstReference<Real>>& refsB, int a, int b, const FDemContactParameters& c, const PairLaw& law,
	                         const Real* prev, FDemMeshContact::PotentialScratch& scratch, size_t candidate, size_t inBlock, PairResult& r)
	{
		r.contact              = false;
		const fdem::Tri2<Real> xa = fdem::arrays::cornerValues<Real>(A.pos, A.triangles, a);
		const fdem::Tri2<Real> xb = fdem::arrays::cornerValues<Real>(B.pos, B.triangles, b);
		if (law.munjiza) {
			if (!fdem::trianglesOverlap<Real>(xa, xb)) return; // separated: the pair's history ends
			const fdem::Tri2<Real>     va = fdem::arrays::cornerValues<Real>(A.vel, A.triangles, a);
			const fdem::Tri2<Real>     vb = fdem::arrays::cornerValues<Real>(B.vel, B.triangles, b);
			fdem::MunjizaHistory<Real> h;
			for (int q = 0; q < 2; ++q)
				for (int k = 0; k < 3; ++k)
					h.slide[q][k] = prev ? prev[3 * q + k] : Real(0);
			const auto f = fdem::munjizaContact<Real>(xa, xb, va, vb, { c.normalPenalty, c.shearPenalty, c.friction }, h, law.dt);
			for (int q = 0; q < 2; ++q)
				for (int k = 0; k < 3; ++k)
					r.history[3 * q + k] = f.history.slide[q][k];
			r.con      = f.con;
			r.tar      = f.tar;
			r.energy   = law.track ? fdem::munjizaEnergy<Real>(xa, xb, c.normalPenalty) + f.springEnergy : Real(0);
			r.slipWork = f.slipWork;
			if (law.record) {
				r.normalOn2 = -f.Fn;
				r.shearOn2  = -f.Ft;
			}
		} else {
			const bool bodyLevel = law.potential == Potential::Body;
			if (bodyLevel ? !(scratch.bodyLevel.area[candidate] > 0) : fdem::separatedForOverlap<Real>(xa, xb)) return;
			// What the law reads after the overlap kernel, scattered over the meshes' arrays (the reference
			// areas, the velocities): asked for now, they arrive while the kernel computes (else a cache miss
			// each, 8 % of this function on the 1e4 pile).
			__builtin_prefetch(&refsA[a].area);
			__builtin_prefetch(&refsB[b].area);
			for (int k = 0; k < 3; ++k) {
				__builtin_prefetch(&A.vel[A.triangles[3 * a + k]]);
				__builtin_prefetch(&B.vel[B.triangles[3 * b + k]]);
			}
			// what the law reads: the exact nodal derivatives only for the variational distribution's normal force
			const bool derivatives = law.variational && law.potential != Potential::Depth;
			const auto overlap     = derivatives ? fdem::triangleOverlap<Real, true, false>(xa, xb) : fdem::triangleOverlap<Real, false, false>(xa, xb);
			if (!(overlap.area > 0)) return; // separated: the pair's shear history ends
			const fdem::Tri2<Real>     va = fdem::arrays::cornerValues<Real>(A.vel, A.triangles, a);
			const fdem::Tri2<Real>     vb = fdem::arrays::cornerValues<Real>(B.vel, B.triangles, b);
			const Real                 Fs0 = prev ? *prev : Real(0);
			if (law.potential == Potential::Depth) depthPair(A, a, B, b, overlap, va, vb, c, law, Fs0, scratch.depthNormals[inBlock], r);
			else {
				const fdem::EcParams<Real> params { c.normalPenalty, c.shearPenalty, c.friction, (refsA[a].area + refsB[b].area) / 2 };
				const auto                 dist = law.variational ? fdem::EcDistribution::Variational : fdem::EcDistribution::Paper;
				// body level: the body pair's phi' (its potential is the pass's, not the element pair's)
				const auto f = bodyLevel ? fdem::ecPairForces<Real>(overlap, scratch.bodyLevel.dphi(candidate, c.normalPenalty), va, vb,
				                                                    c.shearPenalty, c.friction, Fs0, law.dt, dist)
				                         : fdem::ecContactForces<Real>(overlap, va, vb, params, Fs0, law.dt, dist);
				takeForces(r, f, f.contained, f.potential + f.shearEnergy, -f.Fn * overlap.normal);
			}
			if (law.record) {
				r.shearOn2 = -r.history[0] * overlap.tangent;
				r.area     = overlap.area;
				r.grad     = overlap.grad;
				r.point    = overlap.point;
			}
		}
		r.contact = true;
	}

	// A pair in contact: its forces added, its history appended to `history`, its energies to the
	// sums and its record to `records` (null: not asked for).
	// depthNormals: the depth potential's normal terms of the two elements (null for the other potentials).
	void applyElementPair(FDemMesh& A, FDemMesh& B, int a, int b, const PairResult& r, const PairLaw& law, std::vector<Real>& history, PairTotals& t,
	                      Vector2r& onB, FDemMeshPair* records, const FDemMeshContact::DepthNormals* depthNormals)
	{
		if (r.contained && !t.contained++) {
			t.containedA = a;
			t.containedB = b;
		}
		history.insert(history.end(), r.history.begin(), r.history.begin() + law.historyLength());
		if (!law.munjiza || law.track) t.energy += r.energy;
		t.slipWork += r.slipWork;
		if (records) {
			recordForces(*records, r.normalOn2, r.shearOn2);
			if (!law.munjiza) {
				records->areas.push_back(r.area);
				records->gradients.insert(records->gradients.end(), { r.grad.x(), r.grad.y() });
				records->contactPoints.insert(records->contactPoints.end(), { r.point.x(), r.point.y() });
				records->sliding.push_back(r.sliding);
			}
		}
		for (int i = 0; i < 3; ++i) {
			A.interactionForce[A.triangles[3 * a + i]] += r.con[i];
			B.interactionForce[B.triangles[3 * b + i]] += r.tar[i];
			onB += r.tar[i];
		}
		if (depthNormals) { // the normals' share, to the elements' boundary nodes and their neighbours (it sums to zero per element)
			fdem::arrays::addNormalChain<Real>(depthMesh(A), a, (*depthNormals)[0], [&](int n, const Vector2r& f) { A.interactionForce[n] += f; });
			fdem::arrays::addNormalChain<Real>(depthMesh(B), b, (*depthNormals)[1], [&](int n, const Vector2r& f) { B.interactionForce[n] += f; });
		}
		++t.contacts;
	}

	// One pair of mesh bodies (or one mesh with itself): candidates, overlaps, forces into the meshes' interactionForce.
	constexpr size_t pairBlock = 4096; // candidates evaluated in parallel at a time (their results fit in the caches)

	PairTotals stepPair(FDemMesh& A, FDemMesh& B, const FDemMat& matA, const FDemMat& matB, FDemMeshPair& pair, Real margin, const PairLaw& law,
	                    std::vector<PairResult>& results, FDemMeshContact::PotentialScratch& scratch)
	{
		updateCandidates(A, B, pair, margin);
		pair.candidatePairs = (long)pair.candidates.pairs.size();
		pair.listBuilds     = pair.candidates.builds;

		// The last step's table, in the candidates' (a, b) order like the new one: read it by one
		// forward merge (no map), then write the new table over it.
		const std::vector<int>  last1 = std::move(pair.elements1), last2 = std::move(pair.elements2);
		const std::vector<Real> lastHistory = std::move(pair.shear);
		const size_t            stride      = law.historyLength();
		if (lastHistory.size() != stride * last1.size())
			throw std::invalid_argument("FDemMeshContact: a contact table holds " + std::to_string(lastHistory.size()) + " history values for "
			                            + std::to_string(last1.size()) + " pairs, not " + std::to_string(stride)
			                            + " each: was the scene saved with the other contact law?");
		pair.elements1.clear();
		pair.elements2.clear();
		pair.shear.clear();
		// the new table is about as long as the last: one allocation each, not a doubling's copies
		const size_t expected = last1.size() + last1.size() / 8 + 16;
		pair.elements1.reserve(expected);
		pair.elements2.reserve(expected);
		pair.shear.reserve(stride * expected);
		clearRecords(pair); // also of the steps before recordPairs was turned off
		FDemMeshPair* records = law.record ? &pair : nullptr;
		size_t next = 0;

		FDemContactParameters c(matA, matB);
		if (pair.friction >= 0) c.friction = pair.friction;
		PairTotals                  t;
		Vector2r                    onB = Vector2r::Zero();
		// A pair of the last table whose contact ends drops its history: its springs' energy is
		// dissipated (kernels: ecShearRelease, munjizaSpringEnergy), as the node core's laws book it.
		const auto release = [&](size_t entry) { t.slipWork += releasedSpringEnergy(&lastHistory[stride * entry], c, law); };
		// Per block of candidates: their last entries found by the forward merge, the pairs evaluated
		// in parallel, then applied in candidate order with the merge's releases, as one serial loop.
		const auto& candidates = pair.candidates.pairs;
		const auto& refsA      = A.references(); // built here, before the threads read them
		const auto& refsB      = B.references();
		if (law.potential != Potential::Pair && (A.jointCount() > 0 || B.jointCount() > 0))
			throw std::invalid_argument("FDemMeshContact.potential = '" + std::string(law.potential == Potential::Body ? "body" : "depth")
			                            + "' does not support fracturable meshes (the body-level potential has no notion of two fragments "
			                              "of one body; the depth data's free boundary is fixed): use potential = 'pair'");
		if (law.potential == Potential::Body) { // every overlap before any force: the sums of the body pairs
			fdem::arrays::sumBodyPairs<Real>({ A.pos, A.triangles, refsA, A.elementPiece }, { B.pos, B.triangles, refsB, B.elementPiece }, &A == &B,
			                                 candidates, scratch.bodyLevel);
			t.energy += scratch.bodyLevel.potential(c.normalPenalty);
		}
		const bool depth = law.potential == Potential::Depth;
		// the candidates within the margin at the list's build: the others cannot touch before the next
		const std::vector<int>& near = pair.candidates.near;
		results.resize(std::min(pairBlock, near.size()));
		if (depth) scratch.depthNormals.resize(results.size());
		for (size_t first = 0; first < near.size(); first += pairBlock) {
			const long count = (long)std::min(pairBlock, near.size() - first);
			size_t     probe = next;
			for (long k = 0; k < count; ++k) {
				const auto& [a, b] = candidates[near[first + k]];
				while (probe < last1.size() && std::make_pair(last1[probe], last2[probe]) < std::make_pair(a, b))
					++probe;
				results[k].releaseTo = probe; // the entries before it end before this candidate
				const bool kept      = probe < last1.size() && last1[probe] == a && last2[probe] == b;
				results[k].last      = kept ? (long)probe++ : -1;
			}
#pragma omp parallel for schedule(dynamic, 64) if (count > 256) // pairs in contact cost several times the others
			for (long k = 0; k < count; ++k) {
				const auto& [a, b] = candidates[near[first + k]];
				const long last    = results[k].last;
				evaluateElementPair(A, B, refsA, refsB, a, b, c, law, last >= 0 ? &lastHistory[stride * last] : nullptr, scratch, near[first + k], k,
				                    results[k]);
			}
			for (long k = 0; k < count; ++k) {
				const auto& [a, b] = candidates[near[first + k]];
				while (next < results[k].releaseTo)
					release(next++);
				const bool kept = results[k].last >= 0; // the entry at `next`
				if (kept) ++next;
				if (!results[k].contact) {
					if (kept) release(next - 1);
					continue;
				}
				applyElementPair(A, B, a, b, results[k], law, pair.shear, t, onB, records, depth ? &scratch.depthNormals[k] : nullptr);
				pair.elements1.push_back(a);
				pair.elements2.push_back(b);
			}
		}
		while (next < last1.size())
			release(next++);
		pair.forceOn2 = onB;
		if (law.track)
			for (size_t k = 0; k < pair.elements1.size(); ++k)
				t.springs += releasedSpringEnergy(&pair.shear[stride * k], c, law);
		return t;
	}
}

// The springs of the last step's tables whose interactions the collider has erased since (their
// tables went with them, so stepPair could not release them; a pair still stepped released its
// own, unless its interaction is new: the collider erased the old one and made another); remembers
// the tables of `stepped` (in id order, as action steps them) that hold springs.
Real FDemMeshContact::releaseErasedTables()
{
	Real   released = 0;
	size_t k        = 0;
	for (size_t j = 0; j < heldSpringEnergy.size(); ++j) {
		const std::pair<int, int> last { heldPairs[2 * j], heldPairs[2 * j + 1] };
		while (k < stepped.size() && stepped[k].bodies < last)
			++k;
		const bool kept = k < stepped.size() && stepped[k].bodies == last && !stepped[k].fresh;
		if (!kept) released += heldSpringEnergy[j];
	}
	heldPairs.clear();
	heldSpringEnergy.clear();
	for (const SteppedTable& t : stepped) {
		if (!(t.springs > 0)) continue;
		heldPairs.push_back(t.bodies.first);
		heldPairs.push_back(t.bodies.second);
		heldSpringEnergy.push_back(t.springs);
	}
	return released;
}

namespace {
	// The law the pairs are stepped with over a kick interval dt (the engine's attributes checked).
	PairLaw pairLawOf(const FDemMeshContact& e, const Scene& scene, Real dt)
	{
		if (e.law != "energy" && e.law != "munjiza")
			throw std::invalid_argument("FDemMeshContact.law = '" + e.law + "' is not 'energy' or 'munjiza'");
		if (e.potential != "pair" && e.potential != "body" && e.potential != "depth")
			throw std::invalid_argument("FDemMeshContact.potential = '" + e.potential + "' is not 'pair', 'body' or 'depth'");
		if (e.potential != "pair" && e.law != "energy")
			throw std::invalid_argument("FDemMeshContact.potential = '" + e.potential + "' needs law = 'energy', not '" + e.law + "'");
		using P      = PairLaw::Potential;
		const P pot  = e.potential == "body" ? P::Body : e.potential == "depth" ? P::Depth : P::Pair;
		return { e.law == "munjiza", e.variational, pot, e.depthLength, scene.trackEnergy, e.recordPairs, dt };
	}
}

void FDemMeshContact::action()
{
	if (cachedBodies.changed(*scene->bodies)) {
		meshBodies.clear();
		for (const auto& b : *scene->bodies)
			if (meshOf(b)) meshBodies.push_back(b.get());
		cachedBodies.remember(*scene->bodies);
	}
	substepPairs.clear();
	if (meshBodies.empty()) return;
	// with FDemMeshStep's fast clock (substeps k > 1) the contact kicks every dt/k (its shear
	// increments are over dt/k), and the bodies with element pairs within the margin take that clock
	const int     substeps = FDemMeshStep::substepsIn(*scene);
	const PairLaw pairLaw  = pairLawOf(*this, *scene, scene->dt / substeps);
	if (pairLaw.potential == PairLaw::Potential::Depth) {
		if (!(depthLength > 0))
			throw std::invalid_argument("FDemMeshContact.depthLength = " + std::to_string(depthLength)
			                            + " m must be > 0 (fdem.engines(potential='depth') sets it)");
		for (const Body* b : meshBodies)
			if (!depthMesh(*static_cast<const FDemMesh*>(b->shape.get())).complete())
				throw std::runtime_error("FDemMeshContact: mesh body #" + std::to_string(b->id) + " has no depth data (FDemMesh.depth*) for "
				                         "its arrays: build the engines with fdem.engines(potential='depth') after adding every body");
	}
	if (substeps > 1)
		for (Body* b : meshBodies)
			static_cast<FDemMesh*>(b->shape.get())->contactNear = false;
	const Real margin = this->margin >= 0 ? this->margin : colliderVerletDist(*scene);
	Real       energy = 0, slipWork = 0;
	long       contacts = 0;
	stepped.clear();
	// The pair fdem.run names when one triangle lay wholly inside another (the step's first such pair).
	bool       containedNamed = false;
	const auto noteContained  = [&](const PairTotals& t, Body::id_t con, Body::id_t tar) {
		containedPairs += t.contained;
		if (t.contained && !containedNamed) {
			lastContained  = { con, t.containedA, tar, t.containedB };
			containedNamed = true;
		}
	};
	// The pairs of mesh bodies in the order of their ids: the collider makes interactions in an order
	// that depends on its threads, and a node touched by two pairs sums their forces in this order.
	meshPairs.clear();
	for (const auto& I : *scene->interactions)
		if (meshOf(Body::byId(I->getId1(), scene)) && meshOf(Body::byId(I->getId2(), scene))) meshPairs.push_back(I.get());
	const auto bodies = [](const Interaction* I) { return std::make_pair(std::min(I->getId1(), I->getId2()), std::max(I->getId1(), I->getId2())); };
	std::sort(meshPairs.begin(), meshPairs.end(), [&](const Interaction* x, const Interaction* y) { return bodies(x) < bodies(y); });
	for (Interaction* I : meshPairs) {
		const shared_ptr<Body>& b1 = Body::byId(I->getId1(), scene);
		const shared_ptr<Body>& b2 = Body::byId(I->getId2(), scene);
		// fdem.mpi: a pair of two mirrors is its owners' to evaluate; a pair with a mirror is evaluated
		// on both ranks (each keeping the forces on its own nodes) and its energies count on one
		if (!fdemRanks::ownedHere(*scene, *b1) && !fdemRanks::ownedHere(*scene, *b2)) continue;
		const bool counted = fdemRanks::pairCountedHere(*scene, *b1, *b2);
		FDemMesh * A = meshOf(b1), *B = meshOf(b2);
		const bool ordered = I->getId1() < I->getId2(); // body 1 of the pair: the lower id, the contactors
		FDemMesh&  con = ordered ? *A : *B;
		FDemMesh&  tar = ordered ? *B : *A;
		const auto matCon = dynamic_cast<const FDemMat*>((ordered ? b1 : b2)->material.get());
		const auto matTar = dynamic_cast<const FDemMat*>((ordered ? b2 : b1)->material.get());
		if (!matCon || !matTar)
			throw std::invalid_argument("FDemMeshContact: mesh bodies #" + std::to_string(b1->id) + " and #" + std::to_string(b2->id)
			                            + " need FDemMat materials");
		const bool fresh = !I->phys; // a new interaction (perhaps of bodies whose old one the collider just erased)
		if (fresh) I->phys = shared_ptr<IPhys>(new FDemMeshPair);
		auto pair = dynamic_cast<FDemMeshPair*>(I->phys.get());
		if (!pair) continue; // another engine's interaction
		for (FDemMesh* m : { &con, &tar })
			if (m->interactionForce.size() != m->pos.size()) m->interactionForce.assign(m->pos.size(), Vector2r::Zero());
		const PairTotals t = stepPair(con, tar, *matCon, *matTar, *pair, margin, pairLaw, pairResults, potentialScratch);
		if (substeps > 1 && !pair->candidates.near.empty()) { // both bodies on the fast clock
			con.contactNear = tar.contactNear = true;
			substepPairs.push_back({ &con, &tar, matCon, matTar, pair });
		}
		if (counted) {
			energy += t.energy;
			slipWork += t.slipWork;
		}
		contacts += t.contacts;
		noteContained(t, ordered ? b1->id : b2->id, ordered ? b2->id : b1->id);
		stepped.push_back({ { std::min(I->getId1(), I->getId2()), std::max(I->getId1(), I->getId2()) }, counted ? t.springs : Real(0), fresh });
	}
	const Real erased = releaseErasedTables(); // no spring energy without trackEnergy: nothing stale is kept
	if (scene->trackEnergy) slipWork += erased;
	// Inside each group or fracturable mesh: its pieces, or those its broken joints have made.
	for (Body* b : meshBodies) {
		FDemMesh* mesh = static_cast<FDemMesh*>(b->shape.get());
		if (!mesh->hasSelfContact() || !fdemRanks::ownedHere(*scene, *b)) continue; // a mirror's inside is its owner's
		const auto mat = dynamic_cast<const FDemMat*>(b->material.get());
		if (!mat) throw std::invalid_argument("FDemMeshContact: mesh body #" + std::to_string(b->id) + " needs an FDemMat material");
		if (!mesh->selfContact) mesh->selfContact = shared_ptr<FDemMeshPair>(new FDemMeshPair);
		if (mesh->interactionForce.size() != mesh->pos.size()) mesh->interactionForce.assign(mesh->pos.size(), Vector2r::Zero());
		const PairTotals t = stepPair(*mesh, *mesh, *mat, *mat, *mesh->selfContact, margin, pairLaw, pairResults, potentialScratch);
		// a body on the fast clock keeps its pieces' contact in the fast passes (its joints may break there)
		if (substeps > 1 && (mesh->contactNear || !mesh->selfContact->candidates.near.empty())) {
			mesh->contactNear = true;
			substepPairs.push_back({ mesh, mesh, mat, mat, mesh->selfContact.get() });
		}
		energy += t.energy;
		slipWork += t.slipWork;
		contacts += t.contacts;
		noteContained(t, b->id, b->id);
	}
	contactPairs = contacts;
	slipWork += pendingSlipWork; // the fast passes' after the last whole step: booked at this one
	pendingSlipWork = 0;
	if (scene->trackEnergy) {
		scene->energy->add(energy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
		scene->energy->add(slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
	}
}

// The pairs of this step's bodies on the fast clock again, at their positions of a fast step
// (FDemMeshStep's substeps): forces into the meshes' interactionForce, shear histories advanced over
// h; their slip work, done after this whole step, is booked at the next (the ledger is of whole
// steps); the contact energy stays the whole step's.
void FDemMeshContact::substepPass(Real h)
{
	if (substepPairs.empty()) return;
	const PairLaw pairLaw  = pairLawOf(*this, *scene, h);
	const Real    margin   = this->margin >= 0 ? this->margin : colliderVerletDist(*scene);
	Real          slipWork = 0;
	for (const PairToStep& p : substepPairs)
		slipWork += stepPair(*p.con, *p.tar, *p.matCon, *p.matTar, *p.pair, margin, pairLaw, pairResults, potentialScratch).slipWork;
	if (scene->trackEnergy) pendingSlipWork += slipWork;
}

} // namespace yade
