# SPDX-License-Identifier: GPL-2.0-or-later
"""Scenes YADE would run silently wrong (fdem._preflight, fdem.run's checks, dt='auto'): each
either works as the user meant or stops before the first step with an error naming the cause."""
import math

import numpy as np
import pytest

E, NU, RHO = 30e9, 0.25, 2700.0
L, H = 0.01, 0.002  # block side, element size [m]


def _material(fdem, **kw):
    return fdem.material(young=E, poisson=NU, density=RHO, **kw)


def _joints(fdem):
    return fdem.joints(f_t=2e6, c=18e6, phi=math.radians(30), G_I=8.0, G_II=60.0, P_f=125e9)


def _stretched_fracturable(fdem, mat):
    """A fracturable block whose nodes move apart (v = 2 x/L m/s): its joints open at once."""
    body = fdem.add_body(fdem.mesh.rectangle(L, L, H), mat, fracture=_joints(fdem))
    x = body.positions()
    body.set_velocities(np.column_stack([2 * x[:, 0] / L, np.zeros(len(x))]))
    return body


def _joint_history(fdem, scene, engines_first):
    """Joint energy over 20 steps of a stretched fracturable block, the engines made before or after it."""
    if engines_first:
        scene.engines = fdem.engines()
    mat = _material(fdem)
    _stretched_fracturable(fdem, mat)
    if not engines_first:
        scene.engines = fdem.engines()
    scene.dt = 0.5 * fdem.stable_dt()
    out = []
    fdem.run(20, every=5, callback=lambda: out.append(fdem.energy()["joint"]))
    return out


def test_fracturable_body_added_after_the_engines_has_its_joints_act(scene):
    import fdem
    late = _joint_history(fdem, scene, engines_first=True)
    scene.reset()
    early = _joint_history(fdem, scene, engines_first=False)
    assert early[-1] > 0  # the joints hold the stretched block
    assert late == early  # the same run step for step, whichever came first


@pytest.mark.parametrize("potential", ["body", "depth"])
def test_fracturable_body_after_engines_without_joints_engine_raises(scene, potential):
    import fdem
    mat = _material(fdem)
    fdem.add_body(fdem.mesh.rectangle(L, L, H), mat)
    scene.engines = fdem.engines(contact="energy", potential=potential)
    _stretched_fracturable(fdem, mat)
    scene.dt = 0.5 * fdem.stable_dt()
    with pytest.raises(RuntimeError, match="no FDemMeshJoints.*fracturable"):
        fdem.run(1)
    assert scene.iter == 0


def test_run_without_fdem_engines_raises(scene):
    import fdem
    from yade.wrapper import ForceResetter, InsertionSortCollider, InteractionLoop, NewtonIntegrator
    fdem.add_body(fdem.mesh.rectangle(L, L, H), _material(fdem), velocity=(1, 0))
    with pytest.raises(RuntimeError, match=r"O.engines \(none\) was not made by fdem.engines"):
        fdem.run(1)
    scene.engines = [ForceResetter(), InsertionSortCollider(), InteractionLoop(), NewtonIntegrator()]
    with pytest.raises(RuntimeError, match="not made by fdem.engines"):
        fdem.run(1)
    assert scene.iter == 0


def _at(engines, cls):
    return next(i for i, e in enumerate(engines) if isinstance(e, cls))


def test_engine_list_edited_by_hand_raises(scene):
    import fdem
    from yade.wrapper import FDemMeshContact, FDemMeshStep, NewtonIntegrator
    fdem.add_body(fdem.mesh.rectangle(L, L, H), _material(fdem), velocity=(1, 0))
    full = fdem.engines()
    scene.dt = fdem.stable_dt()
    scene.engines = [e for e in full if not isinstance(e, FDemMeshStep)]
    with pytest.raises(RuntimeError, match="no FDemMeshStep"):
        fdem.run(1)
    scene.engines = [e for e in full if not isinstance(e, NewtonIntegrator)]  # FDemMeshStep's gravity
    with pytest.raises(RuntimeError, match="no NewtonIntegrator"):
        fdem.run(1)
    newton, step = _at(full, NewtonIntegrator), _at(full, FDemMeshStep)
    swapped = list(full)
    swapped[newton], swapped[step] = swapped[step], swapped[newton]
    scene.engines = swapped
    with pytest.raises(RuntimeError, match="then FDemMeshStep, then NewtonIntegrator"):
        fdem.run(1)
    late = fdem.engines(contact="energy")  # the contact after FDemMeshStep: its forces a step late
    late.insert(_at(late, FDemMeshStep), late.pop(_at(late, FDemMeshContact)))
    scene.engines = late
    with pytest.raises(RuntimeError, match="FDemMeshContact, then FDemMeshStep"):
        fdem.run(1)
    assert scene.iter == 0
    scene.engines = full
    fdem.run(1)


