"""Kernel-neutral solid descriptions: planar polyhedra, revolved members, node cylinders.

Nothing here imports a CAD kernel.  A solid is described so that any B-rep kernel (OCCT through
:mod:`cyclidic_cad.occ.solids`, FreeCAD's ``Part``) can build it without approximation:

* :class:`PlanarSolids` — ``k`` polyhedra sharing one topology: ``vertices (k, nv, 3)``, face
  loops (vertex indices, counter-clockwise seen from outside) and the exact plane of every face
  ``planes (k, nf, 4)`` (``n . x = d``, ``n`` the unit outward normal).  Every vertex is the
  intersection of three of the planes, so the faces are planar by construction.
* :class:`MemberSet` — curved primary members: a rectangle in the meridian plane of a patch
  boundary circle, revolved about the circle's axis by the arc's angle.  Its six faces are two
  planes (the meridian planes at the ends, which contain the node axes) and four surfaces of
  revolution of straight segments coplanar with the axis: exact cones, cylinders or planes,
  listed with their parameters in :attr:`MemberSet.surfaces`.
* :class:`NodeSet` — cylinders along node axes.

A cube of side 2 in the panels' vertex and face order (bottom loop, top loop):

>>> import numpy as np
>>> cube = 2.0 * np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]])
>>> polyhedron_volumes(cube, PANEL_FACES).tolist()
[8.0]

Loops of different lengths: a pyramid of height 3 on the unit square (base x height / 3):

>>> apex = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 3]]])
>>> round(float(polyhedron_volumes(apex, [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)])[0]), 12)
1.0
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["PlanarSolids", "MemberSet", "NodeSet", "FabricationError", "PANEL_FACES", "BEAM_FACES",
           "intersect_planes", "polyhedron_volumes", "loop_edges", "member_profiles", "rotate_about"]


class FabricationError(CyclidicInputError):
    """Fabrication parameters that give no valid solid (a beam too wide for its angle, a member
    crossing its circle's axis ...); the message names the element."""


#: faces of a panel: bottom, top, then the side over panel edge k (corner k -> k+1)
PANEL_FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))
PANEL_FACE_NAMES = ("bottom", "top", "side0", "side1", "side2", "side3")
#: faces of a beam (12 vertices: per end centre-bottom, centre-top, +side bottom/top, -side bottom/top).
#: The top is two faces meeting on the top edge in the central plane: ``top+`` and ``top-`` bear on
#: the panels on the + and - side of the beam (coplanar when one panel or a flat top is asked for).
BEAM_FACES = ((1, 3, 9, 7), (0, 4, 10, 6, 8, 2), (2, 8, 9, 3), (4, 5, 11, 10),
              (0, 2, 3, 1), (0, 1, 5, 4), (6, 7, 9, 8), (6, 10, 11, 7), (7, 11, 5, 1))
BEAM_FACE_NAMES = ("top+", "bottom", "side+", "side-", "end0+", "end0-", "end1+", "end1-", "top-")


_LOOP_EDGES: dict = {}


def loop_edges(faces) -> tuple:
    """The edges of a face-loop topology: ``(edges, loops)``, ``edges`` the vertex pairs
    ``(a, b)`` (``a < b``) in the order the loops first meet them, ``loops[f]`` face ``f``'s
    edges in order as ``(edge, forward)`` (``forward``: the loop runs ``a -> b``).  Cached per
    topology (read-only tuples).

    >>> loop_edges(((0, 1, 2), (0, 2, 3)))
    (((0, 1), (1, 2), (0, 2), (2, 3), (0, 3)), (((0, True), (1, True), (2, False)), ((2, True), (3, True), (4, False))))
    """
    key = tuple(tuple(int(i) for i in f) for f in faces)
    if key not in _LOOP_EDGES:
        edges, index, loops = [], {}, []
        for loop in key:
            parts = []
            for k in range(len(loop)):
                a, b = loop[k], loop[(k + 1) % len(loop)]
                e = (min(a, b), max(a, b))
                if e not in index:
                    index[e] = len(edges)
                    edges.append(e)
                parts.append((index[e], a < b))
            loops.append(tuple(parts))
        _LOOP_EDGES[key] = (tuple(edges), tuple(loops))
    return _LOOP_EDGES[key]


def intersect_planes(A, B, C):
    """Points common to three planes each given as ``(..., 4)`` ``(n, d)`` -> ``(..., 3)``."""
    M = np.stack([A[..., :3], B[..., :3], C[..., :3]], axis=-2)
    rhs = np.stack([A[..., 3], B[..., 3], C[..., 3]], axis=-1)
    return np.linalg.solve(M, rhs[..., None])[..., 0]


