// Python binding of the whole-step energy ledger (kernels/Ledger.hpp).
// SPDX-License-Identifier: GPL-2.0-or-later
#include "bindings/Bindings.hpp"
#include "kernels/Ledger.hpp"
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace fdem::bindings {
namespace {
	void requireStep(double dt)
	{
		if (!(dt > 0)) throw py::value_error("dt = " + std::to_string(dt) + " must be positive");
	}
}

void bindLedger(py::module_& m)
{
	using Node = LedgerNode<double>;
	py::class_<Node>(m, "LedgerNode", "A node's state at a whole step n (kernels/Ledger.hpp).")
	        .def(py::init([](double mass, const Vec2<double>& position, const Vec2<double>& velocity, const Vec2<double>& force,
	                         std::array<bool, 2> prescribed) {
		             if (!(mass > 0)) throw py::value_error("mass = " + std::to_string(mass) + " must be positive");
		             return Node { mass, position, velocity, force, prescribed };
	             }),
	             py::arg("mass"), py::arg("position"), py::arg("velocity"), py::arg("force"), py::arg("prescribed") = std::array<bool, 2> { false, false },
	             "velocity: v_{n-1/2} on a free DOF, the prescribed velocity on a prescribed one; force: total, gravity excluded.")
	        .def_readonly("mass", &Node::mass)
	        .def_readonly("position", &Node::position)
	        .def_readonly("velocity", &Node::velocity)
	        .def_readonly("force", &Node::force)
	        .def_readonly("prescribed", &Node::prescribed);
	m.def(
	        "whole_step_velocity",
	        [](const Node& n, const Vec2<double>& g, double dt) {
		        requireStep(dt);
		        return wholeStepVelocity<double>(n, g, dt);
	        },
	        py::arg("node"), py::arg("gravity"), py::arg("dt"), "v_n = v_{n-1/2} + dt/2 (f/m + g) on the free DOFs; the prescribed velocity on the others.");
	m.def(
	        "half_step_start_velocity",
	        [](const Node& n, const Vec2<double>& g, double dt) {
		        requireStep(dt);
		        return halfStepStartVelocity<double>(n, g, dt);
	        },
	        py::arg("node"), py::arg("gravity"), py::arg("dt"), "v0 - dt/2 (f/m + g) on the free DOFs (node.velocity = v0): the v_{-1/2} of a half-step start.");
	m.def(
	        "node_energy",
	        [](const Node& n, const Vec2<double>& vWhole, const Vec2<double>& g) {
		        const auto e = nodeEnergy<double>(n, vWhole, g);
		        py::dict   d;
		        d["kinetic"]        = e.kinetic;
		        d["gravity"]        = e.gravity;
		        d["boundary_power"] = e.boundaryPower;
		        return d;
	        },
	        py::arg("node"), py::arg("whole_velocity"), py::arg("gravity"), "A node's kinetic energy, gravity potential and boundary power at a whole step.");
	m.def(
	        "viscous_power", [](const Nodes& f, const Nodes& v) { return viscousPower<double>(toTri(f), toTri(v)); }, py::arg("viscous_forces"),
	        py::arg("whole_velocities"), "-sum_i f_i . v_i over an element's three nodes (3 x 2 arrays).");
	m.def(
	        "kick",
	        [](double mass, const Vec2<double>& velocity, const Vec2<double>& impulse, const Vec2<double>& loadImpulse, std::array<bool, 2> prescribed) {
		        if (!(mass > 0)) throw py::value_error("mass = " + std::to_string(mass) + " must be positive");
		        KickWorks<double> w;
		        const Vec2<double> after = kickNode<double>(velocity, impulse, loadImpulse, mass, prescribed, w);
		        return py::make_tuple(after, w.boundary);
	        },
	        py::arg("mass"), py::arg("velocity"), py::arg("impulse"), py::arg("load_impulse") = Vec2<double>::Zero(),
	        py::arg("prescribed") = std::array<bool, 2> { false, false },
	        "(velocity after, boundary work) of a node's kick of `impulse` (the load's part `load_impulse`): v + J/m on the free DOFs, "
	        "the reaction's -J v on the prescribed ones, the load's J_load . (v + v')/2.");
	m.def(
	        "work_increments",
	        [](double prevViscous, double prevBoundary, double viscous, double boundary, double dt) {
		        requireStep(dt);
		        const auto w = workIncrements<double>({ prevViscous, prevBoundary }, { viscous, boundary }, dt);
		        return py::make_tuple(w.dissipation, w.boundaryWork);
	        },
	        py::arg("previous_viscous_power"), py::arg("previous_boundary_power"), py::arg("viscous_power"), py::arg("boundary_power"), py::arg("dt"),
	        "(dissipation, boundary work) from the previous whole step to this one: trapezoid of the powers.");
}

}
