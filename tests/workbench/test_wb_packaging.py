"""Packaging of the workbench, checked against the file system and FreeCAD itself:

* a wheel (not an editable install) carries the workbench and the templates; installed into a
  fresh virtualenv without any CAD kernel, its ``cyclidic-cad freecad-install`` puts a workbench
  into a private FreeCAD user folder from which freecadcmd imports both the workbench and the
  core (from that folder, not from this checkout) and builds a net;
* a ``git clone`` of the repository in FreeCAD's ``Mod/`` folder (what the Addon Manager makes)
  is registered through the root ``package.xml``.
"""
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FREECADCMD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")

pytestmark = pytest.mark.skipif(FREECADCMD is None, reason="freecadcmd is not installed")

OFFLINE_HINTS = ("Could not find a version", "No matching distribution", "NewConnectionError",
                 "Temporary failure in name resolution", "Network is unreachable", "connection")


def _source_files():
    """Paths (relative to the repository) that a wheel must ship, from the file system."""
    out = set()
    for top, exts in (("cyclidic_cad", (".py", ".json")), (os.path.join("workbench", "freecad"), (".py", ".svg")),
                      ("templates", (".py",))):
        for d, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [x for x in dirs if x != "__pycache__"]
            out.update(os.path.relpath(os.path.join(d, f), ROOT) for f in files if f.endswith(exts))
    out.update({os.path.join("workbench", "install.py"), os.path.join("workbench", "package.xml")})
    return out


def _wheel_name(rel):
    rel = rel.replace(os.sep, "/")
    for src, dst in (("workbench/", "cyclidic_cad/_workbench/"), ("templates/", "cyclidic_cad/_templates/")):
        if rel.startswith(src):
            return dst + rel[len(src):]
    return rel


def _python_with_numpy_scipy():
    """A Python whose own site-packages has numpy and scipy (for a --system-site-packages venv):
    FreeCAD's (Debian's python3) on the reference machine."""
    for exe in ("/usr/bin/python3", shutil.which("python3")):
        if exe and os.path.exists(exe):
            r = subprocess.run([exe, "-I", "-c", "import sys, numpy, scipy; print(sys.prefix == sys.base_prefix)"],
                               capture_output=True, text=True)
            if r.returncode == 0 and r.stdout.strip() == "True":
                return exe
    return None


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built (with pip, from a copy of the tree so no build/ lands in the checkout)."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(os.path.join(ROOT, name), src / name)
    for name in ("cyclidic_cad", "workbench", "templates"):
        shutil.copytree(os.path.join(ROOT, name), src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    dist = tmp / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(src)],
                       capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        text = r.stdout + r.stderr
        if any(h.lower() in text.lower() for h in OFFLINE_HINTS):
            pytest.skip("pip cannot build the wheel offline (no setuptools/wheel for the isolated build):\n"
                        + text[-800:])
        pytest.fail(f"pip wheel failed:\n{text[-3000:]}")
    wheels = list(dist.glob("cyclidic_cad-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def test_wheel_ships_every_module_the_workbench_and_the_templates(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    missing = sorted(_wheel_name(f) for f in _source_files() if _wheel_name(f) not in names)
    assert not missing, f"the wheel misses {missing} (pyproject [tool.setuptools] packages / package-data)"
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    assert not [n for n in names if n.startswith(("workbench/", "templates/", "freecad/"))]  # nothing top-level


def test_installed_wheel_installs_a_workbench_freecad_loads(wheel, tmp_path, fresh_freecad, installer):
    base = _python_with_numpy_scipy()
    if base is None:
        pytest.skip("no Python with numpy and scipy of its own to make a --system-site-packages venv from")
    venv = tmp_path / "venv"
    subprocess.run([base, "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=120)
    py, cli = venv / "bin" / "python", venv / "bin" / "cyclidic-cad"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    probe = subprocess.run([str(py), "-c", "import importlib.util as u, cyclidic_cad; print(cyclidic_cad.__file__); "
                            "print(u.find_spec('OCP') is None and u.find_spec('cadquery') is None)"],
                           capture_output=True, text=True, env=env, cwd=str(tmp_path))
    core_file, no_kernel = probe.stdout.split()
    assert os.path.realpath(core_file).startswith(os.path.realpath(venv)), core_file  # not this checkout
    assert no_kernel == "True"  # freecad-install must work without OCP/cadquery
    runner = fresh_freecad("wheel")
    env = dict(env, FREECAD_USER_HOME=runner.home)
    mod_dir = installer.default_mod_dir(env=env)
    assert os.path.realpath(mod_dir).startswith(os.path.realpath(runner.home)), mod_dir
    r = subprocess.run([str(cli), "freecad-install", "--copy", "--mod-dir", mod_dir], capture_output=True, text=True,
                       env=env, cwd=str(tmp_path), timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    target = os.path.join(mod_dir, "cyclidic_wb")
    assert os.path.isfile(os.path.join(target, "package.xml"))
    assert not os.path.islink(os.path.join(target, "cyclidic_cad"))
    assert not os.path.exists(os.path.join(target, "cyclidic_cad", "_workbench"))  # not copied twice
    tmpl = subprocess.run([str(cli), "templates"], capture_output=True, text=True, env=env, cwd=str(tmp_path))
    assert tmpl.returncode == 0 and "marignane_hangar" in tmpl.stdout, tmpl.stderr
    shipped = os.path.join(os.path.dirname(core_file), "_templates")
    assert {f for f in os.listdir(os.path.join(ROOT, "templates")) if f.endswith(".py")} <= set(os.listdir(shipped))
    res = runner.run("fc_packaging.py")
    real_target = os.path.realpath(target)
    assert res["wb_file"].startswith(real_target + os.sep), res["wb_file"]
    assert res["core_file"].startswith(real_target + os.sep), res["core_file"]
    assert res["net_valid"] and res["net_faces"] == 4 * 3, res["net_status"]
    assert res["kernels_loaded"] == []


def test_git_clone_in_mod_is_registered_by_package_xml(fresh_freecad):
    if shutil.which("git") is None or not os.path.isdir(os.path.join(ROOT, ".git")):
        pytest.skip("needs git and a git checkout")
    runner = fresh_freecad("clone")
    clone = os.path.join(runner.home, "Mod", "cyclidic_cad")
    os.makedirs(os.path.dirname(clone))
    subprocess.run(["git", "clone", "-q", ROOT, clone], check=True, capture_output=True, timeout=120)
    res = runner.run("fc_packaging.py", package_xml=os.path.join(clone, "package.xml"))
    real = os.path.realpath(clone)
    assert res["wb_file"] == os.path.join(real, "workbench", "freecad", "cyclidic_wb", "__init__.py")
    assert res["core_file"] == os.path.join(real, "cyclidic_cad", "__init__.py")
    assert res["net_valid"] and res["net_faces"] == 4 * 3, res["net_status"]
    md = res["metadata"]
    # what the Addon Manager checks (0.20 AddonManager.validate_package_xml): maintainer email,
    # a repository url with a branch, an icon, a workbench entry; the icons exist in the clone
    assert md["version"] == "0.1.0" and all(m["email"] for m in md["maintainers"])
    assert [u for u in md["urls"] if u["type"] == "repository" and u["branch"]]
    (wb,) = md["workbenches"]
    assert wb["classname"] == "CyclidicWorkbench"
    assert os.path.isfile(os.path.join(clone, md["icon"]))
    assert os.path.isfile(os.path.join(clone, wb["subdirectory"], wb["icon"]))
    assert os.path.isfile(os.path.join(clone, wb["subdirectory"], "freecad", "cyclidic_wb", "init_gui.py"))
