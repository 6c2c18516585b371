"""The workbench's net cut at a footprint (issue 24, item 4), inside freecadcmd, against the torus."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


def test_a_torus_net_cut_at_an_elliptic_wire_has_the_torus_area_inside_it(freecad):
    res = freecad.run("fc_outline.py")
    assert "error" not in res, res.get("error")
    assert res["status"] == "" and res["valid"]
    assert res["trimmed_faces"] == res["faces"] > 0 and res["area"] < res["whole"]
    assert res["area"] == pytest.approx(res["truth"], rel=5e-4)      # the wire discretized to 1/2000 of its size
    assert res["on_torus"] < 1e-6 * (3000 + 1000)                     # the faces are the torus patches
    assert res["inside"] <= 1.0 + 1e-3


def test_a_net_from_a_trimmed_face_is_cut_at_the_face_wires(freecad):
    res = freecad.run("fc_face_trim.py")
    assert "error" not in res, res.get("error")
    assert res["status"] == ["", ""] and res["valid"] and res["trimmed_faces"] == res["faces"] > 0
    # the whole face (an ellipse on the dome) covered: the net's area is the face's to 1 %
    assert res["area"] == pytest.approx(res["face_area"], rel=1e-2)
