"""Mesh in, smooth surface out: a cubic B-spline fitted to a disk-topology polygon mesh.

:func:`fit_surface` turns the mesh a designer brings (triangles, quads, polygons) into a
:class:`~cyclidic_cad.remesh.surface.BSplineSurface` that principal remeshing can trace
curvature lines on.  Three steps:

1. **Parametrisation** of the mesh's vertices in the plane (the mesh must be a topological disk):
   the projection on the best-fit plane where that is injective and the surface is tilted by at
   most 60 degrees from that plane (``"plane"``, exact for height fields and fast), otherwise
   least-squares conformal maps (``"lscm"``, Lévy et al. 2002, free boundary, two pinned
   vertices), and if that folds, Floater's mean-value (Tutte) map onto a circle, which is
   injective by construction (``"harmonic"``).  Every map is checked: no flipped or zero-area
   triangle, angles around interior vertices summing to 2 pi, a simple boundary polygon.
2. **Normalisation**: the parameter points are rotated onto their principal axes (u along the
   longer one, orientation kept so that ``x_u x x_v`` points the way the mesh's faces do), scaled
   so that the parameter area equals the mesh's area (u, v are lengths in model units) and moved
   so that the parameter rectangle starts at (0, 0).
3. **Fit**: clamped uniform cubic B-spline on that rectangle minimising

   ``sum_i a_i |x(u_i, v_i) - p_i|^2 + lambda * E_m(x)``,
   ``E_m = integral over the rectangle of sum_j C(m, j) |d^m x / du^(m-j) dv^j|^2 du dv``

   with ``a_i`` the vertex areas (a third of the adjacent triangles' areas, so the data term is
   an area integral and does not depend on how densely a region is meshed), ``m = order``
   (default 3; ``order=2`` is the thin-plate energy) and

   ``lambda = (smoothing * h)^(2 m)``,  ``h`` = the mesh's mean edge length.

   The smoothing term is a low-pass filter: a ripple of wavelength ``L`` keeps the fraction
   ``1 / (1 + (2 pi smoothing h / L)^(2 m))`` of its amplitude.  With the defaults
   (``smoothing = 1.5``, ``m = 3``) a facet- or noise-scale ripple (``L = 2 h``, the finest a
   mesh can carry) is damped by 1/11,000, one of ``L = 4 h`` by 1/170, while ripples longer than
   ``20 h`` keep 99 % of their amplitude.
   Why third order by default: the thin-plate energy's free-boundary conditions force
   ``x_nn = 0`` at the edge of the data, so near the mesh boundary a thin-plate fit flattens
   every curved surface (measured: up to 0.3 edge lengths off a sphere cap at smoothing 1, and
   10 degrees of principal-direction error on a noisy torus); the third-order energy vanishes on
   all quadrics (a paraboloid is reproduced to 1e-14) and only bends the third derivatives
   near the boundary.  Control points outside the data region follow from the smoothing term
   alone.

Resolution: unless given, the knot spans are squares of side ``sqrt(9 * A / n)`` (``A`` the
parameter area of the mesh, ``n`` its vertex count), i.e. about nine mesh vertices per span
(span ~ 3 edges on a quad grid: finer than the filter passes), at most 256 spans per direction.

>>> import numpy as np
>>> from cyclidic_cad.remesh.polymesh import PolygonMesh
>>> u, v = np.meshgrid(np.linspace(-1, 1, 13), np.linspace(-1, 1, 13), indexing="ij")
>>> P = np.stack([u, v, 0.2 * (u * u - v * v)], -1).reshape(-1, 3)
>>> i = np.arange(12 * 13).reshape(12, 13)[:, :12].ravel()
>>> f = fit_surface(PolygonMesh(P, np.stack([i, i + 13, i + 14, i + 1], 1)))
>>> f.surface.u_degree, f.parametrization, bool(f.fit_error.max_relative < 1e-3)
(3, 'plane', True)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .polymesh import PolygonMesh
from .surface import BSplineSurface

__all__ = ["fit_surface", "FittedSurface", "FitError", "parametrize", "DEFAULT_SMOOTHING", "SMOOTHING_LADDER",
           "AUTO_RMS",
           "VERTICES_PER_SPAN", "MAX_SPANS"]

DEFAULT_SMOOTHING = 1.5
SMOOTHING_LADDER = (1.5, 1.0, 0.7, 0.5, 0.35, 0.25)
AUTO_RMS = 0.1
VERTICES_PER_SPAN = 9.0
MAX_SPANS = 256
PLANE_MAX_TILT = math.radians(60.0)


@dataclass(frozen=True)
class FitError:
    """Distances of the mesh vertices from the fitted surface at their parameters,
    ``|x(u_i, v_i) - p_i|`` (an upper bound of each vertex's distance from the surface)."""

    max: float
    rms: float
    max_relative: float
    rms_relative: float


@dataclass
class FittedSurface:
    """The result of :func:`fit_surface`.

    Attributes
    ----------
    surface: BSplineSurface
        Cubic, non-rational, clamped knots; its ``outline`` is ``outline`` so that
        ``surface.inside(u, v)`` is the mesh's region.
    uv: (n, 2) float
        Parameter of every mesh vertex (unused vertices: NaN).
    outline: (b, 2) float
        Parameter image of the mesh's boundary loop (in the mesh's boundary order).
    mesh: PolygonMesh
        The input (a mesh with several boundary loops and no handles: cut open into a disk,
        :meth:`PolygonMesh.cut_to_disk`, its seams' vertices doubled).
    fit_error: FitError
    parametrization: str
        ``"plane"``, ``"lscm"`` or ``"harmonic"``: the map that was used.
    smoothing, lam:
        The smoothing factor and the resulting weight ``lambda`` of the thin-plate term.
    seams: list of (k,) int
        Where the input was cut open (vertex paths of the input mesh), if it was.
    """

    surface: BSplineSurface
    uv: np.ndarray
    outline: np.ndarray
    mesh: PolygonMesh
    fit_error: FitError
    parametrization: str
    smoothing: float
    lam: float
    seams: list = field(default_factory=list)

    def mesh_distance(self, n: int = 100):
        """Distances from surface points on an ``n x n`` parameter grid inside the outline to the
        mesh (exact point-triangle distances, :func:`~cyclidic_cad.remesh.distance.point_mesh_distance`):
        ``(max, rms, points (k, 3), distances (k,))``."""
        from .distance import point_mesh_distance
        u, v, ins = self.surface.sample(n)
        p = self.surface.points(u[ins], v[ins])
        d, _, _ = point_mesh_distance(p, self.mesh.vertices, self.mesh.triangles())
        return float(d.max()), float(np.sqrt(np.mean(d * d))), p, d


# ---------------------------------------------------------------------- checks
def check_disk(mesh: PolygonMesh) -> np.ndarray:
    """The boundary loop of a disk-topology mesh; ``MeshError`` saying what else it is."""
    loops = mesh.boundary_loops()
    if not loops:
        raise MeshError(f"{mesh.name}: the mesh is closed (it has no boundary); fitting needs a disk-like patch: cut "
                        "it open or split it into patches", parameter="mesh")
    if len(loops) > 1:
        raise MeshError(f"{mesh.name}: the mesh has {len(loops)} boundary loops (of {', '.join(str(len(x)) for x in loops)}"
                        f" edges); fitting needs a disk with one boundary loop (holes must be filled or the mesh cut "
                        "into disk patches)", parameter="mesh", vertex=int(loops[1][0]))
    if mesh.n_components != 1:
        raise MeshError(f"{mesh.name}: the mesh has {mesh.n_components} separate pieces; fit them one by one",
                        parameter="mesh")
    chi = mesh.euler_characteristic
    if chi != 1:
        raise MeshError(f"{mesh.name}: the mesh has one boundary loop but Euler characteristic {chi} (a disk has 1): "
                        f"it has handles (genus {(1 - chi) // 2}); cut it into disk patches", parameter="mesh")
    return loops[0]


def _signed_areas(uv, T):
    a, b, c = uv[T[:, 0]], uv[T[:, 1]], uv[T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _segments_cross(p, q, chunk=512):
    """Whether any two non-adjacent edges of the closed polygon ``p -> q`` (``(b, 2)`` each) cross."""
    b = len(p)
    for s in range(0, b, chunk):
        i = np.arange(s, min(b, s + chunk))[:, None]
        j = np.arange(b)[None, :]
        m = (j > i + 1) & ~((i == 0) & (j == b - 1))
        if not np.any(m):
            continue
        ii, jj = np.broadcast_arrays(i, j)
        ii, jj = ii[m], jj[m]
        a1, a2, b1, b2 = p[ii], q[ii], p[jj], q[jj]

        def orient(x, y, z):
            return np.sign((y[:, 0] - x[:, 0]) * (z[:, 1] - x[:, 1]) - (y[:, 1] - x[:, 1]) * (z[:, 0] - x[:, 0]))

        o1, o2, o3, o4 = orient(a1, a2, b1), orient(a1, a2, b2), orient(b1, b2, a1), orient(b1, b2, a2)
        if np.any((o1 * o2 < 0) & (o3 * o4 < 0)):
            return True
    return False


def injectivity_problem(uv, mesh: PolygonMesh, loop, tol: Tolerance = DEFAULT_TOLERANCE):
    """``None`` if the piecewise-linear map of ``mesh`` to ``uv: (n, 2)`` is injective (and
    orientation-preserving), else a sentence saying why not (flipped triangles, a vertex wound
    around twice, a self-crossing boundary)."""
    T = mesh.triangles()
    sa = _signed_areas(uv, T)
    span = np.ptp(uv[np.unique(T)], axis=0).max()
    bad = np.nonzero(sa <= tol.degenerate * span * span)[0]
    if bad.size:
        _, owner = mesh.triangles(return_faces=True)
        return f"{bad.size} triangles are flipped or collapsed (first in face {owner[bad[0]]})"
    # angle sum around interior vertices must be 2 pi (not 4 pi: a flip-free fold)
    ang = np.zeros(len(uv))
    for k in range(3):
        a, b, c = uv[T[:, k]], uv[T[:, (k + 1) % 3]], uv[T[:, (k + 2) % 3]]
        e1, e2 = b - a, c - a
        ang += np.bincount(T[:, k], weights=np.arctan2(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0],
                                                       (e1 * e2).sum(1)), minlength=len(uv))
    interior = np.zeros(len(uv), dtype=bool)
    interior[np.unique(T)] = True
    interior[loop] = False
    wound = np.nonzero(interior & (ang > 3 * math.pi))[0]
    if wound.size:
        return f"the map winds twice around vertex {wound[0]}"
    p = uv[loop]
    if _segments_cross(p, np.roll(p, -1, axis=0)):
        return "the boundary's image crosses itself (the map overlaps)"
    return None


# ---------------------------------------------------------------------- parametrisations
def _plane(mesh: PolygonMesh):
    used = np.unique(mesh.face_indices)
    w = mesh.vertex_areas()[used]
    P = mesh.vertices[used]
    c = (w[:, None] * P).sum(0) / w.sum()
    _, _, vt = np.linalg.svd((P - c) * np.sqrt(w)[:, None], full_matrices=False)
    e1, e2, n = vt[0], vt[1], np.cross(vt[0], vt[1])
    uv = np.full((mesh.n_vertices, 2), np.nan)
    X = mesh.vertices - c
    uv[used] = np.stack([X[used] @ e1, X[used] @ e2], 1)
    # keep orientation: faces' normals should mostly agree with e1 x e2
    T = mesh.triangles()
    V = mesh.vertices
    fn = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]).sum(0)
    if fn @ n < 0:
        uv[:, 1] *= -1
    return uv


