"""The standard FDEM engine list, time steps (the paper's Eqs. 5-7) and the energy ledger."""
import collections
import math
import time

import numpy as np
from yade import O
from yade.wrapper import (Bo1_FDemMesh_Aabb, Bo1_Sphere_Aabb, FDemMeshContact, FDemMeshStep, ForceResetter,
                          InsertionSortCollider, InteractionLoop, NewtonIntegrator)

from . import _linearised
from . import _preflight
from . import arrays as _arrays
from . import depth as _depth
from . import fracture as _fracture
from ._engine_scheme import ENGINE_LABELS, NEWTON_MASK, engine  # noqa: F401 (engine: fdem.engine)
from .progress import reporter as progress_reporter

CONTACT_MODELS = (None, "energy", "munjiza")
DISTRIBUTIONS = ("paper", "variational")
POTENTIALS = ("pair", "body", "depth")

ElementGeometry = collections.namedtuple("ElementGeometry", "edges areas density young normal_penalty moves owner")


def _element_geometry():
    """Every element of the scene's meshes: reference edge lengths (M x 3), reference areas (M,), its material's density, Young's modulus and normal
    penalty (M,), whether the integrator moves one of its nodes (M,), and the piece it belongs to (M,):
    its discrete body, a group's piece, or for a fracturable body's element (its joints can break) the
    element itself."""
    parts = []
    for b in _arrays.meshes():
        body = _arrays.ArrayBody(b.shape.discreteBody, b.id, b.material)
        t = np.frombuffer(b.shape.getArray("triangles"), dtype=np.int32).reshape(-1, 3)
        ref = np.frombuffer(b.shape.getArray("refPos")).reshape(-1, 2)[t]
        moves = (body.prescribed()[t] != _arrays.PRESCRIBED_X | _arrays.PRESCRIBED_Y).any(axis=1)
        if body.joint_count:
            owner = [("mesh", b.id, i) for i in range(len(t))]
        elif b.shape.hasSelfContact:  # a group: its pieces meet each other
            owner = [("piece", b.id, int(p)) for p in np.frombuffer(b.shape.getArray("elementPiece"), dtype=np.int32)]
        else:
            owner = [("body", b.shape.discreteBody)] * len(t)
        parts.append((ref, [b.material] * len(t), moves, owner))
    if not parts:
        raise RuntimeError("the scene has no FDEM elements: add bodies with fdem.add_body first")
    ref = np.concatenate([p[0] for p in parts])
    mats = [m for p in parts for m in p[1]]
    edges = np.linalg.norm(ref[:, [1, 2, 0]] - ref, axis=2)
    d1, d2 = ref[:, 1] - ref[:, 0], ref[:, 2] - ref[:, 0]
    areas = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    return ElementGeometry(edges, areas, np.array([m.density for m in mats]), np.array([m.young for m in mats]),
                           np.array([m.normalPenalty for m in mats]), np.concatenate([p[2] for p in parts]),
                           [o for p in parts for o in p[3]])


def _has_elements():
    return bool(_arrays.meshes())


