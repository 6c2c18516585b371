"""Shells built directly: shared edges and vertices, exact pcurves, creases, closed solids."""
import numpy as np
import pytest
from OCP.BRep import BRep_Tool
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_G1
from OCP.GProp import GProp_GProps
from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_VERTEX
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_IndexedMapOfShape

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.occ import build_shell
from cyclidic_cad.occ.faces import surface_nurbs

from . import nets

NETS = {
    "creased_random": nets.creased_random,
    "two_creases_random": nets.two_creases_random,
    "inverted_torus": nets.inverted_torus,
    "inverted_random": nets.inverted_random,
    "closed_torus": nets.closed_torus,
    "split": nets.split_net,
    "lens": lambda: nets.lens()[0],
    "cylinder": lambda: CyclidicNet.natural(primitives.cylinder(radius=1.5, height=2.0, nu=8, nv=3)),
    "band": lambda: CyclidicNet.natural(primitives.torus(R=3, r=1, nu=12, nv=4, v_range=(0.3, 2.0))),
}


@pytest.fixture(scope="module", params=sorted(NETS))
def built(request):
    net = NETS[request.param]()
    return request.param, net, build_shell(net)


def count(shape, kind):
    m = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, kind, m)
    return m.Size()


def test_valid_and_topology_shared(built):
    name, net, res = built
    mesh = net.mesh
    assert BRepCheck_Analyzer(res.shape).IsValid()
    assert count(res.shape, TopAbs_FACE) == mesh.n_faces
    # one edge per mesh edge, one vertex per mesh vertex: nothing duplicated, nothing sewn
    assert count(res.shape, TopAbs_EDGE) == mesh.n_edges
    assert count(res.shape, TopAbs_VERTEX) == mesh.n_vertices
    anc = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(res.shape, TopAbs_EDGE, TopAbs_FACE, anc)
    ef = mesh.edge_faces
    for e, E in enumerate(res.edges_by_mesh_edge):
        faces = anc.FindFromKey(E)
        assert faces.Size() == int(np.sum(ef[e] >= 0))
        for f in ef[e][ef[e] >= 0]:
            assert any(F.IsSame(res.faces[f]) for F in faces)


def test_tolerances_at_modelling_precision(built):
    name, net, res = built
    limit = 1e-7 * net.mesh.scale
    for kind, tol in ((TopAbs_EDGE, BRep_Tool.Tolerance_s), (TopAbs_VERTEX, BRep_Tool.Tolerance_s)):
        ex = TopExp_Explorer(res.shape, kind)
        while ex.More():
            s = TopoDS.Edge_s(ex.Current()) if kind == TopAbs_EDGE else TopoDS.Vertex_s(ex.Current())
            assert tol(s) <= limit
            ex.Next()
    # 3D arc and both faces' pcurves give the same points (exact Möbius reparametrisation)
    assert res.max_edge_deviation(samples=9) < 1e-12 * net.mesh.scale


def test_vertices_are_the_mesh_vertices(built):
    name, net, res = built
    for v, V in enumerate(res.vertices):
        p = BRep_Tool.Pnt_s(V)
        assert np.allclose([p.X(), p.Y(), p.Z()], net.mesh.vertices[v], rtol=0, atol=1e-14 * net.mesh.scale)