def polyhedron_volumes(vertices, faces) -> np.ndarray:
    """Volumes ``(k,)`` of polyhedra ``vertices (k, nv, 3)`` with outward face loops (fan
    triangulation, divergence theorem; loops of one length at once, so a closed quad mesh of
    many faces is one polyhedron: ``polyhedron_volumes(mesh.vertices[None], mesh.faces)``)."""
    vertices = np.asarray(vertices, dtype=float)
    vol = np.zeros(len(vertices))
    by_length: dict = {}
    for loop in faces:
        by_length.setdefault(len(loop), []).append(loop)
    for n, loops in by_length.items():
        L = np.asarray(loops, dtype=np.int64)                       # (m, n)
        p0 = vertices[:, L[:, 0]]                                   # (k, m, 3)
        for j in range(1, n - 1):
            vol += np.einsum("kmi,kmi->k", p0, np.cross(vertices[:, L[:, j]], vertices[:, L[:, j + 1]]))
    return vol / 6.0


def _plane(n, p):
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return np.concatenate([n, np.einsum("...i,...i->...", n, p)[..., None]], axis=-1)


@dataclass
class PlanarSolids:
    """``k`` polyhedra with one topology.

    ``vertices: (k, nv, 3)``; ``faces``: loops of vertex indices (outward, counter-clockwise);
    ``planes: (k, nf, 4)`` exact face planes ``n . x = d``; ``names``: one per solid;
    ``face_names``: one per face loop; ``data``: per-solid numeric columns for the cutting list.
    """

    kind: str
    names: list
    vertices: np.ndarray
    faces: tuple
    planes: np.ndarray
    face_names: tuple = ()
    data: dict | None = None

    def __len__(self) -> int:
        return len(self.vertices)

    def volumes(self) -> np.ndarray:
        """``(k,)``: volume of every solid (positive for a valid, outward-oriented solid)."""
        return polyhedron_volumes(self.vertices, self.faces)

    def planarity(self) -> np.ndarray:
        """``(k,)``: largest distance of a face's vertices from its plane, divided by the solid's
        diameter."""
        out = np.zeros(len(self))
        for fi, loop in enumerate(self.faces):
            p = self.vertices[:, list(loop)]
            pl = self.planes[:, fi]
            d = np.abs(np.einsum("kvi,ki->kv", p, pl[:, :3]) - pl[:, 3:4])
            out = np.maximum(out, d.max(axis=1))
        diam = np.linalg.norm(self.vertices.max(axis=1) - self.vertices.min(axis=1), axis=1)
        return out / diam

    def face_loops(self, i: int) -> list:
        """Solid ``i`` as a list of faces, each a ``(n, 3)`` array of its corners (outward)."""
        return [self.vertices[i, list(loop)] for loop in self.faces]

    def subset(self, idx) -> "PlanarSolids":
        idx = np.asarray(idx)
        data = None if self.data is None else {k: np.asarray(v)[idx] for k, v in self.data.items()}
        return PlanarSolids(self.kind, [self.names[i] for i in idx], self.vertices[idx], self.faces,
                            self.planes[idx], self.face_names, data)


