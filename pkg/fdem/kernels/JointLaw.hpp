// Traction-separation law of the FDEM cohesive joint (Munjiza, Andrews & White 1999; Munjiza 2004
// ch. 7; Mahabadi et al. 2012; restated in doc/notes/fracture.md section 1 and algorithms.md D),
// at one integration point, with irreversible damage.
//
// Conventions:
//   o: opening (> 0 apart, < 0 interpenetration), s: slip, both per point in the joint's frame;
//   sigma: normal traction (tension > 0), tau: shear traction (sign of s); all per unit length.
//   h0: the joint's reference length. The law's peak separations use it, o_p = 2 h0 f_t / P_f and
//   s_p = 2 h0 c / P_f, so they are constants of the joint (with the current length they would
//   move as the joint stretches, and the forces would miss that derivative; cf. S_d of the contact).
//   Envelope (the notes' law, D from the current o and s):
//     z(D) of Evans & Marathe; D_I = (o - o_p)/o_t, D_II = (|s| - s_p)/s_t (each >= 0), D = hypot;
//     sigma = (P_f/h0) o for o < 0 (no damage in compression: the crack closes);
//     sigma = f_t (2 o/o_p - (o/o_p)^2) z for 0 <= o <= o_p, f_t z beyond;
//     tau = tau_c + tau_f: the cohesive part tau_c = c (2|s|/s_p - (s/s_p)^2) z sign(s) for
//     |s| <= s_p, c z sign(s) beyond (s_p = 2 h0 c / P_f), and the frictional part tau_f below.
//   Softening lengths o_t = o_r - o_p and s_t = s_r - s_p: 'codes' 3 G/f with floors 2 o_p, 2 s_p
//   (dissipates 3 x 0.38631 = 1.159 G in softening), 'exact' G/(I_z f) with I_z the integral of z
//   (dissipates G); f = f_t, c.
//
// Friction (doc/notes/fracture.md section 9). Under compression the joint carries, in parallel
// with the cohesive law, a Coulomb slider: tau_f = k_f (s - s_f), |tau_f| <= mu(z) |sigma_c|, with
// sigma_c = (P_f/h0) min(o, 0) the compression penalty, k_f = P_s/h0 and
// mu(z) = mu + (tan(phi) - mu) z (tan(phi) intact, mu once z = 0). mu and P_s are the contact's
// friction and tangential penalty (JointParams::friction, frictionPenalty): the slider is the
// contact's shear spring spread over the joint, so at breakage the shear traction is the one the
// broken interface carries, mu |sigma_n|, with the same stiffness. Only the cohesion softens: the
// peak c + tan(phi) |sigma_c|, the residual mu |sigma_c|. The slider is a return mapping per
// evaluation (s_f moves only when the cap binds); its stored energy tau_f^2/(2 k_f), its
// dissipation tau_f ds_f >= 0 (JointPointWorks::frictionWork), booked per evaluation as
// dpsi_f + tau_f ds_f (the integral of tau_f ds wherever the cap does not move in it). The cohesive part depends on
// (o, s) only through its own history, so it has a potential on every elastic branch: with the
// slider the law never creates energy (the cycle slip, compress, unslip, release of the former
// law, in which f_s = c - sigma tan(phi) softened with z and returned energy, dissipates here).
//
// Irreversibility. The codes recompute z from the current (o, s), so unloading climbs back up the
// envelope and returns energy that was dissipated. Here each point keeps its largest damage D_max
// and the secant stiffnesses k_n = sigma/o, k_s = tau/s of the last envelope state it reached:
//   - intact (D_max = 0): the envelope with D = 0, a nonlinear elastic law (potential f_t G(o) +
//     c G(s), G the integral of the pre-peak parabola);
//   - loading (D(o, s) > D_max): the envelope; D_max, k_n, k_s are updated to the current state
//     (k capped by the stored k, see below);
//   - elastic (D(o, s) <= D_max, D_max > 0): sigma = k_n o (o >= 0), tau = k_s s, with the
//     compression branch for o < 0. For fixed k this is the gradient of the quadratic potential
//     psi = k_n o^2/2 + k_s s^2/2, so every closed path inside the damaged domain does zero work:
//     unloading to the origin and reloading to where it left the envelope dissipate nothing, and the
//     energy dissipated on the envelope is never returned or dissipated a second time.
// Recoverable energy psi: the intact potential, or the secant energy (k_n o^2 + k_s s^2)/2 once
// damaged (on the envelope with the just-updated k). The dissipation is the work of the tractions
// minus psi (psi includes the slider's energy). On the envelope t = k x componentwise, so the
// cohesive part's rate is -(dk_n o^2 + dk_s s^2)/2: never negative as long as the secants never grow, which the loading branch enforces (a damaged
// component whose envelope secant would exceed its stored one keeps the stored one). Paths with
// o >= 0 on which o and |s| never decrease never meet that cap: there this is the notes' law.
// At the onset of damage psi drops from the parabola's energy to its chord's (mode I: from 2/3 to
// 1/2 of f_t o_p): the area between them, f_t o_p/6, is dissipated then.
//
// Arithmetic: the reciprocals 1/o_p, 1/s_p and 1/k_f once per joint and step (JointLimits), each
// evaluation multiplies by them (the parabola (2 - u) u with u = x/x_p, its integral x u (1 - u/3));
// the damage components divide, so that D is exactly 1 at o_p + o_t and s_p + s_t. (1 - D)^6 by
// multiplications. The work of a step: see jointPointAdvanceAt.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem {

