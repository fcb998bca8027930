# SPDX-License-Identifier: GPL-2.0-or-later
"""Distributed runs on YADE's own MPI module, :mod:`yade.mpy`.

Every rank runs the same script (``mpiexec -n N scripts/yade-fdem --python SCRIPT.py``), builds the
same scene, then calls :func:`distribute` and :func:`run`. mpy's model: rank 0 (the master)
keeps the bodies of subdomain 0 and integrates nothing it is sent; ranks 1..N-1 (the workers) each
integrate their own bodies and hold mirrors (copies whose states mpy ships every step) of the
other ranks' bodies near them. A pair of bodies on two workers is evaluated by both, each keeping
the forces on its own nodes; a pair with a master's body is evaluated by the worker, which sends
the master the forces on the master's nodes.

The unit of distribution is the whole discrete body: all its nodes and triangles on one rank, so
a body's internal forces are complete where it is integrated. What FDEM adds to mpy:

- :func:`split`: movable bodies to the workers in contiguous runs along the scene's longer axis,
  balanced by triangle count; fixed bodies to the master (mpy does not ship the master's states,
  so only bodies that do not move may stay there).
- The node bodies of every triangle mpy lists for another rank join that list, so their states
  travel with the triangle (nodes have no collider bound of their own to put them there).
- After each of mpy's collision detections, a mirror triangle received from another rank gets
  its ``nodes`` pointed at this scene's node bodies (it arrives with private copies of them).
- In C++ (``pkg/fdem/FDemRanks.hpp``): FDemElasticity evaluates only this rank's elements and
  nodes, and each pair's contact energy counts on one rank, so :func:`energy` sums the ranks'
  ledgers without counting a mirror or a pair twice.

Limits: one body cannot be split (the load balance is per body, so one body larger than
total/(N-1) triangles sets the slowest rank); the models ``energy/body`` and the depth potential
and fracturable bodies (joints) are refused; :func:`split` keeps movable bodies off the master;
the contacts of a body on the master are evaluated on the workers, so its ``contact_force``
there misses them (``resultant_force`` has them).
"""
import numpy as np
from yade import O
from .scene import ELEMENT_MASK

MASTER = 0


class _Run:
    """This process's share of the run: the owner rank of each distributed body, by index."""
    owners = None
    comm = None


def split(bodies, ranks, fixed_on_master=True):
    """The rank of each of ``bodies`` (a list of :class:`fdem.DiscreteBody`) on ``ranks``
    processes, as a list of ints. One rank: all 0. Otherwise the workers 1..ranks-1 take the
    movable bodies (and the fixed ones too unless ``fixed_on_master``) in contiguous runs of the
    bodies ordered along the longer extent of their centroids, each run closing when its
    cumulative triangle count reaches the next multiple of total/workers; the fixed bodies left go
    to the master. ValueError when there are fewer such bodies than workers."""
    ranks = int(ranks)
    if ranks < 1:
        raise ValueError(f"ranks = {ranks} must be >= 1")
    out = [MASTER] * len(bodies)
    if ranks == 1:
        return out
    placed = [k for k, b in enumerate(bodies) if not (fixed_on_master and b.fixed)]
    workers = ranks - 1
    if len(placed) < workers:
        raise ValueError(f"{len(placed)} bodies for {workers} workers (ranks = {ranks}): each worker needs at least one "
                         "whole body; run on fewer ranks" + ("" if not fixed_on_master else
                                                            ", or give workers the fixed bodies (fixed_on_master=False)"))
    centroids = np.array([bodies[k].centroid() for k in placed])
    axis = int(np.argmax(np.ptp(centroids, axis=0)))
    placed = [placed[k] for k in np.argsort(centroids[:, axis], kind="stable")]
    load = np.cumsum([len(bodies[k].triangle_ids) for k in placed])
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


def _check_scene(bodies):
    """ValueError naming what mpy cannot carry here: bodies outside ``bodies`` or of another shape,
    and the refused models."""
    from yade.wrapper import FDemNode, FDemTriangle
    from .simulation import ENGINE_LABELS
    listed = set()
    for b in bodies:
        if not hasattr(b, "triangle_ids"):
            raise ValueError(f"{b!r} is held as arrays (core = 'arrays'), which fdem.mpi does not distribute yet")
        listed.update(int(i) for i in b.node_ids)
        listed.update(int(i) for i in b.triangle_ids)
    for b in O.bodies:
        if not isinstance(b.shape, (FDemNode, FDemTriangle)):
            raise ValueError(f"body #{b.id} is a {type(b.shape).__name__}: fdem.mpi distributes FDEM nodes and triangles "
                             "only (fracturable bodies' joints are not supported)")
        if b.id not in listed:
            raise ValueError(f"body #{b.id} belongs to none of the bodies given to fdem.mpi.distribute")
    labels = {e.label for e in O.engines}
    if ENGINE_LABELS["body_level"] in labels:
        raise ValueError("potential = 'body' cannot run distributed: a body pair's reference area needs both whole bodies")
    law = [e for e in O.engines if e.label == ENGINE_LABELS["interactions"]]
    if law and any(type(f).__name__.endswith("_Depth") for f in law[0].lawDispatcher.functors):
        raise ValueError("potential = 'depth' cannot run distributed (untested with mirrors)")


