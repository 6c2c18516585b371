"""Principal curvatures and directions at the vertices of any polygon mesh.

At every vertex a height function ``z = f(x, y)`` is fitted by least squares to the vertices
within ``rings`` face rings, in the vertex's tangent frame — a quartic where that neighbourhood
surrounds the vertex, a cubic next to the boundary, a quadric on the boundary (one-sided
neighbourhoods make higher degrees extrapolate); the frame is then turned to the fitted normal
and the fit repeated.  Directions are accurate to a fraction of a degree inside a mesh of
moderate density; boundary vertices are first-order only (a few degrees on coarse grids).
The shape operator of the fitted surface at the vertex gives ``k1 >= k2`` and their directions.
The cross field of principal directions can then be smoothed (2-RoSy or 4-RoSy averaging over
the face neighbours, weighted by the anisotropy ``|k1 - k2|``), which mostly fills in the
directions at umbilic vertices from their anisotropic neighbours.

Sign convention: a curvature is positive where the surface bends towards ``normals``, the
normals following the faces' orientation (counter-clockwise seen from the normal's tip).

>>> import numpy as np
>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.analysis import principal_curvatures
>>> m = primitives.torus(R=3, r=1, nu=48, nv=24)
>>> c = principal_curvatures(m.vertices, m.faces)
>>> bool(np.allclose(c.k2, -1.0, atol=0.05))    # meridians: 1/r, bending away from the outer normal
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import MeshError
from ..tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["Curvature", "principal_curvatures", "edge_deviation", "polygon_faces"]


@dataclass(frozen=True)
class Curvature:
    """Principal curvatures and directions per vertex (``nan`` at vertices no face uses).

    Attributes
    ----------
    normals: (n, 3) float
        Unit normal of the fitted surface, on the side the faces' orientation gives.
    k1, k2: (n,) float
        Principal curvatures, ``k1 >= k2``, positive where the surface bends towards the normal.
    d1, d2: (n, 3) float
        Unit principal directions (tangent to the fitted surface), ``d2 = normals x d1``; after
        smoothing, ``d1`` is the smoothed direction nearest the measured one.
    anisotropy: (n,) float
        ``k1 - k2`` (``>= 0``): how well the directions are defined.
    umbilic: (n,) bool
        ``anisotropy <= tol.umbilic * max(|k1|, |k2|, 1 / size)``: directions unreliable (sphere
        points, flat points).
    """

    normals: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    anisotropy: np.ndarray
    umbilic: np.ndarray

    @property
    def umbilics(self) -> np.ndarray:
        """``(k,) int``: indices of the umbilic vertices."""
        return np.nonzero(self.umbilic)[0]

    @property
    def mean(self) -> np.ndarray:
        """``(n,) float``: mean curvature ``(k1 + k2) / 2``."""
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        """``(n,) float``: Gaussian curvature ``k1 k2``."""
        return self.k1 * self.k2


def polygon_faces(faces, n_vertices: int):
    """Faces as flat arrays: ``(index (s,) int, face_of (s,) int, next (s,) int)`` — the corner's
    vertex, its face, and the position in ``index`` of the face's next corner.  ``faces`` is a
    ``(m, k) int`` array or a list of index sequences of any lengths (>= 3)."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        f = faces.astype(np.int64)
        m, k = f.shape
        sizes = np.full(m, k, dtype=np.int64)
        index = f.reshape(-1)
    else:
        rows = [np.asarray(x, dtype=np.int64).reshape(-1) for x in faces]
        sizes = np.array([len(r) for r in rows], dtype=np.int64)
        index = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
        m = len(rows)
    if m == 0:
        raise MeshError("the mesh has no faces", parameter="faces")
    small = np.nonzero(sizes < 3)[0]
    if small.size:
        raise MeshError(f"face {small[0]} has {sizes[small[0]]} vertices; a face needs at least 3", face=small[0])
    face_of = np.repeat(np.arange(m), sizes)
    out = np.nonzero((index < 0) | (index >= n_vertices))[0]
    if out.size:
        raise MeshError(f"face {face_of[out[0]]} refers to a vertex index outside 0..{n_vertices - 1}",
                        face=face_of[out[0]])
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    pos = np.arange(len(index)) - start[face_of]
    nxt = start[face_of] + (pos + 1) % sizes[face_of]
    return index, face_of, nxt