enum class JointSoftening {
	Codes, // o_t = max(3 G_I/f_t, 2 o_p), s_t = max(3 G_II/f_s, 2 s_p)
	Exact, // o_t = G_I/(I_z f_t), s_t = G_II/(I_z f_s): the softening dissipates exactly G
};

template <class R> struct JointParams {
	R              tensileStrength;  // f_t (Pa)
	R              cohesion;         // c (Pa)
	R              frictionAngle;    // phi (radians), in [0, pi/2)
	R              fractureEnergyI;  // G_I (J/m^2)
	R              fractureEnergyII; // G_II (J/m^2)
	R              penalty;          // P_f (Pa): initial stiffness P_f/h0 per unit length
	JointSoftening softening = JointSoftening::Codes;
	// The contact's Coulomb friction mu (>= 0) and tangential penalty P_s (Pa, >= 0) of the two
	// triangles: the slider's residual coefficient and stiffness P_s/h0. P_s = 0: no friction
	// (phi then has no effect either), as the contact with P_s = 0 carries none.
	R friction        = 0;
	R frictionPenalty = 0;
};

namespace detail {
	template <class R> void requirePositive(R value, const char* name)
	{
		if (!(value > 0) || !std::isfinite(double(value))) throw std::invalid_argument(std::string(name) + " must be positive and finite, got " + std::to_string(double(value)));
	}
	template <class R> void requireNonNegative(R value, const char* name)
	{
		if (!(value >= 0) || !std::isfinite(double(value))) throw std::invalid_argument(std::string(name) + " must be non-negative and finite, got " + std::to_string(double(value)));
	}
}

// Throws std::invalid_argument naming the first bad parameter.
template <class R> void validateJointParams(const JointParams<R>& p)
{
	detail::requirePositive(p.tensileStrength, "tensile_strength");
	detail::requirePositive(p.cohesion, "cohesion");
	const R halfPi = R(1.5707963267948966);
	if (!(p.frictionAngle >= 0 && p.frictionAngle < halfPi)) throw std::invalid_argument("friction_angle must lie in [0, pi/2) radians, got " + std::to_string(double(p.frictionAngle)));
	detail::requirePositive(p.fractureEnergyI, "fracture_energy_I");
	detail::requirePositive(p.fractureEnergyII, "fracture_energy_II");
	detail::requirePositive(p.penalty, "penalty");
	detail::requireNonNegative(p.friction, "friction");
	detail::requireNonNegative(p.frictionPenalty, "friction_penalty");
}

template <class R> void validateJointLength(R h0) { detail::requirePositive(h0, "length"); }

// Evans & Marathe (1968) softening fit, Munjiza's book Eq. 7.12, a = 0.63, b = 1.8, c = 6:
//   z(D) = [1 - (a+b-1)/(a+b) exp(D (a + c b)/((a+b)(1-a-b)))] [a (1-D) + b (1-D)^c],
// z(0) = 1, z(1) = 0, z'(0) = 0 (the exponent is chosen for that). Clamped to [0, 1] in D.
namespace evansMarathe {
	constexpr double a = 0.63, b = 1.8, c = 6.0;
	constexpr double amplitude = (a + b - 1) / (a + b);
	constexpr double rate      = (a + c * b) / ((a + b) * (1 - a - b));
	// The integral of z over [0, 1] (30-digit quadrature, tests/test_joint_kernel.py checks it).
	constexpr double integral = 0.386307294743942625;
}

namespace detail {
	// (1 - D)^(c - 1) for the fit's c = 6, by multiplications (pow costs several times as much).
	static_assert(evansMarathe::c == 6.0, "evansMaratheU5 multiplies out (1 - D)^5");
	template <class R> R evansMaratheU5(R u)
	{
		const R u2 = u * u;
		return u2 * u2 * u;
	}
}

template <class R> R evansMaratheZ(R D)
{
	using namespace evansMarathe;
	if (!(D < 1)) return 0;
	if (!(D > 0)) return 1; // the formula's value, exactly: an intact point carries exactly f_t at o_p
	const R u = 1 - D;
	return (1 - R(amplitude) * std::exp(R(rate) * D)) * (R(a) * u + R(b) * (detail::evansMaratheU5<R>(u) * u));
}

