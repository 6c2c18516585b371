"""The lean STEP writer: no parameter curves unless asked (readers rebuild exact ones), layers
from the product tree (the same items as OCCT's own layer pass), the text streamed in chunks
(the same bytes as printing it whole), and check_step transferring only the named groups."""
import re

import numpy as np
import pytest
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.STEPCAFControl import STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_AsIs
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS
from OCP.XSControl import XSControl_WorkSession
from OCP.gp import gp_Trsf, gp_Vec

from cyclidic_cad.occ import Group, Model, build_shell, export_step
from cyclidic_cad.occ import step as ST
from cyclidic_cad.occ.export import make_document, quiet_messages, saved_static
from cyclidic_cad.occ.faces import surface_nurbs

from . import nets
from .test_step import faces_of, plain_read


def _entities(text):
    return dict(re.findall(r"^(#\d+)\s*=\s*([A-Z_0-9]+)\s*\(", text, re.M))


def _layers(text):
    ents = _entities(text)
    out = {}
    for m in re.finditer(r"PRESENTATION_LAYER_ASSIGNMENT\('([^']*)','[^']*',\s*\(([^)]*)\)\s*\)",
                         text.replace("\n", "")):
        out[m.group(1)] = sorted(ents[x.strip()] for x in m.group(2).split(","))
    return out


@pytest.mark.parametrize("case", ["inverted_random", "closed_torus"])
def test_without_pcurves_faces_stay_exact_and_edges_lie_on_them(tmp_path, case):
    net = getattr(nets, case)()
    res = build_shell(net)
    lean = export_step(tmp_path / "lean.step", res, unit="mm")
    full = export_step(tmp_path / "full.step", res, unit="mm", pcurves=True)
    tl, tf = open(lean).read(), open(full).read()
    assert "PCURVE" not in tl and "SURFACE_CURVE" not in tl
    assert "PCURVE" in tf and len(tl) < 0.8 * len(tf)
    shape = plain_read(lean)
    assert BRepCheck_Analyzer(shape).IsValid()
    faces = faces_of(shape)
    assert len(faces) == len(net.patches)
    worst = 0.0
    for i, F in enumerate(faces):
        S = BRep_Tool.Surface_s(F)
        got, core = surface_nurbs(S), net.patches.nurbs(i)
        assert np.abs(got.points - core.points).max() <= 1e-12 * np.abs(core.points).max()
        # the reader's parameter curves: every edge's 3D curve lies on the face along its pcurve
        ex = TopExp_Explorer(F, TopAbs_EDGE)
        while ex.More():
            e = TopoDS.Edge_s(ex.Current())
            c3, c2 = BRepAdaptor_Curve(e), BRepAdaptor_Curve2d(e, F)
            for t in np.linspace(c3.FirstParameter(), c3.LastParameter(), 9):
                uv = c2.Value(t)
                worst = max(worst, c3.Value(t).Distance(S.Value(uv.X(), uv.Y())))
            ex.Next()
    assert worst <= 1e-9 * net.mesh.scale


def _translated(model):
    """A STEPCAFControl_Writer after Transfer of ``model`` (default settings of export_step)."""
    doc = make_document(model)
    w = STEPCAFControl_Writer(XSControl_WorkSession(), False)
    w.SetNameMode(True)
    w.SetColorMode(True)
    assert w.Transfer(doc, STEPControl_AsIs)
    return w, doc


def test_streamed_text_is_exactly_what_occt_prints(tmp_path):
    """The file is OCCT's own serialisation (StepData_StepWriter.Print of the same model into
    memory), byte for byte: no text replaced; every real reads back to the same double."""
    import io
    import re
    res = build_shell(nets.creased_random())
    model = Model("m", res.groups())
    model.add("boxes", [BRepPrimAPI_MakeBox(1.0 + i, 2.0, 3.0).Shape() for i in range(3)])
    with saved_static({"write.surfacecurve.mode": 0}), quiet_messages():
        w, _ = _translated(model)
        buf = io.BytesIO()
        assert ST._step_writer(w).Print(buf)
        ST._write_model(w, str(tmp_path / "chunks.step"))
    assert buf.getvalue() == (tmp_path / "chunks.step").read_bytes()
    # 16 decimals: the 17 significant digits that identify a double
    reals = re.findall(rb"-?\d+\.\d*E[+-]\d+", buf.getvalue())
    assert reals and all(len(r.split(b".")[1].split(b"E")[0]) == 16 for r in reals)


