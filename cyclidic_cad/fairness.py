"""Fairness of a cyclidic net and the frame that minimises it, found globally.

The energy of seed ``000_*`` eq. (2), ``F = sum over edges of the integral of kappa^2 ds``, is
closed-form for circular arcs: an arc of chord ``d`` and tangent–chord angle ``alpha`` has
curvature ``2 sin(alpha) / d`` and length ``2 alpha d / (2 sin alpha)``, so it contributes
``4 alpha sin(alpha) / d``.  Frames are linear in the seed (``F_f = A_f R B_f``, see
:mod:`cyclidic_cad.frames`, ``R`` the seed corner frame, a rotation), so every ``cos(alpha_e)``
is ``c_e = g_e . (R b_e)`` with fixed vectors ``g_e, b_e``.

Every functional offered here has that form, ``F(R) = const + sum_j w_j phi(c_j)``:

* ``"bending"`` (the paper's): ``phi(c) = 4 alpha sin(alpha)``, ``alpha = acos(c)``, one term per edge;
* ``"variation"``: the jump of the curvature vector where two arcs meet tangentially at a vertex,
  ``|k_a - k_b|^2 * 2 / (d_a + d_b)`` (a discrete ``integral |dk/ds|^2 ds``); with the shared
  tangent ``T`` it is ``4 (|u|^2 - (u . T)^2)``, ``u = e_a / d_a - e_b / d_b``: quadratic in ``R``;
* ``"willmore"``: ``integral (H^2 - K) dA = integral ((k1 - k2) / 2)^2 dA`` with the patches' exact
  principal curvatures at their corners (the normal curvature of an edge arc is ``2 n . e / d``)
  and each patch's area taken as its planar quad's (corner quadrature): quadratic in ``R``.

:func:`fair` finds the global minimum over the seed rotation (3 degrees of freedom; the paper's
two normal angles as an option):

1. **scan**: the energy of thousands of quasi-uniform rotations at once.  Per group of terms
   sharing one ``b``, ``sum_j w_j p(g_j . x)`` with ``p`` a polynomial (exact for the quadratic
   functionals, a degree-12 fit of ``phi`` on the admissible range of ``c`` for bending) is a
   polynomial in ``x = R b`` whose monomial coefficients are computed once: the scan costs
   ``O(candidates * monomials)``, independent of the mesh size.  Admissibility is exact: every arc
   below ``max_arc_angle`` (``c_e > cos(max_arc_angle / 2)``, checked on every edge for every
   candidate) and, on meshes whose frame must close up, only rotations on the closing set (the
   candidates are projected onto it by Gauss–Newton).
2. **polish**: Newton's method on the rotation (``R exp([w]x)``) with the analytic gradient and
   Hessian of the exact energy, from the best distinct scan minima (and the start and natural
   frames), every step kept admissible.
3. **choice**: the lowest distinct minimum whose patches are regular (singular patches refused,
   split patches avoided when a minimum without them exists); the runner-up is reported as the
   rival (a sign of a flat or multi-modal landscape).

The energy's trap: ``alpha sin(alpha) -> 0`` as ``alpha -> 180 deg`` (arcs through infinity cost
nothing).  Arcs are kept below ``max_arc_angle`` (180 degrees by default, the limit for positive
weights) as a hard constraint of the search, never as a penalty.

A quarter circle of radius 1 (chord ``sqrt 2``, tangent–chord angle 45 degrees) bends by
``integral kappa^2 ds = pi / 2``; fairing a torus patch's frame lowers its energy:

>>> import numpy as np
>>> from cyclidic_cad import CyclidicNet, fair, primitives
>>> bool(np.isclose(arc_energy(np.pi / 4, np.sqrt(2.0)), np.pi / 2))
True
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=3, nv=3, u_range=(0, 1.2), v_range=(0, 1.2)))
>>> res = fair(net)
>>> bool(res.energy_after < res.energy_before == fairness_energy(net))
True
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import CyclidicInputError
from .frames import SWAP, Frame, Transport, _corner_left, _default_tangent, spherical_normal
from .mesh import QuadMesh, circumcircles
from .tolerance import Tolerance
from .vectors import dot, unit

__all__ = ["arc_energy", "FairnessEnergy", "FairResult", "FUNCTIONALS", "fair", "fairness_energy",
           "natural_frame"]

FUNCTIONALS = ("bending", "variation", "willmore")


def arc_energy(alpha, d):
    """``integral kappa^2 ds = 4 alpha sin(alpha) / d`` for arcs of tangent–chord angle ``alpha``
    and chord ``d`` (arrays broadcast)."""
    return 4.0 * alpha * np.sin(alpha) / d


class FairnessEnergy:
    """``F(theta, lambda[, psi])`` of a net's mesh and creases, for seeds at one face corner.

    ``theta, lambda``: spherical angles of the seed normal; the seed tangent is
    ``reference_tangent`` projected onto the tangent plane (by default the chord of the seed
    edge: the paper's rule), turned by ``psi`` about the normal.

    Attributes: ``g: (e, 3)`` unit vectors and ``b: (e, 3)`` unit vectors with
    ``cos(alpha_e) = g_e . (F b_e)`` for the seed corner frame ``F``; ``d: (e,)`` chords.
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
        x = np.asarray(F) @ self.b.T  # (3, e)
        c = np.einsum("ei,ie->e", self.g, x)
        s = np.linalg.norm(np.cross(self.g, x.T), axis=1)
        alpha = np.arctan2(s, c)
        return float(np.sum(arc_energy(alpha, self.d)))

    def __call__(self, x) -> float:
        return self.energy_of_seed(self.seed(x))


@dataclass
class FairResult:
    """What :func:`fair` did.

    Attributes
    ----------
    net:
        The fair :class:`~cyclidic_cad.net.CyclidicNet` (same mesh, creases, frame face and vertex).
    energy_before, energy_after:
        The functional at the starting frame and at the fair frame.
    iterations:
        Newton iterations, summed over the polished minima.
    x: (2,) or (3,) float
        ``(theta, lambda)`` or ``(theta, lambda, psi)`` of the fair frame, ``psi`` measured from the
        starting frame's tangent projected onto the new tangent plane
        (:class:`FairnessEnergy` with ``reference_tangent`` = the start's tangent reproduces it).
    message:
        One line: how the frame was found.
    functional, dof:
        ``"bending"``, ``"variation"`` or ``"willmore"``; 3 (whole frame) or 2 (normal angles).
    method:
        ``"scan+newton"`` (or ``"baseline BFGS"`` for the private baseline).
    seed_matrix: (3, 3) float
        The fair seed corner frame ``[Tn | Tp | n]``.
    scanned, admissible:
        Candidate frames scanned, and how many of them were admissible.
    scan_best:
        The lowest energy among the scanned candidates (before polishing).
    minima: (k,) float
        Energies of the distinct admissible minima found, lowest first (``minima[0]`` is the
        lowest, normally ``energy_after``).
    rival_energy, rival_gap, rival_angle:
        The best *other* minimum: its energy, ``rival_energy / energy_after - 1``, and the rotation
        angle (radians) between its seed frame and the fair one; ``inf, inf, nan`` when only one
        minimum was found.  A gap below ~1e-3 means a flat or multi-modal landscape.
    split_patches:
        Patches of the fair net that need more than one Bézier span (0 unless unavoidable).
    timings:
        Seconds: ``setup``, ``scan``, ``polish``, ``choice`` (patch checks and the new net).
    """

    net: object
    energy_before: float
    energy_after: float
    iterations: int
    x: np.ndarray
    message: str
    functional: str = "bending"
    dof: int = 2
    method: str = "scan+newton"
    seed_matrix: np.ndarray | None = None
    scanned: int = 0
    admissible: int = 0
    scan_best: float = float("nan")
    minima: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rival_energy: float = float("inf")
    rival_gap: float = float("inf")
    rival_angle: float = float("nan")
    split_patches: int = 0
    timings: dict = field(default_factory=dict)


# ---------------------------------------------------------------------------- rotations
def _skew(w):
    """``[w]x: (..., 3, 3)`` of ``w: (..., 3)``."""
    w = np.asarray(w, dtype=float)
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def _expm(w):
    """Rotation ``exp([w]x): (..., 3, 3)`` of rotation vectors ``w: (..., 3)`` (Rodrigues)."""
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    K = _skew(w)
    small = th < 1e-8
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th ** 2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th ** 2 / 24.0, (1.0 - np.cos(ths)) / ths ** 2)
    return np.eye(3) + a * K + b * (K @ K)


