# SPDX-License-Identifier: GPL-2.0-or-later
"""Bodies in contact on a fast clock (FDemMeshStep.substeps, arrays/Substeps.hpp, doc/notes/ledger.md
section 12): a body with element pairs within the Verlet margin of another's steps k times by dt/k,
the others once by dt. While two bodies are on the fast clock they move exactly as the whole scene
would at dt/k; the ledger, booked per kick, closes as it does there, below issue 21's 1e-4 at the
recommended dt where the plain step leaves 2.9e-4, with friction and fracture; a saved run resumes
exactly."""
import numpy as np
import pytest

import fdem
from fdem.cases import collision, ledger as cases

pytestmark = pytest.mark.usefixtures("scene")


def conserved(e):
    return e["total"] + e["dissipated"] - e["boundary_work"]


def frictional_collision(dt=1.0, substeps=1):
    """Issue 21's collision without joints (friction 0.5, viscous elements), `substeps` set."""
    s = cases.build_collision("energy/variational", dt, joints=False)
    fdem.engine("mesh_step").substeps = substeps
    return s


def positions(s):
    return np.vstack([b.positions() for b in s.bodies.values()])


def ledger_error(s, steps):
    """The largest |C - C(0)| / E0 over `steps` steps (C sampled every step), and the final energies."""
    fdem.run(1)
    e0 = fdem.energy()
    c0, worst = conserved(e0), [0.0]
    fdem.run(steps, 1, lambda: worst.__setitem__(0, max(worst[0], abs(conserved(fdem.energy()) - c0))))
    return worst[0] / e0["kinetic"], fdem.energy()


def test_bodies_on_the_fast_clock_move_as_the_whole_scene_at_dt_over_k():
    # The blocks come within the margin 18 steps before they meet and stay on the fast clock through
    # the impact: then every force of theirs kicks every dt/4, as the plain step at dt/4 kicks them.
    # The same trajectory to round-off (the kicks' arithmetic differs: 2e-15 m measured, on 10 mm
    # blocks that have slid and deformed), and the friction work at the same whole step.
    k, steps = 4, 330
    s = frictional_collision(substeps=k)
    fdem.run(steps)
    fast, fast_friction = positions(s), fdem.energy()["friction"]
    assert fdem.engine("mesh_contact").contactPairs > 0  # mid-impact, on the fast clock
    assert all(b.shape.fastClock for b in s.bodies.values())
    s = frictional_collision(dt=1.0 / k)
    fdem.run(k * (steps - 1) + 1)  # the ledger is of the last step's start: the same time
    assert fast_friction == pytest.approx(fdem.energy()["friction"], rel=1e-10)
    assert fast_friction > 0
    fdem.run(k - 1)
    np.testing.assert_allclose(fast, positions(s), rtol=0, atol=1e-14)


def test_the_fast_clock_closes_the_frictional_collisions_ledger_below_1e_4_and_converges():
    # plain step: 2.9e-4 of E0 at the recommended dt; substeps 8: 4.9e-6, and 1.7e-6 at dt/2 (3.0x),
    # converging faster than the whole scene does at the same fine steps (dt/8 -> dt/16: 2.7e-6 ->
    # 1.1e-6, 2.45x: the impact is not yet asymptotic there). Momentum stays to round-off.
    plain, _ = ledger_error(frictional_collision(), 830)
    s = frictional_collision(substeps=8)
    fast, e = ledger_error(s, 830)
    half, _ = ledger_error(frictional_collision(dt=0.5, substeps=8), 1660)
    whole8, _ = ledger_error(frictional_collision(dt=1 / 8), 8 * 830)
    whole16, _ = ledger_error(frictional_collision(dt=1 / 16), 16 * 830)
    assert plain > 1e-4
    assert fast < 1e-5 and fast < plain / 30
    assert fast / half > whole8 / whole16 > 2
    assert e["friction"] > 0.02 * e["kinetic"]  # the slide is part of it
    s = frictional_collision(substeps=8)
    p0 = sum(b.momentum() for b in s.bodies.values())  # 0: they meet head-on
    scale = max(np.abs(b.momentum()).max() for b in s.bodies.values())
    fdem.run(830)
    p = sum(b.momentum() for b in s.bodies.values())
    assert np.abs(p - p0).max() < 1e-14 * scale


def test_the_paper_collision_at_the_papers_step_closes_its_ledger_with_eight_substeps():
    # 3.1 at dt = 3e-8 s (quick gap): 2.7e-3 of E0 with the plain step (the leapfrog's own error at
    # the stiff contact, ledger.md section 9), 4.3e-5 with substeps 8, what the whole scene at dt/8
    # gives (4.27e-5).
    errs = {}
    for k in (1, 8):
        s = collision.build("energy/paper", gap=1e-4, substeps=k)
        fdem.run(1)
        c0 = conserved(fdem.energy())
        fdem.run(int(round(1.2e-3 / s.dt)))
        errs[k] = abs(conserved(fdem.energy()) - c0) / (0.5 * collision.block_mass() * collision.V0 ** 2)
    assert errs[1] > 2e-3
    assert errs[8] < 1e-4


