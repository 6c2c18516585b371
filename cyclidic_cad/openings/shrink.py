"""Shrinking the openings (Krasauskas): refine along curvature lines, then fill rings of circular quads.

An opening left by the star of a valence-``n`` vertex is an ``n``-gon whose sides are two mesh
edges each.  :func:`shrink_openings` makes it as small as a given panel size in two exact steps:

1. **Refinement along curvature lines.**  Every strip of faces (a row crossed through opposite
   sides) that reaches an opening's loop is cut into ``r`` strips along curvature lines of its
   patches (:func:`cyclidic_cad.fabrication.panel_layout` with count ``r`` on those strips).  A
   curvature-line rectangle of a Dupin cyclide is circular, so the finer mesh is circular and
   carries *the same surface* with the same frames; the loop's edges are cut ``r`` times, each
   side of the ``n``-gon now has ``2 r`` edges.
2. **Rings inside the opening.**  With caps on a sphere the net is tangent to the cap sphere
   along the loop (:mod:`cyclidic_cad.openings.caps`), and every loop vertex lies on it.  One
   ring of new quads is laid inside the loop, on the cap sphere: at each corner ``c`` of the
   ``n``-gon a corner quad ``(m1, c, m2, p)`` on its two loop edges (``c`` becomes a regular
   vertex), and along each side one quad per loop edge, with one new inner vertex per loop
   vertex.  The inner loop is again an ``n``-gon with 2 fewer edges per side; ``r - 1`` rings
   bring it back to 2 edges per side, about ``1 / r`` of the opening's size.  A quad with its
   corners on a sphere is circular iff it is planar, and the stereographic projection (an
   inversion, which maps circles to circles) turns the problem into concyclic quads in a plane:
   one condition per quad, two unknowns per new vertex.  The new vertices are the minimum-norm
   Newton projection of a guess (each ring one edge length inside the previous one) onto these
   conditions, and are mapped back onto the sphere by the same inversion.

The new quads' patches are pieces of the cap sphere (their frame is the sphere's, carried in
from the loop), so the remaining openings are bounded by arcs of the *same* sphere and the
spherical caps close them exactly.  Around the new, smaller loop the frame closes (the ring is an
annulus of circular faces with valence-4 vertices); :func:`shrink_openings` measures it.

Counting shows why the rings are built on the cap sphere, not on the net's own surface: in space
a ring quad's fourth corner must lie on the circle through three known ones, and the last quad of
each side must also lie on the corner quad's circle (two circles through one point meet again
only when they are cospherical): a ring from ``k`` to ``k - 2`` edges per side has ``n (k - 4)``
degrees of freedom, none for the last ring.  On a sphere every circle is on it, the cosphericity
is automatic and each ring has ``n (k - 3)`` degrees of freedom.

The openings of the cube-sphere dome (valence-3 corners) before any shrinking:

>>> from cyclidic_cad.openings import make_openings
>>> from cyclidic_cad.openings.testmeshes import cube_sphere_dome
>>> ops = make_openings(cube_sphere_dome(4))
>>> diameter, longest = opening_size(ops.mesh, ops.openings[0])
>>> round(diameter, 4), round(longest, 4)
(0.6058, 0.308)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError
from ..frames import Frame
from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .caps import fit_cap
from .topology import Opening, OpeningError, OpeningSet, _ring_chain

__all__ = ["ShrinkError", "ShrinkResult", "OpeningShrink", "shrink_openings", "opening_size", "ring_rings"]


class ShrinkError(OpeningError):
    """An opening that cannot be shrunk as asked (no spherical cap, a side with too few edges for
    a ring, a ring that the projection cannot make circular)."""


@dataclass(frozen=True)
class OpeningShrink:
    """What :func:`shrink_openings` did to one opening (lengths in mesh units).

    Attributes
    ----------
    centre: int — the (first) irregular vertex of the opening, in the *input* mesh.
    size_before, size_after: float — diameter of the loop (largest distance of two loop vertices).
    edge_before, edge_after: float — the loop's longest edge (chord).
    sides_before, sides_after: (n,) int — edges per side of the ``n``-gon.
    rings: int — rings of quads added inside.
    closure: float — frame closure residual around the new loop, measured on the new net.
    cap_radius, cap_gap: float — the sphere closing the new loop (fitted to its arcs) and its gap.
    sphere_drift: float — largest distance of a new ring vertex from the original cap sphere.
    """

    centre: int
    size_before: float
    size_after: float
    edge_before: float
    edge_after: float
    sides_before: tuple
    sides_after: tuple
    rings: int
    closure: float
    cap_radius: float
    cap_gap: float
    sphere_drift: float

    def as_dict(self) -> dict:
        return {"centre": self.centre, "size_before": self.size_before, "size_after": self.size_after,
                "edge_before": self.edge_before, "edge_after": self.edge_after,
                "sides_before": list(self.sides_before), "sides_after": list(self.sides_after),
                "rings": self.rings, "closure_residual": self.closure, "cap_radius": self.cap_radius,
                "cap_gap": self.cap_gap, "sphere_drift": self.sphere_drift}


@dataclass
class ShrinkResult:
    """Outcome of :func:`shrink_openings`.

    Attributes
    ----------
    net: CyclidicNet — one net on the refined, partly filled mesh.
    openings: OpeningSet — the smaller openings of ``net.mesh`` (``centres`` and
        ``removed_faces`` keep the input mesh's indices, ``loop``/``ring_faces`` are of ``net.mesh``).
    closure: (k,) float — frame closure residual per opening, measured on ``net``.
    caps: list[Cap] — per opening the sphere fitted to its boundary arcs (``Cap.gap`` measured).
    refinement: int — ``r``: the strips reaching the openings were cut into ``r`` strips.
    per_opening: list[OpeningShrink]
    ring_faces: (q,) int — the faces of ``net.mesh`` added inside the openings.
    opening_ring_faces: list of (q_i,) int — the same, per opening.
    max_circularity: float — largest circularity residual of ``net.mesh``'s faces.
    strips: (s,) float — parameter closure of every closed strip of ``net.mesh``
        (:func:`~cyclidic_cad.openings.build.strip_closures`).  The rings make new closed strips
        (a ring's quads along a side, turned outwards at the corner quad, can come back through
        another opening); the rings' free parameters are *not* used to close them, so a panel
        layout with several panels across such a strip is refused (one panel is fine).
    message: str
    """

    net: CyclidicNet
    openings: OpeningSet
    closure: np.ndarray
    caps: list
    refinement: int
    per_opening: list
    ring_faces: np.ndarray
    max_circularity: float
    message: str = ""
    vertex_map: np.ndarray = field(default=None, repr=False)
    opening_ring_faces: list = field(default_factory=list)
    strips: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def report(self) -> dict:
        return {"max_opening_before": max((p.size_before for p in self.per_opening), default=0.0),
                "max_opening_after": max((p.size_after for p in self.per_opening), default=0.0),
                "refinement": self.refinement, "faces": int(self.net.mesh.n_faces),
                "ring_faces": int(len(self.ring_faces)), "max_circularity": self.max_circularity,
                "closed_strips": int(len(self.strips)),
                "max_strip_closure": float(np.abs(self.strips).max()) if len(self.strips) else 0.0,
                "openings": [p.as_dict() for p in self.per_opening]}


# ---------------------------------------------------------------------- measuring
def opening_size(mesh: QuadMesh, opening) -> tuple[float, float]:
    """``(diameter, longest edge)`` of the opening's loop: the largest distance between two loop
    vertices, and the longest loop chord (mesh units)."""
    P = mesh.vertices[opening.loop]
    d = np.linalg.norm(P[:, None] - P[None], axis=-1)
    e = np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1)
    return float(d.max()), float(e.max())


def _side_counts(opening) -> tuple:
    loop = list(opening.loop.tolist())
    pos = [loop.index(int(c)) for c in opening.corners]
    L = len(loop)
    return tuple(int((pos[(j + 1) % len(pos)] - pos[j]) % L) for j in range(len(pos)))


# ---------------------------------------------------------------------- step 1: refinement
def _refine(net: CyclidicNet, openings, r: int):
    """Cut every strip reaching a loop into ``r``; returns ``(mesh, old -> new vertex map (n,),
    frame)`` of the finer circular mesh on the same patches."""
    from ..fabrication.layout import panel_layout   # same package family; lazy (fabrication imports openings)
    mesh = net.mesh
    base = panel_layout(net)
    strips = set()
    for o in openings:
        L = len(o.loop)
        for i in range(L):
            strips.add(int(base.strip_of_edge[mesh.edge_index(int(o.loop[i]), int(o.loop[(i + 1) % L]))]))
    lay = panel_layout(net, counts={s: int(r) for s in strips})
    vmap = np.full(mesh.n_vertices, -1, dtype=np.int64)
    fv = mesh.faces
    for f, ids in enumerate(lay.grid_ids):
        nu, nv = ids.shape[0] - 1, ids.shape[1] - 1
        vmap[fv[f]] = [ids[0, 0], ids[nu, 0], ids[nu, nv], ids[0, nv]]
    # the seed: the panel at corner 0 of the net's seed face, same vertex, normal and tangent
    f0 = int(net.frame.face)
    k0 = int(net.frame.corner(mesh))
    cf = net.corner_frames[f0, k0]
    ids = lay.grid_ids[f0]
    nu, nv = ids.shape[0] - 1, ids.shape[1] - 1
    cell = {0: (0, 0), 1: (nu - 1, 0), 2: (nu - 1, nv - 1), 3: (0, nv - 1)}[k0]
    panel = int(np.nonzero((lay.panel_patch == f0) & np.all(lay.panel_cell == cell, axis=1))[0][0])
    frame = Frame(panel, int(vmap[fv[f0, k0]]), cf[:, 2], cf[:, 0])
    return lay.mesh, vmap, frame


def _boundary_next(mesh: QuadMesh) -> dict:
    """Boundary vertex -> next vertex, in the direction *against* the faces' orientation (the
    direction of an opening's loop)."""
    nxt = {}
    be = mesh.boundary_edges
    for e in be:
        f = int(mesh.edge_faces[e][mesh.edge_faces[e] >= 0][0])
        s = int(mesh.edge_sides[e][mesh.edge_faces[e] >= 0][0])
        a, b = int(mesh.faces[f, s]), int(mesh.faces[f, (s + 1) % 4])
        nxt[b] = a
    return nxt


def _trace_loop(nxt: dict, start: int, centre: int) -> np.ndarray:
    loop = [int(start)]
    while True:
        t = nxt.get(loop[-1])
        if t is None:
            raise ShrinkError(f"the refined loop of the opening at vertex {centre} is not closed (at vertex {loop[-1]})",
                              vertex=centre)
        if t == loop[0]:
            return np.array(loop, dtype=np.int64)
        if t in loop or len(loop) > len(nxt):
            raise ShrinkError(f"the refined loop of the opening at vertex {centre} is not simple", vertex=centre)
        loop.append(t)


# ---------------------------------------------------------------------- step 2: rings
def _concyclic(P):
    """Residual ``(q,)`` and gradient ``(q, 4, 2)`` of the concyclicity determinant of planar
    quads ``P: (q, 4, 2)``: ``det [x, y, x^2 + y^2, 1]``."""
    q = len(P)
    M = np.concatenate([P, (P * P).sum(-1, keepdims=True), np.ones((q, 4, 1))], axis=-1)   # (q, 4, 4)
    C = np.empty((q, 4, 4))
    for i in range(4):
        ri = [a for a in range(4) if a != i]
        for j in range(4):
            cj = [b for b in range(4) if b != j]
            C[:, i, j] = (-1) ** (i + j) * np.linalg.det(M[:, ri][:, :, cj])
    det = (M[:, 0] * C[:, 0]).sum(-1)
    g = np.stack([C[..., 0] + 2 * P[..., 0] * C[..., 2], C[..., 1] + 2 * P[..., 1] * C[..., 2]], axis=-1)
    return det, g


def _project(X, Q, free, tol, max_iter):
    """Move the points ``X[free]`` (``(p, 2)``) until the quads ``Q`` are concyclic.

    First a homotopy: least squares of the concyclicity rows (each scaled by its quad's mean
    edge to the 4th power) and a fading umbrella term (each free point towards the mean of its
    neighbours, weight 1, 0.1, 0.01, 0.001), which keeps the points apart (the conditions also
    hold for quads with two coinciding corners); then minimum-norm Newton steps onto the
    conditions.  Returns ``(X, residual)``."""
    from scipy.optimize import least_squares
    from scipy.sparse import coo_matrix
    n_all = len(X)
    col = np.full(n_all, -1, dtype=np.int64)
    col[free] = np.arange(len(free))
    q0 = X[Q]
    h = np.linalg.norm(np.roll(q0, -1, axis=1) - q0, axis=-1).mean(axis=1)
    h4 = h ** 4
    rows = np.arange(len(Q))
    a_ = np.r_[Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3]]
    b_ = np.r_[Q[:, 1], Q[:, 2], Q[:, 3], Q[:, 0]]
    A = coo_matrix((np.ones(2 * len(a_)), (np.r_[a_, b_], np.r_[b_, a_])), shape=(n_all, n_all)).tocsr()
    A.data[:] = 1.0
    A = A[free]
    deg = np.asarray(A.sum(axis=1)).ravel()
    Lap = (A.multiply(1.0 / deg[:, None])).tocsr()          # mean of the neighbours
    hm = float(np.median(h))

    def cyc(X):
        r, g = _concyclic(X[Q])
        return r / h4, g / h4[:, None, None]

    def jac_cyc(g):
        J = np.zeros((len(Q), 2 * len(free)))
        for a in range(4):
            cc = col[Q[:, a]]
            ok = cc >= 0
            J[rows[ok], 2 * cc[ok]] += g[ok, a, 0]
            J[rows[ok], 2 * cc[ok] + 1] += g[ok, a, 1]
        return J

    Lf = Lap[:, free].toarray()
    Lx = np.kron(np.eye(len(free)) - Lf, np.eye(2))             # d(umbrella)/dz
    z = X[free].reshape(-1).copy()
    r0, _ = cyc(X)
    homotopy = (1.0, 0.1, 0.01, 1e-3) if np.abs(r0).max() > tol else ()     # a concyclic guess stays

    def with_z(z):
        Y = X.copy()
        Y[free] = z.reshape(-1, 2)
        return Y

    for w in homotopy:
        def fun(z):
            Y = with_z(z)
            r, _ = cyc(Y)
            u = (Y[free] - Lap @ Y).reshape(-1) / hm
            return np.r_[r, w * u]

        def jac(z):
            _, g = cyc(with_z(z))
            return np.vstack([jac_cyc(g), w * Lx / hm])

        z = least_squares(fun, z, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200).x
    Xc = with_z(z)
    r, g = cyc(Xc)
    res = float(np.abs(r).max())
    for _ in range(max_iter):
        if res <= tol:
            break
        dz = np.linalg.lstsq(jac_cyc(g), -r, rcond=None)[0]
        Xn = Xc.copy()
        Xn[free] += dz.reshape(-1, 2)
        rn, gn = cyc(Xn)
        resn = float(np.abs(rn).max())
        if not resn < res:
            break
        Xc, r, g, res = Xn, rn, gn, resn
    return Xc, res