def _two_blocks(fdem, overlap, contact="energy"):
    """Block 0 at the origin, block 1 to its right overlapping it by ``overlap`` [m] (< 0: a gap), offset up by H/2."""
    mat = _material(fdem)
    a = fdem.add_body(fdem.mesh.rectangle(L, L, H), mat)
    b = fdem.add_body(fdem.mesh.rectangle(L, L, H, origin=(L - overlap, H / 2)), mat)
    from yade import O
    O.engines = fdem.engines(contact=contact)
    O.dt = fdem.stable_dt()
    return a, b


@pytest.mark.parametrize("overlap", [1e-4, 1e-3])
def test_initial_overlap_is_refused_with_the_pair_and_its_size(scene, overlap):
    import fdem
    from fdem import _preflight
    _two_blocks(fdem, overlap)
    pairs, owners, areas = _preflight.initial_overlaps()
    assert set(map(tuple, np.sort(owners, axis=1))) == {(0, 1)}
    assert areas.sum() == pytest.approx(overlap * (L - H / 2), rel=1e-12)  # the band common to both blocks
    with pytest.raises(RuntimeError, match=rf"bodies 0 and 1 start in overlap.*{overlap:.3g} m deep.*fdem.allow_initial_overlap\(\)"):
        fdem.run(1)
    assert scene.iter == 0
    fdem.allow_initial_overlap()  # on purpose: it runs
    fdem.run(1)
    assert scene.iter == 1


def test_pieces_of_a_group_in_overlap_are_refused_by_name(scene):
    """The pieces of a group (fdem.add_group) contact each other as bodies do: the same band of two
    blocks as two pieces of one body."""
    import fdem
    from fdem import _preflight
    overlap = 1e-3
    fdem.add_group([fdem.mesh.rectangle(L, L, H), fdem.mesh.rectangle(L, L, H, origin=(L - overlap, H / 2))], _material(fdem))
    scene.engines = fdem.engines(contact="energy")
    scene.dt = fdem.stable_dt()
    _, owners, areas = _preflight.initial_overlaps()
    assert set(map(tuple, owners)) == {(0, 0)}
    assert areas.sum() == pytest.approx(overlap * (L - H / 2), rel=1e-12)
    with pytest.raises(RuntimeError, match=rf"piece 0 of discrete body 0 and piece 1 of discrete body 0 start in overlap"
                                           rf".*{overlap:.3g} m deep.*element \d+ of mesh body #0"):
        fdem.run(1)
    assert scene.iter == 0


@pytest.mark.parametrize("overlap", [0.0, -1e-6])
def test_bodies_in_touch_or_apart_start(scene, overlap):
    import fdem
    from fdem import _preflight
    _two_blocks(fdem, overlap)
    assert len(_preflight.initial_overlaps()[2]) == 0
    assert fdem.energy()["contact"] == 0  # the ledger of t = 0 before the first step
    fdem.run(2)


def test_overlap_search_finds_every_pair_brute_force_does(scene):
    """The grid broad phase against every pair of elements, on scattered bodies of mixed sizes."""
    import _fdem_kernels
    import fdem
    from fdem import _preflight
    rng = np.random.default_rng(5)
    mat = _material(fdem)
    bodies = []
    for k in range(12):
        size = rng.choice([0.002, 0.005, 0.02])
        bodies.append(fdem.add_body(fdem.mesh.rectangle(size, size, size / 3, origin=tuple(rng.uniform(0, 0.03, 2))), mat))
    x = np.concatenate([b.positions()[b.triangles] for b in bodies])
    owner = np.concatenate([np.full(len(b.triangles), b.index) for b in bodies])
    ids = [(b.body_id, e) for b in bodies for e in range(len(b.triangles))]  # (mesh body, element)
    i, j = np.triu_indices(len(x), 1)
    keep = owner[i] != owner[j]
    i, j = i[keep], j[keep]
    area = _fdem_kernels.overlap_batch(x[i], x[j])["area"]
    expected = {(ids[a], ids[b]) for a, b, s in zip(i, j, area) if s > 0}
    pairs, _, found = _preflight.initial_overlaps()
    assert len(expected) > 20
    assert {tuple(sorted(map(tuple, p))) for p in pairs} == expected


