"""A core-only install: every command and public import that needs an optional library names
the extra to install (``pip install 'cyclidic-cad[occ]'`` ...) and exits 2, never "internal
error", and writes nothing.  The optional libraries are made unimportable in a subprocess by a
meta-path blocker loaded as ``sitecustomize`` from ``PYTHONPATH``."""
import json
import os
import subprocess
import sys

import pytest

EXTRAS_BLOCKED = ["OCP", "cadquery", "build123d", "ifcopenshell", "rhino3dm", "ezdxf", "gmsh", "meshio", "trimesh",
                  "plyfile", "dask", "distributed", "pandas", "pyarrow", "matplotlib", "PIL"]

BLOCKER = '''
import os, sys
BLOCK = set(filter(None, os.environ.get("CYCLIDIC_BLOCK", "").split(",")))

class _Blocker:
    """Import of a blocked top-level module fails as it does when it is not installed."""
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCK:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, _Blocker())
'''


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    d = tmp_path_factory.mktemp("blocker")
    (d / "sitecustomize.py").write_text(BLOCKER)
    base = dict(os.environ, PYTHONPATH=str(d))
    base.pop("CYCLIDIC_DEBUG", None)
    return base


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A JSON net, an OBJ mesh, a STEP face (written here with OCP if it is installed), an STL
    triangle mesh and an analysis file."""
    from cyclidic_cad import primitives
    from cyclidic_cad.mesh_io import write_json, write_obj
    d = tmp_path_factory.mktemp("inputs")
    m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1))
    write_json(str(d / "net.json"), m)
    write_obj(m, str(d / "mesh.obj"))
    # an ASCII STL of one triangle (readers of .stl need meshio or trimesh)
    (d / "tri.stl").write_text("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                               "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    (d / "a.json").write_text(json.dumps({
        "model": "shell", "thickness": 0.05, "material": {"E": 3e10, "nu": 0.2, "density": 2500},
        "element_size": 0.6, "analyses": ["static"], "loads": [{"type": "gravity", "g": [0, 0, -9.81]}],
        "supports": [{"grid": ["u_min", "u_max"], "fix": ["ux", "uy", "uz"]}]}))
    try:
        from cyclidic_cad import CyclidicNet
        from cyclidic_cad.occ import build_shell, export_step
        export_step(str(d / "face.step"), build_shell(CyclidicNet.natural(m)), unit="m")
    except ImportError:
        pass
    return d


def run(env, blocked, *args, cwd=None):
    e = dict(env, CYCLIDIC_BLOCK=",".join(blocked))
    p = subprocess.run([sys.executable, "-m", "cyclidic_cad.cli", *args], env=e, cwd=cwd, capture_output=True,
                       text=True, timeout=600)
    return p.returncode, p.stdout + p.stderr


def assert_names_extra(rc, text, extra):
    assert rc == 2, text
    assert "internal error" not in text and "Traceback" not in text, text
    assert f"[{extra}]" in text and "pip install" in text, text


def test_blocker_blocks(env):
    rc, text = run(env, EXTRAS_BLOCKED, "--version")
    assert rc == 0
    p = subprocess.run([sys.executable, "-c", "import OCP"], env=dict(env, CYCLIDIC_BLOCK="OCP"),
                       capture_output=True, text=True)
    assert p.returncode != 0 and "No module named 'OCP'" in p.stderr


@pytest.mark.parametrize("fmt", ["step", "brep", "glb", "stl", "png", "csv", "ifc", "3dm", "dxf", "obj"])
def test_build_on_a_core_install_names_the_occ_extra_for_every_format(env, tmp_path, fmt):
    out = tmp_path / "out"
    rc, text = run(env, EXTRAS_BLOCKED, "build", "four_patch_crease", "--out", str(out), "--format", fmt,
                   "--panels", "1")
    assert_names_extra(rc, text, "occ")
    assert not out.exists() or not any(out.iterdir())        # nothing half-written


@pytest.mark.parametrize("fmt, module, extra", [("ifc", "ifcopenshell", "ifc"), ("3dm", "rhino3dm", "3dm"),
                                                ("dxf", "ezdxf", "dxf"), ("png", "PIL", "occ")])
def test_build_format_names_its_own_extra(env, tmp_path, fmt, module, extra):
    out = tmp_path / "out"
    rc, text = run(env, [module], "build", "four_patch_crease", "--out", str(out), "--format", fmt, "--panels", "1")
    assert_names_extra(rc, text, extra)
    assert not (out / f"four_patch_crease.{fmt}").exists()


def test_core_commands_need_no_extra(env, inputs, tmp_path):
    for args in (["templates"], ["check", str(inputs / "net.json")], ["check", str(inputs / "mesh.obj")],
                 ["circularize", str(inputs / "mesh.obj"), str(tmp_path / "c.obj")],
                 ["freecad-install", "--mod-dir", str(tmp_path / "Mod")]):
        rc, text = run(env, EXTRAS_BLOCKED, *args)
        assert rc == 0, (args, text)


@pytest.mark.parametrize("cmd", ["check", "build", "remesh"])
def test_cad_face_input_names_the_occ_extra(env, inputs, tmp_path, cmd):
    if not (inputs / "face.step").exists():
        pytest.skip("OCP is not installed here to write the STEP input")
    extra = {"build": ["--out", str(tmp_path / "o")], "remesh": ["--out", str(tmp_path / "r.json")]}.get(cmd, [])
    rc, text = run(env, EXTRAS_BLOCKED, cmd, str(inputs / "face.step"), *extra)
    assert_names_extra(rc, text, "occ")


@pytest.mark.parametrize("cmd", ["check", "remesh"])
def test_stl_input_names_the_remesh_extra(env, inputs, tmp_path, cmd):
    extra = ["--out", str(tmp_path / "r.json")] if cmd == "remesh" else []
    rc, text = run(env, EXTRAS_BLOCKED, cmd, str(inputs / "tri.stl"), *extra)
    assert rc == 2 and "internal error" not in text and "remesh]" in text and "pip install" in text, text


def test_analyse_and_sweep_name_the_structure_extra(env, inputs, tmp_path):
    pytest.importorskip("OCP")
    rc, text = run(env, ["gmsh"], "analyse", "four_patch_crease", str(inputs / "a.json"), "--out", str(tmp_path / "a"))
    assert_names_extra(rc, text, "structure")
    rc, text = run(env, ["dask", "distributed"], "sweep", "four_patch_crease", "--analyse", str(inputs / "a.json"),
                   "--set", "R=10:12:2", "--out", str(tmp_path / "s"))
    assert_names_extra(rc, text, "structure")
    rc, text = run(env, EXTRAS_BLOCKED, "analyse", "four_patch_crease", str(inputs / "a.json"),
                   "--out", str(tmp_path / "b"))
    assert_names_extra(rc, text, "occ")


@pytest.mark.parametrize("module, extra", [("cyclidic_cad.occ", "occ"), ("cyclidic_cad.occ.thicken", "occ"),
                                           ("cyclidic_cad.integrations.cadquery", "cadquery"),
                                           ("cyclidic_cad.integrations.build123d", "build123d")])
def test_public_imports_name_their_extra_and_stay_import_errors(env, module, extra):
    code = (f"from cyclidic_cad.exchange import MissingDependencyError\n"
            f"try:\n    import {module}\n"
            f"except ImportError as e:\n    print(type(e).__name__, isinstance(e, MissingDependencyError), e)\n")
    p = subprocess.run([sys.executable, "-c", code], env=dict(env, CYCLIDIC_BLOCK=",".join(EXTRAS_BLOCKED)),
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("MissingDependencyError True") and f"pip install 'cyclidic-cad[{extra}]'" in p.stdout


def test_the_core_imports_without_any_extra(env):
    code = ("import cyclidic_cad, cyclidic_cad.offsets, cyclidic_cad.fabrication, cyclidic_cad.exchange.ifc, "
            "cyclidic_cad.exchange.rhino, cyclidic_cad.fabrication.dxf, cyclidic_cad.remesh; print('ok')")
    p = subprocess.run([sys.executable, "-c", code], env=dict(env, CYCLIDIC_BLOCK=",".join(EXTRAS_BLOCKED)),
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr
