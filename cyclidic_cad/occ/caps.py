"""Cap faces closing the openings of a net's OCCT shell (:mod:`cyclidic_cad.openings`).

Each cap is one ``TopoDS_Face`` on an exact ``Geom_SphericalSurface`` (or ``Geom_Plane``)
bounded by the opening's loop of the shell's **own** ``TopoDS_Edge`` objects (the exact arcs of
the ring's patches): the cap shares the edges, no sewing.  The sphere's seam and poles are put
away from the cap (the cap's middle sits on the equator at ``u = pi``).  The pcurves of the
loop edges on the cap are computed by ``ShapeFix_Edge`` (projection, within the model
tolerance); the 3D curves stay the exact arcs.  An exact cap is tangent to the net along the
loop (see :mod:`cyclidic_cad.openings.caps`), and the edges record ``G1`` there when the
measured normal jump is below ``tol.angle``, ``C0`` otherwise.

A cap is only built when its gap (``Cap.gap``) is within the model tolerance; otherwise
:func:`cap_shell` raises ``ValueError`` naming the opening — a cap that does not meet its
arcs is never put into a shell silently.
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepLib import BRepLib
from OCP.Geom import Geom_Plane, Geom_SphericalSurface
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_G1
from OCP.gp import gp_Ax3, gp_Dir, gp_Pnt
from OCP.ShapeFix import ShapeFix_Edge, ShapeFix_Face
from OCP.TopoDS import TopoDS_Face, TopoDS_Shell, TopoDS_Wire

__all__ = ["CappedShell", "cap_shell"]


class CappedShell:
    """A net's shell with its openings capped.

    Attributes
    ----------
    netshape: the :class:`~cyclidic_cad.occ.shells.NetShape` of the net (its faces, edges).
    shell: TopoDS_Shell — the net's faces and the caps.
    cap_faces: list[TopoDS_Face] — one per opening.
    cap_edges: list[list[int]] — per cap, the mesh edges of its loop (shared with the ring).
    """

    def __init__(self, netshape, shell, cap_faces, cap_edges):
        self.netshape = netshape
        self.shell = shell
        self.shape = shell
        self.cap_faces = cap_faces
        self.cap_edges = cap_edges

    def is_valid(self) -> bool:
        return bool(BRepCheck_Analyzer(self.shell).IsValid())

    def groups(self, cap_color=(0.55, 0.70, 0.85)):
        """Named groups for :func:`cyclidic_cad.occ.export_step`: the net's, plus ``caps``."""
        g = self.netshape.groups()
        from .export import Group
        g.append(Group("caps", list(self.cap_faces), color=cap_color,
                       names=[f"cap {i}" for i in range(len(self.cap_faces))]))
        return g


def _surface(cap):
    c = gp_Pnt(*map(float, cap.centre))
    if cap.kind == "plane":
        return Geom_Plane(gp_Ax3(c, gp_Dir(*map(float, cap.normal))))
    d = np.asarray(cap.normal, dtype=float)
    helper = np.array([1.0, 0, 0]) if abs(d[0]) < 0.9 else np.array([0, 1.0, 0])
    z = np.cross(d, helper)
    z /= np.linalg.norm(z)
    # X = -d: the cap's middle (centre + R d) is at u = pi, v = 0, far from seam and poles
    return Geom_SphericalSurface(gp_Ax3(c, gp_Dir(*z), gp_Dir(*(-d))), float(cap.radius))


def cap_shell(netshape, openings, caps, continuity: bool = True) -> CappedShell:
    """Add one cap face per opening to the shell of ``netshape`` (built by
    :func:`cyclidic_cad.occ.build_shell` from the net of :func:`cyclidic_cad.openings.build_openings`),
    sharing the loop edges.  ``openings``: the ``Opening`` list, ``caps``: the matching ``Cap`` list."""
    net = netshape.net
    mesh = net.mesh
    tol = netshape.tolerance
    B = BRep_Builder()
    cap_faces, cap_edges = [], []
    for o, cap in zip(openings, caps):
        if not cap.gap <= tol:
            raise ValueError(f"the {cap.kind} cap of the opening at vertex {int(o.centres[0])} misses its boundary "
                             f"arcs by {cap.gap:.3g} (> {tol:.1g}): build the openings with caps={cap.kind!r}")
        surf = _surface(cap)
        W = TopoDS_Wire()
        B.MakeWire(W)
        loop = o.loop
        L = len(loop)
        es = []
        for i in range(L):
            e = mesh.edge_index(int(loop[i]), int(loop[(i + 1) % L]))
            es.append(e)
            E = netshape.edges_by_mesh_edge[e]
            B.Add(W, E if int(netshape.edge_start[e]) == int(loop[i]) else E.Reversed())
        W.Closed(True)
        F = TopoDS_Face()
        B.MakeFace(F, surf, tol)
        # orientation: the net's normal side must be the cap's normal side
        g = np.mean(mesh.vertices[loop], axis=0)
        natural = (g - np.asarray(cap.centre)) if cap.kind == "sphere" else np.asarray(cap.normal)
        agree = float(natural @ np.asarray(cap.normal)) > 0
        B.Add(F, W if agree else W.Reversed())
        fixe = ShapeFix_Edge()
        for e in es:
            fixe.FixAddPCurve(netshape.edges_by_mesh_edge[e], F, False, tol)
        sff = ShapeFix_Face(F)
        sff.SetPrecision(tol)
        sff.FixOrientation()
        F = sff.Face()
        if not agree:
            F.Reverse()
        BRepLib.SameParameter_s(F, tol)
        if continuity:
            fs = net.mesh.edge_faces
            for e in es:
                f = int(fs[e][fs[e] >= 0][0])
                B.Continuity(netshape.edges_by_mesh_edge[e], netshape.faces[f], F, GeomAbs_G1 if cap.gap <= tol
                             else GeomAbs_C0)
        cap_faces.append(F)
        cap_edges.append(es)
    shell = TopoDS_Shell()
    B.MakeShell(shell)
    for F in netshape.faces:
        B.Add(shell, F)
    for F in cap_faces:
        B.Add(shell, F)
    return CappedShell(netshape, shell, cap_faces, cap_edges)


