"""Crease polylines from picked edges (pure numpy: no FreeCAD, no GUI).

A crease of a generalized cyclidic net runs *straight* through every vertex it meets (to the
edge opposite the one it came in by) and ends only on the boundary or by closing on itself.
:func:`straight_polyline` grows one picked edge into that full polyline, so the user picks one
edge per crease.  Crease edges are stored on a net object as strings ``"a-b b-c c-d"``.
"""
from __future__ import annotations

import re

import numpy as np

__all__ = ["parse_edges", "format_edges", "opposite_edge", "straight_polyline", "polylines_through"]


def parse_edges(text: str):
    """``"0-1 1-2, 2-3"`` -> ``[(0, 1), (1, 2), (2, 3)]``."""
    pairs = re.findall(r"(\d+)\s*-\s*(\d+)", text or "")
    rest = re.sub(r"(\d+)\s*-\s*(\d+)|[\s,;]", "", text or "")
    if rest:
        raise ValueError(f"cannot read crease edges {text!r}: write vertex pairs like '3-4 4-5'")
    return [(int(a), int(b)) for a, b in pairs]


def format_edges(pairs) -> str:
    return " ".join(f"{int(a)}-{int(b)}" for a, b in pairs)


def _faces_of(mesh, e):
    f = mesh.edge_faces[e]
    return set(int(x) for x in f[f >= 0])


def opposite_edge(mesh, e: int, v: int):
    """The edge at vertex ``v`` straight across from edge ``e`` (sharing no face with it), or
    ``None`` where there is none (a boundary vertex or a vertex of valence other than 4)."""
    if mesh.valence[v] != 4:
        return None
    at = np.nonzero((mesh.edges[:, 0] == v) | (mesh.edges[:, 1] == v))[0]
    fe = _faces_of(mesh, e)
    cands = [int(x) for x in at if x != e and not (_faces_of(mesh, x) & fe)]
    return cands[0] if len(cands) == 1 else None


def straight_polyline(mesh, a: int, b: int):
    """All edges of the straight polyline through edge ``a-b``, as vertex pairs in order."""
    e0 = mesh.edge_index(int(a), int(b))
    chain = [e0]
    seen = {e0}
    closed = False
    # forwards through b, then backwards through a
    for start_v, direction in ((int(b), 1), (int(a), -1)):
        e, v = e0, start_v
        while True:
            nxt = opposite_edge(mesh, e, v)
            if nxt is None:
                break
            if nxt in seen:
                closed = True
                break
            seen.add(nxt)
            if direction == 1:
                chain.append(nxt)
            else:
                chain.insert(0, nxt)
            ends = mesh.edges[nxt]
            v = int(ends[1] if ends[0] == v else ends[0])
            e = nxt
        if closed:
            break
    return [tuple(int(x) for x in mesh.edges[e]) for e in chain]


def polylines_through(mesh, picked):
    """Full straight polylines through picked edges ``[(a, b), ...]``; edges on the same
    polyline give it once."""
    out, covered = [], set()
    for a, b in picked:
        key = (min(a, b), max(a, b))
        if key in covered:
            continue
        poly = straight_polyline(mesh, a, b)
        covered.update((min(p), max(p)) for p in poly)
        out.append(poly)
    return out
