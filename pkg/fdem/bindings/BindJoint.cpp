// Python binding of the cohesive joint law and element (kernels/JointLaw.hpp, kernels/Joint.hpp).
// Bad parameters throw std::invalid_argument in the kernel, which pybind11 raises as ValueError.
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/Joint.hpp"
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <stdexcept>
#include <string>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	using Params     = JointParams<double>;
	// A point's and a joint's history with their works, one Python object each (the glue keeps the
	// works apart, kept with the energy ledger only; here every step keeps them).
	struct PointState {
		JointPointState<double> state;
		JointPointWorks<double> works;
	};
	struct ElemState {
		JointElementState<double> state;
		JointElementWorks<double> works;
	};
	using QuadNodes  = Eigen::Matrix<double, 4, 2, Eigen::RowMajor>;

	JointSoftening softeningFromName(const std::string& name)
	{
		if (name == "codes") return JointSoftening::Codes;
		if (name == "exact") return JointSoftening::Exact;
		throw std::invalid_argument("softening must be 'codes' or 'exact', got '" + name + "'");
	}

	const char* branchName(JointBranch b)
	{
		switch (b) {
			case JointBranch::Intact: return "intact";
			case JointBranch::Loading: return "loading";
			case JointBranch::Elastic: return "elastic";
			case JointBranch::Failed: return "failed";
		}
		return "?";
	}

	Params makeParams(double ft, double c, double phi, double gI, double gII, double pf, const std::string& softening, double mu, double ps)
	{
		Params p { ft, c, phi, gI, gII, pf, softeningFromName(softening), mu, ps };
		validateJointParams<double>(p);
		return p;
	}

	py::dict limitsDict(const JointLimits<double>& l)
	{
		py::dict d;
		d["shear_strength"]    = l.shearStrength;
		d["peak_opening"]      = l.peakOpening;
		d["peak_slip"]         = l.peakSlip;
		d["softening_opening"] = l.softeningOpening;
		d["softening_slip"]    = l.softeningSlip;
		d["stiffness"]         = l.stiffness;
		d["compression"]       = l.compression;
		d["friction_stiffness"] = l.frictionStiffness;
		return d;
	}

	// r: the law at opening o of joint (p, h0).
	py::dict pointDict(const JointPointResponse<double>& r, const Params& p, double h0, double o)
	{
		py::dict d;
		d["sigma"]         = r.sigma;
		d["tau"]           = r.tau;
		d["cohesive_shear"]  = r.cohesiveShear;
		d["friction_stress"] = r.frictionStress;
		d["friction_slip"]   = r.frictionSlip;
		d["friction_limit"]  = r.frictionLimit;
		d["damage"]        = r.damage;
		d["max_damage"]    = r.maxDamage;
		d["z"]             = r.z;
		d["normal_secant"] = r.normalSecant;
		d["shear_secant"]  = r.shearSecant;
		d["stored_energy"] = r.storedEnergy;
		d["branch"]        = branchName(r.branch);
		d["limits"]        = limitsDict(jointLimits<double>(p, h0, o));
		return d;
	}

	Quad2<double> toQuad(const QuadNodes& m)
	{
		Quad2<double> q;
		for (int i = 0; i < 4; ++i)
			q[i] = m.row(i).transpose();
		return q;
	}

	py::dict elementDict(const JointElementResponse<double>& r, const Params& p, double h0)
	{
		QuadNodes f;
		for (int i = 0; i < 4; ++i)
			f.row(i) = r.force[i].transpose();
		py::list points;
		for (int k = 0; k < jointPoints; ++k)
			points.append(pointDict(r.points[k], p, h0, r.geometry.opening[k]));
		py::dict d;
		d["forces"]        = f;
		d["points"]        = points;
		d["opening"]       = r.geometry.opening;
		d["slip"]          = r.geometry.slip;
		d["normal"]        = r.geometry.normal;
		d["tangent"]       = r.geometry.tangent;
		d["length"]        = r.geometry.length;
		d["stored_energy"] = r.storedEnergy;
		d["work"]          = r.work;
		d["dissipated"]    = r.dissipated;
		d["point_dissipated"] = r.pointDissipated;
		d["friction_dissipated"] = r.frictionDissipated;
		d["ledger_dissipated"]   = r.ledgerDissipated;
		d["broken"]        = r.broken;
		return d;
	}

	void requireLength(double h0) { validateJointLength<double>(h0); }
}