def _lscm(mesh: PolygonMesh, loop):
    """Least-squares conformal map with two pinned boundary vertices (far apart)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import splu

    V = mesh.vertices
    T = mesh.triangles()
    n = mesh.n_vertices
    p0, p1, p2 = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    e1 = p1 - p0
    nrm = np.cross(e1, p2 - p0)
    dA = np.linalg.norm(nrm, axis=1)                                     # 2 * area
    x1 = np.linalg.norm(e1, axis=1)
    ex = e1 / x1[:, None]
    ey = np.cross(nrm / dA[:, None], ex)
    x2, y2 = ((p2 - p0) * ex).sum(1), ((p2 - p0) * ey).sum(1)
    # local coordinates z0 = 0, z1 = x1, z2 = x2 + i y2; W_j = z_{j+2} - z_{j+1}
    zx = np.stack([np.zeros_like(x1), x1, x2], 1)
    zy = np.stack([np.zeros_like(x1), np.zeros_like(x1), y2], 1)
    Wr = np.roll(zx, -2, axis=1) - np.roll(zx, -1, axis=1)
    Wi = np.roll(zy, -2, axis=1) - np.roll(zy, -1, axis=1)
    s = 1.0 / np.sqrt(dA)[:, None]
    Wr, Wi = Wr * s, Wi * s
    t = len(T)
    rows = np.repeat(np.arange(t), 3)
    cols = T.ravel()
    # real system [Re -Im; Im Re] [u; v] for the complex rows W . (u + i v)
    R = np.concatenate([rows, rows, rows + t, rows + t])
    Cc = np.concatenate([cols, cols + n, cols, cols + n])
    D = np.concatenate([Wr.ravel(), -Wi.ravel(), Wi.ravel(), Wr.ravel()])
    M = coo_matrix((D, (R, Cc)), shape=(2 * t, 2 * n)).tocsc()
    # pins: the boundary vertex farthest from the boundary's centroid, and the one farthest from it
    bp = V[loop]
    a = loop[np.argmax(np.linalg.norm(bp - bp.mean(0), axis=1))]
    b = loop[np.argmax(np.linalg.norm(bp - V[a], axis=1))]
    pin_idx = np.array([a, b, a + n, b + n])
    pin_val = np.array([0.0, np.linalg.norm(V[b] - V[a]), 0.0, 0.0])
    used = np.zeros(n, dtype=bool)
    used[np.unique(T)] = True
    free = np.nonzero(np.concatenate([used, used]))[0]
    free = free[~np.isin(free, pin_idx)]
    Mf = M[:, free]
    rhs = -(M[:, pin_idx] @ pin_val)
    N = (Mf.T @ Mf).tocsc()
    x = splu(N).solve(Mf.T @ rhs)
    sol = np.full(2 * n, np.nan)
    sol[free] = x
    sol[pin_idx] = pin_val
    uv = np.stack([sol[:n], sol[n:]], 1)
    if _signed_areas(uv, T).sum() < 0:
        uv[:, 1] *= -1
    return uv


def _harmonic(mesh: PolygonMesh, loop):
    """Floater's mean-value map with the boundary on a circle by arc length (injective)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import splu

    V = mesh.vertices
    T = mesh.triangles()
    n = mesh.n_vertices
    rows, cols, wts = [], [], []
    for k in range(3):
        i, j, l = T[:, k], T[:, (k + 1) % 3], T[:, (k + 2) % 3]
        eij, eil = V[j] - V[i], V[l] - V[i]
        lij, lil = np.linalg.norm(eij, axis=1), np.linalg.norm(eil, axis=1)
        cosa = np.clip((eij * eil).sum(1) / (lij * lil), -1, 1)
        th = np.tan(np.arccos(cosa) / 2)                                 # the corner angle at i, halved
        rows += [i, i]
        cols += [j, l]
        wts += [th / lij, th / lil]
    W = coo_matrix((np.concatenate(wts), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()
    bl = np.linalg.norm(V[np.roll(loop, -1)] - V[loop], axis=1)
    ang = 2 * np.pi * np.concatenate([[0.0], np.cumsum(bl)[:-1]]) / bl.sum()
    R = bl.sum() / (2 * np.pi)
    fixed = np.zeros(n, dtype=bool)
    fixed[loop] = True
    used = np.zeros(n, dtype=bool)
    used[np.unique(T)] = True
    inner = np.nonzero(used & ~fixed)[0]
    uv = np.full((n, 2), np.nan)
    uv[loop] = R * np.stack([np.cos(ang), np.sin(ang)], 1)
    if inner.size:
        L = W[inner][:, inner]
        deg = np.asarray(W[inner].sum(1)).ravel()
        from scipy.sparse import diags
        A = (diags(deg) - L).tocsc()
        rhs = W[inner][:, loop] @ uv[loop]
        uv[inner] = splu(A).solve(rhs)
    if _signed_areas(uv, T).sum() < 0:
        uv[:, 1] *= -1
    return uv


def parametrize(mesh: PolygonMesh, method: str = "auto", tol: Tolerance = DEFAULT_TOLERANCE):
    """Injective parameters ``(n, 2)`` of a disk-topology mesh's vertices and the method used
    (see the module docstring); ``MeshError`` if the requested method folds."""
    loop = check_disk(mesh)
    if method not in ("auto", "plane", "lscm", "harmonic"):
        raise MeshError(f"unknown parametrization {method!r}: use 'auto', 'plane', 'lscm' or 'harmonic'",
                        parameter="parametrization")
    order = {"auto": ["plane", "lscm", "harmonic"]}.get(method, [method])
    why = {}
    for m in order:
        uv = {"plane": _plane, "lscm": lambda x: _lscm(x, loop), "harmonic": lambda x: _harmonic(x, loop)}[m](mesh)
        problem = injectivity_problem(uv, mesh, loop, tol)
        if problem is None and m == "plane" and method == "auto":
            T = mesh.triangles()
            V = mesh.vertices
            a3 = 0.5 * np.linalg.norm(np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]), axis=1)
            if np.min(_signed_areas(uv, T) / a3) < math.cos(PLANE_MAX_TILT):
                problem = "the surface is tilted by more than 60 degrees from its best-fit plane somewhere"
        if problem is None:
            return uv, m, loop
        why[m] = problem
    raise MeshError(f"{mesh.name}: no injective parametrisation: " + "; ".join(f"{k}: {v}" for k, v in why.items()),
                    parameter="parametrization")


