"""Curved members in IFC (IfcMember with an IfcRevolvedAreaSolid, or an IfcExtrudedAreaSolid on a
straight boundary), read back by ifcopenshell's geometry kernel as an OCCT BRep (its serialised
output, read and measured with OCP): counts, names, material, valid solids whose volumes equal
Pappus' theorem on the core's member sections, whose vertices are the section's corners at both
ends of the arc (the section rotated here by Rodrigues' formula), and whose faces are planes,
cones and cylinders as the core lists them."""
import os

import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.fabrication import FabricationSpec, fabricate

ifcopenshell = pytest.importorskip("ifcopenshell")
pytest.importorskip("OCP")


def rotate(points, C, A, angle):
    """Rodrigues: ``points (n, 3)`` about the line ``C + s A`` (A unit) by ``angle``."""
    rel = np.asarray(points, dtype=float) - C
    c, s = np.cos(angle), np.sin(angle)
    return C + rel * c + np.cross(A, rel) * s + np.outer(rel @ A, A) * (1 - c)


def pappus_volume(P, C, A, angle):
    """Volume of the polygon ``P (n, 3)`` (in a plane through the axis) revolved by ``angle``:
    ``angle * integral of r dA`` in the (axial z, radius r) half-plane."""
    rel = P - C
    z = rel @ A
    r = np.linalg.norm(rel - np.outer(z, A), axis=1)
    z1, r1 = np.roll(z, -1), np.roll(r, -1)
    return abs(np.sum((r + r1) * (z * r1 - z1 * r)) / 6.0) * angle


def prism_volume(P, E):
    n = np.cross(P[1] - P[0], P[2] - P[1])
    area = 0.5 * np.linalg.norm(sum(np.cross(P[i], P[(i + 1) % len(P)]) for i in range(len(P))))
    return area * abs(np.dot(n / np.linalg.norm(n), E))


def occ_shapes(path, tmp_path):
    """``{name: TopoDS_Shape}`` of the file's IfcMembers through ifcopenshell's geometry."""
    import ifcopenshell.geom
    import ifcopenshell.ifcopenshell_wrapper as w
    from OCP.BRep import BRep_Builder
    from OCP.BRepTools import BRepTools
    from OCP.TopoDS import TopoDS_Shape
    f = ifcopenshell.open(str(path))
    settings = ifcopenshell.geom.settings()
    settings.set("iterator-output", w.SERIALIZED)
    out = {}
    for k, m in enumerate(f.by_type("IfcMember")):
        brep = tmp_path / f"m{k}.brep"
        brep.write_text(ifcopenshell.geom.create_shape(settings, m).geometry.brep_data)
        sh = TopoDS_Shape()
        assert BRepTools.Read_s(sh, str(brep), BRep_Builder())
        out[m.Name] = sh
    return f, out


def facts(sh):
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.TopAbs import TopAbs_FACE, TopAbs_VERTEX
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(sh, props)
    kinds, verts = [], []
    ex = TopExp_Explorer(sh, TopAbs_FACE)
    while ex.More():
        kinds.append(BRepAdaptor_Surface(TopoDS.Face_s(ex.Current())).GetType().name.replace("GeomAbs_", "").lower())
        ex.Next()
    ex = TopExp_Explorer(sh, TopAbs_VERTEX)
    while ex.More():
        p = BRep_Tool.Pnt_s(TopoDS.Vertex_s(ex.Current()))
        verts.append((p.X(), p.Y(), p.Z()))
        ex.Next()
    return abs(props.Mass()), sorted(kinds), np.unique(np.round(np.array(verts), 9), axis=0), \
        bool(BRepCheck_Analyzer(sh).IsValid())


