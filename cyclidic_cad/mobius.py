"""Möbius inversion and similarity transformations of meshes, nets and patches.

The inversion ``x -> c + k (x - c) / |x - c|^2`` maps circles to circles, so it maps a circular
mesh to a circular mesh and a cyclidic net to a cyclidic net.  Its differential is
``(k / |x - c|^2) H(x - c)`` (a scale times a reflection): a frame ``(t1, t2, n)`` at a vertex
maps to ``(sign(k) H t1, sign(k) H t2, -H n)`` (right-handed for the same ``(u, v)``).  Crease
angles keep their size; for ``k > 0`` a ridge becomes a valley (the inversion turns the surface
inside out), so their sign flips.

Patches map exactly through the lift to R^5 of ``shared/design/cyclide-math.md`` §5: the control
point ``(S, sigma, h) = (w P, w, h)`` transforms linearly, so the image patch has the same
parameters: ``invert(patch)(u, v) = invert(patch(u, v))``.

>>> import numpy as np
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.mobius import invert_net
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6, u_range=(0, 2), v_range=(0, 2)))
>>> inv = invert_net(net, centre=(5.0, 0.0, 0.0), k=4.0)
>>> bool(inv.mesh.circularity_residuals().max() < 1e-12)
True
"""
from __future__ import annotations

import numpy as np

from .creases import Crease
from .errors import CyclidicInputError
from .frames import Frame
from .mesh import QuadMesh
from .patches import PatchSet
from .vectors import dot, reflect, unit

__all__ = ["invert_points", "invert_mesh", "invert_net", "invert_frame", "invert_patches",
           "transform_mesh", "transform_net", "translate", "rotate", "scale"]


def _check(centre, k):
    c = np.asarray(centre, dtype=float).reshape(3)
    if not np.all(np.isfinite(c)):
        raise CyclidicInputError("inversion centre must be finite", parameter="centre")
    if not (np.isfinite(k) and k != 0):
        raise CyclidicInputError("inversion power k must be finite and non-zero", parameter="k")
    return c, float(k)


def invert_points(points, centre, k: float):
    """``points: (..., 3)`` → their images ``c + k (x - c) / |x - c|^2``."""
    c, k = _check(centre, k)
    d = np.asarray(points, dtype=float) - c
    r2 = dot(d, d)
    if np.any(r2 == 0):
        raise CyclidicInputError("a point coincides with the inversion centre (it would go to infinity)",
                                 parameter="centre")
    return c + k * d / r2[..., None]


def invert_mesh(mesh: QuadMesh, centre, k: float) -> QuadMesh:
    """The inverted mesh (same faces and grid structure).  A vertex at the centre is refused,
    naming it."""
    c, k = _check(centre, k)
    d = mesh.vertices - c
    at = np.nonzero(dot(d, d) <= (1e-300 + 0.0))[0]
    if at.size:
        raise CyclidicInputError(f"vertex {at[0]} coincides with the inversion centre", vertex=at[0],
                                 parameter="centre")
    return mesh.with_vertices(invert_points(mesh.vertices, c, k))


def invert_frame(frame: Frame, mesh: QuadMesh, centre, k: float, tol=None) -> Frame:
    """Image of a seed frame under the inversion (through its differential)."""
    from .tolerance import DEFAULT_TOLERANCE
    c, k = _check(centre, k)
    F = frame.matrix(mesh, tol or DEFAULT_TOLERANCE)
    v = mesh.vertices[frame.vertex]
    h = unit(v - c)
    t = np.sign(k) * reflect(F[:, 0], h)
    n = -reflect(F[:, 2], h)
    return Frame(frame.face, frame.vertex, n, t)


def invert_net(net, centre, k: float):
    """The net built on the inverted mesh with the mapped frame and creases: the same surface
    as the inverted patches (see :func:`invert_patches`)."""
    from .net import CyclidicNet
    c, k = _check(centre, k)
    mesh = invert_mesh(net.mesh, c, k)
    frame = invert_frame(net.frame, net.mesh, c, k, net.tol)
    sgn = -1.0 if k > 0 else 1.0
    creases = [Crease(cr.edges, sgn * cr.angle) for cr in net.creases]
    return CyclidicNet(mesh, frame, creases, net.tol)


