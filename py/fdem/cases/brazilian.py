# SPDX-License-Identifier: GPL-2.0-or-later
"""Brazilian disc (not in the paper): a disc of the paper's Table 2 rock (fdem.cases.uniaxial's
constants and joint law), diameter D = 50 mm, fracturable, between two rigid flat plates closing
at the plate speed each (plate friction 0.1), plane strain, no gravity, the paper's dt.

Analytical: the elastic solution of a disc under two diametral point loads P (per unit
thickness, :func:`point_load_stress`) has a uniform horizontal tension 2 P / (pi D) across the
loaded diameter, so the splitting (indirect tensile) strength is sigma_t = 2 P_split / (pi D t) with
t = 1 (:func:`splitting_peak`); for a brittle material it is of the order of the tensile strength
f_t (2 MPa): the disc splits along the loaded diameter (a central vertical crack). Measured
(doc/notes/fracture.md section 10): a crack that must follow the edges of the Delaunay mesh
zigzags across joints inclined to the load, which the vertical compression (-3 times the tension
at the centre) holds shut, and sigma_t = 1.35-2.10 f_t depending on the mesh at D/h = 12-40; with a
line of joints on the loaded diameter (``seam``) sigma_t = 1.07-1.08 f_t at every D/h.
"""
import math

from .. import models
from . import Scene, check_model
from . import uniaxial as uc

DIAMETER = 0.05
D_OVER_H = 30
D_OVER_H_SERIES = (20, 40)
PLATE_SPEED = 0.05
PLATE_THICKNESS = 0.005
PLATE_WIDTH = 0.03
MODELS = uc.MODELS
SPLIT_DROP = 0.05           # the splitting load: the largest load before it first falls 5 % below it
JAWS = ("flat", "curved")   # the plates' face: flat, or the ISRM jaws' arc of JAW_RADIUS
JAW_RADIUS = 1.5 * DIAMETER / 2
JAW_ARC_SEGMENTS = 120      # a fine polygon: the jaw's face is smooth on the disc's element scale


def splitting_strength(force):
    """2 P / (pi D) [Pa] for a load ``force`` [N/m]."""
    return 2 * force / (math.pi * DIAMETER)


def splitting_peak(loads, drop=SPLIT_DROP):
    """Index of the splitting load in a loading history ``loads`` (samples in time): the largest
    load before the first sample that falls ``drop`` (a fraction) below the running maximum, the
    last sample if none does. Not the largest load of the history: between flat plates the two
    halves of a split disc go on carrying (and crushing under) a load that can exceed it."""
    import numpy as np
    p = np.asarray(loads, dtype=float)
    running = np.maximum.accumulate(p)
    fell = np.flatnonzero(p < (1 - drop) * running)
    end = int(fell[0]) if len(fell) else len(p)
    return int(np.argmax(p[:end])) if end else 0


def point_load_stress(x, y, force):
    """The plane elastic stress (sxx, syy, sxy) [Pa] at (``x``, ``y``) [m] (arrays; the disc centred
    at the origin) under two diametral point loads ``force`` [N/m] at the poles (0, +-D/2): each
    load's Flamant radial field plus a uniform tension 2 P / (pi D), which leaves the rim
    traction-free (Frocht 1948, Photoelasticity vol. 2). On the loaded diameter sxx = 2 P / (pi D)
    everywhere, the centre has syy = -6 P / (pi D)."""
    import numpy as np
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    R = DIAMETER / 2
    sxx = syy = sxy = 0.0
    for sign in (1.0, -1.0):  # the load at (0, sign R), pointing to the centre
        a = R - sign * y                              # depth below the load point along the axis
        r4 = (x * x + a * a) ** 2
        c = -2 * force / math.pi * a / r4             # sigma_rr / r^2 of Flamant's field: -2 P cos(theta) / (pi r)
        sxx, syy, sxy = sxx + c * x * x, syy + c * a * a, sxy - sign * c * x * a
    t = splitting_strength(force)
    return sxx + t, syy + t, sxy


def hertz_contact_width(force, modulus):
    """The width 2 b = 4 sqrt(P R / (pi E*)) [m] over which a disc of plane-strain modulus
    ``modulus`` = E* [Pa] touches a rigid flat plate under ``force`` [N/m] (Hertz, 2D)."""
    return 4 * math.sqrt(force * DIAMETER / 2 / (math.pi * modulus))


