"""``build``/``check`` with ``--seams``: a quad mesh split along seams into regions
(:mod:`cyclidic_cad.regions`, docs/regions.md).

``build`` circularizes the mesh with the seam-matching rows (``--no-seam-matching``: without
them, and the gaps are reported), builds one net per region, the OCCT shell
(:mod:`cyclidic_cad.occ.regions`) and writes ``NAME.step`` (groups ``region 0``, ...,
``seams``, ``seam gaps``) and ``NAME.report.json`` (entry ``regions``: per seam edge its gap,
tangent residual, shared flag and crease angle).  When every seam is shared the regions are one
net with the seams as creases (:meth:`~cyclidic_cad.regions.RegionsResult.as_net`), and ``build``
runs the normal fabrication on it (panels, beams, members, nodes, clash check, every format),
the surface's STEP groups per region; otherwise only the surface is built and ``not_built`` and
``not_built_reason`` say why.
"""
from __future__ import annotations

import json
import math
import os
import time

from ..errors import CyclidicInputError

__all__ = ["add_args", "seams_option", "run_build", "run_check"]


def add_args(p):
    p.add_argument("--seams", default=None, metavar="V0,V1,...;W0,W1,...|FILE.json",
                   help="split a quad mesh along these vertex paths (0-based) into regions, each with its own frame "
                   "(docs/regions.md); a .json file holds a list of paths or {\"seams\": [...], \"angles_deg\": [...]}")
    p.add_argument("--seam-angles", default=None, metavar="DEG[,DEG...]",
                   help="with --seams: crease angle (degrees) with which the frame crosses each seam, one for all "
                   "or one per seam (default 0)")
    p.add_argument("--no-seam-matching", dest="seam_matching", action="store_false",
                   help="with --seams: circularize without the seam-matching rows (the gaps are reported)")


def seams_option(args):
    """``(seams, angles in radians or None)`` from ``--seams`` and ``--seam-angles``."""
    from ..regions import parse_seams
    text = str(args.seams)
    angles = None
    if text.lower().endswith(".json"):
        if not os.path.isfile(text):
            raise CyclidicInputError(f"--seams {text}: no such file", parameter="seams")
        with open(text, encoding="utf-8") as fh:
            try:
                data = json.load(fh)
            except ValueError as exc:
                raise CyclidicInputError(f"--seams {text}: not JSON ({exc})", parameter="seams") from None
        if isinstance(data, dict):
            angles = data.get("angles_deg")
            data = data.get("seams")
        if not (isinstance(data, list) and data and all(isinstance(s, list) for s in data)):
            raise CyclidicInputError(f"--seams {text}: expected a list of vertex index lists", parameter="seams")
        seams = parse_seams(";".join(",".join(str(v) for v in s) for s in data))
    else:
        seams = parse_seams(text)
    if args.seam_angles is not None:
        try:
            angles = [float(x) for x in str(args.seam_angles).split(",")]
        except ValueError:
            raise CyclidicInputError(f"--seam-angles must be degrees separated by commas, got {args.seam_angles!r}",
                                     parameter="seam-angles") from None
    if angles is not None:
        if not all(math.isfinite(a) for a in angles):
            raise CyclidicInputError("--seam-angles must be finite", parameter="seam-angles")
        angles = [math.radians(a) for a in angles]
    return seams, angles


def _regions(args, tol):
    from ..optimize import circularize
    from ..regions import build_regions
    from .pipeline import load
    if getattr(args, "openings", None) is not None:
        raise CyclidicInputError("--seams and --openings are two answers to irregular vertices: give one",
                                 parameter="seams")
    src = load(args.source, dict(args.sets), circularize=False)
    if src.kind in ("json", "template"):
        raise CyclidicInputError(f"--seams applies to quad meshes (.obj/.off/.ply/.stl), not to {args.source}",
                                 parameter="seams")
    seams, angles = seams_option(args)
    mesh = src.spec.mesh
    t0 = time.perf_counter()
    if args.seam_matching:
        res = build_regions(mesh, seams, seam_angles=angles, match_seams=True, tol=tol)
    else:
        if not bool((mesh.circularity_residuals() <= tol.circularity).all()):
            mesh = circularize(mesh, tol=tol).raise_if_failed().mesh
        res = build_regions(mesh, seams, seam_angles=angles, tol=tol)
    if not res.converged:
        raise CyclidicInputError(f"{args.source}: {res.message}", parameter="seams")
    return src, res, time.perf_counter() - t0