def time_steps(potential=None, depth_length=None, linearised=False):
    """Time-step bounds of the current scene [s], as a dict:

    - ``fem``: the paper's Eq. 6, (h/10) sqrt(rho/E), h the shortest element edge;
    - ``dem``: Eq. 7, (pi/5) sqrt(m/P_n), m the smallest element mass (absent without penalty);
    - ``critical_elements``: the critical step of central differences for the elements (lumped
      masses, viscosity included) over the DOFs the integrator moves, which
      :class:`FDemMeshStep` enforces (+inf when every DOF is prescribed);
    - ``critical_contact``: 2 sqrt(m_node/k_node) over the elements with a node the integrator
      moves (a fixed support has no contact dynamics of its own), k_e the stiffness of a full-edge
      flat intrusion into each edge (L_e its length, A the element's area): P_n L_e^2/A for the
      per-pair and body-level potentials, P L_e = (P_n/depth_length) L_e for the depth potential (a
      flat punch of width L, F = P delta (L - delta/2)). k_node is the stiffest edge's k_e where the
      moving elements can meet fixed ones only (one moving body, not fracturable), and the sum of
      the two stiffest edges' where a moving element can meet another (two moving bodies, or a
      fracturable body's elements): a node on two edges pressed by moving elements, Gershgorin's
      bound on the contact stiffness per node mass (doc/notes/stability.md; 1/sqrt 2 of the other
      for equilateral elements);
    - ``critical_joints``, ``critical_combined`` (fracturable bodies only): the cohesive joints'
      critical step, min over nodes of 2 sqrt(m_node / sum P_f), and the step of joints and
      elements together, 1/sqrt(1/dt_e^2 + 1/dt_j^2), which :class:`FDemMeshJoints` enforces;
    - ``critical_linearised`` (only with ``linearised=True``: its Lanczos iterations cost 0.02-1 s and
      (steps x DOFs) doubles of memory, which the cases' builds need not pay): the critical step of
      central differences for the current state's
      linearisation, lambda_max(h^2 M^-1 K + 2 h M^-1 C) = 4 by Lanczos over the DOFs the integrator
      moves (lumped masses): the elements' small-strain tangent and viscosity on the current
      triangles, the intact joints' initial slopes P_f/h0 (plus the slider's P_s/h0 in slip at the
      points in compression now, where the law has friction), and the element pairs in contact at the
      last step (energy-conserving law, per-pair potential: P_n/S_d grad S grad S^T and the shear
      spring P_s; another law adds its ``critical_contact`` bound instead). It is the current
      configuration's, not a bound over the contacts, compressions and breakages to come: the
      worst-case bounds above are what is safe for a run not known in advance (fdem._linearised,
      doc/notes/stability.md). It does not enter ``recommended``;
    - ``recommended``: min(fem, dem), the paper's Eq. 5, and never above 0.9 critical_elements,
      0.9 critical_contact nor 0.9 critical_combined (so never above :func:`capped_dt`'s step): heavy
      viscous damping (eta D is velocity-lagged) shortens the stable step below Eq. 6, and a
      penalty P_n well above 10 E makes contact the stiffest part;
    - ``binding``: the name of the bound that sets ``recommended``.

    ``potential``: the contact potential the bounds are for, None (default) that of the scene's
    engines (the depth potential if its law is in ``O.engines``, with its ``depthLength``), or one
    of :data:`POTENTIALS`; ``depth_length`` [m]: the depth potential's l_ref (default: the law's
    in the scene, else that :func:`engines` would take).
    """
    depth_length = _contact_depth_length(potential, depth_length)
    g = _element_geometry()
    out = {"fem": float(np.min(g.edges.min(axis=1) / 10 * np.sqrt(g.density / g.young))), "dem": math.inf,
           "critical_contact": math.inf}
    penalised = g.normal_penalty > 0
    if penalised.any():
        a, pn, rho = g.areas[penalised], g.normal_penalty[penalised], g.density[penalised]
        out["dem"] = float(np.min(math.pi / 5 * np.sqrt(rho * a / pn)))
        moving = g.moves[penalised]
        if moving.any():
            out["critical_contact"] = _contact_bound(g, penalised, depth_length)
    out["critical_elements"] = FDemMeshStep().criticalTimeStep()
    out.update(_fracture.time_step_bounds())  # critical_joints, critical_combined (fracturable bodies)
    if linearised:
        out["critical_linearised"] = _linearised.linearised_step(out["critical_contact"])["dt"]
    candidates = {"fem": out["fem"], "dem": out["dem"], "critical_elements": 0.9 * out["critical_elements"],
                  "critical_contact": 0.9 * out["critical_contact"]}
    if "critical_combined" in out:
        candidates["critical_combined"] = 0.9 * out["critical_combined"]
    binding = min(candidates, key=candidates.get)
    out["recommended"] = candidates[binding]
    # Eq. 7 and the contact bound exist only where a penalty is set; the elements' critical step and
    # the linearised one are +inf when every DOF is prescribed.
    out = {k: v for k, v in out.items() if math.isfinite(v) or k in ("critical_elements", "critical_linearised")}
    out["binding"] = binding  # the bound that sets 'recommended'
    return out


