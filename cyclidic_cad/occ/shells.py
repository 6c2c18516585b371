"""Shells with shared topology: one ``TopoDS_Face`` per net face, one ``TopoDS_Edge`` per mesh
edge, one ``TopoDS_Vertex`` per mesh vertex — built directly, never sewn.

Every mesh edge gets one exact 3D arc (the boundary row of the face that runs it in the edge's
direction, its *primary* face) and one pcurve per face on it: on the primary face the straight
iso-line at unit speed, on the other face the iso-line at the exact Möbius speed given by
:meth:`PatchSet.shared_edge_ratio` (a degree-1 rational 2D B-spline) — so both faces share the
edge, and 3D curve and pcurves agree to rounding, at modelling tolerance.  Crease edges carry
``C0`` continuity between their faces, the other interior edges ``G1``.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.occ import build_shell
>>> res = build_shell(CyclidicNet.natural(primitives.torus(nu=8, nv=6)))
>>> res.shape.ShapeType().name, res.is_valid()
('TopAbs_SOLID', True)
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_G1
from OCP.gp import gp_Pnt, gp_Vec
from OCP.Precision import Precision
from OCP.TopAbs import TopAbs_FORWARD, TopAbs_REVERSED
from OCP.TopoDS import (TopoDS_Compound, TopoDS_Edge, TopoDS_Face, TopoDS_Shell, TopoDS_Solid,
                        TopoDS_Vertex, TopoDS_Wire)

from ..net import CyclidicNet
from ..patches import PatchSet
from .faces import arc_curves, patch_surfaces, side_pcurve

__all__ = ["build_shell", "NetShape", "CreaseEdge", "model_tolerance", "to_netshape"]

# rho this close to 1 is 1 (it is computed from weights that agree to rounding)
_RHO_IS_ONE = 8 * np.finfo(float).eps


class CreaseEdge(NamedTuple):
    """A crease edge of the shell: the shared ``TopoDS_Edge``, the index of its crease polyline
    (``net.creases[polyline]``) and the crease angle measured on the OCCT faces (radians, signed
    as in :mod:`cyclidic_cad.frames`: positive = ridge)."""

    edge: TopoDS_Edge
    polyline: int
    angle: float


def model_tolerance(scale: float) -> float:
    """Edge/vertex tolerance for a model of size ``scale``: OCCT's ``Precision::Confusion()``
    (1e-7), or ``1e-7 * scale`` for models smaller than one unit."""
    return float(Precision.Confusion_s() * min(1.0, scale))


def edge_dihedral_angles(E, FX, FY, samples) -> np.ndarray:
    """``(len(samples),)``: signed angle between the normals of faces ``FX`` and ``FY`` along
    their shared edge ``E`` (parameter range ``[0, 1]``), measured on the OCCT geometry: each
    face's surface at its own pcurve's ``(u, v)`` for the same edge parameter;
    ``atan2(t . (nX x nY), nX . nY)`` with ``t`` the edge's tangent and ``n = Pu x Pv``."""
    curve = BRep_Tool.Curve_s(E, 0.0, 1.0)
    data = [(BRep_Tool.Surface_s(F), BRep_Tool.CurveOnSurface_s(E, F, 0.0, 1.0)) for F in (FX, FY)]
    P, du, dv, T = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec()
    out = np.empty(len(samples))
    for c, t in enumerate(samples):
        curve.D1(t, P, T)
        ns = []
        for surf, pc in data:
            uv = pc.Value(t)
            surf.D1(uv.X(), uv.Y(), P, du, dv)
            n = du.Crossed(dv)
            ns.append(np.array([n.X(), n.Y(), n.Z()]) / n.Magnitude())
        tv = np.array([T.X(), T.Y(), T.Z()])
        out[c] = np.arctan2(np.dot(tv, np.cross(ns[0], ns[1])) / np.linalg.norm(tv), np.dot(ns[0], ns[1]))
    return out


