"""'Cyclidic net from face' (FaceMesh + net) inside freecadcmd, measured on FreeCAD's shapes."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def res(freecad):
    out = freecad.run("fc_face_net.py")
    assert "error" not in out, out.get("error")
    return out


def test_torus_face_becomes_a_net_on_the_torus(res):
    t = res["torus"]
    assert t["status"] == ["", ""] and t["valid"]
    assert t["faces"] == t["mesh_faces"] > 20
    assert t["frame_mode"] == "Angles"          # the frame fitted to the face was handed over
    assert t["on_torus"] < 1e-6                 # mm, on a 3 m torus
    assert t["corner"] < 2.0 and t["coverage"] > 0.5


def test_bspline_face_net_stays_on_the_face(res):
    b = res["bspline"]
    assert b["status"] == ["", ""] and b["valid"] and b["faces"] > 20
    assert b["distance"] < 1e-3 * b["size"]     # FreeCAD's own projection onto the face
    assert b["coverage"] > 0.5
