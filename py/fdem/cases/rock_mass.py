# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 4.1, failure of a rock mass: a 10 m x 20 m (width x height) rock mass cut into
blocks by random fractures, no cohesion, collapsing under gravity onto a fixed ground (E = 30 GPa,
nu = 0.27, rho = 2700 kg/m^3, P_n = P_s = 90 GPa, eta = 2.1e6 kg/(m s), g = 9.8 m/s^2,
dt = 7e-6 s, 2.1 s simulated, 5833 Delaunay triangles of ~0.3 m, block-block friction 0, 0.1,
0.2, 0.3).

The paper does not give its fracture geometry. Here: :func:`fdem.fracture_network.network`, an isotropic
Poisson line process of intensity ``P21`` = 1.25 1/m (notes/applications.md: ~100 blocks), seed
``SEED`` = 29, slivers and pinched blocks merged at the full mesh size 0.3 m: 27 blocks, 5313
triangles at 0.3 m (paper: 5833), critical step 1.43e-6 s, so the paper's 7e-6 s is capped to
1.29e-6 s. This realisation is a sparse one (34 cells, P21 obtained 0.60 against 1.25); it was
chosen when the merging still left pinched blocks (a reflex corner 1.7 mm-4 cm from another edge
of the same block, critical steps down to 7.8e-10 s) and 29 was the one seed of 0-129 without.
Pinches now merge too: seed 0 gives 75 blocks (P21 1.48), 5425 triangles, critical step
3.2e-7 s. The block geometry is that of the 0.3 m network whatever the element size (a coarser
size would merge more slivers and change the rock mass). Each block is meshed on its own with
:func:`fdem.mesh.polygon`: blocks without cohesion need no shared nodes, only touching faces (the
network's conforming meshes, ``network(..., size=0.3)``, exist too).

With ``bounds=True`` (:data:`MESH_BOUNDS`, issue 20) the worst element is bounded instead:
the network's slivers merge at ``min_edge`` = 0.6 element sizes and at corners sharper than the
mesher's blunting angle (:func:`fdem._mesh_bounds.blunt_angle`, 34.9 deg), so that no block needs
snapping or blunting (the blocks still tile the rock mass exactly), and every block is meshed with
every angle >= 25 deg and every edge >= 0.6 h (seed 29: 20 blocks, 5266 triangles;
doc/notes/mesh_bounds.md has the time steps).

The ground (not shown in the paper, which says the blocks are "dumped laterally") is a fixed slab
of the same rock, ``GROUND_WIDTH`` = 80 m centred under the rock mass, top at y = 0: wide enough to
hold the spread blocks for the 2.1 s (a 16 m slab let them fall past its edges). Measured on the
1 m mesh with a 120 m ground, frictionless (the widest spread): the block nodes reach x = -22.5 and
32.8 m at 2.1 s, moving outward at up to 24 m/s; mu = 0.3: -11.2 and 20.6 m. So 80 m (x from -35
to 45) leaves ~12 m, half a second at that speed, on each side (the script for 2.1 s on the 1 m
mesh with it: no node came closer than 12.2 m (mu = 0) and 23.8 m (mu = 0.3) to its ends). It is
one row of right triangles of the blocks' element size h, h thick (:func:`ground_mesh`): fixed,
its thickness plays no part, and the element size keeps the contact the blocks' own (the
energy-conserving contact's per-pair potential P_n S^2 / (2 S_d) has S_d the mean reference area
of the two triangles: ground triangles of h^2 / 2 against the blocks' mean 0.038 m^2 at 0.3 m;
ones k times coarser would soften the block-ground contact by 2 / (1 + k^2); Munjiza's potential
scales with the target's height too). At 0.3 m: 534 triangles, all on the boundary
(``contact_elements='boundary'`` would drop none), against 386 for the old 16 m x 1 m slab. Its
contact with the blocks has the blocks' friction (the smaller of the two materials',
FDemContactParameters), so with mu = 0 the blocks slide on it without friction. (The body-level
potential, 'energy/body', takes the two bodies' areas instead: the ground's is 80 h m^2.)