# ---------------------------------------------------------------------- panels
def panel_solids(base, axes, lower: float, upper: float, gap: float = 0.0, names=None, side_dirs=None) -> PlanarSolids:
    """Panels between the vertex offsets ``lower < upper`` of base panels ``base (k, 4, 3)``
    with corner axes ``axes (k, 4, 3)``; ``gap``: joint width between neighbouring panels (each
    side face moves ``gap / 2`` inwards, parallel to the plane through the panel edge and its
    two node axes).

    The top and bottom faces are the offset panels (planar and parallel to the base panel); the
    side faces lie in the beams' central planes (shifted by the half gap).  ``side_dirs (k, 4,
    3)``: a direction each side plane holds besides its edge (default: the sum of the edge's two
    corner axes); on a crease the model gives the bisector axes, so that the two panels meeting
    there share one side plane (a mitre) instead of overlapping.
    """
    if not upper > lower:
        raise FabricationError(f"panel offsets must satisfy lower < upper, got {lower}, {upper}",
                               parameter="panel_thickness")
    base = np.asarray(base, dtype=float)
    axes = np.asarray(axes, dtype=float)
    k = len(base)
    nrm = np.cross(base[:, 2] - base[:, 0], base[:, 3] - base[:, 1])
    planes = np.empty((k, 6, 4))
    for fi, d, sgn in ((0, lower, -1.0), (1, upper, 1.0)):
        q = base + d * axes
        n = sgn * nrm
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        planes[:, fi, :3] = n
        planes[:, fi, 3] = np.einsum("kvi,ki->k", q, n) / 4.0
    for s in range(4):
        a, b = base[:, s], base[:, (s + 1) % 4]
        n = np.cross(b - a, axes[:, s] + axes[:, (s + 1) % 4] if side_dirs is None else side_dirs[:, s])
        pl = _plane(n, a)
        pl[:, 3] -= 0.5 * gap
        planes[:, 2 + s] = pl
    V = np.empty((k, 8, 3))
    for c in range(4):
        prev_side, next_side = 2 + (c - 1) % 4, 2 + c
        V[:, c] = intersect_planes(planes[:, 0], planes[:, prev_side], planes[:, next_side])
        V[:, 4 + c] = intersect_planes(planes[:, 1], planes[:, prev_side], planes[:, next_side])
    names = names if names is not None else [f"panel_{i}" for i in range(k)]
    ps = PlanarSolids("panel", list(names), V, PANEL_FACES, planes, PANEL_FACE_NAMES)
    vol = ps.volumes()
    bad = np.nonzero(~(vol > 0))[0]
    if bad.size:
        raise FabricationError(f"panel {ps.names[bad[0]]} has no positive volume (joint gap {gap} too wide for it?)",
                               parameter="joint_gap")
    top = V[:, 4:]
    ps.data = {"area": 0.5 * np.linalg.norm(np.cross(base[:, 2] - base[:, 0], base[:, 3] - base[:, 1]), axis=1),
               "top_area": 0.5 * np.linalg.norm(np.cross(top[:, 2] - top[:, 0], top[:, 3] - top[:, 1]), axis=1),
               "thickness": np.full(k, upper - lower), "volume": vol,
               **{f"edge{s}": np.linalg.norm(base[:, (s + 1) % 4] - base[:, s], axis=1) for s in range(4)}}
    return ps


