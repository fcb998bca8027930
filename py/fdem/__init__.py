"""fdem: the 2D combined finite-discrete element method (FDEM) in YADE.

Deformable bodies are meshes of constant-strain triangles on lumped-mass nodes, each held as one
YADE body whose :class:`yade.wrapper.FDemMesh` keeps the nodes, elements and joints as arrays,
stepped by :class:`yade.wrapper.FDemMeshStep` (central differences, as YADE's NewtonIntegrator).
Everything is per unit thickness, in SI units (forces in N/m, energies in J/m).

Typical use, inside ``scripts/yade-fdem script.py``::

    import fdem
    from yade import O
    mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.001), mat, velocity=(0.5, 0))
    O.engines = fdem.engines(gravity=(0, -9.81), dt='auto')
    fdem.run(1000)
    print(block.momentum(), fdem.energy())

The verbs (``help(fdem.NAME)`` for each):

- scene: ``material``, ``add_body`` (an :class:`fdem.arrays.ArrayBody`), ``add_bodies`` (meshes of one
  gmsh file), ``add_group`` (many bodies held as one body of the array core), ``joints`` (the cohesive law of a fracturable body, ``add_body(..., fracture=...)``),
  ``bodies``, ``allow_initial_overlap`` (bodies that start in overlap on purpose);
- running: ``engines`` (the engine list), ``engine`` (one of it by name), ``run`` (steps, with
  callbacks and the checks of a scene that would run silently wrong), ``stable_dt``,
  ``time_steps``, ``capped_dt`` (the time-step bounds), ``adaptive_time_step`` (the step
  re-evaluated along the run from the current state's linearisation), ``energy`` (the ledger: total + dissipated
  - boundary_work is conserved), ``contained_pairs`` (pair-steps without a force direction),
  ``record_pairs`` (the per-pair contact records, ``contact_pairs``);
- submodules: ``fdem.mesh`` (meshes; needs no YADE), ``fdem.output`` (ParaView files),
  ``fdem.plot``, ``fdem.fracture``, ``fdem.fracture_network``, ``fdem.polyhedra`` (YADE's stock
  polyhedra, the baseline), ``fdem.models``, ``fdem.cases`` (the paper's scenes), ``fdem.mpi``,
  ``fdem.progress``, ``fdem.depth``, ``fdem.deposit`` (run-out and angle of a pile).

:mod:`fdem.mesh` needs no YADE; the other names import it on first use.
"""
import importlib

from . import mesh  # noqa: F401  (re-exported: fdem.mesh needs no YADE)

_SCENE_NAMES = {"material", "add_body", "bodies"}
_GROUP_NAMES = {"add_bodies", "add_group"}
_SIMULATION_NAMES = {"engines", "engine", "stable_dt", "time_steps", "capped_dt", "energy", "run", "record_pairs",
                     "contained_pairs"}
_FRACTURE_NAMES = {"joints"}
_PREFLIGHT_NAMES = {"allow_initial_overlap"}
_ADAPTIVE_NAMES = {"adaptive_time_step"}

_SUBMODULES = {"output", "plot", "fracture", "fracture_network", "polyhedra", "models", "cases", "mpi", "progress",
               "depth", "scene", "simulation", "groups", "harness", "deposit", "adaptive"}

__all__ = sorted({"mesh"} | _SCENE_NAMES | _GROUP_NAMES | _SIMULATION_NAMES | _FRACTURE_NAMES | _PREFLIGHT_NAMES
                 | _ADAPTIVE_NAMES)


def __dir__():
    return sorted(set(__all__) | _SUBMODULES | {"__doc__", "__name__", "__path__"})


def __getattr__(name):
    # YADE-dependent parts load lazily, so fdem.mesh works in a plain Python too.
    if name in _SCENE_NAMES:
        from . import scene
        return getattr(scene, name)
    if name in _GROUP_NAMES:
        from . import groups
        return getattr(groups, name)
    if name in _SIMULATION_NAMES:
        from . import simulation
        return getattr(simulation, name)
    if name in _FRACTURE_NAMES:
        from . import fracture
        return getattr(fracture, name)
    if name in _PREFLIGHT_NAMES:
        from . import _preflight
        return getattr(_preflight, name)
    if name in _ADAPTIVE_NAMES:
        from . import adaptive
        return getattr(adaptive, name)
    if name in _SUBMODULES:  # fdem.output.ParaviewWriter without an import of fdem.output first
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'fdem' has no attribute {name!r}")
