"""The principal cross field of a surface: one global sparse solve, no tracing.

A cross field gives every point of the surface four tangent directions at right angles.  The
principal cross field of this module is the smoothest such field that follows the principal
curvature directions where the surface is clearly anisotropic and is free where it is (nearly)
umbilic, so that it exists on the whole region -- across umbilics, and on spheres and planes,
where it follows the outline instead.  With the angle ``phi`` of one of its four directions
measured in a tangent basis per point, the field is ``z = exp(4 i phi)`` (the four directions
give one number), and it minimises

    sum_edges w_ij |z_i - r_ij z_j|^2                   (smoothness: Dirichlet energy with the
                                                          surface's connection, r_ij = exp(4 i rho_ij))
  + sum_i A_i (a_i / L)^2 |z_i - c_i|^2                 (the principal directions c_i, weighted by
                                                          the anisotropy a_i = |k1 - k2| / kappa)
  + sum_boundary l_i beta (1 - a_i)^2 / L |z_i - b_i|^2 (the outline's tangent, where umbilic)

a sparse Hermitian positive definite linear system in ``z`` (``L`` the length over which the
field may turn: the target edge).  Its singularities (index +-1/4: a valence 3 or 5 vertex of a
quad mesh along it) sit where the field needs them, found from the field's turning around
every triangle.

The field is computed on a triangulation of a regular grid of the parameter plane
(:class:`ParameterGrid`), in 3D: every node has the surface point, normal and the tangent basis
``(x_u / |x_u|, n x x_u / |x_u|)`` in which :func:`cyclidic_cad.remesh.principal.principal`
measures its directions.

On a torus the principal directions are meridians and parallels, and the field follows them to
the solver's precision away from nothing: the torus has no umbilic:

>>> import numpy as np
>>> from cyclidic_cad.remesh.surface import FunctionSurface
>>> R, r = 3.0, 1.0
>>> f = lambda u, v: np.stack([(R + r*np.cos(v))*np.cos(u), (R + r*np.cos(v))*np.sin(u), r*np.sin(v)], -1)
>>> cf = principal_cross_field(FunctionSurface(f, ((0, 1.5), (0, 1.5))), target=0.2)
>>> bool(cf.alignment_error_deg(weighted_above=0.5).max() < 1.0), len(cf.singularities)
(True, 0)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .principal import principal

KAPPA = 1.0

__all__ = ["ParameterGrid", "CrossField", "principal_cross_field", "parameter_grid"]


@dataclass
class ParameterGrid:
    """A triangulated regular grid of (part of) a surface's parameter rectangle.

    Attributes
    ----------
    uv: (n, 2) float
        Parameter point of every node.
    triangles: (t, 3) int
        Node indices, counter-clockwise in the parameter plane.
    points, normals: (n, 3) float
        Surface points and unit normals ``x_u x x_v / |x_u x x_v|``.
    basis: (n, 2, 3) float
        The tangent basis of every node, ``x_u / |x_u|`` and ``n x x_u / |x_u|``.
    inside: (n,) bool
        Node inside the surface's region (its outline).
    shape: (int, int)
        Nodes of the full grid along u and v (node ``(i, j)`` of the full grid is ``ij[k]``).
    ij: (n, 2) int
        Grid position of every node.
    derivatives: (n, 6, 3) float
        ``x, x_u, x_v, x_uu, x_uv, x_vv`` at every node.
    """

    uv: np.ndarray
    triangles: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    basis: np.ndarray
    inside: np.ndarray
    shape: tuple
    ij: np.ndarray
    derivatives: np.ndarray

    @property
    def edges(self) -> np.ndarray:
        """``(e, 2)`` unique node pairs of the triangles (``i < j``)."""
        t = self.triangles
        e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
        return np.unique(e, axis=0)

    def triangle_areas(self) -> np.ndarray:
        """``(t,)`` areas of the triangles in space."""
        p = self.points[self.triangles]
        return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)

    def node_areas(self) -> np.ndarray:
        """``(n,)`` a third of the areas of the triangles at each node."""
        a = np.zeros(len(self.uv))
        np.add.at(a, self.triangles.ravel(), np.repeat(self.triangle_areas() / 3.0, 3))
        return a


def parameter_grid(surface, cell: float, margin: float = 0.0, max_nodes: int = 90_000) -> ParameterGrid:
    """The triangulated grid of ``surface``'s parameter rectangle with cells of about ``cell``
    (a length in space), restricted to the region (its outline) grown by ``margin`` (a length in
    space; 0: the triangles with a node inside).  At most ``max_nodes`` nodes on the full grid."""
    (u0, u1), (v0, v1) = surface.domain
    su, sv, _ = surface.sample(17)
    d = surface.derivatives(su.ravel(), sv.ravel())
    lu = float(np.median(np.linalg.norm(d[:, 1], axis=1))) * (u1 - u0)
    lv = float(np.median(np.linalg.norm(d[:, 2], axis=1))) * (v1 - v0)
    nu = max(8, int(np.ceil(lu / cell)) + 1)
    nv = max(8, int(np.ceil(lv / cell)) + 1)
    if nu * nv > max_nodes:
        s = np.sqrt(max_nodes / (nu * nv))
        nu, nv = max(8, int(nu * s)), max(8, int(nv * s))
    U, V = np.meshgrid(np.linspace(u0, u1, nu), np.linspace(v0, v1, nv), indexing="ij")
    ins = surface.inside(U.ravel(), V.ravel()).reshape(nu, nv)
    keep = ins.copy()
    grow = int(np.ceil(margin / max(lu / (nu - 1), lv / (nv - 1), 1e-300))) if margin > 0 else 1
    if grow:
        from scipy.ndimage import binary_dilation
        keep = binary_dilation(ins, iterations=grow)
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b, c, dd = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tri = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, dd], -1).reshape(-1, 3)])
    k = keep.ravel()
    tri = tri[k[tri].all(axis=1)]
    used = np.unique(tri)
    remap = -np.ones(nu * nv, dtype=np.int64)
    remap[used] = np.arange(len(used))
    uv = np.stack([U.ravel()[used], V.ravel()[used]], -1)
    D = surface.derivatives(uv[:, 0], uv[:, 1])
    n = np.cross(D[:, 1], D[:, 2])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e1 = D[:, 1] / np.linalg.norm(D[:, 1], axis=1, keepdims=True)
    e2 = np.cross(n, e1)
    ij = np.stack(np.unravel_index(used, (nu, nv)), -1)
    return ParameterGrid(uv, remap[tri], D[:, 0], n, np.stack([e1, e2], 1), ins.ravel()[used], (nu, nv), ij, D)


def _transport_angles(grid: ParameterGrid, edges) -> np.ndarray:
    """``(e,)``: ``rho_ij``, the angle in node ``i``'s basis of node ``j``'s first basis vector
    carried into ``i``'s tangent plane by the smallest rotation taking ``n_j`` to ``n_i``."""
    i, j = edges[:, 0], edges[:, 1]
    ni, nj = grid.normals[i], grid.normals[j]
    ej = grid.basis[j, 0]
    # Rodrigues with axis nj x ni: v' = v cos + (k x v) sin + k (k.v)(1 - cos)
    k = np.cross(nj, ni)
    s = np.linalg.norm(k, axis=1)
    c = np.einsum("ij,ij->i", nj, ni)
    kk = np.where(s[:, None] > 1e-15, k / np.maximum(s, 1e-300)[:, None], 0.0)
    kv = np.einsum("ij,ij->i", kk, ej)
    t = ej * c[:, None] + np.cross(kk, ej) * s[:, None] + kk * (kv * (1 - c))[:, None]
    return np.arctan2(np.einsum("ij,ij->i", t, grid.basis[i, 1]), np.einsum("ij,ij->i", t, grid.basis[i, 0]))


