"""fdem.add_body(contact_elements='boundary'): only triangles with a node on the mesh boundary take
part in the contact's broad phase (FDemMesh.elementContact). Where no body reaches past that layer
the run is the one with every triangle taking part (the interior ones could not have touched
anything); deeper, the interior is blind, as documented; bad values are refused."""
import numpy as np
import pytest

fdem = pytest.importorskip("fdem")


def _rock(**kw):
    return fdem.material(young=30e9, poisson=0.25, density=2700, **kw)


def _drop(scene, contact_elements):
    """A 10 mm block of 4 x 4 'cross' cells (64 triangles, 24 of them with no boundary node)
    landing at 1 m/s on a fixed slab of the same cells, friction 0.3."""
    rock = _rock(friction=0.3)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross").translated(0, 2e-6), rock,
                          velocity=(0.3, -1.0), contact_elements=contact_elements)
    slab = fdem.add_body(fdem.mesh.rectangle(0.03, 0.01, 0.0025, pattern="cross", origin=(-0.01, -0.01)), rock,
                         fixed=True, contact_elements=contact_elements)
    scene.engines = fdem.engines(contact="energy", dt="auto", gravity=(0, -9.81))
    return block, slab


def test_interior_triangles_get_no_bound_and_no_candidates(scene):
    block, slab = _drop(scene, "boundary")
    fdem.run(1)
    tris = block.triangles
    boundary_nodes = set(np.unique(fdem.mesh.Mesh(block.reference_nodes, tris).boundary_edges()))
    for in_contact, t in zip(block.in_broad_phase(), tris):
        assert in_contact == bool(boundary_nodes & set(int(n) for n in t))
    assert (~block.in_broad_phase()).sum() == 24
    assert (~slab.in_broad_phase()).sum() > 0
    assert slab.shape.elementContact == [int(c) for c in slab.in_broad_phase()]  # the attribute saved with the scene
    table = scene.interactions[block.body_id, slab.body_id].phys  # body 1: the block (the lower id)
    candidates = table.candidateElements
    assert candidates and len(candidates) == table.candidatePairs
    interior = (np.flatnonzero(~block.in_broad_phase()), np.flatnonzero(~slab.in_broad_phase()))
    assert not any(a in interior[0] or b in interior[1] for a, b in candidates)


def test_boundary_layer_run_equals_the_all_triangles_run(scene):
    """Landing with friction, rebound and flight (1000 steps, in contact over ~100 of them): the
    positions, velocities, contact forces and ledger of 'boundary' equal those of 'all' to round-off
    of the force sums (the pairs come in another order)."""
    def run(contact_elements):
        scene.reset()
        block, slab = _drop(scene, contact_elements)
        forces = []
        fdem.run(1000, 5, lambda: forces.append(block.contact_force(slab)))
        return block.positions(), block.velocities(), np.array(forces), fdem.energy()

    p_all, v_all, f_all, e_all = run("all")
    p_bnd, v_bnd, f_bnd, e_bnd = run("boundary")
    assert (np.abs(f_all[:, 1]) > 0).sum() >= 10, "in contact over many samples"
    np.testing.assert_allclose(p_bnd, p_all, rtol=0, atol=1e-13 * 0.01)
    np.testing.assert_allclose(v_bnd, v_all, rtol=0, atol=1e-9 * np.abs(v_all).max())
    np.testing.assert_allclose(f_bnd, f_all, rtol=0, atol=1e-9 * np.abs(f_all).max())
    for key in ("kinetic", "strain", "contact", "friction", "total"):
        assert abs(e_bnd[key] - e_all[key]) <= 1e-9 * abs(e_all["total"]), key


def test_penetration_past_the_boundary_layer_is_not_seen(scene):
    """What 'boundary' gives up: a small triangle body placed in the middle of a 4 x 4-cell block
    (inside a triangle with no boundary node) overlaps it; with every triangle bounded the pair is
    a contact (held as contained: one triangle inside the other), with 'boundary' there is no pair,
    not even a candidate."""
    def pairs(contact_elements):
        scene.reset()
        rock = _rock()
        block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025, pattern="cross"), rock, fixed=True,
                              contact_elements=contact_elements)
        c = np.array([0.0045, 0.004])  # in the right-hand triangle of cell (1, 1), whose nodes are all interior
        small = fdem.add_body(fdem.mesh.Mesh(c + 1e-4 * np.array([[0, 0], [1, 0], [0, 1]]), [[0, 1, 2]]), rock)
        scene.engines = fdem.engines(contact="energy", dt="auto")
        fdem.allow_initial_overlap()  # the penetration under test
        fdem.run(1, allow_contained=True)
        table = scene.interactions[block.body_id, small.body_id].phys
        return len(table.elements1), fdem.engine("mesh_contact").containedPairs, table.candidatePairs

    in_contact, contained, candidates = pairs("all")
    assert (in_contact, contained) == (1, 1) and candidates > 0
    assert pairs("boundary") == (0, 0, 0)


@pytest.mark.parametrize("value", ["interior", None, True])
def test_bad_contact_elements_is_refused(scene, value):
    with pytest.raises(ValueError, match=r"contact_elements = .* must be one of"):
        fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), _rock(), contact_elements=value)


def test_boundary_contact_elements_refused_for_a_fracturable_body(scene):
    joints = fdem.joints(f_t=2e6, c=4e6, phi=0.5, G_I=10.0, G_II=50.0, P_f=3e11)
    with pytest.raises(ValueError, match=r"contact_elements = 'boundary' needs a body without fracture"):
        fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), _rock(), fracture=joints, contact_elements="boundary")


def test_contact_flags_are_saved_with_the_scene(scene, tmp_path):
    """FDemMesh.elementContact goes with O.save: a run of 'boundary' saved and loaded mid-way
    continues as the straight run, bit for bit, with the same elements left out."""
    block, slab = _drop(scene, "boundary")
    fdem.run(150)
    path = str(tmp_path / "mid.yade.gz")
    scene.save(path)
    fdem.run(150)
    straight = block.positions().copy(), block.velocities().copy(), fdem.energy()
    flags = block.in_broad_phase().copy()
    scene.load(path)
    assert scene.iter == 150
    np.testing.assert_array_equal(block.in_broad_phase(), flags)
    assert (~flags).sum() == 24
    fdem.run(150)
    np.testing.assert_array_equal(block.positions(), straight[0])
    np.testing.assert_array_equal(block.velocities(), straight[1])
    assert fdem.energy() == straight[2]
    assert straight[2]["friction"] > 0  # it landed and slid: the run went through contact


@pytest.mark.parametrize("flags, match", [
    (np.ones(3, dtype=np.int32), r"elementContact holds 3 entries, not 1 per element \(8\)"),
    (np.full(8, 2, dtype=np.int32), r"element 0 has elementContact = 2 \(0 or 1\)"),
])
def test_bad_contact_flags_are_refused(scene, flags, match):
    body = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), _rock())
    body.shape.setArray("elementContact", flags)
    with pytest.raises(ValueError, match=match):
        body.shape.validate()


def test_contact_flags_refused_on_a_fracturable_body(scene):
    joints = fdem.joints(f_t=2e6, c=4e6, phi=0.5, G_I=10.0, G_II=50.0, P_f=3e11)
    body = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), _rock(), fracture=joints)
    body.shape.setArray("elementContact", np.ones(len(body.triangles), dtype=np.int32))
    with pytest.raises(ValueError, match=r"elementContact is set on a body whose elements contact each other \(joints\)"):
        body.shape.validate()
