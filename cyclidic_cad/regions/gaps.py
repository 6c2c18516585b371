"""Where the two sides of a seam meet: the two boundary arcs of a seam edge and their distance.

Across a seam edge ``(a, b)`` each region has its own boundary arc from ``a`` to ``b``: the circle
through ``a`` and ``b`` that leaves ``a`` along that region's principal tangent of the edge (its
corner frame's column for the edge, as in :meth:`cyclidic_cad.CyclidicNet.edge_tangents`).  The
arcs coincide iff the two tangents at ``a`` are equal; otherwise they meet only at ``a`` and
``b`` and :func:`arc_gap` measures the largest distance between them (the Hausdorff distance:
point-to-arc distances in closed form, maximised over the arc parameter).

The quarter circle from ``(1, 0, 0)`` (tangent ``y``) to ``(0, 1, 0)``: its midpoint, and two
points at distance 1 from it:

>>> import numpy as np
>>> p0, t, p2 = np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), np.array([0.0, 1, 0])
>>> (arc_point(p0, t, p2, np.array([0.5])).round(12) + 0.0).tolist()
[[0.707106781187, 0.707106781187, 0.0]]
>>> point_arc_distance(np.array([[2.0, 0, 0], [0.0, 0, 0]]), p0, t, p2).round(12).tolist()
[1.0, 1.0]
>>> float(arc_gap(p0, t, t, p2))              # the same tangent on both sides: no gap
0.0
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from ..arcs import arc_angle, arc_circle
from ..patches import PatchSet
from ..tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = ["seam_tangents", "arc_point", "point_arc_distance", "arc_gap", "combined_patches", "seam_normal_jumps"]


def seam_tangents(split, nets) -> tuple[np.ndarray, np.ndarray]:
    """``(T0, T1): (s, 3)`` each: the unit tangent at the seam edge's lower vertex ``a`` of the arc
    towards ``b``, from the region on side 0 and from the region on side 1 (``nets`` one
    :class:`~cyclidic_cad.CyclidicNet` per region of ``split``)."""
    s = len(split.edges)
    out = [np.empty((s, 3)), np.empty((s, 3))]
    for k in range(s):
        for side in (0, 1):
            f, sd = int(split.faces[k, side]), int(split.sides[k, side])
            r = int(split.region_pair[k, side])
            cf = nets[r].corner_frames[split.regions[r].local(f)]
            # side 0 runs a -> b along side sd: Tn at corner sd; side 1 runs b -> a: Tp at corner sd + 1
            out[side][k] = cf[sd, :, 0] if side == 0 else cf[(sd + 1) % 4, :, 1]
    return out[0], out[1]


def _circle(p0, t, p2):
    """Centre, radius, unit axis (rotation from ``p0`` towards ``p2`` is positive about it) and
    arc angle of the arc ``p0 -> p2`` leaving along ``t``; radius ``inf`` for a straight one."""
    centre, radius = arc_circle(p0, t, p2)
    axis = np.cross(t, p2 - p0)
    na = np.linalg.norm(axis)
    axis = axis / na if na > 0 else axis
    return centre, float(radius), axis, float(arc_angle(p0, t, p2))


def arc_point(p0, t, p2, s) -> np.ndarray:
    """Points ``(k, 3)`` of the arc ``p0 -> p2`` (start tangent ``t``) at the fractions ``s: (k,)``
    of its angle (of its length for a straight one)."""
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    s = np.atleast_1d(np.asarray(s, dtype=float))
    c, R, ax, th = _circle(p0, t, p2)
    if not np.isfinite(R):
        return p0 + s[:, None] * (p2 - p0)
    r0 = (p0 - c) / R
    r1 = np.cross(ax, r0)
    phi = s * th
    return c + R * (np.cos(phi)[:, None] * r0 + np.sin(phi)[:, None] * r1)


def point_arc_distance(p, p0, t, p2) -> np.ndarray:
    """Distance ``(k,)`` of points ``p: (k, 3)`` from the arc ``p0 -> p2`` with start tangent ``t``
    (closed form: the nearest point of the circle if it lies on the arc, else the nearer end)."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    p0, t, p2 = (np.asarray(x, dtype=float) for x in (p0, t, p2))
    ends = np.minimum(np.linalg.norm(p - p0, axis=1), np.linalg.norm(p - p2, axis=1))
    c, R, ax, th = _circle(p0, t, p2)
    if not np.isfinite(R):
        d = p2 - p0
        u = np.clip((p - p0) @ d / (d @ d), 0.0, 1.0)
        return np.linalg.norm(p - (p0 + u[:, None] * d), axis=1)
    q = p - c
    h = q @ ax
    inplane = q - h[:, None] * ax
    rho = np.linalg.norm(inplane, axis=1)
    r0 = (p0 - c) / R
    r1 = np.cross(ax, r0)
    phi = np.mod(np.arctan2(inplane @ r1, inplane @ r0), 2 * np.pi)
    on_arc = (phi <= th) & (rho > 0)
    return np.where(on_arc, np.hypot(h, rho - R), ends)


