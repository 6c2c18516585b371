"""``--shrink-openings`` on the command line: the valence-3 torus corner, opened, capped, shrunk, fabricated.

Truths: the opening's size in the report is recomputed from the STEP file's cap face (the
largest distance between two of its boundary vertices, read back by OCCT); the caps in the file
are spheres containing their boundary edges; the report's closure residual is that of the net as
built (below the 1e-10 target).
"""
import importlib.util
import json

import numpy as np
import pytest

from cyclidic_cad.mesh_io import write_obj
from cyclidic_cad.openings.testmeshes import torus_corner3

pytestmark = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")


def _run(*args):
    import io

    from cyclidic_cad.cli import main
    so, se = io.StringIO(), io.StringIO()
    status = main([str(a) for a in args], stdout=so, stderr=se)
    return status, so.getvalue(), se.getvalue()


@pytest.fixture(scope="module")
def torus_obj(tmp_path_factory):
    d = tmp_path_factory.mktemp("shrink_cli")
    path = d / "torus.obj"
    write_obj(torus_corner3(3), str(path))
    return d, path


def test_build_shrunk_openings_end_to_end(torus_obj):
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_VERTEX
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    from cyclidic_cad.occ import read_step
    d, path = torus_obj
    out = d / "out"
    status, so, se = _run("build", path, "--openings", "auto", "--caps", "sphere", "--shrink-openings", "0.45",
                          "--panels", "2", "--format", "step", "--out", out)
    assert status == 0, se
    assert "shrink: refinement 2 (1 rings)" in so
    rep = json.loads((out / "torus.report.json").read_text())
    o = rep["openings"]
    sh = o["shrink"]
    assert sh["refinement"] == 2 and sh["ring_faces"] == 3 * 3      # one ring: 3 sides x (4 - 1) quads
    (p,) = sh["openings"]
    assert p["size_before_input_units"] > 0.45 >= p["size_after"] and p["rings"] == 1 and p["sides_after"] == [2, 2, 2]
    assert p["closure_residual"] <= 1e-10 and max(o["closure_residuals"]) <= 1e-10
    assert o["capped_shell_valid"] is True and max(o["cap_gaps"]) <= 1e-9 and rep["step_valid"] is True
    assert o["cap_panels"]["invalid"] == 0
    # the cap read back from the file: its boundary vertices span the reported size, and lie on its sphere
    back = read_step(str(out / "torus.step"))
    ((_, cap),) = back.groups["caps"]
    ex, pts = TopExp_Explorer(cap, TopAbs_VERTEX), []
    while ex.More():
        q = BRep_Tool.Pnt_s(TopoDS.Vertex_s(ex.Current()))
        pts.append([q.X(), q.Y(), q.Z()])
        ex.Next()
    P = np.unique(np.round(np.array(pts), 12), axis=0)
    assert len(P) == 6
    assert np.linalg.norm(P[:, None] - P[None], axis=-1).max() == pytest.approx(p["size_after"], rel=1e-9)
    c, r = np.array(o["cap_centres"][0]), o["cap_radii"][0]
    assert np.abs(np.linalg.norm(P - c, axis=1) - r).max() <= 1e-9


@pytest.mark.parametrize("args, where", [
    (("--shrink-openings", "0.3"), "needs --openings"),
    (("--openings", "auto", "--caps", "none", "--shrink-openings", "0.3"), "needs --caps sphere"),
    (("--openings", "auto", "--shrink-openings", "-1"), "positive length"),
])
def test_bad_shrink_options_exit_2(torus_obj, args, where):
    d, path = torus_obj
    status, so, se = _run("check", path, *args)
    assert status == 2 and where in se, se
