"""Closed-form test surfaces and meshes sampled from them (shared by the remesh tests).

Each surface gives its points, its distance function (closed form, or Newton projection for the
hyperbolic paraboloid) and its principal directions in closed form.
"""
import numpy as np

from cyclidic_cad.remesh.polymesh import PolygonMesh


def unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


class Sphere:
    """Sphere of radius R about the origin, parametrised by (x, y) of the upper cap."""
    name = "sphere cap"

    def __init__(self, R=2.0):
        self.R = R

    def point(self, a, b):
        return np.stack([a, b, np.sqrt(self.R ** 2 - a * a - b * b)], -1)

    def distance(self, p):
        return np.abs(np.linalg.norm(p, axis=-1) - self.R)

    def normal(self, p):
        return unit(p)

    def principal(self, p):
        return None                                        # umbilic everywhere


class Torus:
    """Torus about z: centre circle radius R, tube radius r; (a, b) = (phi, theta) angles."""
    name = "torus patch"

    def __init__(self, R=3.0, r=1.0):
        self.R, self.r = R, r

    def point(self, a, b):
        rho = self.R + self.r * np.cos(b)
        return np.stack([rho * np.cos(a), rho * np.sin(a), self.r * np.sin(b)], -1)

    def distance(self, p):
        return np.abs(np.hypot(np.hypot(p[..., 0], p[..., 1]) - self.R, p[..., 2]) - self.r)

    def normal(self, p):
        rad = unit(np.stack([p[..., 0], p[..., 1], 0 * p[..., 0]], -1))
        c = self.R * rad
        return unit(p - c)

    def principal(self, p):
        """Unit directions of the parallel (circle about z) and the meridian, and the curvature
        magnitudes along them."""
        par = unit(np.stack([-p[..., 1], p[..., 0], 0 * p[..., 0]], -1))
        mer = unit(np.cross(self.normal(p), par))
        return par, mer


class Saddle:
    """The hyperbolic paraboloid z = x y (parametrised by x, y)."""
    name = "hyperbolic paraboloid"

    def point(self, a, b):
        return np.stack([a, b, a * b], -1)

    def foot(self, p, iters=30):
        """Closest point parameters (x, y) by Newton's method on |f(x, y) - p|^2."""
        x, y = p[..., 0].copy(), p[..., 1].copy()
        for _ in range(iters):
            d = np.stack([x - p[..., 0], y - p[..., 1], x * y - p[..., 2]], -1)
            # gradient / Hessian of 0.5 |d|^2
            gx = d[..., 0] + y * d[..., 2]
            gy = d[..., 1] + x * d[..., 2]
            hxx = 1 + y * y
            hyy = 1 + x * x
            hxy = x * y + d[..., 2]
            det = hxx * hyy - hxy * hxy
            x, y = x - (hyy * gx - hxy * gy) / det, y - (hxx * gy - hxy * gx) / det
        return x, y

    def distance(self, p):
        x, y = self.foot(p)
        return np.linalg.norm(self.point(x, y) - p, axis=-1)

    def normal(self, p):
        x, y = p[..., 0], p[..., 1]
        return unit(np.stack([-y, -x, np.ones_like(x)], -1))

    def principal(self, p):
        """Closed form for z = xy: E = 1 + y^2, F = xy, G = 1 + x^2, L = N = 0, M = 1/W, so the
        principal-direction equation (EM - FL) du^2 + (EN - GL) du dv + (FN - GM) dv^2 = 0 is
        M (E du^2 - G dv^2) = 0: du / dv = +- sqrt(G / E)."""
        x, y = p[..., 0], p[..., 1]
        E, G = 1 + y * y, 1 + x * x
        xu = np.stack([np.ones_like(x), 0 * x, y], -1)
        xv = np.stack([0 * x, np.ones_like(x), x], -1)
        s = np.sqrt(G / E)[..., None]
        return unit(s * xu + xv), unit(s * xu - xv)


