"""Curvature lines traced in the parameter plane.

A curvature line of family 0 follows ``d1`` (the direction of ``k1``), family 1 follows ``d2``.
Lines are integrated by arc length with the classical Runge–Kutta scheme on the *line* field
(every stage's direction is turned to agree with the first stage's), all lines of a batch at
once.  A line stops where it leaves the surface's region (the last step is cut back to the
boundary by bisection), where the principal directions become unreliable (anisotropy
``|k1 - k2|`` below ``tol.umbilic`` times the curvature scale: an umbilic region), or at its
length limit.

On a cylinder the lines of one family are the rulings (``u`` constant), of the other the circles
(``v`` constant):

>>> import numpy as np
>>> from cyclidic_cad.remesh import FunctionSurface
>>> cyl = FunctionSurface(lambda u, v: np.stack([np.cos(u), np.sin(u), v], -1), ((0, 1.5), (0, 1)))
>>> ruling, circle = trace_lines(cyl, [[0.7, 0.5], [0.7, 0.5]], [0, 1], step=0.05, max_length=0.3)
>>> ruling.uv[[0, -1]].round(9).tolist(), ruling.stops
([[0.7, 0.2], [0.7, 0.8]], ('length', 'length'))
>>> bool(np.ptp(circle.uv[:, 1]) < 1e-9), round(circle.length, 3)
(True, 0.6)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .principal import principal

__all__ = ["CurvatureLine", "trace_lines", "STOP_BOUNDARY", "STOP_UMBILIC", "STOP_LENGTH"]

STOP_BOUNDARY, STOP_UMBILIC, STOP_LENGTH = "boundary", "umbilic", "length"


@dataclass(frozen=True)
class CurvatureLine:
    """One traced curvature line.

    Attributes
    ----------
    uv: (n, 2) float
        Parameter points, in order along the line.
    s: (n,) float
        Arc length (space) from the seed; negative before it.
    family:
        0 (along ``d1``) or 1 (along ``d2``).
    seed:
        Index in ``uv`` of the seed point.
    stops: (str, str)
        Why the line ended at its start and at its end.
    """

    uv: np.ndarray
    s: np.ndarray
    family: int
    seed: int
    stops: tuple

    @property
    def length(self) -> float:
        return float(self.s[-1] - self.s[0])

    def at(self, s) -> np.ndarray:
        """``(k, 2)`` parameter points at arc lengths ``s: (k,)`` (linear between samples)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        return np.stack([np.interp(s, self.s, self.uv[:, 0]), np.interp(s, self.s, self.uv[:, 1])], -1)


def _direction(surface, uv, family, ref, scale_k, tol):
    """Unit-speed parameter direction ``(k, 2)`` of each point's family (``family: (k,)`` 0/1)
    line field at ``uv``, turned to agree with ``ref: (k, 3)`` (a space direction, or None),
    its space direction ``(k, 3)``, and which points are umbilic ``(k,) bool``."""
    p = principal(surface, uv[:, 0], uv[:, 1])
    f1 = (family == 1)[:, None]
    d = np.where(f1, p.d2, p.d1)
    q = np.where(f1, p.p2, p.p1)
    if ref is not None:
        sgn = np.where(np.einsum("ij,ij->i", d, ref) < 0, -1.0, 1.0)
        d, q = d * sgn[:, None], q * sgn[:, None]
    umb = p.anisotropy < tol.umbilic * scale_k
    return q, d, umb


def curvature_scale(surface, n: int = 24) -> float:
    """A curvature of reference for relative umbilic tests: the larger of ``1 / scale`` and the
    sampled region's root-mean-square ``max(|k1|, |k2|)``."""
    u, v, ins = surface.sample(n)
    p = principal(surface, u[ins], v[ins])
    k = np.maximum(np.abs(p.k1), np.abs(p.k2))
    return float(max(np.sqrt(np.mean(k ** 2)) if k.size else 0.0, 1.0 / surface.scale))


