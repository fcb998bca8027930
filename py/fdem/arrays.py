"""Deformable bodies held as arrays: one YADE body per discrete body, its nodes and elements in an
:class:`FDemMesh` (structure of arrays), stepped by :class:`FDemMeshStep`.

``fdem.add_body(mesh, material)`` builds one and returns an :class:`ArrayBody`: the body protocol
of :mod:`fdem.body` (``positions``, ``velocities``, ``mass``, ``centroid``, ``momentum``), the verbs
(``fix``, ``set_velocity``, ``release``, ``nodes_where``, ``nodes_on``), numpy views of the arrays
(``masses``, ``forces``, ``stresses``, ``jacobians``), the element pairs in contact with another
body (``contact_elements``, numpy) and, per such pair, ``contact_pairs`` (the records of
:attr:`FDemMeshContact.recordPairs`, which :func:`fdem.record_pairs` turns on). Node ids are the
mesh's node indices (0 .. N-1), not YADE body
ids.

A fracturable body (``fracture=fdem.joints(...)``) gives every element its own three nodes and holds
a cohesive joint on every interior edge of the mesh in the same :class:`FDemMesh` (``joints``,
``jointElements``, ``jointLength``, ``elementVertex``), stepped by :class:`FDemMeshJoints`; its
pieces meet through :class:`FDemMeshContact` once the joints between them break (the rules of
:mod:`fdem.fracture`).

Distributed runs (:mod:`fdem.mpi`) take whole mesh bodies per rank; the body-level and depth
potentials, which need every body on one rank, are refused there by name.
"""
import numpy as np
from yade import O
from yade.wrapper import Body, FDemMesh, FDemMeshPair

from . import _preflight

from .body import LumpedNodes, pair_table
from ._engine_scheme import ELEMENT_MASK, engine
from ._numbers import finite_number as _finite_number

PRESCRIBED_X, PRESCRIBED_Y = 1, 2
_AXES = {"x": PRESCRIBED_X, "y": PRESCRIBED_Y, "xy": PRESCRIBED_X | PRESCRIBED_Y}


def build(index, nodes, triangles, masses, material, velocity, fixed, fracture=None, mesh_triangles=None, pieces=None,
          in_contact=None):
    """Append the YADE body of discrete body ``index`` (a checked mesh: nodes N x 2, counter-clockwise
    triangles M x 3, lumped masses N; ``velocity`` (2,) or one per node) and return its
    :class:`ArrayBody`. A fracturable body: ``fracture`` its joint law, ``nodes`` and ``triangles``
    those of :func:`fdem.fracture.separate_triangles` of the mesh, whose ``mesh_triangles`` give the
    joints. A group (:func:`fdem.add_group`): ``pieces``, per element its piece, and an
    :class:`ArrayGroup` returned. ``in_contact``: per element whether it takes part in contact
    (:attr:`FDemMesh.elementContact`; None: every element)."""
    shape = FDemMesh(discreteBody=index)
    nodes = np.ascontiguousarray(nodes, dtype=np.float64)
    shape.setArray("refPos", nodes)
    shape.setArray("pos", nodes)
    vel = np.zeros_like(nodes) if fixed else np.ascontiguousarray(np.broadcast_to(np.asarray(velocity, dtype=np.float64), nodes.shape))
    shape.setArray("vel", vel)
    shape.setArray("mass", np.ascontiguousarray(masses, dtype=np.float64))
    shape.setArray("prescribed", np.full(len(nodes), PRESCRIBED_X | PRESCRIBED_Y if fixed else 0, dtype=np.int32))
    shape.setArray("triangles", np.ascontiguousarray(triangles, dtype=np.int32).ravel())
    if fracture is not None:
        _set_joints(shape, nodes, fracture, mesh_triangles)
    if pieces is not None:
        shape.setArray("elementPiece", np.ascontiguousarray(pieces, dtype=np.int32))
    if in_contact is not None:
        shape.setArray("elementContact", np.ascontiguousarray(in_contact, dtype=np.int32))
    shape.validate()
    b = Body(shape=shape, material=material, groupMask=ELEMENT_MASK)  # NewtonIntegrator leaves it at rest: FDemMeshStep moves the nodes
    c = nodes.mean(axis=0)
    b.state.pos = (c[0], c[1], 0)
    b.state.mass = 0
    b.state.blockedDOFs = "xyzXYZ"
    body_id = int(O.bodies.append(b))
    if pieces is not None:
        return ArrayGroup(index, body_id, material, pieces)
    return ArrayBody(index, body_id, material)


