"""Independent geometric truths for the tests (written from first principles, not from the
library's formulas)."""
import numpy as np


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def circle_fit_residual(points):
    """Max distance (relative to the radius) of points (k >= 4, 3) from the circle through the
    first, middle and last point; computed with a least-squares plane and centre."""
    p = np.asarray(points, dtype=float)
    c0 = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - c0)
    n = vt[2]
    planar = np.abs((p - c0) @ n).max()
    # 2D coordinates
    e1, e2 = vt[0], vt[1]
    x, y = (p - c0) @ e1, (p - c0) @ e2
    A = np.stack([2 * x, 2 * y, np.ones_like(x)], axis=1)
    b = x * x + y * y
    (cx, cy, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    r = np.sqrt(c + cx * cx + cy * cy)
    radial = np.abs(np.hypot(x - cx, y - cy) - r).max()
    return max(planar, radial) / r


def torus_distance(p, R, r):
    p = np.asarray(p)
    rho = np.hypot(p[..., 0], p[..., 1])
    return np.abs(np.hypot(rho - R, p[..., 2]) - r)


def torus_point(R, r, u, v):
    return np.array([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)])


def invert(p, c, k):
    d = np.asarray(p) - c
    return c + k * d / np.sum(d * d, axis=-1, keepdims=True)
