// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMesh.hpp"
#include <array>
#include <map>
#include <core/Aabb.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace yade {

FDemMesh::~FDemMesh() { }

namespace {
	std::string nodeName(long i) { return "node " + std::to_string(i); }

	// Where each array's items live: the first byte, the item count and the size of one item.
	struct ArrayBytes {
		const char* data;
		size_t      items;
		size_t      itemSize;
	};

	template <class V> ArrayBytes bytesOf(const V& v) { return { reinterpret_cast<const char*>(v.data()), v.size(), sizeof(typename V::value_type) }; }
}

void FDemMesh::validate() const
{
	const long n = nodeCount();
	if ((long)vel.size() != n || (long)refPos.size() != n || (long)mass.size() != n || (long)prescribed.size() != n)
		throw std::invalid_argument(
		        "FDemMesh: the node arrays differ in length (pos " + std::to_string(pos.size()) + ", vel " + std::to_string(vel.size()) + ", refPos "
		        + std::to_string(refPos.size()) + ", mass " + std::to_string(mass.size()) + ", prescribed " + std::to_string(prescribed.size()) + ")");
	if (triangles.size() % 3 != 0)
		throw std::invalid_argument("FDemMesh: triangles holds " + std::to_string(triangles.size()) + " indices, not 3 per element");
	for (long i = 0; i < n; ++i) {
		if (!(mass[i] > 0) || !std::isfinite(mass[i]))
			throw std::invalid_argument("FDemMesh: " + nodeName(i) + " has mass " + std::to_string(mass[i]) + " (must be finite and > 0)");
		if (!pos[i].allFinite() || !vel[i].allFinite() || !refPos[i].allFinite())
			throw std::invalid_argument("FDemMesh: " + nodeName(i) + " has a non-finite position, velocity or reference position");
		if (prescribed[i] & ~fdem::arrays::prescribedXY)
			throw std::invalid_argument("FDemMesh: " + nodeName(i) + " has prescribed = " + std::to_string(prescribed[i]) + " (bits 0 and 1 only)");
	}
	for (long k = 0; k < elementCount(); ++k) {
		for (int c = 0; c < 3; ++c) {
			const int i = triangles[3 * k + c];
			if (i < 0 || i >= n)
				throw std::invalid_argument(
				        "FDemMesh: element " + std::to_string(k) + " names node " + std::to_string(i) + " of " + std::to_string(n));
		}
		const auto X = fdem::arrays::cornerValues<Real>(refPos, triangles, k);
		if (!(fdem::twiceSignedArea<Real>(X[0], X[1], X[2]) > 0))
			throw std::invalid_argument("FDemMesh: element " + std::to_string(k) + " is inverted or degenerate in the reference configuration (nodes "
			                            + std::to_string(triangles[3 * k]) + ", " + std::to_string(triangles[3 * k + 1]) + ", "
			                            + std::to_string(triangles[3 * k + 2]) + " must be counter-clockwise)");
	}
	validateJoints();
	validatePieces();
	validateContactFlags();
	validateLoads();
}

void FDemMesh::validateLoads() const
{
	if (load.empty()) return;
	if ((long)load.size() != nodeCount())
		throw std::invalid_argument("FDemMesh: load holds " + std::to_string(load.size()) + " loads, not 1 per node (" + std::to_string(nodeCount())
		                            + ") or none");
	for (long i = 0; i < nodeCount(); ++i)
		if (!load[i].allFinite()) {
			std::ostringstream msg;
			msg << "FDemMesh: " << nodeName(i) << " has the non-finite load (" << load[i].x() << ", " << load[i].y() << ")";
			throw std::invalid_argument(msg.str());
		}
}

void FDemMesh::validateContactFlags() const
{
	if (elementContact.empty()) return;
	if ((long)elementContact.size() != elementCount())
		throw std::invalid_argument("FDemMesh: elementContact holds " + std::to_string(elementContact.size()) + " entries, not 1 per element ("
		                            + std::to_string(elementCount()) + ")");
	if (hasSelfContact())
		throw std::invalid_argument(std::string("FDemMesh: elementContact is set on a body whose elements contact each other (")
		                            + (jointCount() > 0 ? "joints" : "pieces") + "): a crack or a piece makes interior elements boundary ones");
	for (long k = 0; k < elementCount(); ++k)
		if (elementContact[k] != 0 && elementContact[k] != 1)
			throw std::invalid_argument("FDemMesh: element " + std::to_string(k) + " has elementContact = " + std::to_string(elementContact[k]) + " (0 or 1)");
}

