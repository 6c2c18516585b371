"""Panel layout: every cyclide patch cut along its curvature lines into planar circular panels.

A patch is parameterised by curvature lines, so the cells of any parameter grid ``(u_a, v_b)``
on it are exactly circular and planar, and the surface normals at the grid points are
torsion-free node axes (``shared/design/cyclide-math.md`` §6).  This module makes one such grid
per patch so that the grids of neighbouring patches agree on their shared boundary arc, which
makes the panels of the whole net one watertight quad mesh.

Strips
------
The number of panels along a patch side must be the same for the two patches sharing that side,
and inside a patch the two opposite sides (0 and 2, or 1 and 3) carry the same iso-lines.  The
net edges therefore fall into *strips* (a row or column of the net): one count per strip.

Parameters
----------
Neighbours parametrise their shared arc at different speeds (their rational parametrisations
differ by the Möbius map of :meth:`~cyclidic_cad.patches.PatchSet.shared_edge_ratio`), and the
iso-line ``u = t`` of a patch reaches its opposite side at the same ``t``.  So the parameters are
chosen once per strip (equal arc angles on the strip's longest boundary arc) and
carried face to face with the exact reparametrisation.  On a strip that closes on itself the
carried parameters must come back to the ones it started from; if they do not (to
``tol.circularity``), no watertight curvature-line layout with more than one panel across that
strip exists and :class:`PanelLayoutError` says so, naming the strip and its faces.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import panel_layout
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=8, nv=6))
>>> lay = panel_layout(net, counts=3)
>>> lay.mesh.n_faces, lay.mesh.is_closed
(432, True)
>>> bool(lay.mesh.planarity_residuals().max() < 1e-9)
True
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import CyclidicInputError
from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..patches import bernstein
from ..tolerance import Tolerance
from ..values import digest, freeze, frozen, immutable_dataclass, init_memo, memo, same

__all__ = ["PanelLayout", "PanelLayoutError", "panel_layout", "arc_angle_parameters"]


class PanelLayoutError(CyclidicInputError):
    """No watertight curvature-line panel layout for the requested counts (bad counts, or a
    closed strip whose parameters do not come back)."""


# ---------------------------------------------------------------------- helpers
def _side_params(P, side):
    """Parameters of a face's iso-lines on its ``side`` (corner k -> k+1), ascending."""
    return P if side in (0, 1) else 1.0 - P[::-1]


def _dir_params(t, side):
    """Inverse of :func:`_side_params`."""
    return t if side in (0, 1) else 1.0 - t[::-1]


def arc_angle_parameters(weights, n: int) -> np.ndarray:
    """Parameters ``(n + 1,)`` that cut a rational quadratic circular arc with homogeneous
    weights ``(w0, w1, w2)`` into ``n`` pieces of equal arc angle.

    The arc is brought to standard form (``t = r s / ((1 - s) + r s)``, ``r = sqrt(w0 / w2)``,
    middle weight ``c = r w1 / w0 = cos(theta / 2)``); there the point at angle ``psi`` from
    the arc's middle has ``s = (1 + tan(psi / 2) / tan(theta / 4)) / 2`` (the parameter of a
    rational conic is a projective, i.e. Möbius, function of ``tan(psi / 2)``).  A straight arc
    (``c = 1``) gets equal lengths.
    """
    w0, w1, w2 = (float(x) for x in weights)
    r = np.sqrt(w0 / w2)
    c = float(np.clip(r * w1 / w0, -1.0, 1.0))
    theta = 2.0 * np.arccos(c)
    k = np.arange(n + 1) / n
    if theta < 1e-9:
        s = k
    else:
        psi = theta * (k - 0.5)
        s = 0.5 * (1.0 + np.tan(psi / 2) / np.tan(theta / 4))
    s[0], s[-1] = 0.0, 1.0
    return r * s / ((1.0 - s) + r * s)