def _cotan_weights(grid: ParameterGrid, edges) -> np.ndarray:
    """``(e,)`` cotangent weights of ``edges`` (negative ones clipped to a small positive floor)."""
    t = grid.triangles
    P = grid.points
    acc = np.zeros(len(edges))
    key = edges[:, 0] * len(grid.uv) + edges[:, 1]
    order = np.argsort(key)
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        # the angle at c is opposite edge (a, b)
        u = P[t[:, a]] - P[t[:, c]]
        v = P[t[:, b]] - P[t[:, c]]
        cot = np.einsum("ij,ij->i", u, v) / np.maximum(np.linalg.norm(np.cross(u, v), axis=1), 1e-300)
        e = np.sort(t[:, [a, b]], axis=1)
        pos = order[np.searchsorted(key[order], e[:, 0] * len(grid.uv) + e[:, 1])]
        np.add.at(acc, pos, 0.5 * cot)
    return np.maximum(acc, 1e-3 * max(float(np.median(acc)), 1e-12))


@dataclass
class CrossField:
    """A cross field on a :class:`ParameterGrid`.

    Attributes
    ----------
    grid: ParameterGrid
    angle: (n,) float
        One of the field's four directions at every node, in the node's tangent basis.
    principal_angle: (n,) float
        The first principal direction (of ``k1``) in the same basis.
    weight: (n,) float
        The anisotropy weight ``min(1, |k1 - k2| / kappa)`` that pulled the field to it.
    magnitude: (n,) float
        ``|z|`` before normalising (small where the field had to compromise: near singularities).
    singularities: (s, 2) float
        Parameter points (triangle centroids) where the field turns by a quarter (or more).
    singularity_index: (s,) float
        Their indices, multiples of 1/4 (+1/4: a valence 3 vertex, -1/4: valence 5).
    singular_triangles: (s,) int
    """

    grid: ParameterGrid
    angle: np.ndarray
    principal_angle: np.ndarray
    weight: np.ndarray
    magnitude: np.ndarray
    singularities: np.ndarray
    singularity_index: np.ndarray
    singular_triangles: np.ndarray
    notes: dict = field(default_factory=dict)

    def directions(self) -> np.ndarray:
        """``(n, 3)`` one unit direction of the field at every node, in space."""
        b = self.grid.basis
        return np.cos(self.angle)[:, None] * b[:, 0] + np.sin(self.angle)[:, None] * b[:, 1]

    def alignment_error_deg(self, weighted_above: float = 0.0) -> np.ndarray:
        """Angles (degrees, 0 to 45) between the field and the principal directions at the nodes
        whose anisotropy weight is above ``weighted_above``."""
        d = np.mod(self.angle - self.principal_angle + np.pi / 4, np.pi / 2) - np.pi / 4
        return np.degrees(np.abs(d[self.weight > weighted_above]))


