"""Caps that close an opening: a sphere or a plane containing every boundary arc.

What the mathematics allows
---------------------------
The opening's boundary consists of ``L`` arcs of the ring's patches, each a curvature line.  A
cap that *shares* these arcs (so that the shell is watertight with shared edges) must contain
them, and at each of the ``n`` corners of the loop the two boundary arcs leave the vertex in two
orthogonal directions of the net's tangent plane.  So the cap's surface is tangent to the net at
the corners, and by Joachimsthal's theorem (a curvature line lying on a sphere or a plane meets
it at a constant angle) **the net is tangent to the cap along the whole boundary**: the cap is
G1 with the net, not just C0.  A planar cap therefore needs much more than coplanar loop
vertices: the net must touch the cap plane along the loop.

This module

* measures how far the boundary arcs are from one sphere (or plane): :func:`fit_cap` gives the
  cap and its *gap* (largest distance of an arc point from the cap surface) — never hidden;
* adds the condition to the circular optimisation (:class:`CapConstraint`, rows for
  :func:`cyclidic_cad.optimize.optimize`): the loop's vertices and arc midpoints (computed from
  the frame carried along the ring, exactly as the net does) on one sphere / one plane.  Three
  points of a circle on a sphere put the whole circle on it, so the residual 0 means every arc
  lies on the cap surface.

On a sphere (every vertex on it, the seed normal radial) the net's patches are pieces of that
sphere and the spherical cap is exact with no constraint at all.

The sphere and the plane through points on them:

>>> import numpy as np
>>> P = 2 * np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, 0, -1]]) + [1, 2, 3]
>>> centre, radius = fit_sphere(P)
>>> centre.round(12).tolist(), round(radius, 12)
([1.0, 2.0, 3.0], 2.0)
>>> point, normal = fit_plane(np.array([[0, 0, 1.0], [1, 0, 1], [0, 1, 1]]))
>>> (np.abs(normal) + 0.0).tolist()
[0.0, 0.0, 1.0]
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arcs import arc_middle, arc_points
from ..frames import corner_frames
from ..mesh import QuadMesh
from .holonomy import Crossings, path_split_jacobian, seed_path

__all__ = ["Cap", "loop_sides", "fit_cap", "fit_sphere", "fit_plane", "CapConstraint", "CAP_KINDS"]

CAP_KINDS = ("sphere", "plane")


@dataclass(frozen=True)
class Cap:
    """The surface closing one opening.

    Attributes
    ----------
    kind: ``"sphere"`` or ``"plane"``.
    centre: (3,) float — sphere centre, or for a plane a point of it (the loop's centroid).
    radius: float — sphere radius (``inf`` for a plane).
    normal: (3,) float — unit normal at the loop's centroid direction, pointing to the net's
        normal side (for a plane: the plane normal).
    gap: float — largest distance of a boundary arc point from the cap surface (mesh units).
    faces: (L,) int, sides: (L,) int — the ring face and its side carrying each boundary arc,
        in loop order (side ``sides[i]`` of ``faces[i]`` runs ``loop[i + 1] -> loop[i]``).
    """

    kind: str
    centre: np.ndarray
    radius: float
    normal: np.ndarray
    gap: float
    faces: np.ndarray
    sides: np.ndarray


def loop_sides(mesh: QuadMesh, opening) -> tuple[np.ndarray, np.ndarray]:
    """``(faces (L,), sides (L,))``: the face of ``mesh`` on each loop edge and its side (which
    runs ``loop[i + 1] -> loop[i]``, against the loop's direction)."""
    loop = opening.loop
    L = len(loop)
    fs, ss = np.empty(L, dtype=np.int64), np.empty(L, dtype=np.int64)
    for i in range(L):
        a, b = int(loop[(i + 1) % L]), int(loop[i])
        e = mesh.edge_index(a, b)
        for f, s in zip(mesh.edge_faces[e], mesh.edge_sides[e]):
            if f >= 0 and mesh.faces[f, s] == a:
                fs[i], ss[i] = f, s
                break
        else:  # pragma: no cover - make_openings guarantees the orientation
            raise ValueError(f"loop edge {a}-{b} has no face running it {a} -> {b}")
    return fs, ss


def fit_sphere(P):
    """Least-squares (algebraic) sphere through ``P: (k, 3)``: ``(centre (3,), radius)``; for a
    batch ``P: (..., k, 3)`` the centres ``(..., 3)`` and radii ``(...)`` (an orthogonal
    factorisation of the normalised system, so a batch gives what one at a time gives)."""
    P = np.asarray(P, dtype=float)
    g = P.mean(axis=-2)
    s = np.linalg.norm(P - g[..., None, :], axis=-1).max(axis=-1)
    s = np.where(s > 0, s, 1.0)
    Q = (P - g[..., None, :]) / s[..., None, None]
    M = np.concatenate([Q, np.ones(Q.shape[:-1] + (1,))], axis=-1)       # (..., k, 4)
    Qm, R = np.linalg.qr(M)
    sol = np.linalg.solve(R, np.einsum("...ki,...k->...i", Qm, -(Q * Q).sum(axis=-1))[..., None])[..., 0]
    c = -sol[..., :3] / 2.0
    r2 = np.einsum("...i,...i->...", c, c) - sol[..., 3]
    centre, radius = g + s[..., None] * c, s * np.sqrt(np.maximum(r2, 0.0))
    if P.ndim == 2:
        return centre, float(radius)
    return centre, radius


def fit_plane(P):
    """Least-squares plane through ``P: (k, 3)`` (or a batch ``(..., k, 3)``): ``(point (..., 3),
    unit normal (..., 3))``."""
    P = np.asarray(P, dtype=float)
    g = P.mean(axis=-2)
    _, _, vt = np.linalg.svd(P - g[..., None, :])
    return g, vt[..., 2, :]


def _distances(P, kind, loop: int | None = None):
    """Signed distances ``(..., k)`` of ``P: (..., k, 3)`` from their sphere (plane) and the fit.
    ``loop``: the first ``loop`` points are a polygon in order; a plane's normal is then turned
    to follow its winding (the SVD's sign would be arbitrary between nearby positions)."""
    P = np.asarray(P, dtype=float)
    if kind == "sphere":
        c, r = fit_sphere(P)
        return np.linalg.norm(P - np.asarray(c)[..., None, :], axis=-1) - np.asarray(r)[..., None], (c, r)
    g, nrm = fit_plane(P)
    if loop:
        W = P[..., :loop, :] - g[..., None, :]
        wind = np.cross(W, np.roll(W, -1, axis=-2)).sum(axis=-2)
        nrm = np.where(np.einsum("...i,...i->...", nrm, wind)[..., None] < 0, -nrm, nrm)
    return np.einsum("...ki,...i->...k", P - g[..., None, :], nrm), (g, nrm)


def fit_cap(net, opening, kind: str = "sphere", samples: int = 9) -> Cap:
    """The sphere (or plane) closest to the opening's boundary arcs of ``net`` (sampled at
    ``samples`` points each, exact points of the patches), with the gap measured on them."""
    if kind not in CAP_KINDS:
        from ..errors import CyclidicInputError
        raise CyclidicInputError(f"cap kind must be one of {CAP_KINDS}, got {kind!r}", parameter="caps")
    mesh = net.mesh
    fs, ss = loop_sides(mesh, opening)
    t = np.broadcast_to(np.linspace(0.0, 1.0, samples), (len(fs), samples))
    P, N = net.patches.side_samples(fs, ss, t)
    pts = P.reshape(-1, 3)
    d, fit = _distances(pts, kind)
    navg = N.reshape(-1, 3).mean(axis=0)
    if kind == "sphere":
        c, r = fit
        g = pts.mean(axis=0)
        nrm = (g - c) / np.linalg.norm(g - c)
        if nrm @ navg < 0:
            nrm = -nrm
        return Cap("sphere", c, float(r), nrm, float(np.abs(d).max()), fs, ss)
    g, nrm = fit
    if nrm @ navg < 0:
        nrm = -nrm
    return Cap("plane", g, float("inf"), nrm, float(np.abs(d).max()), fs, ss)


class CapConstraint:
    """The opening's boundary arcs on one sphere / plane, as rows for
    :func:`cyclidic_cad.optimize.optimize` (``extra=``).

    Rows: the signed distances of the ``L`` loop vertices and the ``L`` arc midpoints from their
    least-squares sphere (plane), divided by the loop's size (so the residual is invariant under
    the optimiser's normalisation).  The arc midpoints come from the frame carried from the seed
    frame ``seed_matrix: (3, 3)`` at corner 0 of ``seed_face`` along a path of faces to the ring
    and around it, the same transport as the net's.
    """

    def __init__(self, mesh: QuadMesh, opening, seed_face: int, seed_matrix, kind: str = "sphere",
                 target: float = 1e-11, step: float = 1e-6, edge_angles=None):
        self.kind = kind
        self.opening = opening
        self.name = f"{kind} cap around vertex {int(opening.centres[0])}"
        self.ring = Crossings(mesh, opening.ring_faces, opening.ring_sides, edge_angles)
        pf, ps = seed_path(mesh, seed_face, int(opening.ring_faces[0]))
        self.path = Crossings(mesh, pf, ps, edge_angles)
        self.seed = np.asarray(seed_matrix, dtype=float)
        fs, ss = loop_sides(mesh, opening)
        chain = list(opening.ring_faces.tolist())
        self.chain_index = np.array([chain.index(int(f)) for f in fs])
        self.fs, self.ss = fs, ss
        self.rows = 2 * len(fs)
        self.target = float(target)
        self.step = float(step)
        verts = [self.ring.vertices, self.path.vertices, mesh.faces[fs].reshape(-1)]
        if not len(pf):
            verts.append(mesh.faces[int(seed_face)])
        self.vertices = np.unique(np.concatenate(verts))
        self.ring_l, self.path_l = self.ring.local(self.vertices), self.path.local(self.vertices)
        self.fv_l = np.searchsorted(self.vertices, mesh.faces[fs])             # (L, 4)
        self.own = np.union1d(self.ring_l.vertices, self.fv_l.reshape(-1))
        self.path_vertices = self.path_l.vertices

    def points(self, X) -> np.ndarray:
        """``(2L, 3)``: loop vertices then arc midpoints for positions ``X: (n, 3)``."""
        X = np.asarray(X, dtype=float)
        return self._points(X[..., self.vertices, :])

    def frame_of(self, Xl) -> np.ndarray:
        """``(..., 3, 3)``: the ring's first frame, carried from the seed along the path."""
        return self.path_l.A(Xl) @ self.seed @ self.path_l.B

    def _points(self, Xl, F=None) -> np.ndarray:
        """:meth:`points` from the positions ``Xl: (..., p, 3)`` of :attr:`vertices` only (and the
        ring's first frame ``F``, default :meth:`frame_of`)."""
        F = self.frame_of(Xl) if F is None else F
        F0 = self.ring_l.chain_frames(Xl, F)[..., self.chain_index, :, :]    # (..., L, 3, 3)
        q = Xl[..., self.fv_l, :]                                             # (..., L, 4, 3)
        cf = corner_frames(q, F0)                                             # (..., L, 4, 3, 3)
        k = np.arange(len(self.fs))
        T = cf[..., 0][..., k, self.ss, :]                                    # Tn at the side's start
        p0 = q[..., k, self.ss, :]
        p2 = q[..., k, (self.ss + 1) % 4, :]
        q1 = arc_middle(p0, T, p2)
        ones = np.ones(p0.shape[:-1] + (1,))
        mid = arc_points(np.concatenate([p0, ones], axis=-1), q1, np.concatenate([p2, ones], axis=-1),
                         np.array([0.5]))[..., 0, :]
        return np.concatenate([p0, mid], axis=-2)

    def values(self, Xl) -> np.ndarray:
        """``(..., 2L)``: the rows for positions ``Xl: (..., p, 3)`` of :attr:`vertices`."""
        return self.rows_of(Xl, self.frame_of(Xl))

    def rows_of(self, Xl, F) -> np.ndarray:
        """``(..., 2L)``: the rows for positions ``Xl`` and the ring's first frame ``F``."""
        P = self._points(Xl, F)
        size = np.linalg.norm(P - P.mean(axis=-2)[..., None, :], axis=-1).max(axis=-1)
        d, _ = _distances(P, self.kind, loop=len(self.fs))
        return d / size[..., None]

    def value(self, X) -> np.ndarray:
        return self.values(np.asarray(X, dtype=float)[self.vertices])

    def jacobian(self, X, movable=None):
        """``(r, rows, cols, vals)``: the rows and their central differences with respect to the
        coordinates of :attr:`vertices` (``movable: (n,) bool`` restricts them), in batches, the
        path's vertices through the frame it carries (:func:`~.holonomy.path_split_jacobian`)."""
        return path_split_jacobian(self.rows_of, self.frame_of, X, self.vertices, self.own, self.path_vertices,
                                   self.step, movable)
