# SPDX-License-Identifier: GPL-2.0-or-later
"""Cohesive fracture in YADE (fdem.fracture; the joints of a fracturable FDemMesh, FDemMeshJoints): a fracturable body's joints
against the kernel, the energy ledger through fracture, the contact hand-over, continuum behaviour
of an intact body, save/load and threads. Parameters of the paper's Table 2."""
import math
import os

import numpy as np
import pytest
from thread_runs import run_with_threads

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

E, NU, RHO = 12.5e9, 0.25, 2400.0
F_T, COH, PHI, G_I, G_II, P_F = 2e6, 18e6, math.radians(30), 8.0, 60.0, 125e9
H = 0.714e-3  # the notes' h (50 mm / 70)


def _rock(fdem, damping=0.0, friction=0.0):
    return fdem.material(young=E, poisson=NU, density=RHO, damping=damping, normal_penalty=18e9, shear_penalty=62.5e9,
                         friction=friction)


def _table2_joints(fdem, softening="codes"):
    return fdem.joints(f_t=F_T, c=COH, phi=PHI, G_I=G_I, G_II=G_II, P_f=P_F, softening=softening)


def _two_triangles(h=H):
    """Triangles A (left) and B (right) sharing the vertical edge (0, 0)-(0, h)."""
    from fdem.mesh import Mesh
    nodes = np.array([[0.0, 0.0], [0.0, h], [-h, h / 2], [h, h / 2]])
    return Mesh(nodes, np.array([[2, 0, 1], [3, 1, 0]]))


def _pair_potential(contact, xa, xb):
    """The contact potential of triangles A and B (3 x 2 nodes each) with _rock's penalty: P_n S^2/(2 S_d)
    (energy, S_d of the reference areas: the triangles are the same size) or Munjiza's p int (phi_1 + phi_2) dA."""
    import _fdem_kernels as K
    if contact == "munjiza":
        return K.munjiza_contact(xa, xb, np.zeros((3, 2)), np.zeros((3, 2)), 18e9, 0.0, 0.0)["energy"]
    area = K.triangle_overlap(xa, xb)["area"]
    return 18e9 * area**2 / (2 * (H * H / 2))


def _mode_I_work_per_length():
    """The notes' single-joint mode I work W = (2/3) f_t o_p + I_z f_t o_t (codes: o_t = 3 G_I/f_t)."""
    from _fdem_kernels import EVANS_MARATHE_INTEGRAL
    o_p = 2 * H * F_T / P_F
    o_t = max(3 * G_I / F_T, 2 * o_p)
    return 2 / 3 * F_T * o_p + EVANS_MARATHE_INTEGRAL * F_T * o_t


# --- construction and parameters ----------------------------------------------------------------

@pytest.mark.parametrize("bad, name", [(dict(f_t=-1), "tensile_strength"), (dict(c=0), "cohesion"),
                                       (dict(phi=30), "friction_angle"), (dict(G_I=float("nan")), "fracture_energy_I"),
                                       (dict(G_II=-5), "fracture_energy_II"), (dict(P_f=0), "penalty"),
                                       (dict(softening="linear"), "softening"), (dict(f_t="strong"), "f_t")])
def test_bad_joint_parameters_raise_named_errors(scene, bad, name):
    import fdem
    args = dict(f_t=F_T, c=COH, phi=PHI, G_I=G_I, G_II=G_II, P_f=P_F, softening="codes")
    args.update(bad)
    with pytest.raises(ValueError, match=name):
        fdem.joints(**args)


def test_bad_fracture_arguments_raise(scene):
    import fdem
    with pytest.raises(ValueError, match="FDemJointMat"):
        fdem.add_body(_two_triangles(), _rock(fdem), fracture={"f_t": F_T})
    fdem.add_body(_two_triangles(), _rock(fdem), fracture=_table2_joints(fdem))
    with pytest.raises(ValueError, match="potential = 'body'"):
        fdem.engines(contact="energy", potential="body")