def _contact_bound(g, penalised, depth_length):
    """critical_contact of :func:`time_steps` over the penalised elements that move (doc/notes/stability.md):
    2 sqrt(m_node / k_node), k_e the full-edge flat-punch stiffness of each edge, k_node the stiffest
    edge's where the moving elements meet fixed ones only, the sum of the two stiffest edges' (a node's
    two edges) where a moving element can meet another (two moving pieces: bodies, or the elements of
    a fracturable body): Gershgorin's bound on the contact stiffness per node mass."""
    edges, a = g.edges[penalised], g.areas[penalised]
    pn, rho, moving = g.normal_penalty[penalised], g.density[penalised], g.moves[penalised]
    k = pn[:, None] * (edges / depth_length if depth_length else edges ** 2 / a[:, None])
    k.sort(axis=1)
    pieces = {o for o, p, m in zip(g.owner, penalised, g.moves) if p and m}
    k_node = k[:, 2] + k[:, 1] if len(pieces) > 1 else k[:, 2]
    return float(np.min((2 * np.sqrt(rho * a / 3 / k_node))[moving]))


def _contact_depth_length(potential, depth_length):
    """l_ref [m] of the depth potential that the contact bound is for, or None for the other potentials."""
    if potential is None:
        law = next((e for e in O.engines if isinstance(e, FDemMeshContact) and e.potential == "depth"), None)
        if law is None:
            potential = "pair"
        else:
            potential, depth_length = "depth", law.depthLength if depth_length is None else depth_length
    if potential not in POTENTIALS:
        raise ValueError(f"potential = {potential!r} is not one of {POTENTIALS}")
    if potential != "depth":
        if depth_length is not None:
            raise ValueError(f"depth_length = {depth_length!r} applies to potential = 'depth' only, not {potential!r}")
        return None
    return _depth_length(depth_length)


def stable_dt():
    """The paper's time step min(Eq. 6, Eq. 7), capped at 0.9 x the elements' critical step, for the
    current scene [s]; see :func:`time_steps`."""
    return time_steps()["recommended"]


