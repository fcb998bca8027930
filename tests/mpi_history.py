# SPDX-License-Identifier: GPL-2.0-or-later
"""Histories of a small case, serial or distributed, for tests/test_mpi.py (run as a script).

    scripts/yade-fdem --python tests/mpi_history.py CASE OUT.json [--model M]  serial, fdem.run
    mpiexec -n N scripts/yade-fdem --python tests/mpi_history.py CASE OUT.json --mpi [--fixed-on-workers]

CASE: 'collision' (paper 3.1's blocks, coarse, a small gap), 'incline' (3.2's quick incline,
the block launched down the slope), 'fracture' (two fracturable blocks meeting off-centre at
20 m/s each) or 'groups' (two groups of two pieces each, fdem.add_group).
``--model``: the collision's model.
Every EVERY steps it records each body's momentum, centroid and resultant force, the ledger and
(distributed) how many mirror bodies the ranks hold, and which ranks own the bodies; rank 0
writes OUT.json. The collider's sweep distance (and the mesh bodies' bound margin) is small, so
mpy's collision detection, and its mirrors, change every few steps.
"""
import argparse
import json

import numpy as np

import fdem
import fdem.mpi
from fdem.cases import Scene, collision, incline
from yade.wrapper import Bo1_FDemMesh_Aabb

# [m], ~1/20 000 of the elements: a collision detection every few steps. A mesh body's bound adds it
# twice (its margin and the collider's sweep): the blocks' bounds, 1e-6 m apart, meet after the
# first record, and their mirrors come then
VERLET = 1e-7
LAUNCH = 20.0  # [m/s] down the incline: the block passes over new incline elements
WHAT = ("momentum", "centroid", "resultant_force")  # per body, on its owner


def build(case, model):
    if case == "collision":
        scene = collision.build(model, mesh=5.0, gap=1e-6)
        steps, every = 360, 30
    elif case == "incline":
        scene = incline.build("energy/variational", mu=0.2, height=incline.HEIGHT_QUICK)
        block = scene["block"]
        block.set_velocities(np.tile(LAUNCH * incline.TANGENT, (len(block.reference_nodes), 1)))  # set_velocity would prescribe it
        steps, every = 300, 30
    elif case == "fracture":
        scene = fractured_blocks()
        steps, every = 300, 30
    else:
        scene = two_groups()
        steps, every = 300, 30
    collider = fdem.engine("collider")
    collider.verletDist = VERLET
    for f in collider.boundDispatcher.functors:
        if isinstance(f, Bo1_FDemMesh_Aabb):
            f.margin = VERLET  # a mesh body's bound, as fdem.engines(verlet_dist=...) sets it
    return scene, steps, every


def fractured_blocks():
    """Two fracturable 6 mm blocks of 1.5 mm elements meeting off-centre at 20 m/s each (tests/test_array_joints.py's)."""
    from yade import O
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, normal_penalty=300e9, shear_penalty=30e9, friction=0.5)
    law = fdem.joints(f_t=3e6, c=10e6, phi=0.5, G_I=10.0, G_II=50.0, P_f=300e9)
    side, h = 0.006, 0.0015
    a = fdem.add_body(fdem.mesh.rectangle(side, side, h), rock, velocity=(20.0, 0.0), fracture=law)
    b = fdem.add_body(fdem.mesh.rectangle(side, side, h, origin=(side + 0.05e-3, 0.4 * side)), rock, velocity=(-20.0, 0.0),
                      fracture=law)
    O.engines = fdem.engines(contact="energy", dt="auto")
    return Scene("energy/variational", {"block1": a, "block2": b}, O.dt)


def two_groups():
    """Two groups (fdem.add_group) of two stacked 4 mm blocks each: the upper piece of the left group
    pressed down onto its lower one, the left group driven at 5 m/s into the right one, at rest 14 um
    away (about 50 steps), whose pieces are then pushed against each other."""
    from yade import O
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, normal_penalty=300e9, shear_penalty=30e9, friction=0.5)
    side, h, gap = 0.004, 0.002, 1.4e-5

    def stack(x0):
        return [fdem.mesh.rectangle(side, side, h, origin=(x0, 0.0)),
                fdem.mesh.rectangle(side, side, h, origin=(x0, side + 1e-6))]
    left = fdem.add_group(stack(0.0), rock, velocities=[(5.0, 0.0), (5.0, -5.0)])
    right = fdem.add_group(stack(side + gap), rock)
    O.engines = fdem.engines(contact="energy", dt="auto")
    return Scene("energy/variational", {"group1": left, "group2": right}, O.dt)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=("collision", "incline", "fracture", "groups"))
    ap.add_argument("out")
    ap.add_argument("--mpi", action="store_true")
    ap.add_argument("--fixed-on-workers", action="store_true")
    ap.add_argument("--model", default="energy/variational", help="the collision's model (fdem.models)")
    ap.add_argument("--loads", action="store_true", help="nodal loads on every body (ArrayBody.set_loads)")
    args = ap.parse_args()
    scene, steps, every = build(args.case, args.model)
    names = sorted(scene.bodies)
    bodies = [scene[n] for n in names]
    if args.loads:  # on held nodes too (a fixed body's: part of its reaction), before the split
        for k, b in enumerate(bodies):
            b.set_loads((1e2 * (k + 1), -3e2))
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
               **{f"{n}/{w}": [] for n in names for w in WHAT}}
    for k in range(steps // every):
        advance(every)
        history["steps"].append((k + 1) * every)
        history["ledger"].append(ledger())
        history["mirrors"].append(mirror_count())
        for n, b in zip(names, bodies):
            for w in WHAT:
                history[f"{n}/{w}"].append([float(v) for v in np.asarray(probe(b, w))])
    if not args.mpi or fdem.mpi.rank() == 0:
        with open(args.out, "w") as f:
            json.dump(history, f)


if __name__ == "__main__":
    main()
