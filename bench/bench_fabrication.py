"""Fabrication benchmark (issue 4): a net of 100 patches with 10 x 10 panels each.

10,000 planar panels, 20,000 straight beams (closed torus: every panel edge), 200 curved members
on the patch boundaries, 100 node cylinders.  Targets: panel mesh and node axes in under 1 s;
OCCT solids at no more than 300 us each; the STEP file of the whole model written (size
reported); peak memory reported.  Baseline measured in the same run: ``BRepPrimAPI_MakeBox``
(one OCCT call per solid), to read the solid timings against the machine's current speed.

Run: ``python bench/bench_fabrication.py [--no-step]`` (prints a table, writes
bench/results.json key "fabrication").
"""
import os
import resource
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from _results import best_of, record, table  # noqa: E402

from cyclidic_cad import CyclidicNet, primitives  # noqa: E402
from cyclidic_cad.fabrication import FabricationModel, FabricationSpec, panel_layout  # noqa: E402


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main(step: bool = True):
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    from cyclidic_cad.occ import solids as S
    from cyclidic_cad.occ.export import Group, Model
    from cyclidic_cad.occ.step import export_step

    net = CyclidicNet.natural(primitives.torus(R=30.0, r=10.0, nu=10, nv=10))
    _ = net.patches

    def layout():
        lay = panel_layout(net, counts=10)
        _ = lay.edge_axes, lay.torsion()
        return lay

    t_layout, lay = best_of(layout, 3)
    spec = FabricationSpec(panel_thickness=0.03, beams="all", beam_height=0.25, beam_width=0.06, members=True,
                           member_height=0.35, member_width=0.08, nodes="net", node_radius=0.1)
    t_desc, fm = best_of(lambda: FabricationModel(lay, spec), 3)
    rep = fm.report()

    # baseline: one OCCT primitive per solid
    nb = 2000
    t0 = time.perf_counter()
    for _ in range(nb):
        BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()
    t_box = (time.perf_counter() - t0) / nb

    times = {}
    shapes = {}
    for name, fn, desc in (("panels", S.planar_solids, fm.panels), ("beams", S.planar_solids, fm.beams),
                           ("members", S.member_solids, fm.members), ("nodes", S.node_solids, fm.nodes)):
        t0 = time.perf_counter()
        shapes[name] = fn(desc)
        times[name] = (time.perf_counter() - t0) / len(shapes[name])
    n_solids = sum(len(v) for v in shapes.values())
    t_all = sum(times[k] * len(shapes[k]) for k in shapes)
    # validity on a sample (BRepCheck is slower than building)
    rng = np.random.default_rng(0)
    valid = {}
    for k, v in shapes.items():
        idx = rng.choice(len(v), size=min(200, len(v)), replace=False)
        valid[k] = all(S.is_valid(v[i]) for i in idx)
        if k in ("panels", "beams"):
            valid[k] = valid[k] and all(set(S.face_types(v[i])) == {"plane"} for i in idx[:50])

    step_s = step_mb = check_s = None
    if step:
        groups = [Group(k, shapes[k], color=c, names=list(getattr(fm, k).names))
                  for k, c in (("panels", (0.55, 0.75, 0.9)), ("beams", (0.45, 0.45, 0.5)),
                               ("members", (0.7, 0.35, 0.15)), ("nodes", (0.2, 0.2, 0.22)))]
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "fabrication.step")
            t0 = time.perf_counter()
            export_step(path, Model("bench fabrication", groups))
            step_s = time.perf_counter() - t0
            step_mb = os.path.getsize(path) / 2 ** 20
            # the cheap check the CLI can run: parse, transfer one group (members) only
            from cyclidic_cad.occ.step import check_step
            t0 = time.perf_counter()
            chk = check_step(path, expect_faces=sum(len(S.face_types(s)) for s in shapes["members"]),
                             groups=("members",))
            check_s = time.perf_counter() - t0

    rows = [
        ["patches / panels / beams", f"{rep.patches} / {rep.panels} / {rep.beams}",
         f"members {rep.members}, nodes {rep.nodes}", ""],
        ["panel mesh + node axes", f"{t_layout:.3f} s", f"{t_layout / rep.panels * 1e6:.1f} us/panel",
         "target < 1 s: " + ("met" if t_layout < 1.0 else "MISSED")],
        ["solid descriptions (numpy)", f"{t_desc:.3f} s", f"{t_desc / (rep.panels + rep.beams) * 1e6:.1f} us/solid",
         "panels, beams, members, nodes"],
        ["baseline MakeBox", f"{t_box * 1e6:.0f} us", "per solid", "same run"],
    ]
    for k in shapes:
        rows.append([f"OCCT {k}", f"{times[k] * len(shapes[k]):.2f} s", f"{times[k] * 1e6:.0f} us/solid",
                     f"{times[k] / t_box:.1f} x box; valid {valid[k]}"])
    per = t_all / n_solids
    rows.append(["OCCT all solids", f"{t_all:.2f} s", f"{per * 1e6:.0f} us/solid",
                 "target <= 300 us: " + ("met" if per <= 300e-6 else "MISSED")])
    if step:
        rows.append(["STEP (XCAF, named groups)", f"{step_s:.1f} s", f"{step_mb:.1f} MB",
                     f"{n_solids} solids: {step_s / n_solids * 1e3:.2f} ms, {step_mb * 1024 / n_solids:.1f} kB each"])
        rows.append(["STEP check_step (members)", f"{check_s:.1f} s", f"ok {chk.ok}",
                     f"{chk.file_faces} faces in file"])
    rows.append(["worst planarity / torsion", f"{rep.worst_panel_planarity:.1e}", f"{rep.worst_torsion:.1e} rad",
                 f"offset dist err {rep.worst_offset_distance_error:.1e}"])
    rows.append(["peak memory (RSS)", f"{peak_mb():.0f} MB", "", ""])
    table(rows, ["step", "time / value", "per item", "note"])
    record("fabrication", {
        "patches": rep.patches, "panels": rep.panels, "beams": rep.beams, "members": rep.members, "nodes": rep.nodes,
        "layout_and_axes_s": t_layout, "layout_target_met": bool(t_layout < 1.0), "descriptions_s": t_desc,
        "baseline_makebox_us": t_box * 1e6,
        **{f"occ_{k}_us_per_solid": times[k] * 1e6 for k in times},
        "occ_all_us_per_solid": per * 1e6, "occ_target_met": bool(per <= 300e-6), "occ_total_s": t_all,
        "valid_sample": valid, "step_s": step_s, "step_mb": step_mb, "step_check_s": check_s, "peak_rss_mb": peak_mb(),
        "worst_panel_planarity": rep.worst_panel_planarity, "worst_torsion_rad": rep.worst_torsion,
        "worst_offset_distance_error": rep.worst_offset_distance_error, "seam_gap": rep.seam_gap,
        "total_glass_area": rep.total_glass_area, "total_beam_length": rep.total_beam_length,
    })


if __name__ == "__main__":
    main(step="--no-step" not in sys.argv)
