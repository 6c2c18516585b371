"""Principal curvatures and directions of a parametric surface, from its derivatives.

At a point the tangent plane gets the orthonormal basis ``e1 = x_u/|x_u|``, ``e2 = n x e1``.
With ``x_u = a e1`` and ``x_v = b e1 + c e2`` the Jacobian ``J = [[a, b], [0, c]]`` maps parameter
steps to tangent coordinates, and the shape operator in that basis is the *symmetric* matrix
``S = J^-T II J^-1`` (``II = [[L, M], [M, N]]``).  Its eigenvectors are found in closed form
from ``theta = atan2(2 S12, S11 - S22) / 2``: no eigen-solver, no sign ambiguity except the one
a line field has.

>>> import numpy as np
>>> from cyclidic_cad.remesh.surface import FunctionSurface
>>> R, r = 3.0, 1.0          # torus: curvature lines are meridians and parallels
>>> f = lambda u, v: np.stack([(R + r*np.cos(v))*np.cos(u), (R + r*np.cos(v))*np.sin(u), r*np.sin(v)], -1)
>>> p = principal(FunctionSurface(f, ((0, 1), (0, 1))), np.array([0.5]), np.array([0.3]))
>>> round(float(p.k2[0]), 6), round(float(abs(p.p2[0, 0]) / np.linalg.norm(p.p2[0])), 6)   # meridian: -1/r
(-1.0, 0.0)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PrincipalField", "principal", "fundamental_forms"]


def fundamental_forms(d):
    """``d: (k, 6, 3)`` derivatives -> ``(E, F, G, L, M, N, n)`` with ``n: (k, 3)`` unit normals."""
    xu, xv, xuu, xuv, xvv = d[:, 1], d[:, 2], d[:, 3], d[:, 4], d[:, 5]
    n = np.cross(xu, xv)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    dot = lambda a, b: np.einsum("ij,ij->i", a, b)
    return dot(xu, xu), dot(xu, xv), dot(xv, xv), dot(xuu, n), dot(xuv, n), dot(xvv, n), n


@dataclass(frozen=True)
class PrincipalField:
    """Principal curvatures and directions at ``k`` parameter points.

    Attributes
    ----------
    k1, k2: (k,) float
        Principal curvatures, ``k1 >= k2`` (sign: positive where the surface bends towards its
        normal ``x_u x x_v``).
    d1, d2: (k, 3) float
        Unit principal directions in space (``d1`` belongs to ``k1``); ``(d1, d2, normal)`` is
        right-handed.
    p1, p2: (k, 2) float
        The same directions as parameter steps per unit of arc length: ``x_u p[0] + x_v p[1] = d``.
    normal: (k, 3) float
        Unit normals.
    points: (k, 3) float
        Surface points.
    """

    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    normal: np.ndarray
    points: np.ndarray

    @property
    def anisotropy(self) -> np.ndarray:
        """``(k,)``: ``k1 - k2`` (zero at umbilics, where directions are undefined)."""
        return self.k1 - self.k2

    @property
    def mean(self) -> np.ndarray:
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        return self.k1 * self.k2


def principal(surface, u, v, derivatives=None) -> PrincipalField:
    """Principal curvatures and directions of ``surface`` at ``u, v: (k,)`` (or of precomputed
    ``derivatives: (k, 6, 3)``)."""
    d = surface.derivatives(u, v) if derivatives is None else derivatives
    xu, xv = d[:, 1], d[:, 2]
    E, F, G, L, M, N, n = fundamental_forms(d)
    a = np.sqrt(E)
    e1 = xu / a[:, None]
    e2 = np.cross(n, e1)
    b = np.einsum("ij,ij->i", xv, e1)
    c = np.einsum("ij,ij->i", xv, e2)
    # J^-1 = [[1/a, -b/(a c)], [0, 1/c]];  S = J^-T II J^-1
    ia, ib, ic = 1.0 / a, -b / (a * c), 1.0 / c
    # II J^-1 columns
    m00 = L * ia
    m01 = L * ib + M * ic
    m11 = M * ib + N * ic
    S11 = ia * m00
    S12 = ia * m01
    S22 = ib * m01 + ic * m11
    h = 0.5 * (S11 + S22)
    r = np.hypot(0.5 * (S11 - S22), S12)
    theta = 0.5 * np.arctan2(2.0 * S12, S11 - S22)
    ct, st = np.cos(theta), np.sin(theta)
    d1 = ct[:, None] * e1 + st[:, None] * e2
    d2 = np.cross(n, d1)
    # parameter steps: J^-1 (cos, sin) and J^-1 (-sin, cos)
    p1 = np.stack([ia * ct + ib * st, ic * st], -1)
    p2 = np.stack([-ia * st + ib * ct, ic * ct], -1)
    return PrincipalField(h + r, h - r, d1, d2, p1, p2, n, d[:, 0])
