"""CAD faces in: STEP / IGES / BREP faces read back as BSplineSurface, checked against OCCT's own
evaluation of the faces (BRepAdaptor_Surface.D2, GeomLProp curvatures, projections onto the
original surfaces, the faces' boundary edges)."""
import math
import os

import numpy as np
import pytest
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeVertex
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
from OCP.BRepTools import BRepTools
from OCP.Geom import Geom_RectangularTrimmedSurface, Geom_ToroidalSurface
from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface, GeomAPI_ProjectPointOnSurf
from OCP.GeomConvert import GeomConvert
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.gp import gp_Ax2, gp_Ax3, gp_Dir, gp_Pnt, gp_Pnt2d, gp_Vec
from OCP.BRep import BRep_Tool
from OCP.IGESCAFControl import IGESCAFControl_Writer
from OCP.IGESControl import IGESControl_Controller
from OCP.TColgp import TColgp_Array2OfPnt
from OCP.TopAbs import TopAbs_FACE, TopAbs_IN, TopAbs_ON
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from cyclidic_cad.errors import CyclidicInputError
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDocStd import TDocStd_Document
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_DocumentTool

from cyclidic_cad.occ import Group, Model, export_brep, export_step
from cyclidic_cad.occ.export import quiet_messages
from cyclidic_cad.occ.surfaces import (ClosedFaceError, FaceNotFoundError, read_faces, read_surface,
                                       surface_from_shape)
from cyclidic_cad.remesh import BSplineSurface, SurfaceError

R, r = 30.0, 10.0  # torus radii (mm)
TORUS_AXIS = gp_Ax3(gp_Pnt(5.0, -3.0, 2.0), gp_Dir(0.3, -0.2, 1.0))
NAMES = ["saddle", "torus patch", "trimmed saddle", "trimmed torus", "nurbs torus"]


# ------------------------------------------------------------------------------------ geometry
def _only_face(shape):
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    faces = []
    while ex.More():
        faces.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    assert len(faces) == 1, len(faces)
    return faces[0]


def saddle_face():
    """A B-spline fitted through points of z = x y on [-10, 10]^2 (mm)."""
    n = 9
    pts = TColgp_Array2OfPnt(1, n, 1, n)
    for i, x in enumerate(np.linspace(-10, 10, n)):
        for j, y in enumerate(np.linspace(-10, 10, n)):
            pts.SetValue(i + 1, j + 1, gp_Pnt(x, y, 0.05 * x * y + 0.002 * x ** 3))
    surf = GeomAPI_PointsToBSplineSurface(pts).Surface()
    return BRepBuilderAPI_MakeFace(surf, 1e-7).Face()


def torus_patch_face():
    tor = Geom_ToroidalSurface(TORUS_AXIS, R, r)
    return BRepBuilderAPI_MakeFace(tor, 0.2, 1.5, -1.0, 2.0, 1e-7).Face()


def _cut_by_cylinder(face, radius, centre=(0.0, 0.0, -100.0), axis=(0, 0, 1)):
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(*centre), gp_Dir(*axis)), radius, 300.0).Shape()
    op = BRepAlgoAPI_Common(face, cyl)
    assert op.IsDone()
    return _only_face(op.Shape())


def trimmed_saddle_face():
    return _cut_by_cylinder(saddle_face(), 7.0, centre=(1.0, 0.5, -100.0))


def trimmed_torus_face():
    # the patch's middle point, a cylinder along the torus normal there
    tor = Geom_ToroidalSurface(TORUS_AXIS, R, r)
    p = tor.Value(0.85, 0.5)
    n = GeomLProp_SLProps(tor, 0.85, 0.5, 1, 1e-9).Normal()
    c = (p.X() - 50 * n.X(), p.Y() - 50 * n.Y(), p.Z() - 50 * n.Z())
    return _cut_by_cylinder(torus_patch_face(), 8.0, centre=c, axis=(n.X(), n.Y(), n.Z()))


def nurbs_torus_face():
    """A face on a rational B-spline (a torus patch through GeomConvert), on part of its range."""
    tor = Geom_RectangularTrimmedSurface(Geom_ToroidalSurface(TORUS_AXIS, R, r), 0.0, 2.0, 0.5, 3.0)
    bs = GeomConvert.SurfaceToBSplineSurface_s(tor)
    u0, u1, v0, v1 = bs.Bounds()
    return BRepBuilderAPI_MakeFace(bs, u0 + 0.1 * (u1 - u0), u1 - 0.2 * (u1 - u0), v0, v1 - 0.3 * (v1 - v0),
                                   1e-7).Face()


