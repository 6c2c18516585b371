"""Circular, planar and conical optimisation of quad meshes.

:func:`optimize` moves the vertices of a :class:`~cyclidic_cad.QuadMesh` as little as possible,
and fairly, until every face is circular (``mode="circular"``), planar (``"planar"``) or the mesh
is conical (``"conical"``: planar faces and ``w1 + w3 = w2 + w4`` at every interior vertex with
four faces, seed ``001_*`` §4.2 Prop. 3).

The energy is ``|constraints|² + s² (closeness² + fairness²)`` in units of the mean edge
length.  It is minimised by Levenberg–Marquardt; after the soft terms have done their work
(the energy stops dropping) their factor ``s`` is decreased geometrically to zero, so the last
iterations are damped Gauss–Newton projections onto the constraint set — which is what makes the
final residuals reach 1e-12 instead of a penalty method's compromise.  See
:mod:`cyclidic_cad.optimize.constraints` for the constraint residuals and
:mod:`cyclidic_cad.optimize.solver` for the sparse solve.

>>> import numpy as np
>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.optimize import circularize
>>> m = primitives.torus(R=3, r=1, nu=10, nv=8)
>>> noisy = m.with_vertices(m.vertices + 0.02 * np.random.default_rng(0).normal(size=m.vertices.shape))
>>> res = circularize(noisy)
>>> res.converged, bool(res.residuals.max() < 1e-10)
(True, True)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..analysis.quads import corner_angles, folded_quads, name_some
from ..errors import CyclidicInputError
from ..mesh import QuadMesh
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .constraints import (AUX_SIZE, angle_block, angle_defects, circle_block, edge_guard_block, fit_circles,
                          fit_planes, plane_block)
from .solver import LMState, SchurSolver
from .stencils import boundary_tangents, fairness_operator, vertex_normals, vertex_rings

__all__ = ["OptimizeResult", "ConvergenceError", "optimize", "circularize", "planarize", "conicalize",
           "conical_residuals", "MODES"]

MODES = ("circular", "planar", "conical")


class ConvergenceError(CyclidicInputError):
    """The optimiser could not satisfy the constraints; ``face`` is the worst face (or ``vertex``
    the worst conical vertex).  The :class:`OptimizeResult` is attached as ``result``."""

    def __init__(self, message, *, result=None, **where):
        super().__init__(message, **where)
        self.result = result


@dataclass
class OptimizeResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    mesh:
        The optimised mesh (same faces and grid structure as the input), returned whether or not
        the run converged.
    residuals: ``(m,) float``
        Final per-face residual of the mode: :meth:`QuadMesh.circularity_residuals` (circular)
        or :meth:`QuadMesh.planarity_residuals` (planar, conical).
    vertex_residuals: ``(n,) float``
        Conical mode: ``|w1 - w2 + w3 - w4|`` (radians) at interior vertices with four faces,
        ``nan`` at the others.  Other modes: all ``nan``.
    displacements: ``(n,) float``
        How far each vertex moved, in the mesh's units.
    converged:
        ``True`` when every face residual is ``<= target`` (and, conical, every vertex residual
        ``<= angle_target``) and no face of the result is a bow-tie (self-crossing or folded quad,
        :func:`cyclidic_cad.analysis.folded_quads` with ``tol.fold``).
    iterations:
        Levenberg–Marquardt iterations (accepted or not).
    worst_faces: ``(k,) int``
        Faces above the target, worst first (at most 20); empty when converged.
    worst_vertices: ``(k,) int``
        Conical mode: vertices above the angle target, worst first (at most 20).
    message:
        One line saying what happened (and where it failed).
    folded_faces: ``(k,) int``
        Faces of the result that are bow-ties (self-crossing) or folded (non-convex), in index
        order; any makes ``converged`` false.
    max_corner_deviation_deg:
        Largest ``|corner angle - 90|`` (degrees) over the faces of the result: how far the faces
        are from rectangles (large values mean strongly bent arcs in the net).
    worst_corner_face:
        The face where that deviation is largest.
    extra_residuals: list of float
        ``max |value|`` of each of the ``extra`` constraints (same order), in the returned mesh.
    """

    mesh: QuadMesh
    residuals: np.ndarray
    vertex_residuals: np.ndarray
    displacements: np.ndarray
    converged: bool
    iterations: int
    worst_faces: np.ndarray
    worst_vertices: np.ndarray
    message: str
    mode: str
    target: float
    angle_target: float
    mean_edge: float
    history: list = field(default_factory=list, repr=False)
    folded_faces: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    max_corner_deviation_deg: float = float("nan")
    worst_corner_face: int = -1
    extra_residuals: list = field(default_factory=list)

    @property
    def max_residual(self) -> float:
        return float(np.max(self.residuals)) if len(self.residuals) else 0.0

    @property
    def max_displacement(self) -> float:
        return float(np.max(self.displacements)) if len(self.displacements) else 0.0

    def raise_if_failed(self) -> "OptimizeResult":
        """Return ``self`` if converged, else raise :class:`ConvergenceError` naming the worst
        face (or vertex)."""
        if not self.converged:
            where = {}
            if len(self.worst_faces):
                where["face"] = int(self.worst_faces[0])
            elif len(self.folded_faces):
                where["face"] = int(self.folded_faces[0])
            elif len(self.worst_vertices):
                where["vertex"] = int(self.worst_vertices[0])
            raise ConvergenceError(self.message, result=self, **where)
        return self