@pytest.mark.parametrize("surface", ["torus", "cylinder"])
def test_ifc_members_are_exact_named_solids(surface, tmp_path):
    from cyclidic_cad.exchange.ifc import write_ifc
    import ifcopenshell.util.element
    if surface == "torus":
        mesh = primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1))
    else:   # straight rulings: members extruded, the arcs revolved
        mesh = primitives.cylinder(radius=10, height=6, nu=2, nv=2, u_range=(0, 1.0))
    model = fabricate(CyclidicNet.natural(mesh), FabricationSpec(counts=2, members=True, beam_height=0.4,
                                                                 beam_width=0.2))
    ms = model.members
    path = write_ifc(tmp_path / "m.ifc", model, materials={"members": "glulam"})
    f, shapes = occ_shapes(path, tmp_path)
    members = f.by_type("IfcMember")
    assert [m.Name for m in members] == ms.names and len(members) == len(ms) > 0
    assert all(m.PredefinedType == "MEMBER" for m in members)
    assert {ifcopenshell.util.element.get_material(m).Name for m in members} == {"glulam"}
    assert len(f.by_type("IfcRevolvedAreaSolid")) == int(np.count_nonzero(ms.angle != 0))
    assert len(f.by_type("IfcExtrudedAreaSolid")) == int(np.count_nonzero(ms.angle == 0))
    if surface == "cylinder":
        assert 0 < np.count_nonzero(ms.angle == 0) < len(ms)
    for i, name in enumerate(ms.names):
        vol, kinds, verts, valid = facts(shapes[name])
        P, C, A, ang = ms.profile[i], ms.axis_point[i], ms.axis_dir[i], float(ms.angle[i])
        if ang != 0.0:
            expect = pappus_volume(P, C, A, ang)
            end = rotate(P, C, A, ang)
        else:
            expect = prism_volume(P, ms.extrusion[i])
            end = P + ms.extrusion[i]
        assert valid and abs(vol - expect) < 1e-12 * expect, (name, vol, expect)
        corners = np.unique(np.round(np.concatenate([P, end]), 9), axis=0)
        assert len(verts) == 8 and np.abs(verts - corners).max() < 1e-8, name
        # the faces the core lists (two end planes, four swept segments: planes, cones, cylinders)
        assert kinds == sorted(s["type"] for s in ms.surfaces[i]), (name, kinds)
        # the Axis representation: the centre line from the section's centroid to the end section's
        axis = [r for r in members[i].Representation.Representations if r.RepresentationIdentifier == "Axis"]
        assert len(axis) == 1 and axis[0].RepresentationType == "Curve3D"
        curve = axis[0].Items[0]
        g0, g1 = P.mean(axis=0), end.mean(axis=0)
        if ang != 0.0:
            assert curve.is_a("IfcTrimmedCurve") and curve.BasisCurve.is_a("IfcCircle")
            pos = curve.BasisCurve.Position
            c = np.array(pos.Location.Coordinates)
            X, Z = np.array(pos.RefDirection.DirectionRatios), np.array(pos.Axis.DirectionRatios)
            rad = curve.BasisCurve.Radius
            t0, t1 = curve.Trim1[0].wrappedValue, curve.Trim2[0].wrappedValue
            point = lambda t: c + rad * (np.cos(t) * X + np.sin(t) * np.cross(Z, X))  # noqa: E731
            assert np.abs(point(t0) - g0).max() < 1e-9 and np.abs(point(t1) - g1).max() < 1e-9, name
            assert abs(rad * (t1 - t0) - np.linalg.norm(g0 - (C + np.dot(g0 - C, A) * A)) * ang) < 1e-9
        else:
            pts = np.array([p.Coordinates for p in curve.Points])
            assert curve.is_a("IfcPolyline") and np.abs(pts - [g0, g1]).max() < 1e-9
    if surface == "torus":
        # the core's arcs against the torus: every grid step is 0.5 rad, parallels turn about z
        # (through the origin), meridians about the tangent of the tube's core circle; the IFC
        # solids end at the section rotated by that angle less the end trims (checked above)
        trim = ms.data["trim"]
        assert np.allclose(ms.angle + trim.sum(axis=1), 0.5, atol=1e-12)
        E = mesh.edges
        for i, (a, b) in enumerate(E.tolist()):
            A, C = ms.axis_dir[i], ms.axis_point[i]
            pa, pb = mesh.vertices[a], mesh.vertices[b]
            if abs(pa[2] - pb[2]) < 1e-12:                      # a parallel: same height
                assert abs(abs(A[2]) - 1) < 1e-12 and np.hypot(C[0], C[1]) < 1e-9
            else:                                               # a meridian: same azimuth
                phi = np.arctan2(pa[1], pa[0])
                core = 30 * np.array([np.cos(phi), np.sin(phi), 0.0])
                assert np.linalg.norm(C - core) < 1e-9 and abs(np.dot(A, core / 30)) < 1e-12
    assert os.path.getsize(path) > 0