class NetShape:
    """The OCCT shell (or solid) of a cyclidic net, with the maps back to the net.

    Attributes
    ----------
    net: CyclidicNet
    shape: TopoDS_Shell | TopoDS_Solid
        A solid when the mesh is closed (outward normals), otherwise the shell.
    shell: TopoDS_Shell
    faces: list[TopoDS_Face]
        ``faces[f]`` is the face of net face ``f`` (same orientation as the patch: normal
        ``Pu x Pv``; in a solid the shell may be reversed so that normals point outwards).
    edges_by_mesh_edge: list[TopoDS_Edge]
        ``edges_by_mesh_edge[e]`` is the one edge of ``mesh.edges[e]``, shared by its faces.
    vertices: list[TopoDS_Vertex | None]
        One per mesh vertex (``None`` for a vertex used by no face).
    edge_start: (e,) int
        The mesh vertex where each edge starts (edges run as in their primary face).
    edge_rho: (e,) float
        Möbius speed ratio of the secondary face's pcurve (1 on the boundary).
    crease_edges: list[CreaseEdge]
        ``(edge, polyline, measured angle)`` for every crease edge; ``crease_mesh_edges`` holds the
        matching mesh edge indices.
    tolerance: float
        Tolerance given to every vertex, edge and face.
    reversed: bool
        True when the shell was reversed to make a solid's normals point outwards.
    """

    def __init__(self, net, shell, shape, faces, edges, vertices, edge_start, edge_rho, primary, tolerance,
                 reversed_):
        self.net = net
        self.shell = shell
        self.shape = shape
        self.faces = faces
        self.edges_by_mesh_edge = edges
        self.vertices = vertices
        self.edge_start = edge_start
        self.edge_rho = edge_rho
        self.primary = primary
        self.tolerance = tolerance
        self.reversed = reversed_
        ce = np.asarray(net.crease_edges, dtype=np.int64)
        self.crease_mesh_edges = ce
        angles = self.measured_angles(ce)
        self.crease_edges = [CreaseEdge(edges[e], int(net.crease_of_edge[e]), float(a))
                             for e, a in zip(ce.tolist(), angles.mean(axis=1) if len(ce) else [])]

    # ------------------------------------------------------------------ queries
    @property
    def is_closed(self) -> bool:
        return self.net.mesh.is_closed

    def is_valid(self) -> bool:
        """``BRepCheck_Analyzer`` on :attr:`shape`."""
        return bool(BRepCheck_Analyzer(self.shape).IsValid())

    def mesh_edge_of(self, edge) -> int:
        """Index of the mesh edge whose ``TopoDS_Edge`` is ``edge`` (any orientation; also a
        cadquery/build123d edge) — e.g. for an edge a user selected; ``KeyError`` if none."""
        return self._index(edge, "_edge_map", self.edges_by_mesh_edge)

    def face_index_of(self, face) -> int:
        """Index of the net face whose ``TopoDS_Face`` is ``face``; ``KeyError`` if none."""
        return self._index(face, "_face_map", self.faces)

    def _index(self, shape, cache, shapes) -> int:
        from OCP.TopTools import TopTools_IndexedMapOfShape
        m = getattr(self, cache, None)
        if m is None:
            m = TopTools_IndexedMapOfShape()
            for x in shapes:
                m.Add(x)
            setattr(self, cache, m)
        i = m.FindIndex(getattr(shape, "wrapped", shape))
        if i == 0:
            raise KeyError("the shape is not part of this NetShape")
        return i - 1

    def crease_polylines(self) -> dict:
        """``{polyline id: [TopoDS_Edge, ...]}`` in mesh-edge order."""
        out: dict = {}
        for c in self.crease_edges:
            out.setdefault(c.polyline, []).append(c.edge)
        return out

    def crease_compound(self, polyline: int | None = None) -> TopoDS_Compound:
        """The crease edges (all, or one polyline's) as a compound of the shell's own edges."""
        B = BRep_Builder()
        comp = TopoDS_Compound()
        B.MakeCompound(comp)
        for c in self.crease_edges:
            if polyline is None or c.polyline == polyline:
                B.Add(comp, c.edge)
        return comp

    def measured_angles(self, mesh_edges, samples=(0.1, 0.3, 0.5, 0.7, 0.9)) -> np.ndarray:
        """Signed angle ``(k, len(samples))`` between the two faces' normals along interior mesh
        edges, measured on the OCCT geometry: the primary face's surface and the other face's,
        each at its own pcurve's ``(u, v)`` for the same edge parameter.  ``atan2(t . (nX x nY),
        nX . nY)`` with ``t`` the edge's tangent and ``n`` the patch normals ``Pu x Pv``."""
        mesh_edges = np.asarray(mesh_edges, dtype=np.int64)
        ef = self.net.mesh.edge_faces
        out = np.zeros((len(mesh_edges), len(samples)))
        for r, e in enumerate(mesh_edges.tolist()):
            E = self.edges_by_mesh_edge[e]
            X = self.primary[e]
            Y = ef[e, 1] if ef[e, 0] == X else ef[e, 0]
            if Y < 0:
                raise ValueError(f"edge {self.net.mesh.edges[e].tolist()} is on the boundary")
            out[r] = edge_dihedral_angles(E, self.faces[X], self.faces[Y], samples)
        return out

    def max_edge_deviation(self, samples: int = 7) -> float:
        """Largest distance between an edge's 3D curve and its pcurves mapped by the faces'
        surfaces (the SameParameter deviation), over all edge-face pairs."""
        worst = 0.0
        ts = np.linspace(0.0, 1.0, samples).tolist()
        for f, F in enumerate(self.faces):
            surf = BRep_Tool.Surface_s(F)
            for e in self.net.mesh.face_edges[f].tolist():
                E = self.edges_by_mesh_edge[e]
                curve = BRep_Tool.Curve_s(E, 0.0, 1.0)
                pc = BRep_Tool.CurveOnSurface_s(E, F, 0.0, 1.0)
                for t in ts:
                    uv = pc.Value(t)
                    worst = max(worst, curve.Value(t).Distance(surf.Value(uv.X(), uv.Y())))
        return worst

    def groups(self, surface_color=(0.80, 0.80, 0.78), crease_color=(0.85, 0.15, 0.10)):
        """Named groups for :func:`cyclidic_cad.occ.export_step`: ``surface`` (the shell or
        solid) and, if the net has creases, ``creases`` (one compound of edges per polyline)."""
        from .export import Group
        out = [Group("surface", [self.shape], color=surface_color, names=["surface"])]
        polys = sorted(self.crease_polylines())
        if polys:
            out.append(Group("creases", [self.crease_compound(p) for p in polys], color=crease_color,
                             names=[f"crease {p} ({np.degrees(self.net.creases[p].angle):.6g} deg)" for p in polys]))
        return out


