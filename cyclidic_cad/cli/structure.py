"""``cyclidic-cad analyse`` and ``cyclidic-cad sweep``: structural analysis with CalculiX.

::

    cyclidic-cad analyse marignane_hangar roof.analysis.json --out out
    cyclidic-cad sweep marignane_hangar --set crease_deg=0:54:7 --analyse roof.analysis.json --out sweep

``analyse`` writes ``DIR/NAME.analysis.json`` (displacements per net vertex, max displacement,
reactions and load sums, buckling factors), ``DIR/NAME.vtu`` (ParaView) and ``DIR/NAME.analysis.png``.
``sweep`` runs every design point (build + analysis) as a Dask task and writes ``DIR/NAME.sweep.csv``,
``.parquet`` and ``.png``.
"""
from __future__ import annotations

import math
import os
import sys
import time

__all__ = ["add_parsers", "cmd_analyse", "cmd_sweep", "analyse_source", "sweep_task", "COMMANDS"]


def add_parsers(sub, set_pair) -> None:
    a = sub.add_parser("analyse", help="structural analysis of a net with CalculiX (shell or gridshell)",
                       description="Mesh SOURCE's exact net (shell: 8-node shells on the cyclide patches, creases "
                       "as element lines; gridshell: the fabrication layout's beams and curved members), solve "
                       "with CalculiX (static, buckling) as ANALYSIS.json says, and write NAME.analysis.json, "
                       "NAME.vtu and NAME.analysis.png into DIR.  Schema: cyclidic_cad/schema/analysis.schema.json")
    a.add_argument("source", metavar="SOURCE", help="a template name, a .json net or a mesh (as for 'build')")
    a.add_argument("analysis", metavar="ANALYSIS.json", help="material, thickness, loads, supports, analyses")
    a.add_argument("--set", dest="sets", metavar="NAME=VALUE", action="append", type=set_pair, default=[],
                   help="override a template parameter (repeatable)")
    a.add_argument("--out", default="out", metavar="DIR", help="output directory (default: ./out)")
    a.add_argument("--name", default=None, help="base name of the files (default: the source's name)")
    a.add_argument("--ccx", default=None, metavar="PATH", help="the CalculiX executable (default: $CCX or ccx on PATH)")
    a.add_argument("--threads", type=int, default=1, help="threads for ccx (default: 1)")
    a.add_argument("--format", default="json,vtu,png", metavar="LIST", help="among json,vtu,png (json always)")
    a.add_argument("--keep-deck", action="store_true", help="also keep ccx's input and output files in DIR/NAME.ccx/")
    a.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")

    s = sub.add_parser("sweep", help="run a design sweep (build + analysis per point) on Dask",
                       description="Every combination of the --set ranges is one design point of TEMPLATE, built "
                       "and analysed as one Dask task (a local cluster of worker processes by default, or "
                       "--scheduler ADDRESS); a failing point is recorded and the sweep goes on.  Writes "
                       "NAME.sweep.csv, NAME.sweep.parquet and NAME.sweep.png into DIR.")
    s.add_argument("template", metavar="TEMPLATE", help="a template name (see 'templates')")
    s.add_argument("--set", dest="sets", metavar="NAME=a:b:n|v1,v2|v", action="append", type=set_pair, default=[],
                   help="a parameter range: n values from a to b, a list, or one value (repeatable); "
                   "marignane_hangar also takes crease_deg (the valley angle, same span and rise)")
    s.add_argument("--analyse", dest="analysis", required=True, metavar="FILE.json", help="the analysis file")
    s.add_argument("--out", default="out", metavar="DIR", help="output directory (default: ./out)")
    s.add_argument("--name", default=None, help="base name of the files (default: the template's)")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:port)")
    s.add_argument("--workers", type=int, default=2, help="local worker processes (default: 2)")
    s.add_argument("--ccx", default=None, metavar="PATH", help="the CalculiX executable")
    s.add_argument("--x", dest="x", default=None, metavar="NAME", help="parameter on the plots' x axis (default: the first --set)")
    s.add_argument("--quiet", "-q", action="store_true", help="no progress lines")


# ---------------------------------------------------------------------- the work
def analyse_source(source: str, spec, overrides: dict | None = None, ccx: str | None = None, threads: int = 1,
                   keep: str | None = None, spec_path: str | None = None):
    """Load SOURCE (as ``build`` does), make its net, analyse it: ``(result, net, info)``.

    ``spec_path``: the analysis file ``spec`` was read from; an error about the analysis (a
    support on no vertex, an element size or a number of modes too large, the timeout) is then
    said of that file."""
    from ..errors import CyclidicInputError
    from ..occ.fem_mesh import analyse
    from .pipeline import load, make_net
    t0 = time.perf_counter()
    src = load(source, overrides or {})
    net, info = make_net(src.spec)
    t_net = time.perf_counter() - t0
    try:
        res = analyse(net, spec, ccx=ccx, threads=threads, keep=keep)
    except CyclidicInputError as exc:
        if spec_path is None or str(exc).startswith(str(spec_path)):
            raise
        raise _said_of(exc, spec_path) from None
    res.timings = {"net": t_net, **res.timings}
    info = {**info, "parameters": src.notes.get("parameters")}
    return res, net, info


def _said_of(exc, path):
    """``exc`` (a CyclidicInputError) again, its message prefixed by ``path`` and its location kept."""
    new = type(exc).__new__(type(exc))
    new.__dict__.update(exc.__dict__)
    new.args = (f"{path}: {exc}",)
    new.path = str(path)
    return new