def _set_joints(shape, nodes, law, mesh_triangles):
    """A joint on every interior edge of ``mesh_triangles`` between the separated elements of ``shape``
    (element t has nodes 3 t, 3 t + 1, 3 t + 2; node order as FDemMesh.joints')."""
    from .fracture import interior_edges
    if law.id < 0:
        O.materials.append(law)  # where fdem.run's check of changed parameters finds it
    _preflight.remember_material(law)
    e = interior_edges(mesh_triangles)
    tA, iA, tB, iB = e.T
    n0, n1 = 3 * tA + iA, 3 * tA + (iA + 1) % 3
    n2, n3 = 3 * tB + iB, 3 * tB + (iB + 1) % 3  # B runs the edge the other way: its node iB + 1 faces n0
    shape.jointLaw = law
    shape.setArray("elementVertex", np.ascontiguousarray(mesh_triangles, dtype=np.int32).ravel())
    shape.setArray("jointElements", np.ascontiguousarray(np.stack([tA, tB], axis=1), dtype=np.int32).ravel())
    shape.setArray("jointLength", np.ascontiguousarray(np.linalg.norm(nodes[n1] - nodes[n0], axis=1)))
    shape.setArray("joints", np.ascontiguousarray(np.stack([n0, n1, n2, n3], axis=1), dtype=np.int32).ravel())