def _neighbourhoods(index, face_of, n, m, rings):
    """Vertices within ``rings`` face rings of each vertex (itself included), as a padded
    ``(n, K) int`` array and its ``(n, K) bool`` mask, plus the one-ring in the same form."""
    VF = sp.csr_matrix((np.ones(len(index)), (index, face_of)), shape=(n, m))
    A = (VF @ VF.T).tocsr()
    A.data[:] = 1.0
    R = A
    for _ in range(rings - 1):
        R = (R @ A).tocsr()
        R.data[:] = 1.0
    return _padded(R), _padded(A)


def _padded(M):
    M = M.tocsr()
    M.sort_indices()
    counts = np.diff(M.indptr)
    K = int(counts.max()) if len(counts) else 0
    idx = np.zeros((M.shape[0], K), dtype=np.int64)
    mask = np.arange(K)[None, :] < counts[:, None]
    idx[mask] = M.indices
    return idx, mask


def _tangent_basis(n):
    """Two unit vectors ``(k, 3)`` completing the unit normals ``n (k, 3)`` to a right-handed frame."""
    a = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    e1 = np.cross(a, n)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(n, e1)


_MONOMIALS = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3),
              (4, 0), (3, 1), (2, 2), (1, 3), (0, 4)]
_TERMS = {2: 6, 3: 10, 4: 15}


def _fit(P, nbr, mask, centre, normal, degree_of):
    """Least-squares height function over each neighbourhood in the frame of ``normal``.

    Returns the frame ``(e1, e2, n0)`` and the derivatives ``fx, fy, fxx, fxy, fyy`` at the
    vertex (in the mesh's length units)."""
    e1, e2 = _tangent_basis(normal)
    d = P[nbr] - centre[:, None, :]                               # (k, K, 3)
    w = mask.astype(float)
    h = np.sqrt((np.einsum("ijk,ijk->ij", d, d) * w).sum(1) / np.maximum(w.sum(1) - 1, 1))
    h = np.where(h > 0, h, 1.0)
    x = np.einsum("ijk,ik->ij", d, e1) / h[:, None]
    y = np.einsum("ijk,ik->ij", d, e2) / h[:, None]
    z = np.einsum("ijk,ik->ij", d, normal) / h[:, None]
    # gentle distance weights: the far ring counts, the near one counts more
    w = w / (1.0 + x * x + y * y)
    cols = np.stack([x ** a * y ** b for a, b in _MONOMIALS], axis=-1)   # (k, K, 10)
    ncols = np.choose(degree_of - 2, [_TERMS[2], _TERMS[3], _TERMS[4]])
    cols = cols * (np.arange(len(_MONOMIALS))[None, None, :] < ncols[:, None, None])
    sw = np.sqrt(w)
    coef = np.einsum("ijk,ik->ij", np.linalg.pinv(cols * sw[..., None], rcond=1e-10), z * sw)
    fx, fy = coef[:, 1], coef[:, 2]
    fxx, fxy, fyy = 2.0 * coef[:, 3] / h, coef[:, 4] / h, 2.0 * coef[:, 5] / h
    return e1, e2, fx, fy, fxx, fxy, fyy


