"""The principal mesh of a surface: a quad mesh whose polylines are its curvature lines.

>>> import numpy as np
>>> from cyclidic_cad.remesh import FunctionSurface, principal_mesh
>>> hypar = FunctionSurface(lambda u, v: np.stack([u, v, 0.3 * u * v], -1), ((-1, 1), (-1, 1)))
>>> pm = principal_mesh(hypar, target=0.25)
>>> pm.mesh.n_faces >= 30, pm.max_corner_error_deg < 1.0
(True, True)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.quads import corner_angles
from ..errors import CyclidicInputError
from ..mesh import QuadMesh
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .grid import TooManyCrossings, crossings, grid_faces
from .lines import STOP_UMBILIC, curvature_scale, trace_lines
from .principal import principal

__all__ = ["PrincipalMesh", "principal_mesh", "RemeshError"]


class RemeshError(CyclidicInputError):
    """A surface that cannot be remeshed along its curvature lines as asked."""


@dataclass
class PrincipalMesh:
    """A quad mesh along the curvature lines of ``surface``.

    Attributes
    ----------
    mesh: QuadMesh
        The quads (vertices on the surface, faces oriented with the surface normal).
    uv: (n, 2) float
        Parameter point of every vertex.
    normals: (n, 3) float
        Surface normal at every vertex.
    directions: (n, 2, 3) float
        The two principal directions at every vertex: ``[:, 0]`` along the mesh's ``i``
        polylines (corner 0 -> 1 of the faces), ``[:, 1]`` along the ``j`` polylines.
    cells: (m, 2) int
        Grid cell ``(i, j)`` of every face.
    target: float
        The edge length asked for.
    coverage: float
        Area of the quads over the area of the surface's region.
    umbilics: (k, 2) float
        Parameter points where a traced line ran into an umbilic region.
    lines: (int, int)
        How many curvature lines of each family were traced.
    """

    mesh: QuadMesh
    uv: np.ndarray
    normals: np.ndarray
    directions: np.ndarray
    cells: np.ndarray
    surface: object
    target: float
    coverage: float
    umbilics: np.ndarray
    lines: tuple
    notes: dict = field(default_factory=dict)

    @property
    def corner_errors_deg(self) -> np.ndarray:
        """``(m, 4)``: ``|corner angle - 90 deg|`` of every face."""
        return np.degrees(np.abs(corner_angles(self.mesh.quads) - np.pi / 2))

    @property
    def max_corner_error_deg(self) -> float:
        return float(self.corner_errors_deg.max()) if self.mesh.n_faces else 0.0

    @property
    def edge_length_range(self) -> tuple:
        e = self.mesh.edge_lengths()
        return float(e.min()), float(e.max())


def _centre(surface, scale_k, tol, probe_step, n=33, candidates: int = 9):
    """The seed point of the two central lines: among ``candidates`` points of the region where
    the principal directions are well defined (nearest the middle first), the one whose two
    curvature lines are longest together (an umbilic on a central line would cut it short and
    with it every line seeded along it)."""
    u, v, ins = surface.sample(n)
    u, v = u[ins], v[ins]
    if not len(u):
        raise RemeshError(f"surface {surface.name!r}: its outline encloses no part of the parameter domain",
                          parameter="outline")
    p = principal(surface, u, v)
    ok = p.anisotropy >= 4 * tol.umbilic * scale_k
    if not ok.any():
        raise RemeshError(f"surface {surface.name!r} is umbilic everywhere (a sphere or plane piece): every direction "
                          "is principal, so it has no curvature-line net to trace; the principal cross field meshes it "
                          "along its outline (remesh(..., method='field'), --lines field or auto)", parameter="surface")
    c = np.array([u.mean(), v.mean()])
    d = np.hypot(u - c[0], v - c[1])
    d[~ok] = np.inf
    order = np.argsort(d)[:min(candidates, int(ok.sum()))]
    # spread the candidates: the nearest, then every few grid points further out
    pick = order[:: max(1, len(order) // candidates)][:candidates]
    seeds = np.stack([u[pick], v[pick]], -1)
    diag = surface.scale
    lines = trace_lines(surface, np.vstack([seeds, seeds]), np.r_[np.zeros(len(pick)), np.ones(len(pick))],
                        probe_step, 2 * diag, tol, scale_k)
    score = np.array([lines[i].length * lines[i + len(pick)].length for i in range(len(pick))])
    # prefer the middle unless another candidate's lines are clearly longer
    best = int(np.argmax(score))
    k = 0 if score[0] >= 0.8 * score[best] else best
    return seeds[k]


def _seeds(line, spacing):
    s = np.arange(np.ceil(line.s[0] / spacing), np.floor(line.s[-1] / spacing) + 1) * spacing
    return line.at(s), s


def _assemble(lines0, lines1):
    """Vertex grid ``(p, q, 2)`` and validity ``(p, q)`` from the crossings of ordered lines."""
    try:
        ia, ib, uv, sa, sb = crossings(lines0, lines1)
    except TooManyCrossings as exc:   # refused, not out of memory: the field's mesh is tried instead
        raise RemeshError(str(exc), parameter="target") from None
    p, q = len(lines0), len(lines1)
    grid = np.full((p, q, 2), np.nan)
    valid = np.zeros((p, q), dtype=bool)
    score = np.full((p, q), np.inf)
    sA = np.full((p, q), np.nan)
    sB = np.full((p, q), np.nan)
    ambiguous = 0
    for a, b, x, s1, s2 in zip(ia, ib, uv, sa, sb):
        sc = abs(s1) + abs(s2)
        if valid[a, b] and abs(s1 - sA[a, b]) > 1e-6 * max(1.0, abs(s1)):
            ambiguous += 1      # a second, distinct crossing of the same two lines
        if sc < score[a, b]:
            score[a, b] = sc
            grid[a, b] = x
            valid[a, b] = True
            sA[a, b], sB[a, b] = s1, s2
    # along every line the crossings must come in the order of the other family's lines
    for M, axis in ((sA, 1), (sB, 0)):
        V = M if axis == 1 else M.T
        val = valid if axis == 1 else valid.T
        for r in range(V.shape[0]):
            idx = np.nonzero(val[r])[0]
            if len(idx) < 2:
                continue
            s = V[r, idx]
            sgn = np.sign(np.median(np.diff(s)))
            bad = np.r_[False, np.diff(s) * sgn <= 0]
            while bad.any():
                k = idx[np.argmax(bad)]
                if axis == 1:
                    valid[r, k] = False
                else:
                    valid[k, r] = False
                idx = idx[idx != k]
                s = V[r, idx]
                bad = np.r_[False, np.diff(s) * sgn <= 0]
    return grid, valid, ambiguous


def principal_mesh(surface, target: float | None = None, counts=None, *, tol: Tolerance = DEFAULT_TOLERANCE,
                   step: float | None = None, spread: float = 1.6, max_lines: int = 2000,
                   boundary: str = "inside") -> PrincipalMesh:
    """Remesh ``surface`` along its curvature lines.

    Parameters
    ----------
    surface:
        A :class:`~cyclidic_cad.remesh.surface.Surface` (its region: rectangle or outline).
    target:
        Edge length asked for, in the surface's units.
    counts:
        ``(nu, nv)`` instead of ``target``: about that many faces along the two central lines.
    step:
        Runge–Kutta step in arc length (default ``target / 8``).
    spread:
        Where two neighbouring lines of a family drift further apart than ``spread * target``
        a line is traced between them.
    max_lines:
        Limit on the number of lines per family (guards against runaway refinement).
    boundary:
        ``"inside"``: only quads inside the surface's outline (the outline is kept where it is a
        curvature line, elsewhere the mesh ends in a staircase inside it); ``"cover"``: every quad
        that reaches into the region, lines traced on over the outline where the parameter
        rectangle goes on (a trimmed face, a fitted mesh), so that the net covers the input and
        overhangs its outline by up to one quad (``notes["overhang"]``: the overhanging share of
        the quads' area).
    """
    if boundary not in ("inside", "cover"):
        raise RemeshError(f"boundary must be 'inside' or 'cover', got {boundary!r}", parameter="boundary")
    region_surface = surface
    if boundary == "cover" and surface.outline is not None:
        surface = surface.without_outline()
    scale_k = curvature_scale(region_surface)
    diag = surface.scale
    probe_step = (target if target is not None else diag / 40) / 2
    c = _centre(surface, scale_k, tol, probe_step)
    if target is None:
        if counts is None:
            raise RemeshError("give target (an edge length) or counts (nu, nv)", parameter="target")
        nu, nv = (int(counts), int(counts)) if np.isscalar(counts) else (int(counts[0]), int(counts[1]))
        if nu < 1 or nv < 1:
            raise RemeshError(f"counts must be positive, got {counts!r}", parameter="counts")
        central = trace_lines(surface, np.vstack([c, c]), [0, 1], probe_step, 2 * diag, tol, scale_k)
        spacing = (central[0].length / nu, central[1].length / nv)
    else:
        if not (np.isfinite(target) and target > 0):
            raise RemeshError(f"target must be a positive length, got {target!r}", parameter="target")
        spacing = (float(target), float(target))
    h = (min(spacing) / 4) if step is None else float(step)
    if diag / min(spacing) > max_lines:
        raise RemeshError(f"target {min(spacing):.4g} is too small for a surface of size {diag:.4g} (more than "
                          f"{max_lines} lines per family)", parameter="target")
    # lines of family 0 are seeded along the central line of family 1 and vice versa
    c0, c1 = trace_lines(surface, np.vstack([c, c]), [0, 1], h, 2 * diag, tol, scale_k)
    seeds0, _ = _seeds(c1, spacing[0])
    seeds1, _ = _seeds(c0, spacing[1])
    both = trace_lines(surface, np.vstack([seeds0, seeds1]), np.r_[np.zeros(len(seeds0)), np.ones(len(seeds1))],
                       h, 2 * diag, tol, scale_k)
    lines = [both[:len(seeds0)], both[len(seeds0):]]
    grid, valid, ambiguous = _assemble(*lines)
    inserted = 0
    for _ in range(64):
        pts = np.where(valid[..., None], grid, np.nan)
        x = np.full(pts.shape[:2] + (3,), np.nan)
        x[valid] = surface.points(pts[valid][:, 0], pts[valid][:, 1])
        new = []
        for fam in (0, 1):
            X = x if fam == 0 else np.transpose(x, (1, 0, 2))
            P = pts if fam == 0 else np.transpose(pts, (1, 0, 2))
            gap = np.linalg.norm(X[1:] - X[:-1], axis=2)        # (p-1, q)
            gap = np.where(np.isfinite(gap), gap, 0.0)
            if not gap.size:
                continue
            worst = gap.max(axis=1)
            count = 0
            for i in np.argsort(-worst):
                if worst[i] <= spread * spacing[fam] or len(lines[fam]) + count >= max_lines:
                    break
                j = int(np.argmax(gap[i]))
                new.append((fam, int(i), 0.5 * (P[i, j] + P[i + 1, j])))
                count += 1
        if not new:
            break
        traced = trace_lines(surface, np.array([t[2] for t in new]), np.array([t[0] for t in new]), h, 2 * diag,
                             tol, scale_k)
        # insert from the back so that earlier indices stay valid
        for (fam, i, _), ln in sorted(zip(new, traced), key=lambda t: (t[0][0], -t[0][1])):
            lines[fam].insert(i + 1, ln)
            inserted += 1
        grid, valid, ambiguous = _assemble(*lines)
    cell_ok = None
    if region_surface is not surface:
        g = grid.reshape(-1, 2)
        ins = np.zeros(len(g), dtype=bool)
        ok = valid.reshape(-1)
        ins[ok] = region_surface.inside(g[ok, 0], g[ok, 1])
        ins = ins.reshape(valid.shape)
        cell_ok = ins[:-1, :-1] | ins[1:, :-1] | ins[1:, 1:] | ins[:-1, 1:]
    faces, cells = grid_faces(valid, cell_ok)
    if not len(faces):
        n_umb = sum(STOP_UMBILIC in ln.stops for fam in lines for ln in fam)
        longest = max(ln.length for fam in lines for ln in fam) / diag
        if valid.sum() >= 4 and (n_umb or longest > 1.5):
            raise RemeshError(
                f"surface {surface.name!r}: its curvature lines do not make a grid ({int(valid.sum())} crossings, no "
                f"quad; {n_umb} lines stop at umbilics, the longest runs {longest:.1f} times the surface's size): the "
                "surface is close to umbilic (nearly spherical or flat) over much of its region, where principal "
                "directions wander and traced lines make no regular net: the principal cross field meshes across "
                "its umbilics (remesh(..., method='field'), --lines field or auto)", parameter="surface")
        raise RemeshError(f"surface {surface.name!r}: the curvature lines traced at target {min(spacing):.4g} make no "
                          f"quad inside the region (size {diag:.4g}); choose a smaller target", parameter="target")
    p, q = valid.shape
    used = np.unique(faces)
    remap = -np.ones(p * q, dtype=np.int64)
    remap[used] = np.arange(len(used))
    uv = grid.reshape(-1, 2)[used]
    faces = remap[faces]
    pf = principal(surface, uv[:, 0], uv[:, 1])
    X = pf.points
    # orientation: the faces' normals agree with the surface normal
    q4 = X[faces]
    fn = np.cross(q4[:, 1] - q4[:, 0], q4[:, 3] - q4[:, 0])
    flip = np.einsum("ij,ij->i", fn, pf.normal[faces[:, 0]]).sum() < 0
    if flip:
        faces = faces[:, ::-1][:, [3, 0, 1, 2]]     # (i,j),(i,j+1),(i+1,j+1),(i+1,j): j lines first
    mesh = QuadMesh(X, faces)
    # principal directions per vertex, labelled by the mesh polyline they follow
    e01 = X[faces[:, 1]] - X[faces[:, 0]]
    fam_of_01 = np.where(np.abs(np.einsum("ij,ij->i", e01, pf.d1[faces[:, 0]])) >=
                         np.abs(np.einsum("ij,ij->i", e01, pf.d2[faces[:, 0]])), 0, 1)
    first = int(np.round(fam_of_01.mean()))
    dirs = np.stack([pf.d1, pf.d2] if first == 0 else [pf.d2, pf.d1], axis=1)
    coverage, overhang = _coverage(region_surface, uv, faces, _quad_area(mesh.quads))
    umb = [ln.uv[0] if ln.stops[0] == STOP_UMBILIC else ln.uv[-1]
           for fam in lines for ln in fam if STOP_UMBILIC in ln.stops]
    return PrincipalMesh(mesh, uv, pf.normal, dirs, cells, surface, float(min(spacing)),
                         coverage, np.array(umb).reshape(-1, 2), (len(lines[0]), len(lines[1])),
                         {"inserted_lines": inserted, "ambiguous_crossings": ambiguous, "step": h,
                          "boundary": boundary, "overhang": overhang})


def coverage_samples(surface, uv, faces, n: int = 150):
    """The region's midpoint sample on ``n x n`` parameter cells and which of its points lie in a
    face's parameter quad: ``(points (k, 2), derivatives (k, 6, 3), weights (k,) = |x_u x x_v|,
    covered (k,) bool)`` (``faces: (m, 4)`` into ``uv: (n, 2)``)."""
    from scipy.spatial import cKDTree
    (u0, u1), (v0, v1) = surface.domain
    du, dv = (u1 - u0) / n, (v1 - v0) / n
    uc, vc = np.meshgrid(u0 + du * (np.arange(n) + 0.5), v0 + dv * (np.arange(n) + 0.5), indexing="ij")
    uc, vc = uc.ravel(), vc.ravel()
    ins = surface.inside(uc, vc)
    p = np.stack([uc[ins], vc[ins]], -1)
    if not len(p):
        return p, np.zeros((0, 6, 3)), np.zeros(0), np.zeros(0, dtype=bool)
    d = surface.derivatives(p[:, 0], p[:, 1])
    w = np.linalg.norm(np.cross(d[:, 1], d[:, 2]), axis=1)
    covered = np.zeros(len(p), dtype=bool)
    if not len(faces):
        return p, d, w, covered
    quads = uv[faces]                                          # (m, 4, 2)
    centre = quads.mean(axis=1)
    _, near = cKDTree(centre).query(p, k=min(8, len(faces)))
    near = near.reshape(len(p), -1)
    for j in range(near.shape[1]):
        a = quads[near[:, j]]
        e = np.roll(a, -1, axis=1) - a
        r = p[:, None, :] - a
        cr = e[..., 0] * r[..., 1] - e[..., 1] * r[..., 0]
        covered |= np.all(cr >= 0, axis=1) | np.all(cr <= 0, axis=1)
    return p, d, w, covered


def _coverage(surface, uv, faces, areas, n: int = 150):
    """``(covered, overhang)``: the share of the region's area (midpoint rule on ``n x n``
    parameter cells, weighted by ``|x_u x x_v|``) that lies in a face's parameter quad, and the
    share of the faces' area ``areas: (m,)`` whose parameter centre is outside the region."""
    p, _, w, covered = coverage_samples(surface, uv, faces, n)
    if not len(p) or not len(faces):
        return 0.0, 0.0
    centre = uv[faces].mean(axis=1)
    out = ~surface.inside(centre[:, 0], centre[:, 1])
    return float(w[covered].sum() / w.sum()), float(areas[out].sum() / max(areas.sum(), 1e-300))


def _quad_area(quads):
    """``(m,)`` area of (nearly planar) quads: half the norm of the diagonals' cross product."""
    return 0.5 * np.linalg.norm(np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1]), axis=1)
