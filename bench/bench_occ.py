"""OCCT benchmark: the shell of a 100 x 100 torus net (10,000 exact patches).

Targets (issue 3): building the shell directly (shared edges and vertices) at least 4x faster than
the baseline measured in the same run — ``BRepBuilderAPI_Sewing`` of independent faces of the same
patches (face creation included on both sides) — and under 100 us per patch for face creation.
Also reported: STEP export time and file size per patch, validity check.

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

from cyclidic_cad import CyclidicNet, primitives  # noqa: E402
from cyclidic_cad.occ import build_shell, export_step  # noqa: E402
from cyclidic_cad.occ.faces import patch_surfaces  # noqa: E402
from cyclidic_cad.occ.shells import model_tolerance  # noqa: E402


def best_of(fn, repeat=3):
    """Smallest wall time of ``repeat`` calls and the last result; the previous result is
    released (and its OCCT objects freed) before each timed call, outside the timing."""
    best, out = float("inf"), None
    for _ in range(repeat):
        out = None
        gc.collect()
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def n_faces(shape):
    m = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_FACE, m)
    return m.Size()


def main(nu=100, nv=100):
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

    t_faces, _ = best_of(faces_only)
    t_shell, res = best_of(lambda: build_shell(net))
    assert n_faces(res.shape) == m

    # baseline: the same exact surfaces as independent faces (natural bounds), then sewing
    def baseline():
        t0 = time.perf_counter()
        faces = [BRepBuilderAPI_MakeFace(surface, tol).Face() for surface in patch_surfaces(ps)]
        t1 = time.perf_counter()
        sew = BRepBuilderAPI_Sewing(1e-6)
        for F in faces:
            sew.Add(F)
        sew.Perform()
        shape = sew.SewedShape()
        return t1 - t0, time.perf_counter() - t1, shape

    gc.collect()
    t0 = time.perf_counter()
    t_loose, t_sew, sewn = baseline()
    t_base = time.perf_counter() - t0
    sewn_ok = n_faces(sewn) == m

    t_check, valid = best_of(lambda: BRepCheck_Analyzer(res.shape).IsValid(), 1)

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "torus.step")
        t_step, _ = best_of(lambda: export_step(path, res, unit="m"), 1)
        size = os.path.getsize(path)

    ratio = t_base / t_shell
    us = 1e6 / m
    rows = [
        ["face creation (Geom_BSplineSurface + TopoDS_Face)", f"{t_faces:.3f} s", f"{t_faces * us:.1f} us", "target < 100 us"],
        ["shell, shared topology (build_shell)", f"{t_shell:.3f} s", f"{t_shell * us:.1f} us", "faces+edges+pcurves+solid"],
        ["baseline: loose faces (MakeFace)", f"{t_loose:.3f} s", f"{t_loose * us:.1f} us", ""],
        ["baseline: BRepBuilderAPI_Sewing", f"{t_sew:.3f} s", f"{t_sew * us:.1f} us", f"{n_faces(sewn)} faces"],
        ["baseline total", f"{t_base:.3f} s", f"{t_base * us:.1f} us", f"shell is {ratio:.1f}x faster (target 4x)"],
        ["BRepCheck_Analyzer", f"{t_check:.3f} s", f"{t_check * us:.1f} us", f"valid={valid}"],
        ["STEP export (AP214, XCAF)", f"{t_step:.3f} s", f"{t_step * us:.1f} us", f"{size / m / 1024:.2f} KiB/patch"],
    ]
    print(f"{m} patches (torus {nu} x {nv}), tolerance {tol:.1e}")
    table(rows, ["step", "time", "per patch", "note"])
    record("occ", {
        "patches": m, "face_creation_s": t_faces, "face_creation_us_per_patch": t_faces * us,
        "shell_s": t_shell, "shell_us_per_patch": t_shell * us, "baseline_loose_faces_s": t_loose,
        "baseline_sewing_s": t_sew, "baseline_total_s": t_base, "baseline_sewn_all_faces": sewn_ok,
        "speedup_vs_sewing": ratio, "check_s": t_check, "valid": bool(valid), "step_export_s": t_step,
        "step_bytes": size, "step_bytes_per_patch": size / m,
        "target_met": bool(ratio >= 4 and t_faces * us < 100 and valid),
    })


if __name__ == "__main__":
    main()
