// Constant-strain triangle with the finite-strain law of Cai et al. (2023), Eq. 8:
//   sigma = lambda/2 (J - 1/J) I + mu/J (B - I) + eta D,
// with F the deformation gradient, B = F F^T (the paper's Eq. 9 is a typo for this),
// J = det F and D the rate of deformation. The elastic part is hyperelastic with energy
//   W = mu/2 (tr B - 2 - 2 ln J) + lambda/4 (J^2 - 1 - 2 ln J)   per unit reference area,
// so the nodal forces below are exactly -d(A0 W)/dx (doc/notes/algorithms.md, part C).
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "kernels/Types.hpp"
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <limits>

namespace fdem {

template <class R> struct Lame {
	R lambda;
	R mu;
};

// Lame constants of the 2x2 model: plane strain by default; plane stress replaces lambda by
// lambda* = 2 lambda mu / (lambda + 2 mu) = E nu / (1 - nu^2) (exact at small strain).
template <class R> Lame<R> lameConstants(R young, R poisson, bool planeStress)
{
	const R mu     = young / (2 * (1 + poisson));
	const R lambda = young * poisson / ((1 + poisson) * (1 - 2 * poisson));
	if (planeStress) return { 2 * lambda * mu / (lambda + 2 * mu), mu };
	return { lambda, mu };
}

// What the law needs of the reference configuration.
template <class R> struct CstReference {
	Mat2<R> Dm;    // reference edge matrix [X1 - X0, X2 - X0]
	Mat2<R> invDm; // its inverse
	R       area;  // reference area A0 (positive for a valid counter-clockwise triangle)
};

// Reference data of triangle X. The area is signed: the caller rejects area <= 0 (inverted or
// degenerate) before calling anything else, since invDm is then meaningless.
template <class R> CstReference<R> cstReference(const Tri2<R>& X)
{
	Mat2<R> Dm;
	Dm.col(0) = X[1] - X[0];
	Dm.col(1) = X[2] - X[0];
	const R twoA = Dm.determinant();
	CstReference<R> ref;
	ref.Dm    = Dm;
	ref.area  = twoA / 2;
	ref.invDm = (twoA != 0) ? Mat2<R>(Dm.inverse()) : Mat2<R>::Zero();
	return ref;
}

template <class R> struct CstResponse {
	Mat2<R> F;             // deformation gradient
	R       J;             // det F = A / A0
	Mat2<R> sigma;         // Cauchy stress, elastic + viscous
	Mat2<R> sigmaViscous;  // the eta D part alone
	R       strainEnergy;  // A0 W (J per metre of thickness)
	R       viscousPower;  // A eta D:D >= 0, the rate of viscous dissipation
	Tri2<R> force;         // nodal forces, f_i = sigma n_i / 2 (n_i: outward normal x length of the edge opposite i)
	Tri2<R> viscousForce;  // the eta D part of force
};

namespace detail {
	// j - ln(1 + j), accurate also for small j (the direct form loses all digits as j -> 0).
	template <class R> R jMinusLog1p(R j)
	{
		using std::abs;
		using std::log1p;
		if (abs(j) > R(1e-3)) return j - log1p(j);
		// j^2/2 - j^3/3 + ... + j^8/8: the first dropped term is below 1e-18 of the sum. Written out
		// (GCC at -O2 kept the loop, with a conversion of k per term); the terms are summed in order.
		const R p2 = j * j, p3 = p2 * j, p4 = p3 * j, p5 = p4 * j, p6 = p5 * j, p7 = p6 * j, p8 = p7 * j;
		return p2 / 2 + -p3 / 3 + p4 / 4 + -p5 / 5 + p6 / 6 + -p7 / 7 + p8 / 8;
	}
}

// Response of one triangle with current nodes x and nodal velocities v. J <= 0 (an inverted
// element) gives non-finite energy: the caller checks J first.
template <class R> CstResponse<R> cstRespond(const CstReference<R>& ref, const Lame<R>& lame, R eta, const Tri2<R>& x, const Tri2<R>& v)
{
	CstResponse<R> out;
	Mat2<R>        Ds, Dv;
	Ds.col(0) = x[1] - x[0];
	Ds.col(1) = x[2] - x[0];
	Dv.col(0) = v[1] - v[0];
	Dv.col(1) = v[2] - v[0];
	// Everything in terms of the displacement gradient H = F - I and j = J - 1, so that small strains
	// keep their relative accuracy (B - I and J - 1/J computed from F lose it to cancellation).
	const Mat2<R> H = (Ds - ref.Dm) * ref.invDm;
	const Mat2<R> I = Mat2<R>::Identity();
	out.F           = I + H;
	const R j       = H.trace() + H.determinant();
	out.J           = 1 + j;
	const R       J = out.J;
	const Mat2<R> BminusI = H + H.transpose() + H * H.transpose();

	const Mat2<R> L = Dv * Ds.inverse(); // velocity gradient in the current configuration
	const Mat2<R> D = (L + L.transpose()) / 2;
	out.sigmaViscous = eta * D;
	out.sigma        = lame.lambda / 2 * (j * (2 + j) / J) * I + lame.mu / J * BminusI + out.sigmaViscous;

	// W = mu/2 (tr B - 2 - 2 ln J) + lambda/4 (J^2 - 1 - 2 ln J), rewritten without cancellation:
	// tr B - 2 - 2 ln J = (H00 - H11)^2 + (H01 + H10)^2 + 2 g(j) and J^2 - 1 - 2 ln J = j^2 + 2 g(j).
	const R g        = detail::jMinusLog1p<R>(j);
	const R shear    = (H(0, 0) - H(1, 1)) * (H(0, 0) - H(1, 1)) + (H(0, 1) + H(1, 0)) * (H(0, 1) + H(1, 0));
	out.strainEnergy = ref.area * (lame.mu / 2 * (shear + 2 * g) + lame.lambda / 4 * (j * j + 2 * g));
	const R area     = J * ref.area;
	out.viscousPower = area * eta * (D.array() * D.array()).sum();

#pragma GCC unroll 3 // its arrays in registers (kernels/Joint.hpp's note)
	for (int i = 0; i < 3; ++i) {
		const Vec2<R>& xj = x[(i + 1) % 3];
		const Vec2<R>& xk = x[(i + 2) % 3];
		const Vec2<R>  n(xk.y() - xj.y(), xj.x() - xk.x());
		out.force[i]        = out.sigma * n / 2;
		out.viscousForce[i] = out.sigmaViscous * n / 2;
	}
	return out;
}

// Critical (stability) time step of central differences for one element with lumped nodal
// masses rho A0/3, linearised about the reference configuration. With omega^2 the largest
// eigenvalue of M^-1 K and gamma the largest of M^-1 C (C: the viscous term eta D), the damped
// limit is dt = 2/omega (sqrt(1 + xi^2) - xi), xi = gamma/(2 omega): velocity-lagged viscosity
// shortens the step. By Irons' element-eigenvalue bound the minimum over elements is a safe
// step for the assembled mesh. `free` flags the element's DOFs (x0, y0, x1, y1, x2, y2) that the
// integrator moves: prescribed ones drop out (their rows and columns are zeroed, leaving the
// principal submatrices), and an element with none free sets no limit (+infinity).
template <class R> R cstCriticalTimeStep(const Tri2<R>& X, const Lame<R>& lame, R eta, R density, const std::array<bool, 6>& free)
{
	using Mat36 = Eigen::Matrix<R, 3, 6>;
	using Mat6  = Eigen::Matrix<R, 6, 6>;
	using Mat3  = Eigen::Matrix<R, 3, 3>;
	const R area = twiceSignedArea<R>(X[0], X[1], X[2]) / 2;
	Mat36   B    = Mat36::Zero();
	for (int i = 0; i < 3; ++i) {
		const Vec2<R>& xj = X[(i + 1) % 3];
		const Vec2<R>& xk = X[(i + 2) % 3];
		const Vec2<R>  gradN(-(xk.y() - xj.y()) / (2 * area), -(xj.x() - xk.x()) / (2 * area));
		B(0, 2 * i)     = gradN.x();
		B(1, 2 * i + 1) = gradN.y();
		B(2, 2 * i)     = gradN.y();
		B(2, 2 * i + 1) = gradN.x();
	}
	Mat3 elastic;
	elastic << lame.lambda + 2 * lame.mu, lame.lambda, 0, lame.lambda, lame.lambda + 2 * lame.mu, 0, 0, 0, lame.mu;
	const Mat3 viscous   = Eigen::Matrix<R, 3, 1>(eta, eta, eta / 2).asDiagonal();
	const R    nodalMass = density * area / 3;
	Mat6       K         = area * B.transpose() * elastic * B / nodalMass;
	Mat6       C         = area * B.transpose() * viscous * B / nodalMass;
	bool       anyFree   = false;
	for (int d = 0; d < 6; ++d) {
		anyFree = anyFree || free[d];
		if (free[d]) continue;
		K.row(d).setZero();
		K.col(d).setZero();
		C.row(d).setZero();
		C.col(d).setZero();
	}
	if (!anyFree) return std::numeric_limits<R>::infinity();
	using std::sqrt;
	const R omega = sqrt(Eigen::SelfAdjointEigenSolver<Mat6>(K, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
	const R gamma = Eigen::SelfAdjointEigenSolver<Mat6>(C, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
	const R xi    = gamma / (2 * omega);
	return 2 / omega * (sqrt(1 + xi * xi) - xi);
}

template <class R> R cstCriticalTimeStep(const Tri2<R>& X, const Lame<R>& lame, R eta, R density)
{
	return cstCriticalTimeStep<R>(X, lame, eta, density, { true, true, true, true, true, true });
}

} // namespace fdem