@pytest.fixture(scope="module")
def faces():
    return [saddle_face(), torus_patch_face(), trimmed_saddle_face(), trimmed_torus_face(), nurbs_torus_face()]


def _write_iges(path, faces, names):
    """IGES has no product tree: one named free shape per face (names as IGES name properties)."""
    IGESControl_Controller.Init_s()
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(doc)
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, 0.001)
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    for f, n in zip(faces, names):
        TDataStd_Name.Set_s(tool.AddShape(f, False, False), TCollection_ExtendedString(n, True))
    with quiet_messages():
        w = IGESCAFControl_Writer()
        w.SetNameMode(True)
        assert w.Transfer(doc)
        assert w.Write(str(path))
    return str(path)


@pytest.fixture(scope="module")
def files(faces, tmp_path_factory):
    d = tmp_path_factory.mktemp("cad_faces")
    model = Model("faces", [Group("patches", faces, names=NAMES)])
    return {
        "step": export_step(str(d / "faces.step"), model, unit="mm"),
        "stp": export_step(str(d / "faces_ap242.stp"), model, unit="mm", schema="AP242"),
        "iges": _write_iges(d / "faces.igs", faces, NAMES),
        "brep": export_brep(str(d / "faces.brep"), model),
    }


# -------------------------------------------------------------------------------------- truth
def _size(face):
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    b = Bnd_Box()
    BRepBndLib.Add_s(face, b)
    x0, y0, z0, x1, y1, z1 = b.Get()
    return math.dist((x0, y0, z0), (x1, y1, z1))


def _random_params(s: BSplineSurface, n=40, seed=0):
    rng = np.random.default_rng(seed)
    (u0, u1), (v0, v1) = s.domain
    return u0 + (u1 - u0) * rng.random(n), v0 + (v1 - v0) * rng.random(n)


def occt_d2(face, u, v):
    """``(k, 6, 3)`` x, x_u, x_v, x_uu, x_uv, x_vv from ``BRepAdaptor_Surface.D2``."""
    ad = BRepAdaptor_Surface(face, False)  # the underlying surface, untrimmed
    out = []
    for a, b in zip(u, v):
        p, du, dv, duu, dvv, duv = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec()
        ad.D2(float(a), float(b), p, du, dv, duu, dvv, duv)
        out.append([[p.X(), p.Y(), p.Z()]] + [[w.X(), w.Y(), w.Z()] for w in (du, dv, duu, duv, dvv)])
    return np.array(out)


def assert_same_evaluation(s, face, rtol=1e-10):
    """Points and first/second derivatives equal OCCT's at random parameters; returns the
    largest relative errors (point, first, second)."""
    u, v = _random_params(s)
    ours, theirs = s.derivatives(u, v), occt_d2(face, u, v)
    size = _size(face)
    errs = [np.abs(ours[:, 0] - theirs[:, 0]).max() / size]
    first = max(np.linalg.norm(theirs[:, (1, 2)], axis=-1).max(), 1e-300)
    for ks in ((1, 2), (3, 4, 5)):
        # second derivatives of a plane are zero: compare them at the scale |x_u|^2 / size too
        floor = first ** 2 / size if ks == (3, 4, 5) else 1e-300
        scale = max(np.linalg.norm(theirs[:, ks], axis=-1).max(), floor)
        errs.append(np.abs(ours[:, ks] - theirs[:, ks]).max() / scale)
    assert max(errs) < rtol, errs
    return errs


def _principal(d):
    """``(k, 2)`` sorted principal curvatures and ``(k, 3)`` unit normals from ``d: (k, 6, 3)``."""
    n = np.cross(d[:, 1], d[:, 2])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    E, F, G = (np.einsum("ki,ki->k", d[:, a], d[:, b]) for a, b in ((1, 1), (1, 2), (2, 2)))
    L, M, N = (np.einsum("ki,ki->k", d[:, a], n) for a in (3, 4, 5))
    I = np.stack([np.stack([E, F], -1), np.stack([F, G], -1)], -2)
    II = np.stack([np.stack([L, M], -1), np.stack([M, N], -1)], -2)
    k = np.linalg.eigvals(np.linalg.solve(I, II)).real
    return np.sort(k, axis=1), n


