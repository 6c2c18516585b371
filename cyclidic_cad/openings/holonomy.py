"""The frame carried around an opening must come back to itself (holonomy).

With the star of an irregular vertex removed, the net lives on a mesh with a hole.  On a circular
mesh the transport of the frame is path-independent on simply connected pieces, but around the
hole it is not automatic: carrying the corner-0 frame ``F`` of the first ring face around the
chain of ring faces (:class:`~cyclidic_cad.openings.topology.Opening`) with the net's own rule
(:class:`cyclidic_cad.frames.Transport`: reflections in the edge bisector planes inside a face,
``K(phi)`` and tangent swaps across an edge) gives ``A F B``, where

* ``A: (3, 3)`` is a product of reflections: it depends on the vertex positions,
* ``B: (3, 3)`` is a signed permutation fixed by the combinatorics (for the star of a valence-3
  or valence-5 vertex, a quarter turn about the normal: that is why a net around such a vertex
  comes back turned by exactly 90 degrees).

The net closes around the opening iff ``A F B = F``.  With the first ring face's frame given by
the net's transport from its seed, ``F = A_p F_seed B_p`` along a path of faces from the seed,
the residual ``A F B - F`` (9 entries, 3 independent: both sides are rotations) is a function of
the positions of the ring's and the path's vertices: :class:`HolonomyConstraint` adds it to
:func:`cyclidic_cad.optimize.optimize` (``extra=``), with a central-difference Jacobian over those
vertices only.

Everything is computed with the same building blocks as :class:`~cyclidic_cad.frames.Transport`
(``_corner_left``, ``crease_matrix``, ``SWAP``), crossing by crossing as ``Transport._cross``
does, so a residual of 0 here is what :class:`~cyclidic_cad.CyclidicNet` accepts.

>>> import numpy as np
>>> c, s = np.cos(0.3), np.sin(0.3)
>>> angle, axis = rotation_angle_axis(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]))
>>> round(angle, 12), (axis.round(12) + 0.0).tolist()
(0.3, [0.0, 0.0, 1.0])
"""
from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import breadth_first_order
from scipy.sparse import coo_matrix

from ..frames import SWAP, _corner_left, _parity, crease_matrix
from ..mesh import QuadMesh

__all__ = ["Crossings", "seed_path", "HolonomyConstraint", "loop_factors", "rotation_angle_axis",
           "batched_central_difference_jacobian", "path_split_jacobian"]


class Crossings:
    """A fixed sequence of face-to-face crossings ``(faces (k,), sides (k,))`` of a mesh: face
    ``faces[j]`` is left through its side ``sides[j]``.  :meth:`factors` returns the ``(A, B)``
    with ``F_last = A F_first B`` for the corner-0 frames, for any vertex positions."""

    def __init__(self, mesh: QuadMesh, faces, sides, edge_angles=None):
        self.faces = np.asarray(faces, dtype=np.int64).reshape(-1)
        self.sides = np.asarray(sides, dtype=np.int64).reshape(-1)
        k = len(self.faces)
        self.face_vertices = mesh.faces[self.faces]                      # (k, 4)
        nxt = mesh.face_adjacency[self.faces, self.sides]
        if np.any(nxt < 0):
            j = int(np.nonzero(nxt < 0)[0][0])
            raise ValueError(f"side {self.sides[j]} of face {self.faces[j]} is a boundary side")
        self.next_faces = nxt
        self.next_vertices = mesh.faces[nxt]
        a = self.face_vertices[np.arange(k), self.sides]
        self.r = np.argmax(self.next_vertices == a[:, None], axis=1)
        phi = np.zeros(k) if edge_angles is None else np.asarray(edge_angles)[mesh.face_edges[self.faces, self.sides]]
        K = crease_matrix(phi)
        Ps = np.where(_parity(self.sides)[:, None, None] == 1, SWAP, np.eye(3))
        Pr = np.where(_parity(self.r)[:, None, None] == 1, SWAP, np.eye(3))
        self.Ps, self.K, self.Pr = Ps, K, Pr
        B = np.eye(3)
        for j in range(k):
            B = B @ Ps[j] @ K[j] @ Pr[j]
        self.B = B
        self.vertices = np.unique(np.concatenate([self.face_vertices.reshape(-1), self.next_vertices.reshape(-1)])) \
            if k else np.zeros(0, dtype=np.int64)

    def A(self, X) -> np.ndarray:
        """``(..., 3, 3)``: the position-dependent factor for vertex positions ``X: (..., n, 3)``
        (leading axes: a batch of positions)."""
        X = np.asarray(X, dtype=float)
        A = np.broadcast_to(np.eye(3), X.shape[:-2] + (3, 3)).copy()
        if not len(self.faces):
            return A
        Ls = _corner_left(X[..., self.face_vertices, :], self.sides)          # (..., k, 3, 3)
        LrT = np.swapaxes(_corner_left(X[..., self.next_vertices, :], self.r), -1, -2)
        for j in range(len(self.faces)):
            A = LrT[..., j, :, :] @ (Ls[..., j, :, :] @ A)
        return A

    def factors(self, X):
        return self.A(X), self.B

    def chain_frames(self, X, F) -> np.ndarray:
        """``(..., k, 3, 3)``: corner-0 frames of ``faces[0..k-1]`` when the first has ``F: (..., 3,
        3)``, for positions ``X: (..., n, 3)``."""
        X = np.asarray(X, dtype=float)
        k = len(self.faces)
        out = np.empty(np.broadcast_shapes(X.shape[:-2], np.shape(F)[:-2]) + (k, 3, 3))
        if not k:
            return out
        Ls = _corner_left(X[..., self.face_vertices, :], self.sides)
        LrT = np.swapaxes(_corner_left(X[..., self.next_vertices, :], self.r), -1, -2)
        right = self.Ps @ self.K @ self.Pr                                      # (k, 3, 3)
        out[..., 0, :, :] = F
        for j in range(k - 1):
            out[..., j + 1, :, :] = LrT[..., j, :, :] @ Ls[..., j, :, :] @ out[..., j, :, :] @ right[j]
        return out

    def local(self, vertices) -> "Crossings":
        """The same crossings with their vertex indices into the sorted ``vertices: (p,)`` instead
        of the mesh's (every vertex of the crossings must be among them)."""
        c = object.__new__(Crossings)
        c.__dict__.update(self.__dict__)
        c.face_vertices = np.searchsorted(vertices, self.face_vertices)
        c.next_vertices = np.searchsorted(vertices, self.next_vertices)
        c.vertices = np.searchsorted(vertices, self.vertices)
        return c


