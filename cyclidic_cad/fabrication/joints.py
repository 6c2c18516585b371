"""Exact extents used to make the fabrication solids fit together (pure numpy).

Every clearance of :mod:`cyclidic_cad.fabrication.model` is the extreme of a linear function
``m . x`` over a part of a solid, computed exactly:

* a curved member is its rectangular cross-section turned about the circle's axis; at a fixed
  angle the section is convex, so the extreme over the member between two angles is the
  extreme over its four corner circles, and on a circle ``m . x(theta) = a + R cos(theta - phi)``
  has a closed-form extreme on an interval (:func:`arc_extreme`);
* a straight member is a prism: linear along it, extreme at the interval ends;
* a node cylinder's extent along ``m`` is its support function (:func:`cylinder_support`);
* a beam (convex polyhedron) clipped to the slab between another beam's side planes: the
  extreme is at a vertex inside the slab or where an edge crosses a slab plane
  (:func:`convex_slab_max`).

The point ``(1, 0, 0)`` turned about ``z`` by up to 90 degrees reaches ``x + y = sqrt 2`` half way;
a cylinder of radius 0.5 and height 2 on the z axis reaches ``x + z = 2.5``:

>>> import numpy as np
>>> z = np.array([0.0, 0.0, 1.0])
>>> round(arc_extreme(np.array([[1.0, 0, 0]]), np.zeros(3), z, None, 0.0, np.pi / 2, np.array([1.0, 1, 0])), 12)
1.414213562373
>>> float(cylinder_support(np.zeros(3), z, 0.5, 2.0, np.array([1.0, 0.0, 1.0])))
2.5
"""
from __future__ import annotations

import numpy as np

__all__ = ["arc_extreme", "arc_extremes", "arc_parameter", "arc_parameters", "cylinder_support", "convex_slab_max",
           "polyhedron_edges"]


def arc_extreme(points, C, A, straight, t0: float, t1: float, m, sense: float = 1.0) -> float:
    """Largest (``sense=1``) or smallest (``sense=-1``) value of ``m . x`` over the paths of
    ``points (n, 3)`` as the member sweeps from parameter ``t0`` to ``t1``: turned by angles in
    ``[t0, t1]`` about the line ``(C, A)``, or, when ``straight`` is a unit direction ``(3,)``,
    moved by lengths in ``[t0, t1]`` along it."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    m = np.asarray(m, dtype=float)
    if t1 < t0:
        t0, t1 = t1, t0
    if straight is not None:
        base = P @ m
        dm = float(np.dot(straight, m))
        vals = np.r_[base + t0 * dm, base + t1 * dm]
        return float(vals.max() if sense > 0 else vals.min())
    z = (P - C) @ A
    c = C + z[:, None] * A
    r = P - c
    rho = np.linalg.norm(r, axis=1)
    X = r / np.where(rho > 0, rho, 1.0)[:, None]
    Y = np.cross(A, X)
    a = c @ m
    mx, my = rho * (X @ m), rho * (Y @ m)
    R = np.hypot(mx, my)
    phi = np.arctan2(my, mx) + (0.0 if sense > 0 else np.pi)
    f = lambda th: a + mx * np.cos(th) + my * np.sin(th)  # noqa: E731
    vals = [f(np.full(len(P), t0)), f(np.full(len(P), t1))]
    # the stationary angle phi + 2 pi j inside [t0, t1]
    j = np.ceil((t0 - phi) / (2 * np.pi))
    th = phi + 2 * np.pi * j
    inside = th <= t1
    vals.append(np.where(inside, a + sense * R, -sense * np.inf))
    V = np.stack(vals)
    return float(V.max() if sense > 0 else V.min())


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _cross(a, b):
    """``a x b`` over the last axis (broadcasting; no ``np.cross`` overhead on small batches)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def arc_extremes(points, C, A, straight, t0, t1, m, sense: float = 1.0, where: bool = False):
    """:func:`arc_extreme` of ``b`` members at once: ``points (b, n, 3)``, ``C, A (b, 3)``,
    ``straight (b, 3)`` (a unit direction for a straight member, NaN rows for an arc; or
    ``None``: all arcs), ``t0, t1 (b,)``, ``m (b, 3)`` -> ``(b,)``.  ``where=True``: also the
    parameter ``(b,)`` at which the extreme is reached."""
    P = np.asarray(points, dtype=float)
    C = np.asarray(C, dtype=float)
    A = np.asarray(A, dtype=float)
    m = np.asarray(m, dtype=float)
    t0 = np.asarray(t0, dtype=float)
    t1 = np.asarray(t1, dtype=float)
    t0, t1 = np.minimum(t0, t1), np.maximum(t0, t1)
    b = len(P)
    out = np.empty(b)
    at = np.empty(b)
    st = np.zeros(b, bool) if straight is None else np.isfinite(np.asarray(straight, dtype=float)[:, 0])
    pick = np.max if sense > 0 else np.min
    arg = np.argmax if sense > 0 else np.argmin

    def take(vals, params, sel):
        out[sel] = pick(vals, axis=1)
        if where:
            at[sel] = np.take_along_axis(params, arg(vals, axis=1)[:, None], axis=1)[:, 0]

    if st.any():
        d = np.asarray(straight, dtype=float)[st]
        base = _dot(P[st], m[st][:, None])                                   # (s, n)
        dm = _dot(d, m[st])[:, None]
        n = base.shape[1]
        take(np.concatenate([base + t0[st, None] * dm, base + t1[st, None] * dm], axis=1),
             np.repeat(np.stack([t0[st], t1[st]], axis=1), n, axis=1), st)
    cu = ~st
    if cu.any():
        P, C, A, m, t0, t1 = P[cu], C[cu, None], A[cu, None], m[cu, None], t0[cu, None], t1[cu, None]
        z = _dot(P - C, A)
        c = C + z[..., None] * A
        r = P - c
        rho = np.sqrt(_dot(r, r))
        X = r / np.where(rho > 0, rho, 1.0)[..., None]
        Y = _cross(A, X)
        a = _dot(c, m)
        mx, my = rho * _dot(X, m), rho * _dot(Y, m)
        R = np.hypot(mx, my)
        phi = np.arctan2(my, mx) + (0.0 if sense > 0 else np.pi)
        v0 = a + mx * np.cos(t0) + my * np.sin(t0)
        v1 = a + mx * np.cos(t1) + my * np.sin(t1)
        th = phi + 2 * np.pi * np.ceil((t0 - phi) / (2 * np.pi))
        v2 = np.where(th <= t1, a + sense * R, -sense * np.inf)
        n = v0.shape[1]
        take(np.concatenate([v0, v1, v2], axis=1),
             np.concatenate([np.repeat(t0, n, axis=1), np.repeat(t1, n, axis=1), th], axis=1), cu)
    return (out, at) if where else out