#: outline weights tried by ``outline_weight="auto"``, strongest first
OUTLINE_WEIGHTS = (1.0, 0.1, 0.0)


def principal_cross_field(surface, target: float, *, tol: Tolerance = DEFAULT_TOLERANCE, grid: ParameterGrid | None = None,
                          cell: float | None = None, margin: float | None = None, smoothness: float = 0.25,
                          outline_weight="auto", anisotropy_scale: float | None = None) -> CrossField:
    """The principal cross field of ``surface`` (see the module's text).

    Parameters
    ----------
    target:
        The quad edge length the field is for: the length ``L`` over which it may turn is
        ``smoothness * target``.
    grid, cell, margin:
        The triangulation (default: :func:`parameter_grid` with cells of ``target / 3`` and the
        region grown by ``1.5 target``).
    outline_weight:
        How strongly the field follows the outline where the surface is umbilic (0: not at all).
        ``"auto"``: the strongest of :data:`OUTLINE_WEIGHTS` whose field has the fewest
        singularities in the region -- a square plate gets a grid along its sides, a round one
        a grid with no irregular vertex instead of the four an outline-aligned field needs
        (``notes["outline_weight"]`` says which).
    anisotropy_scale:
        ``kappa``: the ``|k1 - k2|`` at which the principal directions count fully (default:
        ``tol.umbilic`` times the surface's curvature scale).
    """
    if grid is None:
        grid = parameter_grid(surface, cell if cell is not None else target / 3.0,
                              1.5 * target if margin is None else margin)
    n = len(grid.uv)
    pf = principal(surface, grid.uv[:, 0], grid.uv[:, 1], derivatives=grid.derivatives)
    theta = np.arctan2(np.einsum("ij,ij->i", pf.d1, grid.basis[:, 1]), np.einsum("ij,ij->i", pf.d1, grid.basis[:, 0]))
    kmax = np.maximum(np.abs(pf.k1), np.abs(pf.k2))
    scale = float(max(np.sqrt(np.mean(kmax[grid.inside] ** 2)) if grid.inside.any() else 0.0, 1.0 / surface.scale))
    kappa = KAPPA * tol.umbilic * scale if anisotropy_scale is None else float(anisotropy_scale)
    a = np.clip(pf.anisotropy / kappa, 0.0, 1.0)
    L = smoothness * target
    area = grid.node_areas()
    edges = grid.edges
    rho = _transport_angles(grid, edges)
    w = _cotan_weights(grid, edges)
    i, j = edges[:, 0], edges[:, 1]
    # connection Laplacian: sum w |z_i - r z_j|^2 -> diag w, off-diagonal -w r (i, j), -w conj(r) (j, i)
    diag = np.zeros(n)
    np.add.at(diag, i, w)
    np.add.at(diag, j, w)
    off = -w * np.exp(4j * rho)
    align0 = area * (a / L) ** 2
    rhs0 = align0 * np.exp(4j * theta)
    # a faint pull to the parameter lines keeps the system definite where nothing else holds it
    eps = 1e-6 * area / L ** 2
    bnd = _outline_alignment(surface, grid)
    weights = OUTLINE_WEIGHTS if isinstance(outline_weight, str) and outline_weight == "auto" else (float(outline_weight),)
    if bnd is None:
        weights = weights[-1:]
    best = None
    for ow in weights:
        align, rhs = align0 + eps, rhs0 + eps
        if bnd is not None and ow > 0:
            nodes, psi, length = bnd
            wb = ow * length / L * (1.0 - a[nodes]) ** 2
            align, rhs = align.copy(), rhs.copy()
            np.add.at(align, nodes, wb)
            np.add.at(rhs, nodes, wb * np.exp(4j * psi))
        z = _solve_hermitian(n, diag + align, i, j, off, rhs)
        phi = np.angle(z) / 4.0
        idx_t, sing = _singular_triangles(grid, phi, edges, rho)
        inner = int(grid.inside[grid.triangles[sing]].any(axis=1).sum()) if len(sing) else 0
        if best is None or inner < best[0]:
            best = (inner, ow, z, phi, idx_t, sing)
        if inner == 0:
            break
    _, ow, z, phi, idx_t, sing = best
    cent = grid.uv[grid.triangles[sing]].mean(axis=1) if len(sing) else np.zeros((0, 2))
    # how much the outline term can pull anywhere: 0 where the surface is anisotropic all along it
    pull = float(((1.0 - a[bnd[0]]) ** 2).max()) if bnd is not None and len(bnd[0]) else 0.0
    return CrossField(grid, phi, theta, a, np.abs(z), cent, idx_t[sing], sing,
                      {"kappa": kappa, "length": L, "nodes": n, "triangles": len(grid.triangles), "outline_weight": ow,
                       "outline_pull": pull})