def assert_on_original(s, face, rtol=1e-10):
    """Parametrisation-free truth: points of ``s`` lie on the face's own surface, normals are
    the surface's normals there, principal curvatures are OCCT's (GeomLProp); returns the
    largest errors (distance / size, normal angle, curvature relative to the largest |k|)."""
    surf = BRep_Tool.Surface_s(face)
    u, v = _random_params(s, n=25, seed=1)
    d = s.derivatives(u, v)
    k_ours, n_ours = _principal(d)
    size = _size(face)
    dist, ang, kerr = [], [], []
    for i, p in enumerate(d[:, 0]):
        proj = GeomAPI_ProjectPointOnSurf(gp_Pnt(*p), surf)
        assert proj.NbPoints() >= 1
        dist.append(proj.LowerDistance() / size)
        a, b = proj.LowerDistanceParameters()
        props = GeomLProp_SLProps(surf, a, b, 2, 1e-12)
        nn = props.Normal()
        ang.append(float(np.linalg.norm(np.cross(n_ours[i], [nn.X(), nn.Y(), nn.Z()]))))  # sin(angle)
        k_occt = np.array([props.MinCurvature(), props.MaxCurvature()])
        if np.dot(n_ours[i], [nn.X(), nn.Y(), nn.Z()]) < 0:
            k_occt = np.sort(-k_occt)
        kerr.append(np.abs(k_ours[i] - k_occt).max() / max(np.abs(k_occt).max(), 1.0 / size))
    errs = [max(dist), max(ang), max(kerr)]
    assert errs[0] < rtol and errs[1] < 1e-8 and errs[2] < 1e-7, errs
    return errs


def _into_face_range(surf, face, u, v):
    """Parameters of a periodic surface moved by whole periods next to the face's range."""
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    if surf.IsUPeriodic():
        u += surf.UPeriod() * round((0.5 * (u0 + u1) - u) / surf.UPeriod())
    if surf.IsVPeriodic():
        v += surf.VPeriod() * round((0.5 * (v0 + v1) - v) / surf.VPeriod())
    return u, v


def assert_outline_on_boundary(s, face, rtol=1e-6):
    """Outline points, mapped through the surface, lie on the face's outer wire; points inside
    the outline are inside the face."""
    assert s.outline is not None
    wire = BRepTools.OuterWire_s(face)
    size = _size(face)
    pts = s.points(s.outline[:, 0], s.outline[:, 1])
    worst = 0.0
    for p in pts[:: max(1, len(pts) // 48)]:
        dss = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*p)).Vertex(), wire)
        worst = max(worst, dss.Value() / size)
    assert worst < rtol, worst
    # inside the polygon -> inside the face (classified by OCCT at the projected parameters)
    surf = BRep_Tool.Surface_s(face)
    u, v = _random_params(s, n=300, seed=2)
    ins = s.inside(u, v)
    assert ins.any() and (~ins).any()
    tol = BRep_Tool.Tolerance_s(face)
    wrong = 0
    for a, b, i in zip(u, v, ins):
        p = s.points([a], [b])[0]
        proj = GeomAPI_ProjectPointOnSurf(gp_Pnt(*p), surf)
        uu, vv = _into_face_range(surf, face, *proj.LowerDistanceParameters())
        state = BRepClass_FaceClassifier(face, gp_Pnt2d(uu, vv), tol).State()
        if state != TopAbs_ON and (state == TopAbs_IN) != bool(i):
            wrong += 1
    assert wrong <= 2, wrong  # the polygon's chords against the true curved boundary
    return worst


# -------------------------------------------------------------------------------------- tests
def test_in_memory_bspline_face_is_read_exactly(faces):
    s = surface_from_shape(faces[0], name="saddle")
    assert isinstance(s, BSplineSurface) and not s.rational and s.outline is None
    assert_same_evaluation(s, faces[0])
    assert_on_original(s, faces[0])


def test_rational_bspline_face_keeps_weights_and_parameters(faces):
    s = surface_from_shape(faces[4])
    assert s.rational
    assert_same_evaluation(s, faces[4])
    u0, u1, v0, v1 = BRepTools.UVBounds_s(faces[4])
    # the face covers part of the surface's range: trimmed by an outline (its rectangle)
    assert s.outline is not None
    assert np.allclose(s.outline.min(axis=0), [u0, v0]) and np.allclose(s.outline.max(axis=0), [u1, v1])


