"""FreeCAD faces -> BSplineSurface in freecadcmd, checked against FreeCAD's own evaluation
(face.Surface.value / getDN, derivative1At / derivative2At, curvature, projections, outer wires)."""
import math
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")

RTOL = 1e-10


@pytest.fixture(scope="module")
def res(freecad):
    return freecad.run("fc_surfaces.py")


def test_bspline_face_is_read_exactly(res):
    b = res["bspline"]
    assert b["rational"] and not b["outline"]  # an untrimmed face: no outline
    assert max(b["eval"]) < RTOL, b["eval"]
    e1, e2, scale2 = b["eval_derivative_at"]
    assert e1 < RTOL and e2 < RTOL and scale2 > 0, b["eval_derivative_at"]
    assert b["on"][0] < RTOL and b["on"][1] < 1e-9 and b["on"][2] < 1e-8, b["on"]
    assert b["area"][0] == pytest.approx(b["area"][1], rel=5e-3)


def test_trimmed_bspline_face_has_its_outline(res):
    t = res["trimmed_bspline"]
    assert t["type"] == "BSplineSurface" and t["outline"] and t["outline"] >= 64
    assert max(t["eval"]) < RTOL, t["eval"]
    assert t["boundary"] < 1e-6, t["boundary"]
    assert t["area"][0] == pytest.approx(t["area"][1], rel=5e-3)


@pytest.mark.parametrize("key", ["torus_patch", "trimmed_torus"])
def test_torus_faces_convert_exactly(res, key):
    t = res[key]
    assert t["type"] == "Toroid" and t["rational"]
    assert max(t["eval_nurbs"]) < RTOL, t["eval_nurbs"]  # FreeCAD's own toNurbs surface, same parameters
    assert t["on"][0] < RTOL and t["on"][1] < 1e-9 and t["on"][2] < 1e-8, t["on"]
    dist, kerr = t["torus"]
    assert dist < RTOL and kerr < 1e-9, t["torus"]
    assert t["area"][0] == pytest.approx(t["area"][1], rel=5e-3)
    if key == "torus_patch":
        assert t["outline"] is None
    else:
        assert t["outline"] >= 64 and t["boundary"] < 1e-6, t


def test_closed_face_is_reported(res):
    msg = res["closed_error"]
    assert msg and "Torus.Face1" in msg and "open region" in msg and "closed='cut'" in msg
    assert res["closed_is_input_error"] is True
    cut = res["cut_torus"]
    assert not cut["outline"] and cut["torus"][0] < RTOL and cut["torus"][1] < 1e-9
    assert cut["area"][0] == pytest.approx(4 * math.pi ** 2 * 30.0 * 10.0, rel=1e-3)


def test_shape_with_many_faces_is_refused(res):
    assert "Box" in res["box_error"] and "6 faces" in res["box_error"]
