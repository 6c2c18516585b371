"""A quad mesh of the whole region from the principal cross field.

:func:`field_mesh` turns the principal cross field
(:func:`cyclidic_cad.remesh.crossfield.principal_cross_field`) into two scalar functions
``U, V`` on the region whose level lines follow the field's two directions, and takes the
quads of their integer grid (``U = k h, V = l h``) as the mesh -- over the whole region at
once, through umbilics and on spheres and planes, with no line traced and no central line to
stop at.

``U`` and ``V`` minimise, over the triangles ``T`` of the parameter grid (areas ``A_T``, the
field's directions ``f1, f2`` there),

    sum_T A_T [ (f2 . grad U)^2 + lam (f1 . grad U - 1 / h)^2 ]      (and V with f1, f2 swapped):

the first term makes the level lines of ``U`` run along ``f2`` (so the ``U``-polylines of the
quad mesh, across them, along ``f1``), the second, much weaker one (``lam = 0.01``), asks for
lines ``h`` apart but lets their spacing vary, as the spacing of curvature lines must (a
curvature-line net is orthogonal but not conformal): the parametrisation follows the field
instead of spacing its lines evenly.  Both are sparse linear least-squares problems.

The field's directions are *combed* into two consistent families on the grid cut open along a
shortest path of edges from every singularity to the boundary; ``U`` and ``V`` jump across the
cuts, and no quad crosses one, so the mesh has no irregular vertex and its net is carried by one
frame (the quads along the cuts are left out: ``notes["cuts"]``).  Each map is scaled so that its
lines are ``h`` apart at the median, lines are added where a family spreads (as the traced lines
are), and :func:`polish_lines` then moves the vertices onto the curvature lines.

A hyperbolic paraboloid's curvature lines are not its rulings; the mesh follows them and
covers the whole square up to the staircase of its outline:

>>> import numpy as np
>>> from cyclidic_cad.remesh.surface import FunctionSurface
>>> hypar = FunctionSurface(lambda u, v: np.stack([u, v, 0.3 * u * v], -1), ((-1, 1), (-1, 1)))
>>> pm = field_mesh(hypar, target=0.25)
>>> pm.mesh.n_faces > 40, pm.max_corner_error_deg < 3.0, pm.coverage > 0.75
(True, True, True)
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..mesh import QuadMesh
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .crossfield import CrossField, principal_cross_field
from .mesher import PrincipalMesh, RemeshError, _coverage, _quad_area

__all__ = ["field_mesh", "FieldParametrization", "field_parametrization"]


class FieldParametrization:
    """``U, V`` on the *cut* grid: the grid's triangles, their nodes duplicated along the cuts
    (``corner: (t, 3) int`` the cut-grid vertex of each triangle corner, ``U, V: (w,)`` per
    cut-grid vertex, in units of the edge length ``h``: integers are the mesh's polylines), the
    combed directions ``f: (t, 2, 3)`` per triangle, the triangles ``kept: (t,) bool`` it is
    defined on, and the cuts ``cuts: list of (k,) int`` node paths (from each singularity to
    the boundary)."""

    def __init__(self, field: CrossField, corner, U, V, f, kept, h, cuts, singular_nodes):
        self.field, self.corner, self.U, self.V, self.f = field, corner, U, V, f
        self.kept, self.h, self.cuts, self.singular_nodes = kept, h, cuts, singular_nodes


def _triangle_frames(field: CrossField):
    """``(t, 2, 3)``: per triangle two orthonormal field directions in its plane (node 0's
    direction, the others turned by quarter turns to agree with it, averaged) and ``(t, 3)``
    the triangles' unit normals."""
    g = field.grid
    T = g.triangles
    d = field.directions()
    t0 = d[T[:, 0]]
    f1 = np.zeros((len(T), 3))
    for k in range(3):
        dk = d[T[:, k]]
        ck = np.cross(g.normals[T[:, k]], dk)
        cands = np.stack([dk, ck, -dk, -ck], 1)            # (t, 4, 3)
        best = np.argmax(np.einsum("tki,ti->tk", cands, t0), axis=1)
        f1 += cands[np.arange(len(T)), best]
    tn = np.cross(g.points[T[:, 1]] - g.points[T[:, 0]], g.points[T[:, 2]] - g.points[T[:, 0]])
    tn /= np.linalg.norm(tn, axis=1, keepdims=True)
    f1 -= np.einsum("ti,ti->t", f1, tn)[:, None] * tn
    # where the three directions cancel (next to a singularity) node 0's stands for them
    weak = np.linalg.norm(f1, axis=1) < 1e-6
    f1[weak] = t0[weak] - np.einsum("ti,ti->t", t0[weak], tn[weak])[:, None] * tn[weak]
    f1 /= np.linalg.norm(f1, axis=1, keepdims=True)
    return np.stack([f1, np.cross(tn, f1)], 1), tn


def _matching(Fa, Fb):
    """``(m,)`` in 0..3: the quarter turn ``r`` with ``Fb`` ~ ``Fa`` turned ``r`` times
    (``(f1, f2) -> (f2, -f1)`` once)."""
    c1 = np.einsum("mi,mi->m", Fb[:, 0], Fa[:, 0])
    c2 = np.einsum("mi,mi->m", Fb[:, 0], Fa[:, 1])
    # Fb[0] ~ Fa[0] (r=0), ~ Fa[1] (r=1), ~ -Fa[0] (r=2), ~ -Fa[1] (r=3)
    return np.argmax(np.stack([c1, c2, -c1, -c2], 1), axis=1)


class _Topology:
    """Edges of the kept triangles: ``edges (e, 2)`` node pairs, ``tris (e, 2)`` the triangles on
    each side (-1: boundary), and per node whether it is on the boundary."""

    def __init__(self, T, keep, n_nodes):
        tk = np.nonzero(keep)[0]
        e = np.concatenate([np.sort(T[tk][:, [0, 1]], 1), np.sort(T[tk][:, [1, 2]], 1), np.sort(T[tk][:, [2, 0]], 1)])
        owner = np.tile(tk, 3)
        key = e[:, 0] * n_nodes + e[:, 1]
        order = np.argsort(key, kind="stable")
        key, e, owner = key[order], e[order], owner[order]
        first = np.r_[True, key[1:] != key[:-1]]
        idx = np.cumsum(first) - 1
        self.edges = e[first]
        self.tris = -np.ones((len(self.edges), 2), dtype=np.int64)
        self.tris[idx[first], 0] = owner[first]
        second = ~first
        self.tris[idx[second], 1] = owner[second]
        self.key = key[first]
        self.n_nodes = n_nodes
        self.boundary_node = np.zeros(n_nodes, dtype=bool)
        b = self.tris[:, 1] < 0
        self.boundary_node[self.edges[b].ravel()] = True
        self.used = np.zeros(n_nodes, dtype=bool)
        self.used[T[tk].ravel()] = True

    def edge_index(self, a, b):
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        return np.searchsorted(self.key, lo * self.n_nodes + hi)


def _singular_nodes(topo: _Topology, F, T):
    """``(s,)`` interior nodes around which the triangle frames turn by a non-zero number of
    quarter turns, and ``(s,)`` that number (mod 4, as -1, 1 or 2)."""
    inner = topo.tris[:, 1] >= 0
    a, b = topo.tris[inner, 0], topo.tris[inner, 1]
    r = _matching(F[a], F[b])                                # frames of b as a's turned r times
    # around a node, crossing edge (a -> b) counter-clockwise adds r, clockwise subtracts it:
    # the orientation of the crossing from the node's point of view
    e = topo.edges[inner]
    total = np.zeros(topo.n_nodes, dtype=np.int64)
    for side in (0, 1):
        p = e[:, side]
        q = e[:, 1 - side]
        # in triangle a, is the edge (p -> q) counter-clockwise? then a lies left of p->q and
        # going round p counter-clockwise crosses from b to a ... use the corner order of a
        Ta = T[a]
        pos_p = np.argmax(Ta == p[:, None], axis=1)
        ccw = Ta[np.arange(len(a)), (pos_p + 1) % 3] == q
        # round p counter-clockwise: from the triangle with edge (p->q) ccw ... to the other
        s = np.where(ccw, -1, 1)
        np.add.at(total, p, s * r)
    k = np.mod(total, 4)
    interior = topo.used & ~topo.boundary_node
    sing = np.nonzero(interior & (k != 0))[0]
    return sing, np.where(k[sing] == 3, -1, k[sing])


def _cuts(topo: _Topology, points, singular):
    """Node paths from every singular node to the boundary or to an earlier path (shortest in
    space along the kept edges), as ``(list of paths, set of cut edge indices)``."""
    from scipy.sparse.csgraph import dijkstra
    e = topo.edges
    w = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    # no cut runs along the boundary: boundary edges are not used
    inner = topo.tris[:, 1] >= 0
    A = sp.coo_matrix((w[inner], (e[inner, 0], e[inner, 1])), shape=(topo.n_nodes,) * 2)
    A = (A + A.T).tocsr()
    targets = topo.boundary_node.copy()
    paths, cut = [], set()
    for s in singular.tolist():
        if targets[s]:
            continue
        dist, pred = dijkstra(A, indices=s, return_predecessors=True)
        cand = np.nonzero(targets & np.isfinite(dist))[0]
        if not len(cand):
            continue
        t = int(cand[np.argmin(dist[cand])])
        path = [t]
        while path[-1] != s:
            path.append(int(pred[path[-1]]))
        path = path[::-1]
        paths.append(np.array(path))
        targets[path] = True
        cut.update(topo.edge_index(np.array(path[:-1]), np.array(path[1:])).tolist())
    return paths, cut


def _cut_corners(topo: _Topology, T, keep, cut):
    """``(t, 3)`` cut-grid vertex of every triangle corner: corners of one node are one vertex
    unless a cut edge separates them, and ``w`` the number of cut-grid vertices."""
    from scipy.sparse.csgraph import connected_components
    inner = np.nonzero(topo.tris[:, 1] >= 0)[0]
    if cut:
        inner = inner[~np.isin(inner, np.fromiter(cut, dtype=np.int64))]
    a, b = topo.tris[inner, 0], topo.tris[inner, 1]
    nt = len(T)
    rows, cols = [], []
    for side in (0, 1):
        node = topo.edges[inner, side]
        ka = np.argmax(T[a] == node[:, None], axis=1)
        kb = np.argmax(T[b] == node[:, None], axis=1)
        rows.append(a * 3 + ka)
        cols.append(b * 3 + kb)
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    G = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(3 * nt, 3 * nt))
    _, lab = connected_components(G, directed=False)
    return lab.reshape(nt, 3)