def test_torus_patch_converts_exactly(faces):
    s = surface_from_shape(faces[1])
    assert s.rational and s.u_degree == 2 and s.v_degree == 2
    assert s.outline is None  # the face is the whole converted rectangle
    errs = assert_on_original(s, faces[1])
    # curvatures of a torus: 1/r and cos(phi) / (R + r cos(phi)), independently of OCCT
    u, v = _random_params(s, n=20, seed=3)
    k, _ = _principal(s.derivatives(u, v))
    ax = TORUS_AXIS
    c = np.array([ax.Location().X(), ax.Location().Y(), ax.Location().Z()])
    zdir = np.array([ax.Direction().X(), ax.Direction().Y(), ax.Direction().Z()])
    p = s.points(u, v) - c
    h = p @ zdir
    rho = np.linalg.norm(p - h[:, None] * zdir, axis=1)
    assert np.allclose(np.hypot(rho - R, h), r, rtol=0, atol=1e-10 * R)
    cosphi = (rho - R) / r
    want = np.sort(np.abs(np.stack([np.full_like(cosphi, 1 / r), cosphi / (R + r * cosphi)], 1)), axis=1)
    got = np.abs(k)
    assert np.allclose(np.sort(got, axis=1), want, rtol=1e-9, atol=1e-12), errs


@pytest.mark.parametrize("which", [2, 3])
def test_trimmed_faces_get_their_outline(faces, which):
    s = surface_from_shape(faces[which], name=NAMES[which])
    assert s.outline is not None and s.outline.shape[1] == 2
    assert_on_original(s, faces[which])
    assert_outline_on_boundary(s, faces[which])
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(faces[which], props)
    assert s.area(n=300) == pytest.approx(props.Mass(), rel=5e-3)


@pytest.mark.parametrize("fmt", ["step", "stp", "iges", "brep"])
def test_files_read_back(files, faces, fmt):
    path = files[fmt]
    infos = read_faces(path)
    assert len(infos) == len(faces)
    assert [i.index for i in infos] == list(range(len(faces)))
    if fmt != "brep":
        assert [i.name for i in infos] == NAMES
    else:
        assert all(i.name is None for i in infos)
    for info, orig in zip(infos, faces):
        s = read_surface(path, info.index)
        assert info.area == pytest.approx(s.area(n=300), rel=5e-3)
        # the file's face: exact evaluation where its surface is a B-spline; on the original always
        if info.surface in ("BSplineSurface", "BezierSurface", "Plane"):
            assert_same_evaluation(s, info.shape)
        assert_on_original(s, info.shape)
        assert_on_original(s, orig, rtol=1e-9)
        if info.index in (2, 3):
            assert_outline_on_boundary(s, info.shape)


def test_step_keeps_surface_types(files):
    kinds = [i.surface for i in read_faces(files["step"])]
    assert kinds == ["BSplineSurface", "Torus", "BSplineSurface", "Torus", "BSplineSurface"]


def test_faces_by_name(files):
    for fmt in ("step", "iges"):
        s = read_surface(files[fmt], "trimmed torus")
        assert s.name == "trimmed torus" and s.outline is not None
        assert read_surface(files[fmt], "SADDLE").name == "saddle"  # case-insensitive fallback


def test_missing_face_errors_name_file_and_faces(files):
    path = files["step"]
    with pytest.raises(FaceNotFoundError) as e:
        read_surface(path, 7)
    assert isinstance(e.value, CyclidicInputError) and isinstance(e.value, SurfaceError)
    assert os.path.basename(path) in str(e.value) and "'torus patch'" in str(e.value) and e.value.face == 7
    assert e.value.path == path
    with pytest.raises(FaceNotFoundError) as e:
        read_surface(path, "roof")
    assert "'roof'" in str(e.value) and "'saddle'" in str(e.value)
    with pytest.raises(FaceNotFoundError, match="face 5"):
        read_surface(files["brep"], 5)


def test_ambiguous_name(tmp_path, faces):
    path = export_step(str(tmp_path / "twice.step"), [Group("p", faces[:2], names=["same", "same"])], unit="mm")
    with pytest.raises(FaceNotFoundError, match="2 faces are named 'same'"):
        read_surface(path, "same")
    assert read_surface(path, 1).name == "same"