def rim_vertices(D_over_h):
    """The number n of the disc's rim vertices at D/h: pi D / h rounded up to a multiple of 4 (a
    vertex at each pole), at least 12."""
    return 4 * max(3, int(math.ceil(math.pi * D_over_h / 4)))


def disc_mesh(D_over_h=D_OVER_H, seam=False, turn=0):
    """Delaunay mesh of the disc centred at the origin, boundary polygon at h = D / (D/h) with
    vertices at the poles; ``seam``: the two half-discs meshed apart and merged, so that the loaded
    diameter is a straight line of element edges (of joints) a central crack can follow;
    ``turn``: the mesh turned about the centre by that many steps 2 pi / n of its n rim vertices
    (the rim maps onto itself, the poles stay vertices): another realisation of the mesh relative to
    the load; turns 0 .. n/2 - 1 differ (the test is symmetric under a half turn). A seam lies on
    the loaded diameter only unturned: ValueError otherwise."""
    from .. import mesh as fmesh
    if seam and turn:
        raise ValueError(f"turn = {turn} with seam: the seam would leave the loaded diameter")
    h = DIAMETER / D_over_h
    n = rim_vertices(D_over_h)
    rim = [(0.5 * DIAMETER * math.cos(2 * math.pi * k / n), 0.5 * DIAMETER * math.sin(2 * math.pi * k / n))
           for k in range(n)]
    if seam:
        q = n // 4  # the top pole is rim[q], the bottom one rim[3 q]
        right = rim[3 * q:] + rim[:q + 1]      # bottom pole -> top pole; the mesher splits the diameter
        left = rim[q:3 * q + 1]                # top pole -> bottom pole
        m = fmesh.merge(fmesh.polygon(right, h), fmesh.polygon(left, h))
    else:
        m = fmesh.polygon(rim, h)
    if turn:
        a = 2 * math.pi * turn / n
        c, s = math.cos(a), math.sin(a)
        m = fmesh.Mesh(m.nodes @ [[c, s], [-s, c]], m.triangles)
    return m


def jaw_mesh(jaws, y_pole, top):
    """A loading plate touching the disc's pole at height ``y_pole`` from above (``top``) or below:
    'flat', a PLATE_WIDTH x PLATE_THICKNESS rectangle (structured, 'cross'); 'curved', the ISRM
    suggested method's jaw (ISRM 1978, Suggested methods for determining tensile strength of rock
    materials, IJRMMS 15:99): a face of radius JAW_RADIUS = 1.5 R across PLATE_WIDTH, concave towards
    the disc, PLATE_THICKNESS thick at its middle (Delaunay)."""
    import numpy as np
    from .. import mesh as fmesh
    side = 1.0 if top else -1.0
    if jaws == "flat":
        y0 = y_pole if top else y_pole - PLATE_THICKNESS
        return fmesh.rectangle(PLATE_WIDTH, PLATE_THICKNESS, PLATE_THICKNESS / 2, pattern="cross",
                               origin=(-PLATE_WIDTH / 2, y0))
    x = np.linspace(-PLATE_WIDTH / 2, PLATE_WIDTH / 2, JAW_ARC_SEGMENTS + 1)
    face = y_pole + side * (JAW_RADIUS - np.sqrt(JAW_RADIUS ** 2 - x ** 2))
    back = y_pole + side * PLATE_THICKNESS
    pts = [(float(a), float(b)) for a, b in zip(x, face)] + [(PLATE_WIDTH / 2, back), (-PLATE_WIDTH / 2, back)]
    return fmesh.polygon(pts, PLATE_THICKNESS / 2)


