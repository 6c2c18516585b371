"""Workbench objects made and recomputed in freecadcmd; invariants measured on FreeCAD's shapes."""
import math
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def objects(freecad):
    return freecad.run("fc_objects.py")


KINDS = ["Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding", "Monge"]


@pytest.mark.parametrize("kind", KINDS)
def test_net_faces_are_exact_rational_biquadratic(objects, kind):
    r = objects["kinds"][kind]
    assert "Invalid" not in r["net_state"] and "Invalid" not in r["mesh_state"], r["status"]
    assert r["valid"] and r["mesh_shape_valid"]
    # a net closed in both directions bounds a solid (outward, positive volume); others are shells
    assert r["shape_type"] == ("Solid" if r["mesh_closed"] else "Shell")
    if r["mesh_closed"]:
        assert r["volume"] > 0
    assert r["faces"] == r["mesh_faces"] == r["patch_count"] == r["mesh_shape_faces"]
    for s in r["surfaces"]:
        assert s["bspline"] and s["udeg"] == 2 and s["vdeg"] == 2, s
    # circles need weights: every patch is rational (in the curved directions at least)
    assert all(s["rational"] for s in r["surfaces"])


@pytest.mark.parametrize("kind", KINDS)
def test_shell_shares_edges(objects, kind):
    r = objects["kinds"][kind]
    assert r["edges"] == r["mesh_edges"] == r["edges_matched"]
    assert r["interior_two_faces"]
    assert r["max_edge_tolerance"] <= 1e-6


@pytest.mark.parametrize("kind", KINDS)
def test_smooth_net_is_g1(objects, kind):
    assert objects["kinds"][kind]["max_smooth_angle"] < 1e-7


@pytest.mark.parametrize("kind", ["Torus", "Sphere", "Cylinder", "Cone"])
def test_points_lie_on_the_true_surface(objects, kind):
    # 1e-9 of the size (3000 mm): FreeCAD evaluating our control nets reproduces the surface
    assert objects["kinds"][kind]["max_distance"] < 3e-6


def test_full_torus_is_a_closed_shell_with_the_exact_volume(objects):
    assert objects["kinds"]["Torus"]["closed"]
    assert math.isclose(objects["torus_volume"], objects["torus_volume_exact"], rel_tol=1e-9)
    assert math.isclose(objects["kinds"]["Torus"]["volume"], objects["torus_volume_exact"], rel_tol=1e-9)


def test_property_change_recomputes(objects):
    assert objects["after_change_faces"] == 10 * 6
    assert objects["after_change_valid"]