def build_shell(net: CyclidicNet, tolerance: float | None = None, solid: bool | None = None,
                continuity: bool = True) -> NetShape:
    """Build the OCCT shell of ``net`` with shared edges and vertices.

    Parameters
    ----------
    net:
        The cyclidic net; its :attr:`~CyclidicNet.patches` are used as they are (patches the core
        splits become multi-span faces).
    tolerance:
        Vertex/edge/face tolerance; default :func:`model_tolerance` of the mesh size.
    solid:
        Make a ``TopoDS_Solid`` (closed meshes only); default: when the mesh is closed.
    continuity:
        Record ``G1`` (smooth) / ``C0`` (crease) continuity on interior edges.
    """
    mesh = net.mesh
    ps: PatchSet = net.patches
    tol = model_tolerance(mesh.scale) if tolerance is None else float(tolerance)
    if solid is None:
        solid = mesh.is_closed
    if solid and not mesh.is_closed:
        raise ValueError("a solid needs a closed mesh (this one has boundary edges)")
    B = BRep_Builder()

    # faces (surfaces only; wires come last)
    faces = []
    for surface in patch_surfaces(ps):
        F = TopoDS_Face()
        B.MakeFace(F, surface, tol)
        faces.append(F)

    # vertices (and their two orientations on edges)
    fwd, rev = TopAbs_FORWARD, TopAbs_REVERSED
    V = mesh.vertices.tolist()
    vertices: list = [None] * mesh.n_vertices
    v_fwd: list = [None] * mesh.n_vertices
    v_rev: list = [None] * mesh.n_vertices
    for v in np.unique(mesh.faces).tolist():
        vx = TopoDS_Vertex()
        x, y, z = V[v]
        B.MakeVertex(vx, gp_Pnt(x, y, z), tol)
        vertices[v] = vx
        v_fwd[v] = vx.Oriented(fwd)
        v_rev[v] = vx.Oriented(rev)

    # edges: one per mesh edge, oriented as in its primary face
    ef, es = mesh.edge_faces, mesh.edge_sides
    has0 = ef[:, 0] >= 0
    primary = np.where(has0, ef[:, 0], ef[:, 1])
    pside = np.where(has0, es[:, 0], es[:, 1])
    other = np.where(has0, ef[:, 1], ef[:, 0])
    oside = np.where(has0, es[:, 1], es[:, 0])
    rho = np.ones(mesh.n_edges)
    inner = other >= 0
    if inner.any():
        rho[inner] = ps.shared_edge_ratio(primary[inner], pside[inner], other[inner], oside[inner])
    # each arc as its primary face runs it
    curves = arc_curves(ps.edge_homogeneous()[primary, pside], net.tol)
    start = mesh.faces[primary, pside]
    end = mesh.faces[primary, (pside + 1) % 4]
    crease = net.crease_of_edge >= 0
    edges = []
    for e, (X, sx, Y, sy, r, a, b, c) in enumerate(zip(primary.tolist(), pside.tolist(), other.tolist(),
                                                        oside.tolist(), rho.tolist(), start.tolist(), end.tolist(),
                                                        crease.tolist())):
        E = TopoDS_Edge()
        B.MakeEdge(E, curves[e], tol)
        B.Add(E, v_fwd[a])
        B.Add(E, v_rev[b])
        B.UpdateEdge(E, side_pcurve(sx, exact_line=np.inf), faces[X], tol)
        if Y >= 0:
            # Y's fraction of the (reversed) side at edge parameter t is t / (t + rho (1 - t))
            B.UpdateEdge(E, side_pcurve(sy, reverse=True, rho=1.0 / r, exact_line=_RHO_IS_ONE), faces[Y], tol)
            if continuity:
                B.Continuity(E, faces[X], faces[Y], GeomAbs_C0 if c else GeomAbs_G1)
        edges.append(E)

    # wires
    fe = mesh.face_edges.tolist()
    prim, psd = primary.tolist(), pside.tolist()
    for f in range(len(faces)):
        W = TopoDS_Wire()
        B.MakeWire(W)
        for k, e in enumerate(fe[f]):
            B.Add(W, edges[e] if prim[e] == f and psd[e] == k else edges[e].Reversed())
        W.Closed(True)
        B.Add(faces[f], W)
        B.NaturalRestriction(faces[f], True)

    shell = TopoDS_Shell()
    B.MakeShell(shell)
    for F in faces:
        B.Add(shell, F)
    shell.Closed(bool(mesh.is_closed))
    reversed_ = False
    shape = shell
    if solid:
        if _signed_volume(ps) < 0:
            shell.Reverse()
            reversed_ = True
        shape = TopoDS_Solid()
        B.MakeSolid(shape)
        B.Add(shape, shell)
    return NetShape(net, shell, shape, faces, edges, vertices, start, rho, primary, tol, reversed_)


