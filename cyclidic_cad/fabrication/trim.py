"""Fabrication parts against an outline: which lie inside it, which it crosses, which are outside.

A net built to overhang its outline is trimmed at it (:mod:`cyclidic_cad.occ.trim`), and so are
its parts: a panel, beam, member or node wholly inside the outline is kept as it is (and written
from its description), one wholly outside is dropped, and one the outline crosses is cut by the
outline's curtain in OCCT (a panel keeps its planar faces: the cut is the panel's planes against
the curtain).  :func:`classify_parts` decides from sample points of each part
(:meth:`cyclidic_cad.outline.Outline.inside`).

>>> import numpy as np
>>> from cyclidic_cad.outline import Outline
>>> from cyclidic_cad.fabrication.solids import NodeSet
>>> nodes = NodeSet(["a", "b"], np.array([[0.5, 0.5, 0.0], [3.0, 0.5, 0.0]]), np.tile([0.0, 0, 1], (2, 1)), 0.05, 0.2)
>>> c = classify_parts(nodes, Outline.prism([[0, 0], [1, 0], [1, 1], [0, 1]]))
>>> c.inside.tolist(), c.crossing.tolist(), c.outside.tolist()
([0], [], [1])
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .solids import MemberSet, NodeSet, PlanarSolids

__all__ = ["PartClasses", "part_points", "classify_parts"]


class PartClasses(NamedTuple):
    """Indices of the parts ``inside`` the outline, ``crossing`` it and ``outside`` it."""

    inside: np.ndarray
    crossing: np.ndarray
    outside: np.ndarray


def _rotate(x, c, a, ang):
    """Points ``x: (k, m, 3)`` rotated about the lines ``(c (k, 3), a (k, 3))`` by ``ang (k,)``."""
    r = x - c[:, None]
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    cos, sin = np.cos(ang)[:, None, None], np.sin(ang)[:, None, None]
    along = np.einsum("kmi,ki->km", r, a)[..., None] * a[:, None]
    return c[:, None] + along + (r - along) * cos + np.cross(np.broadcast_to(a[:, None], r.shape), r) * sin


def part_points(parts, samples: int = 5) -> np.ndarray:
    """``(k, m, 3)``: sample points of every part: a planar solid's corners and edge midpoints, a
    member's profile at ``samples`` stations along its sweep, a node's base and top."""
    if isinstance(parts, PlanarSolids):
        V = parts.vertices
        edges = {(min(a, b), max(a, b)) for loop in parts.faces for a, b in zip(loop, loop[1:] + loop[:1])}
        mids = [0.5 * (V[:, a] + V[:, b]) for a, b in sorted(edges)]
        return np.concatenate([V] + [m[:, None] for m in mids], axis=1)
    if isinstance(parts, MemberSet):
        out = []
        for s in np.linspace(0.0, 1.0, samples):
            turned = _rotate(parts.profile, parts.axis_point, parts.axis_dir, parts.angle * s)
            out.append(turned + (parts.extrusion * s)[:, None] * (parts.angle == 0)[:, None, None])
        return np.concatenate(out, axis=1)
    if isinstance(parts, NodeSet):
        h = parts.heights()[:, None]
        return np.stack([parts.base, parts.base + parts.axis * h], axis=1)
    raise TypeError(f"cannot sample {type(parts).__name__}")


def classify_parts(parts, outline) -> PartClasses:
    """Which of ``parts`` (panels or beams :class:`PlanarSolids`, a :class:`MemberSet`, a
    :class:`NodeSet`) have all their sample points inside ``outline``, some, or none."""
    P = part_points(parts)
    k, m, _ = P.shape
    ins = outline.inside(P.reshape(-1, 3)).reshape(k, m)
    allin, anyin = ins.all(axis=1), ins.any(axis=1)
    if isinstance(parts, NodeSet):
        # a node is a point of the net: it stays where its axis is inside
        return PartClasses(np.nonzero(anyin)[0], np.zeros(0, np.int64), np.nonzero(~anyin)[0])
    return PartClasses(np.nonzero(allin)[0], np.nonzero(anyin & ~allin)[0], np.nonzero(~anyin)[0])