template <class R> R evansMaratheDz(R D)
{
	using namespace evansMarathe;
	if (!(D < 1) || D < 0) return 0;
	const R u = 1 - D, ex = std::exp(R(rate) * D), u5 = detail::evansMaratheU5<R>(u);
	return -R(amplitude) * R(rate) * ex * (R(a) * u + R(b) * (u5 * u)) + (1 - R(amplitude) * ex) * (-R(a) - R(c) * R(b) * u5);
}

// The strengths and lengths of the law at opening o (o sets the compression the friction uses).
template <class R> struct JointLimits {
	R shearStrength;    // c, the cohesive part's (the frictional part adds mu(z) |sigma_c|)
	R peakOpening;      // o_p
	R peakSlip;         // s_p = 2 h0 c / P_f
	R softeningOpening; // o_t = o_r - o_p
	R softeningSlip;    // s_t = s_r - s_p
	R stiffness;        // P_f/h0, the compression penalty and initial slope of both parabolas
	R compression;      // |sigma_c| = (P_f/h0) max(-o, 0)
	R frictionStiffness; // k_f = P_s/h0
	R tanFrictionAngle;  // tan(phi)
	// Reciprocals, so that an evaluation multiplies: 1/o_p, 1/s_p, 1/k_f (0 if k_f = 0).
	R invPeakOpening, invPeakSlip, invFrictionStiffness;
};

namespace detail {
	template <class R> R compressionAt(const JointLimits<R>& l, R o) { return o < 0 ? -l.stiffness * o : R(0); }
}

// The limits at opening o from those of the same joint at any opening: only the compression
// depends on o. A joint's limits are computed once per step (jointBaseLimits) and moved to each
// evaluation's opening with this, the same arithmetic as jointLimits.
template <class R> JointLimits<R> jointLimitsAt(JointLimits<R> l, R o)
{
	l.compression = detail::compressionAt<R>(l, o);
	return l;
}

// What a joint's limits are per unit reference length h0: the lengths o_p, s_p grow with h0, the
// stiffnesses fall as 1/h0 (JointLimits). Computed once per law, so that a pass over many joints
// pays one division per joint (jointBaseLimits) instead of nine and a tangent.
template <class R> struct JointLawScales {
	R peakOpening, peakSlip;           // o_p / h0 = 2 f_t / P_f, s_p / h0 = 2 c / P_f
	R invPeakOpening, invPeakSlip;     // h0 / o_p, h0 / s_p
	R softeningOpening, softeningSlip; // o_t, s_t: 'codes' 3 G / f (floored per joint at 2 o_p, 2 s_p), 'exact' G / (I_z f)
	R invFrictionPenalty;              // 1 / P_s (0 without a slider)
	R tanFrictionAngle;                // tan(phi)
};

template <class R> JointLawScales<R> jointLawScales(const JointParams<R>& p)
{
	JointLawScales<R> u;
	u.peakOpening    = 2 * p.tensileStrength / p.penalty;
	u.peakSlip       = 2 * p.cohesion / p.penalty;
	u.invPeakOpening = p.penalty / (2 * p.tensileStrength);
	u.invPeakSlip    = p.penalty / (2 * p.cohesion);
	if (p.softening == JointSoftening::Codes) {
		u.softeningOpening = 3 * p.fractureEnergyI / p.tensileStrength;
		u.softeningSlip    = 3 * p.fractureEnergyII / p.cohesion;
	} else {
		u.softeningOpening = p.fractureEnergyI / (R(evansMarathe::integral) * p.tensileStrength);
		u.softeningSlip    = p.fractureEnergyII / (R(evansMarathe::integral) * p.cohesion);
	}
	u.invFrictionPenalty = p.frictionPenalty > 0 ? 1 / p.frictionPenalty : R(0);
	u.tanFrictionAngle   = std::tan(p.frictionAngle);
	return u;
}

// The limits of joint (p, h0) at zero opening (no compression), u = jointLawScales(p).
template <class R> JointLimits<R> jointBaseLimits(const JointParams<R>& p, const JointLawScales<R>& u, R h0)
{
	using std::max;
	const R        perLength = 1 / h0;
	JointLimits<R> l;
	l.stiffness         = p.penalty * perLength;
	l.compression       = 0;
	l.frictionStiffness = p.frictionPenalty * perLength;
	l.tanFrictionAngle  = u.tanFrictionAngle;
	l.shearStrength     = p.cohesion;
	l.peakOpening       = u.peakOpening * h0;
	l.peakSlip          = u.peakSlip * h0;
	if (p.softening == JointSoftening::Codes) {
		l.softeningOpening = max(u.softeningOpening, 2 * l.peakOpening);
		l.softeningSlip    = max(u.softeningSlip, 2 * l.peakSlip);
	} else {
		l.softeningOpening = u.softeningOpening;
		l.softeningSlip    = u.softeningSlip;
	}
	l.invPeakOpening       = u.invPeakOpening * perLength;
	l.invPeakSlip          = u.invPeakSlip * perLength;
	l.invFrictionStiffness = u.invFrictionPenalty * h0;
	return l;
}

