"""IFC, 3DM, DXF, OBJ and the line model read back by independent readers (ifcopenshell and its
geometry kernel, rhino3dm's openNURBS evaluator, ezdxf): counts, names, exact poles, volumes."""
import json

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.fabrication import FabricationSpec, fabricate


@pytest.fixture(scope="module")
def model():
    mesh = primitives.torus(R=30, r=10, nu=3, nv=2, u_range=(0, 1.2), v_range=(-0.2, 0.9))
    net = CyclidicNet.natural(mesh)
    return fabricate(net, FabricationSpec(counts=2, beams="all", members=False))


def _homogeneous(ns):
    return np.concatenate([ns.points * ns.weights[..., None], ns.weights[..., None]], axis=-1)


def test_3dm_exact_nurbs_layers_and_names(model, tmp_path):
    rhino3dm = pytest.importorskip("rhino3dm")
    from cyclidic_cad.exchange.rhino import write_3dm
    net = model.layout.net
    path = write_3dm(tmp_path / "m.3dm", fabrication=model)
    f = rhino3dm.File3dm.Read(path)
    layers = [L.Name for L in f.Layers]
    assert layers == ["surface", "panels", "beams"]
    by_layer = {}
    for o in f.Objects:
        by_layer.setdefault(layers[o.Attributes.LayerIndex], []).append(o)
    assert len(by_layer["surface"]) == len(net.patches)
    assert [o.Attributes.Name for o in by_layer["panels"]] == model.panels.names
    assert [o.Attributes.Name for o in by_layer["beams"]] == model.beams.names
    t = np.linspace(0, 1, 4)
    for i, o in enumerate(by_layer["surface"]):
        s = o.Geometry
        ns = net.patches.nurbs(i)
        H = _homogeneous(ns)
        got = np.array([[[s.Points[a, b].X, s.Points[a, b].Y, s.Points[a, b].Z, s.Points[a, b].W]
                          for b in range(H.shape[1])] for a in range(H.shape[0])])
        assert np.abs(got - H).max() < 1e-12 * 30
        # openNURBS evaluates the same surface
        du, dv = s.Domain(0), s.Domain(1)
        P = net.patches.evaluate(t, t, faces=[i])[0]
        pt = lambda a, b: s.PointAt(du.T0 + a * (du.T1 - du.T0), dv.T0 + b * (dv.T1 - dv.T0))  # noqa: E731
        Q = np.array([[[pt(a, b).X, pt(a, b).Y, pt(a, b).Z] for b in t] for a in t])
        assert np.abs(P - Q).max() < 1e-9
    # panel meshes: the solids' vertices
    m = by_layer["panels"][0].Geometry
    assert len(m.Vertices) == model.panels.vertices.shape[1]


def test_ifc_plates_beams_surface_names_materials_and_geometry(model, tmp_path):
    ifcopenshell = pytest.importorskip("ifcopenshell")
    import ifcopenshell.geom
    import ifcopenshell.util.element
    from cyclidic_cad.exchange.ifc import write_ifc
    net = model.layout.net
    path = write_ifc(tmp_path / "m.ifc", model)
    f = ifcopenshell.open(path)
    plates, beams = f.by_type("IfcPlate"), f.by_type("IfcBeam")
    assert [p.Name for p in plates] == model.panels.names and [b.Name for b in beams] == model.beams.names
    assert ifcopenshell.util.element.get_material(plates[0]).Name == "glass"
    assert ifcopenshell.util.element.get_material(beams[0]).Name == "steel"
    surfs = f.by_type("IfcRationalBSplineSurfaceWithKnots")
    assert len(surfs) == len(net.patches)
    for i, s in enumerate(surfs):
        ns = net.patches.nurbs(i)
        P = np.array([[p.Coordinates for p in row] for row in s.ControlPointsList])
        assert np.abs(P - ns.points).max() < 1e-12 * 30
        assert np.abs(np.array(s.WeightsData) - ns.weights).max() < 1e-15
    # ifcopenshell's geometry kernel: the plates' volumes are the polyhedra's
    settings = ifcopenshell.geom.settings()
    vols = model.panels.volumes()
    for k in (0, len(plates) - 1):
        sh = ifcopenshell.geom.create_shape(settings, plates[k])
        V = np.array(sh.geometry.verts).reshape(-1, 3)
        F = np.array(sh.geometry.faces).reshape(-1, 3)
        a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        vol = abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
        assert abs(vol - vols[k]) < 1e-9 * vols[k] + 1e-12


