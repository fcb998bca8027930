# SPDX-License-Identifier: GPL-2.0-or-later
"""Would sub-stepping the contact close the 3.1 collision's ledger (issue 21)? A 1D analogue
measured: two elastic bars (N_NODES unit masses each, unit springs) meet head-on at +-1 through a
one-sided penalty spring KC_OVER_KE x stiffer than an element (the paper's P_n = 3 E) between the
facing end nodes, and part again. The net energy error the impact leaves, relative to the initial
kinetic energy, for the leapfrog at dt = factor x its critical step with the contact closed:

- plain: every force once per step (the scheme of the code);
- contact sub-stepped (r-RESPA, symplectic): the element forces kick every step, the contact force
  every dt/k, the nodes drifting between its kicks;
- contact zone sub-stepped (multi-rate, the same impulse scheme with more forces on the fast
  clock): the contact and the ZONE_RADII elements nearest it on each side kick every dt/k, the
  rest every step (a zone of the whole bars is global dt/k);
- global dt/k: every force at the small step (what the sub-stepping would at best reach).

With a dashpot in each element (DAMPINGS: its coefficient, the damping ratio of the top mode; the
step then a factor of the damped critical step), the energy is the kinetic and elastic energy plus
the dashpots' work, booked per kick as impulse . mean velocity (kernels/Ledger.hpp, kickNode): the
element zone then gains little on the plain step until it spans the bars (doc/notes/ledger.md
section 12), which is why FDemMeshStep.substeps puts whole bodies on the fast clock.

The error is the mean of the energy over the last 30 % of the run (the bars apart, the contact open),
less the initial energy: the leapfrog's bounded oscillation of the smooth vibration averages out,
the impact's net error stays. It depends on where in a step the bars first touch, so it is taken
as the root mean square over PHASES initial gaps spread over one step. No YADE, no plugin: numpy only.

    scripts/yade-fdem --python scripts/bench/contact_substeps_1d.py [--quick] [--out DIR]

Writes DIR/contact_substeps_1d.json (default results/bench).
"""
import os

import numpy as np

from fdem import harness

N_NODES = 10
KC_OVER_KE = 3.0
FACTORS = (0.9, 0.7, 0.5, 0.25, 0.125)
SUBSTEPS = (2, 4, 8)
ZONE_RADII = (1, 2, 4)  # elements on each side of the contact on its clock (the zone variant)
ZONE_SUBSTEPS = 4
DAMPINGS = (0.3, 1.0)  # the dashpot variant's coefficients (damping ratio of the top mode)
DAMPED_SUBSTEPS, DAMPED_RADII = 8, (1, 4, 8)
PHASES = 16  # first-contact phases within a step (the error of one impact depends on it)


def springs(n=N_NODES):
    """The left ends i of the element springs (i, i + 1): all but the gap between the bars."""
    return np.array([i for i in range(2 * n - 1) if i != n - 1])


def critical_step(n=N_NODES, kc_over_ke=KC_OVER_KE, damping=0.0):
    """The leapfrog's critical step with the contact closed (unit masses): 2 / omega_max, and with
    the dashpots (damping ratio z = damping omega_max / 2 of the top mode) 2 / omega_max (sqrt(1 +
    z^2) - z)."""
    K = np.zeros((2 * n, 2 * n))
    for i, k in [(i, 1.0) for i in springs(n)] + [(n - 1, kc_over_ke)]:
        K[[i, i + 1], [i, i + 1]] += k
        K[i, i + 1] -= k
        K[i + 1, i] -= k
    w = np.sqrt(np.linalg.eigvalsh(K).max())
    z = damping * w / 2
    return 2 / w * (np.sqrt(1 + z * z) - z)


def initial_state(phases, dt, n=N_NODES):
    """Positions and velocities of `phases` copies (rows) of the bars 0.5 apart, closing at 2: the
    copies' gaps differ by fractions of 2 dt, spreading their first contact over one step."""
    x = np.tile(np.concatenate([np.arange(n), np.arange(n) + n - 0.5]).astype(float), (phases, 1))
    x[:, n:] += (np.arange(phases) / phases * 2 * dt)[:, None]
    v = np.tile(np.concatenate([np.ones(n), -np.ones(n)]), (phases, 1))
    return x, v


def spring_forces(x, a):
    """Nodal forces of the unit springs with left ends a."""
    t = (x[:, a + 1] - x[:, a]) - 1.0
    f = np.zeros_like(x)
    f[:, a] += t  # each index once in a, once in a + 1
    f[:, a + 1] -= t
    return f


def dashpot_forces(v, a, damping):
    """Nodal forces of dashpots `damping` (v_{i+1} - v_i) on the elements with left ends a."""
    rate = damping * (v[:, a + 1] - v[:, a])
    f = np.zeros_like(v)
    f[:, a] += rate
    f[:, a + 1] -= rate
    return f