def build(model, dt=1.0, penalty=1.0, mesh=1.0, D_over_h=D_OVER_H, plate_speed=PLATE_SPEED, softening="codes",
          track_energy=True, jaws="flat", seam=False, turn=0,
          joint_penalty=1.0):
    """The Brazilian test for ``model`` (one of :data:`MODELS`) at h = D / ``D_over_h`` times
    ``mesh``, loaded by ``jaws`` (one of
    :data:`JAWS`, :func:`jaw_mesh`), the disc meshed with a ``seam`` on the loaded diameter or not
    and turned by ``turn`` rim steps (:func:`disc_mesh`), the joints' P_f times ``joint_penalty``.
    Bodies 'disc', 'top', 'bottom'; info: h, triangles, joints, time-step bounds."""
    check_model(model, MODELS)
    if jaws not in JAWS:
        raise ValueError(f"jaws = {jaws!r} is not one of {JAWS}")
    import numpy as np
    import fdem
    from yade import O
    O.reset()
    m = disc_mesh(D_over_h / mesh, seam, turn)
    plate_mat = uc.rock(uc.MU_PLATE, penalty)
    disc = fdem.add_body(m, uc.rock(uc.MU_SAMPLE, penalty), fracture=uc.joint_law(softening, joint_penalty))
    y_top, y_bottom = float(np.max(m.nodes[:, 1])), float(np.min(m.nodes[:, 1]))
    top = fdem.add_body(jaw_mesh(jaws, y_top, True), plate_mat)
    bottom = fdem.add_body(jaw_mesh(jaws, y_bottom, False), plate_mat)
    top.set_velocity((0.0, -plate_speed))
    bottom.set_velocity((0.0, plate_speed))
    step, capped = fdem.capped_dt(uc.DT * dt)
    O.engines = fdem.engines(dt=step, track_energy=track_energy, **models.engine_options(model))
    info = {"h": DIAMETER / D_over_h * mesh, "D_over_h": D_over_h / mesh,
            "triangles": len(disc.triangles), "joints": disc.joint_count, "plate_speed": plate_speed, "time_steps": fdem.time_steps(),
            "diameter_loaded": y_top - y_bottom, "jaws": jaws, "seam": seam, "turn": turn,
            "joint_penalty": joint_penalty}
    return Scene(model, {"disc": disc, "top": top, "bottom": bottom}, step, capped, info)


def load(scene):
    """The plates' mean contact force on the disc [N/m], compression positive."""
    f_top = scene["top"].contact_force(scene["disc"])[1]
    f_bottom = scene["bottom"].contact_force(scene["disc"])[1]
    return 0.5 * (f_top - f_bottom)


def element_centroids(body):
    """Current centroids (M x 2) [m] and areas (M,) [m^2] of ``body``'s elements."""
    import numpy as np
    x = body.positions()[np.asarray(body.triangles)]
    e1, e2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    return x.mean(axis=1), 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def centre_stress(scene, radius=DIAMETER / 8):
    """The area-weighted mean horizontal stress sxx [Pa] of the disc's elements whose centroid lies
    within ``radius`` of the centre, and the elastic point-load solution's (:func:`point_load_stress`
    at the same centroids, for the plates' :func:`load`): (model, elastic)."""
    import numpy as np
    disc = scene["disc"]
    c, area = element_centroids(disc)
    inside = np.hypot(c[:, 0], c[:, 1]) < radius
    w = area[inside] / area[inside].sum()
    model = float(w @ disc.stresses()[inside, 0, 0])
    elastic = float(w @ point_load_stress(c[inside, 0], c[inside, 1], load(scene))[0])
    return model, elastic


def plate_contact_width(scene):
    """The width [m] of the disc's overlap with each plate's face, mean of the two plates: the span
    of the element edges' crossings of the face line (linear along each edge) and of the nodes beyond
    it; 0 before they touch."""
    import numpy as np
    disc = scene["disc"]
    x = disc.positions()
    tri = np.asarray(disc.triangles)
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    widths = []
    for name, side in (("top", 1.0), ("bottom", -1.0)):
        face = side * float(np.min(side * scene[name].positions()[:, 1]))
        depth = side * (x[:, 1] - face)  # > 0 beyond the face
        beyond = x[depth > 0, 0]
        da, db = depth[edges[:, 0]], depth[edges[:, 1]]
        cross = (da > 0) != (db > 0)
        t = da[cross] / (da[cross] - db[cross])
        xa, xb = x[edges[cross, 0], 0], x[edges[cross, 1], 0]
        span = np.concatenate([beyond, xa + t * (xb - xa)])
        widths.append(float(np.ptp(span)) if len(span) > 1 else 0.0)
    return 0.5 * (widths[0] + widths[1])