def engines(contact=None, gravity=(0.0, 0.0), dt=None, track_energy=True, verlet_dist=None, distribution="variational",
            potential="pair", half_step_start=False, depth_length=None, substeps=1):
    """The standard FDEM engine list, for ``O.engines = fdem.engines(...)``.

    Parameters
    ----------
    contact : None, 'energy' or 'munjiza'
        Contact model between triangles of different bodies: None (no contact), 'energy' (the
        paper's energy-conserving overlap-area model with incremental Coulomb shear) or 'munjiza'
        (Munjiza's potential contact with its edge-slide friction, the paper's baseline).
    gravity : (gx, gy)
        Gravitational acceleration [m/s^2].
    dt : None, 'auto' or float
        None leaves ``O.dt``; 'auto' sets it to :func:`stable_dt`; a number is checked against
        the critical step and set.
    track_energy : bool
        Keep the energy ledger read by :func:`energy`.
    verlet_dist : float, optional
        Collider sweep distance [m]; default a tenth of the shortest element edge of the scene
        (0, collider every step, if the scene has no elements yet).
    distribution : 'variational' (default) or 'paper'
        How the energy-conserving normal force reaches the nodes: the variationally exact
        -phi' dS/dx per node (default: the nodal forces are the gradient of the contact potential,
        so the ledger closes to the integrator's O(dt^2) on deforming bodies too), or the paper's
        scheme (the whole force at the contact point, spread by shape functions: exact for rigid
        motions only, it does work of its own on deforming triangles whatever dt; a block landing
        corner-first at 50 m/s drifts the ledger by ~1 %, tests/test_hard_cases.py). Take 'paper'
        to reproduce the paper's figures (the models 'energy/paper' and 'energy/body' of
        :mod:`fdem.models` do). Both cost the same per step (README, design notes).
    potential : 'pair' or 'body'
        Energy-conserving contact only: the paper's potential P_n S^2/(2 S_d) of each element pair,
        or one potential of the summed overlap of all element pairs between two bodies, with S_d
        the mean of the two bodies' areas (:attr:`FDemMeshContact.potential` 'body'): independent of how the
        bodies are meshed, but stiffer for longer contacts, and separate patches of the same two
        bodies share it.
        'depth': the overlap-integrated depth potential of each element pair, (P/2) times the
        integral over the overlap of the two bodies' depth fields (distance to each body's free
        boundary), P = P_n/depth_length, with the per-pair Coulomb shear
        (doc/notes/depth_potential.md): a flat punch of width L pressed
        delta deep gets P delta (L - delta/2) on any mesh, with a tilt stiffness. Not with
        'munjiza', nor with fracturable bodies (their free boundary changes); ``distribution``
        does not apply (the forces are the exact gradient).
    depth_length : float, optional
        potential='depth' only: l_ref [m], > 0, one length for the scene, P = P_n/l_ref [Pa/m] the
        pressure per unit penetration (stiffness P per unit penetration per unit contact length).
        Default: the mean reference edge length of the scene's elements, which keeps the contact
        stiffness per node near the per-pair model's (P_n); give it explicitly to compare meshes
        (the default changes with the mesh, and so would the force).
    half_step_start : bool
        How the leapfrog starts (:attr:`FDemMeshStep.halfStepStart`). False (default): YADE's and
        the paper's (Eqs. 3-4) convention, the given velocities are those of t = -dt/2, so
        v(dt/2) = v0 + dt a0 and every displacement is off by O(dt) from the continuous solution
        (a block from rest under an acceleration a moves a t (t + dt)/2, not a t^2/2: a relative
        error dt/t). True: v(dt/2) = v0 + dt/2 a0, the given velocities are those of t = 0 and
        displacements are second order (a t^2/2 to round-off). The default keeps what a YADE user
        expects and the paper's scheme step for step (the reproduction compares with the paper);
        take True to compare with analytical solutions. The energy ledger follows either convention.
    substeps : int
        k >= 1 (:attr:`FDemMeshStep.substeps`): the bodies in contact on a clock of dt/k (a
        multi-rate scheme; doc/notes/ledger.md section 12). A body with element pairs within the
        Verlet margin of another body's (or of another of its pieces) steps k times by dt/k, its
        joints, contacts and elements evaluated each time; the others step once by dt. For stiff,
        brief contacts that dt resolves by a few steps only: the paper's 3.1 collision at its dt
        leaves 2.7e-3 of its energy out of the ledger with 1, 4.3e-5 with 8 (in 1.4x the time);
        issue 21's fracturing collision 2.9e-4 and 2.6e-6. A scene whose bodies are all in contact
        all the time costs k times as much. Not with NewtonIntegrator's numerical damping or
        fdem.mpi.

    FDemMeshStep moves the meshes' nodes; NewtonIntegrator (``mask = fdem.scene.NEWTON_MASK``: YADE's
    default groupMask bit and the mesh bodies') moves YADE's other bodies of the scene (spheres,
    facets) and leaves the massless, blocked mesh bodies where they are, so that the collider runs
    only in the steps in which a node has left its body's bound (or bodies or interactions changed).
    """
    if contact not in CONTACT_MODELS:
        raise ValueError(f"contact = {contact!r} is not a known contact model; choose one of {CONTACT_MODELS}")
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"distribution = {distribution!r} is not one of {DISTRIBUTIONS}")
    if potential not in POTENTIALS:
        raise ValueError(f"potential = {potential!r} is not one of {POTENTIALS}")
    if potential in ("body", "depth") and contact != "energy":
        raise ValueError(f"potential = {potential!r} needs contact = 'energy', not {contact!r}")
    if depth_length is not None and potential != "depth":
        raise ValueError(f"depth_length = {depth_length!r} applies to potential = 'depth' only, not {potential!r}")
    if potential == "depth":
        if distribution != "variational":
            raise ValueError(f"distribution = {distribution!r}: the depth potential's forces are its exact gradient "
                             "(the variational distribution); leave distribution at its default")
        _fracture.joint_engines(potential)  # ValueError naming fracturable bodies
        depth_length = _depth_length(depth_length)  # the depth data: fdem.depth, below
        _depth.set_mesh_depth_data()
    gx, gy = _plane_vector("gravity", gravity)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise ValueError(f"substeps = {substeps!r} must be an integer >= 1 (1: the plain leapfrog)")
    if verlet_dist is None:
        verlet_dist = 0.1 * _element_geometry().edges.min() if _has_elements() else 0.0
    if not verlet_dist >= 0:
        raise ValueError(f"verlet_dist = {verlet_dist} must be >= 0")
    if dt is not None:
        _set_time_step(dt, potential, depth_length)  # the contact bound of the potential being built
    # labelled 'collider' as YADE expects (yade.mpy looks it up by that label)
    collider = InsertionSortCollider([Bo1_FDemMesh_Aabb(margin=verlet_dist), Bo1_Sphere_Aabb()],
                                     verletDist=verlet_dist,
                                     label=ENGINE_LABELS["collider"])
    loop = InteractionLoop([], [], [], label=ENGINE_LABELS["interactions"])
    O.trackEnergy = bool(track_energy)
    return [
        ForceResetter(),
        collider,
        *_fracture.joint_engines(potential),  # before the contact: a pair whose joint breaks gets contact in the same step
        loop,
        *([FDemMeshContact(law=contact, variational=distribution == "variational", potential=potential,
                           depthLength=depth_length or 0.0, label=ENGINE_LABELS["mesh_contact"])]
          if contact is not None else []),
        # whole steps (forces and leapfrog) on the meshes' nodes
        FDemMeshStep(trackEnergy=bool(track_energy), halfStepStart=bool(half_step_start), substeps=substeps,
                     label=ENGINE_LABELS["mesh_step"]),
        NewtonIntegrator(damping=0.0, gravity=(gx, gy, 0.0), mask=NEWTON_MASK, label=ENGINE_LABELS["newton"]),
    ]


