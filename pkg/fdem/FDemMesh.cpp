// SPDX-License-Identifier: GPL-2.0-or-later
#include "FDemMesh.hpp"
#include <core/Aabb.hpp>
#include <cmath>
#include <cstring>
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
}

void FDemMesh::rebuildDerived()
{
	refs            = fdem::arrays::elementReferences<Real>(refPos, triangles);
	nodeCornerIndex = fdem::arrays::nodeCorners(triangles, (int)nodeCount());
	derivedValid    = true;
}

const std::vector<fdem::CstReference<Real>>& FDemMesh::references()
{
	if (!derivedValid) rebuildDerived();
	return refs;
}

const fdem::arrays::NodeCorners& FDemMesh::corners()
{
	if (!derivedValid) rebuildDerived();
	return nodeCornerIndex;
}

boost::python::object FDemMesh::getArray(const std::string& name) const
{
	ArrayBytes b;
	if (name == "pos") b = bytesOf(pos);
	else if (name == "vel") b = bytesOf(vel);
	else if (name == "refPos") b = bytesOf(refPos);
	else if (name == "force") b = bytesOf(force);
	else if (name == "mass") b = bytesOf(mass);
	else if (name == "prescribed") b = bytesOf(prescribed);
	else if (name == "triangles") b = bytesOf(triangles);
	else if (name == "stress") b = bytesOf(elementOut.stress);
	else if (name == "strainEnergy") b = bytesOf(elementOut.strainEnergy);
	else if (name == "jacobian") b = bytesOf(elementOut.jacobian);
	else throw std::invalid_argument("FDemMesh.getArray: no array named '" + name + "'");
	return boost::python::object(boost::python::handle<>(PyBytes_FromStringAndSize(b.data, Py_ssize_t(b.items * b.itemSize))));
}

namespace {
	// The buffer's bytes, checked to hold whole records of the expected item type.
	template <class T> std::vector<T> recordsFrom(const std::string& name, PyObject* obj, size_t itemsPerRecord, char format)
	{
		Py_buffer view;
		if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
			PyErr_Clear();
			throw std::invalid_argument("FDemMesh.setArray('" + name + "'): the value is not a C-contiguous buffer (pass a numpy array)");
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
			throw std::invalid_argument("FDemMesh.setArray('" + name + "'): items of format '" + fmt + "', size " + std::to_string(view.itemsize)
			                            + "; expected " + (format == 'd' ? "float64" : "int32"));
		if (bytes % recordBytes != 0)
			throw std::invalid_argument("FDemMesh.setArray('" + name + "'): " + std::to_string(bytes) + " bytes is not a whole number of records of "
			                            + std::to_string(itemsPerRecord) + " items");
		return out;
	}
}

void FDemMesh::setArray(const std::string& name, boost::python::object buffer)
{
	PyObject* obj = buffer.ptr();
	if (name == "pos") pos = recordsFrom<Vector2r>(name, obj, 2, 'd');
	else if (name == "vel") vel = recordsFrom<Vector2r>(name, obj, 2, 'd');
	else if (name == "refPos") refPos = recordsFrom<Vector2r>(name, obj, 2, 'd');
	else if (name == "mass") mass = recordsFrom<Real>(name, obj, 1, 'd');
	else if (name == "prescribed") prescribed = recordsFrom<int>(name, obj, 1, 'i');
	else if (name == "triangles") triangles = recordsFrom<int>(name, obj, 1, 'i');
	else throw std::invalid_argument("FDemMesh.setArray: '" + name + "' cannot be set (pos, vel, refPos, mass, prescribed, triangles)");
	arraysChanged();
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
	bv->min = Vector3r(lo.x(), lo.y(), 0);
	bv->max = Vector3r(hi.x(), hi.y(), 0);
}

YADE_PLUGIN((FDemMesh)(Bo1_FDemMesh_Aabb));

} // namespace yade