void bindJoint(py::module_& m)
{
	m.attr("EVANS_MARATHE_INTEGRAL") = evansMarathe::integral;
	m.def("evans_marathe_z", &evansMaratheZ<double>, py::arg("D"), "Evans-Marathe softening z(D) (a = 0.63, b = 1.8, c = 6), 0 for D >= 1.");
	m.def("evans_marathe_dz", &evansMaratheDz<double>, py::arg("D"), "dz/dD of evans_marathe_z on [0, 1).");

	py::class_<Params>(m, "JointParams", "Cohesive joint parameters (SI units, friction angle in radians); validated on construction.")
	        .def(py::init(&makeParams), py::arg("tensile_strength"), py::arg("cohesion"), py::arg("friction_angle"), py::arg("fracture_energy_I"),
	             py::arg("fracture_energy_II"), py::arg("penalty"), py::arg("softening") = "codes", py::arg("friction") = 0.0,
	             py::arg("friction_penalty") = 0.0)
	        .def_readonly("tensile_strength", &Params::tensileStrength)
	        .def_readonly("cohesion", &Params::cohesion)
	        .def_readonly("friction_angle", &Params::frictionAngle)
	        .def_readonly("fracture_energy_I", &Params::fractureEnergyI)
	        .def_readonly("fracture_energy_II", &Params::fractureEnergyII)
	        .def_readonly("penalty", &Params::penalty)
	        .def_readonly("friction", &Params::friction)
	        .def_readonly("friction_penalty", &Params::frictionPenalty)
	        .def_property_readonly("softening", [](const Params& p) { return p.softening == JointSoftening::Codes ? "codes" : "exact"; });

	py::class_<PointState>(m, "JointPointState", "History of one joint integration point.")
	        .def(py::init<>())
	        .def_property_readonly("max_damage", [](const PointState& s) { return s.state.maxDamage; })
	        .def_property_readonly("normal_secant", [](const PointState& s) { return s.state.normalSecant; })
	        .def_property_readonly("shear_secant", [](const PointState& s) { return s.state.shearSecant; })
	        .def_property_readonly("failed", [](const PointState& s) { return s.state.failed(); })
	        .def_property_readonly("opening", [](const PointState& s) { return s.state.opening; })
	        .def_property_readonly("slip", [](const PointState& s) { return s.state.slip; })
	        .def_property_readonly("friction_slip", [](const PointState& s) { return s.state.frictionSlip; })
	        .def_property_readonly("work", [](const PointState& s) { return s.works.work; })
	        .def_property_readonly("friction_stress", [](const PointState& s) { return s.works.frictionStress; })
	        .def_property_readonly("friction_work", [](const PointState& s) { return s.works.frictionWork; });

	py::class_<ElemState>(m, "JointElementState", "History of one 4-node joint: three point states, broken flag, energy released at breakage.")
	        .def(py::init<>())
	        .def_property_readonly("points",
	                               [](const ElemState& s) {
		                               std::vector<PointState> points;
		                               for (int k = 0; k < jointPoints; ++k)
			                               points.push_back({ s.state.points[k], s.works.points[k] });
		                               return points;
	                               })
	        .def_property_readonly("broken", [](const ElemState& s) { return s.state.broken; })
	        .def_property_readonly("released", [](const ElemState& s) { return s.works.released; })
	        .def_property_readonly("ledger_work", [](const ElemState& s) { return s.works.ledgerWork; });

	m.def("joint_limits",
	      [](const Params& p, double h0, double o) {
		      requireLength(h0);
		      return limitsDict(jointLimits<double>(p, h0, o));
	      },
	      py::arg("params"), py::arg("length"), py::arg("opening") = 0.0, "f_s, o_p, s_p, o_t, s_t and P_f/h0 at opening o (reference length h0).");
	m.def("joint_traction",
	      [](const Params& p, double h0, double o, double s, const PointState* st) {
		      requireLength(h0);
		      return pointDict(jointTraction<double>(p, h0, st ? st->state : JointPointState<double> {}, o, s), p, h0, o);
	      },
	      py::arg("params"), py::arg("length"), py::arg("opening"), py::arg("slip"), py::arg("state") = nullptr,
	      "The law at (o, s) for a point with history `state` (default: virgin), without changing it.");
	m.def("joint_point_advance",
	      [](const Params& p, double h0, PointState& st, double o, double s, bool simpson) {
		      requireLength(h0);
		      py::dict d      = pointDict(jointPointAdvance<double>(p, h0, st.state, st.works, o, s, simpson), p, h0, o);
		      d["work"]       = st.works.work;
		      d["dissipated"] = st.works.work - d["stored_energy"].cast<double>();
		      d["friction_work"] = st.works.frictionWork;
		      return d;
	      },
	      py::arg("params"), py::arg("length"), py::arg("state"), py::arg("opening"), py::arg("slip"), py::arg("simpson") = false,
	      "Advance `state` (changed in place) along the straight path to (o, s); adds the work and reports dissipated = work - stored. "
	      "simpson=True: two evaluations on every leg, also where the kernel's single one gives the same law (the reference for it).");
	m.def("joint_forces",
	      [](const Params& p, double h0, const QuadNodes& x, const ElemState* st) {
		      requireLength(h0);
		      return elementDict(st ? jointElementForces<double>(p, h0, st->state, &st->works, toQuad(x)) : jointElementForces<double>(p, h0, {}, nullptr, toQuad(x)), p, h0);
	      },
	      py::arg("params"), py::arg("length"), py::arg("x"), py::arg("state") = nullptr,
	      "Forces (4x2) and energies of a 4-node joint at nodes x (rows 0..3), reference length h0, without changing the state.");
	m.def("joint_element_advance",
	      [](const Params& p, double h0, ElemState& st, const QuadNodes& x) {
		      requireLength(h0);
		      return elementDict(jointElementAdvance<double>(p, h0, st.state, st.works, toQuad(x)), p, h0);
	      },
	      py::arg("params"), py::arg("length"), py::arg("state"), py::arg("x"), "One step of a 4-node joint to nodes x; changes `state` (damage, breakage).");
}

} // namespace fdem::bindings
