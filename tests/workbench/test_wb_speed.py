"""The workbench's fast constructions (issue 17) give the same shapes as the exact slow ones,
checked in freecadcmd against closed forms and the core (speed itself is in bench/)."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def speed(freecad):
    return freecad.run("fc_speed.py")


def test_sewn_net_shell_has_the_mesh_topology_with_shared_edges(speed):
    n = speed["net"]
    assert n["valid"] and n["closed"] and n["slow_valid"]
    assert [n["faces"], n["edges"]] == n["mesh"] and n["matched"] == n["mesh"][1]
    assert n["shared"]                                   # every mesh edge bounds two faces
    assert n["faces_in_order"]                           # faces[f] is patch f
    assert n["ends_err"] < 1e-9 * n["scale"]             # edges[e] runs between mesh.edges[e]
    assert n["on_torus"] < 1e-9 * n["scale"]


def test_sewn_net_shell_equals_the_fixed_shared_edge_shell(speed):
    a, b = speed["net"]["area"]
    assert a == pytest.approx(b, rel=1e-9)


def test_closed_net_solid_has_the_torus_volume(speed):
    n = speed["net"]
    got, want = n["volume"]
    assert n["solid_valid"] and n["object_type"] == "Solid"
    assert got == pytest.approx(want, rel=1e-6) and n["object_volume"] == pytest.approx(want, rel=1e-6)


@pytest.mark.parametrize("case", ["torus", "inverted", "reversed", "cgal", "cgal_reversed"])
def test_closed_solid_oriented_from_the_mesh_has_part_solids_volume(speed, case):
    """The net object's closed solid is oriented from the mesh's signed volume and the faces'
    normals (no point classification); Part.Solid classifies.  Same positive volume, also for an
    inside-out net (inverted) and a reversed mesh, where the sign is -1 and the shell is reversed,
    and for the planar-quad shell of CGAL's torus_quad.off (a closed mesh made by other people)
    both ways round."""
    o = speed["oriented"][case]
    assert o["sign"] in (1, -1) and o["type"] == "Solid" and o["valid"]
    fast, slow = o["volume"]
    assert slow > 0 and fast == pytest.approx(slow, rel=1e-12)
    assert o["faces"][0] == o["faces"][1]


def test_closed_solid_orientation_covers_both_signs(speed):
    assert {o["sign"] for o in speed["oriented"].values()} == {1, -1}


def test_mesh_shell_is_the_planar_quads_with_shared_edges(speed):
    m = speed["mesh"]
    assert m["valid"] and m["closed"] and m["type"] == "Shell" and m["planar"]
    assert [m["faces"], m["edges"], m["vertices"]] == m["want"]
    assert m["corner_err"] < 1e-9 * 4000.0
    a, want = m["area"]
    assert a == pytest.approx(want, rel=1e-9)


def test_panels_kept_when_the_net_geometry_did_not_change_and_rebuilt_when_it_did(speed):
    p = speed["panels"]
    assert p["kept"] and p["rebuilt"]
    assert p["solids"] == p["want"] and p["valid"]
    assert p["corner_err_after"] < 1e-6                   # the rebuilt solids have the new corners (mm)
    assert all("Invalid" not in s and "Touched" not in s for s in p["states"])


def test_planar_solids_fall_back_for_inside_out_polyhedra(speed):
    f = speed["fallback"]
    assert all(f["valid"])
    assert f["volume"] == pytest.approx(f["want"], rel=1e-9)