def sweep_task(point: dict, template: str, spec_dict: dict, ccx: str | None) -> dict:
    """One design point: build ``template`` with ``point`` and analyse it; a row of the sweep table."""
    import numpy as np
    from ..structure.spec import AnalysisSpec
    from ..structure.sweep import template_parameters
    params = template_parameters(template, point)
    spec = AnalysisSpec.from_dict(spec_dict)
    res, net, _ = analyse_source(template, spec, params, ccx=ccx)
    row = {**{f"param_{k}": v for k, v in params.items()},
           "crease_angle_deg": float(np.degrees(np.abs(net.edge_angle).max())) if net.mesh.n_edges else 0.0,
           "elements": int(res.model.n_elements), "nodes": int(res.model.n_nodes)}
    if res.U is not None:
        row.update(max_displacement=res.max_displacement, max_vertical_deflection=float(np.abs(res.U[:, 2]).max()),
                   imbalance=res.imbalance, load_z=float(res.load_sum[2]))
    if res.buckling_factors is not None:
        for k, f in enumerate(res.buckling_factors[:3]):
            row[f"buckling_factor_{k + 1}"] = float(f)
    for k, v in res.timings.items():
        row[f"t_{k}"] = float(v)
    return row


# ---------------------------------------------------------------------- commands
def _solver_errors():
    from ..structure.ccx import SolverError, SolverNotFound
    return SolverError, SolverNotFound


def cmd_analyse(args, out) -> int:
    from ..errors import CyclidicInputError
    from ..structure.output import write_results
    from ..structure.spec import read_analysis
    SolverError, SolverNotFound = _solver_errors()
    fmts = tuple(f.strip() for f in args.format.split(",") if f.strip())
    for f in fmts:
        if f not in ("json", "vtu", "png"):
            raise CyclidicInputError(f"--format: unknown format {f!r} (json, vtu, png)", parameter="format")
    if not (args.threads >= 1):
        raise CyclidicInputError("--threads must be at least 1", parameter="threads")
    spec = read_analysis(args.analysis)
    name = args.name or os.path.splitext(os.path.basename(args.source))[0]
    keep = os.path.join(args.out, name + ".ccx") if args.keep_deck else None
    try:
        res, net, info = analyse_source(args.source, spec, dict(args.sets), ccx=args.ccx, threads=args.threads,
                                        keep=keep, spec_path=args.analysis)
    except SolverNotFound as exc:
        raise CyclidicInputError(str(exc), parameter="ccx") from None
    except SolverError as exc:  # the solver itself (not the input): exit 1, one line
        sys.stderr.write(f"cyclidic-cad: error: {args.analysis}: the solver failed: {exc}\n")
        return 1
    extra = {"source": args.source, "analysis": os.path.basename(args.analysis), "frame": info.get("frame"),
             "parameters": info.get("parameters"), "spec": spec.to_dict()}
    files = write_results(args.out, name, res, extra, formats=fmts + ("json",))
    if not args.quiet:
        s = res.summary()
        out.write(f"{name}: {s['model']} model, {s['nodes']} nodes, {s['elements']} {s['element_type']} elements\n")
        if res.U is not None:
            out.write(f"  max displacement {s['max_displacement']:.4g} m at {[round(x, 3) for x in s['max_displacement_at']]}"
                      f"; reactions balance the load to {s['imbalance']:.2g} (relative)\n")
        if res.buckling_factors is not None:
            out.write("  buckling factors " + ", ".join(f"{f:.4g}" for f in res.buckling_factors) + "\n")
        out.write("  wrote " + ", ".join(files[k] for k in sorted(files)) + "\n")
    return 0


def cmd_sweep(args, out) -> int:
    import json
    from .. import designs
    from ..errors import CyclidicInputError
    from ..structure.spec import read_analysis
    from ..structure.sweep import DERIVED, grid_points, parse_range, plot_sweep, run_sweep, write_table
    d = designs.get(args.template)
    spec = read_analysis(args.analysis)
    known = set(d.defaults()) | set(DERIVED.get(args.template, {}))
    ranges = {}
    for k, v in args.sets:
        if k not in known:
            raise CyclidicInputError(f"template {args.template!r} has no parameter {k!r} (parameters: "
                                     f"{', '.join(sorted(known))})", parameter=k)
        ranges[k] = parse_range(k, v)
    if not ranges:
        raise CyclidicInputError("sweep: give at least one --set NAME=a:b:n", parameter="set")
    if args.workers < 1:
        raise CyclidicInputError("--workers must be at least 1", parameter="workers")
    points = grid_points(ranges)
    name = args.name or args.template
    os.makedirs(args.out, exist_ok=True)
    if not args.quiet:
        out.write(f"sweep {args.template}: {len(points)} points on "
                  f"{args.scheduler or f'a local Dask cluster of {args.workers} workers'}\n")
        out.flush()
    rows = run_sweep(sweep_task, points, args.template, spec.to_dict(), args.ccx, scheduler=args.scheduler,
                     workers=args.workers, progress=None if args.quiet else out)
    stem = os.path.join(args.out, name + ".sweep")
    files = write_table(rows, stem)
    x = args.x or next(iter(ranges))
    files["png"] = plot_sweep(rows, x, stem + ".png",
                              ("max_vertical_deflection", "buckling_factor_1") if "buckling" in spec.analyses
                              else ("max_vertical_deflection", "max_displacement"))
    failed = [r for r in rows if r.get("status") != "ok"]
    if not args.quiet:
        out.write(f"  {len(rows) - len(failed)} ok, {len(failed)} failed; wrote " + ", ".join(files.values()) + "\n")
        for r in failed:
            out.write(f"  failed point {r['point']}: {r.get('error')}\n")
    return 0


COMMANDS = {"analyse": cmd_analyse, "sweep": cmd_sweep}