def _normalise(uv, mesh: PolygonMesh, method: str):
    """Rotate onto principal axes (proper rotation), scale to model units, start at (0, 0)."""
    used = ~np.isnan(uv[:, 0])
    w = mesh.vertex_areas()
    c = (w[used, None] * uv[used]).sum(0) / w[used].sum()
    X = uv[used] - c
    cov = (w[used, None] * X).T @ X
    evals, evecs = np.linalg.eigh(cov)
    R = evecs[:, ::-1]                                        # columns: major, minor axis
    if np.linalg.det(R) < 0:
        R[:, 1] *= -1
    out = np.full_like(uv, np.nan)
    out[used] = X @ R
    if method != "plane":
        a2 = abs(_signed_areas(out, mesh.triangles()).sum())
        out *= math.sqrt(mesh.area / a2)
    out[used] -= out[used].min(0)
    return out


# ---------------------------------------------------------------------- spline fit
def _knots(a, b, spans, degree=3):
    return np.concatenate([[a] * degree, np.linspace(a, b, spans + 1), [b] * degree])


def _gram(t, degree, nder):
    """``(n, n)`` dense Gram matrix ``integral B_i^(nder) B_j^(nder)`` (Gauss-Legendre, exact)."""
    from scipy.interpolate import BSpline
    xg, wg = np.polynomial.legendre.leggauss(degree + 1)
    br = np.unique(t)
    a, b = br[:-1, None], br[1:, None]
    x = ((a + b) / 2 + (b - a) / 2 * xg[None]).ravel()
    w = ((b - a) / 2 * wg[None]).ravel()
    n = len(t) - degree - 1
    B = BSpline(t, np.eye(n), degree, extrapolate=False)(x, nder)
    return (B * w[:, None]).T @ B