def _rotation_angle(R1, R2):
    """``(a, b)`` rotation angles between rotations ``R1: (a, 3, 3)`` and ``R2: (b, 3, 3)``."""
    tr = np.asarray(R1).reshape(len(R1), 9) @ np.asarray(R2).reshape(len(R2), 9).T
    return np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0))


def _super_fibonacci(n: int) -> np.ndarray:
    """``(n, 3, 3)`` quasi-uniform rotations: the super-Fibonacci spiral (Alexa, CVPR 2022)."""
    phi, psi = math.sqrt(2.0), 1.533751168755204288118041
    s = np.arange(n) + 0.5
    r, R = np.sqrt(s / n), np.sqrt(1.0 - s / n)
    a, b = 2 * np.pi * s / phi, 2 * np.pi * s / psi
    x, y, z, w = r * np.sin(a), r * np.cos(a), R * np.sin(b), R * np.cos(b)
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def _fibonacci_sphere(n: int) -> np.ndarray:
    """``(n, 3)`` quasi-uniform unit vectors."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    a = np.pi * (3.0 - math.sqrt(5.0)) * k
    return np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)


# ---------------------------------------------------------------------------- energy terms
def _bending_phi(c, s):
    """``phi = 4 alpha sin(alpha)`` and its first two derivatives in ``c = cos(alpha)``
    (``s = sin(alpha) >= 0``); smooth through ``alpha = 0``."""
    alpha = np.arctan2(s, c)
    small = alpha < 1e-3
    ss = np.where(small, 1.0, s)
    acot = np.where(small, 1.0 - alpha ** 2 / 3.0, alpha * c / ss)
    d2 = np.where(small, 2.0 / 3.0 + alpha ** 2 / 5.0, (alpha - ss * c) / ss ** 3)
    return 4.0 * alpha * s, -4.0 * (1.0 + acot), -4.0 * d2


def _monomials(D: int):
    """Exponents ``(k, 3)`` of all monomials of degree <= D in 3 variables, and their
    multinomial coefficients ``(k,)``."""
    ex = np.array([(i, j, n - i - j) for n in range(D + 1) for i in range(n, -1, -1) for j in range(n - i, -1, -1)])
    fact = np.array([math.factorial(k) for k in range(D + 1)], dtype=float)
    multi = fact[ex.sum(1)] / (fact[ex[:, 0]] * fact[ex[:, 1]] * fact[ex[:, 2]])
    return ex, multi


def _monomial_values(x, ex):
    """``(n, k)`` values of the monomials ``ex: (k, 3)`` at points ``x: (n, 3)``."""
    D = int(ex.max()) if len(ex) else 0
    pw = np.empty((3, len(x), D + 1))
    pw[:, :, 0] = 1.0
    for p in range(1, D + 1):
        pw[:, :, p] = pw[:, :, p - 1] * x.T
    return pw[0][:, ex[:, 0]] * pw[1][:, ex[:, 1]] * pw[2][:, ex[:, 2]]


class _Terms:
    """``F(R) = const + sum_j w_j phi(c_j)``, ``c_j = g_j . (R b_j)``, ``R`` the seed rotation.

    ``g: (j, 3)``, ``b: (j, 3)`` (unit), ``w: (j,)``; ``kind``: ``"bending"`` (``g`` unit,
    ``phi = 4 alpha sin alpha``), ``"square"`` (``phi = c^2``) or ``"cross"`` (``w > 0``, the
    energy ``sum_j w_j |g_j x R b_j|^2 = sum_j w_j (|g_j|^2 - c_j^2)``, evaluated without
    cancellation; ``const`` must be ``sum_j w_j |g_j|^2``).  ``c_lo``: lower end of the
    admissible range of ``c`` (the bending polynomial is fitted there).

    Terms sharing one ``b`` (up to sign; a handful of groups: the ``b`` are columns of products
    of swaps and crease rotations) are evaluated together: per group, ``c = G (R b)``.
    """

    def __init__(self, g, b, w, kind: str, const: float = 0.0, c_lo: float = 0.0):
        g, b, w = np.asarray(g, float), np.asarray(b, float), np.asarray(w, float)
        # canonical b (first clearly non-zero component positive): c = g.(R b) = (-g).(R (-b))
        lead = np.argmax(np.abs(b) > 1e-6, axis=1)
        sgn = np.where(b[np.arange(len(b)), lead] < 0, -1.0, 1.0)
        g, b = g * sgn[:, None], b * sgn[:, None]
        self.kind, self.const, self.c_lo = kind, float(const), float(c_lo)
        self.parts = []  # (b (3,), G (n, 3), w (n,)) per group
        if len(b):
            key = np.round(b, 9) + 0.0  # + 0.0: no -0.0 (np.unique compares the bytes of rows)
            _, first, group = np.unique(key, axis=0, return_index=True, return_inverse=True)
            group = np.asarray(group).reshape(-1)
            order = np.argsort(group, kind="stable")
            bounds = np.searchsorted(group[order], np.arange(len(first) + 1))
            for k in range(len(first)):
                sel = order[bounds[k]:bounds[k + 1]]
                self.parts.append((b[first[k]], np.ascontiguousarray(g[sel]), w[sel]))
        self._moments = None
        # the energy's natural size: what a frame at 90 degrees to everything would cost
        self.scale = float(np.abs(w) @ np.einsum("ji,ji->j", g, g)) if len(w) else 0.0

    # exact values and derivatives ------------------------------------------------------
    def _phi(self, c):
        if self.kind == "bending":
            c = np.clip(c, -1.0, 1.0)
            return _bending_phi(c, np.sqrt((1.0 - c) * (1.0 + c)))
        if self.kind == "cross":
            return -c * c, -2.0 * c, np.full_like(c, -2.0)
        return c * c, 2.0 * c, np.full_like(c, 2.0)

    def energy(self, R) -> float:
        R = np.asarray(R)
        out = 0.0 if self.kind in ("bending", "cross") else self.const
        for b, G, w in self.parts:
            x = R @ b
            if self.kind == "cross":
                cr = G @ _skew(x)  # rows g_j x x
                out += float(w @ np.einsum("ji,ji->j", cr, cr))
                continue
            c = G @ x
            if self.kind == "bending":
                c = np.clip(c, -1.0, 1.0)
                s = np.sqrt((1.0 - c) * (1.0 + c))
                out += float(w @ (4.0 * np.arctan2(s, c) * s))
            else:
                out += float(w @ (c * c))
        return out

    def derivatives(self, R):
        """Energy, gradient ``(3,)`` and Hessian ``(3, 3)`` in ``w`` of ``R exp([w]x)`` at ``w = 0``."""
        R = np.asarray(R)
        grad, H = np.zeros(3), np.zeros((3, 3))
        for b, G, w in self.parts:
            c = G @ (R @ b)
            _, d1, d2 = self._phi(c)
            wd1, wd2 = w * d1, w * d2
            a1 = R.T @ (G.T @ wd1)  # sum_j w phi' R^T g_j
            M2 = R.T @ (G.T @ (G * wd2[:, None])) @ R
            Kb = _skew(b)
            grad += np.cross(b, a1)  # dc_j/dw = b x R^T g_j
            S = np.outer(a1, b)
            H += Kb @ M2 @ Kb.T + 0.5 * (S + S.T) - float(wd1 @ c) * np.eye(3)
        return self.energy(R), grad, H

    def min_cos(self, Rs, chunk: int = 1 << 21) -> np.ndarray:
        """``(n,)`` smallest ``c_j`` for each rotation of ``Rs: (n, 3, 3)``."""
        out = np.full(len(Rs), np.inf)
        for b, G, _ in self.parts:
            X = Rs @ b  # (n, 3)
            step = max(1, chunk // max(1, len(G)))
            for i in range(0, len(Rs), step):
                out[i:i + step] = np.minimum(out[i:i + step], (G @ X[i:i + step].T).min(axis=0))
        return out

    def ok(self, R) -> bool:
        """Every ``c_j > c_lo`` (for the arcs: every arc below the limit)."""
        R = np.asarray(R)
        return all(float((G @ (R @ b)).min()) > self.c_lo for b, G, _ in self.parts)

    # the scan: polynomial moments per group of equal b ------------------------------------
    def _poly(self):
        if self.kind in ("square", "cross"):
            return np.array([0.0, 0.0, -1.0 if self.kind == "cross" else 1.0])
        lo = self.c_lo
        for D in (8, 10, 12, 14, 16, 20):
            k = np.arange(4 * D)
            c = 0.5 * (1 + lo) + 0.5 * (1 - lo) * np.cos(np.pi * (k + 0.5) / len(k))
            phi = _bending_phi(c, np.sqrt(np.maximum(0.0, 1 - c * c)))[0]
            coef = np.polynomial.polynomial.polyfit(c, phi, D)
            if np.abs(np.polynomial.polynomial.polyval(c, coef) - phi).max() < 1e-6:
                break
        return coef

    def moments(self):
        """Per group: ``(b (3,), C (D+1, D+1, D+1))``, the coefficients ``C[a, b, c]`` of
        ``x0^a x1^b x2^c`` in the polynomial in ``x = R b`` that the group's terms sum to."""
        if self._moments is None:
            coef = self._poly()
            D = len(coef) - 1
            ex, multi = _monomials(D)
            factor = multi * coef[ex.sum(1)]
            self._moments = []
            for b, G, w in self.parts:
                C = np.zeros((D + 1,) * 3)
                C[ex[:, 0], ex[:, 1], ex[:, 2]] = factor * (w @ _monomial_values(G, ex))
                self._moments.append((b, C))
        return self._moments

    def scan(self, Rs) -> np.ndarray:
        """``(n,)`` energies (polynomial model, exact for the quadratic kinds) of ``Rs: (n, 3, 3)``."""
        out = np.full(len(Rs), self.const)
        for b, C in self.moments():
            x = Rs @ b
            D = C.shape[0] - 1
            pw = np.ones((3, len(x), D + 1))
            for p in range(1, D + 1):
                pw[:, :, p] = pw[:, :, p - 1] * x.T
            t = (pw[2] @ C.reshape(-1, D + 1).T).reshape(len(x), D + 1, D + 1)  # sum over c
            out += np.einsum("nab,na,nb->n", t, pw[0], pw[1])
        return out


