# SPDX-License-Identifier: GPL-2.0-or-later
"""The fracture cases fdem.cases.uniaxial (paper 3.6) and .brazilian: analytical values, what a
build gives (the paper's dt uncapped, Table 2's joint law, plates at the plate speed), and the
models they refuse, by name."""
import math
import re

import pytest

from fdem.cases import brazilian, uniaxial


def test_mohr_coulomb_bound_and_splitting_strength():
    assert uniaxial.mohr_coulomb_ucs() == pytest.approx(2 * 18e6 * math.cos(math.pi / 6) / (1 - 0.5), rel=1e-15)
    assert uniaxial.mohr_coulomb_ucs() / 1e6 == pytest.approx(62.35, abs=0.01)
    assert brazilian.splitting_strength(math.pi * 0.05) == pytest.approx(2.0, rel=1e-15)
    assert uniaxial.strain(1e-3, 0.05) == pytest.approx(1e-3, rel=1e-15)  # 2 v t / H


@pytest.mark.parametrize("case", (uniaxial, brazilian), ids=("uniaxial", "brazilian"))
@pytest.mark.parametrize("model", ("energy/body", "polyhedra", "polyhedra/soft"))
def test_a_model_the_case_cannot_be_built_with_is_refused_by_name(scene, case, model):
    with pytest.raises(ValueError, match=re.escape(repr(model))):
        case.build(model)


def test_uniaxial_build_has_the_papers_dt_joint_law_and_plates(scene):
    import numpy as np
    sc = uniaxial.build("munjiza", L_over_h=10)
    assert sc.dt == uniaxial.DT and not sc.capped and scene.dt == uniaxial.DT
    assert sc.dt < sc.info["time_steps"]["critical_combined"]
    assert 400 < sc.info["triangles"] < 560 and sc.info["joints"] > sc.info["triangles"]
    law = scene.bodies[sc["sample"].joint_ids[0]].material
    assert (law.tensileStrength, law.cohesion, law.penalty, law.softening) == (2e6, 18e6, 125e9, "codes")
    assert np.allclose(sc["top"].velocity(), (0, -0.05)) and np.allclose(sc["bottom"].velocity(), (0, 0.05))
    assert uniaxial.axial_stress(sc) == 0.0  # touching, no overlap before the first step


def test_brazilian_build_touches_the_disc_at_its_poles(scene):
    import numpy as np
    sc = brazilian.build("energy/paper", D_over_h=12)
    nodes = np.array([scene.bodies[i].state.pos[1] for i in sc["disc"].node_ids])
    assert nodes.max() == pytest.approx(brazilian.DIAMETER / 2, rel=1e-12)
    assert sc.info["diameter_loaded"] == pytest.approx(brazilian.DIAMETER, rel=1e-12)