def impact_error(factor, substeps=1, global_step=False, zone=0, phases=PHASES, n=N_NODES, kc=KC_OVER_KE, damping=0.0):
    """The impact's net energy error / initial kinetic energy, root mean square over `phases`
    first-contact phases (see the module docstring); `zone`: the elements on each side of the
    contact that kick with it every dt/substeps; `damping`: the elements' dashpots, whose work the
    energy includes."""
    dt = factor * critical_step(n, kc, damping) / (substeps if global_step else 1)
    inner = 1 if global_step else substeps
    h = dt / inner
    x, v = initial_state(phases, dt, n)
    a = springs(n)
    near = (a >= n - 1 - zone) & (a <= n - 1 + zone)  # the gap's zone elements on each side
    a_slow, a_fast = a[~near], a[near]
    work = np.zeros(phases)  # the dashpots', booked per kick

    def slow(x, v):
        viscous = dashpot_forces(v, a_slow, damping)
        return spring_forces(x, a_slow) + viscous, viscous

    def fast(x, v):
        pen = np.maximum(x[:, n - 1] - x[:, n], 0.0)
        viscous = dashpot_forces(v, a_fast, damping)
        f = spring_forces(x, a_fast) + viscous
        f[:, n - 1] -= kc * pen
        f[:, n] += kc * pen
        return f, viscous

    def kick(v, weight, forces):
        f, viscous = forces
        after = v + weight * f
        if damping:
            work[:] -= (weight * viscous * (v + after) / 2).sum(1)
        return after

    def energy(x, v):
        ext = (x[:, a + 1] - x[:, a]) - 1.0
        return 0.5 * (v * v).sum(1) + 0.5 * (ext * ext).sum(1) + 0.5 * kc * np.maximum(x[:, n - 1] - x[:, n], 0.0) ** 2 + work

    e0, k0 = energy(x, v), 0.5 * (v[0] @ v[0])
    steps = int((0.9 * n + 20.0) / dt)
    fs, ff, tail = slow(x, v), fast(x, v), np.zeros(phases)
    for step in range(steps):
        v = kick(v, dt / 2, fs)
        for _ in range(inner):
            v = kick(v, h / 2, ff)
            x += h * v
            ff = fast(x, v)
            v = kick(v, h / 2, ff)
        fs = slow(x, v)
        v = kick(v, dt / 2, fs)
        if step > 0.7 * steps:
            tail += energy(x, v)
    if not np.all(x[:, n] > x[:, n - 1]):
        raise RuntimeError(f"factor {factor}, {substeps} substeps: the bars are still in contact at the end")
    err = (tail / (steps - 1 - int(0.7 * steps)) - e0) / k0
    return float(np.sqrt(np.mean(err ** 2)))


def main():
    args = harness.parse_args(harness.parser(__doc__.splitlines()[0], default_out=os.path.join("results", "bench")))
    factors = FACTORS[1:3] if args.quick else FACTORS
    rows, table = [], []
    zones = []
    for f in factors:
        plain = impact_error(f)
        for k in SUBSTEPS:
            sub, glob = impact_error(f, k), impact_error(f, k, global_step=True)
            table.append({"factor": f, "substeps": k, "plain": plain, "contact_substepped": sub, "global": glob})
            rows.append((f"dt = {f:g} dt_crit, k = {k}: plain / contact sub-stepped / global dt/k",
                         f"{plain:.2e} / {sub:.2e} / {glob:.2e}", "", f"|plain| / |sub-stepped| = {abs(plain / sub):.1f}"))
        errs = {r: impact_error(f, ZONE_SUBSTEPS, zone=r) for r in ZONE_RADII}
        zones.append({"factor": f, "substeps": ZONE_SUBSTEPS, "plain": plain, "zone": {str(r): e for r, e in errs.items()}})
        rows.append((f"dt = {f:g} dt_crit, k = {ZONE_SUBSTEPS}: contact zone of " + " / ".join(map(str, ZONE_RADII)) + " elements",
                     " / ".join(f"{e:.2e}" for e in errs.values()), "", f"|plain| / |zone {ZONE_RADII[-1]}| = {abs(plain / errs[ZONE_RADII[-1]]):.1f}"))
    damped = []
    for c in DAMPINGS[-1:] if args.quick else DAMPINGS:
        f, k = 0.7, DAMPED_SUBSTEPS
        plain, glob = impact_error(f, damping=c), impact_error(f, k, global_step=True, damping=c)
        errs = {r: impact_error(f, k, zone=r, damping=c) for r in DAMPED_RADII}
        damped.append({"damping": c, "factor": f, "substeps": k, "plain": plain, "global": glob, "zone": {str(r): e for r, e in errs.items()}})
        rows.append((f"dashpots {c:g}, dt = {f:g} dt_crit, k = {k}: plain / zone of " + " / ".join(map(str, DAMPED_RADII)) + " / global",
                     " / ".join(f"{e:.2e}" for e in (plain, *errs.values(), glob)), "", "the zone gains little until it spans the bars"))
    harness.report("Impact error of a 1D bar collision, the contact (and its zone) sub-stepped", rows)
    path = harness.write_json(os.path.join(args.out, "contact_substeps_1d.json"),
                              {"n_nodes": N_NODES, "kc_over_ke": KC_OVER_KE, "trials": table, "zone_trials": zones,
                               "damped_trials": damped, "command": harness.command_line()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
