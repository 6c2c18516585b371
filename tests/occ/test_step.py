"""STEP through XCAF: round trip with STEPControl_Reader, product tree, unit, schema, header,
atomic writing, OCCT's global settings restored."""
import os
import re

import numpy as np
import pytest
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.STEPControl import STEPControl_Controller, STEPControl_Reader
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS
from OCP.gp import gp_Trsf, gp_Vec

from cyclidic_cad.occ import Group, Model, build_shell, export_step, read_step
from cyclidic_cad.occ.faces import surface_nurbs

from . import nets


def plain_read(path):
    """STEPControl_Reader with OCCT's default settings (result in millimetres)."""
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    return reader.OneShape()


def faces_of(shape):
    out, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        out.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    return out


CASES = nets.STEP_CASES


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("unit,schema", [("m", "AP214"), ("mm", "AP242")])
def test_round_trip_keeps_exact_faces(tmp_path, case, unit, schema):
    net = CASES[case]()
    res = build_shell(net)
    path = export_step(tmp_path / f"{case}.step", res, unit=unit, schema=schema)
    shape = plain_read(path)
    assert BRepCheck_Analyzer(shape).IsValid()
    faces = faces_of(shape)
    assert len(faces) == len(net.patches)
    to_mm = 1000.0 if unit == "m" else 1.0
    for i, F in enumerate(faces):
        s = BRep_Tool.Surface_s(F)
        assert s.DynamicType().Name() == "Geom_BSplineSurface"
        assert (s.UDegree(), s.VDegree()) == (2, 2) and (s.IsURational() or s.IsVRational())
        got, core = surface_nurbs(s), net.patches.nurbs(i)
        scale = np.abs(core.points).max()
        assert np.abs(got.points / to_mm - core.points).max() <= 1e-9 * scale
        assert np.abs(got.weights - core.weights).max() <= 1e-9 * np.abs(core.weights).max()
        np.testing.assert_allclose(got.u_knots, core.u_knots, atol=1e-15)
        np.testing.assert_allclose(got.v_knots, core.v_knots, atol=1e-15)
    # the creases are in the file, as their own group, on the right arcs
    back = read_step(path, unit=unit)
    if len(net.crease_edges):
        parts = back.groups["creases"]
        assert [n for n, _ in parts] == [f"crease {p} ({np.degrees(c.angle):.6g} deg)"
                                         for p, c in enumerate(net.creases)]
        mids = []
        for _, comp in parts:
            ex = TopExp_Explorer(comp, TopAbs_EDGE)
            while ex.More():
                c = BRepAdaptor_Curve(TopoDS.Edge_s(ex.Current()))
                p = c.Value(0.5 * (c.FirstParameter() + c.LastParameter()))
                mids.append([p.X(), p.Y(), p.Z()])
                ex.Next()
        # arc midpoints of the crease edges, from the core patches
        ps = net.patches
        ef, es = net.mesh.edge_faces, net.mesh.edge_sides
        ce = net.crease_edges
        want, _ = ps.side_samples(ef[ce, 0], es[ce, 0], np.full((len(ce), 1), 0.5))
        d = np.linalg.norm(np.asarray(mids)[:, None] - want[None, :, 0], axis=-1)
        assert len(mids) == len(ce) and d.min(axis=0).max() < 1e-9 * net.mesh.scale
    else:
        assert "creases" not in back.groups


def test_product_tree_names_colours_layers(tmp_path):
    res = build_shell(nets.two_creases_random())
    box = BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()
    other = BRepPrimAPI_MakeBox(2.0, 2.0, 3.0).Shape()
    model = Model("pavilion", res.groups())
    model.add("panels", [box, other], color=(0.2, 0.4, 0.6), names=["P0", "P1"])
    path = export_step(tmp_path / "p.step", model)
    text = open(path, encoding="latin-1").read()
    for name in ("pavilion", "surface", "creases", "crease 0 (14.3239 deg)", "crease 1 (-22.9183 deg)", "panels",
                 "P0", "P1"):
        assert f"PRODUCT('{name}'" in text
    for layer in ("surface", "creases", "panels"):
        assert re.search(rf"PRESENTATION_LAYER_ASSIGNMENT\('{layer}'", text)
    colours = [tuple(float(x) for x in m.split(","))
               for m in re.findall(r"COLOUR_RGB\('',([^)]*)\)", text.replace("\n", "").replace(" ", ""))]
    for want in ((0.2, 0.4, 0.6), res.groups()[1].color):  # as given (sRGB), to OCCT's float precision
        assert any(np.allclose(c, want, atol=1e-6) for c in colours)
    back = read_step(path)
    assert back.name == "pavilion"
    assert list(back.groups) == ["surface", "creases", "panels"]
    assert [n for n, _ in back.groups["panels"]] == ["P0", "P1"]


