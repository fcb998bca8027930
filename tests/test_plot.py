# SPDX-License-Identifier: GPL-2.0-or-later
"""fdem.plot.velocity_field: one polygon per triangle, coloured by its speed."""
import numpy as np
import pytest

fdem = pytest.importorskip("fdem")
pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fdem.plot import velocity_field  # noqa: E402


def test_one_polygon_per_triangle_with_its_speed(scene):
    mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    a = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.004), mat, velocity=(0.3, 0.4))
    b = fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005, origin=(0.02, 0)), mat, velocity=(0, -2))
    v = b.velocities().copy()
    v[0] = (1.0, 0.0)
    b.set_velocities(v)
    fig, (ax1, ax2) = plt.subplots(1, 2)
    polys = velocity_field(ax1)
    tris = np.concatenate([a.positions()[a.triangles], b.positions()[b.triangles]])
    assert len(polys.get_paths()) == len(tris)
    for path, t in zip(polys.get_paths(), tris):
        np.testing.assert_array_equal(path.vertices[:3], t)
    v = np.concatenate([a.velocities()[a.triangles], b.velocities()[b.triangles]]).mean(axis=1)
    np.testing.assert_allclose(polys.get_array(), np.linalg.norm(v, axis=1), rtol=1e-15)
    assert polys.get_clim() == (0.0, pytest.approx(np.linalg.norm(v, axis=1).max(), rel=1e-15))
    # a shared scale and the colours it gives
    shared = velocity_field(ax2, bodies=[a], vmax=4.0)
    assert len(shared.get_paths()) == len(a.triangles) and shared.get_clim() == (0.0, 4.0)
    fig.canvas.draw()
    np.testing.assert_array_equal(shared.get_facecolors(), shared.cmap(shared.norm(np.full(len(a.triangles), 0.5))))
    plt.close(fig)


@pytest.mark.parametrize("vmax", [0.0, -1.0, np.nan])
def test_bad_vmax_is_named(scene, vmax):
    fdem.add_body(fdem.mesh.rectangle(0.01, 0.01, 0.005), fdem.material(young=1e9, poisson=0.2, density=1000))
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="vmax"):
        velocity_field(ax, vmax=vmax)
    plt.close(fig)