def ring_rings(W, corners, rings: int, *, tol: float = 1e-13, max_iter: int = 60, guess: str = "copy"):
    """Rings of concyclic quads inside a planar ``n``-gon loop.

    Parameters
    ----------
    W: (L, 2) float — the loop's points (fixed), in loop order.
    corners: (n,) int — positions in ``W`` of the n-gon's corners (increasing); every side must
        have at least ``2 (rings + 1)`` edges.
    rings: number of rings.
    guess: ``"copy"`` (below) or ``"offset"``: each loop point moved along the polygon's inward
        normal by its mean edge length, a corner's point to ``m1 + m2 - c``.

    Each ring is guessed as a smaller copy of the (guessed) loop before it (each side resampled at
    ``k - 2`` equal arc lengths, scaled by ``(k - 2) / k`` about the loop's centroid, so the
    corners keep their angles), then projected onto the concyclic quads nearest to the guess
    (:func:`_project`), all rings at once.

    Returns ``(points (p, 2), quads (q, 4) int, inner (L', ) int, inner_corners (n,) int)``:
    indices ``< L`` are loop points, ``>= L`` are ``points[i - L]``; ``inner`` is the last inner
    loop (in the same direction) and ``inner_corners`` the positions of its corners in it.
    Raises ``ValueError`` when a side is too short or the projection does not converge.
    """
    W = np.asarray(W, dtype=float)
    L = len(W)
    X = W.copy()
    quads = np.zeros((0, 4), dtype=np.int64)
    loop = np.arange(L)
    cpos = np.asarray(corners, dtype=np.int64)
    for ring in range(rings):
        Lr = len(loop)
        n = len(cpos)
        ks = [int((cpos[(j + 1) % n] - cpos[j]) % Lr) for j in range(n)]
        if min(ks) < 4:
            j = int(np.argmin(ks))
            raise ValueError(f"ring {ring + 1}: side {j} has {ks[j]} edges; a ring needs at least 4 per side")
        P = X[loop]
        # the guess: the loop itself, each side resampled at k - 2 equal arc lengths, scaled about
        # the loop's area centroid by (K - 2) / K (K: edges of the longest side)
        Pn = np.roll(P, -1, axis=0)
        cr = P[:, 0] * Pn[:, 1] - P[:, 1] * Pn[:, 0]
        area = 0.5 * cr.sum()
        g = ((P + np.roll(P, -1, axis=0)) * cr[:, None]).sum(axis=0) / (6.0 * area)
        sc = (max(ks) - 2.0) / max(ks)
        base = len(X)
        pts, side_ids = [], []
        tang = np.roll(P, -1, axis=0) - np.roll(P, 1, axis=0)
        inward = np.stack([-tang[:, 1], tang[:, 0]], axis=1) * np.sign(area)
        with np.errstate(invalid="ignore", divide="ignore"):  # a collapsed loop: refused by the fold check below
            inward /= np.linalg.norm(inward, axis=1, keepdims=True)
        width = 0.5 * (np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1) + np.linalg.norm(P - np.roll(P, 1, axis=0), axis=1))
        for j in range(n):
            c, k = int(cpos[j]), ks[j]
            side_ids.append(base + len(pts) + np.arange(k - 2))
            if guess == "offset":          # each loop point moved inwards by the local edge length
                pts.append(P[(c - 1) % Lr] + P[(c + 1) % Lr] - P[c])
                pts.extend(P[(c + i) % Lr] + width[(c + i) % Lr] * inward[(c + i) % Lr] for i in range(2, k - 1))
                continue
            S_ = P[[(c + i) % Lr for i in range(k + 1)]]
            ell = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(S_, axis=0), axis=1))]
            t = np.linspace(0.0, ell[-1], k - 1)[:-1]              # the inner side's points but its end
            Si = np.stack([np.interp(t, ell, S_[:, 0]), np.interp(t, ell, S_[:, 1])], axis=1)
            pts.extend(g + sc * (Si - g))
        inner, inner_c, new_q = [], [], []
        for j in range(n):
            c, k = int(cpos[j]), ks[j]
            side = [int(loop[(c + i) % Lr]) for i in range(k + 1)]
            ids = list(side_ids[j]) + [int(side_ids[(j + 1) % n][0])]     # p_1 .. p_{k-1}
            new_q.append([int(loop[(c - 1) % Lr]), side[0], side[1], ids[0]])   # corner quad
            for i in range(1, k - 1):     # strip quads along the side
                new_q.append([side[i], side[i + 1], ids[i], ids[i - 1]])
            inner_c.append(len(inner))
            inner.extend(ids[:-1])
        X = np.concatenate([X, np.array(pts)])
        quads = np.concatenate([quads, np.array(new_q, dtype=np.int64)])
        loop = np.array(inner, dtype=np.int64)
        cpos = np.array(inner_c, dtype=np.int64)
    if max_iter > 0 and len(quads):
        X, res = _project(X, quads, np.arange(L, len(X)), tol, max_iter)
        if not res <= 1e3 * tol:
            raise ValueError(f"the rings' quads did not become concyclic (residual {res:.2e})")
    if len(quads):                         # every quad convex, all turning the same way
        q = X[quads]
        d = np.roll(q, -1, axis=1) - q
        turn = d[..., 0] * np.roll(d, -1, axis=1)[..., 1] - d[..., 1] * np.roll(d, -1, axis=1)[..., 0]
        with np.errstate(divide="ignore", invalid="ignore"):     # a collapsed side gives nan: bad too
            turn /= np.linalg.norm(d, axis=-1) * np.linalg.norm(np.roll(d, -1, axis=1), axis=-1)
        sign = np.sign(np.nanmedian(turn))
        bad = np.nonzero(np.any(~(sign * turn > 1e-3), axis=1))[0]
        if bad.size:
            raise ValueError(f"{bad.size} of the {len(quads)} ring quads fold or collapse (the first in ring "
                             f"{_ring_of(quads, bad[0], L, corners, rings)})")
    return X[L:], quads, loop, cpos


