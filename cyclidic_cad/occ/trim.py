"""Trimmed shells: the net cut exactly at the design's outline.

A net built to overhang its outline (``boundary="cover"``) is split by the outline's *curtain*
(:class:`cyclidic_cad.outline.Outline`: the loops swept along the surface normals, or vertically
for a footprint).  Each smooth piece of a loop is interpolated by one B-spline curve through its
points (``GeomAPI_Interpolate``; a loop without corners by one periodic curve), and the curtain
over it is the ruled B-spline face between that curve moved ``-depth`` and ``+depth`` along the
directions (``GeomFill::Surface``).  OCCT's general-fuse splitter (``BRepAlgoAPI_Splitter``)
cuts the shell's faces by the curtain: every piece keeps its face's exact rational biquadratic
surface, bounded by the intersection curve (a 3D curve and a pcurve on the patch, within the
splitter's tolerance) and by the parts of the patch's arcs on its side; neighbouring pieces share
their edges, so the kept pieces form a shell with no free edge inside.  A piece is kept where it
is inside the outline (:meth:`Outline.inside` at the centroids of its triangulation, weighted by
area).

>>> import numpy as np
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.outline import Outline
>>> from cyclidic_cad.occ import build_shell
>>> from cyclidic_cad.occ.trim import trim_shell
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=8, nv=6, u_range=(0, 1.2), v_range=(0.3, 1.5)))
>>> res = trim_shell(build_shell(net), Outline.prism([[2.2, 0.3], [3.2, 0.3], [3.2, 2.0], [2.2, 2.0]]))
>>> res.is_valid(), res.free_inner_edges(), int(res.cut.sum()) > 0
(True, 0, True)
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAlgoAPI import BRepAlgoAPI_Splitter
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.GeomFill import GeomFill
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Shell
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_ListOfShape
from OCP.gp import gp_Pnt

from ..outline import Outline, OutlineError
from .thicken import _compound

__all__ = ["TrimmedShape", "trim_shell", "curtain_faces"]


def _curve(points, params, closed: bool, tol: float):
    """The cubic B-spline through ``points: (k, 3)`` at ``params`` (``GeomAPI_Interpolate``;
    periodic when ``closed``, the last parameter then the period)."""
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal
    n = len(points)
    P = TColgp_HArray1OfPnt(1, n)
    for i, p in enumerate(points, 1):
        P.SetValue(i, gp_Pnt(*map(float, p)))
    T = TColStd_HArray1OfReal(1, len(params))
    for i, t in enumerate(params, 1):
        T.SetValue(i, float(t))
    it = GeomAPI_Interpolate(P, T, bool(closed), tol)
    it.Perform()
    if not it.IsDone():
        raise OutlineError("the outline could not be interpolated by a B-spline (points too close or repeated)",
                           parameter="outline")
    return it.Curve()


def curtain_faces(outline: Outline, depth: float, tol: float, segment: float | None = None,
                  spacing: float | None = None) -> list:
    """``list[TopoDS_Face]``: one ruled B-spline surface per smooth piece of ``outline`` (periodic
    for a loop without corners; a plane for a straight side swept along one direction), between the piece moved ``-depth`` and ``+depth`` along its
    directions, each side the cubic through its points; as one face, or as faces about
    ``segment`` long along the outline (pieces of the one surface); ``spacing``: the points
    used, about that far apart (default: all)."""
    out = []
    for P, D, closed in outline.pieces():
        if spacing:   # fewer points (fewer poles, faster intersections): about ``spacing`` apart, ends kept,
            # and closer where the loop turns (at most TURN radians from one point to the next)
            Q = np.vstack([P, P[:1]]) if closed else P
            L = np.linalg.norm(np.diff(Q, axis=0), axis=1)
            d = np.diff(Q, axis=0) / np.maximum(L, 1e-300)[:, None]
            turn = np.zeros(len(L))
            turn[1:] = np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1.0, 1.0))
            step = np.minimum(spacing, TURN * L / np.maximum(turn, 1e-12))     # per segment: the spacing allowed
            s_ = np.concatenate([[0.0], np.cumsum(L / step)])                    # in units of allowed steps
            keep = np.unique(np.searchsorted(s_, np.arange(0.0, s_[-1], 1.0)))
            keep = keep[keep < len(P)]
            if not closed:
                keep = np.union1d(keep, [0, len(P) - 1])
            if len(keep) >= (4 if closed else 2):
                P, D = P[keep], D[keep]
        if not closed and len(P) == 2 and np.linalg.norm(np.cross(D[0], D[1])) <= 1e-12 * np.linalg.norm(D[0]) ** 2:
            # a straight side swept along one direction (a footprint's side): a plane
            from OCP.BRepBuilderAPI import BRepBuilderAPI_MakePolygon
            q = [P[0] - depth * D[0], P[1] - depth * D[1], P[1] + depth * D[1], P[0] + depth * D[0]]
            poly = BRepBuilderAPI_MakePolygon(*[gp_Pnt(*map(float, x)) for x in q], True)
            mk = BRepBuilderAPI_MakeFace(poly.Wire(), True)
            if not mk.IsDone():
                raise OutlineError("the outline's curtain could not be made into a face", parameter="outline")
            out.append(mk.Face())
            continue
        if closed:
            seg = np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1)
            t = np.concatenate([[0.0], np.cumsum(seg)])        # the last value is the period
            length = t[-1]
            params = t / length                               # one more than the points: the period
        else:
            seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
            t = np.concatenate([[0.0], np.cumsum(seg)])
            length = t[-1]
            params = t / length
        lo = _curve(P - depth * D, params, closed, tol)
        hi = _curve(P + depth * D, params, closed, tol)
        surf = GeomFill.Surface_s(lo, hi)
        u0, u1, v0, v1 = surf.Bounds()
        # short faces on the one ruled surface (their sides shared exactly): each meets few
        # patches, and few spans of the surface
        n = 1 if segment is None else max(1, int(np.ceil(length / segment)))
        if closed:
            n = max(n, 2)
        cuts = np.linspace(u0, u1, n + 1)
        for a, b in zip(cuts[:-1], cuts[1:]):
            part = surf
            if n > 1:
                part = surf.Copy()
                part.Segment(float(a), float(b), v0, v1)
            mk = BRepBuilderAPI_MakeFace(part, 1e-7)
            if not mk.IsDone():
                raise OutlineError("the outline's curtain could not be made into a face", parameter="outline")
            out.append(mk.Face())
    return out


def _sewn(faces):
    """The curtain's faces sewn where they meet (between two segments of a piece, at a corner of
    the outline): sharing those edges, the cuts they make in a face meet in one vertex and close
    (unsewn, the splitter does not intersect one argument's faces with each other, and a cut
    could stop short of its neighbour's)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    if len(faces) < 2:
        return _compound(faces)
    B = BRep_Builder()
    box_tol = 0.0
    for f in faces:
        box_tol = max(box_tol, BRep_Tool.Tolerance_s(f))
    sew = BRepBuilderAPI_Sewing(max(1e-6, 10 * box_tol))
    for f in faces:
        sew.Add(f)
    sew.Perform()
    out = sew.SewedShape()
    del B
    return out


def _split(argument, curtain, what: str):
    """OCCT's splitter of ``argument`` (one shape: its own faces are not cut by each other) by
    the ``curtain`` faces (one compound), with its history."""
    sp = BRepAlgoAPI_Splitter()
    args, tools = TopTools_ListOfShape(), TopTools_ListOfShape()
    args.Append(argument)
    tools.Append(_sewn(curtain))
    sp.SetArguments(args)
    sp.SetTools(tools)
    sp.SetRunParallel(False)
    sp.SetUseOBB(True)
    sp.Build()
    if not sp.IsDone():
        raise OutlineError(f"OCCT could not cut {what} by the outline's curtain", parameter="outline")
    return sp


def _faces(shape) -> list:
    out, ex = [], TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        out.append(TopoDS.Face_s(ex.Current()))
        ex.Next()
    return out


def _centroids(face, deflection: float):
    """``(points (k, 3), areas (k,))``: for each triangle of ``face``'s triangulation, the face's
    own surface at the triangle's parameter centroid (a point of the face, also in a sliver
    thinner than the chords' sagitta), and the triangle's area."""
    BRepMesh_IncrementalMesh(face, deflection, False, 0.5, True)
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face, loc)
    if tri is None or tri.NbTriangles() == 0:
        return np.zeros((0, 3)), np.zeros(0)
    trsf = loc.Transformation()
    P = np.array([[p.X(), p.Y(), p.Z()] for p in (tri.Node(i).Transformed(trsf) for i in range(1, tri.NbNodes() + 1))])
    T = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)], dtype=np.int64) - 1
    X = P[T]
    area = 0.5 * np.linalg.norm(np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), axis=1)
    if not tri.HasUVNodes():
        return X.mean(axis=1), area
    UV = np.array([[q.X(), q.Y()] for q in (tri.UVNode(i) for i in range(1, tri.NbNodes() + 1))])[T].mean(axis=1)
    surf = BRep_Tool.Surface_s(face)
    on = np.array([[q.X(), q.Y(), q.Z()] for q in (surf.Value(float(u), float(v)).Transformed(trsf) for u, v in UV)])
    return on, area


