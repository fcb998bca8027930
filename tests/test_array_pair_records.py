# The per-pair records of the array core (FDemMeshContact.recordPairs, FDemMeshPair, read by
# ArrayBody.contact_pairs) against the node-body core's interactions (DiscreteBody.contact_pairs) on
# the same scenes; nothing recorded unless asked; the records' forces add up to the table's total.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import fdem  # noqa: E402
from fdem.cases import incline, mesh_sensitivity, tangential  # noqa: E402
from yade import O  # noqa: E402
from yade.wrapper import FDemMeshPair  # noqa: E402

ARRAY_MODELS = fdem.models.ARRAY_MODELS
EPS = np.finfo(float).eps
OVERLAP_KEYS = ("area", "gradient", "point", "sliding")


def sorted_pairs(p):
    """The records in the order of the element pairs (the cores list them in different orders)."""
    order = np.lexsort((p["other_elements"], p["elements"]))
    return {k: v[order] for k, v in p.items()}


def records(build, core, steps, names=("block1", "block2")):
    """Body ``names[0]``'s pairs with ``names[1]``, those seen from ``names[1]``, and the two
    bodies' positions stacked, after ``steps`` of the scene ``build(core)``."""
    scene = build(core)
    fdem.record_pairs()
    fdem.run(steps)
    a, b = scene[names[0]], scene[names[1]]
    return sorted_pairs(a.contact_pairs(b)), sorted_pairs(b.contact_pairs(a)), np.vstack([a.positions(), b.positions()])


def expected_keys(model):
    return {"elements", "other_elements", "normal_force", "shear_force"} | (
        set(OVERLAP_KEYS) if model.startswith("energy") else set())


# Every DOF prescribed: both cores put the same nodes and velocities into the same kernels, so each
# pair's record is the same to the last bit (only the sums over pairs differ by their order).
PRESCRIBED = {
    "mesh_sensitivity": (lambda model: lambda core: mesh_sensitivity.build(model, structured=5e-3, core=core), 200),
    "tangential": (lambda model: lambda core: tangential.build(model, velocity=0.1, core=core), 800),
}