def _comb(F, topo: _Topology, keep, cut, root):
    """Turn each kept triangle's frame by quarter turns so that frames agree across every kept
    edge that is not a cut (a breadth-first walk of the cut grid's triangle adjacency);
    ``(F combed, reached (t,) bool)``."""
    from scipy.sparse.csgraph import breadth_first_order
    inner = np.nonzero(topo.tris[:, 1] >= 0)[0]
    if cut:
        inner = inner[~np.isin(inner, np.fromiter(cut, dtype=np.int64))]
    a, b = topo.tris[inner, 0], topo.tris[inner, 1]
    nt = len(F)
    adj = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(nt, nt))
    adj = (adj + adj.T).tocsr()
    order, pred = breadth_first_order(adj, root, directed=False, return_predecessors=True)
    reached = np.zeros(nt, dtype=bool)
    reached[order] = True
    out = F.copy()
    f1, f2 = F[:, 0], F[:, 1]
    for t in order[1:].tolist():
        p = pred[t]
        c0, c1 = f1[t] @ out[p, 0], f2[t] @ out[p, 0]
        if abs(c0) >= abs(c1):
            s = 1.0 if c0 >= 0 else -1.0
            out[t, 0], out[t, 1] = s * f1[t], s * f2[t]
        else:
            s = 1.0 if c1 >= 0 else -1.0
            out[t, 0], out[t, 1] = s * f2[t], -s * f1[t]
    return out, reached & keep


