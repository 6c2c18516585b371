"""Region frames carried across seams, and the seam-matching rows for the circular optimisation.

The regions are joined by a spanning tree of *runs* (:mod:`cyclidic_cad.regions.seams`): from
the root region (region 0) the frame is carried across one seam edge of each tree run into the
next region with the net's own crossing rule (:class:`cyclidic_cad.frames.Transport`: ``K(0)``,
the neighbour keeps the shared arc).  So on the crossing edge the two sides' arcs coincide by
construction, and on the rest of that run too (see :mod:`cyclidic_cad.regions.build`).  A seam
angle ``phi`` makes the crossing ``K(phi)``: the next region's normal turns by ``phi`` about the
shared arc (a crease, as in :mod:`cyclidic_cad.creases`).

A run that is not in the tree joins two regions whose frames were carried along different chains
of faces: there the arcs coincide only if the mesh makes them.  :class:`SeamMatchingConstraint`
gives the 3 residual rows ``T_0 - T_1`` (the two sides' unit tangents at the run's first edge,
2 of them independent: both are unit) as a function of the vertex positions, for
:func:`cyclidic_cad.optimize.optimize` (``extra=``), with a central-difference Jacobian over the
vertices of the two chains of faces from the root's seed face — the same construction as the
holonomy rows (:class:`cyclidic_cad.openings.holonomy.HolonomyConstraint`).

Two regions on either side of one seam: the tree is rooted at region 0, region 1 hangs on it:

>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.regions import split_regions
>>> mesh = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))
>>> tree = region_tree(split_regions(mesh, [[15, 16, 17, 18, 19]]))
>>> int(tree.root), [int(p) for p in tree.parent]
(0, [-1, 0])
"""
from __future__ import annotations

from collections import deque

import numpy as np

from ..frames import SWAP, _corner_left
from ..mesh import QuadMesh
from ..openings.holonomy import Crossings, batched_central_difference_jacobian

__all__ = ["RegionTree", "region_tree", "CutTransport", "SeamMatchingConstraint", "corner0_matrix"]


class RegionTree:
    """``parent (r,)`` region (-1 at the root), ``crossing (r,)`` the seam edge (index into the
    split's seam edges) through which each region is entered (-1 at the root), ``tree_runs`` and
    ``other_runs``: the runs used by the tree and the others (where seam matching is needed)."""

    def __init__(self, parent, crossing, tree_runs, other_runs, root):
        self.parent, self.crossing = parent, crossing
        self.tree_runs, self.other_runs, self.root = tree_runs, other_runs, root


def region_tree(split, root: int = 0) -> RegionTree:
    """Breadth-first spanning tree of the regions over the runs, from ``root``."""
    nr = split.n_regions
    parent = np.full(nr, -1, dtype=np.int64)
    crossing = np.full(nr, -1, dtype=np.int64)
    seen = np.zeros(nr, dtype=bool)
    seen[root] = True
    runs_at: dict = {}
    for r, k in enumerate(split.run_first.tolist()):
        for g in set(split.region_pair[k].tolist()):
            runs_at.setdefault(g, []).append(r)
    tree = []
    q = deque([root])
    while q:
        g = q.popleft()
        for r in runs_at.get(g, []):
            k = int(split.run_first[r])
            a, b = split.region_pair[k].tolist()
            h = b if a == g else a
            if not seen[h]:
                seen[h] = True
                parent[h], crossing[h] = g, k
                tree.append(r)
                q.append(h)
    if not seen.all():                       # cannot happen on a connected mesh
        raise ValueError(f"region {int(np.nonzero(~seen)[0][0])} is not joined to region {root} by a seam")
    other = [r for r in range(len(split.run_first)) if r not in set(tree)]
    return RegionTree(parent, crossing, np.array(tree, dtype=np.int64), np.array(other, dtype=np.int64), root)


