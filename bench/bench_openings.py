"""Openings benchmark (issue 25): building nets around irregular vertices, against release a00308f
measured in the same run.

Cases: the 48-face cube-sphere dome with four valence-3 vertices (spherical caps), the torus
corner (one valence-3 vertex, spherical caps), CGAL's ``cross_quad.off`` after two Catmull-Clark
steps (608 faces, 24 openings; without caps, and with spherical caps), and ``complete01.obj``
from ``../shared/data/real`` (768 faces, eight valence-6 vertices) when it is there.  Each case
runs in its own process, once with this tree and once with a checkout of a00308f (``git
worktree``; a baseline run longer than ``--baseline-timeout`` seconds is stopped and reported as
a lower bound), and prints the wall time, whether the openings closed, the closure and the ratio.

Run: ``python bench/bench_openings.py [--baseline-timeout S] [CASE ...]`` (writes
bench/results.json key "openings").
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from _results import record, table  # noqa: E402

BASELINE = "a00308f"
REAL = os.path.join(os.path.dirname(ROOT), "shared", "data", "real")
CGAL = os.path.join(ROOT, "tests", "data", "real", "cgal", "cross_quad.off")

CASES = {
    "dome": ("from cyclidic_cad.openings.testmeshes import cube_sphere_dome\nm = cube_sphere_dome(4)", "sphere"),
    "torus_corner": ("from cyclidic_cad.openings.testmeshes import torus_corner3\nm = torus_corner3()", "sphere"),
    "cross_quad": ("from cyclidic_cad.optimize import catmull_clark\nfrom cyclidic_cad.remesh.readers import read_mesh\n"
                   f"m = catmull_clark(catmull_clark(read_mesh({CGAL!r}).to_quadmesh()))", None),
    "cross_quad_caps": ("from cyclidic_cad.optimize import catmull_clark\nfrom cyclidic_cad.remesh.readers import read_mesh\n"
                        f"m = catmull_clark(catmull_clark(read_mesh({CGAL!r}).to_quadmesh()))", "sphere"),
    "complete01": ("from cyclidic_cad.remesh.readers import read_mesh\n"
                   f"m = read_mesh({os.path.join(REAL, 'complete01.obj')!r}).to_quadmesh()", None),
}

RUN = """
import json, time, warnings
import numpy as np
warnings.simplefilter("ignore", RuntimeWarning)
{make}
from cyclidic_cad.openings import build_openings
t = time.perf_counter()
try:
    r = build_openings(m, caps={caps!r})
    out = dict(seconds=time.perf_counter() - t, faces=int(m.n_faces), closed=r.net is not None,
               closure=float(np.max(r.closure)) if r.net is not None and len(r.closure) else None,
               vertices=r.net.mesh.vertices.tolist() if r.net is not None else None, message=r.message[:200])
except Exception as exc:
    out = dict(seconds=time.perf_counter() - t, faces=int(m.n_faces), closed=False, closure=None, vertices=None,
               message=f"{{type(exc).__name__}}: {{exc}}"[:200])
print(json.dumps(out))
"""


def run_case(tree, name, timeout):
    make, caps = CASES[name]
    env = dict(os.environ, PYTHONPATH=tree, OMP_NUM_THREADS="1")
    t = time.perf_counter()
    try:
        p = subprocess.run([sys.executable, "-c", RUN.format(make=make, caps=caps)], env=env, capture_output=True,
                           text=True, timeout=timeout, cwd=tree)
    except subprocess.TimeoutExpired:
        return dict(seconds=time.perf_counter() - t, timed_out=True, closed=None, closure=None, vertices=None,
                    message=f"stopped after {timeout:g} s")
    if p.returncode != 0:
        return dict(seconds=time.perf_counter() - t, closed=False, closure=None, vertices=None,
                    message=p.stderr.strip().splitlines()[-1][:200] if p.stderr.strip() else f"exit {p.returncode}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*", default=[c for c in CASES if c != "complete01" or os.path.isdir(REAL)])
    ap.add_argument("--baseline-timeout", type=float, default=900.0)
    a = ap.parse_args()
    base = tempfile.mkdtemp(prefix="bench_openings_base_")
    subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", base, BASELINE], check=True, capture_output=True)
    rows, results = [], {}
    try:
        for name in a.cases:
            new = run_case(ROOT, name, None)
            old = run_case(base, name, a.baseline_timeout)
            same = None
            if new.get("vertices") and old.get("vertices"):
                import numpy as np
                V, W = np.array(new["vertices"]), np.array(old["vertices"])
                size = float(np.ptp(W, axis=0).max())
                same = float(np.abs(V - W).max() / size) if V.shape == W.shape else None
            ratio = old["seconds"] / new["seconds"]
            bound = ">" if old.get("timed_out") else ""
            rows.append([name, new.get("faces", ""), f"{new['seconds']:.2f}", f"{bound}{old['seconds']:.1f}",
                         f"{bound}{ratio:.1f}x", new["closed"], "" if new["closure"] is None else f"{new['closure']:.1e}",
                         "" if same is None else f"{same:.1e}"])
            results[name] = {"seconds": new["seconds"], "baseline_seconds": old["seconds"],
                             "baseline_timed_out": bool(old.get("timed_out")), "ratio": ratio, "closed": new["closed"],
                             "closure": new["closure"], "vertices_vs_baseline": same, "message": new["message"],
                             "baseline_message": old["message"]}
            print(f"{name}: {new['message']}", flush=True)
    finally:
        subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", base], capture_output=True)
        shutil.rmtree(base, ignore_errors=True)
    table(rows, ["case", "faces", "now s", f"{BASELINE} s", "ratio", "closed", "closure", "vertices vs base"])
    record("openings", {"baseline": BASELINE, "cases": results})


if __name__ == "__main__":
    main()
