# SPDX-License-Identifier: GPL-2.0-or-later
"""The case modules fdem.cases.incline, .resting, .collision and .shear_defect: analytical values,
meshes, and builds for every model they support (run under scripts/yade-fdem --python -m pytest)."""
import inspect
import math

import numpy as np
import pytest

from fdem import models


def test_incline_analytical_solution():
    from fdem.cases import incline
    g, psi = incline.G, incline.PSI
    assert incline.acceleration(0.0) == pytest.approx(g / 2, rel=1e-15)  # sin 30 deg
    assert incline.acceleration(0.2) == pytest.approx(g * (0.5 - 0.2 * math.sqrt(3) / 2), rel=1e-15)
    assert incline.acceleration(0.8) == 0.0  # mu > tan 30 deg: sticks
    m = incline.block_mass()
    assert m == pytest.approx(2700 * 1e-4, rel=1e-15)
    assert incline.analytical_forces(0.2, m) == pytest.approx((m * g * math.cos(psi), 0.2 * m * g * math.cos(psi)))
    assert incline.analytical_forces(0.8, m) == pytest.approx((m * g * math.cos(psi), m * g * math.sin(psi)))
    t = 1e-3
    assert incline.displacement(0.0, t) == pytest.approx(g / 4 * t * t, rel=1e-15)
    assert incline.velocity(0.0, t) == pytest.approx(g / 2 * t, rel=1e-15)
    # the leapfrog's first full kick: offset dt / t
    assert incline.leapfrog_displacement(0.0, t, 1e-7) / incline.displacement(0.0, t) == pytest.approx(1 + 1e-4)
    assert incline.TANGENT @ incline.NORMAL == pytest.approx(0, abs=1e-16)


def test_incline_meshes():
    from fdem.cases import incline
    lx = incline.HEIGHT / math.tan(incline.PSI)
    for layout in incline.LAYOUTS:
        m = incline.incline_mesh(incline.HEIGHT_QUICK, layout=layout)
        assert m.areas().sum() == pytest.approx(0.5 * incline.HEIGHT_QUICK ** 2 / math.tan(incline.PSI), rel=1e-12)
        assert (m.areas() > 0).all()
    banded = incline.incline_mesh()
    assert banded.areas().sum() == pytest.approx(0.5 * lx * incline.HEIGHT, rel=1e-12)
    assert len(banded.boundary_edges()) < len(incline.incline_mesh(layout="uniform").boundary_edges()) + 1
    block = incline.block_mesh()
    assert block.areas().sum() == pytest.approx(incline.SIDE ** 2, rel=1e-12)
    # its lower edge lies on the incline, from the start corner down the slope
    low = block.nodes[np.abs((block.nodes - incline.top()) @ incline.NORMAL) < 1e-12]
    assert ((low - incline.start_corner()) @ incline.TANGENT).min() == pytest.approx(0, abs=1e-15)
    assert ((low - incline.start_corner()) @ incline.TANGENT).max() == pytest.approx(incline.SIDE, rel=1e-12)
    with pytest.raises(ValueError, match="layout"):
        incline.incline_mesh(layout="fine")
    with pytest.raises(ValueError, match="too short"):
        incline.incline_mesh(0.004)


def _parameters(f):
    return [(p.name, p.kind, p.default) for p in inspect.signature(f).parameters.values()]


def _same_signatures(protocol, cls, names):
    """The protocol's methods among ``names`` take the same parameters in ``cls`` (``fixed`` is an
    attribute, a property in both classes)."""
    for name in names:
        if name == "fixed":
            assert isinstance(getattr(cls, name), property)
            continue
        assert _parameters(getattr(protocol, name)) == _parameters(getattr(cls, name)), name


def test_both_bodies_follow_the_body_protocol(scene):
    """ArrayBody and Prism are fdem.body.Body, with the protocol's signatures."""
    from fdem import body
    from fdem.arrays import ArrayBody
    from fdem.cases import resting
    from fdem.polyhedra import Prism
    for model in ("energy/paper", "polyhedra"):
        built = resting.build(model)
        for b in built.bodies.values():
            assert isinstance(b, body.Body)
        assert built["slab"].fixed and not built["block"].fixed
        assert built["block"].mass() == pytest.approx(resting.block_mass(), rel=1e-12)
    _same_signatures(body.Body, ArrayBody, body.PROTOCOL)
    _same_signatures(body.Body, Prism, body.PROTOCOL)


def test_incline_builds_every_model(scene):
    """Every model at the paper's parameters, on the quick Block-2: not capped, and the rigid block
    starts in static equilibrium (the stock law's first force is F_n = m g cos psi)."""
    import fdem
    from fdem.cases import incline
    for model in incline.MODELS:
        built = incline.build(model, mu=0.4, height=incline.HEIGHT_QUICK)
        assert built.model == model and built.dt == incline.DT and not built.capped
        assert scene.dt == incline.DT
        block = built["block"]
        fdem.run(1)
        fn_a, _ = incline.analytical_forces(0.4, incline.block_mass())
        fn = block.contact_force(built["incline"]) @ incline.NORMAL
        if model == "polyhedra/soft":  # resolved overlap: exact to the tilt's cosine
            assert fn == pytest.approx(fn_a, rel=1e-6)
        if models.is_polyhedra(model):
            assert block.resultant_force() == pytest.approx(block.contact_force(), rel=1e-12)
            assert built.info["start_depths"][0] < 0  # mu = 0.4: the up-slope corner lifted
        else:
            assert built.info["triangles_moving"] == block.shape.elementCount


def test_time_step_above_a_bound_is_capped(scene):
    import fdem
    from fdem.cases import collision, incline
    built = incline.build("energy/paper", dt=100.0, height=incline.HEIGHT_QUICK)
    steps = fdem.time_steps()
    assert built.capped and built.dt == pytest.approx(0.9 * min(steps["critical_elements"], steps["critical_contact"]))
    built = collision.build("polyhedra", dt=100.0)
    assert built.capped and built.dt == pytest.approx(0.9 * built.info["critical_dt"])


def test_collision_builds_and_refuses_the_soft_polyhedra(scene):
    from fdem.cases import collision
    with pytest.raises(ValueError, match="polyhedra/soft.*resting weight"):
        collision.build("polyhedra/soft")
    with pytest.raises(ValueError, match="'rigid'"):
        collision.build("rigid")
    for model in collision.MODELS:
        built = collision.build(model)
        p = built["block1"].momentum() + built["block2"].momentum()
        assert p == pytest.approx([collision.block_mass() * collision.V0, 0], rel=1e-12)
        assert not built.capped and built.dt == collision.DT
    assert collision.build("energy/paper").info["triangles"] == collision.PAPER_TRIANGLES
    assert collision.touch_time() == pytest.approx(2e-3)
    # the rigid spring kn L: half a period of the reduced mass
    kn, m = 3.6e14, collision.block_mass()
    assert collision.rigid_contact_time(kn, m) == pytest.approx(math.pi / math.sqrt(2 * kn * collision.SIDE / m))


def test_resting_and_shear_defect_refuse_what_they_cannot_build(scene):
    from fdem.cases import resting, shear_defect
    with pytest.raises(ValueError, match="munjiza/x"):
        resting.build("munjiza/x")
    with pytest.raises(ValueError, match="energy/paper"):
        shear_defect.build("energy/paper")
    with pytest.raises(ValueError, match="mesh = 2"):
        shear_defect.build("polyhedra", mesh=2.0)
