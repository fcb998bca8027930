# SPDX-License-Identifier: GPL-2.0-or-later
"""Draw in gmsh, name the parts, run: a rock dropped on a base held by its named bottom edge.

    scripts/yade-fdem --python examples/gmsh_parts.py [examples/rock_on_base.geo]

The .geo names the surfaces 'rock' and 'base' and the curve 'bottom'; gmsh meshes it, and
fdem.mesh.read_groups gives one mesh per surface with the curve as a node set.
"""
import os
import subprocess
import sys
import tempfile

import fdem
from yade import O

geo = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "rock_on_base.geo")
msh = os.path.join(tempfile.mkdtemp(), "parts.msh")
subprocess.run(["gmsh", "-2", geo, "-format", "msh41", "-o", msh], check=True, capture_output=True)

parts = fdem.mesh.read_groups(msh)                      # {'base': Mesh, 'rock': Mesh}
materials = {"rock": fdem.material(young=30e9, poisson=0.25, density=2700),
             "base": fdem.material(young=10e9, poisson=0.2, density=2000)}
bodies = fdem.add_bodies(parts, materials, velocities={"rock": (0.0, -0.5)})
base, rock = bodies["base"], bodies["rock"]
base.fix(base.nodes_on("bottom"))                       # the named curve, as node ids
O.engines = fdem.engines(contact="energy", gravity=(0, -9.81), dt="auto")
fdem.run(20000)
print("t", O.time, "s; rock velocity", rock.velocity(), "contact force on the rock", rock.contact_force())