def conical_residuals(mesh: QuadMesh, rings=None):
    """``(n,) float``: ``|w1 - w2 + w3 - w4|`` at interior vertices with four faces (the angles
    between consecutive edges around the vertex), ``nan`` elsewhere."""
    rings = vertex_rings(mesh) if rings is None else rings
    verts, ring4 = _conical_vertices(rings)
    out = np.full(mesh.n_vertices, np.nan)
    if len(verts):
        out[verts] = np.abs(angle_defects(mesh.vertices, verts, ring4))
    return out


def _conical_vertices(rings):
    verts = np.array([v for v, (r, c) in enumerate(zip(rings.ring, rings.closed)) if c and len(r) == 4],
                     dtype=np.int64)
    ring4 = np.array([rings.ring[v] for v in verts], dtype=np.int64).reshape(-1, 4)
    return verts, ring4


def _vertex_set(spec, n, name):
    if spec is None:
        return np.zeros(n, dtype=bool)
    a = np.asarray(spec)
    if a.dtype == bool:
        if a.shape != (n,):
            raise CyclidicInputError(f"{name} as a mask must have shape ({n},), got {a.shape}", parameter=name)
        return a.copy()
    a = a.reshape(-1)
    if a.size and (not np.issubdtype(a.dtype, np.integer)):
        raise CyclidicInputError(f"{name} must be vertex indices or a boolean mask", parameter=name)
    bad = a[(a < 0) | (a >= n)]
    if bad.size:
        raise CyclidicInputError(f"{name} refers to vertex {int(bad[0])} outside 0..{n - 1}", vertex=int(bad[0]))
    out = np.zeros(n, dtype=bool)
    out[a] = True
    return out


def _basis(n, fixed, sliding, tangents):
    """``T: (3n, N)``: vertex displacement = ``T z``.  Free vertices get three columns, sliding
    ones one (their boundary tangent), fixed ones none."""
    rows, cols, vals = [], [], []
    k = 0
    free = ~fixed & ~sliding
    fv = np.nonzero(free)[0]
    nf = len(fv)
    rows.append((fv[:, None] * 3 + np.arange(3)).reshape(-1))
    cols.append(np.arange(3 * nf))
    vals.append(np.ones(3 * nf))
    k = 3 * nf
    sv = np.nonzero(sliding & ~fixed)[0]
    rows.append((sv[:, None] * 3 + np.arange(3)).reshape(-1))
    cols.append(np.repeat(k + np.arange(len(sv)), 3))
    vals.append(tangents[sv].reshape(-1))
    k += len(sv)
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n, k))


