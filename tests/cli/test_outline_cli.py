"""``cyclidic-cad build`` trims the net at the outline (issue 24), from the command line.

Truths: a STEP B-spline face of the parabolic cylinder z = 0.05 x^2 cut by an elliptic prism and
with a circular hole: its area by numerical integration of sqrt(1 + (0.1 x)^2) over the region
(and OCCT's area of the face written); the region itself (nothing of the net outside the
ellipse or inside the hole); a footprint file over a template's net."""
import json

import numpy as np
import pytest

from .helpers import listing, report, run

pytest.importorskip("OCP")

A, B, CX, CY = 5.0, 3.2, 0.3, 0.0        # the ellipse ((x - CX) / A)^2 + ((y - CY) / B)^2 <= 1
HX, HY, HR = 1.6, 0.4, 0.9                # the hole: a circle


def _face_step(path):
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common, BRepAlgoAPI_Cut
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakePrism
    from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface
    from OCP.TColgp import TColgp_Array2OfPnt
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    from OCP.gp import gp_Ax2, gp_Dir, gp_Elips, gp_Pnt, gp_Vec
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire
    from cyclidic_cad.occ import export_step
    n = 13
    pts = TColgp_Array2OfPnt(1, n, 1, n)
    for i, x in enumerate(np.linspace(-6, 6, n), 1):
        for j, y in enumerate(np.linspace(-4, 4, n), 1):
            pts.SetValue(i, j, gp_Pnt(float(x), float(y), 0.05 * float(x) ** 2))
    surf = GeomAPI_PointsToBSplineSurface(pts, 3, 3).Surface()
    whole = BRepBuilderAPI_MakeFace(surf, 1e-7).Face()
    ell = gp_Elips(gp_Ax2(gp_Pnt(CX, CY, -5), gp_Dir(0, 0, 1), gp_Dir(1, 0, 0)), A, B)
    base = BRepBuilderAPI_MakeFace(BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(ell).Edge()).Wire()).Face()
    prism = BRepPrimAPI_MakePrism(base, gp_Vec(0, 0, 10)).Shape()
    face = BRepAlgoAPI_Common(whole, prism).Shape()
    hole = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(HX, HY, -5), gp_Dir(0, 0, 1)), HR, 10).Shape()
    face = BRepAlgoAPI_Cut(face, hole).Shape()
    ex = TopExp_Explorer(face, TopAbs_FACE)
    F = TopoDS.Face_s(ex.Current())
    export_step(str(path), {"roof": [F]}, unit="m")
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(F, g)
    return g.Mass()


def _truth(n=3000):
    x = CX - A + 2 * A * (np.arange(n) + 0.5) / n
    y = CY - B + 2 * B * (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, y, indexing="ij")
    ins = (((X - CX) / A) ** 2 + ((Y - CY) / B) ** 2 <= 1) & ((X - HX) ** 2 + (Y - HY) ** 2 > HR * HR)
    return float((np.sqrt(1 + (0.1 * X) ** 2) * (2 * A / n) * (2 * B / n))[ins].sum())