def _ring_of(quads, q, L, corners, rings):
    """1-based ring of quad ``q`` (rings are stored one after the other)."""
    counts, Lr = [], L
    n = len(corners)
    for _ in range(rings):
        counts.append(Lr - n)              # n corner quads and n (k - 2) strip quads, L = n k
        Lr -= 2 * n
    edges = np.cumsum(counts)
    return int(np.searchsorted(edges, q, side="right")) + 1


def _sphere_inversion(C, rho, u):
    """The inversion centred at the antipode of the pole ``C + rho u`` with radius ``2 rho``:
    it maps the sphere ``(C, rho)`` onto its tangent plane at the pole and back (circles to
    circles)."""
    S = C - rho * u
    k = 4.0 * rho * rho

    def inv(x):
        d = x - S
        return S + k * d / (d * d).sum(-1, keepdims=True)
    return inv


def _side_shape(W, pos):
    """``(n,) turning, (n,) length`` of each side of the planar loop ``W: (L, 2)`` (corners at
    ``pos``): the sum of the turning angles at the side's inner vertices, and its length."""
    L = len(W)
    d = np.roll(W, -1, axis=0) - W
    ang = np.arctan2(np.roll(d, 1, axis=0)[:, 0] * d[:, 1] - np.roll(d, 1, axis=0)[:, 1] * d[:, 0],
                     (np.roll(d, 1, axis=0) * d).sum(axis=1))          # turning at each vertex
    ln = np.linalg.norm(d, axis=1)
    n = len(pos)
    turn, length = np.empty(n), np.empty(n)
    for j in range(n):
        idx = [(pos[j] + i) % L for i in range(int((pos[(j + 1) % n] - pos[j]) % L) + 1)]
        turn[j] = ang[idx[1:-1]].sum()
        length[j] = ln[idx[:-1]].sum()
    return turn, length


