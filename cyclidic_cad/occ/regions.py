"""One OCCT shell over the regions of a :class:`~cyclidic_cad.regions.RegionsResult`.

Built like :func:`cyclidic_cad.occ.shells.build_shell` (one ``TopoDS_Face`` per mesh face, one
``TopoDS_Vertex`` per mesh vertex, never sewn), with the patches of each face's own region
(:func:`cyclidic_cad.regions.combined_patches`):

* a seam edge whose two sides share their arc (``result.shared``) is **one** ``TopoDS_Edge`` with a
  pcurve on each face (the second at the exact Möbius speed), continuity ``C0``, listed in
  :attr:`RegionsShape.seam_edges` with the crease angle measured on the OCCT faces;
* a seam edge whose sides do not meet becomes **two** free edges between the same two vertices,
  one on each face, listed in :attr:`RegionsShape.gap_edges` with the gap: the shell is open there,
  visibly.

>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.regions import build_regions
>>> from cyclidic_cad.occ.regions import build_regions_shell
>>> res = build_regions(primitives.torus(nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6)), [[15, 16, 17, 18, 19]])
>>> sh = build_regions_shell(res)
>>> sh.is_valid(), len(sh.seam_edges), len(sh.gap_edges)
(True, 4, 0)
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from OCP.BRep import BRep_Builder
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_G1
from OCP.gp import gp_Pnt
from OCP.TopAbs import TopAbs_FORWARD, TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Compound, TopoDS_Edge, TopoDS_Face, TopoDS_Shell, TopoDS_Vertex, TopoDS_Wire

from ..regions import combined_patches
from .faces import arc_curves, patch_surfaces, side_pcurve
from .shells import _RHO_IS_ONE, edge_dihedral_angles, model_tolerance

__all__ = ["RegionsShape", "SeamEdge", "GapEdge", "build_regions_shell", "regions_groups"]


class SeamEdge(NamedTuple):
    """A shared seam edge: the one ``TopoDS_Edge``, its seam edge index ``k`` (into
    ``split.edges``), the seam it is on and the crease angle measured on the OCCT faces (radians,
    signed as in :mod:`cyclidic_cad.frames`)."""

    edge: TopoDS_Edge
    k: int
    seam: int
    angle: float


class GapEdge(NamedTuple):
    """A seam edge whose sides do not meet: one free edge per side and the measured gap."""

    edges: tuple
    k: int
    seam: int
    gap: float


class RegionsShape:
    """The shell of all regions.

    Attributes
    ----------
    result: RegionsResult
    shells: list[TopoDS_Shell]
        One shell per piece of faces joined by shared edges: one shell when the gaps do not cut
        the surface apart (BRepCheck refuses a shell whose faces are not connected).
    shape: TopoDS_Shell | TopoDS_Compound
        The shell, or a compound of the shells.
    faces: list[TopoDS_Face]
        ``faces[f]`` for input face ``f``.
    edges_by_mesh_edge: list
        ``TopoDS_Edge`` of each mesh edge, or a pair ``(side 0, side 1)`` on a seam edge whose
        sides do not meet.
    seam_edges: list[SeamEdge]
    gap_edges: list[GapEdge]
    tolerance: float
    """

    def __init__(self, result, shells, faces, edges, primary, tolerance):
        self.result = result
        self.shells = shells
        if len(shells) == 1:
            self.shape = shells[0]
        else:
            B = BRep_Builder()
            self.shape = TopoDS_Compound()
            B.MakeCompound(self.shape)
            for s in shells:
                B.Add(self.shape, s)
        self.faces = faces
        self.edges_by_mesh_edge = edges
        self.primary = primary
        self.tolerance = tolerance
        sp = result.split
        self.seam_edges, self.gap_edges = [], []
        for k, e in enumerate(sp.edges.tolist()):
            if result.shared[k]:
                self.seam_edges.append(SeamEdge(edges[e], k, int(sp.seam[k]), float(self._angle(e).mean())))
            else:
                self.gap_edges.append(GapEdge(edges[e], k, int(sp.seam[k]), float(result.gap[k])))

    def is_valid(self) -> bool:
        """``BRepCheck_Analyzer`` on :attr:`shape`."""
        return bool(BRepCheck_Analyzer(self.shape).IsValid())

    def _angle(self, e: int, samples=(0.1, 0.3, 0.5, 0.7, 0.9)) -> np.ndarray:
        """Signed angle between the two faces' normals along shared mesh edge ``e``, on the OCCT
        surfaces at each face's own pcurve point (as :meth:`NetShape.measured_angles`)."""
        mesh = self.result.split.mesh
        X = int(self.primary[e])
        ef = mesh.edge_faces[e]
        Y = int(ef[1] if ef[0] == X else ef[0])
        return edge_dihedral_angles(self.edges_by_mesh_edge[e], self.faces[X], self.faces[Y], samples)

    def region_shell(self, r: int) -> TopoDS_Shell:
        """The faces of region ``r`` as a shell of their own (the same faces and edges)."""
        B = BRep_Builder()
        s = TopoDS_Shell()
        B.MakeShell(s)
        for f in self.result.split.regions[r].faces.tolist():
            B.Add(s, self.faces[f])
        return s

    def seam_compound(self, gaps: bool = False) -> TopoDS_Compound:
        """The shared seam edges (or, with ``gaps``, both free edges of every gap) as a compound."""
        B = BRep_Builder()
        comp = TopoDS_Compound()
        B.MakeCompound(comp)
        for s in (self.gap_edges if gaps else self.seam_edges):
            for E in (s.edges if gaps else (s.edge,)):
                B.Add(comp, E)
        return comp

    def groups(self, colors=None):
        """STEP groups: ``region 0``, ``region 1``, ... (each region's faces as a shell), ``seams``
        (the shared seam edges) and, where the sides do not meet, ``seam gaps`` (both free edges
        of each gap edge)."""
        from .export import Group
        sp = self.result.split
        pal = colors or [(0.80, 0.80, 0.78), (0.55, 0.70, 0.85), (0.85, 0.70, 0.50), (0.60, 0.80, 0.60),
                         (0.80, 0.60, 0.75)]
        out = [Group(f"region {r}", [self.region_shell(r)], color=pal[r % len(pal)], names=[f"region {r}"])
               for r in range(sp.n_regions)]
        if self.seam_edges:
            out.append(Group("seams", [self.seam_compound()], color=(0.85, 0.15, 0.10),
                             names=[f"seams ({len(self.seam_edges)} shared edges)"]))
        if self.gap_edges:
            worst = max(g.gap for g in self.gap_edges)
            out.append(Group("seam gaps", [self.seam_compound(gaps=True)], color=(0.95, 0.75, 0.0),
                             names=[f"seam gaps ({len(self.gap_edges)} edges, largest {worst:.3g})"]))
        return out


