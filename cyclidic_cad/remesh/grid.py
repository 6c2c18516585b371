"""A quad mesh along curvature lines: two families of traced lines and their crossings.

Lines of family 0 are seeded at equal arc-length steps along the central line of family 1 and
vice versa; vertex ``(i, j)`` is where line ``i`` of family 0 crosses line ``j`` of family 1, and
a face is every cell whose four corners exist.  Away from umbilics two curvature lines of
different families cross at most once in a small region, so the cells are the quads of a
principal net; where the region's outline is not a curvature line the mesh ends in a staircase
inside it (the covered fraction is reported).  Where neighbouring lines of one family drift more
than ``spread`` target lengths apart, a further line is traced between them, so the edge length
stays within about ``[target / spread, spread * target]`` wherever the lines converge or diverge
slowly.

A 3 x 3 vertex grid has 4 cells; without a corner vertex, 3:

>>> import numpy as np
>>> valid = np.ones((3, 3), dtype=bool)
>>> grid_faces(valid)[0].tolist()
[[0, 3, 4, 1], [1, 4, 5, 2], [3, 6, 7, 4], [4, 7, 8, 5]]
>>> valid[0, 0] = False
>>> grid_faces(valid)[1].tolist()
[[0, 1], [1, 0], [1, 1]]
"""
from __future__ import annotations

import numpy as np

__all__ = ["crossings", "grid_faces"]


def _segments(lines):
    """Concatenated segments of polylines: ``(a (k, 2), b (k, 2), owner (k,), index (k,))``."""
    a, b, own, idx = [], [], [], []
    for i, ln in enumerate(lines):
        uv = ln.uv
        if len(uv) < 2:
            continue
        a.append(uv[:-1])
        b.append(uv[1:])
        own.append(np.full(len(uv) - 1, i))
        idx.append(np.arange(len(uv) - 1))
    if not a:
        z = np.zeros((0, 2))
        return z, z, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(a), np.concatenate(b), np.concatenate(own), np.concatenate(idx)


def _cells(a, b, cu, cv):
    """Grid cells touched by the bounding box of each segment (at most 2 x 2 since a segment is
    no longer than a cell): ``(keys (k,), segment (k,))``."""
    lo = np.floor(np.minimum(a, b) / [cu, cv]).astype(np.int64)
    hi = np.floor(np.maximum(a, b) / [cu, cv]).astype(np.int64)
    keys, seg = [], []
    n = np.arange(len(a))
    for di in (0, 1):
        for dj in (0, 1):
            ok = (lo[:, 0] + di <= hi[:, 0]) & (lo[:, 1] + dj <= hi[:, 1])
            ci = lo[ok, 0] + di
            cj = lo[ok, 1] + dj
            keys.append(ci * 2_000_003 + cj)
            seg.append(n[ok])
    return np.concatenate(keys), np.concatenate(seg)


class TooManyCrossings(ValueError):
    """:func:`crossings` refused: more candidate pairs than :data:`MAX_CANDIDATES`."""


#: more candidate segment pairs than this (about 3 GB of index arrays) are refused
MAX_CANDIDATES = 100_000_000


