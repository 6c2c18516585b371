"""Catmull–Clark subdivision of quad meshes, and the subdivide-then-optimise loop.

Seed ``001_*`` §3.4 (after Liu et al. 2006): a coarse design mesh is refined by a quad
subdivision scheme, which destroys planarity/circularity, then optimised again; repeating gives
a hierarchy of circular (or planar, conical) meshes.

Rules (quads only): face point = centroid; interior edge point = mean of the edge's ends and its
two face points; interior vertex ``(F + 2E + (k - 3) V) / k`` (``F``, ``E`` the means of the
adjacent face points and edge midpoints, ``k`` the valence).  Boundary edges give their
midpoint, boundary vertices ``(a + 6 v + b) / 8`` along the boundary polyline, and corners
(vertices with one face) stay put — so the boundary curve is a cubic B-spline of the old one.

>>> from cyclidic_cad import primitives
>>> m = primitives.torus(nu=8, nv=6)
>>> s = catmull_clark(m)
>>> s.n_faces, s.grid.rows, s.grid.cols, s.is_closed
(192, 16, 12, True)
"""
from __future__ import annotations

import numpy as np

from ..mesh import QuadMesh
from .stencils import vertex_rings

__all__ = ["catmull_clark", "subdivide", "refine_and_optimize"]


def catmull_clark(mesh: QuadMesh) -> QuadMesh:
    """One Catmull–Clark step.

    New vertices: the old ones (``0..n-1``), one per edge (``n + e``), one per face
    (``n + E + f``).  Face ``f`` corner ``k`` becomes the quad ``[v_k, edge(k, k+1), face f,
    edge(k-1, k)]``, so orientation is kept.  A grid mesh gives a grid mesh (``(2 rows) x (2
    cols)`` faces) with its vertices reordered into grid order.
    """
    x = mesh.vertices
    f = mesh.faces
    n, m, E = mesh.n_vertices, mesh.n_faces, mesh.n_edges
    edges, ef, fe = mesh.edges, mesh.edge_faces, mesh.face_edges
    fp = x[f].mean(axis=1)
    mid = 0.5 * (x[edges[:, 0]] + x[edges[:, 1]])
    interior = np.all(ef >= 0, axis=1)
    ep = mid.copy()
    ie = np.nonzero(interior)[0]
    ep[ie] = 0.5 * (mid[ie] + 0.5 * (fp[ef[ie, 0]] + fp[ef[ie, 1]]))

    # vertex points
    nf = np.bincount(f.reshape(-1), minlength=n).astype(float)
    Fsum = np.zeros((n, 3))
    for k in range(4):
        np.add.at(Fsum, f[:, k], fp)
    Msum = np.zeros((n, 3))
    np.add.at(Msum, edges[:, 0], mid)
    np.add.at(Msum, edges[:, 1], mid)
    val = np.bincount(edges.reshape(-1), minlength=n).astype(float)
    vp = x.copy()
    bnd = np.zeros(n, dtype=bool)
    bnd[mesh.boundary_vertices] = True
    inner = (~bnd) & (nf > 0)
    k = val[inner]
    vp[inner] = (Fsum[inner] / nf[inner, None] + 2.0 * Msum[inner] / k[:, None]
                 + (k[:, None] - 3.0) * x[inner]) / k[:, None]
    rings = vertex_rings(mesh)
    for v in np.nonzero(bnd & (nf >= 2))[0]:
        r = rings.ring[v]
        vp[v] = (x[r[0]] + 6.0 * x[v] + x[r[-1]]) / 8.0

    pts = np.concatenate([vp, ep, fp])
    k4 = np.arange(4)
    new_faces = np.stack([f, n + fe, np.broadcast_to((n + E + np.arange(m))[:, None], (m, 4)),
                          n + fe[:, (k4 - 1) % 4]], axis=2).reshape(-1, 4)

    g = mesh.grid
    if g is None:
        return QuadMesh(pts, new_faces)
    nu = g.rows + (0 if g.closed_u else 1)
    nv = g.cols + (0 if g.closed_v else 1)
    NU, NV = (2 * g.rows if g.closed_u else 2 * g.rows + 1), (2 * g.cols if g.closed_v else 2 * g.cols + 1)
    index = np.full((NU, NV), -1, dtype=np.int64)
    ii, jj = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    index[2 * ii, 2 * jj] = ii * nv + jj
    fi, fj = np.meshgrid(np.arange(g.rows), np.arange(g.cols), indexing="ij")
    fid = fi * g.cols + fj
    index[2 * fi + 1, 2 * fj + 1] = n + E + fid
    # side 0 of face (i, j) runs (i, j) -> (i+1, j): grid point (2i+1, 2j)
    index[2 * fi + 1, 2 * fj] = n + fe[fid, 0]
    # side 3 runs (i, j+1) -> (i, j): grid point (2i, 2j+1)
    index[2 * fi, 2 * fj + 1] = n + fe[fid, 3]
    if not g.closed_u:   # side 1 of the last row of faces: grid points (2 rows, 2j+1)
        index[2 * g.rows, 2 * fj[-1] + 1] = n + fe[fid[-1], 1]
    if not g.closed_v:   # side 2 of the last column of faces: grid points (2i+1, 2 cols)
        index[2 * fi[:, -1] + 1, 2 * g.cols] = n + fe[fid[:, -1], 2]
    out = QuadMesh.from_grid(pts[index], closed_u=g.closed_u, closed_v=g.closed_v)
    return out


def subdivide(mesh: QuadMesh, levels: int = 1) -> QuadMesh:
    """``levels`` Catmull–Clark steps."""
    for _ in range(int(levels)):
        mesh = catmull_clark(mesh)
    return mesh


def refine_and_optimize(mesh: QuadMesh, levels: int = 1, mode: str = "circular", **kwargs):
    """Alternate Catmull–Clark and :func:`~cyclidic_cad.optimize.optimize` ``levels`` times
    (optimising the input first).  Returns the list of results, coarsest first; the last one's
    ``mesh`` is the finest."""
    from .api import optimize
    results = [optimize(mesh, mode, **kwargs)]
    for _ in range(int(levels)):
        results.append(optimize(catmull_clark(results[-1].mesh), mode, **kwargs))
    return results
