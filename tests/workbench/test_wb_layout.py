"""The workbench's layout rules and its install step (no FreeCAD needed)."""
import ast
import importlib.util
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WB = os.path.join(ROOT, "workbench")
PKG = os.path.join(WB, "freecad", "cyclidic_wb")
FORBIDDEN = {"OCP", "cadquery", "build123d"}
GUI_ONLY = {"FreeCADGui", "PySide", "PySide2", "PySide6"}


def _imports(path):
    tree = ast.parse(open(path, encoding="utf-8").read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node, a.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node, node.module


def _py_files(top):
    for d, _, files in os.walk(top):
        for f in files:
            if f.endswith(".py"):
                yield os.path.join(d, f)


def test_workbench_never_imports_another_cad_kernel():
    bad = [f"{os.path.relpath(p, ROOT)}:{n.lineno} {name}" for p in _py_files(WB) for n, name in _imports(p)
           if name.split(".")[0] in FORBIDDEN]
    assert not bad, bad


def test_gui_imports_only_in_gui_modules():
    """App-side modules (objects, shapes, make, export, creases) work in freecadcmd."""
    bad = []
    for p in _py_files(PKG):
        rel = os.path.relpath(p, PKG)
        if rel.startswith("gui" + os.sep) or rel == "init_gui.py":
            continue
        for n, name in _imports(p):
            if name.split(".")[0] in GUI_ONLY:
                bad.append(f"{rel}:{n.lineno} {name}")
    assert not bad, bad


def test_no_freecad_init_of_ours():
    # freecad/ is FreeCAD's namespace package: an __init__.py here would shadow FreeCAD's
    assert not os.path.exists(os.path.join(WB, "freecad", "__init__.py"))
    assert os.path.exists(os.path.join(PKG, "init_gui.py"))


def test_every_command_icon_exists():
    tree = ast.parse(open(os.path.join(PKG, "gui", "commands.py")).read())
    names = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    icons = {f[:-4] for f in os.listdir(os.path.join(PKG, "resources", "icons")) if f.endswith(".svg")}
    needed = {"Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding", "Monge", "MeshFile", "Mobius", "Net",
              "Crease", "Fair", "Panels", "Beams", "Members", "ExportStep", "CyclidicWorkbench"}
    assert needed <= icons
    assert needed - {"CyclidicWorkbench", "Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding",
                     "Monge", "Panels", "Beams", "Members"} <= names
    for i in icons:
        text = open(os.path.join(PKG, "resources", "icons", i + ".svg")).read()
        assert text.startswith("<svg") and text.rstrip().endswith("</svg>")


@pytest.fixture
def installer():
    spec = importlib.util.spec_from_file_location("cyclidic_wb_install_t", os.path.join(WB, "install.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("link", [True, False])
def test_install_layout(tmp_path, installer, link):
    mod = tmp_path / "Mod"
    target = installer.install(str(mod), link=link)
    assert target == str(mod / "cyclidic_wb")
    assert (mod / "cyclidic_wb" / "package.xml").exists()
    assert (mod / "cyclidic_wb" / "freecad" / "cyclidic_wb" / "init_gui.py").exists()
    assert (mod / "cyclidic_wb" / "cyclidic_cad" / "net.py").exists()
    assert not (mod / "cyclidic_wb" / "freecad" / "__init__.py").exists()
    assert os.path.islink(mod / "cyclidic_wb" / "cyclidic_cad") == link
    if not link:
        found = [d for d, _, _ in os.walk(mod) if d.endswith("__pycache__")]
        assert not found
    # reinstalling replaces the previous install cleanly
    again = installer.install(str(mod), link=not link)
    assert again == target and os.path.islink(mod / "cyclidic_wb" / "cyclidic_cad") == (not link)
    assert sorted(os.listdir(mod)) == ["cyclidic_wb"]
    assert installer.uninstall(str(mod)) and not os.path.exists(target)
    assert not installer.uninstall(str(mod))