def test_dxf_cutting_sheets_isometric_named_and_nested(model, tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    from cyclidic_cad.fabrication.dxf import write_cutting_sheets
    info = write_cutting_sheets(tmp_path / "c.dxf", model, sheet=(12.0, 6.0), gap=0.05)
    doc = ezdxf.readfile(info["path"])
    msp = doc.modelspace()
    outlines = msp.query("LWPOLYLINE[layer=='OUTLINE']")
    sheets = msp.query("LWPOLYLINE[layer=='SHEET']")
    assert len(outlines) == len(model.panels.names) and len(sheets) == info["sheets"] >= 1
    texts = [t.dxf.text for t in msp.query("TEXT[layer=='TEXT']")]
    assert sorted(t.split()[0] for t in texts) == sorted(model.panels.names)
    corners = model.layout.panel_corners(model.spec.panel_offset)
    boxes = [np.array([p[:2] for p in s.get_points()]) for s in sheets]
    for k, pl in enumerate(outlines):
        p = np.array([q[:2] for q in pl.get_points()])
        # the flattening is an isometry: edge lengths and diagonals of the 3D panel
        for a, b in ((0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)):
            assert abs(np.linalg.norm(p[a] - p[b]) - np.linalg.norm(corners[k, a] - corners[k, b])) < 1e-9
        assert any(np.all(p >= bx.min(axis=0) - 1e-9) and np.all(p <= bx.max(axis=0) + 1e-9) for bx in boxes)
    assert doc.header["$INSUNITS"] == 6     # metres


def test_obj_panel_mesh_and_line_model(model, tmp_path):
    from cyclidic_cad.exchange.lines import write_line_model, write_panel_obj
    pm = model.layout.mesh
    text = open(write_panel_obj(tmp_path / "p.obj", model)).read().splitlines()
    vs = np.array([[float(x) for x in ln.split()[1:]] for ln in text if ln.startswith("v ")])
    fs = [[int(x) - 1 for x in ln.split()[1:]] for ln in text if ln.startswith("f ")]
    assert np.array_equal(vs, pm.vertices) and fs == pm.faces.tolist()
    assert [ln[2:] for ln in text if ln.startswith("g ")] == model.panel_names()
    lm = json.load(open(write_line_model(tmp_path / "l.json", model)))
    assert len(lm["elements"]) == len(model.beams.names)
    assert [e["name"] for e in lm["elements"]] == model.beams.names
    xyz = np.array([n["xyz"] for n in lm["nodes"]])
    for e in lm["elements"]:
        a, b = e["nodes"]
        # the end axes are mirror images in the edge's bisector plane (torsion-free nodes), so
        # their bisector, the element's z axis, is perpendicular to the beam line
        d = xyz[b] - xyz[a]
        assert abs(np.dot(d, e["z_axis"])) < 1e-9 * np.linalg.norm(d)


def test_missing_dependency_names_the_extra(monkeypatch):
    import sys
    from cyclidic_cad.exchange import MissingDependencyError, require
    monkeypatch.setitem(sys.modules, "rhino3dm", None)      # import rhino3dm -> ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install 'cyclidic-cad\[3dm\]'"):
        require("rhino3dm")


def test_cli_build_writes_the_exchange_formats(tmp_path):
    pytest.importorskip("ifcopenshell")
    pytest.importorskip("rhino3dm")
    ezdxf = pytest.importorskip("ezdxf")
    from cyclidic_cad.cli.pipeline import BuildOptions, build, load
    out = tmp_path / "out"
    rep = build(load("four_patch_crease", {}), BuildOptions(out=str(out), panels=((2, 2), None),
                                                            formats=("ifc", "3dm", "dxf", "obj")))
    assert sorted(rep["files"]) == sorted(f"four_patch_crease.{e}" for e in
                                          ("ifc", "3dm", "dxf", "obj", "lines.json", "report.json"))
    import ifcopenshell
    import rhino3dm
    f = ifcopenshell.open(str(out / "four_patch_crease.ifc"))
    assert len(f.by_type("IfcPlate")) == rep["panels"] and len(f.by_type("IfcBeam")) == rep["beams"]
    m = rhino3dm.File3dm.Read(str(out / "four_patch_crease.3dm"))
    assert sum(1 for o in m.Objects if o.Attributes.Name.startswith("crease")) == rep["crease_edges"]
    d = ezdxf.readfile(str(out / "four_patch_crease.dxf"))
    assert len(d.modelspace().query("LWPOLYLINE[layer=='OUTLINE']")) == rep["panels"]