template <class R> JointLimits<R> jointBaseLimits(const JointParams<R>& p, R h0) { return jointBaseLimits<R>(p, jointLawScales<R>(p), h0); }

template <class R> JointLimits<R> jointLimits(const JointParams<R>& p, R h0, R o) { return jointLimitsAt<R>(jointBaseLimits<R>(p, h0), o); }

// Which part of the law an evaluation is on.
enum class JointBranch {
	Intact,  // never damaged: the envelope at D = 0
	Loading, // on the envelope with growing damage
	Elastic, // inside the damaged domain: the secant
	Failed,  // D_max >= 1: no tension or shear left, only the compression penalty
};

// History of one integration point: what the law reads, all a scene without the energy ledger
// keeps. The point has failed (no tension or shear left) once D_max >= 1.
template <class R> struct JointPointState {
	R maxDamage    = 0; // largest D reached (irreversible)
	R normalSecant = 0; // k_n = sigma/o of the last envelope state (Pa/m)
	R shearSecant  = 0; // k_s = tau/s of the last envelope state (Pa/m)
	R opening = 0, slip = 0; // the last separation, where the next step's straight path starts
	R frictionSlip = 0; // the slider's slip s_f
	bool failed() const { return maxDamage >= 1; }
};

// What the works of jointPointAdvance need on top of the history (a scene with the energy ledger):
// the last tractions, and the work of the tractions so far (J/m^2) with the slider's dissipation
// (part of work). Apart from the state, so that a scene without the ledger holds none of it.
template <class R> struct JointPointWorks {
	R normalStress = 0, shearStress = 0, frictionStress = 0; // tau_f is part of shearStress
	R work = 0, frictionWork = 0;
};

// No default values: the law sets every field of each evaluation's response (zeroing it first cost
// 6 % of the joint's step); JointPointResponse<R> {} is all zeros.
template <class R> struct JointPointResponse {
	R           sigma, tau;     // tau = cohesiveShear + frictionStress
	R           cohesiveShear;  // tau_c
	R           frictionStress; // tau_f
	R           frictionSlip;   // s_f after this evaluation
	R           frictionLimit;  // mu(z) |sigma_c|
	R           damage;         // D of the current (o, s) on the envelope
	R           maxDamage;      // D_max after this evaluation
	R           z;              // softening factor in effect (of D_max)
	R           normalSecant, shearSecant; // k_n, k_s after this evaluation
	R           storedEnergy; // recoverable energy psi per unit length (the slider's included)
	JointBranch branch;
};

namespace detail {
	// The pre-peak parabola g(x) = 2 x/x_p - (x/x_p)^2 (x in [0, x_p]), 1 beyond, its secant ratio
	// g(x)/x (finite at 0: 2/x_p) and its integral G(x) = x^2/x_p - x^3/(3 x_p^2) over [0, x] for
	// x <= x_p; ixp = 1/x_p.
	constexpr double third = 1.0 / 3;
	template <class R> R parabola(R x, R xp, R ixp)
	{
		const R u = x * ixp;
		return x < xp ? (2 - u) * u : R(1);
	}
	template <class R> R parabolaSecant(R x, R xp, R ixp) { return x < xp ? (2 - x * ixp) * ixp : 1 / x; }
	template <class R> R parabolaIntegral(R x, R ixp)
	{
		const R u = x * ixp;
		return x * u * (1 - u * R(third));
	}

	template <class R> R envelopeDamage(const JointLimits<R>& l, R o, R s)
	{
		using std::abs;
		// Divided, not multiplied by reciprocals: D is exactly 1 at o_p + o_t and s_p + s_t, where the
		// point fails; only past a peak (an intact point pays no division).
		const R dI  = o > l.peakOpening ? (o - l.peakOpening) / l.softeningOpening : R(0);
		const R dII = abs(s) > l.peakSlip ? (abs(s) - l.peakSlip) / l.softeningSlip : R(0);
		if (dII == 0) return dI; // hypot's value exactly (an intact point: both 0), without its cost
		if (dI == 0) return dII;
		return std::hypot(dI, dII);
	}

