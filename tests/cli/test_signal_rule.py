"""The signal rule (issue 28): from the program's first step to its last rename, a termination
signal leaves the complete outputs with exit 0, or nothing new with exit 128 + N and one line.

The random-time campaign of 200 runs is ``bench/bench_signals.py``; here a dozen stratified
times over one build, and the windows a random campaign rarely hits, made to happen on purpose:
a signal just after the last rename, during the moves, after ``main`` returned, and while the
interpreter shuts down.
"""
import os
import signal
import subprocess
import sys
import time

import pytest

from .signal_runs import BUILD, ROOT, SIGNALS, signal_run

pytestmark = pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux /proc")


@pytest.fixture(scope="module")
def build_seconds(tmp_path_factory):
    out = tmp_path_factory.mktemp("base")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "cyclidic_cad.cli", *BUILD, "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return time.monotonic() - t0


@pytest.mark.parametrize("k", range(12))
def test_a_signal_at_any_time_leaves_everything_or_nothing(tmp_path, build_seconds, k):
    """Stratified times from the first milliseconds to past the end, the three signals in turn."""
    delay = build_seconds * (k + 0.5) / 11.0 if k else 0.03
    r = signal_run(str(tmp_path / "out"), SIGNALS[k % 3], delay)
    assert not r["verdict"].startswith("broken"), r
    if r["verdict"] == "startup":   # only before the program's handlers: the interpreter's start-up
        assert delay < 1.0, r           # (tens of ms; a loaded CI machine may take longer)


def _program(code: str, tmp_path):
    """Run ``code`` as the program would run (``run()`` at the end), from ``tmp_path``."""
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)


def test_a_signal_just_after_the_last_rename_keeps_the_outputs_and_exit_0(tmp_path):
    """SIGHUP sent by the build to itself the moment ``commit`` has moved the last file (the
    SIGHUP 9.75 s into a hangar build of the campaign): exit 0, every file, no message."""
    code = ("import os, signal, sys\n"
            "from cyclidic_cad.cli import pipeline, run\n"
            "real = pipeline.commit\n"
            "def commit(moves, aside):\n"
            "    real(moves, aside)\n"
            "    os.kill(os.getpid(), signal.SIGHUP)\n"
            "pipeline.commit = commit\n"
            f"sys.argv = ['cyclidic-cad', *{BUILD!r}, '--out', 'out']\n"
            "run()\n")
    r = _program(code, tmp_path)
    assert r.returncode == 0, (r.returncode, r.stderr)
    assert sorted(os.listdir(tmp_path / "out")) == ["four_patch_crease.report.json", "four_patch_crease.step"]
    assert r.stderr == "", r.stderr


def test_a_signal_during_the_moves_is_held_until_they_are_done(tmp_path):
    """SIGTERM sent between the first and the second output's renames: held back, then only
    recorded: exit 0."""
    code = ("import os, signal, sys\n"
            "from cyclidic_cad.cli import safety, run\n"
            "real = os.replace\n"
            "n = [0]\n"
            "def replace(a, b):\n"
            "    real(a, b)\n"
            "    final = os.path.basename(os.path.dirname(os.path.abspath(b))) == 'out'\n"
            "    n[0] += final and not os.path.basename(b).startswith('.')\n"
            "    if final and n[0] == 1:  # the first output moved into place, the others to come\n"
            "        os.kill(os.getpid(), signal.SIGTERM)\n"
            "safety.os.replace = replace\n"
            f"sys.argv = ['cyclidic-cad', *{BUILD!r}, '--out', 'out']\n"
            "run()\n")
    r = _program(code, tmp_path)
    assert r.returncode == 0, (r.returncode, r.stderr)
    assert sorted(os.listdir(tmp_path / "out")) == ["four_patch_crease.report.json", "four_patch_crease.step"]


@pytest.mark.parametrize("status_args", [(0, ["templates"]), (2, ["build", "no_such_template"])])
def test_a_signal_after_main_returned_does_not_kill_the_program(tmp_path, status_args):
    """``run()`` leaves the signals ignored once ``main`` has returned: the interpreter's shutdown
    (which puts back the default action for Python handlers) cannot turn exit 0 or 2 into a
    killed-by-signal status."""
    status, args = status_args
    code = ("import os, signal, sys, time\n"
            "import cyclidic_cad.cli as cli\n"
            "real = cli.main\n"
            "def main(*a, **k):\n"
            "    s = real(*a, **k)\n"
            "    os.kill(os.getpid(), signal.SIGTERM)\n"
            "    return s\n"
            "cli.main = main\n"
            "import atexit\n"
            "atexit.register(lambda: os.kill(os.getpid(), signal.SIGINT))\n"
            f"sys.argv = ['cyclidic-cad', *{args!r}]\n"
            "cli.run()\n")
    r = _program(code, tmp_path)
    assert r.returncode == status, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and len(r.stderr.splitlines()) == (status != 0), r.stderr


def test_a_signal_before_the_command_runs_is_one_line_and_128_plus_n(tmp_path):
    """A signal while the arguments are parsed (the parser imports the pipeline: numpy, scipy) ends
    the command with one line and 128 + N, not a ``KeyboardInterrupt`` traceback."""
    code = ("import os, signal, sys\n"
            "import cyclidic_cad.cli as cli\n"
            "real = cli.parser\n"
            "def parser():\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    return real()\n"
            "cli.parser = parser\n"
            "sys.argv = ['cyclidic-cad', 'build', 'four_patch_crease', '--out', 'out']\n"
            "cli.run()\n")
    r = _program(code, tmp_path)
    assert r.returncode == 128 + signal.SIGINT, (r.returncode, r.stderr)
    assert r.stderr.splitlines() == ["cyclidic-cad: interrupted (SIGINT); nothing was written"], r.stderr
    assert not (tmp_path / "out").exists()


def test_importing_the_command_line_loads_no_numpy(tmp_path):
    """The program's handlers are in place before anything heavy is imported: ``import
    cyclidic_cad.cli`` (what the ``cyclidic-cad`` script does first) imports neither numpy nor
    scipy (not even argparse), and ``run`` installs the handlers as its first step."""
    code = ("import sys\n"
            "import cyclidic_cad.cli\n"
            "print(sorted(m for m in ('numpy', 'scipy', 'OCP', 'argparse') if m in sys.modules))\n")
    r = _program(code, tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]", r.stdout
