# SPDX-License-Identifier: GPL-2.0-or-later
"""The bounded Vaiont scene's contact stiffness against fdem.time_steps()'s contact bound: run it at
dt for a simulated time, then the exact critical step of the linearised normal contact stiffness of
its real pairs (fdem._contact_modes) and the nodes its stiffest mode sits on.

    scripts/yade-fdem --python scripts/bench/contact_modes.py [--quick] [--out DIR] [--dt S] [--rock-friction MU]

--dt: the step [s] (default the case's, capped by fdem.capped_dt), run with FDemMeshStep's check
off for DURATION s (--quick: a third); --rock-friction: the rocks' Coulomb coefficient (default the
case's 0.15; the base keeps its 0.20). Printed: the ledger drift (total + dissipated - boundary work,
largest over the run) against the run's energy scale (as scripts/bench/mesh_bounds.py), the bound,
the linearised step. Writes DIR/contact_modes.json (default results/bench).
"""
import math
import os
import time

import numpy as np

import fdem
from fdem import harness
from fdem._contact_modes import linearised_contact_step
from fdem.cases import vaiont

DURATION = 0.12
SAMPLES = 30


def main():
    from yade import O
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--dt", type=float, help="time step [s] (default the case's, capped)")
    p.add_argument("--rock-friction", type=float, help="the rocks' friction coefficient (default the case's)")
    args = harness.parse_args(p)
    if args.dt is not None and not args.dt > 0:
        raise SystemExit(f"--dt {args.dt}: must be > 0")
    t0 = time.perf_counter()
    if args.rock_friction is not None:
        vaiont.MU_ROCK = args.rock_friction  # read by build(); the base's friction is its own
    scene = vaiont.build(bounds=True)
    steps_bounds = fdem.time_steps()
    fdem.engine("mesh_step").checkTimeStep = False
    O.dt = scene.dt if args.dt is None else args.dt
    steps = math.ceil(DURATION / (3 if args.quick else 1) / O.dt)
    ledger, scale, g0 = [], [0.0], [None]

    def sample():
        e = fdem.energy()
        if g0[0] is None:
            g0[0] = e["gravity"]
        ledger.append((O.time, e["total"] + e["dissipated"] - e["boundary_work"]))
        scale[0] = max(scale[0], e["kinetic"] + e["strain"] + e["contact"] + abs(e["boundary_work"]) + abs(e["gravity"] - g0[0]))

    fdem.run(1)
    sample()
    fdem.run(steps - 1, max(1, steps // SAMPLES), sample)
    drift = np.abs(np.array([v for _, v in ledger]) - ledger[0][1])
    modes = linearised_contact_step()
    out = {"dt": O.dt, "steps": steps, "simulated_s": steps * O.dt, "rock_friction": vaiont.MU_ROCK,
           "critical_contact": steps_bounds["critical_contact"], "critical_elements": steps_bounds["critical_elements"],
           "drift_max_J": float(drift.max()), "energy_scale_J": scale[0], "drift_rel": float(drift.max() / scale[0]),
           "drift_J": [(t, float(d)) for (t, _), d in zip(ledger, drift)], "linearised": modes,
           "wall_s": time.perf_counter() - t0}
    print(harness.markdown_table(["quantity", "value"], [
        ["dt [s], steps, simulated [s]", f"{O.dt:.4g}, {steps}, {steps * O.dt:.3g}"],
        ["rock friction", f"{vaiont.MU_ROCK:g}"],
        ["ledger drift, largest [J] / of the energy scale", f"{drift.max():.3g} / {drift.max() / scale[0]:.2g}"],
        ["critical_contact, critical_elements [s]", f"{steps_bounds['critical_contact']:.4g}, {steps_bounds['critical_elements']:.4g}"],
        ["linearised normal contact: critical step [s], pairs", f"{modes['dt']:.4g}, {modes['pairs']}"],
        ["its mode: top nodes (share)", ", ".join(f"{n} ({s:.2f})" for n, s in modes["mode_nodes"])]]))
    out.update(command=harness.command_line(), machine=harness.machine_info())
    print(f"wrote {harness.write_json(os.path.join(args.out, 'contact_modes.json'), out)}")


if __name__ == "__main__":
    main()