def _gradients(points, T):
    """``(t, 3, 3)``: the gradient (in space) of each of a triangle's three hat functions, and
    ``(t,)`` areas."""
    p0, p1, p2 = points[T[:, 0]], points[T[:, 1]], points[T[:, 2]]
    n = np.cross(p1 - p0, p2 - p0)
    a2 = np.linalg.norm(n, axis=1)
    nu = n / a2[:, None]
    G = np.stack([np.cross(nu, p2 - p1), np.cross(nu, p0 - p2), np.cross(nu, p1 - p0)], 1) / a2[:, None, None]
    return G, 0.5 * a2


def field_parametrization(field: CrossField, h: float, *, lam: float = 0.01) -> FieldParametrization:
    """``U, V`` on the cut grid (see the module's text): the grid's triangles cut open from
    every singularity of the field to the boundary, so that the field combs into two
    consistent families on what is left."""
    g = field.grid
    T = g.triangles
    keep = np.ones(len(T), dtype=bool)
    topo = _Topology(T, keep, len(g.uv))
    F, _ = _triangle_frames(field)
    sing, _ = _singular_nodes(topo, F, T)
    paths, cut = _cuts(topo, g.points, sing)
    cen = g.uv[T].mean(axis=1)
    inside_t = g.inside[T].all(axis=1)
    mid = np.linalg.norm(cen - np.median(cen[inside_t] if inside_t.any() else cen, axis=0), axis=1)
    root = int(np.argmin(np.where(inside_t, mid, np.inf) if inside_t.any() else mid))
    F, keep = _comb(F, topo, keep, cut, root)
    corner = _cut_corners(topo, T, keep, cut)
    G, A = _gradients(g.points, T)
    tk = np.nonzero(keep)[0]
    used, cidx = np.unique(corner[tk].ravel(), return_inverse=True)
    m = len(used)
    w = np.sqrt(A[tk])
    rows = np.repeat(np.arange(len(tk)), 3)
    cols = cidx

    def solve(along, across):
        # rows: sqrt(A) (across . grad U) = 0 and sqrt(lam A) (along . grad U) = sqrt(lam A) / h
        ga = np.einsum("tki,ti->tk", G[tk], across) * w[:, None]
        gl = np.einsum("tki,ti->tk", G[tk], along) * (np.sqrt(lam) * w)[:, None]
        B = sp.vstack([sp.coo_matrix((ga.ravel(), (rows, cols)), shape=(len(tk), m)),
                       sp.coo_matrix((gl.ravel(), (rows, cols)), shape=(len(tk), m))]).tocsr()
        rhs = np.r_[np.zeros(len(tk)), np.sqrt(lam) * w / h]
        M = (B.T @ B).tocsc()
        # the constant is free: pin the first vertex
        M = M + sp.coo_matrix(([1.0], ([0], [0])), shape=M.shape).tocsc()
        return spla.spsolve(M, B.T @ rhs, permc_spec="MMD_AT_PLUS_A")

    U, V = solve(F[tk, 0], F[tk, 1]), solve(F[tk, 1], F[tk, 0])
    # the weak spacing term lets the whole map shrink where the field is not integrable: scale
    # each so that its lines are `h` apart at the median over the region's triangles
    inside = g.inside[T[tk]].all(axis=1)
    sel = inside if inside.any() else np.ones(len(tk), dtype=bool)
    for X in (U, V):
        grad = np.linalg.norm(np.einsum("tki,tk->ti", G[tk][sel], X[cidx.reshape(-1, 3)[sel]]), axis=1) * h
        med = float(np.median(grad[grad > 0])) if np.any(grad > 0) else 1.0
        X /= med
    cmap = -np.ones(int(corner.max()) + 1, dtype=np.int64)
    cmap[used] = np.arange(m)
    corner = np.where(keep[:, None], cmap[corner], -1)
    return FieldParametrization(field, corner, U, V, F, keep, h, paths, sing)


def _levels(values, offset):
    """The integer levels (shifted by ``offset``) that ``values`` span."""
    v = values[np.isfinite(values)]
    return np.arange(np.floor(v.min() - offset) - 1, np.ceil(v.max() - offset) + 2) + offset


