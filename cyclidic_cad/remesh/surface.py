"""Smooth parametric surfaces that principal remeshing starts from.

A :class:`Surface` is ``x(u, v)`` on a parameter rectangle, optionally trimmed to an *outline*
polygon in the parameter plane (the part of the rectangle that is the designer's surface).  Every
surface gives its first and second derivatives, which is all that principal directions need:

* :class:`FunctionSurface` wraps a Python callable ``f(u, v) -> xyz`` (derivatives by
  fourth-order central differences unless the callable supplies them);
* :class:`BSplineSurface` is a (rational) tensor-product B-spline with exact derivatives (from a
  STEP/IGES/BREP face through :mod:`cyclidic_cad.occ`, from FreeCAD's ``Part`` in the workbench,
  or fitted to a mesh by :mod:`cyclidic_cad.remesh.fit`).

>>> import numpy as np
>>> s = FunctionSurface(lambda u, v: np.stack([u, v, u * v], -1), ((-1, 1), (-1, 1)))
>>> d = s.derivatives(np.array([0.5]), np.array([0.25]))
>>> (np.round(d[0], 6) + 0.0).tolist()    # x, x_u, x_v, x_uu, x_uv, x_vv at (0.5, 0.25)
[[0.5, 0.25, 0.125], [1.0, 0.0, 0.25], [0.0, 1.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
"""
from __future__ import annotations

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["Surface", "FunctionSurface", "BSplineSurface", "ExtendedSurface", "SurfaceError", "points_in_polygon"]


class SurfaceError(CyclidicInputError):
    """A surface that cannot be remeshed: bad domain, NaN values, singular parametrisation."""


