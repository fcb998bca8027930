# SPDX-License-Identifier: GPL-2.0-or-later
"""The contact models a case can be built with, by name, and what each means for the engines.

Names (``MODELS``), used by :mod:`fdem.cases`, the paper scripts and the benchmarks alike:

* ``energy/paper``: the paper's energy-conserving overlap-area contact, per element pair, force
  spread to the nodes by the paper's scheme (at the contact point, by shape functions);
* ``energy/variational``: the same potential, nodal forces exactly -phi' dS/dx;
* ``energy/body``: one potential of the summed overlap of each pair of bodies
  (:attr:`FDemMeshContact.potential` 'body'), the paper's distribution;
* ``energy/depth`` (opt-in, :data:`OPT_IN_MODELS`): the overlap-integrated depth potential per element pair
  (:attr:`FDemMeshContact.potential` 'depth'), the per-pair law's Coulomb shear;
* ``munjiza``: Munjiza's potential contact with its edge-slide friction;
* ``polyhedra``: YADE's stock rigid polyhedra (:mod:`fdem.polyhedra`), the FDEM penalty mapped onto
  the stock law through the meshes' penalty length;
* ``polyhedra/soft``: the same, softened so that the static penetration is 100 x the overlap the
  stock intersection resolves.
"""

MODELS = ("energy/paper", "energy/variational", "energy/body", "munjiza", "polyhedra", "polyhedra/soft")
FDEM_MODELS = ("energy/paper", "energy/variational", "energy/body", "munjiza")
#: FDEM models a case supports only where its ``MODELS`` lists them (not part of MODELS and
#: FDEM_MODELS, which every case and benchmark iterates): ``energy/depth`` (collision, incline, mesh_sensitivity, normal_direction, tangential).
OPT_IN_MODELS = ("energy/depth",)
POLYHEDRA_MODELS = ("polyhedra", "polyhedra/soft")
#: The FDEM models of the deformable bodies (:class:`FDemMesh`): all but the rigid prisms'.
ARRAY_MODELS = ("energy/paper", "energy/variational", "energy/body", "energy/depth", "munjiza")

_ENGINE_OPTIONS = {
    "energy/paper": dict(contact="energy", distribution="paper", potential="pair"),
    "energy/variational": dict(contact="energy", distribution="variational", potential="pair"),
    "energy/body": dict(contact="energy", distribution="paper", potential="body"),
    "energy/depth": dict(contact="energy", potential="depth"),
    "munjiza": dict(contact="munjiza"),
}


def check(model, allowed=MODELS + OPT_IN_MODELS):
    """``model`` if it is one of ``allowed``, else ValueError naming it and the choices."""
    if model not in allowed:
        raise ValueError(f"model = {model!r} is not one of {tuple(allowed)}")
    return model


def is_polyhedra(model):
    """The model is built of rigid prisms by :mod:`fdem.polyhedra`."""
    return check(model) in POLYHEDRA_MODELS


def engine_options(model, depth_length=None):
    """The keyword arguments of :func:`fdem.engines` that select ``model`` (an FDEM model);
    ``depth_length`` [m], the depth potential's l_ref, is passed for ``energy/depth`` only (None:
    the engines' default)."""
    options = dict(_ENGINE_OPTIONS[check(model, FDEM_MODELS + OPT_IN_MODELS)])
    if options.get("potential") == "depth" and depth_length is not None:
        options["depth_length"] = depth_length
    return options


def step_options(model, depth_length=None):
    """The keyword arguments of :func:`fdem.time_steps` and :func:`fdem.capped_dt` for ``model``
    (an FDEM model), so that a case can bound its step before it builds the engines: the contact
    bound of the depth potential for ``energy/depth``, with the same ``depth_length`` as
    :func:`engine_options`; the per-pair one otherwise."""
    options = engine_options(model, depth_length)
    return {"potential": "depth", "depth_length": options.get("depth_length")} if options.get("potential") == "depth" \
        else {"potential": "pair"}
