# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.deposit on a hand-made pile whose run-out and angles are known exactly: a crest at
(4, 6) above a ground at y = 0, toes at x = -2 (45 deg) and 4 + 6 sqrt(3) (30 deg), over the
footprint [0, 10]."""
import math

import numpy as np
import pytest

from fdem import deposit

FOOTPRINT = (0.0, 10.0)
TOE_RIGHT = 4.0 + 6.0 * math.sqrt(3.0)


def pile():
    """The pile's nodes: its two slopes, a flat base, a node 1 mm into the ground (penetration,
    resting) and one 0.5 m above the ground beyond the right toe (a block in flight, not resting)."""
    left = np.column_stack([np.linspace(-2.0, 4.0, 7), np.linspace(0.0, 6.0, 7)])
    right = np.column_stack([np.linspace(4.0, TOE_RIGHT, 9), np.linspace(6.0, 0.0, 9)])
    base = np.column_stack([np.linspace(-1.0, 12.0, 14), np.zeros(14)])
    return np.vstack([left, right, base, [(1.0, -1e-3), (TOE_RIGHT + 3.0, 0.5)]])


def test_run_out_is_the_reach_of_the_resting_nodes_beyond_the_footprint():
    left, right = deposit.run_out(pile(), FOOTPRINT, 0.0, 0.01)
    assert left == pytest.approx(2.0, abs=1e-12)
    assert right == pytest.approx(TOE_RIGHT - 10.0, abs=1e-12)  # the node in flight does not count


def test_run_out_is_zero_on_a_side_the_deposit_does_not_pass():
    x = pile()
    inside = x[x[:, 0] >= 0.5]
    assert deposit.toes(inside, 0.0, 0.01)[0] == 1.0  # the toe is inside the footprint
    assert deposit.run_out(inside, FOOTPRINT, 0.0, 0.01)[0] == 0.0


def test_crest_to_toe_angles_are_the_slopes_of_the_pile():
    assert deposit.crest(pile()) == (4.0, 6.0)
    left, right = deposit.crest_to_toe_angles(pile(), 0.0, 0.01)
    assert left == pytest.approx(45.0, abs=1e-9)
    assert right == pytest.approx(30.0, abs=1e-9)


def test_measures_do_not_change_under_a_translation():
    shift = np.array([-7.3, 2.9])
    x = pile() + shift
    footprint = (FOOTPRINT[0] + shift[0], FOOTPRINT[1] + shift[0])
    assert (deposit.run_out(x, footprint, shift[1], 0.01)
            == pytest.approx(deposit.run_out(pile(), FOOTPRINT, 0.0, 0.01)))
    assert (deposit.crest_to_toe_angles(x, shift[1], 0.01)
            == pytest.approx(deposit.crest_to_toe_angles(pile(), 0.0, 0.01)))


def test_mirrored_pile_swaps_the_sides():
    x = pile() * np.array([-1.0, 1.0])
    left, right = deposit.crest_to_toe_angles(x, 0.0, 0.01)
    assert (left, right) == pytest.approx((30.0, 45.0))
    assert deposit.run_out(x, (-10.0, 0.0), 0.0, 0.01) == pytest.approx((TOE_RIGHT - 10.0, 2.0))


def test_bad_input_is_refused_naming_it():
    with pytest.raises(ValueError, match="no node within tolerance"):
        deposit.run_out(pile() + (0.0, 5.0), FOOTPRINT, 0.0, 0.01)
    with pytest.raises(ValueError, match="tolerance"):
        deposit.resting(pile(), 0.0, 0.0)
    with pytest.raises(ValueError, match="footprint"):
        deposit.run_out(pile(), (10.0, 0.0), 0.0, 0.01)
    with pytest.raises(ValueError, match="shape"):
        deposit.crest_to_toe_angles(np.zeros((3, 3)), 0.0, 0.01)
    with pytest.raises(ValueError, match="non-finite"):
        deposit.run_out(np.vstack([pile(), [(np.nan, 0.0)]]), FOOTPRINT, 0.0, 0.01)
