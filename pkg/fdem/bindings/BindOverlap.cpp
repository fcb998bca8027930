// Python binding of the overlap geometry (kernels/Overlap.hpp) and of the energy-conserving
// contact law (kernels/EnergyContact.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/EnergyContact.hpp"
#include "kernels/Munjiza.hpp"
#include "kernels/Overlap.hpp"
#include "kernels/Separation.hpp"
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	using Points = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

	EcDistribution parseDistribution(const std::string& name)
	{
		if (name == "paper") return EcDistribution::Paper;
		if (name == "variational") return EcDistribution::Variational;
		throw py::value_error("unknown distribution '" + name + "' (expected 'paper' or 'variational')");
	}

	py::dict overlap(const Nodes& C, const Nodes& T)
	{
		const auto g = triangleOverlap<double>(toTri(C), toTri(T));
		Points     poly(g.polygon.n, 2), G(g.nRuns, 2), H(g.nRuns, 2);
		for (int i = 0; i < g.polygon.n; ++i)
			poly.row(i) = g.polygon.v[i].transpose();
		for (int k = 0; k < g.nRuns; ++k) {
			G.row(k) = g.G[k].transpose();
			H.row(k) = g.H[k].transpose();
		}
		py::list tags;
		for (int i = 0; i < g.polygon.n; ++i)
			tags.append(py::make_tuple(g.polygon.tag[i].onContactor ? "c" : "t", int(g.polygon.tag[i].edge)));
		py::dict d;
		d["area"]            = g.area;
		d["grad"]            = g.grad;
		d["normal"]          = g.normal;
		d["tangent"]         = g.tangent;
		d["point"]           = g.point;
		d["centroid"]        = g.centroid;
		d["G"]               = G;
		d["H"]               = H;
		d["runs"]            = g.nRuns;
		d["intersections"]   = g.nIntersections;
		d["contained"]       = g.contained;
		d["N_con"]           = Eigen::Vector3d(g.Ncon[0], g.Ncon[1], g.Ncon[2]);
		d["N_tar"]           = Eigen::Vector3d(g.Ntar[0], g.Ntar[1], g.Ntar[2]);
		d["dS_dx_con"]       = fromTri(g.dSdxCon);
		d["dS_dx_tar"]       = fromTri(g.dSdxTar);
		d["dS_dtheta"]       = overlapDSdTheta<double>(g, Vec2<double>::Zero());
		d["polygon"]         = poly;
		d["tags"]            = tags;
		return d;
	}

	py::dict contactForces(const Nodes& C, const Nodes& T, const Nodes& vC, const Nodes& vT, double Pn, double Ps, double mu, double Sd, double FsPrev, double dt, const std::string& distribution)
	{
		const EcDistribution dist = parseDistribution(distribution);
		if (!(Sd > 0)) throw py::value_error("Sd must be positive, got " + std::to_string(Sd));
		const auto g = triangleOverlap<double>(toTri(C), toTri(T));
		const auto f = ecContactForces<double>(g, toTri(vC), toTri(vT), { Pn, Ps, mu, Sd }, FsPrev, dt, dist);
		py::dict   d;
		d["forces_con"]   = fromTri(f.con);
		d["forces_tar"]   = fromTri(f.tar);
		d["Fn"]           = f.Fn;
		d["Fs"]           = f.Fs;
		d["potential"]    = f.potential;
		d["slip_work"]    = f.slipWork;
		d["shear_energy"] = f.shearEnergy;
		d["sliding"]      = f.sliding;
		d["contained"]    = f.contained;
		d["point"]        = g.point;
		d["normal"]       = g.normal;
		d["tangent"]      = g.tangent;
		return d;
	}

	// Area, gradient and nodal derivatives of M pairs at once: for finite-difference tests.
	py::dict overlapBatch(const TriangleArray& Ca, const TriangleArray& Ta)
	{
		const auto [C, T]   = toTrianglePairs(Ca, Ta);
		const py::ssize_t   M = py::ssize_t(C.size());
		py::array_t<double> area(M), grad({ M, py::ssize_t(2) }), dcon({ M, py::ssize_t(3), py::ssize_t(2) }), dtar({ M, py::ssize_t(3), py::ssize_t(2) });
		py::array_t<int>    runs(M);
		auto                A = area.mutable_unchecked<1>();
		auto                Gd = grad.mutable_unchecked<2>();
		auto                Dc = dcon.mutable_unchecked<3>();
		auto                Dt = dtar.mutable_unchecked<3>();
		auto                Rn = runs.mutable_unchecked<1>();
		for (py::ssize_t e = 0; e < M; ++e) {
			const auto g = triangleOverlap<double>(C[e], T[e]);
			A(e)         = g.area;
			Rn(e)        = g.nRuns;
			for (int c = 0; c < 2; ++c) {
				Gd(e, c) = g.grad[c];
				for (int i = 0; i < 3; ++i) {
					Dc(e, i, c) = g.dSdxCon[i][c];
					Dt(e, i, c) = g.dSdxTar[i][c];
				}
			}
		}
		py::dict d;
		d["area"]      = area;
		d["grad"]      = grad;
		d["dS_dx_con"] = dcon;
		d["dS_dx_tar"] = dtar;
		d["runs"]      = runs;
		return d;
	}

	// Fuzzing: every kernel of one contact step on M pairs. Velocities vC (M,3,2) and vT, reference
	// mean areas Sd (M,); penalties Pn = Ps = p and friction mu, previous shear force 0. Returns the
	// overlap area (M,), grad (M,2), dS_dx (M,6,2: contactor then target nodes), the six nodal
	// forces (M,6,2) of the energy-conserving law with each distribution and of Munjiza's law, and
	// the pre-test separatedForOverlap (M,).
	py::dict kernelFuzzBatch(const TriangleArray& Ca, const TriangleArray& Ta, const TriangleArray& vCa, const TriangleArray& vTa,
	                         const py::array_t<double, py::array::c_style | py::array::forcecast>& SdA, double p, double mu, double dt)
	{
		const auto [C, T]   = toTrianglePairs(Ca, Ta);
		const auto [vC, vT] = toTrianglePairs(vCa, vTa);
		const py::ssize_t M = py::ssize_t(C.size());
		if (py::ssize_t(vC.size()) != M) throw py::value_error("vC and vT must hold as many triangles as C and T");
		if (SdA.ndim() != 1 || SdA.shape(0) != M) throw py::value_error("Sd must be an (M,) array");
		const double*       Sd = SdA.data();
		py::array_t<double> area(M), grad({ M, py::ssize_t(2) }), dS({ M, py::ssize_t(6), py::ssize_t(2) });
		py::array_t<double> fPaper({ M, py::ssize_t(6), py::ssize_t(2) }), fVar({ M, py::ssize_t(6), py::ssize_t(2) }),
		        fMun({ M, py::ssize_t(6), py::ssize_t(2) });
		py::array_t<bool> separated(M);
		auto              Sep = separated.mutable_unchecked<1>();
		auto A = area.mutable_unchecked<1>();
		auto G = grad.mutable_unchecked<2>();
		auto D = dS.mutable_unchecked<3>();
		auto P = fPaper.mutable_unchecked<3>();
		auto V = fVar.mutable_unchecked<3>();
		auto U = fMun.mutable_unchecked<3>();
		const MunjizaHistory<double> none;
		for (py::ssize_t e = 0; e < M; ++e) {
			const auto g = triangleOverlap<double>(C[e], T[e]);
			const EcParams<double> par { p, p, mu, Sd[e] };
			const auto fp = ecContactForces<double>(g, vC[e], vT[e], par, 0.0, dt, EcDistribution::Paper);
			const auto fv = ecContactForces<double>(g, vC[e], vT[e], par, 0.0, dt, EcDistribution::Variational);
			const auto fm = munjizaContact<double>(C[e], T[e], vC[e], vT[e], { p, p, mu }, none, dt);
			A(e)   = g.area;
			Sep(e) = separatedForOverlap<double>(C[e], T[e]);
			for (int c = 0; c < 2; ++c) {
				G(e, c) = g.grad[c];
				for (int i = 0; i < 3; ++i) {
					D(e, i, c)     = g.dSdxCon[i][c];
					D(e, i + 3, c) = g.dSdxTar[i][c];
					P(e, i, c)     = fp.con[i][c];
					P(e, i + 3, c) = fp.tar[i][c];
					V(e, i, c)     = fv.con[i][c];
					V(e, i + 3, c) = fv.tar[i][c];
					U(e, i, c)     = fm.con[i][c];
					U(e, i + 3, c) = fm.tar[i][c];
				}
			}
		}
		py::dict d;
		d["area"]        = area;
		d["grad"]        = grad;
		d["dS_dx"]       = dS;
		d["paper"]       = fPaper;
		d["variational"] = fVar;
		d["munjiza"]     = fMun;
		d["separated"]   = separated;
		return d;
	}

	// Micro-benchmark: geometry plus force law of M pairs, `repeats` times; returns pair
	// evaluations per second of the kernels alone. 'geometry' times triangleOverlap only, 'screened'
	// the candidate path of the Ig2 functor: separatedForOverlap, then triangleOverlap unless separated.
	double benchmark(const TriangleArray& Ca, const TriangleArray& Ta, int repeats, const std::string& distribution)
	{
		const auto pairs = toTrianglePairs(Ca, Ta);
		if (distribution == "geometry")
			return pairEvaluationsPerSecond(pairs, repeats, [](const Tri2<double>& c, const Tri2<double>& t) {
				const auto g = triangleOverlap<double>(c, t);
				return g.area + g.point.x();
			});
		if (distribution == "screened")
			return pairEvaluationsPerSecond(pairs, repeats, [](const Tri2<double>& c, const Tri2<double>& t) {
				if (separatedForOverlap<double>(c, t)) return 0.0;
				const auto g = triangleOverlap<double>(c, t);
				return g.area + g.point.x();
			});
		const Tri2<double> v = translating(1e-3, -2e-3), rest = translating(0, 0);
		if (distribution == "munjiza-screened") // the Munjiza Ig2's test on every candidate, then its law where they overlap
			return pairEvaluationsPerSecond(pairs, repeats, [&](const Tri2<double>& c, const Tri2<double>& t) {
				if (!trianglesOverlap<double>(c, t)) return 0.0;
				return munjizaContact<double>(c, t, v, rest, { 1e10, 1e10, 0.5 }, MunjizaHistory<double> {}, 1e-6).con[0].x();
			});
		if (distribution == "overlap-test") // the Munjiza Ig2's separating-axis test alone
			return pairEvaluationsPerSecond(pairs, repeats, [](const Tri2<double>& c, const Tri2<double>& t) {
				return trianglesOverlap<double>(c, t) ? 1.0 : 0.0;
			});
		const EcDistribution   dist = parseDistribution(distribution);
		const EcParams<double> par { 1e10, 1e10, 0.5, 1.0 };
		return pairEvaluationsPerSecond(pairs, repeats, [&](const Tri2<double>& c, const Tri2<double>& t) {
			return ecContactForces<double>(triangleOverlap<double>(c, t), v, rest, par, 0.0, 1e-6, dist).con[0].x();
		});
	}
}