def test_a_step_face_with_a_curved_outline_and_a_hole_is_covered_to_its_area(tmp_path):
    path = tmp_path / "roof.step"
    occ_area = _face_step(path)
    truth = _truth()
    assert occ_area == pytest.approx(truth, rel=1e-4)           # the file's face is the region
    out = tmp_path / "o"
    status, so, se = run("build", path, "--out", out, "--panels", "none", "--format", "step", "--target", "0.6")
    assert status == 0, se
    rep = report(out, "roof")
    ol, cov = rep["outline"], rep["coverage"]
    assert ol["loops"] == 2 and ol["valid"] and ol["free_inner_edges"] == 0
    assert cov["source"] == "trimmed shell (OCCT areas)"
    # covered: >= 99.5 % of the face's area; overhang <= 0.1 %
    assert cov["covered_area"] / truth >= 0.995
    assert ol["overhang_area"] <= 1e-3 * truth
    assert "trimmed at the outline (2 loops" in so
    # nothing of the written surface outside the ellipse or inside the hole (to the net's distance)
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS
    from cyclidic_cad.occ import read_step
    shape = read_step(str(out / "roof.step")).groups["surface"][0][1]
    BRepMesh_IncrementalMesh(shape, 0.01, False, 0.3, True)
    P, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(TopoDS.Face_s(ex.Current()), loc)
        P += [[p.X(), p.Y()] for p in (tri.Node(i).Transformed(loc.Transformation()) for i in range(1, tri.NbNodes() + 1))]
        ex.Next()
    P = np.array(P)
    # up to the net's distance from the face and the outline's polygon (256 points per edge: sagitta
    # about 2e-5 of the ellipse's semi-axis)
    e = rep["remeshed"]["deviation"]["max"] + 2e-5 * A
    r_ell = np.hypot((P[:, 0] - CX) / A, (P[:, 1] - CY) / B)
    assert r_ell.max() <= 1 + 2 * e / B
    assert np.hypot(P[:, 0] - HX, P[:, 1] - HY).min() >= HR - 2 * e


def test_a_footprint_file_trims_a_template_net_and_its_parts(tmp_path):
    fp = tmp_path / "fp.json"
    fp.write_text(json.dumps({"footprint": [[-40, 6], [40, 6], [46, 30], [40, 54], [-40, 54], [-46, 30]],
                              "holes": [[[-5, 25], [5, 25], [5, 35], [-5, 35]]]}))
    out = tmp_path / "o"
    status, so, se = run("build", "marignane_hangar", "--out", out, "--outline", fp, "--format", "step",
                         "--png-size", "240x160")
    assert status == 0, se
    rep = report(out, "marignane_hangar")
    ol = rep["outline"]
    assert ol["kind"] == "prism" and ol["loops"] == 2 and ol["valid"] and ol["free_inner_edges"] == 0
    assert ol["overhang_area"] <= 1e-3 * ol["area"] and ol["removed_patches"] > 0
    assert ol["parts"]["panels"]["cut"] > 0 and ol["parts"]["beams"]["cut"] > 0
    assert rep["step_valid"] is True
    assert rep["panels"] == ol["parts"]["panels"]["whole"] + ol["parts"]["panels"]["cut"]
    from cyclidic_cad.occ import read_step
    groups = read_step(str(out / "marignane_hangar.step")).groups
    assert {"surface", "outline", "creases", "panels", "panels_cut", "beams_cut"} <= set(groups)


def test_a_bad_outline_option_is_exit_2_naming_it(tmp_path):
    status, so, se = run("build", "marignane_hangar", "--out", tmp_path / "o", "--outline", tmp_path / "none.dxf")
    assert status == 2 and "--outline" in se and "no such file" in se and listing(tmp_path / "o") == []
    bad = tmp_path / "bad.json"
    bad.write_text('{"footprint": [[0, 0], [1, 1]]}')
    status, so, se = run("build", "marignane_hangar", "--out", tmp_path / "o", "--outline", bad)
    assert status == 2 and "at least three" in se and listing(tmp_path / "o") == []
    status, so, se = run("build", "marignane_hangar", "--out", tmp_path / "o", "--outline", "input",
                         "--boundary", "inside")
    assert status == 2 and "give one of them" in se