def cap_panel_solid(shell, tol: float | None = None):
    """The curved cap panel :class:`~cyclidic_cad.fabrication.caps.CapShell` as an OCCT solid:
    two exact concentric ``Geom_SphericalSurface`` faces (the cap sphere offset by the panel
    offsets) bounded by the exact boundary arcs scaled about the centre, and one ruled face per
    arc joining its two copies (the radial cone over the arc, apex at the centre), sewn."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeSolid, BRepBuilderAPI_MakeWire, \
        BRepBuilderAPI_Sewing
    from OCP.BRepFill import BRepFill
    from OCP.GC import GC_MakeArcOfCircle
    from OCP.ShapeFix import ShapeFix_Solid
    from OCP.TopoDS import TopoDS
    c = np.asarray(shell.centre, dtype=float)
    scale = float(np.abs(shell.arcs - c).max()) + shell.radius
    tol = 1e-9 * scale if tol is None else float(tol)
    pole = shell.arcs[:, 1].mean(axis=0) - c
    pole /= np.linalg.norm(pole)
    helper = np.array([1.0, 0, 0]) if abs(pole[0]) < 0.9 else np.array([0, 1.0, 0])
    z = np.cross(pole, helper)
    z /= np.linalg.norm(z)

    def arc_edges(d):
        out = []
        for a, m, b in shell.arcs_at(d):
            arc = GC_MakeArcOfCircle(gp_Pnt(*a), gp_Pnt(*m), gp_Pnt(*b)).Value()
            out.append(BRepBuilderAPI_MakeEdge(arc).Edge())
        return out

    def sphere_face(edges, radius):
        surf = Geom_SphericalSurface(gp_Ax3(gp_Pnt(*c), gp_Dir(*z), gp_Dir(*(-pole))), float(radius))
        from OCP.BRepGProp import BRepGProp
        from OCP.GProp import GProp_GProps
        mw = BRepBuilderAPI_MakeWire()
        for e in edges:
            mw.Add(e)
        best = None
        for W in (mw.Wire(), TopoDS.Wire_s(mw.Wire().Reversed())):   # the cap is the smaller piece
            F = BRepBuilderAPI_MakeFace(surf, W, True).Face()
            fixe = ShapeFix_Edge()
            for e in edges:
                fixe.FixAddPCurve(e, F, False, tol)
            sff = ShapeFix_Face(F)
            sff.SetPrecision(tol)
            sff.Perform()
            F = sff.Face()
            p = GProp_GProps()
            BRepGProp.SurfaceProperties_s(F, p)
            if p.Mass() > 0 and (best is None or p.Mass() < best[0]):   # negative: the face is turned over
                best = (p.Mass(), F)
        return best[1]

    r_lo, r_hi = (shell.radius + shell.sign * shell.lower, shell.radius + shell.sign * shell.upper)
    inner, outer = arc_edges(shell.lower), arc_edges(shell.upper)
    sew = BRepBuilderAPI_Sewing(tol)
    sew.Add(sphere_face(inner, r_lo))
    sew.Add(sphere_face(outer, r_hi))
    for a, b in zip(inner, outer):
        sew.Add(BRepFill.Face_s(a, b))
    sew.Perform()
    sh = TopoDS.Shell_s(sew.SewedShape())
    solid = BRepBuilderAPI_MakeSolid(sh).Solid()
    fix = ShapeFix_Solid(solid)
    fix.SetPrecision(tol)
    fix.Perform()
    from OCP.BRepLib import BRepLib as _BL
    out = TopoDS.Solid_s(fix.Solid()) if fix.Solid().ShapeType().name == "TopAbs_SOLID" else solid
    _BL.OrientClosedSolid_s(out)
    return out
