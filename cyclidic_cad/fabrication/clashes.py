"""Candidate clashes between the solids of a fabrication model (pure numpy).

The Boolean check itself needs a B-rep kernel (:mod:`cyclidic_cad.occ.clashes`); this module
gives it the pairs worth checking and clears the pairs that a plane provably separates:

* :func:`solid_boxes` — exact axis-aligned boxes of every panel, beam, member (the extremes of
  its section corners' circles) and node cylinder (its support function);
* :func:`candidate_pairs` — all pairs of boxes that meet (sweep along x, then y and z);
* :func:`separated` — pairs of planar solids (panels, beams, both convex) one of whose face
  planes has the other solid on its far side, a node cylinder on the far side of a face plane
  of a planar solid: they cannot overlap, whatever a Boolean would say.  Solids that touch in
  a face are cleared this way; only the rest go to the Boolean.

Of three unit boxes, the first two overlap and the third is apart:

>>> import numpy as np
>>> lo = np.array([[0, 0, 0], [0.5, 0.5, 0.5], [3, 3, 3]], dtype=float)
>>> candidate_pairs(lo, lo + 1).tolist()
[[0, 1]]
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .joints import arc_extreme, cylinder_support

__all__ = ["SolidIndex", "solid_index", "solid_boxes", "candidate_pairs", "separated"]

_E = np.eye(3)


@dataclass
class SolidIndex:
    """Every solid of a model: ``kind (n,)`` (``"panels"``, ``"beams"``, ``"members"``,
    ``"nodes"``), ``local (n,)`` index in its group, ``names``, boxes ``lo, hi (n, 3)``."""

    kind: np.ndarray
    local: np.ndarray
    names: list
    lo: np.ndarray
    hi: np.ndarray

    def __len__(self) -> int:
        return len(self.kind)


def _member_box(ms, i):
    C, A = ms.axis_point[i], ms.axis_dir[i]
    if ms.angle[i] == 0.0:
        L = float(np.linalg.norm(ms.extrusion[i]))
        st, top = ms.extrusion[i] / L, L
    else:
        st, top = None, float(ms.angle[i])
    hi = np.array([arc_extreme(ms.profile[i], C, A, st, 0.0, top, _E[k], 1.0) for k in range(3)])
    lo = np.array([arc_extreme(ms.profile[i], C, A, st, 0.0, top, _E[k], -1.0) for k in range(3)])
    return lo, hi


def solid_boxes(model):
    """``(lo, hi)`` boxes ``(n, 3)`` of the model's solids in the order of :func:`solid_index`."""
    return solid_index(model).lo, solid_index(model).hi


def solid_index(model) -> SolidIndex:
    kinds, local, names, los, his = [], [], [], [], []
    for kind, ps in (("panels", model.panels), ("beams", model.beams)):
        if ps is None:
            continue
        los.append(ps.vertices.min(axis=1))
        his.append(ps.vertices.max(axis=1))
        kinds += [kind] * len(ps)
        local.append(np.arange(len(ps)))
        names += list(ps.names)
    ms = model.members
    if ms is not None and len(ms):
        b = [_member_box(ms, i) for i in range(len(ms))]
        los.append(np.array([x[0] for x in b]))
        his.append(np.array([x[1] for x in b]))
        kinds += ["members"] * len(ms)
        local.append(np.arange(len(ms)))
        names += list(ms.names)
    nd = model.nodes
    if nd is not None and len(nd):
        h = nd.heights()
        hi = np.stack([cylinder_support(nd.base, nd.axis, nd.radius, h, np.broadcast_to(_E[k], nd.base.shape))
                       for k in range(3)], axis=1)
        lo = -np.stack([cylinder_support(nd.base, nd.axis, nd.radius, h, np.broadcast_to(-_E[k], nd.base.shape))
                        for k in range(3)], axis=1)
        los.append(lo)
        his.append(hi)
        kinds += ["nodes"] * len(nd)
        local.append(np.arange(len(nd)))
        names += list(nd.names)
    if not los:
        z = np.zeros((0, 3))
        return SolidIndex(np.zeros(0, dtype="<U7"), np.zeros(0, dtype=np.int64), [], z, z)
    return SolidIndex(np.array(kinds), np.concatenate(local), names, np.concatenate(los), np.concatenate(his))


def candidate_pairs(lo, hi, pad: float = 0.0, chunk: int = 1 << 20) -> np.ndarray:
    """``(p, 2)`` index pairs ``i < j`` of boxes ``lo, hi (n, 3)`` that meet (grown by ``pad``):
    sort by the lower x, take for each box the boxes starting before it ends, keep those whose
    y and z ranges meet too."""
    lo = np.asarray(lo, dtype=float) - pad
    hi = np.asarray(hi, dtype=float) + pad
    n = len(lo)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    order = np.argsort(lo[:, 0], kind="stable")
    l, h = lo[order], hi[order]
    end = np.searchsorted(l[:, 0], h[:, 0], side="right")      # boxes order[i+1 : end[i]] start in time
    counts = np.maximum(end - np.arange(n) - 1, 0)
    out = []
    starts = np.r_[0, np.cumsum(counts)]
    i0 = 0
    while i0 < n:
        i1 = int(np.searchsorted(starts, starts[i0] + chunk, side="right"))
        i1 = min(max(i1, i0 + 1), n)
        c = counts[i0:i1]
        a = np.repeat(np.arange(i0, i1), c)
        off = np.arange(int(c.sum())) - np.repeat(starts[i0:i1] - starts[i0], c)
        b = a + 1 + off
        ok = np.all((l[a, 1:] <= h[b, 1:]) & (l[b, 1:] <= h[a, 1:]), axis=1)
        out.append(np.stack([order[a[ok]], order[b[ok]]], axis=1))
        i0 = i1
    pairs = np.concatenate(out) if out else np.zeros((0, 2), dtype=np.int64)
    return np.sort(pairs, axis=1)


