"""Shared helpers of the benchmark scripts: timing and ``bench/results.json``."""
import json
import os
import platform
import time

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results.json")


def best_of(fn, repeat=5):
    """Smallest wall time of ``repeat`` calls (seconds) and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def record(key, data):
    """Merge ``data`` under ``key`` into bench/results.json (read, modify, write atomically)."""
    try:
        with open(RESULTS) as fh:
            allres = json.load(fh)
    except (OSError, ValueError):
        allres = {}
    data = dict(data)
    data["machine"] = {"python": platform.python_version(), "cpus": os.cpu_count(), "platform": platform.platform()}
    allres[key] = data
    tmp = RESULTS + ".part"
    with open(tmp, "w") as fh:
        json.dump(allres, fh, indent=1, sort_keys=True)
    os.replace(tmp, RESULTS)


def table(rows, header):
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    line = "  ".join(str(h).ljust(w) for h, w in zip(header, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
