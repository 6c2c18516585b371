"""Outlines: where a net ends.

An :class:`Outline` is the designer's edge of a roof — closed loops on (or near) the design
surface — together with the *cutting surface* through it: along every loop a direction
(``directions``), so that the loop swept along it, ``o(t) + s d(t)`` for ``|s| <= depth``, is a
band (the *curtain*) that crosses the net transversally.  A net built to overhang the outline
(``boundary="cover"``) is trimmed by the curtain: every patch it crosses keeps its exact
surface and is bounded by its intersection with the curtain
(:func:`cyclidic_cad.occ.trim.trim_shell`).

Two kinds:

* :meth:`Outline.of_surface` — the boundary of a :class:`~cyclidic_cad.remesh.Surface`'s region
  (a callable's parameter rectangle, a CAD face's wires, a mesh's boundary loops) mapped onto
  the surface; the curtain runs along the surface normals; a point is inside when its foot point
  on the surface is in the region.
* :meth:`Outline.prism` — a footprint polygon in the ``xy`` plane; the curtain is vertical (the
  prism over the footprint); a point is inside when its ``(x, y)`` is in the footprint.

Loops are split at *corners* (where the loop turns by more than ``corner_angle``): between two
corners a loop is one smooth piece (:meth:`Outline.pieces`), interpolated by one B-spline.

>>> import numpy as np
>>> o = Outline.prism([[0, 0], [4, 0], [4, 3], [0, 3]])
>>> o.inside([[1.0, 1.0, 7.0], [5.0, 1.0, 0.0]]).tolist(), round(o.length, 9)
([True, False], 14.0)
"""
from __future__ import annotations

import math

import numpy as np

from .errors import CyclidicInputError

__all__ = ["Outline", "OutlineError", "CORNER_ANGLE", "read_outline", "OUTLINE_EXTENSIONS"]

#: files :func:`read_outline` reads
OUTLINE_EXTENSIONS = (".json", ".dxf")

#: A loop turning by more than this (radians) at a vertex has a corner there.
CORNER_ANGLE = np.radians(30.0)


class OutlineError(CyclidicInputError):
    """An outline that cannot trim: fewer than three points, NaN, a loop of zero length."""


def _points_in_loops(p, loops) -> np.ndarray:
    """``(k,) bool``: even-odd rule of the 2D points ``p: (k, 2)`` against the closed polygons ``loops``."""
    from .remesh.surface import points_in_polygon
    out = np.zeros(len(p), dtype=bool)
    for L in loops:
        out ^= points_in_polygon(p, L)
    return out


#: a side longer than this share of its loop's length is a straight side of a polygon (both its
#: ends are corners), not a chord of a sampled curve
STRAIGHT_SIDE = 0.04


def _corners(points, normals, closed: bool, angle: float) -> np.ndarray:
    """``(c,) int``: vertices of the polyline ``points: (k, 3)`` where it turns by more than
    ``angle`` in the tangent plane of ``normals: (k, 3)``, or that end a straight side
    (:data:`STRAIGHT_SIDE`)."""
    k = len(points)
    nxt = np.roll(points, -1, axis=0) - points
    prv = points - np.roll(points, 1, axis=0)
    for d in (nxt, prv):
        d -= np.einsum("ij,ij->i", d, normals)[:, None] * normals
    a = np.arctan2(np.linalg.norm(np.cross(prv, nxt), axis=1), np.einsum("ij,ij->i", prv, nxt))
    side = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)
    long_ = side > STRAIGHT_SIDE * side.sum()
    c = np.nonzero((a > angle) | long_ | np.roll(long_, 1))[0]
    if not closed:
        c = np.union1d(c[(c > 0) & (c < k - 1)], [0, k - 1])
    return c.astype(np.int64)