def face_area(face) -> float:
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, g)
    return float(g.Mass())


class TrimmedShape:
    """A net's shell trimmed by an outline.

    Attributes
    ----------
    netshape: NetShape
        The untrimmed shell it was cut from.
    outline: Outline
    shell: TopoDS_Shell
        The kept pieces, sharing their edges.
    shape: TopoDS_Shell
        Same as ``shell`` (for what takes a NetShape's ``shape``).
    faces: list[TopoDS_Face]
        The kept pieces.
    patch: (m,) int
        The net face each piece is cut from.
    cut: (m,) bool
        Whether the piece is bounded by the outline (False: the whole patch).
    removed: (k,) int
        Net faces wholly outside the outline.
    creases: dict
        ``{polyline: [TopoDS_Edge, ...]}``: the crease edges left in the shell (pieces of the
        untrimmed ones where the outline crosses them).
    depth: float
        Half the curtain's width.
    """

    def __init__(self, netshape, outline, shell, faces, patch, cut, removed, depth, curtain):
        self.netshape = netshape
        self.net = netshape.net
        self.outline = outline
        self.shell = shell
        self.shape = shell
        self.faces = faces
        self.patch = np.asarray(patch, dtype=np.int64)
        self.cut = np.asarray(cut, dtype=bool)
        self.removed = np.asarray(removed, dtype=np.int64)
        self.depth = float(depth)
        self.curtain = curtain

    def is_valid(self) -> bool:
        """``BRepCheck_Analyzer`` on the trimmed shell."""
        return bool(BRepCheck_Analyzer(self.shell).IsValid())

    def area(self) -> float:
        """Area of the trimmed shell (``BRepGProp``)."""
        g = GProp_GProps()
        BRepGProp.SurfaceProperties_s(self.shell, g)
        return float(g.Mass())

    def overhang_area(self) -> float:
        """Area of the shell outside the outline: of each cut piece, its triangles (of the
        triangulation it was classified by) whose centroids are outside (the faces kept whole
        have all their samples inside); 0 up to the triangulation along the outline edges."""
        return float(self._overhang)

    def report(self) -> dict:
        """JSON-able facts: faces kept, cut and removed, area, overhang, validity, outline edges."""
        area = self.area()
        return {"loops": len(self.outline.loops), "length": self.outline.length, "kind": self.outline.kind,
                "faces": len(self.faces), "cut_faces": int(self.cut.sum()),
                "whole_faces": int((~self.cut).sum()), "removed_patches": int(len(self.removed)),
                "area": area, "overhang_area": self.overhang_area(), "valid": self.is_valid(),
                "outline_edges": len(self.outline_edges()), "free_inner_edges": self.free_inner_edges(),
                "curtain_depth": self.depth}

    def boundary_edges(self) -> list:
        """The edges of the shell used by one face only."""
        m = TopTools_IndexedDataMapOfShapeListOfShape()
        TopExp.MapShapesAndAncestors_s(self.shell, TopAbs_EDGE, TopAbs_FACE, m)
        out = []
        for i in range(1, m.Extent() + 1):
            if m.FindFromIndex(i).Extent() == 1:
                E = TopoDS.Edge_s(m.FindKey(i))
                if not BRep_Tool.Degenerated_s(E):
                    out.append(E)
        return out

    def outline_edges(self) -> list:
        """The shell's edges on the outline: its boundary edges made by the curtain."""
        return [E for E in self.boundary_edges() if self._section.Contains(E)]

    def free_inner_edges(self) -> int:
        """Boundary edges that are neither on the outline nor pieces of the untrimmed net's
        boundary arcs: 0 when the pieces share every inner edge."""
        outline = _shape_map(self.outline_edges())
        n = 0
        for E in self.boundary_edges():
            if outline.Contains(E) or self._border.Contains(E):
                continue
            # an edge the splitter made where the curtain runs along the net's own boundary (a
            # footprint drawn on the roof's edge): on the outline, so not a gap
            if self.outline.kind == "prism" and self._on_loops(E) <= 1e-7 * self.outline.scale:
                continue
            n += 1
        return n

    def _on_loops(self, E, samples: int = 5) -> float:
        from OCP.BRepAdaptor import BRepAdaptor_Curve
        c = BRepAdaptor_Curve(E)
        ts = np.linspace(c.FirstParameter(), c.LastParameter(), samples)
        P = np.array([[p.X(), p.Y(), p.Z()] for p in (c.Value(float(t)) for t in ts)])
        return float(_distance_to_loops(P, self.outline).max())

    def groups(self, surface_color=(0.80, 0.80, 0.78), outline_color=(0.10, 0.35, 0.80),
               crease_color=(0.85, 0.15, 0.10)):
        """Named groups for :func:`cyclidic_cad.occ.export_step`: ``surface`` (the trimmed shell),
        ``outline`` (its outline edges, one compound) and, if creases are left, ``creases`` (the
        pieces of each polyline inside the outline, one compound per polyline)."""
        from .export import Group
        B = BRep_Builder()
        comp = TopoDS_Compound()
        B.MakeCompound(comp)
        for E in self.outline_edges():
            B.Add(comp, E)
        out = [Group("surface", [self.shell], color=surface_color, names=["surface"]),
               Group("outline", [comp], color=outline_color, names=[self.outline.name])]
        polys = sorted(self.creases)
        if polys:
            shapes = []
            for p in polys:
                c = TopoDS_Compound()
                B.MakeCompound(c)
                for E in self.creases[p]:
                    B.Add(c, E)
                shapes.append(c)
            out.append(Group("creases", shapes, color=crease_color,
                             names=[f"crease {p} ({np.degrees(self.net.creases[p].angle):.6g} deg)" for p in polys]))
        return out