def test_fracturable_body_gets_own_nodes_per_triangle_and_a_joint_per_interior_edge(scene):
    import fdem
    mesh = fdem.mesh.rectangle(2e-3, 1e-3, 0.5e-3, pattern="diagonal")
    body = fdem.add_body(mesh, _rock(fdem), fracture=_table2_joints(fdem))
    n_tri = len(mesh.triangles)
    assert len(body.node_ids) == 3 * n_tri
    # lumped mass: each node carries a third of its own triangle's mass only
    areas = mesh.areas()
    np.testing.assert_allclose(body.masses(), np.repeat(RHO * areas / 3, 3), rtol=1e-15)
    # interior edges of the mesh: 3 per triangle, boundary edges once, interior ones twice
    edges = {}
    for t in mesh.triangles:
        for i in range(3):
            key = tuple(sorted((int(t[i]), int(t[(i + 1) % 3]))))
            edges[key] = edges.get(key, 0) + 1
    interior = sum(1 for c in edges.values() if c == 2)
    nodes, elements = body.joint_nodes(), body.joint_elements()
    assert body.joint_count == len(nodes) == len(elements) == interior
    x = body.positions()
    for j, (n, (a, b)) in enumerate(zip(nodes, elements)):
        np.testing.assert_array_equal(x[n[0]], x[n[3]])  # the nodes coincide pairwise at the start
        np.testing.assert_array_equal(x[n[1]], x[n[2]])
        assert body.joint_lengths()[j] == pytest.approx(np.linalg.norm(x[n[1]] - x[n[0]]), rel=1e-15)
        assert len(set(mesh.triangles[a]) & set(mesh.triangles[b])) == 2  # the joint joins the two elements of its edge
        assert set(n[:2]) <= set(body.triangles[a]) and set(n[2:]) <= set(body.triangles[b])
    # every element corner copies its vertex of the original mesh
    elementVertex = np.frombuffer(body.shape.getArray("elementVertex"), dtype=np.int32).reshape(-1, 3)
    np.testing.assert_array_equal(elementVertex, mesh.triangles)
    # a fracturable body's elements may contact each other (its pieces, once joints break): it gets
    # a contact table with itself; a plain body's never do
    plain = fdem.add_body(fdem.mesh.rectangle(2e-3, 1e-3, 0.5e-3, pattern="diagonal", origin=(5e-3, 0)), _rock(fdem))
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.run(1)
    assert body.shape.selfContact is not None
    assert plain.shape.selfContact is None


# --- a single joint against the kernel ----------------------------------------------------------

def _pull_single_joint(scene, v, rigid, steps_after=20, contact=None):
    """A left fixed, B pulled in +x at v: rigidly (all of B's nodes prescribed) or by its far node
    only. Runs until the joint has broken plus steps_after steps; returns (body, the joint's state
    (ArrayBody.joints), positions per step, the ledger invariant total + dissipated - boundary_work
    after the first step)."""
    import fdem
    body = fdem.add_body(_two_triangles(), _rock(fdem), fracture=_table2_joints(fdem))
    a_nodes, b_nodes = body.node_ids[:3], body.node_ids[3:]
    body.fix(a_nodes if rigid else [a_nodes[0]])
    body.set_velocity((v, 0.0), b_nodes if rigid else [b_nodes[0]])
    scene.engines = fdem.engines(contact=contact, dt="auto")
    history = [body.positions()]
    after, ledger0 = 0, None
    while after < steps_after:
        fdem.run(1)
        history.append(body.positions())
        if ledger0 is None:
            e = fdem.energy()
            ledger0 = e["total"] + e["dissipated"] - e["boundary_work"]
        if body.joint_broken()[0]:
            after += 1
        assert scene.iter < 200000
    return body, body.joints()[0], history, ledger0