def loop_factors(mesh: QuadMesh, opening, X=None, edge_angles=None):
    """``(A, B)`` of the opening's ring chain: carrying the corner-0 frame ``F`` of
    ``opening.ring_faces[0]`` once around gives ``A F B``."""
    c = Crossings(mesh, opening.ring_faces, opening.ring_sides, edge_angles)
    return c.A(mesh.vertices if X is None else X), c.B


def seed_path(mesh: QuadMesh, seed_face: int, target_face: int):
    """Shortest chain of crossings ``(faces, sides)`` from ``seed_face`` to ``target_face``."""
    m = mesh.n_faces
    ef = mesh.edge_faces
    inner = mesh.interior_edges
    g = coo_matrix((np.ones(2 * len(inner)), (np.r_[ef[inner, 0], ef[inner, 1]], np.r_[ef[inner, 1], ef[inner, 0]])),
                   shape=(m, m)).tocsr()
    _, pred = breadth_first_order(g, int(seed_face), directed=False, return_predecessors=True)
    path = [int(target_face)]
    while path[-1] != seed_face:
        p = int(pred[path[-1]])
        if p < 0:
            raise ValueError(f"face {target_face} is not connected to face {seed_face}")
        path.append(p)
    path = path[::-1]
    adj = mesh.face_adjacency
    sides = [int(np.nonzero(adj[f] == g_)[0][0]) for f, g_ in zip(path[:-1], path[1:])]
    return np.array(path[:-1], dtype=np.int64), np.array(sides, dtype=np.int64)


