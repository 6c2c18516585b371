"""Nets of several regions: one frame and one :class:`~cyclidic_cad.CyclidicNet` per region, and
per seam edge whether the two sides share their arc (the gap where they do not).

The geometry.  Across a seam edge ``(a, b)`` each side's boundary arc is the circle through ``a``
and ``b`` leaving ``a`` along that side's principal tangent ``T`` (a column of its frame at
``a``).  The arcs coincide iff ``T_0 = T_1``: two scalar conditions, so of the 3 degrees of
freedom of the second region's frame one remains, the rotation about ``T``, which is exactly a
crease angle.  A quarter turn of a frame about its normal permutes its principal axes, so the
*combinatorial* quarter turn that the frame carried round an irregular vertex comes back with is
no obstacle across a seam: a seam through the vertex makes it a corner of each region.

Along a seam that runs straight through regular vertices (a *run*) the condition holds on every
edge once it holds on one: inside each region the arcs of one curvature line meet tangentially at
a vertex (the crossing rule keeps the shared arc and reverses the cross tangent), so the end
tangent of one seam arc is the start tangent of the next, from either side.  Conditions are
therefore needed only once per run, and not at all on the runs the frame is carried across
(:mod:`cyclidic_cad.regions.matching`).  With ``match_seams=True`` these rows join the circular
optimisation: the circularized mesh supports regions whose seam arcs coincide.

Everything here is pure numpy/scipy; :mod:`cyclidic_cad.occ.regions` makes the OCCT shell.

>>> from cyclidic_cad import primitives
>>> mesh = primitives.torus(R=3, r=1, nu=6, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.6))
>>> FRAME_RULES
('carried', 'natural', 'seed', 'fair')
>>> res = build_regions(mesh, [[15, 16, 17, 18, 19]], frames="natural")
>>> res.split.n_regions, len(res.nets), bool(res.shared.all())
(2, 2, True)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError
from ..fairness import fair, natural_frame
from ..frames import Frame
from ..net import CyclidicNet
from ..openings.build import seed_frame
from ..optimize import circularize
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .gaps import arc_gap, combined_patches, seam_normal_jumps, seam_tangents
from .matching import CutTransport, SeamMatchingConstraint, corner0_matrix, region_tree
from .seams import RegionSplit, SeamError, corner_conflicts, split_regions

__all__ = ["RegionsResult", "build_regions", "FRAME_RULES"]

FRAME_RULES = ("carried", "natural", "seed", "fair")


@dataclass
class RegionsResult:
    """Outcome of :func:`build_regions`.

    Attributes
    ----------
    split: RegionSplit
        Regions, seam edges and runs (on the mesh as built).
    nets: list of CyclidicNet | None
        One net per region (``None`` for all when the seam-matching optimisation did not converge:
        ``message`` says why).
    frames: list of Frame
        The frame of each region (face and vertex of the region's own sub-mesh).
    optimize: OptimizeResult | None
        The circular optimisation with the seam rows (``match_seams=True``).
    tangents: (s, 2, 3) float
        Per seam edge, each side's unit tangent of its arc at the edge's lower vertex.
    residual: (s,) float
        ``|T_0 - T_1|``: 0 iff the two sides' arcs coincide.
    gap: (s,) float
        Largest distance between the two sides' arcs (mesh units).
    shared: (s,) bool
        ``gap <= tol.circularity * chord`` (the same relative rule as circular faces).
    angle: (s,) float
        Radians: angle between the two regions' normals along a shared seam arc (mean of 5
        samples; the seam is a crease of this angle), ``nan`` where not shared.
    point_mismatch: (s,) float
        Where shared: the largest distance between the two patches' boundary points at the same
        arc point, measured on the patches (an independent check of ``gap``); ``nan`` elsewhere.
    message: str
    """

    split: RegionSplit
    nets: list
    frames: list
    optimize: object = None
    tangents: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gap: np.ndarray = field(default_factory=lambda: np.zeros(0))
    shared: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    angle: np.ndarray = field(default_factory=lambda: np.zeros(0))
    angle_spread: np.ndarray = field(default_factory=lambda: np.zeros(0))
    point_mismatch: np.ndarray = field(default_factory=lambda: np.zeros(0))
    message: str = ""

    @property
    def converged(self) -> bool:
        return bool(self.nets) and all(n is not None for n in self.nets)

    @property
    def not_shared(self) -> np.ndarray:
        """Seam edge indices (into ``split.edges``) whose two sides do not meet."""
        return np.nonzero(~self.shared)[0]

    def as_net(self, tol: Tolerance | None = None) -> CyclidicNet:
        """The regions as one :class:`~cyclidic_cad.CyclidicNet` on the whole mesh, the seams as
        creases (:func:`cyclidic_cad.regions.combined.combined_net`); a clear error naming the
        seam edges that are not shared, with their gaps, when the regions do not meet."""
        from .combined import combined_net
        return combined_net(self, tol)

    def seam_edge_pairs(self) -> list:
        """``[(a, b), ...]``: the vertices of every seam edge (lower first)."""
        return [self.split.vertex_pair(k) for k in range(len(self.split.edges))]

    def report(self) -> dict:
        """A JSON-ready summary: regions (faces each), seams, per seam edge its vertices, regions,
        gap, tangent residual, shared flag and crease angle (degrees), and the worst values."""
        sp = self.split
        edges = []
        for k, (a, b) in enumerate(self.seam_edge_pairs()):
            edges.append({"seam": int(sp.seam[k]), "edge": [a, b], "regions": sp.region_pair[k].tolist(),
                          "gap": float(self.gap[k]) if len(self.gap) else None,
                          "residual": float(self.residual[k]) if len(self.residual) else None,
                          "shared": bool(self.shared[k]) if len(self.shared) else False,
                          "angle_deg": (float(np.degrees(self.angle[k])) if len(self.angle) and self.shared[k]
                                        else None)})
        out = {"regions": sp.n_regions, "faces_per_region": [int(len(r.faces)) for r in sp.regions],
               "seams": len(sp.seams), "seam_edges": len(sp.edges), "runs": int(len(sp.run_first)),
               "converged": self.converged, "message": self.message}
        if len(self.gap):
            ns = self.not_shared
            out.update({"shared_edges": int(self.shared.sum()), "gap_edges": int(len(ns)),
                        "max_gap": float(self.gap.max()), "max_residual": float(self.residual.max()),
                        "gaps": [{"edge": list(sp.vertex_pair(k)), "gap": float(self.gap[k])} for k in ns.tolist()]})
        if self.optimize is not None:
            out["optimize"] = {"converged": bool(self.optimize.converged),
                               "max_circularity": float(self.optimize.max_residual),
                               "max_displacement": float(self.optimize.max_displacement),
                               "seam_rows": [float(x) for x in self.optimize.extra_residuals]}
        out["seam_edge_list"] = edges
        return out


def _region_frame(region, rule, tol):
    if rule == "natural":
        return natural_frame(region.mesh, 0)
    if rule == "seed":
        return seed_frame(region.mesh, 0)
    if rule == "fair":
        return fair(CyclidicNet(region.mesh, natural_frame(region.mesh, 0), tol=tol)).net.frame
    raise CyclidicInputError(f"unknown frame rule {rule!r}; one of {FRAME_RULES} or a list of Frame",
                             parameter="frames")


def _local_frame(split, frame: Frame, r: int | None = None) -> tuple[int, Frame]:
    """A user ``Frame`` on an input face → ``(region, Frame on the region's sub-mesh)``."""
    if not 0 <= int(frame.face) < split.mesh.n_faces:
        raise CyclidicInputError(f"frame face {frame.face} is not a face of the mesh", parameter="frames")
    g = int(split.labels[int(frame.face)])
    if r is not None and g != r:
        raise CyclidicInputError(f"frames[{r}] is on face {frame.face}, which is in region {g}, not {r}",
                                 face=int(frame.face), parameter=f"frames[{r}]")
    return g, Frame(split.regions[g].local(frame.face), frame.vertex, frame.normal, frame.tangent)


def _carried(split, tree, root_frame: Frame, tol, seam_angles=None) -> list:
    """Region frames carried from ``root_frame`` (on the root region's sub-mesh) across the tree."""
    root = split.regions[tree.root]
    rf = int(root.faces[root_frame.face])
    k = root_frame.corner(root.mesh)
    F0 = corner0_matrix(split.mesh, rf, k, root_frame.matrix(root.mesh, tol))
    cut = CutTransport(split.mesh, split, tree, rf, seam_angles)
    out = [None] * split.n_regions
    out[tree.root] = root_frame
    for r, reg in enumerate(split.regions):
        if r == tree.root:
            continue
        kk = int(tree.crossing[r])
        side = 0 if split.region_pair[kk, 0] == r else 1
        f = int(split.faces[kk, side])
        c = cut.crossings(f)
        F = c.A(split.mesh.vertices) @ F0 @ c.B
        out[r] = Frame(reg.local(f), int(split.mesh.faces[f, 0]), F[:, 2], F[:, 0])
    return out


def _corner_hint(split, tree, angles) -> str:
    """Why seam matching may be impossible: vertices where three or more seams meet and every region
    has an odd number of faces (its seam arcs leave at right angles), crossed with creases that are
    not +-90 degrees (the arcs there depend on the frames only, no vertex motion changes them)."""
    mesh = split.mesh
    count = np.bincount(mesh.edges[split.edges].reshape(-1), minlength=mesh.n_vertices)
    boundary = np.zeros(mesh.n_vertices, dtype=bool)
    boundary[mesh.boundary_vertices] = True
    ks = tree.crossing[tree.crossing >= 0]
    if np.allclose(np.abs(angles[split.seam[ks]]), np.pi / 2):
        return ""
    corners = []
    for v in np.nonzero((count >= 3) & ~boundary)[0].tolist():
        fs = np.nonzero(np.any(mesh.faces == v, axis=1))[0]
        if np.all(np.unique(split.labels[fs], return_counts=True)[1] % 2 == 1):
            corners.append(v)
    if not corners:
        return ""
    return (f"; at vertex {corners[0]}" + (f" (and {len(corners) - 1} more)" if len(corners) > 1 else "")
            + " every region has an odd number of faces, so the seam arcs there are mutually orthogonal and the "
            "frame must cross the seams with +-90 degree creases (seam_angles, --seam-angles 90)")


def _seam_angles(split, seam_angles) -> np.ndarray:
    """``(number of seams,)`` crease angles from ``None``, one number or one per seam."""
    ns = len(split.seams)
    if seam_angles is None:
        return np.zeros(ns)
    a = np.asarray(seam_angles, dtype=float).reshape(-1)
    if a.size == 1:
        a = np.full(ns, float(a[0]))
    if a.shape != (ns,) or not np.all(np.isfinite(a)) or np.any(np.abs(a) >= np.pi):
        raise CyclidicInputError(f"seam_angles must be one angle or {ns} angles in (-pi, pi) radians, got "
                                 f"{seam_angles!r}", parameter="seam_angles")
    return a


def build_regions(mesh, seams=None, frames="carried", *, match_seams: bool = False, seam_angles=None,
                  tol: Tolerance = DEFAULT_TOLERANCE, seam_target: float | None = None, max_iter: int = 300,
                  **optimize_kwargs) -> RegionsResult:
    """Split ``mesh`` along ``seams`` into regions, give each its frame and net, and measure the
    seams.

    Parameters
    ----------
    mesh: QuadMesh | RegionSplit
        The mesh (circular unless ``match_seams``), or a split already made.
    seams: sequence of vertex index paths
        See :func:`~cyclidic_cad.regions.seams.split_regions`.
    frames:
        ``"carried"`` (default): the root region's natural frame (``natural_frame``), carried across
        one edge of each tree run into the next region (the frames *continue*); ``"natural"``,
        ``"seed"`` (normal from the first face's corner, chord tangent) or ``"fair"``
        (:func:`~cyclidic_cad.fairness.fair` per region): each region on its own; a
        :class:`Frame` on an input face: that region is the root and the others are carried; or a
        list with one ``Frame`` (on an input face of that region) or ``None`` (natural) per region.
    seam_angles:
        Radians, one for all seams or one per seam: carried frames cross each tree run with this
        crease angle (``K(phi)``: the next region's normal turns by ``phi`` about the shared arc,
        positive = ridge); default 0 (the frame continues smoothly).
    match_seams:
        Circularize ``mesh`` with the seam-matching rows of every run that the frame is not carried
        across (target ``seam_target``, default ``0.01 * tol.frame``), so that every seam arc is
        shared.  Needs carried frames (``"carried"`` or one ``Frame``); the root frame is then the
        default seed (normal from the root face's corner) unless given.
    optimize_kwargs:
        Passed to :func:`cyclidic_cad.optimize.circularize`.
    """
    split = mesh if isinstance(mesh, RegionSplit) else split_regions(mesh, seams)
    if isinstance(frames, str) and frames not in FRAME_RULES:
        raise CyclidicInputError(f"frames must be one of {FRAME_RULES}, a Frame or a list of frames, got {frames!r}",
                                 parameter="frames")
    root, root_frame = 0, None
    if isinstance(frames, Frame):
        root, root_frame = _local_frame(split, frames)
    per_region = None
    if isinstance(frames, (list, tuple)):
        if len(frames) != split.n_regions:
            raise CyclidicInputError(f"{len(frames)} frames for {split.n_regions} regions", parameter="frames")
        if match_seams:
            raise CyclidicInputError("match_seams needs carried frames ('carried' or one Frame), not one frame per "
                                     "region", parameter="frames")
        per_region = [None if fr is None else _local_frame(split, fr, r)[1] for r, fr in enumerate(frames)]
    elif match_seams and frames not in ("carried",) and not isinstance(frames, Frame):
        raise CyclidicInputError(f"match_seams needs carried frames ('carried' or one Frame), got {frames!r}",
                                 parameter="frames")
    tree = region_tree(split, root)
    angles = _seam_angles(split, seam_angles)
    opt = None
    if match_seams:
        bad = corner_conflicts(split)
        if bad:
            v, k0, k1 = bad[0]
            raise SeamError(f"at vertex {v} one seam passes with {k0} faces on one side and {k1} on the other: a "
                            "region's arcs turn by a quarter turn per face, so its two seam arcs leave the vertex at "
                            "right angles (odd count) or opposite (2 faces), and no frames make both sides meet; run a "
                            "third seam through it" + (f" ({len(bad)} such vertices)" if len(bad) > 1 else ""),
                            vertex=v)
        reg = split.regions[root]
        if root_frame is None:
            root_frame = seed_frame(reg.mesh, 0)
        rf = int(reg.faces[root_frame.face])
        F0 = corner0_matrix(split.mesh, rf, root_frame.corner(reg.mesh), root_frame.matrix(reg.mesh, tol))
        # the root frame as a fixed matrix (its chord-rule tangent would follow the moving vertices)
        root_frame = Frame(root_frame.face, int(split.mesh.faces[rf, 0]), F0[:, 2], F0[:, 0])
        cut = CutTransport(split.mesh, split, tree, rf, angles)
        target = 0.01 * tol.frame if seam_target is None else float(seam_target)
        extra = [SeamMatchingConstraint(split, int(split.run_first[r]), cut, F0, target=target)
                 for r in tree.other_runs.tolist()]
        opt = circularize(split.mesh, tol=tol, extra=extra, max_iter=max_iter, **optimize_kwargs)
        if not opt.converged:
            return RegionsResult(split, [None] * split.n_regions, [], opt,
                                 message=f"regions: the circular optimisation with seam matching did not converge: "
                                         f"{opt.message}" + _corner_hint(split, tree, angles))
        split = split_regions(opt.mesh, split.seams)
    if per_region is not None:
        rframes = [fr if fr is not None else _region_frame(reg, "natural", tol)
                   for fr, reg in zip(per_region, split.regions)]
    elif frames == "carried" or isinstance(frames, Frame):
        if root_frame is None:
            root_frame = natural_frame(split.regions[root].mesh, 0)
        rframes = _carried(split, tree, root_frame, tol, angles)
    else:
        rframes = [_region_frame(reg, frames, tol) for reg in split.regions]
    nets = []
    for r, (reg, fr) in enumerate(zip(split.regions, rframes)):
        try:
            net = CyclidicNet(reg.mesh, fr, tol=tol)
            net.patches
        except CyclidicInputError as err:
            err.args = (f"region {r}: {err.args[0] if err.args else err}",) + tuple(err.args[1:])
            if opt is not None:
                return RegionsResult(split, [None] * split.n_regions, rframes, opt,
                                     message=f"regions: the optimised mesh gives no net in region {r}: {err}")
            raise
        nets.append(net)
    return _measure(split, nets, rframes, opt, tol)


def _measure(split, nets, rframes, opt, tol) -> RegionsResult:
    T0, T1 = seam_tangents(split, nets)
    V = split.mesh.vertices
    ab = split.mesh.edges[split.edges]
    p0, p2 = V[ab[:, 0]], V[ab[:, 1]]
    residual = np.linalg.norm(T0 - T1, axis=1)
    gap = np.array([arc_gap(p0[k], T0[k], T1[k], p2[k]) for k in range(len(ab))])
    chord = np.linalg.norm(p2 - p0, axis=1)
    shared = gap <= tol.circularity * chord
    ps = combined_patches(split, nets, tol)
    sh = np.nonzero(shared)[0]
    ang, mis = seam_normal_jumps(split, ps, sh)
    angle = np.full(len(ab), np.nan)
    spread = np.full(len(ab), np.nan)
    mism = np.full(len(ab), np.nan)
    angle[sh], spread[sh], mism[sh] = ang.mean(axis=1), np.ptp(ang, axis=1), mis
    parts = [f"{split.n_regions} regions ({', '.join(str(len(r.faces)) for r in split.regions)} faces), "
             f"{len(split.seams)} seams, {len(ab)} seam edges in {len(split.run_first)} runs"]
    if opt is not None:
        parts.append(f"seam matching: {len(opt.extra_residuals)} runs matched, max circularity {opt.max_residual:.2e}, "
                     f"max displacement {opt.max_displacement:.3g}")
    parts.append(f"{int(shared.sum())} seam edges shared (max tangent residual {residual.max():.2e})" if len(ab)
                 else "no seam edges")
    ns = np.nonzero(~shared)[0]
    if len(ns):
        w = ns[np.argsort(-gap[ns])]
        parts.append(f"{len(ns)} seam edges NOT shared, the two sides do not meet: largest gap {gap[w[0]]:.3g} at edge "
                     + "-".join(map(str, split.vertex_pair(int(w[0]))))
                     + "; gaps at edges " + ", ".join("-".join(map(str, split.vertex_pair(int(k)))) + f" ({gap[k]:.2g})"
                                                      for k in w[:8])
                     + (" ..." if len(w) > 8 else ""))
    if len(sh):
        lo, hi = np.degrees(np.nanmin(angle)), np.degrees(np.nanmax(angle))
        parts.append(f"crease angles on shared seams {lo:.4g}..{hi:.4g} deg")
    return RegionsResult(split, nets, rframes, opt, np.stack([T0, T1], axis=1), residual, gap, shared, angle, spread,
                         mism, "regions: " + "; ".join(parts))