def _shape_map(shapes):
    from OCP.TopTools import TopTools_IndexedMapOfShape
    m = TopTools_IndexedMapOfShape()
    for x in shapes:
        m.Add(x)
    return m


def _pieces(sp, shape) -> list:
    """The images of ``shape`` in the splitter's result (itself when unchanged)."""
    mod = sp.Modified(shape)
    return list(mod) if mod.Extent() else [shape]


#: the curtain interpolates the outline's points about this many net edges apart
SPACING = 0.25
#: ... and at most this far apart in turning angle (radians)
TURN = 0.03
#: the curtain is made of faces about this many net edges long (each meets few patches)
SEGMENT = 6.0


#: ... and for cutting parts, this many
PART_SEGMENT = 0.75


def _distance_to_loops(points, outline: Outline, chunk: int = 2048) -> np.ndarray:
    """``(k,)``: distance of ``points: (k, 3)`` from the outline's loops (polylines; in ``xy``
    for a prism)."""
    dims = slice(0, 2) if outline.kind == "prism" else slice(0, 3)
    A = np.concatenate([L for L in outline.loops])[:, dims]
    B = np.concatenate([np.roll(L, -1, axis=0) for L in outline.loops])[:, dims]
    T = B - A
    tt = np.maximum(np.einsum("ij,ij->i", T, T), 1e-300)
    P = np.asarray(points, dtype=float)[:, dims]
    out = np.empty(len(P))
    for i in range(0, len(P), chunk):
        R = P[i:i + chunk, None, :] - A[None]
        s = np.clip(np.einsum("pij,ij->pi", R, T) / tt, 0.0, 1.0)
        out[i:i + chunk] = np.linalg.norm(R - s[..., None] * T[None], axis=2).min(axis=1)
    return out


