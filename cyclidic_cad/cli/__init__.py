"""``cyclidic-cad``: the command line.

::

    cyclidic-cad templates                    # the built-in designs
    cyclidic-cad build marignane_hangar       # -> out/marignane_hangar.step, .report.json, .png
    cyclidic-cad build my_net.json --panels 4x3 --format step,glb,png,csv --unit mm
    cyclidic-cad check my_mesh.obj            # per-face residuals and any problem
    cyclidic-cad circularize rough.obj circular.obj --mode planar
    cyclidic-cad freecad-install

Exit status: 0 success, 2 bad input (one message on stderr naming the file and the face, edge,
vertex or parameter), 1 internal error.  See ``docs/cli.md``.
"""
from __future__ import annotations

import math
import os
import sys

from ..errors import CyclidicInputError

__all__ = ["main", "parser"]

PROG = "cyclidic-cad"


class _BadInput(Exception):
    """Raised by the argument parser instead of exiting (so main() owns the exit status)."""


def _parser_class():
    """The argument parser class (argparse is imported here, not with the module: ``import
    cyclidic_cad.cli`` must stay light so that the program's signal handlers come first)."""
    import argparse

    class _Parser(argparse.ArgumentParser):
        def error(self, message):
            raise _BadInput(f"{self.prog}: {message}")
    return _Parser


def _set_pair(text):
    if "=" not in text:
        import argparse
        raise argparse.ArgumentTypeError(f"--set needs NAME=VALUE, got {text!r}")
    k, v = text.split("=", 1)
    if not k.strip():
        import argparse
        raise argparse.ArgumentTypeError(f"--set needs NAME=VALUE, got {text!r}")
    return k.strip(), v.strip()


