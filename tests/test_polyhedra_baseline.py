"""The comparison baseline fdem.polyhedra: YADE's stock rigid polyhedra contact on 2D prisms.

Run under scripts/yade-fdem --python -m pytest (one OpenMP thread). Stiffnesses: "soft" tests set kn
so that the static penetration is 2e-9 m, 100 times CGAL's DISTANCE_LIMIT (see the module notes:
the paper's penalties give resting penetrations of ~1e-12 m, which the stock intersection cannot
resolve; test_paper_penalty_resting_contact_flickers documents that).
"""
import math

import numpy as np
import pytest

SIDE, RHO = 0.01, 2700.0


@pytest.fixture
def ph(scene):
    from fdem import polyhedra
    return polyhedra


def square(x0, y0, side=SIDE):
    return [(x0, y0), (x0 + side, y0), (x0 + side, y0 + side), (x0, y0 + side)]


def soft_material(ph, friction, g=9.81, penetration=2e-9):
    """kn such that a resting SIDE square penetrates by ``penetration``."""
    kn = RHO * SIDE * SIDE * g / (SIDE * penetration)
    return ph.material(young=30e9, poisson=0.25, density=RHO, friction=friction, normal_penalty=kn, penalty_length=1.0)


def test_prism_mass_inertia_and_dofs(ph):
    mat = soft_material(ph, 0.0)
    tri = ph.add_prism([(0, 0), (0.03, 0), (0, 0.01)], mat, thickness=0.01)
    assert tri.mass() == pytest.approx(RHO * 0.5 * 0.03 * 0.01, rel=1e-12)  # per unit thickness
    assert tri.centroid() == pytest.approx([0.01, 0.01 / 3], rel=1e-12)
    # polar moment of a right triangle about its centroid: A (a^2 + b^2) / 18
    izz = RHO * 0.01 * 0.5 * 0.03 * 0.01 * (0.03 ** 2 + 0.01 ** 2) / 18
    assert tri.state.inertia[2] == pytest.approx(izz, rel=1e-12)
    assert tri.state.blockedDOFs == "zXY"
    assert sorted(map(tuple, np.round(tri.vertices(), 12))) == sorted([(0, 0), (0.03, 0), (0, 0.01)])
    fixed = ph.add_prism(square(0.1, 0), mat, fixed=True)
    assert fixed.thickness == 0.01 and fixed.state.blockedDOFs == "xyzXYZ"
    with pytest.raises(ValueError, match="thickness"):
        ph.add_prism(square(0.2, 0), mat, thickness=1.0)


def test_mapping_of_the_fdem_penalty(ph):
    import fdem
    # 'cross' squares: boundary triangles h^2/4 on edges h, so S_d / L = h / 4
    ell = ph.mesh_penalty_length(fdem.mesh.rectangle(SIDE, SIDE, 0.001, pattern="cross"))
    assert ell == pytest.approx(0.25e-3, rel=1e-9)
    mat = ph.material(young=30e9, poisson=0.25, density=RHO, friction=0.3, normal_penalty=90e9, shear_penalty=45e9,
                      penalty_length=ell, shear_pairs=10)
    kn, ks = ph.stiffness(mat)
    assert kn == pytest.approx(90e9 / ell) and ks == pytest.approx(10 * 45e9)
    assert mat.frictionAngle == pytest.approx(math.atan(0.3))
    with pytest.raises(ValueError, match="penalty_length is required"):
        ph.material(young=30e9, poisson=0.25, density=RHO)


def test_resting_prism_carries_its_weight(ph, scene):
    g = 9.81
    mat = soft_material(ph, 0.5, g)
    weight = RHO * SIDE * SIDE * g
    d = ph.static_penetration(mat, weight, SIDE)
    assert d == pytest.approx(2e-9)
    base = ph.add_prism([(-0.02, -0.01), (0.03, -0.01), (0.03, 0), (-0.02, 0)], mat, fixed=True, thickness=SIDE)
    block = ph.add_prism(square(0, -d), mat)
    scene.engines = ph.engines(gravity=(0, -g), dt=1e-7)
    forces = []
    ph.run(2000, 1, lambda: forces.append(block.contact_force(base)))
    forces = np.array(forces)
    # started in equilibrium: the overlap volume is exact to round-off, nothing moves
    assert np.abs(forces[:, 1] / weight - 1).max() < 1e-6
    assert np.abs(forces[:, 0]).max() < 1e-6 * weight
    assert abs(block.centroid()[1] - (0.005 - d)) < 1e-12
    assert np.linalg.norm(block.velocity()) < 1e-9


