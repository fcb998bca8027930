# SPDX-License-Identifier: GPL-2.0-or-later
"""Named gmsh parts: fdem.mesh.read_groups on meshes that Debian's gmsh makes from tests/data/*.geo
(formats 2.2 and 4.1), connected regions, fdem.add_bodies and ArrayBody.nodes_on, and the 3.2
incline built from a .geo against the built-in mesher's run."""
import os
import shutil
import subprocess

import numpy as np
import pytest

import fdem.mesh as fm

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(REPO, "tests", "data")
FORMATS = ("msh22", "msh41")


def gmsh_mesh(tmp_path, geo, file_format):
    """The .msh that gmsh makes of tests/data/``geo`` in ``file_format``."""
    gmsh = shutil.which("gmsh")
    if gmsh is None:
        pytest.skip("no gmsh binary (scripts/setup installs Debian's gmsh)")
    out = tmp_path / f"{geo}.{file_format}.msh"
    subprocess.run([gmsh, "-2", os.path.join(DATA, geo), "-format", file_format, "-o", str(out)], check=True,
                   capture_output=True, timeout=120)
    return out


def node_rows(mesh, name):
    return mesh.nodes[mesh.node_sets[name]]


# --- read_groups ---------------------------------------------------------------------------------
@pytest.mark.parametrize("file_format", FORMATS)
def test_read_groups_areas_and_node_sets(tmp_path, file_format):
    parts = fm.read_groups(gmsh_mesh(tmp_path, "rock_on_base.geo", file_format))
    assert list(parts) == ["base", "rock", "blocks"]
    base, rock, blocks = parts["base"], parts["rock"], parts["blocks"]
    assert base.area() == pytest.approx(0.04 * 0.01, rel=1e-12)
    assert rock.area() == pytest.approx(0.02 * 0.01, rel=1e-12)
    assert blocks.area() == pytest.approx(2 * 0.005 * 0.005, rel=1e-12)
    for m in parts.values():
        m.check_conforming()
    x, y = base.nodes[:, 0], base.nodes[:, 1]
    assert set(base.node_sets) == {"bottom", "interface", "corner"}
    np.testing.assert_array_equal(base.node_sets["bottom"], np.flatnonzero(y == 0))
    np.testing.assert_array_equal(base.node_sets["interface"], np.flatnonzero((y == 0.01) & (x >= 0.01) & (x <= 0.03)))
    np.testing.assert_array_equal(node_rows(base, "corner"), [[0.0, 0.0]])
    # the interface is on both surfaces, each with its own copy of the nodes
    assert set(rock.node_sets) == {"interface"}
    np.testing.assert_array_equal(rock.node_sets["interface"], np.flatnonzero(rock.nodes[:, 1] == 0.01))
    np.testing.assert_array_equal(node_rows(rock, "interface"), node_rows(base, "interface"))
    assert dict(blocks.node_sets) == {}


@pytest.mark.parametrize("file_format", FORMATS)
def test_read_refuses_several_surfaces(tmp_path, file_format):
    path = gmsh_mesh(tmp_path, "rock_on_base.geo", file_format)
    with pytest.raises(ValueError, match=r"3 physical surfaces \('base', 'rock', 'blocks'\).*read_groups"):
        fm.read(path)


def test_read_groups_needs_named_surfaces(tmp_path):
    meshio = pytest.importorskip("meshio")
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    plain = tmp_path / "plain.msh"
    meshio.write(str(plain), meshio.Mesh(pts, [("triangle", np.array([[0, 1, 2]]))]), file_format="gmsh22", binary=False)
    assert fm.read(plain).area() == 0.5  # as before: a file without groups is read whole
    with pytest.raises(ValueError, match="no physical surface is named"):
        fm.read_groups(plain)
    unnamed = tmp_path / "unnamed.msh"
    cells = [("triangle", np.array([[0, 1, 2]]))]
    tags = {"gmsh:physical": [np.array([7])], "gmsh:geometrical": [np.array([1])]}
    meshio.write(str(unnamed), meshio.Mesh(pts, cells, cell_data=tags), file_format="gmsh22", binary=False)
    with pytest.raises(ValueError, match="physical surface 7 has no name"):
        fm.read_groups(unnamed)


