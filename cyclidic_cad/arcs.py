"""Circular arcs as rational quadratic Bézier curves.

An arc from ``p0`` to ``p2`` that leaves ``p0`` with unit tangent ``t`` is a conic with control
points ``p0, p1, p2``.  In homogeneous form ``(w p, w)`` its middle control point is
``(cos(a) p0 + (d/2) t, cos(a))`` where ``d = |p2 - p0|`` and ``a`` is the tangent-chord angle
(half the arc angle): this stays finite for a semicircle (``w = 0``) and a major arc (``w < 0``).

>>> import numpy as np
>>> from cyclidic_cad.arcs import arc_middle, arc_angle
>>> q = arc_middle([1, 0, 0], [0, 1, 0], [0, 1, 0])   # quarter circle of radius 1
>>> np.round(q[:3] / q[3], 12).tolist(), round(float(q[3]) ** 2, 12)
([1.0, 1.0, 0.0], 0.5)
>>> round(float(np.degrees(arc_angle([1, 0, 0], [0, 1, 0], [0, 1, 0]))), 9)
90.0
"""
from __future__ import annotations

import numpy as np

from .vectors import dot, norm

__all__ = ["arc_middle", "arc_angle", "arc_circle", "arc_points", "arc_spans"]


def arc_middle(p0, t, p2):
    """Homogeneous middle control point ``(..., 4)`` of the arc ``p0 -> p2`` with start tangent
    ``t`` (unit).  ``p0, t, p2: (..., 3)``."""
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    c = p2 - p0
    d = norm(c)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_a = dot(t, c) / d
    xyz = cos_a[..., None] * p0 + 0.5 * d[..., None] * t
    return np.concatenate([xyz, cos_a[..., None]], axis=-1)


def arc_angle(p0, t, p2):
    """Arc angle ``(...)`` in radians (twice the tangent–chord angle), in ``[0, 2 pi)``."""
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    c = p2 - p0
    return 2.0 * np.arctan2(norm(np.cross(t, c)), dot(t, c))


def arc_circle(p0, t, p2):
    """Centre ``(..., 3)`` and radius ``(...)`` of the arc (``inf`` radius for a straight one)."""
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    c = p2 - p0
    d = norm(c)
    tc = dot(t, c)
    nvec = c - tc[..., None] * t
    s = norm(nvec)
    with np.errstate(invalid="ignore", divide="ignore"):
        radius = 0.5 * d * d / s
        centre = p0 + radius[..., None] * nvec / s[..., None]
    return centre, radius


def arc_points(q0, q1, q2, t):
    """Points of the rational quadratic ``q0, q1, q2: (..., 4)`` (homogeneous) at parameters
    ``t: (k,)`` → ``(..., k, 3)``."""
    t = np.asarray(t, dtype=float)
    b = np.stack([(1 - t) ** 2, 2 * t * (1 - t), t * t], axis=-1)  # (k, 3)
    q = np.stack([q0, q1, q2], axis=-2)  # (..., 3, 4)
    h = np.einsum("kj,...jc->...kc", b, q)
    return h[..., :3] / h[..., 3:]


def arc_spans(p0, t, p2, max_angle=np.pi / 2):
    """Split an arc into ``n = ceil(angle / max_angle)`` equal spans, each a standard-form conic
    with positive weights, as a degree-2 rational B-spline.

    Returns ``points: (2n+1, 3)``, ``weights: (2n+1,)``, ``knots: (n+1,)``, ``mults: (n+1,)``
    (COMPAS vocabulary).  A straight arc (tangent along the chord) gives one span, weight 1.
    """
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    theta = float(arc_angle(p0, t, p2))
    n = max(1, int(np.ceil(theta / max_angle - 1e-12)))
    centre, radius = arc_circle(p0, t, p2)
    chord = p2 - p0
    if not np.isfinite(radius):
        pts = np.array([p0, 0.5 * (p0 + p2), p2])
        return pts, np.ones(3), np.array([0.0, 1.0]), np.array([3, 3])
    # rotate about the circle's axis
    axis = np.cross(t, chord)
    axis = axis / norm(axis)
    pts, wts = [p0], [1.0]
    half = theta / (2 * n)
    for k in range(n):
        a0 = 2 * half * k
        r0 = p0 - centre
        ta = np.cos(a0) * t + np.sin(a0) * np.cross(axis, t)
        pa = centre + np.cos(a0) * r0 + np.sin(a0) * np.cross(axis, r0)
        a1 = 2 * half * (k + 1)
        pb = centre + np.cos(a1) * r0 + np.sin(a1) * np.cross(axis, r0) if k < n - 1 else p2
        pts += [pa + radius * np.tan(half) * ta, pb]
        wts += [np.cos(half), 1.0]
    knots = np.linspace(0.0, 1.0, n + 1)
    mults = np.array([3] + [2] * (n - 1) + [3])
    return np.array(pts), np.array(wts), knots, mults