def test_cut_panels_are_listed_and_drawn_with_their_true_outlines(tmp_path):
    """The cutting list names the cut panels (kind "panel cut", area and volume measured on the OCCT
    solid), the DXF sheets draw them flattened in their plane: the polygon's area is the cut
    face's (shoelace of its flattened outline against OCCT's area of the face, sampled at 24
    points per curved edge), within 0.5 %; whole panels keep their rows."""
    import csv
    from .test_coverage import _grid_mesh
    path = _grid_mesh(tmp_path / "ell.obj", lambda x, y: 0.3 * x * x + 0.1 * y * y, (-0.6, 0.6), (-0.4, 0.4))
    out = tmp_path / "o"
    status, so, se = run("build", path, "--out", out, "--format", "step,csv,dxf", "--png-size", "240x160")
    assert status == 0, se
    rep = report(out, "ell")
    parts = rep["outline"]["parts"]["panels"]
    assert parts["cut"] > 0
    rows = list(csv.DictReader(open(out / "ell.csv", encoding="utf-8")))
    cut = [r for r in rows if r["kind"] == "panel cut"]
    whole = [r for r in rows if r["kind"] == "panel"]
    assert len(cut) == parts["cut"] and len(whole) == parts["whole"]
    thick = float(cut[0]["height_or_thickness"])
    for r in cut:
        assert float(r["volume"]) == pytest.approx(float(r["area"]) * thick, rel=2e-2)
    import ezdxf
    msp = ezdxf.readfile(str(out / "ell.dxf")).modelspace()
    polys = msp.query("LWPOLYLINE[layer=='OUTLINE']")
    assert len(polys) == parts["cut"] + parts["whole"]
    labels = [t.dxf.text for t in msp.query("TEXT")]
    area_of = {r["id"]: float(r["area"]) for r in cut}
    small = 1e-3 * float(np.median([float(r["area"]) for r in whole]))
    checked = 0
    for poly, label in zip(polys, labels):
        if "(cut)" not in label:
            continue
        P = np.array([(p[0], p[1]) for p in poly.get_points()])
        shoelace = 0.5 * abs(np.dot(P[:, 0], np.roll(P[:, 1], -1)) - np.dot(P[:, 1], np.roll(P[:, 0], -1)))
        assert shoelace == pytest.approx(area_of[label.split(" (cut)")[0]], rel=5e-3, abs=small)
        checked += 1
    assert checked == parts["cut"]


def test_formats_that_do_not_carry_the_trimmed_net_are_named(tmp_path):
    pytest.importorskip("ifcopenshell")
    from .test_coverage import _grid_mesh
    path = _grid_mesh(tmp_path / "s.obj", lambda x, y: 0.2 * x * x, (-0.6, 0.6), (-0.4, 0.4), n=11)
    status, so, se = run("build", path, "--out", tmp_path / "o", "--panels", "none", "--format", "step,ifc",
                         "--no-step-check")
    assert status == 0, se
    assert report(tmp_path / "o", "s")["untrimmed_formats"] == ["ifc"]
    assert "note: ifc carries the untrimmed net" in so


def test_a_step_curve_is_a_footprint(tmp_path):
    """A STEP file holding one closed B-spline curve (the footprint, drawn by OCCT through points
    of an ellipse) trims the hangar: the same as the JSON polygon of those points, to the curve's
    sag between them."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.gp import gp_Pnt
    from cyclidic_cad.occ import export_step
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    P = np.stack([1.3 + 30 * np.cos(t), 31.7 + 20 * np.sin(t)], -1)   # (off the net's vertices: see docs/outline.md)
    arr = TColgp_HArray1OfPnt(1, len(P))
    for i, (x, y) in enumerate(P, 1):
        arr.SetValue(i, gp_Pnt(float(x), float(y), 3.0))
    it = GeomAPI_Interpolate(arr, True, 1e-9)
    it.Perform()
    wire = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(it.Curve()).Edge()).Wire()
    export_step(str(tmp_path / "fp.step"), {"footprint": [wire]}, unit="m")
    (tmp_path / "fp.json").write_text(json.dumps(P.tolist()))
    areas = {}
    for f in ("fp.step", "fp.json"):
        out = tmp_path / f.replace(".", "_")
        status, so, se = run("build", "marignane_hangar", "--out", out, "--outline", tmp_path / f, "--panels", "none",
                             "--format", "step", "--no-step-check")
        assert status == 0, se
        ol = report(out, "marignane_hangar")["outline"]
        assert ol["valid"] and ol["free_inner_edges"] == 0 and ol["loops"] == 1
        areas[f] = ol["area"]
    assert areas["fp.step"] == pytest.approx(areas["fp.json"], rel=2e-3)
