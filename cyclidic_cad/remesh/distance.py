"""Exact distances from points to a triangle mesh.

:func:`point_mesh_distance` measures how far a fitted (or remeshed) surface is from the mesh the
designer brought.  It is written here in numpy/scipy rather than taken from trimesh or libigl
because it must run inside FreeCAD's own Python (3.11, numpy 1.24, scipy 1.10), where neither is
installed; it uses nothing but ``numpy`` and ``scipy.spatial.cKDTree``.

Candidate rule (why no closer triangle is ever skipped)
-------------------------------------------------------
Every triangle ``t`` has a centroid ``c_t`` and a bounding-sphere radius
``r_t = max_i |v_i - c_t|`` about it, so for any point ``p`` its distance satisfies
``d(p, t) >= |p - c_t| - r_t``.  Triangles are put into radius classes (a KD-tree over the
centroids of each class, ``R_c`` the largest radius in class ``c``).  For each point the ``k``
nearest centroids of a class are queried and measured exactly; ``d*`` is the best distance
found so far over all classes.  Every centroid not returned is at least as far as the ``k``-th
one, ``D_k``, so if ``D_k - R_c >= d*`` no unreturned triangle of the class can be closer.
Points for which this fails are queried again with ``2k`` (until ``k`` covers the class).
Since ``d*`` only decreases, a test passed earlier stays valid.  The result is therefore exact
(up to floating point) for every point, whatever the mesh's triangle sizes.

>>> import numpy as np
>>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]); T = np.array([[0, 1, 2]])
>>> d, q, t = point_mesh_distance([[0.2, 0.2, 1.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]], V, T)
>>> np.round(d, 6).tolist(), np.round(q, 6).tolist()
([1.0, 1.0, 0.707107], [[0.2, 0.2, 0.0], [1.0, 0.0, 0.0], [0.5, 0.5, 0.0]])
"""
from __future__ import annotations

import numpy as np

from ..errors import MeshError

__all__ = ["point_mesh_distance", "closest_point_on_triangles"]


def closest_point_on_triangles(p, a, b, c) -> np.ndarray:
    """``(..., 3)``: the point of triangle ``(a, b, c)`` closest to ``p`` (all ``(..., 3)``, broadcast).

    Exact case analysis over the seven Voronoi regions (three vertices, three edges, the face),
    as in Ericson, *Real-Time Collision Detection*, 5.1.5, vectorised.  Degenerate (zero-area)
    triangles fall into an edge or vertex region and are handled as segments.
    """
    p, a, b, c = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (p, a, b, c)))
    ab, ac, ap = b - a, c - a, p - a

    def dot(x, y):
        return np.einsum("...i,...i->...", x, y)

    d1, d2 = dot(ab, ap), dot(ac, ap)
    bp = p - b
    d3, d4 = dot(ab, bp), dot(ac, bp)
    cp = p - c
    d5, d6 = dot(ab, cp), dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2

    out = np.empty_like(p)
    done = np.zeros(p.shape[:-1], dtype=bool)

    def put(mask, value):
        m = mask & ~done
        out[m] = value[m] if np.ndim(value) == p.ndim else value
        done[m] = True

    with np.errstate(divide="ignore", invalid="ignore"):
        put((d1 <= 0) & (d2 <= 0), a)                                    # vertex a
        put((d3 >= 0) & (d4 <= d3), b)                                   # vertex b
        put((d6 >= 0) & (d5 <= d6), c)                                   # vertex c
        t = d1 / (d1 - d3)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + t[..., None] * ab)     # edge ab
        t = d2 / (d2 - d6)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + t[..., None] * ac)     # edge ac
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + t[..., None] * (c - b))  # edge bc
        den = va + vb + vc
        v = vb / den
        w = vc / den
        face = a + v[..., None] * ab + w[..., None] * ac
        rest = ~done
        out[rest] = face[rest]
    # a degenerate triangle can leave NaN in the face formula (den = 0): fall back to its edges
    bad = ~np.all(np.isfinite(out), axis=-1)
    if np.any(bad):
        out[bad] = _closest_on_edges(p[bad], a[bad], b[bad], c[bad])
    return out