void FDemMesh::validatePieces() const
{
	if (elementPiece.empty()) return;
	if ((long)elementPiece.size() != elementCount())
		throw std::invalid_argument("FDemMesh: elementPiece holds " + std::to_string(elementPiece.size()) + " entries, not 1 per element ("
		                            + std::to_string(elementCount()) + ")");
	std::vector<int> pieceOfNode(nodeCount(), -1);
	for (long k = 0; k < elementCount(); ++k) {
		const int p = elementPiece[k];
		if (p < 0) throw std::invalid_argument("FDemMesh: element " + std::to_string(k) + " is in the negative piece " + std::to_string(p));
		for (int c = 0; c < 3; ++c) {
			int& q = pieceOfNode[triangles[3 * k + c]];
			if (q >= 0 && q != p)
				throw std::invalid_argument("FDemMesh: " + nodeName(triangles[3 * k + c]) + " belongs to pieces " + std::to_string(q) + " and "
				                            + std::to_string(p) + " (element " + std::to_string(k) + "): pieces share no node");
			q = p;
		}
	}
}

namespace {
	// The corner of element k at node i, -1 if none.
	int cornerAt(const std::vector<int>& triangles, int k, int i)
	{
		for (int c = 0; c < 3; ++c)
			if (triangles[3 * k + c] == i) return c;
		return -1;
	}
}

void FDemMesh::validateJoints() const
{
	const long nj = jointCount();
	if (joints.empty() && jointElements.empty() && jointLength.empty() && jointStates.empty()) return;
	const auto jointName = [](long j) { return "FDemMesh: joint " + std::to_string(j); };
	if ((long)joints.size() != 4 * nj || (long)jointLength.size() != nj || (long)jointElements.size() != 2 * nj || (long)jointStates.size() != nj
	    || !(jointWorks.empty() || (long)jointWorks.size() == nj))
		throw std::invalid_argument(
		        "FDemMesh: the joint arrays differ in length (joints " + std::to_string(joints.size()) + " = 4 per joint, jointElements "
		        + std::to_string(jointElements.size()) + " = 2 per joint, jointLength " + std::to_string(jointLength.size()) + ", states "
		        + std::to_string(jointStates.size()) + ", works " + std::to_string(jointWorks.size()) + " = 0 or 1 per joint)");
	if (crackIterations.size() != crackJoints.size() || crackModes.size() != 2 * crackJoints.size())
		throw std::invalid_argument("FDemMesh: the crack records differ in length (crackJoints " + std::to_string(crackJoints.size()) + ", crackIterations "
		                            + std::to_string(crackIterations.size()) + ", crackModes " + std::to_string(crackModes.size()) + " = 2 per crack)");
	std::vector<char> cracked(nj, 0);
	for (int j : crackJoints) {
		if (j < 0 || j >= nj) throw std::invalid_argument("FDemMesh: a crack record names joint " + std::to_string(j) + " of " + std::to_string(nj));
		if (cracked[j]++) throw std::invalid_argument("FDemMesh: joint " + std::to_string(j) + " has two crack records");
	}
	if (!jointLaw) throw std::invalid_argument("FDemMesh: " + std::to_string(nj) + " joints but no jointLaw");
	jointLaw->validate();
	if ((long)elementVertex.size() != 3 * elementCount())
		throw std::invalid_argument("FDemMesh: elementVertex holds " + std::to_string(elementVertex.size()) + " entries, not 3 per element (a fracturable body needs them)");
	for (int v : elementVertex)
		if (v < 0) throw std::invalid_argument("FDemMesh: elementVertex holds the negative vertex " + std::to_string(v));
	for (long j = 0; j < nj; ++j) {
		const int a = jointElements[2 * j], b = jointElements[2 * j + 1];
		if (a < 0 || b < 0 || a >= elementCount() || b >= elementCount() || a == b)
			throw std::invalid_argument(jointName(j) + " joins elements " + std::to_string(a) + " and " + std::to_string(b) + " of "
			                            + std::to_string(elementCount()));
		// Nodes 0, 1: A's edge in its counter-clockwise order; 2, 3: B's nodes facing 1 and 0.
		const int c0 = cornerAt(triangles, a, joints[4 * j]), c1 = cornerAt(triangles, a, joints[4 * j + 1]);
		const int c2 = cornerAt(triangles, b, joints[4 * j + 2]), c3 = cornerAt(triangles, b, joints[4 * j + 3]);
		if (c0 < 0 || c1 != (c0 + 1) % 3 || c2 < 0 || c3 != (c2 + 1) % 3)
			throw std::invalid_argument(jointName(j) + ": nodes 0 -> 1 must be an edge of element " + std::to_string(a)
			                            + " counter-clockwise and nodes 2 -> 3 one of element " + std::to_string(b));
		if (elementVertex[3 * a + c0] != elementVertex[3 * b + c3] || elementVertex[3 * a + c1] != elementVertex[3 * b + c2])
			throw std::invalid_argument(jointName(j) + ": its facing nodes are copies of different vertices (elementVertex)");
		if (!(jointLength[j] > 0) || !std::isfinite(jointLength[j]))
			throw std::invalid_argument(jointName(j) + " has the reference length " + std::to_string(jointLength[j]) + " (must be finite and > 0)");
	}
}

