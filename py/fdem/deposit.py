# SPDX-License-Identifier: GPL-2.0-or-later
"""The geometry of a deposit of blocks on a flat ground, from node positions (numpy only).

* :func:`resting` -- the nodes lying on the ground: within ``tolerance`` of its top, y_g;
* :func:`toes` -- the outermost resting nodes' x on each side;
* :func:`run_out` -- how far those nodes reach beyond the original footprint [x_l, x_r] on each
  side: left = max(0, x_l - min x), right = max(0, max x - x_r);
* :func:`crest` -- the highest node, (x_c, y_c);
* :func:`crest_to_toe_angles` -- the pile's angle on each side, the slope of the straight line
  from the crest (the highest node, (x_c, y_c)) to the toe (the outermost resting node of that
  side, x_t): atan((y_c - y_g) / |x_c - x_t|), in degrees.

These describe a pile at rest; on blocks still moving they give the deposit's extent and envelope
at that instant (a block in flight can be the crest).
"""
import numpy as np


def _positions(positions):
    x = np.asarray(positions, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2 or len(x) == 0:
        raise ValueError(f"positions must be an N x 2 array of node positions with N > 0, not shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"positions: {int((~np.isfinite(x)).any(axis=1).sum())} node(s) with a non-finite coordinate")
    return x


def resting(positions, ground_y, tolerance):
    """The rows of ``positions`` (N x 2 [m]) within ``tolerance`` [m] of the ground's top
    ``ground_y`` (above or, by the contact's penetration, below); ValueError when there are none."""
    x = _positions(positions)
    if not tolerance > 0:
        raise ValueError(f"tolerance = {tolerance!r} must be > 0 [m]")
    on = x[np.abs(x[:, 1] - ground_y) <= tolerance]
    if len(on) == 0:
        raise ValueError(f"no node within tolerance = {tolerance} m of the ground's top y = {ground_y} m "
                         f"(lowest node at y = {x[:, 1].min()} m)")
    return on


def toes(positions, ground_y, tolerance):
    """(left, right) [m]: the smallest and largest x of the resting nodes (:func:`resting`)."""
    on = resting(positions, ground_y, tolerance)[:, 0]
    return float(on.min()), float(on.max())


def run_out(positions, footprint, ground_y, tolerance):
    """(left, right) [m]: how far the resting nodes (:func:`resting`) reach beyond ``footprint`` =
    (x_l, x_r), the deposit's original extent on the ground; 0 on a side where they stay inside."""
    x_l, x_r = footprint
    if not x_l < x_r:
        raise ValueError(f"footprint = {footprint!r} must be (x_left, x_right) with x_left < x_right")
    left, right = toes(positions, ground_y, tolerance)
    return max(0.0, x_l - left), max(0.0, right - x_r)


def crest(positions):
    """(x, y) [m] of the highest node."""
    x = _positions(positions)
    return tuple(float(c) for c in x[np.argmax(x[:, 1])])


def crest_to_toe_angles(positions, ground_y, tolerance):
    """(left, right) [deg]: the slope from the crest (:func:`crest`) down to the outermost
    resting node on each side (module notes); 90 where the toe lies under the crest."""
    x = _positions(positions)
    top = crest(x)
    height = top[1] - ground_y
    return tuple(float(np.degrees(np.arctan2(height, abs(top[0] - toe)))) for toe in toes(x, ground_y, tolerance))
