"""The task panels' logic without Qt (freecad.cyclidic_wb.params) in freecadcmd: valid values are
stored and measured on FreeCAD's shapes; invalid ones raise an error naming the parameter (or the
core's error naming the edge/face) and store nothing."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def pr(freecad):
    return freecad.run("fc_params.py")


def test_numbers_are_parsed_or_refused_with_the_field_name(pr):
    assert pr["number_ok"] == [12.5, 40.0]
    for k, r in pr["number"].items():
        assert r["type"] == "ParameterError" and r["parameter"] == "x", (k, r)
    assert "not a number" in pr["number"]["text"]["message"] and ">= 0" in pr["number"]["negative"]["message"]


@pytest.mark.parametrize("name, kind, words", [
    ("zero", "ParameterError", "must not be 0"), ("straight", "ParameterError", "< 180"),
    ("text", "ParameterError", "not a number"), ("nothing", "ParameterError", "select one or more edges"),
    ("second_net", "CreaseError", "edge 0-1 is on the boundary"), ("not_an_edge", "MeshError", "vertices 0 and 12")])
def test_bad_crease_values_are_refused(pr, name, kind, words):
    r = pr["crease_bad"][name]
    assert r is not None and r["type"] == kind and words in r["message"], r


def test_refused_creases_store_nothing_on_any_net(pr):
    assert pr["crease_kept"]


def test_crease_is_grown_to_the_boundary_and_measured(pr):
    c = pr["crease"]
    assert c["edges"] == ["5-6 6-7 7-8 8-9"] and c["angles"] == [20.0] and "Invalid" not in c["state"]
    assert len(c["measured"]) == 4 and all(abs(a - 20.0) < 1e-6 for a in c["measured"])
    assert "1 crease polyline(s) at 20 deg" in pr["crease_msg"]


def test_fair_lowers_the_energy_and_stores_the_tangent_choice(pr):
    f = pr["fair"]
    assert pr["fair_bad"]["parameter"] == "selection"
    assert f["mode"] == "Angles" and f["tangent"] is False and f["after"] < f["before"]
    assert "Invalid" not in f["state"]


def test_thickness_refusals_and_the_stored_solid(pr):
    bad = pr["thickness_bad"]
    assert bad["negative"]["parameter"] == "thickness" and bad["side"]["parameter"] == "side"
    assert bad["focal"]["type"] == "ThickeningError" and bad["focal"]["face"] == 0
    assert pr["thickness_kept"]
    t = pr["thickness"]
    assert t["type"] == "Solid" and t["valid"] and t["t"] == 80.0 and t["side"] == "centre" and t["volume"] > 0
    assert pr["thickness_zero"] == "Shell"


def test_net_from_face_refusals_make_nothing_and_the_target_is_used(pr):
    bad = pr["face_bad"]
    assert bad["negative"]["parameter"] == "target edge length" and "Face7 is not a face" in bad["no_face"]["message"]
    assert bad["nothing"]["parameter"] == "selection" and pr["face_nothing_made"]
    f = pr["face"]
    assert f["valid"] and f["faces"] > 0 and f["target"] == 300.0 and "Invalid" not in f["state"]


def test_fem_refusals_make_nothing_and_the_values_reach_the_fem_objects(pr):
    bad = pr["fem_bad"]
    assert bad["thickness"]["parameter"] == "shell thickness" and bad["size"]["parameter"] == "element size"
    assert bad["supports"]["parameter"] == "supports" and bad["no_loads"]["parameter"] == "loads"
    assert "closed in u" in bad["closed"]["message"]
    assert pr["fem_nothing_made"]
    f = pr["fem"]
    assert f["thickness"] == 60.0 and f["supports"] == 1 and f["size"] == 500.0
    assert f["loads"] == ["Fem::ConstraintPython", "Fem::ConstraintPressure"]     # self-weight, pressure