void FDemMesh::carryJointHistory(const std::vector<int>& previous)
{
	// A joint is its four nodes: one whose nodes are those of a joint before keeps that joint's
	// history (broken stays broken), a new one starts intact.
	const size_t                        n = joints.size() / 4, before = previous.size() / 4;
	const bool                          had = jointStates.size() == before;
	const bool                          works = had && !jointWorks.empty() && jointWorks.size() == before; // kept works: a new joint's zero, as its history
	std::map<std::array<int, 4>, size_t> wasAt;
	if (had)
		for (size_t j = 0; j < before; ++j)
			wasAt.emplace(std::array<int, 4> { previous[4 * j], previous[4 * j + 1], previous[4 * j + 2], previous[4 * j + 3] }, j);
	std::vector<fdem::JointElementState<Real>> states(n);
	std::vector<fdem::JointElementWorks<Real>> carriedWorks(works ? n : 0);
	std::vector<long>                          movedTo(before, -1); // per joint before, its index now (-1: gone)
	for (size_t j = 0; j < n && !wasAt.empty(); ++j) {
		const auto old = wasAt.find({ joints[4 * j], joints[4 * j + 1], joints[4 * j + 2], joints[4 * j + 3] });
		if (old == wasAt.end()) continue;
		states[j]        = jointStates[old->second];
		if (works) carriedWorks[j] = jointWorks[old->second];
		movedTo[old->second] = (long)j;
	}
	jointStates.swap(states);
	jointWorks.swap(carriedWorks);
	// the cracks of the joints kept, in their order, renumbered
	std::vector<int>  crackedJoints, iterations;
	std::vector<Real> modes;
	for (size_t c = 0; c < crackJoints.size() && had; ++c) {
		const int j = crackJoints[c];
		if (j < 0 || (size_t)j >= before || movedTo[j] < 0) continue;
		crackedJoints.push_back((int)movedTo[j]);
		iterations.push_back(crackIterations[c]);
		modes.insert(modes.end(), { crackModes[2 * c], crackModes[2 * c + 1] });
	}
	crackJoints.swap(crackedJoints);
	crackIterations.swap(iterations);
	crackModes.swap(modes);
}

void FDemMesh::rebuildDerived()
{
	refs            = fdem::arrays::elementReferences<Real>(refPos, triangles);
	ownNodes        = fdem::arrays::nodesOwnedByOneElement(triangles, nodeCount());
	nodeCornerIndex = ownNodes ? fdem::arrays::NodeCorners {} : fdem::arrays::nodeCorners(triangles, (int)nodeCount());
	topology        = fdem::arrays::jointTopology(triangles, elementVertex, joints, jointElements, (int)nodeCount());
	openVertex      = fdem::arrays::openVertices<Real>(topology, jointStates);
	derivedValid    = true;
}