def test_faces_are_the_core_patches(built):
    name, net, res = built
    ps = net.patches
    for i, F in enumerate(res.faces):
        s = BRep_Tool.Surface_s(F)
        ns, core = surface_nurbs(s), ps.nurbs(i)
        assert (s.UDegree(), s.VDegree()) == (2, 2)
        np.testing.assert_array_equal(ns.points, core.points)
        np.testing.assert_array_equal(ns.weights, core.weights)
        np.testing.assert_array_equal(ns.u_mults, core.u_mults)
        np.testing.assert_array_equal(ns.v_knots, core.v_knots)
    # and OCCT evaluates them as the core does (knots, parametrisation)
    t = np.linspace(0, 1, 5)
    P = ps.evaluate(t, t)
    for i in range(0, len(res.faces), max(1, len(res.faces) // 7)):
        s = BRep_Tool.Surface_s(res.faces[i])
        Q = np.array([[[s.Value(a, b).X(), s.Value(a, b).Y(), s.Value(a, b).Z()] for b in t] for a in t])
        assert np.abs(Q - P[i]).max() < 1e-13 * net.mesh.scale


def test_edge_continuity_and_creases(built):
    name, net, res = built
    mesh = net.mesh
    ef = mesh.edge_faces
    for e in mesh.interior_edges:
        E = res.edges_by_mesh_edge[e]
        c = BRep_Tool.Continuity_s(E, res.faces[ef[e, 0]], res.faces[ef[e, 1]])
        assert c == (GeomAbs_C0 if net.crease_of_edge[e] >= 0 else GeomAbs_G1)
    for e in mesh.boundary_edges:
        assert not BRep_Tool.HasContinuity_s(res.edges_by_mesh_edge[e])
    # crease edges reported with their polyline and the angle measured on the OCCT faces
    assert [c.polyline for c in res.crease_edges] == net.crease_of_edge[net.crease_edges].tolist()
    for c, e in zip(res.crease_edges, res.crease_mesh_edges):
        assert c.edge.IsSame(res.edges_by_mesh_edge[e])
        assert abs(c.angle - net.creases[c.polyline].angle) < 1e-9
    smooth = [e for e in mesh.interior_edges if net.crease_of_edge[e] < 0]
    if smooth:
        assert np.abs(res.measured_angles(smooth)).max() < 1e-9


def test_closed_nets_are_solids_with_the_exact_volume():
    cases = [(nets.closed_torus(), 2 * np.pi ** 2 * nets.R * nets.r ** 2), nets.lens()]
    for net, volume in cases:
        res = build_shell(net)
        assert res.shape.ShapeType().name == "TopAbs_SOLID"
        assert BRepCheck_Analyzer(res.shape).IsValid()
        fb = ShapeAnalysis_FreeBounds(res.shell)
        assert count(fb.GetClosedWires(), TopAbs_EDGE) == 0 and count(fb.GetOpenWires(), TopAbs_EDGE) == 0
        g = GProp_GProps()
        BRepGProp.VolumeProperties_s(res.shape, g, 1e-12)
        assert abs(g.Mass() - volume) < 1e-9 * volume  # positive: outward normals


def test_inside_out_torus_is_reversed_to_a_positive_solid():
    from cyclidic_cad import CyclidicNet, QuadMesh
    mesh = nets.closed_torus().mesh
    flipped = CyclidicNet.natural(QuadMesh(mesh.vertices, mesh.faces[:, ::-1]))  # patch normals point inwards
    res = build_shell(flipped)
    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(res.shape, g)
    assert res.reversed and not build_shell(nets.closed_torus()).reversed
    assert abs(g.Mass() - 2 * np.pi ** 2 * nets.R * nets.r ** 2) < 1e-9 * g.Mass()


def test_moebius_speeds_are_used():
    res = build_shell(nets.inverted_torus())
    inner = res.net.mesh.interior_edges
    assert np.abs(res.edge_rho[inner] - 1).max() > 1e-2  # the shared arcs really run at different speeds
    assert res.max_edge_deviation() < 1e-12 * res.net.mesh.scale


def test_split_patches_stay_exact_multispan_faces():
    net = nets.split_net()
    assert np.any(net.patches.spans != 1)
    res = build_shell(net)
    for i in np.nonzero(np.any(net.patches.spans != 1, axis=1))[0]:
        s = BRep_Tool.Surface_s(res.faces[i])
        assert (s.NbUKnots() - 1, s.NbVKnots() - 1) == tuple(net.patches.spans[i])
        assert min(s.Weight(a + 1, b + 1) for a in range(s.NbUPoles()) for b in range(s.NbVPoles())) > 0
    # arcs of 180 degrees or more become exact multi-span curves with positive weights
    assert np.degrees(net.arc_angles()).max() > 180
    for E in res.edges_by_mesh_edge:
        c = BRep_Tool.Curve_s(E, 0.0, 1.0)
        assert min(c.Weight(a + 1) for a in range(c.NbPoles())) > 0


def test_solid_needs_a_closed_mesh():
    with pytest.raises(ValueError, match="closed"):
        build_shell(nets.creased_random(), solid=True)


@pytest.mark.parametrize("kind", ["torus", "cylinder", "sphere", "cone"])
def test_occt_surfaces_lie_on_the_primitive(kind):
    R0, r0 = 3.0, 1.0
    if kind == "torus":
        mesh = primitives.torus(R=R0, r=r0, nu=10, nv=8)
        dist = lambda p: np.abs(np.hypot(np.hypot(p[:, 0], p[:, 1]) - R0, p[:, 2]) - r0)  # noqa: E731
    elif kind == "cylinder":
        mesh = primitives.cylinder(radius=1.5, height=2.0, nu=8, nv=3)
        dist = lambda p: np.abs(np.hypot(p[:, 0], p[:, 1]) - 1.5)  # noqa: E731
    elif kind == "sphere":
        mesh = primitives.sphere(radius=2.0, nu=8, nv=4)
        dist = lambda p: np.abs(np.linalg.norm(p, axis=1) - 2.0)  # noqa: E731
    else:
        mesh = primitives.cone(r0=1.0, r1=0.5, height=1.0, nu=8, nv=3)
        dist = lambda p: np.abs(np.hypot(p[:, 0], p[:, 1]) - (1.0 - 0.5 * p[:, 2]))  # noqa: E731
    res = build_shell(CyclidicNet.natural(mesh))
    assert res.is_valid()
    t = np.linspace(0, 1, 7)
    pts = []
    for F in res.faces:
        s = BRep_Tool.Surface_s(F)
        pts += [[s.Value(a, b).X(), s.Value(a, b).Y(), s.Value(a, b).Z()] for a in t for b in t]
    assert dist(np.asarray(pts)).max() < 1e-13 * mesh.scale


@pytest.mark.parametrize("make", [nets.two_creases_random, nets.inverted_random, lambda: nets.lens()[0]])
def test_recorded_continuity_agrees_with_occts_own_analysis(make):
    """BRepLib::EncodeRegularity (OCCT's sampling of the normals) on a shell built without
    recorded continuity finds exactly the crease edges C0 and the others at least G1."""
    from OCP.BRepLib import BRepLib
    net = make()
    res = build_shell(net, continuity=False)
    assert not any(BRep_Tool.HasContinuity_s(E) for E in res.edges_by_mesh_edge)
    BRepLib.EncodeRegularity_s(res.shape, 1e-9)
    ef = net.mesh.edge_faces
    for e in net.mesh.interior_edges:
        c = BRep_Tool.Continuity_s(res.edges_by_mesh_edge[e], res.faces[ef[e, 0]], res.faces[ef[e, 1]])
        assert (c == GeomAbs_C0) == (net.crease_of_edge[e] >= 0)


def test_selected_shapes_map_back_to_the_mesh():
    res = build_shell(nets.creased_random())
    for e in (0, 7, len(res.edges_by_mesh_edge) - 1):
        assert res.mesh_edge_of(res.edges_by_mesh_edge[e].Reversed()) == e
    assert res.face_index_of(res.faces[5]) == 5
    for c, e in zip(res.crease_edges, res.crease_mesh_edges):
        assert res.mesh_edge_of(c.edge) == e
    with pytest.raises(KeyError):
        res.mesh_edge_of(build_shell(nets.creased_random()).edges_by_mesh_edge[0])
