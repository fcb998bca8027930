# Prints the flat- and tilted-punch numbers quoted in doc/depth_potential.md (not a test module):
#   PYTHONPATH=build/py:py:tests /usr/bin/python3 tests/depth_punch_table.py
# The meshes are those of test_depth_kernel.py; the per-pair area potential of the paper is shown
# beside it for comparison (F = P_n delta sum w_i^2 / S_d,i, notes A3).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np

from depth_helpers import mesh_potential, punch_mesh
from test_depth_kernel import H_P, L_P, TARGETS, punch_dphi_dtheta, punch_dphi_dtheta_exact, target

DELTA, P = 0.01, 1.0
print("| target | punch | x0 | split corners | F/[P d (L - d/2)] - 1 | F_one-sided/(P d L) - 1 | notes' rule (no corner kind) |")
print("|---|---|---|---|---|---|---|")
for name in sorted(TARGETS):
    tgt = target(name)
    for punch in ((3, 1), (3, 3), (12, 4)):
        for x0 in (0.0, 0.37):
            for split in (False, True):
                pm = punch_mesh(L_P, H_P, *punch, x0=x0, y0=-DELTA, split_corners=split)
                F = -mesh_potential(pm, tgt, P)[1][:, 1].sum()
                F1 = -mesh_potential(pm, tgt, P, 0.0, 1.0)[1][:, 1].sum()
                Fn = -mesh_potential(pm, tgt, P, corners=False)[1][:, 1].sum()
                ref = P * DELTA * (L_P - DELTA / 2)
                print(f"| {name} | {punch[0]}x{punch[1]} | {x0} | {split} | {F / ref - 1:.1e} | {F1 / (P * DELTA * L_P) - 1:.1e} | {Fn / ref - 1:.1e} |")
k_first = P * L_P**3 / 12 - P * DELTA * L_P**2 / 4
k_exact = k_first + 5 * P * L_P * DELTA**2 / 4 - 5 * P * DELTA**3 / 6
print(f"\nexact k = {k_exact:.10g}, k/(P L^3/12) = {k_exact / (P * L_P**3 / 12):.7f}, k/(P L^3/12 - P d L^2/4) = {k_exact / k_first:.8f}")
h = 1e-5
k_fd = (punch_dphi_dtheta_exact(h, DELTA, L_P, P) - punch_dphi_dtheta_exact(-h, DELTA, L_P, P)) / (2 * h)
print(f"closed form's own central difference (h = {h}): k_fd/k_exact - 1 = {k_fd / k_exact - 1:.1e}")
print("| target | punch | k/k_exact - 1 (central difference of the kernel's dphi/dtheta, h = 1e-5) | k/k_fd - 1 |")
print("|---|---|---|---|")
for name in ("random", "graded", "two_layers"):
    tgt = target(name)
    for punch in ((3, 1), (3, 3)):
        pm = punch_mesh(L_P, H_P, *punch, x0=0.37, y0=-DELTA)
        c = np.array([0.37, -DELTA])
        k = (punch_dphi_dtheta(pm, tgt, h, c, P)[1] - punch_dphi_dtheta(pm, tgt, -h, c, P)[1]) / (2 * h)
        print(f"| {name} | {punch[0]}x{punch[1]} | {k / k_exact - 1:.1e} | {k / k_fd - 1:.1e} |")
# Deep penetration: the punch (thickness H_P = 1, cells 4/3 x 1/3) pressed delta into the uniform
# target (first layer 0.25): the depth measures the penetration only while no other part of either
# boundary is nearer (doc/depth_potential.md, limits).
print("\n| delta | delta / punch cell height | F/[P d (L - d/2)] - 1 (3x3 punch, uniform target) |")
print("|---|---|---|")
tgt = target("uniform")
for delta in (0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6):
    pm = punch_mesh(L_P, H_P, 3, 3, x0=0.37, y0=-delta)
    F = -mesh_potential(pm, tgt, P)[1][:, 1].sum()
    print(f"| {delta} | {delta / (H_P / 3):.2f} | {F / (P * delta * (L_P - delta / 2)) - 1:.2e} |")
