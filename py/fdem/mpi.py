# SPDX-License-Identifier: GPL-2.0-or-later
"""Distributed runs on YADE's own MPI module, :mod:`yade.mpy`.

Every rank runs the same script (``mpiexec -n N scripts/yade-fdem --python SCRIPT.py``), builds the
same scene, then calls :func:`distribute` and :func:`run`. mpy's model: rank 0 (the master)
keeps the bodies of subdomain 0 and integrates nothing it is sent; ranks 1..N-1 (the workers) each
integrate their own bodies and hold mirrors (copies whose states mpy ships every step) of the
other ranks' bodies near them. A pair of bodies on two workers is evaluated by both, each keeping
the forces on its own nodes; a pair with a master's body is evaluated by the worker, which sends
the master the forces on the master's nodes.

The unit of distribution is the whole mesh body (:class:`FDemMesh`: a discrete body, a fracturable
body with its joints and inner contacts, or a group of pieces, ``fdem.add_group``): all its nodes
and elements on one rank, so a body's internal forces are complete where it is integrated. What
FDEM adds to mpy:

- :func:`split`: movable bodies to the workers in contiguous runs along the scene's longer axis,
  balanced by triangle count; fixed bodies at rest to the master (mpy does not ship the master's
  states, so only bodies that do not move may stay there; a body whose held nodes move goes to a
  worker).
- In C++ (``pkg/fdem/FDemRanks.hpp``): the engines evaluate only this rank's bodies (elements,
  joints, leapfrog), a pair of two mirrors is left to their owners, and each pair's contact energy
  and friction work count on one rank (the higher), so :func:`energy` sums the ranks' ledgers
  without counting a mirror or a pair twice.

The node states. mpy ships a mirror whole (serialized, its arrays with it) when it enters another
rank's lists, and its State every step, which says nothing of its nodes. So, after mpy's states,
every worker sends each rank the node positions and velocities of its mesh bodies in that rank's
list, one message of float64 per rank pair (mpi4py on the arrays' bytes, no loop over nodes), and
sets its mirrors' from what it receives (:meth:`FDemMesh.setNodeStates`: not an assignment, so the
mirrors' element data and the pairs' Verlet lists stay); after mpy's forces, every worker sends the
master the contact forces its pairs put on the master's mesh bodies, which the master adds to their
``force`` (:meth:`FDemMesh.addForces`), so ``resultant_force`` and ``forces`` there hold them. The
lists are those of mpy's last collision detection.

Limits: one body cannot be split (the load balance is per body, so one body larger than
total/(N-1) triangles sets the slowest rank; a group is one body); the model ``energy/body``, the
depth potential and YADE bodies of other shapes are refused; :func:`split` keeps movable bodies off
the master; the contacts of a body on the master are evaluated on the workers, so its
``contact_force`` there misses them (``resultant_force`` has them).
"""
import numpy as np
from yade import O
from ._engine_scheme import ELEMENT_MASK

MASTER = 0
_NODE_STATES_TAG, _NODE_FORCES_TAG = 171, 172  # mpy's own tags are 11..22


class _Run:
    """This process's share of the run: the owner rank of each distributed body, by index, and the
    mesh messages of mpy's last collision detection."""
    owners = None
    comm = None
    plan = None


def split(bodies, ranks, fixed_on_master=True):
    """The rank of each of ``bodies`` (a list of :class:`fdem.arrays.ArrayBody`) on ``ranks``
    processes, as a list of ints. One rank: all 0. Otherwise the workers 1..ranks-1 take the
    movable bodies (and the fixed ones at rest too unless ``fixed_on_master``) in contiguous runs of the
    bodies ordered along the longer extent of their centroids, each run closing when its
    cumulative triangle count reaches the next multiple of total/workers; the fixed bodies left go
    to the master. ValueError when there are fewer such bodies than workers."""
    ranks = int(ranks)
    if ranks < 1:
        raise ValueError(f"ranks = {ranks} must be >= 1")
    out = [MASTER] * len(bodies)
    if ranks == 1:
        return out
    placed = [k for k, b in enumerate(bodies) if not (fixed_on_master and _at_rest(b))]
    workers = ranks - 1
    if len(placed) < workers:
        raise ValueError(f"{len(placed)} bodies for {workers} workers (ranks = {ranks}): each worker needs at least one "
                         "whole body; run on fewer ranks" + ("" if not fixed_on_master else
                                                            ", or give workers the fixed bodies (fixed_on_master=False)"))
    centroids = np.array([bodies[k].centroid() for k in placed])
    axis = int(np.argmax(np.ptp(centroids, axis=0)))
    placed = [placed[k] for k in np.argsort(centroids[:, axis], kind="stable")]
    load = np.cumsum([len(bodies[k].triangles) for k in placed])
    # worker w takes the bodies whose cumulative count ends in (w-1, w] x total/workers, each at least one
    cut = [0]
    for w in range(1, workers):
        lo, hi = cut[-1] + 1, len(placed) - (workers - w)
        cut.append(int(np.clip(np.searchsorted(load, w * load[-1] / workers) + 1, lo, hi)))
    cut.append(len(placed))
    for w in range(workers):
        for k in placed[cut[w]:cut[w + 1]]:
            out[k] = w + 1
    return out


