"""Quad meshes: vertices, faces, their edges and adjacency, and per-face residuals.

A :class:`QuadMesh` holds ``vertices: (n, 3) float`` and ``faces: (m, 4) int`` (each row in
cyclic order).  Topology is derived once and cached: undirected edges, which faces lie on either
side of each edge, the boundary, vertex valences.  Faces must be consistently oriented (every
interior edge is used once in each direction): that is what lets a frame be carried from face to
face without ambiguity.

>>> import numpy as np
>>> from cyclidic_cad import QuadMesh
>>> m = QuadMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
>>> m.n_vertices, m.n_faces, m.n_edges
(4, 1, 4)
>>> float(m.circularity_residuals()[0]) < 1e-15
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .errors import DegenerateEdgeError, MeshError, NonCircularFaceError
from .tolerance import DEFAULT_TOLERANCE, Tolerance
from .values import Immutable, digest, memo, same

__all__ = ["QuadMesh", "GridInfo", "circumcircles", "circle_distance"]


@dataclass(frozen=True)
class GridInfo:
    """Structure of a mesh made from a grid of points.

    ``rows``/``cols`` count faces in the u and v directions; face ``(i, j)`` has index
    ``i * cols + j`` and vertices ``(i, j), (i+1, j), (i+1, j+1), (i, j+1)`` (u first, so the
    face's first edge runs along u).  ``closed_u`` means row ``rows`` wraps onto row 0.
    """

    rows: int
    cols: int
    closed_u: bool = False
    closed_v: bool = False

    def face(self, i: int, j: int) -> int:
        """Index of the face in grid row ``i`` and column ``j``."""
        return int(i) * self.cols + int(j)


def circumcircles(a, b, c):
    """Circles through three points.

    ``a, b, c: (..., 3) float`` → ``centre: (..., 3)``, ``axis: (..., 3)`` (unit, along
    ``(b-a) x (c-a)``), ``radius: (...,)``.  Collinear triples give ``nan``.
    """
    a, b, c = (np.asarray(x, dtype=float) for x in (a, b, c))
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    nn = np.einsum("...i,...i->...", n, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        off = (np.cross(n, ab) * np.einsum("...i,...i->...", ac, ac)[..., None]
               + np.cross(ac, n) * np.einsum("...i,...i->...", ab, ab)[..., None]) / (2.0 * nn[..., None])
        axis = n / np.sqrt(nn)[..., None]
    centre = a + off
    radius = np.linalg.norm(off, axis=-1)
    return centre, axis, radius


def circle_distance(p, centre, axis, radius):
    """Distance of points ``p: (..., 3)`` from circles given by centre, unit axis and radius."""
    d = np.asarray(p, dtype=float) - centre
    h = np.einsum("...i,...i->...", d, axis)
    inplane = d - h[..., None] * axis
    rho = np.linalg.norm(inplane, axis=-1)
    return np.hypot(h, rho - radius)


class QuadMesh(Immutable):
    """A quad mesh ``vertices: (n, 3) float``, ``faces: (m, 4) int``.

    Construction checks indices and finiteness (a :class:`~cyclidic_cad.errors.MeshError` names
    the offending face or vertex); the topological checks (manifold, orientable) run when the
    edge structure is first needed, and :meth:`validate` runs everything including degenerate
    edges.

    A mesh is an immutable value (:mod:`cyclidic_cad.values`): ``vertices`` and ``faces`` are
    read-only copies of the input, attributes cannot be set (:meth:`with_vertices` gives a mesh
    on new positions), and the derived topology and geometry (edges, adjacency, ``quads``,
    ``scale``, ...) are computed once from them into a private memo, as read-only arrays.  Two
    meshes are ``==`` when their vertices, faces and grid structure are exactly equal.
    """

    _changed_copy = "use mesh.with_vertices(new_vertices) or QuadMesh(vertices, faces)"

    def __init__(self, vertices, faces, *, grid: GridInfo | None = None):
        v = np.array(vertices, dtype=float)
        f = np.array(faces)
        if v.ndim != 2 or v.shape[1] != 3:
            raise MeshError(f"vertices must have shape (n, 3), got {v.shape}", parameter="vertices")
        if f.size == 0:
            raise MeshError("the mesh has no faces", parameter="faces")
        if f.ndim != 2 or f.shape[1] != 4:
            raise MeshError(f"faces must have shape (m, 4) (quads only), got {f.shape}", parameter="faces")
        if not np.issubdtype(f.dtype, np.integer):
            if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
                raise MeshError("face indices must be integers", parameter="faces")
        f = f.astype(np.int64)
        bad = np.nonzero(~np.all(np.isfinite(v), axis=1))[0]
        if bad.size:
            raise MeshError(f"vertex {bad[0]} has a non-finite coordinate {v[bad[0]].tolist()}", vertex=bad[0])
        out = np.nonzero(np.any((f < 0) | (f >= len(v)), axis=1))[0]
        if out.size:
            raise MeshError(f"face {out[0]} refers to a vertex index outside 0..{len(v) - 1}: {f[out[0]].tolist()}",
                            face=out[0])
        srt = np.sort(f, axis=1)
        rep = np.nonzero(np.any(srt[:, 1:] == srt[:, :-1], axis=1))[0]
        if rep.size:
            raise DegenerateEdgeError(f"face {rep[0]} uses a vertex twice: {f[rep[0]].tolist()}", face=rep[0])
        v.setflags(write=False)
        f.setflags(write=False)
        if grid is not None and not isinstance(grid, GridInfo):
            raise MeshError(f"grid must be a GridInfo, got {type(grid).__name__}", parameter="grid")
        self._set(_vertices=v, _faces=f, grid=grid)

    # ------------------------------------------------------------------ basic data
    @property
    def vertices(self) -> np.ndarray:
        """``(n, 3) float``, read-only."""
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        """``(m, 4) int``, read-only, each row in cyclic order."""
        return self._faces

    @property
    def n_vertices(self) -> int:
        return len(self._vertices)

    @property
    def n_faces(self) -> int:
        return len(self._faces)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    @memo
    def quads(self) -> np.ndarray:
        """``(m, 4, 3) float``: the corner points of every face."""
        return self._vertices[self._faces]

    @memo
    def scale(self) -> float:
        """Bounding-box diagonal, the length scale for relative tolerances."""
        v = self._vertices[np.unique(self._faces)]
        return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))

    def with_vertices(self, vertices) -> "QuadMesh":
        """The same topology (and grid structure) on new vertex positions ``(n, 3)``."""
        return QuadMesh(vertices, self._faces, grid=self.grid)

    # ------------------------------------------------------------------ topology
    @memo
    def _topology(self):
        f = self._faces
        m = len(f)
        a = f.reshape(-1)
        b = np.roll(f, -1, axis=1).reshape(-1)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = lo * np.int64(self.n_vertices) + hi
        uniq, inv = np.unique(key, return_inverse=True)
        inv = inv.reshape(-1)
        edges = np.stack([uniq // self.n_vertices, uniq % self.n_vertices], axis=1)
        forward = a < b  # half-edge runs lo -> hi
        side = np.where(forward, 0, 1)
        slot = inv * 2 + side
        counts = np.bincount(slot, minlength=2 * len(edges))
        if np.any(counts > 1):
            s = int(np.nonzero(counts > 1)[0][0])
            e = edges[s // 2]
            faces_here = np.nonzero(inv.reshape(m, 4) == s // 2)[0]
            raise MeshError(
                f"edge {e[0]}-{e[1]} is used twice in the same direction (by faces {sorted(set(faces_here.tolist()))}): "
                "the mesh is non-manifold or its faces are not consistently oriented", edge=tuple(e))
        edge_faces = np.full((len(edges), 2), -1, dtype=np.int64)
        edge_sides = np.full((len(edges), 2), -1, dtype=np.int64)
        hid = np.arange(4 * m)
        edge_faces[inv, side] = hid // 4
        edge_sides[inv, side] = hid % 4
        return edges, inv.reshape(m, 4), edge_faces, edge_sides

    @property
    def edges(self) -> np.ndarray:
        """``(e, 2) int``: undirected edges, each stored as ``(lo, hi)`` with ``lo < hi``."""
        return self._topology[0]

    @property
    def face_edges(self) -> np.ndarray:
        """``(m, 4) int``: edge index of side ``k`` of each face (from corner ``k`` to ``k+1``)."""
        return self._topology[1]

    @property
    def edge_faces(self) -> np.ndarray:
        """``(e, 2) int``: the face using the edge as ``lo -> hi`` and the one using ``hi -> lo``
        (``-1`` where there is none: a boundary edge)."""
        return self._topology[2]

    @property
    def edge_sides(self) -> np.ndarray:
        """``(e, 2) int``: which side (0..3) of ``edge_faces`` the edge is, ``-1`` where none."""
        return self._topology[3]

    def edge_index(self, a: int, b: int) -> int:
        """Index of the edge between vertices ``a`` and ``b``; ``MeshError`` if there is none."""
        lo, hi = min(int(a), int(b)), max(int(a), int(b))
        e = self.edges
        i = np.searchsorted(e[:, 0] * self.n_vertices + e[:, 1], lo * self.n_vertices + hi)
        if i < len(e) and e[i, 0] == lo and e[i, 1] == hi:
            return int(i)
        raise MeshError(f"there is no edge between vertices {a} and {b}", edge=(a, b))

    @memo
    def boundary_edges(self) -> np.ndarray:
        """``(k,) int``: indices of edges with a face on one side only."""
        return np.nonzero(np.any(self.edge_faces < 0, axis=1))[0]

    @memo
    def interior_edges(self) -> np.ndarray:
        """``(k,) int``: indices of edges with a face on both sides."""
        return np.nonzero(np.all(self.edge_faces >= 0, axis=1))[0]

    @memo
    def boundary_vertices(self) -> np.ndarray:
        """``(k,) int``: vertices on a boundary edge."""
        return np.unique(self.edges[self.boundary_edges])

    @memo
    def valence(self) -> np.ndarray:
        """``(n,) int``: number of edges at each vertex."""
        return np.bincount(self.edges.reshape(-1), minlength=self.n_vertices)

    @memo
    def face_adjacency(self) -> np.ndarray:
        """``(m, 4) int``: the face across side ``k`` of each face, ``-1`` on the boundary."""
        ef = self.edge_faces
        fe = self.face_edges
        own = np.arange(self.n_faces)[:, None]
        other = np.where(ef[fe, 0] == own, ef[fe, 1], ef[fe, 0])
        return other

    def face_components(self, cut) -> np.ndarray:
        """``(m,) int``: the piece each face is in when the mesh is cut along the edges ``cut``
        (``(e,) bool`` mask or edge indices): faces are joined across every other interior edge.
        Pieces are numbered in the order of their lowest face index.

        >>> import numpy as np
        >>> from cyclidic_cad import QuadMesh
        >>> g = np.stack(np.meshgrid(np.arange(4.0), np.arange(2.0), [0.0], indexing="ij"), -1)[:, :, 0]
        >>> m = QuadMesh.from_grid(g)                      # 3 faces in a row
        >>> cut = [int(e) for e in m.interior_edges if set(m.edge_faces[e]) == {1, 2}]
        >>> m.face_components(cut).tolist()
        [0, 0, 1]
        """
        cut = np.asarray(cut)
        is_cut = cut if cut.dtype == bool else np.isin(np.arange(self.n_edges), cut)
        inner = self.interior_edges
        keep = inner[~is_cut[inner]]
        ef, m = self.edge_faces, self.n_faces
        g = coo_matrix((np.ones(len(keep)), (ef[keep, 0], ef[keep, 1])), shape=(m, m))
        _, lab = connected_components(g, directed=False)
        first = np.full(lab.max() + 1, m, dtype=np.int64)
        np.minimum.at(first, lab, np.arange(m))
        rank = np.empty_like(first)
        rank[np.argsort(first)] = np.arange(len(first))
        return rank[lab]

    @property
    def is_closed(self) -> bool:
        """True when the mesh has no boundary."""
        return len(self.boundary_edges) == 0

    # ------------------------------------------------------------------ geometry
    def circumcircles(self):
        """Circle through the first three corners of every face:
        ``centre: (m, 3)``, ``axis: (m, 3)`` (unit, along the face normal), ``radius: (m,)``."""
        q = self.quads
        return circumcircles(q[:, 0], q[:, 1], q[:, 2])

    def circularity_residuals(self) -> np.ndarray:
        """``(m,) float``: distance of each face's fourth vertex from the circle through the other
        three, divided by that circle's radius (``inf`` where the three are collinear)."""
        c, a, r = self.circumcircles()
        d = circle_distance(self.quads[:, 3], c, a, r)
        with np.errstate(invalid="ignore", divide="ignore"):
            res = d / r
        return np.where(np.isfinite(res), res, np.inf)

    def planarity_residuals(self) -> np.ndarray:
        """``(m,) float``: distance between the two diagonals of each face divided by their mean
        length (0 for a planar quad)."""
        q = self.quads
        d1, d2 = q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]
        n = np.cross(d1, d2)
        nn = np.linalg.norm(n, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            dist = np.abs(np.einsum("ij,ij->i", q[:, 1] - q[:, 0], n)) / nn
        mean = 0.5 * (np.linalg.norm(d1, axis=1) + np.linalg.norm(d2, axis=1))
        dist = np.where(nn > 0, dist, 0.0)
        return dist / mean

    def edge_lengths(self) -> np.ndarray:
        """``(e,) float``."""
        e = self.edges
        return np.linalg.norm(self._vertices[e[:, 1]] - self._vertices[e[:, 0]], axis=1)

    # ------------------------------------------------------------------ validation
    def validate(self, tol: Tolerance = DEFAULT_TOLERANCE, *, circular: bool = False) -> "QuadMesh":
        """Check the mesh and return it.

        Raises :class:`DegenerateEdgeError` for an edge shorter than ``tol.degenerate`` times the
        mesh size, :class:`MeshError` for non-manifold or inconsistently oriented topology, and
        (with ``circular=True``) :class:`NonCircularFaceError` naming the worst face whose
        circularity residual exceeds ``tol.circularity``.
        """
        _ = self._topology
        lengths = self.edge_lengths()
        short = np.nonzero(lengths <= tol.degenerate * max(self.scale, 1e-300))[0]
        if short.size:
            raise self._degenerate_edge_error(short, lengths, tol)
        if circular:
            res = self.circularity_residuals()
            bad = np.nonzero(~(res <= tol.circularity))[0]
            if bad.size:
                worst = int(bad[np.argmax(np.where(np.isfinite(res[bad]), res[bad], np.inf))])
                what = ("its first three vertices are collinear" if not np.isfinite(res[worst])
                        else f"circularity residual {res[worst]:.3g} > tolerance {tol.circularity:.3g}")
                raise NonCircularFaceError(
                    f"face {worst} {self._faces[worst].tolist()} is not circular: {what}"
                    + (f" ({bad.size} faces fail)" if bad.size > 1 else ""), face=worst)
        return self

    def _degenerate_edge_error(self, short, lengths, tol: Tolerance) -> DegenerateEdgeError:
        """The error for the edges ``short: (k,) int`` below ``tol.degenerate`` of the mesh size.

        The size is the bounding-box diagonal, so one vertex placed absurdly far away (a typo in
        an exponent) makes ordinary edges "degenerate".  When the size is set by such a vertex
        (farther from the vertices' median than ``sqrt(1 / tol.degenerate)`` median edge lengths,
        a million with the default tolerance), that vertex is named instead of an unrelated edge;
        an edge whose vertices do coincide is always named itself.
        """
        lengths_short = lengths[short]
        if np.any(lengths_short == 0.0):
            k = int(short[np.argmax(lengths_short == 0.0)])
            e = self.edges[k]
            return DegenerateEdgeError(f"edge {e[0]}-{e[1]} is degenerate: its vertices coincide", edge=tuple(e))
        used = np.unique(self._faces)
        v = self._vertices[used]
        dist = np.linalg.norm(v - np.median(v, axis=0), axis=1)
        far = int(np.argmax(dist))
        median_edge = float(np.median(lengths))
        if median_edge > 0 and dist[far] > np.sqrt(1.0 / tol.degenerate) * median_edge:
            vertex = int(used[far])
            return DegenerateEdgeError(
                f"vertex {vertex} at {self._vertices[vertex].tolist()} is {dist[far]:.3g} from the other vertices' "
                f"median, {dist[far] / median_edge:.3g} times the median edge length {median_edge:.3g}: a misplaced "
                f"vertex? ({short.size} edges are shorter than {tol.degenerate:.0e} of the size it gives the mesh)",
                vertex=vertex)
        k = int(short[0])
        e = self.edges[k]
        return DegenerateEdgeError(
            f"edge {e[0]}-{e[1]} is degenerate: length {lengths[k]:.3g}, below {tol.degenerate:.0e} of the mesh "
            f"size {self.scale:.3g}", edge=tuple(e))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_grid(cls, points, *, closed_u: bool = False, closed_v: bool = False) -> "QuadMesh":
        """Mesh of a grid ``points: (nu, nv, 3)``.

        With ``closed_u`` the last row of faces joins row ``nu - 1`` back to row 0 (the grid then
        holds each point once: do not repeat the first row at the end); likewise ``closed_v``.
        Face ``(i, j)`` is ``[(i, j), (i+1, j), (i+1, j+1), (i, j+1)]``.
        """
        p = np.asarray(points, dtype=float)
        if p.ndim != 3 or p.shape[2] != 3:
            raise MeshError(f"grid points must have shape (nu, nv, 3), got {p.shape}", parameter="points")
        nu, nv = p.shape[:2]
        rows = nu if closed_u else nu - 1
        cols = nv if closed_v else nv - 1
        if rows < 1 or cols < 1 or (closed_u and nu < 3) or (closed_v and nv < 3):
            raise MeshError(f"grid of {nu} x {nv} points gives no faces", parameter="points")
        i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
        i, j = i.reshape(-1), j.reshape(-1)
        i1, j1 = (i + 1) % nu, (j + 1) % nv
        idx = lambda a, b: a * nv + b  # noqa: E731
        faces = np.stack([idx(i, j), idx(i1, j), idx(i1, j1), idx(i, j1)], axis=1)
        return cls(p.reshape(-1, 3), faces, grid=GridInfo(rows, cols, closed_u, closed_v))

    # ------------------------------------------------------------------ value semantics
    def __eq__(self, other):
        if not isinstance(other, QuadMesh):
            return NotImplemented
        return self is other or (self.grid == other.grid and same(self._faces, other._faces)
                                 and same(self._vertices, other._vertices))

    def __hash__(self):
        return self._hash

    @memo
    def _hash(self) -> int:
        return hash((digest(self._vertices), digest(self._faces), self.grid))

    def isclose(self, other: "QuadMesh", tol: Tolerance = DEFAULT_TOLERANCE) -> bool:
        """The same mesh up to rounding: equal faces and every vertex within ``tol.degenerate``
        times the mesh size of the other's (the grid structure is not compared)."""
        if not isinstance(other, QuadMesh) or not same(self._faces, other._faces) \
                or self._vertices.shape != other._vertices.shape:
            return False
        d = np.abs(self._vertices - other._vertices).max(initial=0.0)
        return bool(d <= tol.degenerate * max(self.scale, other.scale))

    def __repr__(self) -> str:
        g = "" if self.grid is None else f", grid {self.grid.rows}x{self.grid.cols}"
        return f"QuadMesh({self.n_vertices} vertices, {self.n_faces} faces{g})"