def _corner_maps(mesh: QuadMesh, tr: Transport, faces, corners, column: int):
    """Column ``column`` of the corner frames at ``corners: (k,)`` of ``faces: (k,)`` as
    ``G @ R @ b``: returns ``G: (k, 3, 3)``, ``b: (k, 3)``."""
    faces, corners = np.asarray(faces), np.asarray(corners)
    G = _corner_left(mesh.quads[faces], corners) @ tr.A[faces]
    P = np.where((corners % 2 == 1)[:, None, None], SWAP, np.eye(3))
    return G, (tr.B[faces] @ P)[:, :, column]


def _variation_terms(mesh: QuadMesh, tr: Transport, c_lo: float) -> _Terms:
    """Curvature-vector jumps where two arcs continue each other tangentially through a vertex."""
    m = mesh.n_faces
    f = np.repeat(np.arange(m), 4)
    k = np.tile(np.arange(4), m)
    a = mesh.faces[f, k]
    bvert = mesh.faces[f, (k + 1) % 4]
    cvert = mesh.faces[f, (k - 1) % 4]
    adj = mesh.face_adjacency
    rows = []
    # the arc opposite to a -> b lies in the face Y across a-c (route 1) ...
    Y = adj[f, (k - 1) % 4]
    ok = Y >= 0
    fy, ky, Yy = f[ok], k[ok], Y[ok]
    r = np.argmax(mesh.faces[Yy] == a[ok][:, None], axis=1)
    nxt = mesh.faces[Yy, (r + 1) % 4]
    prv = mesh.faces[Yy, (r - 1) % 4]
    use_n = prv == cvert[ok]  # Y runs c? -> a -> b': b' is the next corner (Tn of corner r)
    use_p = nxt == cvert[ok]
    good = use_n | use_p
    bp = np.where(use_n, nxt, prv)
    rows.append((fy[good], ky[good], Yy[good], r[good], np.where(use_n, 0, 1)[good], bp[good]))
    f1, k1, f2, k2, col2, bp = (np.concatenate(z) for z in zip(*rows))
    a = mesh.faces[f1, k1]
    b = mesh.faces[f1, (k1 + 1) % 4]
    # each unordered pair of edges once
    key = np.stack([a, np.minimum(b, bp), np.maximum(b, bp)], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    f1, k1, f2, k2, col2, a, b, bp = (z[first] for z in (f1, k1, f2, k2, col2, a, b, bp))
    G1, b1 = _corner_maps(mesh, tr, f1, k1, 0)
    G2 = _corner_left(mesh.quads[f2], k2) @ tr.A[f2]
    P2 = np.where((k2 % 2 == 1)[:, None, None], SWAP, np.eye(3))
    b2 = np.einsum("kij,kj->ki", tr.B[f2] @ P2, np.eye(3)[col2])
    # keep pairs whose tangents are opposite for every seed (smooth continuation)
    M1 = G1[:, :, :, None] * b1[:, None, None, :]
    M2 = G2[:, :, :, None] * b2[:, None, None, :]
    g1 = np.abs(M1 + M2).reshape(len(f1), -1).max(axis=1) < 1e-9
    v = mesh.vertices
    ca, cb = v[b] - v[a], v[bp] - v[a]
    da, db = np.linalg.norm(ca, axis=1), np.linalg.norm(cb, axis=1)
    u = ca / da[:, None] ** 2 - cb / db[:, None] ** 2
    w = 8.0 / (da + db)  # 4 |jump|^2 * 2 / (da + db)
    g = np.einsum("kji,kj->ki", G1, u)
    const = float(np.sum((w * np.einsum("ki,ki->k", u, u))[g1]))
    return _Terms(g[g1], b1[g1], w[g1], "cross", const, c_lo)


def _willmore_terms(mesh: QuadMesh, tr: Transport, c_lo: float) -> _Terms:
    """``sum_f area_f / 4 sum_k (n_k . u_k)^2``, ``u_k = e_{k,k+1} / d - e_{k,k-1} / d``."""
    m = mesh.n_faces
    f = np.repeat(np.arange(m), 4)
    k = np.tile(np.arange(4), m)
    q = mesh.quads
    G, b = _corner_maps(mesh, tr, f, k, 2)
    cn = q[f, (k + 1) % 4] - q[f, k]
    cp = q[f, (k - 1) % 4] - q[f, k]
    u = cn / np.einsum("ki,ki->k", cn, cn)[:, None] - cp / np.einsum("ki,ki->k", cp, cp)[:, None]
    area = 0.5 * np.linalg.norm(np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]), axis=1)
    # normal curvature of an edge arc: 2 n . chord / d^2, so (k1 - k2) / 2 = n . u_k
    g = np.einsum("kji,kj->ki", G, u)
    return _Terms(g, b, area[f] / 4.0, "square", 0.0, c_lo)