# --- regions --------------------------------------------------------------------------------------
def test_regions_connect_through_edges_not_vertices():
    # two triangles sharing an edge, and a third touching them at the vertex (1, 1) only
    m = fm.Mesh([(0, 0), (1, 0), (1, 1), (0, 1), (2, 1), (2, 2)], [(0, 1, 2), (0, 2, 3), (2, 4, 5)])
    np.testing.assert_array_equal(m.regions(), [0, 0, 1])
    with pytest.raises(ValueError, match=r"2 disconnected regions.*region 1 begins at triangle 2 near"):
        m.check_connected()
    first, second = m.split_regions()
    assert (first.area(), second.area()) == (1.0, 0.5)
    np.testing.assert_array_equal(second.nodes, [(1, 1), (2, 1), (2, 2)])
    fm.rectangle(1, 1, 0.25, pattern="cross").check_connected()


def test_node_sets_follow_splits_transformations_and_merge():
    left = fm.Mesh([(0, 0), (1, 0), (0, 1)], [(0, 1, 2)], node_sets={"foot": [1, 0, 1]})
    np.testing.assert_array_equal(left.node_sets["foot"], [0, 1])  # sorted, repeats dropped
    moved = left.translated(1, 0).rotated(0.0)
    np.testing.assert_array_equal(moved.node_sets["foot"], [0, 1])
    right = fm.Mesh([(1, 0), (1, 1), (0, 1)], [(0, 1, 2)], node_sets={"foot": [0], "head": [1]})
    joined = fm.merge(left, right)
    np.testing.assert_array_equal(joined.nodes[joined.node_sets["foot"]], [(0, 0), (1, 0)])
    np.testing.assert_array_equal(joined.nodes[joined.node_sets["head"]], [(1, 1)])
    with pytest.raises(ValueError, match="node set 'foot' holds node index 3, out of range for 3 nodes"):
        fm.Mesh(left.nodes, left.triangles, {"foot": [3]})


# --- bonded parts: duplicated and non-conforming nodes, with their location ------------------------
@pytest.mark.parametrize("file_format", FORMATS)
def test_parts_meant_to_be_bonded(tmp_path, file_format):
    parts = fm.read_groups(gmsh_mesh(tmp_path, "bonded_pair.geo", file_format))
    # 'pair' (left and right drawn apart) holds their duplicated nodes on x = 10 mm
    with pytest.raises(ValueError, match=r"nodes \d+ and \d+ coincide at \(0\.01, .*5 such pairs"):
        parts["pair"].check_conforming()
    bonded = fm.merge(parts["left"], parts["right"])  # coincident nodes join
    assert bonded.area() == pytest.approx(2e-4, rel=1e-12)
    np.testing.assert_array_equal(bonded.node_sets["left_bottom"], np.flatnonzero((bonded.nodes[:, 1] == 0)
                                                                                 & (bonded.nodes[:, 0] <= 0.01)))
    with pytest.raises(ValueError, match=r"node \d+ at \(0\.00\d+, 0\.01\) lies inside edge .* not conforming"):
        fm.merge(parts["left"], parts["top"])  # 1.5 mm nodes against 2.5 mm ones


# --- scenes ---------------------------------------------------------------------------------------
def test_add_body_rejects_disconnected_meshes(scene):
    import fdem
    mat = fdem.material(young=1e6, poisson=0.3, density=1000)
    two = fm.merge(fm.rectangle(1, 1, 1, pattern="diagonal"), fm.rectangle(1, 1, 1, pattern="diagonal", origin=(2, 0)))
    with pytest.raises(ValueError, match="2 disconnected regions"):
        fdem.add_body(two, mat)
    assert len(fdem.add_body(two, mat, allow_disconnected=True).triangles) == 4


