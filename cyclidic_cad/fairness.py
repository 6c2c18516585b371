"""Fairness of a cyclidic net and the frame that minimises it.

The energy of seed ``000_*`` eq. (2), ``F = sum over edges of the integral of kappa^2 ds``, is
closed-form for circular arcs: an arc of chord ``d`` and tangent–chord angle ``alpha`` has
curvature ``2 sin(alpha) / d`` and length ``2 alpha d / (2 sin alpha)``, so it contributes
``4 alpha sin(alpha) / d``.  Frames are linear in the seed (``F_f = A_f F_seed B_f``, see
:mod:`cyclidic_cad.frames`), so every ``cos(alpha_e)`` is a fixed bilinear form in the seed frame
and the energy of a candidate frame costs O(edges) dot products.

The energy's trap: ``alpha sin(alpha) -> 0`` as ``alpha -> 180 deg`` (arcs through infinity cost
nothing).  :func:`fair` keeps every arc below ``max_arc_angle`` (180 degrees by default, the limit
for positive weights) with a penalty, and never returns a frame worse than the one it started
from.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import CyclidicInputError
from .frames import SWAP, Frame, Transport, _corner_left, _default_tangent, spherical_normal
from .mesh import QuadMesh, circumcircles
from .vectors import dot, unit

__all__ = ["arc_energy", "FairnessEnergy", "FairResult", "fair", "natural_frame"]


def arc_energy(alpha, d):
    """``integral kappa^2 ds = 4 alpha sin(alpha) / d`` for arcs of tangent–chord angle ``alpha``
    and chord ``d`` (arrays broadcast)."""
    return 4.0 * alpha * np.sin(alpha) / d


class FairnessEnergy:
    """``F(theta, lambda[, psi])`` of a net's mesh and creases, for seeds at one face corner.

    ``theta, lambda``: spherical angles of the seed normal; the seed tangent is
    ``reference_tangent`` projected onto the tangent plane (by default the chord of the seed
    edge: the paper's rule), turned by ``psi`` about the normal.
    """

    def __init__(self, mesh: QuadMesh, transport: Transport, seed_face: int, seed_corner: int,
                 reference_tangent=None):
        self.mesh = mesh
        self.transport = transport
        self.seed_face = int(seed_face)
        self.seed_corner = int(seed_corner)
        ef, es = mesh.edge_faces, mesh.edge_sides
        use0 = ef[:, 0] >= 0
        X = np.where(use0, ef[:, 0], ef[:, 1])
        s = np.where(use0, es[:, 0], es[:, 1])
        q = mesh.quads
        L = _corner_left(q[X], s)
        G = L @ transport.A[X]  # (e, 3, 3)
        P = np.where((s % 2 == 1)[:, None, None], SWAP, np.eye(3))
        self.b = (transport.B[X] @ P)[:, :, 0]  # (e, 3)
        a = mesh.faces[X, s]
        bvert = mesh.faces[X, (s + 1) % 4]
        chord = mesh.vertices[bvert] - mesh.vertices[a]
        self.d = np.linalg.norm(chord, axis=1)
        self.g = np.einsum("eji,ej->ei", G, chord / self.d[:, None])  # G^T e_hat
        self._vertex = int(mesh.faces[seed_face, seed_corner])
        q = mesh.quads[seed_face]
        chord = q[(seed_corner + 1) % 4] - q[seed_corner]
        self.reference_tangent = unit(chord if reference_tangent is None else np.asarray(reference_tangent, float))

    def seed(self, x) -> np.ndarray:
        """Seed corner frame ``(3, 3)`` for parameters ``x = (theta, lambda[, psi])``."""
        n = spherical_normal(x[0], x[1])
        r = self.reference_tangent
        t = r - dot(r, n) * n
        if dot(t, t) < 1e-24:
            t = _default_tangent(self.mesh, self.seed_face, self.seed_corner, n)
        t = unit(t)
        if len(x) > 2:
            t = np.cos(x[2]) * t + np.sin(x[2]) * np.cross(n, t)
        return np.stack([t, np.cross(n, t), n], axis=1)

    def frame(self, x) -> Frame:
        F = self.seed(x)
        return Frame(self.seed_face, self._vertex, F[:, 2], F[:, 0])

    def cos_alpha(self, F) -> np.ndarray:
        """``(e,)`` cosines of every edge arc's tangent–chord angle for seed frame ``F``."""
        return np.clip(np.einsum("ei,ij,ej->e", self.g, F, self.b), -1.0, 1.0)

    def energy_of_seed(self, F) -> float:
        alpha = np.arccos(self.cos_alpha(F))
        return float(np.sum(arc_energy(alpha, self.d)))

    def __call__(self, x) -> float:
        return self.energy_of_seed(self.seed(x))


@dataclass
class FairResult:
    """What :func:`fair` did: ``net`` (the fair net), energies before and after, BFGS
    iterations (summed over starts), and the optimal angles ``x = (theta, lambda[, psi])``."""

    net: object
    energy_before: float
    energy_after: float
    iterations: int
    x: np.ndarray
    message: str


def _angles_of(F) -> np.ndarray:
    n = F[:, 2]
    return np.array([np.arccos(np.clip(n[2], -1, 1)), np.arctan2(n[1], n[0])])


def fair(net, *, include_tangent: bool = False, max_arc_angle: float = np.pi, starts: int = 6,
         maxiter: int = 200):
    """Minimise the fairness energy over the seed frame with BFGS.

    Parameters
    ----------
    net: CyclidicNet
        Mesh, creases and the starting frame (its face and vertex are kept).
    include_tangent:
        Also optimise the tangent's rotation ``psi`` (3 degrees of freedom); by default only the
        paper's two spherical angles, the tangent following the starting frame's tangent
        projected onto each candidate tangent plane (for a frame given without a tangent, that
        is the paper's chord rule).
    max_arc_angle:
        Every arc must stay below this angle (radians); penalised during the search.
    starts:
        Number of starting frames (the net's own, its reverse, and frames spread on the sphere).

    Returns a :class:`FairResult`; ``energy_after <= energy_before`` whenever the starting frame
    keeps the arcs below ``max_arc_angle``.  On meshes closed in a direction, only frames that
    close up are admissible; the closure mismatch is penalised too and the result is checked.
    """
    from scipy.optimize import minimize  # imported here: scipy.optimize costs 0.3 s at import

    from .net import CyclidicNet

    mesh = net.mesh
    tr = net.transport
    corner = net.frame.corner(mesh)
    E = FairnessEnergy(mesh, tr, net.frame.face, corner, reference_tangent=net.seed_matrix[:, 0])
    alpha_max = 0.5 * max_arc_angle
    cos_max = np.cos(alpha_max)
    scale = float(np.sum(1.0 / E.d))
    inner = mesh.interior_edges
    X = mesh.edge_faces[inner, 0]
    s = mesh.edge_sides[inner, 0]
    Y = mesh.face_adjacency[X, s]
    AY, BY = tr._cross(X, s, tr.A[X], tr.B[X])
    needs_closure = np.any(tr.tree_edge[Y] != mesh.face_edges[X, s])
    nontree = tr.tree_edge[Y] != mesh.face_edges[X, s]
    AYn, BYn, Yn = AY[nontree], BY[nontree], Y[nontree]

    def objective(x):
        F = E.seed(x)
        c = E.cos_alpha(F)
        alpha = np.arccos(c)
        val = float(np.sum(arc_energy(alpha, E.d)))
        over = np.maximum(0.0, cos_max - c + 1e-3)  # keep a margin inside the limit
        val += 1e3 * scale * float(np.sum(over ** 2))
        if needs_closure:
            mis = AYn @ F @ BYn - tr.A[Yn] @ F @ tr.B[Yn]
            val += 1e3 * scale * float(np.sum(mis ** 2))
        return val

    # x0 reproduces the starting frame exactly (its tangent is the reference)
    x0 = _angles_of(net.seed_matrix)
    if include_tangent:
        x0 = np.r_[x0, 0.0]
    cands = [x0]
    gold = np.pi * (3 - np.sqrt(5))
    for k in range(max(0, starts - 1)):
        z = 1 - 2 * (k + 0.5) / max(1, starts - 1)
        cands.append(np.r_[np.arccos(z), k * gold, [0.0] if include_tangent else []][: len(x0)])
    before = float(objective(x0))
    best_x, best_val, iters, msg = x0, before, 0, "start frame kept"
    for xc in cands:
        res = minimize(objective, xc, method="BFGS", options={"maxiter": maxiter, "gtol": 1e-10 * max(scale, 1.0)})
        iters += int(res.nit)
        if res.fun < best_val - 1e-14 * abs(best_val):
            best_x, best_val, msg = res.x, float(res.fun), str(res.message)
    F = E.seed(best_x)
    frame = Frame(net.frame.face, int(mesh.faces[net.frame.face, corner]), F[:, 2], F[:, 0])
    new = CyclidicNet(mesh, frame, net.creases, net.tol)
    e_before = E.energy_of_seed(net.seed_matrix)
    e_after = E.energy_of_seed(F)
    return FairResult(new, e_before, e_after, iters, np.asarray(best_x), msg)


def _line_tangent(p_prev, a, p_next):
    """Unit tangent at ``a`` of the circle through three points, towards ``p_next``.

    Inverting about ``a`` maps the circle to a line parallel to its tangent at ``a``, through
    the images ``a + u/|u|^2`` of the other two points: ``T ~ u/|u|^2 - w/|w|^2``.  Exact for
    collinear points too (a straight line), with no centre at infinity to lose precision on.
    """
    u = np.asarray(p_next, dtype=float) - a
    w = np.asarray(p_prev, dtype=float) - a
    return unit(u / dot(u, u) - w / dot(w, w))


def natural_frame(mesh: QuadMesh, face: int = 0) -> Frame:
    """A frame that follows the mesh's own curvature lines.

    At a corner of ``face`` whose vertex has valence 4 (the first found, searching outwards from
    ``face`` if it has none), each tangent is the tangent of the circle through the vertex, its
    neighbour along the face's edge and the neighbour straight across the vertex.  On a torus,
    sphere, cylinder or cone grid this is the surface's own frame, so the net reproduces the
    surface.  Where no vertex has valence 4, the face's own circle gives a planar patch frame.
    """
    if not 0 <= face < mesh.n_faces:
        raise CyclidicInputError(f"face {face} is not a face of the mesh", parameter="face")
    order = [face] + [f for f in range(mesh.n_faces) if f != face]
    val = mesh.valence
    for f in order[: min(len(order), 64)]:
        for k in range(4):
            a = int(mesh.faces[f, k])
            if val[a] != 4:
                continue
            b = int(mesh.faces[f, (k + 1) % 4])
            c = int(mesh.faces[f, (k - 1) % 4])
            ob, oc = _opposite(mesh, a, b), _opposite(mesh, a, c)
            if ob is None or oc is None:
                continue
            v = mesh.vertices
            t1 = _line_tangent(v[ob], v[a], v[b])
            t2 = _line_tangent(v[oc], v[a], v[c])
            n = unit(np.cross(t1, t2))
            return Frame(f, a, n, t1)
    q = mesh.quads[face]
    _, axis, _ = circumcircles(q[0], q[1], q[3])
    return Frame(face, int(mesh.faces[face, 0]), axis)


def _opposite(mesh: QuadMesh, a: int, b: int):
    """The vertex across ``a`` from ``b`` (the edge at ``a`` sharing no face with ``ab``)."""
    e_ab = mesh.edge_index(a, b)
    faces_ab = set(mesh.edge_faces[e_ab][mesh.edge_faces[e_ab] >= 0].tolist())
    at = np.nonzero((mesh.edges[:, 0] == a) | (mesh.edges[:, 1] == a))[0]
    for e in at:
        if e == e_ab:
            continue
        fs = set(mesh.edge_faces[e][mesh.edge_faces[e] >= 0].tolist())
        if not fs & faces_ab:
            u, w = mesh.edges[e]
            return int(w if u == a else u)
    return None