# ---------------------------------------------------------------------------- charts
class _Chart3:
    """The whole frame: ``R exp([y]x)`` (batched: ``R: (n, 3, 3)``, ``y: (n, 3)``)."""
    p = 3

    def retract(self, R, y):
        return R @ _expm(y)

    def jac(self, R):
        """``(..., 3, p)``: rotation vector ``w`` of ``R^T dR`` per chart coordinate."""
        return np.broadcast_to(np.eye(3), np.shape(R)[:-2] + (3, 3))


class _Chart2:
    """The paper's two angles: the normal moves, the tangent is ``ref: (3,)`` projected onto the
    tangent plane.  Coordinates ``y``: the normal tilts towards ``t`` and ``n x t``."""
    p = 2

    def __init__(self, ref):
        self.ref = unit(np.asarray(ref, dtype=float))

    def seeds(self, n):
        """Seed rotations ``(k, 3, 3)`` for normals ``n: (k, 3)``; ``ok: (k,)`` where defined."""
        r = self.ref
        t = r[None, :] - (n @ r)[:, None] * n
        ln = np.linalg.norm(t, axis=1)
        ok = ln > 1e-6
        t = t / np.where(ok, ln, 1.0)[:, None]
        return np.stack([t, np.cross(n, t), n], axis=2), ok

    def retract(self, R, y):
        R, y = np.asarray(R), np.asarray(y)
        n = R[..., :, 2] + y[..., 0:1] * R[..., :, 0] + y[..., 1:2] * R[..., :, 1]
        n = n / np.linalg.norm(n, axis=-1, keepdims=True)
        return self.seeds(n.reshape(-1, 3))[0].reshape(R.shape)

    def jac(self, R):
        R = np.asarray(R)
        Rb = R.reshape(-1, 3, 3)
        t, s, n = Rb[:, :, 0], Rb[:, :, 1], Rb[:, :, 2]
        r = self.ref
        rn = n @ r
        rho = np.linalg.norm(r[None] - rn[:, None] * n, axis=1)
        out = np.empty((len(Rb), 3, 2))
        for i, dn in enumerate((t, s)):
            dtt = -(dn @ r)[:, None] * n - rn[:, None] * dn
            dt = (dtt - np.einsum("ki,ki->k", t, dtt)[:, None] * t) / rho[:, None]
            ds = np.cross(dn, t) + np.cross(n, dt)
            M = np.transpose(Rb, (0, 2, 1)) @ np.stack([dt, ds, dn], axis=2)
            out[:, :, i] = np.stack([M[:, 2, 1], M[:, 0, 2], M[:, 1, 0]], axis=1)
        return out.reshape(R.shape[:-2] + (3, 2))


