"""Exact thick shells of cyclidic nets as OCCT solids.

:func:`thicken` builds the solid that :func:`cyclidic_cad.offsets.thickening` describes: both
faces are the exact offset cyclide patches (rational biquadratic B-splines, the same surfaces the
core's :func:`~cyclidic_cad.offsets.offset_patches` gives), the side faces along the boundary are
exact cone/cylinder/plane pieces (rational degree (2, 1) B-splines between the two offsets of a
boundary arc, the ruling at each parameter being the surface normal there), and creases are
mitred with two exact cones each and planar caps where they meet the boundary.  The faces are
built on their natural bounds and sewn (coincident boundaries, 1e-7 tolerance); nothing is
approximated.

Across a crease the offsets overlap on one side.  When that side's level is 0 (a ridge thickened
on its ``+n`` side, a valley on its ``-n`` side, every side of a smooth net) the shell above is
closed and exact.  Otherwise ``boolean=True`` (the default) builds each smooth region between
the creases as its own exact solid, mitred by half-kites up to the crease's bisector cone, and
fuses them with OCCT's Boolean union, which trims the overlapping offsets along their
intersection curve (the surfaces stay exact; that trimming curve is computed to tolerance).

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.occ.thicken import thicken
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1)))
>>> res = thicken(net, 0.1)
>>> res.is_valid(), res.shape.ShapeType().name, res.counts
(True, 'TopAbs_SOLID', {'bottom': 12, 'top': 12, 'sides': 14, 'mitres': 0, 'caps': 0})
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import (BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon, BRepBuilderAPI_MakeSolid,
                                BRepBuilderAPI_Sewing)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.gp import gp_Pnt
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_SHELL, TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Solid

from ..net import CyclidicNet
from ..offsets import Thickening, ThickeningError, thickening
from ..patches import subdivide
from .faces import arc_spans, bspline_surface, patch_surfaces
from .shells import model_tolerance

__all__ = ["ThickShape", "thicken", "ruled_surface"]


def ruled_surface(Ha, Hb, tol=None):
    """The exact ruled surface between two homogeneous arcs ``Ha, Hb: (3, 4)`` run at the same
    parameter: ``S(t, s) = (1 - s) Ha(t) + s Hb(t)`` homogeneous, a rational B-spline of degree
    (2, 1) on ``[0, 1]^2`` (split uniformly along ``t`` where a weight is not positive)."""
    from ..tolerance import DEFAULT_TOLERANCE
    tol = tol or DEFAULT_TOLERANCE
    Ha, Hb = np.asarray(Ha, dtype=float), np.asarray(Hb, dtype=float)
    n = int(max(arc_spans(Ha[None], tol)[0], arc_spans(Hb[None], tol)[0]))
    rows = []
    for H in (Ha, Hb):
        if n > 1:
            H = subdivide(np.repeat(H[:, None, :], 3, axis=1), n, 1)[:, 0]
        rows.append(H)
    H = np.stack(rows, axis=1)                       # (2n+1, 2, 4)
    w = H[..., 3]
    knots = np.linspace(0.0, 1.0, n + 1)
    mults = [3] + [2] * (n - 1) + [3]
    return bspline_surface(H[..., :3] / w[..., None], w, knots, mults, [0.0, 1.0], [2, 2], 2, 1)


def _face(surface, tol):
    mk = BRepBuilderAPI_MakeFace(surface, tol)
    if not mk.IsDone():
        raise ThickeningError("a face of the thick shell could not be made (degenerate offset)")
    return mk.Face()


def _cap(points, tol):
    poly = BRepBuilderAPI_MakePolygon()
    for p in np.asarray(points, dtype=float).tolist():
        poly.Add(gp_Pnt(*p))
    poly.Close()
    mk = BRepBuilderAPI_MakeFace(poly.Wire(), True)
    if not mk.IsDone():
        raise ThickeningError("a mitre cap is not planar")
    return mk.Face()


def _volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return float(props.Mass())


def _shells(shape) -> list:
    out = []
    ex = TopExp_Explorer(shape, TopAbs_SHELL)
    while ex.More():
        out.append(TopoDS.Shell_s(ex.Current()))
        ex.Next()
    return out


def _solid_from_faces(faces, tol, where: str):
    sew = BRepBuilderAPI_Sewing(tol)
    for F in faces:
        sew.Add(F)
    sew.Perform()
    if sew.NbFreeEdges():
        raise ThickeningError(f"{where}: the thick shell does not close ({sew.NbFreeEdges()} free edges)")
    shells = _shells(sew.SewedShape())
    if not shells:
        raise ThickeningError(f"{where}: sewing gave no shell")
    # outer shell first: the one enclosing the largest volume
    vols = []
    for sh in shells:
        s = BRepBuilderAPI_MakeSolid(sh).Solid()
        vols.append(_volume(s))
    order = np.argsort(-np.abs(vols))
    B = BRep_Builder()
    solid = TopoDS_Solid()
    B.MakeSolid(solid)
    for k, i in enumerate(order.tolist()):
        sh = shells[i]
        outward = vols[i] > 0
        if (k == 0) != outward:       # outer shell: positive volume; cavities: negative
            sh = TopoDS.Shell_s(sh.Reversed())
        B.Add(solid, sh)
    return solid


class ThickShape:
    """The OCCT solid of a thickened net.

    Attributes
    ----------
    thickening: Thickening
        The kernel-neutral description (levels, offset patches, side and mitre arcs, caps).
    shape: TopoDS_Solid | TopoDS_Shape
        The solid (a fused solid when creases needed the Boolean union).
    boolean: bool
        True when the Boolean union was used (overlapping offsets at a crease).
    counts: dict
        Faces built per kind (``bottom``, ``top``, ``sides``, ``mitres``, ``caps``).
    """

    def __init__(self, thickening: Thickening, shape, boolean: bool, counts: dict):
        self.thickening = thickening
        self.shape = shape
        self.boolean = boolean
        self.counts = counts

    @property
    def net(self) -> CyclidicNet:
        return self.thickening.net

    def is_valid(self) -> bool:
        """``BRepCheck_Analyzer`` on :attr:`shape`."""
        return bool(BRepCheck_Analyzer(self.shape).IsValid())

    def volume(self) -> float:
        return _volume(self.shape)

    def groups(self, color=(0.80, 0.80, 0.78)):
        """One ``slab`` group for :func:`cyclidic_cad.occ.export_step`."""
        from .export import Group
        return [Group("slab", [self.shape], color=color, names=["slab"])]


def _all_faces(th: Thickening, tol) -> tuple[list, dict]:
    faces = []
    bottom = [_face(s, tol) for s in patch_surfaces(th.bottom)]
    top = [_face(s, tol) for s in patch_surfaces(th.top)]
    sides = [_face(ruled_surface(a, b, th.net.tol), tol) for a, b in th.sides]
    mitres = [_face(ruled_surface(a, b, th.net.tol), tol) for pair in th.mitres for a, b in pair]
    caps = [_cap(c, tol) for c in th.caps]
    faces = bottom + top + sides + mitres + caps
    return faces, {"bottom": len(bottom), "top": len(top), "sides": len(sides), "mitres": len(mitres),
                   "caps": len(caps)}


def thicken(net: CyclidicNet, thickness: float, side: str = "positive", offset: float | None = None,
            boolean: bool = True, tolerance: float | None = None, check: bool = True) -> ThickShape:
    """The exact solid of ``net`` thickened by ``thickness``.

    Parameters
    ----------
    net:
        An open or closed cyclidic net, with or without creases.
    thickness:
        ``t > 0`` in model units.
    side:
        ``positive`` (``[0, t]`` along the patch normals ``Pu x Pv``), ``negative`` (``[-t, 0]``)
        or ``centre``; ``offset`` (the lower level ``d0``) overrides it.
    boolean:
        Allow the Boolean union for creases whose offsets overlap at a nonzero level; with
        ``False`` such creases raise :class:`ThickeningError` naming the edge.
    check:
        Raise :class:`ThickeningError` if the result fails ``BRepCheck_Analyzer``.

    Raises :class:`~cyclidic_cad.offsets.ThickeningError` (a ``CyclidicInputError``) for offsets
    past a focal point (naming the face) and too sharp creases (naming the edge).
    """
    th = thickening(net, thickness, side, offset)
    tol = (model_tolerance(net.mesh.scale) if tolerance is None else float(tolerance)) * 10
    if len(th.overlaps) == 0:
        faces, counts = _all_faces(th, tol)
        shape = _solid_from_faces(faces, tol, "thicken")
        res = ThickShape(th, shape, False, counts)
    else:
        if not boolean:
            e = int(th.overlaps[0])
            a, b = (int(x) for x in net.mesh.edges[e])
            raise ThickeningError(
                f"edge {a}-{b}: the offsets of the crease's two sides overlap at level "
                f"{th.levels[0] if net.edge_angle[e] > 0 else th.levels[1]:g}; thicken a ridge on its positive side, "
                "a valley on its negative side, or allow the Boolean union (boolean=True)", edge=(a, b))
        res = _thicken_boolean(th, tol)
    if check and not res.is_valid():
        raise ThickeningError("thicken: the thick solid is not valid (BRepCheck_Analyzer)")
    return res


# ---------------------------------------------------------------------- Boolean union of regions
def _regions(net: CyclidicNet) -> np.ndarray:
    """``(m,) int``: smooth region of every face (faces joined across non-crease edges)."""
    return net.mesh.face_components(net.crease_of_edge >= 0)


def _thicken_boolean(th: Thickening, tol) -> ThickShape:
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
    from OCP.TopTools import TopTools_ListOfShape

    from ..offsets import canonical_arcs
    net = th.net
    mesh = net.mesh
    d0, d1 = th.levels
    region = _regions(net)
    ef, es = mesh.edge_faces, mesh.edge_sides
    bottom_s = patch_surfaces(th.bottom)
    top_s = patch_surfaces(th.top)
    on_boundary = set(mesh.boundary_vertices.tolist())
    b_face = np.where(ef[th.side_edges, 0] >= 0, ef[th.side_edges, 0], ef[th.side_edges, 1])
    counts = {"bottom": 0, "top": 0, "sides": 0, "mitres": 0, "caps": 0}
    solids = []
    for r in range(int(region.max()) + 1):
        fs = np.nonzero(region == r)[0]
        faces = [_face(bottom_s[f], tol) for f in fs.tolist()] + [_face(top_s[f], tol) for f in fs.tolist()]
        counts["bottom"] += len(fs)
        counts["top"] += len(fs)
        for (a, b), f in zip(th.sides, b_face.tolist()):
            if region[f] == r:
                faces.append(_face(ruled_surface(a, b, net.tol), tol))
                counts["sides"] += 1
        # crease sides of this region: gap-side half kite up to the bisector cone, then the normal cone
        for e in net.crease_edges.tolist():
            X, Y = int(ef[e, 0]), int(ef[e, 1])
            if region[X] != r and region[Y] != r:
                continue
            phi = float(net.edge_angle[e])
            D, Dother = (d1, d0) if phi > 0 else (d0, d1)
            own = X if region[X] == r else Y
            sx, sy = int(es[e, 0]), int(es[e, 1])
            levD = th.top if D == d1 else th.bottom
            levO = th.top if Dother == d1 else th.bottom
            rows = lambda ps, f, s, rev: canonical_arcs(  # noqa: E731
                ps.edge_homogeneous()[f, s][::-1] if rev else ps.edge_homogeneous()[f, s])
            H0 = rows(net.patches, X, sx, False)
            HX, HY = rows(levD, X, sx, False), rows(levD, Y, sy, True)
            Hown = HX if own == X else HY
            HO = rows(levO, X, sx, False) if own == X else rows(levO, Y, sy, True)
            apex = H0 + ((HX - H0) + (HY - H0)) / (2.0 * np.cos(0.5 * phi) ** 2)
            pieces = []
            if D != 0.0:
                pieces += [(Hown, apex), (apex, H0)]
            if Dother != 0.0:
                pieces.append((H0, HO))
            for a, b in pieces:
                faces.append(_face(ruled_surface(a, b, net.tol), tol))
            counts["mitres"] += len(pieces)
            ends = (int(mesh.faces[X, sx]), int(mesh.faces[X, (sx + 1) % 4]))
            for k, v in ((0, ends[0]), (2, ends[1])):
                if v in on_boundary:
                    if D != 0.0:   # the kite's half: the side face's ruling at v is split at q by sewing
                        pt = lambda H: H[k, :3] / H[k, 3]  # noqa: E731
                        faces.append(_cap([pt(H0), pt(apex), pt(Hown)], tol))
                        counts["caps"] += 1
        solids.append(_solid_from_faces(faces, tol, f"thicken region {r}"))
    if len(solids) == 1:
        return ThickShape(th, solids[0], False, counts)
    args, tools = TopTools_ListOfShape(), TopTools_ListOfShape()
    args.Append(solids[0])
    for s in solids[1:]:
        tools.Append(s)
    fuse = BRepAlgoAPI_Fuse()
    fuse.SetArguments(args)
    fuse.SetTools(tools)
    fuse.SetFuzzyValue(tol)
    fuse.SetRunParallel(False)
    fuse.Build()
    if not fuse.IsDone():
        raise ThickeningError("thicken: the Boolean union of the regions between the creases failed")
    shape = fuse.Shape()
    ex = TopExp_Explorer(shape, TopAbs_SOLID)
    n = 0
    last = None
    while ex.More():
        n += 1
        last = ex.Current()
        ex.Next()
    if n == 1:
        shape = TopoDS.Solid_s(last)
    return ThickShape(th, shape, True, counts)


def _compound(shapes):
    B = BRep_Builder()
    c = TopoDS_Compound()
    B.MakeCompound(c)
    for s in shapes:
        B.Add(c, s)
    return c
