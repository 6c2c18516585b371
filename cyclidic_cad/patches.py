"""Exact Dupin-cyclide patches as rational biquadratic Bézier patches.

A circular quad ``v0 v1 v2 v3`` and an orthonormal frame ``(t1, t2, n0)`` at ``v0`` (``t1`` the
tangent of the arc ``v0 -> v1``, ``t2`` of the arc ``v0 -> v3``, ``n0 = t1 x t2``) determine one
Dupin-cyclide patch bounded by four circular arcs and parameterised by curvature lines.  Its
control net is built with the homogeneous rule of ``shared/design/cyclide-math.md`` §3::

    Q_ij = f_j Q_i0 + e_i Q_0j - e_i f_j Q_00,   e = (1, e1, e2),  f = (1, f1, f2)

where ``Q_i0`` and ``Q_0j`` are the two boundary arcs through ``v0`` (homogeneous, standard form
``w00 = w20 = w02 = 1``), ``e2, f2`` come from signed areas of the quad and ``e1, f1, Q11`` from
the point ``p`` where the tangent plane at ``v0`` meets the circle's axis.  Homogeneous points
``Q = (w P, w)`` are ``(..., 4)`` arrays; ``points``/``weights`` give the Cartesian view.

Patches whose weights are not all positive (an arc of 180 degrees or more, a negative centre
weight) are represented exactly as multi-span B-splines by uniform knot insertion (the same
parametrisation, positive weights); singular patches (a curvature circle collapsing to a point)
and patches through infinity are refused with the face named.

The Bernstein basis sums to 1, and the patches of a torus net lie on the torus:

>>> import numpy as np
>>> from cyclidic_cad import CyclidicNet, primitives
>>> bernstein(np.array([0.5])).tolist()
[[0.25, 0.5, 0.25]]
>>> ps = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.2), v_range=(0.2, 1.4))).patches
>>> X = ps.evaluate([0.0, 0.3, 1.0], [0.5]).reshape(-1, 3)
>>> bool(np.abs(np.hypot(np.hypot(X[:, 0], X[:, 1]) - 3, X[:, 2]) - 1).max() < 1e-12), ps.nurbs(0).weights.shape
(True, (3, 3))
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .arcs import arc_middle
from .errors import PatchError, SingularPatchError
from .mesh import circumcircles
from .tolerance import DEFAULT_TOLERANCE, Tolerance
from .values import Immutable, digest, frozen, immutable_dataclass, init_memo, memo, same
from .vectors import dot, norm

__all__ = [
    "cyclide_control_nets",
    "PatchSet",
    "NurbsSurface",
    "bernstein",
    "evaluate_homogeneous",
    "subdivide",
    "standard_form",
]


def bernstein(t, derivative: int = 0):
    """Quadratic Bernstein basis (or its derivatives) at ``t: (k,)`` → ``(k, 3)``."""
    t = np.asarray(t, dtype=float)
    if derivative == 0:
        return np.stack([(1 - t) ** 2, 2 * t * (1 - t), t * t], axis=-1)
    if derivative == 1:
        return np.stack([-2 * (1 - t), 2 - 4 * t, 2 * t], axis=-1)
    if derivative == 2:
        o = np.ones_like(t)
        return np.stack([2 * o, -4 * o, 2 * o], axis=-1)
    raise ValueError("derivative must be 0, 1 or 2")


def _signed_area(a, b, c, axis):
    return 0.5 * dot(np.cross(b - a, c - a), axis)


def cyclide_control_nets(quads, t1, t2):
    """Homogeneous control nets of the cyclide patches of circular quads.

    Parameters
    ----------
    quads: (m, 4, 3) float
        Circular quads, corners in cyclic order (leading axes broadcast: ``(..., m, 4, 3)``).
    t1, t2: (m, 3) float
        Unit tangents at corner 0 of the arcs towards corner 1 and corner 3 (orthogonal).

    Returns
    -------
    Q: (m, 3, 3, 4) float
        ``Q[f, i, j] = (w P, w)``, ``i`` along u (``v0 -> v1``), ``j`` along v (``v0 -> v3``).
    e, f: (m, 3) float
        The row and column factors of the homogeneous rule (``e[:, 0] = f[:, 0] = 1``).
    """
    q = np.asarray(quads, dtype=float)
    t1 = np.asarray(t1, dtype=float)
    t2 = np.asarray(t2, dtype=float)
    v0, v1, v2, v3 = q[..., 0, :], q[..., 1, :], q[..., 2, :], q[..., 3, :]
    lead = q.shape[:-2]                       # (m,), or (batch, m) for the openings' Jacobians
    ones = np.ones(lead + (1,))
    Q = np.empty(lead + (3, 3, 4))
    Q[..., 0, 0, :] = np.concatenate([v0, ones], axis=-1)
    Q[..., 2, 0, :] = np.concatenate([v1, ones], axis=-1)
    Q[..., 0, 2, :] = np.concatenate([v3, ones], axis=-1)
    Q[..., 1, 0, :] = arc_middle(v0, t1, v1)
    Q[..., 0, 1, :] = arc_middle(v0, t2, v3)
    c01, c03 = Q[..., 1, 0, 3], Q[..., 0, 1, 3]
    n0 = np.cross(t1, t2)
    centre, axis, _ = circumcircles(v0, v1, v3)
    # signed areas in the circle's plane
    a123 = _signed_area(v1, v2, v3, axis)
    e2 = a123 / _signed_area(v0, v2, v3, axis)
    f2 = a123 / _signed_area(v0, v1, v2, axis)
    # p~ = s (p, 1), s = n0.a: the tangent plane at v0 meets the circle's axis at p
    s = dot(n0, axis)
    g = s[..., None] * (centre - v0) + dot(n0, v0 - centre)[..., None] * axis  # s (p - v0)
    d01 = norm(v1 - v0)
    d03 = norm(v3 - v0)
    lam1 = 2.0 * dot(g, t1) / d01
    lam2 = 2.0 * dot(g, t2) / d03
    lam0 = s - lam1 * c01 - lam2 * c03
    with np.errstate(divide="ignore", invalid="ignore"):
        e1 = -lam0 / lam1
        f1 = -lam0 / lam2
    e = np.stack([np.ones(lead), e1, e2], axis=-1)
    f = np.stack([np.ones(lead), f1, f2], axis=-1)
    # Q_ij = f_j Q_i0 + e_i Q_0j - e_i f_j Q_00 for the interior and far boundaries
    row0 = Q[..., :, 0, :]  # (..., 3, 4) Q_i0
    col0 = Q[..., 0, :, :]  # (..., 3, 4) Q_0j
    Q[:] = (f[..., None, :, None] * row0[..., :, None, :] + e[..., :, None, None] * col0[..., None, :, :]
            - (e[..., :, None] * f[..., None, :])[..., None] * Q[..., 0, 0, :][..., None, None, :])
    return Q, e, f


def evaluate_homogeneous(Q, t, s, du: int = 0, dv: int = 0):
    """Homogeneous patch values (or partial derivatives) on the grid ``t: (a,)`` × ``s: (b,)``.

    ``Q: (..., 3, 3, 4)`` → ``(..., a, b, 4)``.
    """
    bu = bernstein(t, du)
    bv = bernstein(s, dv)
    return np.einsum("ai,bj,...ijc->...abc", bu, bv, Q)


def standard_form(Q):
    """Reparametrise homogeneous Bézier nets ``Q: (..., 3, 3, 4)`` (Möbius maps of ``u`` and
    ``v``) and rescale so that ``w00 = w20 = w02 = 1``: the same surface patch, the same corners,
    the unique representative that two constructions of one patch can be compared by."""
    Q = np.asarray(Q, dtype=float)
    w = Q[..., 3]
    rho = np.sqrt(w[..., 0, 0] / w[..., 2, 0])
    sig = np.sqrt(w[..., 0, 0] / w[..., 0, 2])
    i = np.arange(3)
    fac = rho[..., None, None] ** i[:, None] * sig[..., None, None] ** i[None, :] / w[..., 0, 0][..., None, None]
    return Q * fac[..., None]


def subdivide(Q, nu: int, nv: int):
    """Exact uniform knot insertion: a Bézier net ``Q: (..., 3, 3, 4)`` as the control net
    ``(..., 2 nu + 1, 2 nv + 1, 4)`` of the same rational surface on knots
    ``(0, 1/nu, ..., 1)`` (each interior knot of multiplicity 2)."""
    def matrix(n):
        rows = []
        for k in range(n):
            a, b = k / n, (k + 1) / n
            for x, y in ((a, a), (a, b), (b, b))[: 3 if k == n - 1 else 2]:
                rows.append([(1 - x) * (1 - y), (1 - x) * y + x * (1 - y), x * y])
        return np.array(rows)
    return np.einsum("ai,bj,...ijc->...abc", matrix(nu), matrix(nv), Q)


@immutable_dataclass("use dataclasses.replace(surface, points=...) or a new NurbsSurface(...)")
@dataclass(frozen=True, eq=False, repr=False)
class NurbsSurface:
    """A rational B-spline surface in COMPAS's vocabulary.

    ``points: (nu, nv, 3)``, ``weights: (nu, nv)`` (all > 0), ``u_knots``/``v_knots`` distinct
    knot values with ``u_mults``/``v_mults`` multiplicities, ``u_degree = v_degree = 2``.  The
    surfaces made here have Bézier spans (interior knots of multiplicity 2) on a uniform
    subdivision of ``[0, 1]``.

    An immutable value: the arrays are read-only copies of the arguments (float, the
    multiplicities int), fields cannot be set (``dataclasses.replace`` gives a changed copy),
    and ``==`` means every array and degree exactly equal (``hash`` agrees).
    """

    points: np.ndarray
    weights: np.ndarray
    u_knots: np.ndarray
    u_mults: np.ndarray
    v_knots: np.ndarray
    v_mults: np.ndarray
    u_degree: int = 2
    v_degree: int = 2

    def __post_init__(self):
        d = self.__dict__
        for name in ("points", "weights", "u_knots", "v_knots"):
            d[name] = frozen(d[name], float)
        for name in ("u_mults", "v_mults"):
            d[name] = frozen(d[name], np.int64)
        d["u_degree"], d["v_degree"] = int(self.u_degree), int(self.v_degree)
        init_memo(self)

    def _values(self) -> tuple:
        return tuple(getattr(self, f.name) for f in fields(self))

    def __eq__(self, other):
        if not isinstance(other, NurbsSurface):
            return NotImplemented
        return self is other or same(self._values(), other._values())

    def __hash__(self):
        return digest(self._values())

    def __repr__(self) -> str:
        nu, nv = self.spans
        return (f"NurbsSurface({self.points.shape[0]}x{self.points.shape[1]} control points, {nu}x{nv} spans, "
                f"degree ({self.u_degree}, {self.v_degree}))")

    @property
    def spans(self) -> tuple[int, int]:
        return len(self.u_knots) - 1, len(self.v_knots) - 1

    def homogeneous(self) -> np.ndarray:
        """``(nu, nv, 4)``."""
        return np.concatenate([self.points * self.weights[..., None], self.weights[..., None]], axis=-1)

    def point_at(self, u, v) -> np.ndarray:
        """Evaluate at parameters ``u, v: (k,)`` → ``(k, 3)``."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        nu, nv = self.spans
        H = self.homogeneous()
        iu = np.clip(np.searchsorted(self.u_knots, u, side="right") - 1, 0, nu - 1)
        iv = np.clip(np.searchsorted(self.v_knots, v, side="right") - 1, 0, nv - 1)
        lu = (u - self.u_knots[iu]) / (self.u_knots[iu + 1] - self.u_knots[iu])
        lv = (v - self.v_knots[iv]) / (self.v_knots[iv + 1] - self.v_knots[iv])
        bu, bv = bernstein(lu), bernstein(lv)
        out = np.zeros((len(u), 4))
        for a in range(3):
            for b in range(3):
                out += (bu[:, a] * bv[:, b])[:, None] * H[2 * iu + a, 2 * iv + b]
        return out[:, :3] / out[:, 3:]