def _evaluate(Q, T, S):
    """Points and unit normals of patches ``Q: (k, 3, 3, 4)`` on per-patch grids
    ``T: (k, a)``, ``S: (k, b)`` -> ``(k, a, b, 3)`` each."""
    bu, bv = bernstein(T), bernstein(S)
    du, dv = bernstein(T, 1), bernstein(S, 1)
    X = np.einsum("kai,kbj,kijc->kabc", bu, bv, Q)
    Xu = np.einsum("kai,kbj,kijc->kabc", du, bv, Q)
    Xv = np.einsum("kai,kbj,kijc->kabc", bu, dv, Q)
    w = X[..., 3:]
    P = X[..., :3] / w
    n = np.cross(Xu[..., :3] - P * Xu[..., 3:], Xv[..., :3] - P * Xv[..., 3:])
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return P, n


def _components(n, a, b):
    """Connected components of ``n`` nodes joined by pairs ``a[i]-b[i]``."""
    g = coo_matrix((np.ones(len(a)), (np.asarray(a), np.asarray(b))), shape=(n, n))
    return connected_components(g, directed=False)


def _panel_side_net_edge(net, face_counts, panel_patch, panel_cell):
    """``(P, 4) int``: the net edge under each panel side, -1 inside a patch."""
    out = np.full((len(panel_patch), 4), -1, dtype=np.int64)
    fe = net.mesh.face_edges
    f, (i, j) = panel_patch, panel_cell.T
    nu, nv = face_counts[f, 0], face_counts[f, 1]
    for side, on in ((0, j == 0), (1, i == nu - 1), (2, j == nv - 1), (3, i == 0)):
        out[on, side] = fe[f[on], side]
    return out