def grid_mesh(surface, centre, half, n, angle_deg=30.0, quads=True, noise=0.0, seed=0):
    """An n x n vertex grid over a square of half-width ``half`` about ``centre`` in the surface's
    parameter plane, rotated by ``angle_deg``; quads (or each quad split into two triangles
    along alternating diagonals); normal noise of ``noise`` * mean edge length."""
    t = np.linspace(-1, 1, n)
    a, b = np.meshgrid(t, t, indexing="ij")
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    ha, hb = np.broadcast_to(np.asarray(half, dtype=float), (2,))
    A = centre[0] + ha * (c * a - s * b)
    B = centre[1] + hb * (s * a + c * b)
    P = surface.point(A, B).reshape(-1, 3)
    idx = np.arange(n * n).reshape(n, n)
    q = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    if quads:
        faces = q
    else:
        odd = (np.add.outer(np.arange(n - 1), np.arange(n - 1)) % 2).ravel().astype(bool)
        t1 = np.where(odd[:, None], q[:, [0, 1, 2]], q[:, [0, 1, 3]])
        t2 = np.where(odd[:, None], q[:, [0, 2, 3]], q[:, [1, 2, 3]])
        faces = np.concatenate([t1, t2])
    m = PolygonMesh(P, faces)
    if noise:
        rng = np.random.default_rng(seed)
        P = P + surface.normal(P) * rng.normal(0, noise * m.mean_edge_length, (len(P), 1))
        m = PolygonMesh(P, faces)
    return m


def scattered_mesh(surface, centre, radius, n, noise=0.0, seed=0, stretch=(1.0, 1.0)):
    """A Delaunay triangle mesh of ~n jittered points in a disk of the parameter plane."""
    from scipy.spatial import Delaunay
    rng = np.random.default_rng(seed)
    k = int(np.sqrt(n * 4 / np.pi))
    t = np.linspace(-radius, radius, k)
    a, b = np.meshgrid(t, t, indexing="ij")
    a, b = a.ravel(), b.ravel()
    h = t[1] - t[0]
    a = a + rng.uniform(-0.3, 0.3, a.shape) * h
    b = b + rng.uniform(-0.3, 0.3, b.shape) * h
    keep = a * a + b * b < (radius - 0.3 * h) ** 2
    ang = np.linspace(0, 2 * np.pi, int(2 * np.pi * radius / h), endpoint=False)
    a = np.concatenate([a[keep], radius * np.cos(ang)])
    b = np.concatenate([b[keep], radius * np.sin(ang)])
    tri = Delaunay(np.stack([a, b], 1)).simplices
    a, b = centre[0] + stretch[0] * a, centre[1] + stretch[1] * b
    P = surface.point(a, b)
    m = PolygonMesh(P, tri)
    if noise:
        P = P + surface.normal(P) * rng.normal(0, noise * m.mean_edge_length, (len(P), 1))
        m = PolygonMesh(P, tri)
    return m


def principal_directions(d):
    """From ``surface.derivatives`` rows ``(k, 6, 3)``: unit principal directions ``(k, 2, 3)``
    (max, min curvature) and curvatures ``(k, 2)``, by the shape operator of the first and second
    fundamental forms."""
    xu, xv, xuu, xuv, xvv = d[:, 1], d[:, 2], d[:, 3], d[:, 4], d[:, 5]
    n = unit(np.cross(xu, xv))
    E, F, G = (xu * xu).sum(1), (xu * xv).sum(1), (xv * xv).sum(1)
    L, M, N = (xuu * n).sum(1), (xuv * n).sum(1), (xvv * n).sum(1)
    I = np.stack([np.stack([E, F], -1), np.stack([F, G], -1)], -2)
    II = np.stack([np.stack([L, M], -1), np.stack([M, N], -1)], -2)
    S = np.linalg.solve(I, II)                       # shape operator in the (xu, xv) basis
    k, vec = np.linalg.eig(S)
    k, vec = k.real, vec.real
    o = np.argsort(-k, axis=1)
    k = np.take_along_axis(k, o, 1)
    vec = np.take_along_axis(vec, o[:, None, :], 2)
    dirs = unit(vec[:, 0, :, None] * xu[:, None, :] + vec[:, 1, :, None] * xv[:, None, :])
    return dirs, k


def axis_angle(a, b):
    """Angle in degrees between undirected lines a, b (..., 3)."""
    c = np.abs((unit(a) * unit(b)).sum(-1))
    return np.degrees(np.arccos(np.clip(c, 0, 1)))