def test_unit_is_declared_and_coordinates_are_not_scaled(tmp_path):
    res = build_shell(nets.creased_random())
    pm = export_step(tmp_path / "m.step", res, unit="m")
    pmm = export_step(tmp_path / "mm.step", res, unit="mm")
    tm, tmm = open(pm).read(), open(pmm).read()
    assert "SI_UNIT($,.METRE.)" in tm and ".MILLI." not in tm
    assert "SI_UNIT(.MILLI.,.METRE.)" in tmm
    # the same numbers in both files: the unit describes the coordinates, nothing is converted
    nums = lambda t: re.findall(r"CARTESIAN_POINT\('',\(([^)]*)\)", t)  # noqa: E731
    assert nums(tm) == nums(tmm)
    # read back in the other unit: scaled by exactly 1000
    a = read_step(pm, unit="mm").faces()
    b = read_step(pmm, unit="mm").faces()
    pa = surface_nurbs(BRep_Tool.Surface_s(a[3])).points
    pb = surface_nurbs(BRep_Tool.Surface_s(b[3])).points
    assert np.allclose(pa, 1000 * pb, rtol=1e-15, atol=1e-12)
    with pytest.raises(ValueError, match="unit"):
        export_step(tmp_path / "x.step", res, unit="furlong")


def test_schema_and_header(tmp_path):
    res = build_shell(nets.closed_torus(6, 4))
    t214 = open(export_step(tmp_path / "a.step", res, author="A. Author", organization="Org")).read()
    t242 = open(export_step(tmp_path / "b.step", res, schema="AP242")).read()
    assert "AUTOMOTIVE_DESIGN" in t214 and "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING" in t242
    header = t214[:t214.index("ENDSEC;")]
    assert "'cyclidic_cad " in header and "('A. Author')" in header and "('Org')" in header
    with pytest.raises(ValueError, match="schema"):
        export_step(tmp_path / "c.step", res, schema="IGES")


def test_reals_are_written_with_full_precision(tmp_path):
    res = build_shell(nets.inverted_random())
    text = open(export_step(tmp_path / "a.step", res)).read()
    weights = re.findall(r"\b0\.\d+", text[text.index("RATIONAL_B_SPLINE_SURFACE"):][:400])
    assert weights and max(len(w) - 2 for w in weights) >= 15


def test_global_settings_restored_even_on_failure(tmp_path):
    STEPControl_Controller.Init_s()
    keys = ["write.step.schema", "write.step.unit", "xstep.cascade.unit", "write.surfacecurve.mode",
            "write.precision.mode", "write.step.product.name"]
    Interface_Static.SetCVal_s("write.step.schema", "AP203")
    Interface_Static.SetCVal_s("write.step.unit", "INCH")
    before = {k: Interface_Static.CVal_s(k) for k in keys}
    res = build_shell(nets.creased_random())
    try:
        export_step(tmp_path / "a.step", res, unit="mm", schema="AP242")
        assert {k: Interface_Static.CVal_s(k) for k in keys} == before
        read_step(tmp_path / "a.step", unit="m")
        assert {k: Interface_Static.CVal_s(k) for k in keys} == before
        (tmp_path / "file").write_text("")
        with pytest.raises(OSError):
            export_step(tmp_path / "file" / "a.step", res)  # fails inside the settings block
        assert {k: Interface_Static.CVal_s(k) for k in keys} == before
    finally:
        Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
        Interface_Static.SetCVal_s("write.step.unit", "MM")


def test_written_atomically(tmp_path):
    res = build_shell(nets.creased_random())
    target = tmp_path / "a.step"
    target.write_text("previous")
    export_step(target, res)
    assert open(target).read().startswith("ISO-10303-21;")
    assert sorted(os.listdir(tmp_path)) == ["a.step"]
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(target).st_mode & 0o777 == 0o666 & ~umask
    # a failure while writing leaves the previous file and no temporary file
    target.write_text("previous")
    with pytest.raises(TypeError):
        export_step(target, Model("m", [Group("g", ["not a shape"])]))
    assert target.read_text() == "previous" and sorted(os.listdir(tmp_path)) == ["a.step"]


def test_located_copies_are_instances_of_one_part(tmp_path):
    box = BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()
    t = gp_Trsf()
    t.SetTranslation(gp_Vec(5.0, 0.0, 0.0))
    moved = box.Moved(TopLoc_Location(t))
    path = export_step(tmp_path / "n.step", Model("m", [Group("nodes", [box, moved], names=["N0", "N1"])]))
    text = open(path).read()
    assert text.count("PRODUCT('N0'") == 1 and "PRODUCT('N1'" not in text   # one product ...
    assert "'N0'" in text and "'N1'" in text                               # ... two named instances
    parts = read_step(path).groups["nodes"]
    assert [n for n, _ in parts] == ["N0", "N1"]
    xs = []
    for _, s in parts:
        xs.append(min(BRep_Tool.Pnt_s(v).X() for v in _vertices(s)))
    assert np.allclose(xs, [0.0, 5.0])


def _vertices(shape):
    from OCP.TopAbs import TopAbs_VERTEX
    out, ex = [], TopExp_Explorer(shape, TopAbs_VERTEX)
    while ex.More():
        out.append(TopoDS.Vertex_s(ex.Current()))
        ex.Next()
    return out