# ---------------------------------------------------------------------------- closure
class _Closure:
    """Frames must close up around the mesh's loops: ``C vec(R) = 0``, linear in ``R``.

    ``perp: (9, q)`` orthonormal basis of the directions of ``vec(R)`` that the mismatches see
    (``q = 0``: every frame closes); ``C: (k, 9)`` the mismatch map itself.
    """

    def __init__(self, mesh: QuadMesh, tr: Transport, tol: Tolerance):
        inner = mesh.interior_edges
        X = mesh.edge_faces[inner, 0]
        s = mesh.edge_sides[inner, 0]
        Y = mesh.face_adjacency[X, s]
        nontree = tr.tree_edge[Y] != mesh.face_edges[X, s]
        self.tol = tol
        if not np.any(nontree):
            self.C, self.perp = np.zeros((0, 9)), np.zeros((9, 0))
            return
        X, s, Y = X[nontree], s[nontree], Y[nontree]
        AY, BY = tr._cross(X, s, tr.A[X], tr.B[X])
        AX, BX = tr.A[Y], tr.B[Y]
        # vec(A R B)[p, q] = sum_ij A[p, i] R[i, j] B[j, q]
        C = (np.einsum("kpi,kjq->kpqij", AY, BY) - np.einsum("kpi,kjq->kpqij", AX, BX)).reshape(-1, 9)
        self.C = C
        _, sv, Vt = np.linalg.svd(np.linalg.qr(C, mode="r"))
        # directions along which some frame misses closure by more than tol.frame
        self.perp = Vt[sv > 0.5 * tol.frame].T

    @property
    def active(self) -> bool:
        return self.perp.shape[1] > 0

    def mismatch(self, R) -> float:
        return float(np.abs(self.C @ np.asarray(R).reshape(9)).max()) if len(self.C) else 0.0

    def project(self, Rs, chart, iterations: int = 20):
        """Gauss–Newton (batched, along the chart) onto the closing set: ``Rs: (n, 3, 3)`` ->
        rotations ``(n, 3, 3)`` and ``ok: (n,)`` (closing to ``tol.frame / 10``)."""
        Rs = np.array(Rs, dtype=float)
        E = _skew(np.eye(3))  # E[i] = [e_i]x
        todo = np.arange(len(Rs))
        for _ in range(iterations):
            h = Rs[todo].reshape(-1, 9) @ self.perp  # (n, q)
            keep = np.abs(h).max(axis=1) > 1e-14
            todo, h = todo[keep], h[keep]
            if not len(todo):
                break
            R = Rs[todo]
            Jw = np.einsum("nab,ibc->niac", R, E).reshape(len(R), 3, 9) @ self.perp  # (n, 3, q)
            A = np.transpose(Jw, (0, 2, 1)) @ chart.jac(R)  # (n, q, p)
            AtA = np.transpose(A, (0, 2, 1)) @ A
            mu = 1e-13 * np.trace(AtA, axis1=1, axis2=2)[:, None, None] + 1e-300
            y = -np.linalg.solve(AtA + mu * np.eye(chart.p), np.einsum("nqp,nq->np", A, h)[..., None])[..., 0]
            Rs[todo] = chart.retract(R, y)
        res = np.abs(Rs.reshape(-1, 9) @ self.C.T).max(axis=1) if len(self.C) else np.zeros(len(Rs))
        return Rs, res < 0.1 * self.tol.frame

    def tangent(self, R, J):
        """Basis ``(p, r)`` of the chart directions (``J: (3, p)``) that keep the frame closing."""
        E = _skew(np.eye(3))
        Jh = (np.einsum("ab,ibc->iac", R, E).reshape(3, 9) @ self.perp).T @ J  # (q, p)
        _, sv, Vt = np.linalg.svd(Jh)
        rank = int(np.sum(sv > 1e-9 * max(1.0, sv.max() if sv.size else 1.0)))
        return Vt[rank:].T

    def correct(self, R, chart):
        """``R`` moved back onto the closing set along the chart; ``None`` if that fails."""
        Rs, ok = self.project(np.asarray(R)[None], chart)
        return Rs[0] if ok[0] else None


