"""Panels, beams and members cut at the outline (issue 24): the README's roof over its rectangle.

Truths: the rectangle |x| <= 6, |y| <= 4 (nothing of a cut part beyond it, up to the net's
distance from the roof); each cut panel's faces are its own exact planes (the cut is the panel's
planes against the curtain) or lie on the curtain; a cut part is a piece of the part it was cut
from (its volume no larger)."""
import numpy as np
import pytest

pytest.importorskip("OCP")
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: E402
from OCP.BRepGProp import BRepGProp  # noqa: E402
from OCP.BRepMesh import BRepMesh_IncrementalMesh  # noqa: E402
from OCP.GeomAbs import GeomAbs_BSplineSurface, GeomAbs_Plane  # noqa: E402
from OCP.GeomAdaptor import GeomAdaptor_Surface  # noqa: E402
from OCP.GProp import GProp_GProps  # noqa: E402
from OCP.TopAbs import TopAbs_FACE  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402
from OCP.TopLoc import TopLoc_Location  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402

from cyclidic_cad.fabrication import FabricationSpec, fabricate  # noqa: E402
from cyclidic_cad.fabrication.trim import classify_parts  # noqa: E402
from cyclidic_cad.occ import build_shell, solids as S  # noqa: E402
from cyclidic_cad.occ.trim import cut_solids, trim_shell  # noqa: E402
from cyclidic_cad.outline import Outline  # noqa: E402
from cyclidic_cad.remesh import FunctionSurface, remesh  # noqa: E402


def _volume(shape):
    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, g)
    return g.Mass()


def _faces(shape):
    out, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        out.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    return out


def _nodes(shape, d=0.02):
    BRepMesh_IncrementalMesh(shape, d, False, 0.3, True)
    P = []
    for F in _faces(shape):
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(F, loc)
        P += [[p.X(), p.Y(), p.Z()] for p in (tri.Node(i).Transformed(loc.Transformation())
                                              for i in range(1, tri.NbNodes() + 1))]
    return np.array(P)


@pytest.fixture(scope="module")
def roof_parts():
    roof = FunctionSurface(lambda x, y: np.stack([x, y, 3 + 0.04 * x * y - 0.03 * x * x - 0.05 * y * y], -1),
                           ((-6, 6), (-4, 4)), name="roof")
    r = remesh(roof, target=1.2, boundary="cover")
    outline = Outline.of_surface(r.surface)
    trimmed = trim_shell(build_shell(r.net), outline)
    fab = fabricate(r.net, FabricationSpec(counts=2))
    return r, outline, trimmed, fab


def test_panels_across_the_outline_are_cut_planar_inside_it(roof_parts):
    r, outline, trimmed, fab = roof_parts
    c = classify_parts(fab.panels, outline)
    assert len(c.crossing) > 0 and len(c.inside) > 0
    shapes = [S.planar_solid(fab.panels, int(i)) for i in c.crossing]
    cut = cut_solids(shapes, outline, depth=trimmed.depth + 0.5, spacing=0.25 * trimmed.depth)
    kept = [(s, int(i), x) for s, i, x in zip(cut, c.crossing, shapes) if s is not None]
    assert len(kept) >= 0.8 * len(c.crossing)
    slack = 2 * r.deviation.max + 1e-6
    for s, i, whole in kept:
        assert BRepCheck_Analyzer(s).IsValid()
        assert 0 < _volume(s) <= _volume(whole) * (1 + 1e-9)
        planes = fab.panels.planes[i]                                  # (nf, 4): n . x = d
        for F in _faces(s):
            kind = GeomAdaptor_Surface(BRep_Tool.Surface_s(F)).GetType()
            if kind == GeomAbs_Plane:   # one of the panel's own planes: its points on it to 1e-9
                P = _nodes(F)
                err = np.abs(P @ planes[:, :3].T - planes[:, 3]).max(axis=0).min()
                assert err < 1e-9 * 12
            else:                        # the cut: on the curtain (a ruled B-spline)
                assert kind == GeomAbs_BSplineSurface
        P = _nodes(s)
        assert np.abs(P[:, 0]).max() <= 6 + slack + 0.05 and np.abs(P[:, 1]).max() <= 4 + slack + 0.05


def test_beams_and_members_across_the_outline_end_at_it(roof_parts):
    _, outline, trimmed, fab = roof_parts
    for parts, fn in ((fab.beams, S.planar_solid), (fab.members, S.member_solid)):
        if parts is None:
            continue
        c = classify_parts(parts, outline)
        shapes = [fn(parts, int(i)) for i in c.crossing[:12]]
        for s in cut_solids(shapes, outline, depth=trimmed.depth + 0.5, spacing=0.25 * trimmed.depth):
            if s is None:
                continue
            assert BRepCheck_Analyzer(s).IsValid()
            P = _nodes(s)
            assert np.abs(P[:, 0]).max() <= 6.1 and np.abs(P[:, 1]).max() <= 4.1


def test_whole_and_cut_panels_tile_the_trimmed_surface(roof_parts):
    """The panels inside the outline and the cut ones (their faces at the lower offset, here the
    surface itself) cover the trimmed roof: their area is the trimmed shell's, up to the panels'
    chords of the curved roof (panel edge ~0.6 over curvature radii above 10: under 0.2 %)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakePolygon, BRepBuilderAPI_MakeFace
    from OCP.gp import gp_Pnt
    from cyclidic_cad.occ.trim import face_area, face_on_plane
    r, outline, trimmed, fab = roof_parts
    c = classify_parts(fab.panels, outline)
    shapes = [S.planar_solid(fab.panels, int(i)) for i in c.crossing]
    cut = cut_solids(shapes, outline, depth=trimmed.depth + 0.5, spacing=0.25 * trimmed.depth)
    bottom = fab.panels.face_names.index("bottom")
    total = 0.0
    for i in c.inside:
        V = fab.panels.vertices[int(i)][list(fab.panels.faces[bottom])]
        poly = BRepBuilderAPI_MakePolygon(*[gp_Pnt(*map(float, p)) for p in V], True)
        total += face_area(BRepBuilderAPI_MakeFace(poly.Wire(), True).Face())
    for s, i in zip(cut, c.crossing):
        if s is not None:
            F = face_on_plane(s, fab.panels.planes[int(i)][bottom], 1e-7 * 12)
            total += face_area(F) if F is not None else 0.0
    assert total == pytest.approx(trimmed.area(), rel=2e-3)