	// The cohesive part's energy (the slider's excluded): intact, the envelope's potential; damaged,
	// the secants' (k_n, k_s), with the compression penalty's for o < 0.
	template <class R> R intactEnergy(const JointParams<R>& p, const JointLimits<R>& l, R o, R s)
	{
		using std::abs;
		using std::max;
		return (o < 0 ? l.stiffness * o * o / 2 : R(0)) + p.tensileStrength * detail::parabolaIntegral<R>(max(o, R(0)), l.invPeakOpening)
		        + l.shearStrength * detail::parabolaIntegral<R>(abs(s), l.invPeakSlip);
	}
	template <class R> R secantEnergy(const JointLimits<R>& l, R kn, R ks, R o, R s)
	{
		using std::max;
		const R oT = max(o, R(0));
		return (o < 0 ? l.stiffness * o * o / 2 : R(0)) + (kn * oT * oT + ks * s * s) / 2;
	}

	// The normal traction and the cohesive shear part (tau holds tau_c), with their energy; `l` the
	// joint's base limits. full = false (an evaluation whose response only the next one of the same
	// step reads: a Simpson midpoint, a leg's end) leaves out what that one does not read: the stored
	// energy, an intact point's secants (read only once damaged; the step's last evaluation sets
	// them) and a damaged point's z in tension (read only by the slider's cap, 0 there).
	template <bool full, class R> JointPointResponse<R> cohesiveTraction(const JointParams<R>& p, const JointLimits<R>& l, const JointPointState<R>& state, R o, R s)
	{
		using std::abs;
		using std::max;
		JointPointResponse<R> r;
		r.storedEnergy        = 0; // full = false: not computed
		r.damage              = detail::envelopeDamage<R>(l, o, s);
		const R sigmaComp     = o < 0 ? l.stiffness * o : R(0);
		const R oT            = max(o, R(0)), sAbs = abs(s);
		const R sign          = s < 0 ? R(-1) : R(1);
		const bool onEnvelope = r.damage > state.maxDamage || state.maxDamage == 0;
		if (onEnvelope) {
			r.maxDamage = r.damage;
			r.z         = evansMaratheZ<R>(r.damage);
			r.sigma     = o < 0 ? sigmaComp : p.tensileStrength * r.z * detail::parabola<R>(o, l.peakOpening, l.invPeakOpening);
			r.tau       = sign * l.shearStrength * r.z * detail::parabola<R>(sAbs, l.peakSlip, l.invPeakSlip);
			if (r.damage == 0) { // intact (then state.maxDamage == 0: no cap below)
				r.branch       = JointBranch::Intact;
				r.normalSecant = r.shearSecant = 0; // full = false: not computed
				if (full) {
					r.normalSecant = p.tensileStrength * r.z * detail::parabolaSecant<R>(oT, l.peakOpening, l.invPeakOpening);
					r.shearSecant  = l.shearStrength * r.z * detail::parabolaSecant<R>(sAbs, l.peakSlip, l.invPeakSlip);
					r.storedEnergy = detail::intactEnergy<R>(p, l, o, s);
				}
				return r;
			}
			r.normalSecant = p.tensileStrength * r.z * detail::parabolaSecant<R>(oT, l.peakOpening, l.invPeakOpening);
			r.shearSecant  = l.shearStrength * r.z * detail::parabolaSecant<R>(sAbs, l.peakSlip, l.invPeakSlip);
			// A damaged point's secants never grow: a component that shrinks while the other drives the
			// damage (slip falling back at the shear plateau while the joint opens) unloads along its old
			// secant instead of keeping the plateau traction, which would return more than it stored.
			if (state.maxDamage > 0) {
				if (state.normalSecant < r.normalSecant) {
					r.normalSecant = state.normalSecant;
					if (o >= 0) r.sigma = r.normalSecant * o;
				}
				if (state.shearSecant < r.shearSecant) {
					r.shearSecant = state.shearSecant;
					r.tau         = r.shearSecant * s;
				}
			}
			r.branch = r.damage >= 1 ? JointBranch::Failed : JointBranch::Loading;
			if (full) r.storedEnergy = detail::secantEnergy<R>(l, r.normalSecant, r.shearSecant, o, s);
			return r;
		}
		r.maxDamage    = state.maxDamage;
		r.z            = full || (o < 0 && l.frictionStiffness > 0) ? evansMaratheZ<R>(state.maxDamage) : R(1);
		r.normalSecant = state.normalSecant;
		r.shearSecant  = state.shearSecant;
		r.sigma        = o < 0 ? sigmaComp : state.normalSecant * o;
		r.tau          = state.shearSecant * s;
		if (full) r.storedEnergy = detail::secantEnergy<R>(l, state.normalSecant, state.shearSecant, o, s);
		r.branch = state.failed() ? JointBranch::Failed : JointBranch::Elastic;
		return r;
	}
}

// The friction coefficient of a point whose cohesion is at z: tan(phi) intact, mu at z = 0.
template <class R> R jointFrictionCoefficient(const JointParams<R>& p, const JointLimits<R>& l, R z) { return p.friction + (l.tanFrictionAngle - p.friction) * z; }

