"""Fixtures for the FreeCAD workbench tests: a private FreeCAD user folder with the workbench
installed by ``workbench/install.py`` (so the tests use the same install a user runs), and
``run(script, **params)`` that runs a script of ``fc_scripts/`` in ``freecadcmd`` and returns
its JSON results.  Everything is skipped when ``freecadcmd`` is absent."""
import importlib.util
import json
import os
import shutil
import subprocess
import uuid

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fc_scripts")
FREECADCMD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
FREECAD_GUI = shutil.which("freecad") or shutil.which("FreeCAD")

requires_freecad = pytest.mark.skipif(FREECADCMD is None, reason="freecadcmd is not installed")


def load_installer():
    spec = importlib.util.spec_from_file_location("cyclidic_wb_install", os.path.join(ROOT, "workbench", "install.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class FreeCADRunner:
    def __init__(self, home, workdir):
        self.home = home
        self.workdir = workdir
        self.env = dict(os.environ, FREECAD_USER_HOME=home, QTWEBENGINE_CHROMIUM_FLAGS="--no-sandbox",
                        PYTHONDONTWRITEBYTECODE="1")
        for k in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
            self.env.pop(k, None)

    def _io(self, params):
        tag = uuid.uuid4().hex[:8]
        pin = os.path.join(self.workdir, f"in_{tag}.json")
        pout = os.path.join(self.workdir, f"out_{tag}.json")
        with open(pin, "w") as f:
            json.dump(params, f)
        env = dict(self.env, CYCLIDIC_TEST_IN=pin, CYCLIDIC_TEST_OUT=pout, CYCLIDIC_TEST_DIR=self.workdir)
        return env, pout

    @staticmethod
    def _result(proc, pout, what):
        if not os.path.exists(pout):
            pytest.fail(f"{what} wrote no result (exit {proc.returncode})\n--- stdout\n{proc.stdout[-4000:]}\n"
                        f"--- stderr\n{proc.stderr[-4000:]}")
        with open(pout) as f:
            res = json.load(f)
        if res.get("error"):
            pytest.fail(f"{what} failed inside FreeCAD:\n{res['error']}\n--- stderr\n{proc.stderr[-2000:]}")
        res["_console"] = proc.stdout[-50000:] + proc.stderr[-50000:]  # FreeCAD's console (report view) text
        return res

    def run(self, script, timeout=600, **params):
        env, pout = self._io(params)
        proc = subprocess.run([FREECADCMD, os.path.join(SCRIPTS, script)], env=env, cwd=self.workdir,
                              capture_output=True, text=True, timeout=timeout)
        return self._result(proc, pout, script)

    def run_gui(self, script, timeout=600, **params):
        env, pout = self._io(params)
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", FREECAD_GUI, os.path.join(SCRIPTS, script)]
        proc = subprocess.run(cmd, env=env, cwd=self.workdir, capture_output=True, text=True, timeout=timeout)
        return self._result(proc, pout, script)


@pytest.fixture(scope="session")
def installer():
    return load_installer()


@pytest.fixture(scope="session")
def freecad(tmp_path_factory, installer):
    if FREECADCMD is None:
        pytest.skip("freecadcmd is not installed")
    home = str(tmp_path_factory.mktemp("fc_home"))
    work = str(tmp_path_factory.mktemp("fc_work"))
    runner = FreeCADRunner(home, work)
    mod_dir = installer.default_mod_dir(env=runner.env)
    assert os.path.realpath(mod_dir).startswith(os.path.realpath(home)), \
        f"FreeCAD ignored FREECAD_USER_HOME (Mod folder {mod_dir}); refusing to install into the real user folder"
    runner.installed = installer.install(mod_dir=mod_dir, link=True)
    return runner


@pytest.fixture
def fresh_freecad(tmp_path):
    """``make()`` -> a runner with a new, empty FreeCAD user folder (nothing installed), for
    tests that install the workbench their own way (a wheel, a git clone)."""
    if FREECADCMD is None:
        pytest.skip("freecadcmd is not installed")

    def make(name="fresh"):
        home = tmp_path / f"{name}_home"
        work = tmp_path / f"{name}_work"
        home.mkdir()
        work.mkdir()
        return FreeCADRunner(str(home), str(work))
    return make