# ---------------------------------------------------------------------- the layout
@immutable_dataclass("use dataclasses.replace(layout, ...) or panel_layout(net, counts) for other counts")
@dataclass(frozen=True, eq=False, repr=False)
class PanelLayout:
    """Curvature-line panels of a cyclidic net.

    Attributes
    ----------
    net: CyclidicNet
    strip_of_edge: (e,) int
        The strip (net row/column) of every net edge.
    counts: (n_strips,) int
        Panels across each strip.
    face_counts: (m, 2) int
        Panels of each patch along u and v.
    params: tuple of (m,) pairs of arrays
        ``params[f] = (U, V)``: the iso-line parameters of patch ``f`` (``(nu + 1,)``, ``(nv + 1,)``).
    mesh: QuadMesh
        The panel mesh (``(V, 3)`` vertices, ``(P, 4)`` panels), watertight over the net.
    panel_patch: (P,) int
        The patch (net face) of every panel.
    panel_cell: (P, 2) int
        ``(i, j)``: cell of the panel in its patch grid (``u`` from ``U[i]`` to ``U[i+1]``).
    corner_axes: (P, 4, 3) float
        Unit surface normal of the panel's own patch at each panel corner.
    corner_side: (P, 4) int
        Which *vertex side* each panel corner belongs to (a vertex on a crease has two).
    side_vertex: (S,) int, side_axes: (S, 3) float
        Vertex and axis (the common normal of its corners) of every vertex side.
    vertex_axes: (V, 3) float
        The node axis of every panel vertex: the normal, or on a crease the bisector of the
        two sides' normals.
    grid_ids: tuple of (m,) int arrays ``(nu + 1, nv + 1)``
        Panel-mesh vertex index of every grid point of every patch.
    seam_gap: float
        Largest distance between the two patches' evaluations of a shared boundary point.

    A layout is an immutable value (:mod:`cyclidic_cad.values`): every array is a read-only
    copy of the argument (``params``/``grid_ids`` become tuples), fields cannot be set
    (``dataclasses.replace`` gives a changed copy, :func:`panel_layout` one with other counts),
    and the derived panel-edge data (``edge_axes``, ``edge_on_crease``, ...) is computed once
    into a private memo as read-only arrays.  ``==`` compares every field exactly; ``hash``
    agrees (it hashes the net, the counts and the tolerance).
    """

    net: CyclidicNet
    strip_of_edge: np.ndarray
    counts: np.ndarray
    face_counts: np.ndarray
    params: list
    mesh: QuadMesh
    panel_patch: np.ndarray
    panel_cell: np.ndarray
    corner_axes: np.ndarray
    corner_side: np.ndarray
    side_vertex: np.ndarray
    side_axes: np.ndarray
    vertex_axes: np.ndarray
    grid_ids: list
    seam_gap: float
    closure_error: float = 0.0
    axis_spread: float = 0.0
    tol: Tolerance = field(default_factory=Tolerance)

    _ARRAYS = {"strip_of_edge": np.int64, "counts": np.int64, "face_counts": np.int64, "panel_patch": np.int64,
               "panel_cell": np.int64, "corner_axes": float, "corner_side": np.int64, "side_vertex": np.int64,
               "side_axes": float, "vertex_axes": float}

    def __post_init__(self):
        d = self.__dict__
        for name, dtype in self._ARRAYS.items():
            d[name] = frozen(d[name], dtype)
        d["params"] = tuple((frozen(U, float), frozen(V, float)) for U, V in self.params)
        d["grid_ids"] = tuple(frozen(g, np.int64) for g in self.grid_ids)
        for name in ("seam_gap", "closure_error", "axis_spread"):
            d[name] = float(d[name])
        init_memo(self)

    # ------------------------------------------------------------------ value semantics
    def _values(self) -> tuple:
        return tuple(getattr(self, f.name) for f in fields(self))

    def __eq__(self, other):
        if not isinstance(other, PanelLayout):
            return NotImplemented
        return self is other or same(self._values(), other._values())

    def __hash__(self):
        return hash((self.net, digest(self.counts), self.tol))

    def __repr__(self) -> str:
        return (f"PanelLayout({self.mesh.n_faces} panels on {self.net.mesh.n_faces} patches, "
                f"{self.n_strips} strips)")

    # ------------------------------------------------------------------ panel edges
    @memo
    def panel_side_net_edge(self) -> np.ndarray:
        """``(P, 4) int``: the net edge under each panel side, -1 inside a patch."""
        return _panel_side_net_edge(self.net, self.face_counts, self.panel_patch, self.panel_cell)

    @memo
    def edge_net_edge(self) -> np.ndarray:
        """``(E,) int``: the net edge a panel edge lies on (-1 inside a patch)."""
        out = np.full(self.mesh.n_edges, -1, dtype=np.int64)
        out[self.mesh.face_edges.reshape(-1)] = self.panel_side_net_edge.reshape(-1)
        return out

    @memo
    def edge_on_crease(self) -> np.ndarray:
        """``(E,) bool``: panel edges on a crease of the net."""
        ne = self.edge_net_edge
        out = np.zeros(len(ne), dtype=bool)
        on = ne >= 0
        out[on] = self.net.crease_of_edge[ne[on]] >= 0
        return out

    @memo
    def edge_direction(self) -> np.ndarray:
        """``(E,) int``: 0 where the panel edge runs along its patch's u, 1 along v (taken from
        the face on the edge's ``lo -> hi`` side, else the other)."""
        ef, es = self.mesh.edge_faces, self.mesh.edge_sides
        s = np.where(ef[:, 0] >= 0, es[:, 0], es[:, 1])
        return (s % 2).astype(np.int64)

    @memo
    def edge_axes(self) -> np.ndarray:
        """``(E, 2, 3)``: the node axes a beam on each panel edge uses at its ends
        ``edges[:, 0]`` and ``edges[:, 1]``: its patch's normal, the bisector on a crease."""
        E = self.mesh.edges
        ef, es = self.mesh.edge_faces, self.mesh.edge_sides
        out = np.empty((len(E), 2, 3))
        use0 = ef[:, 0] >= 0
        f = np.where(use0, ef[:, 0], ef[:, 1])
        s = np.where(use0, es[:, 0], es[:, 1])
        # face runs lo -> hi on side s when use0: lo at corner s, hi at corner s+1; else reversed
        c_lo = np.where(use0, s, (s + 1) % 4)
        c_hi = np.where(use0, (s + 1) % 4, s)
        out[:, 0] = self.side_axes[self.corner_side[f, c_lo]]
        out[:, 1] = self.side_axes[self.corner_side[f, c_hi]]
        cr = self.edge_on_crease
        out[cr, 0] = self.vertex_axes[E[cr, 0]]
        out[cr, 1] = self.vertex_axes[E[cr, 1]]
        return out

    @memo
    def edge_axis_keys(self) -> np.ndarray:
        """``(E, 2) int``: identity of the axis used at each end: the vertex side id for a beam
        inside one side, ``S + vertex`` for the crease bisector."""
        E = self.mesh.edges
        ef, es = self.mesh.edge_faces, self.mesh.edge_sides
        use0 = ef[:, 0] >= 0
        f = np.where(use0, ef[:, 0], ef[:, 1])
        s = np.where(use0, es[:, 0], es[:, 1])
        c_lo = np.where(use0, s, (s + 1) % 4)
        c_hi = np.where(use0, (s + 1) % 4, s)
        out = np.stack([self.corner_side[f, c_lo], self.corner_side[f, c_hi]], axis=1)
        cr = self.edge_on_crease
        S = len(self.side_vertex)
        out[cr] = S + E[cr]
        return out

    # ------------------------------------------------------------------ invariants
    def torsion(self) -> np.ndarray:
        """``(E,)`` node torsion of every panel edge (radians): the angle between the axis at
        one end and the plane through the edge and the axis at the other end."""
        V = self.mesh.vertices
        E = self.mesh.edges
        e = V[E[:, 1]] - V[E[:, 0]]
        a = self.edge_axes
        c = np.cross(e, a[:, 0])
        c /= np.linalg.norm(c, axis=1, keepdims=True)
        return np.arcsin(np.clip(np.abs(np.einsum("ij,ij->i", c, a[:, 1])), 0.0, 1.0))

    def offset_points(self, d: float) -> np.ndarray:
        """``(S, 3)``: every vertex side moved by ``d`` along its own axis."""
        return self.mesh.vertices[self.side_vertex] + float(d) * self.side_axes

    def offset_mesh(self, d: float) -> QuadMesh:
        """The vertex offset at distance ``d``: panels ``v + d n``; on a crease each side moves
        with its own axis (the offset mesh is split there)."""
        return QuadMesh(self.offset_points(d), self.corner_side)

    def offset_flips(self, d: float) -> np.ndarray:
        """Panels whose offset at ``d`` is turned over (``d`` beyond a focal distance: the offset
        quad's normal opposes the base panel's), as panel indices."""
        q = self.mesh.quads
        o = self.panel_corners(d)
        nb = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
        no = np.cross(o[:, 2] - o[:, 0], o[:, 3] - o[:, 1])
        return np.nonzero(~(np.einsum("ij,ij->i", nb, no) > 0))[0]

    def panel_corners(self, d: float = 0.0) -> np.ndarray:
        """``(P, 4, 3)``: panel corners offset by ``d`` along their own axes."""
        return self.mesh.quads + float(d) * self.corner_axes

    @property
    def n_strips(self) -> int:
        return len(self.counts)

    def strip_faces(self, strip: int) -> np.ndarray:
        """Faces crossed by a strip."""
        fe = self.net.mesh.face_edges
        return np.nonzero(np.any(self.strip_of_edge[fe] == strip, axis=1))[0]


