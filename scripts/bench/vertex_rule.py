# SPDX-License-Identifier: GPL-2.0-or-later
"""What the vertex-neighbour contact rule leaves out, measured on the uniaxial compression test.

    scripts/yade-fdem scripts/bench/vertex_rule.py [--quick] [--out DIR] [--size L/h]

Builds :func:`fdem.cases.uniaxial.build` (energy-conserving contact, plates at 0.5 m/s, 4 x the
paper's dt) and loads the specimen to just before its first joint breaks. The rule refuses
contact to the pairs of elements that share only one vertex of the original mesh while every joint
at that vertex is intact (FDemMeshContact's inner list skips them; the array core has no switch to
turn the rule off). At SAMPLES strains the script evaluates those pairs itself, with the kernels'
overlap geometry (``_fdem_kernels.overlap_batch``) on the nodes as they stand: over the pairs that
overlap, the sum of the contact potential phi = P_n S^2 / (2 S_d) they would hold and the largest
normal force P_n S |grad S| / S_d (S_d: the pair's mean reference area), against the strain energy
and the axial load per element edge. What contact would add at the state the rule gives, not the
trajectory without the rule.
Writes DIR/vertex_rule.json (default results/bench) and prints a markdown table.
"""
import itertools
import os

import numpy as np

from fdem import harness
from fdem.cases import uniaxial

SAMPLES = 12
STRAIN_STOP = 0.0036  # before the first break at L/h = 10 (~0.45 %)


def vertex_pairs(corner_vertex):
    """(P, 2) element pairs sharing exactly one vertex, and that vertex (P,), from each element's
    three original-mesh vertices ``corner_vertex`` (E, 3)."""
    at = {}
    for e, vs in enumerate(corner_vertex):
        for v in vs:
            at.setdefault(int(v), []).append(e)
    pairs, shared = [], []
    for v, elements in at.items():
        for a, b in itertools.combinations(elements, 2):
            if len(set(corner_vertex[a]) & set(corner_vertex[b])) == 1:
                pairs.append((a, b))
                shared.append(v)
    return np.array(pairs, dtype=np.int64).reshape(-1, 2), np.array(shared, dtype=np.int64)


def main():
    p = harness.parser(__doc__.split("\n\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--size", type=int, default=10, help="L/h (default 10)")
    a = harness.parse_args(p)
    import _fdem_kernels as K
    import fdem
    from yade import O
    sc = uniaxial.build("energy/paper", dt=4.0, L_over_h=a.size, plate_speed=0.5)
    sample = sc["sample"]
    tris = sample.triangles
    pairs, shared = vertex_pairs(np.frombuffer(sample.shape.getArray("elementVertex"), dtype=np.int32).reshape(-1, 3))
    ref = sample.reference_nodes[tris]
    ref_area = 0.5 * np.cross(ref[:, 1] - ref[:, 0], ref[:, 2] - ref[:, 0])
    s_d = 0.5 * (ref_area[pairs[:, 0]] + ref_area[pairs[:, 1]])
    pn = sample.material.normalPenalty

    steps = int(STRAIN_STOP * uniaxial.HEIGHT / (2 * 0.5 * O.dt))
    samples = SAMPLES // 2 if a.quick else SAMPLES
    rows, records = [], []
    for _ in range(samples):
        fdem.run(steps // samples)
        x = sample.positions()[tris]
        opened = np.frombuffer(sample.shape.getArray("vertexOpen"), dtype=np.int32)
        held = opened[shared] == 0
        g = K.overlap_batch(np.ascontiguousarray(x[pairs[held, 0]]), np.ascontiguousarray(x[pairs[held, 1]]))
        area, sd = np.asarray(g["area"]), s_d[held]
        touching = area > 0
        pot = float(np.sum(pn * area[touching] ** 2 / (2 * sd[touching])))
        grad = np.linalg.norm(np.asarray(g["grad"]), axis=1)
        force = float(np.max(pn * area * grad / sd, initial=0.0))
        n_touching = int(np.count_nonzero(touching))
        e = fdem.energy()
        sigma = uniaxial.axial_stress(sc)
        edge_load = sigma * sc.info["h"]
        rec = {"strain": uniaxial.strain(O.time, 0.5), "stress": sigma,
               "broken": int(fdem.fracture.joints_engine().brokenJoints), "held_pairs": int(np.count_nonzero(held)),
               "held_pairs_in_contact": n_touching, "held_potential": pot, "strain_energy": e["strain"],
               "potential_rel": pot / e["strain"], "max_held_force": force, "edge_load": edge_load,
               "force_rel": force / edge_load if edge_load else None}
        records.append(rec)
        rows.append([f"{rec['strain'] * 100:.3f}", f"{sigma / 1e6:.1f}", rec["broken"], n_touching, f"{pot:.2e}",
                     f"{rec['potential_rel']:.1e}", f"{force:.2e}",
                     f"{rec['force_rel']:.1e}" if rec["force_rel"] is not None else "-"])
    harness.write_json(os.path.join(a.out, "vertex_rule.json"),
                       {"benchmark": "vertex_rule", "command": harness.command_line(), "L_over_h": a.size,
                        "triangles": sc.info["triangles"], "vertex_pairs": len(pairs), "machine": harness.machine_info(),
                        "results": records})
    print(harness.markdown_table(["strain %", "stress MPa", "broken", "held pairs in contact", "their potential J/m",
                                  "/ strain energy", "max force N/m", "/ load per edge"], rows))


if __name__ == "__main__":
    main()
