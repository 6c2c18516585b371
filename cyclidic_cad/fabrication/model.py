"""The fabrication model of a cyclidic net: panels, beams, curved members, nodes, report.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=8, nv=6, u_range=(0, 2), v_range=(0, 2)))
>>> model = fabricate(net, FabricationSpec(counts=2, members=True, beams="interior", nodes="net"))
>>> len(model.panels), len(model.beams), len(model.members), len(model.nodes)
(192, 192, 110, 63)
>>> r = model.report()
>>> r.worst_torsion < 1e-9 and r.worst_panel_planarity < 1e-9
True
"""
from __future__ import annotations

import csv
import io
from dataclasses import asdict, dataclass, field

import numpy as np

from ..arcs import arc_circle
from ..atomic import atomic_write_text
from ..net import CyclidicNet
from ..tolerance import Tolerance
from .layout import PanelLayout, panel_layout
from .solids import FabricationError, MemberSet, NodeSet, PlanarSolids, beam_solids, member_set, panel_solids

__all__ = ["FabricationSpec", "FabricationModel", "FabricationReport", "fabricate", "BEAM_FAMILIES", "COLORS"]

BEAM_FAMILIES = ("all", "none", "boundaries", "interior", "u", "v")

#: default group colours (RGB in [0, 1])
COLORS = {"panels": (0.55, 0.75, 0.90), "beams": (0.45, 0.45, 0.50), "members": (0.70, 0.35, 0.15),
          "nodes": (0.20, 0.20, 0.22)}


@dataclass(frozen=True)
class FabricationSpec:
    """What to build.  Lengths in model units; offsets are signed distances along the node axes
    (the patches' normals).

    Layout: ``counts`` / ``target`` as in :func:`~cyclidic_cad.fabrication.panel_layout`.
    Panels: between ``panel_offset`` and ``panel_offset + panel_thickness``, ``joint_gap`` wide
    joints (0 = panels touch).  Beams: on the panel edges of family ``beams`` (``"all"``,
    ``"none"``, ``"boundaries"`` = on patch boundaries, ``"interior"`` = inside patches, ``"u"``
    / ``"v"`` = one curvature direction), spanning ``[beam_offset, beam_offset + beam_height]``
    (default: just below the base surface), ``beam_width`` wide, ``beam_joint`` ``"mitre"`` or
    ``"square"``.  Members: curved members on every patch boundary arc when ``members``
    (dimensions default to the beams').  Nodes: ``"none"``, ``"net"`` (net vertices) or
    ``"all"`` (every panel vertex): cylinders of ``node_radius`` along the node axes spanning the
    beams' height (or ``node_offset`` / ``node_height``).
    """

    counts: object = 1
    target: float | None = None
    panel_thickness: float = 0.02
    panel_offset: float = 0.0
    joint_gap: float = 0.0
    panels: bool = True
    beams: str = "all"
    beam_height: float = 0.1
    beam_width: float = 0.02
    beam_offset: float | None = None
    beam_joint: str = "mitre"
    members: bool = False
    member_height: float | None = None
    member_width: float | None = None
    member_offset: float | None = None
    nodes: str = "none"
    node_radius: float | None = None
    node_height: float | None = None
    node_offset: float | None = None

    def __post_init__(self):
        if self.beams not in BEAM_FAMILIES:
            raise FabricationError(f"beams must be one of {BEAM_FAMILIES}, got {self.beams!r}", parameter="beams")
        if self.nodes not in ("none", "net", "all"):
            raise FabricationError(f"nodes must be 'none', 'net' or 'all', got {self.nodes!r}", parameter="nodes")
        for name in ("panel_thickness", "beam_height", "beam_width"):
            if not getattr(self, name) > 0:
                raise FabricationError(f"{name} must be positive, got {getattr(self, name)}", parameter=name)
        if not self.joint_gap >= 0:
            raise FabricationError(f"joint_gap must be >= 0, got {self.joint_gap}", parameter="joint_gap")

    @property
    def beam_range(self):
        lo = -self.beam_height if self.beam_offset is None else self.beam_offset
        return lo, lo + self.beam_height

    @property
    def member_range(self):
        h = self.beam_height if self.member_height is None else self.member_height
        lo = -h if self.member_offset is None else self.member_offset
        return lo, lo + h