def principal_curvatures(vertices, faces, *, tol: Tolerance = DEFAULT_TOLERANCE, rings: int = 2,
                         smooth: int = 0, symmetry: int = 4) -> Curvature:
    """Principal curvatures and directions at the vertices of a polygon mesh.

    Parameters
    ----------
    vertices: (n, 3) float
    faces:
        ``(m, k) int`` (quads, triangles) or a list of index sequences of any lengths; faces
        must be consistently oriented for the normals to be.
    tol:
        ``tol.umbilic`` decides which vertices are umbilic.
    rings:
        Size of the fitting neighbourhood in face rings (2: the vertices of the faces around the
        faces around the vertex).  Quartic fits need 18 vertices there, cubics 12.
    smooth:
        Rounds of cross-field smoothing (0: the directions as measured).
    symmetry:
        4: smooth the cross ``{±d1, ±d2}`` (4-RoSy; d1 and d2 may swap where the field is
        ambiguous); 2: smooth the line field of ``d1`` (2-RoSy).

    Returns
    -------
    Curvature
    """
    P = np.asarray(vertices, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {P.shape}", parameter="vertices")
    bad = np.nonzero(~np.all(np.isfinite(P), axis=1))[0]
    if bad.size:
        raise MeshError(f"vertex {bad[0]} has a non-finite coordinate", vertex=bad[0])
    if not (isinstance(rings, (int, np.integer)) and rings >= 1):
        raise MeshError(f"rings must be a positive integer, got {rings!r}", parameter="rings")
    if symmetry not in (2, 4):
        raise MeshError(f"symmetry must be 2 or 4, got {symmetry!r}", parameter="symmetry")
    n = len(P)
    index, face_of, nxt = polygon_faces(faces, n)
    m = int(face_of[-1]) + 1
    # area-weighted vertex normals from the faces' Newell vectors
    newell = np.zeros((m, 3))
    np.add.at(newell, face_of, np.cross(P[index], P[index[nxt]]))
    vn = np.zeros((n, 3))
    np.add.at(vn, index, newell[face_of])
    used = np.zeros(n, dtype=bool)
    used[index] = True
    ln = np.linalg.norm(vn, axis=1)
    ok = used & (ln > 0)
    # boundary vertices (on an edge that one face uses): their neighbourhood is one-sided, a
    # quadric is all it supports (cubics and quartics extrapolate wildly there)
    a, b = index, index[nxt]
    key = np.minimum(a, b) * np.int64(n) + np.maximum(a, b)
    uk, cnt = np.unique(key, return_counts=True)
    once = uk[cnt == 1]
    on_boundary = np.zeros(n, dtype=bool)
    on_boundary[once // n] = True
    on_boundary[once % n] = True
    (nbr, mask), (one, one_mask) = _neighbourhoods(index, face_of, n, m, rings)
    vid = np.nonzero(ok)[0]
    nrm = vn[vid] / ln[vid, None]
    count = mask[vid].sum(1)
    # a quartic where the neighbourhood surrounds the vertex, a cubic near the boundary
    near = np.any(on_boundary[one[vid]] & one_mask[vid], axis=1)
    degree_of = np.where(on_boundary[vid], 2, np.where((count >= 18) & ~near, 4, np.where(count >= 12, 3, 2)))
    for _ in range(2):     # fit, turn the frame to the fitted normal, fit again
        e1, e2, fx, fy, fxx, fxy, fyy = _fit(P, nbr[vid], mask[vid], P[vid], nrm, degree_of)
        W = np.sqrt(1.0 + fx * fx + fy * fy)
        nrm = (nrm - fx[:, None] * e1 - fy[:, None] * e2) / W[:, None]
    e1, e2, fx, fy, fxx, fxy, fyy = _fit(P, nbr[vid], mask[vid], P[vid], nrm, degree_of)
    W = np.sqrt(1.0 + fx * fx + fy * fy)
    # shape operator of the Monge patch at the vertex: II v = k I v
    I = np.stack([np.stack([1 + fx * fx, fx * fy], -1), np.stack([fx * fy, 1 + fy * fy], -1)], -2)
    II = np.stack([np.stack([fxx, fxy], -1), np.stack([fxy, fyy], -1)], -2) / W[:, None, None]
    L = np.linalg.cholesky(I)
    Li = np.linalg.inv(L)
    M = Li @ II @ np.swapaxes(Li, -1, -2)
    k, V = np.linalg.eigh(0.5 * (M + np.swapaxes(M, -1, -2)))
    V = np.swapaxes(Li, -1, -2) @ V                                # coordinate directions
    n0 = nrm
    tu = e1 + fx[:, None] * n0
    tv = e2 + fy[:, None] * n0
    dirs = V[:, 0, :, None] * tu[:, None, :] + V[:, 1, :, None] * tv[:, None, :]   # (k, 2, 3)
    normal = (n0 - fx[:, None] * e1 - fy[:, None] * e2) / W[:, None]
    d1 = dirs[:, 1]
    d1 = d1 - np.einsum("ij,ij->i", d1, normal)[:, None] * normal
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)

    out_n = np.full((n, 3), np.nan)
    out_k1 = np.full(n, np.nan)
    out_k2 = np.full(n, np.nan)
    out_d1 = np.full((n, 3), np.nan)
    out_n[vid], out_k1[vid], out_k2[vid], out_d1[vid] = normal, k[:, 1], k[:, 0], d1
    aniso = out_k1 - out_k2
    size = float(np.linalg.norm(P[used].max(0) - P[used].min(0))) if np.any(used) else 1.0
    scale = np.maximum(np.maximum(np.abs(out_k1), np.abs(out_k2)), 1.0 / max(size, 1e-300))
    umb = ok & (aniso <= tol.umbilic * scale)
    if smooth > 0:
        out_d1 = _smooth(out_n, out_d1, np.where(ok, aniso, 0.0), one, one_mask, ok, int(smooth), symmetry)
    out_d2 = np.cross(out_n, out_d1)
    return Curvature(normals=out_n, k1=out_k1, k2=out_k2, d1=out_d1, d2=out_d2, anisotropy=aniso, umbilic=umb)


def _smooth(normals, d1, weight, nbr, mask, ok, rounds, sym):
    """Weighted n-RoSy averaging of the direction field ``d1 (n, 3)`` over ``nbr (n, K)``."""
    n = len(d1)
    e1 = np.where(ok[:, None], d1, 0.0)
    base1 = e1.copy()                                         # fixed reference frame per vertex
    base2 = np.cross(np.nan_to_num(normals), base1)
    valid = mask & ok[nbr]
    w = np.where(valid, weight[nbr], 0.0)
    cur = np.where(ok[:, None], d1, 0.0)
    for _ in range(rounds):
        dj = cur[nbr]                                         # (n, K, 3): neighbours' directions
        a = np.einsum("ijk,ik->ij", dj, base1)
        b = np.einsum("ijk,ik->ij", dj, base2)
        th = np.arctan2(b, a)
        z = (w * np.exp(1j * sym * th)).sum(1)
        has = np.abs(z) > 0
        ang = np.angle(z) / sym
        # the branch nearest the previous direction (for 4-RoSy: keep d1's label where possible)
        prev = np.arctan2(np.einsum("ij,ij->i", cur, base2), np.einsum("ij,ij->i", cur, base1))
        step = 2 * np.pi / sym
        ang = ang + step * np.round((prev - ang) / step)
        new = np.cos(ang)[:, None] * base1 + np.sin(ang)[:, None] * base2
        cur = np.where((has & ok)[:, None], new, cur)
    out = np.full((n, 3), np.nan)
    out[ok] = cur[ok]
    return out


def edge_deviation(curvature: Curvature, vertices, edges) -> np.ndarray:
    """``(e,) float`` radians in ``[0, pi/4]``: angle between each edge ``edges (e, 2) int`` and
    the nearest principal direction.

    At each end the edge's chord is projected on the tangent plane and its signed angle from the
    nearest of ``±d1, ±d2`` taken; the edge's value is the mean of its two ends (the chord of a
    curve turns one way from the tangent at one end and back at the other, so a curvature-line
    edge gets ~0 at any density).  Umbilic ends are left out; ``nan`` where both ends are umbilic.
    """
    P = np.asarray(vertices, dtype=float)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    c = P[e[:, 1]] - P[e[:, 0]]
    quarter = 0.5 * np.pi

    def at(v):
        nn, a1, a2 = curvature.normals[v], curvature.d1[v], curvature.d2[v]
        u = c - np.einsum("ij,ij->i", c, nn)[:, None] * nn
        phi = np.arctan2(np.einsum("ij,ij->i", u, a2), np.einsum("ij,ij->i", u, a1))
        phi = phi - quarter * np.round(phi / quarter)           # in [-pi/4, pi/4]
        return np.where(curvature.umbilic[v], np.nan, phi)

    pa, pb = at(e[:, 0]), at(e[:, 1])
    both = np.isfinite(pa) & np.isfinite(pb)
    with np.errstate(invalid="ignore"):
        pb = np.where(both, pb - quarter * np.round((pb - pa) / quarter), pb)   # pa's branch
    with np.errstate(invalid="ignore"):
        mid = np.where(both, 0.5 * (pa + pb), np.where(np.isfinite(pa), pa, pb))
    mid = mid - quarter * np.round(mid / quarter)
    return np.abs(mid)
