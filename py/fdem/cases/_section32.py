# SPDX-License-Identifier: GPL-2.0-or-later
"""Paper section 3.2's block and material, shared by :mod:`~fdem.cases.incline`,
:mod:`~fdem.cases._block_on_support` and :mod:`~fdem.cases.resting`: a 10 mm square block under
g = 9.8 m/s^2, E = 30 GPa, nu = 0.2, rho = 2700 kg/m^3, P_n = P_s = 300 GPa, eta = 1.8e4 kg/(m s),
dt = 6e-8 s."""

SIDE = 0.01  # the block's side [m]
G = 9.8
E, NU, RHO, PN, PS, ETA, DT = 30e9, 0.2, 2700.0, 300e9, 300e9, 1.8e4, 6e-8
# polyhedra/soft: kn giving a static penetration of SOFT_PENETRATION_FACTOR x CGAL's DISTANCE_LIMIT
SOFT_PENETRATION_FACTOR = 100