def _lattice_points(par: FieldParametrization, levels):
    """``(keys (p, 2) int, uv (p, 2) float, triangle (p,) int, sign)``: the points where ``U``
    and ``V`` take the values ``levels = (LU, LV)`` (sorted; a key is the pair of level indices)
    in the images of the kept, unfolded triangles, one per place (a point on an edge shared by two
    triangles of one sheet is kept once; the same key on another sheet of the map, far away, is
    another point)."""
    g = par.field.grid
    LU, LV = levels
    tid = np.nonzero(par.kept)[0]
    T = g.triangles[tid]
    C = par.corner[tid]
    W = np.stack([par.U, par.V], -1)[C]          # (t, 3, 2)
    e1, e2 = W[:, 1] - W[:, 0], W[:, 2] - W[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    sgn = np.sign(np.median(det))
    ok = det * sgn > 1e-12 * np.abs(det).max()
    wmin, wmax = W.min(axis=1), W.max(axis=1)
    lo = np.stack([np.searchsorted(LU, wmin[:, 0] - 1e-12), np.searchsorted(LV, wmin[:, 1] - 1e-12)], 1)
    hi = np.stack([np.searchsorted(LU, wmax[:, 0] + 1e-12, "right"), np.searchsorted(LV, wmax[:, 1] + 1e-12, "right")],
                  1) - 1
    keys, uvs, tris = [], [], []
    span = np.maximum(hi - lo, -1)
    for dk in range(int(span[:, 0].max(initial=-1)) + 1):
        for dl in range(int(span[:, 1].max(initial=-1)) + 1):
            sel = ok & (dk <= span[:, 0]) & (dl <= span[:, 1])
            key = lo[sel] + [dk, dl]
            q = np.stack([LU[key[:, 0]], LV[key[:, 1]]], -1)
            r = q - W[sel, 0]
            d = det[sel]
            b1 = (r[:, 0] * e2[sel, 1] - r[:, 1] * e2[sel, 0]) / d
            b2 = (e1[sel, 0] * r[:, 1] - e1[sel, 1] * r[:, 0]) / d
            b0 = 1 - b1 - b2
            inside = (b0 >= -1e-9) & (b1 >= -1e-9) & (b2 >= -1e-9)
            idx = np.nonzero(sel)[0][inside]
            bb = np.stack([b0, b1, b2], -1)[inside]
            keys.append(key[inside].astype(np.int64))
            uvs.append(np.einsum("pk,pki->pi", bb, g.uv[T[idx]]))
            tris.append(tid[idx])
    keys = np.concatenate(keys) if keys else np.zeros((0, 2), np.int64)
    uvs = np.concatenate(uvs) if uvs else np.zeros((0, 2))
    tris = np.concatenate(tris) if tris else np.zeros(0, np.int64)
    # one point per (key, place): points of one key closer than a grid cell are one
    span_uv = np.ptp(g.uv, axis=0) / (np.array(g.shape) - 1)
    order = np.lexsort((uvs[:, 1], uvs[:, 0], keys[:, 1], keys[:, 0]))
    keys, uvs, tris = keys[order], uvs[order], tris[order]
    keep = np.ones(len(keys), dtype=bool)
    same = np.all(keys[1:] == keys[:-1], axis=1) & (np.linalg.norm((uvs[1:] - uvs[:-1]) / span_uv, axis=1) < 0.5)
    keep[1:] = ~same
    return keys[keep], uvs[keep], tris[keep], float(sgn)


def _inner_singularities(cf: CrossField) -> int:
    """How many of the field's singular triangles touch the region."""
    g = cf.grid
    return int(g.inside[g.triangles[cf.singular_triangles]].any(axis=1).sum()) if len(cf.singular_triangles) else 0


def _lattice_mesh(surface, cf: CrossField, target, lam, boundary, spread, T):
    """``(best extraction, parametrisation, lines inserted)`` of one field, or ``None``; ``T``
    accumulates the stages' seconds."""
    import time
    t0 = time.perf_counter()
    par = field_parametrization(cf, target, lam=lam)
    T["parametrisation"] += time.perf_counter() - t0
    t0 = time.perf_counter()
    best = None
    for off in ((0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)):
        levels = (_levels(par.U, off[0]), _levels(par.V, off[1]))
        cand = _extract(surface, par, levels, boundary)
        if cand is not None and (best is None or cand[0] > best[0]):
            best, best_levels = cand, levels
    # where a family spreads (lines leaving an umbilic like spokes), a line is added between two
    # whose quads have sides longer than `spread` targets, along its whole length, as the traced
    # lines do; a few rounds
    inserted = 0
    for _ in range(4 if best is not None and spread else 0):
        gaps = best[6]
        new_levels = []
        for fam in (0, 1):
            L = best_levels[fam]
            long = np.nonzero(gaps[fam] > spread * target)[0]
            long = long[long + 1 < len(L)]
            new_levels.append(np.sort(np.r_[L, 0.5 * (L[long] + L[long + 1])]))
        if all(len(a) == len(b) for a, b in zip(new_levels, best_levels)):
            break
        # where the spreading family converges again, the added lines come close to their
        # neighbours: those slivers (a side under 0.3 targets) are left out, and the round is
        # kept only if it then covers more
        cand = _extract(surface, par, tuple(new_levels), boundary, min_side=0.3)
        if cand is None or cand[0] < 1.01 * best[0]:
            break
        inserted += sum(len(a) - len(b) for a, b in zip(new_levels, best_levels))
        best, best_levels = cand, tuple(new_levels)
    T["quads"] += time.perf_counter() - t0
    return None if best is None else (best, par, inserted)


def field_mesh(surface, target: float, *, tol: Tolerance = DEFAULT_TOLERANCE, boundary: str = "inside",
               field: CrossField | None = None, lam: float = 0.01, polish: bool = True,
               spread: float = 1.6, **field_options) -> PrincipalMesh:
    """The quad mesh of ``surface``'s region along its principal cross field, edges of about
    ``target`` (see the module's text).  ``boundary``: ``"inside"`` (quads with four corners in
    the region) or ``"cover"`` (quads with a corner in it, overhanging the outline by up to one
    quad).  ``field``: a precomputed :class:`~cyclidic_cad.remesh.crossfield.CrossField`
    (``field_options`` go to :func:`~cyclidic_cad.remesh.crossfield.principal_cross_field`).

    ``spread``: where two neighbouring lines of a family are further apart than ``spread``
    targets somewhere, a line is added between them (0: never).
    ``polish``: then move every vertex on the surface so that the mesh's polylines are
    curvature lines where the surface is anisotropic (:func:`polish_lines`).

    ``notes["cuts"]`` are the slits from the field's singularities to the outline, as surface
    points ``(k, 3)`` each: the mesh is open along them (its quads do not cross them).

    Raises
    ------
    RemeshError
        No quad is left inside the region.
    """
    if boundary not in ("inside", "cover"):
        raise RemeshError(f"boundary must be 'inside' or 'cover', got {boundary!r}", parameter="boundary")
    if not (np.isfinite(target) and target > 0):
        raise RemeshError(f"target must be a positive length, got {target!r}", parameter="target")
    import time
    t0 = time.perf_counter()
    if field is not None:
        fields = [field]
    elif field_options.get("outline_weight", "auto") == "auto":
        # the outline term at each weight; of the fields with the fewest singularities in the
        # region, the one whose lattice covers most (a field bent along a long curved outline
        # can fold the map where a straighter one would not)
        from .crossfield import OUTLINE_WEIGHTS, parameter_grid
        opts = {k: v for k, v in field_options.items() if k != "outline_weight"}
        grid = opts.pop("grid", None) or parameter_grid(surface, opts.pop("cell", None) or target / 3.0,
                                                       opts.pop("margin", None) or 1.5 * target)
        fields = [principal_cross_field(surface, target, tol=tol, grid=grid, outline_weight=OUTLINE_WEIGHTS[0], **opts)]
        if fields[0].notes["outline_pull"] > 1e-3:      # else the outline changes nothing (anisotropic all along)
            fields += [principal_cross_field(surface, target, tol=tol, grid=grid, outline_weight=w, **opts)
                       for w in OUTLINE_WEIGHTS[1:]]
        inner = [_inner_singularities(f) for f in fields]
        fields = [f for f, k in zip(fields, inner) if k == min(inner)]
    else:
        fields = [principal_cross_field(surface, target, tol=tol, **field_options)]
    T = {"field": time.perf_counter() - t0, "parametrisation": 0.0, "quads": 0.0}
    best = None
    for f in fields:
        cand = _lattice_mesh(surface, f, target, lam, boundary, spread, T)
        if cand is not None and (best is None or cand[0][0] > best[0][0]):
            best, cf = cand, f
    if best is not None:
        best, par, inserted = best
    else:
        cf = fields[0]
    g = cf.grid
    if best is None:
        raise RemeshError(f"surface {surface.name!r}: the cross-field parametrisation at target {target:.4g} makes no "
                          f"quad inside the region (size {surface.scale:.4g}); choose a smaller target",
                          parameter="target")
    _, uv, faces, cells, dirs_f, keys, _, _ = best
    t0 = time.perf_counter()
    polished = None
    if polish:
        uv, polished = polish_lines(surface, uv, faces, keys, weight_scale=cf.notes["kappa"], target=target)
        ins = surface.inside(uv[:, 0], uv[:, 1]) if boundary == "inside" else surface.without_outline().inside(
            uv[:, 0], uv[:, 1])
        ok = ins[faces].all(axis=1) if boundary == "inside" else ins[faces].all(axis=1) & \
            surface.inside(uv[:, 0], uv[:, 1])[faces].any(axis=1)
        if not ok.all():
            polished["dropped_outside"] = int((~ok).sum())
            Xp = surface.points(uv[:, 0], uv[:, 1])
            ok[ok] = _manifold_piece(faces[ok], _quad_area(Xp[faces[ok]]))
            faces, cells = faces[ok], cells[ok]
            used = np.unique(faces)
            remap = -np.ones(len(uv), dtype=np.int64)
            remap[used] = np.arange(len(used))
            faces, uv, dirs_f = remap[faces], uv[used], dirs_f[used]
    T["polish"] = time.perf_counter() - t0
    X = surface.points(uv[:, 0], uv[:, 1])
    nrm = surface.normals(uv[:, 0], uv[:, 1])
    mesh = QuadMesh(X, faces)
    # the two field directions at every vertex, on its tangent plane, the first along corner 0 -> 1
    d1 = dirs_f - np.einsum("ij,ij->i", dirs_f, nrm)[:, None] * nrm
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)
    d2 = np.cross(nrm, d1)
    e01 = X[faces[:, 1]] - X[faces[:, 0]]
    along1 = np.abs(np.einsum("ij,ij->i", e01, d1[faces[:, 0]])) >= np.abs(np.einsum("ij,ij->i", e01, d2[faces[:, 0]]))
    dirs = np.stack([d1, d2] if along1.mean() >= 0.5 else [d2, d1], axis=1)
    coverage, overhang = _coverage(surface, uv, faces, _quad_area(mesh.quads))
    sing_in = g.inside[par.singular_nodes] if len(par.singular_nodes) else np.zeros(0, bool)
    cuts = [g.points[c] for c in par.cuts]
    return PrincipalMesh(mesh, uv, nrm, dirs, cells, surface, float(target), coverage,
                         g.uv[par.singular_nodes[sing_in]] if len(sing_in) else np.zeros((0, 2)),
                         (int(np.ptp(cells[:, 0])) + 2, int(np.ptp(cells[:, 1])) + 2),
                         {"method": "cross field", "boundary": boundary, "overhang": overhang,
                          "singularities": int(sing_in.sum()), "singularities_outside": int((~sing_in).sum()),
                          "cuts": cuts, "cut_length": float(sum(np.linalg.norm(np.diff(c, axis=0), axis=1).sum()
                                                                for c in cuts)),
                          "field_nodes": int(len(g.uv)), "lam": lam, "polish": polished,
                          "outline_weight": cf.notes.get("outline_weight"), "timings_s": T,
                          "inserted_lines": inserted})