class CutTransport:
    """Chains of crossings from a root face over the mesh cut along the seams, except the tree's
    crossing edges: ``path(f) -> (faces, sides)`` for :class:`~cyclidic_cad.openings.holonomy.Crossings`."""

    def __init__(self, mesh: QuadMesh, split, tree: RegionTree, root_face: int, seam_angles=None):
        # crease angle of each mesh edge: the seam's angle on the tree's crossing edges, 0 elsewhere
        self.edge_angles = np.zeros(mesh.n_edges)
        ks0 = tree.crossing[tree.crossing >= 0]
        if seam_angles is not None:
            self.edge_angles[split.edges[ks0]] = np.asarray(seam_angles, dtype=float)[split.seam[ks0]]
        allowed = np.ones(mesh.n_edges, dtype=bool)
        allowed[split.edges] = False
        ks = tree.crossing[tree.crossing >= 0]
        allowed[split.edges[ks]] = True
        adj, fe = mesh.face_adjacency, mesh.face_edges
        m = mesh.n_faces
        self.pred = np.full(m, -1, dtype=np.int64)
        self.pred_side = np.full(m, -1, dtype=np.int64)
        seen = np.zeros(m, dtype=bool)
        seen[root_face] = True
        q = deque([int(root_face)])
        while q:
            f = q.popleft()
            for s in range(4):
                g = int(adj[f, s])
                if g >= 0 and allowed[fe[f, s]] and not seen[g]:
                    seen[g] = True
                    self.pred[g], self.pred_side[g] = f, s
                    q.append(g)
        self.root_face = int(root_face)
        self.mesh = mesh

    def path(self, face: int):
        faces, sides = [], []
        f = int(face)
        while f != self.root_face:
            p = int(self.pred[f])
            if p < 0:
                raise ValueError(f"face {face} is not reached from face {self.root_face}")
            faces.append(p)
            sides.append(int(self.pred_side[f]))
            f = p
        return np.array(faces[::-1], dtype=np.int64), np.array(sides[::-1], dtype=np.int64)

    def crossings(self, face: int) -> Crossings:
        faces, sides = self.path(face)
        return Crossings(self.mesh, faces, sides, self.edge_angles)


def corner0_matrix(mesh: QuadMesh, face: int, corner: int, Fk, X=None) -> np.ndarray:
    """The corner-0 frame ``(3, 3)`` of ``face`` from its frame ``Fk`` at ``corner`` (inverse of
    :func:`cyclidic_cad.frames.corner_frames`)."""
    q = (mesh.vertices if X is None else X)[mesh.faces[[face]]]
    L = _corner_left(q, np.array([corner]))[0]
    return L.T @ np.asarray(Fk) @ (SWAP if corner % 2 else np.eye(3))


def _corner_frame(X, face_vertices, corner: int, F0) -> np.ndarray:
    """The frame ``(..., 3, 3)`` at ``corner`` of the face ``face_vertices: (4,)`` whose corner-0
    frame is ``F0``, for positions ``X: (..., n, 3)``."""
    L = _corner_left(X[..., face_vertices, :][..., None, :, :], np.array([corner]))[..., 0, :, :]
    Fk = L @ F0
    return Fk @ SWAP if corner % 2 else Fk


class SeamMatchingConstraint:
    """The two sides' arcs of one seam edge coincide: 3 rows ``T_0 - T_1`` for
    :func:`cyclidic_cad.optimize.optimize` (``extra=[...]``).

    ``T_0`` is the tangent at the edge's lower vertex of the arc towards the higher one in the
    face on side 0, from the root's corner-0 frame ``seed_matrix: (3, 3)`` carried along the cut
    mesh; ``T_1`` the same from the face on side 1.  Dimensionless, invariant under translation
    and scaling.
    """

    rows = 3

    def __init__(self, split, k: int, cut: CutTransport, seed_matrix, target: float = 1e-11, step: float = 1e-6):
        mesh = split.mesh
        self.k = int(k)
        a, b = split.vertex_pair(k)
        self.name = f"seam {int(split.seam[k])} at edge {a}-{b}"
        self.target, self.step = float(target), float(step)
        self.seed = np.asarray(seed_matrix, dtype=float)
        self.sides_ = []
        verts = [mesh.faces[cut.root_face]]
        for side in (0, 1):
            f, sd = int(split.faces[k, side]), int(split.sides[k, side])
            c = cut.crossings(f)
            corner, col = (sd, 0) if side == 0 else ((sd + 1) % 4, 1)
            self.sides_.append((c, mesh.faces[f], corner, col))
            verts += [c.vertices, mesh.faces[f]]
        self.vertices = np.unique(np.concatenate(verts)).astype(np.int64)
        self.sides_l = [(c.local(self.vertices), np.searchsorted(self.vertices, fv), corner, col)
                        for c, fv, corner, col in self.sides_]

    def tangents(self, X) -> tuple[np.ndarray, np.ndarray]:
        return self._tangents(np.asarray(X, dtype=float)[..., self.vertices, :])

    def _tangents(self, Xl):
        out = []
        for c, fv, corner, col in self.sides_l:
            F0 = c.A(Xl) @ self.seed @ c.B
            out.append(_corner_frame(Xl, fv, corner, F0)[..., :, col])
        return out[0], out[1]

    def values(self, Xl) -> np.ndarray:
        """``(..., 3)``: the rows for the positions ``Xl: (..., p, 3)`` of :attr:`vertices`."""
        t0, t1 = self._tangents(Xl)
        return t0 - t1

    def value(self, X) -> np.ndarray:
        return self.values(np.asarray(X, dtype=float)[self.vertices])

    def jacobian(self, X, movable=None):
        return batched_central_difference_jacobian(self.values, X, self.vertices, self.step, movable)
