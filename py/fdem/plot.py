# SPDX-License-Identifier: GPL-2.0-or-later
"""Pictures of the scene like the paper's Fig. 14: triangles filled by their velocity magnitude."""
import numpy as np

from . import _snapshot

__all__ = ["velocity_field", "velocity_picture", "draw_velocity"]


def velocity_field(ax, bodies=None, vmax=None, cmap="jet", **kw):
    """Draw every triangle of ``bodies`` (:class:`fdem.arrays.ArrayBody` list; None: the whole scene)
    on the matplotlib axes ``ax``, filled by the magnitude of the mean velocity of its three nodes
    [m/s], on the colour scale [0, ``vmax``] (None: the largest of this picture; give one ``vmax`` to
    pictures that share a colour bar); labels the axes x, y [m]. Returns the PolyCollection:
    ``fig.colorbar(it, ax=axes)``."""
    return draw_velocity(ax, velocity_picture(bodies), vmax, cmap, **kw)


def velocity_picture(bodies=None):
    """What :func:`velocity_field` draws, as arrays to draw later with :func:`draw_velocity`
    (picklable: a checkpointed run keeps its pictures): ``(corners (M, 3, 2) [m], speed (M,) [m/s])``."""
    snap = _snapshot.take(bodies)
    return snap.points[snap.triangles], np.linalg.norm(snap.velocity[snap.triangles].mean(axis=1), axis=1)


def draw_velocity(ax, picture, vmax=None, cmap="jet", **kw):
    """Draw a :func:`velocity_picture` on ``ax`` as :func:`velocity_field` does; returns the PolyCollection."""
    from matplotlib.collections import PolyCollection

    corners, speed = picture
    if vmax is not None and not (np.isfinite(vmax) and vmax > 0):
        raise ValueError(f"vmax must be None or a positive finite speed [m/s], got {vmax!r}")
    top = vmax if vmax is not None else (float(speed.max()) if len(speed) and speed.max() > 0 else 1.0)
    polygons = PolyCollection(corners, array=speed, cmap=cmap, edgecolors="face", **kw)
    polygons.set_clim(0.0, top)
    ax.add_collection(polygons)
    ax.set_aspect("equal")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.autoscale_view()
    return polygons
