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
from .joints import arc_extremes, arc_parameters, convex_slab_max, cylinder_support, polyhedron_edges
from .layout import PanelLayout, panel_layout
from .solids import (BEAM_FACES, FabricationError, MemberSet, NodeSet, PlanarSolids, beam_solids, member_profiles,
                     member_set, panel_solids, rotate_about)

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
    (dimensions default to the beams'); they replace the straight beams on the patch
    boundaries (no beam is built on a panel edge where a member runs; ``members=False`` for
    straight beams there).  Nodes: ``"none"``, ``"net"`` (net vertices) or ``"all"`` (every
    panel vertex): cylinders of ``node_radius`` along the node axes spanning the beams' height
    (or ``node_offset`` / ``node_height``).

    ``panel_thickness``, ``beam_height``, ``beam_width`` left ``None`` are derived from the
    shortest panel edge ``L`` (:func:`derived_dimensions`: width ``0.08 L``, height ``2.5 x``
    width, thickness ``0.5 x`` width, two significant digits) and listed in the report's
    ``extra["derived"]``.

    The solids fit (see ``docs/fabrication.md``): beam tops follow the bottoms of the two panels
    they carry; members are lowered by the sagitta of the boundary arcs over the panel chords;
    beams end against the members they meet, members end against the members that run through
    a net vertex, node cylinders are kept clear of (and their tops under) the parts they join.
    """

    counts: object = 1
    target: float | None = None
    panel_thickness: float | None = None
    panel_offset: float = 0.0
    joint_gap: float = 0.0
    panels: bool = True
    beams: str = "all"
    beam_height: float | None = None
    beam_width: float | None = None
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
            if getattr(self, name) is not None and not getattr(self, name) > 0:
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


def derived_dimensions(layout: PanelLayout) -> dict:
    """Beam width ``0.08 L`` (``L`` the shortest panel edge), beam height ``2.5 x`` and panel
    thickness ``0.5 x`` the width, rounded to two significant digits: what a model gets when
    the user gives no dimensions, so that it builds at any scale and unit."""
    L = float(layout.mesh.edge_lengths().min())
    w = 0.08 * L
    w = float(f"{w:.2g}")
    return {"beam_width": w, "beam_height": float(f"{2.5 * w:.2g}"), "panel_thickness": float(f"{0.5 * w:.2g}")}


def _resolve(spec: FabricationSpec, layout: PanelLayout):
    """``spec`` with the missing dimensions derived from the panel size, and those names."""
    from dataclasses import replace
    missing = [k for k in ("panel_thickness", "beam_height", "beam_width") if getattr(spec, k) is None]
    if not missing:
        return spec, {}
    d = derived_dimensions(layout)
    got = {k: d[k] for k in missing}
    return replace(spec, **got), got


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
        self.spec, self.derived = _resolve(spec, layout)
        self.requested_spec = spec
        self.tol = layout.tol
        self.fit = {}
        self._check_offsets()
        self.panels = self._panels() if spec.panels else None
        self.beam_edges = self._beam_edges()
        self._node_vertices = self._node_vertex_ids()
        self.nodes = self._nodes()
        self.members = self._members() if spec.members else None
        self.beams = self._beams()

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
        # on a crease both panels take the plane through the edge and the bisector axes (a mitre)
        dirs = lay.corner_axes + np.roll(lay.corner_axes, -1, axis=1)
        cr = lay.edge_on_crease[lay.mesh.face_edges]
        if cr.any():
            va = lay.vertex_axes[lay.mesh.faces]
            bis = va + np.roll(va, -1, axis=1)
            dirs[cr] = bis[cr]
        return panel_solids(lay.mesh.quads, lay.corner_axes, s.panel_offset, s.panel_offset + s.panel_thickness,
                            s.joint_gap, self.panel_names(), side_dirs=dirs)

    def _beam_edges(self) -> np.ndarray:
        lay = self.layout
        fam = self.spec.beams
        n = lay.mesh.n_edges
        on_net = lay.edge_net_edge >= 0
        sel = {"all": np.ones(n, bool), "none": np.zeros(n, bool), "boundaries": on_net, "interior": ~on_net,
               "u": lay.edge_direction == 0, "v": lay.edge_direction == 1}[fam]
        if self.spec.members:
            # the curved members run on the patch boundaries: no straight beam duplicates them
            self.fit["beams_replaced_by_members"] = int(np.count_nonzero(sel & on_net))
            sel = sel & ~on_net
        return np.nonzero(sel)[0]

    def _panel_normals(self) -> np.ndarray:
        """``(P, 3)``: unit normals of the base panels (the panels' bottom and top planes are
        parallel to them), oriented along the node axes."""
        q = self.layout.mesh.quads
        n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def _beams(self) -> PlanarSolids | None:
        if not len(self.beam_edges):
            return None
        lay = self.layout
        e = self.beam_edges
        k = len(e)
        pm = lay.mesh
        E = pm.edges[e]
        V = pm.vertices
        ax = lay.edge_axes[e]
        keys = lay.edge_axis_keys[e]
        lo, hi = self.spec.beam_range
        w = self.spec.beam_width
        p0, p1 = V[E[:, 0]], V[E[:, 1]]
        # top faces: the bottoms of the panels on the + and - side of the central plane
        pn = self._panel_normals()
        ef = pm.edge_faces[e]
        c = np.cross(p1 - p0, ax[:, 0] + ax[:, 1])
        cen = pm.quads.mean(axis=1)
        f_a = np.where(ef[:, 0] >= 0, ef[:, 0], ef[:, 1])
        f_b = np.where(ef[:, 1] >= 0, ef[:, 1], ef[:, 0])
        a_plus = np.einsum("ij,ij->i", cen[f_a] - p0, c) > 0
        top = np.empty((k, 2, 3))
        top[:, 0] = np.where(a_plus[:, None], pn[f_a], pn[f_b])
        top[:, 1] = np.where(a_plus[:, None], pn[f_b], pn[f_a])
        names = self.edge_names(e)
        build = lambda st: beam_solids(p0, p1, ax[:, 0], ax[:, 1], keys[:, 0], keys[:, 1], lo, hi, w,  # noqa: E731
                                       self.spec.beam_joint, names, top_normals=top, stops=st,
                                       stop_in_mitre=np.ones(2 * k, bool))
        # ---- stops: against members, node cylinders, and (no members) the beams along a crease
        P = np.r_[p0, p1]
        A = np.r_[ax[:, 0], ax[:, 1]]
        D = np.r_[p1 - p0, p0 - p1]
        Dp = D - np.einsum("ij,ij->i", D, A)[:, None] * A
        Dp /= np.linalg.norm(Dp, axis=1, keepdims=True)
        vid = np.r_[E[:, 0], E[:, 1]]
        req = np.full(2 * k, -np.inf)
        if self.members is not None:
            ms = self.members
            inc = self._vertex_net_edges()
            jj = [(j, me) for j in np.nonzero(np.isin(vid, list(inc)))[0].tolist() for me in inc[int(vid[j])]]
            if jj:
                J, ME = np.array(jj).T
                np.maximum.at(req, J, self._member_extents_near(ms, ME, P[J], Dp[J], w + (hi - lo)))
        if self.nodes is not None:
            nid = self._node_index()
            have = nid[vid] >= 0
            j = np.nonzero(have)[0]
            nd = self.nodes
            ni = nid[vid[j]]
            req[j] = np.maximum(req[j], cylinder_support(nd.base[ni], nd.axis[ni], nd.radius, nd.heights()[ni], Dp[j]))
        stops = np.full((2 * k, 4), np.nan)
        fin = np.isfinite(req)
        stops[fin, :3] = -Dp[fin]
        stops[fin, 3] = -req[fin]
        if self.members is not None:
            # an end on one member (no node there) whose side towards the beam is a plane (a
            # straight member's sides; a curved member's side swept by a segment perpendicular
            # to its circle's axis) bears on it: its end plane is that face's plane, the whole
            # member lying beyond it, so they touch in a face.  A cone side can only be touched
            # by a plane along a line: there the stop stays square to the beam about its axis.
            nodes_at = (self._node_index()[vid] >= 0) if self.nodes is not None else np.zeros(2 * k, bool)
            bearing = np.zeros(2 * k, bool)
            for j in np.nonzero(fin & ~nodes_at)[0].tolist():
                mem = inc.get(int(vid[j]), ())
                if len(mem) != 1:
                    continue
                me = next(iter(mem))
                best = None
                for f in ms.surfaces[me][2:]:
                    if f["type"] != "plane":
                        continue
                    nf = np.asarray(f["normal"], dtype=float)
                    df = float(nf @ f["point"])
                    side = ms.profile[me] @ nf - df
                    if side.max() > -side.min():          # the member lies on the other side: flip
                        nf, df = -nf, -df
                    if nf @ Dp[j] > 0.5 and (best is None or nf @ Dp[j] > best[0] @ Dp[j]):
                        best = (nf, df)
                if best is None:
                    continue
                stops[j, :3] = -best[0]
                stops[j, 3] = -best[1]
                bearing[j] = True
            #: ``(beams, 2)``: ends (at ``p0``, ``p1``) in a member's plane side face
            self.beam_ends_bearing = np.stack([bearing[:k], bearing[k:]], axis=1)
            self.fit["beam_ends_bearing"] = int(bearing.sum())
        bs = build(stops)
        # crease vertices without members: beams across the crease end against the crease beams
        cr = lay.edge_on_crease[e]
        if cr.any() and self.members is None:
            S = len(lay.side_vertex)
            crease_at = {}
            for b in np.nonzero(cr)[0]:
                for v in E[b]:
                    crease_at.setdefault(int(v), []).append(int(b))
            edges = polyhedron_edges(BEAM_FACES)
            cc = c / np.linalg.norm(c, axis=1, keepdims=True)
            changed = False
            for j in range(2 * k):
                b = j % k
                v = int(vid[j])
                if cr[b] or v not in crease_at or np.r_[keys[:, 0], keys[:, 1]][j] >= S:
                    continue
                c0 = float(cc[b] @ p0[b])
                r = max(convex_slab_max(bs.vertices[kb], edges, Dp[j], cc[b], c0 - 0.5 * w, c0 + 0.5 * w)
                        for kb in crease_at[v])
                if r > req[j]:
                    req[j] = r
                    changed = True
            if changed:
                fin = np.isfinite(req)
                stops[fin, :3] = -Dp[fin]
                stops[fin, 3] = -req[fin]
                bs = build(stops)
        self.fit["beam_ends_stopped"] = int(np.count_nonzero(np.isfinite(req)))
        return bs

    # ------------------------------------------------------------------ members
    def _vertex_net_edges(self) -> dict:
        """panel vertex -> net edges (members) whose arcs pass through or end at it."""
        lay = self.layout
        out = {}
        ne = lay.edge_net_edge
        for pe in np.nonzero(ne >= 0)[0]:
            for v in lay.mesh.edges[pe]:
                out.setdefault(int(v), set()).add(int(ne[pe]))
        return out

    def _member_extents_near(self, ms: MemberSet, I, x, m, reach: float) -> np.ndarray:
        """``(b,)``: largest ``m . y`` over member ``I[j]`` within about ``reach`` (arc length)
        of point ``x[j]`` (``I (b,)``, ``x, m (b, 3)``); ``-inf`` where that window is empty."""
        I = np.asarray(I, dtype=np.int64)
        straight = ms.angle[I] == 0.0
        L = np.linalg.norm(ms.extrusion[I], axis=1)
        st = np.where(straight[:, None], ms.extrusion[I] / np.where(straight, L, 1.0)[:, None], np.nan)
        top = np.where(straight, L, ms.angle[I])
        C, A, prof = ms.axis_point[I], ms.axis_dir[I], ms.profile[I]
        t = arc_parameters(x, C, A, prof[:, 0], st)
        rho = np.linalg.norm(np.cross(prof - C[:, None], A[:, None]), axis=2).min(axis=1)
        win = np.where(straight, reach, np.minimum(np.pi / 2, 2.0 * reach / np.maximum(rho, 1e-300)))
        t0, t1 = np.maximum(0.0, t - win), np.minimum(top, t + win)
        out = np.full(len(I), -np.inf)
        ok = ~(t1 < t0)
        if ok.any():
            out[ok] = arc_extremes(prof[ok], C[ok], A[ok], st[ok], t0[ok], t1[ok], m[ok], 1.0)
        return out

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
        self._net_to_panel_vertex = pv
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
        k = len(E)
        sdir = chord / np.linalg.norm(chord, axis=1, keepdims=True)
        drop = self._member_drop(x0, t, n0, centre, axis, angle, straight, sdir, lo, hi, w)
        geo = (x0, x1, t, n0, centre, axis, angle, lo - drop, hi - drop, w, names, self.tol.angle)
        ms = member_set(*geo)
        trim = self._member_trims(ms, E, t, chord, straight, pv, w, hi - lo)
        self.fit["member_drop_max"] = float(drop.max()) if k else 0.0
        self.fit["member_ends_trimmed"] = int(np.count_nonzero(trim > 0))
        if np.any(trim > 0):
            ms = member_set(*geo, trim=trim)
        ms.data["drop"] = drop
        ms.data["trim"] = trim
        return ms

    def _member_drop(self, x0, t, n0, centre, axis, angle, straight, sdir, lo, hi, w) -> np.ndarray:
        """``(k,)``: how far each member is lowered (along its node axes) so that no panel
        along it reaches into it: the sagitta of the arc over the panel chords, and the tilt of
        the panels across it.  Exact extreme over the member's section corners and centre
        line between the chord's ends (plus a margin of the member's width)."""
        k = len(x0)
        drop = np.zeros(k)
        if self.panels is None:
            return drop
        lay = self.layout
        q = lay.mesh.quads
        bottom = self.panels.planes[:, 0]
        # (panel, member, the chord's two corners): the panels along each member, and every
        # panel at a member's ends (the panels beyond the node there reach over its end face)
        ps, ss = np.nonzero(lay.panel_side_net_edge >= 0)
        tp, ti = [ps], [lay.panel_side_net_edge[ps, ss]]
        tca, tcb = [ss], [(ss + 1) % 4]
        pv = self._net_to_panel_vertex
        E = lay.net.mesh.edges
        faces = lay.mesh.faces
        # every (panel, corner) at a panel vertex, grouped by vertex
        fv = faces.reshape(-1)
        order = np.argsort(fv, kind="stable")
        fv_sorted = fv[order]
        for j in (0, 1):
            v = pv[E[:, j]]
            a = np.searchsorted(fv_sorted, v, side="left")
            b = np.searchsorted(fv_sorted, v, side="right")
            cnt = b - a
            mem = np.repeat(np.arange(k), cnt)
            pos = order[np.repeat(a, cnt) + np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)]
            tp.append(pos // 4)
            ti.append(mem)
            tca.append(np.full(len(mem), -1))
            tcb.append(pos % 4)
        # tasks: the panels along the members, then at every member start and end the panels there
        TP, TI, CA, CB = (np.concatenate(x).astype(np.int64) for x in (tp, ti, tca, tcb))
        end = CA < 0
        st = np.where(straight[:, None], sdir, np.nan)[TI]
        C, A, X0 = centre[TI], axis[TI], x0[TI]
        tb = arc_parameters(q[TP, CB], C, A, X0, st)
        ta = np.where(end, tb, arc_parameters(q[TP, np.where(end, CB, CA)], C, A, X0, st))
        cur = ~straight[TI]
        lim = np.where(cur, angle[TI], np.inf)
        nb, db = bottom[TP, :3], bottom[TP, 3]
        planes = self.panels.planes[TP]                                          # (T, 6, 4)
        gap = self.tol.fit_gap * lay.net.mesh.scale
        # Newton on the depth of every member: at angle theta its section moves by -rot(theta) n0
        # per unit of drop, so the deepest point's n . x grows at -n . rot(theta*) n0.  The least
        # n . x over the member is a minimum of functions linear in the drop (concave), so each
        # step stays at or below the drop it needs: the drops rise to it and never overshoot
        for it in range(self.tol.fit_iterations):
            prof = member_profiles(x0, t, n0, lo - drop, hi - drop, w)
            rho = np.linalg.norm(np.cross(prof - centre[:, None], axis[:, None]), axis=2).min(axis=1)
            marg = np.where(end, 0.0, np.where(cur, 2 * w / np.maximum(rho[TI], 1e-300), 2 * w))
            pts = np.concatenate([(x0 + (lo - drop)[:, None] * n0)[:, None], (x0 + (hi - drop)[:, None] * n0)[:, None],
                                  prof], axis=1)
            t0 = np.maximum(np.minimum(ta, tb) - marg, -marg)
            t1 = np.maximum(ta, tb) + marg
            te = np.minimum(np.maximum(tb, 0.0), lim)
            t0 = np.where(end, te, t0)
            t1 = np.where(end, te, np.minimum(t1, lim + marg))
            low, th = arc_extremes(pts[TI], C, A, st, t0, t1, nb, -1.0, where=True)
            pen_t = db - low
            # a panel whose top or side plane has this part of the member on its far side
            # cannot meet it, whatever its bottom plane says (a panel beyond a ridge at the
            # member's end: lowering the member would only take it further into that plane)
            hit = pen_t > gap
            for f in range(1, planes.shape[1]):
                if not hit.any():
                    break
                h = np.nonzero(hit)[0]
                clear = arc_extremes(pts[TI[h]], C[h], A[h], st[h], t0[h], t1[h], planes[h, f, :3], -1.0) \
                    - planes[h, f, 3] >= -gap
                hit[h[clear]] = False
            if not hit.any():
                break
            h = np.nonzero(hit)[0]
            ax_at = np.where(cur[h, None], rotate_about(n0[TI[h]], 0.0, A[h], th[h, None]), n0[TI[h]])
            slope = -np.einsum("ij,ij->i", nb[h], ax_at)
            if np.any(slope <= 0):
                j = h[int(np.argmin(slope))]
                raise FabricationError(
                    f"member {self._member_names()[TI[j]]} meets panel {self.panels.names[TP[j]]} where lowering "
                    "it along its node axes does not take it clear; use smaller members or more panels",
                    parameter="member_height")
            step = np.zeros(k)
            np.maximum.at(step, TI[h], pen_t[h] / slope)
            drop = drop + step
        else:
            raise FabricationError(f"the member drops did not settle in {self.tol.fit_iterations} rounds "
                                   f"(Tolerance.fit_iterations)", parameter="member_height")
        self.fit["member_drop_rounds"] = it + 1
        return drop

    def _member_trims(self, ms: MemberSet, E, t, chord, straight, pv, w, h) -> np.ndarray:
        """``(k, 2)``: what each member gives up at its start and end.  At a net vertex the two
        members most nearly in line run through (they end in one common meridian plane); the
        others end clear of them; all end clear of the node cylinder there."""
        k = len(E)
        ch = chord / np.linalg.norm(chord, axis=1, keepdims=True)
        away = np.stack([t, t - 2 * np.einsum("ij,ij->i", t, ch)[:, None] * ch], axis=1)  # (k, 2, 3)
        crease = self.layout.net.crease_of_edge >= 0
        ends = {}
        for i in range(k):
            for j in (0, 1):
                ends.setdefault(int(E[i, j]), []).append((i, j))
        nid = self._node_index()
        nd = self.nodes
        prob_i, prob_e, prob_m, prob_r, near = [], [], [], [], []
        for v, lst in ends.items():
            # two members in line (tangent-continuous) run through, in one common meridian plane;
            # else one runs through (a crease member if there is one) and the others stop at it
            through = []
            best = -1.0 + self.tol.fit_in_line
            for a in range(len(lst)):
                for b in range(a + 1, len(lst)):
                    (i, ei), (j, ej) = lst[a], lst[b]
                    d = float(away[i, ei] @ away[j, ej])
                    score = d - (1.0 if crease[i] and crease[j] else 0.0)
                    if score < best - (1.0 if crease[i] and crease[j] else 0.0) and score < best:
                        best, through = score, [lst[a], lst[b]]
            if not through:
                through = [min(lst, key=lambda x: (not crease[x[0]], x))]
            node = nid[pv[v]] if nd is not None else -1
            for i, ei in lst:
                m = away[i, ei]
                req = -np.inf
                if node >= 0:
                    req = float(cylinder_support(nd.base[node], nd.axis[node], nd.radius, nd.heights()[node], m))
                if (i, ei) not in through:
                    for ti, _ in through:
                        near.append((len(prob_i), ti, v))
                elif not np.isfinite(req):
                    continue
                prob_i.append(i)
                prob_e.append(ei)
                prob_m.append(m)
                prob_r.append(req)
        trim = np.zeros((k, 2))
        if not prob_i:
            return trim
        I, End, Mv, Req = np.array(prob_i), np.array(prob_e), np.array(prob_m), np.array(prob_r, dtype=float)
        if near:
            q, ti, v = np.array(near).T
            np.maximum.at(Req, q, self._member_extents_near(ms, ti, self.layout.net.mesh.vertices[v], Mv[q],
                                                            2 * w + h))
        fin = np.isfinite(Req)
        if fin.any():
            trim[I[fin], End[fin]] = self._solve_trims(ms, I[fin], End[fin], Mv[fin], Req[fin])
        return trim

    def _solve_trims(self, ms: MemberSet, I, end, m, req) -> np.ndarray:
        """``(b,)``: for members ``I (b,)`` the smallest cut at their end ``end (b,)`` (0: start,
        1: end) after which ``m . x >= req`` (``m (b, 3)``, ``req (b,)``) on all of the member
        near that end: a grid of 33 cuts up to 0.45 of the member, then bisection, all at once."""
        straight = ms.angle[I] == 0.0
        L = np.linalg.norm(ms.extrusion[I], axis=1)
        top = np.where(straight, L, ms.angle[I])
        st = np.where(straight[:, None], ms.extrusion[I] / np.where(straight, L, 1.0)[:, None], np.nan)
        C, A, prof = ms.axis_point[I], ms.axis_dir[I], ms.profile[I]
        # only the part near the node can meet what is there (an arc may turn back further on)
        reach = 2.0 * (ms.data["width"][I] + ms.data["height"][I])
        rho = np.linalg.norm(np.cross(prof - C[:, None], A[:, None]), axis=2).min(axis=1)
        reach = np.where(straight, reach, np.minimum(np.pi / 2, reach / np.where(straight, 1.0, rho)))

        def ok(tau, sel):
            tp, rc, e = top[sel], reach[sel], end[sel]
            lo_ = np.where(e == 0, tau, np.maximum(0.0, tp - tau - rc))
            hi_ = np.where(e == 0, np.minimum(tp, tau + rc), tp - tau)
            return arc_extremes(prof[sel], C[sel], A[sel], st[sel], lo_, hi_, m[sel], -1.0) >= req[sel]

        b = len(I)
        out = np.zeros(b)
        todo = np.nonzero(~ok(np.zeros(b), np.arange(b)))[0]
        if not todo.size:
            return out
        n = len(todo)
        steps = np.linspace(0.0, 0.45 * top[todo], 33, axis=1)          # (n, 33)
        rep = np.repeat(todo, 32)
        good = ok(steps[:, 1:].reshape(-1), rep).reshape(n, 32)
        bad = ~good.any(axis=1)
        if bad.any():
            i, e = int(I[todo[bad][0]]), int(end[todo[bad][0]])
            raise FabricationError(f"member {ms.names[i]} is too short for the members/nodes it meets at its "
                                   f"{'start' if e == 0 else 'end'}; use narrower members or smaller nodes",
                                   parameter="member_width")
        g = good.argmax(axis=1) + 1
        r = np.arange(n)
        a, c = steps[r, g - 1], steps[r, g]
        for _ in range(50):
            mid = 0.5 * (a + c)
            fine = ok(mid, todo)
            a, c = np.where(fine, a, mid), np.where(fine, mid, c)
        out[todo] = c
        return out

    def _member_names(self) -> list:
        mesh = self.layout.net.mesh
        ef, es = mesh.edge_faces, mesh.edge_sides
        big = np.iinfo(np.int64).max
        pick = np.argmin(np.where(ef >= 0, ef, big), axis=1)
        r = np.arange(mesh.n_edges)
        return [f"member_p{f}_s{s}" for f, s in zip(ef[r, pick].tolist(), es[r, pick].tolist())]

    def _node_vertex_ids(self) -> np.ndarray:
        s = self.spec
        lay = self.layout
        if s.nodes == "none":
            return np.zeros(0, dtype=np.int64)
        if s.nodes == "all":
            verts = np.arange(lay.mesh.n_vertices)
            if s.members:
                # a member runs through the panel vertices along its arc: it is the joint there
                corner = np.zeros(lay.mesh.n_vertices, bool)
                for g in lay.grid_ids:
                    corner[[g[0, 0], g[-1, 0], g[-1, -1], g[0, -1]]] = True
                on_arc = np.zeros(lay.mesh.n_vertices, bool)
                on_arc[lay.mesh.edges[lay.edge_net_edge >= 0].reshape(-1)] = True
                keep = corner | ~on_arc
                self.fit["nodes_left_to_members"] = int(np.count_nonzero(~keep))
                verts = verts[keep]
            return verts
        return np.unique(np.concatenate([[g[0, 0], g[-1, 0], g[-1, -1], g[0, -1]] for g in lay.grid_ids]))

    def _node_index(self) -> np.ndarray:
        """``(V,)``: node of every panel vertex, -1 where there is none."""
        out = np.full(self.layout.mesh.n_vertices, -1, dtype=np.int64)
        out[self._node_vertices] = np.arange(len(self._node_vertices))
        return out

    def _nodes(self) -> NodeSet | None:
        s = self.spec
        if s.nodes == "none":
            return None
        lay = self.layout
        verts = self._node_vertices
        lo, hi = s.beam_range
        if s.node_offset is not None:
            lo = s.node_offset
        h = (hi - lo) if s.node_height is None else s.node_height
        r = s.node_radius if s.node_radius is not None else 0.75 * s.beam_width
        ax = lay.vertex_axes[verts]
        top = np.full(len(verts), lo + h)
        if self.panels is not None:
            # the top disc stays under the bottoms of the panels around the node
            nid = self._node_index()
            bottom = self.panels.planes[:, 0]
            X = lay.mesh.vertices
            for p, fv in enumerate(lay.mesh.faces):
                for v in fv:
                    n = nid[v]
                    if n < 0:
                        continue
                    nb, db = bottom[p, :3], bottom[p, 3]
                    na = float(nb @ ax[n])
                    if na >= 0:
                        continue
                    lim = (db + r * np.sqrt(max(0.0, 1 - na * na)) - float(nb @ X[v])) / na
                    top[n] = min(top[n], lim)
        heights = top - lo
        if not np.all(heights > 0):
            raise FabricationError("node cylinders have no height left under the panels; use a smaller node_radius",
                                   parameter="node_radius")
        self.fit["node_top_lowered_max"] = float((lo + h - top).max()) if len(top) else 0.0
        return NodeSet(self.vertex_names(verts), lay.mesh.vertices[verts] + lo * ax, ax, float(r), heights)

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
            worst_solid_planarity=sp, min_solid_volume=vmin,
            extra={"derived": dict(self.derived), "fit": dict(self.fit)})

    def cutting_list(self) -> str:
        """CSV text: one row per panel, beam and member with its id and dimensions.

        Beam ends: ``end0`` / ``end1`` is ``mitre`` (two planes through the node axis, each
        ``mitre*_plus`` / ``mitre*_minus`` degrees from square about it), ``square`` (one plane
        through the node axis) or ``stop`` (one plane against the member, beam or node there,
        holding the node axis direction: both mitre angles are its angle from square about the
        axis, 0 unless it bears on a straight member's side); ``end*_axis_deg`` is the angle of
        a one-plane end to the beam's axis (90 = a cross-cut), blank for mitres."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["id", "kind", "length", "overall_length", "width", "height_or_thickness", "area", "volume",
                    "edge0", "edge1", "edge2", "edge3", "radius", "angle_deg", "mitre0_plus", "mitre0_minus",
                    "mitre1_plus", "mitre1_minus", "end0", "end0_axis_deg", "end1", "end1_axis_deg"])
        g = lambda x: f"{x:.6f}"  # noqa: E731
        if self.panels is not None:
            d = self.panels.data
            for i, name in enumerate(self.panels.names):
                w.writerow([name, "panel", "", "", "", g(d["thickness"][i]), g(d["area"][i]), g(d["volume"][i]),
                            *(g(d[f"edge{s}"][i]) for s in range(4)), "", "", "", "", "", "", "", "", "", ""])
        if self.beams is not None:
            d = self.beams.data
            ang = lambda x: "" if np.isnan(x) else f"{x:.3f}"  # noqa: E731
            for i, name in enumerate(self.beams.names):
                mitres = [d[f"mitre{e}_{s}"][i] for e in (0, 1) for s in ("plus", "minus")]
                w.writerow([name, "beam", g(d["length"][i]), g(d["overall_length"][i]), g(d["width"][i]),
                            g(d["height"][i]), "", g(d["volume"][i]), "", "", "", "", "", "",
                            *(f"{x:.3f}" for x in mitres),
                            d["end0_cut"][i], ang(d["end0_axis_deg"][i]), d["end1_cut"][i], ang(d["end1_axis_deg"][i])])
        if self.members is not None:
            d = self.members.data
            for i, name in enumerate(self.members.names):
                w.writerow([name, "member", g(d["arc_length"][i]), "", g(d["width"][i]), g(d["height"][i]), "", "",
                            "", "", "", "", g(d["radius"][i]) if np.isfinite(d["radius"][i]) else "inf",
                            f"{d['angle_deg'][i]:.6f}", "", "", "", "", "", "", "", ""])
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