def test_single_joint_pulled_rigidly_matches_kernel_step_for_step_and_dissipates_the_mode_I_energy(scene):
    import _fdem_kernels as K
    body, joint, history, _ = _pull_single_joint(scene, v=0.05, rigid=True)
    # The same node positions through the kernel's binding give the same state, bit for bit.
    params = K.JointParams(F_T, COH, PHI, G_I, G_II, P_F, "codes")
    state = K.JointElementState()
    local = body.joint_nodes()[0]
    for x in history[:-1]:  # the engine evaluates each step at the positions before the move
        r = K.joint_element_advance(params, joint["length"], state, x[local])
    assert state.broken and joint["broken"]
    assert r["dissipated"] == joint["dissipated"]
    assert [p.max_damage for p in state.points] == joint["damage"]
    # Mode I: the work per unit length is the notes' W (9.30 J/m^2 with the codes' factor 3).
    w = joint["dissipated"] / joint["length"]
    assert w == pytest.approx(_mode_I_work_per_length(), rel=1e-9)  # measured 3.5e-10
    assert _mode_I_work_per_length() == pytest.approx(9.30, abs=5e-3)
    # The ledger: the work through the prescribed nodes went into fracture.
    import fdem
    e = fdem.energy()
    # The ledger books the work the nodes did on the joint (doc/notes/ledger.md section 5), the same
    # trapezoid over the steps as the boundary's: equal to round-off. The law's own (Simpson)
    # integral differs from it by the steps' quadrature error (measured 3.9e-6).
    assert e["fracture"] == joint["ledger_work"]
    assert e["joint"] == 0.0
    assert e["boundary_work"] == pytest.approx(joint["ledger_work"], rel=1e-12)
    assert joint["ledger_work"] == pytest.approx(joint["dissipated"], rel=1e-5)
    crack, = body.cracks()
    assert crack["mode"] == "I" and crack["mode_angle"] == 0.0
    assert body.joints()[0]["broken"]


def test_single_joint_pulled_through_elastic_triangles_opens_from_one_end_and_closes_the_ledger(scene):
    """Only the far nodes are prescribed (A's held, B's pulled at 0.02 m/s): the joint nodes move
    by the dynamics of the elastic triangles. The symmetric opening is unstable: each triangle
    hinges about its far node, the crack runs from one end, and the joint breaks (2 of 3 points)
    with the last end point barely damaged. Each failed point has done the mode I work W exactly;
    the joint's dissipation is their Simpson sum, less than W h0 (measured 8.16 J/m^2 against 9.30)."""
    import fdem
    body, joint, _, ledger0 = _pull_single_joint(scene, v=0.02, rigid=False)
    W = _mode_I_work_per_length()
    failed = [k for k in range(3) if joint["failed"][k]]
    assert len(failed) == 2 and 1 in failed
    for k in failed:
        assert joint["work"][k] == pytest.approx(W, rel=5e-6)
    weights = (1 / 6, 2 / 3, 1 / 6)
    assert joint["dissipated"] == pytest.approx(joint["length"] * sum(w * a for w, a in zip(weights, joint["work"])), rel=1e-13)
    assert joint["dissipated"] / joint["length"] < W
    e = fdem.energy()
    closure = e["total"] + e["dissipated"] - e["boundary_work"] - ledger0
    assert abs(closure) < LEDGER_REL_SINGLE * e["boundary_work"]


# --- a free body tearing apart: momentum, ledger, save/load, threads ------------------------------

TEAR_STEPS = 1500
# Tolerances, each from a measurement (see the report of the fracture branch for the numbers):
LEDGER_REL_SINGLE = 2e-5    # ledger closure / boundary work, single joint pulled through its triangles (measured 9.9e-6)
LEDGER_REL_TEAR = 5e-3      # ledger drift / initial energy, tearing block at the recommended dt (measured 4.2e-3)
THREADS_ATOL = 1e-16        # node positions [m], one vs two OpenMP threads (measured 7.4e-18: the order of the force sums)
HANDOVER_JUMP = 1e-9         # ledger jump at the hand-over step / hand-over energy (measured 3.9e-11 energy; 4.4e-5 before the half step)
LEDGER_REL_IMPACT = 1.5e-3   # ledger drift / initial energy, block cracking under impact (measured 7.3e-4)
LEDGER_REL_SQUEEZE = 2e-3   # ledger drift / boundary work, UC at L/h = 5 to past the peak (measured 6.4e-4 at dt = 6e-8 s)
BAR_ABS = 0.02              # E_app/E of the jointed bar vs the notes' fit 1/(1 + 2.1 E/P_f) (measured 0.8385 vs 0.8264)


