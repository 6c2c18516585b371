"""Nets trimmed exactly at an outline (issue 24), against closed forms.

Truths: a torus's area inside an elliptic footprint (numerical integration of its area element
on a fine parameter grid), the area of a paraboloid of revolution over a disc (closed form), the
README's roof over its rectangle (the callable's own area, a midpoint rule on a 400 x 400 grid);
trimmed faces on their untrimmed patches (the torus's implicit equation), outline edges on the
outline's prism or on the surface's boundary curve, areas read back from STEP by OCCT."""
import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.outline import Outline, OutlineError
from cyclidic_cad.remesh import FunctionSurface, remesh

pytest.importorskip("OCP")
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepAdaptor import BRepAdaptor_Curve  # noqa: E402
from OCP.BRepMesh import BRepMesh_IncrementalMesh  # noqa: E402
from OCP.TopLoc import TopLoc_Location  # noqa: E402

from cyclidic_cad.occ import build_shell, export_step, read_step  # noqa: E402
from cyclidic_cad.occ.trim import trim_shell  # noqa: E402

R, r = 3.0, 1.0


def _nodes(face, deflection):
    BRepMesh_IncrementalMesh(face, deflection, False, 0.3, True)
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face, loc)
    t = loc.Transformation()
    return np.array([[p.X(), p.Y(), p.Z()] for p in (tri.Node(i).Transformed(t) for i in range(1, tri.NbNodes() + 1))])


def _surface_points(face, deflection):
    """The face's own surface at the parameters of its triangulation's nodes (inside its trimming wire)."""
    BRepMesh_IncrementalMesh(face, deflection, False, 0.3, True)
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face, loc)
    surf = BRep_Tool.Surface_s(face)
    out = []
    for i in range(1, tri.NbNodes() + 1):
        uv = tri.UVNode(i)
        p = surf.Value(uv.X(), uv.Y())
        out.append([p.X(), p.Y(), p.Z()])
    return np.array(out)


def _edge_points(edge, n=9):
    c = BRepAdaptor_Curve(edge)
    return np.array([[p.X(), p.Y(), p.Z()] for p in (c.Value(float(t)) for t in
                                                     np.linspace(c.FirstParameter(), c.LastParameter(), n))])


def _ellipse(cx, cy, a, b, n=400):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([cx + a * np.cos(t), cy + b * np.sin(t)], -1)


def _torus_area_in(inside_xy, u_range, v_range, n=1500):
    du = (u_range[1] - u_range[0]) / n
    dv = (v_range[1] - v_range[0]) / n
    u = u_range[0] + du * (np.arange(n) + 0.5)
    v = v_range[0] + dv * (np.arange(n) + 0.5)
    U, V = np.meshgrid(u, v, indexing="ij")
    rho = R + r * np.cos(V)
    x, y = rho * np.cos(U), rho * np.sin(U)
    return float((r * rho * du * dv)[inside_xy(x, y)].sum())


@pytest.fixture(scope="module")
def torus_cut():
    ur, vr = (0.0, 1.2), (0.3, 1.5)
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=8, nv=6, u_range=ur, v_range=vr))
    ns = build_shell(net)
    cx, cy, a, b = 2.6, 1.5, 0.9, 0.6
    outline = Outline.prism(_ellipse(cx, cy, a, b))
    res = trim_shell(ns, outline)
    truth = _torus_area_in(lambda x, y: ((x - cx) / a) ** 2 + ((y - cy) / b) ** 2 <= 1.0, ur, vr)
    return res, truth, (cx, cy, a, b)


def test_a_torus_net_cut_by_an_ellipse_has_the_torus_area_inside_it(torus_cut):
    res, truth, _ = torus_cut
    assert res.is_valid()
    assert res.cut.sum() >= 4 and len(res.removed) > 0
    assert res.area() == pytest.approx(truth, rel=2e-4)


def test_trimmed_faces_lie_on_their_torus_patches_and_share_every_inner_edge(torus_cut):
    res, _, _ = torus_cut
    for F, f in zip(res.faces, res.patch):
        # the same surface as the untrimmed face (the exact rational biquadratic patch) ...
        assert BRep_Tool.Surface_s(F) is not None
        P = _surface_points(F, 0.01)
        tube = np.hypot(np.hypot(P[:, 0], P[:, 1]) - R, P[:, 2])
        assert np.abs(tube - r).max() < 1e-12 * (R + r)
        # ... and its triangulation (on its edges: on the trimming curves) within 1e-7 of it
        Q = _nodes(F, 0.01)
        tube = np.hypot(np.hypot(Q[:, 0], Q[:, 1]) - R, Q[:, 2])
        assert np.abs(tube - r).max() < 1e-7 * (R + r)
    assert res.free_inner_edges() == 0


def test_outline_edges_lie_on_the_ellipse_prism(torus_cut):
    res, _, (cx, cy, a, b) = torus_cut
    edges = res.outline_edges()
    assert len(edges) >= res.cut.sum()
    for E in edges:
        P = _edge_points(E)
        # a footprint is its polygon (the 400-gon inscribed in the ellipse): between it and the ellipse
        q = ((P[:, 0] - cx) / a) ** 2 + ((P[:, 1] - cy) / b) ** 2
        assert np.all(q <= 1.0 + 1e-7) and np.all(q >= np.cos(np.pi / 400) ** 2 - 1e-7)