def test_closed_faces_are_reported(tmp_path):
    import cadquery as cq
    torus = cq.Solid.makeTorus(30, 10)
    path = export_brep(str(tmp_path / "torus.brep"), torus.wrapped)
    info = read_faces(path)[0]
    assert info.closed == (True, True) and info.surface == "Torus"
    with pytest.raises(ClosedFaceError) as e:
        read_surface(path, 0)
    assert "torus.brep" in str(e.value) and "face 0" in str(e.value) and "open region" in str(e.value)
    s = read_surface(path, 0, closed="cut")
    assert s.outline is None
    assert_on_original(s, info.shape)
    # a full cylinder: closed in one direction only
    cyl = cq.Workplane().cylinder(20, 5).val()
    side = next(f for f in cyl.Faces() if f.geomType() == "CYLINDER")
    with pytest.raises(ClosedFaceError, match="in u"):
        surface_from_shape(side.wrapped, name="cylinder side")
    s = surface_from_shape(side.wrapped, closed="cut")
    assert_on_original(s, side.wrapped)
    assert s.area() == pytest.approx(2 * math.pi * 5 * 20, rel=1e-3)


def test_cadquery_and_build123d_faces():
    import build123d as bd
    import cadquery as cq
    f = cq.Workplane().sphere(10).faces().val()
    with pytest.raises(ClosedFaceError):
        surface_from_shape(f.wrapped)
    box_face = cq.Workplane().box(4, 3, 2).faces(">Z").val()
    s = surface_from_shape(box_face.wrapped, name="top")
    assert_same_evaluation(s, box_face.wrapped)
    disc = bd.Face(bd.Circle(5.0).wire()) if hasattr(bd, "Circle") else None
    s = surface_from_shape(disc)  # an object with .wrapped
    assert s.outline is not None and s.area(n=300) == pytest.approx(math.pi * 25, rel=5e-3)
    assert_outline_on_boundary(s, disc.wrapped)


def test_bad_input():
    with pytest.raises(CyclidicInputError, match="unknown CAD file type"):
        read_faces("model.obj")
    with pytest.raises(FileNotFoundError, match="nope.step"):
        read_faces("/nonexistent/nope.step")
    import cadquery as cq
    with pytest.raises(CyclidicInputError, match="6 faces"):
        surface_from_shape(cq.Workplane().box(1, 1, 1).val().wrapped)


def test_periodic_bspline_face_across_the_seam_is_segmented():
    """A face on a periodic B-spline (a whole torus through GeomConvert) whose range crosses the
    B-spline's periodic origin: cut to the face by knot insertion, parameters kept."""
    bs = GeomConvert.SurfaceToBSplineSurface_s(Geom_ToroidalSurface(TORUS_AXIS, R, r))
    assert bs.IsUPeriodic() and bs.IsVPeriodic()
    face = BRepBuilderAPI_MakeFace(bs, -0.5, 0.7, 2.0, 4.0, 1e-7).Face()
    s = surface_from_shape(face)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    assert np.allclose(s.domain, [[u0, u1], [v0, v1]])
    assert s.outline is None
    assert_same_evaluation(s, face)
    assert_on_original(s, face)


def test_unreadable_cad_files_raise_cad_file_error_naming_file_and_line(tmp_path):
    """A STEP cut short names the line OCCT's parser stopped at; a STEP without shapes, an empty
    IGES and a foreign BREP are CadFileError (bad input), not OSError."""
    from cyclidic_cad.occ.surfaces import CadFileError
    p = tmp_path / "cut.step"
    p.write_text("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('x'),'2;1');\nENDSEC;\nDATA;\n#1=CARTESIAN_POINT('',(0.,")
    with pytest.raises(CadFileError, match=r"cut\.step: not a readable STEP file \(OCCT: line \d+") as e:
        read_faces(p)
    assert isinstance(e.value, CyclidicInputError) and e.value.path == str(p) and "\n" not in str(e.value)
    p = tmp_path / "points.step"
    p.write_text("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('x'),'2;1');\nFILE_NAME('a','2020',(''),(''),'','','');\n"
                 "FILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\n"
                 "END-ISO-10303-21;\n")
    with pytest.raises(CadFileError, match="no shape"):
        read_faces(p)
    (tmp_path / "e.iges").write_bytes(b"")
    with pytest.raises(CadFileError, match="empty file, not an IGES file"):
        read_faces(tmp_path / "e.iges")
    (tmp_path / "x.brep").write_text("hello\n")
    with pytest.raises(CadFileError, match="not a BREP file"):
        read_surface(tmp_path / "x.brep")