def _tearing_block(scene, v=4.0, contact="energy", damping=0.0):
    """A free fracturable block, its left half moving at -v, its right half at +v (x): zero
    momentum, the middle tears."""
    import fdem
    mesh = fdem.mesh.rectangle(2e-3, 1e-3, 0.5e-3, pattern="diagonal")
    body = fdem.add_body(mesh, _rock(fdem, damping=damping), fracture=_table2_joints(fdem))
    tri_x = body.reference_nodes[body.triangles][:, :, 0].mean(axis=1)
    right = np.repeat(tri_x > 1e-3, 3)  # per triangle, so its three own nodes (3 t .. 3 t + 2) move together
    assert (body.triangles.ravel() == np.arange(3 * len(tri_x))).all()
    body.set_velocities(np.where(right[:, None], [v, 0.0], [-v, 0.0]))
    scene.engines = fdem.engines(contact=contact, dt="auto")
    return body


def test_momentum_is_conserved_to_round_off_through_fracture(scene):
    import fdem
    body = _tearing_block(scene)
    m_v = body.mass() * 4.0
    p0 = body.momentum()
    worst = 0.0
    for _ in range(TEAR_STEPS // 50):
        fdem.run(50)
        worst = max(worst, np.abs(body.momentum() - p0).max())
    assert len(body.cracks()) > 0
    assert worst < 1e-13 * m_v


def _tear_ledger_drift(scene, dt_scale):
    import fdem
    body = _tearing_block(scene, damping=4300.0)
    scene.dt *= dt_scale
    fdem.run(1)
    e0 = fdem.energy()
    start = e0["total"] + e0["dissipated"] - e0["boundary_work"]
    worst = 0.0
    for _ in range(30):
        fdem.run(int(TEAR_STEPS / dt_scale) // 30)
        e = fdem.energy()
        worst = max(worst, abs(e["total"] + e["dissipated"] - e["boundary_work"] - start))
    assert len(body.cracks()) > 0 and e["fracture"] > 0 and e["joint"] >= 0
    return worst / start


def test_energy_ledger_closes_while_a_crack_forms_to_first_order_in_dt(scene):
    """kinetic + strain + joint + contact + dissipated (viscous, fracture) - boundary work stays
    constant to the integration error. At 8 m/s relative speed a joint crosses its peak opening
    (16 nm) in a tenth of a step, so the kinks of the law (peak, breakage) fall inside steps and
    the error is first order in dt (measured 4.2e-3, then 2.0e-3 at dt/2, 8.6e-4 at dt/4)."""
    coarse = _tear_ledger_drift(scene, 1.0)
    scene.reset()
    fine = _tear_ledger_drift(scene, 0.5)
    assert coarse < LEDGER_REL_TEAR
    assert fine < 0.6 * coarse


def test_save_load_mid_fracture_continues_bit_for_bit(scene, tmp_path):
    import fdem
    body = _tearing_block(scene)
    fdem.run(TEAR_STEPS // 3)
    assert 0 < len(body.cracks())  # mid-fracture: some joints broken, others damaged
    path = str(tmp_path / "mid.yade.gz")
    scene.save(path)
    fdem.run(TEAR_STEPS // 3)
    straight, cracks = body.positions(), len(body.cracks())
    scene.load(path)
    fdem.run(TEAR_STEPS // 3)
    np.testing.assert_array_equal(body.positions(), straight)
    assert len(body.cracks()) == cracks


THREADS_SCRIPT = """
import fdem
import test_fracture as T
body = T._tearing_block(O)
fdem.run(T.TEAR_STEPS)
result(dict(pos=body.positions().tolist(), cracks=len(body.cracks())))
"""


def test_one_and_two_threads_give_the_same_result():
    one, two = run_with_threads(THREADS_SCRIPT, 1), run_with_threads(THREADS_SCRIPT, 2)
    assert one["cracks"] == two["cracks"] > 0
    np.testing.assert_allclose(np.array(two["pos"]), np.array(one["pos"]), rtol=0, atol=THREADS_ATOL)


# --- intact body as a continuum; contact inside a fracturable body -------------------------------

def _bar_stiffness(scene, fracture, steps=6000, v=1e-4):
    """Pull the right end of a clamped 4 mm x 1 mm bar at v; the slope of the reaction on the
    clamped nodes against the end displacement over the second half [N/m per m]. The end stress
    stays below 0.02 f_t, where the joints' pre-peak parabola is linear to 0.5 %; 6000 steps are
    about 75 wave transits of the bar."""
    import fdem
    mesh = fdem.mesh.rectangle(4e-3, 1e-3, 0.5e-3, pattern="diagonal")
    body = fdem.add_body(mesh, _rock(fdem), fracture=_table2_joints(fdem) if fracture else None)
    left = body.nodes_where(lambda x, y: x < 1e-9)
    right = body.nodes_where(lambda x, y: x > 4e-3 - 1e-9)
    body.fix(left)
    body.set_velocity((v, 0.0), right, axes="x")
    scene.engines = fdem.engines(contact="energy", dt="auto")
    dt = scene.dt
    u, f = [], []
    def record():
        u.append(scene.iter * dt * v)
        f.append(body.forces(left)[:, 0].sum())  # the bar pulls its clamp in +x
    fdem.run(steps, every=10, callback=record)
    half = len(u) // 2
    slope = np.polyfit(u[half:], f[half:], 1)[0]
    return slope, body


def test_intact_fracturable_bar_behaves_as_the_continuum_softened_by_the_joint_compliance(scene):
    import fdem
    plain, _ = _bar_stiffness(scene, fracture=False)
    scene.reset()
    jointed, body = _bar_stiffness(scene, fracture=True)
    ratio = jointed / plain
    expected = 1 / (1 + 2.1 * E / P_F)  # the notes' fit for structured right-triangle meshes
    assert ratio == pytest.approx(expected, abs=BAR_ABS)
    assert ratio < 1
    assert not body.cracks()
    # triangles sharing only a vertex may touch, but their overlap is of second order (notes in fdem.fracture)
    e = fdem.energy()
    assert e["contact"] < 1e-12 * e["strain"]
    # joined pairs never became contacts (the body's table of contacts with itself: pairs a < b)
    joined = {(min(a, b), max(a, b)) for a, b in body.joint_elements().tolist()}
    inner = body.shape.selfContact
    assert inner is not None
    assert not joined & set(zip(inner.elements1, inner.elements2))


def test_fragments_of_one_body_contact_each_other_after_breakage(scene):
    """Break the single joint by pulling B away rigidly, then push B back into A: the two
    triangles of the same body now meet through the contact law."""
    import fdem
    body, joint, _, _ = _pull_single_joint(scene, v=0.05, rigid=True, contact="energy")
    assert joint["broken"] and body.joint_count == 1  # A and B joined by nothing now
    gap = body.positions()[3:, 0].min()
    assert gap > 0
    body.set_velocity((-0.5, 0.0), body.node_ids[3:])
    steps = int(math.ceil((gap + 0.5e-6) / (0.5 * scene.dt)))
    fdem.record_pairs()
    fdem.run(steps)
    inner = body.shape.selfContact  # the pairs of the body's elements in contact
    assert list(zip(inner.elements1, inner.elements2)) == [(0, 1)]
    assert np.linalg.norm(inner.normalForces[:2]) > 0
    assert fdem.energy()["contact"] > 0


def test_time_steps_report_the_joint_bound_and_which_bound_binds(scene):
    import fdem
    mesh = fdem.mesh.rectangle(2e-3, 2e-3, H, pattern="diagonal")
    fdem.add_body(mesh, _rock(fdem, damping=4300.0), fracture=_table2_joints(fdem))
    steps = fdem.time_steps()
    # right-triangle mesh: a corner node of mass rho h^2/6 carries two joints, each P_f + P_s (the slider
    # along the joint takes the contact's P_s = 62.5 GPa, phi > 0): 2 sqrt(m / 2 (P_f + P_s))
    h_min = min(np.linalg.norm(mesh.nodes[t[(i + 1) % 3]] - mesh.nodes[t[i]]) for t in mesh.triangles for i in range(3))
    assert steps["critical_joints"] == pytest.approx(2 * math.sqrt(RHO * h_min ** 2 / 6 / (2 * (P_F + 62.5e9))), rel=1e-12)
    assert steps["critical_combined"] < min(steps["critical_joints"], steps["critical_elements"])
    assert steps["binding"] in steps and steps["recommended"] <= 0.9 * steps["critical_combined"]
    assert 1.5e-8 < steps["critical_combined"]  # the paper's step is accepted
    O = scene
    O.engines = fdem.engines(dt=1.5e-8)
    assert O.dt == 1.5e-8
    with pytest.raises(ValueError, match="critical step"):
        fdem.engines(dt=1.01 * steps["critical_combined"])
    O.dt = 1.01 * steps["critical_combined"]
    with pytest.raises(RuntimeError, match="FDemMeshJoints: time step"):
        fdem.run(1)


@pytest.mark.parametrize("contact", ["energy", "munjiza"])
def test_joint_broken_in_compression_hands_over_to_contact_and_the_ledger_books_the_jump(scene, contact):
    """B is pressed into A (o = -0.1 um), then slid along the joint until it breaks in shear under
    compression. At that step the joint's stored energy goes to the fracture dissipation and the
    contact starts with the potential of the current overlap, booked as the hand-over."""
    import fdem
    body = fdem.add_body(_two_triangles(), _rock(fdem), fracture=_table2_joints(fdem))
    body.fix(body.node_ids[:3])
    body.set_velocity((-0.01, 0.0), body.node_ids[3:])
    scene.engines = fdem.engines(contact=contact, dt="auto")
    fdem.run(int(round(1e-7 / (0.01 * scene.dt))))  # about 0.1 um of closing
    assert max(body.joint_openings()[0]) < -5e-8 and not body.joint_broken()[0]
    body.set_velocity((0.0, 0.2), body.node_ids[3:])

    def invariant():
        e = fdem.energy()
        return e["total"] + e["dissipated"] - e["boundary_work"], e
    before, e_before = invariant()
    jumps = []
    while not body.joint_broken()[0]:
        # x_n and v_{n-1/2} of the step about to run: the contact's configurations at n and n - 1
        x_n = [body.positions()[body.triangles[t]] for t in (0, 1)]
        v_n = [body.velocities()[body.triangles[t]] for t in (0, 1)]
        fdem.run(1)
        after, e = invariant()
        jumps.append(after - before)
        before = after
        assert scene.iter < 100000
    inner = body.shape.selfContact
    assert list(zip(inner.elements1, inner.elements2)) == [(0, 1)]  # A and B in contact, the only pair
    assert e["handover"] > 0
    # The contact's force acts from x_n on, which the leapfrog's balance sees from the half step: the
    # hand-over is the mean of the pair's potential at x_n (the law's: the scene's contact energy, of
    # the one frictionless pair) and at x_{n-1} = x_n - dt v.
    potential = e["contact"]
    x_prev = [x - scene.dt * v for x, v in zip(x_n, v_n)]
    assert _pair_potential(contact, *x_n) == pytest.approx(potential, rel=1e-12)
    assert e["handover"] == pytest.approx((potential + _pair_potential(contact, *x_prev)) / 2, rel=1e-12)
    released = body.joints()[0]["released"]
    assert released > 0 and released > e["handover"]
    # The joint's booked work is the nodes' (its ledger work): the other steps close to round-off
    # (measured 1.4e-12 of the hand-over; 4.4e-5 with the law's own integral booked). The breaking
    # step's jump is the O(dx^2) of the hand-over at the half step, where the unbooked hand-over
    # would be a jump of the whole potential.
    typical = max(abs(j) for j in jumps[1:-1])  # the first step has the switch of the prescribed velocity
    assert typical < 1e-10 * e["handover"]
    assert abs(jumps[-1]) < HANDOVER_JUMP * e["handover"], (jumps[-1], e["handover"])
    crack, = body.cracks()
    assert crack["mode"] == "II"


def test_energy_ledger_closes_while_a_block_cracks_under_impact(scene):
    """A fracturable 3 mm block hits a fixed base at 15 m/s (energy-conserving contact, eta of
    Table 2): it cracks in mode I and bounces; the ledger drifts by 7.3e-4 of its energy (measured)."""
    import fdem
    rock = _rock(fdem, damping=4300.0)
    block = fdem.add_body(fdem.mesh.rectangle(3e-3, 3e-3, 0.5e-3, pattern="delaunay", origin=(0, 1e-6)), rock,
                          velocity=(0, -15.0), fracture=_table2_joints(fdem))
    fdem.add_body(fdem.mesh.rectangle(6e-3, 1e-3, 0.5e-3, origin=(-1.5e-3, -1e-3)), rock, fixed=True)
    scene.engines = fdem.engines(contact="energy", dt="auto")
    fdem.run(1)
    e0 = fdem.energy()
    start = e0["total"] + e0["dissipated"] - e0["boundary_work"]
    worst = 0.0
    for _ in range(40):
        fdem.run(100)
        e = fdem.energy()
        worst = max(worst, abs(e["total"] + e["dissipated"] - e["boundary_work"] - start))
    assert len(block.cracks()) > 0 and e["fracture"] > 0
    assert block.velocity()[1] > 0  # it bounced
    assert worst < LEDGER_REL_IMPACT * start


# --- vertex pairs ---------------------------------------------------------------------------------

def test_no_contact_inside_an_intact_body_and_vertex_pairs_released_after_breakage(scene):
    """A fracturable block squeezed between two plates before any joint breaks has no real
    contact between its own triangles (the joints hold edge and vertex neighbours); once it cracks,
    the ledger still closes (the vertex pairs' onset potential is booked as hand-over) to the
    integration error of breakage (first order in dt, as test_energy_ledger_closes_while_a_crack_forms)."""
    import fdem
    from fdem.cases import uniaxial
    sc = uniaxial.build("energy/paper", dt=4.0, L_over_h=5, plate_speed=0.5)
    sample = sc["sample"]

    def inner_real():
        inner = sample.shape.selfContact  # the pairs of the sample's elements in contact
        return len(inner.elements1) if inner is not None else 0

    fdem.run(1)
    e0 = fdem.energy()
    start = e0["total"] + e0["dissipated"] - e0["boundary_work"]
    fdem.run(3000)  # 0.18 % strain, 19 MPa: loaded, nothing broken yet
    assert not sample.joint_broken().any()
    assert inner_real() == 0
    e = fdem.energy()
    assert e["contact"] > 0 and e["joint"] > 0
    worst = 0.0
    for _ in range(60):  # to 1.2 % strain: past the peak (~0.66 %), cracked
        fdem.run(150)
        e = fdem.energy()
        worst = max(worst, abs(e["total"] + e["dissipated"] - e["boundary_work"] - start))
    assert sample.joint_broken().any()
    assert inner_real() > 0  # fragments touch
    assert worst < LEDGER_REL_SQUEEZE * e["boundary_work"], (worst, e["boundary_work"])
    # the open vertices FDemMeshJoints keeps agree with the joints: a vertex of the original mesh is
    # open where a joint on a mesh edge at it has broken
    vertex = np.frombuffer(sample.shape.getArray("elementVertex"), dtype=np.int32)
    is_open = np.frombuffer(sample.shape.getArray("vertexOpen"), dtype=np.int32)
    expected = np.zeros(len(is_open), dtype=np.int32)
    for j in np.flatnonzero(sample.joint_broken()):
        expected[vertex[sample.joint_nodes()[j, :2]]] = 1  # the joint's edge: its nodes 0 and 1 on element A
    np.testing.assert_array_equal(is_open, expected)
    assert is_open.any()