def distribute(bodies, fixed_on_master=True):
    """Assign ``bodies`` (every :class:`fdem.DiscreteBody` of the scene) to this run's MPI ranks
    (:func:`split`, which sets ``Body.subdomain`` of their nodes and triangles) and prepare
    :mod:`yade.mpy` to carry FDEM. Call it on every rank after the scene and its engines are built,
    then :func:`run`. ValueError naming what it cannot carry (see the module notes). Returns the
    rank of each body."""
    _check_scene(bodies)
    from yade import mpy  # initializes MPI
    owners = split(bodies, mpy.numThreads, fixed_on_master)
    for b, r in zip(bodies, owners):
        for i in list(b.node_ids) + list(b.triangle_ids):
            O.bodies[int(i)].subdomain = r
    import __main__
    import sys
    __main__.sys = sys  # mpy's PyRunners run "sys.modules['yade.mpy']..." in __main__, which a plain python3 lacks
    mpy.VERBOSE_OUTPUT = False
    mpy.MASTER_UPDATE_STATES = False  # the master's bodies are fixed
    mpy.REALLOCATE_FREQUENCY = 0      # whole bodies stay where split() put them
    mpy.ENABLE_PFACETS = False
    if not getattr(mpy, "_fdem_patched", False):
        mpy.genLocalIntersections = _with_nodes(mpy.genLocalIntersections, mpy)
        mpy.parallelCollide = _then_repoint(mpy.parallelCollide, mpy)
        mpy._fdem_patched = True
    _Run.owners = {b.index: r for b, r in zip(bodies, owners)}
    _Run.comm = mpy.comm
    return owners


def _with_nodes(generate, mpy):
    """mpy's genLocalIntersections, with each listed triangle's nodes appended to the list of every
    other rank this one sends states to (on a worker, not the master's list: it sends the master
    forces, by the master's list)."""
    from yade.wrapper import FDemTriangle

    def generate_with_nodes(subdomains):
        lists = generate(subdomains)
        for k, ids in enumerate(lists):
            if k == mpy.rank or (mpy.rank != MASTER and k == MASTER):
                continue  # lists[rank] holds ranks, not body ids
            seen = set(ids)
            for i in list(ids):
                b = O.bodies[i]
                if b is not None and isinstance(b.shape, FDemTriangle):
                    for n in b.shape.nodes:
                        if n.id not in seen:
                            seen.add(n.id)
                            ids.append(n.id)
        return lists
    return generate_with_nodes


def _then_repoint(collide, mpy):
    """mpy's parallelCollide, then every mirror triangle's ``nodes`` pointed at this scene's node
    bodies. The copies a triangle arrived with held the states of that moment, equal to the
    scene's nodes, so the bounds the collide computed from them hold. Before it, the subdomain
    bodies get the elements' groupMask bit, without which the collider would find no element in
    any subdomain (they have YADE's default groupMask 1, which FDEM elements lack)."""
    from yade.wrapper import FDemTriangle

    def collide_and_repoint():
        for b in O.bodies:
            if b.isSubdomain:
                b.groupMask |= ELEMENT_MASK
        collide()
        for b in O.bodies:
            if b.subdomain == mpy.rank or not isinstance(b.shape, FDemTriangle):
                continue
            nodes = []
            for n in b.shape.nodes:
                mine = O.bodies[n.id]
                if mine is None:
                    raise RuntimeError(f"rank {mpy.rank}: mirror triangle #{b.id} arrived without its node #{n.id}")
                nodes.append(mine)
            b.shape.nodes = nodes
    return collide_and_repoint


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
    from yade.wrapper import FDemNode, FDemTriangle
    me = rank()
    mine = sum(1 for b in O.bodies if b.subdomain != me and isinstance(b.shape, (FDemNode, FDemTriangle)))
    return mine if _Run.comm is None else int(_Run.comm.allreduce(mine))


def communicator():
    """mpy's communicator of the ranks (an mpi4py ``Comm``), after :func:`distribute`; None before."""
    return _Run.comm


def rank():
    """This process's rank (0 before :func:`distribute`)."""
    return 0 if _Run.comm is None else _Run.comm.Get_rank()
