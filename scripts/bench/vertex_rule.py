# SPDX-License-Identifier: GPL-2.0-or-later
"""What the vertex-neighbour contact rule leaves out, measured on the uniaxial compression test.

    scripts/yade-fdem scripts/bench/vertex_rule.py [--quick] [--out DIR] [--size L/h]

Builds :func:`fdem.cases.uniaxial.build` (energy-conserving contact, plates at 0.5 m/s, 4 x the
paper's dt), clears every triangle's ``vertexNeighbours`` (the rule off: pairs sharing only a
vertex of the original mesh go to contact), and loads the specimen to just before its first joint
breaks. At SAMPLES strains it sums, over the real contacts of the pairs the rule would refuse
(vertex neighbours whose joints at the shared vertex are all intact), the contact potential and
the largest normal force, against the strain energy and the axial load per element edge.
Writes DIR/vertex_rule.json (default results/bench) and prints a markdown table.
"""
import os

from fdem import harness
from fdem.cases import uniaxial

SAMPLES = 12
STRAIN_STOP = 0.0036  # before the first break at L/h = 10 (~0.45 %)


def main():
    p = harness.parser(__doc__.split("\n\n")[0], default_out=os.path.join(harness.REPO, "results", "bench"))
    p.add_argument("--size", type=int, default=10, help="L/h (default 10)")
    a = harness.parse_args(p)
    import fdem
    from yade import O
    sc = uniaxial.build("energy/paper", dt=4.0, L_over_h=a.size, plate_speed=0.5)
    held = {}
    for t in sc["sample"].triangle_ids:
        sh = O.bodies[t].shape
        held[t] = dict(zip(sh.vertexNeighbours, sh.vertexNeighbourCorner))
        sh.vertexNeighbours, sh.vertexNeighbourCorner = [], []

    def would_hold(a_id, b_id):
        corner = held.get(a_id, {}).get(b_id)
        if corner is None:
            return False
        sh = O.bodies[a_id].shape
        ends = [0] + list(sh.cornerJointsEnd)
        return not any(j.shape.broken for j in list(sh.cornerJoints)[ends[corner]:ends[corner + 1]])

    steps = int(STRAIN_STOP * uniaxial.HEIGHT / (2 * 0.5 * O.dt))
    rows, records = [], []
    for _ in range(SAMPLES // 2 if a.quick else SAMPLES):
        fdem.run(steps // (SAMPLES // 2 if a.quick else SAMPLES))
        pot, force, pairs = 0.0, 0.0, 0
        for I in O.interactions:
            if I.isReal and would_hold(I.id1, I.id2):
                pairs += 1
                pot += I.phys.potential
                force = max(force, I.phys.normalForce.norm())
        e = fdem.energy()
        sigma = uniaxial.axial_stress(sc)
        edge_load = sigma * sc.info["h"]
        rec = {"strain": uniaxial.strain(O.time, 0.5), "stress": sigma,
               "broken": int(fdem.fracture.joints_engine().brokenJoints), "held_pairs_in_contact": pairs,
               "held_potential": pot, "strain_energy": e["strain"], "potential_rel": pot / e["strain"],
               "max_held_force": force, "edge_load": edge_load, "force_rel": force / edge_load if edge_load else None}
        records.append(rec)
        rows.append([f"{rec['strain'] * 100:.3f}", f"{sigma / 1e6:.1f}", rec["broken"], pairs, f"{pot:.2e}",
                     f"{rec['potential_rel']:.1e}", f"{force:.2e}", f"{rec['force_rel']:.1e}"])
    harness.write_json(os.path.join(a.out, "vertex_rule.json"),
                       {"benchmark": "vertex_rule", "command": harness.command_line(), "L_over_h": a.size,
                        "triangles": sc.info["triangles"], "machine": harness.machine_info(), "results": records})
    print(harness.markdown_table(["strain %", "stress MPa", "broken", "held pairs in contact", "their potential J/m",
                                  "/ strain energy", "max force N/m", "/ load per edge"], rows))


if __name__ == "__main__":
    main()