def _planar_of(model, kind):
    return model.panels if kind == "panels" else model.beams


def separated(model, index: SolidIndex, pairs, eps: float) -> np.ndarray:
    """``(p,) bool``: pairs that a face plane of one of them provably separates (the other
    solid lies within ``eps`` on its outer side).  Only planar-planar and planar-node pairs
    are decided; the others are ``False`` (left to the Boolean)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    out = np.zeros(len(pairs), dtype=bool)
    kind = index.kind
    planar = (kind == "panels") | (kind == "beams")
    for ka in ("panels", "beams"):
        for kb in ("panels", "beams", "nodes"):
            sel = np.nonzero((kind[pairs[:, 0]] == ka) & (kind[pairs[:, 1]] == kb)
                             | (kind[pairs[:, 1]] == ka) & (kind[pairs[:, 0]] == kb))[0]
            if kb in ("panels", "beams") and ka > kb:
                continue
            if not sel.size:
                continue
            p = pairs[sel]
            swap = kind[p[:, 0]] != ka
            a = np.where(swap, p[:, 1], p[:, 0])
            b = np.where(swap, p[:, 0], p[:, 1])
            A = _planar_of(model, ka)
            ia = index.local[a]
            ib = index.local[b]
            for s0 in range(0, len(sel), 20000):
                s1 = s0 + 20000
                pa = A.planes[ia[s0:s1]]
                if kb == "nodes":
                    nd = model.nodes
                    j = ib[s0:s1]
                    nb = pa[..., :3]
                    supp = -cylinder_support(nd.base[j][:, None], nd.axis[j][:, None], nd.radius,
                                             nd.heights()[j][:, None], -nb)   # min n . x over the node
                    sep = np.any(supp - pa[..., 3] >= -eps, axis=1)
                else:
                    B = _planar_of(model, kb)
                    vb = B.vertices[ib[s0:s1]]
                    va = A.vertices[ia[s0:s1]]
                    pb = B.planes[ib[s0:s1]]
                    # every vertex of b on or outside a face plane of a (or vice versa)
                    d_ab = np.einsum("pfi,pvi->pfv", pa[..., :3], vb) - pa[..., 3:4]
                    d_ba = np.einsum("pfi,pvi->pfv", pb[..., :3], va) - pb[..., 3:4]
                    sep = np.any(d_ab.min(axis=2) >= -eps, axis=1) | np.any(d_ba.min(axis=2) >= -eps, axis=1)
                out[sel[s0:s1]] = sep
    # planar solid and member: a face plane with the whole member (its section corners'
    # circles) on its outer side
    ms = model.members
    if ms is not None:
        sel = np.nonzero(planar[pairs[:, 0]] & (kind[pairs[:, 1]] == "members")
                         | planar[pairs[:, 1]] & (kind[pairs[:, 0]] == "members"))[0]
        for q in sel:
            a, b = pairs[q]
            if kind[a] == "members":
                a, b = b, a
            A = _planar_of(model, kind[a])
            j = int(index.local[b])
            C, Ax = ms.axis_point[j], ms.axis_dir[j]
            if ms.angle[j] == 0.0:
                L = float(np.linalg.norm(ms.extrusion[j]))
                st, top = ms.extrusion[j] / L, L
            else:
                st, top = None, float(ms.angle[j])
            for pl in A.planes[index.local[a]]:
                if arc_extreme(ms.profile[j], C, Ax, st, 0.0, top, pl[:3], -1.0) - pl[3] >= -eps:
                    out[q] = True
                    break
        # two members: an end (meridian) plane of one with the other on its outer side (members
        # running through a net vertex share that plane)
        sel = np.nonzero((kind[pairs[:, 0]] == "members") & (kind[pairs[:, 1]] == "members"))[0]
        for q in sel:
            a, b = (int(index.local[x]) for x in pairs[q])
            for x, y in ((a, b), (b, a)):
                C, Ax = ms.axis_point[y], ms.axis_dir[y]
                if ms.angle[y] == 0.0:
                    L = float(np.linalg.norm(ms.extrusion[y]))
                    st, top = ms.extrusion[y] / L, L
                else:
                    st, top = None, float(ms.angle[y])
                for face in ms.surfaces[x][:2]:
                    n = np.asarray(face["normal"], dtype=float)
                    if arc_extreme(ms.profile[y], C, Ax, st, 0.0, top, n, -1.0) - n @ face["point"] >= -eps:
                        out[q] = True
                        break
                if out[q]:
                    break
    return out