def _projection(P, pos, C, rho):
    """Maps between the cap sphere ``(C, rho)`` and a plane in which the loop ``P: (L, 3)`` (on
    the sphere, corners at ``pos``) is as regular as the sphere allows: a stereographic
    projection (an inversion, circles to circles) whose pole is chosen by a small search so that
    the ``n`` sides turn by equal angles and have equal lengths (a Möbius normalisation: the
    corner angles do not change).  Returns ``(to_plane(X (k, 3)) -> (k, 2), to_sphere(Y (k, 2))
    -> (k, 3))``, the plane scaled so that the loop spans about 1."""
    from scipy.optimize import minimize
    u0 = P.mean(axis=0) - C
    u0 /= np.linalg.norm(u0)
    a1 = np.cross(u0, [1.0, 0, 0] if abs(u0[0]) < 0.9 else [0, 1.0, 0])
    a1 /= np.linalg.norm(a1)
    a2 = np.cross(u0, a1)

    def maps(ab):
        u = u0 + ab[0] * a1 + ab[1] * a2
        u /= np.linalg.norm(u)
        e1 = np.cross(u, a2)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        inv = _sphere_inversion(C, rho, u)
        pole = C + rho * u

        def plane(X):
            Y = inv(X) - pole
            return np.stack([Y @ e1, Y @ e2], axis=-1)
        W = plane(P)
        s = float(np.abs(W - W.mean(axis=0)).max())
        g = W.mean(axis=0)
        return (lambda X: (plane(X) - g) / s,
                lambda Y: inv(pole + ((s * Y[:, 0] + g[0])[:, None] * e1 + (s * Y[:, 1] + g[1])[:, None] * e2)))

    def unevenness(ab):
        turn, length = _side_shape(maps(ab)[0](P), pos)
        return float(np.var(turn) + np.var(length / length.mean()))

    best = minimize(unevenness, np.zeros(2), method="Nelder-Mead",
                    options={"xatol": 1e-4, "fatol": 1e-10, "maxiter": 400})
    return maps(best.x if best.fun < unevenness(np.zeros(2)) else np.zeros(2))