def _solve_hermitian(n, diag, i, j, off, rhs):
    """Solve ``A z = rhs`` for the Hermitian ``A`` with ``diag: (n,)`` and ``A[i, j] = off``
    (``A[j, i] = conj(off)``), as the real symmetric system of twice the size (SuperLU with a
    minimum-degree ordering of ``A + A^T``: 3-6x faster than complex SuperLU on these grids)."""
    rows = np.r_[np.arange(n), i, j]
    cols = np.r_[np.arange(n), j, i]
    vals = np.r_[diag, off, np.conj(off)]
    Ar = sp.coo_matrix((vals.real, (rows, cols)), shape=(n, n))
    Ai = sp.coo_matrix((vals.imag, (rows, cols)), shape=(n, n))
    M = sp.bmat([[Ar, -Ai], [Ai, Ar]]).tocsc()
    x = spla.spsolve(M, np.r_[rhs.real, rhs.imag], permc_spec="MMD_AT_PLUS_A")
    return x[:n] + 1j * x[n:]


def _outline_alignment(surface, grid: ParameterGrid):
    """``(nodes, psi, length)`` or ``None``: for the grid nodes nearest to the region's boundary
    polygon (one per boundary segment sample), the angle of the boundary's tangent in the node's
    basis and the boundary length it stands for."""
    poly = surface.boundary()
    seg_a, seg_b = poly, np.roll(poly, -1, axis=0)
    # samples along the boundary, about one per grid cell
    du = np.diff(surface.domain, axis=1).ravel() / (np.array(grid.shape) - 1)
    lens = np.linalg.norm((seg_b - seg_a) / du, axis=1)
    k = np.maximum(1, np.ceil(lens).astype(int))
    t = np.concatenate([(np.arange(m) + 0.5) / m for m in k])
    s = np.repeat(np.arange(len(poly)), k)
    p = seg_a[s] + t[:, None] * (seg_b[s] - seg_a[s])
    tang_uv = (seg_b - seg_a)[s]
    from scipy.spatial import cKDTree
    _, near = cKDTree(grid.uv / du).query(p / du)
    D = grid.derivatives[near]
    tan = D[:, 1] * tang_uv[:, :1] + D[:, 2] * tang_uv[:, 1:]
    seglen = np.linalg.norm(tan, axis=1) / k[s]
    tan = tan - np.einsum("ij,ij->i", tan, grid.normals[near])[:, None] * grid.normals[near]
    ok = np.linalg.norm(tan, axis=1) > 0
    if not ok.any():
        return None
    b = grid.basis[near]
    psi = np.arctan2(np.einsum("ij,ij->i", tan, b[:, 1]), np.einsum("ij,ij->i", tan, b[:, 0]))
    return near[ok], psi[ok], seglen[ok]


def _wrap(x, period):
    return np.mod(x + period / 2, period) - period / 2


def _singular_triangles(grid: ParameterGrid, phi, edges, rho):
    """``(index (t,), singular triangle indices)``: the field's index around every triangle."""
    n = len(grid.uv)
    key = edges[:, 0] * n + edges[:, 1]
    order = np.argsort(key)
    total = np.zeros(len(grid.triangles))
    for a, b in ((0, 1), (1, 2), (2, 0)):
        p, q = grid.triangles[:, a], grid.triangles[:, b]
        lo, hi = np.minimum(p, q), np.maximum(p, q)
        e = order[np.searchsorted(key[order], lo * n + hi)]
        # edges are (i < j) and rho is j's basis seen from i; the field at q seen from p, minus
        # the field at p, modulo a quarter turn: its turn against the transport along p -> q
        r_pq = np.where(p == edges[e, 0], rho[e], -rho[e])
        total += _wrap(phi[q] + r_pq - phi[p], np.pi / 2)
    # around a small triangle the transport itself turns by the enclosed curvature only (far
    # below a quarter turn), so the total is a multiple of a quarter turn: the index
    k = np.round(total / (np.pi / 2))
    return k / 4.0, np.nonzero(k != 0)[0]
