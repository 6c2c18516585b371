"""Trimming benchmark (issue 24): the net cut exactly at the outline, against building its
untrimmed shell in the same run.

Stages timed on the README's roof (a callable over a 12 x 8 rectangle, target 0.8) and, when
``../shared/data/real`` is present, the Dolphin gridshell (1,400 triangles, made by other people):
remesh with the quads covering the outline, the untrimmed OCCT shell (the baseline), the shell
trimmed at the outline (curtain, splitter, classification), and the fabrication parts the outline
crosses cut by it (panels, beams, members).  Ratios: trimming over building the shell, and
cutting the parts over the shell.

Run: ``python bench/bench_trim.py`` (prints a table, writes bench/results.json key "trim").
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402

from cyclidic_cad.fabrication import FabricationSpec, fabricate  # noqa: E402
from cyclidic_cad.occ import build_shell, solids as S  # noqa: E402
from cyclidic_cad.occ.trim import trim_shell  # noqa: E402
from cyclidic_cad.outline import Outline  # noqa: E402
from cyclidic_cad.remesh import FunctionSurface, read_mesh, remesh  # noqa: E402

REAL = os.path.join(os.path.dirname(os.path.dirname(HERE)), "shared", "data", "real")


def roof():
    return FunctionSurface(lambda x, y: np.stack([x, y, 3 + 0.04 * x * y - 0.03 * x * x - 0.05 * y * y], -1),
                           ((-6, 6), (-4, 4)), name="README roof")


def run(source, target, name):
    from cyclidic_cad.cli.pipeline import _trim_parts
    t0 = time.perf_counter()
    r = remesh(source, target=target, boundary="cover")
    t_remesh = time.perf_counter() - t0
    outline = Outline.of_surface(r.surface)
    t0 = time.perf_counter()
    ns = build_shell(r.net)
    t_shell = time.perf_counter() - t0
    t0 = time.perf_counter()
    tr = trim_shell(ns, outline)
    t_trim = time.perf_counter() - t0
    fab = fabricate(r.net, FabricationSpec(counts=2))
    parts = [("panels", fab.panels, S.planar_solid), ("beams", fab.beams, S.planar_solid),
             ("members", fab.members, S.member_solid), ("nodes", fab.nodes, S.node_solid)]
    t0 = time.perf_counter()
    _, _, entry, _ = _trim_parts(parts, tr, fab)
    t_parts = time.perf_counter() - t0
    rep = tr.report()
    return {"name": name, "faces": len(ns.faces), "cut_faces": rep["cut_faces"], "remesh_s": t_remesh,
            "shell_s": t_shell, "trim_s": t_trim, "parts_s": t_parts, "parts": entry,
            "valid": rep["valid"], "free_inner_edges": rep["free_inner_edges"], "area": rep["area"]}


def main():
    cases = [(roof(), 0.8, "README roof")]
    path = os.path.join(REAL, "Dolphin.ply")
    if os.path.exists(path):
        m = read_mesh(path)
        cases.append((m, m.mean_edge_length, "Dolphin.ply"))
    rows, rec = [], {}
    for src, target, name in cases:
        res = run(src, target, name)
        cut = sum(v["cut"] for v in res["parts"].values())
        rows.append([name, f"{res['faces']} faces, {res['cut_faces']} cut", f"{res['shell_s']:.2f}",
                     f"{res['trim_s']:.2f} ({res['trim_s'] / res['shell_s']:.0f}x)",
                     f"{cut} parts cut in {res['parts_s']:.2f} s ({res['parts_s'] / res['shell_s']:.0f}x)",
                     f"valid {res['valid']}, free inner edges {res['free_inner_edges']}"])
        rec[name] = res
    table(rows, ["input", "net", "shell s (baseline)", "trim s (x shell)", "parts", "check"])
    record("trim", rec)


if __name__ == "__main__":
    main()
