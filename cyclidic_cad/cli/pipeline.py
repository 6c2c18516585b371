"""The whole job behind ``cyclidic-cad build``: source -> net -> fabrication -> OCCT -> files.

Every stage is a function so that the templates, the tests and the command line share it:

* :func:`load` — a template name, a JSON net file or an OBJ quad mesh -> :class:`Source`
  (an OBJ that is not circular goes through :func:`cyclidic_cad.optimize.circularize`);
* :func:`make_net` — the seed frame given, or the fair frame (:func:`cyclidic_cad.fair` started
  from the natural frame);
* :func:`measure_net` — invariants measured on the patches (circularity, G1, crease angles);
* :func:`build` — fabrication model, OCCT shell and solids, STEP/BREP/GLB/STL/CSV/PNG written
  into a temporary directory and moved into place only when everything succeeded, and the
  report dictionary.
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from .. import designs
from ..errors import CyclidicInputError
from ..mesh_io import NetSpec, read_source
from ..net import CyclidicNet
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .progress import Progress, iterations, status
from .safety import OutputError, check_name, check_targets, child_dies_with_parent, commit

__all__ = ["Source", "BuildOptions", "RemeshOptions", "load", "make_net", "measure_net", "build", "FORMATS", "parse_panels",
           "UNIT_METRES"]

FORMATS = ("step", "brep", "glb", "stl", "png", "csv", "ifc", "3dm", "dxf", "obj")
DEFAULT_FORMATS = ("step", "png")
UNIT_METRES = {"m": 1.0, "mm": 0.001}


@dataclass
class Source:
    """A loaded input: the net specification, where it came from, and what was done to it."""

    spec: NetSpec
    kind: str                      # "template" | "json" | "obj"
    path: str | None = None
    design: object = None          # designs.DesignResult for a template
    notes: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    remesh: object = None          # cyclidic_cad.remesh.RemeshResult when the input was remeshed
    openings: object = None        # cyclidic_cad.openings.OpeningsResult with --openings (issue 11)
    regions: object = None         # cyclidic_cad.regions.RegionsResult with --seams: STEP groups per region
    input_mesh: object = None      # the quad mesh as read, before circularizing or opening it (its area)
    cad_faces: list | None = None  # a CAD file: every face's area (cyclidic_cad.occ.areas.FileFace)
    cad_face: int | None = None    # ... and the index of the face remeshed
    outline: object = None         # cyclidic_cad.outline.Outline: the net is trimmed at it (issue 24)


class SourceError(CyclidicInputError):
    """A SOURCE argument that names no template and no readable file."""


CAD_EXTENSIONS = (".step", ".stp", ".iges", ".igs", ".brep", ".brp")
MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl")


@dataclass
class RemeshOptions:
    """How ``load`` turns surfaces and non-principal meshes into a principal circular mesh.

    ``mode``: ``"auto"`` (CAD faces, triangle/polygon meshes and quad meshes whose polylines run
    off the principal curvature directions are remeshed; circular meshes and nearly principal
    quad meshes are kept), ``"always"`` or ``"never"``.  ``target``: edge length in the input's
    units (default: the input mesh's mean edge length, or 1/20 of a CAD face's size).
    ``face``: which face of a CAD file (index or name).  ``lines``: the remeshing method
    (``"auto"``, ``"field"``, ``"trace"``: :func:`cyclidic_cad.remesh.remesh`).  ``boundary``: ``"inside"`` (quads
    inside the input's outline) or ``"cover"`` (quads covering it, overhanging by up to one).
    ``outline``: ``"input"`` (the net covers the input's region and is trimmed exactly at its
    outline: :mod:`cyclidic_cad.occ.trim`; ``boundary`` is then ``"cover"``) or ``"none"``
    (the quads as ``boundary`` lays them, untrimmed)."""

    mode: str = "auto"
    target: float | None = None
    face: object = 0
    boundary: str = "inside"
    lines: str = "auto"
    outline: str = "input"


def _off_principal(mesh, tol):
    """``(bool, diagnosis)``: are the quad mesh's polylines off its principal directions (as
    :func:`cyclidic_cad.analysis.diagnose` judges them)?"""
    from ..analysis import diagnose
    d = diagnose(mesh, tol=tol)
    med, tw = d.median_deviation_deg, d.median_twist_deg
    off = bool(np.isfinite(med) and med > math.degrees(tol.principal_angle) and tw > math.degrees(tol.twist))
    return off, d


#: points per edge of a CAD face's wires: its outline, which the net is trimmed at, is the polygon
#: through them (sagitta about (edge length x curvature) / 8 / 256^2 of the edge)
OUTLINE_SAMPLES = 256
#: a trimmed remesh covering less than this of the input is compared with the quads inside the outline
COVERED = 0.9


def _remeshed_source(surface_or_mesh, path, kind, name, opts: "RemeshOptions", tol, reason, default_target):
    from ..remesh import remesh
    target = opts.target if opts.target is not None else default_target
    t1 = time.perf_counter()
    trim = opts.outline != "none"
    refused = None
    with status(f"remeshing along curvature lines (target edge {target:.4g})"):
        try:
            r = remesh(surface_or_mesh, target=target, tol=tol, boundary="cover" if trim else opts.boundary,
                       method=opts.lines)
        except CyclidicInputError as exc:
            if not trim:
                raise
            # the quads that overhang the outline could not be made into a net: the quads inside it
            refused, trim = str(exc), False
            try:
                r = remesh(surface_or_mesh, target=target, tol=tol, boundary="inside", method=opts.lines)
            except CyclidicInputError:
                raise exc from None
        if trim and r.principal.coverage < COVERED:
            # where the quads covering the outline leave much of the input out (field cuts, quads
            # lost to folds), the quads inside it may cover more: the net that covers more is built
            try:
                r2 = remesh(surface_or_mesh, target=target, tol=tol, boundary="inside", method=opts.lines)
            except CyclidicInputError:
                r2 = None
            if r2 is not None and r2.principal.coverage > r.principal.coverage:
                refused = (f"the quads covering the outline cover {100 * r.principal.coverage:.1f} % of the input, "
                           f"those inside it {100 * r2.principal.coverage:.1f} %: the net is not trimmed")
                r, trim = r2, False
    spec = NetSpec(r.mesh, r.net.frame, [], "m", name)
    src = Source(spec, kind, path)
    src.remesh = r
    if trim:
        from ..outline import Outline
        src.outline = Outline.of_surface(r.surface) if opts.outline == "input" else read_outline_file(opts.outline)
    rep = r.report()
    rep["reason"] = reason
    rep["outline"] = "trimmed at the input's outline" if trim else "none (the quads inside the outline)"
    if refused is not None:
        rep["outline_refused"] = refused
    src.notes["remeshed"] = rep
    src.timings["remesh"] = time.perf_counter() - t1
    return src


def load(source: str, overrides: dict | None = None, tol: Tolerance = DEFAULT_TOLERANCE,
         circularize: bool = True, remesh: RemeshOptions | None = None, openings=None,
         caps: str = "sphere", shrink_openings: float | None = None) -> Source:
    """Load ``source``: a template name (``overrides`` set its parameters), a ``*.json`` net, a
    mesh (``.obj``, ``.off``, ``.ply``, ``.stl``) or a CAD face (``.step``, ``.iges``,
    ``.brep``).  A CAD face, a triangle or polygon mesh, and a quad mesh whose polylines run off
    the principal curvature directions are remeshed along the curvature lines
    (:func:`cyclidic_cad.remesh.remesh`; ``remesh`` says how, ``notes["remeshed"]`` reports
    it); another quad mesh that is not circular is circularized (``notes["circularized"]``).
    With ``circularize=False`` a quad mesh is returned as it is.  ``openings`` (``"auto"`` or
    vertex indices) opens a quad mesh around those (or its irregular) vertices and circularizes it
    with frame closure and ``caps`` (``"sphere"``, ``"plane"`` or ``"none"``) instead:
    :func:`cyclidic_cad.openings.build_openings`, kept as ``Source.openings``; with
    ``shrink_openings`` (metres) the openings are then shrunk to that size
    (:func:`cyclidic_cad.openings.shrink_openings`)."""
    ropt = remesh or RemeshOptions()
    if ropt.outline not in ("input", "none"):
        if os.path.splitext(str(ropt.outline))[1].lower() not in OUTLINE_FILES or not os.path.isfile(ropt.outline):
            raise CyclidicInputError(f"--outline must be input, none or a footprint file ({', '.join(OUTLINE_FILES)}), "
                                     f"got {ropt.outline!r}" + ("" if os.path.isfile(str(ropt.outline)) else
                                                               " (no such file)"), parameter="outline")
    src = _load(source, overrides, tol, circularize, ropt, openings, caps, shrink_openings)
    if src.outline is None and ropt.outline not in ("input", "none"):
        # a footprint trims any net: a template's, a JSON net, a quad mesh kept as it is
        src.outline = read_outline_file(ropt.outline)
    return src


#: footprint files ``--outline FILE`` reads: points and drawings (the core), curves of CAD files (OCCT)
OUTLINE_FILES = (".json", ".dxf", ".step", ".stp", ".iges", ".igs", ".brep", ".brp")


def read_outline_file(path):
    """The footprint :class:`~cyclidic_cad.outline.Outline` in ``path``: JSON or DXF
    (:func:`cyclidic_cad.outline.read_outline`), or the closed wires of a STEP, IGES or BREP file
    (:func:`cyclidic_cad.occ.trim.read_cad_outline`, in metres)."""
    from ..outline import OUTLINE_EXTENSIONS, read_outline
    if os.path.splitext(str(path))[1].lower() in OUTLINE_EXTENSIONS:
        return read_outline(path)
    from ..occ.trim import read_cad_outline
    return read_cad_outline(path, unit="m")


def _load(source, overrides, tol, circularize, ropt, openings, caps, shrink_openings) -> Source:
    overrides = dict(overrides or {})
    if ropt.mode not in ("auto", "always", "never"):
        raise CyclidicInputError(f"--remesh must be auto, always or never, got {ropt.mode!r}", parameter="remesh")
    t0 = time.perf_counter()
    ext = os.path.splitext(source)[1].lower()
    if "\0" in source:
        raise SourceError(f"{source!r}: a path cannot contain a NUL character", parameter="source")
    if ext in (".json",) + MESH_EXTENSIONS + CAD_EXTENSIONS or os.sep in source or os.path.lexists(source):
        if overrides:
            raise CyclidicInputError(f"--set applies to templates only ({source} is a file)",
                                     parameter=sorted(overrides)[0])
        if not os.path.exists(source):
            raise SourceError(f"{source}: no such file", parameter="source")
        from ..mesh_io import _check_file
        _check_file(source, "file")  # a directory, FIFO or device is named as such (and never opened)
        base = os.path.splitext(os.path.basename(source))[0]
        if ext in CAD_EXTENSIONS:
            if ropt.mode == "never":
                raise CyclidicInputError(f"{source}: a CAD face has to be remeshed into a circular mesh (--remesh "
                                         "never forbids it)", parameter="remesh")
            from ..occ.areas import face_index, file_faces
            from ..occ.surfaces import read_surface
            with status("reading the face"):
                surf = read_surface(source, face=ropt.face, unit="m", samples=OUTLINE_SAMPLES)
                faces = file_faces(source, unit="m")   # the whole file's area: what coverage is measured against
            index = face_index(faces, ropt.face)
            try:
                src = _remeshed_source(surf, source, ext.lstrip("."), base, ropt, tol, "a CAD face",
                                       surf.scale / 20)
            except CyclidicInputError as exc:
                if len(faces) > 1:   # say which of the file's faces could not be remeshed
                    exc.args = (f"{exc} (face {index} of the file's {len(faces)} faces; --face I chooses another)",)
                raise
            src.cad_faces, src.cad_face = faces, index
            src.timings["load"] = time.perf_counter() - t0
            return src
        if ext in (".off", ".ply", ".stl") or ext == ".obj" and ropt.mode != "never" and not _all_quads_obj(source):
            from ..remesh.readers import read_mesh
            pm = read_mesh(source)
            quad = pm.to_quadmesh() if np.all(pm.face_sizes == 4) else None
            if quad is None:
                if ropt.mode == "never":
                    raise CyclidicInputError(f"{source}: not a quad mesh ({pm.n_faces} faces of sizes "
                                             f"{sorted(set(pm.face_sizes.tolist()))}); --remesh never forbids "
                                             "remeshing it", parameter="remesh")
                src = _remeshed_source(pm, source, ext.lstrip("."), base, ropt, tol,
                                       "not a quad mesh", pm.mean_edge_length)
                src.timings["load"] = time.perf_counter() - t0
                return src
            spec = NetSpec(quad, name=base)
        else:
            spec = read_source(source)
        kind = ext.lstrip(".")
        src = Source(spec, kind, source, input_mesh=spec.mesh)
        src.timings["load"] = time.perf_counter() - t0
        if openings is not None:
            return _opened_source(src, openings, caps, tol, shrink_openings)
        if kind != "json" and circularize:
            res = spec.mesh.circularity_residuals()
            if ropt.mode == "always" or not np.all(res <= tol.circularity):
                off, diag = (True, None) if ropt.mode == "always" else _off_principal(spec.mesh, tol)
                if diag is not None and len(diag.irregular) and ropt.mode == "never":
                    # before any long step: no circularization repairs topology
                    from ..errors import MeshError
                    from ..net import irregular_message
                    raise MeshError(irregular_message(diag.irregular, diag.irregular_valence)
                                    + ": a cyclidic net needs valence 4 inside; use --openings auto (openings "
                                    "around irregular vertices, cyclidic_cad.openings) or let build remesh it "
                                    "(--remesh auto)", vertex=int(diag.irregular[0]))
                if diag is not None and len(diag.irregular):
                    # the remeshed net's quads are laid along the surface's curvature lines, whatever the
                    # input's own topology (issue 23: a plain build remeshes it)
                    from ..net import irregular_message
                    off = True
                    diag.reason = irregular_message(diag.irregular, diag.irregular_valence)
                if ropt.mode != "never" and off:
                    from ..remesh import PolygonMesh
                    why = "--remesh always" if diag is None else getattr(diag, "reason", None) or (
                        f"its polylines run {diag.median_deviation_deg:.1f} deg (median) off the principal curvature "
                        "directions")
                    src2 = _remeshed_source(PolygonMesh.from_quadmesh(spec.mesh), source, kind, base, ropt, tol, why,
                                            float(spec.mesh.edge_lengths().mean()))
                    src2.timings["load"] = src.timings["load"]
                    return src2
                from ..optimize import circularize as _circ
                t1 = time.perf_counter()
                with status("circularizing"):
                    opt = _circ(spec.mesh, tol=tol)
                opt.raise_if_failed()
                spec.mesh = opt.mesh
                src.notes["circularized"] = {"input_max_residual": float(np.max(res)),
                                             "max_residual": opt.max_residual,
                                             "max_displacement": opt.max_displacement,
                                             "iterations": int(opt.iterations)}
                src.timings["circularize"] = time.perf_counter() - t1
        return src
    if openings is not None:
        raise CyclidicInputError(f"--openings applies to quad meshes (.obj/.off/.ply/.stl), not to {source}",
                                 parameter="openings")
    d = designs.get(source)  # raises "unknown template" naming the known ones
    res = d.build(**overrides)
    src = Source(res.spec, "template", None, res)
    src.notes["parameters"] = {**d.defaults(), **{k: designs.coerce(d, k, v) for k, v in overrides.items()}}
    src.timings["template"] = time.perf_counter() - t0
    return src


class OpeningsBuildError(CyclidicInputError):
    """``--openings``: the circular optimisation with frame closure (and caps) found no net."""


def _opened_source(src: Source, which, caps: str, tol, shrink: float | None = None) -> Source:
    """Issue 11: open ``src``'s quad mesh around ``which`` (``"auto"``: its irregular vertices, or
    vertex indices) and circularize it with frame closure (and ``caps``) into ``src.openings``;
    ``shrink`` (metres): then shrink the openings to that diameter."""
    from ..openings import build_openings
    if shrink is not None and not (np.isfinite(shrink) and shrink > 0):
        raise CyclidicInputError(f"--shrink-openings must be a positive length in metres, got {shrink!r}",
                                 parameter="shrink-openings")
    if shrink is not None and caps != "sphere":
        raise CyclidicInputError("--shrink-openings lays rings of quads on the openings' cap spheres: it needs "
                                 f"--caps sphere, got --caps {caps}", parameter="shrink-openings")
    if src.kind == "json":
        raise CyclidicInputError(f"--openings applies to quad meshes, not to the net file {src.path}",
                                 parameter="openings")
    verts = None if isinstance(which, str) and which == "auto" else which
    t1 = time.perf_counter()
    with status("circularizing with openings and frame closure") as note:
        res = build_openings(src.spec.mesh, verts, caps=None if caps == "none" else caps, tol=tol,
                             max_opening=None if shrink is None else shrink / UNIT_METRES[src.spec.unit or "m"],
                             progress=lambda *a: note.update(iterations(*a)))
    src.timings["openings"] = time.perf_counter() - t1
    if not res.converged:
        raise OpeningsBuildError(f"{src.path}: {res.message}", parameter="openings")
    src.spec.mesh = res.net.mesh
    src.spec.frame = res.net.frame
    src.spec.creases = []
    src.openings = res
    src.notes["openings"] = {"caps": caps, "message": res.message}
    if res.shrink is not None:
        src.notes["openings"]["shrink"] = {"max_opening_m": float(shrink), **res.shrink.report()}
    return src


def openings_report(net, res, caps: str):
    """``(entry, fitted caps)``: the report's ``openings`` entry for the (possibly scaled) ``net``
    built from ``res: OpeningsResult`` (per opening its sides, centre vertices, loop, the
    frame-closure residual measured on ``net`` and the cap fitted to ``net``'s boundary arcs with
    its gap, in ``net``'s units), and the fitted :class:`~cyclidic_cad.openings.Cap` list."""
    from ..openings import closure_residuals, fit_cap
    ops = res.openings.openings
    kind = "sphere" if caps == "none" else caps
    clos = closure_residuals(net, ops)
    fitted = [fit_cap(net, o, kind) for o in ops]
    opt = res.optimize
    return {"count": len(ops), "caps": caps, "message": res.message,
            "sides": [o.n_sides for o in ops], "centres": [o.centres.tolist() for o in ops],
            "loops": [o.loop.tolist() for o in ops], "closure_residuals": clos.tolist(),
            "max_closure_residual": float(clos.max()) if len(clos) else 0.0,
            "cap_kind": kind, "cap_gaps": [c.gap for c in fitted],
            "cap_radii": [c.radius for c in fitted], "cap_centres": [c.centre.tolist() for c in fitted],
            "max_circularity_error": float(opt.max_residual),
            "max_displacement_input_units": float(opt.max_displacement),
            **_shrink_entry(net, res)}, fitted


def _shrink_entry(net, res) -> dict:
    """``{"shrink": ...}`` with ``--shrink-openings``: per opening its diameter before (input units)
    and after (measured on ``net``, as built), rings, refinement and closure; else ``{}``."""
    sh = getattr(res, "shrink", None)
    if sh is None:
        return {}
    from ..openings import closure_residuals, opening_size
    ops = res.openings.openings
    clos = closure_residuals(net, ops)
    rep = sh.report()
    return {"shrink": {"refinement": rep["refinement"], "ring_faces": rep["ring_faces"],
                       "closed_strips": rep["closed_strips"], "max_strip_closure": rep["max_strip_closure"],
                       "openings": [{"centre": p.centre, "size_before_input_units": p.size_before,
                                     "size_after": opening_size(net.mesh, o)[0], "rings": p.rings,
                                     "sides_after": list(p.sides_after), "closure_residual": float(c)}
                                    for p, o, c in zip(sh.per_opening, ops, clos)]}}


def _all_quads_obj(path) -> bool:
    """Does the OBJ file hold only quad faces (read cheaply, line by line)?"""
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        for line in fh:
            parts = line.split("#", 1)[0].split()
            if parts and parts[0] == "f" and len(parts) != 5:
                return False
    return True


def make_net(spec: NetSpec, fair: bool = False, tol: Tolerance = DEFAULT_TOLERANCE):
    """The net of ``spec``: its own frame, or (no frame, or ``fair``) the fair frame.  Returns
    ``(net, info)`` with the fairness energies when the frame was optimised."""
    info = {}
    if spec.frame is not None and not fair:
        return CyclidicNet(spec.mesh, spec.frame, spec.creases, tol), {"frame": "given"}
    from ..fairness import fair as _fair
    start = CyclidicNet.natural(spec.mesh, spec.creases, tol) if spec.frame is None else \
        CyclidicNet(spec.mesh, spec.frame, spec.creases, tol)
    res = _fair(start)
    info = {"frame": "fair", "energy_before": res.energy_before, "energy_after": res.energy_after,
            "iterations": res.iterations}
    return res.net, info


def signed_crease_angles(net) -> np.ndarray:
    """``(k,)`` signed angle of every crease edge (``net.crease_edges``), from the two patches'
    corner normals at the edge's first vertex: ``atan2((nX x nY) . t, nX . nY)`` with ``t`` the
    arc's tangent along the half-edge of face X (positive = ridge)."""
    mesh = net.mesh
    ce = net.crease_edges
    if not len(ce):
        return np.zeros(0)
    ef, es = mesh.edge_faces[ce], mesh.edge_sides[ce]
    X, sx, Y, sy = ef[:, 0], es[:, 0], ef[:, 1], es[:, 1]
    cn = net.corner_normals
    nX = cn[X, sx]                       # X runs lo -> hi: lo is its corner sx
    nY = cn[Y, (sy + 1) % 4]             # Y runs hi -> lo: lo is its corner sy + 1
    t = net.edge_tangents()[ce]          # at lo, towards hi
    return np.arctan2(np.einsum("ij,ij->i", np.cross(nX, nY), t), np.einsum("ij,ij->i", nX, nY))


def measure_net(net, samples: int = 9) -> dict:
    """Invariants of a net measured on its patches."""
    mesh = net.mesh
    inner, ang = net.normal_jumps(samples)
    cr = net.crease_of_edge[inner]
    smooth = ang[cr < 0]
    out = {
        "patches": int(mesh.n_faces),
        "vertices": int(mesh.n_vertices),
        "crease_edges": int(len(net.crease_edges)),
        "max_circularity_error": float(mesh.circularity_residuals().max()),
        "max_g1_error_rad": float(smooth.max()) if smooth.size else 0.0,
        "max_edge_point_mismatch": float(net.edge_point_mismatch_at(samples)),
        "edge_samples": int(samples),
        "closure_error": float(getattr(net, "closure_error", 0.0) or 0.0),
    }
    signed = signed_crease_angles(net)
    ce = net.crease_edges
    creases, measured, err = [], [], 0.0
    for k, c in enumerate(net.creases):
        on = cr == k
        mags = ang[on]
        sg = signed[net.crease_of_edge[ce] == k]
        sign = float(np.sign(np.mean(sg))) if sg.size else 1.0
        m = sign * float(mags.mean()) if mags.size else float("nan")
        spread = float(mags.max() - mags.min()) if mags.size else 0.0
        e = float(np.max(np.abs(mags - abs(c.angle)))) if mags.size else 0.0
        err = max(err, e, float(np.max(np.abs(sg - c.angle))) if sg.size else 0.0)
        creases.append({"polyline": k, "edges": len(c.edges), "requested_rad": c.angle, "measured_rad": m,
                        "requested_deg": math.degrees(c.angle), "measured_deg": math.degrees(m),
                        "spread_along_polyline_rad": spread})
        measured.append(m)
    out["crease_angles_rad"] = measured
    out["max_crease_angle_error_rad"] = err
    out["creases"] = creases
    pts = net.patches.points
    w = net.patches.weights
    out["min_weight"] = float(w.min())
    out["bounding_box"] = [np.nanmin(pts.reshape(-1, 3), axis=0).tolist(), np.nanmax(pts.reshape(-1, 3), axis=0).tolist()]
    return out


# ---------------------------------------------------------------------- options
def parse_panels(text):
    """``--panels``: ``none``, ``N``, ``NUxNV`` or ``size=L`` -> ``(counts, target)`` or None."""
    if text is None:
        return None
    t = str(text).strip().lower()
    if t in ("none", "0", "off", "no"):
        return "none"
    try:
        if t.startswith("size="):
            L = float(t[5:])
            if not (math.isfinite(L) and L > 0):
                raise ValueError
            return (None, L)
        if "x" in t:
            a, b = t.split("x", 1)
            cu, cv = int(a), int(b)
            if cu < 1 or cv < 1:
                raise ValueError
            return ((cu, cv), None)
        n = int(t)
        if n < 1:
            raise ValueError
        return (n, None)
    except ValueError:
        raise CyclidicInputError(f"--panels must be 'none', N, NUxNV or size=L, got {text!r}",
                                 parameter="panels") from None


@dataclass
class BuildOptions:
    out: str = "out"
    min_coverage: float = 0.9              # refuse a net covering less of the input's area (cli/coverage.py)
    name: str | None = None
    unit: str | None = None                # output unit; default: the input's
    panels: object = None                  # parse_panels() result, None = the default
    beams: str = "all"
    members: bool = True
    nodes: str = "none"
    fair: bool = False
    formats: tuple = DEFAULT_FORMATS
    panel_thickness: float | None = None   # in metres (scaled to the model's unit); None: from the panel size
    beam_height: float | None = None
    beam_width: float | None = None
    check_clashes: bool = False            # OCCT Boolean clash check of the fabrication solids
    png_size: tuple = (960, 640)
    view: dict | None = None               # {"azimuth": deg, "elevation": deg}; None: the design's
    check_step: bool = True
    tol: Tolerance = DEFAULT_TOLERANCE
    preview: bool = False                  # surface, panel layout and picture only: no fabrication, no OCCT
    jobs: int | None = None                # worker processes of the per-solid stages (None: every core)
    full_check: bool = False               # check every solid and transfer every group of the STEP file


def parse_formats(text) -> tuple:
    if text is None:
        return DEFAULT_FORMATS
    fm = tuple(dict.fromkeys(f.strip().lower() for f in str(text).split(",") if f.strip()))
    bad = [f for f in fm if f not in FORMATS]
    if bad or not fm:
        raise CyclidicInputError(f"unknown format(s) {bad or [text]} (formats: {', '.join(FORMATS)})",
                                 parameter="format")
    return fm


# ---------------------------------------------------------------------- build
def _fabrication_spec(opts: BuildOptions, panels, scale_to_model: float):
    from ..fabrication import FabricationSpec
    counts, target = panels
    sc = lambda x: None if x is None else x * scale_to_model  # noqa: E731  (None: derived from the panels)
    return FabricationSpec(counts=counts if counts is not None else 1, target=target,
                           panel_thickness=sc(opts.panel_thickness),
                           panels=True, beams=opts.beams,
                           beam_height=sc(opts.beam_height),
                           beam_width=sc(opts.beam_width),
                           members=opts.members, nodes=opts.nodes)


class _Timer:
    def __init__(self):
        self.t = {}

    def __call__(self, name):
        timer = self

        class _T:
            def __enter__(self_):
                self_.t0 = time.perf_counter()

            def __exit__(self_, *exc):
                timer.t[name] = timer.t.get(name, 0.0) + time.perf_counter() - self_.t0
                return False
        return _T()


def _count_faces(shape) -> int:
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    n = 0
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        n += 1
        ex.Next()
    return n


def _model_faces(model) -> int:
    """Faces of every group of ``model``; a group written from its description (whose OCCT
    shapes are not built) counts its face loops (six per member)."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound
    from ..fabrication.solids import NodeSet, PlanarSolids
    n = 0
    for g in model.groups:
        if g.shapes is None:
            n += (len(g.description.faces) if isinstance(g.description, PlanarSolids) else
                  3 if isinstance(g.description, NodeSet) else 6) * len(g)
        else:
            comp = TopoDS_Compound()
            B = BRep_Builder()
            B.MakeCompound(comp)
            for x in g.shapes:
                B.Add(comp, x)
            n += _count_faces(comp)
    return n


def start_step_check(opts: BuildOptions):
    """The STEP check's child process (:class:`_StepCheck`) if ``opts`` write and check a STEP
    file, else None: started as early as possible, its imports (numpy and OCCT, about 1 s of CPU)
    overlap loading or remeshing the source, the net and the fabrication on another core."""
    return _StepCheck() if opts.check_step and not opts.preview and "step" in opts.formats else None


def build(src: Source, opts: BuildOptions, progress_stream=None, checker=None) -> dict:
    """Build everything for ``src`` into ``opts.out`` and return the report dictionary.

    Files are made in a temporary directory inside ``opts.out`` and moved into place at the end;
    on any error the temporary directory is removed (and ``opts.out`` too if this call created
    it and it is empty), so nothing half-written is left.  ``checker``: a STEP check started by
    :func:`start_step_check` before the source was loaded (else one is started here); it is
    ended on any error.
    """
    if checker is None:
        checker = start_step_check(opts)
    try:
        return _build(src, opts, progress_stream, checker)
    except BaseException:
        if checker is not None:
            checker.kill()
        raise


def _build(src, opts, progress_stream, checker) -> dict:
    T = _Timer()
    t_all = time.perf_counter()
    spec = src.spec
    out_dir = os.path.abspath(opts.out)
    name = opts.name if opts.name is not None else spec.name if spec.name is not None else "model"
    check_name(name, option="--name" if opts.name else "the model's name (set another with --name)",
               step=not opts.preview)  # a preview writes no STEP (and imports no OCCT)
    in_unit = spec.unit or "m"
    out_unit = opts.unit or in_unit
    if out_unit not in UNIT_METRES:
        raise CyclidicInputError(f"--unit must be m or mm, got {out_unit!r}", parameter="unit")
    factor = UNIT_METRES[in_unit] / UNIT_METRES[out_unit]   # model coordinates -> output unit
    _check_out_dir(out_dir, opts.out)
    from .parallel import jobs_count
    jobs = jobs_count(opts.jobs)
    check_targets([os.path.join(out_dir, f"{name}.{e}") for e in _outputs(opts.formats, src)])
    from . import coverage as _coverage
    with T("coverage"):   # before any long step: a net on a strip of the input is refused (issue 23)
        cov = _coverage.measure(src)
        _coverage.check(cov, opts.min_coverage, src, factor, out_unit)
    with T("net"):
        net, frame_info = make_net(spec, opts.fair, opts.tol)
    if not np.isfinite(cov.input_area):   # templates and JSON nets: the net is the input; its area
        with T("coverage"):
            cov = _coverage.measure(src, net)
    if factor != 1.0:
        from ..mobius import scale
        with T("net"):
            net = scale(net, factor)
    with T("measure"):
        report = {"name": name, "source": src.path or spec.name, "source_kind": src.kind, "unit": out_unit}
        # a preview measures the normals and points at 3 points per edge (ends and middle), a build at 9
        report.update(measure_net(net, samples=3 if opts.preview else 9))
        report["frame"] = frame_info
    if src.notes:
        report.update(src.notes)
    report["coverage"] = cov.as_dict(factor)
    if src.design is not None:
        report["design_claims"] = src.design.claims
    capping = None
    if src.openings is not None:  # issue 11: closure and caps measured on the net as built (scaled)
        entry, fitted = openings_report(net, src.openings, src.notes["openings"]["caps"])
        report["openings"] = entry
        capping = None if entry["caps"] == "none" else (src.openings.openings.openings, fitted)
    panels = opts.panels
    if panels is None:
        panels = (src.design.panels if src.design is not None else 2, None)
    metres_to_model = 1.0 / UNIT_METRES[out_unit]
    fab = preview_layout = None
    if opts.preview:  # issue 17: the panel layout only (no beams, members or solids)
        bad = [f for f in opts.formats if f != "png"] if tuple(opts.formats) != DEFAULT_FORMATS else []
        if bad:
            raise CyclidicInputError(f"--preview writes the picture and the report only, not {', '.join(bad)}",
                                     parameter="preview")
        report.update({"panels": 0, "beams": 0, "members": 0, "nodes": 0, "max_panel_planarity": 0.0,
                       "max_node_torsion_rad": 0.0, "max_offset_error": 0.0})
        if panels != "none":
            from ..fabrication import panel_layout
            counts, target = panels
            with T("layout"):
                preview_layout = panel_layout(net, counts if counts is not None else 1, target=target, tol=opts.tol)
            report["panels"] = int(preview_layout.mesh.n_faces)
            report["max_panel_planarity"] = float(np.max(preview_layout.mesh.planarity_residuals(), initial=0.0))
        report["preview"] = True
    elif panels != "none":
        check_model_size(net, panels, opts.beams,
                         occ_solids=any(f in opts.formats for f in ("brep", "glb", "stl")))
        from ..fabrication import fabricate
        with T("fabrication"):
            fab = fabricate(net, _fabrication_spec(opts, panels, metres_to_model), tol=opts.tol)
            fr = fab.report()
        report.update({
            "panels": fr.panels, "beams": fr.beams, "members": fr.members, "nodes": fr.nodes,
            "max_panel_planarity": fr.worst_panel_planarity,
            "max_panel_circularity": fr.worst_panel_circularity,
            "max_node_torsion_rad": fr.worst_torsion,
            "max_offset_error": fr.worst_offset_distance_error,
            "max_solid_planarity": fr.worst_solid_planarity,
            "min_solid_volume": fr.min_solid_volume,
            "fabrication": {k: v for k, v in fr.as_dict().items() if k != "extra"},
            "fabrication_fit": {"derived_dimensions": fr.extra.get("derived", {}), **fr.extra.get("fit", {})},
        })
        if fr.worst_torsion > opts.tol.angle:   # never silently: beams whose ends' node axes are not coplanar
            tors = fab.layout.torsion()
            bad = np.nonzero(tors > opts.tol.angle)[0]
            E, V = fab.layout.mesh.edges, fab.layout.mesh.vertices
            report["twisted_beams"] = {
                "count": int(bad.size), "max_rad": float(tors[bad].max()), "tolerance_rad": float(opts.tol.angle),
                "edges_at": [[float(x) for x in 0.5 * (V[E[e, 0]] + V[E[e, 1]])] for e in bad[:20].tolist()],
                "message": f"{bad.size} panel edges are NOT torsion-free (node torsion up to {tors[bad].max():.3g} rad "
                           f"> {opts.tol.angle:.1g}): the node axes at their two ends are not coplanar with the edge"}
        if opts.check_clashes:
            from ..occ.clashes import check_clashes
            with T("clashes"), status("checking clashes", progress_stream):
                report["clashes"] = check_clashes(fab, min_volume=1e-9 * metres_to_model ** 3).as_dict()
        report["max_circularity_error"] = max(report["max_circularity_error"], fr.worst_panel_circularity)
    else:
        report.update({"panels": 0, "beams": 0, "members": 0, "nodes": 0, "max_panel_planarity": 0.0,
                       "max_node_torsion_rad": 0.0, "max_offset_error": 0.0})
    fmts = ("png",) if opts.preview else tuple(opts.formats)
    written = []
    solid_check = None
    trimmed_fab = None
    created, tmp = False, None
    try:
        created, tmp = _staging(out_dir, name)
        def path(ext):
            return os.path.join(tmp, f"{name}.{ext}")
        needs_occ = any(f in fmts for f in ("step", "brep", "glb", "stl"))
        report["step_valid"] = None
        if needs_occ:
            # issue 17: panels, beams and members go to STEP from their descriptions; their OCCT solids are
            # built only for the formats that tessellate or copy OCCT shapes
            shapes_needed = any(f in fmts for f in ("brep", "glb", "stl"))
            outline = src.outline if src.outline is None or factor == 1.0 else src.outline.scaled(factor)
            model, solid_check = _occ_model(net, fab, name, T, report, progress_stream, capping, jobs,
                                            opts.full_check, src.regions, occ_shapes=shapes_needed,
                                            outline=outline)
            trimmed_fab = report.pop("_trimmed_fabrication", None)   # the parts left at the outline
            if "step" in fmts:
                from ..occ import export_step
                manifest: dict = {}
                with T("step"), status("writing STEP", progress_stream):
                    export_step(path("step"), model, unit=out_unit, name=name, manifest=manifest, jobs=jobs)
                written.append("step")
                if checker is not None:  # re-read in a second process while the other files are written
                    from ..occ.step import step_product_names
                    with open(os.path.join(tmp, "names.json"), "w", encoding="utf-8") as fh:
                        json.dump(sorted(step_product_names(model)), fh)
                    with open(os.path.join(tmp, "manifest.json"), "w", encoding="utf-8") as fh:
                        json.dump(manifest, fh)
                    checker.go(path("step"), _model_faces(model), report.get("surface_faces", len(net.patches)),
                               os.path.join(tmp, "names.json"), full=opts.full_check,
                               manifest=None if opts.full_check else os.path.join(tmp, "manifest.json"))
                report["step_bytes"] = os.path.getsize(path("step"))
            if solid_check is not None:  # the workers checked solids while the STEP file was written
                solid_check()
                solid_check = None
            if "brep" in fmts:
                from ..occ import export_brep
                with T("brep"):
                    export_brep(path("brep"), model)
                written.append("brep")
            if "glb" in fmts:
                from ..occ import export_glb
                with T("glb"), status("writing GLB", progress_stream):
                    export_glb(path("glb"), model, unit=out_unit)
                written.append("glb")
            if "stl" in fmts:
                from ..occ import export_stl
                with T("stl"):
                    export_stl(path("stl"), model)
                written.append("stl")
        if "csv" in fmts:
            if fab is None:
                raise CyclidicInputError("--format csv needs panels (the cutting list lists panels and beams)",
                                         parameter="format")
            with T("csv"):
                (trimmed_fab or fab).write_cutting_list(path("csv"))
            written.append("csv")
        if src.outline is not None:   # what carries the net cut at its outline, and what does not (yet)
            report["untrimmed_formats"] = [f for f in fmts if f in ("ifc", "3dm", "obj")]
        if any(f in fmts for f in ("ifc", "3dm", "dxf", "obj")):   # issue 15: cyclidic_cad.exchange writers
            if fab is None and any(f in fmts for f in ("dxf", "obj")):
                raise CyclidicInputError("--format dxf/obj needs panels", parameter="format")
            if "ifc" in fmts:
                from ..exchange.ifc import write_ifc
                with T("ifc"):
                    write_ifc(path("ifc"), fab, net=net, name=name, unit=out_unit)
                written.append("ifc")
            if "3dm" in fmts:
                from ..exchange.rhino import write_3dm
                with T("3dm"):
                    write_3dm(path("3dm"), net, fab, unit=out_unit, name=name)
                written.append("3dm")
            if "dxf" in fmts:
                from ..fabrication.dxf import write_cutting_sheets
                with T("dxf"):
                    k = 1000.0 if out_unit == "mm" else 1.0
                    write_cutting_sheets(path("dxf"), fab, sheet=(3.0 * k, 1.5 * k), gap=0.02 * k, unit=out_unit,
                                         trimmed=trimmed_fab)
                written.append("dxf")
            if "obj" in fmts:
                from ..exchange.lines import write_line_model, write_panel_obj
                with T("obj"):
                    write_panel_obj(path("obj"), fab)
                    if fab.beams is not None:
                        write_line_model(path("lines.json"), fab, unit=out_unit)
                written += ["obj"] + (["lines.json"] if fab.beams is not None else [])
        if "png" in fmts:
            from ..render import render_model
            with T("png"), status("rendering", progress_stream):
                under = _coverage.underlay(src)
                outline = src.outline if src.outline is None or factor == 1.0 else src.outline.scaled(factor)
                render_model(net, path("png"), layout=fab.layout if fab is not None else preview_layout,
                             underlay=None if under is None else under * factor,
                             clip=None if outline is None else outline.inside,
                             beams=bool(fab is not None and fab.beams is not None or preview_layout is not None),
                             members=True, size=opts.png_size,
                             **(opts.view if opts.view is not None
                                else src.design.view if src.design is not None else {}))
            written.append("png")
            if src.remesh is not None:
                from ..render import render_deviation
                with T("png"), status("rendering the deviation", progress_stream):
                    r = src.remesh
                    render_deviation(net, r.deviation.face_max * factor, path("deviation.png"), size=opts.png_size,
                                     unit=out_unit, **(opts.view or {}))
                written.append("deviation.png")
        if checker is not None:
            with T("step_check"), status("re-reading STEP", progress_stream):
                report["step_valid"], report["step_faces"] = checker.result()
                d = checker.details
                report["step_check"] = {k: d.get(k, []) for k in ("syntax", "names_missing", "names_unexpected")}
                report["step_check"].update({k: d[k] for k in ("solids", "solids_checked", "surface_faces",
                                                               "surface_faces_checked") if k in d})
                if "timings_s" in d:   # the check process's CPU seconds per stage (file, structure, occt)
                    report["step_check"]["cpu_s"] = d["timings_s"]
            checker = None
        report["files"] = [f"{name}.{e}" for e in written] + [f"{name}.report.json"]
        report["timings_s"] = {**src.timings, **T.t, "total": time.perf_counter() - t_all
                               + sum(src.timings.values())}
        with open(path("report.json"), "w", encoding="utf-8") as fh:
            json.dump(_jsonable(report), fh, indent=1, allow_nan=False)
            fh.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        for e in written + ["report.json"]:
            os.chmod(path(e), 0o666 & ~umask)  # temporary files are private; the results are not
        commit([(path(e), os.path.join(out_dir, f"{name}.{e}")) for e in written + ["report.json"]], tmp)
        shutil.rmtree(tmp, ignore_errors=True)
    except BaseException:
        if checker is not None:
            checker.kill()
        if solid_check is not None:
            solid_check.kill()
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if created:
            try:
                os.rmdir(out_dir)
            except OSError:
                pass
        exc = sys.exc_info()[1]
        if isinstance(exc, OSError) and tmp is not None and exc.filename and exc.errno is not None \
                and os.path.dirname(os.path.abspath(exc.filename)) == os.path.abspath(tmp):
            # the staging file is gone: name the output it was to become
            target = os.path.join(out_dir, os.path.basename(exc.filename))
            raise type(exc)(exc.errno, f"{exc.strerror}; nothing was written", target) from None
        raise
    report["out_dir"] = out_dir
    return report


#: resident memory per fabrication solid built as an OCCT shape and written to STEP (formats that
#: need OCCT shapes: brep, glb, stl), and the process's own
BYTES_PER_SOLID = 150e3
BASE_BYTES = 0.4e9
#: per solid written to STEP from its description (issue 17; measured on the 1k-patch grid:
#: 617 MB peak for 10,065 solids, 22 kB per solid above the base, plus the check process's copy
#: of the file, 7 kB per solid; twice that for margin)
BYTES_PER_RECORDED_SOLID = 60e3
#: the most panels a build accepts, whatever the memory
MAX_PANELS = 2_000_000


def _physical_memory() -> float:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 16e9


def estimate_panels(net, panels) -> int:
    """Panels a build with ``panels`` (a :func:`parse_panels` result) makes on ``net``, before any
    work: counts times patches, or for ``size=L`` the patches' chord lengths over ``L`` (a lower
    bound: arcs are longer than chords)."""
    counts, target = panels
    m = net.mesh.n_faces
    if target is None:
        cu, cv = (counts, counts) if not isinstance(counts, tuple) else counts
        return int(m) * int(cu) * int(cv)
    L = net.mesh.edge_lengths()
    fe = net.mesh.face_edges
    lu = np.maximum(L[fe[:, 0]], L[fe[:, 2]])
    lv = np.maximum(L[fe[:, 1]], L[fe[:, 3]])
    with np.errstate(over="ignore", invalid="ignore"):
        n = np.ceil(lu / target) * np.ceil(lv / target)
    total = float(np.sum(n))
    return int(min(total, 1e18)) if math.isfinite(total) else 10 ** 18


def check_model_size(net, panels, beams: str = "all", occ_solids: bool = True) -> int:
    """Refuse (:class:`CyclidicInputError`, exit 2) a build whose panels would exceed
    :data:`MAX_PANELS` or whose estimated memory exceeds this machine's; returns the estimate.
    ``occ_solids``: the solids are built as OCCT shapes (else written from their descriptions)."""
    n = estimate_panels(net, panels)
    per_panel = 1 + {"all": 2, "none": 0}.get(beams, 1)
    per_solid = BYTES_PER_SOLID if occ_solids else BYTES_PER_RECORDED_SOLID
    need = BASE_BYTES + n * per_panel * per_solid
    have = _physical_memory()
    if n > MAX_PANELS or need > have:
        what = "--panels" if panels[1] is None else f"--panels size={panels[1]:g}"
        raise CyclidicInputError(
            f"{what}: {n:,} panels on {net.mesh.n_faces} patches need about {need / 1e9:,.1f} GB "
            f"({per_panel} solids per panel, ~{per_solid / 1e3:.0f} kB each), more than "
            + (f"the {MAX_PANELS:,} panels a build accepts" if n > MAX_PANELS else
               f"this machine's {have / 1e9:.1f} GB") + "; use fewer panels", parameter="panels")
    return n


def _outputs(formats, src) -> list:
    """The extensions of every file a build with ``formats`` writes for ``src``."""
    out = [f for f in FORMATS if f in formats]
    if "png" in formats and src.remesh is not None:
        out.append("deviation.png")
    return out + ["report.json"]


def _check_out_dir(out_dir: str, given: str) -> None:
    """Refuse (exit 2) an ``--out`` that is not a directory or cannot be written, before any work."""
    if os.path.lexists(out_dir) and not os.path.isdir(out_dir):
        raise OutputError(f"--out {given}: exists and is not a directory", parameter="out")
    probe = out_dir
    while not os.path.lexists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise OutputError(f"--out {given}: {probe} is not a directory", parameter="out")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"--out {given}: {probe} is not writable", parameter="out")


def _staging(out_dir: str, name: str):
    """``(created, staging folder)``: make ``out_dir`` if needed and a private staging folder in it."""
    created = not os.path.exists(out_dir)
    tmp = None
    try:
        os.makedirs(out_dir, exist_ok=True)
        tmp = tempfile.mkdtemp(prefix=f".{name}.", suffix=".part", dir=out_dir)
        return created, tmp
    except BaseException as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if created:
            with contextlib.suppress(OSError):
                os.rmdir(out_dir)
        if isinstance(exc, OSError):
            raise OutputError(f"--out {out_dir}: cannot write there ({exc.strerror or exc})",
                              parameter="out") from None
        raise


def _occ_model(net, fab, name, T, report, stream, capping=None, jobs: int = 1, full_check: bool = False,
               regions=None, occ_shapes: bool = True, outline=None):
    from ..occ import Group, Model, build_shell
    with T("shell"), status("building faces", stream):
        shell = build_shell(net)
    report["surface_valid"] = bool(shell.is_valid())
    report["crease_angles_occ_rad"] = [float(c.angle) for c in shell.crease_edges]
    groups = list(shell.groups())
    trimmed = None
    if outline is not None and regions is None and capping is None:   # issue 24: trimmed at the outline
        from ..occ.trim import trim_shell
        with T("trim"), status("trimming at the outline", stream):
            trimmed = trim_shell(shell, outline)
            entry = trimmed.report()
        report["outline"] = entry
        report["surface_valid"] = bool(entry["valid"])
        report["surface_faces"] = len(trimmed.faces)
        groups = list(trimmed.groups())
        cov = report.get("coverage")
        if cov and cov.get("input_area") and math.isfinite(cov["input_area"]):   # measured on the OCCT faces
            inside = entry["area"] - entry["overhang_area"]
            cov["untrimmed_fraction"] = cov["fraction"]
            cov["fraction"] = inside / cov["input_area"]
            cov["covered_area"] = inside
            cov["overhang"] = entry["overhang_area"] / max(entry["area"], 1e-300)
            cov["source"] = "trimmed shell (OCCT areas)"
    if regions is not None:  # issue 11 item 5: the surface as groups per region and the seams
        from ..occ.regions import regions_groups
        with T("shell"):
            groups = regions_groups(regions, report)
    if capping is not None:  # issue 11: cap faces sharing the openings' loop edges, group "caps"
        from ..occ.caps import cap_shell
        with T("caps"), status("capping the openings", stream):
            try:
                capped = cap_shell(shell, *capping)
            except ValueError as err:  # a cap that misses its arcs: named, never put in silently
                raise OpeningsBuildError(str(err), parameter="caps") from None
        report["openings"]["capped_shell_valid"] = bool(capped.is_valid())
        groups = list(capped.groups())
        if fab is not None and fab.panels is not None:  # planar cap panels (cyclidic_cad.fabrication.caps)
            from ..fabrication.caps import cap_parts
            from ..occ import solids as S
            cp = cap_parts(fab, *capping)
            shapes = [S.planar_solid(cp.panels, i) for i in range(len(cp.panels))]
            report["openings"]["cap_panels"] = {**cp.report(), "invalid": sum(not S.is_valid(x) for x in shapes)}
            groups.append(Group("cap_panels", shapes, color=(0.60, 0.78, 0.92), names=list(cp.panels.names),
                                description=cp.panels))
    n_surface = len(groups)
    if fab is not None:
        from ..fabrication.model import COLORS
        from ..occ import solids as S
        items, described = [], []
        parts = [("panels", fab.panels, S.planar_solid), ("beams", fab.beams, S.planar_solid),
                 ("members", fab.members, S.member_solid), ("nodes", fab.nodes, S.node_solid)]
        cut_groups = []
        if trimmed is not None:   # issue 24: parts inside kept, parts across the outline cut by it, the rest dropped
            with T("trim"), status("cutting the parts at the outline", stream):
                parts, cut_groups, entry, trimmed_fab = _trim_parts(parts, trimmed, fab)
            report["_trimmed_fabrication"] = trimmed_fab
            report["outline"]["parts"] = entry
            # the STEP check counts as surface every shape with a B-spline face: the cut parts' cuts lie
            # on the curtain's B-spline surfaces
            report["surface_faces"] += sum(_count_faces(x) for _, shapes, _ in cut_groups for x in shapes
                                           if _has_bspline_face(x))
            for key in ("panels", "beams", "members", "nodes"):
                if key in entry:
                    report[key] = entry[key]["whole"] + entry[key]["cut"]
        for gname, obj, fn in parts:
            if obj is not None and len(obj):
                if not occ_shapes:
                    described.append((gname, obj))   # written from the description, checked in the STEP re-read
                else:
                    items.append((gname, obj, fn))
        total = sum(len(o) for _, o, _ in items)
        # issue 17: a stated sample of the solids checked by forked workers while this process
        # builds the solids and writes the STEP file; forked before the OCCT solids exist (less
        # memory shared copy-on-write: measured 2-3 s of page copies at 10k solids otherwise)
        from . import parallel
        pending = None
        if jobs > 1 and sum(len(parallel.solid_sample(len(o), g, full_check)) for g, o, _ in items) \
                >= parallel.MIN_PARALLEL:
            with T("solid_check"):
                pending = parallel.start_check_solids(items, jobs, full_check)
        for gname, obj in described:
            groups.append(Group(gname, None, color=COLORS[gname], names=list(obj.names), description=obj))
        with T("solids"), Progress("solids", total, stream=stream) as bar:
            invalid = 0
            for gname, obj, fn in items:
                shapes = []
                for i in range(len(obj)):
                    shapes.append(fn(obj, i))
                    bar.advance()
                groups.append(Group(gname, shapes, color=COLORS[gname], names=list(obj.names),
                                    description=obj))
        for gname, shapes, names in cut_groups:
            groups.append(Group(f"{gname}_cut", shapes, color=COLORS[gname], names=names))
        order = {g: k for k, g in enumerate(("panels", "panels_cut", "beams", "beams_cut", "members", "members_cut",
                                             "nodes"))}
        groups[n_surface:] = sorted(groups[n_surface:], key=lambda g: order[g.name])
        if pending is None:  # one job (or little to check): the solids just built, here
            with T("solid_check"):
                pending = parallel.start_check_solids(items, 1, full_check,
                                                      {g.name: g.shapes for g in groups[n_surface:]
                                                       if g.shapes is not None})

        def solid_check_done():
            with T("solid_check"), status("checking solids", stream):
                chk = pending.result()
            report["invalid_solids"] = int(invalid + len(chk["invalid"]))
            report["solid_check"] = {"checked": chk["checked"], "total": chk["total"], "full": chk["full"],
                                     "jobs": chk["jobs"], "invalid": [f"{g}[{i}]" for g, i in chk["invalid"][:20]],
                                     # their solids are not built: the STEP re-read checks the written ones
                                     "from_step_records": [g for g, _ in described]}
        solid_check_done.kill = pending.kill
        return Model(name, groups), solid_check_done
    return Model(name, groups), None


def _has_bspline_face(shape) -> bool:
    from OCP.BRep import BRep_Tool
    from OCP.GeomAdaptor import GeomAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_BSplineSurface
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    while ex.More():
        if GeomAdaptor_Surface(BRep_Tool.Surface_s(TopoDS.Face_s(ex.Current()))).GetType() == GeomAbs_BSplineSurface:
            return True
        ex.Next()
    return False


def _trim_parts(parts, trimmed, fab):
    """``(parts, cut_groups, entry, trimmed_fabrication)``: each ``(name, obj, fn)`` of ``parts``
    with ``obj`` reduced to the parts wholly inside ``trimmed.outline``; ``cut_groups``:
    ``(name, shapes, names)`` of the parts it crosses, cut at it in OCCT (in this process);
    ``entry``: counts per group for the report; the
    :class:`~cyclidic_cad.fabrication.trim.TrimmedFabrication` of ``fab`` (what the cutting list
    and sheets list)."""
    from ..fabrication.trim import TrimmedFabrication, classify_parts, part_points
    out, cut_groups, entry, whole, cut_parts = [], [], {}, {}, {}
    h = trimmed.depth
    for gname, obj, fn in parts:
        if obj is None or not len(obj):
            out.append((gname, obj, fn))
            continue
        c = classify_parts(obj, trimmed.outline)
        reach = 0.0
        if len(c.crossing):
            P = part_points(obj.subset(c.crossing))
            reach = float(np.linalg.norm(np.ptp(P, axis=1), axis=1).max())
        job = (obj, fn, trimmed.outline, max(h, reach), SPACING_FRACTION * h, gname)
        results = _cut_chunk(job, np.asarray(c.crossing, dtype=np.int64)) if len(c.crossing) else []
        kept = [(s, obj.names[int(i)], int(i), cp) for i, (s, cp) in zip(c.crossing, results) if cp is not None]
        slivers = sum(1 for _, cp in results if cp == "sliver")
        kept = [k for k in kept if k[3] != "sliver"]
        whole[gname] = c.inside
        cut_parts[gname] = [k[3] for k in kept]
        if kept:
            cut_groups.append((gname, [k[0] for k in kept], [k[1] for k in kept]))
        entry[gname] = {"whole": int(len(c.inside)), "cut": len(kept),
                        "removed": int(len(c.outside) + len(c.crossing) - len(kept)), "slivers_dropped": slivers}
        out.append((gname, obj.subset(c.inside), fn))
    return out, cut_groups, entry, TrimmedFabrication(fab, whole, cut_parts)


def _cut_chunk(job, idx):
    """``[(shape or None, CutPart | "sliver" | None)]`` of the parts ``idx`` of ``job``: built,
    cut at the outline, measured; a piece under :data:`SLIVER` of its part (its volume, or a
    panel's face at the lower offset) is a ``"sliver"``."""
    from ..occ.trim import cut_solids, solid_volume
    obj, fn, outline, depth, spacing, gname = job
    shapes = [fn(obj, int(i)) for i in idx]
    out = []
    for s, i, w in zip(cut_solids(shapes, outline, depth=depth, spacing=spacing), idx, shapes):
        if s is None:
            out.append((None, None))
            continue
        if solid_volume(s) < SLIVER * solid_volume(w):
            out.append((None, "sliver"))
            continue
        cp = _cut_part(gname, obj, s, obj.names[int(i)], int(i))
        if gname == "panels" and cp.area is not None:
            V = obj.vertices[int(i)]
            if cp.area < SLIVER * 0.5 * float(np.linalg.norm(np.cross(V[2] - V[0], V[3] - V[1]))):
                out.append((None, "sliver"))
                continue
        out.append((s, cp))
    return out


def _cut_part(gname, obj, shape, name, i):
    """The :class:`~cyclidic_cad.fabrication.trim.CutPart` of a part cut at the outline: its
    volume, and for a panel its bottom face (the lower panel offset) as cut."""
    from ..fabrication.trim import CutPart
    from ..occ.trim import face_area, face_on_plane, solid_volume, wire_points
    kind = gname[:-1]
    if gname != "panels":
        return CutPart(name, kind, i, solid_volume(shape))
    size = float(np.linalg.norm(np.ptp(obj.vertices[i], axis=0)))
    F = face_on_plane(shape, obj.planes[i][obj.face_names.index("bottom")], 1e-7 * max(size, 1.0))
    if F is None:
        return CutPart(name, kind, i, solid_volume(shape))
    return CutPart(name, kind, i, solid_volume(shape), face_area(F), wire_points(F))


#: a part cut at the outline to less than this share of its volume is dropped (a sliver)
SLIVER = 1e-3
#: the parts' curtain interpolates the outline's points this fraction of a net edge apart
SPACING_FRACTION = 0.25


class _StepCheck:
    """:mod:`cyclidic_cad.cli.stepcheck` in a child process, started by :func:`start_step_check`
    (by the build command before it loads the source: the check imports numpy and OCCT, about
    1 s of CPU, while the source is loaded or remeshed and the net and the fabrication are made)
    and told which file to check by :meth:`go`."""

    def __init__(self):
        import subprocess
        import sys
        # one BLAS thread: the check needs none, and idle BLAS threads spin on the core the build uses
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
        self.proc = subprocess.Popen([sys.executable, "-m", "cyclidic_cad.cli.stepcheck", "--stdin"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     preexec_fn=child_dies_with_parent, env=env,
                                     cwd=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))

    def go(self, path, expected_faces: int, surface_faces: int, names_file: str | None = None,
           full: bool = False, manifest: str | None = None):
        self.expected = int(expected_faces)
        args = [path, str(int(surface_faces)), names_file or "-"] + (["--full"] if full else []) \
            + ([f"--manifest={manifest}"] if manifest else [])
        self.proc.stdin.write(json.dumps(args) + "\n")
        self.proc.stdin.flush()   # communicate() closes it

    def result(self):
        out, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise RuntimeError(f"re-reading the STEP file failed: {err.strip().splitlines()[-1] if err.strip() else ''}")
        res = json.loads(out.strip().splitlines()[-1])
        self.details = res
        return bool(res["read"] and res["valid"] and res["faces"] == self.expected), int(res["faces"])

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x