def _print(res, out):
    out.write(f"  {res.message}\n")
    sp = res.split
    for k in res.not_shared.tolist():
        a, b = sp.vertex_pair(k)
        out.write(f"  seam {int(sp.seam[k])} edge {a}-{b} (regions {sp.region_pair[k, 0]}|{sp.region_pair[k, 1]}): "
                  f"GAP {res.gap[k]:.3g}, tangent residual {res.residual[k]:.2e}\n")


def run_check(args, out, tol):
    _, res, dt = _regions(args, tol)
    _print(res, out)
    net, why = _combined(res, tol)
    out.write(f"  one net: {len(net.creases)} seam creases, frame closure {net.closure_error:.2g}\n" if net is not None
              else f"  not one net: {why}\n")
    out.write(f"regions ok ({dt:.2f} s)\n")
    return 0


def _combined(res, tol):
    """``(net, None)`` when the regions are one net (every seam shared, the frame closes round
    every corner), else ``(None, why)``."""
    from ..errors import CyclidicInputError as _E
    from ..regions import RegionsNotSharedError
    try:
        return res.as_net(tol), None
    except RegionsNotSharedError as err:
        return None, str(err)
    except _E as err:                           # e.g. the frame does not close round a corner
        return None, f"the regions are not one net: {err}"


def run_build(args, out, tol, opts=None):
    """``build --seams``: when every seam is shared the regions are one net with the seams as
    creases (:meth:`RegionsResult.as_net`), fabricated by the normal build (``opts``: its
    :class:`~cyclidic_cad.cli.pipeline.BuildOptions`) with the surface's STEP groups per region;
    otherwise the surface STEP of the regions and the report, ``not_built`` saying why."""
    t0 = time.perf_counter()
    if opts is not None and opts.fair:
        raise CyclidicInputError("--fair with --seams: the regions' frames are fixed by the seams", parameter="fair")
    src, res, dt = _regions(args, tol)
    unit = src.spec.unit if src.spec.unit in ("m", "mm") else "m"
    if args.unit is not None and args.unit != unit:
        raise CyclidicInputError(f"--unit {args.unit} with --seams: the regions are built in the input's unit ({unit}); "
                                 "scale the mesh instead", parameter="unit")
    net, why = _combined(res, tol)
    if net is not None and opts is not None:
        return _fabricated(args, out, src, res, net, dt, opts, t0)
    return _surface_only(args, out, src, res, dt, t0, unit, why)