def points_in_polygon(p, polygon) -> np.ndarray:
    """``(k,) bool``: which points ``p: (k, 2)`` lie inside ``polygon: (n, 2)`` (even-odd rule,
    implicitly closed)."""
    p = np.asarray(p, dtype=float).reshape(-1, 2)
    q = np.asarray(polygon, dtype=float)
    a, b = q, np.roll(q, -1, axis=0)
    out = np.zeros(len(p), dtype=bool)
    chunk = max(1, 2_000_000 // max(len(q), 1))       # points x edges kept to a few million
    for i in range(0, len(p), chunk):
        x, y = p[i:i + chunk, 0:1], p[i:i + chunk, 1:2]
        cond = (a[None, :, 1] > y) != (b[None, :, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
        out[i:i + chunk] = (np.count_nonzero(cond & (x < xi), axis=1) % 2) == 1
    return out


class Surface:
    """A smooth surface ``x(u, v)`` on ``domain = ((u0, u1), (v0, v1))``.

    Parameters
    ----------
    domain:
        The parameter rectangle.
    outline: (k, 2) float, optional
        A polygon in the parameter plane bounding the part of the rectangle that belongs to the
        surface (a trimmed face, the parameter image of a mesh's boundary).  ``None``: the whole
        rectangle.
    name:
        Used in messages and reports.

    Subclasses implement :meth:`derivatives`.
    """

    def __init__(self, domain, outline=None, name: str = "surface"):
        d = np.asarray(domain, dtype=float)
        if d.shape != (2, 2) or not np.all(np.isfinite(d)) or not np.all(d[:, 1] > d[:, 0]):
            raise SurfaceError(f"domain must be ((u0, u1), (v0, v1)) with u0 < u1 and v0 < v1, got {domain!r}",
                               parameter="domain")
        self.domain = d
        if outline is not None:
            outline = np.asarray(outline, dtype=float)
            if outline.ndim != 2 or outline.shape[1] != 2 or len(outline) < 3 or not np.all(np.isfinite(outline)):
                raise SurfaceError("outline must be a polygon (k >= 3, 2) of finite parameter points",
                                   parameter="outline")
        self.outline = outline
        #: ``(k, 3)``, optional: where the outline's vertices are in space, when that is not their
        #: image on the surface (a mesh's boundary, which a fit passes near): the outline that
        #: trims a net (:meth:`cyclidic_cad.outline.Outline.of_surface`)
        self.outline_points = None
        #: ``list of (k, 2)``: holes of the region (a CAD face's inner wires), polygons in the
        #: parameter plane inside the outline
        self.holes = []
        self.name = name

    # ------------------------------------------------------------------ evaluation
    def derivatives(self, u, v) -> np.ndarray:
        """``(k, 6, 3)``: ``x, x_u, x_v, x_uu, x_uv, x_vv`` at ``u, v: (k,)``."""
        raise NotImplementedError

    def points(self, u, v) -> np.ndarray:
        """``(k, 3)`` surface points."""
        return self.derivatives(u, v)[:, 0]

    def normals(self, u, v) -> np.ndarray:
        """``(k, 3)`` unit normals ``x_u x x_v / |x_u x x_v|``."""
        d = self.derivatives(u, v)
        n = np.cross(d[:, 1], d[:, 2])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    # ------------------------------------------------------------------ region
    def inside(self, u, v) -> np.ndarray:
        """``(k,) bool``: inside the rectangle and the outline, outside the holes."""
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        (u0, u1), (v0, v1) = self.domain
        ok = (u >= u0) & (u <= u1) & (v >= v0) & (v <= v1)
        if self.outline is not None:
            ok &= points_in_polygon(np.stack([u, v], -1), self.outline).reshape(u.shape)
        for h in getattr(self, "holes", ()):
            ok &= ~points_in_polygon(np.stack([u, v], -1), h).reshape(u.shape)
        return ok

    def without_outline(self) -> "Surface":
        """The same surface on its whole parameter rectangle (a shallow copy)."""
        import copy
        other = copy.copy(self)
        other.outline = None
        other.holes = []
        return other

    def boundary(self) -> np.ndarray:
        """``(k, 2)``: the region's boundary polygon in the parameter plane."""
        if self.outline is not None:
            return self.outline
        (u0, u1), (v0, v1) = self.domain
        return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])

    def continued(self, u, v) -> np.ndarray:
        """``(k, 6, 3)``: as :meth:`derivatives`, also outside the parameter rectangle, where the
        surface is continued by its second-order Taylor polynomial at the nearest rectangle point
        (``C2`` across the rectangle's sides).  Subclasses continue it by their own formula."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        (u0, u1), (v0, v1) = self.domain
        cu, cv = np.clip(u, u0, u1), np.clip(v, v0, v1)
        d = self.derivatives(cu, cv)
        a, b = (u - cu)[:, None], (v - cv)[:, None]
        x, xu, xv, xuu, xuv, xvv = (d[:, i] for i in range(6))
        return np.stack([x + a * xu + b * xv + 0.5 * (a * a * xuu + 2 * a * b * xuv + b * b * xvv),
                         xu + a * xuu + b * xuv, xv + a * xuv + b * xvv, xuu, xuv, xvv], axis=1)

    def extended(self, margin: float) -> "ExtendedSurface":
        """This surface continued ``margin`` (a length in space) beyond its parameter rectangle on
        every side, its region unchanged (:class:`ExtendedSurface`): where quads may overhang
        the outline, to be trimmed by it."""
        return ExtendedSurface(self, margin)

    def sample(self, n: int = 64):
        """A regular ``n x n`` parameter grid over the domain: ``(u (n, n), v (n, n), inside (n, n))``."""
        (u0, u1), (v0, v1) = self.domain
        u, v = np.meshgrid(np.linspace(u0, u1, n), np.linspace(v0, v1, n), indexing="ij")
        return u, v, self.inside(u.ravel(), v.ravel()).reshape(n, n)

    def bounding_box(self, n: int = 64) -> np.ndarray:
        """``(2, 3)``: min and max corner of the sampled region."""
        u, v, ins = self.sample(n)
        p = self.points(u[ins], v[ins])
        return np.array([p.min(axis=0), p.max(axis=0)])

    @property
    def scale(self) -> float:
        """The sampled region's bounding-box diagonal (the length unit of relative tolerances)."""
        b = self.bounding_box()
        return float(np.linalg.norm(b[1] - b[0]))

    def area(self, n: int = 200) -> float:
        """Area of the region: midpoint rule on an ``n x n`` grid of cells (cells whose centre is
        inside count)."""
        (u0, u1), (v0, v1) = self.domain
        du, dv = (u1 - u0) / n, (v1 - v0) / n
        uc, vc = np.meshgrid(u0 + du * (np.arange(n) + 0.5), v0 + dv * (np.arange(n) + 0.5), indexing="ij")
        uc, vc = uc.ravel(), vc.ravel()
        ins = self.inside(uc, vc)
        d = self.derivatives(uc[ins], vc[ins])
        return float(np.linalg.norm(np.cross(d[:, 1], d[:, 2]), axis=1).sum() * du * dv)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, domain={self.domain.tolist()})"


