"""The commands one by one: help, templates, check, circularize, JSON and OBJ sources,
freecad-install, progress bar, and what happens on bad input or an internal error."""
from __future__ import annotations

import copy
import io
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from cyclidic_cad import designs, primitives
from cyclidic_cad.mesh_io import read_obj, spec_to_dict, write_obj

from .helpers import listing, report, run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture()
def four_patch():
    return spec_to_dict(designs.build("four_patch_crease").spec)


def _write(path, data=None, text=None):
    path.write_text(text if text is not None else json.dumps(data))
    return path


# ---------------------------------------------------------------------- help and listing
@pytest.mark.parametrize("cmd", [[], ["templates"], ["build"], ["check"], ["circularize"], ["freecad-install"]])
def test_help_everywhere(cmd):
    status, out, err = run(*cmd, "--help")
    assert status == 0 and out.startswith("usage: cyclidic-cad"), err


def test_module_entry_point():
    r = subprocess.run([sys.executable, "-m", "cyclidic_cad.cli", "templates"], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0
    assert [ln.split()[0] for ln in r.stdout.splitlines()] == designs.names()


def test_templates_one_line_each_and_parameters():
    status, out, _ = run("templates")
    assert status == 0 and len(out.splitlines()) == len(designs.names())
    status, out, _ = run("templates", "marignane_hangar")
    assert status == 0 and "span=101.5" in out and "rise=20.0" in out


def test_no_command_is_bad_input():
    status, out, _ = run()
    assert status == 2 and "usage" in out


# ---------------------------------------------------------------------- sources
def test_json_source_with_and_without_frame(tmp_path, four_patch):
    src = _write(tmp_path / "net.json", four_patch)
    status, _, err = run("build", src, "--out", tmp_path / "a", "--panels", "1", "--format", "png")
    assert status == 0, err
    rep = report(tmp_path / "a", "net")
    assert rep["frame"] == {"frame": "given"} and rep["crease_angles_rad"] == pytest.approx([math.radians(30)])
    nof = copy.deepcopy(four_patch)
    del nof["frame"]
    src = _write(tmp_path / "noframe.json", nof)
    status, _, err = run("build", src, "--out", tmp_path / "b", "--panels", "none", "--format", "png")
    assert status == 0, err
    rep = report(tmp_path / "b", "noframe")
    assert rep["frame"]["frame"] == "fair"
    assert rep["frame"]["energy_after"] <= rep["frame"]["energy_before"] + 1e-12
    assert rep["max_g1_error_rad"] < 1e-9 and abs(abs(rep["crease_angles_rad"][0]) - math.radians(30)) < 1e-9


def test_fair_replaces_the_templates_frame(tmp_path):
    status, _, err = run("build", "four_patch_crease", "--fair", "--out", tmp_path, "--panels", "none",
                         "--format", "png")
    assert status == 0, err
    rep = report(tmp_path, "four_patch_crease")
    assert rep["frame"]["frame"] == "fair" and rep["frame"]["energy_after"] <= rep["frame"]["energy_before"] + 1e-12
    assert rep["max_g1_error_rad"] < 1e-9
    assert abs(abs(rep["crease_angles_rad"][0]) - math.radians(30)) < 1e-9


def test_obj_source_is_circularized(tmp_path):
    mesh = primitives.torus(R=4, r=1.5, nu=4, nv=3, u_range=(0, 1.2), v_range=(0, 1.2))
    rng = np.random.default_rng(1)
    rough = mesh.with_vertices(mesh.vertices + 0.01 * rng.standard_normal(mesh.vertices.shape))
    assert rough.circularity_residuals().max() > 1e-4
    write_obj(rough, tmp_path / "rough.obj")
    status, _, err = run("build", tmp_path / "rough.obj", "--out", tmp_path / "o", "--panels", "1",
                         "--format", "png")
    assert status == 0, err
    rep = report(tmp_path / "o", "rough")
    assert rep["circularized"]["max_residual"] < 1e-9 and rep["circularized"]["input_max_residual"] > 1e-4
    assert rep["max_circularity_error"] < 1e-9 and rep["max_g1_error_rad"] < 1e-9


def test_check_prints_per_face_residuals(tmp_path, four_patch):
    status, out, err = run("check", "four_patch_crease")
    assert status == 0, err
    lines = [ln for ln in out.splitlines() if ln.strip() and ln.split()[0].isdigit()]
    assert len(lines) == 4 and all(float(ln.split()[-2]) < 1e-9 for ln in lines)
    assert "requested 30 deg, measured 30 deg" in out
    bad = copy.deepcopy(four_patch)
    bad["vertices"][8][2] += 0.1
    status, out, err = run("check", _write(tmp_path / "bad.json", bad))
    assert status == 2 and "face 3" in err and "not circular" in err
    assert "NOT CIRCULAR" in out and len(err.strip().splitlines()) == 1


def test_circularize_command(tmp_path):
    mesh = primitives.sphere(radius=3, nu=5, nv=3, u_range=(0, 2), latitude_range=(-0.5, 0.7))
    rng = np.random.default_rng(7)
    write_obj(mesh.with_vertices(mesh.vertices + 0.02 * rng.standard_normal(mesh.vertices.shape)),
              tmp_path / "in.obj")
    status, out, err = run("circularize", tmp_path / "in.obj", tmp_path / "out.obj")
    assert status == 0, err
    res = read_obj(tmp_path / "out.obj")
    assert res.circularity_residuals().max() < 1e-9
    status, out, err = run("circularize", tmp_path / "in.obj", tmp_path / "planar.obj", "--mode", "planar")
    assert status == 0, err
    assert read_obj(tmp_path / "planar.obj").planarity_residuals().max() < 1e-9


def test_circularize_says_when_the_circular_mesh_is_not_a_net(tmp_path):
    """CGAL's torus_quad.off (CC0, a closed 5 x 5 quad torus made by other people) becomes
    circular to 1e-9, but the frame carried round the torus does not come back (a holonomy no
    circularity removes): the command says that ``build`` will refuse it, and names the edge.
    The perturbed sphere of the test above closes its frame: no note."""
    from cyclidic_cad import CyclidicNet
    from cyclidic_cad.errors import FrameClosureError
    src = os.path.join(ROOT, "tests", "data", "real", "cgal", "torus_quad.off")   # read as published
    status, out, err = run("circularize", src, tmp_path / "out.obj")
    assert status == 0, err
    res = read_obj(tmp_path / "out.obj")
    assert res.circularity_residuals().max() < 1e-9
    assert "note: circular, but not a cyclidic net" in out and "does not come back" in out and "edge" in out
    with pytest.raises(FrameClosureError):       # what build does with it
        CyclidicNet.natural(res)
    status, out, err = run("build", tmp_path / "out.obj", "--out", tmp_path / "o")
    assert status == 2 and "does not come back" in err
    mesh = primitives.sphere(radius=3, nu=5, nv=3, u_range=(0, 2), latitude_range=(-0.5, 0.7))
    write_obj(mesh, tmp_path / "sphere.obj")
    status, out, err = run("circularize", tmp_path / "sphere.obj", tmp_path / "s.obj")
    assert status == 0 and "note:" not in out, (out, err)


def test_circularize_that_does_not_converge_names_the_face(tmp_path):
    mesh = primitives.sphere(radius=3, nu=5, nv=3, u_range=(0, 2), latitude_range=(-0.5, 0.7))
    rng = np.random.default_rng(3)
    write_obj(mesh.with_vertices(mesh.vertices + 0.3 * rng.standard_normal(mesh.vertices.shape)),
              tmp_path / "in.obj")
    status, out, err = run("circularize", tmp_path / "in.obj", tmp_path / "out.obj", "--max-iter", "1")
    assert status == 2 and "face" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out.obj").exists()


def test_freecad_install_into_a_given_folder(tmp_path):
    status, out, err = run("freecad-install", "--mod-dir", tmp_path)
    assert status == 0, err
    target = tmp_path / "cyclidic_wb"
    assert (target / "freecad" / "cyclidic_wb").exists() and (target / "cyclidic_cad" / "net.py").exists()
    status, out, err = run("freecad-install", "--mod-dir", tmp_path, "--uninstall")
    assert status == 0 and not target.exists()


# ---------------------------------------------------------------------- bad input
def _bad(tmp_path, source, *extra):
    out = tmp_path / "out"
    status, stdout, err = run("build", source, "--out", out, *extra)
    assert status == 2, (status, err)
    assert len(err.strip().splitlines()) == 1, err
    assert listing(out) == [] and not out.exists()
    return err


def _json_case(tmp_path, four_patch, mutate):
    data = copy.deepcopy(four_patch)
    text = mutate(data)
    return _write(tmp_path / "in.json", data, text)


def test_non_circular_face(tmp_path, four_patch):
    def m(d):
        d["vertices"][0][2] += 0.05
    err = _bad(tmp_path, _json_case(tmp_path, four_patch, m))
    assert "in.json" in err and "face 0" in err and "not circular" in err


def test_degenerate_edge(tmp_path, four_patch):
    def m(d):
        d["vertices"][1] = list(d["vertices"][0])
    err = _bad(tmp_path, _json_case(tmp_path, four_patch, m))
    assert "edge 0-1" in err and "degenerate" in err


def test_nan_coordinates(tmp_path, four_patch):
    def m(d):
        return json.dumps(d).replace("[[", "[[NaN, 0, 0], [", 1).replace("]], \"faces\"", "]], \"faces\"")
    src = _json_case(tmp_path, four_patch, m)
    err = _bad(tmp_path, src)
    assert "vertex 0" in err and "non-finite" in err
    obj = tmp_path / "nan.obj"
    obj.write_text("v 0 0 0\nv 1 0 nan\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    err = _bad(tmp_path, obj)
    assert "nan.obj:2" in err and "vertex 1" in err and "non-finite" in err


def test_crease_angle_changing_along_its_polyline(tmp_path, four_patch):
    def m(d):
        d["creases"] = [{"edges": [[3, 4]], "angle_deg": 30}, {"edges": [[4, 5]], "angle_deg": 20}]
    err = _bad(tmp_path, _json_case(tmp_path, four_patch, m))
    assert "changes along its polyline" in err and "vertex 4" in err


def test_creases_in_two_directions(tmp_path, four_patch):
    def m(d):
        d["creases"] = [{"edges": [[3, 4], [4, 5]], "angle_deg": 30}, {"edges": [[1, 4], [4, 7]], "angle_deg": 30}]
    err = _bad(tmp_path, _json_case(tmp_path, four_patch, m))
    assert "two directions" in err and "vertex 4" in err


def test_unknown_template(tmp_path):
    err = _bad(tmp_path, "marignane_hanger")
    assert "unknown template 'marignane_hanger'" in err and "did you mean 'marignane_hangar'" in err


def test_missing_file(tmp_path):
    err = _bad(tmp_path, tmp_path / "nowhere.json")
    assert "nowhere.json" in err and "no such file" in err


def test_malformed_json(tmp_path):
    src = _write(tmp_path / "broken.json", text='{"vertices": [[0, 0, 0],\n  [1, 0')
    err = _bad(tmp_path, src)
    assert "broken.json:2" in err and "malformed JSON" in err


@pytest.mark.parametrize("extra,word", [
    (["--set", "nope=1"], "nope"), (["--set", "span=wide"], "span"), (["--set", "rise=80"], "rise"),
    (["--panels", "3y"], "--panels"), (["--format", "step,dwg"], "dwg"), (["--beam-height", "-1"], "beam-height"),
    (["--unit", "ft"], "--unit"), (["--set", "novalue"], "NAME=VALUE"), (["--view", "10"], "--view"),
    (["--png-size", "10x10"], "--png-size")])
def test_bad_options(tmp_path, extra, word):
    err = _bad(tmp_path, "marignane_hangar", *extra)
    assert word in err


def test_out_must_be_a_directory(tmp_path):
    (tmp_path / "afile").write_text("x")
    status, _, err = run("build", "four_patch_crease", "--out", tmp_path / "afile", "--panels", "none")
    assert status == 2 and "not a directory" in err
    assert (tmp_path / "afile").read_text() == "x"


def test_set_on_a_file_is_refused(tmp_path, four_patch):
    err = _bad(tmp_path, _write(tmp_path / "n.json", four_patch), "--set", "span=3")
    assert "--set applies to templates only" in err


# ---------------------------------------------------------------------- atomicity and errors
def test_internal_error_leaves_nothing(tmp_path, monkeypatch):
    import cyclidic_cad.render as render

    def boom(*a, **k):
        raise RuntimeError("renderer exploded")
    monkeypatch.setattr(render, "render_model", boom)
    out = tmp_path / "existing"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    status, _, err = run("build", "four_patch_crease", "--out", out, "--panels", "1")
    assert status == 1 and "internal error" in err and "renderer exploded" in err
    assert listing(out) == ["keep.txt"]


def test_view_changes_the_picture(tmp_path):
    from .helpers import image_stats
    pics = []
    for view in ("-55,28", "0,89"):
        status, _, err = run("build", "four_patch_crease", "--out", tmp_path / view, "--panels", "none",
                             "--format", "png", f"--view={view}")
        assert status == 0, err
        pics.append((tmp_path / view / "four_patch_crease.png").read_bytes())
    assert pics[0] != pics[1]


def test_rebuild_replaces_files(tmp_path):
    for deg in ("10", "20"):
        status, _, err = run("build", "four_patch_crease", "--set", f"crease_deg={deg}", "--out", tmp_path,
                             "--panels", "none", "--format", "png")
        assert status == 0, err
    assert report(tmp_path, "four_patch_crease")["crease_angles_rad"] == pytest.approx([math.radians(20)])
    assert listing(tmp_path) == ["four_patch_crease.png", "four_patch_crease.report.json"]


def test_progress_bar_only_on_a_terminal():
    from cyclidic_cad.cli.progress import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True
    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        with Progress("solids", 4, stream=stream) as bar:
            for _ in range(4):
                bar.advance()
    assert "\r" in tty.getvalue() and "####" in tty.getvalue() and "4/4" in tty.getvalue()
    assert pipe.getvalue() == ""


# ---------------------------------------------------------------------- template scripts
@pytest.mark.parametrize("name", designs.names())
def test_template_script_runs_in_cqgi_with_the_designs_parameters(name):
    from cadquery import cqgi
    with open(os.path.join(ROOT, "templates", f"{name}.py"), encoding="utf-8") as fh:
        model = cqgi.parse(fh.read())
    params = model.metadata.parameters
    d = designs.get(name)
    assert set(params) == set(d.defaults()) | {"panels"}
    for p in d.parameters:
        assert params[p.name].default_value == p.default
    small = {"marignane_hangar": {"shells": 2, "faces_along": 4}, "peanut": {"faces_around": 6, "faces_along": 6},
             "creased_vault": {"faces_along": 3}, "four_patch_crease": {"crease_deg": 25.0},
             "sphere_shells": {"sails": 1, "faces_around": 4}}[name]
    res = model.build(build_parameters={**small, "panels": 1})
    assert res.success, res.exception
    shapes = {r.options["name"]: r.shape for r in res.results}
    expected = designs.build(name, **small).spec
    assert shapes["surface"].isValid() and len(shapes["surface"].Faces()) == expected.mesh.n_faces
    assert len(shapes["panels"].Solids()) == expected.mesh.n_faces
    if expected.creases:
        assert len(shapes["creases"].Edges()) == sum(len(c.edges) for c in expected.creases)


def test_build123d_example(tmp_path):
    out = tmp_path / "b.step"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "templates", "build123d_example.py"), str(out)],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "24 faces, 4 crease edges at 20..20 deg, 96 panels" in r.stdout and "valid True" in r.stdout
    from .helpers import reimport_step
    valid, n, kinds = reimport_step(str(out))
    assert valid and kinds["bspline"] == 24 and n == 24 + 96 * 6