# ---------------------------------------------------------------------------- fair()
def _newton(terms: _Terms, arcs: _Terms, closure: _Closure, chart, R, maxiter: int, tol: Tolerance,
            known=()):
    """Polish a minimum from ``R`` (admissible): modified Newton with backtracking, each step
    admissible.  Returns ``(R, energy, iterations, merged)``: ``merged`` is the index of the
    minimum of ``known: [(energy, R)]`` the iteration reached (within 0.02 rad after a Newton
    step: it would converge there), else -1."""
    known_R = np.array([k[1] for k in known]).reshape(-1, 3, 3)
    f, g, H = terms.derivatives(R)
    it = 0
    for it in range(1, maxiter + 1):
        J = chart.jac(R)
        T = closure.tangent(R, J) if closure.active else np.eye(chart.p)
        if T.shape[1] == 0:
            break
        JT = J @ T
        gy, Hy = JT.T @ g, JT.T @ H @ JT
        lam, V = np.linalg.eigh(Hy)
        floor = 1e-10 * max(1.0, float(np.abs(lam).max()))
        lam = np.maximum(np.abs(lam), floor)
        dy = -V @ ((V.T @ gy) / lam)
        norm_dy = float(np.linalg.norm(T @ dy))
        if norm_dy > 0.5:  # a trust radius of 0.5 rad
            dy *= 0.5 / norm_dy
        pred = -float(gy @ dy + 0.5 * dy @ (Hy @ dy)) if norm_dy <= 0.5 else -float(gy @ dy)
        size = max(abs(f), 1e-9 * terms.scale, 1e-300)
        if norm_dy <= tol.fair_converged or pred <= 1e-20 * size:
            break
        # deep in the quadratic regime the energy's rounding hides the decrease: take Newton's step
        quadratic = pred <= 1e-10 * size and norm_dy < 1e-4
        t, accepted = 1.0, False
        while t > 1e-8:
            Rn = chart.retract(R, T @ (t * dy))
            if closure.active:
                Rn = closure.correct(Rn, chart)
            if Rn is not None and arcs.ok(Rn):
                fn = terms.energy(Rn)
                if fn <= f + 1e-4 * t * float(gy @ dy) or (quadratic and fn <= f + 1e-12 * size):
                    accepted = True
                    break
            t *= 0.5
        if not accepted:
            break
        R = Rn
        if len(known_R):
            d = _rotation_angle(R[None], known_R)[0]
            j = int(np.argmin(d))
            if d[j] < 0.02 and known[j][0] <= fn:
                return R, fn, it, j
        f, g, H = terms.derivatives(R)
    return R, f, it, -1


def fairness_energy(net, functional: str = "bending", seed_matrix=None) -> float:
    """The functional ``"bending"`` (``sum integral kappa^2 ds``), ``"variation"`` or
    ``"willmore"`` of ``net`` (or of the same mesh and creases with another seed corner frame
    ``seed_matrix: (3, 3)`` at the net's frame corner)."""
    mesh, tr = net.mesh, net.transport
    R = net.seed_matrix if seed_matrix is None else np.asarray(seed_matrix, float)
    return _make_terms(functional, mesh, tr, net.frame.face, net.frame.corner(mesh), 0.0)[0].energy(R)


def _make_terms(functional, mesh, tr, face, corner, c_lo):
    """``(terms of the functional, terms of the arcs)``: the bending terms double as the arc
    limit's (``c_e > c_lo``)."""
    E = FairnessEnergy(mesh, tr, face, corner)
    arcs = _Terms(E.g, E.b, 1.0 / E.d, "bending", 0.0, c_lo)
    if functional == "bending":
        terms = arcs
    elif functional == "variation":
        terms = _variation_terms(mesh, tr, c_lo)
    elif functional == "willmore":
        terms = _willmore_terms(mesh, tr, c_lo)
    else:
        raise CyclidicInputError(f"unknown fairness functional {functional!r}: one of {', '.join(FUNCTIONALS)}",
                                 parameter="functional")
    return terms, arcs


