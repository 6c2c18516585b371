"""Planar groups written from their descriptions (issue 17, cyclidic_cad.exchange.step_records)
read back by OCCT 7.9 through XCAF as valid solids with their names, colours and layers, the
vertices bit for bit, the volumes of boxes of known size; and the same parts, faces and volumes as
the same groups translated by OCCT."""
import numpy as np
import pytest
from OCP.BRep import BRep_Tool
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps
from OCP.Quantity import Quantity_Color
from OCP.STEPCAFControl import STEPCAFControl_Reader
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDF import TDF_Label, TDF_LabelSequence
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_FACE, TopAbs_VERTEX
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_ColorGen, XCAFDoc_ColorSurf, XCAFDoc_ColorTool, XCAFDoc_DocumentTool, XCAFDoc_LayerTool

from cyclidic_cad.fabrication import FabricationSpec, fabricate
from cyclidic_cad.occ import Group, Model, build_shell, export_step, read_step
from cyclidic_cad.occ import solids as S
from cyclidic_cad.occ.export import saved_static
from cyclidic_cad.occ.step import _name

from tests.exchange.test_step_records import boxes
from . import nets


def volume(shape):
    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, g)
    return g.Mass()


def explore(shape, kind):
    ex, out = TopExp_Explorer(shape, kind), []
    while ex.More():
        out.append(ex.Current())
        ex.Next()
    return out


def xcaf(path):
    """``{group: [(part name, colour or None, shape)]}`` and ``{layer: number of shapes}``."""
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(doc)
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, 1.0)
    with saved_static({"xstep.cascade.unit": "M"}):   # coordinates in metres, as written
        r = STEPCAFControl_Reader()
        r.SetColorMode(True)
        r.SetNameMode(True)
        r.SetLayerMode(True)
        r.ReadFile(str(path))
        assert r.Transfer(doc)
    st = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    roots = TDF_LabelSequence()
    st.GetFreeShapes(roots)
    assert roots.Length() == 1
    groups = {}
    comps = TDF_LabelSequence()
    st.GetComponents_s(roots.Value(1), comps, False)
    for i in range(1, comps.Length() + 1):
        g = TDF_Label()
        st.GetReferredShape_s(comps.Value(i), g)
        parts = TDF_LabelSequence()
        st.GetComponents_s(g, parts, False)
        out = []
        for j in range(1, parts.Length() + 1):
            p = TDF_Label()
            st.GetReferredShape_s(parts.Value(j), p)
            c = Quantity_Color()
            got = XCAFDoc_ColorTool.GetColor_s(p, XCAFDoc_ColorSurf, c) or XCAFDoc_ColorTool.GetColor_s(
                p, XCAFDoc_ColorGen, c)
            out.append((_name(p), (c.Red(), c.Green(), c.Blue()) if got else None, st.GetShape_s(p)))
        groups[_name(g)] = out
    lt = XCAFDoc_DocumentTool.LayerTool_s(doc.Main())
    labels = TDF_LabelSequence()
    lt.GetLayerLabels(labels)
    layers = {}
    for i in range(1, labels.Length() + 1):
        name = TCollection_ExtendedString()
        lt.GetLayer(labels.Value(i), name)
        shapes = TDF_LabelSequence()
        XCAFDoc_LayerTool.GetShapesOfLayer_s(labels.Value(i), shapes)
        layers[name.ToExtString()] = shapes.Length()
    return groups, layers


def linear(c):  # OCCT keeps colours in linear RGB; the model's are sRGB
    c = np.asarray(c)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def test_boxes_read_back_exactly_with_names_colours_and_layers(tmp_path):
    dims = np.array([[1.0, 2.0, 3.0], [0.25, 0.5, 4.0], [3.0, 0.125, 0.75]])
    planar = boxes(dims, origin=(10.0, -3.0, 7.5))
    res = build_shell(nets.creased_random())
    model = Model("pavilion", res.groups() + [Group("panels", None, color=(0.2, 0.4, 0.6), description=planar,
                                                     names=["P0", "Bé ✓ 1", "P'2"], layer="glass")])
    path = export_step(tmp_path / "p.step", model)
    groups, layers = xcaf(path)
    assert list(groups) == ["surface", "creases", "panels"]
    got = groups["panels"]
    assert [n for n, _, _ in got] == ["P0", "Bé ✓ 1", "P'2"]
    for (name, col, shape), d, V in zip(got, dims, planar.vertices):
        assert BRepCheck_Analyzer(shape).IsValid()
        assert volume(shape) == pytest.approx(float(np.prod(d)), rel=1e-13)
        assert np.allclose(col, linear((0.2, 0.4, 0.6)), atol=1e-6)
        pts = {tuple(BRep_Tool.Pnt_s(TopoDS.Vertex_s(v)).Coord()) for v in explore(shape, TopAbs_VERTEX)}
        assert pts == {tuple(p) for p in V.tolist()}   # bit for bit
        assert len(explore(shape, TopAbs_FACE)) == 6
    assert layers["glass"] == 3 and layers["surface"] == 1
    assert read_step(path).groups["panels"][1][0] == "Bé ✓ 1"


def _cone_net():
    from cyclidic_cad import CyclidicNet, primitives
    return CyclidicNet.natural(primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=6, nv=3, u_range=(0.0, np.pi)))


@pytest.mark.parametrize("case", ["crease", "cone"])
def test_the_same_parts_as_occts_translation(tmp_path, case):
    """Panels, beams, members (revolved on cones, cylinders and planes; prisms on the cone's
    straight generators) and node cylinders from their descriptions: valid, the volumes and face
    types of OCCT's, in the model's group order."""
    from tests.fabrication.nets import nets as fab_nets
    net = fab_nets()["crease"] if case == "crease" else _cone_net()
    k = 1.0 if case == "crease" else 20.0
    fab = fabricate(net, FabricationSpec(counts=2, members=True, nodes="net", beam_height=0.05 * k,
                                         beam_width=0.01 * k))
    fast = S.export_fabrication_step(tmp_path / "a.step", fab, "pavilion", surface=build_shell(net))
    model = S.fabrication_model(fab, "pavilion", surface=build_shell(net))
    slow = export_step(tmp_path / "b.step", Model("pavilion", [
        Group(g.name, g.solids(), color=g.color, layer=g.layer, names=g.names) for g in model.groups]))
    a, b = xcaf(fast)[0], xcaf(slow)[0]
    # OCCT's groups first, then the ones written from descriptions (their occurrences follow OCCT's)
    assert list(a) == list(b) == [g for g in ("surface", "creases", "panels", "beams", "members", "nodes") if g in b]
    for g in ("panels", "beams", "members", "nodes"):
        assert [n for n, _, _ in a[g]] == [n for n, _, _ in b[g]] == list(getattr(fab, g).names)
        assert all(BRepCheck_Analyzer(s).IsValid() for _, _, s in a[g])
        va = np.array([volume(s) for _, _, s in a[g]])
        vb = np.array([volume(s) for _, _, s in b[g]])
        assert np.allclose(va, vb, rtol=1e-10)
        assert [sorted(S.face_types(s)) for _, _, s in a[g]] == [sorted(S.face_types(s)) for _, _, s in b[g]]
        if g in ("panels", "beams"):
            assert np.allclose(va, getattr(fab, g).volumes(), rtol=1e-10)
        if g == "nodes":   # cylinders: pi r^2 h
            n = fab.nodes
            assert np.allclose(va, np.pi * n.radius ** 2 * n.heights(), rtol=1e-10)
        assert np.allclose([c for _, c, _ in a[g]], [c for _, c, _ in b[g]], atol=1e-9)
    import os
    assert os.path.getsize(fast) < 0.75 * os.path.getsize(slow)


def test_parallel_and_serial_records_are_the_same_bytes(tmp_path):
    """A group large enough to be written by forked workers (jobs=2) gives the records of one
    process, byte for byte, and reads back as the same valid solids."""
    from cyclidic_cad.exchange import step_records as R
    rng = np.random.default_rng(3)
    n = R._PARALLEL_MIN + 500
    planar = boxes(rng.uniform(0.5, 2.0, size=(n, 3)), origin=(1.0, 2.0, 3.0))
    res = build_shell(nets.creased_random())
    texts, manifests = [], []
    for jobs in (1, 2):
        model = Model("m", res.groups() + [Group("panels", None, description=planar)])
        m: dict = {}
        path = export_step(tmp_path / f"j{jobs}.step", model, manifest=m, jobs=jobs)
        raw = open(path, "rb").read()
        texts.append(raw[raw.rindex(b"\n", 0, raw.index(b"=PRODUCT('panels'")):])
        manifests.append(m)
    assert texts[0] == texts[1] and len(texts[0]) > 1000 * n
    rel = [[(a - m["keep"][0][1], b - m["keep"][0][1]) for a, b in m["keep"][1:]] for m in manifests]
    assert rel[0] == rel[1] and len(rel[0]) >= 16   # the same sampled solids at the same places
    got = read_step(tmp_path / "j2.step").groups["panels"]
    assert [nm for nm, _ in got] == planar.names
    for k in (0, n // 2, n - 1):
        assert BRepCheck_Analyzer(got[k][1]).IsValid()


def test_a_real_mesh_built_into_records_reads_back_planar_and_valid(tmp_path):
    """COMPAS's hypar quad mesh (MIT, tests/data/real/SOURCES.md), remeshed along its curvature
    lines and built by the CLI: the written panels, beams and members read back by OCCT as valid
    named solids whose plane faces hold their vertices (independent of the writer: the face's
    plane from the file, the vertices from the file)."""
    import json
    import os
    from OCP.BRep import BRep_Tool as BT
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane
    from OCP.TopoDS import TopoDS as TD
    from cyclidic_cad.cli import main
    src = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "real", "compas", "hypar.obj")
    # its net covers about 64 % of the hypar (the curvature lines run diagonally to the square's sides):
    # what is tested here is the records, so the strip is accepted explicitly
    assert main(["build", src, "--out", str(tmp_path), "-q", "--min-coverage", "0.5"]) == 0
    rep = json.loads((tmp_path / "hypar.report.json").read_text())
    # trimmed at the mesh's outline (issue 24): the surface faces are the trimmed shell's and the cut
    # parts' (OCCT solids with faces on the outline's B-spline curtain); the parts inside are records
    assert rep["step_valid"] is True and rep["step_check"]["surface_faces"] == rep["surface_faces"]
    groups = read_step(tmp_path / "hypar.step").groups
    assert [len(groups[g]) + len(groups.get(g + "_cut", [])) for g in ("panels", "beams", "members")] == \
        [rep["panels"], rep["beams"], rep["members"]]
    size = float(np.ptp(np.array(rep["bounding_box"]), axis=0).max())
    worst = 0.0
    for g in ("panels", "beams"):
        for _, shape in groups[g][::7]:
            assert BRepCheck_Analyzer(shape).IsValid()
            for f in explore(shape, TopAbs_FACE):
                face = TD.Face_s(f)
                ad = BRepAdaptor_Surface(face)
                assert ad.GetType() == GeomAbs_Plane
                pl = ad.Plane()
                for v in explore(face, TopAbs_VERTEX):
                    worst = max(worst, pl.Distance(BT.Pnt_s(TD.Vertex_s(v))))
    assert worst < 1e-12 * size


def test_an_empty_described_group_writes_no_empty_lists(tmp_path):
    """A described group without solids: its assembly only (the schema's part lists need an item)."""
    from cyclidic_cad.cli.stepcheck import check_structure
    net = nets.creased_random()
    res = build_shell(net)
    empty = boxes(np.zeros((0, 3)))
    path = export_step(tmp_path / "e.step", Model("m", res.groups() + [Group("panels", None, description=empty)]))
    text = open(path, encoding="utf-8").read()
    assert "PRODUCT('panels'" in text and ",())" not in text and "PRESENTATION_LAYER_ASSIGNMENT('panels'" not in text
    r = check_structure(path, len(net.patches), sample=None)
    assert r["valid"] and r["syntax"] == []
