"""Small quad meshes with irregular vertices on known surfaces (for tests, docs and benches).

* :func:`cube_sphere_dome` — the upper half of a cube's quad grid projected onto the unit
  sphere: four interior valence-3 vertices (the cube's top corners), every vertex on the sphere.
* :func:`sector_disk` — ``n`` quadrilateral sectors (each an ``k x k`` grid) around one vertex
  of valence ``n``, lifted onto a surface ``z = f(x, y)`` or mapped by any function.
* :func:`saddle_valence5` — :func:`sector_disk` with 5 sectors on ``z = (x^2 - y^2) / 4``.
* :func:`torus_corner3` — :func:`sector_disk` with 3 sectors mapped onto a torus patch.

The meshes are *not* circular: they are inputs for :func:`cyclidic_cad.optimize.circularize`
and :func:`cyclidic_cad.openings.build_openings`.

>>> import numpy as np
>>> m = cube_sphere_dome(2)
>>> m.n_vertices, m.n_faces, bool(np.allclose(np.linalg.norm(m.vertices, axis=1), 1.0))
(17, 12, True)
"""
from __future__ import annotations

import numpy as np

from ..mesh import QuadMesh

__all__ = ["cube_sphere_dome", "sector_disk", "saddle_valence5", "torus_corner3"]


def _merge(points, quads, digits=9):
    """Merge equal points: ``points: (p, 3)``, ``quads: (m, 4)`` into a :class:`QuadMesh`."""
    key = np.round(points, digits)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return QuadMesh(points[first[order]], rank[inv][np.asarray(quads)])


def cube_sphere_dome(n: int = 4, radius: float = 1.0) -> QuadMesh:
    """The cube ``[-1, 1]^3`` with an ``n x n`` grid per face, its upper half (top face and the
    upper halves of the four sides; ``n`` even), centrally projected onto the sphere of
    ``radius`` about the origin.  Faces oriented outwards; the top corners have valence 3."""
    if n < 2 or n % 2:
        raise ValueError("n must be an even integer >= 2")
    t = np.linspace(-1.0, 1.0, n + 1)
    h = np.linspace(0.0, 1.0, n // 2 + 1)
    pts, quads = [], []

    def add(grid):                       # grid (a, b, 3) with (d/da x d/db) outward
        base = sum(len(p) for p in pts)
        a, b = grid.shape[:2]
        pts.append(grid.reshape(-1, 3))
        for i in range(a - 1):
            for j in range(b - 1):
                quads.append([base + i * b + j, base + (i + 1) * b + j, base + (i + 1) * b + j + 1,
                              base + i * b + j + 1])

    X, Y = np.meshgrid(t, t, indexing="ij")
    add(np.stack([X, Y, np.ones_like(X)], -1))                       # top, x then y: normal +z
    for sgn in (1.0, -1.0):
        A, Z = np.meshgrid(t, h, indexing="ij")
        # x = sgn side: params (y, z): d/dy x d/dz = +x; flip for -x
        g = np.stack([sgn * np.ones_like(A), A, Z], -1)
        add(g if sgn > 0 else g[::-1])
        g = np.stack([A, sgn * np.ones_like(A), Z], -1)              # y side: d/dx x d/dz = -y
        add(g[::-1] if sgn > 0 else g)
    P = np.concatenate(pts)
    mesh = _merge(P, quads)
    v = mesh.vertices
    return QuadMesh(radius * v / np.linalg.norm(v, axis=1)[:, None], mesh.faces)


def sector_disk(n: int, k: int = 3, radius: float = 1.0, lift=None) -> QuadMesh:
    """``n`` kite-shaped sectors around the origin of the xy-plane, each a ``k x k`` bilinear
    grid, merged into one disk whose centre has valence ``n``; ``lift(x, y) -> (..., 3)`` maps
    the plane onto a surface (default: the plane itself).  Faces oriented counter-clockwise
    seen from +z."""
    pts, quads = [], []
    s = np.linspace(0.0, 1.0, k + 1)
    for i in range(n):
        a0, a1 = 2 * np.pi * i / n, 2 * np.pi * (i + 1) / n
        P0 = np.zeros(2)
        P1 = radius * np.array([np.cos(a0), np.sin(a0)])
        P3 = radius * np.array([np.cos(a1), np.sin(a1)])
        am = 0.5 * (a0 + a1)
        P2 = radius / np.cos(np.pi / n) * np.array([np.cos(am), np.sin(am)]) if n > 2 else P1 + P3
        U, V = np.meshgrid(s, s, indexing="ij")
        g = ((1 - U) * (1 - V))[..., None] * P0 + (U * (1 - V))[..., None] * P1 + (U * V)[..., None] * P2 \
            + ((1 - U) * V)[..., None] * P3
        base = sum(len(p) for p in pts)
        pts.append(np.concatenate([g.reshape(-1, 2), np.zeros(((k + 1) ** 2, 1))], axis=1))
        b = k + 1
        for ii in range(k):
            for jj in range(k):
                quads.append([base + ii * b + jj, base + (ii + 1) * b + jj, base + (ii + 1) * b + jj + 1,
                              base + ii * b + jj + 1])
    mesh = _merge(np.concatenate(pts), quads)
    if lift is None:
        return mesh
    v = mesh.vertices
    return QuadMesh(np.asarray(lift(v[:, 0], v[:, 1])), mesh.faces)


def saddle_valence5(k: int = 3, size: float = 1.0) -> QuadMesh:
    """Five sectors on the saddle ``z = (x^2 - y^2) / 4`` (scaled by ``size``): one interior
    vertex of valence 5 at the saddle point."""
    return sector_disk(5, k, size, lift=lambda x, y: np.stack([x, y, (x * x - y * y) / (4.0 * size)], -1))


def torus_corner3(k: int = 3, R: float = 3.0, r: float = 1.0, size: float = 0.8, v0: float = 0.6) -> QuadMesh:
    """Three sectors mapped onto the torus ``(R, r)`` by ``(x, y) -> (u, v) = (x / R', v0 + y / r)``
    (``R'`` the parallel's radius at ``v0``): one interior vertex of valence 3 on the torus."""
    Rp = R + r * np.cos(v0)

    def lift(x, y):
        u, v = x / Rp, v0 + y / r
        return np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1)

    return sector_disk(3, k, size, lift=lift)
