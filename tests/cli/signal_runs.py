"""One build of the command line ended by a signal at a chosen time, and what it left (issue 28).

The signal rule: from the program's first step to its last rename, a termination signal leaves
either the complete outputs with exit 0, or nothing new with exit 128 + N and one line on
standard error.  Only the interpreter's own start-up (before the first line of ``cyclidic_cad``
runs and installs the handlers) is outside: a signal then takes the interpreter's own action (the
default action for SIGTERM and SIGHUP; for SIGINT Python's ``KeyboardInterrupt`` and its
traceback), which :func:`signal_run` reports as ``"startup"`` after checking, from
``/proc/PID/status``, that the program's handlers were not in place when it was sent (SIGTERM not
caught yet: the program installs its three handlers together; Python itself catches only SIGINT).

Used by ``tests/cli/test_signal_rule.py`` (a few dozen times) and ``bench/bench_signals.py``
(the 200-run campaign).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = ["build", "four_patch_crease", "--panels", "none", "--format", "step"]
FILES = ("four_patch_crease.step", "four_patch_crease.report.json")


def catches(pid: int, sig: int) -> bool:
    """Does process ``pid`` catch ``sig`` (a handler is installed: ``SigCgt`` of /proc)?"""
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("SigCgt:"):
                    return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    except OSError:
        pass
    return False


def signal_run(out_dir: str, sig: int, delay: float, args=BUILD, files=FILES) -> dict:
    """Start ``cyclidic-cad ARGS --out OUT_DIR``, send ``sig`` after ``delay`` seconds (unless it
    has ended), and judge the outcome: a dict with ``verdict`` ("complete", "nothing",
    "startup" or "broken: ..."), ``status``, ``stderr``, ``files``."""
    os.makedirs(out_dir, exist_ok=True)
    before = set(os.listdir(out_dir))
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "cyclidic_cad.cli", *args, "--out", out_dir], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    caught = catches(proc.pid, signal.SIGTERM)   # the program's handlers are in place
    sent = proc.poll() is None
    if sent:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    names = sorted(set(os.listdir(out_dir)) - before)
    r = {"status": proc.returncode, "stderr": err, "files": names, "sent": sent, "caught": caught}
    lines = err.strip().splitlines()

    def broken(why):
        r["verdict"] = f"broken: {why}"
        return r

    if sent and not caught and proc.returncode != 0 and not names:
        r["verdict"] = "startup"  # the interpreter's own start-up, before the program's handlers
        return r
    if "Traceback" in err:
        return broken("a traceback")
    if any(n.endswith(".part") or n.startswith(".") for n in names):
        return broken(f"a staging file or folder left: {names}")
    if proc.returncode == 0:
        if names != sorted(files):
            return broken(f"exit 0 with the files {names}")
        with open(os.path.join(out_dir, files[-1]), encoding="utf-8") as fh:
            listed = sorted(json.load(fh)["files"])
        if listed != sorted(files):
            return broken(f"the report lists {listed}")
        r["verdict"] = "complete"
        return r
    if proc.returncode == 128 + sig:
        if names:
            return broken(f"exit {proc.returncode} with new files {names}")
        if len(lines) != 1 or "interrupted" not in lines[0]:
            return broken(f"exit {proc.returncode} with {len(lines)} lines on stderr: {err!r}")
        r["verdict"] = "nothing"
        return r
    return broken(f"exit status {proc.returncode}")


SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
