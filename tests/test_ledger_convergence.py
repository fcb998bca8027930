# SPDX-License-Identifier: GPL-2.0-or-later
"""The energy ledger closes at second order in dt through friction and fracture (doc/notes/ledger.md),
on issue 21's scenes (fdem.cases.ledger): the largest |C(t) - C(0)| over a run, C = total +
dissipated - boundary_work, relative to the initial kinetic energy, at the recommended step and its
halves. Second order: halving dt cuts it by >= 3x (first order would give 2x)."""
import pytest

from fdem.cases import ledger as cases


def ledger_error(scene):
    """The run's largest ledger deviation / E0, and the final energy dict."""
    import fdem
    fdem.run(1)  # the ledger of t = 0, once the contact laws have run
    e0 = fdem.energy()
    c0 = e0["total"] + e0["dissipated"] - e0["boundary_work"]
    worst = [0.0]

    def sample():
        e = fdem.energy()
        worst[0] = max(worst[0], abs(e["total"] + e["dissipated"] - e["boundary_work"] - c0))

    fdem.run(scene.info["steps"], every=1, callback=sample)
    return worst[0] / e0["kinetic"], fdem.energy()


def errors(build, factors):
    return [ledger_error(build(1.0 / f)) for f in factors]


def test_dropped_block_with_friction_sticks_and_its_ledger_converges_at_second_order():
    # 0.2 m/s along and 0.5 m/s into a fixed slab, friction 0.3: the face slides, then sticks as the
    # impulse takes the tangential speed (stick-slip within the impact). The friction work is the
    # same at every dt (measured 2.9-3.2e-3 J/m, 9 % of E0; it was 1.6-2.5e-3 with the end-value
    # slip work), and the ledger closes as the frictionless one does: second order from dt/2 on (the
    # recommended dt is pre-asymptotic for this stiff contact, 2.2x and 2.8x to dt/2 with and
    # without friction).
    runs = errors(lambda dt: cases.build_drop(dt=dt), (2, 4, 8))
    (mid, e2), (fine, e4), (finest, e8) = runs
    frictions = [e["friction"] for _, e in runs]
    assert min(frictions) > 0.05 * e2["kinetic"] and max(frictions) < 1.1 * min(frictions), frictions
    assert mid / fine >= 3 and fine / finest >= 3, (mid, fine, finest)
    frictionless, _ = ledger_error(cases.build_drop(dt=0.25, friction=0.0))
    assert fine < 1.5 * frictionless, (fine, frictionless)


@pytest.mark.parametrize("mode", ["I", "II"])
def test_single_joint_loaded_to_failure_closes_the_ledger_at_second_order(mode):
    # One joint of Table 2 pulled apart (I) or sheared under compression (II) by a body force on B
    # until it breaks: the ledger, relative to the fracture work, is second order in dt.
    import fdem
    out = []
    for f in (1, 2, 4):
        scene = cases.build_joint(mode, dt=1.0 / f)
        fdem.run(1)
        e0 = fdem.energy()
        c0 = e0["total"] + e0["dissipated"] - e0["boundary_work"]
        worst = 0.0
        for _ in range(scene.info["steps"]):
            fdem.run(1)
            e = fdem.energy()
            worst = max(worst, abs(e["total"] + e["dissipated"] - e["boundary_work"] - c0))
        assert scene["pair"].joint_broken()[scene.info["joint"]]
        out.append(worst / e["fracture"])
    assert out[0] / out[1] >= 3 and out[1] / out[2] >= 3, out


def test_fracturing_collision_closes_the_ledger_at_second_order():
    # Two fracturable blocks of Table 2 meeting off-centre at 20 m/s each, contact friction 0.5:
    # ~90 joints break, friction and fracture each take ~1/5 of E0.
    (coarse, e1), (mid, e2) = errors(lambda dt: cases.build_collision(dt=dt), (1, 2))
    E0 = cases.uniaxial.RHO * cases.SIDE**2 * cases.SPEED**2  # both blocks, 96 J/m
    assert e1["fracture"] > 0.1 * E0 and e1["friction"] > 0.1 * E0
    assert coarse / mid >= 3, (coarse, mid)