def _one_way(surface, seeds, family, sign, step, max_steps, scale_k, tol):
    """Trace from ``seeds: (k, 2)`` of ``family: (k,)`` in directions ``sign: (k,)`` (+1/-1);
    returns per line a list of parameter points (seed excluded) and the stop reason."""
    k = len(seeds)
    pts = [[] for _ in range(k)]
    stop = [STOP_LENGTH] * k
    q0, d0, umb0 = _direction(surface, seeds, family, None, scale_k, tol)
    ref = d0 * sign[:, None]
    x = seeds.copy()
    active = np.arange(k)
    for i in np.nonzero(umb0)[0]:
        stop[i] = STOP_UMBILIC
    active = active[~umb0]
    ref = ref[~umb0]
    family = np.asarray(family)
    h = step
    for _ in range(max_steps):
        if not len(active):
            break
        X = x[active]
        fam = family[active]
        k1, r1, u1 = _direction(surface, X, fam, ref, scale_k, tol)
        Y = X + 0.5 * h * k1
        k2, _, _ = _direction(surface, _clamp(surface, Y), fam, r1, scale_k, tol)
        Y = X + 0.5 * h * k2
        k3, _, _ = _direction(surface, _clamp(surface, Y), fam, r1, scale_k, tol)
        Y = X + h * k3
        k4, _, _ = _direction(surface, _clamp(surface, Y), fam, r1, scale_k, tol)
        Xn = X + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        ins = surface.inside(Xn[:, 0], Xn[:, 1])
        keep = np.ones(len(active), dtype=bool)
        for j in np.nonzero(~ins)[0]:
            li = active[j]
            pts[li].append(_to_boundary(surface, X[j], Xn[j]))
            stop[li] = STOP_BOUNDARY
            keep[j] = False
        for j in np.nonzero(ins & u1)[0]:
            stop[active[j]] = STOP_UMBILIC
            keep[j] = False
        for j in np.nonzero(keep)[0]:
            pts[active[j]].append(Xn[j])
        x[active[keep]] = Xn[keep]
        ref = r1[keep]
        active = active[keep]
    return pts, stop


def _clamp(surface, Y):
    (u0, u1), (v0, v1) = surface.domain
    return np.stack([np.clip(Y[:, 0], u0, u1), np.clip(Y[:, 1], v0, v1)], -1)


def _to_boundary(surface, a, b, iterations: int = 30):
    """The point where the segment ``a`` (inside) -> ``b`` (outside) leaves the region."""
    lo, hi = 0.0, 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        p = a + mid * (b - a)
        if surface.inside(p[:1], p[1:]).item():
            lo = mid
        else:
            hi = mid
    return a + lo * (b - a)


def trace_lines(surface, seeds, family, step: float, max_length: float, tol: Tolerance = DEFAULT_TOLERANCE,
                scale_k: float | None = None) -> list[CurvatureLine]:
    """Trace the curvature lines through ``seeds: (k, 2)`` in both directions, all in one batch.

    ``family``: 0, 1 or a ``(k,)`` array of them.  ``step`` is the Runge–Kutta step in arc
    length (space units), ``max_length`` the longest a line may run each way.  Returns one
    :class:`CurvatureLine` per seed (a seed in an umbilic region gives a line of one point)."""
    seeds = np.atleast_2d(np.asarray(seeds, dtype=float))
    k = len(seeds)
    fam = np.broadcast_to(np.asarray(family, dtype=np.int64), (k,)).copy()
    if scale_k is None:
        scale_k = curvature_scale(surface)
    steps = int(np.ceil(max_length / step))
    both, stops = _one_way(surface, np.vstack([seeds, seeds]), np.r_[fam, fam], np.r_[np.ones(k), -np.ones(k)],
                           step, steps, scale_k, tol)
    fwd, sf, bwd, sb = both[:k], stops[:k], both[k:], stops[k:]
    out = []
    for i in range(k):
        uv = np.array(bwd[i][::-1] + [seeds[i]] + fwd[i]).reshape(-1, 2)
        x = surface.points(uv[:, 0], uv[:, 1])
        seg = np.linalg.norm(np.diff(x, axis=0), axis=1)
        s = np.r_[0.0, np.cumsum(seg)]
        nb = len(bwd[i])
        s = s - s[nb]
        out.append(CurvatureLine(uv, s, int(fam[i]), nb, (sb[i], sf[i])))
    return out
