"""Exact OCCT geometry of cyclide patches: rational B-spline surfaces, arcs and pcurves.

Nothing here approximates: a core patch becomes a ``Geom_BSplineSurface`` of degree (2, 2) whose
poles, weights, knots and multiplicities are the core's (:meth:`PatchSet.nurbs`), a boundary arc a
rational quadratic ``Geom_BSplineCurve`` (the patch's own boundary row, knot-inserted where its
weights would not be positive), and the pcurve of an arc on a face its exact iso-line, a straight
segment in the face's ``(u, v)`` square traversed at the Möbius speed ``t -> rho t / ((1 - t) + rho t)``
by a degree-1 rational 2D B-spline with weights ``(1, rho)``.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.occ.faces import patch_surface
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6))
>>> s = patch_surface(net.patches, 0)
>>> (s.UDegree(), s.VDegree(), s.NbUPoles(), s.NbVPoles())
(2, 2, 3, 3)
"""
from __future__ import annotations

import numpy as np
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface
from OCP.Geom2d import Geom2d_BSplineCurve, Geom2d_Line
from OCP.gp import gp_Dir2d, gp_Pnt, gp_Pnt2d
from OCP.TColgp import TColgp_Array1OfPnt, TColgp_Array1OfPnt2d, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal

from ..patches import NurbsSurface, PatchSet, subdivide
from ..tolerance import DEFAULT_TOLERANCE, Tolerance

__all__ = [
    "bspline_surface",
    "patch_surface",
    "patch_surfaces",
    "arc_curve",
    "arc_spans",
    "arc_curves",
    "side_pcurve",
    "surface_nurbs",
    "curve_homogeneous",
]

# (u, v) of corner k of the unit square, corner k -> k+1 being side k of a face
_CORNERS_UV = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))


def _real_array(values) -> TColStd_Array1OfReal:
    arr = TColStd_Array1OfReal(1, len(values))
    for i, x in enumerate(values, 1):
        arr.SetValue(i, float(x))
    return arr


def _int_array(values) -> TColStd_Array1OfInteger:
    arr = TColStd_Array1OfInteger(1, len(values))
    for i, x in enumerate(values, 1):
        arr.SetValue(i, int(x))
    return arr


_BEZIER_KNOTS = None


def _bezier_knots():
    """Knots ``(0, 1)`` and multiplicities ``(3, 3)`` of one quadratic span (built once)."""
    global _BEZIER_KNOTS
    if _BEZIER_KNOTS is None:
        _BEZIER_KNOTS = (_real_array([0.0, 1.0]), _int_array([3, 3]))
    return _BEZIER_KNOTS


def bspline_surface(points, weights, u_knots=None, u_mults=None, v_knots=None, v_mults=None,
                    u_degree: int = 2, v_degree: int = 2) -> Geom_BSplineSurface:
    """A rational ``Geom_BSplineSurface`` from ``points: (nu, nv, 3)`` and ``weights: (nu, nv)``
    (all > 0), distinct knots and multiplicities per direction (default: one Bézier span on
    ``[0, 1]``). The arrays are copied into OCCT as they are."""
    pl = np.asarray(points, dtype=float).tolist()
    wl = np.asarray(weights, dtype=float).tolist()
    return _surface(pl, wl, u_knots, u_mults, v_knots, v_mults, u_degree, v_degree)


def _surface(pl, wl, u_knots=None, u_mults=None, v_knots=None, v_mults=None, u_degree=2, v_degree=2):
    """:func:`bspline_surface` from nested lists ``pl[i][j] = [x, y, z]``, ``wl[i][j]``."""
    nu, nv = len(wl), len(wl[0])
    poles = TColgp_Array2OfPnt(1, nu, 1, nv)
    warr = TColStd_Array2OfReal(1, nu, 1, nv)
    for i in range(nu):
        row, wrow = pl[i], wl[i]
        for j in range(nv):
            x, y, z = row[j]
            poles.SetValue(i + 1, j + 1, gp_Pnt(x, y, z))
            warr.SetValue(i + 1, j + 1, wrow[j])
    if u_knots is None and v_knots is None and nu == nv == 3:
        k, m = _bezier_knots()
        uk, um, vk, vm = k, m, k, m
    else:
        uk, um = _real_array(u_knots), _int_array(u_mults)
        vk, vm = _real_array(v_knots), _int_array(v_mults)
    return Geom_BSplineSurface(poles, warr, uk, vk, um, vm, u_degree, v_degree, False, False)