const std::vector<fdem::CstReference<Real>>& FDemMesh::references()
{
	if (!derivedValid) rebuildDerived();
	return refs;
}

const fdem::arrays::NodeCorners* FDemMesh::sharedCorners()
{
	if (!derivedValid) rebuildDerived();
	return ownNodes ? nullptr : &nodeCornerIndex;
}

const fdem::arrays::JointTopology& FDemMesh::jointTopology()
{
	if (!derivedValid) rebuildDerived();
	return topology;
}

std::vector<char>& FDemMesh::openVertices()
{
	if (!derivedValid) rebuildDerived();
	return openVertex;
}

namespace {
	// A per-point (3 per joint) field of the joint states (or works).
	template <class Record, class Field> std::vector<Real> pointField(const std::vector<Record>& records, Field field)
	{
		std::vector<Real> out;
		out.reserve(3 * records.size());
		for (const auto& r : records)
			for (const auto& p : r.points)
				out.push_back(field(p));
		return out;
	}

	template <class V> boost::python::object bytesObject(const V& v)
	{
		const ArrayBytes b = bytesOf(v);
		return boost::python::object(boost::python::handle<>(PyBytes_FromStringAndSize(b.data, Py_ssize_t(b.items * b.itemSize))));
	}
}

boost::python::object FDemMesh::getArray(const std::string& name) const
{
	using P = fdem::JointPointState<Real>;
	using W = fdem::JointPointWorks<Real>;
	if (name == "jointDamage") return bytesObject(pointField(jointStates, [](const P& p) { return p.maxDamage; }));
	if (name == "jointOpening") return bytesObject(pointField(jointStates, [](const P& p) { return p.opening; }));
	if (name == "jointSlip") return bytesObject(pointField(jointStates, [](const P& p) { return p.slip; }));
	if (name == "jointNormalStress" || name == "jointShearStress") {
		// The works keep the last tractions; a scene without the ledger keeps none (memory).
		if (!jointWorksCurrent || jointWorks.size() != jointStates.size())
			throw std::invalid_argument("FDemMesh.getArray('" + name + "'): the joints' last tractions are kept with the energy ledger only (O.trackEnergy, fdem.engines(track_energy=True)), and this mesh's last step kept none");
		std::vector<Real> out = name == "jointNormalStress" ? pointField(jointWorks, [](const W& w) { return w.normalStress; }) : pointField(jointWorks, [](const W& w) { return w.shearStress; });
		for (size_t j = 0; j < jointStates.size(); ++j)
			if (jointStates[j].broken) std::fill_n(out.begin() + 3 * j, 3, Real(0)); // no force
		return bytesObject(out);
	}
	// The works so far: zeros where none were kept.
	const auto perJoint = [&](auto field) {
		std::vector<Real> out(jointStates.size(), 0);
		for (size_t j = 0; j < std::min(jointWorks.size(), out.size()); ++j) // sizes differ only in arrays validate rejects
			out[j] = field(jointWorks[j]);
		return bytesObject(out);
	};
	if (name == "jointWork") return jointWorks.empty() ? bytesObject(std::vector<Real>(3 * jointStates.size(), 0)) : bytesObject(pointField(jointWorks, [](const W& w) { return w.work; }));
	if (name == "jointReleased") return perJoint([](const fdem::JointElementWorks<Real>& w) { return w.released; });
	if (name == "jointLedgerWork") return perJoint([](const fdem::JointElementWorks<Real>& w) { return w.ledgerWork; });
	if (name == "jointBrokenAt" || name == "jointModes") { // per joint, from the crack records
		const bool        at = name == "jointBrokenAt";
		std::vector<int>  iteration(at ? jointStates.size() : 0, -1);
		std::vector<Real> modes(at ? 0 : 2 * jointStates.size(), 0);
		for (size_t c = 0; c < std::min({ crackJoints.size(), crackIterations.size(), crackModes.size() / 2 }); ++c) {
			const int j = crackJoints[c];
			if (j < 0 || (size_t)j >= jointStates.size()) continue; // a record validate rejects
			if (at) iteration[j] = crackIterations[c];
			else std::copy_n(crackModes.begin() + 2 * c, 2, modes.begin() + 2 * j);
		}
		return at ? bytesObject(iteration) : bytesObject(modes);
	}
	if (name == "jointFailed") {
		std::vector<int> failed;
		for (const auto& st : jointStates)
			for (const auto& p : st.points)
				failed.push_back(p.failed() ? 1 : 0);
		return bytesObject(failed);
	}
	if (name == "vertexOpen") { // the derived flags FDemMeshJoints keeps (contact between the elements at an open vertex)
		const std::vector<char>& open = const_cast<FDemMesh*>(this)->openVertices();
		return bytesObject(std::vector<int>(open.begin(), open.end()));
	}
	if (name == "jointBroken") {
		std::vector<int> broken;
		for (const auto& st : jointStates)
			broken.push_back(st.broken ? 1 : 0);
		return bytesObject(broken);
	}
	ArrayBytes b;
	if (name == "pos") b = bytesOf(pos);
	else if (name == "vel") b = bytesOf(vel);
	else if (name == "refPos") b = bytesOf(refPos);
	else if (name == "force") b = bytesOf(force);
	else if (name == "load") b = bytesOf(load);
	else if (name == "mass") b = bytesOf(mass);
	else if (name == "prescribed") b = bytesOf(prescribed);
	else if (name == "triangles") b = bytesOf(triangles);
	else if (name == "stress") b = bytesOf(elementOut.stress);
	else if (name == "strainEnergy") b = bytesOf(elementOut.strainEnergy);
	else if (name == "jacobian") b = bytesOf(elementOut.jacobian);
	else if (name == "elementPiece") b = bytesOf(elementPiece);
	else if (name == "elementContact") b = bytesOf(elementContact);
	else if (name == "elementVertex") b = bytesOf(elementVertex);
	else if (name == "joints") b = bytesOf(joints);
	else if (name == "jointElements") b = bytesOf(jointElements);
	else if (name == "jointLength") b = bytesOf(jointLength);
	else if (name == "jointStored") b = bytesOf(jointOut.stored);
	else if (name == "jointDissipated") b = bytesOf(jointOut.dissipated);
	else throw std::invalid_argument("FDemMesh.getArray: no array named '" + name + "'");
	return boost::python::object(boost::python::handle<>(PyBytes_FromStringAndSize(b.data, Py_ssize_t(b.items * b.itemSize))));
}