@pytest.mark.parametrize("file_format", FORMATS)
def test_add_bodies_by_name(scene, tmp_path, file_format):
    import fdem
    parts = fm.read_groups(gmsh_mesh(tmp_path, "rock_on_base.geo", file_format))
    rock_mat = fdem.material(young=30e9, poisson=0.25, density=2700)
    base_mat = fdem.material(young=10e9, poisson=0.2, density=2000)
    mats = {"rock": rock_mat, "base": base_mat, "blocks": rock_mat}
    with pytest.raises(ValueError, match=r"part 'blocks': the mesh has 2 disconnected regions"):
        fdem.add_bodies(parts, mats)
    assert len(scene.bodies) == 0  # checked before adding any
    with pytest.raises(ValueError, match="materials: no material for part 'blocks'"):
        fdem.add_bodies(parts, {"rock": rock_mat, "base": base_mat})
    with pytest.raises(ValueError, match="fixed: 'bsae' is not a part"):
        fdem.add_bodies(parts, mats, fixed=("bsae",))
    bodies = fdem.add_bodies(parts, mats, fixed="base", velocities={"rock": (0.1, 0)}, split="region")
    assert list(bodies) == ["base/0", "rock/0", "blocks/0", "blocks/1"]
    base, rock = bodies["base/0"], bodies["rock/0"]
    assert base.fixed and not rock.fixed and base.material is base_mat and rock.material is rock_mat
    assert base.mass() == pytest.approx(2000 * 4e-4, rel=1e-12)
    assert rock.velocity() == pytest.approx([0.1, 0], abs=1e-15)
    assert [b.mass() for b in (bodies["blocks/0"], bodies["blocks/1"])] == pytest.approx([2700 * 25e-6] * 2, rel=1e-12)
    bottom = base.nodes_on("bottom")
    assert all(type(i) is int for i in bottom)
    assert sorted(bottom) == sorted(base.nodes_where(lambda x, y: y == 0))
    assert sorted(rock.nodes_on("interface")) == sorted(rock.nodes_where(lambda x, y: y == 0.01))
    with pytest.raises(ValueError, match="has no node set 'bottom'; its node sets: 'interface'"):
        rock.nodes_on("bottom")
    # node sets drive fix and set_velocity (prescribed: bit 0 x, bit 1 y)
    from fdem.arrays import PRESCRIBED_X, PRESCRIBED_Y
    rock.set_velocity((0.0, -0.2), nodes=rock.nodes_on("interface"), axes="y")
    assert all(rock.velocities()[i, 1] == -0.2 and rock.prescribed()[i] == PRESCRIBED_Y for i in rock.nodes_on("interface"))
    base.release()
    base.fix(base.nodes_on("bottom"))
    held = set(base.nodes_on("bottom"))
    assert all((base.prescribed()[i] == PRESCRIBED_X | PRESCRIBED_Y) == (i in held) for i in base.node_ids)
    assert (rock.positions()[rock.nodes_on("interface"), 1] == 0.01).all()  # plain-int ids index the body's arrays


# --- paper 3.2 from a .geo ------------------------------------------------------------------------
def quick_incline_errors(block):
    """(relative error of the velocity along the incline against Eq. 34, of the normal force against
    Eq. 35) of ``block`` after 2000 steps at mu = 0.2."""
    import fdem
    from fdem.cases import incline
    from yade import O
    fdem.run(2000)
    v = block.velocity() @ incline.TANGENT / incline.velocity(0.2, O.time) - 1
    fn = block.contact_force() @ incline.NORMAL / incline.analytical_forces(0.2, block.mass())[0] - 1
    return v, fn


def test_incline_from_geo_matches_the_built_in_mesh(scene, tmp_path):
    import fdem
    from fdem import models
    from fdem.cases import incline
    model = "energy/paper"
    built_in = quick_incline_errors(incline.build(model, mu=0.2, height=incline.HEIGHT_QUICK)["block"])
    scene.reset()
    parts = fm.read_groups(gmsh_mesh(tmp_path, "incline_quick.geo", "msh41"))
    assert parts["incline"].area() == pytest.approx(0.5 * incline.HEIGHT_QUICK ** 2 / np.tan(incline.PSI), rel=1e-12)
    assert parts["block"].area() == pytest.approx(incline.SIDE ** 2, rel=1e-12)
    slope = parts["incline"].nodes[parts["incline"].node_sets["slope"]]
    assert np.abs((slope - incline.top(incline.HEIGHT_QUICK)) @ incline.NORMAL).max() < 1e-15
    mat = fdem.material(young=incline.E, poisson=incline.NU, density=incline.RHO, damping=incline.ETA,
                        normal_penalty=incline.PN, shear_penalty=incline.PS, friction=0.2)
    bodies = fdem.add_bodies(parts, mat, fixed=("incline",))
    scene.engines = fdem.engines(gravity=(0.0, -incline.G), dt=incline.DT, **models.engine_options(model))
    from_geo = quick_incline_errors(bodies["block"])
    # measured: built-in (36 + 34 triangles) v 1.05e-6, F_n -1.11e-4; gmsh (42 + 37) v 5.39e-7, F_n -1.26e-4
    for v, fn in (built_in, from_geo):
        assert abs(v) < 2e-6 and abs(fn) < 2e-4


def test_example_script_runs():
    if shutil.which("gmsh") is None:
        pytest.skip("no gmsh binary (scripts/setup installs Debian's gmsh)")
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python", os.path.join(REPO, "examples", "gmsh_parts.py")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    vy = float(run.stdout.split("rock velocity [")[1].split("]")[0].split()[1])
    assert vy > 0  # the rock dropped at 0.5 m/s on the held base has bounced back
