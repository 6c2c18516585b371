"""Honest coverage (issue 23 item 4): how much of the input's area a build's net covers, on the
success line, in the report and in the picture; below ``--min-coverage`` (default 0.9) the build
is refused with exit 2 and nothing written.  Every number is checked against an independent
truth: analytic areas of a torus, a cylinder and a sphere, a parameter rectangle, grey pixels."""
from __future__ import annotations

import os

import numpy as np
import pytest

from cyclidic_cad import primitives
from cyclidic_cad.mesh_io import write_json

from .helpers import listing, report, run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: real CAD files made by other people, read only (skipped where absent)
SHARED = os.path.join(ROOT, "..", "shared", "data", "real")
FAST = ("--panels", "none", "--format", "png", "--no-step-check", "--png-size", "240x160")


def _grey(path):
    """Share of the model's pixels (not the background) in the input's neutral grey (not the
    blue net, not the dark lines)."""
    from PIL import Image

    from .helpers import BACKGROUND
    with Image.open(path) as im:
        a = np.asarray(im.convert("RGB"), dtype=int)
    spread = a.max(axis=2) - a.min(axis=2)
    model = np.any(np.abs(a - np.array(BACKGROUND)) > 12, axis=2)
    grey = model & (spread == 0) & (a[..., 0] >= 70)   # the underlay is drawn R = G = B
    return float(grey.sum() / max(model.sum(), 1))


def test_a_json_torus_net_covers_its_whole_analytic_area(tmp_path):
    """A circular mesh on a torus region built as it is covers all of it: the report's area is
    the torus region's, r (R (v1 - v0) + r (sin v1 - sin v0)) (u1 - u0), and the fraction 1."""
    R, r, (u0, u1), (v0, v1) = 3.0, 1.0, (0.0, 1.5), (-0.5, 1.0)
    write_json(str(tmp_path / "t.json"), primitives.torus(R=R, r=r, nu=6, nv=5, u_range=(u0, u1), v_range=(v0, v1)))
    status, out, err = run("build", tmp_path / "t.json", "--out", tmp_path / "o", *FAST)
    assert status == 0, err
    cov = report(tmp_path / "o", "t")["coverage"]
    area = r * (R * (v1 - v0) + r * (np.sin(v1) - np.sin(v0))) * (u1 - u0)
    assert cov["fraction"] == 1.0 and cov["source"] == "json net"
    assert cov["input_area"] == pytest.approx(area, rel=2e-3) and cov["covered_area"] == cov["input_area"]
    assert "covers 100.0 % of the input's area" in out.splitlines()[0]
    # the same net in millimetres: the areas in mm^2
    status, _, err = run("build", tmp_path / "t.json", "--out", tmp_path / "mm", "--unit", "mm", *FAST)
    assert status == 0, err
    assert report(tmp_path / "mm", "t")["coverage"]["input_area"] == pytest.approx(area * 1e6, rel=2e-3)


def test_a_remeshed_cylinder_covers_the_parameter_rectangle_of_its_quads():
    """A cylinder's curvature lines are its rulings and circles: the net covers the rectangle
    [u_min, u_max] x [v_min, v_max] of its vertices' parameters, area r (du)(dv), of the region's
    r (1.5)(1.0) (analytic; the remesher measures on a sample of the surface)."""
    from cyclidic_cad.cli.coverage import measure
    from cyclidic_cad.cli.pipeline import Source
    from cyclidic_cad.mesh_io import NetSpec
    from cyclidic_cad.remesh import FunctionSurface, remesh
    rad = 2.0
    cyl = FunctionSurface(lambda u, v: np.stack([rad * np.cos(u), rad * np.sin(u), v], -1), ((0, 1.5), (0, 1)),
                          outline=np.array([[0.0, 0.0], [1.5, 0.0], [1.5, 1.0], [0.0, 1.0]]) * 1.0)
    r = remesh(cyl, target=0.55)
    src = Source(NetSpec(r.mesh, r.net.frame, [], "m", "cyl"), "surface", None, remesh=r)
    src.notes["remeshed"] = r.report()
    cov = measure(src)
    uv = r.principal.uv
    truth = (np.ptp(uv[:, 0]) * rad) * np.ptp(uv[:, 1]) / (1.5 * rad * 1.0)
    assert 0.2 < truth < 0.95                        # a sub-rectangle, not the whole
    assert cov.fraction == pytest.approx(truth, abs=0.02)
    assert cov.input_area == pytest.approx(1.5 * rad, rel=1e-3)
    assert cov.covered_area == pytest.approx(truth * 1.5 * rad, rel=0.03)


