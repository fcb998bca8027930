# SPDX-License-Identifier: GPL-2.0-or-later
"""Element grids: the benchmark scenes of the elasticity step (``scripts/bench/elasticity.py``).
Not a case of the paper; a benchmark scene, so it has no analytical solution (and no contact, so
no model of :mod:`fdem.models`: :func:`build` takes none).

* FDEM (:func:`build`): a structured 'diagonal' rectangle of N triangles (:func:`fdem_grid`,
  ``CELL`` = 1 mm cells; E = 30 GPa, nu = 0.25, rho = 2700 kg/m^3, no damping),
  ``fdem.engines(track_energy=False)``, ``O.dt = fdem.stable_dt()``; :func:`stretch` gives its
  nodes a stretching velocity field (so that the elements carry stress) and optionally a uniform
  drift (so that the collider re-runs).
* spheres (:func:`build_spheres`): N stock spheres (r = ``CELL``, FrictMat) on a simple cubic grid
  of touching spheres (:func:`sphere_grid`), bottom layer fixed, gravity -9.81 z, YADE's standard
  engine list, ``O.dt = 0.5 PWaveTimeStep()``;
* :func:`build_sphere_plane`: N drifting stock spheres on a plane grid with 0.1 r gaps (no
  contact; their swept bounds overlap the neighbours', as the elements' do), the collider's
  reference.
"""
import math
import time

from . import Scene

CELL = 1e-3  # FDEM cell size and sphere radius [m]
E, NU, RHO = 30e9, 0.25, 2700.0
SPHERE_E, SPHERE_NU, SPHERE_RHO, SPHERE_FRICTION = 1e8, 0.3, 2600.0, 0.5  # YADE's example sphere material


def _near_factor(n, target):
    """The divisor of n closest to ``target`` from below (1 at worst)."""
    for d in range(max(1, int(round(target))), 0, -1):
        if n % d == 0:
            return d
    return 1


def _positive_count(name, n):
    if int(n) != n or n < 1:
        raise ValueError(f"{name} = {n!r} must be a whole number >= 1")
    return int(n)


