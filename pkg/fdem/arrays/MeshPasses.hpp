// The passes of one step over a mesh held as arrays (structure of arrays), YADE-free like the
// kernels they call: the element law (kernels/Cst.hpp), the gather of nodal forces, the energy
// ledger (kernels/Ledger.hpp) and the leapfrog of central differences.
//
// Conventions:
// - Nodes: position x, velocity v (v_{n-1/2} between steps; the prescribed velocity on a
//   prescribed DOF), force f (total of the step, gravity excluded), lumped mass m, `prescribed`
//   bits (1: x, 2: y), one entry per node, indexed 0..N-1.
// - Elements: three node indices per element, counter-clockwise in the reference configuration,
//   flat (3 k + c is corner c of element k).
// - Forces reach the nodes without races and in a fixed order: each element writes its three
//   corner forces to its own slots, then each node sums the slots of its corners in increasing
//   element order (NodeCorners). The result does not depend on the number of threads, and equals,
//   bit for bit, the sum a serial loop over the elements would make. Where every node is the corner
//   of one element (a fracturable mesh's), the element writes its corner forces to its nodes
//   directly: the same forces, without the slots (meshStep).
// - Every iteration of the passes' loops writes its own outputs and their reductions are minima, so
//   no split of them changes a bit. The joints' and the gathers' loops hand out dynamic chunks
//   (ompChunk): a thread on a slower core (a shared machine's) takes fewer of them instead of holding
//   the others at the loop's end. The element pass and the leapfrog split statically, in equal
//   contiguous ranges: where every node is one element's (node 3 t + c of element t, a fracturable
//   mesh's), a thread's elements and its nodes are then the same, and the leapfrog reads the forces
//   its own core wrote (with dynamic chunks, half of them came from the other core's cache: the
//   leapfrog 12.4 % of the jointed block's samples at two threads, 5.7 % static, the barrier's
//   wait 3.1 -> 6.7 %).
// - The leapfrog is YADE's NewtonIntegrator's, operation for operation (a = f/m + g on a free DOF,
//   v += dt a, x += v dt), so a mesh's nodes move exactly as YADE bodies of the same masses would.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Cst.hpp"
#include "kernels/Ledger.hpp"
#include "kernels/Types.hpp"
#include <algorithm>
#include <array>
#include <exception>
#include <limits>
#include <vector>

