"""Polygon meshes as designers bring them: triangles, quads and larger polygons, mixed.

A :class:`PolygonMesh` holds ``vertices: (n, 3) float`` and ``faces``, a list of int arrays of
any sizes >= 3 (each in cyclic order).  It is the input of :func:`cyclidic_cad.remesh.fit.fit_surface`
(mesh in, smooth parametric surface out).  Faces are stored flat (``face_indices`` and
``face_offsets``, CSR style) so that everything is vectorised.

Construction checks what every later step relies on and names the culprit in a
:class:`~cyclidic_cad.errors.MeshError`: finite coordinates (``vertex=``), vertex indices in
range, at least 3 vertices per face, no vertex used twice in a face and no face of zero area
(``face=``).  Topology (edges, boundary loops, Euler characteristic) is derived on demand;
non-manifold edges and inconsistent orientation are reported naming the edge.

>>> import numpy as np
>>> m = PolygonMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]], [[0, 1, 2, 3], [1, 4, 2]])
>>> m.n_faces, m.triangles().shape, m.is_disk
(2, (3, 3), True)
>>> [loop.tolist() for loop in m.boundary_loops()]
[[0, 1, 4, 2, 3]]
>>> round(m.area, 12)
1.5
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from ..errors import DegenerateEdgeError, MeshError
from ..tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["PolygonMesh"]


class PolygonMesh:
    """A polygon mesh ``vertices: (n, 3) float`` with faces of any sizes >= 3.

    Parameters
    ----------
    vertices: (n, 3) float
    faces:
        A sequence of int sequences (one per face, cyclic order, >= 3 vertices each), or a
        ``(m, k)`` int array when all faces have ``k`` vertices.
    tol:
        ``tol.degenerate`` is the smallest accepted face area relative to ``scale ** 2``.
    name:
        Used in messages (usually the file it came from).

    Meshes are immutable values: :meth:`with_vertices` returns a new mesh.
    """

    def __init__(self, vertices, faces, *, tol: Tolerance = DEFAULT_TOLERANCE, name: str = "mesh"):
        v = np.array(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 3:
            raise MeshError(f"{name}: vertices must have shape (n, 3), got {v.shape}", parameter="vertices")
        bad = np.nonzero(~np.all(np.isfinite(v), axis=1))[0]
        if bad.size:
            raise MeshError(f"{name}: vertex {bad[0]} has a non-finite coordinate {v[bad[0]].tolist()}",
                            vertex=bad[0])
        arr = faces if isinstance(faces, np.ndarray) else None
        if arr is not None and arr.ndim == 2 and arr.shape[1] >= 3 and arr.shape[0] > 0 \
                and np.issubdtype(arr.dtype, np.integer):
            sizes = np.full(arr.shape[0], arr.shape[1], dtype=np.int64)    # fast path: (m, k) int array
            idx = arr.astype(np.int64).ravel()
        else:
            rows = list(faces)
            if not rows:
                raise MeshError(f"{name}: the mesh has no faces", parameter="faces")
            sizes = np.empty(len(rows), dtype=np.int64)
            flat = []
            for i, f in enumerate(rows):
                a = np.asarray(f)
                if a.ndim != 1:
                    raise MeshError(f"{name}: face {i} is not a list of vertex indices", face=i)
                if a.size and not np.issubdtype(a.dtype, np.integer):
                    if not np.issubdtype(a.dtype, np.number) or not np.all(np.isfinite(a)) \
                            or np.any(a != np.round(a)):
                        raise MeshError(f"{name}: face {i} has non-integer vertex indices {a.tolist()}", face=i)
                if a.size < 3:
                    raise MeshError(f"{name}: face {i} has {a.size} vertices; a face needs at least 3", face=i)
                sizes[i] = a.size
                flat.append(a.astype(np.int64))
            idx = np.concatenate(flat)
        off = np.concatenate([[0], np.cumsum(sizes)])
        fid = np.repeat(np.arange(len(sizes)), sizes)
        out = np.nonzero((idx < 0) | (idx >= len(v)))[0]
        if out.size:
            f = int(fid[out[0]])
            raise MeshError(f"{name}: face {f} refers to vertex {int(idx[out[0]])}, outside 0..{len(v) - 1} "
                            f"(0-based): {idx[off[f]:off[f + 1]].tolist()}", face=f)
        # a vertex used twice in one face
        key = fid * len(v) + idx
        srt = np.sort(key)
        dup = np.nonzero(srt[1:] == srt[:-1])[0]
        if dup.size:
            f = int(srt[dup[0]] // len(v))
            raise DegenerateEdgeError(f"{name}: face {f} uses vertex {int(srt[dup[0]] % len(v))} twice: "
                                      f"{idx[off[f]:off[f + 1]].tolist()}", face=f)
        self._vertices = v
        self._idx = idx
        self._off = off
        self._sizes = sizes
        self._fid = fid
        self.name = name
        self.tol = tol
        for a in (v, idx, off, sizes, fid):
            a.setflags(write=False)
        # zero-area faces (after the scale is known)
        areas = self.face_areas
        tiny = np.nonzero(areas <= tol.degenerate * max(self.scale, np.finfo(float).tiny) ** 2)[0]
        if tiny.size:
            f = int(tiny[0])
            raise DegenerateEdgeError(f"{name}: face {f} has zero area (vertices {self.face(f).tolist()})", face=f)

    # ------------------------------------------------------------------ data
    @property
    def vertices(self) -> np.ndarray:
        """``(n, 3) float``, read-only."""
        return self._vertices

    @property
    def faces(self) -> list:
        """List of ``(k_i,) int`` arrays, one per face."""
        return np.split(self._idx, self._off[1:-1])

    @property
    def face_indices(self) -> np.ndarray:
        """``(sum k_i,) int``: all faces' vertex indices, concatenated."""
        return self._idx

    @property
    def face_offsets(self) -> np.ndarray:
        """``(m + 1,) int``: face ``f`` is ``face_indices[face_offsets[f]:face_offsets[f + 1]]``."""
        return self._off

    @property
    def face_sizes(self) -> np.ndarray:
        """``(m,) int``: vertices per face."""
        return self._sizes

    def face(self, f: int) -> np.ndarray:
        """The vertex indices of face ``f``."""
        return self._idx[self._off[f]:self._off[f + 1]]

    @property
    def n_vertices(self) -> int:
        return len(self._vertices)

    @property
    def n_faces(self) -> int:
        return len(self._sizes)

    def with_vertices(self, vertices) -> "PolygonMesh":
        """The same faces on new vertex positions."""
        return PolygonMesh(vertices, self.faces, tol=self.tol, name=self.name)

    @classmethod
    def from_quadmesh(cls, mesh, **kw) -> "PolygonMesh":
        """From a :class:`cyclidic_cad.mesh.QuadMesh`."""
        return cls(mesh.vertices, mesh.faces, **kw)

    def to_quadmesh(self):
        """A :class:`cyclidic_cad.mesh.QuadMesh` when every face is a quad (``MeshError`` naming the
        first face that is not)."""
        from ..mesh import QuadMesh
        nq = np.nonzero(self._sizes != 4)[0]
        if nq.size:
            raise MeshError(f"{self.name}: face {nq[0]} has {self._sizes[nq[0]]} vertices; a QuadMesh needs quads "
                            "only", face=nq[0])
        return QuadMesh(self._vertices, self._idx.reshape(-1, 4))

    # ------------------------------------------------------------------ triangles
    @cached_property
    def _triangulation(self):
        v, idx, off, sz = self._vertices, self._idx, self._off, self._sizes
        tris, owner = [], []
        t3 = np.nonzero(sz == 3)[0]
        if t3.size:
            tris.append(idx[off[t3][:, None] + np.arange(3)])
            owner.append(t3)
        q = np.nonzero(sz == 4)[0]
        if q.size:
            c = idx[off[q][:, None] + np.arange(4)]
            d02 = np.linalg.norm(v[c[:, 0]] - v[c[:, 2]], axis=1)
            d13 = np.linalg.norm(v[c[:, 1]] - v[c[:, 3]], axis=1)
            s = d13 < d02                                  # split along the shorter diagonal
            a = np.where(s[:, None], c[:, [1, 2, 3]], c[:, [0, 1, 2]])
            b = np.where(s[:, None], c[:, [3, 0, 1]], c[:, [2, 3, 0]])
            tris += [a, b]
            owner += [q, q]
        p = np.nonzero(sz > 4)[0]
        if p.size:
            # fan from each polygon's first vertex: triangle j = (0, j + 1, j + 2)
            nt = sz[p] - 2
            pf = np.repeat(p, nt)
            j = np.arange(nt.sum()) - np.repeat(np.cumsum(nt) - nt, nt)
            base = off[pf]
            tris.append(np.stack([idx[base], idx[base + j + 1], idx[base + j + 2]], axis=1))
            owner.append(pf)
        T = np.concatenate(tris).astype(np.int64)
        F = np.concatenate(owner).astype(np.int64)
        order = np.argsort(F, kind="stable")
        T, F = T[order], F[order]
        T.setflags(write=False)
        F.setflags(write=False)
        return T, F

    def triangles(self, return_faces: bool = False):
        """``(t, 3) int`` triangles: triangles as they are, quads split along the shorter diagonal,
        larger polygons fanned from their first vertex; orientation kept.  With
        ``return_faces=True`` also ``(t,) int``, the face each triangle comes from."""
        T, F = self._triangulation
        return (T, F) if return_faces else T

    @cached_property
    def face_areas(self) -> np.ndarray:
        """``(m,) float``: area of each face (sum of its fan triangles, so a non-planar face counts
        the area of its triangulation)."""
        v = self._vertices
        # fan from each face's first vertex, independent of the diagonal choice in triangles()
        sz = self._sizes
        nt = sz - 2
        pf = np.repeat(np.arange(len(sz)), nt)
        j = np.arange(nt.sum()) - np.repeat(np.cumsum(nt) - nt, nt)
        base = self._off[pf]
        a, b, c = v[self._idx[base]], v[self._idx[base + j + 1]], v[self._idx[base + j + 2]]
        ta = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        return np.bincount(pf, weights=ta, minlength=len(sz))

    @property
    def area(self) -> float:
        """Total surface area."""
        return float(self.face_areas.sum())

    @cached_property
    def bounding_box(self) -> np.ndarray:
        """``(2, 3)``: min and max corner of the vertices used by faces."""
        used = self._vertices[np.unique(self._idx)]
        return np.array([used.min(axis=0), used.max(axis=0)])

    @property
    def scale(self) -> float:
        """Bounding-box diagonal (the length unit of relative tolerances)."""
        b = self.bounding_box
        return float(np.linalg.norm(b[1] - b[0]))

    # ------------------------------------------------------------------ topology
    @cached_property
    def _halfedges(self):
        """``(h, 2)`` directed edges (face order) and their face."""
        nxt = np.arange(len(self._idx)) + 1
        nxt[self._off[1:] - 1] = self._off[:-1]
        he = np.stack([self._idx, self._idx[nxt]], axis=1)
        return he, self._fid

    @cached_property
    def edges(self) -> np.ndarray:
        """``(e, 2) int`` undirected edges, ``lo < hi``.  Raises ``MeshError`` naming an edge shared by
        more than two faces (non-manifold) or used twice in the same direction (faces oriented
        inconsistently)."""
        he, fid = self._halfedges
        n = len(self._vertices)
        key = he[:, 0] * n + he[:, 1]
        sk = np.sort(key)
        rep = np.nonzero(sk[1:] == sk[:-1])[0]
        if rep.size:
            a, b = divmod(int(sk[rep[0]]), n)
            fs = fid[key == sk[rep[0]]]
            raise MeshError(f"{self.name}: edge {a}-{b} is used in the same direction by faces {fs.tolist()}: the "
                            "faces are not consistently oriented (or the edge is non-manifold)",
                            edge=(min(a, b), max(a, b)), face=int(fs[0]))
        lo, hi = np.minimum(he[:, 0], he[:, 1]), np.maximum(he[:, 0], he[:, 1])
        ukey, cnt = np.unique(lo * n + hi, return_counts=True)
        if np.any(cnt > 2):
            a, b = divmod(int(ukey[np.argmax(cnt > 2)]), n)
            raise MeshError(f"{self.name}: edge {a}-{b} is shared by more than two faces (non-manifold)", edge=(a, b))
        return np.stack(divmod(ukey, n), axis=1)

    @cached_property
    def mean_edge_length(self) -> float:
        """Mean length of the undirected edges."""
        e = self.edges
        return float(np.linalg.norm(self._vertices[e[:, 0]] - self._vertices[e[:, 1]], axis=1).mean())

    @cached_property
    def boundary_halfedges(self) -> np.ndarray:
        """``(b, 2) int``: directed edges (face orientation) without an opposite half-edge."""
        self.edges  # checks manifoldness and orientation
        he, _ = self._halfedges
        n = len(self._vertices)
        key = he[:, 0] * n + he[:, 1]
        rev = he[:, 1] * n + he[:, 0]
        return he[~np.isin(rev, key)]

    def boundary_loops(self) -> list:
        """Boundary loops as vertex index arrays (in face orientation), longest first (by edge
        count, then by length).  A boundary vertex touched by two loops (a pinch) is a
        ``MeshError`` naming the vertex."""
        b = self.boundary_halfedges
        if len(b) == 0:
            return []
        starts, cnt = np.unique(b[:, 0], return_counts=True)
        if np.any(cnt > 1):
            vx = int(starts[np.argmax(cnt > 1)])
            raise MeshError(f"{self.name}: the boundary passes through vertex {vx} more than once (the mesh is pinched "
                            "there: not a manifold with boundary)", vertex=vx)
        nxt = dict(zip(b[:, 0].tolist(), b[:, 1].tolist()))
        loops, seen = [], set()
        for s in b[:, 0].tolist():
            if s in seen:
                continue
            loop, x = [], s
            while x not in seen:
                seen.add(x)
                loop.append(x)
                x = nxt[x]
            loops.append(np.array(loop, dtype=np.int64))
        v = self._vertices

        def length(lp):
            return float(np.linalg.norm(v[np.roll(lp, -1)] - v[lp], axis=1).sum())

        loops.sort(key=lambda lp: (-len(lp), -length(lp)))
        return loops

    def cut_to_disk(self):
        """``(mesh, seams)``: a mesh of one piece without handles but with several boundary loops
        (a roof with openings, a tube) cut open into a disk, along a shortest path of edges from
        every inner loop to the loops already joined to the outer one; the path's vertices are
        doubled (the faces on its left get the copies), so the geometry is unchanged.  ``seams``:
        the paths, as ``(k,)`` vertex indices of the input.  A disk is returned as it is (no
        seams); a mesh with handles or several pieces is a ``MeshError``."""
        loops = self.boundary_loops()
        if self.n_components != 1 or not loops or self.euler_characteristic != 2 - len(loops):
            raise MeshError(f"{self.name}: only a mesh of one piece without handles can be cut open into a disk "
                            f"({self.n_components} pieces, {len(loops)} boundary loops, Euler characteristic "
                            f"{self.euler_characteristic})", parameter="mesh")
        mesh, seams, origin = self, [], np.arange(self.n_vertices)
        for _ in range(len(loops) - 1):
            loops = mesh.boundary_loops()
            if len(loops) == 1:
                break
            path = mesh._seam(loops)
            seams.append(origin[path])
            mesh, copies = mesh._cut_along(path)
            origin = np.r_[origin, origin[copies]]
        return mesh, seams

    def _seam(self, loops):
        """The shortest path of edges (through interior vertices) from the last boundary loop to
        the first (the longest)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra
        n = len(self._vertices)
        on_loop = -np.ones(n, dtype=np.int64)
        for k, lp in enumerate(loops):
            on_loop[lp] = k
        src, dst = loops[-1], loops[0]
        e = self.edges
        ok = np.ones(len(e), dtype=bool)
        for side in (0, 1):
            lab = on_loop[e[:, side]]
            ok &= (lab < 0) | (lab == len(loops) - 1) | (lab == 0)
        # no path runs along a boundary loop
        bnd = self.boundary_halfedges
        key = set(map(tuple, np.sort(bnd, axis=1).tolist()))
        ok &= np.array([tuple(x) not in key for x in e.tolist()])
        w = np.linalg.norm(self._vertices[e[ok, 0]] - self._vertices[e[ok, 1]], axis=1)
        g = coo_matrix((w, (e[ok, 0], e[ok, 1])), shape=(n, n))
        dist, pred, _ = dijkstra(g, directed=False, indices=src, min_only=True, return_predecessors=True)
        t = int(dst[np.argmin(dist[dst])])
        if not np.isfinite(dist[t]):
            raise MeshError(f"{self.name}: no path of edges joins boundary loop at vertex {int(src[0])} to the outer "
                            "loop", vertex=int(src[0]))
        path = [t]
        while pred[path[-1]] >= 0:
            path.append(int(pred[path[-1]]))
        return np.array(path[::-1], dtype=np.int64)

    def _cut_along(self, path):
        """``(mesh, copies)``: the mesh with the vertices of ``path`` (boundary to boundary)
        doubled for the faces on its left; ``copies``: the doubled input vertices, in the order
        of their new indices."""
        faces = [list(f) for f in self.faces]
        nxt, prv = {}, {}
        for fi, f in enumerate(faces):
            k = len(f)
            for j, v in enumerate(f):
                nxt[(fi, v)] = f[(j + 1) % k]
                prv[(fi, v)] = f[(j - 1) % k]
        by_next, by_prev = {}, {}             # (v, w) -> the face in which w follows / precedes v
        for (fi, v), w in nxt.items():
            by_next[(v, w)] = fi
        for (fi, v), u in prv.items():
            by_prev[(v, u)] = fi
        left = {}
        m = len(path)
        for i, v in enumerate(path.tolist()):
            group = []
            if i + 1 < m:                      # from the face left of v -> next, counter-clockwise
                f = by_next.get((v, int(path[i + 1])))
                stop = int(path[i - 1]) if i > 0 else None
                while f is not None and f not in group:
                    group.append(f)
                    u = prv[(f, v)]
                    if stop is not None and u == stop:
                        break
                    f = by_next.get((v, u))
            else:                              # the last vertex: from the face left of prev -> v, clockwise
                f = by_prev.get((v, int(path[i - 1])))
                while f is not None and f not in group:
                    group.append(f)
                    w = nxt[(f, v)]
                    f = by_prev.get((v, w))
            left[v] = group
        n = len(self._vertices)
        copies = np.array(path, dtype=np.int64)
        for k, v in enumerate(path.tolist()):
            for fi in left[v]:
                faces[fi] = [n + k if x == v else x for x in faces[fi]]
        V = np.vstack([self._vertices, self._vertices[copies]])
        return PolygonMesh(V, faces, name=self.name), copies

    @cached_property
    def n_components(self) -> int:
        """Number of edge-connected components (over the vertices used by faces)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        e = self.edges
        n = len(self._vertices)
        g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
        _, lab = connected_components(g, directed=False)
        return int(len(np.unique(lab[np.unique(self._idx)])))

    @property
    def euler_characteristic(self) -> int:
        """``V - E + F`` over the vertices used by faces."""
        return int(len(np.unique(self._idx)) - len(self.edges) + self.n_faces)

    @property
    def is_closed(self) -> bool:
        """No boundary edges."""
        return len(self.boundary_halfedges) == 0

    @property
    def is_disk(self) -> bool:
        """One connected piece with one boundary loop and Euler characteristic 1."""
        return len(self.boundary_loops()) == 1 and self.euler_characteristic == 1 and self.n_components == 1

    def vertex_areas(self) -> np.ndarray:
        """``(n,) float``: a third of the area of every triangle (of :meth:`triangles`) at each
        vertex (the barycentric lumped mass; zero for unused vertices)."""
        T = self.triangles()
        v = self._vertices
        ta = 0.5 * np.linalg.norm(np.cross(v[T[:, 1]] - v[T[:, 0]], v[T[:, 2]] - v[T[:, 0]]), axis=1)
        return np.bincount(T.ravel(), weights=np.repeat(ta / 3.0, 3), minlength=len(v))

    def __repr__(self) -> str:
        sizes = np.bincount(self._sizes)
        desc = ", ".join(f"{c} {'tri' if k == 3 else 'quad' if k == 4 else f'{k}-gon'}s"
                         for k, c in enumerate(sizes) if c)
        return f"PolygonMesh({self.name!r}, {self.n_vertices} vertices, {desc})"
