"""Closed strips around openings: the panel parameters carried once around must come back.

A panel layout (:mod:`cyclidic_cad.fabrication.layout`) cuts each patch along curvature lines
with one panel count per *strip* (a row of faces crossed through opposite sides) and carries the
iso-line parameters face to face with the exact Möbius reparametrisation of each shared arc
(:meth:`~cyclidic_cad.patches.PatchSet.shared_edge_ratio`).  On a strip that closes on itself
the composition of these maps is ``t -> R t / ((1 - t) + R t)``; unless ``R = 1`` only one panel
across the strip is watertight.  A disk-like mesh has no closed strip, but an opened mesh
(a disk with holes, or an annulus) can: on the cube-sphere dome, the row of faces along the
bottom goes round all four openings.  Nothing in the frame closure makes ``R = 1``.

:class:`StripClosureConstraint` adds it to the circular optimisation (``optimize(extra=...)``):
one row per closed strip, ``t_back(1/2) - 1/2`` for the parameter ``1/2`` carried once round
with the patches computed from the frame carried from the seed, exactly as the net and the
layout do.

A whole torus grid of 6 x 4 faces has 4 closed strips around the axis and 6 around the tube; a
tube piece closed only around the axis has 4:

>>> from cyclidic_cad import primitives
>>> len(closed_strips(primitives.torus(R=3, r=1, nu=6, nv=4)))
10
>>> len(closed_strips(primitives.torus(R=3, r=1, nu=6, nv=4, v_range=(0, 1))))
4
"""
from __future__ import annotations

import numpy as np

from ..mesh import QuadMesh
from ..patches import cyclide_control_nets
from .caps import CapConstraint
from .holonomy import Crossings, seed_path

__all__ = ["closed_strips", "StripClosureConstraint", "strip_parameter_closure"]


def closed_strips(mesh: QuadMesh) -> list:
    """Every closed strip of ``mesh`` as ``(faces (k,), sides (k,))``: face ``faces[j]`` is left
    through its side ``sides[j]`` into ``faces[(j + 1) % k]``, which is left through the opposite
    side.  A strip is closed when it never reaches a boundary edge."""
    fe, ef, es = mesh.face_edges, mesh.edge_faces, mesh.edge_sides
    seen = np.zeros((mesh.n_faces, 2), dtype=bool)
    out = []
    for f0 in range(mesh.n_faces):
        for d in (0, 1):
            if seen[f0, d]:
                continue
            faces, sides = [], []
            f, leave, closed = f0, d, False
            while True:
                seen[f, leave % 2] = True
                faces.append(f)
                sides.append(leave)
                e = fe[f, leave]
                own = ef[e, 0] == f and es[e, 0] == leave
                g, gs = (int(ef[e, 1]), int(es[e, 1])) if own else (int(ef[e, 0]), int(es[e, 0]))
                if g < 0:
                    break
                if g == f0 and gs % 2 == d:
                    closed = (gs + 2) % 4 == d      # back at the start, leaving the same way
                    break
                if seen[g, gs % 2]:
                    break
                f, leave = g, (gs + 2) % 4
            if closed:
                out.append((np.array(faces, dtype=np.int64), np.array(sides, dtype=np.int64)))
            else:                                   # mark the rest of an open strip, both ways
                f, leave = f0, (d + 2) % 4
                while True:
                    e = fe[f, leave]
                    own = ef[e, 0] == f and es[e, 0] == leave
                    g, gs = (int(ef[e, 1]), int(es[e, 1])) if own else (int(ef[e, 0]), int(es[e, 0]))
                    if g < 0 or seen[g, gs % 2]:
                        break
                    seen[g, gs % 2] = True
                    f, leave = g, (gs + 2) % 4
    return out


def _side_weights(Q):
    """``(..., k, 4, 3)`` homogeneous weights of each side of ``Q: (..., k, 3, 3, 4)`` (corner s ->
    s+1)."""
    w = Q[..., 3]
    return np.stack([w[..., :, 0], w[..., 2, :], w[..., ::-1, 2], w[..., 0, ::-1]], axis=-2)


