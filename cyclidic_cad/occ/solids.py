"""OpenCascade solids of a fabrication model (panels, beams, curved members, nodes).

The geometry comes from :mod:`cyclidic_cad.fabrication` (pure numpy); this module only builds
B-reps from its kernel-neutral descriptions:

* planar solids (panels, beams) directly with ``BRep_Builder``: one vertex per corner, one
  straight edge per pair of corners shared by its two faces, one ``Geom_Plane`` per face (the
  exact plane of the description, outward), wires oriented counter-clockwise about it — no
  sewing, no healing;
* curved members face by face on the exact surfaces of their description (meridian planes at
  the ends; the rectangle's sides swept about the circle's axis: cones, cylinders or planes),
  with circle and line edges;
* nodes as ``BRepPrimAPI_MakeCylinder``.

:func:`fabrication_groups` gives the ``panels``, ``beams``, ``members`` and ``nodes`` groups of an
:class:`~cyclidic_cad.occ.export.Model` (stable names, colours, layers) for
:func:`~cyclidic_cad.occ.step.export_step`.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> from cyclidic_cad.occ.solids import planar_solid, is_valid
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 2), v_range=(0, 2)))
>>> fm = fabricate(net, FabricationSpec(counts=2))
>>> all(is_valid(planar_solid(fm.beams, i)) for i in range(5))
True
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.BRepLib import BRepLib_MakeEdge
from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakePrism
from OCP.Geom import Geom_Circle, Geom_ConicalSurface, Geom_CylindricalSurface, Geom_Line, Geom_Plane
from OCP.Geom2d import Geom2d_Line
from OCP.GeomAbs import (GeomAbs_BezierSurface, GeomAbs_BSplineSurface, GeomAbs_Cone, GeomAbs_Cylinder,
                         GeomAbs_Plane, GeomAbs_Sphere, GeomAbs_SurfaceOfRevolution, GeomAbs_Torus)
from OCP.gp import gp_Ax2, gp_Ax3, gp_Dir, gp_Dir2d, gp_Pnt, gp_Pnt2d, gp_Vec
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_FACE, TopAbs_FORWARD, TopAbs_REVERSED
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Shell, TopoDS_Solid, TopoDS_Vertex, TopoDS_Wire

from ..fabrication.model import COLORS, FabricationModel
from ..fabrication.solids import MemberSet, NodeSet, PlanarSolids, loop_edges
from .export import Group, Model

__all__ = ["planar_solid", "planar_solids", "member_solid", "member_solids", "node_solid", "node_solids",
           "fabrication_groups", "fabrication_model", "export_fabrication_step", "is_valid", "volume", "face_types",
           "SURFACE_TYPES"]

SURFACE_TYPES = {GeomAbs_Plane: "plane", GeomAbs_Cylinder: "cylinder", GeomAbs_Cone: "cone",
                 GeomAbs_Sphere: "sphere", GeomAbs_Torus: "torus", GeomAbs_BezierSurface: "bezier",
                 GeomAbs_BSplineSurface: "bspline", GeomAbs_SurfaceOfRevolution: "revolution"}


def _tolerance(points) -> float:
    """Edge/vertex tolerance for a solid: 1e-9 of its size (at least OCCT's 1e-7 confusion)."""
    return max(1e-7, 1e-9 * float(np.ptp(points, axis=0).max()))


def _topology(faces):
    """Edges ``[(a, b)]`` (a < b) of a face-loop topology and, per face, ``[(edge, forward)]``."""
    return loop_edges(faces)


def _planar(V, faces, planes, tol) -> TopoDS_Solid:
    edges_ab, loops = _topology(faces)
    B = BRep_Builder()
    pts = [gp_Pnt(x, y, z) for x, y, z in V.tolist()]
    verts = []
    for p in pts:
        vx = TopoDS_Vertex()
        B.MakeVertex(vx, p, tol)
        verts.append(vx)
    edges = [BRepLib_MakeEdge(verts[a], verts[b]).Edge() for a, b in edges_ab]
    redges = [E.Reversed() for E in edges]
    shell = TopoDS_Shell()
    B.MakeShell(shell)
    add, make_wire, make_face = B.Add, B.MakeWire, B.MakeFace
    for parts, (nx, ny, nz, dd) in zip(loops, planes.tolist()):
        W = TopoDS_Wire()
        make_wire(W)
        for e, forward in parts:
            add(W, edges[e] if forward else redges[e])
        W.Closed(True)
        F = TopoDS_Face()
        make_face(F, Geom_Plane(nx, ny, nz, -dd), tol)
        add(F, W)
        add(shell, F)
    shell.Closed(True)
    S = TopoDS_Solid()
    B.MakeSolid(S)
    B.Add(S, shell)
    return S


def planar_solid(solids: PlanarSolids, i: int) -> TopoDS_Solid:
    """Solid ``i`` of a :class:`PlanarSolids` (panels or beams)."""
    V = solids.vertices[i]
    return _planar(V, solids.faces, solids.planes[i], _tolerance(V))


def planar_solids(solids: PlanarSolids) -> list:
    """All solids of a :class:`PlanarSolids`."""
    if solids is None:
        return []
    tol = _tolerance(solids.vertices.reshape(-1, 3)) if len(solids) else 1e-7
    return [_planar(solids.vertices[i], solids.faces, solids.planes[i], tol) for i in range(len(solids))]


def _rotate(x, C, A, ang):
    r = x - C
    c, s = np.cos(ang), np.sin(ang)
    return C + c * r + s * np.cross(A, r) + (1 - c) * np.dot(A, r) * A


def _line_edge(B, p, q, vp, vq, tol):
    d = q - p
    L = float(np.linalg.norm(d))
    E = TopoDS_Edge()
    B.MakeEdge(E, Geom_Line(gp_Pnt(*p.tolist()), gp_Dir(*(d / L).tolist())), tol)
    B.Add(E, vp.Oriented(TopAbs_FORWARD))
    B.Add(E, vq.Oriented(TopAbs_REVERSED))
    B.Range(E, 0.0, L)
    return E


def _vertex(B, p, tol):
    v = TopoDS_Vertex()
    B.MakeVertex(v, gp_Pnt(*p.tolist()), tol)
    return v


def _wire(B, parts):
    W = TopoDS_Wire()
    B.MakeWire(W)
    for E, forward in parts:
        B.Add(W, E if forward else E.Reversed())
    W.Closed(True)
    return W


def _outward(F, surf, u, v, out):
    """Reverse face ``F`` unless the normal of ``surf`` at ``(u, v)`` points along ``out``."""
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    surf.D1(u, v, p, du, dv)
    n = du.Crossed(dv)
    if n.X() * out[0] + n.Y() * out[1] + n.Z() * out[2] < 0:
        F.Reverse()
    return F


def member_solid(members: MemberSet, i: int):
    """Member ``i``: its rectangular profile swept about its circle's axis, built face by face on
    exact surfaces (two meridian planes; for the four revolved segments ``Geom_ConicalSurface``,
    ``Geom_CylindricalSurface`` or ``Geom_Plane`` as :attr:`MemberSet.surfaces` says), with
    circle and line edges and their exact parameter curves.  (``BRepPrimAPI_MakeRevol`` is not
    used: it silently turns slightly conical faces into cylinders.)  A straight boundary arc
    gives a prism."""
    P = members.profile[i]
    tol = _tolerance(P)
    if members.angle[i] == 0.0:
        poly = BRepBuilderAPI_MakePolygon()
        for x, y, z in P.tolist():
            poly.Add(gp_Pnt(x, y, z))
        poly.Close()
        face = BRepBuilderAPI_MakeFace(poly.Wire(), True).Face()
        return BRepPrimAPI_MakePrism(face, gp_Vec(*members.extrusion[i].tolist())).Shape()
    C, A, th = members.axis_point[i], members.axis_dir[i], float(members.angle[i])
    Q = np.array([_rotate(p, C, A, th) for p in P])
    rel = P - C
    z = rel @ A
    radial = rel - np.outer(z, A)
    r = np.linalg.norm(radial, axis=1)
    X = radial[0] / r[0]
    gA, gX = gp_Dir(*A.tolist()), gp_Dir(*X.tolist())
    B = BRep_Builder()
    vP = [_vertex(B, p, tol) for p in P]
    vQ = [_vertex(B, q, tol) for q in Q]
    start = [_line_edge(B, P[j], P[(j + 1) % 4], vP[j], vP[(j + 1) % 4], tol) for j in range(4)]
    end = [_line_edge(B, Q[j], Q[(j + 1) % 4], vQ[j], vQ[(j + 1) % 4], tol) for j in range(4)]
    arcs = []
    for k in range(4):
        c = C + z[k] * A
        E = TopoDS_Edge()
        circ = Geom_Circle(gp_Ax2(gp_Pnt(*c.tolist()), gA, gX), float(r[k]))
        B.MakeEdge(E, circ, tol)
        B.Add(E, vP[k].Oriented(TopAbs_FORWARD))
        B.Add(E, vQ[k].Oriented(TopAbs_REVERSED))
        B.Range(E, 0.0, th)
        arcs.append(E)
    centroid = P.mean(axis=0)
    shell = TopoDS_Shell()
    B.MakeShell(shell)
    # end (meridian) planes
    m0 = np.cross(A, X)
    for loop, edges, out in ((P, start, -m0), (Q, end, _rotate(C + m0, C, A, th) - C)):
        nrm = np.cross(loop[1] - loop[0], loop[2] - loop[1])
        F = TopoDS_Face()
        B.MakeFace(F, Geom_Plane(gp_Pnt(*loop[0].tolist()), gp_Dir(*nrm.tolist())), tol)
        B.Add(F, _wire(B, [(e, True) for e in edges]))
        if nrm @ out < 0:
            F.Reverse()
        B.Add(shell, F)
    # revolved faces
    for j in range(4):
        k = (j + 1) % 4
        dz, dr = z[k] - z[j], r[k] - r[j]
        ln = np.hypot(dz, dr)
        loc = gp_Pnt(*(C + z[j] * A).tolist())
        ax3 = gp_Ax3(loc, gA, gX)
        mid = 0.5 * (P[j] + P[k])
        out = _rotate(mid, C, A, 0.5 * th) - _rotate(centroid, C, A, 0.5 * th)
        F = TopoDS_Face()
        if abs(dz) <= members_eps(members) * ln:  # plane perpendicular to the axis
            surf = Geom_Plane(ax3)
            B.MakeFace(F, surf, tol)
            a, b = (j, k) if r[j] < r[k] else (k, j)
            W = _wire(B, [(start[j], a == j), (arcs[b], True), (end[j], a != j), (arcs[a], False)])
            B.Add(F, W)
            uv = (0.5 * (r[j] + r[k]) * np.cos(0.5 * th), 0.5 * (r[j] + r[k]) * np.sin(0.5 * th))
        else:
            if abs(dr) <= members_eps(members) * ln:
                surf = Geom_CylindricalSurface(ax3, float(r[j]))
                v1 = dz
            else:
                alpha = float(np.arctan(dr / dz))
                surf = Geom_ConicalSurface(ax3, alpha, float(r[j]))
                v1 = dz / np.cos(alpha)
            B.MakeFace(F, surf, tol)
            sg = 1.0 if v1 > 0 else -1.0
            a, b = (j, k) if v1 > 0 else (k, j)
            va, vb = min(0.0, v1), max(0.0, v1)
            W = _wire(B, [(arcs[a], True), (end[j], a == j), (arcs[b], False), (start[j], a != j)])
            B.Add(F, W)
            for E, u0 in ((start[j], 0.0), (end[j], th)):
                B.UpdateEdge(E, Geom2d_Line(gp_Pnt2d(u0, 0.0), gp_Dir2d(0.0, sg)), F, tol)
            for E, v in ((arcs[j], 0.0), (arcs[k], v1)):
                B.UpdateEdge(E, Geom2d_Line(gp_Pnt2d(0.0, v), gp_Dir2d(1.0, 0.0)), F, tol)
            for E, lo, hi in ((start[j], 0.0, ln), (end[j], 0.0, ln), (arcs[j], 0.0, th), (arcs[k], 0.0, th)):
                B.Range(E, F, lo, hi)
            uv = (0.5 * th, 0.5 * (va + vb))
        _outward(F, surf, uv[0], uv[1], out)
        B.Add(shell, F)
    shell.Closed(True)
    S = TopoDS_Solid()
    B.MakeSolid(S)
    B.Add(S, shell)
    return S


def members_eps(members: MemberSet) -> float:
    """The relative tolerance that decided plane / cylinder / cone in :attr:`MemberSet.surfaces`."""
    return float(getattr(members, "eps", 1e-9))


def member_solids(members: MemberSet | None) -> list:
    return [] if members is None else [member_solid(members, i) for i in range(len(members))]


def node_solid(nodes: NodeSet, i: int):
    ax = gp_Ax2(gp_Pnt(*nodes.base[i].tolist()), gp_Dir(*nodes.axis[i].tolist()))
    h = nodes.height if np.ndim(nodes.height) == 0 else nodes.height[i]
    return BRepPrimAPI_MakeCylinder(ax, nodes.radius, float(h)).Shape()


def node_solids(nodes: NodeSet | None) -> list:
    return [] if nodes is None else [node_solid(nodes, i) for i in range(len(nodes))]


# ---------------------------------------------------------------------- checks
def is_valid(shape) -> bool:
    """``BRepCheck_Analyzer`` verdict."""
    return bool(BRepCheck_Analyzer(shape).IsValid())


def volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return float(props.Mass())


def face_types(shape) -> list:
    """Surface type names of the faces of ``shape`` as OCCT sees them (``BRepAdaptor_Surface``)."""
    out = []
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        t = BRepAdaptor_Surface(TopoDS.Face_s(ex.Current())).GetType()
        out.append(SURFACE_TYPES.get(t, str(t)))
        ex.Next()
    return out


# ---------------------------------------------------------------------- groups and STEP
def fabrication_groups(model: FabricationModel, colors: dict | None = None, layers: dict | None = None,
                       occ_shapes: bool = True) -> list:
    """The ``panels``, ``beams``, ``members`` and ``nodes`` groups (those the model has) with
    their stable names, colours and layers.  The groups carry their kernel-neutral descriptions (``Group.description``: STEP writes them from it);
    ``occ_shapes=False`` leaves their OCCT solids unbuilt until ``Group.solids()``."""
    colors = {**COLORS, **(colors or {})}
    layers = layers or {}
    groups = []
    for name, obj, build in (("panels", model.panels, planar_solids), ("beams", model.beams, planar_solids),
                             ("members", model.members, member_solids), ("nodes", model.nodes, node_solids)):
        if obj is None or not len(obj):
            continue
        described = obj
        shapes = build(obj) if occ_shapes else None
        groups.append(Group(name, shapes, color=colors[name], layer=layers.get(name, name), names=list(obj.names),
                            description=described))
    return groups


def fabrication_model(model: FabricationModel, name: str = "fabrication", surface=None, colors=None,
                      layers=None, occ_shapes: bool = True) -> Model:
    """An :class:`~cyclidic_cad.occ.export.Model` with the fabrication groups (after the
    surface groups of a :class:`~cyclidic_cad.occ.shells.NetShape` if given): what
    :func:`~cyclidic_cad.occ.step.export_step` writes and what
    ``cyclidic_cad.integrations.cadquery.assembly`` / ``...build123d.compound`` turn into a
    cadquery assembly / build123d compound tree."""
    groups = (list(surface.groups()) if surface is not None else []) + fabrication_groups(model, colors, layers,
                                                                                          occ_shapes)
    return Model(name, groups)


def export_fabrication_step(path, model: FabricationModel, name: str = "fabrication", surface=None,
                            unit: str = "m", **kw) -> str:
    """Write the fabrication model (optionally with the surface groups of a
    :class:`~cyclidic_cad.occ.shells.NetShape`) to STEP: product tree ``name`` -> groups
    ``panels``, ``beams``, ``members``, ``nodes`` -> one named, coloured part per solid, each
    group on its own layer."""
    from .step import export_step
    return export_step(path, fabrication_model(model, name, surface, occ_shapes=False), unit=unit, **kw)