#: control-point indices ``(i, j)`` of each side's three weights, corner k -> k+1 (as
#: :meth:`PatchSet.edge_weights`)
_SIDE_I = np.array([[0, 1, 2], [2, 2, 2], [2, 1, 0], [0, 0, 0]])
_SIDE_J = np.array([[0, 0, 0], [0, 1, 2], [2, 2, 2], [2, 1, 0]])


class PatchSet(Immutable):
    """The cyclide patches of a net: one rational biquadratic Bézier patch per face.

    Attributes
    ----------
    homogeneous: (m, 3, 3, 4) float
        ``(w P, w)`` control net, ``i`` along u (corner 0 → 1), ``j`` along v (corner 0 → 3).
    e, f: (m, 3) float
        Row/column factors of the homogeneous rule.

    An immutable value: the arrays are read-only copies of the arguments, attributes cannot be
    set (build a new ``PatchSet``), ``singular``/``spans`` are computed once into a private
    memo, and ``==`` means the same arrays exactly and the same tolerance.
    """

    _changed_copy = "build a new PatchSet(homogeneous, e, f, tol)"

    def __init__(self, homogeneous, e, f, tol: Tolerance = DEFAULT_TOLERANCE):
        self._set(homogeneous=frozen(homogeneous, float), e=frozen(e, float), f=frozen(f, float), tol=tol)

    def __eq__(self, other):
        if not isinstance(other, PatchSet):
            return NotImplemented
        return self is other or (self.tol == other.tol
                                 and same((self.homogeneous, self.e, self.f), (other.homogeneous, other.e, other.f)))

    def __hash__(self):
        return self._hash

    @memo
    def _hash(self) -> int:
        return hash((digest((self.homogeneous, self.e, self.f)), self.tol))

    def __repr__(self) -> str:
        return f"PatchSet({len(self)} patches)"

    def __len__(self) -> int:
        return len(self.homogeneous)

    @property
    def weights(self) -> np.ndarray:
        """``(m, 3, 3)``."""
        return self.homogeneous[..., 3]

    @memo
    def points(self) -> np.ndarray:
        """``(m, 3, 3, 3)``, read-only; a control point at infinity (weight 0) is ``nan``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.homogeneous[..., :3] / self.homogeneous[..., 3:]

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t, s, faces=None, derivatives: int = 0):
        """Points (and derivatives) on the parameter grid ``t: (a,)`` × ``s: (b,)``.

        Returns ``P: (k, a, b, 3)`` for the selected faces (all by default); with
        ``derivatives=1`` also ``Pu, Pv``; with ``derivatives=2`` also ``Puu, Puv, Pvv``.
        """
        Q = self.homogeneous if faces is None else self.homogeneous[np.asarray(faces)]
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s = np.atleast_1d(np.asarray(s, dtype=float))
        X = evaluate_homogeneous(Q, t, s)
        w = X[..., 3:]
        P = X[..., :3] / w
        if derivatives == 0:
            return P
        Xu = evaluate_homogeneous(Q, t, s, 1, 0)
        Xv = evaluate_homogeneous(Q, t, s, 0, 1)
        Pu = (Xu[..., :3] - P * Xu[..., 3:]) / w
        Pv = (Xv[..., :3] - P * Xv[..., 3:]) / w
        if derivatives == 1:
            return P, Pu, Pv
        Xuu = evaluate_homogeneous(Q, t, s, 2, 0)
        Xuv = evaluate_homogeneous(Q, t, s, 1, 1)
        Xvv = evaluate_homogeneous(Q, t, s, 0, 2)
        Puu = (Xuu[..., :3] - 2 * Pu * Xu[..., 3:] - P * Xuu[..., 3:]) / w
        Pvv = (Xvv[..., :3] - 2 * Pv * Xv[..., 3:] - P * Xvv[..., 3:]) / w
        Puv = (Xuv[..., :3] - Pu * Xv[..., 3:] - Pv * Xu[..., 3:] - P * Xuv[..., 3:]) / w
        return P, Pu, Pv, Puu, Puv, Pvv

    def normals(self, t, s, faces=None):
        """Unit normals ``(k, a, b, 3)`` on the grid (``Pu x Pv``, the side of ``n0``)."""
        _, Pu, Pv = self.evaluate(t, s, faces, derivatives=1)
        n = np.cross(Pu, Pv)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def edge_weights(self) -> np.ndarray:
        """``(m, 4, 3)``: homogeneous weights of each side's arc, from corner k to corner k+1.

        Two faces sharing an edge parametrise it at different speeds; the ratio of their
        ``w2/w0`` gives the Möbius reparametrisation ``t' = r t / ((1 - t) + r t)`` with
        ``r = sqrt((w2'/w0') / (w2/w0))`` (after orienting both the same way).
        """
        w = self.weights
        return np.stack([w[:, :, 0], w[:, 2, :], w[:, ::-1, 2], w[:, 0, ::-1]], axis=1)

    def _side_weights(self, faces, sides) -> np.ndarray:
        """``(k, 3)``: :meth:`edge_weights` of the given faces' sides only (linear in ``k``, not
        in the number of patches: the panel layout asks for one edge at a time)."""
        faces, sides = np.asarray(faces).reshape(-1), np.asarray(sides).reshape(-1)
        return self.weights[faces[:, None], _SIDE_I[sides], _SIDE_J[sides]]

    def edge_homogeneous(self) -> np.ndarray:
        """``(m, 4, 3, 4)``: homogeneous control points of each side, corner k → corner k+1."""
        Q = self.homogeneous
        return np.stack([Q[:, :, 0], Q[:, 2, :], Q[:, ::-1, 2], Q[:, 0, ::-1]], axis=1)

    def side_samples(self, faces, sides, t):
        """Points and unit normals on sides of patches.

        ``faces, sides: (k,) int``, ``t: (k, n)`` arc parameters from corner ``side`` to corner
        ``side + 1`` → ``P, N: (k, n, 3)``.
        """
        faces = np.asarray(faces)
        sides = np.asarray(sides)
        t = np.asarray(t, dtype=float)
        z, o = np.zeros_like(t), np.ones_like(t)
        u = np.select([sides[:, None] == 0, sides[:, None] == 1, sides[:, None] == 2], [t, o, 1 - t], z)
        v = np.select([sides[:, None] == 0, sides[:, None] == 1, sides[:, None] == 2], [z, t, o], 1 - t)
        Q = self.homogeneous[faces]
        bu, bv = bernstein(u), bernstein(v)
        X = np.einsum("kna,knb,kabc->knc", bu, bv, Q)
        Xu = np.einsum("kna,knb,kabc->knc", bernstein(u, 1), bv, Q)
        Xv = np.einsum("kna,knb,kabc->knc", bu, bernstein(v, 1), Q)
        w = X[..., 3:]
        P = X[..., :3] / w
        n = np.cross((Xu[..., :3] - P * Xu[..., 3:]), (Xv[..., :3] - P * Xv[..., 3:]))
        return P, n / np.linalg.norm(n, axis=-1, keepdims=True)

    def shared_edge_ratio(self, X, sx, Y, sy) -> np.ndarray:
        """``rho: (k,)`` relating two faces' parametrisations of their shared arc.

        Face ``X`` runs the arc along its side ``sx`` (parameter ``t``), face ``Y`` along side
        ``sy`` the other way.  With ``tau`` the parameter of Y's side read in X's direction
        (``tau = 1 - t_Y``), the same point has ``t = rho tau / ((1 - tau) + rho tau)``.
        """
        wx = self._side_weights(X, sx)
        wy = self._side_weights(Y, sy)[:, ::-1]
        # wy ∝ (wx0, rho wx1, rho^2 wx2)  =>  rho^2 = (wy2/wy0) / (wx2/wx0);  tau = t/(t + rho(1-t))
        return np.sqrt((wy[:, 2] / wy[:, 0]) / (wx[:, 2] / wx[:, 0]))

    # ------------------------------------------------------------------ validity and splitting
    @memo
    def singular(self) -> np.ndarray:
        """``(m,) bool``: a whole curvature circle collapses to a point (``E`` or ``F`` has a zero
        in ``[0, 1]``)."""
        def has_root(c1, c2):
            # g(t) = (1-t)^2 + 2 c1 t (1-t) + c2 t^2 = a t^2 + b t + 1
            a = 1.0 - 2.0 * c1 + c2
            b = 2.0 * c1 - 2.0
            bad = ~(c2 > self.tol.weight) | ~np.isfinite(c1)
            with np.errstate(divide="ignore", invalid="ignore"):
                tstar = -b / (2.0 * a)
                gmin = 1.0 - b * b / (4.0 * a)
            inside = (a > 0) & (tstar > 0) & (tstar < 1)
            return bad | (inside & (gmin <= self.tol.weight))
        return has_root(self.e[:, 1], self.e[:, 2]) | has_root(self.f[:, 1], self.f[:, 2])

    @memo
    def spans(self) -> np.ndarray:
        """``(m, 2) int``: Bézier spans needed in u and v for all weights to be positive
        (``(1, 1)`` for almost every patch)."""
        m = len(self)
        out = np.zeros((m, 2), dtype=np.int64)
        Q = self.homogeneous
        todo = np.arange(m)
        rel = self.tol.weight
        options = [(1, 1), (2, 1), (1, 2), (2, 2)]
        k = 2
        for _ in range(max(0, self.tol.max_split_depth - 1)):
            k *= 2
            options += [(k, k // 2), (k // 2, k), (k, k)]
        for nu, nv in options:
            if not todo.size:
                break
            w = subdivide(Q[todo], nu, nv)[..., 3] if (nu, nv) != (1, 1) else Q[todo][..., 3]
            scale = np.abs(w).reshape(len(todo), -1).max(axis=1)
            ok = np.all(w.reshape(len(todo), -1) > rel * scale[:, None], axis=1)
            out[todo[ok]] = (nu, nv)
            todo = todo[~ok]
        return out

    def check(self, faces_of=None) -> "PatchSet":
        """Raise :class:`SingularPatchError` / :class:`PatchError` (naming the face) for patches
        that cannot be represented exactly with positive weights; return ``self``."""
        name = (lambda i: i) if faces_of is None else faces_of
        bad = np.nonzero(~np.all(np.isfinite(self.homogeneous.reshape(len(self), -1)), axis=1))[0]
        if bad.size:
            raise PatchError(f"face {name(bad[0])}: the frame gives no finite cyclide patch "
                             "(the tangent plane meets the circle's axis on a boundary tangent)",
                             face=name(bad[0]))
        sing = np.nonzero(self.singular)[0]
        if sing.size:
            raise SingularPatchError(
                f"face {name(sing[0])}: singular cyclide patch (a whole curvature circle collapses to a point);"
                " choose another frame or subdivide the mesh" + (f" ({sing.size} faces)" if sing.size > 1 else ""),
                face=name(sing[0]))
        nos = np.nonzero(self.spans[:, 0] == 0)[0]
        if nos.size:
            raise PatchError(
                f"face {name(nos[0])}: the patch passes through infinity (its weight function vanishes inside"
                " the patch), no split makes its weights positive; choose another frame",
                face=name(nos[0]))
        return self

    def nurbs(self, i: int) -> NurbsSurface:
        """Patch ``i`` as a :class:`NurbsSurface` with positive weights (split where needed)."""
        nu, nv = (int(x) for x in self.spans[i])
        if nu == 0:
            self.check()
        H = self.homogeneous[i] if (nu, nv) == (1, 1) else subdivide(self.homogeneous[i], nu, nv)
        w = H[..., 3]
        pts = H[..., :3] / w[..., None]
        mk = lambda n: (np.linspace(0, 1, n + 1), np.array([3] + [2] * (n - 1) + [3]))  # noqa: E731
        uk, um = mk(nu)
        vk, vm = mk(nv)
        return NurbsSurface(pts, w, uk, um, vk, vm)