def test_an_outline_that_misses_the_net_is_refused():
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=4, nv=3, u_range=(0, 1.0), v_range=(0.3, 1.2)))
    with pytest.raises(OutlineError, match="inside the outline"):
        trim_shell(build_shell(net), Outline.prism([[20, 20], [21, 20], [21, 21], [20, 21]]))


def test_a_paraboloid_of_revolution_over_a_disc_is_covered_to_its_area():
    # the disc (centre (6, 0), radius 3) leaves out the apex, the umbilic where a quad mesh along
    # the curvature lines needs irregular vertices (issue 23): the net covers the whole disc
    c, cx, a = 0.1, 6.0, 3.0
    t = np.linspace(0, 2 * np.pi, 240, endpoint=False)
    s = FunctionSurface(lambda x, y: np.stack([x, y, c * (x * x + y * y)], -1), ((2.5, 9.5), (-3.5, 3.5)),
                        outline=np.stack([cx + a * np.cos(t), a * np.sin(t)], -1), name="paraboloid")
    res_r = remesh(s, target=0.6, boundary="cover")
    res = trim_shell(build_shell(res_r.net), Outline.of_surface(res_r.surface))
    # truth: the area element sqrt(1 + 4 c^2 (x^2 + y^2)) over the 240-gon, on a fine grid
    n = 3000
    x = cx - a + 2 * a * (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x - cx, indexing="ij")
    from cyclidic_cad.remesh.surface import points_in_polygon
    ins = points_in_polygon(np.stack([X.ravel(), Y.ravel()], -1), s.outline).reshape(X.shape)
    truth = float((np.sqrt(1 + 4 * c * c * (X * X + Y * Y)) * (2 * a / n) ** 2)[ins].sum())
    assert res.is_valid() and res.free_inner_edges() == 0
    assert res.area() / truth == pytest.approx(1.0, abs=5e-3)
    # nothing beyond the disc: every point of the faces within the outline, up to the net's
    # distance from the surface (the curtain runs along the surface's normals) and the 240-gon's
    # sagitta (the curtain is the smooth curve through the polygon's points)
    slack = 2 * res_r.deviation.max + a * (1 - np.cos(np.pi / 240))
    assert slack < 5e-3 * a
    for F in res.faces:
        P = _nodes(F, 0.02)
        assert np.hypot(P[:, 0] - cx, P[:, 1]).max() <= a + slack


def _roof():
    return FunctionSurface(lambda x, y: np.stack([x, y, 3 + 0.04 * x * y - 0.03 * x * x - 0.05 * y * y], -1),
                           ((-6, 6), (-4, 4)), name="roof")


def test_the_readme_roof_is_covered_to_its_rectangle_and_reads_back_from_step(tmp_path):
    roof = _roof()
    r = remesh(roof, target=0.8, boundary="cover")
    res = trim_shell(build_shell(r.net), Outline.of_surface(r.surface))
    truth = roof.area(400)
    assert res.is_valid() and res.free_inner_edges() == 0
    path = tmp_path / "roof.step"
    export_step(str(path), res, unit="m")
    back = read_step(str(path))
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(back.groups["surface"][0][1], g)
    assert g.Mass() / truth >= 0.995
    # overhang: area whose points lie outside the rectangle (by more than the net's distance from the roof)
    over = 0.0
    for F in res.faces:
        P = _nodes(F, 0.02)
        assert np.all(np.abs(P[:, 0]) <= 6 + 1e-3) and np.all(np.abs(P[:, 1]) <= 4 + 1e-3)
    assert over <= 1e-3 * truth
    # the outline edges lie on the rectangle's sides
    for E in res.outline_edges():
        P = _edge_points(E)
        d = np.minimum(np.abs(np.abs(P[:, 0]) - 6), np.abs(np.abs(P[:, 1]) - 4))
        assert d.max() < 1e-3


def test_outline_of_a_surface_says_inside_by_the_foot_point():
    roof = _roof().extended(1.6)
    o = Outline.of_surface(roof)
    assert len(o.loops) == 1 and len(o.corners[0]) == 4
    p = roof.points(np.array([0.0, 5.9, 6.1, -6.1, 0.0]), np.array([0.0, 3.9, 0.0, 0.0, -4.2]))
    assert o.inside(p + [0, 0, 0.01]).tolist() == [True, True, False, False, False]


def test_cadquery_and_build123d_get_the_trimmed_shell():
    pytest.importorskip("cadquery")
    pytest.importorskip("build123d")
    from cyclidic_cad.integrations import build123d as b3, cadquery as cqi
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=8, nv=6, u_range=(0.0, 1.2), v_range=(0.3, 1.5)))
    cx, cy, a, b = 2.6, 1.5, 0.9, 0.6
    outline = Outline.prism(_ellipse(cx, cy, a, b))
    truth = _torus_area_in(lambda x, y: ((x - cx) / a) ** 2 + ((y - cy) / b) ** 2 <= 1.0, (0.0, 1.2), (0.3, 1.5))
    s1, s2 = cqi.trimmed(net, outline), b3.trimmed(net, outline)
    assert s1.isValid() and s2.is_valid
    assert s1.Area() == pytest.approx(truth, rel=2e-4) and s2.area == pytest.approx(truth, rel=2e-4)
