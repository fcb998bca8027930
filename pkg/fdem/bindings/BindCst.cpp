// Python binding of the CST kernel (kernels/Cst.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/Cst.hpp"
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <chrono>
#include <stdexcept>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	py::dict respond(const Nodes& X, const Nodes& x, const Nodes& v, double lambda, double mu, double eta)
	{
		const auto ref = cstReference<double>(toTri(X));
		if (!(ref.area > 0)) throw py::value_error("reference triangle has non-positive area " + std::to_string(ref.area) + " (inverted or degenerate)");
		const auto r = cstRespond<double>(ref, { lambda, mu }, eta, toTri(x), toTri(v));
		py::dict   d;
		d["F"]             = r.F;
		d["J"]             = r.J;
		d["sigma"]         = r.sigma;
		d["sigma_viscous"] = r.sigmaViscous;
		d["strain_energy"] = r.strainEnergy;
		d["viscous_power"] = r.viscousPower;
		d["forces"]        = fromTri(r.force);
		d["area0"]         = ref.area;
		return d;
	}

	// Micro-benchmark: evaluate the law `repeats` times over M triangles given as (M, 3, 2)
	// arrays; returns triangle evaluations per second of the kernel alone.
	double benchmark(const TriangleArray& X, const TriangleArray& x, int repeats, double lambda, double mu, double eta)
	{
		const auto ref = toTris(X, "X");
		const auto cur = toTris(x, "x");
		if (cur.size() != ref.size()) throw py::value_error("X and x must hold the same number of triangles");
		const py::ssize_t                 M = py::ssize_t(ref.size());
		std::vector<CstReference<double>> refs(M);
		for (py::ssize_t e = 0; e < M; ++e)
			refs[e] = cstReference<double>(ref[e]);
		const Tri2<double> zero { Vec2<double>::Zero(), Vec2<double>::Zero(), Vec2<double>::Zero() };
		double             sink = 0;
		const auto         t0   = std::chrono::steady_clock::now();
		for (int k = 0; k < repeats; ++k)
			for (py::ssize_t e = 0; e < M; ++e)
				sink += cstRespond<double>(refs[e], { lambda, mu }, eta, cur[e], zero).force[0].x();
		const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
		if (!std::isfinite(sink)) throw std::runtime_error("non-finite forces in benchmark input");
		return double(M) * repeats / seconds;
	}
}

void bindCst(py::module_& m)
{
	m.def("lame_constants",
	      [](double young, double poisson, bool planeStress) {
		      const auto l = lameConstants<double>(young, poisson, planeStress);
		      return py::make_tuple(l.lambda, l.mu);
	      },
	      py::arg("young"), py::arg("poisson"), py::arg("plane_stress") = false,
	      "(lambda, mu) of the 2D law: plane strain, or plane stress with lambda* = 2 lambda mu/(lambda + 2 mu).");
	m.def("cst_respond", &respond, py::arg("X"), py::arg("x"), py::arg("v"), py::arg("lam"), py::arg("mu"), py::arg("eta") = 0.0,
	      "Response of one CST: reference nodes X, current nodes x, nodal velocities v (each 3x2, CCW). "
	      "Returns a dict with F, J, sigma, sigma_viscous, strain_energy (A0 W), viscous_power, forces (3x2), area0.");
	m.def("cst_benchmark", &benchmark, py::arg("X"), py::arg("x"), py::arg("repeats"), py::arg("lam"), py::arg("mu"), py::arg("eta") = 0.0,
	      "Triangle evaluations per second of the CST kernel over (M,3,2) arrays X (reference) and x (current).");
}

} // namespace fdem::bindings