def arc_parameters(x, C, A, x0, straight) -> np.ndarray:
    """:func:`arc_parameter` of ``b`` points at once: ``x, C, A, x0 (b, 3)``, ``straight (b, 3)``
    (NaN rows for arcs, or ``None``) -> ``(b,)``."""
    x, C, A, x0 = (np.asarray(v, dtype=float) for v in (x, C, A, x0))
    out = np.empty(len(x))
    st = np.zeros(len(x), bool) if straight is None else np.isfinite(np.asarray(straight, dtype=float)[:, 0])
    if st.any():
        out[st] = _dot(x[st] - x0[st], np.asarray(straight, dtype=float)[st])
    cu = ~st
    if cu.any():
        C, A = C[cu], A[cu]
        r0 = x0[cu] - C
        r0 = r0 - _dot(r0, A)[:, None] * A
        X = r0 / np.sqrt(_dot(r0, r0))[:, None]
        Y = _cross(A, X)
        r = x[cu] - C
        th = np.arctan2(_dot(r, Y), _dot(r, X))
        out[cu] = np.where(th < -np.pi / 2, th + 2 * np.pi, th)
    return out


def arc_parameter(x, C, A, x0, straight) -> float:
    """Parameter of point ``x (3,)`` on a member starting at ``x0``: its angle about ``(C, A)``
    from ``x0`` (right-hand rule, in ``[-pi/2, 3 pi/2)``: arcs may pass half a turn), or its
    distance along ``straight``."""
    if straight is not None:
        return float(np.dot(np.asarray(x) - x0, straight))
    r0 = x0 - C
    r0 = r0 - np.dot(r0, A) * A
    X = r0 / np.linalg.norm(r0)
    Y = np.cross(A, X)
    r = np.asarray(x) - C
    th = float(np.arctan2(np.dot(r, Y), np.dot(r, X)))
    return th + 2 * np.pi if th < -np.pi / 2 else th


def cylinder_support(base, axis, radius, height, q):
    """Support ``max q . x`` of cylinders (``base (..., 3)``, unit ``axis (..., 3)``, ``radius``,
    ``height``) in directions ``q (..., 3)`` -> ``(...)``."""
    qa = np.einsum("...i,...i->...", q, axis)
    qq = np.einsum("...i,...i->...", q, q)
    return (np.einsum("...i,...i->...", q, base) + np.maximum(0.0, height * qa)
            + radius * np.sqrt(np.maximum(0.0, qq - qa * qa)))


_EDGES: dict = {}


def polyhedron_edges(faces) -> np.ndarray:
    """``(e, 2)`` vertex pairs of the edges of a face-loop topology."""
    key = tuple(tuple(f) for f in faces)
    if key not in _EDGES:
        es = set()
        for loop in key:
            for a, b in zip(loop, loop[1:] + loop[:1]):
                es.add((min(a, b), max(a, b)))
        _EDGES[key] = np.array(sorted(es), dtype=np.int64)
    return _EDGES[key]


def convex_slab_max(V, edges, m, c, lo: float, hi: float) -> float:
    """Largest ``m . x`` over a convex polyhedron (vertices ``V (nv, 3)``, ``edges (e, 2)``)
    clipped to the slab ``lo <= c . x <= hi``; ``-inf`` if they do not meet."""
    V = np.asarray(V, dtype=float)
    s = V @ c
    cand = [V[(s >= lo) & (s <= hi)] @ m]
    a, b = V[edges[:, 0]], V[edges[:, 1]]
    sa, sb = s[edges[:, 0]], s[edges[:, 1]]
    for lev in (lo, hi):
        cross = (sa - lev) * (sb - lev) < 0
        if cross.any():
            t = (lev - sa[cross]) / (sb[cross] - sa[cross])
            x = a[cross] + t[:, None] * (b[cross] - a[cross])
            cand.append(x @ m)
    vals = np.concatenate(cand)
    return float(vals.max()) if vals.size else -np.inf
