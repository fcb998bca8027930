# The per-pair records of the array core (FDemMeshContact.recordPairs, FDemMeshPair, read by
# ArrayBody.contact_pairs): the overlap kernel's result on the nodes the step saw, action and
# reaction from either body, the Coulomb cap of a sliding block; nothing recorded unless asked; the
# records' forces add up to the table's total.
# Run with scripts/yade-fdem --python -m pytest (the `scene` fixture gives a fresh O).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

pytest.importorskip("yade", reason="needs YADE: run under scripts/yade-fdem --python -m pytest")
import _fdem_kernels as K  # noqa: E402
import fdem  # noqa: E402
from fdem.cases import incline, mesh_sensitivity, tangential  # noqa: E402
from yade import O  # noqa: E402
from yade.wrapper import FDemMeshPair  # noqa: E402

ARRAY_MODELS = fdem.models.ARRAY_MODELS
EPS = np.finfo(float).eps
OVERLAP_KEYS = ("area", "gradient", "point", "sliding")


def sorted_pairs(p):
    """The records in the order of the element pairs (elements, then the other body's elements)."""
    order = np.lexsort((p["other_elements"], p["elements"]))
    return {k: v[order] for k, v in p.items()}


def records(scene, steps, names=("block1", "block2")):
    """Body ``names[0]``'s pairs with ``names[1]``, those seen from ``names[1]``, and the two bodies'
    positions that the last of ``steps`` steps saw (before its leapfrog) and after it."""
    fdem.record_pairs()
    a, b = scene[names[0]], scene[names[1]]
    fdem.run(steps - 1)
    seen = np.vstack([a.positions(), b.positions()])
    fdem.run(1)
    return sorted_pairs(a.contact_pairs(b)), sorted_pairs(b.contact_pairs(a)), seen


def expected_keys(model):
    return {"elements", "other_elements", "normal_force", "shear_force"} | (
        set(OVERLAP_KEYS) if model.startswith("energy") else set())


# Every DOF prescribed: the nodes' positions and velocities are those the scene prescribes.
PRESCRIBED = {
    "mesh_sensitivity": (lambda model: mesh_sensitivity.build(model, structured=5e-3), 200),
    "tangential": (lambda model: tangential.build(model, velocity=0.1), 800),
}


@pytest.mark.parametrize("case", PRESCRIBED)
@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_pair_records_are_the_overlap_kernels_on_the_nodes_the_step_saw(scene, model, case):
    make, steps = PRESCRIBED[case]
    s = make(model)
    new, new_reverse, seen = records(s, steps)
    a, b = s["block1"], s["block2"]
    assert set(new) == expected_keys(model)
    assert len(new["elements"]) >= 2
    if model.startswith("energy"):  # area, grad S and P, bit for bit (the lower body id's element the contactor)
        xa, xb = seen[:len(a.reference_nodes)], seen[len(a.reference_nodes):]
        sign = 1.0 if a.body_id < b.body_id else -1.0  # grad S of a translation of block1's element
        for k, (i, j) in enumerate(zip(new["elements"], new["other_elements"])):
            ea, eb = xa[a.triangles[i]], xb[b.triangles[j]]
            o = K.triangle_overlap(ea, eb) if sign > 0 else K.triangle_overlap(eb, ea)
            assert new["area"][k] == o["area"]
            assert tuple(new["gradient"][k]) == tuple(sign * float(c) for c in o["grad"])
            assert tuple(new["point"][k]) == tuple(float(c) for c in o["point"])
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
def test_pair_records_of_a_sliding_block(scene, model):
    """The block slides down the incline on free nodes (mu = 0.2 < tan 30 deg): its bottom elements
    on the incline's, the shear forces holding back the slide, every pair at the Coulomb cap
    |F_s| = mu |F_n| (the per-pair potentials: measured within 5e-17 of |F_n|; the depth potential's
    record of the normal force includes its normals' share, which the cap does not see)."""
    s = incline.build(model, height=incline.HEIGHT_QUICK)
    new, _, _ = records(s, 400, ("block", "incline"))
    assert len(new["elements"]) >= 4  # the block's bottom elements on the incline's
    # friction acts: the shear force holds back the slide, which goes along incline.TANGENT (down the slope)
    assert (new["shear_force"].sum(axis=0) @ incline.TANGENT) < 0
    if model.startswith("energy"):
        assert new["sliding"].any()  # mu = 0.2 < tan 30 deg: the block slides at the Coulomb cap
        if model != "energy/depth":
            fn, fs = (np.linalg.norm(new[k][new["sliding"]], axis=1) for k in ("normal_force", "shear_force"))
            assert np.abs(fs - incline.MU * fn).max() <= 8 * EPS * fn.max()


def test_contact_elements_are_the_pairs_in_contact_without_records(scene):
    """ArrayBody.contact_elements: which elements of one body touch the other, from either side, the
    pairs contact_pairs records; empty for two bodies that do not touch."""
    s = tangential.build("energy/paper", velocity=0.1)
    a, b = s["block1"], s["block2"]
    fdem.run(799)
    mine, theirs = a.contact_elements(b)
    assert mine.dtype == theirs.dtype == np.int64 and len(mine) == fdem.engine("mesh_contact").contactPairs >= 2
    back = b.contact_elements(a)
    np.testing.assert_array_equal(back[0], theirs)
    np.testing.assert_array_equal(back[1], mine)
    fdem.record_pairs()
    fdem.run(1)
    p = a.contact_pairs(b)
    np.testing.assert_array_equal(a.contact_elements(b)[0], p["elements"])
    np.testing.assert_array_equal(a.contact_elements(b)[1], p["other_elements"])
    O.reset()
    mat = fdem.material(young=1e9, poisson=0.25, density=1000)
    far = [fdem.add_body(fdem.mesh.rectangle(1.0, 1.0, 0.5, origin=(2.0 * k, 0.0)), mat) for k in range(2)]
    O.engines = fdem.engines(contact="energy", dt="auto")
    fdem.run(1)
    assert [len(e) for e in far[0].contact_elements(far[1])] == [0, 0]


@pytest.mark.parametrize("model", ARRAY_MODELS)
def test_nothing_recorded_unless_asked(scene, model):
    s = tangential.build(model, velocity=0.1)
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
    potential records minus its force on body 1; the kernel's gradients
    sum to zero only to u L/w of the largest, w = 2 S/perimeter >~ S/L the overlap's thickness
    (tests/test_depth_kernel.py, test_total_force_and_moment_vanish): here S ~ 1e-14 m^2, a
    penetration of 1e-12 m, so that floor is ~1e-6 of the force (measured 3e-9)."""
    s = incline.build(model, height=incline.HEIGHT_QUICK)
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