class ArrayBody(LumpedNodes):  # follows fdem.body.Body
    """Handle on one deformable body held as arrays (:class:`FDemMesh` in YADE body ``body_id``).

    Velocities are the integrator's (leapfrog half-step) values; :func:`fdem.energy` gives the
    whole-step energy ledger of the scene. The handle keeps no copy of the arrays: every view
    (``reference_nodes``, ``triangles``, ``positions()``, ...) reads them from the shape."""

    def __init__(self, index, body_id, material):
        self.index = index
        self.body_id = body_id
        self.material = material
        self.node_sets = {}  # name -> node indices, from the mesh's node sets (add_body)

    def __repr__(self):
        return f"<fdem.ArrayBody {self.index}: {self.shape.nodeCount} nodes, {self.shape.elementCount} triangles>"

    @property
    def shape(self):
        """The :class:`FDemMesh` holding the arrays."""
        return O.bodies[self.body_id].shape

    @property
    def reference_nodes(self):
        """Reference (undeformed) node positions (N x 2) [m] (:attr:`FDemMesh.refPos`, a copy)."""
        return self._array("refPos", columns=2)

    @property
    def triangles(self):
        """Three node indices per element, counter-clockwise (M x 3, int32; :attr:`FDemMesh.triangles`, a copy)."""
        return self._array("triangles", np.int32, 3)

    @property
    def node_ids(self):
        """Node indices 0 .. N-1 (what :meth:`fix`, :meth:`set_velocity` and :meth:`release` take)."""
        return list(range(self.shape.nodeCount))

    def _array(self, name, dtype=np.float64, columns=None):
        a = np.frombuffer(self.shape.getArray(name), dtype=dtype)
        return a.reshape(-1, columns) if columns else a

    def positions(self):
        """Current node positions (N x 2) [m]."""
        return self._array("pos", columns=2)

    def velocities(self):
        """Node velocities (N x 2) [m/s]."""
        return self._array("vel", columns=2)

    def masses(self):
        """Lumped node masses (N,) [kg/m]."""
        return self._array("mass")

    def forces(self, nodes=None):
        """Total nodal forces of the last step on ``nodes`` (indices; default all), gravity excluded
        (len x 2) [N/m]."""
        f = self._array("force", columns=2)
        return f if nodes is None else f[self._node_indices(nodes)]

    def loads(self):
        """The permanent nodal loads (N x 2) [N/m] that every step adds to the nodes' forces (zeros
        where none was set; :attr:`FDemMesh.load`)."""
        f = self._array("load", columns=2)
        return f if len(f) else np.zeros((self.shape.nodeCount, 2))

    def set_loads(self, forces, nodes=None):
        """Replace the permanent loads on ``nodes`` (indices; default all) by ``forces`` [N/m]: one
        (2,) load for every listed node, or one row each (len(nodes) x 2). Every step adds a node's
        load to its force until it is changed (YADE's ``O.forces.setPermF`` of a node); on a
        prescribed DOF it moves nothing and is part of the reaction. The ledger books its work in
        ``boundary_work`` (:func:`fdem.energy`). ValueError naming a bad shape, value or node index."""
        idx = self._node_indices(nodes)
        try:
            f = np.array(forces, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{self!r}.set_loads: forces = {forces!r} is not an array of numbers ({e})") from None
        if f.shape == (2,):
            f = np.broadcast_to(f, (len(idx), 2))
        elif f.shape != (len(idx), 2):
            raise ValueError(f"{self!r}.set_loads: forces of shape {f.shape}; expected (2,) or ({len(idx)}, 2), "
                             f"one row per listed node")
        bad = np.flatnonzero(~np.isfinite(f).all(axis=1))
        if len(bad):
            raise ValueError(f"{self!r}.set_loads: the load {f[bad[0]].tolist()} on node {int(idx[bad[0]])} is not finite")
        load = self.loads().copy()
        load[idx] = f
        self.shape.setArray("load", np.ascontiguousarray(load))

    def in_broad_phase(self):
        """Per element, whether it takes part in the contact's broad phase (M,) bool: all but the
        interior ones of ``add_body(..., contact_elements='boundary')`` (:attr:`FDemMesh.elementContact`)."""
        flags = self._array("elementContact", dtype=np.int32)
        return flags.astype(bool) if len(flags) else np.ones(self.shape.elementCount, dtype=bool)

    def prescribed(self):
        """Per node, the prescribed DOFs: bit 0 x, bit 1 y (N,)."""
        return self._array("prescribed", dtype=np.int32)

    def jacobians(self):
        """J = A/A0 of every element at the last step (M,)."""
        return self._array("jacobian")

    def strain_energy(self):
        """Strain energy of the body's elements at the last step [J/m]."""
        return float(self._array("strainEnergy").sum())

    def stresses(self):
        """Cauchy stress of every element (M x 2 x 2) at the last step [Pa]."""
        s = self._array("stress", columns=3)
        return np.stack([s[:, [0, 2]], s[:, [2, 1]]], axis=1)

    def contact_force(self, other=None):
        """Total contact force (2,) of ``other`` (an :class:`ArrayBody`; None: every other body) on
        this body at the last step [N/m], from the contact tables of its body pairs."""
        f = np.zeros(2)
        for I in O.interactions.withBodyAll(self.body_id):  # the pairs are not "real": no IGeom
            partner = I.id2 if I.id1 == self.body_id else I.id1
            if not isinstance(I.phys, FDemMeshPair) or (other is not None and partner != other.body_id):
                continue
            on2 = np.array([I.phys.forceOn2[0], I.phys.forceOn2[1]])  # on the pair's higher body id
            f += on2 if self.body_id == max(I.id1, I.id2) else -on2
        return f

    def _pair_table(self, other):
        """The :class:`FDemMeshPair` of this body and ``other`` (an empty one where they have none)
        and whether this body is its body 2 (the higher id)."""
        if other.body_id == self.body_id:
            return self.shape.selfContact or FDemMeshPair(), False
        # a rank of a distributed run (fdem.mpi) may lack the other body (interactions.has would abort)
        held = O.bodies[other.body_id] is not None and O.interactions.has(self.body_id, other.body_id)
        I = O.interactions[self.body_id, other.body_id] if held else None
        table = I.phys if I is not None and isinstance(I.phys, FDemMeshPair) else FDemMeshPair()
        return table, self.body_id > other.body_id

    def contact_elements(self, other):
        """Which elements of this body touch ``other`` (an :class:`ArrayBody`) at the last step: two
        int arrays (P,), this body's element and the other's of each element pair in contact (indices
        into ``triangles``), from their contact table (no :func:`fdem.record_pairs` needed).
        ``other`` this body itself: the pairs inside it (a group's pieces, a fracturable body's
        broken pieces), each once, its lower element first."""
        table, is2 = self._pair_table(other)
        e1, e2 = np.array(table.elements1, dtype=np.int64), np.array(table.elements2, dtype=np.int64)
        return (e2, e1) if is2 else (e1, e2)

    def contact_pairs(self, other):
        """The element pairs of this body and ``other`` (an :class:`ArrayBody`) in contact at the
        last step, one row each, from their :class:`FDemMeshPair` table: a dict of numpy arrays as
        :func:`fdem.body.pair_table` describes.
        Needs the records of :attr:`FDemMeshContact.recordPairs` (:func:`fdem.record_pairs`):
        RuntimeError without them."""
        if other.body_id == self.body_id:
            raise ValueError(f"{self!r}.contact_pairs: other is this body (the pairs inside one body are in its FDemMesh.selfContact)")
        contact = engine("mesh_contact")
        if not contact.recordPairs:
            raise RuntimeError(f"{self!r}.contact_pairs: FDemMeshContact.recordPairs is off, so no pair is recorded: "
                               "call fdem.record_pairs() before running")
        table, is2 = self._pair_table(other)  # is2: this body is the table's body 2, the higher id
        e1, e2 = np.array(table.elements1, dtype=np.int64), np.array(table.elements2, dtype=np.int64)
        if len(table.normalForces) != 2 * len(e1):  # stepped before recordPairs was set
            raise RuntimeError(f"{self!r}.contact_pairs: the table of the last step holds {len(e1)} pairs but "
                               f"{len(table.normalForces) // 2} records: run a step with recordPairs on first")
        overlap = {}
        if contact.law == "energy":
            overlap = dict(area=table.areas, gradient=table.gradients, point=table.contactPoints, sliding=table.sliding)
        return pair_table(e2 if is2 else e1, e1 if is2 else e2, table.normalForces, table.shearForces,
                          np.full(len(e1), is2), **overlap)

    @property
    def joint_count(self):
        """Number of cohesive joints (0 unless the body is fracturable)."""
        return self.shape.jointCount

    def joint_nodes(self):
        """The four node indices of every joint (J x 4: A's edge 0 -> 1, then B's facing nodes 2, 3)."""
        return self._array("joints", dtype=np.int32, columns=4)

    def joint_elements(self):
        """Elements A and B of every joint (J x 2)."""
        return self._array("jointElements", dtype=np.int32, columns=2)

    def joint_broken(self):
        """Whether each joint has broken (J,) bool."""
        return self._array("jointBroken", dtype=np.int32).astype(bool)

    def joint_damage(self):
        """Largest damage D_max at the three Simpson points of every joint (J x 3)."""
        return self._array("jointDamage", columns=3)

    def joint_openings(self):
        """Opening o at the three Simpson points of every joint at the last step (J x 3) [m]."""
        return self._array("jointOpening", columns=3)

    def joint_slips(self):
        """Slip s at the three Simpson points of every joint at the last step (J x 3) [m]."""
        return self._array("jointSlip", columns=3)

    def joint_lengths(self):
        """Reference length h0 of every joint (J,) [m]."""
        return self._array("jointLength")

    def joint_work(self):
        """Work of the tractions so far at the three Simpson points of every joint, the law's own
        integral (J x 3) [J/m^2]."""
        return self._array("jointWork", columns=3)

    def joint_failed(self):
        """Whether each Simpson point of every joint has failed (J x 3) bool."""
        return self._array("jointFailed", dtype=np.int32, columns=3).astype(bool)

    def joint_ledger_work(self):
        """Work the nodes did on every joint so far, the trapezoid over the steps that the energy
        ledger books (J,) [J/m]."""
        return self._array("jointLedgerWork")

    def joints(self):
        """Per joint a dict as :func:`fdem.fracture.joint_states`; ``id`` the joint's index, and the
        arrays' ``length``, per point ``work`` and ``failed``, ``ledger_work`` and ``released``."""
        broken, damage = self.joint_broken(), self.joint_damage()
        opening, slip = self.joint_openings(), self.joint_slips()
        stored, dissipated = self._array("jointStored"), self._array("jointDissipated")
        if len(stored) != len(broken):  # before the first step
            stored, dissipated = np.zeros(len(broken)), np.zeros(len(broken))
        length, work, failed = self.joint_lengths(), self.joint_work(), self.joint_failed()
        ledger, released = self.joint_ledger_work(), self._array("jointReleased")
        return [{"id": j, "triangles": tuple(int(t) for t in tri), "damage": list(damage[j]), "broken": bool(broken[j]),
                 "opening": list(opening[j]), "slip": list(slip[j]), "stored_energy": float(stored[j]),
                 "dissipated": float(dissipated[j]), "length": float(length[j]), "work": list(work[j]),
                 "failed": [bool(f) for f in failed[j]], "ledger_work": float(ledger[j]), "released": float(released[j])}
                for j, tri in enumerate(self.joint_elements())]

    def cracks(self):
        """The broken joints, per joint a dict as :func:`fdem.fracture.cracks`; ``id`` the joint's index."""
        from .fracture import crack_record
        x = self.positions()
        at, modes = self._array("jointBrokenAt", dtype=np.int32), self._array("jointModes", columns=2)
        nodes, released = self.joint_nodes(), self._array("jointReleased")
        return [crack_record(int(j), x[nodes[j]], int(at[j]), modes[j, 0], modes[j, 1], float(released[j]))
                for j in np.flatnonzero(self.joint_broken())]

    def resultant_force(self):
        """Total force (2,) on the body's nodes after the last step, gravity excluded [N/m]."""
        return self.forces().sum(axis=0)

    @property
    def fixed(self):
        """True when every node is held in x and y."""
        return bool(np.all(self.prescribed() == PRESCRIBED_X | PRESCRIBED_Y))

    def nodes_where(self, condition):
        """Indices (a list of ints) of the nodes whose reference position satisfies ``condition(x, y)``
        (numpy-vectorised)."""
        ref = self.reference_nodes
        x, y = ref[:, 0], ref[:, 1]
        return [int(i) for i in np.flatnonzero(np.asarray(condition(x, y), dtype=bool))]

    def nodes_on(self, name):
        """Indices (a list of ints) of the nodes of the named node set; ValueError naming the body's sets otherwise."""
        if name not in self.node_sets:
            raise ValueError(f"{self!r} has no node set {name!r}; its node sets: "
                             f"{', '.join(map(repr, self.node_sets)) or 'none'}")
        return list(self.node_sets[name])

    def _node_indices(self, nodes):
        n = self.shape.nodeCount
        if nodes is None:
            return np.arange(n)
        idx = np.asarray(nodes, dtype=np.int64).ravel()
        bad = idx[(idx < 0) | (idx >= n)]
        if len(bad):
            raise ValueError(f"{self!r}: node index {int(bad[0])} is not in 0 .. {n - 1}")
        return idx

    def set_velocity(self, velocity, nodes=None, axes="xy"):
        """Prescribe a constant velocity on ``nodes`` (indices; default all): the DOFs in ``axes`` are
        held at the given velocity components, the other in-plane DOF is freed."""
        if axes not in _AXES:
            raise ValueError(f"axes = {axes!r}: use 'x', 'y' or 'xy'")
        v = (_finite_number("velocity[0]", velocity[0]), _finite_number("velocity[1]", velocity[1]))
        idx = self._node_indices(nodes)
        vel, prescribed = self.velocities().copy(), self.prescribed().copy()
        for d, axis in enumerate("xy"):
            if axis in axes:
                vel[idx, d] = v[d]
        prescribed[idx] = _AXES[axes]
        self.shape.setArray("vel", vel)
        self.shape.setArray("prescribed", prescribed)

    def set_velocities(self, velocities):
        """Set every node's velocity (N x 2) [m/s], prescribed DOFs included (their held value)."""
        v = np.ascontiguousarray(velocities, dtype=np.float64)
        if v.shape != (self.shape.nodeCount, 2) or not np.isfinite(v).all():
            raise ValueError(f"{self!r}: velocities must be {self.shape.nodeCount} x 2 finite values, not {v.shape}")
        self.shape.setArray("vel", v)

    def fix(self, nodes=None):
        """Hold ``nodes`` (default all) in place."""
        self.set_velocity((0.0, 0.0), nodes)

    def release(self, nodes=None):
        """Free the in-plane DOFs of ``nodes`` (default all)."""
        prescribed = self.prescribed().copy()
        prescribed[self._node_indices(nodes)] = 0
        self.shape.setArray("prescribed", prescribed)


class ArrayGroup(ArrayBody):
    """Handle on a group (:func:`fdem.add_group`): many deformable bodies, the pieces, held in one
    :class:`FDemMesh` whose elements of different pieces contact each other. The verbs of
    :class:`ArrayBody` act on every node; the ``piece_*`` ones give one row per piece (numpy, in
    the order the pieces were given)."""

    def __init__(self, index, body_id, material, pieces):
        super().__init__(index, body_id, material)
        self.element_pieces = np.asarray(pieces, dtype=np.int64)
        self.piece_count = int(self.element_pieces.max()) + 1 if len(self.element_pieces) else 0
        self.node_pieces = np.empty(self.shape.nodeCount, dtype=np.int64)
        self.node_pieces[self.triangles.ravel()] = np.repeat(self.element_pieces, 3)

    def __repr__(self):
        return f"<fdem.ArrayGroup {self.index}: {self.piece_count} pieces, {self.shape.elementCount} triangles>"

    def piece_nodes(self, piece):
        """Node indices of ``piece`` (an int array)."""
        if not 0 <= piece < self.piece_count:
            raise ValueError(f"{self!r}: piece {piece} is not in 0 .. {self.piece_count - 1}")
        return np.flatnonzero(self.node_pieces == piece)

    def _per_piece(self, values):
        return np.bincount(self.node_pieces, weights=values, minlength=self.piece_count)

    def piece_masses(self):
        """Mass of every piece (P,) [kg/m]."""
        return self._per_piece(self.masses())

    def piece_momenta(self):
        """Linear momentum of every piece (P x 2) [kg m/s per m]."""
        mv = self.masses()[:, None] * self.velocities()
        return np.stack([self._per_piece(mv[:, 0]), self._per_piece(mv[:, 1])], axis=1)

    def piece_velocities(self):
        """Mass-weighted mean velocity of every piece (P x 2) [m/s]."""
        return self.piece_momenta() / self.piece_masses()[:, None]

    def piece_centroids(self):
        """Centre of mass of every piece (P x 2) [m]."""
        mx = self.masses()[:, None] * self.positions()
        return np.stack([self._per_piece(mx[:, 0]), self._per_piece(mx[:, 1])], axis=1) / self.piece_masses()[:, None]

    def piece_kinetic_energies(self):
        """Kinetic energy of every piece's nodes (P,) [J/m]."""
        return self._per_piece(0.5 * self.masses() * (self.velocities() ** 2).sum(axis=1))


def meshes():
    """The :class:`FDemMesh` bodies of the scene."""
    return [b for b in O.bodies if isinstance(b.shape, FDemMesh)]


def pair_tables():
    """The contact tables (:class:`FDemMeshPair`) of the scene as (id1, id2, table): one per
    interaction of two mesh bodies (elements1 of body id1, elements2 of body id2), and each
    fracturable body's or group's ``selfContact`` (id1 = id2)."""
    tables = [(I.id1, I.id2, I.phys) for I in O.interactions.all(onlyReal=False) if isinstance(I.phys, FDemMeshPair)]
    return tables + [(m.id, m.id, m.shape.selfContact) for m in meshes() if m.shape.selfContact]


def element_pair_counts():
    """(element pairs in contact, element pairs in the Verlet lists) at the last step, over every
    contact table of the scene."""
    tables = [t for _, _, t in pair_tables()]
    return sum(len(t.elements1) for t in tables), sum(t.candidatePairs for t in tables)