namespace detail {
	// Adds the slider to r, the cohesive part at (o, s) (cohesiveTraction's, `full` the same).
	template <bool full, class R> void addSlider(const JointParams<R>& p, const JointLimits<R>& l, const JointPointState<R>& state, R o, R s, JointPointResponse<R>& r)
	{
		using std::abs;
		r.cohesiveShear         = r.tau;
		r.frictionSlip          = s;
		r.frictionStress        = 0;
		r.frictionLimit         = 0;
		const R k               = l.frictionStiffness;
		if (!(k > 0)) return;
		// Return mapping of the slider from its committed slip: s_f moves only when the cap binds, so an
		// elastic evaluation keeps it bit for bit (no rounding dissipation). In tension the cap is 0
		// (skipping the tangent of the coefficient: a few % of the joints' step).
		const R compression = compressionAt<R>(l, o);
		if (compression > 0) r.frictionLimit = jointFrictionCoefficient<R>(p, l, r.z) * compression;
		const R trial = k * (s - state.frictionSlip);
		if (abs(trial) > r.frictionLimit) {
			r.frictionStress = trial > 0 ? r.frictionLimit : -r.frictionLimit;
			r.frictionSlip   = s - r.frictionStress * l.invFrictionStiffness;
		} else {
			r.frictionStress = trial;
			r.frictionSlip   = state.frictionSlip;
		}
		r.tau += r.frictionStress;
		if (full) r.storedEnergy += r.frictionStress * r.frictionStress * l.invFrictionStiffness / 2;
	}

	// jointTractionAt, with cohesiveTraction's `full`.
	template <bool full, class R> JointPointResponse<R> tractionAt(const JointParams<R>& p, const JointLimits<R>& l, const JointPointState<R>& state, R o, R s)
	{
		JointPointResponse<R> r = cohesiveTraction<full, R>(p, l, state, o, s);
		addSlider<full, R>(p, l, state, o, s, r);
		return r;
	}
}

// The law at (o, s) for a point with history `state`, without changing it; `base` the joint's
// jointBaseLimits.
template <class R> JointPointResponse<R> jointTractionAt(const JointParams<R>& p, const JointLimits<R>& base, const JointPointState<R>& state, R o, R s)
{
	return detail::tractionAt<true, R>(p, base, state, o, s);
}

template <class R> JointPointResponse<R> jointTraction(const JointParams<R>& p, R h0, const JointPointState<R>& state, R o, R s)
{
	return jointTractionAt<R>(p, jointBaseLimits<R>(p, h0), state, o, s);
}

namespace detail {
	// The history after evaluation r at (o, s); energy: the tractions the next works start from too.
	template <bool energy, class R> void commit(JointPointState<R>& st, JointPointWorks<R>* wk, const JointPointResponse<R>& r, R o, R s)
	{
		st.maxDamage    = r.maxDamage;
		st.normalSecant = r.normalSecant;
		st.shearSecant  = r.shearSecant;
		st.opening      = o;
		st.slip         = s;
		st.frictionSlip = r.frictionSlip;
		if (!energy) return;
		wk->normalStress   = r.sigma;
		wk->shearStress    = r.tau;
		wk->frictionStress = r.frictionStress;
	}

	// The slider's work from the committed state to r, stored energy change plus dissipation
	// tau_f ds_f (exact for the return mapping: the elastic part is the trapezoid of a linear
	// spring); adds the dissipation to wk.frictionWork. Call before commit.
	template <class R> R frictionWorkStep(const JointPointState<R>& st, JointPointWorks<R>& wk, const JointPointResponse<R>& r, const JointLimits<R>& l)
	{
		if (!(l.frictionStiffness > 0)) return 0;
		const R dissipated = r.frictionStress * (r.frictionSlip - st.frictionSlip);
		wk.frictionWork += dissipated;
		return (r.frictionStress * r.frictionStress - wk.frictionStress * wk.frictionStress) * l.invFrictionStiffness / 2 + dissipated;
	}

	// Whether the law is a potential's gradient on the whole leg from the committed (o, s) to (o1, s1)
	// with midpoint (om, sm), so that its work there is the potential's difference: both ends inside
	// the peaks (envelope damage 0, hence on the whole segment: no damage growth, the intact envelope
	// or the secants throughout, whose potential is C1 across o = 0 and s = 0), and a slider that
	// takes the same slip with the midpoint as without: one that the midpoint does not move, or one in
	// tension at both ends (its cap 0 along the leg: it follows s and carries nothing).
	template <class R> bool potentialLeg(const JointParams<R>& p, const JointLimits<R>& l, const JointPointState<R>& st, R o1, R s1, R om, R sm)
	{
		using std::abs;
		if (!(st.opening <= l.peakOpening && abs(st.slip) <= l.peakSlip && o1 <= l.peakOpening && abs(s1) <= l.peakSlip)) return false;
		const R k = l.frictionStiffness, compression = compressionAt<R>(l, om);
		if (!(k > 0)) return true;
		if (!(compression > 0)) return !(st.opening < 0) && !(o1 < 0);
		const R z = st.maxDamage == 0 ? R(1) : evansMaratheZ<R>(st.maxDamage); // the law's z at the midpoint
		return !(abs(k * (sm - st.frictionSlip)) > jointFrictionCoefficient<R>(p, l, z) * compression);
	}