def _seed_of_frame(mesh: QuadMesh, tr: Transport, frame: Frame, tol: Tolerance) -> np.ndarray:
    """The seed corner frame (3, 3) at the transport's seed corner giving the net of ``frame``."""
    k = frame.corner(mesh)
    Fk = frame.matrix(mesh, tol)
    L = _corner_left(mesh.quads[[frame.face]], np.array([k]))[0]
    F0 = L.T @ Fk @ (SWAP if k % 2 else np.eye(3))
    return tr.A[frame.face].T @ F0 @ tr.B[frame.face].T


def _angles(R, ref, mesh, face, corner):
    """``(theta, lambda, psi)`` of seed ``R`` with ``psi`` measured from ``ref`` projected."""
    n, t = R[:, 2], R[:, 0]
    th, la = float(np.arccos(np.clip(n[2], -1, 1))), float(np.arctan2(n[1], n[0]))
    t0 = ref - dot(ref, n) * n
    if dot(t0, t0) < 1e-24:
        t0 = _default_tangent(mesh, face, corner, n)
    t0 = unit(t0)
    return np.array([th, la, float(np.arctan2(dot(np.cross(n, t0), t), dot(t0, t)))])


def _patch_state(mesh, tr, R, tol):
    """``(regular, split patches)`` of the net with seed ``R``."""
    from .errors import CyclidicInputError as _E
    from .patches import PatchSet, cyclide_control_nets
    F = tr.frames(R)
    try:
        with np.errstate(all="ignore"):
            ps = PatchSet(*cyclide_control_nets(mesh.quads, F[:, :, 0], F[:, :, 1]), tol).check()
            return True, int(np.sum(np.any(ps.spans != 1, axis=1)))
    except _E:
        return False, -1


def _scan(terms, arcs, closure, chart, include_tangent, n_samples, starts, c_lo):
    """Scan ``n_samples`` frames; the best admissible one of each neighbourhood, lowest first."""
    if include_tangent:
        cand = _super_fibonacci(n_samples)
    else:
        cand, okc = chart.seeds(_fibonacci_sphere(n_samples))
        cand = cand[okc]
    if closure.active:  # the closing set has fewer dimensions: fewer samples cover it
        cand, okc = closure.project(cand[::4], chart)
        cand = cand[okc]
    n_scanned = len(cand)
    val = terms.scan(cand) if len(cand) else np.zeros(0)
    order = np.argsort(val)
    spacing = (8 * np.pi ** 2 / max(n_scanned, 1)) ** (1 / 3) if include_tangent else \
        math.sqrt(4 * np.pi / max(n_scanned, 1))
    # walk the candidates from the lowest model energy, checking the arcs exactly, and keep
    # the best admissible candidate of each neighbourhood (1.5 sample spacings)
    seeds, checked, n_ok, first_ok = [], 0, 0, None
    for i in range(0, len(order), 512):
        idx = order[i:i + 512]
        checked += len(idx)
        idx = idx[arcs.min_cos(cand[idx]) > c_lo]
        n_ok += len(idx)
        if first_ok is None and len(idx):
            first_ok = idx[0]
        for j in idx:
            if not seeds or _rotation_angle(cand[j][None], np.array(seeds)).min() > 1.5 * spacing:
                seeds.append(cand[j])
                if len(seeds) >= starts:
                    break
        if len(seeds) >= starts:
            break
    return cand, n_scanned, n_ok, checked, first_ok, seeds, spacing