def rotation_angle_axis(R) -> tuple[float, np.ndarray]:
    """Angle (radians, in [0, pi]) and unit axis of a rotation ``R: (3, 3)``."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.linalg.norm(w) / 2.0
    c = (np.trace(R) - 1.0) / 2.0
    ang = float(np.arctan2(s, c))
    if s > 1e-8:
        return ang, w / (2.0 * s)
    # angle near 0 or pi: axis from the symmetric part
    M = (R + R.T) / 2.0 - c * np.eye(3)
    i = int(np.argmax(np.abs(np.diag(M))))
    ax = M[:, i] / np.linalg.norm(M[:, i]) if np.linalg.norm(M[:, i]) > 0 else np.array([0.0, 0.0, 1.0])
    return ang, ax


class HolonomyConstraint:
    """Closure of the frame around one opening, as residual rows for
    :func:`cyclidic_cad.optimize.optimize` (``extra=[...]``).

    ``value(X) = (A_loop F B_loop - F).ravel()`` (9 rows) with ``F = A_path F_seed B_path``, the
    corner-0 frame of the ring's first face carried from the seed frame ``F_seed: (3, 3)`` (the
    corner-0 frame of ``seed_face``) along the shortest path of faces.  Dimensionless, invariant
    under the optimiser's normalisation (translation and scaling).

    Parameters
    ----------
    mesh: the opened mesh (its topology; positions come in as ``X: (n, 3)``).
    opening: an :class:`~cyclidic_cad.openings.topology.Opening` of that mesh.
    seed_face: face of the net's seed frame; ``seed_matrix: (3, 3)`` its corner-0 frame.
    target: convergence target on ``max |value|``.
    step: central-difference step in the optimiser's units (mean edge = 1).
    """

    rows = 9

    def __init__(self, mesh: QuadMesh, opening, seed_face: int, seed_matrix, target: float = 1e-10,
                 step: float = 1e-6, edge_angles=None):
        self.opening = opening
        self.name = f"holonomy around vertex {int(opening.centres[0])}"
        self.loop = Crossings(mesh, opening.ring_faces, opening.ring_sides, edge_angles)
        pf, ps = seed_path(mesh, seed_face, int(opening.ring_faces[0]))
        self.path = Crossings(mesh, pf, ps, edge_angles)
        self.seed_face = int(seed_face)
        self.seed = np.asarray(seed_matrix, dtype=float)
        self.target = float(target)
        self.step = float(step)
        self.vertices = np.union1d(self.loop.vertices, self.path.vertices)
        if not len(pf):
            self.vertices = np.union1d(self.vertices, mesh.faces[self.seed_face])
        self.loop_l, self.path_l = self.loop.local(self.vertices), self.path.local(self.vertices)
        self.own, self.path_vertices = self.loop_l.vertices, self.path_l.vertices

    def frame(self, X) -> np.ndarray:
        """``(3, 3)``: corner-0 frame of the ring's first face for positions ``X: (n, 3)``."""
        return self.frame_of(np.asarray(X, dtype=float)[self.vertices])

    def frame_of(self, Xl) -> np.ndarray:
        """``(..., 3, 3)``: :meth:`frame` from the positions ``Xl: (..., p, 3)`` of :attr:`vertices`."""
        return self.path_l.A(Xl) @ self.seed @ self.path_l.B

    def rows_of(self, Xl, F) -> np.ndarray:
        """``(..., 9)``: ``A_loop F B_loop - F`` for the ring's first frame ``F: (..., 3, 3)``."""
        R = self.loop_l.A(Xl) @ F @ self.loop_l.B - F
        return R.reshape(R.shape[:-2] + (9,))

    def values(self, Xl) -> np.ndarray:
        """``(..., 9)``: ``A_loop F B_loop - F`` for the positions ``Xl: (..., p, 3)`` of
        :attr:`vertices` (leading axes: a batch)."""
        return self.rows_of(Xl, self.frame_of(Xl))

    def value(self, X) -> np.ndarray:
        """``(9,)``: ``A_loop F B_loop - F`` for positions ``X: (n, 3)``."""
        return self.values(np.asarray(X, dtype=float)[self.vertices])

    def jacobian(self, X, movable=None):
        """``(r (9,), rows, cols, vals)``: residual and central-difference derivatives with respect
        to the coordinates (column ``3 v + i``) of the ring's and path's vertices (``movable: (n,)
        bool`` restricts them), in batches, the path's vertices through the frame it carries
        (:func:`path_split_jacobian`)."""
        return path_split_jacobian(self.rows_of, self.frame_of, X, self.vertices, self.own, self.path_vertices,
                                   self.step, movable)

    def residual(self, X) -> float:
        """``max |value(X)|``."""
        return float(np.abs(self.value(X)).max())


#: perturbed positions evaluated per call of a batched constraint
BATCH = 256