def trim_shell(netshape, outline: Outline, depth: float | None = None) -> TrimmedShape:
    """``netshape`` (a :class:`~cyclidic_cad.occ.shells.NetShape`) cut by ``outline``'s curtain,
    the pieces inside kept (see the module's text).  ``depth``: half the curtain's width
    (default: the net's median edge length; it must reach the net where the outline crosses it,
    and not reach other parts of the net).

    Raises
    ------
    OutlineError
        The curtain misses the net, or nothing of the net is inside the outline.
    """
    net = netshape.net
    V = net.mesh.vertices
    E = net.mesh.edges
    h = float(np.median(np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)))
    if depth is None:
        depth = h
    cut_by = outline
    if outline.kind == "prism":
        # the vertical curtain spans the net's heights
        z0, z1 = float(V[:, 2].min()), float(V[:, 2].max())
        cut_by = outline.at_height(0.5 * (z0 + z1))
        depth = 0.5 * (z1 - z0) + h
    curtain = curtain_faces(cut_by, depth, tol=1e-6 * outline.scale, segment=SEGMENT * h, spacing=SPACING * h)
    # the faces the outline may cross (the others are kept whole, or dropped, as their samples say)
    g = np.linspace(0.0, 1.0, 5)
    S = net.patches.evaluate(g, g).reshape(len(netshape.faces), -1, 3)
    ins = outline.inside(S.reshape(-1, 3)).reshape(len(S), -1)
    size = np.linalg.norm(np.ptp(S, axis=1), axis=1)
    near = _distance_to_loops(S.reshape(-1, 3), outline).reshape(len(S), -1).min(axis=1) <= 0.75 * size
    crossed = (ins.any(axis=1) & ~ins.all(axis=1)) | near
    # one argument (a shell of the crossed faces): the splitter does not intersect its faces with each other
    part = TopoDS_Shell()
    Bp = BRep_Builder()
    Bp.MakeShell(part)
    for f in np.nonzero(crossed)[0].tolist():
        Bp.Add(part, netshape.faces[f])
    sp = _split(part, curtain, "the net")
    scale = float(np.linalg.norm(np.ptp(V, axis=0)))
    deflection = max(h / 20.0, 1e-6 * scale)
    # every piece of a crossed face: the centroids of its triangulation, classified in one call
    pieces, owner, cents, areas, of_piece = [], [], [], [], []
    for f in np.nonzero(crossed)[0].tolist():
        ps = [TopoDS.Face_s(x) for x in _pieces(sp, netshape.faces[f])]
        for piece in ps:
            c, a = _centroids(piece, deflection)
            pieces.append((piece, len(ps) > 1))
            owner.append(f)
            cents.append(c)
            areas.append(a)
            of_piece.append(np.full(len(a), len(pieces) - 1))
    inside = outline.inside(np.concatenate(cents)) if cents else np.zeros(0, bool)
    of_piece = np.concatenate(of_piece) if of_piece else np.zeros(0, np.int64)
    A = np.concatenate(areas) if areas else np.zeros(0)
    a_in = np.bincount(of_piece, A * inside, minlength=len(pieces))
    a_all = np.bincount(of_piece, A, minlength=len(pieces))
    keep_piece = (a_all > 0) & (a_in > 0.5 * a_all)
    by_face = {}
    for i, f in enumerate(owner):
        if keep_piece[i]:
            by_face.setdefault(f, []).append(i)
    kept, patch, cut, removed = [], [], [], []
    for f, F in enumerate(netshape.faces):
        if not crossed[f]:
            if ins[f].all():
                kept.append(F)
                patch.append(f)
                cut.append(False)
            else:
                removed.append(f)
            continue
        if f not in by_face:
            removed.append(f)
        for i in by_face.get(f, []):
            kept.append(pieces[i][0])
            patch.append(f)
            cut.append(pieces[i][1])
    if not kept:
        raise OutlineError(f"no part of the net ({len(netshape.faces)} faces) is inside the outline "
                           f"{outline.name!r}", parameter="outline")
    B = BRep_Builder()
    shell = TopoDS_Shell()
    B.MakeShell(shell)
    for F in kept:
        B.Add(shell, F)
    shell.Closed(False)
    ef = net.mesh.edge_faces
    border = _shape_map(x for e, Eo in enumerate(netshape.edges_by_mesh_edge) if (ef[e] < 0).any()
                        for x in _pieces(sp, Eo))
    # the creases' edges that are left, each polyline's pieces (cut where the outline crosses it)
    from OCP.TopTools import TopTools_IndexedMapOfShape
    in_shell = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shell, TopAbs_EDGE, in_shell)
    creases = {}
    for c in netshape.crease_edges:
        for x in _pieces(sp, c.edge):
            if in_shell.Contains(x):
                creases.setdefault(c.polyline, []).append(TopoDS.Edge_s(x))
    out = TrimmedShape(netshape, outline, shell, kept, patch, cut, removed, depth, curtain)
    out.creases = creases
    out._overhang = float(sum(a_all[i] - a_in[i] for ids in by_face.values() for i in ids))
    out._border = border
    out._section = _shape_map(sp.SectionEdges())
    return out


