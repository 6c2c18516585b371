"""From a surface (or a mesh of one) to a cyclidic net along its curvature lines.

:func:`remesh` runs the whole chain and times each stage:

1. *surface*: a :class:`~cyclidic_cad.remesh.surface.Surface` as given, or a smooth B-spline
   fitted to a polygon mesh (:func:`cyclidic_cad.remesh.fit.fit_surface`);
2. *principal mesh*: the quads of the principal cross field's parametrisation, over the whole
   region (:func:`cyclidic_cad.remesh.fieldmesh.field_mesh`), or curvature lines traced and
   crossed (:func:`principal_mesh`); by default the first, and the second too where the first
   fails, or has no singularity and covers less than :data:`COVERED`, whichever covers more (the
   traced lines where they cover within :data:`EXACT_MARGIN` of a singularity-free field's: they
   are exact) (:func:`principal_quads`);
3. *circularize*: every quad moved onto a circle with the vertices held near their places on the
   surface (a principal mesh is circular up to its discretisation, so the moves are small); a
   result with folded quads is never accepted;
4. *frame*: the seed frame whose transported frames best match the surface's normals and
   principal directions (:func:`cyclidic_cad.remesh.frame.fit_frame`, exact);
5. *net* and *deviation*: the cyclidic net and its distance from the input, both ways.

A cylinder's curvature lines are its rulings and circles, and its cyclidic net is the cylinder
itself (deviation at rounding level):

>>> import numpy as np
>>> from cyclidic_cad.remesh import FunctionSurface, remesh
>>> cyl = FunctionSurface(lambda u, v: np.stack([np.cos(u), np.sin(u), v], -1), ((0, 1.5), (0, 1)))
>>> r = remesh(cyl, target=0.4)
>>> r.report()["faces"], r.report()["method"], bool(r.deviation.max_relative < 1e-9)
(6, 'cross field', True)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import FrameClosureError
from ..net import CyclidicNet
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .deviation import Deviation, deviation
from .frame import fit_frame, target_corner_frames
from ..analysis.quads import corner_angles
from .mesher import PrincipalMesh, RemeshError, principal_mesh
from .surface import ExtendedSurface, Surface

__all__ = ["RemeshResult", "remesh", "as_surface", "principal_quads", "METHODS"]


@dataclass
class RemeshResult:
    """Everything :func:`remesh` made.

    Attributes
    ----------
    principal: PrincipalMesh
        The quad mesh along the curvature lines, vertices on the surface.
    mesh: QuadMesh
        The circular mesh the net is built on.
    net: CyclidicNet
        The net, its frame fitted to the surface.
    deviation: Deviation
        Distances between the net and the input.
    optimize:
        The :class:`~cyclidic_cad.optimize.OptimizeResult` of the circularization.
    frame_rms_deg: float
        Root-mean-square angle between the net's corner normals and the surface normals.
    timings: dict
        Seconds per stage.
    """

    surface: Surface
    principal: PrincipalMesh
    mesh: object
    net: CyclidicNet
    deviation: Deviation
    optimize: object
    frame_rms_deg: float
    fitted: object = None
    timings: dict = field(default_factory=dict)

    def report(self) -> dict:
        """A JSON-able summary (what the CLI writes)."""
        pm = self.principal
        e = pm.edge_length_range
        return {
            "surface": self.surface.name,
            "target_edge": pm.target,
            "faces": int(self.mesh.n_faces), "vertices": int(self.mesh.n_vertices),
            "lines": list(pm.lines), "method": pm.notes.get("method"),
            "field_refused": pm.notes.get("field_refused"), "trace_refused": pm.notes.get("trace_refused"),
            "singularities": pm.notes.get("singularities"),
            "singular_points": [list(map(float, p)) for p in self.surface.points(pm.umbilics[:, 0], pm.umbilics[:, 1])]
            if pm.notes.get("method") == "cross field" and len(pm.umbilics) else [],
            "cuts": len(pm.notes.get("cuts", ())), "cut_length": pm.notes.get("cut_length"),
            "dropped_singular": pm.notes.get("dropped_singular", 0),
            "coverage": pm.coverage, "boundary": pm.notes.get("boundary"), "overhang": pm.notes.get("overhang"),
            "edge_length_min": e[0], "edge_length_max": e[1],
            "max_corner_error_deg_before_circularize": pm.max_corner_error_deg,
            "max_corner_error_deg": float(np.degrees(np.abs(corner_angles(self.mesh.quads) - np.pi / 2)).max()),
            "circularize_max_displacement": float(self.optimize.max_displacement),
            "circularize_max_residual": float(self.optimize.max_residual),
            "frame_rms_deg": self.frame_rms_deg,
            "singular_patches": int(np.count_nonzero(self.net.patches.singular)),
            "umbilic_stops": int(len(pm.umbilics)),
            "deviation": self.deviation.as_dict(),
            "fit": None if self.fitted is None else {
                "parametrization": self.fitted.parametrization, "smoothing": self.fitted.smoothing,
                "max_error": self.fitted.fit_error.max, "rms_error": self.fitted.fit_error.rms,
                "max_error_relative": self.fitted.fit_error.max_relative,
                "input_faces": int(self.fitted.mesh.n_faces), "input_vertices": int(self.fitted.mesh.n_vertices)},
            "timings_s": dict(self.timings),
        }


def as_surface(source, *, tol: Tolerance = DEFAULT_TOLERANCE):
    """``(surface, fitted)``: a :class:`Surface` is returned as is; a polygon mesh (or a path
    to one) is fitted with :func:`cyclidic_cad.remesh.fit.fit_surface` (``fitted`` is then the
    :class:`~cyclidic_cad.remesh.fit.FittedSurface`)."""
    if isinstance(source, Surface):
        return source, None
    from .fit import fit_surface
    from .polymesh import PolygonMesh
    if isinstance(source, str):
        from .readers import read_mesh
        source = read_mesh(source)
    if not isinstance(source, PolygonMesh):
        from ..mesh import QuadMesh
        if isinstance(source, QuadMesh):
            source = PolygonMesh(source.vertices, list(source.faces))
        else:
            raise RemeshError(f"cannot remesh a {type(source).__name__}: give a Surface, a PolygonMesh, a QuadMesh "
                              "or a mesh file", parameter="source")
    fitted = fit_surface(source, tol=tol)
    return fitted.surface, fitted


METHODS = ("auto", "field", "trace")


def principal_quads(surface, target: float | None = None, counts=None, *, tol: Tolerance = DEFAULT_TOLERANCE,
                    boundary: str = "inside", method: str = "auto", spread: float = 1.6) -> PrincipalMesh:
    """The quad mesh along ``surface``'s principal directions by ``method``:

    * ``"field"``: from the principal cross field over the whole region
      (:func:`cyclidic_cad.remesh.fieldmesh.field_mesh`; through umbilics, on spheres and planes);
    * ``"trace"``: curvature lines traced from two central lines and crossed
      (:func:`cyclidic_cad.remesh.mesher.principal_mesh`; stops at umbilics);
    * ``"auto"``: the field, and the traced lines where the field cannot make a regular grid
      (singularities in the region) or with ``counts`` (faces along the central lines).

    ``spread``: the cross field's mesh gets a line between two of a family further apart than
    that many targets (0: none).  ``notes["method"]`` says which made the mesh (and ``notes["field_refused"]`` why the field
    did not, under ``"auto"``)."""
    if method not in METHODS:
        raise RemeshError(f"method must be one of {', '.join(METHODS)}, got {method!r}", parameter="method")
    if method == "trace" or (method == "auto" and target is None):
        pm = principal_mesh(surface, target, counts, tol=tol, boundary=boundary)
        pm.notes.setdefault("method", "traced lines")
        return pm
    if target is None:
        raise RemeshError("the cross-field method needs a target edge length", parameter="target")
    from .fieldmesh import field_mesh
    try:
        return field_mesh(surface, target, tol=tol, boundary=boundary, spread=spread)
    except RemeshError as exc:
        if method == "field":
            raise
        pm = principal_mesh(surface, target, counts, tol=tol, boundary=boundary)
        pm.notes["method"] = "traced lines"
        pm.notes["field_refused"] = str(exc)
        return pm


def remesh(source, target: float | None = None, counts=None, *, tol: Tolerance = DEFAULT_TOLERANCE,
           closeness: float = 0.1, samples: int = 4, boundary: str = "inside", method: str = "auto") -> RemeshResult:
    """Remesh ``source`` along its curvature lines into a cyclidic net.

    Parameters
    ----------
    source:
        A :class:`~cyclidic_cad.remesh.surface.Surface` (a callable, a B-spline face), a
        :class:`~cyclidic_cad.remesh.polymesh.PolygonMesh` / :class:`~cyclidic_cad.mesh.QuadMesh`
        (any faces: it is fitted by a smooth surface first) or the path of a mesh file.
    target, counts:
        Edge length (input units) or ``(nu, nv)`` faces along the central curvature lines.
    tol:
        The library tolerance (``tol.umbilic`` decides where lines stop, ``tol.circularity`` the
        circularization target).
    closeness:
        Weight holding vertices to their places on the surface during circularization.
    samples:
        Samples per patch and direction for the deviation.
    boundary:
        ``"inside"`` (quads inside the input's outline) or ``"cover"`` (quads covering it,
        overhanging by up to one quad): see :func:`~cyclidic_cad.remesh.mesher.principal_mesh`.
    method:
        How the quads are laid: ``"auto"``, ``"field"`` or ``"trace"`` (:func:`principal_quads`).

    Raises
    ------
    RemeshError
        Naming what failed: no quad inside the region, an umbilic surface, a circularization that
        folds quads, a net with singular patches.
    """
    T = {}
    t0 = time.perf_counter()
    surface, fitted = as_surface(source, tol=tol)
    T["fit"] = time.perf_counter() - t0
    if boundary == "cover" and target is not None and not isinstance(surface, ExtendedSurface):
        # the quads overhanging the outline lie on the surface continued beyond it
        surface = surface.extended(COVER_MARGIN * target)
    if method not in METHODS:
        raise RemeshError(f"method must be one of {', '.join(METHODS)}, got {method!r}", parameter="method")
    if method != "auto" or target is None:
        return _remesh(surface, fitted, target, counts, tol, closeness, samples, boundary, method, T)
    # auto: the cross field first; the traced lines too where it fails or has no singularity in
    # the region, and whichever net covers more -- there the traced lines whenever they cover
    # nearly as much (EXACT_MARGIN): they lie on the curvature lines to the integrator's
    # precision, the polished lattice to about 1e-8 of the size
    tried, errors = [], []
    for m in ("field", "trace"):
        try:
            tried.append(_remesh(surface, fitted, target, counts, tol, closeness, samples, boundary, m, dict(T)))
        except RemeshError as exc:
            errors.append((m, exc))
        # where the field has singularities, traced lines stop at them (a strip around a central
        # line, which can take minutes to find): they are tried only where the field failed, or
        # found none and covers less than COVERED
        if m == "field" and tried and (tried[-1].principal.notes.get("singularities") or
                                       tried[-1].principal.coverage >= COVERED):
            break
    if not tried:
        raise errors[0][1]
    best = max(tried, key=lambda r: r.principal.coverage)
    if len(tried) == 2 and not tried[0].principal.notes.get("singularities") and \
            tried[1].principal.coverage >= tried[0].principal.coverage - EXACT_MARGIN:
        best = tried[1]
    for m, exc in errors:
        best.principal.notes[f"{m}_refused"] = str(exc)
    for r in tried:
        if r is not best:
            best.principal.notes[f"{'field' if r.principal.notes.get('method') == 'cross field' else 'trace'}_coverage"] = \
                r.principal.coverage
    return best


#: ``boundary="cover"``: the surface is continued this many targets beyond its rectangle.
COVER_MARGIN = 2.0
#: ``method="auto"`` on a surface whose field has no singularity: the traced lines' net is kept when it
#: covers at most this much less of the region than the cross field's.
EXACT_MARGIN = 0.03
#: ... and they are not tried where the cross field's net covers at least this much.
COVERED = 0.9


def _remesh(surface, fitted, target, counts, tol, closeness, samples, boundary, method, T) -> RemeshResult:
    """:func:`remesh` by one ``method`` on a surface (``fitted``: the fit it came from, or None)."""
    try:
        return _remesh_once(surface, fitted, target, counts, tol, closeness, samples, boundary, method, T, 1.6)
    except RemeshError as exc:
        if method == "trace" or not getattr(exc, "inserted_lines", 0):
            raise
        # lines added where a family spreads can make quads that cannot be circularized: once more without
        retry = _remesh_once(surface, fitted, target, counts, tol, closeness, samples, boundary, method, T, 0.0)
        retry.principal.notes["spread_refused"] = str(exc)
        return retry


def _remesh_once(surface, fitted, target, counts, tol, closeness, samples, boundary, method, T, spread):
    t0 = time.perf_counter()
    pm = principal_quads(surface, target, counts, tol=tol, boundary=boundary, method=method, spread=spread)
    T["principal_mesh"] = time.perf_counter() - t0
    try:
        return _build_remeshed(surface, fitted, pm, tol, closeness, samples, T)
    except RemeshError as exc:
        exc.inserted_lines = pm.notes.get("inserted_lines", 0)
        raise


def _build_remeshed(surface, fitted, pm, tol, closeness, samples, T):
    from ..optimize import circularize
    dropped = 0
    for attempt in range(4):
        t0 = time.perf_counter()
        # As circular as the solver can make it (target 1e-3 tol.circularity): the frame carried around
        # a loop of faces turns by about the sum of the enclosed faces' residuals, and the net checks
        # that against tol.frame.  The solver may stop at its precision floor above that target:
        # what counts is that the net can be built (checked below), not the solver's flag.
        opt = circularize(pm.mesh, tol=tol, closeness=closeness, tangential=1.0, fairness=0.0,
                          target=1e-3 * tol.circularity)
        T["circularize"] = T.get("circularize", 0.0) + time.perf_counter() - t0
        folded = getattr(opt, "folded_faces", None)
        field = pm.notes.get("method") == "cross field"
        if folded is not None and len(folded) and field and attempt < 3 and len(folded) <= max(2, 0.02 * pm.mesh.n_faces):
            # a cross-field mesh loses the few quads that fold when circularized (next to its
            # singularities), and is circularized again (notes["dropped_folded"], the coverage)
            keep = np.ones(pm.mesh.n_faces, dtype=bool)
            keep[np.asarray(folded, dtype=np.int64)] = False
            from .fieldmesh import subset
            pm = subset(pm, keep)
            pm.notes["dropped_folded"] = pm.notes.get("dropped_folded", 0) + len(folded)
            continue
        if (folded is not None and len(folded)) or not (opt.max_residual <= tol.circularity):
            raise RemeshError(f"the principal mesh of {surface.name!r} ({pm.mesh.n_faces} quads) could not be made "
                              f"circular: {opt.message}", parameter="target")
        mesh = opt.mesh
        t0 = time.perf_counter()
        targets = target_corner_frames(mesh, pm.normals, pm.directions)
        frame, rms = fit_frame(mesh, targets)
        try:
            net = CyclidicNet(mesh, frame, (), tol)
        except FrameClosureError as exc:
            raise RemeshError(f"the circularized principal mesh of {surface.name!r} ({mesh.n_faces} quads, worst face "
                              f"residual {opt.max_residual:.2g}) does not carry one frame consistently: {exc}; a coarser "
                              f"target, or a looser Tolerance(frame=...) for very large meshes", edge=exc.edge) from exc
        from ..patches import PatchSet, cyclide_control_nets
        sing = np.nonzero(PatchSet(*cyclide_control_nets(mesh.quads, net.t1, net.t2), tol).singular)[0]
        T["net"] = T.get("net", 0.0) + time.perf_counter() - t0
        # a cross-field mesh loses the few quads next to its singularities whose patches are
        # singular (said in notes["dropped_singular"] and in the coverage), then is built again
        if not len(sing) or pm.notes.get("method") != "cross field" or attempt == 3 or len(sing) > max(2, 0.02 * mesh.n_faces):
            break
        keep = np.ones(mesh.n_faces, dtype=bool)
        keep[sing] = False
        from .fieldmesh import subset
        pm = subset(pm, keep)
        dropped += len(sing)
    if len(sing):
        raise RemeshError(f"{len(sing)} patches of the remeshed net are singular (faces "
                          f"{', '.join(str(int(f)) for f in sing[:8])}{' ...' if len(sing) > 8 else ''}): the quads "
                          f"there are far from right-angled (worst corner {pm.max_corner_error_deg:.1f} deg off 90 "
                          "before circularizing), where the curvature lines bend fast near an umbilic or the surface "
                          "is not smooth enough at this density: choose a smaller target or smooth the input",
                          face=int(sing[0]))
    if dropped:
        pm.notes["dropped_singular"] = dropped
    t0 = time.perf_counter()
    ref = None
    if fitted is not None:
        ref = (fitted.mesh.vertices, fitted.mesh.triangles(), fitted.uv)
    dev = deviation(net, surface, pm.uv, ref, samples=samples)
    T["deviation"] = time.perf_counter() - t0
    T["total"] = sum(T.values())
    return RemeshResult(surface, pm, mesh, net, dev, opt, float(np.degrees(rms)), fitted, T)