def _tensor_design(u, v, tu, tv, degree=3):
    """Sparse ``(k, nu * nv)`` collocation matrix of the tensor-product basis (pole (a, b) is column
    ``a * nv + b``)."""
    from scipy.interpolate import BSpline
    from scipy.sparse import csr_matrix
    Bu = BSpline.design_matrix(u, tu, degree).tocsr()
    Bv = BSpline.design_matrix(v, tv, degree).tocsr()
    nv = len(tv) - degree - 1
    k = len(u)
    m = degree + 1
    iu, du = Bu.indices.reshape(k, m), Bu.data.reshape(k, m)
    iv, dv = Bv.indices.reshape(k, m), Bv.data.reshape(k, m)
    cols = (iu[:, :, None] * nv + iv[:, None, :]).reshape(k, -1)
    data = (du[:, :, None] * dv[:, None, :]).reshape(k, -1)
    indptr = np.arange(0, k * m * m + 1, m * m)
    return csr_matrix((data.ravel(), cols.ravel(), indptr), shape=(k, (len(tu) - degree - 1) * nv))


def _spans(extent, area, n_used, resolution):
    if resolution is None:
        h = math.sqrt(VERTICES_PER_SPAN * area / n_used)
        s = np.ceil(extent / h).astype(int)
    elif np.ndim(resolution) == 0:
        s = np.ceil(int(resolution) * extent / extent.max()).astype(int)
    else:
        s = np.asarray(resolution, dtype=int).reshape(2)
    s = np.clip(s, 1, MAX_SPANS if resolution is None else None)
    return int(s[0]), int(s[1])