def test_auto_time_step_respects_every_bound(scene):
    """P_n = 100 E makes contact the stiffest part; a fracturable body adds the joints' bound."""
    import fdem
    mat = _material(fdem, normal_penalty=100 * E)
    fdem.add_body(fdem.mesh.rectangle(L, L, H), mat)
    fdem.add_body(fdem.mesh.rectangle(L, L, H, origin=(2 * L, 0)), mat, fracture=_joints(fdem))
    scene.engines = fdem.engines(contact="energy", dt="auto")
    steps = fdem.time_steps()
    assert steps["binding"] == "critical_contact"
    for name in ("fem", "dem", "critical_elements", "critical_contact", "critical_joints", "critical_combined"):
        assert scene.dt <= steps[name], name
    assert scene.dt <= fdem.capped_dt(1.0)[0] == pytest.approx(0.9 * steps["critical_contact"], rel=1e-15)
    assert scene.dt == fdem.stable_dt()


def test_depth_potential_auto_step_uses_its_own_contact_bound(scene):
    import fdem
    fdem.add_body(fdem.mesh.rectangle(L, L, H), _material(fdem, normal_penalty=100 * E))
    scene.engines = fdem.engines(contact="energy", potential="depth", dt="auto")
    assert scene.dt == fdem.time_steps(potential="depth")["recommended"]
    assert scene.dt <= fdem.time_steps(potential="depth")["critical_contact"]


def _running_block(fdem, scene):
    mat = _material(fdem)
    body = fdem.add_body(fdem.mesh.rectangle(L, L, H), mat, velocity=(1, 0))
    scene.engines = fdem.engines(contact="energy")
    scene.dt = 0.9 * fdem.stable_dt()
    fdem.run(2)
    return mat, body


def test_density_changed_after_add_body_raises(scene):
    import fdem
    mat, _ = _running_block(fdem, scene)
    mat.density = 2 * RHO
    with pytest.raises(RuntimeError, match=r"density 2700.0 -> 5400.0.*node masses"):
        fdem.run(1)
    assert scene.iter == 2


def test_penalty_changed_during_the_run_raises(scene):
    import fdem
    mat, _ = _running_block(fdem, scene)
    mat.friction = 0.5
    with pytest.raises(RuntimeError, match=r"friction 0.0 -> 0.5.*contacts"):
        fdem.run(1)


def test_stiffer_material_during_the_run_refreshes_the_critical_step(scene):
    """young x 100 shortens the elements' critical step 10 times: FDemMeshStep must see it."""
    import fdem
    mat, _ = _running_block(fdem, scene)
    mat.young = 100 * E
    with pytest.raises(RuntimeError, match="FDemMeshStep: time step"):
        fdem.run(1)
    scene.dt = fdem.stable_dt()  # the new critical step, and the run goes on
    fdem.run(1)


def test_joint_law_changed_after_add_body_raises(scene):
    import fdem
    body = _stretched_fracturable(fdem, _material(fdem))
    scene.engines = fdem.engines()
    scene.dt = 0.5 * fdem.stable_dt()
    body.shape.jointLaw.tensileStrength = 1e6
    with pytest.raises(RuntimeError, match="joint law.*tensileStrength"):
        fdem.run(1)


def _without(values, k):
    """``values`` (records) without record ``k``, flat, as FDemMesh.setArray takes them."""
    return np.ascontiguousarray(np.delete(values, k, axis=0)).ravel()


@pytest.mark.parametrize("part", ["elements", "joints"])
def test_body_removed_during_the_run_raises(scene, part):
    """An element taken out of a moving body's arrays (FDemMesh.setArray: its nodes keep the mass
    lumped from it), or a joint out of a fracturable body's (its load and energy go with it)."""
    import fdem
    if part == "elements":
        _, body = _running_block(fdem, scene)
        body.shape.setArray("triangles", _without(body.triangles.astype(np.int32), 3))
    else:
        body = _stretched_fracturable(fdem, _material(fdem))
        scene.engines = fdem.engines()
        scene.dt = 0.5 * fdem.stable_dt()
        fdem.run(2)
        mesh = body.shape
        mesh.setArray("jointElements", _without(body.joint_elements(), 3))
        mesh.setArray("jointLength", _without(body.joint_lengths(), 3))
        mesh.setArray("joints", _without(body.joint_nodes(), 3))
    with pytest.raises(RuntimeError, match=f"removed since the last run.*{part} "):
        fdem.run(1)
    assert scene.iter == 2


def test_fixed_body_may_lose_triangles(scene):
    """A held body's node masses are never used: removing its elements is no error, nor is erasing a
    whole body (its nodes go with it), as yade.mpy does on the ranks that do not hold it."""
    import fdem
    base = fdem.add_body(fdem.mesh.rectangle(L, L, H, origin=(0, -L)), _material(fdem), fixed=True)
    _running_block(fdem, scene)
    base.shape.setArray("triangles", _without(base.triangles.astype(np.int32), 0))
    fdem.run(1)
    assert scene.iter == 3
    scene.bodies.erase(base.body_id)
    fdem.run(1)
    assert scene.iter == 4