def _closest_on_edges(p, a, b, c):
    best, bd = None, None
    for x, y in ((a, b), (b, c), (c, a)):
        e = y - x
        ee = np.einsum("ij,ij->i", e, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(np.where(ee > 0, np.einsum("ij,ij->i", p - x, e) / ee, 0.0), 0.0, 1.0)
        q = x + t[:, None] * e
        d = np.einsum("ij,ij->i", p - q, p - q)
        if best is None:
            best, bd = q, d
        else:
            m = d < bd
            best[m], bd[m] = q[m], d[m]
    return best


def _radius_classes(r):
    """Group triangles by bounding radius: class ``j`` holds radii in ``(2^(j-1) m, 2^j m]``,
    ``m`` the median radius (all radii <= 2 m in class 0)."""
    m = float(np.median(r))
    if m <= 0:
        return [np.arange(len(r))]
    j = np.maximum(0, np.ceil(np.log2(np.maximum(r, 1e-300) / m)).astype(int) - 1)
    return [np.nonzero(j == c)[0] for c in np.unique(j)]


def point_mesh_distance(points, vertices, triangles, *, k: int = 8, chunk: int = 65536):
    """Exact distance from each point to a triangle mesh.

    Parameters
    ----------
    points: (q, 3) float
    vertices: (n, 3) float
    triangles: (t, 3) int
    k:
        Nearest centroids measured in the first round per radius class (doubled for points where
        the candidate rule of the module docstring is not yet satisfied).
    chunk:
        Points processed at a time (bounds memory: about ``chunk * k * 200`` bytes).

    Returns
    -------
    distance: (q,) float
    closest: (q, 3) float
        The closest point on the mesh.
    triangle: (q,) int
        The triangle it lies on (the first found among equals).
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    V = np.asarray(vertices, dtype=float)
    T = np.asarray(triangles)
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {V.shape}", parameter="vertices")
    if T.ndim != 2 or T.shape[1] != 3 or len(T) == 0:
        raise MeshError(f"triangles must have shape (t, 3), t >= 1, got {T.shape}", parameter="triangles")
    T = T.astype(np.int64)
    bad = np.nonzero(np.any((T < 0) | (T >= len(V)), axis=1))[0]
    if bad.size:
        raise MeshError(f"triangle {bad[0]} refers to a vertex outside 0..{len(V) - 1}: {T[bad[0]].tolist()}",
                        face=bad[0])
    if not np.all(np.isfinite(P)):
        raise MeshError("points must be finite", parameter="points")
    from scipy.spatial import cKDTree

    A, B, C = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    cen = (A + B + C) / 3.0
    rad = np.sqrt(np.max(np.stack([((X - cen) ** 2).sum(1) for X in (A, B, C)], axis=1), axis=1))
    rad = rad * (1 + 1e-12) + 1e-300            # a hair of slack for rounding in the bound
    classes = [(cls, cKDTree(cen[cls]), float(rad[cls].max())) for cls in _radius_classes(rad)]

    q = len(P)
    dist = np.full(q, np.inf)
    near = np.zeros((q, 3))
    tri = np.full(q, -1, dtype=np.int64)
    for s in range(0, q, chunk):
        sl = slice(s, min(q, s + chunk))
        p = P[sl]
        best = np.full(len(p), np.inf)
        bq = np.zeros((len(p), 3))
        bt = np.full(len(p), -1, dtype=np.int64)
        for cls, tree, R in classes:
            todo = np.arange(len(p))
            kk = min(k, len(cls))
            done_k = 0
            while todo.size:
                D, I = tree.query(p[todo], k=kk)
                D = D.reshape(len(todo), -1)
                I = I.reshape(len(todo), -1)
                # only the centroids not measured in an earlier round of this class
                Dn, In = D[:, done_k:], cls[I[:, done_k:]]
                pt = p[todo][:, None, :]
                cq = closest_point_on_triangles(pt, A[In], B[In], C[In])
                dd = np.sqrt(((cq - pt) ** 2).sum(-1))
                j = np.argmin(dd, axis=1)
                r = np.arange(len(todo))
                cand = dd[r, j]
                better = cand < best[todo]
                w = todo[better]
                best[w], bq[w], bt[w] = cand[better], cq[r, j][better], In[r, j][better]
                if kk >= len(cls):
                    break
                ok = D[:, -1] - R >= best[todo]
                todo = todo[~ok]
                done_k = kk
                kk = min(2 * kk, len(cls))
        dist[sl], near[sl], tri[sl] = best, bq, bt
    return dist, near, tri