@pytest.mark.parametrize("case", PRESCRIBED)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_pair_records_equal_the_node_body_interactions(scene, model, case):
    make, steps = PRESCRIBED[case]
    old, old_reverse, _ = records(make(model), "bodies", steps)
    new, new_reverse, _ = records(make(model), "arrays", steps)
    assert set(new) == set(old) == expected_keys(model)
    assert len(new["elements"]) >= 2
    for k in old:
        np.testing.assert_array_equal(new[k], old[k], err_msg=k)
        np.testing.assert_array_equal(new_reverse[k], old_reverse[k], err_msg=k)
    # the same pairs seen from the other body: the reaction, and the gradient of a translation of it
    back = sorted_pairs(new_reverse | {"elements": new_reverse["other_elements"], "other_elements": new_reverse["elements"]})
    np.testing.assert_array_equal(back["normal_force"], -new["normal_force"])
    np.testing.assert_array_equal(back["shear_force"], -new["shear_force"])
    if model.startswith("energy"):
        np.testing.assert_array_equal(back["gradient"], -new["gradient"])
        np.testing.assert_array_equal(back["area"], new["area"])
        assert np.all(new["area"] > 0)
    if model == "munjiza" and case == "tangential":  # its edge slides make a tangential force (paper Fig. 10)
        assert np.abs(new["shear_force"]).max() > 0


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_pair_records_of_a_sliding_block_within_round_off(scene, model):
    """The block slides down the incline on free nodes: the cores' positions may differ by the
    round-off of the contact forces' summation order (tests/test_array_cases.py, 64 ulps), and each
    pair's record by what that difference dx makes of it (forces: dF/dx ~ P_n |grad S|^2 / S_d, a
    few P_n for a side contact; the area: |grad S| dx, at most the element size times dx; the
    contact point: dx, its edges crossing at right angles) plus a few ulps of its own evaluation."""
    steps = 400
    build = lambda core: incline.build(model, height=incline.HEIGHT_QUICK, core=core)  # noqa: E731
    old, _, x_old = records(build, "bodies", steps, ("block", "incline"))
    new, _, x_new = records(build, "arrays", steps, ("block", "incline"))
    dx = np.abs(x_new - x_old).max()
    assert dx <= 64 * EPS * np.abs(x_old).max()
    np.testing.assert_array_equal(new["elements"], old["elements"])
    np.testing.assert_array_equal(new["other_elements"], old["other_elements"])
    assert len(new["elements"]) >= 4  # the block's bottom elements on the incline's

    def within(key, per_dx):
        assert np.abs(new[key] - old[key]).max() <= per_dx * dx + 8 * EPS * np.abs(old[key]).max(), key
    within("normal_force", 8 * incline.PN)
    within("shear_force", 8 * incline.PN)
    # friction acts: the shear force holds back the slide, which goes along incline.TANGENT (down the slope)
    assert (new["shear_force"].sum(axis=0) @ incline.TANGENT) < 0
    if model.startswith("energy"):
        np.testing.assert_array_equal(new["sliding"], old["sliding"])
        assert new["sliding"].any()  # mu = 0.2 < tan 30 deg: the block slides at the Coulomb cap
        within("area", incline.SIZE)
        within("gradient", 8)
        within("point", 8)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_nothing_recorded_unless_asked(scene, model):
    s = tangential.build(model, velocity=0.1, core="arrays")
    fdem.run(800)
    tables = [I.phys for I in O.interactions.all() if isinstance(I.phys, FDemMeshPair)]
    assert tables and len(tables[0].elements1) >= 2  # in contact
    fields = ("normalForces", "shearForces", "areas", "gradients", "contactPoints", "sliding")
    assert all(len(getattr(t, f)) == 0 for t in tables for f in fields)
    with pytest.raises(RuntimeError, match="recordPairs"):
        s["block1"].contact_pairs(s["block2"])
    fdem.record_pairs()
    fdem.run(1)
    assert len(tables[0].normalForces) == 2 * len(tables[0].elements1)
    fdem.record_pairs(False)  # turned off again: the last records go
    fdem.run(1)
    assert all(len(getattr(t, f)) == 0 for t in tables for f in fields)


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_pair_forces_add_up_to_the_total(scene, model):
    """The records hold -F_n r and -F_s t (Munjiza: the resultants) of each pair, forceOn2 the sum
    of its nodal forces on body 2's elements: equal but for the round-off of that sum (a few ulps
    of each pair's largest nodal force, which is of the order of the pair's force). The depth
    potential records minus its force on body 1, as the node-body law does; the kernel's gradients
    sum to zero only to u L/w of the largest, w = 2 S/perimeter >~ S/L the overlap's thickness
    (tests/test_depth_kernel.py, test_total_force_and_moment_vanish): here S ~ 1e-14 m^2, a
    penetration of 1e-12 m, so that floor is ~1e-6 of the force (measured 3e-9)."""
    s = incline.build(model, height=incline.HEIGHT_QUICK, core="arrays")
    fdem.record_pairs()
    fdem.run(400)
    I = O.interactions[s["block"].body_id, s["incline"].body_id]
    table = I.phys
    pair = np.array(table.normalForces).reshape(-1, 2) + np.array(table.shearForces).reshape(-1, 2)
    total = np.array([table.forceOn2[0], table.forceOn2[1]])
    assert len(pair) >= 2 and np.linalg.norm(total) > 0
    scale = np.linalg.norm(pair, axis=1).sum()
    bound = 8 * EPS * scale
    if model == "energy/depth":
        L = max(np.linalg.norm(b.reference_nodes[t] - b.reference_nodes[np.roll(t, -1, axis=1)], axis=2).max()
                for b in (s["block"], s["incline"]) for t in [b.triangles])
        bound += EPS * L ** 2 / np.min(table.areas) * np.linalg.norm(pair, axis=1).max()
    assert np.abs(pair.sum(axis=0) - total).max() <= bound
    # and what contact_pairs gives the block is the force of the incline on it, contact_force's
    p = s["block"].contact_pairs(s["incline"])
    f = (p["normal_force"] + p["shear_force"]).sum(axis=0)
    assert np.abs(f - s["block"].contact_force(s["incline"])).max() <= bound