def _depth_length(value):
    """l_ref of the depth potential [m]: ``value`` checked, or the mean reference edge length of the
    scene's elements."""
    if value is None:
        if not _has_elements():
            raise ValueError("potential = 'depth' needs depth_length [m] when the scene has no elements yet")
        return float(_element_geometry().edges.mean())
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"depth_length = {value} m must be finite and > 0")
    return value


def _plane_vector(name, value):
    """(x, y) as finite floats, else ValueError naming ``name`` and the value."""
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} must be an in-plane vector (x, y), e.g. (0, -9.81)") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{name} = {value!r} is not finite")
    return x, y


def _set_time_step(dt, potential=None, depth_length=None):
    if isinstance(dt, str):
        if dt != "auto":
            raise ValueError(f"dt = {dt!r}: give a number of seconds or 'auto'")
        O.dt = time_steps(potential, depth_length)["recommended"]
        return
    dt = float(dt)
    steps = time_steps(potential, depth_length)
    critical = min(steps["critical_elements"], steps.get("critical_combined", math.inf))
    if not (0 < dt <= critical):
        raise ValueError(f"dt = {dt} s is not in (0, {critical:.6g}], the critical step of the elements (and joints); "
                         f"fdem.stable_dt() = {stable_dt():.6g} s")
    O.dt = dt


def record_pairs(on=True):
    """Whether the contact of the meshes keeps, per element pair in contact, the last step's forces
    and overlap (:attr:`FDemMeshContact.recordPairs`, off by default: no cost), which
    ``ArrayBody.contact_pairs`` reads; a scene without :class:`FDemMeshContact` is left as it is."""
    for e in O.engines:
        if isinstance(e, FDemMeshContact):
            e.recordPairs = bool(on)


def contained_pairs():
    """Pair-steps so far in which one triangle lay wholly inside one of another body (no force
    direction, so no force): the sum of the ``containedPairs`` of O.engines' contact laws."""
    parts = [f for e in O.engines for f in (e.lawDispatcher.functors if isinstance(e, InteractionLoop) else [e])]
    return int(sum(getattr(f, "containedPairs", 0) for f in parts))


def _tracked(name):
    try:
        return O.energy[name]
    except KeyError:  # the law has not added this entry (yet)
        return 0.0


def _bodies_overlap():
    """Whether elements of different discrete bodies overlap (positive area) in the current state."""
    import _fdem_kernels

    xs, owners = [np.zeros((0, 3, 2))], [np.zeros(0, dtype=np.int64)]
    for b in _arrays.meshes():
        pos = np.frombuffer(b.shape.getArray("pos")).reshape(-1, 2)
        xs.append(pos[np.frombuffer(b.shape.getArray("triangles"), dtype=np.int32).reshape(-1, 3)])
        owners.append(np.full(len(xs[-1]), b.shape.discreteBody, dtype=np.int64))
    x, owner = np.concatenate(xs), np.concatenate(owners)
    if len(np.unique(owner)) < 2:
        return False
    i, j = _preflight._candidate_pairs(x.min(axis=1), x.max(axis=1), owner)  # a grid: touching piles stay ~ linear
    return bool(len(i)) and bool(np.any(_fdem_kernels.overlap_batch(x[i], x[j])["area"] > 0))