# ---------------------------------------------------------------------- the whole step
def shrink_openings(result, openings=None, *, max_opening: float, tol: Tolerance = DEFAULT_TOLERANCE,
                    max_refinement: int = 16) -> ShrinkResult:
    """Make every opening no larger than ``max_opening`` (its loop's diameter, in mesh units).

    Parameters
    ----------
    result: an :class:`~cyclidic_cad.openings.OpeningsResult` (its ``net`` and ``openings``), or a
        :class:`~cyclidic_cad.CyclidicNet` with ``openings`` (an ``OpeningSet`` or a list of
        ``Opening`` of that net's mesh).
    max_opening: the largest allowed loop diameter after shrinking (> 0).
    max_refinement: the largest ``r`` tried (strips are cut into ``r``; ``r - 1`` rings).

    Every opening's boundary arcs must lie on one sphere (build with ``caps="sphere"``, or a net
    on a sphere): the rings are laid on that sphere.  Raises :class:`ShrinkError` naming the
    opening otherwise, or when the rings cannot be made circular.
    """
    if not (np.isfinite(max_opening) and max_opening > 0):
        raise CyclidicInputError(f"max_opening must be a positive length, got {max_opening!r}", parameter="max_opening")
    net = getattr(result, "net", result)
    if openings is None:
        openings = getattr(result, "openings", None)
    ops = list(openings.openings) if isinstance(openings, OpeningSet) else list(openings or [])
    if not isinstance(net, CyclidicNet):
        raise CyclidicInputError("shrink_openings needs a net (an OpeningsResult that converged, or a CyclidicNet)",
                                 parameter="result")
    mesh = net.mesh
    sizes = [opening_size(mesh, o) for o in ops]
    caps0 = [fit_cap(net, o, "sphere") for o in ops]
    scale = float(np.linalg.norm(np.ptp(mesh.vertices[np.unique(mesh.faces)], axis=0)))
    for o, c in zip(ops, caps0):
        if not c.gap <= tol.circularity * max(c.radius, scale):
            raise ShrinkError(f"the opening at vertex {int(o.centres[0])}: its boundary arcs are {c.gap:.2e} off one "
                              "sphere; shrinking lays the rings on the cap sphere: build the openings with "
                              "caps='sphere'", vertex=int(o.centres[0]))
    biggest = max((s[0] for s in sizes), default=0.0)
    if not ops or biggest <= max_opening:
        res = _assemble(net, ops, sizes, caps0, 1, tol, mesh, np.arange(mesh.n_vertices), [], [])
        return res
    r = max(2, int(np.ceil(biggest / max_opening)))
    last = None
    while r <= max_refinement:
        try:
            res = _shrink_once(net, ops, sizes, caps0, r, tol)
        except ShrinkError as err:
            if last is None:
                raise
            worst = max(last.per_opening, key=lambda p: p.size_after)
            raise ShrinkError(f"{err}; with {r - 2} ring{'s' if r != 3 else ''} the opening at vertex {worst.centre} is "
                              f"{worst.size_after:.3g} across (max_opening={max_opening:.3g})",
                              vertex=err.vertex) from None
        last = res
        if max(p.size_after for p in res.per_opening) <= max_opening:
            return res
        r += 1
    worst = int(np.argmax([p.size_after for p in last.per_opening]))
    raise ShrinkError(f"the opening at vertex {int(ops[worst].centres[0])} is still {last.per_opening[worst].size_after:.3g}"
                      f" across after refinement {max_refinement} ({max_refinement - 1} rings), more than "
                      f"max_opening={max_opening:.3g}", vertex=int(ops[worst].centres[0]))