class FunctionSurface(Surface):
    """A surface given by a Python callable.

    Parameters
    ----------
    function:
        ``f(u, v) -> (k, 3)`` for parameter arrays ``u, v: (k,)``.  A callable that only takes
        scalars is accepted too (it is called point by point).
    domain, outline, name:
        As for :class:`Surface`.
    derivatives:
        Optional ``g(u, v) -> (k, 6, 3)`` giving ``x, x_u, x_v, x_uu, x_uv, x_vv`` exactly.
        Without it derivatives come from fourth-order central differences with step
        ``step`` (default ``1e-3`` of each parameter range), which are accurate to about 1e-9 of
        the surface's size for smooth functions.
    """

    def __init__(self, function, domain, outline=None, name: str = "function", derivatives=None,
                 step: float | None = None):
        super().__init__(domain, outline, name)
        if not callable(function):
            raise SurfaceError("function must be callable as f(u, v) -> xyz", parameter="function")
        self.function = function
        self._derivatives = derivatives
        span = self.domain[:, 1] - self.domain[:, 0]
        self.step = span * (1e-3 if step is None else step)

    def _f(self, u, v) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        try:
            out = np.asarray(self.function(u, v), dtype=float)
            if out.shape != u.shape + (3,):
                raise ValueError
        except (TypeError, ValueError):
            out = np.array([np.asarray(self.function(float(a), float(b)), dtype=float).reshape(3)
                            for a, b in zip(u.ravel(), v.ravel())]).reshape(u.shape + (3,))
        if not np.all(np.isfinite(out)):
            k = int(np.nonzero(~np.all(np.isfinite(out.reshape(-1, 3)), axis=1))[0][0])
            raise SurfaceError(f"surface {self.name!r} is not finite at (u, v) = "
                               f"({u.ravel()[k]:.6g}, {v.ravel()[k]:.6g})", parameter="function")
        return out

    def continued(self, u, v) -> np.ndarray:
        """The callable itself outside the rectangle where it is finite there, else the Taylor
        continuation of :meth:`Surface.continued`."""
        try:
            with np.errstate(all="ignore"):
                return self.derivatives(u, v)
        except (SurfaceError, ArithmeticError, ValueError):
            return Surface.continued(self, u, v)

    def derivatives(self, u, v) -> np.ndarray:
        u = np.atleast_1d(np.asarray(u, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        if self._derivatives is not None:
            return np.asarray(self._derivatives(u, v), dtype=float).reshape(len(u), 6, 3)
        hu, hv = self.step
        # 17 points: the centre, +-1 and +-2 steps along u and along v (fourth-order first and
        # second derivatives), and the four diagonal corners at 1 and at 2 steps (the mixed
        # derivative, Richardson-extrapolated to fourth order)
        o = np.array([[0, 0], [-2, 0], [-1, 0], [1, 0], [2, 0], [0, -2], [0, -1], [0, 1], [0, 2],
                      [1, 1], [1, -1], [-1, 1], [-1, -1], [2, 2], [2, -2], [-2, 2], [-2, -2]], dtype=float)
        U = (u[:, None] + o[None, :, 0] * hu).reshape(-1)
        V = (v[:, None] + o[None, :, 1] * hv).reshape(-1)
        F = self._f(U, V).reshape(len(u), len(o), 3)
        x = F[:, 0]
        d1 = np.array([1.0, -8.0, 8.0, -1.0]) / 12.0           # at -2, -1, +1, +2
        d2 = np.array([-1.0, 16.0, 16.0, -1.0]) / 12.0
        xu = np.einsum("i,kic->kc", d1, F[:, 1:5]) / hu
        xv = np.einsum("i,kic->kc", d1, F[:, 5:9]) / hv
        xuu = (np.einsum("i,kic->kc", d2, F[:, 1:5]) - 2.5 * x) / hu ** 2
        xvv = (np.einsum("i,kic->kc", d2, F[:, 5:9]) - 2.5 * x) / hv ** 2
        m1 = (F[:, 9] - F[:, 10] - F[:, 11] + F[:, 12]) / (4 * hu * hv)
        m2 = (F[:, 13] - F[:, 14] - F[:, 15] + F[:, 16]) / (16 * hu * hv)
        xuv = (4.0 * m1 - m2) / 3.0
        return np.stack([x, xu, xv, xuu, xuv, xvv], axis=1)


def basis_functions(knots, degree: int, x, derivatives: int = 2):
    """Non-zero B-spline basis functions and their derivatives at ``x: (k,)``.

    Returns ``(span (k,) int, N (k, derivatives + 1, degree + 1))``: ``N[:, d, a]`` is the
    ``d``-th derivative of basis function ``span - degree + a`` (the Cox–de Boor recursion with
    derivatives of Piegl & Tiller's *The NURBS Book*, A2.3, vectorised over the points)."""
    t = np.asarray(knots, dtype=float)
    x = np.asarray(x, dtype=float)
    p = int(degree)
    n = len(t) - p - 1
    span = np.clip(np.searchsorted(t, x, side="right") - 1, p, n - 1)
    k = len(x)
    left = np.zeros((k, p + 1))
    right = np.zeros((k, p + 1))
    ndu = np.zeros((k, p + 1, p + 1))
    ndu[:, 0, 0] = 1.0
    for j in range(1, p + 1):
        left[:, j] = x - t[span + 1 - j]
        right[:, j] = t[span + j] - x
        saved = np.zeros(k)
        for r in range(j):
            ndu[:, j, r] = right[:, r + 1] + left[:, j - r]          # lower triangle: knot differences
            with np.errstate(divide="ignore", invalid="ignore"):
                temp = np.where(ndu[:, j, r] != 0, ndu[:, r, j - 1] / ndu[:, j, r], 0.0)
            ndu[:, r, j] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        ndu[:, j, j] = saved
    D = min(int(derivatives), p)
    out = np.zeros((k, int(derivatives) + 1, p + 1))
    out[:, 0] = ndu[:, :, p]
    a = np.zeros((k, 2, p + 1))
    for r in range(p + 1):
        a[:] = 0.0
        s1, s2 = 0, 1
        a[:, 0, 0] = 1.0
        for d in range(1, D + 1):
            dd = np.zeros(k)
            rk, pk = r - d, p - d
            if r >= d:
                with np.errstate(divide="ignore", invalid="ignore"):
                    a[:, s2, 0] = np.where(ndu[:, pk + 1, rk] != 0, a[:, s1, 0] / ndu[:, pk + 1, rk], 0.0)
                dd = a[:, s2, 0] * ndu[:, rk, pk]
            j1 = 1 if rk >= -1 else -rk
            j2 = d - 1 if r - 1 <= pk else p - r
            for j in range(j1, j2 + 1):
                with np.errstate(divide="ignore", invalid="ignore"):
                    a[:, s2, j] = np.where(ndu[:, pk + 1, rk + j] != 0,
                                           (a[:, s1, j] - a[:, s1, j - 1]) / ndu[:, pk + 1, rk + j], 0.0)
                dd = dd + a[:, s2, j] * ndu[:, rk + j, pk]
            if r <= pk:
                with np.errstate(divide="ignore", invalid="ignore"):
                    a[:, s2, d] = np.where(ndu[:, pk + 1, r] != 0, -a[:, s1, d - 1] / ndu[:, pk + 1, r], 0.0)
                dd = dd + a[:, s2, d] * ndu[:, r, pk]
            out[:, d, r] = dd
            s1, s2 = s2, s1
    fac = float(p)
    for d in range(1, D + 1):
        out[:, d] *= fac
        fac *= p - d
    return span, out


class BSplineSurface(Surface):
    """A (rational) tensor-product B-spline surface with exact derivatives.

    Parameters
    ----------
    poles: (nu, nv, 3) float
        Control points.
    weights: (nu, nv) float, optional
        Positive weights (``None``: polynomial).
    u_knots, v_knots: 1-D float
        Full (non-decreasing) knot vectors, ``len = n + degree + 1``.
    u_degree, v_degree:
        Degrees.
    outline, name:
        As for :class:`Surface`; the domain is the knot vectors' valid range.
    """

    def __init__(self, poles, u_knots, v_knots, u_degree: int, v_degree: int, weights=None, outline=None,
                 name: str = "bspline"):
        P = np.asarray(poles, dtype=float)
        tu = np.asarray(u_knots, dtype=float)
        tv = np.asarray(v_knots, dtype=float)
        pu, pv = int(u_degree), int(v_degree)
        if P.ndim != 3 or P.shape[2] != 3 or not np.all(np.isfinite(P)):
            raise SurfaceError("poles must be a finite (nu, nv, 3) array", parameter="poles")
        if len(tu) != P.shape[0] + pu + 1 or len(tv) != P.shape[1] + pv + 1 or np.any(np.diff(tu) < 0) \
                or np.any(np.diff(tv) < 0):
            raise SurfaceError(f"knot vectors do not fit {P.shape[0]} x {P.shape[1]} poles of degree ({pu}, {pv})",
                               parameter="knots")
        W = np.ones(P.shape[:2]) if weights is None else np.asarray(weights, dtype=float)
        if W.shape != P.shape[:2] or not np.all(W > 0):
            raise SurfaceError("weights must be positive, one per pole", parameter="weights")
        super().__init__(((tu[pu], tu[-pu - 1]), (tv[pv], tv[-pv - 1])), outline, name)
        self.poles, self.weights = P, W
        self.u_knots, self.v_knots, self.u_degree, self.v_degree = tu, tv, pu, pv
        self.rational = weights is not None and not np.allclose(W, W.flat[0])
        self._homogeneous = np.concatenate([P * W[..., None], W[..., None]], axis=-1)   # (nu, nv, 4)

    @classmethod
    def from_knots_mults(cls, poles, u_knots, u_mults, v_knots, v_mults, u_degree, v_degree, weights=None, **kw):
        """From distinct knots and multiplicities (OCCT's, FreeCAD's and COMPAS's vocabulary)."""
        tu = np.repeat(np.asarray(u_knots, dtype=float), np.asarray(u_mults, dtype=int))
        tv = np.repeat(np.asarray(v_knots, dtype=float), np.asarray(v_mults, dtype=int))
        return cls(poles, tu, tv, u_degree, v_degree, weights, **kw)

    @classmethod
    def from_nurbs(cls, nurbs, **kw) -> "BSplineSurface":
        """From a :class:`cyclidic_cad.patches.NurbsSurface` (e.g. a cyclide patch)."""
        return cls.from_knots_mults(nurbs.points, nurbs.u_knots, nurbs.u_mults, nurbs.v_knots, nurbs.v_mults,
                                    nurbs.u_degree, nurbs.v_degree, nurbs.weights, **kw)

    def continued(self, u, v) -> np.ndarray:
        """Outside the knot range: the end spans' polynomials (or rational functions) continued."""
        return self._evaluate(np.atleast_1d(np.asarray(u, dtype=float)), np.atleast_1d(np.asarray(v, dtype=float)))

    def derivatives(self, u, v) -> np.ndarray:
        (u0, u1), (v0, v1) = self.domain
        u = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), u0, u1)
        v = np.clip(np.atleast_1d(np.asarray(v, dtype=float)), v0, v1)
        return self._evaluate(u, v)

    def _evaluate(self, u, v) -> np.ndarray:
        H = self._homogeneous
        pu, pv = self.u_degree, self.v_degree
        su, Nu = basis_functions(self.u_knots, pu, u)
        sv, Nv = basis_functions(self.v_knots, pv, v)
        iu = (su - pu)[:, None] + np.arange(pu + 1)                   # (k, pu+1)
        iv = (sv - pv)[:, None] + np.arange(pv + 1)
        C = H[iu[:, :, None], iv[:, None, :]]                          # (k, pu+1, pv+1, 4)

        def ev(a, b):
            return np.einsum("ki,kj,kijc->kc", Nu[:, a], Nv[:, b], C)

        A, Au, Av, Auu, Auv, Avv = ev(0, 0), ev(1, 0), ev(0, 1), ev(2, 0), ev(1, 1), ev(0, 2)
        w, wu, wv, wuu, wuv, wvv = (X[:, 3:] for X in (A, Au, Av, Auu, Auv, Avv))
        x = A[:, :3] / w
        xu = (Au[:, :3] - wu * x) / w
        xv = (Av[:, :3] - wv * x) / w
        xuu = (Auu[:, :3] - 2 * wu * xu - wuu * x) / w
        xvv = (Avv[:, :3] - 2 * wv * xv - wvv * x) / w
        xuv = (Auv[:, :3] - wu * xv - wv * xu - wuv * x) / w
        return np.stack([x, xu, xv, xuu, xuv, xvv], axis=1)