Nothing is known analytically beyond the energy ledger: total + dissipated - boundary work stays
E(0), the dissipated part being the viscous work plus the friction work
(``fdem.energy()['friction']``), so between two friction cases the difference of the mechanical
energy is the difference of those works.
"""
from .. import models
from . import Scene, check_model

SECTION = "4.1"
WIDTH, HEIGHT = 10.0, 20.0
SIZE = 0.3
P21, SEED = 1.25, 29
E, NU, RHO, PN, PS, ETA, DT, G = 30e9, 0.27, 2700.0, 90e9, 90e9, 2.1e6, 7e-6, 9.8
DURATION = 2.1
FRICTIONS = (0.0, 0.1, 0.2, 0.3)
SNAPSHOTS = (0.42, 0.63, 0.84)
GROUND_WIDTH = 80.0  # [m], centred under the rock mass (module notes)
PAPER_TRIANGLES = 5833
#: The mesher's bounds with ``bounds=True`` (fdem.mesh.polygon's min_angle [deg], min_edge [of h]).
MESH_BOUNDS = {"min_angle": 25.0, "min_edge": 0.6}

MODELS = tuple(m for m in models.FDEM_MODELS)


def domain(size=(WIDTH, HEIGHT)):
    """The rock mass rectangle, lower left corner at the origin [m]."""
    w, h = size
    return [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]


def network(seed=SEED, size=(WIDTH, HEIGHT), intensity=P21, bounds=False):
    """The fracture network (:class:`fdem.fracture_network.FractureNetwork`, geometry only) with the
    slivers merged at the paper's element size (``bounds``: at :data:`MESH_BOUNDS`' edge and
    blunting angle too)."""
    from .. import fracture_network as fractures
    if not bounds:
        return fractures.network(domain(size), intensity, seed, size=SIZE, mesh=False)
    from .._mesh_bounds import blunt_angle
    return fractures.network(domain(size), intensity, seed, size=SIZE, mesh=False, min_edge=MESH_BOUNDS["min_edge"],
                             min_angle=max(fractures.MIN_ANGLE, blunt_angle(**MESH_BOUNDS)))


def block_meshes(h=SIZE, seed=SEED, size=(WIDTH, HEIGHT), bounds=False):
    """One :class:`fdem.mesh.Mesh` per block at element size ``h`` [m] (``bounds``: with
    :data:`MESH_BOUNDS`), and the network."""
    from .. import mesh as fmesh
    net = network(seed, size, bounds=bounds)
    options = MESH_BOUNDS if bounds else {}
    return [fmesh.polygon(p, h, **options) for p in net.polygons], net


def ground_x(mass_width=WIDTH, width=GROUND_WIDTH):
    """(left, right) ends of the ground's top [m] (:func:`ground_mesh`)."""
    return (mass_width - width) / 2, (mass_width + width) / 2


def ground_mesh(h=SIZE, width=GROUND_WIDTH, mass_width=WIDTH):
    """The ground: one row of right triangles of side ``h`` (the blocks' element size), ``width``
    [m] long, centred under a rock mass ``mass_width`` wide, its top at y = 0."""
    from .. import mesh as fmesh
    return fmesh.rectangle(width, h, h, origin=(ground_x(mass_width, width)[0], -h), pattern="diagonal")


def build(model="energy/paper", dt=1.0, penalty=1.0, mesh=1.0, mu=0.0, seed=SEED, size=(WIDTH, HEIGHT),
          track_energy=True, bounds=False):
    """Build the rock mass for ``model`` (an FDEM model of :data:`MODELS`; the polyhedra raise)
    with the paper's dt, P_n = P_s and element size times ``dt``, ``penalty``, ``mesh``, block
    friction ``mu``, fracture ``seed`` and rock mass ``size`` (width, height) [m]; ``bounds``: the
    network and meshes of :data:`MESH_BOUNDS` (module notes). Bodies 'blocks' (the blocks the pieces of one group,
    :func:`fdem.add_group`, which steps the quick run 1.4x faster than one body per block) and
    'ground' (fixed, :func:`ground_mesh`). Returns a :class:`fdem.cases.Scene` whose info has the block and triangle
    counts, the network's statistics and (``bounds``) the worst of the blocks' mesh reports."""
    check_model(model, MODELS)
    from yade import O
    import fdem
    O.reset()
    h = SIZE * mesh
    meshes, net = block_meshes(h, seed, size, bounds)
    rock = fdem.material(young=E, poisson=NU, density=RHO, damping=ETA, normal_penalty=PN * penalty,
                         shear_penalty=PS * penalty, friction=mu)
    bodies = {"blocks": fdem.add_group(meshes, rock)}
    bodies["ground"] = fdem.add_body(ground_mesh(h, mass_width=size[0]), rock, fixed=True)
    step, capped = fdem.capped_dt(DT * dt)
    steps = fdem.time_steps()
    O.engines = fdem.engines(gravity=(0, -G), dt=step, track_energy=track_energy, **models.engine_options(model))
    info = {"h": h, "blocks": len(meshes), "triangles": sum(len(m.triangles) for m in meshes),
            "ground_triangles": len(bodies["ground"].triangles), "ground_x": ground_x(size[0]),
            "cells": net.stats["cells"],
            "intensity": net.stats["intensity"], "mean_block_area": net.stats["mean_area"],
            "block_area_sum": float(sum(net.stats["areas"])), "time_steps": steps, "mu": mu}
    if bounds:
        q = [m.quality for m in meshes]
        info["mesh_quality"] = {"min_angle": min(r["min_angle"] for r in q), "min_edge": min(r["min_edge"] for r in q),
                                "area_change": sum(r["area"] - r["input_area"] for r in q) / sum(r["input_area"] for r in q),
                                "hausdorff": max(r["hausdorff"] for r in q), "bounds": dict(MESH_BOUNDS)}
    return Scene(model, bodies, step, capped, info)


def blocks(scene):
    """The rock blocks of a built scene (every body but the ground)."""
    return [b for name, b in scene.bodies.items() if name != "ground"]


def potential_energy_scale():
    """m g H / 2, the potential energy of the rock mass above the ground [J/m]: the scale of the
    ledger's tolerances."""
    return RHO * WIDTH * HEIGHT * G * HEIGHT / 2