def fdem_grid(triangles):
    """(nx, ny) cells of a 'diagonal' rectangle with 2 nx ny = ``triangles`` (rounded up to even)."""
    cells = max(1, (_positive_count("triangles", triangles) + 1) // 2)
    ny = _near_factor(cells, math.sqrt(cells))
    return cells // ny, ny


def sphere_grid(count):
    """(nx, ny, nz) with nx ny nz = ``count``, as near a cube as the factors allow (nz smallest)."""
    count = _positive_count("count", count)
    nz = _near_factor(count, count ** (1 / 3))
    ny = _near_factor(count // nz, math.sqrt(count // nz))
    return count // nz // ny, ny, nz


def build(triangles, dt=1.0):
    """Reset the scene and build the still FDEM grid of ``triangles`` elements with the standard
    engines (no contact, no energy ledger), ``O.dt`` = ``dt`` x :func:`fdem.stable_dt` (capped by
    :func:`fdem.capped_dt`). Scene: model None, bodies
    {'grid'}, info: grid (nx, ny), triangles, nodes and the ``build`` times [s] (mesh_s,
    add_body_s, engines_s, stable_dt_s)."""
    import fdem
    from yade import O

    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt = {dt!r} must be a positive factor")
    O.reset()
    nx, ny = fdem_grid(triangles)
    build = {}
    t = time.perf_counter()
    mesh = fdem.mesh.rectangle(nx * CELL, ny * CELL, CELL, pattern="diagonal")
    build["mesh_s"] = time.perf_counter() - t
    t = time.perf_counter()
    body = fdem.add_body(mesh, fdem.material(young=E, poisson=NU, density=RHO))
    build["add_body_s"] = time.perf_counter() - t
    t = time.perf_counter()
    O.engines = fdem.engines(track_energy=False)
    build["engines_s"] = time.perf_counter() - t
    t = time.perf_counter()
    O.dt, capped = fdem.capped_dt(dt * fdem.stable_dt())
    build["stable_dt_s"] = time.perf_counter() - t
    info = {"grid": [nx, ny], "triangles": int(len(mesh.triangles)), "nodes": int(len(mesh.nodes)), "build": build}
    return Scene(None, {"grid": body}, O.dt, capped, info)


def stretch(body, drift=0.0, edge_speed=0.1):
    """Node velocities of ``body``: a uniform ``drift`` along x [m/s] plus a stretching field of
    ``edge_speed`` m/s at the edges, so that the elements carry (small, growing) strain."""
    import numpy as np

    ref = body.reference_nodes
    centre = ref.mean(axis=0)
    half = np.maximum(np.abs(ref - centre).max(axis=0), 1e-30)
    body.set_velocities(np.column_stack([drift + edge_speed * (ref[:, 0] - centre[0]) / half[0],
                                         edge_speed * (ref[:, 1] - centre[1]) / half[1]]))


def _sphere_engines(collider, newton):
    """YADE's standard sphere engine list around ``collider`` and ``newton``."""
    from yade.wrapper import (ForceResetter, Ig2_Sphere_Sphere_ScGeom, InteractionLoop,
                              Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack)

    return [ForceResetter(), collider,
            InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                            [Law2_ScGeom_FrictPhys_CundallStrack()]),
            newton]


def _sphere_material(**kw):
    from yade import O
    from yade.wrapper import FrictMat

    mat = FrictMat(young=SPHERE_E, poisson=SPHERE_NU, density=SPHERE_RHO, **kw)
    O.materials.append(mat)
    return mat


def build_spheres(count):
    """Reset the scene and build ``count`` stock spheres on a simple cubic grid of touching spheres
    (bottom layer fixed, gravity -9.81 z) with YADE's standard engines (the collider labelled
    'collider') and ``O.dt = 0.5 PWaveTimeStep()``. Returns info: grid (nx, ny, nz) and the
    ``build`` time [s] of the bodies."""
    from yade import O, utils
    from yade.wrapper import Bo1_Sphere_Aabb, InsertionSortCollider, NewtonIntegrator

    O.reset()
    nx, ny, nz = sphere_grid(count)
    r = CELL
    t = time.perf_counter()
    mat = _sphere_material(frictionAngle=SPHERE_FRICTION)
    O.bodies.append([utils.sphere((2 * r * i, 2 * r * j, 2 * r * k + r), r, material=mat, fixed=(k == 0))
                     for i in range(nx) for j in range(ny) for k in range(nz)])
    O.engines = _sphere_engines(InsertionSortCollider([Bo1_Sphere_Aabb()], label="collider"),
                                NewtonIntegrator(gravity=(0, 0, -9.81)))
    O.dt = 0.5 * utils.PWaveTimeStep()
    return {"grid": [nx, ny, nz], "build": {"bodies_s": time.perf_counter() - t}}


def build_sphere_plane(count, verlet_dist, dt, drift):
    """Reset the scene and build ``count`` stock spheres on a plane square grid with 0.1 r gaps,
    all drifting along x at ``drift`` [m/s], with the collider's ``verlet_dist`` [m] and ``O.dt`` =
    ``dt`` [s] of the FDEM grid they stand beside (the collider labelled 'collider')."""
    from yade import O, utils
    from yade.wrapper import Bo1_Sphere_Aabb, InsertionSortCollider, NewtonIntegrator

    O.reset()
    count = _positive_count("count", count)
    side = int(math.ceil(math.sqrt(count)))
    mat = _sphere_material()
    ids = O.bodies.append([utils.sphere((2.1 * CELL * (k % side), 2.1 * CELL * (k // side), 0), CELL, material=mat)
                           for k in range(count)])
    O.engines = _sphere_engines(InsertionSortCollider([Bo1_Sphere_Aabb()], verletDist=verlet_dist, label="collider"),
                                NewtonIntegrator())
    O.dt = dt
    for i in ids:
        O.bodies[i].state.vel = (drift, 0, 0)