def test_paper_penalty_resting_contact_flickers(ph, scene):
    """Documented limitation: with the paper's P_n = 90 GPa mapped to kn = P_n / (h / 4), a resting
    10 mm block penetrates 7e-13 m, below what CGAL's intersection resolves (DISTANCE_LIMIT =
    2e-11 m): it falls in to ~3e-10 m before the overlap is found and is thrown out by ~100 times
    its weight; the contact flickers (measured: 4 % of the steps in contact, peaks ~470 W)."""
    g = 9.81
    mat = ph.material(young=30e9, poisson=0.25, density=RHO, normal_penalty=90e9, penalty_length=0.25e-3)
    weight = RHO * SIDE * SIDE * g
    d = ph.static_penetration(mat, weight, SIDE)
    assert d < ph.DISTANCE_LIMIT
    base = ph.add_prism([(-0.02, -0.01), (0.03, -0.01), (0.03, 0), (-0.02, 0)], mat, fixed=True, thickness=SIDE)
    block = ph.add_prism(square(0, -d), mat)
    scene.engines = ph.engines(gravity=(0, -g), dt=3e-8)
    fy = []
    ph.run(20000, 1, lambda: fy.append(block.contact_force(base)[1]))
    fy = np.array(fy)
    assert np.mean(fy > 0) < 0.5
    assert fy.max() > 10 * weight


def test_sliding_prism_decelerates_at_mu_g(ph, scene):
    """A 10 mm block sliding at 0.1 m/s on a fixed slab, mu = 0.5: dv/dt = -mu g while it slides.
    Released flat, the rigid block rocks undamped on its contact (friction torque; F_n varies by
    tens of percent at ~7 kHz), so the instantaneous friction is mu F_n(t) and only its mean is
    mu m g; a linear fit over 8 ms (~50 rocking periods) leaves the residual of the last partial
    period: measured 0.09 %, asserted 1 %."""
    mu, g, v0 = 0.5, 9.81, 0.1
    mat = soft_material(ph, mu, g)
    d = ph.static_penetration(mat, RHO * SIDE * SIDE * g, SIDE)
    ph.add_prism([(-0.02, -0.01), (0.08, -0.01), (0.08, 0), (-0.02, 0)], mat, fixed=True, thickness=SIDE)  # base
    block = ph.add_prism(square(0, -d), mat, velocity=(v0, 0))
    scene.engines = ph.engines(gravity=(0, -g), dt=1e-6)
    t, v = [], []

    def sample():
        t.append(scene.time)
        v.append(block.velocity()[0])

    ph.run(8000, 10, sample)
    t, v = np.array(t), np.array(v)
    assert v[-1] > 0  # still sliding (stops at v0 / (mu g) = 20 ms)
    slope = np.polyfit(t, v, 1)[0]
    assert slope == pytest.approx(-mu * g, rel=1e-2)
    assert abs(block.rotation()) < 1e-5


def test_frictionless_collision_conserves_momentum(ph, scene):
    """Paper 3.1 with the paper's penalty mapped (kn = 90 GPa / 0.25 mm): rigid elastic squares
    exchange their velocities. Momentum: the law adds equal and opposite forces, so only round-off
    (asserted 1e-12 relative). The contact lasts 0.6 us = 20 steps of 3e-8 s; switching the force on
    and off inside a step costs the kinetic energy ~0.2 % (measured 0.18 %, asserted 0.5 %) and
    leaves Block-1 with 0.1 % of v0."""
    v0 = 0.5
    mat = ph.material(young=30e9, poisson=0.25, density=RHO, normal_penalty=90e9, penalty_length=0.25e-3)
    a = ph.add_prism(square(0, 0), mat, velocity=(v0, 0), thickness=SIDE)
    b = ph.add_prism(square(SIDE + 1e-5, 0), mat)
    scene.engines = ph.engines(dt=3e-8)
    p0 = ph.momentum([a, b])
    e0 = ph.kinetic_energy([a, b])
    dp, touched = [], []

    def sample():
        dp.append(np.linalg.norm(ph.momentum([a, b]) - p0))
        touched.append(b.contact_force(a)[0])

    ph.run(1500, 1, sample)
    assert max(touched) > 0 and touched[-1] == 0.0  # they met and separated
    assert max(dp) < 1e-12 * np.linalg.norm(p0)
    assert abs(a.velocity()[0]) < 2e-3 * v0
    assert b.velocity()[0] == pytest.approx(v0, rel=2e-3)
    assert ph.kinetic_energy([a, b]) == pytest.approx(e0, rel=5e-3)


