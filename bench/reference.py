"""A scalar, per-face reference construction of cyclide patches from the closed forms of
``shared/design/cyclide-math.md`` §3 (the table, not the homogeneous rule the library uses).

Used as the speed baseline of ``bench_core.py`` and, independently of the library's formulas,
by ``tests/core/test_closed_form.py``.
"""
import math

import numpy as np


def _arc(p0, t, p2):
    c = p2 - p0
    d = math.sqrt(c @ c)
    tc = t @ c
    return p0 + (d * d / (2.0 * tc)) * t, tc / d


def _H(e):
    e = e / math.sqrt(e @ e)
    return np.eye(3) - 2.0 * np.outer(e, e)


def patch_closed_form(q, t1, t2):
    """``q: (4, 3)``, ``t1, t2: (3,)`` → ``points (3, 3, 3)``, ``weights (3, 3)`` in standard form."""
    v0, v1, v2, v3 = q
    n0 = np.cross(t1, t2)
    P = np.zeros((3, 3, 3))
    W = np.ones((3, 3))
    P[0, 0], P[2, 0], P[0, 2], P[2, 2] = v0, v1, v3, v2
    P[1, 0], W[1, 0] = _arc(v0, t1, v1)
    P[0, 1], W[0, 1] = _arc(v0, t2, v3)
    kappa = ((v3 - v1) @ (v3 - v1)) / ((v2 - v0) @ (v2 - v0))
    P[2, 1], c12 = _arc(v1, _H(v1 - v0) @ t2, v2)
    P[1, 2], c32 = _arc(v3, _H(v3 - v0) @ t1, v2)
    W[2, 1], W[1, 2], W[2, 2] = c12 * math.sqrt(kappa), c32 * math.sqrt(kappa), kappa
    # circle of the quad: centre and axis from three corners
    a, b, c = v0, v1, v3
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    C = a + (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2.0 * (n @ n))
    ax = n / math.sqrt(n @ n)
    p = C + ((n0 @ (v0 - C)) / (n0 @ ax)) * ax
    L01 = math.sqrt((v1 - v0) @ (v1 - v0)) / (2 * W[1, 0])
    L03 = math.sqrt((v3 - v0) @ (v3 - v0)) / (2 * W[0, 1])
    xi = ((p - v0) @ t1) / L01
    eta = ((p - v0) @ t2) / L03
    P[1, 1] = p
    W[1, 1] = W[1, 0] * W[0, 1] * (xi + eta - 1) / (xi * eta)
    return P, W
