"""fdem: the 2D combined finite-discrete element method (FDEM) in YADE.

Deformable bodies are meshed with constant-strain triangles (:class:`yade.wrapper.FDemTriangle`)
whose nodes are point-mass YADE bodies integrated by :class:`yade.wrapper.NewtonIntegrator`.
Everything is per unit thickness, in SI units (forces in N/m, energies in J/m).

Typical use, inside ``scripts/yade-fdem script.py``::

    import fdem
    from yade import O
    mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.001), mat, velocity=(0.5, 0))
    O.engines = fdem.engines(gravity=(0, -9.81))
    O.dt = fdem.stable_dt()
    O.run(1000, True)
    print(block.momentum(), fdem.energy())

:mod:`fdem.mesh` needs no YADE; the other names import it on first use.
"""
from . import mesh  # noqa: F401  (re-exported: fdem.mesh needs no YADE)

_SCENE_NAMES = {"material", "add_body", "DiscreteBody", "bodies"}
_GROUP_NAMES = {"add_bodies"}
_SIMULATION_NAMES = {"engines", "engine", "stable_dt", "time_steps", "capped_dt", "energy", "run"}
_FRACTURE_NAMES = {"joints"}

__all__ = sorted({"mesh"} | _SCENE_NAMES | _GROUP_NAMES | _SIMULATION_NAMES | _FRACTURE_NAMES)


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
    raise AttributeError(f"module 'fdem' has no attribute {name!r}")
