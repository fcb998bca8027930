"""The energy ledger of FDemMeshStep in a running scene: how it starts (fdem.energy() before the
first step, the half-step start), and that it survives save/load and changes of the body container."""
import numpy as np
import pytest

G = 9.81
LEDGER = ("kinetic", "strain", "contact", "gravity", "dissipated", "friction", "boundary_work")


def _sliding_block(fdem):
    """A damped block sliding with friction on a fixed base under gravity, and a damped bar pulled
    at one end (boundary work): every entry of the ledger moves."""
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, damping=2e3, friction=0.3)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), rock, velocity=(0.5, 0))
    fdem.add_body(fdem.mesh.rectangle(0.05, 0.01, 0.005, origin=(-0.02, -0.0099999)), rock, fixed=True)  # 0.1 um overlap
    fdem.allow_initial_overlap()  # the 0.1 um overlap of the block on its support
    bar = fdem.add_body(fdem.mesh.rectangle(0.04, 0.01, 0.005, origin=(0, 0.05)), rock)
    bar.fix(bar.nodes_where(lambda x, y: x < 1e-9))
    bar.set_velocity((0.2, 0), bar.nodes_where(lambda x, y: x > 0.04 - 1e-9), axes="x")
    return block


def _engines(fdem, **kw):
    return fdem.engines(contact="energy", gravity=(0, -G), dt="auto", **kw)


def test_save_load_keeps_the_ledger(scene, tmp_path):
    import fdem
    block = _sliding_block(fdem)
    scene.engines = _engines(fdem)
    fdem.run(200)
    path = str(tmp_path / "mid.yade.gz")
    scene.save(path)
    fdem.run(200)
    straight, positions = fdem.energy(), block.positions()
    assert straight["dissipated"] > 0 and straight["friction"] > 0 and straight["boundary_work"] != 0
    scene.load(path)
    fdem.run(200)
    np.testing.assert_array_equal(block.positions(), positions)
    resumed = fdem.energy()
    assert {k: resumed[k] for k in LEDGER} == {k: straight[k] for k in LEDGER}  # the same arithmetic: bit for bit


def test_adding_a_body_mid_run_loses_no_increment(scene):
    import fdem

    def run(add_at):
        scene.reset()
        _sliding_block(fdem)
        scene.engines = _engines(fdem)
        rock = fdem.material(young=30e9, poisson=0.25, density=2700)
        far = fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(1.0, 1.0))
        for i in range(400):
            if i == add_at:
                fdem.add_body(far, rock, fixed=True)  # at rest: it adds no power
            fdem.run(1)
        return fdem.energy()

    at_start, mid_run = run(0), run(200)
    for k in ("dissipated", "friction", "boundary_work", "kinetic", "strain"):
        assert mid_run[k] == at_start[k], k


def test_body_replaced_at_its_id_is_evaluated(scene):
    """Erasing a mesh body and inserting another at the same id leaves the container's size alone;
    the engines must still see the new body's arrays (and not use the erased one's)."""
    import fdem
    from yade.wrapper import Body, FDemMesh
    mat = fdem.material(young=1e6, poisson=0.25, density=1000)
    body = fdem.add_body(fdem.mesh.Mesh([[0, 0], [1, 0], [0, 1], [1, 1]], [[0, 1, 2], [1, 3, 2]]), mat)
    body.set_velocity((0.1, 0), body.nodes_where(lambda x, y: x > 0.5))
    scene.engines = fdem.engines(dt="auto")
    fdem.run(20)
    old = scene.bodies[body.body_id]
    shape = FDemMesh(discreteBody=old.shape.discreteBody)
    for name, dtype in (("refPos", np.float64), ("pos", np.float64), ("vel", np.float64), ("mass", np.float64),
                        ("prescribed", np.int32), ("triangles", np.int32)):
        shape.setArray(name, np.frombuffer(old.shape.getArray(name), dtype=dtype).copy())
    new = Body(shape=shape, material=old.material, groupMask=old.groupMask)
    new.state.pos, new.state.mass, new.state.blockedDOFs = old.state.pos, 0, "xyzXYZ"
    scene.bodies.erase(old.id)
    assert scene.bodies.insertAtId(new, body.body_id) == body.body_id
    fdem.run(1)
    strain = np.frombuffer(new.shape.getArray("strainEnergy"))
    assert strain[1] > 0 and np.frombuffer(new.shape.getArray("jacobian"))[1] != 1
    assert fdem.energy()["strain"] == strain[0] + strain[1]


