"""The dependency rule: the maths core is pure numpy/scipy and runs in FreeCAD's own Python."""
import ast
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PKG = os.path.join(ROOT, "cyclidic_cad")
NOT_CORE = ("occ", "integrations", "cli")
KERNELS = {"OCP", "cadquery", "build123d", "FreeCAD", "FreeCADGui", "Part", "vtk"}


def core_files():
    for dirpath, dirnames, filenames in os.walk(PKG):
        rel = os.path.relpath(dirpath, PKG)
        if rel.split(os.sep)[0] in NOT_CORE:
            continue
        for f in filenames:
            if f.endswith(".py"):
                yield os.path.join(dirpath, f)


def test_import_linter_contracts_are_kept():
    exe = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    if not os.path.exists(exe):
        exe = shutil.which("lint-imports")
    assert exe, "import-linter is a test dependency (pip install -e .[test])"
    r = subprocess.run([exe, "--config", os.path.join(ROOT, "pyproject.toml")], cwd=ROOT, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "broken" in r.stdout and " 0 broken" in r.stdout


def test_no_core_module_imports_a_cad_kernel_even_lazily():
    bad = []
    for path in core_files():
        tree = ast.parse(open(path, encoding="utf-8").read(), path)
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif isinstance(node, ast.ImportFrom) and node.level > 0 and node.module:
                names = ["cyclidic_cad." + node.module]
            for n in names:
                top = n.split(".")[0]
                if top in KERNELS or any(n.startswith(f"cyclidic_cad.{x}") or n == x for x in NOT_CORE):
                    bad.append(f"{os.path.relpath(path, ROOT)}:{node.lineno} imports {n}")
    assert not bad, "\n".join(bad)


BLOCKER = r"""
import importlib, pkgutil, sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {"OCP", "cadquery", "build123d", "FreeCAD", "Part", "vtk"}:
            raise ImportError("the core imported " + name)
sys.meta_path.insert(0, Block())
sys.path.insert(0, ROOT)
import cyclidic_cad
for m in pkgutil.walk_packages(cyclidic_cad.__path__, "cyclidic_cad."):
    if m.name.split(".")[1] in ("occ", "integrations", "cli"):
        continue
    importlib.import_module(m.name)
net = cyclidic_cad.CyclidicNet.natural(cyclidic_cad.primitives.torus(nu=8, nv=6))
print("OK", len(net.patches))
"""


def test_core_imports_with_cad_kernels_blocked():
    r = subprocess.run([sys.executable, "-c", f"ROOT = {ROOT!r}\n" + BLOCKER], capture_output=True, text=True)
    assert r.returncode == 0 and "OK 48" in r.stdout, r.stderr[-3000:]


@pytest.mark.skipif(not os.path.exists("/usr/bin/python3"), reason="no system Python")
def test_core_suite_passes_in_freecads_python():
    """Debian's FreeCAD 0.20 runs on /usr/bin/python3 (3.11, numpy 1.24, scipy 1.10): the core's
    own tests must pass there too."""
    probe = subprocess.run(["/usr/bin/python3", "-c", "import numpy, scipy, pytest, hypothesis; print(numpy.__version__)"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip("system Python lacks numpy/scipy/pytest/hypothesis (apt-get install freecad python3-pytest "
                    "python3-hypothesis)")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    r = subprocess.run(["/usr/bin/python3", "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/core",
                        "tests/analysis", "tests/remesh/test_surface.py", "tests/remesh/test_fit.py"],
                       cwd=ROOT, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]


@pytest.mark.skipif(shutil.which("freecadcmd") is None, reason="FreeCAD is not installed")
def test_core_runs_inside_freecadcmd(tmp_path):
    script = tmp_path / "probe.py"
    script.write_text(f"ROOT = {ROOT!r}\n" + BLOCKER.replace('"FreeCAD", "Part", ', "")
                      + "import FreeCAD\nprint('FreeCAD', FreeCAD.Version()[0], FreeCAD.Version()[1])\n")
    r = subprocess.run(["freecadcmd", str(script)], capture_output=True, text=True, timeout=300)
    assert "OK 48" in r.stdout, r.stdout[-3000:] + r.stderr[-2000:]


def test_every_core_module_is_under_the_import_linter_contract():
    """A new core module or subpackage left out of the contract's ``source_modules`` would not be
    checked by import-linter (the AST check above still covers it, but the contract is the rule
    users read in pyproject.toml)."""
    import tomllib

    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        cfg = tomllib.load(f)
    core = next(c for c in cfg["tool"]["importlinter"]["contracts"] if c["type"] == "forbidden")
    listed = set(core["source_modules"])
    missing = []
    for name in sorted(os.listdir(PKG)):
        stem = name[:-3] if name.endswith(".py") else name
        if stem.startswith("_") or stem in NOT_CORE:
            continue
        if name.endswith(".py") or os.path.isfile(os.path.join(PKG, name, "__init__.py")):
            if f"cyclidic_cad.{stem}" not in listed:
                missing.append(f"cyclidic_cad.{stem}")
    assert not missing, f"add to the core contract in pyproject.toml: {missing}"