# ---------------------------------------------------------------------- construction
def _strips(net):
    mesh = net.mesh
    fe = mesh.face_edges
    a = np.r_[fe[:, 0], fe[:, 1]]
    b = np.r_[fe[:, 2], fe[:, 3]]
    _, lab = _components(mesh.n_edges, a, b)
    # renumber strips by first appearance in face order (u then v of face 0, ...): stable
    order = np.r_[fe[:, 0], fe[:, 1]].reshape(2, -1).T.reshape(-1)
    _, first = np.unique(lab[order], return_index=True)
    ranks = np.empty(len(first), dtype=np.int64)
    ranks[np.argsort(first)] = np.arange(len(first))
    return ranks[lab]


def _strip_counts(net, strip_of_edge, counts):
    ns = int(strip_of_edge.max()) + 1
    if counts is None:
        return np.ones(ns, dtype=np.int64)
    if isinstance(counts, dict):
        out = np.ones(ns, dtype=np.int64)
        for k, v in counts.items():
            if not 0 <= int(k) < ns:
                raise PanelLayoutError(f"strip {k} does not exist (0..{ns - 1})", parameter="counts")
            out[int(k)] = int(v)
        return _check_counts(out)
    if isinstance(counts, (int, np.integer)) or (isinstance(counts, np.ndarray) and counts.ndim == 0):
        return _check_counts(np.full(ns, int(counts), dtype=np.int64))
    cu, cv = counts
    fe = net.mesh.face_edges
    out = np.ones(ns, dtype=np.int64)
    grid = net.mesh.grid
    for direction, c in ((0, cu), (1, cv)):
        strips_here = strip_of_edge[fe[:, direction]]
        if np.ndim(c) == 0:
            out[strips_here] = int(c)
            continue
        c = np.asarray(c, dtype=np.int64)
        if grid is None:
            raise PanelLayoutError("per-row/column counts need a grid mesh (QuadMesh.from_grid); "
                                   "give a dict {strip: count} instead", parameter="counts")
        n = grid.rows if direction == 0 else grid.cols
        if len(c) != n:
            raise PanelLayoutError(f"{'u' if direction == 0 else 'v'} counts need {n} values (one per net "
                                   f"{'row' if direction == 0 else 'column'}), got {len(c)}", parameter="counts")
        i, j = np.divmod(np.arange(net.mesh.n_faces), grid.cols)
        out[strips_here] = c[i if direction == 0 else j]
    return _check_counts(out)