def parser():
    """The ``cyclidic-cad`` argument parser (``argparse.ArgumentParser``)."""
    import argparse

    from .pipeline import FORMATS
    _Parser = _parser_class()
    p = _Parser(prog=PROG, description="Fabrication-aware architectural geometry: circular quad meshes -> "
                "generalized cyclidic nets with exact creases -> exact Dupin-cyclide NURBS, planar panels, "
                "torsion-free beams -> STEP.",
                epilog="Exit status: 0 success, 2 bad input, 1 internal error.  Details: docs/cli.md")
    from .. import __version__
    p.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    t = sub.add_parser("templates", help="list the built-in designs (one line each)",
                       description="List the built-in designs; with a NAME, its parameters and defaults.")
    t.add_argument("name", nargs="?", help="show the parameters of this template")

    b = sub.add_parser("build", help="build a template, a JSON net or an OBJ mesh into STEP, report and picture",
                       description="Build the whole model (surface, creases, panels, beams, members) of SOURCE and "
                       "write NAME.step, NAME.report.json, NAME.png and the other formats asked for into DIR.")
    b.add_argument("source", metavar="SOURCE", help="a template name (see 'templates'), a .json net file, a mesh "
                   "(.obj/.off/.ply/.stl: quad meshes are circularized, triangle meshes and quad meshes off the "
                   "curvature lines are remeshed along them) or a CAD face (.step/.iges/.brep, remeshed)")
    b.add_argument("--set", dest="sets", metavar="NAME=VALUE", action="append", type=_set_pair, default=[],
                   help="override a template parameter (repeatable)")
    b.add_argument("--out", default="out", metavar="DIR", help="output directory (default: ./out)")
    b.add_argument("--name", default=None, help="base name of the files (default: the template or file name)")
    b.add_argument("--unit", choices=("m", "mm"), default=None,
                   help="length unit of the output files (default: the input's unit; coordinates are scaled)")
    b.add_argument("--panels", default=None, metavar="N|NUxNV|size=L|none",
                   help="panels per patch (N, or NU x NV), or the longest panel edge L (input units), or none "
                   "(default: the template's choice, 2 for files)")
    b.add_argument("--beams", default="all", choices=("all", "none", "boundaries", "interior", "u", "v"),
                   help="which panel edges get straight beams (default: all)")
    b.add_argument("--no-members", dest="members", action="store_false", help="no curved members on patch arcs")
    b.add_argument("--nodes", default="none", choices=("none", "net", "all"), help="node cylinders (default: none)")
    b.add_argument("--fair", action="store_true", help="replace the input's frame by the fair frame")
    b.add_argument("--format", default="step,png", metavar="LIST",
                   help=f"comma-separated output formats among {','.join(FORMATS)} (default: step,png; the report is "
                   "always written)")
    b.add_argument("--panel-thickness", type=float, default=None, metavar="M",
                   help="panel thickness in metres (default: half the beam width)")
    b.add_argument("--beam-height", type=float, default=None, metavar="M",
                   help="beam and member height in metres (default: 2.5 x the beam width)")
    b.add_argument("--beam-width", type=float, default=None, metavar="M",
                   help="beam and member width in metres (default: 0.08 x the shortest panel edge)")
    b.add_argument("--check-clashes", action="store_true",
                   help="check every pair of fabrication solids for overlap (OCCT Booleans); counts in the report")
    b.add_argument("--min-coverage", default="0.9", metavar="F",
                   help="refuse (exit 2, nothing written) a net covering less than this fraction of the input's area "
                   "(all faces of a CAD file; default: 0.9; 0 accepts any net); see docs/build.md, Coverage")
    _remesh_args(b)
    _openings_args(b)
    _regions_args(b)
    b.add_argument("--png-size", default="960x640", metavar="WxH", help="size of the picture (default: 960x640)")
    b.add_argument("--view", default=None, metavar="AZ,EL",
                   help="camera azimuth and elevation of the picture in degrees (default: the template's, or -55,28)")
    b.add_argument("--no-step-check", dest="check_step", action="store_false",
                   help="do not re-import the STEP file to check it")
    b.add_argument("--preview", action="store_true",
                   help="the surface, the panel layout and the picture only (NAME.png, NAME.report.json): no "
                   "beams, members or solids, no OCCT")
    b.add_argument("--jobs", "-j", type=int, default=None, metavar="N",
                   help="worker processes for the checks of OCCT-built solids (brep, glb, stl; default: every "
                   "core; 1: serial); the STEP check always runs in its own process")
    b.add_argument("--full-check", action="store_true",
                   help="check every OCCT-built solid, and parse the whole written STEP file and read back its "
                   "whole surface and every solid (default: a stated sample, see docs/build.md)")
    b.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")

    c = sub.add_parser("check", help="validate an input and print per-face residuals and any problem",
                       description="Validate SOURCE (template, .json or .obj): mesh topology, per-face "
                       "circularity and planarity residuals, frame, creases and patches.")
    c.add_argument("source", metavar="SOURCE")
    c.add_argument("--set", dest="sets", metavar="NAME=VALUE", action="append", type=_set_pair, default=[],
                   help="override a template parameter (repeatable)")
    c.add_argument("--all", action="store_true", help="print every face (default: at most 40, worst first)")
    _openings_args(c)
    _regions_args(c)

    z = sub.add_parser("circularize", help="move the vertices of a quad mesh (OBJ, OFF, PLY, STL) until it is "
                       "circular (or planar, or conical)",
                       description="Optimise IN (cyclidic_cad.optimize) and write OUT.obj; reports per-face "
                       "residuals and displacements, and fails (exit 2) naming the worst face if it does not "
                       "converge.", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    z.add_argument("input", metavar="IN", help="a quad mesh: .obj, .off, .ply or .stl")
    z.add_argument("output", metavar="OUT.obj")
    z.add_argument("--mode", choices=("circular", "planar", "conical"), default="circular")
    z.add_argument("--boundary", choices=("free", "fixed", "sliding"), default="free")
    z.add_argument("--closeness", type=float, default=1.0, help="weight of staying close to the input")
    z.add_argument("--fairness", type=float, default=0.01, help="weight of the fairness term")
    z.add_argument("--max-iter", type=int, default=200)

    r = sub.add_parser("remesh", help="remesh a surface or mesh along its curvature lines into a circular quad mesh",
                       description="Lay quads along the curvature lines of IN (a CAD face .step/.iges/.brep, or a "
                       "mesh .obj/.off/.ply/.stl fitted by a smooth surface first) -- by its principal cross field or "
                       "by traced lines (--lines) --, circularize them, fit the net's frame to the surface and measure the net's distance from IN. "
                       "Writes OUT (.json: the net input format with the fitted frame; .obj: the mesh only).")
    r.add_argument("input", metavar="IN")
    r.add_argument("--out", required=True, metavar="OUT.json|OUT.obj", help="the circular mesh")
    r.add_argument("--target", type=float, default=None, metavar="L",
                   help="edge length in IN's units (default: IN's mean edge length, or 1/20 of a CAD face's size)")
    r.add_argument("--face", default="0", help="which face of a CAD file: index or name (default: 0)")
    r.add_argument("--boundary", choices=("inside", "cover"), default="inside",
                   help="quads inside IN's outline, or covering it (overhanging by up to one quad)")
    r.add_argument("--lines", choices=("auto", "field", "trace"), default="auto",
                   help="how the quads are laid: field (the principal cross field over the whole input), trace "
                   "(curvature lines traced from two central lines; stop at umbilics), auto (default)")
    r.add_argument("--report", default=None, metavar="R.json", help="also write the remesh report as JSON")

    f = sub.add_parser("freecad-install", help="install the FreeCAD workbench into FreeCAD's Mod folder",
                       description="Link (or copy) the cyclidic_cad FreeCAD workbench into FreeCAD's Mod folder.")
    f.add_argument("--mod-dir", default=None, help="FreeCAD Mod folder (default: asked from FreeCAD)")
    f.add_argument("--copy", action="store_true", help="copy instead of linking")
    f.add_argument("--uninstall", action="store_true", help="remove the workbench")
    from .structure import add_parsers as _structure_parsers
    _structure_parsers(sub, _set_pair)
    return p


def _remesh_args(p):
    p.add_argument("--remesh", choices=("auto", "always", "never"), default="auto",
                   help="remesh along the curvature lines: auto (CAD faces, non-quad meshes and quad meshes off the "
                   "principal directions), always, never (default: auto)")
    p.add_argument("--target", type=float, default=None, metavar="L",
                   help="edge length for remeshing, in the input's units (default: the input's mean edge length)")
    p.add_argument("--face", default="0", help="which face of a CAD file: index or name (default: 0)")
    p.add_argument("--outline", default=None, metavar="input|none|FILE",
                   help="where the net ends: input (a remeshed input is covered and the net trimmed exactly at its "
                   "outline: the patches it crosses keep their exact surfaces, cut by it; default), FILE (a footprint, "
                   ".json points, .dxf closed polylines/circles/splines or the closed curves of a .step/.iges/.brep file, in the "
                   "model's units: any net is trimmed at "
                   "its vertical prism), none (whole quads only, as --boundary lays them)")
    p.add_argument("--boundary", choices=("inside", "cover"), default=None,
                   help="remeshing with --outline none: quads inside the input's outline (a staircase of whole "
                   "quads), or covering it (overhanging by up to one quad) (default: inside; --boundary alone means "
                   "--outline none)")
    p.add_argument("--lines", choices=("auto", "field", "trace"), default="auto",
                   help="remeshing: how the quads are laid: field (the principal cross field over the whole input, "
                   "through umbilics), trace (curvature lines traced from two central lines; they stop at umbilics), "
                   "auto (the field; the traced lines too where it fails or has no singularity, kept where they "
                   "cover as much; default)")


def _openings_args(p):
    p.add_argument("--openings", default=None, metavar="auto|V1,V2,...",
                   help="open a quad mesh around its irregular vertices (auto) or these vertices (0-based, as "
                   "'check' names them) and close the frame around each opening (docs/openings.md)")
    p.add_argument("--caps", choices=("sphere", "plane", "none"), default="sphere",
                   help="with --openings: close each opening by an exact spherical (or planar) cap sharing its "
                   "boundary arcs, or leave it open (default: sphere)")
    p.add_argument("--shrink-openings", type=float, default=None, metavar="L",
                   help="with --openings and --caps sphere: refine around each opening and fill it with rings of "
                   "circular quads until it is at most L metres across (docs/openings.md, Shrinking)")


def _regions_args(p):
    from .regions import add_args   # --seams (issue 11 item 5, docs/regions.md)
    add_args(p)


def _openings_option(args):
    """``--openings``: None, ``"auto"`` or a tuple of vertex indices."""
    text = getattr(args, "openings", None)
    if text is None:
        return None
    t = str(text).strip().lower()
    if t == "auto":
        return "auto"
    try:
        vs = tuple(int(x) for x in t.split(","))
        if not vs or min(vs) < 0:
            raise ValueError
    except ValueError:
        raise CyclidicInputError(f"--openings must be 'auto' or comma-separated vertex indices (0-based), got "
                                 f"{text!r}", parameter="openings") from None
    return vs


def _remesh_options(args):
    from .pipeline import RemeshOptions
    t = args.target
    if t is not None and not (math.isfinite(t) and t > 0):
        raise CyclidicInputError(f"--target must be a positive length, got {t}", parameter="target")
    face = int(args.face) if str(args.face).lstrip("-").isdigit() else args.face
    boundary, outline = getattr(args, "boundary", None), getattr(args, "outline", None)
    if outline == "input" and boundary == "inside":
        raise CyclidicInputError("--boundary inside keeps whole quads inside the outline, --outline input trims the net "
                                 "at it: give one of them", parameter="boundary")
    if outline is None:
        outline = "none" if boundary is not None else "input"
    return RemeshOptions(getattr(args, "remesh", "auto"), t, face, boundary or "inside",
                         getattr(args, "lines", "auto"), outline)


def _remesh_summary(rep) -> str:
    d = rep["deviation"]
    how = "by the principal cross field" if rep.get("method") == "cross field" else "by traced lines"
    sing = ""
    if rep.get("method") == "cross field" and rep.get("singularities"):
        sing = (f"  {rep['singularities']} singularities of the field (where a quad mesh along it needs irregular "
                f"vertices): the net is cut open from each to the outline ({rep['cuts']} cuts, "
                f"{rep['cut_length']:.3g} long in all)\n")
    cover = "covering the outline" if rep.get("boundary") == "cover" else "inside the outline"
    trim = ""
    if rep.get("outline_refused"):
        trim = f"  not trimmed at the outline: {rep['outline_refused']}\n"
    return (f"  remeshed along curvature lines {how} ({rep.get('reason', '')}): {rep['faces']} faces {cover}, target "
            f"edge {rep['target_edge']:.4g}, coverage {100 * rep['coverage']:.1f} % of the input's area\n{sing}{trim}"
            f"  corners {rep['max_corner_error_deg_before_circularize']:.2f} deg from 90 before circularizing; "
            f"deviation from the input max {d['max']:.3g} (input units; {100 * d['max_relative']:.3g} % of its size), mean "
            f"{d['mean']:.3g}\n")


# ---------------------------------------------------------------------- messages
def _message(exc: CyclidicInputError, source: str | None) -> str:
    msg = str(exc)
    where = exc.where
    path = getattr(exc, "path", None)
    prefix = ""
    if source and not msg.startswith(source) and not (path and msg.startswith(path)):
        prefix = f"{source}: "
    if where and exc.parameter == "source" and exc.face is None and exc.edge is None and exc.vertex is None:
        where = ""
    if where:
        parts = where.split(", ")
        located = [q for q in parts if not q.startswith("parameter ") and q in msg]
        missing = [q for q in parts if q not in msg and not (located and q.startswith("parameter "))
                   and not (q.startswith("parameter ") and q.split(" ", 1)[1].strip("'") in msg)]
        if missing:
            msg = f"{msg} [{', '.join(missing)}]"
    return f"{PROG}: error: {prefix}{_one_line(msg)}"


def _one_line(text: str) -> str:
    """A message as one line: a library's line breaks (ezdxf's, numpy's) become spaces."""
    import re
    return re.sub(r"\s*[\r\n]+\s*", " ", str(text)).strip()


def _fmt(x):
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


# ---------------------------------------------------------------------- commands
def cmd_templates(args, out):
    from .. import designs
    if args.name:
        d = designs.get(args.name)
        out.write(f"{d.name}: {d.summary}\n")
        for p in d.parameters:
            out.write(f"  --set {p.name + '=' + repr(p.default):<24s} {p.doc}\n")
        return 0
    width = max(len(n) for n in designs.DESIGNS)
    for name, d in designs.DESIGNS.items():
        out.write(f"{name:<{width}}  {d.summary}\n")
    return 0


def cmd_build(args, out):
    from .pipeline import BuildOptions, build, load, parse_formats, parse_panels, start_step_check
    for name in ("panel_thickness", "beam_height", "beam_width"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v > 0):  # None: derived from the model
            raise CyclidicInputError(f"--{name.replace('_', '-')} must be positive, got {v}", parameter=name)
    try:
        w, h = (int(x) for x in args.png_size.lower().split("x"))
        if not (16 <= w <= 8000 and 16 <= h <= 8000):
            raise ValueError
    except ValueError:
        raise CyclidicInputError(f"--png-size must be WxH (16..8000 pixels), got {args.png_size!r}",
                                 parameter="png-size") from None
    view = None
    if args.view is not None:
        try:
            az, el = (float(x) for x in args.view.split(","))
            if not (math.isfinite(az) and -90.0 <= el <= 90.0):
                raise ValueError
        except ValueError:
            raise CyclidicInputError(f"--view must be AZ,EL in degrees (-90 <= EL <= 90), got {args.view!r}",
                                     parameter="view") from None
        view = {"azimuth": az, "elevation": el}
    from .coverage import min_coverage_value, report_phrase
    opts = BuildOptions(out=args.out, min_coverage=min_coverage_value(args.min_coverage), png_size=(w, h), view=view, name=args.name, unit=args.unit, panels=parse_panels(args.panels),
                        beams=args.beams, members=args.members, nodes=args.nodes, fair=args.fair,
                        formats=parse_formats(args.format), panel_thickness=args.panel_thickness,
                        beam_height=args.beam_height, beam_width=args.beam_width, check_step=args.check_step,
                        check_clashes=args.check_clashes, preview=args.preview, jobs=args.jobs,
                        full_check=args.full_check)
    if args.seams is not None:   # regions (docs/regions.md): fabricated as one net when every seam is shared
        from .regions import run_build
        return run_build(args, out, designs_tol(), opts)
    checker = start_step_check(opts)   # its imports overlap loading (and remeshing) the source
    try:
        src = load(args.source, dict(args.sets), remesh=_remesh_options(args), openings=_openings_option(args),
                   caps=args.caps, shrink_openings=_shrink_option(args))
    except BaseException:
        if checker is not None:
            checker.kill()
        raise
    rep = build(src, opts, checker=checker)
    if not args.quiet and "remeshed" in rep:
        out.write(_remesh_summary(rep["remeshed"]))
    if not args.quiet and "openings" in rep:
        out.write(f"  {rep['openings']['message']}\n")
    if not args.quiet:
        out.write(f"{rep['name']}: {rep['patches']} patches, {rep['crease_edges']} crease edges, "
                  f"{rep['panels']} panels, {rep['beams']} beams, {rep['members']} members; "
                  f"{report_phrase(rep['coverage'])}\n")
        out.write(f"  circularity {_fmt(rep['max_circularity_error'])}, G1 {_fmt(rep['max_g1_error_rad'])} rad, "
                  f"panel planarity {_fmt(rep['max_panel_planarity'])}, node torsion "
                  f"{_fmt(rep['max_node_torsion_rad'])} rad, step_valid {rep.get('step_valid')}\n")
        if "twisted_beams" in rep:
            out.write(f"  {rep['twisted_beams']['message']}\n")
        if rep["crease_angles_rad"]:
            out.write("  crease angles (deg): " + ", ".join(f"{math.degrees(a):.6g}" for a in rep["crease_angles_rad"])
                      + "\n")
        ol = rep.get("outline")
        if isinstance(ol, dict):
            parts = ol.get("parts", {})
            cut = ", ".join(f"{v['cut']} {k} cut" for k, v in parts.items() if v["cut"])
            out.write(f"  trimmed at the outline ({ol['loops']} loop{'s' if ol['loops'] != 1 else ''}, "
                      f"{ol['length']:.4g} long): {ol['faces']} faces, {ol['cut_faces']} of them cut, "
                      f"{ol['removed_patches']} patches outside; shell valid {ol['valid']}"
                      f"{'; ' + cut if cut else ''}\n")
        if rep.get("untrimmed_formats"):
            fm = rep["untrimmed_formats"]
            out.write(f"  note: {', '.join(fm)} {'carries' if len(fm) == 1 else 'carry'} the untrimmed net and uncut "
                      "parts (the net "
                      "cut at the outline goes to STEP, BREP, GLB, STL; the cut panels to the CSV and DXF)\n")
        out.write(f"  wrote {', '.join(os.path.join(rep['out_dir'], f) for f in rep['files'])} "
                  f"in {rep['timings_s']['total']:.2f} s\n")
    bad = []
    if rep.get("step_valid") is False:
        bad.append("the STEP file does not re-import as a valid shape")
    if rep.get("invalid_solids"):
        bad.append(f"{rep['invalid_solids']} solids are not valid")
    if bad:
        sys.stderr.write(f"{PROG}: internal error: {'; '.join(bad)}\n")
        return 1
    return 0


def cmd_check(args, out):
    import numpy as np

    from .pipeline import load, make_net, measure_net
    if args.seams is not None:
        from .regions import run_check
        return run_check(args, out, designs_tol())
    src = load(args.source, dict(args.sets), circularize=False)
    spec = src.spec
    mesh = spec.mesh
    tol = designs_tol()
    openings = _openings_option(args)
    _shrink_option(args)
    if openings is not None and src.kind in ("json", "template"):
        raise CyclidicInputError(f"--openings applies to quad meshes (.obj/.off/.ply/.stl), not to {args.source}",
                                 parameter="openings")
    circ = mesh.circularity_residuals()
    plan = mesh.planarity_residuals()
    out.write(f"{args.source}: {mesh.n_vertices} vertices, {mesh.n_faces} faces, {mesh.n_edges} edges, "
              f"{len(spec.creases)} creases, frame {'given' if spec.frame is not None else 'fair (none given)'}, "
              f"unit {spec.unit}\n")
    order = np.argsort(-np.where(np.isfinite(circ), circ, np.inf), kind="stable")
    shown = order if args.all or mesh.n_faces <= 40 else order[:40]
    out.write(f"{'face':>6s} {'vertices':>24s} {'circularity':>12s} {'planarity':>12s}\n")
    for f in (sorted(shown) if args.all or mesh.n_faces <= 40 else shown):
        ok = circ[f] <= tol.circularity
        out.write(f"{f:6d} {str(mesh.faces[f].tolist()):>24s} {circ[f]:12.3e} {plan[f]:12.3e}"
                  f"{'' if ok else '  NOT CIRCULAR'}\n")
    if len(shown) < mesh.n_faces:
        out.write(f"  ... {mesh.n_faces - len(shown)} more faces (worst shown first; --all for every face)\n")
    out.write(f"max circularity residual {np.max(circ):.3e} (tolerance {tol.circularity:.1e}), "
              f"max planarity residual {np.max(plan):.3e}\n")
    if src.kind != "json" and src.kind != "template":
        # before any long step: what a net on this mesh will run into, and what to do
        from ..analysis import diagnose
        d = diagnose(mesh, tol=tol, creases=spec.creases)
        out.write(f"diagnosis: corners up to {d.max_corner_deviation_deg:.1f} deg from 90, {len(d.folded)} bow-ties, "
                  f"{len(d.irregular)} irregular vertices, polylines {d.median_deviation_deg:.1f} deg (median) off the "
                  f"principal curvature directions\n")
        for line in d.notes:
            out.write(f"  note: {line}\n")
        for line in d.problems:
            out.write(f"  problem: {line}\n")
        if len(d.irregular):
            out.write(f"  {_openings_advice(mesh, d.irregular)}\n")
        if openings is not None:  # issue 11: open, close the frame around each opening, cap
            _check_openings(src, openings, args.caps, out, tol, _shrink_option(args))
        elif not d.ok and bool(np.all(circ <= tol.circularity)) and not (
                len(d.folded) or len(d.irregular) or (d.singular is not None and len(d.singular))):
            # circular already: the polylines' angle to the principal directions is advice, the net
            # below (the one build makes) decides
            out.write("  the mesh is circular: the net below decides whether it builds\n")
        elif not d.ok:
            where = {}
            if len(d.irregular):
                where["vertex"] = int(d.irregular[0])
            elif len(d.folded):
                where["face"] = int(d.folded[0])
            elif len(d.non_circular):
                where["face"] = int(d.non_circular[0])
            raise CyclidicInputError(f"{len(d.problems)} problems (listed above); 'cyclidic-cad build' remeshes a mesh "
                                     "off the curvature lines or circularizes a nearly principal one"
                                     + ("; --openings auto opens the irregular vertices" if len(d.irregular) else ""),
                                     **where)
    # the net 'build' makes (the given frame, else the fair frame) with the same checks: frame,
    # creases, and patches (singular, infinite or without positive weights)
    net, _ = make_net(spec, False, tol)
    _ = net.patches
    m = measure_net(net)
    out.write(f"net: {m['patches']} patches, {m['crease_edges']} crease edges, G1 error {m['max_g1_error_rad']:.3e} "
              f"rad, frame closure error {m['closure_error']:.3e}\n")
    for c in m["creases"]:
        out.write(f"  crease {c['polyline']}: {c['edges']} edges, requested {c['requested_deg']:.6g} deg, measured "
                  f"{c['measured_deg']:.6g} deg\n")
    out.write("ok\n")
    return 0


def _openings_advice(mesh, irregular) -> str:
    """Which option applies to the irregular vertices (:func:`cyclidic_cad.openings.irregular_advice`),
    with the command-line option when openings apply."""
    from ..openings import irregular_advice, make_openings
    text = irregular_advice(mesh, irregular)
    try:
        make_openings(mesh, irregular)
    except CyclidicInputError:
        return text
    return text + "; on the command line: --openings auto"


def _shrink_option(args):
    """``--shrink-openings L``: None or L (metres); only with ``--openings``."""
    L = getattr(args, "shrink_openings", None)
    if L is not None and getattr(args, "openings", None) is None:
        raise CyclidicInputError("--shrink-openings needs --openings (auto or vertex indices)",
                                 parameter="shrink-openings")
    return L


def _check_openings(src, which, caps, out, tol, shrink=None):
    """``check --openings``: build the openings (exit 2 naming why when there is no net) and print
    per opening its sides, closure residual and cap gap (and with ``--shrink-openings`` the sizes
    before and after)."""
    from .pipeline import _opened_source, openings_report
    src = _opened_source(src, which, caps, tol, shrink)
    entry, _ = openings_report(src.openings.net, src.openings, caps)
    out.write(f"{entry['message']}\n")
    for i in range(entry["count"]):
        out.write(f"  opening {i}: {entry['sides'][i]}-sided around vertex {entry['centres'][i][0]}, loop of "
                  f"{len(entry['loops'][i])} vertices, closure residual {entry['closure_residuals'][i]:.2e}, "
                  f"{entry['cap_kind']} cap gap {entry['cap_gaps'][i]:.2e} (radius {entry['cap_radii'][i]:.4g})"
                  + (" [--caps none: left open]" if caps == "none" else "") + "\n")
    for p in entry.get("shrink", {}).get("openings", []):
        out.write(f"  shrunk opening around vertex {p['centre']}: {p['size_before_input_units']:.4g} -> "
                  f"{p['size_after']:.4g} across, {p['rings']} rings, closure residual {p['closure_residual']:.2e}\n")


def designs_tol():
    from ..tolerance import DEFAULT_TOLERANCE
    return DEFAULT_TOLERANCE


def cmd_circularize(args, out):
    import numpy as np

    from ..mesh_io import read_obj, write_obj
    from ..optimize import optimize
    if not args.output.lower().endswith(".obj"):
        raise CyclidicInputError(f"{args.output}: the output must be an .obj file", parameter="OUT")
    if os.path.splitext(args.input)[1].lower() in (".off", ".ply", ".stl"):
        # the remeshing reader (quads only: it names a face that is not one)
        from ..remesh.readers import read_mesh
        mesh = read_mesh(args.input).to_quadmesh()
    else:   # OBJ, and anything else (read_obj names a directory, a device, a missing file)
        mesh = read_obj(args.input)
    res = optimize(mesh, args.mode, boundary=args.boundary, closeness=args.closeness, fairness=args.fairness,
                   max_iter=args.max_iter)
    out.write(f"{args.input}: {mesh.n_vertices} vertices, {mesh.n_faces} faces, mode {args.mode}\n")
    out.write(f"  {res.message}\n")
    out.write(f"  iterations {res.iterations}, max residual {res.max_residual:.3e} (target {res.target:.1e}), "
              f"max displacement {res.max_displacement:.4g} (mean edge {res.mean_edge:.4g})\n")
    worst = np.argsort(-res.residuals)[:10]
    for f in worst:
        out.write(f"  face {int(f):6d}: residual {res.residuals[f]:.3e}\n")
    res.raise_if_failed()
    write_obj(res.mesh, args.output)
    out.write(f"  wrote {args.output}\n")
    if args.mode == "circular":   # circular is not always a net: say so now rather than at build time
        from .. import CyclidicNet
        try:
            CyclidicNet.natural(res.mesh)
        except CyclidicInputError as err:
            out.write(f"  note: circular, but not a cyclidic net with its natural frame (what `build` makes of "
                      f"an OBJ), so `build` will refuse it: {err}\n")
    return 0


def cmd_remesh(args, out):
    import json

    from ..atomic import atomic_write_text
    from ..mesh_io import write_json, write_obj
    from .pipeline import CAD_EXTENSIONS, RemeshOptions, load
    ext = os.path.splitext(args.out)[1].lower()
    if ext not in (".json", ".obj"):
        raise CyclidicInputError(f"--out {args.out}: the output must be a .json or .obj file", parameter="out")
    if not os.path.exists(args.input):
        raise CyclidicInputError(f"{args.input}: no such file", parameter="IN")
    opts = _remesh_options(args)
    src = load(args.input, remesh=RemeshOptions("always", opts.target, opts.face, opts.boundary, opts.lines, "none"))
    r = src.remesh
    rep = src.notes["remeshed"]
    out.write(f"{args.input}: {'CAD face' if os.path.splitext(args.input)[1].lower() in CAD_EXTENSIONS else 'mesh'} "
              f"-> {rep['faces']} circular quads, {rep['vertices']} vertices\n")
    out.write(_remesh_summary(rep))
    out.write(f"  frame fitted to the surface normals (rms {rep['frame_rms_deg']:.3g} deg), "
              f"{rep['singular_patches']} singular patches, {rep['umbilic_stops']} lines stopped at umbilics; "
              f"{sum(rep['timings_s'][k] for k in rep['timings_s'] if k != 'total'):.2f} s\n")
    if ext == ".json":
        write_json(args.out, r.mesh, r.net.frame, (), src.spec.unit)
    else:
        write_obj(r.mesh, args.out)
    out.write(f"  wrote {args.out}\n")
    if args.report:
        from .pipeline import _jsonable
        atomic_write_text(args.report, json.dumps(_jsonable(rep), indent=1, allow_nan=False) + "\n")
        out.write(f"  wrote {args.report}\n")
    return 0


def _workbench_install_module():
    """``workbench/install.py`` of this checkout (source tree, editable install) or the copy a
    wheel ships as ``cyclidic_cad/_workbench/install.py`` (the ``package-dir`` map in pyproject)."""
    import importlib.util
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    candidates = [os.path.join(os.path.dirname(package), "workbench", "install.py"),
                  os.path.join(package, "_workbench", "install.py")]
    path = next((p for p in candidates if os.path.isfile(p)), None)
    if path is None:
        raise RuntimeError(f"the FreeCAD workbench is not part of this installation (none of {candidates})")
    spec = importlib.util.spec_from_file_location("cyclidic_workbench_install", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def cmd_freecad_install(args, out):
    mod = _workbench_install_module()
    if args.uninstall:
        removed = mod.uninstall(args.mod_dir)
        out.write(("removed the workbench\n" if removed else "the workbench was not installed\n"))
        return 0
    target = mod.install(args.mod_dir, link=not args.copy)
    out.write(f"installed the FreeCAD workbench in {target}\n")
    missing = mod.missing_modules()
    if missing:
        sys.stderr.write(f"cyclidic-cad: warning: FreeCAD's Python cannot import {', '.join(missing)}, which the "
                         f"workbench needs (Debian/Ubuntu: apt-get install "
                         f"{' '.join('python3-' + m for m in missing)})\n")
    return 0


COMMANDS = {"templates": cmd_templates, "build": cmd_build, "check": cmd_check, "circularize": cmd_circularize,
            "remesh": cmd_remesh, "freecad-install": cmd_freecad_install}
from .structure import COMMANDS as _STRUCTURE_COMMANDS  # noqa: E402 - analyse, sweep
COMMANDS.update(_STRUCTURE_COMMANDS)


def main(argv=None, stdout=None, stderr=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input, 1 internal error,
    128 + N after signal N).  The signal handlers are in place before anything heavy is imported
    (the parser imports the pipeline)."""
    from .safety import handle_signals
    out = stdout or sys.stdout
    err = stderr or sys.stderr
    with handle_signals():
        return _main(list(sys.argv[1:] if argv is None else argv), out, err)


def run() -> None:
    """The ``cyclidic-cad`` program: its signal handlers installed as its first step, the command
    run, and the signals ignored until the process has ended (the outputs are complete, or nothing
    new is there: a late signal changes neither, and never kills the process by its default
    action)."""
    from .safety import Terminated, ignore_signals, install_for_process
    try:
        install_for_process()
        status = main()
    except Terminated as exc:  # before the command's own reporting was in place
        status = _report(exc, None, sys.stderr)
    ignore_signals()
    sys.exit(status)


def _main(argv, out, err) -> int:
    import contextlib

    from .safety import settle
    source = None
    try:
        with _numpy_quiet():
            try:
                with contextlib.redirect_stdout(out):
                    args = parser().parse_args(argv)
            except SystemExit as exc:  # --help / --version
                settle()
                return int(exc.code or 0)
            except _BadInput as exc:
                settle()
                return _bad_arguments(str(exc), argv, err)
            _check_given(args)
            if not args.command:
                settle()
                parser().print_help(out)
                return 2
            source = getattr(args, "source", None) or getattr(args, "input", None)
            status = COMMANDS[args.command](args, out)
        settle()
        return status
    except BaseException as exc:  # noqa: BLE001 - every outcome is one line and a status
        settle()
        return _report(exc, source, err)


def _bad_arguments(message: str, argv, err) -> int:
    """argparse's complaint as the program's one line (``cyclidic-cad: error: build: ...``); an
    option whose value starts with ``-`` (taken by argparse for an option: ``--name -rf``) is said
    as such."""
    import re
    m = re.match(rf"^{PROG}(?: (\S+))?: (.*)$", message, re.S)
    command, what = (m.group(1), m.group(2)) if m else (None, message)
    opt = re.match(r"argument (--[\w-]+)(?:/-\w)?: expected one argument$", what)
    if opt and opt.group(1) in argv and argv.index(opt.group(1)) + 1 < len(argv):
        name, value = opt.group(1), argv[argv.index(opt.group(1)) + 1]
        if name == "--name":
            from .safety import check_name
            try:
                check_name(value, step=False)
            except CyclidicInputError as exc:
                err.write(f"{PROG}: error: {exc}\n")
                return 2
        what = f"{name} {value!r}: a value that starts with '-' is written {name}={value}"
    err.write(f"{PROG}: error: {command + ': ' if command else ''}{what}\n")
    return 2


def _check_given(args) -> None:
    """Values argparse accepts but no command can use: an empty ``--out`` (it would mean the
    current folder) or ``--name`` (the default name would silently replace it)."""
    if getattr(args, "out", None) == "":
        raise CyclidicInputError("--out '': an empty path; give a folder (--out . for the current one)",
                                 parameter="out")
    if getattr(args, "name", None) == "":
        from .safety import check_name
        check_name("", step=False)


def _report(exc: BaseException, source, err) -> int:
    """Write the one line that says why the command ended and return its exit status."""
    import signal as _signal

    from .safety import Terminated, interrupted, os_error_is_input
    signum = exc.signum if isinstance(exc, Terminated) else interrupted()
    if signum is None and isinstance(exc, KeyboardInterrupt):
        signum = int(_signal.SIGINT)
    if signum is not None:  # a signal, whatever a library made of it (an ImportError, an OCCT error)
        err.write(f"{PROG}: interrupted ({_signal.Signals(signum).name}); nothing was written\n")
        return 128 + signum
    if not isinstance(exc, Exception):  # SystemExit from a library, GeneratorExit: not ours to turn
        raise exc
    if isinstance(exc, ImportError) and not isinstance(exc, CyclidicInputError):
        from ..exchange import missing_extra
        missing = missing_extra(exc)  # an optional library: name its extra, exit 2
        if missing is None:
            return _internal(exc, err)
        exc = missing
    if isinstance(exc, CyclidicInputError):
        err.write(_message(exc, source if source and _exists(source) else None) + "\n")
        return 2
    if isinstance(exc, MemoryError):
        err.write(f"{PROG}: error: out of memory: the model is too large for this machine (fewer panels, "
                  "a coarser mesh or --panels none)\n")
        return 2
    if isinstance(exc, OSError):
        if not os_error_is_input(exc):
            return _internal(exc, err)
        where = exc.filename if exc.filename is not None else ""
        err.write(f"{PROG}: error: {where}{': ' if where else ''}{_one_line(exc.strerror or exc)}\n")
        return 2
    return _internal(exc, err)


def _exists(path) -> bool:
    try:
        return os.path.exists(str(path))
    except (ValueError, OSError):  # NUL bytes, names too long
        return False


class _numpy_quiet:
    """numpy floating-point warnings off for a command: every problem is reported as an error
    naming its place, not as a RuntimeWarning on stderr."""

    def __enter__(self):
        import warnings

        import numpy as np
        self._np = np.seterr(all="ignore")
        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)
        return self

    def __exit__(self, *exc):
        import numpy as np
        self._w.__exit__(*exc)
        np.seterr(**self._np)
        return False


def _internal(exc, err):
    err.write(f"{PROG}: internal error: {type(exc).__name__}: {_one_line(exc)}\n")
    if os.environ.get("CYCLIDIC_DEBUG"):
        import traceback
        traceback.print_exception(exc, file=err)
    else:
        err.write(f"{PROG}: (set CYCLIDIC_DEBUG=1 for the traceback)\n")
    return 1