def energy():
    """The scene's energy ledger at the last whole step [J/m], as a dict with ``kinetic``, ``strain``,
    ``contact`` (contact potential and shear-spring energy), ``joint`` (recoverable energy of the
    intact cohesive joints), ``gravity`` (potential), ``dissipated`` (cumulative viscous, friction
    and fracture work, less the hand-over), ``friction`` and ``fracture`` (its parts; fracture: the
    work the nodes did on the joints less what they store (each joint's ledgerWork, kernels/Ledger.hpp), which
    telescopes with the leapfrog's kinetic energy, doc/notes/ledger.md), ``handover``
    (contact potential that pairs broken while overlapping start with, at the half step),
    ``boundary_work`` (cumulative work through prescribed DOFs and of the nodal loads,
    :meth:`ArrayBody.set_loads`) and ``total`` (kinetic + strain +
    contact + joint + gravity). For a closed run, total + dissipated - boundary_work stays constant.

    Before the first step it is the ledger of the initial state, as the first step will report it
    (:meth:`FDemMeshStep.evaluateLedger`): with ``half_step_start`` the kinetic energy of the given
    velocities, otherwise of YADE's whole-step velocities v0 + dt/2 a0 (a0 from the elastic forces and
    gravity); the contact energy is 0 then, and an initial overlap of two bodies raises, since its
    contact energy needs the contact laws (take one step, ``fdem.run(1)``, which reports t = 0)."""
    m = engine("mesh_step")
    if not m.trackEnergy:
        raise RuntimeError("energy tracking is off: use fdem.engines(track_energy=True)")
    if O.iter == 0 and not m.firstStepDone:
        if _bodies_overlap():
            raise RuntimeError("bodies overlap in the initial state: their contact energy is known after the contact "
                               "laws have run; take one step (fdem.run(1)), whose ledger is that of t = 0")
        m.evaluateLedger()
    out = {
        "kinetic": m.kineticEnergy,
        "strain": m.strainEnergy,
        "contact": _tracked("fdemContact"),
        "joint": _tracked("fdemJoint"),
        "gravity": m.gravityEnergy,
        # fracture: the joints' dissipation; handover: contact potential of pairs that broke while
        # overlapping, energy the contact starts with (so it counts against the dissipation)
        "dissipated": (m.viscousDissipation + _tracked("fdemFriction") + _tracked("fdemFracture")
                       - _tracked("fdemHandover")),
        "friction": _tracked("fdemFriction"),
        "fracture": _tracked("fdemFracture"),
        "handover": _tracked("fdemHandover"),
        "boundary_work": m.boundaryWork,
    }
    out["total"] = out["kinetic"] + out["strain"] + out["contact"] + out["joint"] + out["gravity"]
    return out


class RunTime(collections.namedtuple("RunTime", "wall cpu steps")):
    """What :func:`run` spent on the steps alone (callbacks excluded): ``wall`` and ``cpu`` seconds
    (the calling thread's CPU time, which does not grow while other processes hold the core) and
    the number of ``steps``."""


def _contained_laws():
    """The contact engines of O.engines that count contained pairs (none without contact)."""
    return [e for e in O.engines if isinstance(e, FDemMeshContact)]


def _contained_count(laws):
    return sum(law.containedPairs for law in laws)


def _contained_pair(laws):
    """Where the first pair of triangles lies of which one is wholly inside the other, in words."""
    for law in laws:
        if isinstance(law, FDemMeshContact) and law.lastContained:
            (b1, e1, b2, e2), x = law.lastContained, None
            mesh = O.bodies[b1].shape
            nodes = np.frombuffer(mesh.getArray("pos")).reshape(-1, 2)
            x = nodes[np.frombuffer(mesh.getArray("triangles"), dtype=np.int32).reshape(-1, 3)[e1]].mean(axis=0)
            return (f"element {e1} of mesh body #{b1} and element {e2} of mesh body #{b2}"
                    f"{' (inside one mesh body)' if b1 == b2 else ''} at x = ({x[0]:.6g}, {x[1]:.6g})")
    return "a pair of triangles (no longer in contact)"


def _contained_error(laws):
    """RuntimeError naming the first pair of triangles of which one lies wholly inside the other."""
    return RuntimeError(
        f"fdem.run: at step {O.iter}, {_contained_pair(laws)}: one triangle lies wholly inside the other, so their "
        "overlap has no gradient and the contact no force (the bodies would pass through each other: tunnelling, when "
        "a step moves a body by more than the thickness of the elements it meets, or a penetration deeper than an "
        "element). Reduce dt, mesh the thin body with elements larger than the approach per step, or pass "
        "fdem.run(..., allow_contained=True) to run on with no force on such pairs (counted in the laws' containedPairs)")


