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

import numpy as np

from .errors import CyclidicInputError

__all__ = ["Outline", "OutlineError", "CORNER_ANGLE"]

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


def _corners(points, normals, closed: bool, angle: float) -> np.ndarray:
    """``(c,) int``: vertices of the polyline ``points: (k, 3)`` where it turns by more than
    ``angle`` in the tangent plane of ``normals: (k, 3)``."""
    k = len(points)
    nxt = np.roll(points, -1, axis=0) - points
    prv = points - np.roll(points, 1, axis=0)
    for d in (nxt, prv):
        d -= np.einsum("ij,ij->i", d, normals)[:, None] * normals
    a = np.arctan2(np.linalg.norm(np.cross(prv, nxt), axis=1), np.einsum("ij,ij->i", prv, nxt))
    c = np.nonzero(a > angle)[0]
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
        on the surface, its sides sampled every ``spacing`` (a length; default 1/200 of the
        surface's size), the curtain along the surface normals.  A region cut open along seams
        (a mesh with holes) gives its outer loop and one loop per hole.  Points are inside when
        their foot point on ``surface`` (continued beyond its rectangle) is in the region."""
        poly = np.asarray(surface.boundary(), dtype=float)
        scale = surface.scale
        spacing = float(spacing) if spacing else scale / 200.0
        base = getattr(surface, "base", surface)
        P = base.continued(poly[:, 0], poly[:, 1])[:, 0]
        loops = _chain_loops(P, scale)
        pts, dirs = [], []
        k = len(poly)
        for loop in loops:
            ends = (np.array(loop) + 1) % k
            uv, nxt = poly[loop], poly[ends]
            seg = np.linalg.norm(P[ends] - P[loop], axis=1)
            n = np.maximum(1, np.ceil(seg / spacing).astype(int))
            s = np.concatenate([a + (b - a) * (np.arange(m) / m)[:, None] for a, b, m in zip(uv, nxt, n)])
            d = base.continued(s[:, 0], s[:, 1])
            nrm = np.cross(d[:, 1], d[:, 2])
            pts.append(d[:, 0])
            dirs.append(nrm)
        region = surface.inside
        grid = None

        def inside(points):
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

        return cls(pts, dirs, "surface", inside, corner_angle, name=f"outline of {surface.name}")

    @classmethod
    def prism(cls, footprint, *more, z: float = 0.0, corner_angle: float = CORNER_ANGLE,
              name: str = "footprint") -> "Outline":
        """The vertical prism over ``footprint: (k, 2)`` (or ``(k, 3)``, its ``z`` ignored) and
        any further polygons ``more`` (holes, or separate parts: the even-odd rule), drawn at
        height ``z``."""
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
