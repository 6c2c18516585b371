"""The whole ``cyclidic-cad build`` on grid nets: every stage's time per solid at 1 and 2 workers,
and the whole build against the release before issue 17, side by side in one run.

The nets are cone grids (circular: isosceles trapezoids; natural frame) of about 1k, 4k and 16k
patches, built with the default fabrication of a file (2 x 2 panels per patch, beams on every
panel edge, curved members): about 10 solids per patch.  Each build runs in its own process
(``python -m cyclidic_cad.cli build NET.json --jobs N``); its stage times come from the report's
``timings_s``, its CPU time (user + system of the process and its children: the STEP check and
the workers) from ``wait4``.  The baseline is the same command of the commit before this work
(``--baseline COMMIT``, default f348e99, checked out with ``git worktree add`` into
``/tmp/issue17_base`` if that directory does not exist; nothing is committed), run on the same
1k net in the same run.  The machine is shared: wall times are noisy, CPU times less so.
"check cpu / step": the STEP check process's CPU (its stages, without its imports, which overlap
the net and the fabrication) over the STEP writing time; "check wait / step": the time the build
waits for the STEP and solid checks after the picture, over the STEP writing time.

Run: ``python bench/bench_build.py [--sizes 1000,4000,16000] [--jobs 1,2] [--baseline f348e99]``
(prints a table, merges bench/results.json key "build").
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

STAGES = ("fabrication", "solids", "solid_check", "step", "step_check", "png")


def grid_net(patches: int, path: str) -> int:
    """A cone grid of about ``patches`` patches (8k x 5k) written as a JSON net with its frame."""
    from cyclidic_cad import CyclidicNet, primitives
    from cyclidic_cad.mesh_io import write_json
    k = math.sqrt(patches / 40.0)
    m = primitives.cone(r0=10.0, r1=4.0, height=8.0, nu=int(round(8 * k)), nv=int(round(5 * k)),
                        u_range=(0.0, 1.5 * math.pi))
    write_json(path, m, CyclidicNet.natural(m).frame, unit="m")
    return m.n_faces


def run_build(root: str, net: str, out: str, extra=()) -> dict:
    """One build in a child process with ``root`` on PYTHONPATH: the report, wall and CPU time."""
    env = dict(os.environ, PYTHONPATH=root, PYTHONDONTWRITEBYTECODE="1")
    t = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "cyclidic_cad.cli", "build", net, "--out", out, "-q", *extra],
                            cwd=root, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    err = proc.stderr.read().decode(errors="replace")
    if status != 0:
        raise RuntimeError(f"build failed in {root}: {err[-500:]}")
    name = os.path.splitext(os.path.basename(net))[0]
    with open(os.path.join(out, f"{name}.report.json")) as fh:
        rep = json.load(fh)
    # wait4 counts the build and the children it waited for (STEP check, pool workers)
    return {"report": rep, "wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime}


def baseline_root(commit: str) -> str:
    path = "/tmp/issue17_base"
    if not os.path.isdir(path):
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", path, commit], check=True)
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,4000,16000")
    ap.add_argument("--jobs", default="1,2")
    ap.add_argument("--baseline", default="f348e99")
    ap.add_argument("--no-baseline", action="store_true")
    a = ap.parse_args()
    sizes = [int(x) for x in a.sizes.split(",")]
    jobs = [int(x) for x in a.jobs.split(",")]
    work = tempfile.mkdtemp(prefix="issue17_bench_", dir="/tmp")
    rows, results = [], {"cases": []}
    for n in sizes:
        net = os.path.join(work, f"grid{n}.json")
        patches = grid_net(n, net)
        for j in jobs:
            r = run_build(ROOT, net, os.path.join(work, f"out{n}_{j}"), ["--jobs", str(j)])
            rep = r["report"]
            solids = rep["panels"] + rep["beams"] + rep["members"] + rep["nodes"]
            ms = {s: 1e3 * rep["timings_s"].get(s, 0.0) / solids for s in STAGES}
            case = {"patches": patches, "solids": solids, "jobs": j, "wall_s": r["wall_s"], "cpu_s": r["cpu_s"],
                    "ms_per_solid": ms, "total_ms_per_solid": 1e3 * r["wall_s"] / solids,
                    "step_bytes_per_solid": rep.get("step_bytes", 0) / solids, "step_valid": rep["step_valid"],
                    "checked": rep.get("solid_check", {}).get("checked"),
                    # the STEP check process's own CPU (its imports overlap the build) against the STEP writing
                    "step_check_cpu_s": rep.get("step_check", {}).get("cpu_s"),
                    "check_cpu_over_step": (sum(rep.get("step_check", {}).get("cpu_s", {}).values())
                                            / rep["timings_s"]["step"]) if rep["timings_s"].get("step") else None,
                    "check_wait_over_step": (rep["timings_s"].get("step_check", 0.0) + rep["timings_s"].get("solid_check", 0.0))
                                            / rep["timings_s"]["step"] if rep["timings_s"].get("step") else None}
            results["cases"].append(case)
            rows.append([patches, solids, j] + [f"{ms[s]:.3f}" for s in STAGES]
                        + [f"{case['total_ms_per_solid']:.2f}", f"{r['wall_s']:.1f}", f"{r['cpu_s']:.1f}",
                           f"{case['check_cpu_over_step']:.2f}" if case["check_cpu_over_step"] is not None else "-",
                           f"{case['check_wait_over_step']:.2f}" if case["check_wait_over_step"] is not None else "-"])
            print(rows[-1], flush=True)
        if n == sizes[0] and not a.no_baseline:
            root = baseline_root(a.baseline)
            b = run_build(root, net, os.path.join(work, f"base{n}"))
            cur = [c for c in results["cases"] if c["patches"] == patches]
            best = min(cur, key=lambda c: c["wall_s"])
            br = b["report"]
            bsolids = br["panels"] + br["beams"] + br["members"] + br.get("nodes", 0)
            results["baseline"] = {"commit": a.baseline, "patches": patches, "wall_s": b["wall_s"], "cpu_s": b["cpu_s"],
                                   "timings_s": br["timings_s"], "solids": bsolids,
                                   "ms_per_solid": {s: 1e3 * br["timings_s"].get(s, 0.0) / bsolids for s in STAGES},
                                   "total_ms_per_solid": 1e3 * b["wall_s"] / bsolids,
                                   "speedup_per_solid_wall": (b["wall_s"] / bsolids) / (best["wall_s"] / best["solids"]),
                                   "speedup_wall": b["wall_s"] / best["wall_s"],
                                   "speedup_cpu": b["cpu_s"] / best["cpu_s"], "best_jobs": best["jobs"]}
            print(f"baseline {a.baseline} on {patches} patches ({bsolids} solids: its fabrication defaults differ): "
                  f"{b['wall_s']:.1f} s wall, {b['cpu_s']:.1f} s CPU; "
                  f"now {best['wall_s']:.1f} s wall ({best['jobs']} jobs), {best['cpu_s']:.1f} s CPU: "
                  f"{results['baseline']['speedup_wall']:.2f}x wall, {results['baseline']['speedup_cpu']:.2f}x CPU, "
                  f"{results['baseline']['speedup_per_solid_wall']:.2f}x per solid",
                  flush=True)
    from _results import RESULTS, record, table
    table(rows, ["patches", "solids", "jobs"] + [f"{s} ms" for s in STAGES]
          + ["total ms", "wall s", "cpu s", "check cpu / step", "check wait / step"])
    try:  # keep the cases (and baseline) of other sizes measured before
        with open(RESULTS) as fh:
            old = json.load(fh).get("build", {})
    except (OSError, ValueError):
        old = {}
    new = {(c["patches"], c["jobs"]) for c in results["cases"]}
    results["cases"] = sorted([c for c in old.get("cases", []) if (c["patches"], c["jobs"]) not in new]
                              + results["cases"], key=lambda c: (c["patches"], c["jobs"]))
    if "baseline" not in results and "baseline" in old:
        results["baseline"] = old["baseline"]
    record("build", results)


if __name__ == "__main__":
    main()
