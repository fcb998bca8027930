// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMeshContact.hpp"
#include "FDemMat.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Overlap.hpp"
#include <core/Interaction.hpp>
#include <core/Scene.hpp>
#include <pkg/common/InsertionSortCollider.hpp>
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
		long contained = 0, contacts = 0;
	};

	// One pair of mesh bodies: candidates, overlaps, forces into both meshes' contactForce.
	PairTotals stepPair(FDemMesh& A, FDemMesh& B, const FDemMat& matA, const FDemMat& matB, FDemMeshPair& pair, Real margin, Real dt, bool variational)
	{
		if (pair.revisionA != A.revision || pair.revisionB != B.revision) pair.candidates = {};
		pair.revisionA = A.revision;
		pair.revisionB = B.revision;
		pair.candidates.update(A.pos, A.triangles, B.pos, B.triangles, margin);
		pair.candidatePairs = (long)pair.candidates.pairs.size();
		pair.listBuilds     = pair.candidates.builds;

		// The last step's table, in the candidates' (a, b) order like the new one: read it by one
		// forward merge (no map), then write the new table over it.
		const std::vector<int>  last1 = std::move(pair.elements1), last2 = std::move(pair.elements2);
		const std::vector<Real> lastShear = std::move(pair.shear);
		pair.elements1.clear();
		pair.elements2.clear();
		pair.shear.clear();
		size_t next = 0;

		const FDemContactParameters c(matA, matB);
		const auto&                 refsA = A.references();
		const auto&                 refsB = B.references();
		PairTotals                  t;
		Vector2r                    onB = Vector2r::Zero();
		for (const auto& [a, b] : pair.candidates.pairs) {
			const fdem::Tri2<Real> xa = fdem::arrays::cornerValues<Real>(A.pos, A.triangles, a);
			const fdem::Tri2<Real> xb = fdem::arrays::cornerValues<Real>(B.pos, B.triangles, b);
			if (fdem::separatedForOverlap<Real>(xa, xb)) continue;
			const auto overlap = fdem::triangleOverlap<Real>(xa, xb);
			if (!(overlap.area > 0)) continue; // separated: the pair's shear history ends
			// entries passed over ended: their shear springs' energy is dissipated (as the node core's law)
			while (next < last1.size() && std::make_pair(last1[next], last2[next]) < std::make_pair(a, b))
				t.slipWork += fdem::ecShearRelease<Real>(lastShear[next++], c.shearPenalty);
			const bool                 kept   = next < last1.size() && last1[next] == a && last2[next] == b;
			const Real                 FsPrev = kept ? lastShear[next++] : 0;
			const fdem::EcParams<Real> params { c.normalPenalty, c.shearPenalty, c.friction, (refsA[a].area + refsB[b].area) / 2 };
			const auto                 f = fdem::ecContactForces<Real>(
                                overlap,
                                fdem::arrays::cornerValues<Real>(A.vel, A.triangles, a),
                                fdem::arrays::cornerValues<Real>(B.vel, B.triangles, b),
                                params,
                                FsPrev,
                                dt,
                                variational ? fdem::EcDistribution::Variational : fdem::EcDistribution::Paper);
			if (f.contained) ++t.contained;
			for (int i = 0; i < 3; ++i) {
				A.contactForce[A.triangles[3 * a + i]] += f.con[i];
				B.contactForce[B.triangles[3 * b + i]] += f.tar[i];
				onB += f.tar[i];
			}
			pair.elements1.push_back(a);
			pair.elements2.push_back(b);
			pair.shear.push_back(f.Fs);
			t.energy += f.potential + f.shearEnergy;
			t.slipWork += f.slipWork;
			++t.contacts;
		}
		for (; next < last1.size(); ++next)
			t.slipWork += fdem::ecShearRelease<Real>(lastShear[next], c.shearPenalty);
		pair.forceOn2 = onB;
		return t;
	}
}

void FDemMeshContact::action()
{
	const Real margin = this->margin >= 0 ? this->margin : colliderVerletDist(*scene);
	Real       energy = 0, slipWork = 0;
	long       contacts = 0;
	for (const auto& I : *scene->interactions) {
		const shared_ptr<Body>& b1 = Body::byId(I->getId1(), scene);
		const shared_ptr<Body>& b2 = Body::byId(I->getId2(), scene);
		FDemMesh *              A = meshOf(b1), *B = meshOf(b2);
		if (!A || !B) continue;
		const bool ordered = I->getId1() < I->getId2(); // body 1 of the pair: the lower id, the contactors
		FDemMesh&  con = ordered ? *A : *B;
		FDemMesh&  tar = ordered ? *B : *A;
		const auto matCon = dynamic_cast<const FDemMat*>((ordered ? b1 : b2)->material.get());
		const auto matTar = dynamic_cast<const FDemMat*>((ordered ? b2 : b1)->material.get());
		if (!matCon || !matTar)
			throw std::invalid_argument("FDemMeshContact: mesh bodies #" + std::to_string(b1->id) + " and #" + std::to_string(b2->id)
			                            + " need FDemMat materials");
		if (!I->phys) I->phys = shared_ptr<IPhys>(new FDemMeshPair);
		auto pair = dynamic_cast<FDemMeshPair*>(I->phys.get());
		if (!pair) continue; // another engine's interaction
		for (FDemMesh* m : { &con, &tar })
			if (m->contactForce.size() != m->pos.size()) m->contactForce.assign(m->pos.size(), Vector2r::Zero());
		const PairTotals t = stepPair(con, tar, *matCon, *matTar, *pair, margin, scene->dt, variational);
		energy += t.energy;
		slipWork += t.slipWork;
		contacts += t.contacts;
		containedPairs += t.contained;
	}
	contactPairs = contacts;
	if (scene->trackEnergy) {
		scene->energy->add(energy, "fdemContact", contactEnergyIndex, /*reset every step*/ true);
		scene->energy->add(slipWork, "fdemFriction", frictionWorkIndex, /*incremental*/ false);
	}
}

} // namespace yade