def _chain_loops(P, scale: float) -> list:
    """The closed polygon ``P: (k, 3)`` without its doubled parts: a seam walked there and back
    (a mesh cut open into a disk) is dropped, which leaves the outer loop and the holes.
    Returns lists of polygon edge indices (edge ``i`` runs from vertex ``i`` to ``i + 1``), one
    list per loop, in order."""
    from scipy.spatial import cKDTree
    k = len(P)
    ident = np.arange(k)
    for i, j in sorted(cKDTree(P).query_pairs(1e-9 * scale)):
        ident[j] = ident[i]
    ident = ident[ident]
    edges = [(int(ident[i]), int(ident[(i + 1) % k]), i) for i in range(k) if ident[i] != ident[(i + 1) % k]]
    have = {(a, b) for a, b, _ in edges}
    kept = [(a, b, i) for a, b, i in edges if (b, a) not in have]
    if len(kept) == k:
        return [list(range(k))]
    starting = {}
    for a, b, i in kept:
        starting.setdefault(a, []).append((b, i))
    loops, used = [], set()
    for a0, b0, i0 in kept:
        if i0 in used:
            continue
        loop, b, i = [], b0, i0
        while True:
            used.add(i)
            loop.append(i)
            if b == a0:
                break
            nxt = [(bb, ii) for bb, ii in starting.get(b, []) if ii not in used]
            if not nxt:
                break
            b, i = nxt[0]
        if len(loop) >= 3:
            loops.append(loop)
    return loops


def _nearest_segments(points, loops, chunk: int = 2048):
    """``(distance (k,), loop (k,), segment (k,), s (k,))``: the nearest point of the closed
    polylines ``loops`` to each of ``points: (k, 3)``, on segment ``segment`` of loop ``loop`` at
    parameter ``s`` in [0, 1]."""
    A = np.concatenate(loops)
    B = np.concatenate([np.roll(L, -1, axis=0) for L in loops])
    which = np.concatenate([np.full(len(L), i) for i, L in enumerate(loops)])
    first = np.cumsum([0] + [len(L) for L in loops])[:-1]
    T = B - A
    tt = np.maximum(np.einsum("ij,ij->i", T, T), 1e-300)
    k = len(points)
    dist, seg, par = np.empty(k), np.empty(k, np.int64), np.empty(k)
    for i in range(0, k, chunk):
        R = points[i:i + chunk, None, :] - A[None]
        s = np.clip(np.einsum("pij,ij->pi", R, T) / tt, 0.0, 1.0)
        d = np.linalg.norm(R - s[..., None] * T[None], axis=2)
        j = np.argmin(d, axis=1)
        r = np.arange(len(j))
        dist[i:i + chunk], seg[i:i + chunk], par[i:i + chunk] = d[r, j], j, s[r, j]
    loop = which[seg]
    return dist, loop, seg - first[loop], par


def _side_vectors(L, D):
    """``(segment sides (k, 3), vertex sides (k, 3))``: unit ``d x t`` of every segment of the
    closed polyline ``L`` (``D``: the curtain's directions at its points), and at every vertex
    the normalised sum of its two segments' (the pseudo-normal: the right side at a corner)."""
    T = np.roll(L, -1, axis=0) - L
    Dm = D + np.roll(D, -1, axis=0)
    w = np.cross(Dm, T)
    w /= np.maximum(np.linalg.norm(w, axis=1, keepdims=True), 1e-300)
    v = w + np.roll(w, 1, axis=0)
    v /= np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)
    return w, v


def _loop_sides(loops, directions, inside) -> list:
    """Per loop, ``+1`` or ``-1``: the sign making ``d x t`` point into the region, by the global
    test ``inside`` at points a little to that side of the loop's longest segments."""
    out = []
    for L, D in zip(loops, directions):
        w, _ = _side_vectors(L, D)
        seg = np.linalg.norm(np.roll(L, -1, axis=0) - L, axis=1)
        idx = np.argsort(seg)[-min(9, len(seg)):]
        mid = 0.5 * (L[idx] + np.roll(L, -1, axis=0)[idx])
        step = 0.25 * seg[idx][:, None]
        a = inside(mid + step * w[idx])
        b = inside(mid - step * w[idx])
        out.append(1.0 if (a & ~b).sum() >= (b & ~a).sum() else -1.0)
    return out