def _check_counts(c):
    bad = np.nonzero(c < 1)[0]
    if bad.size:
        raise PanelLayoutError(f"strip {bad[0]} has panel count {c[bad[0]]}; counts must be >= 1", parameter="counts")
    return c


def _propagate(net, strip_of_edge, counts, tol):
    """Per-face iso-line parameters ``U[f], V[f]`` carried along every strip."""
    mesh = net.mesh
    ps = net.patches
    fe, adj = mesh.face_edges, mesh.face_adjacency
    m = mesh.n_faces
    ef, es = mesh.edge_faces, mesh.edge_sides
    ew = ps.edge_weights()
    P = [[None, None] for _ in range(m)]
    ns = len(counts)
    worst = 0.0
    # the face across every side (-1: none), its side there, the Möbius ratio of the shared arc
    # and the side's chord length: computed for all sides at once, looked up in the walks below
    e4 = fe.reshape(-1)
    f4 = np.repeat(np.arange(m), 4)
    s4 = np.tile(np.arange(4), m)
    own = (ef[e4, 0] == f4) & (es[e4, 0] == s4)
    G = np.where(own, ef[e4, 1], ef[e4, 0])
    GS = np.where(own, es[e4, 1], es[e4, 0])
    RHO = np.ones(4 * m)
    inner = G >= 0
    RHO[inner] = ps.shared_edge_ratio(f4[inner], s4[inner], G[inner], GS[inner])
    quads = mesh.quads
    LEN = np.linalg.norm(quads[f4, (s4 + 1) % 4] - quads[f4, s4], axis=1)
    G, GS, RHO, LEN = G.reshape(m, 4).tolist(), GS.reshape(m, 4).tolist(), RHO.reshape(m, 4), LEN.reshape(m, 4).tolist()
    # faces (and direction) of every strip, in face order
    fd_strip = strip_of_edge[fe[:, :2]].reshape(-1)
    order = np.argsort(fd_strip, kind="stable")
    cuts = np.searchsorted(fd_strip[order], np.arange(ns + 1))
    adj_l = adj.tolist()
    for s in range(ns):
        mem = [(int(x) >> 1, int(x) & 1) for x in order[cuts[s]:cuts[s + 1]]]
        if not mem:
            continue
        n = int(counts[s])
        # order the strip: walk from an end (a face with a boundary side) if there is one
        start, leave = mem[0], mem[0][1] + 2
        for f, d in mem:
            if adj_l[f][d] < 0:
                start, leave = (f, d), d + 2
                break
            if adj_l[f][d + 2] < 0:
                start, leave = (f, d), d
                break
        chain, seen = [start], {start}
        while True:
            f, d = chain[-1]
            g, gs = G[f][leave], GS[f][leave]
            if g < 0 or (g, gs % 2) in seen:
                break
            chain.append((g, gs % 2))
            seen.add(chain[-1])
            leave = (gs + 2) % 4
        if len(seen) != len(mem):
            raise PanelLayoutError(f"strip {s} is not a simple chain of faces (it branches); the mesh is not a "
                                   "quad grid along it", face=mem[0][0])
        # reference: the longest boundary arc across the strip (where the panels are largest),
        # cut into equal arc angles; everything else follows from it
        best, fr, dr, sr = -1.0, None, None, None
        for f, d in chain:
            for side in (d, d + 2):
                L = LEN[f][side]
                if L > best * (1 + 1e-12):
                    best, fr, dr, sr = L, f, d, side
        P[fr][dr] = _dir_params(arc_angle_parameters(ew[fr, sr], n), sr)
        # carry both ways
        for direction in (dr, dr + 2):
            f, d, side = fr, dr, direction
            while True:
                g, gs = G[f][side], GS[f][side]
                if g < 0:
                    break
                t = _side_params(P[f][d], side)
                rho = RHO[f, side]
                tau = t / (t + rho * (1.0 - t))
                tau[0], tau[-1] = 0.0, 1.0
                tg = (1.0 - tau)[::-1]
                gd = gs % 2
                new = _dir_params(tg, gs)
                if P[g][gd] is not None:
                    err = float(np.abs(new - P[g][gd]).max())
                    worst = max(worst, err)
                    if err > tol.circularity:
                        faces = sorted({ff for ff, _ in mem})
                        raise PanelLayoutError(
                            f"strip {s} (faces {faces[:12]}{' ...' if len(faces) > 12 else ''}) closes on itself, but "
                            f"its curvature-line parameters do not come back (mismatch {err:.3g} at face {g}): no "
                            "watertight curvature-line layout with more than one panel across this strip exists; "
                            "use count 1 for it", face=int(g))
                    break
                P[g][gd] = new
                f, d, side = g, gd, (gs + 2) % 4
    return P, worst


