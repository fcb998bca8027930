// The body-level potential on the array core: the element
// pairs of two bodies share one potential phi_ab = P_n S_ab^2/(2 S_d,ab) of their summed overlap
// S_ab = sum S_ij, with S_d,ab = (A_a + A_b)/2 of the bodies' reference areas, and each pair in
// contact gets the forces of phi_ab' = P_n S_ab/S_d,ab (kernels/EnergyContact.hpp, ecPairForces).
// A body is a mesh body or a piece of a group (elementPiece): the pieces of one group meet in the
// group's pass with itself, where the body pair is the pair of pieces. YADE-free.
//
// It needs every S_ij before any force, so the contact pass runs it first over its candidates:
// the overlaps in parallel, then the sums per body pair in candidate order (the result does not
// depend on the number of threads).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "arrays/MeshPasses.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Overlap.hpp"
#include "kernels/Separation.hpp"
#include <algorithm>
#include <utility>
#include <vector>

namespace fdem::arrays {

// The reference area of each body of a mesh: of each piece (elementPiece, a group), or of the
// whole mesh (one body, 0).
template <class R> void bodyAreas(const std::vector<CstReference<R>>& refs, const std::vector<int>& elementPiece, std::vector<R>& areas)
{
	areas.assign(1, R(0));
	for (size_t k = 0; k < refs.size(); ++k) {
		const size_t body = elementPiece.empty() ? 0 : (size_t)elementPiece[k];
		if (areas.size() <= body) areas.resize(body + 1, R(0));
		areas[body] += refs[k].area;
	}
}

// The body of element k of a mesh: its piece, or 0 (a mesh without pieces is one body).
inline int bodyOf(const std::vector<int>& elementPiece, int k) { return elementPiece.empty() ? 0 : elementPiece[k]; }

// One pass's body pairs and, per candidate element pair, its overlap area and body pair.
template <class R> struct BodyPairSums {
	std::vector<R>                   area;          // per candidate: S_ij (0: apart)
	std::vector<int>                 bodyPair;      // per candidate: the index of its body pair (-1: apart)
	std::vector<std::pair<int, int>> bodies;        // the body pairs in contact (of A, of B), in increasing order
	std::vector<R>                   overlap;       // per body pair: S_ab
	std::vector<R>                   referenceArea; // per body pair: S_d,ab
	std::vector<R>                   areasA, areasB; // scratch: the reference areas of the bodies of A and B
	std::vector<std::pair<std::pair<int, int>, int>> keyed; // scratch: (body pair, candidate) of the pairs in contact

	// phi_ab' of candidate k's body pair (k in contact).
	R dphi(size_t k, R Pn) const { return Pn * overlap[bodyPair[k]] / referenceArea[bodyPair[k]]; }
	// The sum of the body pairs' potentials, in the order of the pairs.
	R potential(R Pn) const
	{
		R sum = 0;
		for (size_t p = 0; p < bodies.size(); ++p)
			sum += ecPotential<R>(overlap[p], Pn, referenceArea[p]);
		return sum;
	}
};

// A mesh's part in a pass: its nodes, elements, their reference data and pieces.
template <class R> struct BodyLevelMesh {
	const Vec2s<R>&                     x;
	const std::vector<int>&             triangles;
	const std::vector<CstReference<R>>& refs;
	const std::vector<int>&             elementPiece;
};

// The sums of the candidates (a of A, b of B; `self`: A and B are one mesh, the lower piece of a
// pair first). The overlap test is the contact pass's (separated, then the overlap's area).
template <class R>
void sumBodyPairs(const BodyLevelMesh<R>& A, const BodyLevelMesh<R>& B, bool self, const std::vector<std::pair<int, int>>& candidates, BodyPairSums<R>& out)
{
	bodyAreas<R>(A.refs, A.elementPiece, out.areasA);
	bodyAreas<R>(B.refs, B.elementPiece, out.areasB);
	const long n = (long)candidates.size();
	out.area.resize(n);
#pragma omp parallel for schedule(static) if (n > 256)
	for (long k = 0; k < n; ++k) {
		const Tri2<R> xa = cornerValues<R>(A.x, A.triangles, candidates[k].first);
		const Tri2<R> xb = cornerValues<R>(B.x, B.triangles, candidates[k].second);
		out.area[k]      = separatedForOverlap<R>(xa, xb) ? R(0) : triangleOverlap<R, false, false>(xa, xb).area;
	}
	out.keyed.clear();
	for (long k = 0; k < n; ++k) {
		if (!(out.area[k] > 0)) continue;
		const int a = bodyOf(A.elementPiece, candidates[k].first), b = bodyOf(B.elementPiece, candidates[k].second);
		out.keyed.push_back({ self && b < a ? std::make_pair(b, a) : std::make_pair(a, b), (int)k });
	}
	std::sort(out.keyed.begin(), out.keyed.end()); // by body pair, then candidate: each S_ab summed in candidate order
	out.bodyPair.assign(n, -1);
	out.bodies.clear();
	out.overlap.clear();
	out.referenceArea.clear();
	for (const auto& [bodies, k] : out.keyed) {
		if (out.bodies.empty() || out.bodies.back() != bodies) {
			out.bodies.push_back(bodies);
			out.overlap.push_back(R(0));
			out.referenceArea.push_back((out.areasA[bodies.first] + out.areasB[bodies.second]) / 2);
		}
		out.overlap.back() += out.area[k];
		out.bodyPair[k] = (int)out.bodies.size() - 1;
	}
}

} // namespace fdem::arrays
