"""The constraints, as residuals with analytic sparse Jacobians.

The unknowns are the vertex coordinates ``X: (n, 3)`` and a few auxiliary numbers per face
``A: (m, s)``; every constraint residual is a length (the mesh is first scaled to unit mean
edge) or an angle, so that all rows have comparable size.

* **circular** (``s = 7``: circle centre ``c``, axis ``a``, radius ``r``): for each corner ``p``
  of the face, ``a . (p - c) = 0`` (on the circle's plane) and ``|p - c| - r = 0`` (on the
  sphere of radius ``r`` about ``c``), plus ``(a . a - 1) / 2 = 0``.  Four points on one plane
  and one sphere are on one circle; the residuals are signed distances, so the Jacobian rows are
  unit vectors — far better conditioned than the angle sums of Liu et al. 2006, eq. (2).
* **planar** (``s = 4``: normal ``a``, offset ``d``): ``a . (p - g) - d = 0`` per corner (``g``
  the face's centroid at the start, a constant that keeps ``d`` small) and ``(a . a - 1)/2 = 0``.
* **conical**: planar, plus the angle condition ``w1 - w2 + w3 - w4 = 0`` (seed ``001_*``
  Prop. 3) at every interior vertex with four faces, in radians.

Triplets ``(rows, cols, vals)`` index the variable vector ``[X.ravel(), A.ravel()]``.

The unit square's circle (centre, axis, radius), and the conical angle condition at the centre
of a flat cross (four right angles):

>>> import numpy as np
>>> from cyclidic_cad.optimize.constraints import angle_defects, fit_circles
>>> square = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]], dtype=float)
>>> (np.round(fit_circles(square), 6) + 0.0).tolist()
[[0.5, 0.5, 0.0, 0.0, 0.0, 1.0, 0.707107]]
>>> X = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], dtype=float)
>>> angle_defects(X, np.array([0]), np.array([[1, 2, 3, 4]]))
array([0.])
"""
from __future__ import annotations

import numpy as np

__all__ = ["AUX_SIZE", "fit_circles", "fit_planes", "circle_block", "plane_block", "angle_block",
           "angle_defects", "edge_guard_block"]

AUX_SIZE = {"circular": 7, "planar": 4, "conical": 4}


def _plane_fit(q):
    """``q: (m, 4, 3)`` -> centroid ``(m, 3)``, unit normal ``(m, 3)`` oriented along the
    diagonals' cross product."""
    g = q.mean(axis=1)
    d = q - g[:, None]
    cov = np.einsum("mki,mkj->mij", d, d)
    w, vec = np.linalg.eigh(cov)
    nrm = vec[:, :, 0]
    ref = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    sgn = np.where(np.einsum("ij,ij->i", nrm, ref) < 0, -1.0, 1.0)
    return g, nrm * sgn[:, None]


def fit_planes(q, g0):
    """Initial planar auxiliaries ``(m, 4)`` = normal, offset from the constant centroids ``g0``."""
    g, nrm = _plane_fit(q)
    d = np.einsum("ij,ij->i", nrm, g - g0)
    return np.concatenate([nrm, d[:, None]], axis=1)


