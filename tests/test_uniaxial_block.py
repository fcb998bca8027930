# The uniaxial block of issue 24 (fdem.cases.uniaxial_block): its mesh, and, on a coarse version,
# that the post-peak stress carries the contact friction through the joints' sliders while the
# ledger closes (doc/notes/fracture.md section 9).
# SPDX-License-Identifier: GPL-2.0-or-later
import numpy as np
import pytest

import fdem
from fdem.cases import uniaxial_block as ub


def test_block_mesh_alternates_its_diagonals():
    m = ub.block_mesh()
    tris, nodes = np.asarray(m.triangles), np.asarray(m.nodes)
    assert len(tris) == 2 * ub.NX * ub.NY == 1040
    p = nodes[tris]
    area = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    assert np.all(area > 0) and area.sum() == pytest.approx(ub.WIDTH * ub.HEIGHT, rel=1e-12)
    # Interior edges: 3 per triangle, boundary ones once, the rest twice: 1,514 joints.
    edges = {}
    for t in tris:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edges[tuple(sorted((a, b)))] = edges.get(tuple(sorted((a, b))), 0) + 1
    assert sum(1 for n in edges.values() if n == 2) == 1514
    # The diagonal of cell (i, j) joins its lower-left and upper-right corners where i + j is even.
    diag = lambda i, j, rising: tuple(sorted((j * (ub.NX + 1) + i + (0 if rising else 1), (j + 1) * (ub.NX + 1) + i + (1 if rising else 0))))
    for i, j in ((0, 0), (1, 0), (0, 1), (7, 12), (19, 25)):
        assert diag(i, j, (i + j) % 2 == 0) in edges and diag(i, j, (i + j) % 2 == 1) not in edges


def test_block_build_counts_and_the_issues_parameters(scene):
    sc = ub.build()
    assert sc.info["triangles"] == 1040 and sc.info["joints"] == 1514 and sc.dt == ub.DT
    m = ub.block_mesh()
    corners_at = lambda y: int(np.sum(np.isclose(np.asarray(m.nodes)[np.asarray(m.triangles)][:, :, 1], y)))
    assert len(sc.info["bottom"]) == corners_at(0.0) and len(sc.info["top"]) == corners_at(ub.HEIGHT)  # each triangle's own copy
    with pytest.raises(ValueError, match="model"):
        ub.build("energy/depth")


LEDGER_REL = 5e-4  # ledger closure / boundary work at 0.2 % strain, coarse block (measured 5.8e-5 and 1.5e-4)


def _coarse_curve(friction):
    sc = ub.build(mesh=2, friction=friction, speed=0.5)
    eps, sig, _ = ub.run_curve(sc, 0.002, samples=40)
    e = fdem.energy()
    return eps, sig, (e["total"] + e["dissipated"] - e["boundary_work"]) / e["boundary_work"]


def test_post_peak_stress_carries_the_contact_friction(scene):
    # 10 x 13 cells at 0.5 m/s: the joints soften past the peak (~41 MPa at 0.14 %); with the contact's
    # friction 0.6 their sliders keep mu |sigma|, with 0 the block loses it with the cohesion (the former
    # law gave the same curve for both).
    eps, frictional, ledger_f = _coarse_curve(0.6)
    eps0, frictionless, ledger_0 = _coarse_curve(0.0)
    assert np.array_equal(eps, eps0)
    early = eps <= 0.001  # intact: mu(z) = tan(phi) = 0.6 in both up to the damage's second order
    assert np.allclose(frictional[early], frictionless[early], rtol=1e-2, atol=1e-3 * frictional.max())
    assert frictional.max() > 35e6 and frictional[-1] > 2 * frictionless[-1] > 0
    assert abs(ledger_f) < LEDGER_REL and abs(ledger_0) < LEDGER_REL


BAND_REL = 0.01  # |stress - band estimate| / peak past the fall, coarse block at 0.05 m/s (measured 0.0021 and 0.0006)


@pytest.mark.parametrize("friction", [0.0, 0.6])
def test_post_peak_stress_is_the_mohr_coulomb_strength_of_its_sliding_band(scene, friction):
    # Past the peak one 45-degree band slides from free side to free side, unconfined: the block carries
    # 2 c z / (1 - mu(z)) with z the cohesion left on the band and mu(z) = mu + (tan(phi) - mu) z the
    # joints' friction (doc/notes/fracture.md section 9.1): 40 z MPa with mu = 0.6, 16 z / (1 - 0.6 z)
    # with mu = 0; the cohesionless limit, 0, for both.
    sc = ub.build(mesh=2, friction=friction, speed=0.05)
    est = []
    eps, sig, _ = ub.run_curve(sc, 0.0025, samples=50, on_sample=lambda s: est.append(ub.residual_estimate(s)))
    k = int(np.argmax(sig))
    fall = k + int(np.argmax(sig[k:] < 0.9 * sig[k]))
    # With mu = 0 the stress drops from the peak in 0.01 % strain, dynamically (mu(z) softens with z),
    # and the block rings about as long again: compare from 0.015 % strain after the fall begins.
    after = np.flatnonzero(eps >= eps[fall] + 1.5e-4)
    assert sig[k] > 35e6 and sig[fall] < 0.9 * sig[k] and len(after) > 10 and est[-1]["z"] < 0.4
    for i in after:
        e = est[i]
        assert e["theta"] == pytest.approx(np.pi / 4, abs=1e-9)
        assert e["friction"] == pytest.approx(friction + (0.6 - friction) * e["z"], rel=1e-12)
        assert abs(sig[i] - e["estimate"]) < BAND_REL * sig[k], (eps[i], sig[i], e["estimate"])
    assert est[-1]["residual"] == 0.0


def test_band_refuses_a_share_outside_0_1_and_an_unstepped_block(scene):
    sc = ub.build(mesh=2)
    with pytest.raises(RuntimeError, match="step"):
        ub.band(sc)
    fdem.run(1)
    for share in (0.0, 1.5, "half"):
        with pytest.raises(ValueError, match="share"):
            ub.band(sc, share)
    # Undamaged, every diagonal (one per cell) is a candidate, with its whole cohesion.
    bd = ub.band(sc, 1.0)
    assert len(bd["joints"]) == 10 * 13 and bd["z"] == pytest.approx(1.0, rel=1e-12) and bd["theta"] == pytest.approx(np.pi / 4, abs=1e-12)
