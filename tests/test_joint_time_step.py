# SPDX-License-Identifier: GPL-2.0-or-later
"""The critical time step with cohesive joints (fdem.cases.joint_patch): a free, fully jointed,
randomly perturbed patch at h = 0.714 mm is stable at the bound the code enforces
(fdem.time_steps()['critical_combined']) and unstable not far above it, undamped and at the
paper's eta = 4300 Pa s, on structured and Delaunay meshes; the paper's 1.5e-8 s is stable and
accepted. Bisection (scripts/bench/joint_time_step.py) measured bound / dt_c = 0.921, 0.916 (structured,
eta = 0, 4300) and 0.876, 0.866 (Delaunay)."""
import pytest

from fdem.cases import joint_patch, uniaxial

CASES = [(pattern, eta) for pattern in joint_patch.PATTERNS for eta in (0.0, joint_patch.ETA)]
NOT_FAR_BELOW = 0.8   # the bound is at least this fraction of the measured critical step


@pytest.mark.parametrize("pattern, eta", CASES)
def test_code_bound_is_stable_and_not_far_below_the_critical_step(scene, pattern, eta):
    bound = joint_patch.build(eta, pattern).info["time_steps"]["critical_combined"]
    assert not joint_patch.grows(bound, eta, pattern)
    assert joint_patch.grows(bound / NOT_FAR_BELOW, eta, pattern)
    # the paper's step: below the bound, and stable
    assert uniaxial.DT < bound
    assert not joint_patch.grows(uniaxial.DT, eta, pattern)


def test_growth_criterion_separates_just_below_from_just_above_the_critical_step(scene):
    """Bisection to 0.5 %: the measured step is stable 0.5 % below and unstable 0.5 % above, with
    another perturbation (seed) and four times the steps."""
    dt_c, trials = joint_patch.critical_dt(0.0, "delaunay", rel_tol=5e-3)
    assert [u for _, u in trials[:2]] == [False, True]
    assert not joint_patch.grows(0.995 * dt_c, steps=4 * joint_patch.STEPS, pattern="delaunay", seed=1)
    assert joint_patch.grows(1.005 * dt_c, pattern="delaunay", seed=1)


def test_structured_patch_against_the_notes_estimates(scene):
    """The notes' 0.58 h_min sqrt(rho / P_f) (5.74e-8 s) is stable and within 5 % of the critical
    step (measured 5.93e-8 s); their damped 4.5e-8 s is within 5 % above it (measured 4.42e-8 s)."""
    undamped = joint_patch.estimate_undamped()
    assert not joint_patch.grows(undamped)
    assert joint_patch.grows(1.05 * undamped)
    damped = joint_patch.ESTIMATE_DAMPED
    assert joint_patch.grows(damped, joint_patch.ETA)
    assert not joint_patch.grows(damped / 1.05, joint_patch.ETA)


def test_patch_rejects_an_unknown_pattern(scene):
    with pytest.raises(ValueError, match="'cross'"):
        joint_patch.patch_mesh("cross")