def test_non_convex_outline_raises(ph):
    import fdem
    from fdem.mesh import Mesh
    mat = soft_material(ph, 0.0)
    with pytest.raises(ValueError, match="not convex.*reflex"):
        ph.add_prism([(0, 0), (0.02, 0), (0.02, 0.01), (0.01, 0.01), (0.01, 0.02), (0, 0.02)], mat)  # L shape
    with pytest.raises(ValueError, match="not convex"):
        ph.convex_outline([(0, 0), (0.01, 0.01), (0.01, 0), (0, 0.01)])  # bow tie
    star = [(math.cos(a), math.sin(a)) for a in np.arange(5) * 4 * math.pi / 5]
    with pytest.raises(ValueError, match="winds 2"):
        ph.convex_outline(star)  # pentagram: every turn to the left, but twice around
    with pytest.raises(ValueError, match="zero area"):
        ph.convex_outline([(0, 0), (1, 1), (2, 2)])
    two = Mesh([(0, 0), (1, 0), (0, 1), (2, 0), (3, 0), (2, 1)], [(0, 1, 2), (3, 4, 5)])
    with pytest.raises(ValueError, match="loop"):
        ph.convex_outline(two)
    # accepted: a clockwise outline, and a meshed rectangle (collinear boundary nodes dropped)
    assert ph.convex_outline([(0, 0), (0, 1), (1, 1), (1, 0)]).tolist() == [[1, 0], [1, 1], [0, 1], [0, 0]]
    rect = ph.convex_outline(fdem.mesh.rectangle(0.02, 0.01, 0.001, pattern="cross"))
    assert len(rect) == 4


def test_stock_law_shares_shear_force_between_contacts(ph, scene):
    """Documented defect of the stock law (Polyhedra.hpp:286, Polyhedra_02.cpp:262-301): the shear
    force lives in the functor member ``shearForce``, and each contact starts from
    ``rotate(shearForce)`` -- the shear force of the contact handled just before, not its own
    (``phys.shearForce`` is written, never read). Block B rests on the base while block A slides on
    it (A's contact is handled first): every step B inherits A's friction mu F_n (along -x), and
    only its own shear increment -ks du can cancel it, so B is dragged along -x at the creep speed
    v = mu F_n / (ks dt) that makes ks v dt = mu F_n (measured within 0.1 %), even with one thread.
    Alone on the base, B stays put. (With two OpenMP threads the contacts also race: an
    observation, measured as a different creep and once a single-step force of 1.3e5 N/m on A; not
    asserted.) This test asserts the defect, so that a fixed YADE shows up."""
    from fdem.cases import shear_defect
    assert scene.numThreads == 1
    built = shear_defect.build("polyhedra")
    a, b = built["a"], built["b"]
    ks = built.info["ks"]
    xb0, va0 = b.centroid()[0], a.velocity()[0]
    ph.run(5000)
    creep = (b.centroid()[0] - xb0) / scene.time
    assert creep == pytest.approx(shear_defect.defect_creep_velocity(ks, scene.dt), rel=0.05)
    # A is unaffected (it rocks, as in test_sliding_prism_decelerates_at_mu_g: measured 0.4 % over 5 ms)
    assert (va0 - a.velocity()[0]) / scene.time == pytest.approx(shear_defect.deceleration(), rel=1e-2)
    # the same B alone on the base
    b = shear_defect.build("polyhedra")["b"]
    scene.bodies.erase(built["a"].id)
    xb0 = b.centroid()[0]
    ph.run(5000)
    assert abs(b.centroid()[0] - xb0) < 1e-12


def test_wedge_balances_the_normal_force_and_the_friction_torque(ph):
    """The stock contact is a linear Winkler foundation (F = kn x overlap area at its centroid): the
    wedge's overlap carries F_n and puts it e = ratio x lever down-slope of the face's middle."""
    kn, length, lever, fn = 1e13, SIDE, SIDE / 2, 2.0
    for ratio in (0.0, 0.2, 1 / 3, 0.4, 0.577):
        trailing, leading = ph.wedge(fn, ratio, kn, length, lever)
        if trailing >= 0:  # trapezoid from depth `trailing` at x = 0 to `leading` at x = L
            area = 0.5 * length * (trailing + leading)
            centre = length * (trailing + 2 * leading) / (3 * (trailing + leading))
        else:  # the trailing end lifted: a triangle from the zero crossing to x = L
            contact = length * leading / (leading - trailing)
            area = 0.5 * contact * leading
            centre = length - contact / 3
        assert kn * area == pytest.approx(fn, rel=1e-12)
        assert centre - length / 2 == pytest.approx(ratio * lever, rel=1e-12, abs=1e-15)
        assert (trailing < 0) == (ratio * lever > length / 6)
    assert ph.wedge(fn, 0.0, kn, length, lever) == (fn / (kn * length),) * 2
    with pytest.raises(ValueError, match="tips the block over"):
        ph.wedge(fn, 1.0, kn, length, lever)


