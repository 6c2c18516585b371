"""BREP, STL and GLB files."""
import json
import struct

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepTools import BRepTools
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS_Shape
from OCP.TopTools import TopTools_IndexedMapOfShape

from cyclidic_cad.occ import build_shell, export_brep, export_glb, export_stl

from . import nets


def torus_distance(p, R=nets.R, r=nets.r):
    return np.abs(np.hypot(np.hypot(p[:, 0], p[:, 1]) - R, p[:, 2]) - r)


def test_brep_round_trip(tmp_path):
    res = build_shell(nets.lens()[0])
    path = export_brep(tmp_path / "lens.brep", res)
    shape = TopoDS_Shape()
    assert BRepTools.Read_s(shape, str(path), BRep_Builder())
    assert BRepCheck_Analyzer(shape).IsValid()
    m = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_FACE, m)
    assert m.Size() == len(res.faces)


def test_stl_triangles_lie_on_the_torus(tmp_path):
    res = build_shell(nets.closed_torus())
    path = export_stl(tmp_path / "t.stl", res, deflection=1e-3)
    data = open(path, "rb").read()
    n = struct.unpack("<I", data[80:84])[0]
    assert n > 100 and len(data) == 84 + 50 * n
    tri = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    pts = tri["v"].reshape(-1, 3).astype(float)
    assert torus_distance(pts).max() < 1e-5  # vertices on the exact surface (float32 file)
    # every triangle's centroid within the deflection of the surface
    assert torus_distance(tri["v"].mean(axis=1).astype(float)).max() < 1.5e-3


def test_glb_holds_the_tree_and_metres(tmp_path):
    res = build_shell(nets.creased_random())
    path = export_glb(tmp_path / "c.glb", res, unit="mm")
    data = open(path, "rb").read()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert magic == b"glTF" and version == 2 and length == len(data)
    jlen, jtype = struct.unpack("<I4s", data[12:20])
    doc = json.loads(data[20:20 + jlen])
    names = {n.get("name") for n in doc["nodes"]}
    assert {"surface", "creases"} <= names
    # positions: y-up metres (model in mm -> factor 1e-3)
    acc = [a for a in doc["accessors"] if a.get("type") == "VEC3" and "max" in a]
    top = max(max(abs(x) for x in a["max"] + a["min"]) for a in acc)
    assert top < 4.5e-3 and top > 3e-3
