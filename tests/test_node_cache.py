"""The node cache of FDemTriangle (its nodes' states and ids, filled by FDemElasticity, which the
contact functors read instead of going through the node bodies): purely derived from
``FDemTriangle.nodes``. The same steps with it as without it, bit for bit; a node whose state
object is replaced mid-run stops the run, naming it. A mechanism of the node-body core only (the array
core has no node bodies): these tests go with that core."""
import numpy as np
import pytest

fdem = pytest.importorskip("fdem")


def _impact(scene):
    """A 10 mm block at 2 m/s hitting a free slab obliquely, friction 0.3 (normal and shear forces,
    sliding and sticking pairs), the default (variational) distribution."""
    rock = fdem.material(young=30e9, poisson=0.25, density=2700, friction=0.3)
    block = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.0025).translated(0, 1e-6), rock, velocity=(1.0, -2.0),
                          core="bodies")
    slab = fdem.add_body(fdem.mesh.rectangle(0.04, 0.01, 0.0025, origin=(-0.015, -0.01)), rock, core="bodies")
    scene.engines = fdem.engines(contact="energy", dt="auto")
    return block, slab, int(round(1e-5 / scene.dt))  # landing (from step ~18), rebound (~step 120) and flight


def _triangles(scene):
    from yade.wrapper import FDemTriangle
    return [b.shape for b in scene.bodies if isinstance(b.shape, FDemTriangle)]


def test_steps_through_the_cache_equal_steps_through_the_nodes(scene):
    """Assigning a triangle's nodes clears its cache, so that the next step's contact functors read
    the node bodies themselves: doing so for every triangle before every step gives the positions,
    velocities and ledger of the cached run, bit for bit, through an impact with real contacts."""
    block, slab, steps = _impact(scene)
    real = []
    fdem.run(steps, 1, lambda: real.append(scene.interactions.countReal()))
    assert sum(n > 0 for n in real) > 50, "in contact over many steps"
    cached = (block.positions(), block.velocities(), slab.positions(), slab.velocities(), fdem.energy())

    scene.reset()
    block, slab, steps = _impact(scene)
    tris = _triangles(scene)
    for _ in range(steps):
        for t in tris:
            t.nodes = list(t.nodes)  # the cache is empty on each step's contact functors
        fdem.run(1)
    uncached = (block.positions(), block.velocities(), slab.positions(), slab.velocities(), fdem.energy())
    for a, b in zip(cached[:4], uncached[:4]):
        np.testing.assert_array_equal(a, b)
    assert cached[4] == uncached[4]


def test_reassigned_nodes_are_the_ones_the_contact_reads(scene):
    """A triangle given other node bodies (here its own nodes' copies, moved 1 m away) is read at
    the new ones from the next step on: its block no longer touches the slab there."""
    from yade.wrapper import Body, FDemNode
    from yade.minieigenHP import Vector3
    block, slab, steps = _impact(scene)
    while not scene.interactions.countReal() and scene.iter < steps:  # the first touch
        fdem.run(1)
    real = [i for i in scene.interactions if i.isReal]
    assert real
    tri = scene.bodies[real[0].id1].shape
    copies = []
    for n in tri.nodes:
        c = Body(shape=FDemNode(), material=n.material, groupMask=0)
        c.state.pos = n.state.pos + Vector3(0, 1.0, 0)
        c.state.mass = n.state.mass
        c.state.blockedDOFs = "xyzXYZ"
        scene.bodies.append(c)
        copies.append(c)
    tri.nodes = copies
    assert [tuple(x) for x in (c.state.pos for c in tri.nodes)] == [tuple(c.state.pos) for c in copies]
    fdem.run(1)
    assert not scene.interactions.has(real[0].id1, real[0].id2) or not scene.interactions[real[0].id1, real[0].id2].isReal


def test_replaced_node_state_stops_the_run_naming_it(scene):
    """O.bodies[i].state = another State (instead of setting its attributes) is seen on the next
    step: a RuntimeError naming the element and its nodes, not a silent step on the old state."""
    from yade.wrapper import State
    block, slab, _ = _impact(scene)
    fdem.run(10)
    nid = int(block.node_ids[0])
    old = scene.bodies[nid].state
    new = State()
    new.pos, new.vel, new.mass, new.blockedDOFs = old.pos, old.vel, old.mass, "zXYZ"
    scene.bodies[nid].state = new
    with pytest.raises(RuntimeError, match=rf"a node body of element body #\d+ \(nodes .*\b{nid}\b.*\) was replaced"):
        fdem.run(1)
