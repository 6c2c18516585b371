"""Frames of a cyclidic net and their transport from face to face.

Conventions
-----------
At corner ``k`` of a face the *corner frame* is the orthonormal, right-handed matrix
``F = [Tn | Tp | n]`` (columns): ``Tn`` is the unit tangent at ``v_k`` of the arc towards
``v_{k+1}``, ``Tp`` the tangent of the arc towards ``v_{k-1}``, ``n = Tn x Tp`` the surface
normal.  At corner 0 this is the patch frame ``(t1, t2, n0)``.

* Inside a face, moving from corner ``k`` to a neighbouring corner ``k'`` is the reflection in
  the bisector plane of the edge: ``F' = H(v_k' - v_k) F P`` (``P`` swaps the two tangents).
* Across an edge, from face X (which runs the edge ``a -> b``) to the face Y on its other side,
  at the shared vertex ``a``: ``F_Y = F_X K(phi)``, i.e. Y keeps the shared arc and takes the
  cross tangent ``-R(Tn, phi) Tp``.  ``phi = 0`` is the smooth (G1) cyclidic net; a crease
  angle ``phi`` rotates the neighbour's normal about the arc's tangent (seed ``000_*`` §4.2)::

      n_Y = R(t, phi) n_X,   t = tangent of the shared arc pointing from a towards b,

  the same rule seen from either face (``P K`` is an involution), so ``phi > 0`` is a *ridge*
  (the surface turns away from the side its normals point to) and ``phi < 0`` a valley.

Every face's corner-0 frame is ``A_f F_seed B_f`` with fixed matrices ``A_f`` (products of
reflections) and ``B_f`` (products of ``P`` and ``K``), so the frames are linear in the seed:
that is what makes the fairness energy cheap.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .errors import FrameClosureError, FrameError, MeshError
from .mesh import QuadMesh
from .tolerance import DEFAULT_TOLERANCE, Tolerance
from .values import Immutable, freeze, immutable_dataclass
from .vectors import dot, norm, reflection_matrices, unit

__all__ = ["Frame", "Transport", "SWAP", "crease_matrix", "corner_frames", "spherical_normal"]

SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def crease_matrix(phi):
    """``K(phi): (..., 3, 3)``, the right factor of a crossing (``K(0)`` is the smooth rule)."""
    phi = np.asarray(phi, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([z, o, z], -1), np.stack([-c, z, -s], -1), np.stack([-s, z, c], -1)], -2)


def spherical_normal(theta, lam):
    """``n(theta, lam) = (sin theta cos lam, sin theta sin lam, cos theta)``."""
    return np.array([np.sin(theta) * np.cos(lam), np.sin(theta) * np.sin(lam), np.cos(theta)])


@immutable_dataclass("use dataclasses.replace(frame, normal=...) or a new Frame(face, vertex, normal, tangent)")
@dataclass(frozen=True)
class Frame:
    """The one frame that, with a circular mesh, defines a cyclidic net.

    ``normal`` is the surface normal at mesh vertex ``vertex`` of face ``face``; ``tangent`` the
    unit tangent there of the arc along the edge from ``vertex`` to the vertex that follows it in
    the face's list.  Without a tangent, the chord of that edge projected onto the tangent plane
    is used (the rule of the paper's implementation).  3 degrees of freedom in all.

    >>> from cyclidic_cad import Frame
    >>> Frame(face=0, vertex=0, normal=(0, 0, 1)).normal
    (0.0, 0.0, 1.0)

    An immutable value: ``normal``/``tangent`` are tuples of floats (copied from the input),
    fields cannot be set (``dataclasses.replace`` or :meth:`CyclidicNet.with_frame
    <cyclidic_cad.net.CyclidicNet.with_frame>`), ``==`` and ``hash`` compare all four fields.
    """

    face: int
    vertex: int
    normal: tuple
    tangent: tuple | None = None

    def __post_init__(self):
        object.__setattr__(self, "normal", tuple(float(x) for x in np.asarray(self.normal, dtype=float).reshape(3)))
        if self.tangent is not None:
            object.__setattr__(self, "tangent",
                               tuple(float(x) for x in np.asarray(self.tangent, dtype=float).reshape(3)))

    @classmethod
    def from_angles(cls, face: int, vertex: int, theta: float, lam: float, psi: float = 0.0,
                    mesh: QuadMesh | None = None) -> "Frame":
        """Normal from spherical angles ``(theta, lam)``; the tangent is the default chord rule
        rotated by ``psi`` about the normal (``psi = 0``: the rule itself; needs ``mesh``)."""
        n = spherical_normal(theta, lam)
        if psi == 0.0:
            return cls(face, vertex, n)
        if mesh is None:
            raise FrameError("Frame.from_angles with psi != 0 needs the mesh", parameter="psi")
        k = _corner_of(mesh, face, vertex)
        t = _default_tangent(mesh, face, k, n)
        t = np.cos(psi) * t + np.sin(psi) * np.cross(n, t)
        return cls(face, vertex, n, t)

    def corner(self, mesh: QuadMesh) -> int:
        """Index (0..3) of ``vertex`` in the face's list."""
        return _corner_of(mesh, self.face, self.vertex)

    def matrix(self, mesh: QuadMesh, tol: Tolerance = DEFAULT_TOLERANCE) -> np.ndarray:
        """The corner frame ``[Tn | Tp | n]`` (3, 3) at ``vertex`` of ``face``; checks the input."""
        k = self.corner(mesh)
        n = np.asarray(self.normal)
        if not np.all(np.isfinite(n)) or norm(n) == 0:
            raise FrameError(f"frame normal {list(self.normal)} is not a finite non-zero vector",
                             face=self.face, vertex=self.vertex, parameter="normal")
        n = n / norm(n)
        if self.tangent is None:
            t = _default_tangent(mesh, self.face, k, n)
        else:
            t = np.asarray(self.tangent)
            if not np.all(np.isfinite(t)) or norm(t) == 0:
                raise FrameError(f"frame tangent {list(self.tangent)} is not a finite non-zero vector",
                                 face=self.face, vertex=self.vertex, parameter="tangent")
            t = t / norm(t)
            if abs(dot(t, n)) > tol.frame ** 0.5:
                raise FrameError(f"frame tangent is not perpendicular to the normal (cos = {dot(t, n):.3g})",
                                 face=self.face, vertex=self.vertex, parameter="tangent")
            t = unit(t - dot(t, n) * n)
        return np.stack([t, np.cross(n, t), n], axis=1)


def _corner_of(mesh: QuadMesh, face: int, vertex: int) -> int:
    if not 0 <= int(face) < mesh.n_faces:
        raise FrameError(f"frame face {face} is not a face of the mesh (0..{mesh.n_faces - 1})",
                         face=None, parameter="frame.face")
    ks = np.nonzero(mesh.faces[face] == int(vertex))[0]
    if not ks.size:
        raise FrameError(f"frame vertex {vertex} is not a corner of face {face} {mesh.faces[face].tolist()}",
                         face=face, vertex=vertex, parameter="frame.vertex")
    return int(ks[0])


def _default_tangent(mesh: QuadMesh, face: int, k: int, n) -> np.ndarray:
    q = mesh.quads[face]
    c = q[(k + 1) % 4] - q[k]
    t = c - dot(c, n) * n
    if norm(t) <= 1e-12 * norm(c):
        raise FrameError(f"the frame normal is parallel to edge {mesh.faces[face][k]}-{mesh.faces[face][(k + 1) % 4]}:"
                         " give a tangent", face=face, parameter="frame.normal")
    return unit(t)


def _corner_left(quads, k):
    """Left factor ``L_k: (..., m, 3, 3)`` with ``F_k = L_k F_0 P^k`` for corner ``k`` (0..3) of
    every face of ``quads: (..., m, 4, 3)`` (``k: (m,)`` int; leading axes: a batch of vertex
    positions, as the openings' Jacobians evaluate them): ``H(v1 - v0)`` for corner 1,
    ``H(v2 - v1) H(v1 - v0)`` for corner 2, ``H(v3 - v0)`` for corner 3, the identity for 0."""
    q = np.asarray(quads, dtype=float)
    m = q.shape[-3]
    k = np.broadcast_to(np.asarray(k), (m,))
    far = np.where(k == 3, 3, 1)                                   # the first reflection's edge 0 -> far
    L = reflection_matrices(unit(q[..., np.arange(m), far, :] - q[..., 0, :]))
    two = k == 2
    if two.any():
        L[..., two, :, :] = reflection_matrices(unit(q[..., two, 2, :] - q[..., two, 1, :])) @ L[..., two, :, :]
    zero = k == 0
    if zero.any():
        L[..., zero, :, :] = np.eye(3)
    return L


def _parity(k):
    return np.where((np.asarray(k) % 2) == 1, 1, 0)


def corner_frames(quads, F0):
    """All four corner frames ``(..., m, 4, 3, 3)`` of faces ``quads: (..., m, 4, 3)`` from their
    corner-0 frames ``F0: (..., m, 3, 3)``."""
    quads = np.asarray(quads, dtype=float)
    m = quads.shape[-3]
    out = np.empty(quads.shape[:-2] + (4, 3, 3))
    for k in range(4):
        L = _corner_left(quads, np.full(m, k))
        Fk = L @ F0
        out[..., k, :, :] = Fk @ SWAP if k % 2 else Fk
    return out


class Transport(Immutable):
    """How the seed frame reaches every face: ``F0[f] = A[f] @ F_seed @ B[f]``.

    Built by breadth-first search over the faces from the seed face; crossing edges carry their
    crease angles.  :meth:`closure_errors` compares, on every interior edge, the frame carried
    across it with the frame the face already has: all zero for a consistent net.

    Immutable once built (read-only ``A``, ``B``, ``depth``, ``tree_edge``, ``edge_angles``; no
    attribute can be set): a net's transport cannot drift from its mesh and creases.
    """

    _changed_copy = "build a new Transport (or a new CyclidicNet)"

    def __init__(self, mesh: QuadMesh, seed_face: int, seed_corner: int, edge_angles: np.ndarray):
        seed_face = int(seed_face)
        edge_angles = np.array(edge_angles, dtype=float)  # (e,), a copy
        self._set(mesh=mesh, seed_face=seed_face, edge_angles=freeze(edge_angles))
        m = mesh.n_faces
        q = mesh.quads
        ef = mesh.edge_faces
        inner = mesh.interior_edges
        g = coo_matrix((np.ones(2 * len(inner)), (np.r_[ef[inner, 0], ef[inner, 1]], np.r_[ef[inner, 1], ef[inner, 0]])),
                       shape=(m, m)).tocsr()
        ncomp, labels = connected_components(g, directed=False)
        if ncomp > 1:
            other = int(np.nonzero(labels != labels[seed_face])[0][0])
            raise MeshError(f"the mesh falls apart into {ncomp} pieces (face {other} is not connected to face "
                            f"{seed_face} through edges): one frame cannot define the net", face=other)
        order, pred = breadth_first_order(g, self.seed_face, directed=False, return_predecessors=True)
        depth = np.zeros(m, dtype=np.int64)
        for fi in order[1:]:
            depth[fi] = depth[pred[fi]] + 1
        A = np.empty((m, 3, 3))
        B = np.empty((m, 3, 3))
        # seed: corner-0 frame of the seed face from the seed corner's frame
        k0 = int(seed_corner)
        Lk = _corner_left(q[[seed_face]], np.array([k0]))[0]
        A[seed_face] = Lk.T
        B[seed_face] = SWAP if k0 % 2 else np.eye(3)
        adj = mesh.face_adjacency
        fe = mesh.face_edges
        tree_edge = np.full(m, -1, dtype=np.int64)
        for level in range(1, int(depth.max()) + 1 if m > 1 else 1):
            Y = np.nonzero(depth == level)[0]
            X = pred[Y]
            s = np.argmax(adj[X] == Y[:, None], axis=1)
            A[Y], B[Y] = self._cross(X, s, A[X], B[X])
            tree_edge[Y] = fe[X, s]
        self._set(A=freeze(A), B=freeze(B), depth=freeze(depth), tree_edge=freeze(tree_edge))

    def _cross(self, X, s, AX, BX):
        """Carry the corner-0 factors of faces ``X`` across their sides ``s`` to the faces on the
        other side; returns those faces' ``(A, B)``."""
        mesh = self.mesh
        q = mesh.quads
        Y = mesh.face_adjacency[X, s]
        a = mesh.faces[X, s]
        r = np.argmax(mesh.faces[Y] == a[:, None], axis=1)
        Ls = _corner_left(q[X], s)
        Lr = _corner_left(q[Y], r)
        phi = self.edge_angles[mesh.face_edges[X, s]]
        K = crease_matrix(phi)
        Ps = np.where(_parity(s)[:, None, None] == 1, SWAP, np.eye(3))
        Pr = np.where(_parity(r)[:, None, None] == 1, SWAP, np.eye(3))
        AY = np.transpose(Lr, (0, 2, 1)) @ Ls @ AX
        BY = BX @ Ps @ K @ Pr
        return AY, BY

    def frames(self, seed_matrix) -> np.ndarray:
        """Corner-0 frames ``(m, 3, 3)`` for a seed corner frame ``(3, 3)``."""
        return self.A @ np.asarray(seed_matrix, dtype=float) @ self.B

    def closure_errors(self, seed_matrix) -> tuple[np.ndarray, np.ndarray]:
        """For every interior edge: ``(edge indices (k,), error (k,))``, the infinity norm of the
        difference between the frame carried across the edge and the one the face has."""
        mesh = self.mesh
        F = self.frames(seed_matrix)
        inner = mesh.interior_edges
        if not len(inner):
            return inner, np.zeros(0)
        X = mesh.edge_faces[inner, 0]
        s = mesh.edge_sides[inner, 0]
        Y = mesh.face_adjacency[X, s]
        AY, BY = self._cross(X, s, self.A[X], self.B[X])
        carried = AY @ np.asarray(seed_matrix) @ BY
        err = np.abs(carried - F[Y]).reshape(len(inner), -1).max(axis=1)
        return inner, err

    def check_closure(self, seed_matrix, tol: Tolerance = DEFAULT_TOLERANCE):
        """Raise :class:`FrameClosureError` naming the worst edge where the net does not close."""
        inner, err = self.closure_errors(seed_matrix)
        bad = err > tol.frame
        if np.any(bad):
            w = int(np.argmax(err))
            e = self.mesh.edges[inner[w]]
            raise FrameClosureError(
                f"the frame carried around a loop of faces does not come back to itself at edge {e[0]}-{e[1]} "
                f"(mismatch {err[w]:.3g} > {tol.frame:.3g}, {int(bad.sum())} edges); the mesh is not circular "
                "there, the creases are inconsistent, or the seed frame does not fit the closed mesh",
                edge=tuple(e))
        return float(err.max()) if err.size else 0.0
