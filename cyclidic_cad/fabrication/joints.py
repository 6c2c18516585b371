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
"""
from __future__ import annotations

import numpy as np

__all__ = ["arc_extreme", "arc_parameter", "cylinder_support", "convex_slab_max", "polyhedron_edges"]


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