def build_regions_shell(result, tolerance: float | None = None, continuity: bool = True) -> RegionsShape:
    """Build the shell of ``result`` (a :class:`~cyclidic_cad.regions.RegionsResult` with nets):
    shared edges everywhere except on the seam edges whose sides do not meet."""
    if not result.converged:
        raise ValueError(f"the regions have no nets: {result.message}")
    sp = result.split
    mesh = sp.mesh
    tol_obj = result.nets[0].tol
    ps = combined_patches(sp, result.nets, tol_obj)
    tol = model_tolerance(mesh.scale) if tolerance is None else float(tolerance)
    B = BRep_Builder()
    faces = []
    for surface in patch_surfaces(ps):
        F = TopoDS_Face()
        B.MakeFace(F, surface, tol)
        faces.append(F)
    V = mesh.vertices.tolist()
    v_fwd, v_rev = {}, {}
    for v in np.unique(mesh.faces).tolist():
        vx = TopoDS_Vertex()
        B.MakeVertex(vx, gp_Pnt(*V[v]), tol)
        v_fwd[v], v_rev[v] = vx.Oriented(TopAbs_FORWARD), vx.Oriented(TopAbs_REVERSED)
    ef, es = mesh.edge_faces, mesh.edge_sides
    split_edge = np.zeros(mesh.n_edges, dtype=bool)
    split_edge[sp.edges[~result.shared]] = True
    seam_edge = np.zeros(mesh.n_edges, dtype=bool)
    seam_edge[sp.edges] = True
    has0 = ef[:, 0] >= 0
    primary = np.where(has0, ef[:, 0], ef[:, 1])
    pside = np.where(has0, es[:, 0], es[:, 1])
    other = np.where(has0 & ~split_edge, ef[:, 1], -1)
    oside = np.where(has0 & ~split_edge, es[:, 1], -1)
    rho = np.ones(mesh.n_edges)
    inner = other >= 0
    if inner.any():
        rho[inner] = ps.shared_edge_ratio(primary[inner], pside[inner], other[inner], oside[inner])
    EH = ps.edge_homogeneous()
    curves = arc_curves(EH[primary, pside], tol_obj)
    start = mesh.faces[primary, pside]
    end = mesh.faces[primary, (pside + 1) % 4]
    edges = []
    for e in range(mesh.n_edges):
        X, sx, Y, sy = int(primary[e]), int(pside[e]), int(other[e]), int(oside[e])
        E = TopoDS_Edge()
        B.MakeEdge(E, curves[e], tol)
        B.Add(E, v_fwd[int(start[e])])
        B.Add(E, v_rev[int(end[e])])
        B.UpdateEdge(E, side_pcurve(sx, exact_line=np.inf), faces[X], tol)
        if Y >= 0:
            B.UpdateEdge(E, side_pcurve(sy, reverse=True, rho=1.0 / rho[e], exact_line=_RHO_IS_ONE), faces[Y], tol)
            if continuity:
                B.Continuity(E, faces[X], faces[Y], GeomAbs_C0 if seam_edge[e] else GeomAbs_G1)
        if split_edge[e]:
            # the side-1 face gets its own arc, as it runs it (hi -> lo)
            Y1, s1 = int(ef[e, 1]), int(es[e, 1])
            E1 = TopoDS_Edge()
            B.MakeEdge(E1, arc_curves(EH[[Y1], [s1]], tol_obj)[0], tol)
            B.Add(E1, v_fwd[int(mesh.faces[Y1, s1])])
            B.Add(E1, v_rev[int(mesh.faces[Y1, (s1 + 1) % 4])])
            B.UpdateEdge(E1, side_pcurve(s1, exact_line=np.inf), faces[Y1], tol)
            edges.append((E, E1))
        else:
            edges.append(E)
    fe = mesh.face_edges.tolist()
    for f in range(len(faces)):
        W = TopoDS_Wire()
        B.MakeWire(W)
        for k, e in enumerate(fe[f]):
            Ee = edges[e]
            if isinstance(Ee, tuple):
                B.Add(W, Ee[0] if primary[e] == f else Ee[1])
            else:
                B.Add(W, Ee if (primary[e] == f and pside[e] == k) else Ee.Reversed())
        W.Closed(True)
        B.Add(faces[f], W)
        B.NaturalRestriction(faces[f], True)
    # pieces of faces joined through shared edges
    joined = np.nonzero(inner)[0]
    g = coo_matrix((np.ones(len(joined)), (primary[joined], other[joined])), shape=(len(faces), len(faces)))
    npieces, piece = connected_components(g, directed=False)
    shells = []
    for p in range(npieces):
        shell = TopoDS_Shell()
        B.MakeShell(shell)
        for f in np.nonzero(piece == p)[0].tolist():
            B.Add(shell, faces[f])
        shell.Closed(bool(npieces == 1 and mesh.is_closed and not split_edge.any()))
        shells.append(shell)
    return RegionsShape(result, shells, faces, edges, primary, tol)


def regions_groups(result, report: dict | None = None) -> list:
    """The STEP groups of :meth:`RegionsShape.groups` for ``result``; with ``report`` (a build
    report) also records ``shell_valid``, ``shells``, ``seam_edges_shared``, ``seam_gap_edges`` and
    the crease angles measured on the OCCT faces (``seam_angles_deg_occ``).  ``cyclidic-cad build
    --seams`` uses it for the surface of the fabricated build."""
    shape = build_regions_shell(result)
    if report is not None:
        report.update({"shell_valid": bool(shape.is_valid()), "shells": len(shape.shells),
                       "seam_edges_shared": len(shape.seam_edges), "seam_gap_edges": len(shape.gap_edges),
                       "seam_angles_deg_occ": [float(np.degrees(e.angle)) for e in shape.seam_edges]})
    return shape.groups()
