# SPDX-License-Identifier: GPL-2.0-or-later
"""Running two colliding bodies while recording the energy ledger and the momentum: the one helper of
the contact tests' energy-drift measurements."""
import numpy as np


def record_impact(scene, a, b, steps, every):
    """Run ``steps`` steps sampling every ``every``; returns (max |total - total_0| / total_0, max |p - p_0|
    over the components, whether the bodies were touching at each sample)."""
    import fdem
    p0 = a.momentum() + b.momentum()
    totals, dp, touching = [], [], []

    def sample():
        totals.append(fdem.energy()["total"])
        dp.append(np.abs(a.momentum() + b.momentum() - p0).max())
        touching.append(len(a.contact_elements(b)[0]) > 0)

    fdem.run(steps, every, sample)
    totals = np.array(totals)
    return np.abs(totals - totals[0]).max() / totals[0], max(dp), touching