def test_equilibrium_square_is_a_square_at_the_wedge_depths(ph):
    psi = math.radians(30)
    tangent = np.array([math.cos(psi), -math.sin(psi)])
    normal = np.array([math.sin(psi), math.cos(psi)])
    corner = np.array([0.0, 0.06])
    outline, (trailing, leading) = ph.equilibrium_square(corner, tangent, SIDE, 2.0, 0.4, 1e13)
    assert (trailing, leading) == ph.wedge(2.0, 0.4, 1e13, SIDE, SIDE / 2)
    edges = np.roll(outline, -1, axis=0) - outline
    assert np.linalg.norm(edges, axis=1) == pytest.approx([SIDE] * 4, rel=1e-12)
    assert edges[0] @ edges[1] == pytest.approx(0, abs=1e-18)
    assert -(outline[0] - corner) @ normal == pytest.approx(trailing, rel=1e-9)
    assert -(outline[1] - corner) @ normal == pytest.approx(leading, rel=1e-9)


def test_engines_labels_energy_and_time_steps_follow_fdem(ph, scene):
    """fdem.engine() finds the stock engines by fdem's labels; energy() has fdem.energy()'s keys; a
    step above the estimated critical one is refused, capped_dt caps it at 0.9 of it."""
    import fdem
    from yade.wrapper import InsertionSortCollider, Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, NewtonIntegrator
    g = 9.81
    mat = soft_material(ph, 0.3, g)
    ph.add_prism([(-0.02, -0.01), (0.03, -0.01), (0.03, 0), (-0.02, 0)], mat, fixed=True, thickness=SIDE)
    d = ph.static_penetration(mat, RHO * SIDE * SIDE * g, SIDE)
    block = ph.add_prism(square(0, -d), mat, velocity=(0.05, 0))
    steps = ph.time_steps()
    assert steps["recommended"] == pytest.approx(0.9 * steps["critical_contact"]) == ph.stable_dt()
    assert ph.capped_dt(2 * steps["critical_contact"]) == (pytest.approx(0.9 * steps["critical_contact"]), True)
    assert ph.capped_dt(1e-7) == (1e-7, False)
    with pytest.raises(ValueError, match="critical step"):
        ph.engines(dt=2 * steps["critical_contact"])
    scene.engines = ph.engines(gravity=(0, -g), dt=1e-6)
    assert isinstance(fdem.engine("collider"), InsertionSortCollider)
    assert isinstance(fdem.engine("contact_law"), Law2_PolyhedraGeom_PolyhedraPhys_Volumetric)
    assert isinstance(fdem.engine("newton"), NewtonIntegrator)
    ph.run(200)
    e = ph.energy()
    assert set(e) == {"kinetic", "strain", "contact", "gravity", "dissipated", "friction", "boundary_work", "total"}
    assert e["strain"] == e["boundary_work"] == 0.0
    assert e["kinetic"] == pytest.approx(block.kinetic_energy(), rel=1e-12)
    assert e["gravity"] == pytest.approx(block.mass() * g * block.centroid()[1], rel=1e-12)
    # sliding at mu: the friction work is mu m g times the distance slid (to the rocking's few %)
    slid = block.centroid()[0] - SIDE / 2
    assert e["dissipated"] == pytest.approx(0.3 * RHO * SIDE * SIDE * g * slid, rel=0.05)
    assert e["total"] == e["kinetic"] + e["contact"] + e["gravity"]
    # the protocol's forces: the contact force of the base is the resultant, gravity apart
    assert block.contact_force() == pytest.approx(block.resultant_force(), rel=1e-12, abs=1e-12)


def test_no_unhandled_switch_case_warnings(tmp_path):
    """Polyhedra_support.cpp warns 'Unhandled switch case:0' for every pair it meets without a cached
    separating plane (benign: its regular test follows); fdem.polyhedra.engines silences that file."""
    import os
    import subprocess
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = "import fdem\nfrom fdem.cases import shear_defect\nshear_defect.build('polyhedra')\nfdem.run(200)\nprint('ran')\n"
    run = subprocess.run([os.path.join(repo, "scripts", "yade-fdem"), "--python", "-c", code], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.split()[-1] == "ran", run.stderr[-2000:]
    assert "Unhandled switch case" not in run.stdout + run.stderr  # 2 such lines in 200 steps without the level
