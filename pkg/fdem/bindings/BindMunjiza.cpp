// Python binding of Munjiza's potential contact (kernels/Munjiza.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/Munjiza.hpp"
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	using Hist  = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>; // [pass][edge]

	Hist fromEdges(const std::array<std::array<double, 3>, 2>& a)
	{
		Hist h;
		for (int q = 0; q < 2; ++q)
			for (int k = 0; k < 3; ++k)
				h(q, k) = a[q][k];
		return h;
	}

	py::dict pass(const Nodes& C, const Nodes& T, double p)
	{
		const Tri2<double> c = toTri(C), t = toTri(T);
		const auto         r = munjizaPass<double>(c, t, p);
		Eigen::Matrix<double, 3, 2, Eigen::RowMajor> s, I;
		Eigen::Vector3d                               active;
		for (int k = 0; k < 3; ++k) {
			s(k, 0) = r.edge[k].sMin;
			s(k, 1) = r.edge[k].sMax;
			I(k, 0) = r.edge[k].IA;
			I(k, 1) = r.edge[k].IB;
			active[k] = r.edge[k].active;
		}
		py::dict d;
		d["forces_con"] = fromTri(r.con);
		d["forces_tar"] = fromTri(r.tar);
		d["resultant"]  = r.resultant();
		d["energy"]     = munjizaPassEnergy<double>(c, t, p);
		d["s_range"]    = s;
		d["I"]          = I;
		d["active"]     = active;
		d["valid"]      = r.valid;
		return d;
	}

	py::dict contact(const Nodes& C, const Nodes& T, const Nodes& vC, const Nodes& vT, double p, double pt, double mu, const Hist& slide, double dt)
	{
		MunjizaHistory<double> h;
		for (int q = 0; q < 2; ++q)
			for (int k = 0; k < 3; ++k)
				h.slide[q][k] = slide(q, k);
		const Tri2<double> c = toTri(C), t = toTri(T);
		const auto         f = munjizaContact<double>(c, t, toTri(vC), toTri(vT), { p, pt, mu }, h, dt);
		py::dict           d;
		d["forces_con"]    = fromTri(f.con);
		d["forces_tar"]    = fromTri(f.tar);
		d["Fn"]            = f.Fn;
		d["Ft"]            = f.Ft;
		d["slide"]         = fromEdges(f.history.slide);
		d["edge_Fn"]       = fromEdges(f.edgeFn);
		d["edge_Ft"]       = fromEdges(f.edgeFt);
		d["slip_work"]     = f.slipWork;
		d["spring_energy"] = f.springEnergy;
		d["energy"]        = munjizaEnergy<double>(c, t, p);
		d["valid"]         = f.valid;
		return d;
	}


	// Pair evaluations per second of the kernel alone over M pairs, `repeats` times. mode 'contact'
	// (both passes + friction, default), 'normal' (both passes) or 'pass' (one pass).
	double benchmark(const TriangleArray& Ca, const TriangleArray& Ta, int repeats, const std::string& mode)
	{
		const auto                  pairs = toTrianglePairs(Ca, Ta);
		const MunjizaParams<double> par { 1e10, 1e10, 0.5 };
		if (mode == "pass")
			return pairEvaluationsPerSecond(pairs, repeats, [&](const Tri2<double>& c, const Tri2<double>& t) {
				return munjizaPass<double>(c, t, par.p).con[0].x();
			});
		if (mode == "normal")
			return pairEvaluationsPerSecond(pairs, repeats, [&](const Tri2<double>& c, const Tri2<double>& t) {
				return munjizaNormal<double>(c, t, par.p).con[0].x();
			});
		if (mode != "contact") throw py::value_error("unknown mode '" + mode + "' (expected 'contact', 'normal' or 'pass')");
		const Tri2<double>     v = translating(1e-3, -2e-3), rest = translating(0, 0);
		MunjizaHistory<double> h;
		return pairEvaluationsPerSecond(pairs, repeats, [&](const Tri2<double>& c, const Tri2<double>& t) {
			return munjizaContact<double>(c, t, v, rest, par, h, 1e-6).con[0].x();
		});
	}
}

void bindMunjiza(py::module_& m)
{
	m.def("munjiza_pass", &pass, py::arg("C"), py::arg("T"), py::arg("p"),
	      "One pass of Munjiza's potential contact: the edges of contactor C (3x2, CCW) in the potential "
	      "phi_T = 3 min(barycentric) of target T, penalty p. Returns forces_con, forces_tar (3x2 normal nodal "
	      "forces), resultant (on C), energy (p int_{C cap T} phi_T dA), s_range and I (3x2 per contactor edge: "
	      "[sMin, sMax] and [IA, IB]), active (3,), valid.");
	m.def("munjiza_contact", &contact, py::arg("C"), py::arg("T"), py::arg("vC"), py::arg("vT"), py::arg("p"), py::arg("pt"),
	      py::arg("mu"), py::arg("slide") = Hist::Zero(), py::arg("dt") = 0.0,
	      "Munjiza's contact of one pair for one step, both passes plus friction. slide (2x3): the history, "
	      "elastic sliding of contactor edge k in pass q (q = 0: C's edges, q = 1: T's edges). Returns forces_con, "
	      "forces_tar (3x2 totals), Fn and Ft (resultants on C of the normal and tangential parts), slide (new "
	      "history), edge_Fn and edge_Ft (2x3 per edge), slip_work, spring_energy, energy (p int_S (phi_C + phi_T) dA), "
	      "valid.");
	m.def("munjiza_benchmark", &benchmark, py::arg("C"), py::arg("T"), py::arg("repeats"), py::arg("mode") = "contact",
	      "Pair evaluations per second over (M,3,2) arrays C and T; mode 'contact' (both passes + friction), "
	      "'normal' (both passes) or 'pass' (one pass).");
}

} // namespace fdem::bindings
