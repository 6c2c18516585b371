"""Surfaces with principal directions in closed form, sampled as quad grids rotated in their
parameter domain and as triangle meshes.

Truth: the classical shape operator of the parametrisation (first and second fundamental forms
from the analytic derivatives), never anything fitted to the mesh."""
import numpy as np

from cyclidic_cad import QuadMesh


def rotated_grid(n, angle, centre, half):
    """``(n, n)`` parameter points on a square of half-size ``half = (hu, hv)`` about ``centre``,
    its grid lines turned by ``angle`` (radians) in the (scaled) parameter domain."""
    s = np.linspace(-1.0, 1.0, n)
    S, T = np.meshgrid(s, s, indexing="ij")
    c, si = np.cos(angle), np.sin(angle)
    U = centre[0] + half[0] * (c * S - si * T)
    V = centre[1] + half[1] * (si * S + c * T)
    return U, V


def triangles(n_u, n_v):
    """Triangle faces of an ``(n_u, n_v)`` grid, diagonals alternating."""
    out = []
    for i in range(n_u - 1):
        for j in range(n_v - 1):
            a, b, c, d = i * n_v + j, (i + 1) * n_v + j, (i + 1) * n_v + j + 1, i * n_v + j + 1
            out += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    return np.array(out)


def interior_mask(n_u, n_v, margin):
    m = np.zeros((n_u, n_v), dtype=bool)
    m[margin:n_u - margin, margin:n_v - margin] = True
    return m.reshape(-1)


def shape_operator(Xu, Xv, Xuu, Xuv, Xvv):
    """Exact principal curvatures and directions from analytic derivatives ``(k, 3)``:
    ``k1 >= k2 (k,)``, ``d1, d2 (k, 3)``, normal ``Xu x Xv`` normalised (curvature positive
    towards it)."""
    nrm = np.cross(Xu, Xv)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    d = lambda a, b: np.einsum("ij,ij->i", a, b)  # noqa: E731
    I = np.stack([np.stack([d(Xu, Xu), d(Xu, Xv)], -1), np.stack([d(Xu, Xv), d(Xv, Xv)], -1)], -2)
    II = np.stack([np.stack([d(Xuu, nrm), d(Xuv, nrm)], -1), np.stack([d(Xuv, nrm), d(Xvv, nrm)], -1)], -2)
    S = np.linalg.solve(I, II)                                 # I^-1 II
    k, V = np.linalg.eig(S)
    k, V = k.real, V.real
    order = np.argsort(-k, axis=1)
    k = np.take_along_axis(k, order, 1)
    V = np.take_along_axis(V, order[:, None, :], 2)
    dirs = V[:, 0, :, None] * Xu[:, None] + V[:, 1, :, None] * Xv[:, None]
    dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)
    return k[:, 0], k[:, 1], dirs[:, 0], dirs[:, 1], nrm


def torus(U, V, R=3.0, r=1.0):
    U, V = U.reshape(-1), V.reshape(-1)
    cu, su, cv, sv = np.cos(U), np.sin(U), np.cos(V), np.sin(V)
    X = np.stack([(R + r * cv) * cu, (R + r * cv) * su, r * sv], -1)
    parallel = np.stack([-su, cu, 0 * U], -1)
    meridian = np.stack([-sv * cu, -sv * su, cv], -1)
    return X, parallel, meridian


def saddle(U, V):
    """``z = x y`` with its analytic derivatives."""
    x, y = U.reshape(-1), V.reshape(-1)
    o, z = np.ones_like(x), np.zeros_like(x)
    X = np.stack([x, y, x * y], -1)
    return X, shape_operator(np.stack([o, z, y], -1), np.stack([z, o, x], -1), np.stack([z, z, z], -1),
                             np.stack([z, z, o], -1), np.stack([z, z, z], -1))


def ellipsoid(U, V, a=3.0, b=2.0, c=1.0):
    """``(a cos u cos v, b sin u cos v, c sin v)``; umbilics at ``sin u = 0`` (the ``y = 0``
    plane, where ``a > b > c``)."""
    u, v = U.reshape(-1), V.reshape(-1)
    cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
    X = np.stack([a * cu * cv, b * su * cv, c * sv], -1)
    Xu = np.stack([-a * su * cv, b * cu * cv, 0 * u], -1)
    Xv = np.stack([-a * cu * sv, -b * su * sv, c * cv], -1)
    Xuu = np.stack([-a * cu * cv, -b * su * cv, 0 * u], -1)
    Xuv = np.stack([a * su * sv, -b * cu * sv, 0 * u], -1)
    Xvv = np.stack([-a * cu * cv, -b * su * cv, -c * sv], -1)
    return X, shape_operator(Xu, Xv, Xuu, Xuv, Xvv)


def direction_error(d, truth1, truth2=None):
    """Degrees between the line fields ``d`` and ``truth1`` (or the nearer of ``truth1, truth2``)."""
    c = np.abs(np.einsum("ij,ij->i", d, truth1))
    if truth2 is not None:
        c = np.maximum(c, np.abs(np.einsum("ij,ij->i", d, truth2)))
    return np.degrees(np.arccos(np.clip(c, 0.0, 1.0)))


def quad_grid(X, n):
    return QuadMesh.from_grid(X.reshape(n, n, 3))