def _pattern_compatible(Q, faces, n, T):
    """``Q`` with the entries outside the face-incidence pattern (vertex pairs that share no
    face, e.g. the ends of a second difference) moved onto the diagonal as absolute row sums:
    an SPD majorant of ``Q`` that adds no fill to the factorised matrix."""
    a = np.repeat(faces, 4, axis=1).reshape(-1)
    b = np.tile(faces, (1, 4)).reshape(-1)
    P = sp.csr_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    P3 = sp.kron(P, np.ones((3, 3)), format="csr")
    Pz = (abs(T).T @ P3 @ abs(T)).tocsr()
    Pz.data[:] = 1.0
    Q = Q.tocsr()
    inside = Q.multiply(Pz).tocsr()
    outside = (Q - inside).tocsr()
    comp = np.asarray(abs(outside).sum(axis=1)).ravel()
    return (inside + sp.diags(comp)).tocsr()


def optimize(mesh: QuadMesh, mode: str = "circular", *, tol: Tolerance = DEFAULT_TOLERANCE, fixed=None,
             boundary: str = "free", closeness: float = 1.0, tangential: float = 0.1, fairness: float = 0.01,
             weights=None, max_iter: int = 200, target: float | None = None, angle_target: float | None = None,
             min_edge: float = 0.5, raise_on_failure: bool = False, extra=(), progress=None) -> OptimizeResult:
    """Move the vertices of ``mesh`` until it is circular / planar / conical.

    Parameters
    ----------
    mode:
        ``"circular"`` (every face on a circle), ``"planar"`` (every face planar) or ``"conical"``
        (planar faces and the angle condition at interior vertices with four faces).
    tol:
        The library tolerance; the default targets are ``0.01 * tol.circularity`` for the face
        residuals and ``0.01 * tol.angle`` for the conical angle residuals, so that the result
        passes ``mesh.validate(tol, circular=True)`` with margin.
    fixed:
        Vertex indices (or an ``(n,)`` bool mask) that must not move at all.
    boundary:
        ``"free"``, ``"fixed"`` (all boundary vertices fixed) or ``"sliding"`` (boundary
        vertices move only along their boundary's tangent line; boundary corners are fixed).
    closeness:
        Weight of the distance of each vertex from the input surface: its displacement along the
        input vertex normal has weight ``closeness``, the tangential part ``closeness *
        tangential`` (so ``tangential=1`` holds vertices to their input positions, a small value
        lets them slide over the input surface).
    fairness:
        Weight of the second differences of the mesh polylines (and the umbrella operator at
        irregular vertices): larger values give smoother meshes further from the input.
    weights: ``(n,) float``
        Per-vertex factor on the closeness term (``0`` lets a vertex go wherever the constraints
        and fairness take it, large values hold it).
    max_iter:
        Iteration budget; if exhausted the result has ``converged=False``.
    target, angle_target:
        Override the convergence targets (see ``tol``).
    min_edge:
        Edges shorter than this fraction of their input length are pushed back (a smooth
        one-sided penalty, growing to the strength of the constraints as the edge vanishes): it keeps the optimiser from the degenerate
        "solution" of merging two corners of a quad.  ``0`` switches it off.
    raise_on_failure:
        Raise :class:`ConvergenceError` instead of returning ``converged=False``.
    extra:
        Further hard constraints, each an object with ``rows`` (int), ``target`` (float),
        ``name`` (str), ``value(X) -> (rows,)`` and ``jacobian(X, movable) -> (r, rows, cols,
        vals)`` (sparse triplets over the vertex coordinates, column ``3 v + i``; ``movable: (n,)
        bool``) for positions ``X: (n, 3)`` in the optimiser's units (centred, mean edge 1): the
        residual must be invariant under translation and scaling.  Converged also requires
        ``max |value| <= target`` for each (e.g.
        :class:`cyclidic_cad.openings.holonomy.HolonomyConstraint`, the frame closing around an
        opening).
    progress:
        Called after every iteration as ``progress(iteration, max_iter, residual, seconds)``:
        ``residual`` the largest hard-constraint residual at the iteration's point (face rows and
        ``extra`` rows alike, in the optimiser's units), ``seconds`` since the iterations began
        (the command line shows it with a time estimate).

    Returns
    -------
    OptimizeResult
        Always (unless ``raise_on_failure``): check ``result.converged``, or call
        ``result.raise_if_failed()``.
    """
    if mode not in MODES:
        raise CyclidicInputError(f"mode must be one of {MODES}, got {mode!r}", parameter="mode")
    if boundary not in ("free", "fixed", "sliding"):
        raise CyclidicInputError(f"boundary must be 'free', 'fixed' or 'sliding', got {boundary!r}",
                                 parameter="boundary")
    for name, val in (("closeness", closeness), ("tangential", tangential), ("fairness", fairness)):
        if not (np.isfinite(val) and val >= 0):
            raise CyclidicInputError(f"{name} must be a finite number >= 0, got {val!r}", parameter=name)
    if not (isinstance(max_iter, (int, np.integer)) and max_iter >= 1):
        raise CyclidicInputError(f"max_iter must be a positive integer, got {max_iter!r}", parameter="max_iter")
    target = 0.01 * tol.circularity if target is None else float(target)
    angle_target = 0.01 * tol.angle if angle_target is None else float(angle_target)
    if not (target > 0 and angle_target > 0):
        raise CyclidicInputError("targets must be positive", parameter="target")

    n, m = mesh.n_vertices, mesh.n_faces
    faces = mesh.faces
    mesh.validate(tol)
    rings = vertex_rings(mesh)

    # ---------------------------------------------------------------- normalise
    used = np.unique(faces)
    centre = mesh.vertices[used].mean(axis=0)
    L = float(mesh.edge_lengths().mean())
    X0 = (mesh.vertices - centre) / L
    X = X0.copy()

    # ---------------------------------------------------------------- which vertices move how
    fixed_mask = _vertex_set(fixed, n, "fixed")
    unused = np.ones(n, dtype=bool)
    unused[used] = False
    fixed_mask |= unused
    sliding = np.zeros(n, dtype=bool)
    bverts = mesh.boundary_vertices
    tangents = boundary_tangents(mesh, rings)
    if boundary == "fixed":
        fixed_mask[bverts] = True
    elif boundary == "sliding":
        sliding[bverts] = True
        corner = sliding & (np.linalg.norm(tangents, axis=1) == 0)
        fixed_mask |= corner
        sliding &= ~corner
    T = _basis(n, fixed_mask, sliding, tangents)

    # ---------------------------------------------------------------- soft (linear) terms
    if weights is None:
        wv = np.ones(n)
    else:
        wv = np.asarray(weights, dtype=float).reshape(-1)
        if wv.shape != (n,) or not np.all(np.isfinite(wv)) or np.any(wv < 0):
            raise CyclidicInputError(f"weights must be ({n},) finite numbers >= 0", parameter="weights")
    nrm0 = vertex_normals(mesh)
    sq = np.sqrt(wv)
    # normal part: 1 row per vertex; tangential: 3 rows (I - n n^T)
    P_t = np.eye(3)[None] - nrm0[:, :, None] * nrm0[:, None, :]
    rows_n = np.repeat(np.arange(n), 3)
    cols_v = (np.arange(n)[:, None] * 3 + np.arange(3)).reshape(-1)
    Cn = sp.csr_matrix(((closeness * sq[:, None] * nrm0).reshape(-1), (rows_n, cols_v)), shape=(n, 3 * n))
    Ct = sp.csr_matrix(((closeness * np.sqrt(tangential) * sq[:, None, None] * P_t).reshape(-1),
                        (np.repeat(cols_v, 3), np.tile(np.arange(3), 3 * n) + np.repeat(np.arange(n) * 3, 9))),
                       shape=(3 * n, 3 * n))
    # damping of each unknown follows the vertex weights, so that the final projection steps
    # (when the soft terms have faded) also move the heavy vertices least
    med = float(np.median(wv[~fixed_mask])) if np.any(~fixed_mask) else 0.0
    wrel = wv / med if med > 0 else np.ones(n)
    damp = np.asarray(T.multiply(T).T @ np.repeat(np.maximum(wrel, 1e-3), 3)).ravel()
    Lf = fairness_operator(mesh, rings)
    F = fairness * sp.kron(Lf, sp.identity(3), format="csr")
    K = sp.vstack([Cn, Ct, F]).tocsr()
    k0 = np.concatenate([Cn @ X0.reshape(-1), Ct @ X0.reshape(-1), np.zeros(F.shape[0])])
    KT = (K @ T).tocsr()
    Q0 = (KT.T @ KT).tocsr()
    Q0p = _pattern_compatible(Q0, faces, n, T)

    # ---------------------------------------------------------------- auxiliaries
    s_aux = AUX_SIZE[mode]
    q0 = X0[faces]
    g0 = q0.mean(axis=1)
    A = fit_circles(q0) if mode == "circular" else fit_planes(q0, g0)
    if mode == "conical":
        cverts, cring = _conical_vertices(rings)
    else:
        cverts, cring = np.zeros(0, dtype=np.int64), np.zeros((0, 4), dtype=np.int64)

    edges = mesh.edges
    edge_floor = min_edge * np.linalg.norm(X0[edges[:, 1]] - X0[edges[:, 0]], axis=1)

    def constraints(X, A):
        if mode == "circular":
            r, R, C, V = circle_block(X, A, faces, 3 * n)
        else:
            r, R, C, V = plane_block(X, A, faces, 3 * n, g0)
        if len(cverts):
            ra, Ra, Ca, Va = angle_block(X, cverts, cring, len(r))
            r = np.concatenate([r, ra])
            R, C, V = np.concatenate([R, Ra]), np.concatenate([C, Ca]), np.concatenate([V, Va])
        for ex in extra:                                   # extra hard rows (e.g. holonomy)
            ra, Ra, Ca, Va = ex.jacobian(X, ~fixed_mask)
            R, C, V = np.concatenate([R, len(r) + Ra]), np.concatenate([C, Ca]), np.concatenate([V, Va])
            r = np.concatenate([r, ra])
        ra, Ra, Ca, Va = edge_guard_block(X, edges, edge_floor, len(r))
        r = np.concatenate([r, ra])
        R, C, V = np.concatenate([R, Ra]), np.concatenate([C, Ca]), np.concatenate([V, Va])
        J = sp.csr_matrix((V, (R, C)), shape=(len(r), 3 * n + m * s_aux))
        return r, J

    def constraint_value(X, A):
        if mode == "circular":
            r = circle_block(X, A, faces, 3 * n)[0]
        else:
            r = plane_block(X, A, faces, 3 * n, g0)[0]
        if len(cverts):
            r = np.concatenate([r, angle_defects(X, cverts, cring)])
        for ex in extra:
            r = np.concatenate([r, ex.value(X)])
        return np.concatenate([r, edge_guard_block(X, edges, edge_floor, 0)[0]])

    def measure(X):
        mm = mesh.with_vertices(X)
        fr = mm.circularity_residuals() if mode == "circular" else mm.planarity_residuals()
        fr = np.where(np.isfinite(fr), fr, np.inf)
        vr = np.full(n, np.nan)
        if len(cverts):
            vr[cverts] = np.abs(angle_defects(X, cverts, cring))
        ok = bool(np.all(fr <= target)) and bool(np.all(~(vr[cverts] > angle_target)))
        # extra residuals are invariant under the normalisation: evaluated on X as it comes
        ok = ok and all(float(np.abs(ex.value(X)).max()) <= ex.target for ex in extra)
        return fr, vr, ok

    def soft(X, sc):
        return sc * (K @ X.reshape(-1) - k0)

    # ---------------------------------------------------------------- iterate
    lm = LMState()
    solver = SchurSolver(m, s_aux)
    fact_state = None
    sc = 1.0 if (closeness > 0 or fairness > 0) else 0.0
    decaying = False
    history = []
    fr, vr, ok = measure(X)
    it = 0
    stall = 0
    stop_reason = ""
    rc = constraint_value(X, A)
    E = float(rc @ rc + np.sum(soft(X, sc) ** 2))
    linearised = None   # (rc, J) at the current (X, A): a rejected step leaves them as they were
    t_start = time.perf_counter()
    while not ok and it < max_iter:
        it += 1
        if linearised is None:
            linearised = constraints(X, A)
        rc, J = linearised
        rs = soft(X, sc)
        E = float(rc @ rc + rs @ rs)
        Jx = (J[:, :3 * n] @ T).tocsr()
        Ja = J[:, 3 * n:].tocsr()
        Q = (sc * sc) * Q0 if sc > 0 else None
        Qp = (sc * sc) * Q0p if sc > 0 else None
        gq = sc * (KT.T @ rs) if sc > 0 else None
        try:
            reuse = (fact_state is not None and 0.05 <= lm.lam / fact_state[0] <= 20.0
                     and abs(sc * sc - fact_state[1] ** 2) <= 10.0 * lm.lam)
            nf = solver.factorizations
            dz, da = solver.step(Jx, Ja, rc, Q, gq, lm.lam, reuse=reuse, Qp=Qp, damp=damp)
            if solver.factorizations != nf:
                fact_state = (lm.lam, sc)
        except RuntimeError:  # singular factorisation: damp harder
            lm.reject()
            if lm.lam > lm.lam_max:
                stop_reason = "the linear systems became singular"
                break
            continue
        dX = (T @ dz).reshape(n, 3)
        Xn = X + dX
        An = A + da.reshape(m, s_aux)
        rcn = constraint_value(Xn, An)
        rsn = soft(Xn, sc)
        En = float(rcn @ rcn + rsn @ rsn)
        lin_c = rc + Jx @ dz + Ja @ da
        lin_s = rs + (sc * (KT @ dz) if sc > 0 else 0.0)
        pred = E - float(lin_c @ lin_c + np.sum(lin_s ** 2))
        actual = E - En
        rho = actual / pred if pred > 0 else -1.0
        if progress is not None:
            progress(it, max_iter, float(np.abs(rc).max()) if len(rc) else 0.0, time.perf_counter() - t_start)
        history.append(dict(iteration=it, energy=E, constraint=float(rc @ rc), rho=rho, lam=lm.lam, scale=sc,
                            step=float(np.abs(dz).max()) if len(dz) else 0.0, accepted=bool(rho > 1e-4),
                            factorizations=solver.factorizations, pcg=solver.pcg_iterations))
        if rho > 1e-4 and np.isfinite(En):
            X, A = Xn, An
            linearised = None
            lm.accept(rho)
            fr, vr, ok = measure(X)
            rel = actual / max(E, 1e-300)
            if not decaying and (rel < 1e-2 or it >= max_iter // 4):
                decaying = True
            if decaying and sc > 0:
                sc = sc * 0.01 if sc > 1e-10 else 0.0
            if sc == 0.0 and rel < 1e-12:
                stall += 1
            else:
                stall = 0
            if stall >= 5:
                stop_reason = "the constraint residual stopped decreasing"
                break
        else:
            lm.reject()
            if lm.lam > lm.lam_max:
                stop_reason = "no step reduces the residual any further (damping limit reached)"
                break
    if not ok and not stop_reason:
        stop_reason = f"the iteration budget ({max_iter}) ran out"

    # ---------------------------------------------------------------- report
    Xout = mesh.vertices + (X - X0) * L      # exact for vertices that did not move
    out = mesh.with_vertices(Xout)
    disp = np.linalg.norm(Xout - mesh.vertices, axis=1)
    if it > 0:   # report what the returned mesh has, in its own coordinates
        fr, vr, ok = measure(Xout)
    bad_f = np.nonzero(~(fr <= target))[0]
    worst_f = bad_f[np.argsort(-fr[bad_f], kind="stable")][:20]
    bad_v = np.nonzero(vr > angle_target)[0] if len(cverts) else np.zeros(0, dtype=np.int64)
    worst_v = bad_v[np.argsort(-vr[bad_v], kind="stable")][:20]
    label = {"circular": "circularity", "planar": "planarity", "conical": "planarity"}[mode]
    # bow-ties are never a solution: four points on a circle (or in a plane) in crossing order
    # satisfy the constraints exactly but give no patch
    folded = np.nonzero(folded_quads(out.quads, tol))[0]
    cdev = np.abs(np.degrees(corner_angles(out.quads)) - 90.0).max(axis=1)
    worst_corner = int(np.argmax(cdev))
    corner_note = f"max corner deviation {cdev[worst_corner]:.1f} deg from 90 (face {worst_corner})"
    fold_note = (f"{len(folded)} faces are bow-ties (self-crossing or folded quads): faces {name_some(folded)}; "
                 "meshes whose polylines run far off the principal curvature directions fold this way "
                 "(cyclidic_cad.analysis.diagnose on the input tells)")
    xres = [float(np.abs(ex.value(Xout)).max()) for ex in extra]
    extra_note = "".join(f", {ex.name} {x:.2e} (target {ex.target:.0e})" for ex, x in zip(extra, xres))
    if ok and not len(folded):
        msg = (f"{mode}: converged in {it} iterations; max {label} residual {fr.max():.2e} <= {target:.1e}, "
               f"max displacement {disp.max() / L:.3g} mean edges, {corner_note}{extra_note}")
    else:
        parts = [f"{mode}: NOT converged after {it} iterations ("
                 + (stop_reason if not ok else f"every {label} residual <= {target:.1e}, but the result has folded faces")
                 + ")"]
        if len(folded):
            parts.append(fold_note)
        if len(worst_f):
            parts.append(f"{len(bad_f)} faces above {label} target {target:.1e}, worst face {int(worst_f[0])} "
                         f"({fr[worst_f[0]]:.2e}); worst faces {worst_f[:5].tolist()}")
        if len(worst_v):
            parts.append(f"{len(bad_v)} vertices above angle target {angle_target:.1e}, worst vertex "
                         f"{int(worst_v[0])} ({vr[worst_v[0]]:.2e} rad)")
        parts.append(corner_note + extra_note)
        msg = "; ".join(parts)
        ok = False
    res = OptimizeResult(mesh=out, residuals=fr, vertex_residuals=vr, displacements=disp, converged=ok,
                         iterations=it, worst_faces=worst_f, worst_vertices=worst_v, message=msg, mode=mode,
                         target=target, angle_target=angle_target, mean_edge=L, history=history,
                         folded_faces=folded, max_corner_deviation_deg=float(cdev[worst_corner]),
                         worst_corner_face=worst_corner,
                         extra_residuals=xres)
    if raise_on_failure:
        res.raise_if_failed()
    return res


def circularize(mesh: QuadMesh, **kwargs) -> OptimizeResult:
    """:func:`optimize` with ``mode="circular"``: every face on a circle."""
    return optimize(mesh, "circular", **kwargs)


def planarize(mesh: QuadMesh, **kwargs) -> OptimizeResult:
    """:func:`optimize` with ``mode="planar"``: every face planar."""
    return optimize(mesh, "planar", **kwargs)


def conicalize(mesh: QuadMesh, **kwargs) -> OptimizeResult:
    """:func:`optimize` with ``mode="conical"``: planar faces, conical interior vertices."""
    return optimize(mesh, "conical", **kwargs)
