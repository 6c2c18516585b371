"""Small vectorised helpers: dot products, unit vectors, reflections, rotations.

All functions broadcast over leading axes: ``x: (..., 3)``.

>>> import numpy as np
>>> from cyclidic_cad.vectors import reflect, rotate, unit
>>> np.round(rotate(np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.pi / 2), 12) + 0.0
array([0., 1., 0.])
>>> reflect(np.array([[1.0, 2.0, 3.0]]), unit(np.array([[0.0, 0.0, 2.0]])))      # in the plane z = 0
array([[ 1.,  2., -3.]])
"""
from __future__ import annotations

import numpy as np

__all__ = ["dot", "norm", "unit", "reflect", "reflection_matrices", "rotate", "cross"]


def dot(a, b):
    """``(..., 3), (..., 3) -> (...)``."""
    return np.einsum("...i,...i->...", a, b)


def norm(a):
    """``(..., 3) -> (...)``."""
    return np.sqrt(dot(a, a))


def unit(a):
    """``(..., 3) -> (..., 3)``; zero vectors give ``nan``."""
    a = np.asarray(a, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return a / norm(a)[..., None]


cross = np.cross


def reflect(x, e_hat):
    """Apply ``H(e) = I - 2 e e^T`` (``e_hat`` unit): ``x, e_hat: (..., 3) -> (..., 3)``.

    ``H(v_j - v_i)`` is the linear part of the reflection in the bisector plane of the edge
    ``v_i v_j``; it maps the frame of a cyclidic net at ``v_i`` to the frame at ``v_j``.
    """
    return x - 2.0 * dot(x, e_hat)[..., None] * e_hat


def reflection_matrices(e_hat):
    """``e_hat: (..., 3) -> H: (..., 3, 3)``."""
    e_hat = np.asarray(e_hat, dtype=float)
    return np.eye(3) - 2.0 * e_hat[..., :, None] * e_hat[..., None, :]


def rotate(x, axis, angle):
    """Rotate ``x: (..., 3)`` about unit ``axis: (..., 3)`` by ``angle`` (right-hand rule)."""
    c, s = np.cos(angle), np.sin(angle)
    c = np.asarray(c)[..., None]
    s = np.asarray(s)[..., None]
    return c * x + s * np.cross(axis, x) + (1.0 - c) * dot(axis, x)[..., None] * axis
