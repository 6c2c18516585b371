"""The signal campaign of issue 28: termination signals at random times over a build.

``RUNS`` builds of ``four_patch_crease`` (``--panels none --format step``, with the STEP re-read
check) are each sent SIGTERM, SIGINT or SIGHUP at a time drawn uniformly from zero to 1.1 times
the build's own duration (measured first, in the same run).  Each outcome is judged by
``tests/cli/signal_runs.py``: "complete" (exit 0, every file, the report listing them),
"nothing" (exit 128 + N, no new file, one line), "startup" (the interpreter's start-up, before
the program's handlers were in place: the interpreter's own action, nothing written) or
"broken".

Run: ``python bench/bench_signals.py [RUNS] [SEED]`` (default 200 runs, seed 28; prints the counts
and any broken run, writes bench/results.json key "signals").
"""
import collections
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests", "cli"))

from _results import record  # noqa: E402
from signal_runs import BUILD, ROOT, SIGNALS, signal_run  # noqa: E402


def main(runs=200, seed=28):
    work = tempfile.mkdtemp(prefix="bench_signals_")
    try:
        t0 = time.monotonic()
        r = subprocess.run([sys.executable, "-m", "cyclidic_cad.cli", *BUILD, "--out", os.path.join(work, "base")],
                           cwd=ROOT, capture_output=True, text=True)
        build = time.monotonic() - t0
        assert r.returncode == 0, r.stderr
        rng = random.Random(seed)
        counts, broken, startup = collections.Counter(), [], []
        for i in range(runs):
            sig, delay = rng.choice(SIGNALS), rng.uniform(0.0, 1.1 * build)
            out = signal_run(os.path.join(work, str(i)), sig, delay)
            verdict = "broken" if out["verdict"].startswith("broken") else out["verdict"]
            counts[verdict] += 1
            if verdict == "broken":
                broken.append({"run": i, "signal": int(sig), "delay_s": delay, "verdict": out["verdict"]})
                print(f"run {i}: signal {int(sig)} at {delay:.3f} s: {out['verdict']}")
            elif verdict == "startup":
                startup.append(delay)
            shutil.rmtree(os.path.join(work, str(i)), ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{runs} runs over a {build:.2f} s build: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    if startup:
        print(f"start-up window: signals at {min(startup) * 1e3:.0f}-{max(startup) * 1e3:.0f} ms came before the program's "
              "handlers (the interpreter's own action)")
    record("signals", {"runs": runs, "seed": seed, "build_s": build, "counts": dict(counts), "broken": broken,
                       "startup_delays_s": startup})
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:3])))
