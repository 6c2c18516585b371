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

__all__ = ["PartClasses", "part_points", "classify_parts", "CutPart", "TrimmedFabrication"]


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


class CutPart(NamedTuple):
    """A part the outline crosses, as cut: ``name`` and ``kind`` (``"panel"``, ``"beam"``,
    ``"member"``), ``index`` in its set, ``volume``; for a panel ``area`` and ``outline: (k, 3)``,
    its face at the lower panel offset as cut (its true shape: straight sides and the cut along
    the outline, sampled), else ``None``."""

    name: str
    kind: str
    index: int
    volume: float
    area: float | None = None
    outline: np.ndarray | None = None


class TrimmedFabrication:
    """What is left of a :class:`~cyclidic_cad.fabrication.FabricationModel` at an outline:
    ``kept[group]`` the indices of the parts wholly inside, ``cut[group]`` the :class:`CutPart`
    of those it crosses (cut in OCCT, :func:`cyclidic_cad.occ.trim.cut_solids`)."""

    GROUPS = ("panels", "beams", "members", "nodes")

    def __init__(self, model, kept: dict, cut: dict):
        self.model = model
        self.kept = {k: np.asarray(v, dtype=np.int64) for k, v in kept.items()}
        self.cut = {k: list(v) for k, v in cut.items()}

    def names(self, group: str) -> set:
        parts = getattr(self.model, group)
        if parts is None:
            return set()
        return {parts.names[int(i)] for i in self.kept.get(group, np.arange(len(parts)))}

    def cutting_list(self) -> str:
        """The model's cutting list (CSV) with the parts wholly inside the outline, then one row
        per cut part (kind ``panel cut`` / ``beam cut`` / ``member cut``: its measured volume, a
        panel's area; a cut panel's true outline is on the DXF sheets)."""
        import csv
        import io
        rows = list(csv.reader(io.StringIO(self.model.cutting_list())))
        head, body = rows[0], rows[1:]
        keep = set().union(*(self.names(g) for g in ("panels", "beams", "members")))
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(head)
        for r in body:
            if r and r[0] in keep:
                w.writerow(r)
        col = {h: i for i, h in enumerate(head)}
        thick = getattr(self.model.spec, "panel_thickness", None)
        for group in ("panels", "beams", "members"):
            for c in self.cut.get(group, []):
                r = [""] * len(head)
                r[col["id"]], r[col["kind"]] = c.name, f"{c.kind} cut"
                r[col["volume"]] = f"{c.volume:.9g}"
                if c.area is not None:
                    r[col["area"]] = f"{c.area:.9g}"
                if c.kind == "panel" and thick is not None:
                    r[col["height_or_thickness"]] = f"{float(thick):.6f}"
                w.writerow(r)
        return out.getvalue()

    def write_cutting_list(self, path) -> str:
        from ..atomic import atomic_write_text
        atomic_write_text(path, self.cutting_list())
        return str(path)