def _grid_mesh(path, f, xr, yr, n=21):
    """A triangle mesh (OBJ) of the graph z = f(x, y) over the rectangle ``xr x yr``."""
    x, y = np.meshgrid(np.linspace(*xr, n), np.linspace(*yr, n), indexing="ij")
    V = np.stack([x, y, f(x, y)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a, b, c, d = (i * n + j).ravel(), ((i + 1) * n + j).ravel(), ((i + 1) * n + j + 1).ravel(), (i * n + j + 1).ravel()
    T = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]) + 1
    with open(path, "w") as fh:
        fh.writelines(f"v {p[0]!r} {p[1]!r} {p[2]!r}\n" for p in V.tolist())
        fh.writelines(f"f {t[0]} {t[1]} {t[2]}\n" for t in T.tolist())
    return path


def test_a_covered_remeshed_mesh_builds_with_its_coverage_on_the_line(tmp_path):
    """A triangulated cylinder patch (x in [-0.8, 0.8], y in [0, 2], radius 2): its curvature lines
    follow the outline, so the quads stop only half an edge inside it (over 90 % at edge 0.08)."""
    path = _grid_mesh(tmp_path / "cyl.obj", lambda x, y: np.sqrt(4 - x * x), (-0.8, 0.8), (0, 2))
    status, so, se = run("build", path, "--target", "0.08", "--out", tmp_path / "o", *FAST)
    assert status == 0, se
    cov = report(tmp_path / "o", "cyl")["coverage"]
    assert cov["source"] == "remeshed" and 0.9 <= cov["fraction"] < 1.0
    width = 4 * np.arcsin(0.4)                  # the patch's arc length across: 2 * 2 asin(0.8 / 2)
    assert cov["input_area"] == pytest.approx(width * 2.0, rel=2e-3)   # the triangles' area, ~ the cylinder's
    assert f"covers {100 * cov['fraction']:.1f} % of the input's area" in so.splitlines()[2]


def test_a_strip_is_refused_leaving_nothing_and_built_with_min_coverage_0(tmp_path):
    """z = 2x^2 + y^2 over [-0.6, 0.6] x [-0.4, 0.4] has umbilics at (+-0.25, 0), where the
    principal cross field has its singularities and the net is cut open: at the mesh's own edge
    length (plus the outline's staircase) it covers well under 90 %."""
    path = _grid_mesh(tmp_path / "ell.obj", lambda x, y: 2 * x * x + y * y, (-0.6, 0.6), (-0.4, 0.4))
    out = tmp_path / "o"
    status, so, se = run("build", path, "--out", out, "--outline", "none", *FAST)
    assert status == 2 and so == "" and listing(out) == [] and not out.exists()
    assert len(se.strip().splitlines()) == 1, se
    assert "covers only" in se and "below --min-coverage 0.9" in se and "umbilics" in se
    assert "staircase" in se and "nothing was written" in se
    # the step it names works
    assert "--outline input (the default) covers the outline and trims the net exactly at it" in se
    step = se.split("; ")[-1].split(" builds this net")[0]
    assert step.startswith("--min-coverage 0.")
    status, so, se = run("build", path, "--out", tmp_path / "a", "--outline", "none", *step.split(), *FAST)
    assert status == 0, se
    status, so, se = run("build", path, "--out", out, "--outline", "none", "--min-coverage", "0", *FAST)
    assert status == 0, se
    cov = report(out, "ell")["coverage"]
    assert cov["source"] == "remeshed" and 0.3 < cov["fraction"] < 0.9
    assert cov["covered_area"] == pytest.approx(cov["fraction"] * cov["input_area"])
    # the net stops (cut open from the field's singularities) at the umbilics (+-0.25, 0, 0.125)
    # of the surface (k1 = k2 where 1 + (4x)^2 = 2), not elsewhere
    umb = np.array(cov["stops"]["umbilics"])
    assert len(umb) >= 1
    d = np.min(np.linalg.norm(umb[:, None, :] - np.array([[0.25, 0, 0.125], [-0.25, 0, 0.125]])[None], axis=2), axis=1)
    assert d.max() < 0.15, umb
    # the input's area is the input mesh's own triangles' (independent of the fit)
    from cyclidic_cad.remesh.readers import read_mesh
    assert cov["input_area"] == pytest.approx(read_mesh(str(path)).area, rel=1e-12)
    assert f"covers {100 * cov['fraction']:.1f} % of the input's area" in so
    # the picture: the uncovered input in grey, far more of it than on a net that is its own input
    strip = _grey(out / "ell.png")
    status, _, se = run("build", "four_patch_crease", "--out", tmp_path / "full", "--panels", "1", "--format", "png",
                        "--png-size", "240x160")   # blue panels, as the strip's net in front of its grey input
    assert status == 0, se
    full = _grey(tmp_path / "full" / "four_patch_crease.png")
    uncovered = 1 - cov["fraction"]
    # (thin uncovered strips along the cuts show less grey than their area, seen at a slant)
    assert 0.2 * uncovered < strip < 2 * uncovered and full < 0.1 * strip, (strip, full, uncovered)