def _falling_block(fdem, half_step_start, velocity=(0.0, 0.0)):
    soft = fdem.material(young=1e6, poisson=0.25, density=1000)  # soft: round-off stresses of the rigid motion stay ~1e-12 g
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), soft, velocity=velocity)
    return block, fdem.engines(gravity=(0, -G), dt="auto", half_step_start=half_step_start)


@pytest.mark.parametrize("half_step_start", [True, False])
def test_block_from_rest_under_gravity(scene, half_step_start):
    """s(t) = g t^2/2 with the half-step start; YADE's start gives g t (t + dt)/2. The momentum
    (of the half-step velocities) and the ledger (whole steps) follow each convention."""
    import fdem
    block, scene.engines = _falling_block(fdem, half_step_start)
    y0, M, dt, N = block.centroid()[1], block.mass(), scene.dt, 400
    totals = []
    fdem.run(N, 1, lambda: totals.append(fdem.energy()["total"]))
    t = N * dt
    drop = y0 - block.centroid()[1]
    lag = 0.5 if half_step_start else 0.0  # v(t) of the last half step t - dt/2, in units of g dt
    assert drop == pytest.approx(G * t * t / 2 if half_step_start else G * t * (t + dt) / 2, rel=1e-11, abs=0)
    assert block.momentum()[1] == pytest.approx(-M * G * (N - lag) * dt, rel=1e-11, abs=0)
    # the ledger after N steps is that of t_{N-1}: whole-step velocity g t_{N-1} (+ g dt/2 for YADE's start)
    v_whole = G * ((N - 1) * dt + (0 if half_step_start else dt / 2))
    assert fdem.energy()["kinetic"] == pytest.approx(M * v_whole ** 2 / 2, rel=1e-10, abs=0)
    assert np.ptp(totals) <= 1e-9 * M * G * drop  # kinetic + gravity constant: exact for constant forces


@pytest.mark.parametrize("half_step_start", [True, False])
def test_energy_before_the_first_step_is_that_of_the_initial_state(scene, half_step_start):
    """fdem.energy() at O.iter = 0 is the ledger of t = 0 that the first step reports, bit for bit."""
    import fdem
    block, scene.engines = _falling_block(fdem, half_step_start, velocity=(0.3, 0.4))
    block.shape.setArray("pos", block.positions() * [1.001, 1.0])  # stretched: strain energy and internal forces
    before = fdem.energy()
    M = block.mass()
    if half_step_start:
        assert before["kinetic"] == pytest.approx(M * 0.25 / 2, rel=1e-14)  # the given velocities
    assert before["strain"] > 0 and before["gravity"] == pytest.approx(M * G * block.centroid()[1], rel=1e-13)
    assert before["contact"] == 0 and before["dissipated"] == 0 and before["boundary_work"] == 0
    fdem.run(1)
    assert fdem.energy() == before


def test_energy_before_the_first_step_refuses_an_initial_overlap(scene):
    import fdem
    rock = fdem.material(young=30e9, poisson=0.25, density=2700)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), rock)
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.009, 0.0)), rock)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    with pytest.raises(RuntimeError, match="overlap"):
        fdem.energy()
    with pytest.raises(RuntimeError, match="start in overlap"):
        fdem.run(1)
    fdem.allow_initial_overlap()  # now on purpose: the first step reports t = 0
    fdem.run(1)
    assert fdem.energy()["contact"] > 0  # the ledger of t = 0, with its contact energy


def test_half_step_start_is_not_applied_again_after_load(scene, tmp_path):
    import fdem
    block, scene.engines = _falling_block(fdem, True, velocity=(0.1, 0.0))
    fdem.run(30)
    path = str(tmp_path / "mid.yade.gz")
    scene.save(path)
    fdem.run(30)
    straight = block.positions()
    scene.load(path)
    assert scene.engines[-2].firstStepDone
    fdem.run(30)
    np.testing.assert_array_equal(block.positions(), straight)