# ---------------------------------------------------------------------- beams
def _perp_basis(a):
    """Deterministic unit ``e1 ⟂ a`` and ``e2 = a x e1`` for unit axes ``a (n, 3)``."""
    ref = np.where(np.abs(a[:, :1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    e1 = np.cross(a, ref)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(a, e1)


def beam_solids(p0, p1, a0, a1, key0, key1, lower: float, upper: float, width: float, joint: str = "mitre",
                names=None, top_normals=None, stops=None, stop_in_mitre=None) -> PlanarSolids:
    """Straight beams on edges ``p0 -> p1 (k, 3)`` with node axes ``a0, a1 (k, 3)``.

    The central plane holds the edge and both axes; the beam spans ``[lower, upper]`` along the
    axes, has ``width`` symmetric about the central plane, and ends in planes containing the node
    axes.  The bottom face contains the offset edge at ``lower`` and the central plane's normal.
    The top is two faces through the offset edge at ``upper`` (the *bearing line*, in the central
    plane): ``top_normals (k, 2, 3)`` gives the upward normals of the planes they follow on the
    + and - side (the bottoms of the panels there, projected perpendicular to the bearing line);
    ``None``: a flat top containing the central plane's normal.
    ``joint="mitre"``: at a node the end of each half of the beam is the plane through the axis
    that bisects the angle (about the axis) to the next beam on that side sharing the same axis
    (``key0``/``key1`` identify the axes), so neighbouring beams meet in common planes; where
    there is no neighbour within 180 degrees, and with ``joint="square"``, the end plane
    contains the axis and the central plane's normal.
    ``stops (2k, 4)``: rows ``(n, d)`` (ends at ``p0`` first, then at ``p1``; NaN = none) replace
    both halves of that end by the one plane ``n . x = d`` (``n`` outward, towards the node): the
    beam ends there against a member, another beam or a node cylinder.  Where
    ``stop_in_mitre (2k,)`` is true the plane is moved further back along ``n`` until the end
    also lies inside the end's mitre half-spaces.
    """
    if joint not in ("mitre", "square"):
        raise FabricationError(f"beam joint must be 'mitre' or 'square', got {joint!r}", parameter="beam_joint")
    if not (upper > lower and width > 0):
        raise FabricationError(f"beams need height > 0 and width > 0 (got {upper - lower}, {width})",
                               parameter="beam_height")
    p0, p1, a0, a1 = (np.asarray(x, dtype=float) for x in (p0, p1, a0, a1))
    k = len(p0)
    e = p1 - p0
    L = np.linalg.norm(e, axis=1)
    eh = e / L[:, None]
    c = np.cross(eh, a0 + a1)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    B0, B1 = p0 + lower * a0, p1 + lower * a1
    T0, T1 = p0 + upper * a0, p1 + upper * a1
    planes = np.empty((k, 9, 4))
    up = a0 + a1
    if top_normals is None:
        planes[:, 0] = _plane(np.cross(c, T1 - T0), T0)
        planes[:, 8] = planes[:, 0]
    else:
        tn = np.asarray(top_normals, dtype=float)
        el = (T1 - T0) / np.linalg.norm(T1 - T0, axis=1, keepdims=True)
        for side, fi in ((0, 0), (1, 8)):
            n = tn[:, side] - np.einsum("ij,ij->i", tn[:, side], el)[:, None] * el
            n *= np.sign(np.einsum("ij,ij->i", n, up))[:, None]
            planes[:, fi] = _plane(n, T0)
    planes[:, 1] = _plane(-np.cross(c, B1 - B0), B0)
    planes[:, 2] = np.concatenate([c, (np.einsum("ij,ij->i", c, p0) + 0.5 * width)[:, None]], axis=1)
    planes[:, 3] = np.concatenate([-c, (-np.einsum("ij,ij->i", c, p0) + 0.5 * width)[:, None]], axis=1)
    central = np.concatenate([c, np.einsum("ij,ij->i", c, p0)[:, None]], axis=1)
    # ---- end planes
    P = np.r_[p0, p1]
    A = np.r_[a0, a1]
    D = np.r_[eh, -eh]                      # along the beam, away from the node
    Cc = np.r_[c, c]
    keys = np.r_[np.asarray(key0), np.asarray(key1)]
    Dp = D - np.einsum("ij,ij->i", D, A)[:, None] * A
    Dp /= np.linalg.norm(Dp, axis=1, keepdims=True)
    Q = np.cross(A, Dp)                      # Dp turned +90 degrees about the axis
    sgn = np.sign(np.einsum("ij,ij->i", Q, Cc))  # +1: the beam's + side is counter-clockwise
    e1, e2 = _perp_basis(A)
    theta = np.arctan2(np.einsum("ij,ij->i", Dp, e2), np.einsum("ij,ij->i", Dp, e1))
    n2 = 2 * k
    gap_ccw = np.full(n2, 2 * np.pi)
    gap_cw = np.full(n2, 2 * np.pi)
    if joint == "mitre":
        order = np.lexsort((theta, keys))
        ks, th = keys[order], theta[order]
        start = np.r_[True, ks[1:] != ks[:-1]]
        gid = np.cumsum(start) - 1
        gstart = np.nonzero(start)[0]
        gsize = np.diff(np.r_[gstart, n2])
        pos = np.arange(n2) - gstart[gid]
        nxt = gstart[gid] + (pos + 1) % gsize[gid]
        prv = gstart[gid] + (pos - 1) % gsize[gid]
        gc = np.mod(th[nxt] - th, 2 * np.pi)
        gw = np.mod(th - th[prv], 2 * np.pi)
        single = gsize[gid] == 1
        gc[single] = 2 * np.pi
        gw[single] = 2 * np.pi
        gap_ccw[order] = gc
        gap_cw[order] = gw
    gap_plus = np.where(sgn > 0, gap_ccw, gap_cw)
    gap_minus = np.where(sgn > 0, gap_cw, gap_ccw)
    half = []
    end_planes = []
    for gapv, side in ((gap_plus, 1.0), (gap_minus, -1.0)):
        beta = 0.5 * np.minimum(gapv, np.pi)
        m = np.cos(beta)[:, None] * Dp + (side * sgn * np.sin(beta))[:, None] * Q
        n = np.cross(A, m)
        n *= -np.sign(np.einsum("ij,ij->i", n, D))[:, None]
        end_planes.append(_plane(n, P))
        half.append(beta)
    if stops is not None:
        stops = np.asarray(stops, dtype=float)
        use = np.all(np.isfinite(stops), axis=1)
        if use.any():
            inm = np.zeros(n2, bool) if stop_in_mitre is None else np.asarray(stop_in_mitre, bool)
            stp = _stop_planes(stops, use, inm, planes, central, end_planes, k)
            for pl in end_planes:
                pl[use] = stp[use]
            # a stop plane holds the node axis direction: its cut from square about the axis
            sq = np.arccos(np.clip(-np.einsum("ij,ij->i", stp[use, :3], Dp[use]), -1.0, 1.0))
            for h in half:
                h[use] = np.pi / 2 - sq
    planes[:, 4], planes[:, 5] = end_planes[0][:k], end_planes[1][:k]
    planes[:, 6], planes[:, 7] = end_planes[0][k:], end_planes[1][k:]
    V = np.empty((k, 12, 3))
    for base, ep, em in ((0, 4, 5), (6, 6, 7)):
        V[:, base + 0] = intersect_planes(planes[:, 1], central, planes[:, ep])
        V[:, base + 1] = intersect_planes(planes[:, 0], central, planes[:, ep])
        V[:, base + 2] = intersect_planes(planes[:, 1], planes[:, 2], planes[:, ep])
        V[:, base + 3] = intersect_planes(planes[:, 0], planes[:, 2], planes[:, ep])
        V[:, base + 4] = intersect_planes(planes[:, 1], planes[:, 3], planes[:, em])
        V[:, base + 5] = intersect_planes(planes[:, 8], planes[:, 3], planes[:, em])
    names = names if names is not None else [f"beam_{i}" for i in range(k)]
    bs = PlanarSolids("beam", list(names), V, BEAM_FACES, planes, BEAM_FACE_NAMES)
    run = np.stack([np.einsum("ij,ij->i", V[:, 6 + i] - V[:, i], eh) for i in range(6)], axis=1)
    bad = np.nonzero(~np.all(run > 0, axis=1))[0]
    if bad.size:
        raise FabricationError(
            f"beam {bs.names[bad[0]]} (length {L[bad[0]]:.4g}) is too short for its width {width} at its ends "
            f"({bad.size} beams): use a smaller beam width, joint='square', or fewer panels", parameter="beam_width")
    vol = bs.volumes()
    bad = np.nonzero(~(vol > 0))[0]
    if bad.size:
        raise FabricationError(f"beam {bs.names[bad[0]]} has no positive volume", parameter="beam_width")
    # cut angle from square about the node axis, per end and side (a stop: its one plane's)
    mitre = np.degrees(np.pi / 2 - np.stack(half, axis=1))
    # every end: "stop" (one plane against a member, beam or node), "square" (one plane through
    # the node axis, both halves square), "mitre"; a one-plane end's angle to the beam's axis
    stopped = np.zeros(n2, bool) if stops is None else np.all(np.isfinite(stops), axis=1)
    square = ~stopped & np.all(mitre == 0.0, axis=1)
    cut = np.where(stopped, "stop", np.where(square, "square", "mitre"))
    to_axis = np.degrees(np.arcsin(np.minimum(1.0, np.abs(np.einsum("ij,ij->i", end_planes[0][:, :3], D)))))
    to_axis[~(stopped | square)] = np.nan
    bs.data = {"length": L, "overall_length": run.max(axis=1) + 0.0, "height": np.full(k, upper - lower),
               "width": np.full(k, float(width)), "volume": vol,
               "mitre0_plus": mitre[:k, 0], "mitre0_minus": mitre[:k, 1],
               "mitre1_plus": mitre[k:, 0], "mitre1_minus": mitre[k:, 1],
               "end0_cut": cut[:k], "end1_cut": cut[k:], "end0_axis_deg": to_axis[:k], "end1_axis_deg": to_axis[k:]}
    # overall length: longest distance along the edge between the two ends
    proj = np.einsum("kvi,ki->kv", V - p0[:, None], eh)
    bs.data["overall_length"] = proj.max(axis=1) - proj.min(axis=1)
    return bs


def _stop_planes(stops, use, in_mitre, planes, central, end_planes, k):
    """The stop planes of :func:`beam_solids`, moved back where they must also respect the
    mitres: the six end corners move linearly with the plane's offset, so each mitre
    half-space bounds the offset by a linear inequality."""
    out = stops.copy()
    idx = np.nonzero(use & in_mitre)[0]
    if not idx.size:
        return out
    beam = idx % k
    n = stops[idx, :3]
    d0 = stops[idx, 3]
    # corner (bottom/top plane, lateral plane) pairs and the mitre half-space each must respect
    corners = ((1, None, (0, 1)), (0, None, (0, 1)), (1, 2, (0,)), (0, 2, (0,)), (1, 3, (1,)), (8, 3, (1,)))
    bound = d0.copy()
    for vert_plane, lat, halves in corners:
        A_ = planes[beam, vert_plane]
        B_ = central[beam] if lat is None else planes[beam, lat]
        x0 = intersect_planes(A_, B_, np.concatenate([n, d0[:, None]], axis=1))
        x1 = intersect_planes(A_, B_, np.concatenate([n, (d0 - 1.0)[:, None]], axis=1))
        g = x0 - x1                                  # motion per unit increase of the offset
        for h in halves:
            mp = end_planes[h][idx]
            a = np.einsum("ij,ij->i", mp[:, :3], x0) - mp[:, 3]   # > 0: outside the mitre at d0
            b = np.einsum("ij,ij->i", mp[:, :3], g)
            # need a + b (d - d0) <= 0; moving back (d < d0) helps when b > 0
            lim = np.where(b > 0, d0 - a / np.where(b > 0, b, 1.0), np.inf)
            bound = np.minimum(bound, np.where(a > 0, lim, d0))
    out[idx, 3] = bound
    return out


# ---------------------------------------------------------------------- members
@dataclass
class MemberSet:
    """Curved members: ``profile (k, 4, 3)`` rectangles (counter-clockwise seen from the side the
    revolution moves to), revolved about the line ``axis_point (k, 3)``, ``axis_dir (k, 3)`` by
    ``angle (k,)`` radians (right-hand rule).  A straight boundary arc (``angle == 0``) gives a
    prism: the profile extruded by ``extrusion (k, 3)``.

    ``eps``: the relative tolerance that decided plane / cylinder / cone.
    ``centre_line (k, 2, 3)``: the bottom and top centre of the profile (on the node axis at the
    member's start).  ``surfaces[i]``: the six faces of member ``i`` as dicts: ``{"type":
    "plane", "point", "normal"}``
    for the two end (meridian) planes and the revolved segments perpendicular to the axis, ``{"type":
    "cone", "location", "axis", "radius", "semi_angle"}`` (radius at ``location``, the radius
    grows as ``radius + z tan(semi_angle)`` along ``axis``) and ``{"type": "cylinder", ...}``.
    """

    names: list
    profile: np.ndarray
    axis_point: np.ndarray
    axis_dir: np.ndarray
    angle: np.ndarray
    extrusion: np.ndarray
    surfaces: list
    data: dict
    centre_line: np.ndarray | None = None
    eps: float = 1e-9

    def __len__(self) -> int:
        return len(self.names)

    def subset(self, idx) -> "MemberSet":
        """The members ``idx: (j,) int``, in that order."""
        idx = np.asarray(idx, dtype=np.int64)
        data = {k: np.asarray(v)[idx] for k, v in (self.data or {}).items()}
        return MemberSet([self.names[i] for i in idx], self.profile[idx], self.axis_point[idx], self.axis_dir[idx],
                         self.angle[idx], self.extrusion[idx], [self.surfaces[i] for i in idx], data,
                         None if self.centre_line is None else self.centre_line[idx], self.eps)


def _classify_segment(p, q, C, A, eps):
    """Surface swept by segment ``p -> q`` (coplanar with the axis ``(C, A)``) rotating about it."""
    zp, zq = np.dot(p - C, A), np.dot(q - C, A)
    rp = np.linalg.norm((p - C) - zp * A)
    rq = np.linalg.norm((q - C) - zq * A)
    dz, dr = zq - zp, rq - rp
    ln = np.hypot(dz, dr)
    loc = C + zp * A
    if abs(dz) <= eps * ln:
        return {"type": "plane", "point": loc, "normal": A.copy()}
    if abs(dr) <= eps * ln:
        return {"type": "cylinder", "location": loc, "axis": A.copy(), "radius": rp}
    return {"type": "cone", "location": loc, "axis": A.copy(), "radius": rp, "semi_angle": float(np.arctan(dr / dz))}


def member_profiles(x0, t0, n0, lower, upper, width) -> np.ndarray:
    """``(k, 4, 3)``: the members' rectangles in the meridian planes at ``x0`` (before any
    trim): corners at ``lower`` / ``upper (k,)`` along ``n0`` and ``+- width / 2`` along
    ``t0 x n0``, counter-clockwise about ``t0``."""
    k = len(x0)
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (k,))[:, None]
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (k,))[:, None]
    b = np.cross(t0, n0)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    h = 0.5 * width
    prof = np.stack([x0 + lower * n0 - h * b, x0 + lower * n0 + h * b, x0 + upper * n0 + h * b,
                     x0 + upper * n0 - h * b], axis=1)
    nrm = np.cross(prof[:, 1] - prof[:, 0], prof[:, 2] - prof[:, 1])
    flip = np.einsum("ij,ij->i", nrm, t0) < 0
    prof[flip] = prof[flip][:, ::-1]
    return prof


def rotate_about(x, C, A, ang):
    """Points ``x (..., 3)`` turned by ``ang`` about the line ``(C, A)`` (right-hand rule)."""
    r = x - C
    c, s = np.cos(ang), np.sin(ang)
    return C + c * r + s * np.cross(A, r) + (1 - c) * np.einsum("...i,...i->...", A, r)[..., None] * A


def _classify_segments(p, q, C, A, eps):
    """:func:`_classify_segment` of ``k`` segments at once (``p, q, C, A (k, 3)``): a list of dicts."""
    zp, zq = np.einsum("ij,ij->i", p - C, A), np.einsum("ij,ij->i", q - C, A)
    rp = np.linalg.norm((p - C) - zp[:, None] * A, axis=1)
    rq = np.linalg.norm((q - C) - zq[:, None] * A, axis=1)
    dz, dr = zq - zp, rq - rp
    ln = np.hypot(dz, dr)
    loc = C + zp[:, None] * A
    plane = np.abs(dz) <= eps * ln
    cyl = ~plane & (np.abs(dr) <= eps * ln)
    with np.errstate(divide="ignore", invalid="ignore"):
        semi = np.arctan(dr / dz)
    out = []
    for i in range(len(p)):
        if plane[i]:
            out.append({"type": "plane", "point": loc[i], "normal": A[i].copy()})
        elif cyl[i]:
            out.append({"type": "cylinder", "location": loc[i], "axis": A[i].copy(), "radius": rp[i]})
        else:
            out.append({"type": "cone", "location": loc[i], "axis": A[i].copy(), "radius": rp[i],
                        "semi_angle": float(semi[i])})
    return out


def member_set(x0, x1, t0, n0, centre, axis, angle, lower, upper, width: float, names, eps: float, trim=None):
    """Members along circle arcs ``x0 -> x1`` (tangent ``t0`` and node axis ``n0`` at ``x0``;
    circle ``centre``, unit ``axis`` (right-handed from ``x0`` to ``x1``), ``angle``).
    ``lower``, ``upper``: offsets along the node axes (scalars or ``(k,)``).  ``trim (k, 2)``:
    what is cut off at the start and at the end (radians of the arc, or lengths for a straight
    member) so that the member ends clear of the members, beams and nodes it meets: the end
    faces stay meridian planes."""
    k = len(x0)
    prof = member_profiles(x0, t0, n0, lower, upper, width)
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (k,))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (k,))
    angle = np.array(angle, dtype=float)
    x0 = np.array(x0, dtype=float)
    x1 = np.array(x1, dtype=float)
    centre = np.asarray(centre, dtype=float)
    axis = np.asarray(axis, dtype=float)
    base = np.stack([x0 + lower[:, None] * n0, x0 + upper[:, None] * n0], axis=1)
    st = angle == 0.0
    if trim is not None:
        trim = np.asarray(trim, dtype=float)
        cut = np.any(trim != 0, axis=1)
        left = np.ones(k)
        s = np.nonzero(cut & st)[0]
        if s.size:
            L = np.linalg.norm(x1[s] - x0[s], axis=1)
            d = (x1[s] - x0[s]) / L[:, None]
            t_0, t_1 = trim[s, 0, None], trim[s, 1, None]
            prof[s] += t_0[:, None] * d[:, None]
            base[s] += t_0[:, None] * d[:, None]
            x0[s] = x0[s] + t_0 * d
            x1[s] = x1[s] - t_1 * d
            left[s] = L - trim[s, 0] - trim[s, 1]
        c = np.nonzero(cut & ~st)[0]
        if c.size:
            C, A = centre[c], axis[c]
            prof[c] = rotate_about(prof[c], C[:, None], A[:, None], trim[c, 0, None, None])
            base[c] = rotate_about(base[c], C[:, None], A[:, None], trim[c, 0, None, None])
            x1[c] = rotate_about(x1[c], C, A, -trim[c, 1, None])
            x0[c] = rotate_about(x0[c], C, A, trim[c, 0, None])
            angle[c] -= trim[c, 0] + trim[c, 1]
            left[c] = angle[c]
        bad = np.nonzero(cut & ~(left > 0))[0]
        if bad.size:
            raise FabricationError(f"member {names[bad[0]]} is too short for the members/nodes it meets at its ends",
                                   parameter="member_width")
    extr = np.zeros((k, 3))
    radius = np.full(k, np.inf)
    surfaces = [None] * k
    s = np.nonzero(st)[0]
    if s.size:
        extr[s] = x1[s] - x0[s]
        d = extr[s] / np.linalg.norm(extr[s], axis=1, keepdims=True)
        far = x1[s] + (prof[s, 0] - x0[s])
        nn = np.cross(np.roll(prof[s], -1, axis=1) - prof[s], d[:, None])
        nn /= np.linalg.norm(nn, axis=2, keepdims=True)
        for r, i in enumerate(s.tolist()):
            surfaces[i] = ([{"type": "plane", "point": prof[i, 0].copy(), "normal": -d[r]},
                            {"type": "plane", "point": far[r], "normal": d[r]}]
                           + [{"type": "plane", "point": prof[i, j].copy(), "normal": nn[r, j]} for j in range(4)])
    c = np.nonzero(~st)[0]
    if c.size:
        C, A = centre[c], axis[c]
        rel = prof[c] - C[:, None]
        z = np.einsum("kij,kj->ki", rel, A)
        rad = rel - z[..., None] * A[:, None]
        rr = np.linalg.norm(rad, axis=2)
        ref = x0[c] - C - np.einsum("ij,ij->i", x0[c] - C, A)[:, None] * A
        nref = np.linalg.norm(ref, axis=1)
        bad = np.any(np.einsum("kij,kj->ki", rad, ref) <= 0, axis=1) | np.any(rr <= eps * nref[:, None], axis=1)
        if bad.any():
            r = int(np.nonzero(bad)[0][0])
            raise FabricationError(f"member {names[c[r]]}: its cross-section reaches the axis of its circle (radius "
                                   f"{nref[r]:.4g}); use a smaller member height/width or offset",
                                   parameter="member_height")
        radius[c] = nref
        m0 = np.cross(A, ref)
        m0 /= np.linalg.norm(m0, axis=1, keepdims=True)
        ca, sa = np.cos(angle[c]), np.sin(angle[c])
        r1 = ca[:, None] * ref + sa[:, None] * np.cross(A, ref)
        m1 = np.cross(A, r1) / np.linalg.norm(r1, axis=1, keepdims=True)
        P, Q = prof[c], np.roll(prof[c], -1, axis=1)
        seg = _classify_segments(P.reshape(-1, 3), Q.reshape(-1, 3), np.repeat(C, 4, axis=0),
                                 np.repeat(A, 4, axis=0), eps)
        for r, i in enumerate(c.tolist()):
            surfaces[i] = [{"type": "plane", "point": x0[i].copy(), "normal": -m0[r]},
                           {"type": "plane", "point": x1[i].copy(), "normal": m1[r]}] + seg[4 * r:4 * r + 4]
    curved = angle > 0
    arc_len = np.linalg.norm(x1 - x0, axis=1)
    arc_len[curved] = radius[curved] * angle[curved]
    data = {"arc_length": arc_len, "radius": radius, "angle_deg": np.degrees(angle),
            "height": upper - lower, "width": np.full(k, float(width)), "lower": lower.copy()}
    return MemberSet(list(names), prof, np.asarray(centre, dtype=float), np.asarray(axis, dtype=float),
                     np.asarray(angle, dtype=float), extr, surfaces, data, base, float(eps))


# ---------------------------------------------------------------------- nodes
@dataclass
class NodeSet:
    """Cylinders: base centre ``base (k, 3)``, unit ``axis (k, 3)``, ``radius``, ``height``
    (a float, or ``(k,)`` when node tops are lowered under their panels)."""

    names: list
    base: np.ndarray
    axis: np.ndarray
    radius: float
    height: object

    def heights(self) -> np.ndarray:
        """``(k,)`` height of every cylinder."""
        return np.broadcast_to(np.asarray(self.height, dtype=float), (len(self.names),)).copy()

    def __len__(self) -> int:
        return len(self.names)

    def subset(self, idx) -> "NodeSet":
        """The nodes ``idx: (j,) int``, in that order."""
        idx = np.asarray(idx, dtype=np.int64)
        h = self.height if np.ndim(self.height) == 0 else np.asarray(self.height)[idx]
        return NodeSet([self.names[i] for i in idx], self.base[idx], self.axis[idx], self.radius, h)