def _signed_volume(patches: PatchSet, n: int = 4) -> float:
    """Volume enclosed by the patches, ``(1/3) sum of integrals of x . (Pu x Pv)`` by n x n-point
    Gauss quadrature of each patch: positive when the normals ``Pu x Pv`` point outwards."""
    from ..patches import bernstein
    x, w = np.polynomial.legendre.leggauss(n)
    t, w = 0.5 * (x + 1.0), 0.5 * w
    B0, B1 = bernstein(t), bernstein(t, 1)
    Q = np.moveaxis(patches.homogeneous, -1, 1)          # (m, 4, 3, 3)
    X = B0 @ Q @ B0.T                                     # (m, 4, n, n) homogeneous values
    Xu = B1 @ Q @ B0.T
    Xv = B0 @ Q @ B1.T
    W = X[:, 3:]
    P = X[:, :3] / W
    Pu = (Xu[:, :3] - P * Xu[:, 3:]) / W
    Pv = (Xv[:, :3] - P * Xv[:, 3:]) / W
    (ux, uy, uz), (vx, vy, vz) = Pu.transpose(1, 0, 2, 3), Pv.transpose(1, 0, 2, 3)
    f = P[:, 0] * (uy * vz - uz * vy) + P[:, 1] * (uz * vx - ux * vz) + P[:, 2] * (ux * vy - uy * vx)
    return float(w @ f.sum(axis=0) @ w / 3.0)


def to_netshape(obj, creases=(), **kwargs) -> "NetShape":
    """A :class:`NetShape` from a ``NetShape`` (returned as is), a :class:`CyclidicNet` (built
    with ``build_shell(net, **kwargs)``) or a circular :class:`QuadMesh` (its natural net,
    :meth:`CyclidicNet.natural`, with ``creases``): what the cadquery and build123d functions
    accept."""
    from ..mesh import QuadMesh
    from ..net import CyclidicNet
    if isinstance(obj, NetShape):
        return obj
    if isinstance(obj, QuadMesh):
        obj = CyclidicNet.natural(obj, creases)
    if isinstance(obj, CyclidicNet):
        return build_shell(obj, **kwargs)
    raise TypeError(f"expected a CyclidicNet, QuadMesh or NetShape, got {type(obj).__name__}")