class ExtendedSurface(Surface):
    """``base`` on its parameter rectangle grown by ``margin`` (a length in space; in each
    parameter by ``margin`` over the median speed ``|x_u|`` or ``|x_v|``), evaluated there by
    :meth:`Surface.continued`; its region (``inside``, ``outline``, ``area``) is ``base``'s.

    >>> import numpy as np
    >>> s = FunctionSurface(lambda u, v: np.stack([u, v, 0 * u], -1), ((0, 1), (0, 1)))
    >>> e = s.extended(0.5)
    >>> np.round(e.domain, 9).tolist(), bool(e.inside(np.array([1.2]), np.array([0.5]))[0])
    ([[-0.5, 1.5], [-0.5, 1.5]], False)
    """

    def __init__(self, base: Surface, margin: float):
        if not (np.isfinite(margin) and margin >= 0):
            raise SurfaceError(f"margin must be a length >= 0, got {margin!r}", parameter="margin")
        su, sv, _ = base.sample(17)
        d = base.derivatives(su.ravel(), sv.ravel())
        speed = np.array([np.median(np.linalg.norm(d[:, 1], axis=1)), np.median(np.linalg.norm(d[:, 2], axis=1))])
        grow = margin / np.maximum(speed, 1e-300)
        dom = np.asarray(base.domain, dtype=float)
        super().__init__(((dom[0, 0] - grow[0], dom[0, 1] + grow[0]), (dom[1, 0] - grow[1], dom[1, 1] + grow[1])),
                         base.boundary(), base.name)
        self.outline_points = getattr(base, "outline_points", None)
        self.holes = list(getattr(base, "holes", ()))
        self.base = base
        self.margin = float(margin)

    def derivatives(self, u, v) -> np.ndarray:
        (u0, u1), (v0, v1) = self.domain
        u = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), u0, u1)
        v = np.clip(np.atleast_1d(np.asarray(v, dtype=float)), v0, v1)
        return self.base.continued(u, v)

    def continued(self, u, v) -> np.ndarray:
        return self.base.continued(u, v)

    def extended(self, margin: float) -> "ExtendedSurface":
        return ExtendedSurface(self.base, margin)