namespace {
	// The buffer's bytes, checked to hold whole records of the expected item type (ValueError
	// naming `where`, the method and array, otherwise).
	template <class T> std::vector<T> recordsFrom(const std::string& where, PyObject* obj, size_t itemsPerRecord, char format)
	{
		Py_buffer view;
		if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
			PyErr_Clear();
			throw std::invalid_argument(where + ": the value is not a C-contiguous buffer (pass a numpy array)");
		}
		const std::string fmt   = view.format ? view.format : "B";
		const size_t      bytes = size_t(view.len);
		const bool        okFormat
		        = (view.itemsize == (Py_ssize_t)sizeof(double) && format == 'd' && (fmt == "d" || fmt == "<d" || fmt == "=d"))
		        || (view.itemsize == 4 && format == 'i' && (fmt == "i" || fmt == "<i" || fmt == "=i" || fmt == "l" || fmt == "<l"));
		const size_t recordBytes = itemsPerRecord * (format == 'd' ? sizeof(double) : 4);
		std::vector<T> out;
		if (okFormat && bytes % recordBytes == 0) {
			out.resize(bytes / sizeof(T));
			std::memcpy(static_cast<void*>(out.data()), view.buf, bytes);
		}
		PyBuffer_Release(&view);
		if (!okFormat)
			throw std::invalid_argument(where + ": items of format '" + fmt + "', size " + std::to_string(view.itemsize)
			                            + "; expected " + (format == 'd' ? "float64" : "int32"));
		if (bytes % recordBytes != 0)
			throw std::invalid_argument(where + ": " + std::to_string(bytes) + " bytes is not a whole number of records of "
			                            + std::to_string(itemsPerRecord) + " items");
		return out;
	}
}