def _shrink_once(net, ops, sizes, caps0, r, tol):
    fine, vmap, frame = _refine(net, ops, r)
    nxt = _boundary_next(fine)
    V = [fine.vertices]
    nV = fine.n_vertices
    faces = [fine.faces]
    new_loops, drift = [], []
    ring_faces = []
    m0 = fine.n_faces
    for o, cap in zip(ops, caps0):
        centre = int(o.centres[0])
        corners = vmap[o.corners]
        loop = _trace_loop(nxt, int(corners[0]), centre)
        pos = np.array([int(np.nonzero(loop == c)[0][0]) for c in corners])
        if np.any(np.diff(pos) <= 0):
            raise ShrinkError(f"the corners of the opening at vertex {centre} are not in loop order after refinement",
                              vertex=centre)
        C, rho = np.asarray(cap.centre, dtype=float), float(cap.radius)
        to_plane, to_sphere = _projection(fine.vertices[loop], pos, C, rho)
        W = to_plane(fine.vertices[loop])
        try:
            pts, Q, inner, ic = ring_rings(W, pos, r - 1)
        except ValueError as err:
            try:                           # the other guess
                pts, Q, inner, ic = ring_rings(W, pos, r - 1, guess="offset")
            except ValueError as err2:
                raise ShrinkError(f"the opening at vertex {centre}: no {r - 1} rings of circular quads on its cap "
                                  f"sphere: {err} from a smaller copy of the loop, {err2} from the loop offset "
                                  "inwards; the loop is too far from a regular n-gon there (a larger max_opening "
                                  "needs fewer rings)", vertex=centre) from None
        X3 = to_sphere(pts)
        drift.append(float(np.abs(np.linalg.norm(X3 - C, axis=1) - rho).max()) if len(X3) else 0.0)
        gid = np.concatenate([loop, nV + np.arange(len(X3))])
        faces.append(gid[Q])
        ring_faces.append(sum(len(f) for f in faces[:-1]) + np.arange(len(Q)))
        V.append(X3)
        nV += len(X3)
        new_loops.append((gid[inner], gid[inner[ic]]))
    mesh = QuadMesh(np.concatenate(V), np.concatenate(faces))
    ring = np.concatenate(ring_faces) if ring_faces else np.zeros(0, dtype=np.int64)
    assert ring.size == 0 or ring.min() >= m0
    out = _assemble(net, ops, sizes, caps0, r, tol, mesh, vmap, new_loops, drift, frame, ring)
    out.opening_ring_faces = ring_faces
    return out