def test_layers_hold_the_items_of_occts_own_layer_pass(tmp_path):
    box = BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()
    T = gp_Trsf()
    T.SetTranslation(gp_Vec(5.0, 0.0, 0.0))
    res = build_shell(nets.two_creases_random())
    model = Model("pavilion", res.groups()[:1])
    # a located copy is an instance of the same part: one layer item for both
    model.add("panels", [box, BRepPrimAPI_MakeBox(2.0, 2.0, 3.0).Shape(), box.Located(TopLoc_Location(T))],
              color=(0.2, 0.4, 0.6))
    model.add("beams", [BRepPrimAPI_MakeBox(3.0, 1.0, 1.0).Shape()], layer="panels")  # shares a layer
    model.add("nodes", [BRepPrimAPI_MakeBox(0.5, 0.5, 0.5).Shape()])
    lean = _layers(open(export_step(tmp_path / "a.step", model)).read())
    occt = _layers(open(export_step(tmp_path / "b.step", model, _baseline=True)).read())
    assert lean == occt
    assert lean == {"surface": ["SHELL_BASED_SURFACE_MODEL"], "panels": ["MANIFOLD_SOLID_BREP"] * 3,
                    "nodes": ["MANIFOLD_SOLID_BREP"]}


def test_check_step_transfers_only_the_named_group(tmp_path):
    net = nets.creased_random()
    res = build_shell(net)
    model = Model("m", res.groups())
    model.add("boxes", [BRepPrimAPI_MakeBox(1.0 + i, 2.0, 3.0).Shape() for i in range(4)])
    path = export_step(tmp_path / "a.step", model)
    c = ST.check_step(path, expect_faces=len(net.patches))
    assert c.ok and c.read and c.valid and c.checked == ["surface"] and c.faces == len(net.patches)
    assert c.file_faces == len(net.patches) + 4 * 6
    assert c.groups["boxes"] == 4 and c.groups["surface"] == 1
    b = ST.check_step(path, expect_faces=24, groups=("boxes",))
    assert b.ok and b.faces == 24 and b.checked == ["boxes"]
    assert not ST.check_step(path, expect_faces=len(net.patches) + 1).ok
    # a group that is not there: the first group is checked
    assert ST.check_step(path, groups=("panels",)).checked == ["surface"]
    # a truncated file and a missing one are reported, not raised
    text = open(path, "rb").read()
    (tmp_path / "cut.step").write_bytes(text[: len(text) // 3])
    assert not ST.check_step(tmp_path / "cut.step", expect_faces=len(net.patches)).ok
    missing = ST.check_step(tmp_path / "missing.step")
    assert not missing.read and not missing.ok


def test_layer_names_and_members_read_back_through_xcaf(tmp_path):
    from .test_step_records import xcaf
    boxes = [BRepPrimAPI_MakeBox(1.0 + i, 2.0, 3.0).Shape() for i in range(5)]
    model = Model("m", [Group("beams", boxes[:3], layer="Träger's \\ layer"), Group("nodes", boxes[3:])])
    path = export_step(tmp_path / "a.step", model)
    assert xcaf(path)[1] == {"Träger's \\ layer": 3, "nodes": 2}


def test_names_outside_ascii_round_trip(tmp_path):
    boxes = [BRepPrimAPI_MakeBox(1.0 + i, 2.0, 3.0).Shape() for i in range(2)]
    model = Model("Modèle ✓", [Group("Träger", boxes, names=["Bé 0", "Bé ✓ 1"], layer="Lé ✓")])
    path = export_step(tmp_path / "a.step", model, author="Jérôme ✓", organization="Zoë")
    back = ST.read_step(path)
    assert back.name == "Modèle ✓"
    assert [n for n, _ in back.groups["Träger"]] == ["Bé 0", "Bé ✓ 1"]
    header = open(path, encoding="utf-8").read().split("ENDSEC;")[0]
    assert "Jérôme ✓" in header and "Zoë" in header