def _energy_balance():
    """total + dissipated - boundary work of :func:`energy` (what fdem.run's progress shows), None
    without an FDEM ledger."""
    try:
        e = energy()
    except RuntimeError:  # no FDEM elasticity engine, or energy tracking off
        return None
    return e["total"] + e["dissipated"] - e["boundary_work"]


def run(steps=None, every=0, callback=None, chunks=None, progress=None, allow_contained=False):
    """Advance the simulation in the calling thread, the one stepping loop of the paper scripts and
    benchmarks: ``steps`` time steps, calling ``callback()`` after every ``every`` steps (and after
    the last); or, with ``chunks`` (a sequence of step counts), ``callback()`` after each chunk.
    Unlike ``O.run(n, True)``, which polls every 40 ms, short chunks cost nothing, and an engine's
    error is raised here directly. ``progress`` (True, False, None: only at a terminal) reports
    steps, time, ETA and the energy balance (:mod:`fdem.progress`). Returns a :class:`RunTime` of
    the steps (callbacks and reports excluded).

    A step in which one triangle of the energy-conserving contact lies wholly inside one of another
    body (no force direction, the bodies would tunnel through each other) raises RuntimeError naming
    the pair, unless ``allow_contained`` (such pairs then get no force, as ``O.run`` does).

    Before stepping, RuntimeError for a scene that would run silently wrong (:mod:`fdem._preflight`):
    O.engines not made by :func:`engines` for it (none of its engines, or FDemMeshStep, FDemMeshJoints
    of fracturable bodies, NewtonIntegrator missing), a material changed after :func:`add_body` in a
    way the scene cannot follow, elements or joints removed, and, before the first step, two bodies
    that start in overlap, unless the scene was built so on purpose (:func:`allow_initial_overlap`)."""
    _preflight.check()
    if chunks is None:
        if steps is None:
            raise ValueError("give steps (and every) or chunks")
        steps, every = int(steps), int(every)
        if steps < 0 or every < 0:
            raise ValueError(f"steps = {steps} and every = {every} must be >= 0")
        stride = every if (every and callback is not None) else max(steps, 1)
        chunks = [min(stride, steps - done) for done in range(0, steps, stride)]
    else:
        chunks = [int(n) for n in chunks]
        if any(n < 0 for n in chunks):
            raise ValueError(f"chunks = {chunks} must be >= 0 each")
        if steps is not None and int(steps) != sum(chunks):
            raise ValueError(f"steps = {steps} but the chunks add up to {sum(chunks)}")
    report = progress_reporter(progress, sum(chunks), _energy_balance)
    step = O.step
    laws = [] if allow_contained else _contained_laws()
    contained = _contained_count(laws)
    wall = cpu = 0.0
    for n in chunks:
        for part in report.parts(n):  # [n] unless reporting
            c0, t0 = time.thread_time(), time.perf_counter()
            if not laws:
                for _ in range(part):
                    step()
            else:
                for _ in range(part):
                    step()
                    if _contained_count(laws) != contained:
                        raise _contained_error(laws)
            wall += time.perf_counter() - t0
            cpu += time.thread_time() - c0
            report.update(part)
        if callback is not None:
            callback()
            if laws:  # the callback may have reloaded the scene (fdem.checkpoint): its laws
                laws = _contained_laws()
                contained = _contained_count(laws)
    report.close()
    return RunTime(wall, cpu, sum(chunks))


def capped_dt(requested, fraction=0.9, potential=None, depth_length=None):
    """``(dt, capped)``: the requested step [s] if the scene is stable with it, else ``fraction``
    of the binding bound of :func:`time_steps` (the elements' critical step, which
    :class:`FDemMeshStep` enforces, or the contact bound of the elements that move, for
    ``potential`` and ``depth_length`` as :func:`time_steps` takes them)."""
    steps = time_steps(potential, depth_length)
    bound = min(steps["critical_elements"], steps.get("critical_contact", math.inf), steps.get("critical_combined", math.inf))
    return (float(requested), False) if requested <= bound else (fraction * bound, True)
