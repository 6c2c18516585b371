"""How far a cyclidic net is from the surface it was made for, in both directions.

* **net -> input**: every patch sampled on a ``k x k`` grid; each sample is projected onto the
  input (Gauss–Newton onto a parametric surface, started at the parameter the sample's face
  corners say; or exact point-to-triangle distance to an input mesh).
* **input -> net**: the input sampled densely over the covered region (a parametric surface on
  each face's parameter cell; a mesh at its vertices inside the covered region); each sample is
  projected onto the nearest patch (nearest of a dense set of patch samples, then Gauss–Newton on
  that patch's exact rational parametrisation, clamped to ``[0, 1]^2``).

Distances are reported absolute (input units) and relative to the input's bounding-box diagonal.

The foot point of a point above the plane ``z = 0``:

>>> import numpy as np
>>> from cyclidic_cad.remesh import FunctionSurface
>>> plane = FunctionSurface(lambda u, v: np.stack([u, v, 0 * u], -1), ((-1, 1), (-1, 1)))
>>> uv, dist = project_to_surface(plane, np.array([[0.3, 0.2, 0.5]]), np.array([[0.0, 0.0]]))
>>> uv.round(12).tolist(), dist.round(12).tolist()
([[0.3, 0.2]], [0.5])
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..patches import bernstein

__all__ = ["Deviation", "deviation", "project_to_surface", "project_to_patches", "patch_points"]


@dataclass(frozen=True)
class Deviation:
    """Distances between a net and its input.

    Attributes
    ----------
    net_to_input, input_to_net: (k,) float
        Sampled distances in each direction (input units).
    face_max: (m,) float
        Largest distance per face (both directions).
    scale: float
        The input's bounding-box diagonal.
    """

    net_to_input: np.ndarray
    input_to_net: np.ndarray
    face_max: np.ndarray
    scale: float

    @property
    def max(self) -> float:
        return float(max(self.net_to_input.max(initial=0.0), self.input_to_net.max(initial=0.0)))

    @property
    def mean(self) -> float:
        d = np.concatenate([self.net_to_input, self.input_to_net])
        return float(d.mean()) if d.size else 0.0

    @property
    def max_relative(self) -> float:
        return self.max / self.scale

    @property
    def mean_relative(self) -> float:
        return self.mean / self.scale

    def as_dict(self) -> dict:
        return {"max": self.max, "mean": self.mean, "max_relative": self.max_relative,
                "mean_relative": self.mean_relative,
                "net_to_input": {"max": float(self.net_to_input.max(initial=0.0)),
                                 "mean": float(self.net_to_input.mean()) if self.net_to_input.size else 0.0},
                "input_to_net": {"max": float(self.input_to_net.max(initial=0.0)),
                                 "mean": float(self.input_to_net.mean()) if self.input_to_net.size else 0.0},
                "scale": self.scale}


def patch_points(Q, t, s, derivatives: bool = False):
    """Points of patches ``Q: (k, 3, 3, 4)`` (one per sample) at ``t, s: (k,)``; with
    ``derivatives`` also ``(Pt, Ps)``."""
    bt, bs = bernstein(t), bernstein(s)
    X = np.einsum("ki,kj,kijc->kc", bt, bs, Q)
    P = X[:, :3] / X[:, 3:]
    if not derivatives:
        return P
    Xt = np.einsum("ki,kj,kijc->kc", bernstein(t, 1), bs, Q)
    Xs = np.einsum("ki,kj,kijc->kc", bt, bernstein(s, 1), Q)
    return P, (Xt[:, :3] - P * Xt[:, 3:]) / X[:, 3:], (Xs[:, :3] - P * Xs[:, 3:]) / X[:, 3:]


def _gauss_newton(f, x0, p, lo, hi, iterations):
    """Minimise ``|x(t) - p|`` over parameters ``t`` in the box ``[lo, hi]``, one point at a time
    but vectorised: ``f(t (j, 2), idx (j,)) -> (P, P_t, P_s)`` evaluates the points ``idx``.
    Points stop iterating once their step is below 1e-13 of their distance scale."""
    x = np.array(x0, dtype=float)
    active = np.arange(len(x))
    for _ in range(iterations):
        if not len(active):
            break
        P, A, B = f(x[active], active)
        r = P - p[active]
        a11 = np.einsum("ij,ij->i", A, A)
        a12 = np.einsum("ij,ij->i", A, B)
        a22 = np.einsum("ij,ij->i", B, B)
        b1 = -np.einsum("ij,ij->i", A, r)
        b2 = -np.einsum("ij,ij->i", B, r)
        det = a11 * a22 - a12 ** 2
        det = np.where(det == 0, 1.0, det)
        dx = np.stack([(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det], -1)
        xn = np.clip(x[active] + dx, lo, hi)
        moved = np.linalg.norm(xn - x[active], axis=1) * np.sqrt(np.maximum(a11, a22))
        x[active] = xn
        active = active[moved > 1e-13 * (1.0 + np.linalg.norm(r, axis=1))]
    P, _, _ = f(x, np.arange(len(x)))
    return x, np.linalg.norm(P - p, axis=1)


def project_to_surface(surface, points, uv0, iterations: int = 8):
    """Foot points on ``surface`` of ``points: (k, 3)`` started at ``uv0: (k, 2)``:
    ``(uv (k, 2), distance (k,))``."""
    def f(x, idx):
        d = surface.derivatives(x[:, 0], x[:, 1])
        return d[:, 0], d[:, 1], d[:, 2]
    return _gauss_newton(f, np.asarray(uv0, dtype=float), points, surface.domain[:, 0], surface.domain[:, 1],
                         iterations)


def project_to_patches(patches, points, samples: int = 6, iterations: int = 8):
    """Distance of ``points: (k, 3)`` from the patch set: ``(distance (k,), face (k,))``."""
    from scipy.spatial import cKDTree
    g = np.linspace(0, 1, samples + 1)
    P = patches.evaluate(g, g)                               # (m, a, a, 3)
    tree = cKDTree(P.reshape(-1, 3))
    _, idx = tree.query(points)
    face, rest = np.divmod(idx, (samples + 1) ** 2)
    ti, si = np.divmod(rest, samples + 1)
    Q = patches.homogeneous[face]
    x0 = np.stack([g[ti], g[si]], -1)
    _, d = _gauss_newton(lambda x, idx: patch_points(Q[idx], x[:, 0], x[:, 1], True), x0, points, 0.0, 1.0,
                         iterations)
    return d, face


def deviation(net, surface, uv, reference=None, samples: int = 4) -> Deviation:
    """Distances between ``net`` (a :class:`~cyclidic_cad.net.CyclidicNet`) and ``surface``.

    ``uv: (n, 2)`` is the parameter of every mesh vertex on ``surface`` (the principal mesh's
    vertices before circularization).  ``reference``: an optional ``(vertices (p, 3), triangles
    (t, 3), parameters (p, 2))`` mesh that *is* the input (a fitted surface's original mesh, its
    vertices' parameters on the fitted surface): distances are then measured to it instead of to
    ``surface``, and from those of its vertices that lie in the net's parameter cells.  Where
    the net overhangs the region (``boundary="cover"``, to be trimmed at the outline), only its
    samples inside the region count."""
    ps = net.patches
    faces = net.mesh.faces
    m = len(faces)
    g = (np.arange(samples) + 0.5) / samples
    T, S = np.meshgrid(g, g, indexing="ij")
    T, S = T.ravel(), S.ravel()
    # net -> input: patch samples, started at the bilinear parameter of their face's corners
    Pn = ps.evaluate(g, g).reshape(m, -1, 3)                 # (m, k, 3)
    c = uv[faces]                                            # (m, 4, 2): corners 0, 1, 2, 3
    bil = ((1 - T) * (1 - S))[None, :, None] * c[:, None, 0] + (T * (1 - S))[None, :, None] * c[:, None, 1] \
        + (T * S)[None, :, None] * c[:, None, 2] + ((1 - T) * S)[None, :, None] * c[:, None, 3]
    pts = Pn.reshape(-1, 3)
    if reference is None:
        _, d1 = project_to_surface(surface, pts, bil.reshape(-1, 2))
    else:
        from .distance import point_mesh_distance
        d1 = point_mesh_distance(pts, reference[0], reference[1])[0]
    # input -> net: the input at the same bilinear parameters (a parametric surface), or the
    # reference mesh's vertices inside the covered cells
    if reference is None:
        x = surface.points(bil.reshape(-1, 2)[:, 0], bil.reshape(-1, 2)[:, 1])
        d2, f2 = project_to_patches(ps, x)
    else:
        x = _covered_points(reference[0], reference[2], uv, faces)
        d2, f2 = project_to_patches(ps, x) if len(x) else (np.zeros(0), np.zeros(0, dtype=np.int64))
    # a net that overhangs the outline (to be trimmed by it) is measured inside it
    b = bil.reshape(-1, 2)
    inside = surface.inside(b[:, 0], b[:, 1])
    if not inside.any():
        inside[:] = True
    face_max = np.where(inside, d1, 0.0).reshape(m, -1).max(axis=1)
    np.maximum.at(face_max, f2, d2)
    return Deviation(d1[inside], d2, face_max, float(surface.scale))


def _covered_points(points, puv, uv, faces):
    """The reference vertices ``points: (p, 3)`` whose parameters ``puv: (p, 2)`` lie in one of
    the faces' parameter quads ``uv[faces]``."""
    from scipy.spatial import cKDTree

    ok = np.isfinite(puv).all(axis=1)
    idx = np.nonzero(ok)[0]
    cu = uv[faces].mean(axis=1)
    k = min(8, len(faces))
    _, near = cKDTree(cu).query(puv[idx], k=k)
    near = near.reshape(len(idx), -1)
    inside = np.zeros(len(idx), dtype=bool)
    for j in range(near.shape[1]):
        quads = uv[faces[near[:, j]]]                        # (p, 4, 2)
        # point in convex quad: same side of all four edges
        a = quads
        b = np.roll(quads, -1, axis=1)
        pq = puv[idx][:, None, :] - a
        e = b - a
        cr = e[..., 0] * pq[..., 1] - e[..., 1] * pq[..., 0]
        inside |= np.all(cr >= 0, axis=1) | np.all(cr <= 0, axis=1)
    return points[idx[inside]]
