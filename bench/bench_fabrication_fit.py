"""Fabrication fit benchmark (issue 12): the time of the fabrication model with curved members
(drops, trims, beam stops) against the same model with straight beams only, in one run.

Nets: cone grids of about 1k and 4k patches (as in ``bench/bench_build.py``), 2 x 2 panels per
patch, the CLI's defaults (dimensions from the panel size, beams on every panel edge; curved
members replacing the boundary beams).  Measured on one panel layout (built once):

* ``fit``: ``FabricationModel(layout, members=True)``, and with ``nodes="all"`` (beams and
  members also stop at node cylinders);
* baseline, same run: ``FabricationModel(layout, members=False)``: the same panels and beams
  (straight beams on the patch boundaries too) with no member to fit; the ratio ``fit /
  baseline`` is what the member fit costs;
* ``--against COMMIT``: the same ``fit`` measurement in a child process running the code of
  ``COMMIT`` (``git archive`` into ``/tmp/fabfit_<COMMIT>``; nothing is checked out), e.g.
  ``16017a9``, the commit before the member fit was batched: the speed-up over it, in the same run.

Run: ``python bench/bench_fabrication_fit.py [--sizes 1000,4000] [--against 16017a9]`` (prints a
table, merges bench/results.json key "fabrication_fit").
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

from _results import best_of, record, table  # noqa: E402

# the measurement, also run as a child process against another commit's code (stdout: JSON)
MEASURE = r"""
import json, math, sys, time
from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.fabrication import FabricationModel, FabricationSpec, panel_layout
patches, repeat, nodes = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
k = math.sqrt(patches / 40.0)
m = primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=int(round(8 * k)), nv=int(round(5 * k)),
                    u_range=(0.0, 1.5 * math.pi))
net = CyclidicNet.natural(m)
_ = net.patches
lay = panel_layout(net, counts=2)
_ = lay.edge_axes, lay.torsion()
best, fm = float("inf"), None
for _ in range(repeat):
    t = time.perf_counter()
    fm = FabricationModel(lay, FabricationSpec(counts=2, members=True, nodes=nodes))
    best = min(best, time.perf_counter() - t)
print(json.dumps({"patches": m.n_faces, "seconds": best, "members": len(fm.members), "beams": len(fm.beams),
                  "panels": len(fm.panels)}))
"""


def measure_commit(commit: str, patches: int, repeat: int, nodes: str) -> dict:
    """Run :data:`MEASURE` in a child process on the code of ``commit`` (exported with
    ``git archive``, nothing checked out)."""
    root = f"/tmp/fabfit_{commit}"
    if not os.path.isdir(os.path.join(root, "cyclidic_cad")):
        os.makedirs(root, exist_ok=True)
        arch = subprocess.run(["git", "-C", ROOT, "archive", commit, "cyclidic_cad"], check=True,
                              capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", root], input=arch, check=True)
    env = dict(os.environ, PYTHONPATH=root, PYTHONDONTWRITEBYTECODE="1")
    res = subprocess.run([sys.executable, "-c", MEASURE, str(patches), str(repeat), nodes], cwd="/tmp", env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(sizes, against=None, repeat=3):
    from cyclidic_cad import CyclidicNet, primitives
    from cyclidic_cad.fabrication import FabricationModel, FabricationSpec, panel_layout

    rows, results = [], []
    for n in sizes:
        k = math.sqrt(n / 40.0)
        m = primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=int(round(8 * k)), nv=int(round(5 * k)),
                            u_range=(0.0, 1.5 * math.pi))
        net = CyclidicNet.natural(m)
        _ = net.patches
        t_layout, lay = best_of(lambda: panel_layout(net, counts=2), 1)
        _ = lay.edge_axes, lay.torsion()
        t_base, base = best_of(lambda: FabricationModel(lay, FabricationSpec(counts=2, members=False)), repeat)
        t_fit, fm = best_of(lambda: FabricationModel(lay, FabricationSpec(counts=2, members=True)), repeat)
        t_nodes, _ = best_of(lambda: FabricationModel(lay, FabricationSpec(counts=2, members=True, nodes="all")),
                             repeat)
        r = {"patches": m.n_faces, "panels": len(fm.panels), "beams": len(fm.beams), "members": len(fm.members),
             "layout_s": t_layout, "baseline_no_members_s": t_base, "fit_s": t_fit, "fit_nodes_all_s": t_nodes,
             "fit_over_baseline": t_fit / t_base, "fit_nodes_over_baseline": t_nodes / t_base,
             "drop_rounds": fm.fit.get("member_drop_rounds")}
        if against:
            t0 = time.perf_counter()
            old = measure_commit(against, n, 1, "none")
            r["against"] = against
            r["against_fit_s"] = old["seconds"]
            r["speedup_over_against"] = old["seconds"] / t_fit
            r["against_wall_s"] = time.perf_counter() - t0
        results.append(r)
        rows.append([r["patches"], r["panels"], r["members"], f"{t_layout:.2f}", f"{t_base:.2f}", f"{t_fit:.2f}",
                     f"{r['fit_over_baseline']:.2f}", f"{t_nodes:.2f}",
                     f"{r['against_fit_s']:.1f} ({r['speedup_over_against']:.0f}x)" if against else "-"])
    table(rows, ["patches", "panels", "members", "layout s", "no members s", "fit s", "fit/base", "nodes=all s",
                 f"{against or 'old'} fit s"])
    record("fabrication_fit", {"sizes": results, "commit": _head()})
    return results


def _head() -> str:
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,4000")
    ap.add_argument("--against", default=None, help="time the fit at this commit too (e.g. 16017a9)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    main([int(x) for x in a.sizes.split(",")], a.against, a.repeat)