def patch_surface(patches: PatchSet, i: int) -> Geom_BSplineSurface:
    """Patch ``i`` as a ``Geom_BSplineSurface``: the core's Bézier net when ``spans[i] == (1, 1)``,
    else the exact multi-span B-spline :meth:`PatchSet.nurbs` gives."""
    nu, nv = patches.spans[i]
    if nu == 1 and nv == 1:
        H = patches.homogeneous[i]
        w = H[..., 3]
        return bspline_surface(H[..., :3] / w[..., None], w)
    ns = patches.nurbs(i)
    return bspline_surface(ns.points, ns.weights, ns.u_knots, ns.u_mults, ns.v_knots, ns.v_mults)


def patch_surfaces(patches: PatchSet) -> list:
    """``Geom_BSplineSurface`` of every patch, in face order (the same surfaces as
    :func:`patch_surface`, with the array conversions done once for all patches)."""
    H = patches.homogeneous
    w = H[..., 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        pl = (H[..., :3] / w[..., None]).tolist()
    wl = w.tolist()
    single = np.all(patches.spans == 1, axis=1).tolist()
    return [_surface(pl[i], wl[i]) if single[i] else patch_surface(patches, i) for i in range(len(patches))]


def arc_spans(H, tol: Tolerance = DEFAULT_TOLERANCE) -> np.ndarray:
    """Fewest uniform spans (1, 2, 4, ...) in which each arc ``H: (k, 3, 4)`` has positive
    weights → ``(k,) int`` (1 for arcs under 180 degrees)."""
    H = np.asarray(H, dtype=float).reshape(-1, 3, 4)
    out = np.zeros(len(H), dtype=np.int64)
    todo = np.arange(len(H))
    n = 1
    for _ in range(tol.max_split_depth + 2):
        if not todo.size:
            break
        h = H[todo]
        w = h[..., 3] if n == 1 else subdivide(np.repeat(h[:, :, None, :], 3, axis=2), n, 1)[:, :, 0, 3]
        ok = np.all(w > tol.weight * np.abs(w).max(axis=1, keepdims=True), axis=1)
        out[todo[ok]] = n
        todo = todo[~ok]
        n *= 2
    if todo.size:
        raise ValueError(f"arc {int(todo[0])}: its weights cannot be made positive by knot insertion "
                         "(arc through infinity)")
    return out


def arc_curve(H, tol: Tolerance = DEFAULT_TOLERANCE, spans: int | None = None) -> Geom_BSplineCurve:
    """The exact rational quadratic ``Geom_BSplineCurve`` on ``[0, 1]`` of the homogeneous arc
    ``H: (3, 4)`` (``(w P, w)``); split uniformly (same parametrisation) if a weight is not
    positive (arcs of 180 degrees or more).  ``spans``: the split, if already known
    (:func:`arc_spans`)."""
    H = np.asarray(H, dtype=float)
    n = int(arc_spans(H[None], tol)[0]) if spans is None else int(spans)
    if n > 1:
        H = subdivide(np.repeat(H[:, None, :], 3, axis=1), n, 1)[:, 0]
    return _arc(H.tolist(), n)


def arc_curves(H, tol: Tolerance = DEFAULT_TOLERANCE) -> list:
    """:func:`arc_curve` of every arc ``H: (k, 3, 4)`` (array work done once)."""
    H = np.asarray(H, dtype=float)
    n = arc_spans(H, tol)
    rows = H.tolist()
    return [_arc(rows[i], 1) if n[i] == 1 else arc_curve(H[i], tol, n[i]) for i in range(len(H))]


def _arc(rows, n: int) -> Geom_BSplineCurve:
    k = len(rows)
    poles = TColgp_Array1OfPnt(1, k)
    warr = TColStd_Array1OfReal(1, k)
    for a, row in enumerate(rows, 1):
        w = row[3]
        poles.SetValue(a, gp_Pnt(row[0] / w, row[1] / w, row[2] / w))
        warr.SetValue(a, w)
    if n == 1:
        knots, mults = _bezier_knots()
    else:
        knots = _real_array(np.linspace(0.0, 1.0, n + 1))
        mults = _int_array([3] + [2] * (n - 1) + [3])
    return Geom_BSplineCurve(poles, warr, knots, mults, 2, False)


_LINES = {}
_LINEAR_KNOTS = None


def side_pcurve(side: int, reverse: bool = False, rho: float = 1.0, exact_line: float = 0.0):
    """The pcurve ``[0, 1] -> (u, v)`` of side ``side`` of a face (corner ``side`` to ``side+1``).

    With ``reverse`` the edge runs the other way (from corner ``side + 1`` to ``side``); ``rho``
    is the Möbius speed: the pcurve reaches the fraction ``rho t / ((1 - t) + rho t)`` of the
    segment at edge parameter ``t`` (a rational linear B-spline with weights ``(1, rho)``).  When
    ``|rho - 1| <= exact_line`` a ``Geom2d_Line`` (unit speed, the segment has length 1) is used.
    """
    if abs(rho - 1.0) <= exact_line:
        key = (side, bool(reverse))
        if key not in _LINES:  # gp values are copied into each new line
            a, b = _CORNERS_UV[side], _CORNERS_UV[(side + 1) % 4]
            if reverse:
                a, b = b, a
            _LINES[key] = (gp_Pnt2d(a[0], a[1]), gp_Dir2d(b[0] - a[0], b[1] - a[1]))
        return Geom2d_Line(*_LINES[key])
    a, b = _CORNERS_UV[side], _CORNERS_UV[(side + 1) % 4]
    if reverse:
        a, b = b, a
    poles = TColgp_Array1OfPnt2d(1, 2)
    poles.SetValue(1, gp_Pnt2d(a[0], a[1]))
    poles.SetValue(2, gp_Pnt2d(b[0], b[1]))
    warr = TColStd_Array1OfReal(1, 2)
    warr.SetValue(1, 1.0)
    warr.SetValue(2, float(rho))
    global _LINEAR_KNOTS
    if _LINEAR_KNOTS is None:  # copied by the constructor: built once
        _LINEAR_KNOTS = (_real_array([0.0, 1.0]), _int_array([2, 2]))
    return Geom2d_BSplineCurve(poles, warr, *_LINEAR_KNOTS, 1, False)


def surface_nurbs(surface) -> NurbsSurface:
    """Read a ``Geom_BSplineSurface`` back into a :class:`NurbsSurface` (for checks and round
    trips): poles ``(nu, nv, 3)``, weights ``(nu, nv)``, distinct knots and multiplicities."""
    nu, nv = surface.NbUPoles(), surface.NbVPoles()
    P = np.empty((nu, nv, 3))
    W = np.empty((nu, nv))
    for i in range(nu):
        for j in range(nv):
            p = surface.Pole(i + 1, j + 1)
            P[i, j] = (p.X(), p.Y(), p.Z())
            W[i, j] = surface.Weight(i + 1, j + 1)
    uk = np.array([surface.UKnot(i + 1) for i in range(surface.NbUKnots())])
    um = np.array([surface.UMultiplicity(i + 1) for i in range(surface.NbUKnots())])
    vk = np.array([surface.VKnot(i + 1) for i in range(surface.NbVKnots())])
    vm = np.array([surface.VMultiplicity(i + 1) for i in range(surface.NbVKnots())])
    return NurbsSurface(P, W, uk, um, vk, vm, surface.UDegree(), surface.VDegree())


def curve_homogeneous(curve) -> np.ndarray:
    """Homogeneous poles ``(k, 4)`` = ``(w P, w)`` of a ``Geom_BSplineCurve``."""
    out = np.empty((curve.NbPoles(), 4))
    for a in range(curve.NbPoles()):
        p = curve.Pole(a + 1)
        w = curve.Weight(a + 1)
        out[a] = (w * p.X(), w * p.Y(), w * p.Z(), w)
    return out