def crossings(lines_a, lines_b):
    """Every crossing of a line of ``lines_a`` with a line of ``lines_b`` (parameter plane).

    Returns ``(ia (k,), ib (k,), uv (k, 2), sa (k,), sb (k,))``: the two lines, the crossing
    point and its arc length along each line."""
    a0, a1, oa, xa = _segments(lines_a)
    b0, b1, ob, xb = _segments(lines_b)
    empty = (np.zeros(0, dtype=np.int64),) * 2 + (np.zeros((0, 2)), np.zeros(0), np.zeros(0))
    if not len(a0) or not len(b0):
        return empty
    ext = np.abs(np.concatenate([a1 - a0, b1 - b0]))
    cu, cv = max(ext[:, 0].max(), 1e-300), max(ext[:, 1].max(), 1e-300)
    ka, sa_ = _cells(a0, a1, cu, cv)
    kb, sb_ = _cells(b0, b1, cu, cv)
    order = np.argsort(ka, kind="stable")
    ka, sa_ = ka[order], sa_[order]
    left = np.searchsorted(ka, kb, "left")
    right = np.searchsorted(ka, kb, "right")
    cnt = right - left
    if not cnt.sum():
        return empty
    if cnt.sum() > MAX_CANDIDATES:
        # a few very long segments (lines run far, on a surface continued beyond its outline)
        # make the cells so coarse that every pair is a candidate: refused, not out of memory
        raise TooManyCrossings(f"the traced curvature lines ({len(a0)} and {len(b0)} segments, the longest "
                               f"{max(cu, cv):.3g} in the parameter plane) are too long to be crossed "
                               f"({int(cnt.sum())} candidate pairs)")
    B = np.repeat(sb_, cnt)
    start = np.repeat(left, cnt)
    off = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    A = sa_[start + off]
    pair = np.unique(A * len(b0) + B)
    A, B = pair // len(b0), pair % len(b0)
    p, r = a0[A], a1[A] - a0[A]
    q, s = b0[B], b1[B] - b0[B]
    den = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    w = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * s[:, 1] - w[:, 1] * s[:, 0]) / den
        u = (w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]) / den
    # closed intervals with a little slack: a crossing exactly at a polyline vertex (every seed
    # lies on a line of the other family) must not slip between two segments; the duplicates
    # this gives are merged by the caller
    eps = 1e-9
    ok = (den != 0) & (t >= -eps) & (t <= 1 + eps) & (u >= -eps) & (u <= 1 + eps)
    A, B, t, u = A[ok], B[ok], t[ok], u[ok]
    uv = p[ok] + t[:, None] * r[ok]
    la = [lines_a[i] for i in range(len(lines_a))]
    lb = [lines_b[i] for i in range(len(lines_b))]
    sa = np.array([la[o].s[x] + tt * (la[o].s[x + 1] - la[o].s[x]) for o, x, tt in zip(oa[A], xa[A], t)])
    sb = np.array([lb[o].s[x] + tt * (lb[o].s[x + 1] - lb[o].s[x]) for o, x, tt in zip(ob[B], xb[B], u)])
    return oa[A], ob[B], uv, sa.reshape(-1), sb.reshape(-1)


def grid_faces(valid, cell_ok=None):
    """Faces of the cells of a ``(p, q)`` vertex grid whose four corners are ``valid`` (and, if
    given, ``cell_ok: (p - 1, q - 1) bool``), with the
    faces that would make a vertex non-manifold (cells meeting only at a corner) and every
    component but the largest removed.  Returns ``(faces (m, 4) int, cells (m, 2) int)``, vertex
    index ``i * q + j``, corners in the order ``(i, j), (i+1, j), (i+1, j+1), (i, j+1)``."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    p, q = valid.shape
    cell = valid[:-1, :-1] & valid[1:, :-1] & valid[1:, 1:] & valid[:-1, 1:]
    if cell_ok is not None:
        cell &= cell_ok
    while True:
        # a vertex touched by two diagonal cells only (a checkerboard corner) is non-manifold
        c = np.pad(cell, 1)
        a, b, cc, d = c[:-1, :-1], c[1:, :-1], c[1:, 1:], c[:-1, 1:]   # cells around vertex (i, j)
        bad = (a & cc & ~b & ~d) | (b & d & ~a & ~cc)
        if not bad.any():
            break
        i, j = np.nonzero(bad)
        # drop the cell of the pair with fewer neighbours: here simply the one up-right of the vertex
        for ii, jj in zip(i, j):
            for di, dj in ((0, 0), (-1, -1), (-1, 0), (0, -1)):
                ci, cj = ii + di, jj + dj
                if 0 <= ci < p - 1 and 0 <= cj < q - 1 and cell[ci, cj]:
                    cell[ci, cj] = False
                    break
    ci, cj = np.nonzero(cell)
    if not len(ci):
        return np.zeros((0, 4), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    idx = -np.ones(cell.shape, dtype=np.int64)
    idx[ci, cj] = np.arange(len(ci))
    rows, cols = [], []
    for di, dj in ((1, 0), (0, 1)):
        a = idx[: cell.shape[0] - di, : cell.shape[1] - dj]
        b = idx[di:, dj:]
        ok = (a >= 0) & (b >= 0)
        rows.append(a[ok])
        cols.append(b[ok])
    r, c = np.concatenate(rows), np.concatenate(cols)
    g = coo_matrix((np.ones(len(r)), (r, c)), shape=(len(ci), len(ci)))
    _, lab = connected_components(g, directed=False)
    keep = lab == np.bincount(lab).argmax()
    ci, cj = ci[keep], cj[keep]
    v = lambda i, j: i * q + j
    faces = np.stack([v(ci, cj), v(ci + 1, cj), v(ci + 1, cj + 1), v(ci, cj + 1)], -1)
    return faces, np.stack([ci, cj], -1)
