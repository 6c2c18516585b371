"""Surfaces whose curvature lines are known in closed form, parametrised *off* them.

Each entry gives a callable ``f(u, v) -> (k, 3)`` on a parameter rectangle whose grid lines are
rotated by ``alpha`` against the surface's own curvature-line parameters ``(a, b)``, and the
closed-form curvature-line parameters ``ab(u, v)`` so that tests can check directions without
the library's own differential geometry: a principal direction at a point is the image of
``d/da`` or ``d/db`` there (orthogonal, conjugate parameters).
"""
from __future__ import annotations

import numpy as np


def rotated(g, alpha_deg, centre=(0.0, 0.0)):
    c, s = np.cos(np.radians(alpha_deg)), np.sin(np.radians(alpha_deg))

    def ab(u, v):
        return centre[0] + c * u - s * v, centre[1] + s * u + c * v

    def f(u, v):
        a, b = ab(np.asarray(u, float), np.asarray(v, float))
        return g(a, b)
    return f, ab


def torus(a, b, R=3.0, r=1.0):
    return np.stack([(R + r * np.cos(b)) * np.cos(a), (R + r * np.cos(b)) * np.sin(a), r * np.sin(b)], -1)


def catenoid(a, b):
    return np.stack([np.cosh(b) * np.cos(a), np.cosh(b) * np.sin(a), b], -1)


def enneper(a, b):
    return np.stack([a - a ** 3 / 3 + a * b ** 2, b - b ** 3 / 3 + b * a ** 2, a ** 2 - b ** 2], -1)


def revolution(a, b):
    """Profile rho(b) = 2 + 0.5 sin b, z = b, revolved by a."""
    rho = 2.0 + 0.5 * np.sin(b)
    return np.stack([rho * np.cos(a), rho * np.sin(a), b], -1)


def inverted_torus(a, b, c=np.array([1.0, 4.5, 2.0]), k=9.0):
    """A Dupin cyclide: the torus inverted in a sphere about ``c``; its curvature lines are the
    images of meridians and parallels."""
    x = torus(a, b) - c
    return c + k * x / np.sum(x * x, axis=-1, keepdims=True)


def hypar(a, b, h=0.4):
    """z = h x y; curvature-line parameters along the diagonals are not closed-form in (x, y),
    so this surface's truth is its own principal directions from its exact Hessian."""
    return np.stack([a, b, h * a * b], -1)


# name: (g, ab-centre, rotation deg, half-width of the parameter square, target edge)
CASES = {
    "torus": (torus, (0.4, 0.3), 30.0, 0.7, 0.12),
    "catenoid": (catenoid, (0.0, 0.2), 35.0, 0.6, 0.08),
    "enneper": (enneper, (0.0, 0.0), 25.0, 0.7, 0.06),
    "revolution": (revolution, (0.2, 0.3), 40.0, 0.7, 0.12),
    "dupin_cyclide": (inverted_torus, (0.5, 0.8), 20.0, 0.35, 0.08),
}


def case(name):
    g, centre, alpha, half, target = CASES[name]
    f, ab = rotated(g, alpha, centre)
    return f, ab, ((-half, half), (-half, half)), target


# graphs z = g(x, y) with exact gradient and Hessian: their principal directions come from the
# generalized eigenproblem II w = k I w solved by scipy (independent of the library's formulas)
def hypar_graph(h=0.4):
    g = lambda x, y: h * x * y
    grad = lambda x, y: (h * y, h * x)
    hess = lambda x, y: (0.0 * x, h + 0.0 * x, 0.0 * x)
    return g, grad, hess


def ellipsoid_graph(a=3.0, b=2.0, c=1.0):
    """The upper half of x^2/a^2 + y^2/b^2 + z^2/c^2 = 1; its umbilics are at
    x = +-a sqrt((a^2-b^2)/(a^2-c^2)), y = 0, far outside |x| < 1.2."""
    def g(x, y):
        return c * np.sqrt(1 - x ** 2 / a ** 2 - y ** 2 / b ** 2)

    def grad(x, y):
        z = g(x, y)
        return -c * c * x / (a * a * z), -c * c * y / (b * b * z)

    def hess(x, y):
        z = g(x, y)
        gx, gy = grad(x, y)
        gxx = -c * c / (a * a * z) - c * c * x / (a * a * z * z) * (-gx) * -1
        # exact: d/dx (-c^2 x / (a^2 z)) = -c^2/(a^2 z) + c^2 x zx / (a^2 z^2)
        gxx = -c * c / (a * a * z) + c * c * x * gx / (a * a * z * z)
        gyy = -c * c / (b * b * z) + c * c * y * gy / (b * b * z * z)
        gxy = c * c * x * gy / (a * a * z * z)
        return gxx, gxy, gyy
    return g, grad, hess


def graph_directions(grad, hess, x, y):
    """Unit principal directions ``(k, 2, 3)`` of a graph at points ``x, y: (k,)``."""
    from scipy.linalg import eigh
    gx, gy = grad(x, y)
    gxx, gxy, gyy = hess(x, y)
    out = []
    for i in range(len(x)):
        xu = np.array([1.0, 0.0, gx[i]])
        xv = np.array([0.0, 1.0, gy[i]])
        n = np.cross(xu, xv)
        n /= np.linalg.norm(n)
        I = np.array([[xu @ xu, xu @ xv], [xu @ xv, xv @ xv]])
        II = np.array([[gxx[i], gxy[i]], [gxy[i], gyy[i]]]) * n[2]
        _, w = eigh(II, I)
        d = np.array([w[0, j] * xu + w[1, j] * xv for j in range(2)])
        out.append(d / np.linalg.norm(d, axis=1, keepdims=True))
    return np.array(out)
