"""Creases, fairing, file meshes and Möbius inversion through the workbench objects, measured on
FreeCAD's faces."""
import math
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def creases(freecad):
    return freecad.run("fc_creases.py", phi=17.0)


def _key(e):
    a, b = sorted(e)
    return f"{a}-{b}"


def test_creased_net_is_valid(creases):
    assert "Invalid" not in creases["state"], creases["status"]
    assert creases["valid"]


def test_picked_edge_grows_to_the_boundary(creases):
    bnd = set(creases["boundary_vertices"])
    for poly in creases["polylines"]:
        assert len(poly) >= 2
        assert poly[0][0] in bnd or poly[0][1] in bnd
        assert poly[-1][0] in bnd or poly[-1][1] in bnd


def test_crease_edges_carry_the_crease_angle(creases):
    crease_edges = {}
    for poly, ang in zip(creases["polylines"], creases["angles_deg"]):
        for e in poly:
            crease_edges[_key(e)] = abs(math.radians(ang))
    seen = 0
    for key, rec in creases["edges"].items():
        want = crease_edges.get(key, 0.0)
        for got in rec["angles"]:
            assert abs(got - want) < 1e-8, (key, got, want)
        seen += key in crease_edges
    assert seen == len(crease_edges)


def test_crease_sign_follows_the_library_convention(creases):
    """Positive = ridge: n_Y = R(t, phi) n_X, X the face running the edge lo -> hi."""
    signed = creases["signed"]
    n = 0
    for poly, ang in zip(creases["polylines"], creases["angles_deg"]):
        for e in poly:
            for got in signed[_key(e)]:
                assert abs(got - math.radians(ang)) < 1e-8, (e, got, ang)
            n += 1
    assert n == sum(len(p) for p in creases["polylines"])
    others = [a for k, v in signed.items() if k not in {_key(e) for p in creases["polylines"] for e in p} for a in v]
    assert others and max(abs(a) for a in others) < 1e-8


def test_crease_edges_are_named_on_the_object(creases):
    by_index = {rec["index"]: k for k, rec in creases["edges"].items()}
    named = {by_index[i] for i in creases["crease_indices"]}
    want = {_key(e) for poly in creases["polylines"] for e in poly}
    assert named == want
    expected = sorted(abs(a) for poly, a in zip(creases["polylines"], creases["angles_deg"]) for _ in poly)
    assert sorted(creases["measured_property"]) == pytest.approx(expected, abs=1e-7)


def test_crease_stopping_inside_is_reported(creases):
    assert creases["bad_refused"] and "stops at interior vertex" in creases["bad_refused"]
    assert creases["bad_stored"] == []
    assert "Invalid" in creases["bad_state"]
    assert "stops at interior vertex" in creases["bad_status"]


def test_fair_lowers_the_energy(creases):
    f = creases["fair"]
    assert "Invalid" not in f["state"] and f["valid"]
    assert f["after"] < f["before"]
    assert f["property_after"] == pytest.approx(f["after"], rel=1e-9)


def test_net_from_json_takes_its_frame_and_creases(creases):
    j = creases["file_json"]
    assert "Invalid" not in j["state"], j["status"]
    assert j["valid"] and j["faces"] == 30 and j["frame_mode"] == "Angles"
    assert len(j["crease_edges"]) == 1
    assert j["measured"] == pytest.approx([17.0] * len(creases["polylines"][0]), abs=1e-7)
    o = creases["file_obj"]
    assert "Invalid" not in o["state"] and o["valid"] and o["faces"] == 30


def test_inverted_torus_maps_back_onto_the_torus(creases):
    m = creases["mobius"]
    assert "Invalid" not in m["state"], m["status"]
    assert m["valid"] and m["faces"] == 30
    assert all(s["bspline"] and s["rational"] and s["udeg"] == 2 == s["vdeg"] for s in m["surfaces"])
    assert m["mesh_circularity"] < 1e-9
    assert m["max_distance_back"] < 1e-6 * 3000.0
