# SPDX-License-Identifier: GPL-2.0-or-later
"""Histories of a small case, serial or distributed, for tests/test_mpi.py (run as a script).

    scripts/yade-fdem --python tests/mpi_history.py CASE OUT.json            serial, fdem.run
    mpiexec -n N scripts/yade-fdem --python tests/mpi_history.py CASE OUT.json --mpi [--fixed-on-workers]

CASE: 'collision' (paper 3.1's blocks, coarse, a small gap) or 'incline' (3.2's quick incline,
the block launched down the slope). Every EVERY steps it records each body's momentum and
centroid, the ledger and (distributed) how many mirror bodies the ranks hold, and which ranks
own the bodies; rank 0 writes OUT.json. The collider's sweep distance is small, so mpy's
collision detection, and its mirrors, change every few steps.
"""
import argparse
import json

import numpy as np

import fdem
import fdem.mpi
from fdem.cases import collision, incline

VERLET = 2e-7  # [m], ~1/10 000 of the elements: a collision detection every few steps
LAUNCH = 20.0  # [m/s] down the incline: the block passes over new incline elements


def build(case):
    if case == "collision":
        scene = collision.build("energy/variational", mesh=5.0, gap=1e-6)
        steps, every = 360, 30
    else:
        scene = incline.build("energy/variational", mu=0.2, height=incline.HEIGHT_QUICK)
        from yade import O
        for i in scene["block"].node_ids:  # an initial velocity (set_velocity would prescribe it)
            O.bodies[i].state.vel = (*(LAUNCH * incline.TANGENT), 0.0)
        steps, every = 300, 30
    fdem.engine("collider").verletDist = VERLET
    return scene, steps, every


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=("collision", "incline"))
    ap.add_argument("out")
    ap.add_argument("--mpi", action="store_true")
    ap.add_argument("--fixed-on-workers", action="store_true")
    args = ap.parse_args()
    scene, steps, every = build(args.case)
    names = sorted(scene.bodies)
    bodies = [scene[n] for n in names]
    if args.mpi:
        owners = fdem.mpi.distribute(bodies, fixed_on_master=not args.fixed_on_workers)
        advance, ledger = fdem.mpi.run, fdem.mpi.energy

        def probe(body, what):
            return fdem.mpi.on_owner(body, what)
        mirror_count = fdem.mpi.mirrors
    else:
        owners = [0] * len(bodies)
        advance, ledger = fdem.run, fdem.energy

        def probe(body, what):
            return getattr(body, what)()

        def mirror_count():
            return 0
    history = {"owners": dict(zip(names, owners)), "steps": [], "ledger": [], "mirrors": [],
               **{f"{n}/{w}": [] for n in names for w in ("momentum", "centroid")}}
    for k in range(steps // every):
        advance(every)
        history["steps"].append((k + 1) * every)
        history["ledger"].append(ledger())
        history["mirrors"].append(mirror_count())
        for n, b in zip(names, bodies):
            for w in ("momentum", "centroid"):
                history[f"{n}/{w}"].append([float(v) for v in np.asarray(probe(b, w))])
    if not args.mpi or fdem.mpi.rank() == 0:
        with open(args.out, "w") as f:
            json.dump(history, f)


if __name__ == "__main__":
    main()