def cut_solids(shapes, outline: Outline, depth: float, spacing: float) -> list:
    """``list[TopoDS_Shape | None]``: each of ``shapes`` (solids the outline crosses) cut by the
    outline's curtain (``depth``: half its width, at least the parts' reach from the net), the
    pieces inside kept (one solid, or a compound of the pieces inside; None when none is).
    All are split by one splitter run (one argument: they are not cut by each other)."""
    from OCP.BRepGProp import BRepGProp as _G
    from OCP.TopAbs import TopAbs_SOLID
    if not len(shapes):
        return []
    cut_by = outline
    if outline.kind == "prism":
        from OCP.Bnd import Bnd_Box
        from OCP.BRepBndLib import BRepBndLib
        box = Bnd_Box()
        BRepBndLib.Add_s(_compound(shapes), box)
        _, _, z0, _, _, z1 = box.Get()
        cut_by = outline.at_height(0.5 * (z0 + z1))
        depth = max(depth, 0.5 * (z1 - z0) + spacing)
    curtain = curtain_faces(cut_by, depth, tol=1e-6 * outline.scale, segment=PART_SEGMENT * spacing / SPACING,
                            spacing=spacing)
    B = BRep_Builder()
    sp = _split(_compound(shapes), curtain, "the parts")
    pieces, owner, cents = [], [], []
    for k, s_ in enumerate(shapes):
        for x in _pieces(sp, s_):
            ex = TopExp_Explorer(x, TopAbs_SOLID)
            while ex.More():
                g = GProp_GProps()
                _G.VolumeProperties_s(ex.Current(), g)
                if g.Mass() > 0:
                    c = g.CentreOfMass()
                    pieces.append(ex.Current())
                    owner.append(k)
                    cents.append([c.X(), c.Y(), c.Z()])
                ex.Next()
    inside = outline.inside(np.array(cents)) if cents else np.zeros(0, bool)
    # faces of a piece on one plane (a cut along a face of the part, where the outline runs on a
    # panel's or beam's plane) are made one, and degenerate ones go (ShapeUpgrade_UnifySameDomain)
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain
    for j, piece in enumerate(pieces):
        if inside[j]:
            u = ShapeUpgrade_UnifySameDomain(piece, True, True, False)
            u.Build()
            pieces[j] = _outer_solid(u.Shape())
    kept = [[] for _ in shapes]
    for piece, k, ok in zip(pieces, owner, inside):
        if ok:
            kept[k].append(piece)
    out = []
    for ks in kept:
        if not ks:
            out.append(None)
        elif len(ks) == 1:
            out.append(ks[0])
        else:
            # pieces of one part on the inside (cut apart where two sides of the outline meet it):
            # one solid again where they touch
            from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
            from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain
            args_, tools_ = TopTools_ListOfShape(), TopTools_ListOfShape()
            args_.Append(ks[0])
            for k_ in ks[1:]:
                tools_.Append(k_)
            fu = BRepAlgoAPI_Fuse()
            fu.SetArguments(args_)
            fu.SetTools(tools_)
            fu.Build()
            if fu.IsDone():
                u = ShapeUpgrade_UnifySameDomain(fu.Shape(), True, True, False)
                u.Build()
                shape = u.Shape()
                ex = TopExp_Explorer(shape, TopAbs_SOLID)
                solids = []
                while ex.More():
                    solids.append(ex.Current())
                    ex.Next()
                out.append(solids[0] if len(solids) == 1 else shape)
            else:
                comp = TopoDS_Compound()
                B.MakeCompound(comp)
                for k_ in ks:
                    B.Add(comp, k_)
                out.append(comp)
    return out