void bindOverlap(py::module_& m)
{
	m.def("triangle_overlap", &overlap, py::arg("C"), py::arg("T"),
	      "Overlap geometry of contactor C and target T (3x2 CCW node matrices). Returns a dict: area S, grad "
	      "(dS/d translation of C), normal r = -grad/|grad|, tangent t = (r_y, -r_x), point P, centroid, G and H "
	      "(runs x 2: ends of each contactor run, CCW), runs, intersections, contained, N_con, N_tar (shape "
	      "functions of P), dS_dx_con and dS_dx_tar (3x2 exact nodal derivatives), dS_dtheta (C rotating about "
	      "the origin), polygon (K x 2) and tags (('c'|'t', edge) per polygon edge).");
	m.def("ec_contact_forces", &contactForces, py::arg("C"), py::arg("T"), py::arg("vC"), py::arg("vT"), py::arg("Pn"), py::arg("Ps"),
	      py::arg("mu"), py::arg("Sd"), py::arg("Fs_prev") = 0.0, py::arg("dt") = 0.0, py::arg("distribution") = "paper",
	      "Energy-conserving contact of one pair for one step. distribution: 'paper' (F at P by shape functions) or "
	      "'variational' (exact -phi' dS/dx normal part). Returns forces_con, forces_tar (3x2), Fn, Fs, potential, "
	      "slip_work, shear_energy, sliding, contained, point, normal, tangent.");
	m.def("overlap_batch", &overlapBatch, py::arg("C"), py::arg("T"),
	      "area (M,), grad (M,2), dS_dx_con, dS_dx_tar (M,3,2) and runs (M,) of M pairs given as (M,3,2) arrays.");
	m.def("kernel_fuzz_batch", &kernelFuzzBatch, py::arg("C"), py::arg("T"), py::arg("vC"), py::arg("vT"), py::arg("Sd"), py::arg("p") = 1.0,
	      py::arg("mu") = 0.5, py::arg("dt") = 1e-3,
	      "Every contact kernel on M pairs (C, T, vC, vT: (M,3,2) arrays; Sd (M,)): area (M,), grad (M,2), dS_dx (M,6,2), "
	      "and the nodal forces (M,6,2: C's nodes then T's) of the energy-conserving law, 'paper' and 'variational', and "
	      "of Munjiza's law, 'munjiza' (penalties p, friction mu, no shear history, step dt), and 'separated' (M,): the "
	      "pre-test separatedForOverlap, true only where S = 0 for sure. For fuzz tests.");
	m.def("overlap_benchmark", &benchmark, py::arg("C"), py::arg("T"), py::arg("repeats"), py::arg("distribution") = "paper",
	      "Pair evaluations per second (geometry + force law) over (M,3,2) arrays C and T; distribution 'paper', "
	      "'variational', 'geometry' (overlap geometry alone) or 'screened' (the separating-line pre-test, then the "
	      "geometry of the pairs it does not settle: the cost per collider candidate); for Munjiza's contact "
	      "'overlap-test' (its Ig2's separating-axis test alone) and 'munjiza-screened' (that test, then Munjiza's law "
	      "where the pair overlaps, penalties 1e10 Pa, mu 0.5, no history).");
}

} // namespace fdem::bindings
