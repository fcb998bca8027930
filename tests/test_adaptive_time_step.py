# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.adaptive_time_step: O.dt re-evaluated along the run as a fraction of the current state's
linearised critical step (fdem.adaptive, doc/notes/stability.md). On the paper's block collision
(3.1, quick mesh): the step follows the state (the impact lowers it, at the step of the first
contact), it is tight (0.9 x it runs through the impact with the ledger closed, 1.1 x it inverts an
element before the impact), it resumes exactly after O.save / O.load, and it respects max_dt."""
import math

import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
from yade import O  # noqa: E402

from fdem.arrays import meshes  # noqa: E402
from fdem.cases import collision  # noqa: E402

SIMULATED_STEPS = 1000  # of the recommended step: the blocks touch after ~100 and part after ~500


def _collision():
    collision.build("energy/paper", gap=1e-6)
    return fdem.time_steps()["recommended"]


def _linearised():
    return fdem.time_steps(linearised=True)["critical_linearised"]


def _contact_pairs():
    return fdem.engine("mesh_contact").contactPairs


def test_step_is_the_fraction_of_the_linearised_step_and_falls_at_the_first_contact():
    _collision()
    start = fdem.adaptive_time_step(safety=0.9, every=10 ** 6, growth=0.0)
    assert start == O.dt == 0.9 * _linearised()
    for _ in range(2000):
        fdem.run(1)
        if _contact_pairs() > 0:
            break
    assert _contact_pairs() > 0, "the blocks never met"
    # re-evaluated at the end of the step that made the first contact: the state it saw is this one
    assert O.dt == 0.9 * _linearised()
    assert O.dt < 0.97 * start  # the contacts' stiffness sets the top mode now


def _run_to(end):
    """The ledger's largest drift over the energy scale, stepping to simulated time ``end``."""
    drift, scale, e0 = 0.0, 0.0, None
    while O.time < end:
        fdem.run(10)
        e = fdem.energy()
        conserved = e["total"] + e["dissipated"] - e["boundary_work"]
        e0 = conserved if e0 is None else e0
        drift, scale = max(drift, abs(conserved - e0)), max(scale, e["kinetic"] + e["strain"] + e["contact"])
    return drift / scale


def test_nine_tenths_of_the_step_is_stable_through_the_impact_and_eleven_tenths_is_not():
    rec = _collision()
    fdem.adaptive_time_step(safety=0.9)
    # the leapfrog's own error at the impact (doc/notes/ledger.md section 9): 2.35e-3 measured here,
    # 2.67e-3 of E0 at the paper's fixed dt; an unstable run's is of order 1
    assert _run_to(SIMULATED_STEPS * rec) < 3e-3
    assert fdem.engine("mesh_contact").contactPairs == 0 and O.iter > 300  # through the impact and apart
    rec = _collision()
    fdem.adaptive_time_step(safety=1.1)
    with pytest.raises(RuntimeError, match="J = A/A0"):
        _run_to(SIMULATED_STEPS * rec)


def test_a_saved_adaptive_run_resumes_exactly(tmp_path):
    _collision()
    fdem.adaptive_time_step(safety=0.9, every=50)
    fdem.run(150)
    path = str(tmp_path / "adaptive.yade.gz")
    O.save(path)

    def finish():
        dts = []
        fdem.run(400, 1, lambda: dts.append(O.dt))
        return np.vstack([np.frombuffer(b.shape.getArray("pos")) for b in meshes()]), np.array(dts)

    x, dts = finish()
    assert len(set(dts)) > 2  # the step changed along the way (the impact, every 50 steps)
    O.load(path)
    x2, dts2 = finish()
    assert np.array_equal(x, x2) and np.array_equal(dts, dts2)


def test_the_step_never_exceeds_max_dt():
    rec = _collision()
    fdem.adaptive_time_step(safety=0.9, every=20, max_dt=0.5 * rec)
    dts = []
    fdem.run(200, 10, lambda: dts.append(O.dt))
    assert max(dts) == 0.5 * rec


@pytest.mark.parametrize("kwargs, name", [
    ({"safety": 0}, "safety"), ({"safety": -0.5}, "safety"), ({"safety": math.nan}, "safety"),
    ({"every": 0}, "every"), ({"every": 2.5}, "every"), ({"growth": -0.1}, "growth"),
    ({"growth": math.inf}, "growth"), ({"max_dt": 0.0}, "max_dt"), ({"max_dt": math.nan}, "max_dt"),
])
def test_bad_arguments_are_named(kwargs, name):
    _collision()
    with pytest.raises(ValueError, match=name):
        fdem.adaptive_time_step(**kwargs)


def test_a_scene_without_the_fdem_engines_is_refused():
    _collision()
    O.engines = []
    with pytest.raises(RuntimeError, match="fdem.engines"):
        fdem.adaptive_time_step()