def _assemble(net, ops, sizes, caps0, r, tol, mesh, vmap, new_loops, drift, frame=None, ring=None):
    from .build import closure_residuals, strip_closures
    from .strips import closed_strips
    if frame is None:          # nothing to do: the same net, the same openings
        new_net, new_ops, ring = net, list(ops), np.zeros(0, dtype=np.int64)
    else:
        try:
            new_net = CyclidicNet(mesh, frame, tol=tol)
            new_net.patches
        except CyclidicInputError as err:
            raise ShrinkError(f"the shrunk mesh gives no net ({err.where}): {err}", face=err.face, edge=err.edge,
                              vertex=err.vertex) from None
        bset = set(mesh.boundary_vertices.tolist())
        new_ops = []
        for o, (loop, corners) in zip(ops, new_loops):
            rf, rs = _ring_chain(mesh, loop, bset, o.centres)
            new_ops.append(Opening(centres=o.centres, valence=o.valence, removed_faces=o.removed_faces, loop=loop,
                                   corners=corners, ring_faces=rf, ring_sides=rs))
    clos = closure_residuals(new_net, new_ops)
    caps = [fit_cap(new_net, o, "sphere") for o in new_ops]
    per = []
    for i, (o, no) in enumerate(zip(ops, new_ops)):
        sa = opening_size(new_net.mesh, no)
        per.append(OpeningShrink(centre=int(o.centres[0]), size_before=sizes[i][0], size_after=sa[0],
                                 edge_before=sizes[i][1], edge_after=sa[1], sides_before=_side_counts(o),
                                 sides_after=_side_counts(no), rings=max(r - 1, 0) if frame is not None else 0,
                                 closure=float(clos[i]), cap_radius=caps[i].radius, cap_gap=caps[i].gap,
                                 sphere_drift=drift[i] if drift else 0.0))
    circ = float(new_net.mesh.circularity_residuals().max())
    oset = OpeningSet(new_net.mesh, new_ops, np.arange(new_net.mesh.n_faces), new_net.mesh)
    sclos = strip_closures(new_net, closed_strips(new_net.mesh))
    msg = (f"shrink: refinement {r} ({max(r - 1, 0)} rings), {new_net.mesh.n_faces} faces; "
           + "; ".join(f"opening at vertex {p.centre}: {p.size_before:.3g} -> {p.size_after:.3g} across, "
                       f"closure {p.closure:.1e}, cap gap {p.cap_gap:.1e}" for p in per)
           + f"; max circularity {circ:.1e}")
    if len(sclos):
        msg += (f"; {len(sclos)} closed strips, parameter closure up to {np.abs(sclos).max():.1e}"
                + (" (one panel across those above 1e-9)" if np.abs(sclos).max() > tol.circularity else ""))
    return ShrinkResult(new_net, oset, clos, caps, r, per, ring, circ, msg, vmap, strips=sclos)
