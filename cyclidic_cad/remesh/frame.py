"""The net's frame chosen from the input surface.

Every corner frame of a cyclidic net is ``C F D`` with the seed frame ``F`` and fixed orthogonal
matrices ``C`` (reflections of the transport) and ``D`` (tangent swaps and crease turns)
(:class:`cyclidic_cad.frames.Transport`).  Asking every corner frame to match the input
surface's frame there, ``G = [t | n x t | n]`` (``t`` the input's principal direction along the
corner's first edge, ``n`` its normal), is an orthogonal Procrustes problem over the 3 degrees of
freedom of ``F``:

    minimise  sum |C F D - G|^2   <=>   maximise  tr(F^T sum C^T G D^T),

solved exactly by the SVD of ``sum C^T G D^T`` — no iteration, no local minimum.

The frame fitted to a torus's exact normals and principal directions gives the net of the torus:

>>> import numpy as np
>>> from cyclidic_cad import CyclidicNet, primitives
>>> mesh = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(0.2, 1.4))
>>> P = mesh.vertices
>>> rho = np.hypot(P[:, 0], P[:, 1])
>>> n = P - 3 * np.stack([P[:, 0] / rho, P[:, 1] / rho, 0 * rho], 1)          # unit: r = 1
>>> t_u = np.stack([-P[:, 1] / rho, P[:, 0] / rho, 0 * rho], 1)
>>> frame, rms = fit_frame(mesh, target_corner_frames(mesh, n, np.stack([t_u, np.cross(n, t_u)], 1)))
>>> X = CyclidicNet(mesh, frame).patches.evaluate([0.3, 0.7], [0.4]).reshape(-1, 3)
>>> bool(rms < 1e-6), bool(np.abs(np.hypot(np.hypot(X[:, 0], X[:, 1]) - 3, X[:, 2]) - 1).max() < 1e-12)
(True, True)
"""
from __future__ import annotations

import numpy as np

from ..frames import SWAP, Frame, Transport, corner_frames
from ..mesh import QuadMesh

__all__ = ["fit_frame", "target_corner_frames"]


def target_corner_frames(mesh: QuadMesh, normals, directions) -> np.ndarray:
    """``(m, 4, 3, 3)`` corner frames ``[t | n x t | n]`` of the input surface.

    ``normals: (n, 3)`` unit normals at the vertices; ``directions: (n, k, 3)`` candidate unit
    tangent directions per vertex (e.g. the two principal directions): at each corner ``t`` is
    the candidate best aligned with the edge to the next corner (signed towards it), projected
    on the tangent plane."""
    q = mesh.quads
    f = mesh.faces
    n = normals[f]                                     # (m, 4, 3)
    e = np.roll(q, -1, axis=1) - q                     # towards corner k+1
    D = directions[f]                                  # (m, 4, k, 3)
    c = np.einsum("mkdi,mki->mkd", D, e)
    best = np.argmax(np.abs(c), axis=2)
    t = np.take_along_axis(D, best[..., None, None], axis=2)[:, :, 0]
    t = t * np.sign(np.take_along_axis(c, best[..., None], axis=2))
    t = t - np.einsum("mki,mki->mk", t, n)[..., None] * n
    t = t / np.linalg.norm(t, axis=2, keepdims=True)
    return np.stack([t, np.cross(n, t), n], axis=-1)


def fit_frame(mesh: QuadMesh, targets, face: int = 0, corner: int = 0, edge_angles=None,
              weights=None) -> tuple[Frame, float]:
    """The seed frame at ``corner`` of ``face`` whose transported corner frames best match
    ``targets: (m, 4, 3, 3)`` (least squares over all corners, ``weights: (m, 4)`` optional).
    Returns ``(frame, rms)``: the :class:`~cyclidic_cad.frames.Frame` and the root-mean-square
    angle (radians) between the transported and the target normals."""
    m = mesh.n_faces
    ea = np.zeros(mesh.n_edges) if edge_angles is None else np.asarray(edge_angles, dtype=float)
    tr = Transport(mesh, face, corner, ea)
    CA = corner_frames(mesh.quads, tr.A)              # L_k A_f S_k
    odd = (np.arange(4) % 2 == 1)
    S = np.where(odd[:, None, None], SWAP, np.eye(3))  # (4, 3, 3)
    C = CA @ S[None]                                   # L_k A_f
    Dm = tr.B[:, None] @ S[None]                       # B_f S_k   (m, 4, 3, 3)
    w = np.ones((m, 4)) if weights is None else np.asarray(weights, dtype=float)
    M = np.einsum("mk,mkji,mkjl,mkpl->ip", w, C, targets, Dm)   # sum C^T G D^T
    U, _, Vt = np.linalg.svd(M)
    F = U @ Vt
    if np.linalg.det(F) < 0:
        U[:, -1] *= -1
        F = U @ Vt
    got = (C @ F[None, None] @ Dm)[..., 2]
    ang = np.arccos(np.clip(np.einsum("mki,mki->mk", got, targets[..., 2]), -1, 1))
    v = int(mesh.faces[face, corner])
    return Frame(face=face, vertex=v, normal=F[:, 2], tangent=F[:, 0]), float(np.sqrt(np.mean(ang ** 2)))