void FDemMesh::setArray(const std::string& key, boost::python::object buffer)
{
	PyObject*         obj  = buffer.ptr();
	const std::string where = "FDemMesh.setArray('" + key + "')";
	if (key == "pos") pos = recordsFrom<Vector2r>(where, obj, 2, 'd');
	else if (key == "vel") vel = recordsFrom<Vector2r>(where, obj, 2, 'd');
	else if (key == "refPos") refPos = recordsFrom<Vector2r>(where, obj, 2, 'd');
	else if (key == "mass") mass = recordsFrom<Real>(where, obj, 1, 'd');
	else if (key == "prescribed") prescribed = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "triangles") triangles = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "elementPiece") elementPiece = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "elementContact") elementContact = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "elementVertex") elementVertex = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "jointElements") jointElements = recordsFrom<int>(where, obj, 1, 'i');
	else if (key == "jointLength") jointLength = recordsFrom<Real>(where, obj, 1, 'd');
	else if (key == "load") { // not an assignment of the arrays: checked now, nothing derived from it
		std::vector<Vector2r> previous = recordsFrom<Vector2r>(where, obj, 2, 'd');
		load.swap(previous);
		try {
			validateLoads();
		} catch (const std::invalid_argument& e) {
			load.swap(previous);
			throw std::invalid_argument(where + ": " + e.what());
		}
		return;
	} else if (key == "joints") {
		const std::vector<int> previous = joints;
		joints                          = recordsFrom<int>(where, obj, 1, 'i');
		carryJointHistory(previous);
	} else
		throw std::invalid_argument("FDemMesh.setArray: '" + key + "' cannot be set (pos, vel, refPos, load, mass, prescribed, triangles, elementPiece, elementContact, elementVertex, "
		                            "jointElements, jointLength, joints)");
	arraysChanged();
}

boost::python::object FDemMesh::nodeStates() const
{
	std::vector<Vector2r> out(pos);
	out.insert(out.end(), vel.begin(), vel.end());
	return bytesObject(out);
}

namespace {
	// A buffer of exactly `records` 2-vectors of float64 (ValueError naming `what` otherwise).
	std::vector<Vector2r> vectorsFrom(const std::string& what, PyObject* obj, size_t records)
	{
		std::vector<Vector2r> v = recordsFrom<Vector2r>("FDemMesh." + what, obj, 2, 'd');
		if (v.size() != records)
			throw std::invalid_argument("FDemMesh." + what + ": " + std::to_string(2 * v.size()) + " values, expected " + std::to_string(2 * records));
		return v;
	}
}

void FDemMesh::setNodeStates(boost::python::object buffer)
{
	const size_t          n = pos.size();
	std::vector<Vector2r> v = vectorsFrom("setNodeStates", buffer.ptr(), 2 * n);
	std::copy(v.begin(), v.begin() + n, pos.begin());
	std::copy(v.begin() + n, v.end(), vel.begin());
}

void FDemMesh::addForces(boost::python::object buffer)
{
	const std::vector<Vector2r> f = vectorsFrom("addForces", buffer.ptr(), pos.size());
	if (force.size() != f.size()) force.assign(f.size(), Vector2r::Zero());
	for (size_t i = 0; i < f.size(); ++i)
		force[i] += f[i];
}

void Bo1_FDemMesh_Aabb::go(const shared_ptr<Shape>& shape, shared_ptr<Bound>& bv, const Se3r& se3, const Body*)
{
	if (!bv) bv = shared_ptr<Bound>(new Aabb);
	const auto& mesh = static_cast<const FDemMesh&>(*shape);
	if (mesh.pos.empty()) {
		bv->min = bv->max = se3.position;
		return;
	}
	Vector2r lo = mesh.pos[0], hi = lo;
	for (const Vector2r& x : mesh.pos) {
		lo = lo.cwiseMin(x);
		hi = hi.cwiseMax(x);
	}
	bv->min = Vector3r(lo.x() - margin, lo.y() - margin, 0);
	bv->max = Vector3r(hi.x() + margin, hi.y() + margin, 0);
}

YADE_PLUGIN((FDemMesh)(Bo1_FDemMesh_Aabb));

} // namespace yade