def _at_rest(body):
    """Whether ``body`` never moves: every node held, at velocity 0."""
    return body.fixed and not np.any(body.velocities())


def _check_scene(bodies):
    """ValueError naming what mpy cannot carry here: bodies outside ``bodies`` or of another shape,
    and the refused models."""
    from yade.wrapper import FDemMesh, FDemMeshContact
    listed = {int(b.body_id) for b in bodies}
    for b in O.bodies:
        if not isinstance(b.shape, FDemMesh):
            raise ValueError(f"body #{b.id} is a {type(b.shape).__name__}: fdem.mpi distributes FDEM mesh bodies (FDemMesh) only")
        if b.id not in listed:
            raise ValueError(f"body #{b.id} belongs to none of the bodies given to fdem.mpi.distribute")
    potentials = {e.potential for e in O.engines if isinstance(e, FDemMeshContact)}
    if "body" in potentials:
        raise ValueError("potential = 'body' cannot run distributed: a body pair's reference area needs both whole bodies")
    if "depth" in potentials:
        raise ValueError("potential = 'depth' cannot run distributed (untested with mirrors)")


def distribute(bodies, fixed_on_master=True):
    """Assign ``bodies`` (every :class:`fdem.arrays.ArrayBody` of the scene) to this run's MPI ranks
    (:func:`split`, which sets ``Body.subdomain`` of their mesh bodies) and prepare
    :mod:`yade.mpy` to carry FDEM. Call it on every rank after the scene and its engines are built,
    then :func:`run`. ValueError naming what it cannot carry (see the module notes). Returns the
    rank of each body."""
    _check_scene(bodies)
    from yade import mpy  # initializes MPI
    owners = split(bodies, mpy.numThreads, fixed_on_master)
    for b, r in zip(bodies, owners):
        O.bodies[int(b.body_id)].subdomain = r
    import __main__
    import sys
    __main__.sys = sys  # mpy's PyRunners run "sys.modules['yade.mpy']..." in __main__, which a plain python3 lacks
    mpy.VERBOSE_OUTPUT = False
    mpy.MASTER_UPDATE_STATES = False  # the master's bodies are fixed
    mpy.REALLOCATE_FREQUENCY = 0      # whole bodies stay where split() put them
    mpy.ENABLE_PFACETS = False
    if not getattr(mpy, "_fdem_patched", False):
        mpy.parallelCollide = _then_plan(_with_element_mask(mpy.parallelCollide), mpy)
        mpy.sendRecvStates = _then_node_states(mpy.sendRecvStates)
        mpy.isendRecvForces = _then_node_forces(mpy.isendRecvForces)
        mpy._fdem_patched = True
    _Run.owners = {b.index: r for b, r in zip(bodies, owners)}
    _Run.comm = mpy.comm
    _Run.plan = None
    return owners


def _with_element_mask(collide):
    """mpy's parallelCollide, the subdomain bodies given the mesh bodies' groupMask bit first, without
    which the collider would find no mesh body in any subdomain (they have YADE's default groupMask
    1, which mesh bodies lack)."""
    def collide_with_mask():
        for b in O.bodies:
            if b.isSubdomain:
                b.groupMask |= ELEMENT_MASK
        collide()
    return collide_with_mask


class _MeshPlan:
    """The mesh messages of one rank between two of mpy's collision detections: per rank, the
    :class:`FDemMesh` shapes whose node states go there (``send``) or come from there (``receive``,
    with the buffer they arrive in), and the master's bodies whose contact forces go to the master
    (``to_master``: a worker's mirrors; ``from_workers``: on the master, per worker)."""

    def __init__(self, subdomain, rank):
        lists, mirrors = subdomain.intersections, subdomain.mirrorIntersections
        others = [k for k in lists[rank] if k != rank] if rank != MASTER else []
        self.send = [(k, m) for k in others if k != MASTER for m in [_meshes(lists[k])] if m]
        self.receive = [(k, m, _buffer(m, 4)) for k in others if k != MASTER for m in [_meshes(mirrors[k])] if m]
        self.to_master = _meshes(mirrors[MASTER]) if MASTER in others else None  # mpy's rule for its forces
        self.from_workers = ([(k, m, _buffer(m, 2)) for k in lists[MASTER] for m in [_meshes(lists[k])]]
                             if rank == MASTER else [])


def _meshes(ids):
    """The FDemMesh shapes of the bodies ``ids`` (a list of mpy's), in its order."""
    from yade.wrapper import FDemMesh
    out = []
    for i in ids:
        b = O.bodies[int(i)]
        if b is not None and isinstance(b.shape, FDemMesh):
            out.append(b.shape)
    return out


