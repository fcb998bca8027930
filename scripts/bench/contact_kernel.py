#!/usr/bin/env python3
"""Micro-benchmark of the energy-conserving contact kernel (kernels/Overlap.hpp + EnergyContact.hpp).

The pairs come from a realistic touching configuration: a structured block of right triangles
resting, with a slight penetration (1 % of the element size) and a horizontal offset so that no
edges line up, on a wider structured block. Every contactor/target pair whose bounding boxes
overlap is a candidate, as a broad phase would hand them over; the touching subset is timed too.
Timing is done in C++ (overlap_benchmark) so Python overhead is excluded.

Usage: scripts/yade-fdem --python scripts/bench/contact_kernel.py [--quick] [--out DIR]
(default DIR: results/bench; no YADE is loaded, only the compiled kernels and fdem.harness).
SPDX-License-Identifier: GPL-2.0-or-later
"""
import os
import time

import _fdem_kernels as K
import numpy as np

from fdem import harness


def structured_block(nx, ny, h, x0, y0):
    """(2 nx ny, 3, 2) CCW right triangles of a grid of squares of side h, alternating diagonals."""
    tris = []
    for i in range(nx):
        for j in range(ny):
            a = np.array([x0 + i * h, y0 + j * h])
            b, c, d = a + [h, 0], a + [h, h], a + [0, h]
            if (i + j) % 2 == 0:
                tris += [[a, b, c], [a, c, d]]
            else:
                tris += [[a, b, d], [b, c, d]]
    return np.array(tris, float)


def candidate_pairs(C, T):
    """Indices of (contactor, target) pairs with overlapping axis-aligned boxes."""
    cl, ch = C.min(1), C.max(1)
    tl, th = T.min(1), T.max(1)
    hit = np.all((cl[:, None, :] <= th[None, :, :]) & (tl[None, :, :] <= ch[:, None, :]), axis=2)
    return np.argwhere(hit)


def configuration(h=0.01, penetration=0.01, offset=0.37):
    lower = structured_block(120, 4, h, 0.0, -4 * h)  # top face on y = 0
    upper = structured_block(100, 4, h, 10 * h + offset * h, -penetration * h)
    ij = candidate_pairs(upper, lower)
    return upper[ij[:, 0]], lower[ij[:, 1]]


def rate(C, T, dist, seconds):
    """Evaluations per second, with repeats sized to take about `seconds` (best of 5)."""
    reps = 1
    while True:
        t0 = time.perf_counter()
        K.overlap_benchmark(C, T, reps, dist)
        if time.perf_counter() - t0 > seconds / 10 or reps > 1 << 20:
            break
        reps *= 2
    reps = max(1, int(reps * seconds / 5 / max(time.perf_counter() - t0, 1e-9)))
    return max(K.overlap_benchmark(C, T, reps, dist) for _ in range(5)), reps


def main():
    p = harness.parser(__doc__.split("\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    args = harness.parse_args(p)
    seconds = 0.05 if args.quick else 1.0

    C, T = configuration()
    S = K.overlap_batch(C, T)["area"]
    touching = S > 0
    sets = {"candidates": (C, T), "touching": (np.ascontiguousarray(C[touching]), np.ascontiguousarray(T[touching]))}
    rows = []
    for name, (Cs, Ts) in sets.items():
        for dist in ("geometry", "paper", "variational"):
            r, reps = rate(Cs, Ts, dist, seconds)
            rows.append({"pairs": name, "n_pairs": len(Cs), "distribution": dist, "evals_per_s": r, "repeats": reps})

    print(f"{len(C)} candidate pairs (AABB overlap), {touching.sum()} touching")
    print(harness.markdown_table(["pairs", "n", "distribution", "evals/s", "ns/eval"],
                                 [[r["pairs"], r["n_pairs"], r["distribution"], harness.fmt_rate(r["evals_per_s"]),
                                   f"{1e9 / r['evals_per_s']:.1f}"] for r in rows]))
    path = harness.write_json(os.path.join(args.out, "contact_kernel.json"), {
        "benchmark": "contact_kernel",
        "command": harness.command_line(),
        "quick": args.quick,
        "configuration": "100x4 block of right triangles (h = 0.01) on a 120x4 block, penetration 0.01 h, offset 0.37 h",
        "machine": harness.machine_info(),
        "results": rows,
    })
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