def smoothing_matrix(tu, tv, degree: int = 3, order: int = 3):
    """Sparse ``(nu nv, nu nv)`` matrix ``S`` of the rotation-invariant energy of order ``m``,
    ``integral sum_j C(m, j) |d^m x / du^(m-j) dv^j|^2 du dv = c^T S c`` (per coordinate), over the
    whole knot rectangle (``m = 2``: the thin-plate energy)."""
    from scipy.sparse import csc_matrix, kron
    Gu = [csc_matrix(_gram(tu, degree, d)) for d in range(order + 1)]
    Gv = [csc_matrix(_gram(tv, degree, d)) for d in range(order + 1)]
    return sum(math.comb(order, j) * kron(Gu[order - j], Gv[j]) for j in range(order + 1)).tocsc()


def fit_surface(mesh: PolygonMesh, *, smoothing="auto", resolution=None,
                parametrization: str = "auto", order: int = 3,
                tol: Tolerance = DEFAULT_TOLERANCE) -> FittedSurface:
    """Fit a smooth cubic B-spline surface to a disk-topology polygon mesh.

    Parameters
    ----------
    mesh:
        A :class:`PolygonMesh`, a topological disk (one boundary loop, Euler characteristic 1,
        one piece), or one piece without handles with several boundary loops (cut open into a
        disk first: ``seams``); anything else is a ``MeshError`` saying what it is.
    smoothing:
        ``"auto"`` (default): the first of :data:`SMOOTHING_LADDER` (1.5, 1, 0.7, 0.5, 0.35,
        0.25) whose fit keeps the rms vertex residual within :data:`AUTO_RMS` (0.1) mean edge
        lengths (so smooth, finely meshed surfaces get the strong filter and coarse meshes of
        strongly curved shapes are not flattened).  A number: that factor, fixed; the weight is
        ``lambda = (smoothing * mean_edge_length)^(2 order)`` (module docstring).  0 gives a
        pure least-squares fit (only safe when every span holds enough vertices).
    resolution:
        ``None``: about :data:`VERTICES_PER_SPAN` vertices per square knot span.  An int: spans
        along the longer parameter side (the other side in proportion).  ``(nu, nv)``: spans
        per direction.
    parametrization:
        ``"auto"``, ``"plane"``, ``"lscm"`` or ``"harmonic"`` (module docstring).
    tol:
        ``tol.degenerate`` decides which parameter triangles count as collapsed.
    """
    if not isinstance(mesh, PolygonMesh):
        raise MeshError("fit_surface needs a PolygonMesh (read one with cyclidic_cad.remesh.readers.read_mesh)",
                        parameter="mesh")
    auto = isinstance(smoothing, str) and smoothing == "auto"
    if not auto and not (isinstance(smoothing, (int, float)) and np.isfinite(smoothing) and smoothing >= 0):
        raise MeshError(f"smoothing must be a finite number >= 0, got {smoothing!r}", parameter="smoothing")
    from scipy.sparse.linalg import splu
    if order not in (2, 3):
        raise MeshError(f"order must be 2 (thin plate) or 3, got {order!r}", parameter="order")

    seams = []
    if not mesh.is_closed and mesh.n_components == 1 and len(mesh.boundary_loops()) > 1 and \
            mesh.euler_characteristic == 2 - len(mesh.boundary_loops()):
        # a roof with openings, a tube: cut open into a disk along shortest seams (the geometry
        # is unchanged; the net is open along them)
        mesh, seams = mesh.cut_to_disk()
    uv0, method, loop = parametrize(mesh, parametrization, tol)
    uv = _normalise(uv0, mesh, method)
    used = np.unique(mesh.face_indices)
    h = mesh.mean_edge_length
    U = uv[used]
    need = order * (order + 1) // 2  # the energy vanishes on polynomials of degree < order
    if len(used) < need:
        raise MeshError(f"{mesh.name}: {len(used)} vertices are too few to fit a smooth surface to (at least {need}, "
                        "spread over the surface): a mesh of a few triangles is not a design surface",
                        parameter="mesh")
    extent = U.max(0)
    if not np.all(extent > 0):
        raise MeshError(f"{mesh.name}: the parameter image is degenerate", parameter="mesh")
    su, sv = _spans(extent, abs(_signed_areas(uv, mesh.triangles()).sum()), len(used), resolution)
    deg = 3
    tu, tv = _knots(0.0, extent[0], su), _knots(0.0, extent[1], sv)
    nu, nv = su + deg, sv + deg
    A = _tensor_design(np.clip(U[:, 0], 0, extent[0]), np.clip(U[:, 1], 0, extent[1]), tu, tv, deg)
    w = mesh.vertex_areas()[used]
    S = smoothing_matrix(tu, tv, deg, order)
    AtW = A.T.multiply(w[None, :]).tocsr()
    AtWA = AtW @ A
    rhs = np.ascontiguousarray(AtW @ mesh.vertices[used])
    ladder = SMOOTHING_LADDER if auto else (float(smoothing),)
    for s in ladder:
        lam = (s * h) ** (2 * order)
        try:
            C = splu((AtWA + lam * S).tocsc()).solve(rhs)
        except RuntimeError:
            raise MeshError(f"{mesh.name}: the fit is singular with {su} x {sv} spans, {len(used)} vertices and "
                            f"smoothing {s}: use a positive smoothing or a coarser resolution",
                            parameter="smoothing") from None
        r = np.linalg.norm(A @ C - mesh.vertices[used], axis=1)
        if np.sqrt(np.mean(r * r)) <= AUTO_RMS * h:
            break
    smoothing = s
    poles = C.reshape(nu, nv, 3)
    outline = uv[loop]
    surf = BSplineSurface(poles, tu, tv, deg, deg, outline=outline, name=mesh.name)
    # the designer's outline is the mesh's boundary itself, not its image on the fit
    surf.outline_points = mesh.vertices[loop].copy()
    sc = mesh.scale
    err = FitError(float(r.max()), float(np.sqrt(np.mean(r * r))), float(r.max() / sc),
                   float(np.sqrt(np.mean(r * r)) / sc))
    return FittedSurface(surf, uv, outline, mesh, err, method, float(smoothing), lam, seams)