def _assemble(net, strip_of_edge, counts, P, tol):
    """The panel quad mesh of the per-face parameters ``P``: shared grid points (net vertices,
    points on net edges, points inside patches) numbered once, evaluated per group of faces with
    the same grid shape (no loop over faces).  A point on an edge takes the value computed by the
    last face (in face order) that holds it."""
    mesh = net.mesh
    m = mesh.n_faces
    fv, fe = mesh.faces, mesh.face_edges
    E = mesh.edges
    ps = net.patches
    ecount = counts[strip_of_edge]
    nV = mesh.n_vertices
    ebase = nV + np.r_[0, np.cumsum(ecount - 1)[:-1]]
    nE_pts = int(np.sum(ecount - 1))
    fc = np.array([[len(P[f][0]) - 1, len(P[f][1]) - 1] for f in range(m)], dtype=np.int64)
    fint = (fc[:, 0] - 1) * (fc[:, 1] - 1)
    fbase = nV + nE_pts + np.r_[0, np.cumsum(fint)[:-1]]
    total = nV + nE_pts + int(fint.sum())
    npan = fc[:, 0] * fc[:, 1]
    pbase = np.r_[0, np.cumsum(npan)[:-1]]
    n_pan = int(npan.sum())
    ngrid = (fc[:, 0] + 1) * (fc[:, 1] + 1)
    gbase = np.r_[0, np.cumsum(ngrid)[:-1]]
    # every face's grid ids and points, face after face (row-major inside a face)
    all_ids = np.empty(int(ngrid.sum()), dtype=np.int64)
    all_pts = np.empty((len(all_ids), 3))
    faces = np.empty((n_pan, 4), dtype=np.int64)
    cax = np.empty((n_pan, 4, 3))
    cells = np.empty((n_pan, 2), dtype=np.int64)
    groups = []
    keys = fc[:, 0] * 100003 + fc[:, 1]
    for key in np.unique(keys):
        fs = np.nonzero(keys == key)[0]
        nu, nv = (int(x) for x in fc[fs[0]])
        k = len(fs)
        T = np.stack([P[f][0] for f in fs])
        S = np.stack([P[f][1] for f in fs])
        pts, nrm = _evaluate(ps.homogeneous[fs], T, S)
        ids = np.empty((k, nu + 1, nv + 1), dtype=np.int64)
        ids[:, 1:nu, 1:nv] = fbase[fs][:, None, None] + np.arange((nu - 1) * (nv - 1)).reshape(1, nu - 1, nv - 1)
        ids[:, 0, 0], ids[:, nu, 0], ids[:, nu, nv], ids[:, 0, nv] = fv[fs].T
        for side in range(4):
            e = fe[fs, side]
            n_along = nu if side % 2 == 0 else nv
            pos = np.arange(1, n_along)  # position along the side from corner side -> side+1
            forward = (fv[fs, side] == E[e, 0])[:, None]
            gid = ebase[e][:, None] + np.where(forward, pos - 1, n_along - 1 - pos)
            if side == 0:
                ids[:, pos, 0] = gid
            elif side == 1:
                ids[:, nu, pos] = gid
            elif side == 2:
                ids[:, nu - pos, nv] = gid
            else:
                ids[:, 0, nv - pos] = gid
        slot = gbase[fs][:, None] + np.arange((nu + 1) * (nv + 1))
        all_ids[slot] = ids.reshape(k, -1)
        all_pts[slot] = pts.reshape(k, -1, 3)
        # panels of these faces, at their places in face order
        i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        i, j = i.reshape(-1), j.reshape(-1)
        at = (pbase[fs][:, None] + np.arange(nu * nv)).reshape(-1)
        faces[at] = np.stack([ids[:, i, j], ids[:, i + 1, j], ids[:, i + 1, j + 1], ids[:, i, j + 1]],
                             axis=2).reshape(-1, 4)
        cax[at] = np.stack([nrm[:, i, j], nrm[:, i + 1, j], nrm[:, i + 1, j + 1], nrm[:, i, j + 1]],
                           axis=2).reshape(-1, 4, 3)
        cells[at] = np.tile(np.stack([i, j], axis=1), (k, 1))
        groups.append((fs, ids))
    # a shared point gets the value of the last face holding it (the order faces were written in)
    V = np.zeros((total, 3))
    rev = all_ids[::-1]
    uniq, last = np.unique(rev, return_index=True)
    V[uniq] = all_pts[::-1][last]
    seam = float(np.abs(V[all_ids] - all_pts).max(initial=0.0))
    pp = np.repeat(np.arange(m), npan)
    used = np.zeros(total, dtype=bool)
    used[faces.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    V = V[used]
    faces = remap[faces]
    grid_ids = [None] * m
    for fs, ids in groups:
        for f, g in zip(fs.tolist(), remap[ids]):
            grid_ids[f] = g
    pmesh = QuadMesh(V, faces)
    return (pmesh, pp, cells, cax, grid_ids, fc, seam)


def _sides(pmesh, corner_axes, on_crease_side):
    """Vertex sides: panel corners at a vertex joined across non-crease panel edges."""
    ef, es = pmesh.edge_faces, pmesh.edge_sides
    inner = pmesh.interior_edges
    e_cr = np.zeros(pmesh.n_edges, dtype=bool)
    e_cr[pmesh.face_edges.reshape(-1)] = on_crease_side.reshape(-1)
    inner = inner[~e_cr[inner]]
    X, sx, Y, sy = ef[inner, 0], es[inner, 0], ef[inner, 1], es[inner, 1]
    a = np.r_[X * 4 + sx, X * 4 + (sx + 1) % 4]
    b = np.r_[Y * 4 + (sy + 1) % 4, Y * 4 + sy]
    nc = 4 * pmesh.n_faces
    _, lab = _components(nc, a, b)
    _, first, lab = np.unique(lab, return_index=True, return_inverse=True)
    side_vertex = pmesh.faces.reshape(-1)[first]
    acc = np.zeros((len(first), 3))
    np.add.at(acc, lab, corner_axes.reshape(-1, 3))
    side_axes = acc / np.linalg.norm(acc, axis=1, keepdims=True)
    spread = float(np.abs(corner_axes.reshape(-1, 3) - side_axes[lab]).max())
    vacc = np.zeros((pmesh.n_vertices, 3))
    np.add.at(vacc, side_vertex, side_axes)
    vertex_axes = vacc / np.linalg.norm(vacc, axis=1, keepdims=True)
    return lab.reshape(-1, 4), side_vertex, side_axes, vertex_axes, spread


def _build(net, strip_of_edge, counts, tol):
    P, closure = _propagate(net, strip_of_edge, counts, tol)
    pmesh, pp, cells, cax, grid_ids, fc, seam = _assemble(net, strip_of_edge, counts, P, tol)
    side_net_edge = _panel_side_net_edge(net, fc, pp, cells)
    on_cr = side_net_edge >= 0
    on_cr[on_cr] = net.crease_of_edge[side_net_edge[on_cr]] >= 0
    cs, sv, sa, va, spread = _sides(pmesh, cax, on_cr)
    lay = PanelLayout(net=net, strip_of_edge=strip_of_edge, counts=counts, face_counts=fc,
                      params=[(p[0], p[1]) for p in P], mesh=pmesh, panel_patch=pp, panel_cell=cells,
                      corner_axes=cax, corner_side=cs, side_vertex=sv, side_axes=sa, vertex_axes=va,
                      grid_ids=grid_ids, seam_gap=seam, closure_error=closure, axis_spread=spread, tol=tol)
    lay._memo["panel_side_net_edge"] = freeze(side_net_edge)
    return lay


def panel_layout(net: CyclidicNet, counts=None, *, target: float | None = None, tol: Tolerance | None = None,
                 max_iterations: int = 64) -> PanelLayout:
    """Cut every patch of ``net`` along curvature lines into planar circular panels.

    Parameters
    ----------
    counts:
        Panels across every strip: an int (all strips), a pair ``(cu, cv)`` (panels along u and
        along v of every patch; each an int or, on a grid mesh, a sequence with one value per
        net row / column), or a dict ``{strip: count}`` (strips numbered as
        :attr:`PanelLayout.strip_of_edge`).  Default 1.
    target:
        Instead of counts: the longest allowed panel edge.  Counts start at ``counts`` (or 1)
        and grow per strip until no panel edge of that strip is longer than ``target``.
    """
    tol = tol or net.tol
    strip_of_edge = _strips(net)
    c = _strip_counts(net, strip_of_edge, counts)
    if target is None:
        return _build(net, strip_of_edge, c, tol)
    target = float(target)
    if not target > 0:
        raise PanelLayoutError(f"target panel size must be positive, got {target}", parameter="target")
    for _ in range(max_iterations):
        lay = _build(net, strip_of_edge, c, tol)
        L = lay.mesh.edge_lengths()
        # strip controlling each panel edge: the strip of the net edge parallel to it in its patch
        ef, es = lay.mesh.edge_faces, lay.mesh.edge_sides
        f = np.where(ef[:, 0] >= 0, ef[:, 0], ef[:, 1])
        s = np.where(ef[:, 0] >= 0, es[:, 0], es[:, 1])
        strip = strip_of_edge[net.mesh.face_edges[lay.panel_patch[f], s % 2]]
        worst = np.zeros(len(c))
        np.maximum.at(worst, strip, L)
        over = worst > target
        if not over.any():
            return lay
        c = np.where(over, np.maximum(c + 1, np.ceil(c * worst / target * (1 + 1e-12)).astype(np.int64)), c)
    raise PanelLayoutError(f"no counts meet target {target} within {max_iterations} iterations", parameter="target")