def _sides_cross(quads_uv, a, b):
    """``(m,) bool``: does a side of a quad (``quads_uv: (m, 4, 2)``) cross a segment
    ``a[k] -> b[k]`` (``(k, 2)`` each) in the parameter plane?"""
    from scipy.spatial import cKDTree
    p = quads_uv.reshape(-1, 2)
    q = np.roll(quads_uv, -1, axis=1).reshape(-1, 2)
    mid, half = 0.5 * (p + q), 0.5 * np.linalg.norm(q - p, axis=1)
    smid, shalf = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
    r = float(half.max(initial=0.0) + shalf.max(initial=0.0))
    hits = cKDTree(smid).query_ball_point(mid, r)
    i = np.repeat(np.arange(len(p)), [len(h) for h in hits])
    j = np.fromiter((x for h in hits for x in h), dtype=np.int64, count=len(i))
    out = np.zeros(len(p), dtype=bool)
    if len(i):
        def orient(x, y, z):
            return np.sign((y[:, 0] - x[:, 0]) * (z[:, 1] - x[:, 1]) - (y[:, 1] - x[:, 1]) * (z[:, 0] - x[:, 0]))
        o1, o2 = orient(p[i], q[i], a[j]), orient(p[i], q[i], b[j])
        o3, o4 = orient(a[j], b[j], p[i]), orient(a[j], b[j], q[i])
        np.logical_or.at(out, i, (o1 * o2 <= 0) & (o3 * o4 <= 0) & ((o1 != 0) | (o2 != 0)))
    return out.reshape(-1, 4).any(axis=1)