def invert_patches(patches: PatchSet, centre, k: float) -> PatchSet:
    """Exact image of patches under the inversion, by the linear map of the R^5 lift.

    The parameters are the input's, so ``invert(P)(u, v) = invert(P(u, v))``; the weights are
    rescaled by one factor per patch only (``w00 = 1``), not brought to standard form.  The net
    rebuilt on the inverted mesh (:func:`invert_net`) is the same surface in standard form:
    ``patches.standard_form`` of this result equals its control net.
    """
    c, k = _check(centre, k)
    Q = patches.homogeneous
    w = Q[..., 3]
    with np.errstate(invalid="ignore", divide="ignore"):
        P = Q[..., :3] / w[..., None]
    S = Q[..., :3]
    corners = P[:, [0, 2, 0, 2], [0, 0, 2, 2]]  # v0, v1, v3, v2 (m, 4, 3)
    h = np.empty(w.shape)
    sq = lambda a: dot(a, a)  # noqa: E731
    h[:, 0, 0] = w[:, 0, 0] * sq(corners[:, 0])
    h[:, 2, 0] = w[:, 2, 0] * sq(corners[:, 1])
    h[:, 0, 2] = w[:, 0, 2] * sq(corners[:, 2])
    h[:, 2, 2] = w[:, 2, 2] * sq(corners[:, 3])
    # edge and centre points: h = 2 v.S - w |v|^2 with v an adjacent corner (homogeneous form,
    # valid for points at infinity too)
    for (i, j), v in (((1, 0), corners[:, 0]), ((0, 1), corners[:, 0]), ((2, 1), corners[:, 1]),
                      ((1, 2), corners[:, 2]), ((1, 1), corners[:, 0])):
        h[:, i, j] = 2 * dot(v, S[:, i, j]) - w[:, i, j] * sq(v)
    # translate by -c, invert x -> k x/|x|^2, translate by +c
    S1 = S - w[..., None] * c
    h1 = h - 2 * dot(S, np.broadcast_to(c, S.shape)) + w * sq(c)
    S2, w2 = S1, h1 / k  # (the new h = k w is not needed: the image is (S2, w2) moved back by +c)
    S3 = S2 + w2[..., None] * c
    out = np.concatenate([S3, w2[..., None]], axis=-1)
    out /= out[:, :1, :1, 3:4]  # one scale per patch: w00 = 1
    return PatchSet(out, patches.e, patches.f, patches.tol)


# ---------------------------------------------------------------------- similarities
def _similarity(matrix, translation):
    M = np.asarray(matrix, dtype=float).reshape(3, 3)
    t = np.asarray(translation, dtype=float).reshape(3)
    s = np.cbrt(np.linalg.det(M))
    if not (np.isfinite(s) and s > 0) or not np.allclose(M @ M.T, s * s * np.eye(3), atol=1e-12 * s * s):
        raise CyclidicInputError("the transformation must be a rotation times a positive uniform scale",
                                 parameter="matrix")
    return M, t, s


def transform_mesh(mesh: QuadMesh, matrix=np.eye(3), translation=(0, 0, 0)) -> QuadMesh:
    """``x -> M x + t`` with ``M`` a rotation times a positive scale."""
    M, t, _ = _similarity(matrix, translation)
    return mesh.with_vertices(mesh.vertices @ M.T + t)


def transform_net(net, matrix=np.eye(3), translation=(0, 0, 0)):
    """The net moved by a similarity (frames rotate with it, crease angles unchanged)."""
    from .net import CyclidicNet
    M, t, s = _similarity(matrix, translation)
    F = net.seed_matrix
    R = M / s
    frame = Frame(net.frame.face, net.frame.vertex, R @ F[:, 2], R @ F[:, 0])
    return CyclidicNet(transform_mesh(net.mesh, M, t), frame, net.creases, net.tol)


def _apply(obj, M, t):
    from .net import CyclidicNet
    if isinstance(obj, CyclidicNet):
        return transform_net(obj, M, t)
    if isinstance(obj, QuadMesh):
        return transform_mesh(obj, M, t)
    raise TypeError("expected a QuadMesh or a CyclidicNet")


def translate(obj, offset):
    """Translate a mesh or a net by ``offset: (3,)``."""
    return _apply(obj, np.eye(3), offset)


def rotate(obj, axis, angle: float, origin=(0.0, 0.0, 0.0)):
    """Rotate a mesh or a net by ``angle`` (radians, right-hand rule) about the line through
    ``origin`` along ``axis``."""
    a = unit(np.asarray(axis, dtype=float))
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    o = np.asarray(origin, dtype=float)
    return _apply(obj, R, o - R @ o)


def scale(obj, factor: float, origin=(0.0, 0.0, 0.0)):
    """Scale a mesh or a net uniformly by ``factor > 0`` about ``origin``."""
    if not factor > 0:
        raise CyclidicInputError("scale factor must be positive", parameter="factor")
    o = np.asarray(origin, dtype=float)
    return _apply(obj, factor * np.eye(3), o - factor * o)