def strip_parameter_closure(quads, t1, t2, sides, next_sides, t: float = 0.5):
    """The parameter ``t`` on the first face's strip direction carried once round a closed strip,
    minus ``t``.  ``quads: (k, 4, 3)``, ``t1, t2: (k, 3)`` the corner-0 tangents of the strip's
    faces; ``sides: (k,)`` the side each face is left through, ``next_sides: (k,)`` the side of
    the next face on the same edge.  Same rule as the panel layout.  Leading axes (a batch of
    positions: ``quads: (..., k, 4, 3)``) give ``(...)`` closures; no leading axis, a float."""
    Q, _, _ = cyclide_control_nets(quads, t1, t2)
    ew = _side_weights(Q)
    k = len(sides)
    lead = np.shape(quads)[:-3]
    p = np.broadcast_to(np.array([0.0, t, 1.0]), lead + (3,))
    s0 = int(sides[0])
    P = p if s0 in (0, 1) else 1.0 - p[..., ::-1]            # in face 0's direction
    for j in range(k):
        side, gs = int(sides[j]), int(next_sides[j])
        x = P if side in (0, 1) else 1.0 - P[..., ::-1]     # along the side left through
        wx, wy = ew[..., j, side, :], ew[..., (j + 1) % k, gs, :][..., ::-1]
        rho = np.sqrt((wy[..., 2] / wy[..., 0]) / (wx[..., 2] / wx[..., 0]))[..., None]
        tau = x / (x + rho * (1.0 - x))
        tg = (1.0 - tau)[..., ::-1]
        P = tg if gs in (0, 1) else 1.0 - tg[..., ::-1]
    back = P if s0 in (0, 1) else 1.0 - P[..., ::-1]
    out = back[..., 1] - t
    return float(out) if not lead else out


class StripClosureConstraint:
    """One closed strip's parameter closure as a row for :func:`cyclidic_cad.optimize.optimize`
    (``extra=``): :func:`strip_parameter_closure` with the strip faces' frames carried from the
    seed frame ``seed_matrix: (3, 3)`` at corner 0 of ``seed_face`` (dimensionless)."""

    rows = 1

    def __init__(self, mesh: QuadMesh, faces, sides, seed_face: int, seed_matrix, target: float = 1e-11,
                 step: float = 1e-6, edge_angles=None):
        self.faces = np.asarray(faces, dtype=np.int64)
        self.sides = np.asarray(sides, dtype=np.int64)
        self.name = f"closed strip through faces {self.faces[:4].tolist()}{'...' if len(self.faces) > 4 else ''}"
        self.strip = Crossings(mesh, self.faces, self.sides, edge_angles)
        self.next_sides = (self.strip.r - 1) % 4
        pf, ps = seed_path(mesh, seed_face, int(self.faces[0]))
        self.path = Crossings(mesh, pf, ps, edge_angles)
        self.seed = np.asarray(seed_matrix, dtype=float)
        self.fv = mesh.faces[self.faces]
        self.target = float(target)
        self.step = float(step)
        verts = [self.strip.vertices, self.path.vertices]
        if not len(pf):
            verts.append(mesh.faces[int(seed_face)])
        self.vertices = np.unique(np.concatenate(verts))
        self.strip_l, self.path_l = self.strip.local(self.vertices), self.path.local(self.vertices)
        self.fv_l = np.searchsorted(self.vertices, self.fv)
        self.own = np.union1d(self.strip_l.vertices, self.fv_l.reshape(-1))
        self.path_vertices = self.path_l.vertices

    def frame_of(self, Xl) -> np.ndarray:
        """``(..., 3, 3)``: the strip's first frame, carried from the seed along the path."""
        return self.path_l.A(Xl) @ self.seed @ self.path_l.B

    def values(self, Xl) -> np.ndarray:
        """``(..., 1)``: the closure for positions ``Xl: (..., p, 3)`` of :attr:`vertices`."""
        return self.rows_of(Xl, self.frame_of(Xl))

    def rows_of(self, Xl, F) -> np.ndarray:
        """``(..., 1)``: the closure for positions ``Xl`` and the strip's first frame ``F``."""
        Fs = self.strip_l.chain_frames(Xl, F)
        c = strip_parameter_closure(Xl[..., self.fv_l, :], Fs[..., :, 0], Fs[..., :, 1], self.sides,
                                    self.next_sides)
        return np.asarray(c, dtype=float)[..., None]

    def value(self, X) -> np.ndarray:
        return self.values(np.asarray(X, dtype=float)[self.vertices])

    jacobian = CapConstraint.jacobian