def batched_central_difference_jacobian(values, X, vertices, step: float, movable=None, batch: int = BATCH):
    """``(r (k,), rows, cols, vals)``: rows ``values`` and their central differences
    ``(value(X + h e) - value(X - h e)) / 2h`` for every coordinate (column ``3 v + i``) of
    ``vertices`` (restricted to ``movable: (n,) bool``) — the form
    :func:`cyclidic_cad.optimize.optimize` takes for its ``extra`` constraints — with all the
    perturbed positions evaluated together: ``values(Xl: (B, p, 3)) -> (B, k)`` takes the positions of ``vertices: (p,)`` only,
    ``batch`` of them per call.  The per-vertex loop made one Python-level evaluation per
    coordinate and sign (80 % of an openings build's time, issue 25)."""
    X = np.asarray(X, dtype=float)
    vertices = np.asarray(vertices, dtype=np.int64)
    Xl = X[vertices]
    r = values(Xl)
    sel = np.arange(len(vertices)) if movable is None else np.nonzero(movable[vertices])[0]
    local = (3 * sel[:, None] + np.arange(3)).reshape(-1)
    k = len(r)
    if not len(local):
        return r, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    d = np.empty((len(local), k))
    for a in range(0, len(local), batch):
        c = local[a:a + batch]
        b = len(c)
        v = values(_perturbed(Xl, c, step))
        d[a:a + b] = (v[:b] - v[b:]) / (2 * step)
    cols = (3 * vertices[sel][:, None] + np.arange(3)).reshape(-1)
    return r, np.tile(np.arange(k), len(cols)), np.repeat(cols, k), d.reshape(-1)


def _perturbed(Xl, local, step):
    """``(2b, p, 3)``: ``Xl`` with each coordinate of ``local: (b,)`` (flat indices) moved by
    ``+step`` (first ``b``) and ``-step`` (last ``b``)."""
    b = len(local)
    Xb = np.broadcast_to(Xl, (2 * b,) + Xl.shape).copy()
    flat = Xb.reshape(2 * b, -1)
    x0 = Xl.reshape(-1)[local]
    flat[np.arange(b), local] = x0 + step
    flat[b + np.arange(b), local] = x0 - step
    return Xb


def path_split_jacobian(rows_of, frame_of, X, vertices, own, path, step: float, movable=None,
                        batch: int = BATCH):
    """The Jacobian of rows that see the positions in two ways: ``rows_of(Xl, F) -> (..., k)``
    reads the positions ``Xl: (..., p, 3)`` of ``vertices: (p,)`` at the local indices ``own`` and a
    frame ``F = frame_of(Xl): (..., 3, 3)`` carried from the seed along a path of faces, which reads
    only the local indices ``path``.  By the chain rule

        d rows / dx = (d rows / dx at fixed F) + sum_e (d rows / d F_e) (d F_e / dx),

    each factor by central differences of step ``step``, in batches: the expensive rows are
    differenced over ``own`` and the nine entries of ``F`` only, the path's frame (a product of
    reflections) over ``path``.  Returns ``(r, rows, cols, vals)`` as
    :func:`batched_central_difference_jacobian` does."""
    X = np.asarray(X, dtype=float)
    vertices = np.asarray(vertices, dtype=np.int64)
    Xl = X[vertices]
    F0 = frame_of(Xl)
    r = rows_of(Xl, F0)
    k = len(r)
    keep = np.ones(len(vertices), bool) if movable is None else np.asarray(movable)[vertices]
    own = np.asarray(own, dtype=np.int64)[keep[own]]
    path = np.asarray(path, dtype=np.int64)[keep[path]]
    cols = np.union1d(own, path)
    J = np.zeros((len(cols), 3, k))                          # per local vertex and coordinate
    coords = (3 * own[:, None] + np.arange(3)).reshape(-1)
    for a in range(0, len(coords), batch):                    # at fixed F
        c = coords[a:a + batch]
        v = rows_of(_perturbed(Xl, c, step), F0)
        np.add.at(J, (np.searchsorted(cols, c // 3), c % 3), (v[:len(c)] - v[len(c):]) / (2 * step))
    if len(path):
        E = np.eye(9).reshape(9, 3, 3) * step
        Fb = np.concatenate([F0 + E, F0 - E])                  # (18, 3, 3)
        v = rows_of(np.broadcast_to(Xl, (18,) + Xl.shape), Fb)
        dgdF = (v[:9] - v[9:]) / (2 * step)                    # (9, k)
        pc = (3 * path[:, None] + np.arange(3)).reshape(-1)
        for a in range(0, len(pc), batch):                      # the path's frame
            c = pc[a:a + batch]
            Fp = frame_of(_perturbed(Xl, c, step))
            dF = ((Fp[:len(c)] - Fp[len(c):]) / (2 * step)).reshape(len(c), 9)
            np.add.at(J, (np.searchsorted(cols, c // 3), c % 3), dF @ dgdF)
    gcols = (3 * vertices[cols][:, None] + np.arange(3)).reshape(-1)
    if not len(gcols):
        return r, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return r, np.tile(np.arange(k), len(gcols)), np.repeat(gcols, k), J.reshape(-1)