def fit_circles(q):
    """Initial circular auxiliaries ``(m, 7)`` = centre, axis, radius: least-squares plane, then
    the algebraic (Kåsa) circle fit of the corners projected into it."""
    g, nrm = _plane_fit(q)
    helper = np.where(np.abs(nrm[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    e1 = np.cross(nrm, helper)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(nrm, e1)
    d = q - g[:, None]
    x = np.einsum("mki,mi->mk", d, e1)
    y = np.einsum("mki,mi->mk", d, e2)
    # 2 cx x + 2 cy y + k = x^2 + y^2
    M = np.stack([2 * x, 2 * y, np.ones_like(x)], axis=-1)        # (m, 4, 3)
    rhs = x * x + y * y
    N = np.einsum("mki,mkj->mij", M, M)
    scale = np.einsum("mii->m", N)[:, None, None]
    N = N + 1e-12 * scale * np.eye(3)
    b = np.einsum("mki,mk->mi", M, rhs)
    sol = np.linalg.solve(N, b[..., None])[..., 0]
    c = g + sol[:, :1] * e1 + sol[:, 1:2] * e2
    r = np.linalg.norm(q - c[:, None], axis=2).mean(axis=1)
    return np.concatenate([c, nrm, r[:, None]], axis=1)


def _vcols(faces):
    """``(m, 4, 3)`` column indices of the corner coordinates."""
    return faces[:, :, None] * 3 + np.arange(3)


def circle_block(X, A, faces, aux0):
    """Circular constraints; ``aux0`` the column of ``A[0, 0]``.  Returns ``r, rows, cols, vals``
    with 9 rows per face (4 plane, 4 sphere, 1 normalisation)."""
    m = len(faces)
    p = X[faces]                                   # (m, 4, 3)
    c, a, rad = A[:, 0:3], A[:, 3:6], A[:, 6]
    dp = p - c[:, None]
    plane = np.einsum("mki,mi->mk", dp, a)
    dist = np.linalg.norm(dp, axis=2)
    u = dp / np.where(dist > 0, dist, 1.0)[..., None]
    sph = dist - rad[:, None]
    nrm = 0.5 * (np.einsum("mi,mi->m", a, a) - 1.0)
    r = np.concatenate([plane.reshape(-1), sph.reshape(-1), nrm])
    acol = aux0 + 7 * np.arange(m)[:, None] + np.arange(7)      # (m, 7)
    vc = _vcols(faces)                                            # (m, 4, 3)
    # plane rows: 0 .. 4m-1, row f*4+k
    prow = (np.arange(m)[:, None] * 4 + np.arange(4))             # (m, 4)
    srow = 4 * m + prow
    nrow = 8 * m + np.arange(m)
    R, C, V = [], [], []
    # plane: d/dp = a, d/dc = -a, d/da = p - c
    R.append(np.repeat(prow[..., None], 3, axis=2).reshape(-1)); C.append(vc.reshape(-1))
    V.append(np.broadcast_to(a[:, None], (m, 4, 3)).reshape(-1))
    R.append(np.repeat(prow[..., None], 3, axis=2).reshape(-1))
    C.append(np.broadcast_to(acol[:, None, 0:3], (m, 4, 3)).reshape(-1))
    V.append(np.broadcast_to(-a[:, None], (m, 4, 3)).reshape(-1))
    R.append(np.repeat(prow[..., None], 3, axis=2).reshape(-1))
    C.append(np.broadcast_to(acol[:, None, 3:6], (m, 4, 3)).reshape(-1))
    V.append(dp.reshape(-1))
    # sphere: d/dp = u, d/dc = -u, d/dr = -1
    R.append(np.repeat(srow[..., None], 3, axis=2).reshape(-1)); C.append(vc.reshape(-1)); V.append(u.reshape(-1))
    R.append(np.repeat(srow[..., None], 3, axis=2).reshape(-1))
    C.append(np.broadcast_to(acol[:, None, 0:3], (m, 4, 3)).reshape(-1)); V.append(-u.reshape(-1))
    R.append(srow.reshape(-1)); C.append(np.repeat(acol[:, 6], 4)); V.append(-np.ones(4 * m))
    # normalisation: d/da = a
    R.append(np.repeat(nrow, 3)); C.append(acol[:, 3:6].reshape(-1)); V.append(a.reshape(-1))
    return r, np.concatenate(R), np.concatenate(C), np.concatenate(V)


def plane_block(X, A, faces, aux0, g0):
    """Planar constraints (5 rows per face); ``g0: (m, 3)`` constant reference centroids."""
    m = len(faces)
    p = X[faces]
    a, d = A[:, 0:3], A[:, 3]
    dp = p - g0[:, None]
    plane = np.einsum("mki,mi->mk", dp, a) - d[:, None]
    nrm = 0.5 * (np.einsum("mi,mi->m", a, a) - 1.0)
    r = np.concatenate([plane.reshape(-1), nrm])
    acol = aux0 + 4 * np.arange(m)[:, None] + np.arange(4)
    vc = _vcols(faces)
    prow = np.arange(m)[:, None] * 4 + np.arange(4)
    nrow = 4 * m + np.arange(m)
    R = [np.repeat(prow[..., None], 3, axis=2).reshape(-1), np.repeat(prow[..., None], 3, axis=2).reshape(-1),
         prow.reshape(-1), np.repeat(nrow, 3)]
    C = [vc.reshape(-1), np.broadcast_to(acol[:, None, 0:3], (m, 4, 3)).reshape(-1), np.repeat(acol[:, 3], 4),
         acol[:, 0:3].reshape(-1)]
    V = [np.broadcast_to(a[:, None], (m, 4, 3)).reshape(-1), dp.reshape(-1), -np.ones(4 * m), a.reshape(-1)]
    return r, np.concatenate(R), np.concatenate(C), np.concatenate(V)


def edge_guard_block(X, edges, floor, row0):
    """One-sided rows ``max(0, floor - l)^2 / floor`` per edge (``l = |x_b - x_a|``, ``floor:
    (e,)``; smooth at ``l = floor``), starting at ``row0``: they keep edges from collapsing (two coincident corners make any quad trivially
    "circular" — a degenerate solution the projection would otherwise happily find)."""
    d = X[edges[:, 1]] - X[edges[:, 0]]
    ln = np.linalg.norm(d, axis=1)
    active = ln < floor
    fl = np.where(floor > 0, floor, 1.0)
    r = np.where(active, (floor - ln) ** 2 / fl, 0.0)
    idx = np.nonzero(active)[0]
    g = 2.0 * (floor[idx] - ln[idx]) / fl[idx]            # d r / d(-l)
    u = g[:, None] * d[idx] / np.where(ln[idx] > 0, ln[idx], 1.0)[:, None]
    cols = np.concatenate([edges[idx, 1:2] * 3 + np.arange(3), edges[idx, 0:1] * 3 + np.arange(3)], axis=1)
    vals = np.concatenate([-u, u], axis=1)
    rows = row0 + np.repeat(idx, 6)
    return r, rows, cols.reshape(-1), vals.reshape(-1)


def angle_defects(X, verts, ring4, *, jacobian=False):
    """``w1 - w2 + w3 - w4`` at ``verts: (k,)`` with ordered rings ``ring4: (k, 4)``.

    With ``jacobian=True`` also returns ``grad: (k, 5, 3)``: the derivative with respect to the
    vertex and its four neighbours (in ring order).
    """
    v = X[verts]                                  # (k, 3)
    e = X[ring4] - v[:, None]                     # (k, 4, 3)
    en = np.linalg.norm(e, axis=2)
    eh = e / np.where(en > 0, en, 1.0)[..., None]
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    res = np.zeros(len(verts))
    grad = np.zeros((len(verts), 5, 3))
    for j in range(4):
        k = (j + 1) % 4
        a, b = eh[:, j], eh[:, k]
        cr = np.linalg.norm(np.cross(a, b), axis=1)
        dt = np.einsum("ij,ij->i", a, b)
        res += sign[j] * np.arctan2(cr, dt)
        if jacobian:
            # d theta / d e_a = -unit(b perp a) / |e_a|
            bpa = b - dt[:, None] * a
            apb = a - dt[:, None] * b
            bpa /= np.where(cr > 0, cr, 1.0)[:, None]
            apb /= np.where(cr > 0, cr, 1.0)[:, None]
            ga = -bpa / en[:, j, None]
            gb = -apb / en[:, k, None]
            grad[:, 1 + j] += sign[j] * ga
            grad[:, 1 + k] += sign[j] * gb
            grad[:, 0] -= sign[j] * (ga + gb)
    if jacobian:
        return res, grad
    return res


def angle_block(X, verts, ring4, row0):
    """Conical angle rows (one per vertex) starting at ``row0``; vertex columns only."""
    res, grad = angle_defects(X, verts, ring4, jacobian=True)
    ids = np.concatenate([verts[:, None], ring4], axis=1)          # (k, 5)
    cols = ids[:, :, None] * 3 + np.arange(3)                      # (k, 5, 3)
    rows = row0 + np.repeat(np.arange(len(verts)), 15)
    return res, rows, cols.reshape(-1), grad.reshape(-1)
