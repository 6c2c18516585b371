"""Edits that would break a net are refused before they are stored (the object keeps its valid
properties and shape); a stored frame that no longer fits a renumbered mesh falls back to the
mesh's own frame with a message.  Geometry checked on FreeCAD's faces against the torus."""
import math
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def edits(freecad):
    return freecad.run("fc_edits.py")


@pytest.mark.parametrize("name, kind, names", [("boundary_edge", "CreaseError", "0-1"),
                                               ("stops_inside", "CreaseError", "16-17"),
                                               ("not_an_edge", "MeshError", "0 and 20")])
def test_breaking_crease_is_refused_and_nothing_is_stored(edits, name, kind, names):
    refused = edits["refused"][name]
    assert refused is not None, f"{name} was accepted"
    assert refused["type"] == kind and names in refused["message"], refused
    assert edits["kept"][name]


def test_net_keeps_its_valid_crease_after_refusals(edits):
    assert edits["crease_edges_before"] and "Invalid" not in edits["state_after_refusals"]
    measured = edits["measured_after_refusals"]
    assert measured and all(abs(a - 20.0) < 1e-6 for a in measured)


def test_new_nv_after_fair_falls_back_to_the_natural_frame(edits):
    assert edits["fair_mode"] == "Angles"
    a = edits["after_nv"]
    assert "Invalid" not in a["state"], a["status"]
    assert a["mode"] == "Natural" and a["valid"] and a["faces"] == 8 * 5
    # the natural frame reproduces the torus up to the crease (vertex row 1): the 5 faces of row 0;
    # beyond it the faces are turned by the crease angle (off the torus)
    assert a["faces_on_torus"] == 5
    assert "no longer fits the mesh" in edits["_console"] and "FrameMode reset to Natural" in edits["_console"]


def test_new_nv_keeps_the_crease_on_its_grid_line(edits):
    # crease 9-10 on a 9 x 7 vertex grid is vertex row 1 (v from 0 to 6); with NV = 5 the row has
    # 6 vertices, 1 * 6 + 0 ... 1 * 6 + 5, and the crease angle is still measured across it
    assert edits["crease_edges_before"] == [" ".join(f"{7 + j}-{7 + j + 1}" for j in range(6))]
    (poly,) = [[tuple(int(x) for x in e.split("-")) for e in s.split()]
                for s in edits["after_nv"]["crease_edges"]]
    assert sorted(v for e in poly for v in e) == sorted([6] + [6 + j for j in range(1, 5) for _ in (0, 1)] + [11])
    measured = edits["after_nv"]["measured"]
    assert len(measured) == 5 and all(abs(a - 20.0) < 1e-6 for a in measured)
    assert "renumbered onto the same grid lines" in edits["_console"]


def test_new_file_numbering_takes_the_files_frame_again(edits):
    assert "Invalid" not in edits["file_first"]["state"] and edits["file_first"]["vertex"] == 4
    s = edits["file_second"]
    assert "Invalid" not in s["state"], s["status"]
    assert s["mode"] == "Angles" and [s["face"], s["vertex"]] == s["file_frame"]
    assert s["faces"] == 4 * 4 and s["on_torus"] < 1e-6 * 3000.0