def test_a_saved_run_on_the_fast_clock_resumes_exactly(tmp_path):
    from yade import O
    s = frictional_collision(substeps=4)
    fdem.run(300)  # mid-impact: the blocks on the fast clock, works pending for the next whole step
    assert fdem.engine("mesh_step").pendingDissipation > 0
    path = str(tmp_path / "fast.yade.gz")
    O.save(path)
    fdem.run(60)
    straight, e = positions(s), fdem.energy()
    O.load(path)
    fdem.run(60)
    assert np.array_equal(np.vstack([np.frombuffer(b.shape.getArray("pos")).reshape(-1, 2) for b in O.bodies
                                     if hasattr(b.shape, "fastClock")]), straight)
    assert fdem.energy() == e


@pytest.mark.parametrize("substeps", [0, -2, 2.5, True])
def test_a_substep_count_that_is_not_a_positive_integer_is_refused(substeps):
    with pytest.raises(ValueError, match="substeps"):
        fdem.engines(contact="energy", substeps=substeps)


def test_the_engine_refuses_what_its_fast_clock_does_not_take():
    from yade import O
    frictional_collision(substeps=0)
    with pytest.raises(ValueError, match="substeps = 0 must be >= 1"):
        fdem.run(1)
    frictional_collision(substeps=4)
    fdem.engine("newton").damping = 0.2
    with pytest.raises(ValueError, match="numerical damping"):
        fdem.run(1)
    assert O.iter == 0


def test_the_fast_clock_closes_the_fracturing_collisions_ledger_as_the_whole_scene_at_dt_over_k():
    # Issue 21's scene: fracturable blocks, friction 0.5, ~90 of 245 joints breaking. The plain step
    # leaves 2.9e-4 of E0; substeps 8 2.56e-6, what the whole scene at dt/8 leaves (2.62e-6), and the
    # joints' fracture and the friction works are the whole scene's at dt/8 to 5 digits (their
    # breakage and hand-over to contact happen in the fast steps too).
    runs = {}
    for k, dt in ((1, 1.0), (8, 1.0), (1, 1 / 8)):
        s = cases.build_collision("energy/variational", dt)
        fdem.engine("mesh_step").substeps = k
        runs[k, dt] = ledger_error(s, s.info["steps"])
    (plain, _), (fast, e), (whole, e8) = runs[1, 1.0], runs[8, 1.0], runs[1, 1 / 8]
    assert plain > 1e-4
    assert fast < 1e-5 and abs(fast - whole) < 0.1 * whole
    assert e["fracture"] == pytest.approx(e8["fracture"], rel=1e-5)
    assert e["friction"] == pytest.approx(e8["friction"], rel=1e-5)
    assert e["fracture"] > 0.1 * e["kinetic"]


def test_the_fast_clock_does_not_depend_on_the_number_of_threads():
    """The fast steps gather forces in the fixed order of the plain step: 2 threads give 1 bit for bit
    (the fracturing collision mid-impact, joints breaking in the fast steps)."""
    from thread_runs import run_with_threads
    body = ("import fdem\nfrom fdem.cases import ledger as cases\n"
            "s = cases.build_collision('energy/variational')\nfdem.engine('mesh_step').substeps = 8\nfdem.run(500)\n"
            "result({'x': [b.positions().tolist() for b in s.bodies.values()], "
            "'v': [b.velocities().tolist() for b in s.bodies.values()], 'energy': fdem.energy()})\n")
    one, two = (run_with_threads(body, n) for n in (1, 2))
    assert one["x"] == two["x"] and one["v"] == two["v"]
    assert one["energy"] == two["energy"]


@pytest.mark.parametrize("half_step_start", [True, False])
def test_a_body_on_the_slow_clock_falls_as_the_plain_leapfrog_moves_it(half_step_start):
    # alone (no pair within the margin) the block takes the substepped step's slow clock: s(t) =
    # g t^2/2 with the half-step start, g t (t + dt)/2 with YADE's, the kinetic energy of the whole
    # step before the last, and kinetic + gravity constant (test_energy_ledger's figures for k = 1)
    from yade import O
    g = 9.81
    soft = fdem.material(young=1e6, poisson=0.25, density=1000)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), soft)
    O.engines = fdem.engines(contact="energy", gravity=(0, -g), dt="auto", half_step_start=half_step_start, substeps=4)
    y0, M, dt, N = block.centroid()[1], block.mass(), O.dt, 400
    totals = []
    fdem.run(N, 1, lambda: totals.append(fdem.energy()["total"]))
    t = N * dt
    assert not block.shape.fastClock
    assert y0 - block.centroid()[1] == pytest.approx(g * t * t / 2 if half_step_start else g * t * (t + dt) / 2, rel=1e-11, abs=0)
    v_whole = g * ((N - 1) * dt + (0 if half_step_start else dt / 2))
    assert fdem.energy()["kinetic"] == pytest.approx(M * v_whole ** 2 / 2, rel=1e-10, abs=0)
    assert np.ptp(totals) <= 1e-9 * M * g * (y0 - block.centroid()[1])
