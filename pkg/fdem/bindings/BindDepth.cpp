// Python binding of the depth field (kernels/DepthField.hpp) and of the overlap-integrated depth
// potential of one element pair (kernels/DepthContact.hpp).
// A triangle's depth description is a dict `spec` with the optional keys
//   free (3 bools: edge k = X[k] -> X[k+1] on the body boundary), boundary (3 bools: node on the
//   boundary), normals (3 x 2 x 2: outward unit normals, normal s of node i), vertex (3 ints:
//   1 line (one normal: normals[i][0]), 2 reflex, 3 corner (normals[i] = arriving, leaving edge's);
//   kernels/DepthField.hpp), depths (3 reference nodal depths, used with no boundary node).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/DepthContact.hpp"
#include "kernels/DepthField.hpp"
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <string>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	using Points = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
	using Array  = py::array_t<double, py::array::c_style | py::array::forcecast>;

	template <class T> std::array<T, 3> three(const py::dict& d, const char* key)
	{
		std::array<T, 3> out {};
		if (!d.contains(key)) return out;
		const auto v = d[key].cast<std::vector<T>>();
		if (v.size() != 3) throw py::value_error(std::string("spec['") + key + "'] must have 3 entries");
		for (int i = 0; i < 3; ++i)
			out[i] = v[i];
		return out;
	}

	DepthSpec<double> toSpec(const py::dict& d)
	{
		static const char* known[] = { "free", "boundary", "normals", "vertex", "depths" };
		for (auto item : d) {
			const auto key = item.first.cast<std::string>();
			bool       ok  = false;
			for (const char* k : known)
				ok |= key == k;
			if (!ok) throw py::value_error("unknown spec key '" + key + "'");
		}
		DepthSpec<double> s;
		s.freeEdge     = three<bool>(d, "free");
		s.boundaryNode = three<bool>(d, "boundary");
		s.vertexKind   = three<int>(d, "vertex");
		s.nodalDepth   = three<double>(d, "depths");
		for (int i = 0; i < 3; ++i) {
			if (s.vertexKind[i] == 0) s.vertexKind[i] = DepthVertex::Line;
			if (s.vertexKind[i] < 1 || s.vertexKind[i] > 3) throw py::value_error("spec['vertex'] entries must be 1 (line), 2 (reflex) or 3 (corner)");
		}
		if (d.contains("normals")) {
			const Array a = d["normals"].cast<Array>();
			if (a.ndim() != 3 || a.shape(0) != 3 || a.shape(1) != 2 || a.shape(2) != 2) throw py::value_error("spec['normals'] must be a (3, 2, 2) array");
			const double* p = a.data();
			for (int i = 0; i < 3; ++i)
				for (int k = 0; k < 2; ++k)
					s.normals[i][k] = Vec2<double>(p[4 * i + 2 * k], p[4 * i + 2 * k + 1]);
		}
		return s;
	}

	py::array_t<double> normalsArray(const std::array<std::array<Vec2<double>, 2>, 3>& n)
	{
		py::array_t<double> a({ py::ssize_t(3), py::ssize_t(2), py::ssize_t(2) });
		auto                m = a.mutable_unchecked<3>();
		for (int i = 0; i < 3; ++i)
			for (int k = 0; k < 2; ++k)
				for (int c = 0; c < 2; ++c)
					m(i, k, c) = n[i][k][c];
		return a;
	}

	py::dict depthField(const Nodes& X, const py::dict& spec)
	{
		const auto F = buildDepthField<double>(toTri(X), toSpec(spec));
		py::list   pieces;
		for (int p = 0; p < F.nPieces; ++p) {
			const auto&                                              pc = F.piece[p];
			Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> cuts(pc.nCuts, 3);
			for (int c = 0; c < pc.nCuts; ++c)
				cuts.row(c) << pc.cut[c].c, pc.cut[c].w.x(), pc.cut[c].w.y();
			py::dict d;
			d["alpha"] = pc.g.alpha;
			d["beta"]  = pc.g.beta;
			d["cuts"]  = cuts;
			pieces.append(d);
		}
		py::dict d;
		d["pieces"]       = pieces;
		d["features"]     = F.nFeatures;
		d["interpolated"] = F.interpolated;
		return d;
	}

	Eigen::VectorXd depthValue(const Nodes& X, const py::dict& spec, const Points& x)
	{
		const auto      F = buildDepthField<double>(toTri(X), toSpec(spec));
		Eigen::VectorXd g(x.rows());
		for (Eigen::Index i = 0; i < x.rows(); ++i)
			g[i] = F(Vec2<double>(x.row(i).transpose()));
		return g;
	}

	py::dict depthContactPy(const Nodes& Xa, const py::dict& specA, const Nodes& Xb, const py::dict& specB, double P, double wa, double wb)
	{
		const auto r = depthContact<double>(toTri(Xa), toSpec(specA), toTri(Xb), toSpec(specB), P, wa, wb);
		py::dict   d;
		d["phi"]       = r.phi;
		d["Ia"]        = r.Ia;
		d["Ib"]        = r.Ib;
		d["area"]      = r.area;
		d["contained"] = r.contained;
		d["parts"]     = r.nParts;
		d["vertices"]  = r.nVertices;
		d["dphi_dx_a"] = fromTri(r.dphiDxA);
		d["dphi_dx_b"] = fromTri(r.dphiDxB);
		d["dphi_dn_a"] = normalsArray(r.dphiDnormalA);
		d["dphi_dn_b"] = normalsArray(r.dphiDnormalB);
		return d;
	}
}

void bindDepth(py::module_& m)
{
	m.def("depth_field", &depthField, py::arg("X"), py::arg("spec"),
	      "Depth field of triangle X (3x2, CCW) described by spec (see BindDepth.cpp): pieces (list of dicts alpha, "
	      "beta, cuts (k x 3 rows c, wx, wy: the region c + w.x >= 0)), features, interpolated.");
	m.def("depth_value", &depthValue, py::arg("X"), py::arg("spec"), py::arg("points"),
	      "The depth g of triangle X's field at the points (K x 2), from its features.");
	m.def("depth_contact", &depthContactPy, py::arg("Xa"), py::arg("spec_a"), py::arg("Xb"), py::arg("spec_b"), py::arg("P") = 1.0,
	      py::arg("wa") = 0.5, py::arg("wb") = 0.5,
	      "Overlap-integrated depth potential phi = P * integral over Xa ∩ Xb of (wa g_a + wb g_b) of one pair and its "
	      "exact gradient: phi, Ia, Ib (integrals of g_a and g_b), area, contained, parts, vertices (of the parts: a change marks a kink of phi), dphi_dx_a, dphi_dx_b (3x2), "
	      "dphi_dn_a, dphi_dn_b (3x2x2: with respect to normal s of node i).");
}

} // namespace fdem::bindings