def _curtain_side(points, loops, directions, signs, band):
    """``(near (k,) bool, inside (k,) bool)``: which points are within ``band`` of the loops, and
    for those whether they are on the region's side of the curtain."""
    dist, loop, seg, s = _nearest_segments(points, loops)
    near = dist <= band
    inside = np.zeros(len(points), dtype=bool)
    for i, (L, D) in enumerate(zip(loops, directions)):
        m = near & (loop == i)
        if not m.any():
            continue
        w, v = _side_vectors(L, D)
        j, t = seg[m], s[m]
        k = len(L)
        side = np.where((t <= 1e-9)[:, None], v[j], np.where((t >= 1 - 1e-9)[:, None], v[(j + 1) % k], w[j]))
        foot = L[j] + t[:, None] * (L[(j + 1) % k] - L[j])
        d = D[j] / np.linalg.norm(D[j], axis=1, keepdims=True)
        r = points[m] - foot
        r = r - np.einsum("ij,ij->i", r, d)[:, None] * d
        inside[m] = signs[i] * np.einsum("ij,ij->i", r, side) > 0
    return near, inside


class Outline:
    """Closed loops where a net ends, and the curtain through them.

    Attributes
    ----------
    loops: list of (k, 3) float
        Each loop's points in order (the last point is not repeated).
    directions: list of (k, 3) float
        Unit direction of the curtain at each point (surface normal, or ``+z`` for a prism).
    corners: list of (c,) int
        Per loop, the indices where it turns by more than the corner angle.
    kind: str
        ``"surface"`` or ``"prism"``.
    name: str
    """

    def __init__(self, loops, directions, kind: str, inside, corner_angle: float = CORNER_ANGLE,
                 name: str = "outline"):
        self.loops, self.directions, self.corners = [], [], []
        for i, (L, D) in enumerate(zip(loops, directions)):
            L = np.asarray(L, dtype=float)
            D = np.asarray(D, dtype=float)
            if L.ndim != 2 or L.shape[1] != 3 or len(L) < 3 or not np.all(np.isfinite(L)):
                raise OutlineError(f"outline loop {i} must be (k >= 3, 3) finite points, got shape {L.shape}",
                                   parameter="outline")
            n = np.linalg.norm(D, axis=1, keepdims=True)
            if D.shape != L.shape or not np.all(np.isfinite(D)) or not np.all(n > 0):
                raise OutlineError(f"outline loop {i}: directions must be (k, 3) non-zero finite vectors",
                                   parameter="outline")
            seg = np.linalg.norm(np.roll(L, -1, axis=0) - L, axis=1)
            if not seg.sum() > 0:
                raise OutlineError(f"outline loop {i} has zero length", parameter="outline")
            keep = seg > 1e-12 * seg.sum()
            L, D = L[keep], (D / n)[keep]
            self.loops.append(L)
            self.directions.append(D)
            self.corners.append(_corners(L, D, True, corner_angle))
        if not self.loops:
            raise OutlineError("an outline needs at least one loop", parameter="outline")
        self.kind = kind
        self._inside = inside
        self.name = name

    # ------------------------------------------------------------------ constructors
    @classmethod
    def of_surface(cls, surface, spacing: float | None = None, corner_angle: float = CORNER_ANGLE) -> "Outline":
        """The boundary of ``surface``'s region (``surface.boundary()`` in its parameter plane)
        on the surface (or, where ``surface.outline_points`` gives them, straight between those
        points: a fitted mesh's own boundary), its sides sampled every ``spacing`` (a length; default 1/200 of the
        surface's size), the curtain along the surface normals.  A region cut open along seams
        (a mesh with holes) gives its outer loop and one loop per hole.  Points are inside when
        their foot point on ``surface`` (continued beyond its rectangle) is in the region."""
        poly = np.asarray(surface.boundary(), dtype=float)
        scale = surface.scale
        spacing = float(spacing) if spacing else scale / 200.0
        base = getattr(surface, "base", surface)
        P = base.continued(poly[:, 0], poly[:, 1])[:, 0]
        given = getattr(surface, "outline_points", None)
        if given is not None and len(given) == len(poly):
            P = np.asarray(given, dtype=float)
        loops = _chain_loops(P, scale)
        pts, dirs = [], []
        k = len(poly)
        for loop in loops:
            ends = (np.array(loop) + 1) % k
            uv, nxt = poly[loop], poly[ends]
            seg = np.linalg.norm(P[ends] - P[loop], axis=1)
            n = np.maximum(1, np.ceil(seg / spacing).astype(int))
            w = np.concatenate([np.arange(m) / m for m in n])[:, None]
            i = np.repeat(np.arange(len(loop)), n)
            s = uv[i] + (nxt[i] - uv[i]) * w
            d = base.continued(s[:, 0], s[:, 1])
            nrm = np.cross(d[:, 1], d[:, 2])
            # the sides are straight between the outline's points in space (a mesh's boundary
            # edges), or the surface's curves between its parameter points
            pts.append(P[loop][i] + (P[ends][i] - P[loop][i]) * w if given is not None else d[:, 0])
            dirs.append(nrm)
        for H in getattr(surface, "holes", ()):   # a CAD face's inner wires
            H = np.asarray(H, dtype=float)
            Q = base.continued(H[:, 0], H[:, 1])[:, 0]
            seg = np.linalg.norm(np.roll(Q, -1, axis=0) - Q, axis=1)
            n = np.maximum(1, np.ceil(seg / spacing).astype(int))
            w = np.concatenate([np.arange(m) / m for m in n])[:, None]
            i = np.repeat(np.arange(len(H)), n)
            s = H[i] + (np.roll(H, -1, axis=0)[i] - H[i]) * w
            d = base.continued(s[:, 0], s[:, 1])
            pts.append(d[:, 0])
            dirs.append(np.cross(d[:, 1], d[:, 2]))
        region = surface.inside
        grid = None
        sides = []

        def inside(points):
            points = np.asarray(points, dtype=float).reshape(-1, 3)
            out = by_foot_point(points)
            # within half a band of the loops, the side of the curtain (which runs through the loops'
            # points, where a fit's outline may pass a little off them) decides
            if not sides:
                sides.extend(_loop_sides(pts, dirs, by_foot_point))
            near, side = _curtain_side(points, pts, dirs, sides, band)
            out[near] = side[near]
            return out

        def by_foot_point(points):
            nonlocal grid
            from scipy.spatial import cKDTree
            from .remesh.deviation import project_to_surface
            points = np.asarray(points, dtype=float).reshape(-1, 3)
            ext = surface if hasattr(surface, "base") else surface.extended(0.25 * scale)
            if grid is None:
                u, v, _ = ext.sample(96)
                uvg = np.stack([u.ravel(), v.ravel()], -1)
                grid = (cKDTree(ext.points(uvg[:, 0], uvg[:, 1])), uvg)
            _, idx = grid[0].query(points)
            uv, _ = project_to_surface(ext, points, grid[1][idx], iterations=20)
            return region(uv[:, 0], uv[:, 1])

        band = 4.0 * spacing
        return cls(pts, dirs, "surface", inside, corner_angle, name=f"outline of {surface.name}")

    @classmethod
    def prism(cls, footprint, *more, z: float = 0.0, corner_angle: float = 1e-9,
              name: str = "footprint") -> "Outline":
        """The vertical prism over ``footprint: (k, 2)`` (or ``(k, 3)``, its ``z`` ignored) and
        any further polygons ``more`` (holes, or separate parts: the even-odd rule), drawn at
        height ``z``.  The polygons are taken literally (every vertex where they turn is a
        corner, every side a plane of the curtain): the cut is where the inside test says (a
        curve given by points, e.g. a DXF circle flattened, is its polygon, within the
        flattening tolerance of the curve)."""
        loops = []
        for i, F in enumerate((footprint,) + more):
            F = np.asarray(F, dtype=float)
            if F.ndim != 2 or F.shape[1] not in (2, 3) or len(F) < 3 or not np.all(np.isfinite(F)):
                raise OutlineError(f"footprint {i} must be (k >= 3, 2) finite points, got shape {F.shape}",
                                   parameter="outline")
            if np.allclose(F[0, :2], F[-1, :2]):
                F = F[:-1]
            loops.append(F[:, :2])
        pts = [np.column_stack([L, np.full(len(L), float(z))]) for L in loops]
        dirs = [np.tile([0.0, 0.0, 1.0], (len(L), 1)) for L in loops]

        def inside(points):
            points = np.asarray(points, dtype=float).reshape(-1, 3)
            return _points_in_loops(points[:, :2], loops)

        return cls(pts, dirs, "prism", inside, corner_angle, name=name)

    def scaled(self, factor: float) -> "Outline":
        """The outline scaled by ``factor`` about the origin (a net scaled to another unit)."""
        f = float(factor)
        out = Outline.__new__(Outline)
        out.__dict__.update(self.__dict__)
        out.loops = [L * f for L in self.loops]
        inner = self._inside
        out._inside = lambda points: inner(np.asarray(points, dtype=float) / f)
        return out

    def at_height(self, z: float) -> "Outline":
        """A prism's footprint drawn at height ``z`` (the same prism)."""
        if self.kind != "prism":
            raise OutlineError("only a footprint's prism can be moved to another height", parameter="outline")
        out = Outline.__new__(Outline)
        out.__dict__.update(self.__dict__)
        out.loops = [np.column_stack([L[:, :2], np.full(len(L), float(z))]) for L in self.loops]
        return out

    # ------------------------------------------------------------------ queries
    def inside(self, points) -> np.ndarray:
        """``(k,) bool``: which of ``points: (k, 3)`` are inside the outline."""
        return np.asarray(self._inside(points), dtype=bool).reshape(-1)

    @property
    def length(self) -> float:
        """Total length of the loops (as polylines)."""
        return float(sum(np.linalg.norm(np.roll(L, -1, axis=0) - L, axis=1).sum() for L in self.loops))

    @property
    def scale(self) -> float:
        """Bounding-box diagonal of the loops."""
        P = np.concatenate(self.loops)
        return float(np.linalg.norm(np.ptp(P, axis=0)))

    def pieces(self) -> list:
        """The smooth pieces of the loops: ``(points (m, 3), directions (m, 3), closed)`` — from
        one corner to the next (both included), or a whole loop without corners (``closed``,
        its first point not repeated)."""
        out = []
        for L, D, C in zip(self.loops, self.directions, self.corners):
            if not len(C):
                out.append((L, D, True))
                continue
            k = len(L)
            for a, b in zip(C, np.roll(C, -1)):
                idx = np.arange(a, b + 1 if b > a else b + k + 1) % k
                out.append((L[idx], D[idx], False))
        return out

    def distance(self, points) -> np.ndarray:
        """``(k,)``: distance of ``points: (k, 3)`` from the curtain, measured across it (from
        the nearest loop segment, along the loop's side direction ``d x t``)."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        best = np.full(len(points), np.inf)
        for L, D in zip(self.loops, self.directions):
            a, b = L, np.roll(L, -1, axis=0)
            t = b - a
            tt = np.maximum(np.einsum("ij,ij->i", t, t), 1e-300)
            r = points[:, None, :] - a[None]
            s = np.clip(np.einsum("pij,ij->pi", r, t) / tt, 0.0, 1.0)
            foot = a[None] + s[..., None] * t[None]
            side = np.cross(D, t)
            side /= np.maximum(np.linalg.norm(side, axis=1, keepdims=True), 1e-300)
            along = np.abs(np.einsum("pij,ij->pi", points[:, None, :] - foot, side))
            gap = np.linalg.norm(points[:, None, :] - foot, axis=2)
            # across the band near the segment: the side offset; far from it: the whole distance
            d = np.where(gap <= 10 * np.sqrt(tt)[None], along, gap)
            best = np.minimum(best, d.min(axis=1))
        return best

    def __repr__(self) -> str:
        return f"Outline({self.name!r}, {self.kind}, loops={len(self.loops)}, length={self.length:.6g})"


def _footprint_json(path) -> list:
    import json
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise OutlineError(f"{path}: not a readable JSON outline ({exc})", parameter="outline") from None
    if isinstance(data, dict):
        loops = [data.get("footprint")] + list(data.get("holes") or [])
        if loops[0] is None:
            raise OutlineError(f'{path}: a JSON outline is {{"footprint": [[x, y], ...], "holes": [...]}} or a list '
                               "of [x, y] points", parameter="outline")
    else:
        loops = [data]
    out = []
    for i, L in enumerate(loops):
        try:
            A = np.asarray(L, dtype=float)
        except (TypeError, ValueError):
            A = np.zeros((0, 0))
        if A.ndim != 2 or A.shape[1] not in (2, 3) or len(A) < 3 or not np.all(np.isfinite(A)):
            raise OutlineError(f"{path}: {'the footprint' if i == 0 else f'hole {i - 1}'} must be at least three "
                               f"finite [x, y] points", parameter="outline")
        out.append(A[:, :2])
    return out


def _footprint_dxf(path, flatten: float) -> list:
    try:
        import ezdxf
    except ImportError:
        raise OutlineError("reading a DXF outline needs ezdxf: pip install 'cyclidic-cad[dxf]'",
                           parameter="outline") from None
    from ezdxf import bbox
    from ezdxf import path as dxfpath

    def unreadable(exc, what="not a readable DXF file"):
        why = " ".join(str(exc).split()) or type(exc).__name__
        return OutlineError(f"{path}: {what} ({why})", parameter="outline")

    # ezdxf meets a damaged file with whatever its parser raises (DXFError, but also ValueError,
    # IndexError, StopIteration ...): every failure inside the library is the file's
    try:
        doc = ezdxf.readfile(str(path))
        if not flatten:
            box = bbox.extents(doc.modelspace())
            flatten = (float(max(box.size.x, box.size.y)) if box.has_data else 1.0) / 20000.0
    except Exception as exc:  # noqa: BLE001 - see above
        raise unreadable(exc) from None
    if not (math.isfinite(flatten) and flatten > 0):
        raise OutlineError(f"{path}: the drawing's extents are not finite", parameter="outline")
    loops = []
    for e in doc.modelspace():
        try:
            kind = e.dxftype()
            closed = (kind in ("LWPOLYLINE", "POLYLINE") and e.is_closed) or kind in ("CIRCLE", "ELLIPSE") or \
                (kind == "SPLINE" and e.closed)
            if not closed:
                continue
            P = np.array([[v.x, v.y] for v in dxfpath.make_path(e).flattening(flatten)], dtype=float)
        except Exception as exc:  # noqa: BLE001 - a damaged entity
            raise unreadable(exc, f"entity {getattr(e.dxf, 'handle', '?')} cannot be read as a curve") from None
        if not np.isfinite(P).all():
            raise OutlineError(f"{path}: {kind} {e.dxf.handle} has a coordinate that is not finite",
                               parameter="outline")
        if len(P) > 1 and np.allclose(P[0], P[-1]):
            P = P[:-1]
        if len(P) >= 3:
            loops.append(P)
    if not loops:
        raise OutlineError(f"{path}: no closed polyline, circle, ellipse or spline in the DXF modelspace",
                           parameter="outline")
    return largest_first(loops)


def largest_first(loops) -> list:
    """The polygons ``loops`` (``(k, 2)`` each) by decreasing area: the footprint first, then its
    holes or further parts (the even-odd rule does not care, a reader of the report does)."""
    area = [abs(np.dot(L[:, 0], np.roll(L[:, 1], -1)) - np.dot(L[:, 1], np.roll(L[:, 0], -1))) for L in loops]
    return [loops[i] for i in np.argsort(area)[::-1]]


def read_outline(path, flatten: float | None = None) -> Outline:
    """The footprint outline in ``path`` as a vertical prism (:meth:`Outline.prism`), in the
    model's units: a JSON file (``{"footprint": [[x, y], ...], "holes": [[[x, y], ...], ...]}``
    or a plain list of ``[x, y]`` points) or a DXF file (every closed LWPOLYLINE, POLYLINE,
    CIRCLE, ELLIPSE or SPLINE of the modelspace, curves flattened to ``flatten``: default 1/20000
    of the drawing's size; the largest loop is the footprint, loops inside it holes)."""
    import os
    ext = os.path.splitext(str(path))[1].lower()
    if ext not in OUTLINE_EXTENSIONS:
        raise OutlineError(f"{path}: an outline file is .json or .dxf", parameter="outline")
    if not os.path.isfile(path):
        raise OutlineError(f"{path}: no such outline file", parameter="outline")
    if ext == ".json":
        loops = _footprint_json(path)
    else:
        loops = _footprint_dxf(path, flatten)
    return Outline.prism(*loops, name=os.path.basename(str(path)))