@dataclass
class FabricationReport:
    """Counts, invariants and quantities of a fabrication model (see :meth:`table`)."""

    patches: int
    panels: int
    panel_vertices: int
    beams: int
    members: int
    nodes: int
    crease_edges: int
    worst_panel_planarity: float
    worst_panel_circularity: float
    worst_offset_planarity: float
    worst_offset_parallelism: float
    worst_torsion: float
    worst_offset_distance_error: float
    seam_gap: float
    strip_closure_error: float
    min_panel_edge: float
    max_panel_edge: float
    min_panel_area: float
    max_panel_area: float
    total_glass_area: float
    min_beam_length: float
    max_beam_length: float
    total_beam_length: float
    total_member_length: float
    worst_solid_planarity: float
    min_solid_volume: float
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)

    def table(self) -> str:
        rows = []
        for k, v in self.as_dict().items():
            if k == "extra":
                continue
            rows.append(f"{k:30s} {v:.6g}" if isinstance(v, float) else f"{k:30s} {v}")
        return "\n".join(rows)


class FabricationModel:
    """Panels, beams, members and nodes of a :class:`PanelLayout`, all kernel-neutral."""

    def __init__(self, layout: PanelLayout, spec: FabricationSpec):
        self.layout = layout
        self.spec = spec
        self.tol = layout.tol
        self._check_offsets()
        self.panels = self._panels() if spec.panels else None
        self.beam_edges = self._beam_edges()
        self.beams = self._beams()
        self.members = self._members() if spec.members else None
        self.nodes = self._nodes()

    def _check_offsets(self):
        s = self.spec
        used = []
        if s.panels:
            used += [("panel", s.panel_offset), ("panel", s.panel_offset + s.panel_thickness)]
        if s.beams != "none":
            used += [("beam", d) for d in s.beam_range]
        for what, d in used:
            bad = self.layout.offset_flips(d)
            if bad.size:
                p = int(bad[0])
                raise FabricationError(
                    f"the {what} offset {d:g} is beyond a focal distance of the surface at panel {p} "
                    f"(patch {self.layout.panel_patch[p]}, {bad.size} panels): the offset panel turns over; "
                    "use a smaller offset/height", face=int(self.layout.panel_patch[p]), parameter=f"{what}_offset")

    # ------------------------------------------------------------------ names
    def panel_names(self) -> list:
        f, (i, j) = self.layout.panel_patch, self.layout.panel_cell.T
        return [f"panel_p{a}_u{b}_v{c}" for a, b, c in zip(f.tolist(), i.tolist(), j.tolist())]

    def edge_names(self, edges) -> list:
        """Stable names ``beam_p<patch>_u<i>_v<j>`` (along u: segment ``i`` on v-line ``j``) or
        ``beam_p<patch>_v<j>_u<i>`` (along v), in the lower-numbered patch containing the edge."""
        lay = self.layout
        pm = lay.mesh
        ef, es = pm.edge_faces[edges], pm.edge_sides[edges]
        patch = np.where(ef >= 0, lay.panel_patch[np.maximum(ef, 0)], np.iinfo(np.int64).max)
        pick = np.argmin(patch, axis=1)
        r = np.arange(len(edges))
        face, side = ef[r, pick], es[r, pick]
        p = lay.panel_patch[face]
        i, j = lay.panel_cell[face].T
        out = []
        for pp, ii, jj, s in zip(p.tolist(), i.tolist(), j.tolist(), side.tolist()):
            if s == 0:
                out.append(f"beam_p{pp}_u{ii}_v{jj}")
            elif s == 2:
                out.append(f"beam_p{pp}_u{ii}_v{jj + 1}")
            elif s == 1:
                out.append(f"beam_p{pp}_v{jj}_u{ii + 1}")
            else:
                out.append(f"beam_p{pp}_v{jj}_u{ii}")
        return out

    def vertex_names(self, verts) -> list:
        """``node_p<patch>_u<i>_v<j>``: the grid point in the lowest-numbered patch holding it."""
        lay = self.layout
        owner = {}
        for f in range(len(lay.grid_ids) - 1, -1, -1):
            g = lay.grid_ids[f]
            ii, jj = np.meshgrid(np.arange(g.shape[0]), np.arange(g.shape[1]), indexing="ij")
            for v, a, b in zip(g.reshape(-1).tolist(), ii.reshape(-1).tolist(), jj.reshape(-1).tolist()):
                owner[v] = (f, a, b)
        return ["node_p{}_u{}_v{}".format(*owner[int(v)]) for v in verts]

    # ------------------------------------------------------------------ parts
    def _panels(self) -> PlanarSolids:
        s = self.spec
        lay = self.layout
        return panel_solids(lay.mesh.quads, lay.corner_axes, s.panel_offset, s.panel_offset + s.panel_thickness,
                            s.joint_gap, self.panel_names())

    def _beam_edges(self) -> np.ndarray:
        lay = self.layout
        fam = self.spec.beams
        n = lay.mesh.n_edges
        on_net = lay.edge_net_edge >= 0
        sel = {"all": np.ones(n, bool), "none": np.zeros(n, bool), "boundaries": on_net, "interior": ~on_net,
               "u": lay.edge_direction == 0, "v": lay.edge_direction == 1}[fam]
        return np.nonzero(sel)[0]

    def _beams(self) -> PlanarSolids | None:
        if not len(self.beam_edges):
            return None
        lay = self.layout
        e = self.beam_edges
        E = lay.mesh.edges[e]
        V = lay.mesh.vertices
        ax = lay.edge_axes[e]
        keys = lay.edge_axis_keys[e]
        lo, hi = self.spec.beam_range
        return beam_solids(V[E[:, 0]], V[E[:, 1]], ax[:, 0], ax[:, 1], keys[:, 0], keys[:, 1], lo, hi,
                           self.spec.beam_width, self.spec.beam_joint, self.edge_names(e))

    def _members(self) -> MemberSet:
        lay = self.layout
        net = lay.net
        mesh = net.mesh
        E = mesh.edges
        t = net.edge_tangents()
        x0, x1 = mesh.vertices[E[:, 0]], mesh.vertices[E[:, 1]]
        # net vertex -> panel vertex: net vertices keep their positions in the grid corners
        pv = np.full(mesh.n_vertices, -1, dtype=np.int64)
        for f in range(mesh.n_faces):
            g = lay.grid_ids[f]
            pv[mesh.faces[f]] = [g[0, 0], g[-1, 0], g[-1, -1], g[0, -1]]
        n0 = lay.vertex_axes[pv[E[:, 0]]]
        # on a crease edge the member takes the bisector of the two sides' normals.  An arc
        # leaving a crease vertex across the crease lies in one side; there the bisector
        # b = cos(phi/2) n_side +- sin(phi/2) t_arc (all three are perpendicular to the crease),
        # so projecting b perpendicular to the arc's tangent gives exactly that side's normal.
        centre, radius = arc_circle(x0, t, x1)
        chord = x1 - x0
        axis = np.cross(t, chord)
        an = np.linalg.norm(axis, axis=1)
        straight = ~np.isfinite(radius) | (an <= self.tol.angle * np.linalg.norm(chord, axis=1))
        axis[~straight] /= an[~straight, None]
        angle = np.where(straight, 0.0, net.arc_angles())
        centre = np.where(straight[:, None], x0, centre)
        names = self._member_names()
        lo, hi = self.spec.member_range
        w = self.spec.beam_width if self.spec.member_width is None else self.spec.member_width
        # project the node axis into the meridian plane (it is there up to rounding)
        n0 = n0 - np.einsum("ij,ij->i", n0, t)[:, None] * t
        n0 /= np.linalg.norm(n0, axis=1, keepdims=True)
        return member_set(x0, x1, t, n0, centre, axis, angle, lo, hi, w, names, self.tol.angle)

    def _member_names(self) -> list:
        mesh = self.layout.net.mesh
        ef, es = mesh.edge_faces, mesh.edge_sides
        big = np.iinfo(np.int64).max
        pick = np.argmin(np.where(ef >= 0, ef, big), axis=1)
        r = np.arange(mesh.n_edges)
        return [f"member_p{f}_s{s}" for f, s in zip(ef[r, pick].tolist(), es[r, pick].tolist())]

    def _nodes(self) -> NodeSet | None:
        s = self.spec
        if s.nodes == "none":
            return None
        lay = self.layout
        if s.nodes == "all":
            verts = np.arange(lay.mesh.n_vertices)
        else:
            verts = np.unique(np.concatenate([[g[0, 0], g[-1, 0], g[-1, -1], g[0, -1]] for g in lay.grid_ids]))
        lo, hi = s.beam_range
        if s.node_offset is not None:
            lo = s.node_offset
        h = (hi - lo) if s.node_height is None else s.node_height
        r = s.node_radius if s.node_radius is not None else 0.75 * s.beam_width
        ax = lay.vertex_axes[verts]
        return NodeSet(self.vertex_names(verts), lay.mesh.vertices[verts] + lo * ax, ax, float(r), float(h))

    # ------------------------------------------------------------------ report
    def report(self) -> FabricationReport:
        lay = self.layout
        pm = lay.mesh
        s = self.spec
        L = pm.edge_lengths()
        q = pm.quads
        area = 0.5 * np.linalg.norm(np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]), axis=1)
        # offsets at every distance used
        dists = sorted({0.0, s.panel_offset, s.panel_offset + s.panel_thickness, *s.beam_range})
        off_planar = off_par = off_err = 0.0
        n_base = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
        n_base /= np.linalg.norm(n_base, axis=1, keepdims=True)
        for d in dists:
            if d == 0.0:
                continue
            om = lay.offset_mesh(d)
            off_planar = max(off_planar, float(om.planarity_residuals().max()))
            oq = om.quads
            n_off = np.cross(oq[:, 2] - oq[:, 0], oq[:, 3] - oq[:, 1])
            n_off /= np.linalg.norm(n_off, axis=1, keepdims=True)
            ang = np.arctan2(np.linalg.norm(np.cross(n_off, n_base), axis=1), np.einsum("ij,ij->i", n_off, n_base))
            off_par = max(off_par, float(ang.max()))
            dist = np.linalg.norm(om.vertices - pm.vertices[lay.side_vertex], axis=1)
            off_err = max(off_err, float(np.abs(dist - abs(d)).max()))
        solids = [x for x in (self.panels, self.beams) if x is not None]
        sp = max((float(x.planarity().max()) for x in solids), default=0.0)
        vmin = min((float(x.data["volume"].min()) for x in solids), default=float("nan"))
        bl = self.beams.data["length"] if self.beams is not None else np.zeros(0)
        return FabricationReport(
            patches=lay.net.mesh.n_faces, panels=pm.n_faces if self.panels is not None else 0,
            panel_vertices=pm.n_vertices, beams=len(self.beams) if self.beams is not None else 0,
            members=len(self.members) if self.members is not None else 0,
            nodes=len(self.nodes) if self.nodes is not None else 0,
            crease_edges=int(lay.edge_on_crease.sum()),
            worst_panel_planarity=float(pm.planarity_residuals().max()),
            worst_panel_circularity=float(pm.circularity_residuals().max()),
            worst_offset_planarity=off_planar, worst_offset_parallelism=off_par,
            worst_torsion=float(lay.torsion().max()), worst_offset_distance_error=off_err,
            seam_gap=lay.seam_gap, strip_closure_error=lay.closure_error,
            min_panel_edge=float(L.min()), max_panel_edge=float(L.max()),
            min_panel_area=float(area.min()), max_panel_area=float(area.max()),
            total_glass_area=float(area.sum()),
            min_beam_length=float(bl.min()) if len(bl) else 0.0, max_beam_length=float(bl.max()) if len(bl) else 0.0,
            total_beam_length=float(bl.sum()),
            total_member_length=float(self.members.data["arc_length"].sum()) if self.members is not None else 0.0,
            worst_solid_planarity=sp, min_solid_volume=vmin)

    def cutting_list(self) -> str:
        """CSV text: one row per panel, beam and member with its id and dimensions."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["id", "kind", "length", "overall_length", "width", "height_or_thickness", "area", "volume",
                    "edge0", "edge1", "edge2", "edge3", "radius", "angle_deg", "mitre0_plus", "mitre0_minus",
                    "mitre1_plus", "mitre1_minus"])
        g = lambda x: f"{x:.6f}"  # noqa: E731
        if self.panels is not None:
            d = self.panels.data
            for i, name in enumerate(self.panels.names):
                w.writerow([name, "panel", "", "", "", g(d["thickness"][i]), g(d["area"][i]), g(d["volume"][i]),
                            *(g(d[f"edge{s}"][i]) for s in range(4)), "", "", "", "", "", ""])
        if self.beams is not None:
            d = self.beams.data
            for i, name in enumerate(self.beams.names):
                w.writerow([name, "beam", g(d["length"][i]), g(d["overall_length"][i]), g(d["width"][i]),
                            g(d["height"][i]), "", g(d["volume"][i]), "", "", "", "", "", "",
                            *(f"{d[k][i]:.3f}" for k in ("mitre0_plus", "mitre0_minus", "mitre1_plus",
                                                         "mitre1_minus"))])
        if self.members is not None:
            d = self.members.data
            for i, name in enumerate(self.members.names):
                w.writerow([name, "member", g(d["arc_length"][i]), "", g(d["width"][i]), g(d["height"][i]), "", "",
                            "", "", "", "", g(d["radius"][i]) if np.isfinite(d["radius"][i]) else "inf",
                            f"{d['angle_deg'][i]:.6f}", "", "", "", ""])
        return buf.getvalue()

    def write_cutting_list(self, path) -> str:
        atomic_write_text(path, self.cutting_list())
        return str(path)


def fabricate(net_or_layout, spec: FabricationSpec | None = None, tol: Tolerance | None = None) -> FabricationModel:
    """Build the fabrication model of a :class:`~cyclidic_cad.CyclidicNet` (or of an existing
    :class:`PanelLayout`, whose counts are then kept)."""
    spec = spec or FabricationSpec()
    if isinstance(net_or_layout, PanelLayout):
        lay = net_or_layout
    elif isinstance(net_or_layout, CyclidicNet):
        lay = panel_layout(net_or_layout, spec.counts, target=spec.target, tol=tol)
    else:
        raise TypeError("fabricate needs a CyclidicNet or a PanelLayout")
    return FabricationModel(lay, spec)
