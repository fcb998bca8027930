# SPDX-License-Identifier: GPL-2.0-or-later
"""The check of a number the user gives (a leaf of the package)."""
import math


def finite_number(name, value):
    """``value`` as a float, or ValueError naming ``name`` where it is not a finite number."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value} is not finite")
    return value