def _one_way(pa, ta, pb, tb, p2, samples):
    """``max over the arc (pa, ta, p2) of the distance from the arc (pb, tb, p2)``."""
    f = lambda s: float(point_arc_distance(arc_point(pa, ta, p2, [s]), pb, tb, p2)[0])  # noqa: E731
    s = np.linspace(0.0, 1.0, samples)
    d = point_arc_distance(arc_point(pa, ta, p2, s), pb, tb, p2)
    i = int(np.argmax(d))
    lo, hi = s[max(i - 1, 0)], s[min(i + 1, samples - 1)]
    if hi <= lo:
        return float(d[i])
    r = minimize_scalar(lambda x: -f(x), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return max(float(d[i]), -float(r.fun))


def arc_gap(p0, t_a, t_b, p2, samples: int = 33) -> float:
    """Hausdorff distance between the arcs ``p0 -> p2`` leaving ``p0`` along ``t_a`` and along
    ``t_b`` (both unit): 0 iff ``t_a == t_b``.  Sampled at ``samples`` points of each arc, the
    largest refined by a bounded scalar maximisation."""
    p0, t_a, t_b, p2 = (np.asarray(x, dtype=float) for x in (p0, t_a, t_b, p2))
    if np.array_equal(t_a, t_b):
        return 0.0
    return max(_one_way(p0, t_a, p0, t_b, p2, samples), _one_way(p0, t_b, p0, t_a, p2, samples))


def combined_patches(split, nets, tol: Tolerance = DEFAULT_TOLERANCE) -> PatchSet:
    """One :class:`PatchSet` in the input mesh's face order: face ``f`` gets the patch of its
    region's net."""
    m = split.mesh.n_faces
    H, e, f = np.empty((m, 3, 3, 4)), np.empty((m, 3)), np.empty((m, 3))
    for reg, net in zip(split.regions, nets):
        ps = net.patches
        H[reg.faces], e[reg.faces], f[reg.faces] = ps.homogeneous, ps.e, ps.f
    return PatchSet(H, e, f, tol)


def seam_normal_jumps(split, patches: PatchSet, which, samples: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """For the seam edges ``which (k,)`` (whose arcs are shared): ``(angles (k, samples),
    point mismatch (k,))``, the angle between the two regions' patch normals along the arc and
    the largest distance between the two patches' boundary points at the same arc point (found
    through the Möbius reparametrisation, :meth:`PatchSet.shared_edge_ratio`)."""
    which = np.asarray(which, dtype=np.int64)
    if not len(which):
        return np.zeros((0, samples)), np.zeros(0)
    X, sx = split.faces[which, 0], split.sides[which, 0]
    Y, sy = split.faces[which, 1], split.sides[which, 1]
    t = np.broadcast_to(np.linspace(0.0, 1.0, samples), (len(which), samples))
    rho = patches.shared_edge_ratio(X, sx, Y, sy)
    tau = t / (t + rho[:, None] * (1.0 - t))
    PX, NX = patches.side_samples(X, sx, t)
    PY, NY = patches.side_samples(Y, sy, 1.0 - tau)
    ang = np.arctan2(np.linalg.norm(np.cross(NX, NY), axis=-1), np.einsum("ijk,ijk->ij", NX, NY))
    return ang, np.linalg.norm(PX - PY, axis=-1).max(axis=1)
