"""Vertex rings and the linear stencils the optimiser uses (fairness, vertex normals).

The one-ring of a vertex is its neighbours in the cyclic order given by the faces' orientation:
in a face ``[..., p, v, q, ...]`` the ring steps from ``q`` (the next corner) to ``p`` (the
previous one), and the face across edge ``v-p`` continues from there.  An interior vertex has a
closed ring (as many neighbours as faces), a boundary vertex an open one (one more neighbour
than faces) that starts and ends on its two boundary edges.

>>> from cyclidic_cad import QuadMesh
>>> import numpy as np
>>> g = np.stack(np.meshgrid(np.arange(3.0), np.arange(3.0), [0.0], indexing="ij"), -1)[:, :, 0]
>>> m = QuadMesh.from_grid(g)
>>> rings = vertex_rings(m)
>>> sorted(rings.ring[4]), bool(rings.closed[4]), bool(rings.closed[1])
([1, 3, 5, 7], True, False)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import MeshError
from ..mesh import QuadMesh

__all__ = ["Rings", "vertex_rings", "fairness_operator", "vertex_normals", "boundary_tangents"]


@dataclass(frozen=True)
class Rings:
    """Ordered one-rings: ``ring[v]`` a list of neighbour indices, ``closed: (n,) bool`` (interior
    vertex), ``n_faces: (n,) int`` (faces at the vertex)."""

    ring: list
    closed: np.ndarray
    n_faces: np.ndarray


def vertex_rings(mesh: QuadMesh) -> Rings:
    """Ordered one-ring of every vertex (see the module docstring for the orientation)."""
    f = mesh.faces
    n = mesh.n_vertices
    v = f.reshape(-1)
    nxt = np.roll(f, -1, axis=1).reshape(-1)
    prv = np.roll(f, 1, axis=1).reshape(-1)
    succ: list[dict] = [dict() for _ in range(n)]
    for a, b, c in zip(v.tolist(), nxt.tolist(), prv.tolist()):
        succ[a][b] = c
    ring, closed = [], np.zeros(n, dtype=bool)
    nf = np.bincount(v, minlength=n)
    for i in range(n):
        s = succ[i]
        if not s:
            ring.append([])
            continue
        targets = set(s.values())
        starts = [a for a in s if a not in targets]
        if len(starts) > 1:
            raise MeshError(f"vertex {i} is non-manifold: its faces form {len(starts)} separate fans", vertex=i)
        start = starts[0] if starts else next(iter(s))
        out = [start]
        cur = start
        while cur in s:
            cur = s[cur]
            if cur == start:
                break
            out.append(cur)
        if len(out) != len(s) + (0 if not starts else 1):
            raise MeshError(f"vertex {i} is non-manifold: its faces do not form one fan", vertex=i)
        closed[i] = not starts
        ring.append(out)
    return Rings(ring, closed, nf)


def fairness_operator(mesh: QuadMesh, rings: Rings | None = None) -> sp.csr_matrix:
    """``(k, n)`` sparse operator of discrete fairness (apply to each coordinate).

    Regular interior vertices (4 faces) get the two second differences ``a - 2v + b`` of the
    mesh polylines through them (``a, b`` opposite in the ring), boundary vertices with two or
    more faces the second difference along the boundary polyline, irregular interior vertices the
    umbrella ``mean(ring) - v``.  Boundary corners (one face) get nothing.
    """
    rings = vertex_rings(mesh) if rings is None else rings
    rows, cols, vals = [], [], []
    k = 0
    for v, (r, cl, nf) in enumerate(zip(rings.ring, rings.closed, rings.n_faces)):
        if cl and len(r) == 4:
            for a, b in ((r[0], r[2]), (r[1], r[3])):
                rows += [k, k, k]
                cols += [a, v, b]
                vals += [1.0, -2.0, 1.0]
                k += 1
        elif cl and len(r) >= 3:
            w = 1.0 / len(r)
            rows += [k] * (len(r) + 1)
            cols += list(r) + [v]
            vals += [w] * len(r) + [-1.0]
            k += 1
        elif not cl and nf >= 2:
            rows += [k, k, k]
            cols += [r[0], v, r[-1]]
            vals += [1.0, -2.0, 1.0]
            k += 1
    return sp.csr_matrix((vals, (rows, cols)), shape=(k, mesh.n_vertices))


def vertex_normals(mesh: QuadMesh) -> np.ndarray:
    """``(n, 3)`` unit vertex normals: sum of the adjacent faces' diagonal cross products
    (zero rows for isolated vertices)."""
    q = mesh.quads
    fn = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    vn = np.zeros((mesh.n_vertices, 3))
    for k in range(4):
        np.add.at(vn, mesh.faces[:, k], fn)
    ln = np.linalg.norm(vn, axis=1)
    return np.where(ln[:, None] > 0, vn / np.where(ln > 0, ln, 1.0)[:, None], 0.0)


def boundary_tangents(mesh: QuadMesh, rings: Rings | None = None) -> np.ndarray:
    """``(n, 3)`` unit tangent of the boundary polyline at boundary vertices with two or more
    faces (chord between the two boundary neighbours); zero elsewhere."""
    rings = vertex_rings(mesh) if rings is None else rings
    x = mesh.vertices
    t = np.zeros((mesh.n_vertices, 3))
    for v, (r, cl, nf) in enumerate(zip(rings.ring, rings.closed, rings.n_faces)):
        if not cl and nf >= 2:
            d = x[r[-1]] - x[r[0]]
            ln = np.linalg.norm(d)
            if ln > 0:
                t[v] = d / ln
    return t
