"""OCCT benchmark: the shell of a 100 x 100 torus net (10,000 exact patches).

Targets (issue 3): building the shell directly (shared edges and vertices) at least 4x faster than
the baseline measured in the same run — ``BRepBuilderAPI_Sewing`` of independent faces of the same
patches (face creation included on both sides) — and under 100 us per patch for face creation.
Also reported: the Möbius-inverted grid (rational pcurves), validity check, STEP export time and
file size per patch. Wall and CPU time are both shown (other jobs may share the machine).

Run: ``python bench/bench_occ.py`` (prints a table, merges key "occ" into bench/results.json).
"""
import gc
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402
from OCP.BRep import BRep_Builder  # noqa: E402
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_Sewing  # noqa: E402
from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: E402
from OCP.TopAbs import TopAbs_FACE  # noqa: E402
from OCP.TopExp import TopExp  # noqa: E402
from OCP.TopoDS import TopoDS_Face  # noqa: E402
from OCP.TopTools import TopTools_IndexedMapOfShape  # noqa: E402

import numpy as np  # noqa: E402

from cyclidic_cad import CyclidicNet, primitives  # noqa: E402
from cyclidic_cad.mobius import invert_mesh  # noqa: E402
from cyclidic_cad.occ import build_shell, export_step  # noqa: E402
from cyclidic_cad.occ.faces import patch_surfaces  # noqa: E402
from cyclidic_cad.occ.shells import model_tolerance  # noqa: E402


class Timing:
    """Wall and CPU (process) seconds of the fastest of some runs; CPU time is what a loaded
    machine (other jobs on the 2 cores) disturbs least, so the targets are judged on both."""

    def __init__(self, wall=float("inf"), cpu=float("inf")):
        self.wall, self.cpu = wall, cpu

    def __truediv__(self, other):
        return Timing(self.wall / other.wall, self.cpu / other.cpu)

    def cells(self, m):
        return [f"{self.wall:.3f} s", f"{self.cpu:.3f} s", f"{self.wall * 1e6 / m:.1f} us", f"{self.cpu * 1e6 / m:.1f} us"]


def best_of(fn, repeat=3):
    """Fastest of ``repeat`` calls (wall and CPU separately) and the last result; the previous
    result is released (its OCCT objects freed) before each timed call, outside the timing."""
    best, out = Timing(), None
    for _ in range(repeat):
        out = None
        gc.collect()
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        best.wall = min(best.wall, time.perf_counter() - t)
        best.cpu = min(best.cpu, time.process_time() - c)
    return best, out


def n_faces(shape):
    m = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_FACE, m)
    return m.Size()


def main(nu=100, nv=100, repeat=3):
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=nu, nv=nv))
    ps = net.patches
    _ = ps.spans
    m = len(ps)
    tol = model_tolerance(net.mesh.scale)
    B = BRep_Builder()

    def faces_only():
        out = []
        for surface in patch_surfaces(ps):
            F = TopoDS_Face()
            B.MakeFace(F, surface, tol)
            out.append(F)
        return out

    t_faces, _ = best_of(faces_only, repeat)
    t_shell, res = best_of(lambda: build_shell(net), repeat)
    assert n_faces(res.shape) == m

    # baseline: the same exact surfaces as independent faces (natural bounds), then sewing
    loose = []

    def make_loose():
        loose[:] = [BRepBuilderAPI_MakeFace(surface, tol).Face() for surface in patch_surfaces(ps)]

    def sew_loose():
        sew = BRepBuilderAPI_Sewing(1e-6)
        for F in loose:
            sew.Add(F)
        sew.Perform()
        return sew.SewedShape()

    t_loose, _ = best_of(make_loose, 1)
    t_sew, sewn = best_of(sew_loose, 1)
    t_base = Timing(t_loose.wall + t_sew.wall, t_loose.cpu + t_sew.cpu)
    sewn_faces = n_faces(sewn)
    sewn = None
    loose.clear()

    t_check, valid = best_of(lambda: BRepCheck_Analyzer(res.shape).IsValid(), 1)

    # the same grid Möbius-inverted: neighbours run shared arcs at different speeds (rational pcurves)
    inv = CyclidicNet.natural(invert_mesh(net.mesh, np.array([5.0, 1.0, 2.0]), 20.0))
    _ = inv.patches.spans
    t_inv, res_inv = best_of(lambda: build_shell(inv), repeat)
    rho_spread = float(np.abs(res_inv.edge_rho - 1).max())
    res_inv = None

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "torus.step")
        t_step, _ = best_of(lambda: export_step(path, res, unit="m"), 1)
        size = os.path.getsize(path)

    ratio = t_base / t_shell
    rows = [
        ["face creation (Geom_BSplineSurface + TopoDS_Face)", *t_faces.cells(m), "target < 100 us/patch"],
        ["shell, shared topology (build_shell)", *t_shell.cells(m), "faces, edges, pcurves, wires, solid"],
        ["baseline: loose faces (BRepBuilderAPI_MakeFace)", *t_loose.cells(m), ""],
        ["baseline: BRepBuilderAPI_Sewing", *t_sew.cells(m), f"{sewn_faces} faces sewn"],
        ["baseline total", *t_base.cells(m), f"shell {ratio.wall:.1f}x (cpu {ratio.cpu:.1f}x) faster; target 4x"],
        ["shell, inverted torus (Moebius pcurves)", *t_inv.cells(m), f"max |rho - 1| = {rho_spread:.1e}"],
        ["BRepCheck_Analyzer of the shell", *t_check.cells(m), f"valid={valid}"],
        ["STEP export (AP214, XCAF)", *t_step.cells(m), f"{size / m / 1024:.2f} KiB/patch"],
    ]
    print(f"{m} patches (torus {nu} x {nv}), tolerance {tol:.1e}")
    table(rows, ["step", "wall", "cpu", "wall/patch", "cpu/patch", "note"])
    face_us = t_faces.cpu * 1e6 / m
    record("occ", {
        "patches": m, "tolerance": tol,
        "face_creation_s": t_faces.wall, "face_creation_cpu_s": t_faces.cpu, "face_creation_us_per_patch": t_faces.wall * 1e6 / m,
        "shell_s": t_shell.wall, "shell_cpu_s": t_shell.cpu, "shell_us_per_patch": t_shell.wall * 1e6 / m,
        "baseline_loose_faces_s": t_loose.wall, "baseline_sewing_s": t_sew.wall, "baseline_total_s": t_base.wall,
        "baseline_total_cpu_s": t_base.cpu, "baseline_sewn_faces": sewn_faces,
        "speedup_vs_sewing": ratio.wall, "speedup_vs_sewing_cpu": ratio.cpu,
        "shell_inverted_s": t_inv.wall, "inverted_max_rho_deviation": rho_spread,
        "check_s": t_check.wall, "valid": bool(valid),
        "step_export_s": t_step.wall, "step_bytes": size, "step_bytes_per_patch": size / m,
        "target_met": bool(min(ratio.wall, ratio.cpu) >= 4 and face_us < 100 and valid),
    })


if __name__ == "__main__":
    main()
