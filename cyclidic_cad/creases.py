"""Crease assignments of a generalized cyclidic net.

A :class:`Crease` is a polyline of mesh edges with one crease angle ``phi`` (radians): across
those edges the neighbouring patch's normal is the own normal rotated by ``phi`` about the shared
arc's tangent (positive = ridge, see :mod:`cyclidic_cad.frames`).  The paper's rules are
enforced by :func:`edge_angles`: the angle lies in (-pi, pi) and is not 0, it is constant along a polyline, a vertex has creases in
one direction only, a crease runs through a vertex straight (to the opposite edge) and does not
stop inside the surface.

A 20 degree ridge along a whole grid line of a torus patch, and a crease that stops inside:

>>> import numpy as np
>>> from cyclidic_cad import CreaseError, primitives
>>> mesh = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(0.2, 1.4))
>>> angles, owner = edge_angles(mesh, [Crease.degrees([(i * 4 + 1, (i + 1) * 4 + 1) for i in range(4)], 20.0)])
>>> np.degrees(angles[owner == 0]).round(9).tolist(), int((owner < 0).sum()) == mesh.n_edges - 4
([20.0, 20.0, 20.0, 20.0], True)
>>> try:
...     edge_angles(mesh, [Crease.degrees([(1, 5)], 20.0)])
... except CreaseError as err:
...     print(err)
the crease through edge 1-5 stops at interior vertex 5; a crease must run to the boundary or close on itself
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import CreaseError, MeshError
from .mesh import QuadMesh
from .tolerance import DEFAULT_TOLERANCE, Tolerance
from .values import immutable_dataclass

__all__ = ["Crease", "edge_angles"]


@immutable_dataclass("use dataclasses.replace(crease, angle=...), Crease(edges, angle) or net.with_creases(...)")
@dataclass(frozen=True)
class Crease:
    """``edges``: vertex pairs ``[(i, j), ...]``; ``angle``: crease angle in radians.

    An immutable value: ``edges`` becomes a tuple of int pairs and ``angle`` a float (copies of
    the input); fields cannot be set; ``==``/``hash`` compare the edges in order and the angle.
    """

    edges: tuple
    angle: float

    def __post_init__(self):
        e = tuple((int(a), int(b)) for a, b in self.edges)
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "angle", float(self.angle))

    @classmethod
    def degrees(cls, edges, angle_deg: float) -> "Crease":
        return cls(edges, np.radians(angle_deg))


def edge_angles(mesh: QuadMesh, creases, tol: Tolerance = DEFAULT_TOLERANCE, corners=()):
    """Validate ``creases`` on ``mesh`` and return ``(angles (e,) float, polyline (e,) int)``:
    the crease angle of every edge (0 where smooth) and the index of its crease (-1 where none).

    ``corners: (k,) int``: vertices exempt from the per-vertex rules (one direction, one angle
    along a polyline, no end inside): the irregular vertices where creases meet as corners
    (:class:`~cyclidic_cad.net.CyclidicNet`); the per-edge rules hold everywhere."""
    ne = mesh.n_edges
    angles = np.zeros(ne)
    owner = np.full(ne, -1, dtype=np.int64)
    for ci, c in enumerate(creases):
        if not np.isfinite(c.angle):
            raise CreaseError(f"crease {ci} has a non-finite angle {c.angle}", parameter=f"creases[{ci}].angle")
        if not -np.pi < c.angle < np.pi or c.angle == 0.0:
            raise CreaseError(f"crease {ci} has the angle {np.degrees(c.angle):.6g} deg; a crease angle must lie in "
                              "(-180, 180) deg and not be 0 (at +-180 deg the two patches fold onto each other)",
                              parameter=f"creases[{ci}].angle")
        if not c.edges:
            raise CreaseError(f"crease {ci} has no edges", parameter=f"creases[{ci}].edges")
        for a, b in c.edges:
            try:
                e = mesh.edge_index(a, b)
            except MeshError:
                raise CreaseError(f"crease {ci}: there is no edge {a}-{b} in the mesh", edge=(a, b)) from None
            if owner[e] >= 0 and owner[e] != ci:
                raise CreaseError(f"edge {a}-{b} belongs to creases {owner[e]} and {ci}", edge=(a, b))
            if np.any(mesh.edge_faces[e] < 0):
                raise CreaseError(f"crease {ci}: edge {a}-{b} is on the boundary, it has no second face to crease",
                                  edge=(a, b))
            owner[e] = ci
            angles[e] = c.angle
    if not np.any(owner >= 0):
        return angles, owner
    # per-vertex rules
    edges = mesh.edges
    ce = np.nonzero(owner >= 0)[0]
    # pairs of edges that share a face at a vertex (adjacent, i.e. different directions)
    fe = mesh.face_edges
    adjacent = set()
    for k in range(4):
        a, b = fe[:, k], fe[:, (k + 1) % 4]
        adjacent.update(zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist()))
    boundary = np.zeros(mesh.n_vertices, dtype=bool)
    boundary[mesh.boundary_vertices] = True
    at = {}
    for e in ce.tolist():
        for v in edges[e]:
            at.setdefault(int(v), []).append(e)
    exempt = {int(v) for v in np.asarray(corners, dtype=np.int64).reshape(-1)}
    for v, es in sorted(at.items()):
        if v in exempt:
            continue
        if len(es) > 2 or (len(es) == 2 and (min(es), max(es)) in adjacent):
            raise CreaseError(f"vertex {v} has creases in two directions (edges "
                              + ", ".join(f"{edges[e][0]}-{edges[e][1]}" for e in es)
                              + "); a generalized cyclidic net allows one direction per vertex", vertex=v)
        if len(es) == 2 and abs(angles[es[0]] - angles[es[1]]) > tol.angle:
            e0, e1 = edges[es[0]], edges[es[1]]
            raise CreaseError(
                f"the crease angle changes along its polyline at vertex {v}: edge {e0[0]}-{e0[1]} has "
                f"{np.degrees(angles[es[0]]):.6g} deg, edge {e1[0]}-{e1[1]} has {np.degrees(angles[es[1]]):.6g} deg",
                vertex=v)
        if len(es) == 1 and not boundary[v]:
            e0 = edges[es[0]]
            raise CreaseError(f"the crease through edge {e0[0]}-{e0[1]} stops at interior vertex {v}; "
                              "a crease must run to the boundary or close on itself", vertex=v, edge=tuple(e0))
    return angles, owner
