# SPDX-License-Identifier: GPL-2.0-or-later
"""The body protocol that both front-ends' handles follow: :class:`fdem.arrays.ArrayBody` (a
deformable FDEM body) and :class:`fdem.polyhedra.Prism` (a rigid prism of YADE's stock polyhedra). Cases,
scripts and benchmarks measure bodies through these names only, whatever the model.

Everything is per unit thickness, SI units; velocities are the integrator's (leapfrog half-step)
values."""
import typing

import numpy as np


@typing.runtime_checkable
class Body(typing.Protocol):
    #: True when every degree of freedom of the body is held.
    fixed: bool

    def mass(self) -> float:
        """Total mass [kg/m]."""

    def centroid(self) -> np.ndarray:
        """Centre of mass (2,) [m]."""

    def velocity(self) -> np.ndarray:
        """Centre-of-mass velocity (2,) [m/s]."""

    def momentum(self) -> np.ndarray:
        """Linear momentum (2,) [kg m/s per m]."""

    def kinetic_energy(self) -> float:
        """Kinetic energy [J/m]."""

    def contact_force(self, other=None) -> np.ndarray:
        """Total contact force (2,) of ``other`` (a body of the same front-end; None: every other
        body) on this body, from its contact interactions [N/m]."""

    def resultant_force(self) -> np.ndarray:
        """Total force (2,) that the last step's engines put on the body, gravity (which the
        integrator adds) excluded [N/m]: internal forces cancel, so it is the contact force."""


class LumpedNodes:
    """The protocol's mass diagnostics of a body of lumped-mass nodes, from its ``masses()`` (N,),
    ``positions()`` and ``velocities()`` (N x 2)."""

    def mass(self):
        """Total mass [kg/m]."""
        return float(self.masses().sum())

    def centroid(self):
        """Centre of mass (2,) [m]."""
        m = self.masses()
        return m @ self.positions() / m.sum()

    def momentum(self):
        """Linear momentum (2,) [kg m/s per m]."""
        return self.masses() @ self.velocities()

    def velocity(self):
        """Mass-weighted mean velocity (2,) [m/s]."""
        return self.momentum() / self.mass()

    def kinetic_energy(self):
        """Kinetic energy of the nodes' current (half-step) velocities [J/m]."""
        return float(0.5 * self.masses() @ (self.velocities() ** 2).sum(axis=1))


def pair_table(mine, theirs, normal_on2, shear_on2, self_is_2, area=None, gradient=None, point=None, sliding=None):
    """The per-pair records of ``contact_pairs``, one row per element pair
    in contact, from values in the pair's own frame: forces on its body 2 (YADE's convention) and
    the overlap's gradient with respect to its body 1 (the contactor); ``self_is_2`` (bool per
    pair) says which side this body is on. Keys: 'elements', 'other_elements' (int), 'normal_force',
    'shear_force' (P x 2, of the other body on this one) and, where the law computes them (the
    energy-conserving one), 'area' (P,), 'gradient' (P x 2, of S with respect to a translation of
    this body's element), 'point' (P x 2) and 'sliding' (P, bool)."""
    sign = np.where(np.asarray(self_is_2, dtype=bool), 1.0, -1.0)[:, None]
    out = {"elements": np.asarray(mine, dtype=np.int64), "other_elements": np.asarray(theirs, dtype=np.int64),
           "normal_force": sign * np.asarray(normal_on2, dtype=float).reshape(-1, 2),
           "shear_force": sign * np.asarray(shear_on2, dtype=float).reshape(-1, 2)}
    if area is not None:
        out.update(area=np.asarray(area, dtype=float), gradient=-sign * np.asarray(gradient, dtype=float).reshape(-1, 2),
                   point=np.asarray(point, dtype=float).reshape(-1, 2), sliding=np.asarray(sliding, dtype=bool))
    return out


#: The names of the protocol, for checks.
PROTOCOL = ("fixed", "mass", "centroid", "velocity", "momentum", "kinetic_energy", "contact_force", "resultant_force")