def _fabricated(args, out, src, res, net, dt, opts, t0):
    from dataclasses import replace

    from ..mesh_io import NetSpec
    from .pipeline import Source, build
    name = args.name or os.path.splitext(os.path.basename(args.source))[0]
    spec = NetSpec(net.mesh, net.frame, list(net.creases), unit=src.spec.unit, name=name)
    fsrc = Source(spec, src.kind, src.path, regions=res, timings={**src.timings, "regions": dt})
    fsrc.notes["regions"] = {**res.report(), "as_net": {
        "creases": [{"edges": [list(e) for e in c.edges], "angle_deg": math.degrees(c.angle)} for c in net.creases],
        "closure_error": float(net.closure_error)}}
    from ..fabrication import FabricationError, PanelLayoutError
    try:
        rep = build(fsrc, replace(opts, name=name))
    except (FabricationError, PanelLayoutError) as err:   # nothing written (build cleans up): the surface, and why
        unit = src.spec.unit if src.spec.unit in ("m", "mm") else "m"
        return _surface_only(args, out, src, res, dt, t0, unit,
                             f"the regions are one net ({len(net.creases)} seam creases), but its fabrication failed: "
                             f"{err}", net)
    if not args.quiet:
        _print(res, out)
        out.write(f"{name}: {res.split.n_regions} regions as one net, {rep['patches']} patches, {len(net.creases)} seam "
                  f"creases ({rep['crease_edges']} crease edges), {rep['panels']} panels, {rep['beams']} beams, "
                  f"{rep['members']} members, {rep['nodes']} nodes; {_coverage_phrase(rep['coverage'])}\n")
        out.write(f"  panel planarity {rep['max_panel_planarity']:.3g}, node torsion {rep['max_node_torsion_rad']:.3g} rad, "
                  f"shell valid {rep.get('shell_valid')}, step_valid {rep.get('step_valid')}\n")
        if "twisted_beams" in rep:
            out.write(f"  {rep['twisted_beams']['message']}\n")
        if "clashes" in rep:
            out.write(f"  clashes: {rep['clashes']['overlapping_pairs']} overlapping pairs\n")
        out.write(f"  wrote {', '.join(os.path.join(rep['out_dir'], f) for f in rep['files'])} in "
                  f"{time.perf_counter() - t0:.2f} s\n")
    ok = rep.get("shell_valid") and rep.get("step_valid") is not False and not rep.get("invalid_solids")
    return 0 if ok else 1


def _regions_coverage(res) -> dict:
    """The report's ``coverage`` of the regions' surface: the input faces lying in a region."""
    from types import SimpleNamespace

    from .coverage import measure
    return measure(SimpleNamespace(remesh=None, openings=None, regions=res)).as_dict()


def _coverage_phrase(c):
    from .coverage import report_phrase
    return report_phrase(c)


def _surface_only(args, out, src, res, dt, t0, unit, why, net=None):
    from ..atomic import atomic_write_text
    from ..occ import Model, export_step, read_step
    from ..occ.regions import build_regions_shell
    name = args.name or os.path.splitext(os.path.basename(args.source))[0]
    os.makedirs(args.out, exist_ok=True)
    shape = build_regions_shell(res)
    step = os.path.join(args.out, f"{name}.step")
    export_step(step, Model(name, shape.groups()), unit=unit)
    back = read_step(step, unit=unit)
    skipped = [f for f in args.format.split(",") if f.strip() and f.strip() != "step"]
    rep = {"name": name, "source": args.source, "unit": unit, "regions": res.report(),
           "shell_valid": shape.is_valid(), "shells": len(shape.shells), "seam_edges_shared": len(shape.seam_edges),
           "seam_gap_edges": len(shape.gap_edges),
           "seam_angles_deg_occ": [math.degrees(s.angle) for s in shape.seam_edges],
           "step_groups": sorted(back.groups), "not_built": skipped + ["panels", "beams", "members"],
           "not_built_reason": why,
           "coverage": _regions_coverage(res),
           **({} if net is None else {"as_net": {"creases": len(net.creases), "closure_error": float(net.closure_error)}}),
           "timings_s": {"regions": dt, "total": time.perf_counter() - t0}}
    atomic_write_text(os.path.join(args.out, f"{name}.report.json"), json.dumps(rep, indent=1, allow_nan=False) + "\n")
    if not args.quiet:
        _print(res, out)
        out.write(f"{name}: {res.split.n_regions} regions, {sum(len(r.faces) for r in res.split.regions)} patches, "
                  f"{len(shape.seam_edges)} shared seam edges (C0), {len(shape.gap_edges)} seam edges with a gap; "
                  f"shell valid {rep['shell_valid']}\n")
        out.write(f"  only the surface is built (panels, beams, members and the formats {','.join(skipped) or '-'} are "
                  f"not made): {why}\n")
        rpath = os.path.join(args.out, name + ".report.json")
        out.write(f"  wrote {step}, {rpath} in {rep['timings_s']['total']:.2f} s\n")
    return 0 if rep["shell_valid"] else 1