namespace fdem::arrays {

// Iterations per chunk of the dynamically scheduled loops: a chunk is microseconds of work, so the
// scheduling costs nothing, and enough chunks remain to balance two threads of unequal speed.
constexpr int ompChunk = 512;

enum Prescribed : int { prescribedX = 1, prescribedY = 2, prescribedXY = 3 };

template <class R> using Vec2s = std::vector<Vec2<R>>;

// Node i's corners, in increasing element order: corners[begin[i]] .. corners[begin[i + 1] - 1],
// each the flat corner index 3 k + c.
struct NodeCorners {
	std::vector<int> begin;
	std::vector<int> corners;
};

inline NodeCorners nodeCorners(const std::vector<int>& triangles, int nodeCount)
{
	NodeCorners nc;
	nc.begin.assign(nodeCount + 1, 0);
	for (int n : triangles)
		++nc.begin[n + 1];
	for (int i = 0; i < nodeCount; ++i)
		nc.begin[i + 1] += nc.begin[i];
	nc.corners.resize(triangles.size());
	std::vector<int> next(nc.begin.begin(), nc.begin.end() - 1);
	for (int c = 0; c < (int)triangles.size(); ++c) // increasing c: increasing element order per node
		nc.corners[next[triangles[c]]++] = c;
	return nc;
}

// Whether every node is the corner of exactly one element (a fracturable mesh gives each element
// its own three nodes): then the corners need no slots.
inline bool nodesOwnedByOneElement(const std::vector<int>& triangles, long nodeCount)
{
	if ((long)triangles.size() != nodeCount) return false;
	std::vector<char> seen(nodeCount, 0);
	for (int n : triangles) {
		if (seen[n]) return false;
		seen[n] = 1;
	}
	return true;
}

template <class R> Tri2<R> cornerValues(const Vec2s<R>& values, const std::vector<int>& triangles, long k)
{
	return { values[triangles[3 * k]], values[triangles[3 * k + 1]], values[triangles[3 * k + 2]] };
}

template <class R> std::vector<CstReference<R>> elementReferences(const Vec2s<R>& referencePositions, const std::vector<int>& triangles)
{
	std::vector<CstReference<R>> refs(triangles.size() / 3);
	for (size_t k = 0; k < refs.size(); ++k)
		refs[k] = cstReference<R>(cornerValues<R>(referencePositions, triangles, k));
	return refs;
}

// What the element pass writes per element.
template <class R> struct ElementOutputs {
	Vec2s<R>          cornerForce;        // 3 per element
	Vec2s<R>          cornerViscousForce; // 3 per element, only while the ledger is kept
	std::vector<R>    stress;             // sxx, syy, sxy per element
	std::vector<R>    strainEnergy;
	std::vector<R>    jacobian;
	// cornerSlots false: the element pass writes its forces to the nodes (nodesOwnedByOneElement)
	void              resize(size_t elements, bool ledger, bool cornerSlots = true)
	{
		if (cornerSlots) cornerForce.resize(3 * elements);
		else Vec2s<R>().swap(cornerForce);
		cornerViscousForce.resize(ledger ? 3 * elements : 0);
		stress.resize(3 * elements);
		strainEnergy.resize(elements);
		jacobian.resize(elements);
	}
};

template <class R> struct ElementPassResult {
	R    strainEnergy = 0;
	R    minJacobian  = std::numeric_limits<R>::infinity();
	long badElement   = -1; // the first element with J <= 0 (or NaN), -1 if none
};

// Where an element pass writes its forces to the nodes (every node the corner of one element): the
// nodes' total forces f, each its corner's force plus extra (then cleared) and load where given, as
// gatherNode sums them.
template <class R> struct NodeForces {
	Vec2s<R>&       f;
	Vec2s<R>*       extra;
	const Vec2s<R>* load;
};

// Element k of meshStep's element pass: its J (the caller stops the run where J <= 0 or NaN: nothing else is
// written then), else cstRespond's J and the element's outputs written (its corner forces to its
// nodes where `nodes` is given, else to its corner slots). Flattened: GCC at -O2 leaves Eigen's
// small functions (asserts inside) as calls through the PLT.
template <class R>
[[gnu::flatten]] R elementStep(const CstReference<R>& ref, const Lame<R>& lame, R eta, const Vec2s<R>& x, const Vec2s<R>& v, const std::vector<int>& triangles, long k, bool ledger, ElementOutputs<R>& out, const NodeForces<R>* nodes = nullptr)
{
	const Tri2<R> xk = cornerValues<R>(x, triangles, k);
	const R       J  = twiceSignedArea<R>(xk[0], xk[1], xk[2]) / (2 * ref.area);
	if (!(J > 0)) return J; // inverted, degenerate or NaN
	const auto r = cstRespond<R>(ref, lame, eta, xk, cornerValues<R>(v, triangles, k));
#pragma GCC unroll 3
	for (int c = 0; c < 3; ++c) {
		if (nodes) {
			const int n   = triangles[3 * k + c];
			Vec2<R>   sum = r.force[c];
			if (nodes->extra) {
				sum += (*nodes->extra)[n];
				(*nodes->extra)[n].setZero();
			}
			if (nodes->load) sum += (*nodes->load)[n];
			nodes->f[n] = sum;
		} else out.cornerForce[3 * k + c] = r.force[c];
		if (ledger) out.cornerViscousForce[3 * k + c] = r.viscousForce[c];
	}
	out.stress[3 * k]     = r.sigma(0, 0);
	out.stress[3 * k + 1] = r.sigma(1, 1);
	out.stress[3 * k + 2] = r.sigma(0, 1);
	out.strainEnergy[k]   = r.strainEnergy;
	out.jacobian[k]       = r.J;
	return r.J;
}

// f_i = the sum of the corner forces at node i, in increasing element order; then f_i += extra_i
// where extra is given (the joints' and contacts' forces of the step), which is cleared for the
// next step; then f_i += load_i where given (the permanent nodal loads, kept). Inlined in its loop
// (a call per node through the PLT otherwise).
template <class R> [[gnu::always_inline]] inline void gatherNode(const NodeCorners& nc, const Vec2s<R>& cornerForce, Vec2s<R>& f, Vec2s<R>* extra, const Vec2s<R>* load, long i)
{
	Vec2<R> sum(0, 0); // not Zero(): GCC at -O2 calls Eigen's constant expression through the PLT
	for (int e = nc.begin[i]; e < nc.begin[i + 1]; ++e)
		sum += cornerForce[nc.corners[e]];
	f[i] = sum;
	if (extra) {
		f[i] += (*extra)[i];
		(*extra)[i].setZero();
	}
	if (load) f[i] += (*load)[i];
}

// The kernels' prescribed DOFs (x, y) of a node's `prescribed` bits.
inline std::array<bool, 2> prescribedDofs(int prescribed) { return { bool(prescribed & prescribedX), bool(prescribed & prescribedY) }; }

template <class R> LedgerNode<R> ledgerNode(R mass, const Vec2<R>& x, const Vec2<R>& v, const Vec2<R>& f, int prescribed)
{
	return { mass, x, v, f, prescribedDofs(prescribed) };
}

// The power the elements' viscous corner forces (3 per element) dissipate at the nodes' velocities
// v, summed in element order.
template <class R> R elementsViscousPower(const Vec2s<R>& cornerViscousForce, const std::vector<int>& triangles, const Vec2s<R>& v)
{
	R p = 0;
	for (size_t k = 0; k < triangles.size() / 3; ++k)
		p += viscousPower<R>({ cornerViscousForce[3 * k], cornerViscousForce[3 * k + 1], cornerViscousForce[3 * k + 2] }, cornerValues<R>(v, triangles, k));
	return p;
}

template <class R> struct LedgerSums {
	R               kinetic = 0, gravity = 0;
	LedgerPowers<R> powers { 0, 0 };
};

// The ledger's state at whole step n: kinetic and gravity energy of the nodes, boundary power
// through prescribed DOFs, viscous power of the elements at the whole-step velocities (wholeV,
// a per-node scratch array). velocitiesAreWholeStep: v already holds v_n (a half-step start).
// load (the nodal loads, included in f; null: none): their power F.v_n joins the boundary power,
// on every DOF (on a prescribed one it cancels the load's share of the reaction -(f + m g).v):
// its trapezoid telescopes with the leapfrog for any load history (doc/notes/ledger.md).
template <class R>
LedgerSums<R> ledgerSums(
        const std::vector<R>&   mass,
        const Vec2s<R>&         x,
        const Vec2s<R>&         v,
        const Vec2s<R>&         f,
        const std::vector<int>& prescribed,
        const Vec2<R>&          gravity,
        R                       dt,
        bool                    velocitiesAreWholeStep,
        const std::vector<int>& triangles,
        const Vec2s<R>&         cornerViscousForce,
        Vec2s<R>&               wholeV,
        const Vec2s<R>*         load = nullptr)
{
	LedgerSums<R> s;
	wholeV.resize(x.size());
	for (size_t i = 0; i < x.size(); ++i) {
		const auto n = ledgerNode<R>(mass[i], x[i], v[i], f[i], prescribed[i]);
		wholeV[i]    = velocitiesAreWholeStep ? n.velocity : wholeStepVelocity<R>(n, gravity, dt);
		const auto e = nodeEnergy<R>(n, wholeV[i], gravity);
		s.kinetic += e.kinetic;
		s.gravity += e.gravity;
		s.powers.boundary += e.boundaryPower;
		if (load) s.powers.boundary += (*load)[i].dot(wholeV[i]);
	}
	if (!cornerViscousForce.empty()) s.powers.viscous += elementsViscousPower<R>(cornerViscousForce, triangles, wholeV);
	return s;
}

// Velocities of t = -dt/2 that make the first kick land on v(dt/2) = v0 + dt/2 a0.
template <class R>
void startAtHalfStep(const std::vector<R>& mass, const Vec2s<R>& f, const std::vector<int>& prescribed, const Vec2<R>& gravity, R dt, Vec2s<R>& v)
{
	for (size_t i = 0; i < v.size(); ++i)
		v[i] = halfStepStartVelocity<R>(ledgerNode<R>(mass[i], Vec2<R>::Zero(), v[i], f[i], prescribed[i]), gravity, dt);
}

// YADE's numerical damping of NewtonIntegrator (its `damping`, and whether gravity is damped too).
template <class R> struct NumericalDamping {
	R    damping     = 0;
	bool dampGravity = true;
};

// Cundall's damping of one acceleration component, NewtonIntegrator::cundallDamp2nd's arithmetic.
template <class R> R cundallDamped(R a, R v, R dt, R damping)
{
	const R s = a * (v + R(0.5) * dt * a);
	return a * (1 - damping * R((R(0) < s) - (s < R(0))));
}

// Central differences at node i, as NewtonIntegrator: a = f/m + g on each free DOF (0 on a
// prescribed one, which keeps its velocity), damped as its numerical damping does, v += dt a,
// x += v dt. Inlined in its loop (GCC at -O2 left a call per node through the PLT).
template <class R>
[[gnu::always_inline]] inline void leapfrogNode(const std::vector<R>& mass, const Vec2s<R>& f, const std::vector<int>& prescribed, const Vec2<R>& gravity, R dt, const NumericalDamping<R>& damping, Vec2s<R>& v, Vec2s<R>& x, long i)
{
	const R c = damping.damping;
	for (int d = 0; d < 2; ++d) {
		const bool held = prescribed[i] & (1 << d);
		R          a;
		if (c == 0) a = held ? R(0) : R(0) + f[i][d] / mass[i] + gravity[d];
		else if (damping.dampGravity) a = cundallDamped<R>(held ? R(0) : R(0) + f[i][d] / mass[i] + gravity[d], v[i][d], dt, c);
		else a = cundallDamped<R>(held ? R(0) : R(0) + f[i][d] / mass[i], v[i][d], dt, c) + (held ? R(0) : gravity[d]);
		v[i][d] += dt * a;
		x[i][d] += v[i][d] * dt; // per component: v[i] * dt is a call per node (as Zero() above)
	}
}

// An axis-aligned box [lo, hi] (a body's bound, an element's).
template <class R> struct Box {
	Vec2<R> lo, hi;
	bool    contains(const Vec2<R>& p) const { return p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y(); }
	bool    overlaps(const Box& o) const { return lo.x() <= o.hi.x() && o.lo.x() <= hi.x() && lo.y() <= o.hi.y() && o.lo.y() <= hi.y(); }
};

template <class R> struct MeshStepResult {
	ElementPassResult<R> elements;
	bool                 inside = true; // every node in the box after the step (true without a box)
};

// The motion of a plain step: the masses, fixities, gravity and step the leapfrog takes.
template <class R> struct NodeMotion {
	const std::vector<R>&   mass;
	const std::vector<int>& prescribed;
	Vec2<R>                 gravity;
	R                       dt;
	NumericalDamping<R>     damping;
};

// The step of one mesh, in one parallel region: the element law on every element (elementStep:
// stress, strain energy, J) with its nodal forces f (extra cleared and load added, gatherNode):
// through the corner slots and their gather (nc), or, where nc is null (every node the corner of
// one element, nodesOwnedByOneElement), written to the nodes by the elements; then `*between`
// where given (once, by the calling thread, before the kick: the ledger's sums, which read the
// forces and the half-step velocities); then, where `motion` is given, the leapfrog of every node
// (leapfrogNode), which tells whether every node stays in `box` (where given). Nothing after a bad
// element (the run stops) or an exception of `between` (rethrown). One region where there were
// three: an idle OpenMP thread that sleeps (a low GOMP_SPINCOUNT) is woken once, not three times.
template <class R, class Between>
MeshStepResult<R> meshStep(const std::vector<CstReference<R>>& refs, const Lame<R>& lame, R eta, const std::vector<int>& triangles, const NodeCorners* nc,
                           const NodeMotion<R>* motion, const Box<R>* box, Vec2s<R>& x, Vec2s<R>& v, Vec2s<R>& f, Vec2s<R>* extra, const Vec2s<R>* load,
                           ElementOutputs<R>& out, const Between* between)
{
	const long          n      = (long)refs.size(), nodes = (long)x.size();
	const bool          ledger = !out.cornerViscousForce.empty();
	const NodeForces<R> direct { f, extra, load };
	R                   minJ   = std::numeric_limits<R>::infinity();
	long                bad    = std::numeric_limits<long>::max();
	bool                inside = true;
	std::exception_ptr  failed;
#pragma omp parallel
	{
#pragma omp for schedule(static) reduction(min : minJ, bad)
		for (long k = 0; k < n; ++k) {
			const R J = elementStep<R>(refs[k], lame, eta, x, v, triangles, k, ledger, out, nc ? nullptr : &direct);
			if (!(J > 0)) bad = std::min(bad, k);
			minJ = std::min(minJ, J);
		}
		if (bad == std::numeric_limits<long>::max()) { // the same for every thread: read after the loop's barrier
			if (nc) {
#pragma omp for schedule(dynamic, 8 * ompChunk)
				for (long i = 0; i < nodes; ++i)
					gatherNode<R>(*nc, out.cornerForce, f, extra, load, i);
			}
			if (between) {
#pragma omp master // the calling thread, as a serial call (YADE's per-thread accumulators)
				try {
					(*between)();
				} catch (...) { // not out of the region (std::terminate): after it
					failed = std::current_exception();
				}
#pragma omp barrier
			}
			if (motion && !failed) { // `failed` the same for every thread: read after the barrier; no kick after it, as a serial step
#pragma omp for schedule(static) reduction(&& : inside)
				for (long i = 0; i < nodes; ++i) {
					leapfrogNode<R>(motion->mass, f, motion->prescribed, motion->gravity, motion->dt, motion->damping, v, x, i);
					if (box) inside = inside && box->contains(x[i]);
				}
			}
		}
	}
	if (failed) std::rethrow_exception(failed);
	if (bad != std::numeric_limits<long>::max()) return { { 0, minJ, bad }, true };
	R strain = 0; // summed in element order: the same total for any number of threads
	for (long k = 0; k < n; ++k)
		strain += out.strainEnergy[k];
	return { { strain, minJ, -1 }, inside };
}

// What meshStep runs before the kick where nothing is to run.
struct NothingBeforeKick {
	void operator()() const {}
};

// The element pass with its nodal forces alone (meshStep without the kick).
template <class R>
ElementPassResult<R> elementForces(const std::vector<CstReference<R>>& refs, const Lame<R>& lame, R eta, Vec2s<R>& x, Vec2s<R>& v, const std::vector<int>& triangles,
                                   const NodeCorners* nc, ElementOutputs<R>& out, Vec2s<R>& f, Vec2s<R>* extra, const Vec2s<R>* load)
{
	return meshStep<R, NothingBeforeKick>(refs, lame, eta, triangles, nc, nullptr, nullptr, x, v, f, extra, load, out, nullptr).elements;
}

// The energy NewtonIntegrator books as 'nonviscDamp' in one step: sum |v_i| |f_i + m g_i| c dt over
// the nodes' components, before the kick (its updateEnergy).
template <class R> R numericalDampingWork(const std::vector<R>& mass, const Vec2s<R>& f, const Vec2s<R>& v, const Vec2<R>& gravity, R dt, R damping)
{
	R w = 0;
	for (size_t i = 0; i < v.size(); ++i)
		w += v[i].cwiseAbs().dot((f[i] + mass[i] * gravity).cwiseAbs()) * damping * dt;
	return w;
}

// Whether every point of x lies in the box.
template <class R> bool insideBox(const Vec2s<R>& x, const Box<R>& box)
{
	const long n      = (long)x.size();
	bool       inside = true;
#pragma omp parallel for schedule(static) reduction(&& : inside)
	for (long i = 0; i < n; ++i)
		inside = inside && box.contains(x[i]);
	return inside;
}

} // namespace fdem::arrays