def _buffer(shapes, per_node):
    """A float64 buffer for ``per_node`` values of every node of ``shapes``, and the bounds of each's part."""
    ends = np.cumsum([0] + [per_node * s.nodeCount for s in shapes])
    return np.empty(ends[-1]), ends


def _then_plan(collide, mpy):
    """mpy's parallelCollide, then the mesh messages of its new lists."""
    def collide_and_plan():
        collide()
        _Run.plan = _MeshPlan(O.subD, mpy.rank)
    return collide_and_plan


def _receive(source, tag, buffer):
    """Receive exactly ``len(buffer)`` float64 from ``source`` (RuntimeError naming a mismatch)."""
    from mpi4py import MPI
    status = MPI.Status()
    _Run.comm.Recv([buffer, MPI.DOUBLE], source=source, tag=tag, status=status)
    got = status.Get_count(MPI.DOUBLE)
    if got != len(buffer):
        raise RuntimeError(f"rank {_Run.comm.Get_rank()}: {got} values of mesh nodes from rank {source}, expected {len(buffer)} "
                           "(the two ranks' lists of mpy differ)")


def _then_node_states(send_states):
    """mpy's sendRecvStates, then the node positions and velocities of the mesh bodies in its lists:
    each worker sends its own, and sets its mirrors' from their owners'."""
    from mpi4py import MPI

    def states_and_nodes():
        send_states()
        plan = _Run.plan
        if plan is None:
            return
        out = [np.concatenate([np.frombuffer(m.nodeStates()) for m in meshes]) for _, meshes in plan.send]
        requests = [_Run.comm.Isend([b, MPI.DOUBLE], dest=k, tag=_NODE_STATES_TAG) for b, (k, _) in zip(out, plan.send)]
        for k, meshes, (buffer, ends) in plan.receive:
            _receive(k, _NODE_STATES_TAG, buffer)
            for m, a, b in zip(meshes, ends[:-1], ends[1:]):
                m.setNodeStates(buffer[a:b])
        MPI.Request.Waitall(requests)
    return states_and_nodes


def _then_node_forces(send_forces):
    """mpy's isendRecvForces, then the contact forces on the master's mesh bodies: each worker that
    mpy has send its forces sends those its pairs put on its mirrors of them (FDemMeshStep leaves
    them in a mirror's ``force``), the master adds them to its bodies' ``force``."""
    from mpi4py import MPI

    def forces_and_nodes():
        send_forces()
        plan = _Run.plan
        if plan is None:
            return
        if plan.to_master is not None:
            f = np.concatenate([np.frombuffer(m.getArray("force")) for m in plan.to_master] or [np.empty(0)])
            _Run.comm.Send([f, MPI.DOUBLE], dest=MASTER, tag=_NODE_FORCES_TAG)
        for k, meshes, (buffer, ends) in plan.from_workers:
            _receive(k, _NODE_FORCES_TAG, buffer)
            for m, a, b in zip(meshes, ends[:-1], ends[1:]):
                m.addForces(buffer[a:b])
    return forces_and_nodes


def run(steps):
    """``steps`` steps on all ranks (:func:`yade.mpy.mpirun`; the first call splits the scene). An
    error on one rank prints its traceback and aborts the whole job (the other ranks would
    otherwise wait for it for ever)."""
    from yade import mpy
    if _Run.owners is None:
        raise RuntimeError("call fdem.mpi.distribute(bodies) on every rank before fdem.mpi.run")
    try:
        mpy.mpirun(int(steps))
    except Exception:
        import sys
        import traceback
        traceback.print_exc()
        sys.stderr.flush()
        sys.stdout.flush()
        _Run.comm.Abort(1)


def energy():
    """The ledger of :func:`fdem.energy` summed over the ranks (each counts its own bodies and its
    share of the pairs), the same dict on every rank."""
    from .simulation import energy as local
    mine = local()
    if _Run.comm is None:
        return mine
    return {k: float(_Run.comm.allreduce(v)) for k, v in mine.items()}


def on_owner(body, method, *args):
    """``getattr(body, method)(*args)`` evaluated on the rank that integrates ``body`` and sent to
    all ranks, e.g. ``on_owner(block, 'momentum')``."""
    if _Run.comm is None:
        return getattr(body, method)(*args)
    owner = _Run.owners[body.index]
    value = getattr(body, method)(*args) if _Run.comm.Get_rank() == owner else None
    return _Run.comm.bcast(value, root=owner)


def mirrors():
    """How many mirror bodies (held, not integrated) all ranks hold together now."""
    from yade.wrapper import FDemMesh
    me = rank()
    mine = sum(1 for b in O.bodies if b.subdomain != me and isinstance(b.shape, FDemMesh))
    return mine if _Run.comm is None else int(_Run.comm.allreduce(mine))


def communicator():
    """mpy's communicator of the ranks (an mpi4py ``Comm``), after :func:`distribute`; None before."""
    return _Run.comm


def rank():
    """This process's rank (0 before :func:`distribute`)."""
    return 0 if _Run.comm is None else _Run.comm.Get_rank()