	// The cohesive energy of st's law at (o, s) inside the peaks.
	template <class R> R insideEnergy(const JointParams<R>& p, const JointLimits<R>& l, const JointPointState<R>& st, R o, R s)
	{
		return st.maxDamage == 0 ? intactEnergy<R>(p, l, o, s) : secantEnergy<R>(l, st.normalSecant, st.shearSecant, o, s);
	}

	// One leg of jointPointAdvance, from the committed (o, s) to (o1, s1); full: the response at
	// (o1, s1) complete (the step's last leg), see cohesiveTraction. simpson: always the two
	// evaluations (the reference for the potential legs' single one). energy: the works wk advanced
	// too; without (wk null), nothing else changes.
	template <bool full, bool energy, class R> JointPointResponse<R> advanceLeg(const JointParams<R>& p, const JointLimits<R>& l, JointPointState<R>& st, JointPointWorks<R>* wk, R o1, R s1, bool simpson)
	{
		// Simpson integrates sigma and tau_c; the slider's work is booked per return mapping.
		const R o0 = st.opening, s0 = st.slip;
		const R om = (o0 + o1) / 2, sm = (s0 + s1) / 2;
		if (!simpson && potentialLeg<R>(p, l, st, o1, s1, om, sm)) {
			// Simpson is exact there: its midpoint changes nothing the end reads (the slider's cap does
			// not bind at it), so the end alone gives the same tractions and state, and the work the
			// same to rounding (the potential's difference; the slider's energy telescopes).
			JointPointResponse<R> end = cohesiveTraction<full || energy, R>(p, l, st, o1, s1); // its stored energy: insideEnergy's
			if (!energy) {
				addSlider<full, R>(p, l, st, o1, s1, end);
				commit<false, R>(st, wk, end, o1, s1);
				return end;
			}
			const R work = end.storedEnergy - insideEnergy<R>(p, l, st, o0, s0);
			addSlider<full, R>(p, l, st, o1, s1, end);
			const R friction = frictionWorkStep<R>(st, *wk, end, l);
			commit<true, R>(st, wk, end, o1, s1);
			wk->work += work + friction;
			return end;
		}
		const R sigma0 = energy ? wk->normalStress : R(0), tau0 = energy ? wk->shearStress - wk->frictionStress : R(0);
		const JointPointResponse<R> mid = tractionAt<false, R>(p, l, st, om, sm);
		R                           friction = energy ? frictionWorkStep<R>(st, *wk, mid, l) : R(0);
		commit<energy, R>(st, wk, mid, om, sm);
		const JointPointResponse<R> end = tractionAt<full, R>(p, l, st, o1, s1);
		if (!energy) {
			commit<false, R>(st, wk, end, o1, s1);
			return end;
		}
		friction += frictionWorkStep<R>(st, *wk, end, l);
		commit<true, R>(st, wk, end, o1, s1);
		wk->work += ((o1 - o0) * (sigma0 + 4 * mid.sigma + end.sigma) + (s1 - s0) * (tau0 + 4 * mid.cohesiveShear + end.cohesiveShear)) / 6 + friction;
		return end;
	}
}

