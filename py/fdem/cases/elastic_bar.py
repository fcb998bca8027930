# SPDX-License-Identifier: GPL-2.0-or-later
"""Free longitudinal vibration of an undamped free-free bar (paper section 2.2, Eq. 8, integrated by
the central differences of Eqs. 3-7), the element law's check against the analytical solution.

The first longitudinal mode is excited by v_x = v0 cos(pi x/L). In plane strain a slender bar
vibrates with c = sqrt(E'/rho), E' = E/(1 - nu^2), so the period is T = 2L/c and the end
displacement u(L, t) = -(v0/omega) sin(omega t).

One body and no contact: every FDEM model builds the same run (its contact law meets no pair).
"""
import math

import numpy as np

from .. import models
from . import Scene, check_model

E, NU, RHO = 30e9, 0.25, 2700.0   # rock [Pa, -, kg/m^3]
LENGTH, HEIGHT = 0.1, 0.01        # bar [m]
V0 = 0.1                          # amplitude of the initial velocity [m/s]
SIZE = 0.0025                     # element size [m]

MODELS = models.FDEM_MODELS


def bar_mesh(size=SIZE):
    """The bar, x from 0 to LENGTH, y from 0 to HEIGHT, Delaunay triangles of ``size`` [m]."""
    from .. import mesh
    return mesh.rectangle(LENGTH, HEIGHT, size)


def wave_speed():
    """Plane-strain bar wave speed c = sqrt(E/((1 - nu^2) rho)) [m/s]."""
    return math.sqrt(E / (1 - NU ** 2) / RHO)


def period():
    """Period of the first free-free mode, T = 2L/c [s]."""
    return 2 * LENGTH / wave_speed()


def end_amplitude(v0=V0):
    """Amplitude of the end displacement, v0/omega = v0 T/(2 pi) [m]."""
    return v0 * period() / (2 * math.pi)


def end_displacement(t, v0=V0):
    """u(L, t) = -(v0/omega) sin(omega t) [m]."""
    return -end_amplitude(v0) * np.sin(2 * math.pi * np.asarray(t) / period())


def initial_velocity(x, v0=V0):
    """v_x(x, 0) = v0 cos(pi x/L) [m/s] at x [m], the first mode's shape."""
    return v0 * math.cos(math.pi * x / LENGTH)


def end_nodes(bar):
    """Ids of the bar's nodes on its free end x = LENGTH."""
    return bar.nodes_where(lambda x, y: np.isclose(x, LENGTH))


def build(model, dt=1.0, penalty=1.0, mesh=1.0, v0=V0):
    """The bar of element size ``mesh`` x SIZE, its nodes at :func:`initial_velocity`, the step
    ``dt`` x :func:`fdem.stable_dt` (the paper's Eqs. 5-7) and the default penalty 10 E x
    ``penalty``. Bodies: 'bar'."""
    import fdem
    from yade import O
    if model in models.POLYHEDRA_MODELS:
        raise ValueError(f"model = {model!r}: the elastic bar needs a deformable body, not a rigid prism")
    check_model(model, MODELS)
    O.reset()
    mat = fdem.material(young=E, poisson=NU, density=RHO, normal_penalty=10 * E * penalty)
    bar = fdem.add_body(bar_mesh(SIZE * mesh), mat)
    bar.set_velocities([(initial_velocity(x, v0), 0.0) for x in bar.reference_nodes[:, 0]])
    O.engines = fdem.engines(**models.engine_options(model))
    O.dt = dt * fdem.stable_dt()
    return Scene(model, {"bar": bar}, O.dt, info={"triangles": len(bar.triangles)})