def _manifold_piece(quads, area):
    """``(m,) bool``: the faces of the largest (by area) edge-connected piece of ``quads: (m, 4)``
    after every vertex whose faces form several fans keeps only its largest fan (a vertex where
    two sheets of the map touch)."""
    from scipy.sparse.csgraph import connected_components
    m = len(quads)
    keep = np.ones(m, dtype=bool)
    if m == 0:
        return keep
    for _ in range(8):
        f = np.nonzero(keep)[0]
        q = quads[f]
        a, b = q.ravel(), np.roll(q, -1, axis=1).ravel()          # half-edge a -> b of face f // 4
        fid = np.repeat(np.arange(len(f)), 4)
        corner_a = fid * 4 + np.tile(np.arange(4), len(f))        # corner of a in its face
        corner_b = fid * 4 + (np.tile(np.arange(4), len(f)) + 1) % 4
        key = {}
        for i, (x, y) in enumerate(zip(a.tolist(), b.tolist())):
            key[(x, y)] = i
        r, c = [], []
        for i, (x, y) in enumerate(zip(a.tolist(), b.tolist())):
            j = key.get((y, x))
            if j is not None and j > i:
                # half-edge i: x -> y, half-edge j: y -> x: the corners of x (and of y) meet
                r += [corner_a[i], corner_b[i]]
                c += [corner_b[j], corner_a[j]]
        n4 = 4 * len(f)
        G = sp.coo_matrix((np.ones(len(r)), (r, c)), shape=(n4, n4))
        _, lab = connected_components(G, directed=False)
        vert = q.ravel()
        # fans per vertex: distinct corner components among its corners
        pairs = np.unique(np.stack([vert, lab], 1), axis=0)
        nfans = np.bincount(pairs[:, 0], minlength=int(quads.max()) + 1)
        bad_v = np.nonzero(nfans > 1)[0]
        if not len(bad_v):
            break
        size = np.bincount(lab, minlength=n4)
        drop = np.zeros(len(f), dtype=bool)
        for v in bad_v.tolist():
            cs = np.nonzero(vert == v)[0]
            big = lab[cs[np.argmax(size[lab[cs]])]]
            drop[cs[lab[cs] != big] // 4] = True
        keep[f[drop]] = False
    # the largest piece
    f = np.nonzero(keep)[0]
    if not len(f):
        return keep
    q = quads[f]
    e = np.sort(np.stack([q, np.roll(q, -1, axis=1)], -1).reshape(-1, 2), axis=1)
    owner = np.repeat(np.arange(len(f)), 4)
    _, inv = np.unique(e, axis=0, return_inverse=True)
    inv = inv.ravel()
    G = sp.coo_matrix((np.ones(len(inv)), (owner, inv)), shape=(len(f), inv.max() + 1)).tocsr()
    n_c, lab = connected_components(G @ G.T, directed=False)
    if n_c > 1:
        big = np.argmax(np.bincount(lab, weights=area[f]))
        keep[f[lab != big]] = False
    return keep


def _boundary_loops(quads):
    """Boundary loops of ``quads: (m, 4)`` as lists of vertices (half-edges used once, chained;
    a vertex met twice closes a loop)."""
    he = np.stack([quads, np.roll(quads, -1, axis=1)], -1).reshape(-1, 2)
    key = set(map(tuple, he.tolist()))
    nxt = {}
    for a, b in he.tolist():
        if (b, a) not in key:
            nxt.setdefault(a, []).append(b)
    loops, seen = [], set()
    for start in list(nxt):
        if start in seen:
            continue
        loop, v = [], start
        while v not in seen and v in nxt:
            seen.add(v)
            loop.append(v)
            v = nxt[v][0] if len(nxt[v]) == 1 or nxt[v][0] not in seen else nxt[v][-1]
        if loop:
            loops.append(loop)
    return loops


def _open_holes(quads, X, keep):
    """``keep`` with the faces along a shortest path of faces from every hole of the mesh (a
    boundary loop but the longest) to the outer boundary removed: the frame of a net is carried
    round no loop that encloses a singularity of the field.  ``X: (n, 3)`` vertex places."""
    from scipy.sparse.csgraph import dijkstra
    for _ in range(16):
        f = np.nonzero(keep)[0]
        q = quads[f]
        loops = _boundary_loops(q)
        if len(loops) <= 1:
            break
        length = [np.linalg.norm(X[np.roll(lp, -1)] - X[lp], axis=1).sum() for lp in loops]
        outer = set(loops[int(np.argmax(length))])
        hole = set(loops[int(np.argsort(length)[0])])
        e = np.sort(np.stack([q, np.roll(q, -1, axis=1)], -1).reshape(-1, 2), axis=1)
        owner = np.repeat(np.arange(len(f)), 4)
        _, inv = np.unique(e, axis=0, return_inverse=True)
        inv = inv.ravel()
        G = sp.coo_matrix((np.ones(len(inv)), (owner, inv)), shape=(len(f), inv.max() + 1)).tocsr()
        A = (G @ G.T).tocsr()
        A.setdiag(0)
        A.eliminate_zeros()
        A.data[:] = 1.0
        touches = lambda s: np.nonzero(np.isin(q, list(s)).any(axis=1))[0]
        src, dst = touches(hole), touches(outer)
        dist, pred, sources = dijkstra(A, indices=src, min_only=True, return_predecessors=True)
        t = dst[np.argmin(dist[dst])]
        if not np.isfinite(dist[t]):
            break
        path = [int(t)]
        while pred[path[-1]] >= 0:
            path.append(int(pred[path[-1]]))
        keep[f[path]] = False
    return keep


def _extract(surface, par: FieldParametrization, levels, boundary, min_side: float = 0.05):
    """``(score, uv, faces, cells, directions)`` of the lattice quads at ``offset``, or ``None``:
    a quad is four lattice points ``(k, l), (k+1, l), (k+1, l+1), (k, l+1)`` of one sheet of the
    map (each corner the point of its key nearest to the first corner, within two edges), with
    sides of ``min_side`` to 4 edges and turning with the field (with lines added where a family
    spreads, ``min_side`` drops the slivers they make where it converges again)."""
    keys, uv, tri, sgn = _lattice_points(par, levels)
    if len(keys) < 4:
        return None
    X = surface.points(uv[:, 0], uv[:, 1])
    ins = surface.inside(uv[:, 0], uv[:, 1])
    h = par.h
    by_key = {}
    for i, (a, b) in enumerate(keys.tolist()):
        by_key.setdefault((a, b), []).append(i)

    def near(key, x):
        c = by_key.get(key)
        if c is None:
            return None
        if len(c) == 1:
            j = c[0]
        else:
            j = c[int(np.argmin(np.linalg.norm(X[c] - x, axis=1)))]
        return j if np.linalg.norm(X[j] - x) <= 2.0 * h else None

    quads, cells = [], []
    for i, (a, b) in enumerate(keys.tolist()):
        x = X[i]
        j1, j3 = near((a + 1, b), x), near((a, b + 1), x)
        if j1 is None or j3 is None:
            continue
        j2 = near((a + 1, b + 1), X[j1])
        if j2 is None or j2 == i or j2 == j3:
            continue
        quads.append((i, j1, j2, j3))
        cells.append((a, b))
    if not quads:
        return None
    quads = np.array(quads, dtype=np.int64)
    cells = np.array(cells, dtype=np.int64)
    inq = ins[quads]
    sel = inq.all(axis=1) if boundary == "inside" else inq.any(axis=1)
    q = X[quads]
    edge = np.linalg.norm(np.roll(q, -1, axis=1) - q, axis=2)
    sel &= (edge.max(axis=1) <= 4.0 * h) & (edge.min(axis=1) >= min_side * h)
    # the side (k, l) -> (k+1, l) runs along the first field direction of its triangle
    f1 = par.f[tri[quads[:, 0]], 0]
    side = q[:, 1] - q[:, 0]
    sel &= np.einsum("ij,ij->i", side, f1) > 0.5 * np.linalg.norm(side, axis=1)
    # no quad bridges a cut: its corners would lie on two sheets of the map
    if par.cuts:
        g = par.field.grid
        sel &= ~_sides_cross(uv[quads], np.concatenate([g.uv[c[:-1]] for c in par.cuts]),
                             np.concatenate([g.uv[c[1:]] for c in par.cuts]))
    quads, cells = quads[sel], cells[sel]
    # every edge in at most two quads, once each way (else a quad was made across sheets)
    if len(quads):
        he = np.stack([quads, np.roll(quads, -1, axis=1)], -1).reshape(-1, 2)
        _, inv, cnt = np.unique(he, axis=0, return_inverse=True, return_counts=True)
        dup = (cnt[inv.ravel()] > 1).reshape(-1, 4).any(axis=1)
        quads, cells = quads[~dup], cells[~dup]
    if len(quads):
        keep = _manifold_piece(quads, _quad_area(X[quads]))
        if par.cuts:
            keep = _open_holes(quads, X, keep)
            keep[keep] = _manifold_piece(quads[keep], _quad_area(X[quads[keep]]))
        quads, cells = quads[keep], cells[keep]
    if not len(quads):
        return None
    # the longest side between two neighbouring lines of each family: (k, l) -> (k+1, l) and
    # (k, l+1) -> (k+1, l+1) lie between U-lines k and k+1
    q = X[quads]
    gaps = []
    for fam, (s0, s1) in enumerate((((0, 1), (3, 2)), ((0, 3), (1, 2)))):
        n_l = len(levels[fam])
        g_ = np.zeros(n_l)
        for i0, i1 in (s0, s1):
            np.maximum.at(g_, cells[:, fam], np.linalg.norm(q[:, i1] - q[:, i0], axis=1))
        gaps.append(g_)
    used = np.unique(quads)
    remap = -np.ones(len(keys), dtype=np.int64)
    remap[used] = np.arange(len(used))
    faces = remap[quads]
    uv = uv[used]
    # (k, l) -> (k+1, l) -> (k+1, l+1) -> (k, l+1) is counter-clockwise in (U, V); the faces
    # turn with the surface normal when the map keeps the parameter plane's orientation
    if sgn < 0:
        faces = faces[:, ::-1][:, [3, 0, 1, 2]]
    F1 = par.f[tri[used], 0]
    area = _quad_area(X[used][faces])
    Q = X[used][faces]
    slivers = int(np.count_nonzero(np.linalg.norm(np.roll(Q, -1, axis=1) - Q, axis=2).min(axis=1) < 0.3 * h))
    return float(area.sum()), uv, faces, cells, F1, keys[used], gaps, slivers


def subset(pm: PrincipalMesh, keep) -> PrincipalMesh:
    """``pm`` with only the faces ``keep: (m,) bool`` (and of those the largest manifold piece),
    its vertices renumbered and its coverage measured again."""
    faces = pm.mesh.faces
    keep = np.asarray(keep, dtype=bool).copy()
    f = np.nonzero(keep)[0]
    keep[f[~_manifold_piece(faces[f], _quad_area(pm.mesh.quads[f]))]] = False
    if not keep.any():
        raise RemeshError(f"surface {pm.surface.name!r}: no quad is left", parameter="target")
    faces = faces[keep]
    used = np.unique(faces)
    remap = -np.ones(pm.mesh.n_vertices, dtype=np.int64)
    remap[used] = np.arange(len(used))
    faces = remap[faces]
    mesh = QuadMesh(pm.mesh.vertices[used], faces)
    uv = pm.uv[used]
    coverage, overhang = _coverage(pm.surface, uv, faces, _quad_area(mesh.quads))
    notes = dict(pm.notes, overhang=overhang)
    return PrincipalMesh(mesh, uv, pm.normals[used], pm.directions[used], pm.cells[keep], pm.surface, pm.target,
                         coverage, pm.umbilics, pm.lines, notes)


def polish_lines(surface, uv, faces, keys, *, weight_scale: float, target: float, iterations: int = 20,
                 hold: float = 0.05):
    """Move the vertices of a lattice quad mesh on ``surface`` so that its polylines are
    curvature lines: Gauss-Newton on the parameters ``uv: (n, 2)`` for the residuals

        w_e (x_b - x_a) . p_e / |x_b - x_a|     for every edge (a, b),

    ``p_e`` the principal direction at the edge's midpoint that the edge should cross at a right
    angle (the one nearer its perpendicular), ``w_e = min(1, |k1 - k2| / weight_scale)`` (so that
    near umbilics, where directions are undefined, nothing pulls), and ``hold`` times each
    vertex's move (in lengths of ``target``) as the damping of each Levenberg-Marquardt step
    (so that vertices do not slide along their lines).
    ``keys: (n, 2) int`` are the vertices' lattice points (the Jacobian is taken by finite
    differences in two colours: edges join vertices of opposite parity).  Vertices may leave
    the parameter domain on the way (the surface is evaluated beyond it): the caller drops the
    faces that end outside the region.  Returns the new
    ``uv`` and ``{"iterations", "rms_before_deg", "rms_after_deg", "max_after_deg"}`` (the
    weighted edge misalignment)."""
    from .principal import principal
    q = faces
    e = np.unique(np.sort(np.concatenate([q[:, [0, 1]], q[:, [1, 2]], q[:, [2, 3]], q[:, [3, 0]]]), axis=1), axis=0)
    a, b = e[:, 0], e[:, 1]
    n = len(uv)
    colour = (keys.sum(axis=1) & 1).astype(bool)
    d0 = surface.derivatives(uv[:, 0], uv[:, 1])
    metric = np.sqrt(np.linalg.norm(np.cross(d0[:, 1], d0[:, 2]), axis=1))     # length per parameter unit
    pick = None

    def residuals(x):
        nonlocal pick
        X = surface.points(x[:, 0], x[:, 1])
        mid = 0.5 * (x[a] + x[b])
        pf = principal(surface, mid[:, 0], mid[:, 1])
        t = X[b] - X[a]
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-300)
        c1 = np.einsum("ij,ij->i", t, pf.d1)
        c2 = np.einsum("ij,ij->i", t, pf.d2)
        if pick is None:
            pick = np.abs(c1) < np.abs(c2)          # the edge runs along d2: it must cross d1
        w = np.clip(pf.anisotropy / weight_scale, 0.0, 1.0)
        return w * np.where(pick, c1, c2), w

    x = uv.copy()
    r, w = residuals(x)
    before = float(np.degrees(np.sqrt(np.mean(np.arcsin(np.clip(r, -1, 1)) ** 2))))
    delta = 1e-7 * float(np.ptp(uv, axis=0).max())
    m = len(e)
    hv = np.repeat(hold * metric / target, 2)
    H2 = sp.diags(hv ** 2)
    damping = 1.0
    it = 0
    for it in range(1, iterations + 1):
        rows, cols, vals = [], [], []
        for col in (False, True):
            for k in (0, 1):
                xp = x.copy()
                xp[colour == col, k] += delta
                rp, _ = residuals(xp)
                # the residual of edge (a, b) moves with the one of a, b that has this colour
                owner = np.where(colour[a] == col, a, b)
                rows.append(np.arange(m))
                cols.append(2 * owner + k)
                vals.append((rp - r) / delta)
        J = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m, 2 * n)).tocsr()
        JJ = (J.T @ J).tocsc()
        g = J.T @ r
        c0 = float(r @ r)
        # Levenberg-Marquardt whose damping is the hold: a move of one target costs `hold`
        # times `damping` (anchored at the current place, so the steps converge to lines that
        # are curvature lines exactly, not to a compromise with the start)
        for _ in range(10):
            step = spla.spsolve((JJ + damping * H2).tocsc(), -g, permc_spec="MMD_AT_PLUS_A").reshape(-1, 2)
            x_new = x + step
            r_new, _ = residuals(x_new)
            if float(r_new @ r_new) < c0:
                damping = max(damping / 3, 1e-3)
                break
            damping *= 4
        else:
            break
        x, r = x_new, r_new
        if np.abs(r).max() < 1e-10 or float(r @ r) > (1 - 1e-6) * c0:
            break
    ang = np.degrees(np.arcsin(np.clip(np.abs(r), 0, 1)))
    return x, {"iterations": it, "rms_before_deg": before, "rms_after_deg": float(np.sqrt(np.mean(ang ** 2))),
               "max_after_deg": float(ang.max(initial=0.0))}