def _outer_solid(shape):
    """A solid piece with its outer shell only: a piece of a panel, beam or member has no void,
    and a degenerate inner shell (two coincident faces where a cut runs along a face of the part)
    is dropped by STEP writers."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
    from OCP.BRepClass3d import BRepClass3d
    from OCP.TopAbs import TopAbs_SHELL
    ex, n = TopExp_Explorer(shape, TopAbs_SHELL), 0
    while ex.More():
        n += 1
        ex.Next()
    if n <= 1 or shape.ShapeType().name != "TopAbs_SOLID":
        return shape
    mk = BRepBuilderAPI_MakeSolid(BRepClass3d.OuterShell_s(TopoDS.Solid_s(shape)))
    return mk.Solid() if mk.IsDone() else shape


def face_on_plane(shape, plane, tol: float):
    """The face of ``shape`` lying on ``plane = (n, d)`` (``n . x = d``, ``(4,)``) — every point
    of its triangulation within ``tol`` — with the largest area, or None."""
    from OCP.GeomAbs import GeomAbs_Plane
    from OCP.GeomAdaptor import GeomAdaptor_Surface
    best, area = None, 0.0
    n, d = np.asarray(plane[:3], dtype=float), float(plane[3])
    for F in _faces(shape):
        if GeomAdaptor_Surface(BRep_Tool.Surface_s(F)).GetType() != GeomAbs_Plane:
            continue
        c, a = _centroids(F, tol * 100)
        if len(c) and np.abs(c @ n - d).max() <= tol and a.sum() > area:
            best, area = F, float(a.sum())
    return best


def wire_points(face, per_edge: int = 24) -> np.ndarray:
    """``(k, 3)``: the outer wire of ``face`` in order, a straight edge by its start, a curved
    one by ``per_edge`` points (its end is the next edge's start)."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
    from OCP.GeomAbs import GeomAbs_Line
    from OCP.TopAbs import TopAbs_REVERSED
    ex = BRepTools_WireExplorer(BRepTools.OuterWire_s(face), face)
    out = []
    while ex.More():
        E = ex.Current()
        c = BRepAdaptor_Curve(E)
        a, b = c.FirstParameter(), c.LastParameter()
        m = 1 if c.GetType() == GeomAbs_Line else per_edge
        t = np.linspace(a, b, m, endpoint=False) if E.Orientation() != TopAbs_REVERSED else \
            np.linspace(b, a, m, endpoint=False)
        out += [[p.X(), p.Y(), p.Z()] for p in (c.Value(float(s)) for s in t)]
        ex.Next()
    return np.array(out, dtype=float).reshape(-1, 3)


def solid_volume(shape) -> float:
    from OCP.BRepGProp import BRepGProp as _G
    g = GProp_GProps()
    _G.VolumeProperties_s(shape, g)
    return float(g.Mass())


#: files :func:`read_cad_outline` reads (curves of a CAD file)
CAD_OUTLINE_EXTENSIONS = (".step", ".stp", ".iges", ".igs", ".brep", ".brp")


def read_cad_outline(path, unit: str = "m", deflection: float | None = None) -> Outline:
    """The footprint outline of the curves in a STEP, IGES or BREP file (every edge of the file:
    free curves, wires, a face's edges), joined into closed wires, each discretized to
    ``deflection`` (default 1/20000 of the file's size) and taken as a vertical prism
    (:meth:`Outline.prism`; the largest loop first).  Coordinates in ``unit`` (STEP/IGES).
    :class:`OutlineError` naming the file when it has no closed wire."""
    import os
    from OCP.BRepAdaptor import BRepAdaptor_CompCurve
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    from OCP.GCPnts import GCPnts_QuasiUniformDeflection
    from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds
    from OCP.TopTools import TopTools_HSequenceOfShape
    from .surfaces import BRepTools, CadFileError, TDF_LabelSequence, XCAFDoc_DocumentTool, _format, _xcaf_document
    where = os.fspath(path)
    if not os.path.isfile(where):
        raise OutlineError(f"{where}: no such outline file", parameter="outline")
    try:
        fmt = _format(path)
        if fmt == "brep":
            from OCP.TopoDS import TopoDS_Shape
            shape = TopoDS_Shape()
            if not BRepTools.Read_s(shape, where, BRep_Builder()) or shape.IsNull():
                raise OutlineError(f"{where}: not a readable BREP file", parameter="outline")
        else:
            doc = _xcaf_document(path, fmt, unit)
            tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
            free = TDF_LabelSequence()
            tool.GetFreeShapes(free)
            shape = _compound([tool.GetShape_s(free.Value(i)) for i in range(1, free.Length() + 1)])
    except CadFileError as exc:
        raise OutlineError(str(exc), parameter="outline") from None
    edges = TopTools_HSequenceOfShape()
    ex = TopExp_Explorer(shape, TopAbs_EDGE)
    while ex.More():
        if not BRep_Tool.Degenerated_s(TopoDS.Edge_s(ex.Current())):
            edges.Append(ex.Current())
        ex.Next()
    if edges.Length() == 0:
        raise OutlineError(f"{where}: no curve in the file", parameter="outline")
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    x0, y0, z0, x1, y1, z1 = box.Get()
    size = float(np.linalg.norm([x1 - x0, y1 - y0, z1 - z0]))
    wires = TopTools_HSequenceOfShape()
    ShapeAnalysis_FreeBounds.ConnectEdgesToWires_s(edges, 1e-6 * max(size, 1e-300), False, wires)
    loops = []
    for i in range(1, wires.Length() + 1):
        w = TopoDS.Wire_s(wires.Value(i))
        if not w.Closed() and not BRep_Tool.IsClosed_s(w):
            from OCP.TopExp import TopExp as _TE
            from OCP.TopoDS import TopoDS_Vertex
            a, b = TopoDS_Vertex(), TopoDS_Vertex()
            _TE.Vertices_s(w, a, b)
            if a.IsNull() or b.IsNull() or BRep_Tool.Pnt_s(a).Distance(BRep_Tool.Pnt_s(b)) > 1e-6 * size:
                continue
        c = BRepAdaptor_CompCurve(w)
        d = GCPnts_QuasiUniformDeflection(c, deflection or size / 20000.0)
        if not d.IsDone() or d.NbPoints() < 4:
            continue
        P = np.array([[d.Value(k).X(), d.Value(k).Y()] for k in range(1, d.NbPoints() + 1)])
        if np.allclose(P[0], P[-1]):
            P = P[:-1]
        if len(P) >= 3:
            loops.append(P)
    if not loops:
        raise OutlineError(f"{where}: its curves make no closed wire (an outline is a closed loop)",
                           parameter="outline")
    from ..outline import largest_first
    return Outline.prism(*largest_first(loops), name=os.path.basename(where))
