// The cohesive joints of a fracturable mesh held as arrays, YADE-free like the kernels they call:
// the joint law of every intact joint (kernels/Joint.hpp, unchanged), its four nodal forces
// gathered per node in joint order, the joints' time-step bound, and the rule that says which
// element pairs of the body contact may take.
//
// Conventions (those of arrays/MeshPasses.hpp, plus):
// - A fracturable mesh gives every element its own three nodes. Joint j joins elements
//   jointElements[2 j] (A) and [2 j + 1] (B); its nodes joints[4 j .. 4 j + 3] are A's edge
//   0 -> 1 counter-clockwise, then B's facing nodes 2, 3 (3 faces 0, 2 faces 1).
// - elementVertex[3 k + c]: the vertex of the original (conforming) mesh that corner c of
//   element k is a copy of. Elements that share an original vertex are neighbours there.
// - Forces reach the nodes without races and in a fixed order: the joints go in chunks of
//   jointChunk consecutive joints, the chunks are coloured so that no two of a colour share a node
//   (jointChunkColors), and each joint adds its four forces to the nodes, one colour after the
//   other, the chunks of a colour in parallel, each chunk's joints in order (a sweep over
//   contiguous states and nearby nodes: colouring single joints strided every pass over the whole
//   history, 14 % slower). A fracturable mesh's node is on at most two joints (the two edges of its
//   element at it), and a sum of two is the same in either order: the forces are, bit for bit,
//   those a serial loop over the joints adds (a mesh whose nodes carry three or more joints gets
//   the colours' fixed order, the same for any number of threads).
// - Contact inside the body (doc: fdem.fracture's module docstring): a pair of elements held by
//   an intact joint is the joint's, not contact's; so is a pair that shares only an original
//   vertex while every joint at that vertex is intact (the vertex is "closed"). The first joint
//   that breaks at a vertex opens it for good. Without the vertex rule (vertexRule false) every
//   vertex is open.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "arrays/MeshPasses.hpp"
#include "kernels/Joint.hpp"
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fdem::arrays {

template <class R> Quad2<R> jointNodes(const Vec2s<R>& x, const std::vector<int>& joints, long j)
{
	return { x[joints[4 * j]], x[joints[4 * j + 1]], x[joints[4 * j + 2]], x[joints[4 * j + 3]] };
}

// Compressed rows: row r holds items[begin[r]] .. items[begin[r + 1] - 1].
struct Rows {
	std::vector<int> begin { 0 };
	std::vector<int> items;
	int              size(int r) const { return begin[r + 1] - begin[r]; }
};

// The rows of `count` keys from (key, item) pairs in item order.
inline Rows rowsOf(int count, const std::vector<std::pair<int, int>>& keyItem)
{
	Rows r;
	r.begin.assign(count + 1, 0);
	for (const auto& [k, i] : keyItem)
		++r.begin[k + 1];
	for (int k = 0; k < count; ++k)
		r.begin[k + 1] += r.begin[k];
	r.items.resize(keyItem.size());
	std::vector<int> next(r.begin.begin(), r.begin.end() - 1);
	for (const auto& [k, i] : keyItem)
		r.items[next[k]++] = i;
	return r;
}

// Joints per chunk of the joint pass: chunk k holds joints [k jointChunk, (k + 1) jointChunk).
constexpr int jointChunk = 512;

// The chunks of joints by colour (row c: the chunks of colour c, increasing): a greedy colouring
// in chunk order, each chunk the lowest colour no chunk before it on one of its nodes has.
inline Rows jointChunkColors(const std::vector<int>& joints, int nodeCount)
{
	const long                       nj = (long)joints.size() / 4, chunks = (nj + jointChunk - 1) / jointChunk;
	std::vector<unsigned long long>  used(nodeCount, 0); // per node, the colours of its chunks so far
	std::vector<std::pair<int, int>> colorChunk;
	colorChunk.reserve(chunks);
	int colors = 0;
	for (long k = 0; k < chunks; ++k) {
		const long         first = k * jointChunk, last = std::min(nj, first + jointChunk);
		unsigned long long taken = 0;
		for (long n = 4 * first; n < 4 * last; ++n)
			taken |= used[joints[n]];
		if (~taken == 0)
			throw std::invalid_argument("joints " + std::to_string(first) + " to " + std::to_string(last - 1) + " share their nodes with joints of 64 colours: more joints on one node than a mesh can have");
		const int c = __builtin_ctzll(~taken);
		for (long n = 4 * first; n < 4 * last; ++n)
			used[joints[n]] |= 1ULL << c;
		colorChunk.emplace_back(c, (int)k);
		colors = std::max(colors, c + 1);
	}
	return rowsOf(colors, colorChunk);
}

// What the joint passes derive from the joint and element arrays (rebuilt when they change).
struct JointTopology {
	Rows        colorChunks;    // the chunks of joints by colour (jointChunkColors)
	Rows        elementJoints;  // per element, its joints
	Rows        vertexJoints;   // per original vertex, the joints with an end at it
	Rows        vertexElements; // per original vertex, the elements with a corner at it
	int         vertexCount = 0;
};

// The ends of joint j are the original vertices of A's corners at nodes 0 and 1.
inline std::array<int, 2> jointEnds(const std::vector<int>& triangles, const std::vector<int>& elementVertex, const std::vector<int>& joints, const std::vector<int>& jointElements, long j)
{
	const int          a = jointElements[2 * j];
	std::array<int, 2> ends { -1, -1 };
	for (int c = 0; c < 3; ++c)
		for (int n = 0; n < 2; ++n)
			if (triangles[3 * a + c] == joints[4 * j + n]) ends[n] = elementVertex[3 * a + c];
	return ends;
}

inline JointTopology jointTopology(const std::vector<int>& triangles, const std::vector<int>& elementVertex, const std::vector<int>& joints, const std::vector<int>& jointElements, int nodeCount)
{
	JointTopology t;
	const long    nj = (long)jointElements.size() / 2, ne = (long)triangles.size() / 3;
	t.colorChunks = jointChunkColors(joints, nodeCount);
	std::vector<std::pair<int, int>> elementJoint, vertexJoint, vertexElement;
	for (long j = 0; j < nj; ++j) {
		elementJoint.emplace_back(jointElements[2 * j], (int)j);
		elementJoint.emplace_back(jointElements[2 * j + 1], (int)j);
		for (int v : jointEnds(triangles, elementVertex, joints, jointElements, j))
			vertexJoint.emplace_back(v, (int)j);
	}
	for (int v : elementVertex)
		t.vertexCount = std::max(t.vertexCount, v + 1);
	for (long k = 0; k < (long)elementVertex.size() / 3; ++k)
		for (int c = 0; c < 3; ++c)
			vertexElement.emplace_back(elementVertex[3 * k + c], (int)k);
	t.elementJoints  = rowsOf((int)ne, elementJoint);
	t.vertexJoints   = rowsOf(t.vertexCount, vertexJoint);
	t.vertexElements = rowsOf(t.vertexCount, vertexElement);
	return t;
}

// Per original vertex, 1 where a joint at it has broken (contact may act between the elements
// that meet there).
template <class R> std::vector<char> openVertices(const JointTopology& t, const std::vector<JointElementState<R>>& states)
{
	std::vector<char> open(t.vertexCount, 0);
	for (int v = 0; v < t.vertexCount; ++v)
		for (int e = t.vertexJoints.begin[v]; e < t.vertexJoints.begin[v + 1]; ++e)
			if (states[t.vertexJoints.items[e]].broken) open[v] = 1;
	return open;
}

// The original vertices elements a and b share (count, and the last one found).
struct SharedVertices {
	int count = 0, vertex = -1;
};

inline SharedVertices sharedVertices(const std::vector<int>& elementVertex, int a, int b)
{
	SharedVertices s;
	for (int c = 0; c < 3; ++c)
		for (int d = 0; d < 3; ++d)
			if (elementVertex[3 * a + c] == elementVertex[3 * b + d]) {
				++s.count;
				s.vertex = elementVertex[3 * a + c];
			}
	return s;
}

// Whether contact may act between elements a != b of one fracturable mesh (see the header).
template <class R>
bool selfContactAllowed(const JointTopology& t, const std::vector<JointElementState<R>>& states, const std::vector<char>& openVertex, const std::vector<int>& elementVertex, const std::vector<int>& jointElements, bool vertexRule, int a, int b)
{
	const SharedVertices s = sharedVertices(elementVertex, a, b);
	if (s.count == 0) return true;
	for (int e = t.elementJoints.begin[a]; e < t.elementJoints.begin[a + 1]; ++e) {
		const int j = t.elementJoints.items[e];
		if (jointElements[2 * j] == b || jointElements[2 * j + 1] == b) return states[j].broken;
	}
	return s.count > 1 || !vertexRule || openVertex[s.vertex];
}

// What the joint pass writes per joint.
template <class R> struct JointOutputs {
	std::vector<R> stored, dissipated, friction, booked;
	std::vector<char> brokeNow; // 1 where the joint broke in this step
	// energy: whether the pass writes the energies (a scene that keeps the ledger); without, they
	// hold nothing (no stale values, no memory)
	void resize(size_t joints, bool energy)
	{
		brokeNow.resize(joints);
		for (std::vector<R>* v : { &stored, &dissipated, &friction, &booked })
			if (energy) v->resize(joints);
			else std::vector<R>().swap(*v);
	}
};

template <class R> struct JointPassResult {
	R                stored = 0, dissipated = 0, friction = 0; // summed in joint order (J/m)
	R                booked = 0; // the ledger's fracture work, ledgerWork - stored (kernels/Joint.hpp)
	std::vector<int> broken;                                   // the joints that broke in this step, increasing
	long             nonFinite = -1;                           // the first joint with a non-finite force
};

// One step of joint j (see jointPass), its forces added to f; false where a force is not finite.
// Flattened: GCC at -O2 leaves most of the kernel's small functions (and Eigen's) as calls, a
// fifth of the pass.
template <class R, bool energy>
[[gnu::flatten]] bool jointStep(const JointParams<R>& p, const JointLawScales<R>& u, R length, const std::vector<int>& joints, const Vec2s<R>& x, JointElementState<R>& st, JointElementWorks<R>* wk, long j, JointOutputs<R>& out, Vec2s<R>& f)
{
	const bool wasBroken = st.broken;
	const auto r         = wasBroken ? jointElementForces<R>(p, length, st, wk, jointNodes<R>(x, joints, j)) : jointElementAdvance<R, energy>(p, u, length, st, wk, jointNodes<R>(x, joints, j));
	if (energy) {
		out.stored[j]     = r.broken ? R(0) : r.storedEnergy;
		out.dissipated[j] = r.dissipated;
		out.friction[j]   = r.frictionDissipated;
		out.booked[j]     = r.ledgerDissipated;
	}
	out.brokeNow[j] = r.broken && !wasBroken;
	R zeroIfFinite = 0; // sum of f * 0: 0 where every component is finite, NaN otherwise (no branch per component)
#pragma GCC unroll 4
	for (int i = 0; i < 4; ++i) {
		f[joints[4 * j + i]] += r.force[i];
		zeroIfFinite += r.force[i].x() * 0 + r.force[i].y() * 0;
	}
	return zeroIfFinite == 0;
}

// One step of every joint at nodes x, colour by colour (colors: jointChunkColors), a chunk's joints
// in order: intact ones advance (kernels/Joint.hpp) and add their forces to f; broken ones give none
// and keep their whole work as dissipation. energy: the works advanced too (one per joint); energy =
// false (a scene without an energy ledger, works unread): the same forces and history, the result's
// energies 0.
template <class R, bool energy>
long jointSteps(const JointParams<R>& p, const std::vector<R>& lengths, const std::vector<int>& joints, const Vec2s<R>& x, std::vector<JointElementState<R>>& states, std::vector<JointElementWorks<R>>& works, JointOutputs<R>& out, const Rows& colors, Vec2s<R>& f)
{
	const JointLawScales<R> u   = jointLawScales<R>(p);
	const long              nj  = (long)states.size();
	long                    bad = std::numeric_limits<long>::max();
	// One parallel region for every colour (the loop's barrier between them): an idle thread that
	// sleeps (a low GOMP_SPINCOUNT) is woken once per pass, not once per colour.
#pragma omp parallel
	for (size_t c = 0; c + 1 < colors.begin.size(); ++c) {
		const long first = colors.begin[c], last = colors.begin[c + 1];
#pragma omp for schedule(dynamic, 1) reduction(min : bad)
		for (long e = first; e < last; ++e) {
			const long begin = (long)colors.items[e] * jointChunk, end = std::min(nj, begin + jointChunk);
			for (long j = begin; j < end; ++j)
				if (!jointStep<R, energy>(p, u, lengths[j], joints, x, states[j], energy ? &works[j] : nullptr, j, out, f)) bad = std::min(bad, j);
		}
	}
	return bad;
}

// The works of a scene that starts keeping the energy ledger, or keeps it again: one per joint
// (zero where there were none), their tractions restarted at the history (kernels/Joint.hpp).
template <class R> void restartJointWorks(const JointParams<R>& p, const std::vector<R>& lengths, const std::vector<JointElementState<R>>& states, std::vector<JointElementWorks<R>>& works)
{
	works.resize(states.size());
	for (size_t j = 0; j < states.size(); ++j)
		fdem::restartJointWorks<R>(p, lengths[j], states[j], works[j]);
}

// The joint pass: every joint's step (jointSteps), its forces added to f (a node's force per node),
// then the step's sums in joint order. energy: with the works (one per joint, their tractions
// those of the last step: restartJointWorks where they are not).
template <class R>
JointPassResult<R> jointPass(const JointParams<R>& p, const std::vector<R>& lengths, const std::vector<int>& joints, const Vec2s<R>& x, std::vector<JointElementState<R>>& states, std::vector<JointElementWorks<R>>& works, JointOutputs<R>& out, const Rows& colors, Vec2s<R>& f, bool energy = true)
{
	const long n = (long)states.size();
	out.resize(n, energy);
	if (energy && works.size() != states.size()) throw std::logic_error("jointPass: " + std::to_string(works.size()) + " joint works for " + std::to_string(states.size()) + " joints");
	const long bad = energy ? jointSteps<R, true>(p, lengths, joints, x, states, works, out, colors, f) : jointSteps<R, false>(p, lengths, joints, x, states, works, out, colors, f);
	JointPassResult<R> res;
	const std::vector<char>& broke = out.brokeNow;
	for (long j = 0; j < n; ++j) {
		if (energy) {
			res.stored += out.stored[j];
			res.dissipated += out.dissipated[j];
			res.friction += out.friction[j];
			res.booked += out.booked[j];
		}
		if (broke[j]) res.broken.push_back((int)j);
	}
	if (bad != std::numeric_limits<long>::max()) res.nonFinite = bad;
	return res;
}

// The joints' critical step over the nodes the integrator moves (a joint's
// row sum at each of its nodes is P_f + P_s, P_s where its slider can carry friction; rows add
// over the intact joints; dt = min 2 sqrt(m / row)). +inf without intact joints.
template <class R>
R jointsCriticalDt(const JointParams<R>& p, const std::vector<int>& joints, const std::vector<JointElementState<R>>& states, const std::vector<R>& mass, const std::vector<int>& prescribed)
{
	const bool     slider = p.friction > 0 || p.frictionAngle > 0;
	const R        k      = p.penalty + (slider ? p.frictionPenalty : R(0));
	std::vector<R> row(mass.size(), 0);
	for (size_t j = 0; j < states.size(); ++j)
		if (!states[j].broken)
			for (int i = 0; i < 4; ++i)
				row[joints[4 * j + i]] += k;
	R dt = std::numeric_limits<R>::infinity();
	for (size_t i = 0; i < mass.size(); ++i)
		if (row[i] > 0 && prescribed[i] != prescribedXY) dt = std::min(dt, 2 * std::sqrt(mass[i] / row[i]));
	return dt;
}

} // namespace fdem::arrays
