# SPDX-License-Identifier: GPL-2.0-or-later
"""How :func:`fdem.engines` lays a scene out for YADE: the bodies' mask bits and the engines' labels
(a leaf of the package: the modules that build bodies, check scenes and make engines all read it)."""
from yade import O
from yade.wrapper import InteractionLoop

# groupMask scheme: a mesh body has ELEMENT_MASK (bit 29) only, which every mesh body shares, so the
# collider pairs any two of them (the contact inside one mesh body is its own table's:
# FDemMesh.selfContact); NewtonIntegrator moves the bodies with bit 0 (YADE's default groupMask:
# spheres, facets) and visits the mesh bodies without moving them (massless, every DOF blocked;
# FDemMeshStep moves their nodes): seeing them at rest is what lets the collider skip the steps in
# which no node has left its body's bound (InsertionSortCollider runs every step when NewtonIntegrator
# visits no body; FDemMeshStep asks for a run when a node leaves the bound).
ELEMENT_MASK = 1 << 29
NEWTON_MASK = 1 | ELEMENT_MASK

#: The labels of the engines :func:`fdem.engines` makes (and :func:`fdem.polyhedra.engines` too,
#: where it has them), by the names :func:`engine` takes.
ENGINE_LABELS = {
    "collider": "collider",
    "interactions": "fdemInteractions",
    "contact_law": "fdemContactLaw",
    "mesh_contact": "fdemMeshContact",
    "mesh_step": "fdemMeshStep",
    "newton": "fdemNewton",
}


def engine(name):
    """The engine (or contact-law functor) of ``O.engines`` that :func:`fdem.engines` labelled ``name``,
    one of :data:`ENGINE_LABELS`: 'collider', 'interactions', 'contact_law' (the polyhedra's),
    'mesh_contact', 'mesh_step', 'newton'. RuntimeError if the scene has none (O.engines not made by
    fdem.engines or fdem.polyhedra.engines, or the model has no such part)."""
    if name not in ENGINE_LABELS:
        raise ValueError(f"engine name {name!r} is not one of {tuple(ENGINE_LABELS)}")
    label = ENGINE_LABELS[name]
    for e in O.engines:
        if e.label == label:
            return e
        if isinstance(e, InteractionLoop):
            for f in e.lawDispatcher.functors:
                if f.label == label:
                    return f
    raise RuntimeError(f"no engine labelled {label!r} ({name}) in O.engines: use O.engines = fdem.engines(...)")