namespace detail {
	// The step of an intact point whose segment crosses neither o = 0 nor s = 0 and is a potential
	// leg (potentialLeg; then it crosses no peak either): advanceLeg's single evaluation with what an
	// intact point's law knows, D = 0 and z = 1, the same arithmetic without the envelope's damage and
	// z (the common step of a joint before its peak). False, st unchanged, for any other step.
	// energy = false (wk null): no stored energy (0) and no works.
	template <bool energy, class R> bool intactPotentialAdvance(const JointParams<R>& p, const JointLimits<R>& l, JointPointState<R>& st, JointPointWorks<R>* wk, R o1, R s1, JointPointResponse<R>& r)
	{
		using std::abs;
		using std::max;
		const R o0 = st.opening, s0 = st.slip;
		if (!(st.maxDamage == 0) || o0 * o1 < 0 || s0 * s1 < 0) return false;
		if (!potentialLeg<R>(p, l, st, o1, s1, (o0 + o1) / 2, (s0 + s1) / 2)) return false;
		const R oT = max(o1, R(0)), sAbs = abs(s1);
		r.damage = r.maxDamage = 0;
		r.z            = 1;
		r.sigma        = o1 < 0 ? l.stiffness * o1 : p.tensileStrength * parabola<R>(o1, l.peakOpening, l.invPeakOpening);
		r.tau          = (s1 < 0 ? -l.shearStrength : l.shearStrength) * parabola<R>(sAbs, l.peakSlip, l.invPeakSlip);
		r.normalSecant = p.tensileStrength * parabolaSecant<R>(oT, l.peakOpening, l.invPeakOpening);
		r.shearSecant  = l.shearStrength * parabolaSecant<R>(sAbs, l.peakSlip, l.invPeakSlip);
		r.branch       = JointBranch::Intact;
		if (!energy) {
			r.storedEnergy = 0;
			addSlider<false, R>(p, l, st, o1, s1, r);
			commit<false, R>(st, wk, r, o1, s1);
			return true;
		}
		r.storedEnergy = intactEnergy<R>(p, l, o1, s1);
		const R work   = r.storedEnergy - intactEnergy<R>(p, l, o0, s0);
		addSlider<true, R>(p, l, st, o1, s1, r);
		const R friction = frictionWorkStep<R>(st, *wk, r, l);
		commit<true, R>(st, wk, r, o1, s1);
		wk->work += work + friction;
		return true;
	}
}

// Moves the point along the straight segment from its last (o, s) to the new one and commits the
// history. The work of the tractions is Simpson's rule with the law evaluated (and committed) at
// each midpoint first, on legs split where the segment crosses o = 0, o = o_p, s = 0 or |s| = s_p
// (s_p of the tension side): there the elastic branches change their polynomial, and between these
// points they are polynomials of degree <= 2 along the leg, which Simpson integrates exactly. So an
// elastic cycle adds zero work to rounding; on the envelope the error is O(step^5) per leg.
// A leg on which the law is a potential's gradient (both ends inside the peaks, the slider's cap not
// binding at the midpoint or 0 on the whole leg: potentialLeg) takes one evaluation, at its end, and its work is the
// potential's difference, what Simpson gives there to rounding (simpson = true: two evaluations on
// every leg, the reference the tests compare with).
// Dissipated energy so far: wk.work - response.storedEnergy. `l`: the joint's jointBaseLimits.
// energy = false (a scene that keeps no energy ledger; wk null): the same tractions and history, bit
// for bit, without the works and with storedEnergy left out (0) where it would be computed for them
// alone.
template <class R, bool energy> JointPointResponse<R> jointPointAdvanceAt(const JointParams<R>& p, const JointLimits<R>& l, JointPointState<R>& st, JointPointWorks<R>* wk, R o, R s, bool simpson = false)
{
	JointPointResponse<R> r;
	if (!simpson && detail::intactPotentialAdvance<energy, R>(p, l, st, wk, o, s, r)) return r;
	const R              o0 = st.opening, s0 = st.slip;
	std::array<R, 6>     cut;
	int                  n = 0;
	auto crossing = [&](R a, R b, R level) {
		if ((a - level) * (b - level) < 0) cut[n++] = (level - a) / (b - a);
	};
	crossing(o0, o, R(0));
	crossing(o0, o, l.peakOpening);
	crossing(s0, s, R(0));
	crossing(s0, s, l.peakSlip);
	crossing(s0, s, -l.peakSlip);
	for (int i = 1; i < n; ++i) // at most 5 (std::sort, inlined, warns of array bounds it cannot see)
		for (int k = i; k > 0 && cut[k] < cut[k - 1]; --k)
			std::swap(cut[k], cut[k - 1]);
	for (int i = 0; i < n; ++i)
		detail::advanceLeg<false, energy, R>(p, l, st, wk, o0 + cut[i] * (o - o0), s0 + cut[i] * (s - s0), simpson);
	return detail::advanceLeg<true, energy, R>(p, l, st, wk, o, s, simpson);
}

template <class R> JointPointResponse<R> jointPointAdvance(const JointParams<R>& p, R h0, JointPointState<R>& st, JointPointWorks<R>& wk, R o, R s, bool simpson = false)
{
	return jointPointAdvanceAt<R, true>(p, jointBaseLimits<R>(p, h0), st, &wk, o, s, simpson);
}

// A point's works restarted at its history st (a scene that keeps the ledger again, or starts to):
// the tractions the next step's works start from, the law at st's last separation (to rounding
// those of the step that committed st); the works so far stay.
template <class R> void restartPointWorks(const JointParams<R>& p, const JointLimits<R>& base, const JointPointState<R>& st, JointPointWorks<R>& wk)
{
	const JointPointResponse<R> r = jointTractionAt<R>(p, base, st, st.opening, st.slip);
	wk.normalStress               = r.sigma;
	wk.shearStress                = r.tau;
	wk.frictionStress             = r.frictionStress;
}

} // namespace fdem