@pytest.mark.parametrize("value", ["1.5", "-0.1", "nan", "ninety"])
def test_min_coverage_is_a_fraction(tmp_path, value):
    status, _, se = run("build", "four_patch_crease", "--out", tmp_path / "o", "--min-coverage", value, *FAST)
    assert status == 2 and "--min-coverage must be a fraction" in se and not (tmp_path / "o").exists()


def test_a_template_passes_the_default_check_with_its_area_on_the_line(tmp_path):
    status, so, se = run("build", "four_patch_crease", "--out", tmp_path, "--min-coverage", "1", *FAST)
    assert status == 0, se
    cov = report(tmp_path, "four_patch_crease")["coverage"]
    assert cov["fraction"] == 1.0 and cov["source"] == "template" and cov["input_area"] > 0
    assert "covers 100.0 % of the input's area" in so


def _shared(name):
    path = os.path.join(SHARED, name)
    if not os.path.exists(path):
        pytest.skip(f"{path} not present (real data by other people)")
    return path


def test_the_area_of_a_cad_file_is_all_its_faces():
    """sphere.stp (NURBS.jl, MIT): six faces of a sphere whose radius is read off the
    tessellation's points; the faces' areas add up to 4 pi r^2, each a sixth."""
    from cyclidic_cad.occ.areas import file_faces
    faces = file_faces(_shared("sphere.stp"), unit="mm", triangles=True)
    P = np.concatenate([f.triangles for f in faces]).reshape(-1, 3)
    c = 0.5 * (P.min(axis=0) + P.max(axis=0))
    rad = np.linalg.norm(P - c, axis=1)
    assert np.ptp(rad) < 1e-6 * rad.mean()
    total = sum(f.area for f in faces)
    assert len(faces) == 6 and total == pytest.approx(4 * np.pi * rad.mean() ** 2, rel=1e-6)
    assert all(f.area == pytest.approx(total / 6, rel=1e-6) for f in faces)


def test_one_face_of_a_torus_file_covers_a_thirtieth_and_says_so(tmp_path):
    """torus.stp (NURBS.jl, MIT): 30 NURBS faces of the torus R = 2, r = 0.5 (mm, read off its
    points; the file's NURBS is 0.53 % smaller than that torus's 4 pi^2 R r).  ``build`` remeshes
    face 0: refused, naming "face 0 of 30"; with --min-coverage 0 the fraction is the face's
    coverage times its share of the whole file's area."""
    path = _shared("torus.stp")
    status, so, se = run("build", path, "--out", tmp_path / "r", *FAST)
    assert status == 2 and listing(tmp_path / "r") == [] and not (tmp_path / "r").exists()
    assert "all 30 faces of the file" in se and "face 0 is" in se and "--face I" in se
    status, so, se = run("build", path, "--out", tmp_path / "o", "--min-coverage", "0", *FAST)
    assert status == 0, se
    assert "(face 0 of 30)" in so
    cov = report(tmp_path / "o", "torus")["coverage"]
    face = cov["face"]
    assert face["index"] == 0 and face["faces"] == 30
    assert cov["input_area"] == pytest.approx(4 * np.pi ** 2 * 2e-3 * 0.5e-3, rel=0.01)   # m^2
    assert cov["fraction"] == pytest.approx(face["face_coverage"] * face["face_area"] / cov["input_area"])
    assert 0.01 < cov["fraction"] < 0.05
    assert _grey(tmp_path / "o" / "torus.png") > 0.5    # the other 29 faces in grey