def fair(net, *, include_tangent: bool = True, functional: str = "bending", max_arc_angle: float = np.pi,
         samples: int | None = None, starts: int = 8, maxiter: int = 50, avoid_split: bool = True,
         tol: Tolerance | None = None) -> FairResult:
    """The fairest frame of ``net``'s mesh and creases: global scan, then Newton.

    Parameters
    ----------
    net: CyclidicNet
        Mesh, creases and a starting frame (its face and vertex are kept; the result does not
        depend on its normal and tangent, which only join the candidates).
    include_tangent:
        ``True`` (default): optimise the whole frame, 3 degrees of freedom.  ``False``: the
        paper's two spherical angles of the normal, the tangent following the starting frame's
        tangent projected onto each candidate tangent plane (the chord rule for a frame given
        without a tangent).
    functional:
        ``"bending"`` (default, seed eq. (2)), ``"variation"`` or ``"willmore"`` (module docstring).
    max_arc_angle:
        Radians, in ``(0, 2 pi)``: every edge arc stays below this angle (a hard constraint).
    samples:
        Candidate frames scanned (default 4096 rotations, 2048 normals with two angles).
    starts:
        Distinct scan minima polished by Newton (the start frame and the mesh's natural frame
        are polished too).
    maxiter:
        Newton iterations per minimum.
    avoid_split:
        Prefer the lowest minimum whose patches all have one Bézier span (positive weights
        without splitting) when one was found; singular patches are always refused.
    tol:
        The :class:`~cyclidic_cad.tolerance.Tolerance` (default: the net's): ``frame`` for closure,
        ``fair_converged``, ``fair_distinct``.

    Returns a :class:`FairResult`.  ``energy_after <= energy_before`` whenever the starting frame
    is admissible.  Raises :class:`~cyclidic_cad.errors.CyclidicInputError` (``parameter``
    named) for bad options.
    """
    from .net import CyclidicNet

    t_start = time.perf_counter()
    tol = net.tol if tol is None else tol
    if not 0.0 < float(max_arc_angle) < 2 * np.pi:
        raise CyclidicInputError(f"max_arc_angle {max_arc_angle!r} must be in (0, 2 pi) radians",
                                 parameter="max_arc_angle")
    if int(starts) < 1 or int(maxiter) < 1 or (samples is not None and int(samples) < 1):
        raise CyclidicInputError("starts, maxiter and samples must be positive", parameter="starts")
    mesh, tr = net.mesh, net.transport
    face, corner = net.frame.face, net.frame.corner(mesh)
    vertex = int(mesh.faces[face, corner])
    c_lo = float(np.cos(0.5 * max_arc_angle))
    terms, arcs = _make_terms(functional, mesh, tr, face, corner, c_lo)
    closure = _Closure(mesh, tr, tol)
    ref = net.seed_matrix[:, 0]
    chart = _Chart3() if include_tangent else _Chart2(ref)
    R_start = net.seed_matrix
    extra = [R_start]
    try:
        extra.append(_seed_of_frame(mesh, tr, natural_frame(mesh, face), tol))
    except CyclidicInputError:
        pass
    if not include_tangent:
        extra = [chart.seeds(R[:, 2][None])[0][0] for R in extra]
    t_setup = time.perf_counter()

    # 1. scan ---------------------------------------------------------------------------
    # a second, 8 times denser scan when the admissible set is too small for the first to hit
    base = int(samples or (4096 if include_tangent else 2048))
    for n_samples in (base, 8 * base):
        cand, n_scanned, n_ok, checked, first_ok, seeds, spacing = _scan(
            terms, arcs, closure, chart, include_tangent, n_samples, starts, c_lo)
        if seeds:
            break
    scan_best = terms.energy(cand[first_ok]) if first_ok is not None else float("inf")
    t_scan = time.perf_counter()

    # 2. polish -------------------------------------------------------------------------
    found = []  # (energy, R)
    iters = polished = 0
    for R in seeds + extra:
        if closure.active:
            R = closure.correct(R, chart)
            if R is None:
                continue
        if not arcs.ok(R):
            continue
        Rp, fp, it, merged = _newton(terms, arcs, closure, chart, R, maxiter, tol, found)
        iters += it
        polished += 1
        if merged < 0:
            found.append((fp, Rp))
    found.sort(key=lambda z: z[0])
    minima = []
    for fp, Rp in found:
        if all(_rotation_angle(Rp[None], Rq[None])[0, 0] > tol.fair_distinct for _, Rq in minima):
            minima.append((fp, Rp))
    t_polish = time.perf_counter()

    # 3. choice -------------------------------------------------------------------------
    e_before = terms.energy(R_start)
    chosen, split, note = None, 0, ""
    fallback = None
    for i, (fp, Rp) in enumerate(minima):
        regular, nsplit = _patch_state(mesh, tr, Rp, tol)
        if not regular:
            continue
        if nsplit == 0 or not avoid_split:
            chosen, split = i, nsplit
            break
        if fallback is None:
            fallback = (i, nsplit)
    if chosen is None and fallback is not None:
        chosen, split = fallback
        note = f"; {split} split patches (no minimum without splits found)"
    if chosen is not None and chosen > 0:
        note += f"; the {chosen} lower minima have singular or split patches"
    if chosen is None:
        R_best, e_after, rival = R_start, e_before, None
        msg = "no admissible minimum with regular patches found: start frame kept"
        others = minima
    else:
        e_after, R_best = minima[chosen]
        if e_after > e_before and arcs.ok(R_start) and _patch_state(mesh, tr, R_start, tol) == (True, 0):
            R_best, e_after, note = R_start, e_before, note + "; start frame kept (lower than every regular minimum)"
        others = [m for m in minima if m[1] is not R_best]
        msg = (f"{functional}, {chart.p} dof: {n_scanned} frames scanned ({n_ok} of the {checked} lowest "
               f"admissible), "
               f"{polished} starts polished by Newton, {len(minima)} distinct minima{note}")
    rival = min(others, key=lambda z: z[0]) if others else None
    frame = Frame(face, vertex, R_best[:, 2], R_best[:, 0])
    new = CyclidicNet(mesh, frame, net.creases, net.tol)
    x = _angles(R_best, ref, mesh, face, corner)
    if not include_tangent:
        x = x[:2]
    t_end = time.perf_counter()
    return FairResult(
        new, float(e_before), float(e_after), int(iters), x, msg, functional=functional, dof=chart.p,
        method="scan+newton", seed_matrix=R_best, scanned=n_scanned, admissible=int(n_ok),
        scan_best=scan_best, minima=np.array([m[0] for m in minima]),
        rival_energy=float(rival[0]) if rival else float("inf"),
        rival_gap=float(rival[0] / e_after - 1.0) if rival and e_after > 0 else float("inf"),
        rival_angle=float(_rotation_angle(rival[1][None], R_best[None])[0, 0]) if rival else float("nan"),
        split_patches=int(split), timings={"setup": t_setup - t_start, "scan": t_scan - t_setup,
                                           "polish": t_polish - t_scan, "choice": t_end - t_polish})


def _angles_of(F) -> np.ndarray:
    n = F[:, 2]
    return np.array([np.arccos(np.clip(n[2], -1, 1)), np.arctan2(n[1], n[0])])


def _fair_bfgs_baseline(net, *, include_tangent: bool = False, max_arc_angle: float = np.pi, starts: int = 6,
                        maxiter: int = 200):
    """The fair() of before issue 13, kept as the benchmark baseline: BFGS with finite
    differences on the paper's two angles (``include_tangent=False``) from ``starts`` frames.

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
    return FairResult(new, e_before, e_after, iters, np.asarray(best_x), msg, method="baseline BFGS")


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