def test_lines_chooses_how_a_mesh_is_remeshed(tmp_path):
    """``--lines``: the cross field meshes z = 2x^2 + y^2 through its umbilics (+-0.25, 0) and
    covers far more of it than the traced lines, which stop there; the report says which."""
    import json
    path = _grid_mesh(tmp_path / "ell.obj", lambda x, y: 2 * x * x + y * y, (-0.6, 0.6), (-0.4, 0.4))
    cov = {}
    for lines in ("field", "trace"):
        rep = tmp_path / f"{lines}.json"
        status, so, se = run("remesh", path, "--out", tmp_path / f"{lines}.obj", "--lines", lines, "--report", rep)
        assert status == 0, se
        r = json.loads(rep.read_text())
        assert r["method"] == ("cross field" if lines == "field" else "traced lines")
        cov[lines] = r["coverage"]
        if lines == "field":
            pts = np.array(r["singular_points"])
            d = np.min(np.linalg.norm(pts[:, None, :2] - np.array([[0.25, 0.0], [-0.25, 0.0]])[None], axis=2), axis=1)
            assert r["singularities"] == len(pts) >= 2 and d.max() < 0.12   # two of the mesh's edges
    assert cov["field"] > cov["trace"] + 0.2
    status, _, se = run("remesh", path, "--out", tmp_path / "x.obj", "--lines", "magic")
    assert status == 2 and "--lines" in se


def test_the_default_build_trims_the_net_at_the_outline_and_covers_what_the_staircase_left(tmp_path):
    """The same input, built plainly: the quads cover the outline and the net is cut exactly at
    it (issue 24): only the slits along the field's cuts stay uncovered.  The trimmed shell's
    area is measured on its OCCT faces; nothing of it lies beyond the input's rectangle."""
    path = _grid_mesh(tmp_path / "ell.obj", lambda x, y: 2 * x * x + y * y, (-0.6, 0.6), (-0.4, 0.4))
    out = tmp_path / "o"
    status, so, se = run("build", path, "--out", out, "--panels", "none", "--format", "step,brep", "--png-size",
                         "240x160")
    assert status == 0, se
    rep = report(out, "ell")
    cov, ol = rep["coverage"], rep["outline"]
    assert cov["source"] == "trimmed shell (OCCT areas)" and cov["fraction"] >= 0.9
    assert ol["valid"] and ol["free_inner_edges"] == 0 and ol["cut_faces"] > 0 and ol["overhang_area"] <= 1e-3 * ol["area"]
    assert rep["step_valid"] is True
    from cyclidic_cad.occ import read_step
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS
    shape = read_step(str(out / "ell.step")).groups["surface"][0][1]
    BRepMesh_IncrementalMesh(shape, 0.002, False, 0.3, True)
    P, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():   # the faces' triangulations: points of the trimmed faces, to 2 mm
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(TopoDS.Face_s(ex.Current()), loc)
        P += [[p.X(), p.Y()] for p in (tri.Node(i).Transformed(loc.Transformation()) for i in range(1, tri.NbNodes() + 1))]
        ex.Next()
    (x0, y0), (x1, y1) = np.min(P, axis=0), np.max(P, axis=0)
    # the curtain runs along the fit's normals through the mesh's boundary: the trimmed edge is off
    # it by the net's distance from the (coarsely triangulated) input at most
    e = rep["remeshed"]["deviation"]["max"]
    assert e < 0.02
    assert x0 >= -0.6 - e and x1 <= 0.6 + e and y0 >= -0.4 - e and y1 <= 0.4 + e
