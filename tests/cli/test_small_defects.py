"""The campaign's minor defects (issue 28, item 7), each exit 2 with one line that says what is
wrong in the program's own format (``cyclidic-cad: error: ...``), nothing written."""
import json

import pytest

from cyclidic_cad import primitives
from cyclidic_cad.mesh_io import write_json

from .helpers import listing, run


def _one_error(status, err):
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1, (status, err)
    assert lines[0].startswith("cyclidic-cad: error: "), lines[0]
    return lines[0]


@pytest.fixture
def net_json(tmp_path):
    p = tmp_path / "n.json"
    write_json(p, primitives.cylinder(radius=1, height=1, nu=3, nv=2, u_range=(0, 1)))
    return p


def test_an_empty_name_in_the_json_is_refused_not_replaced(tmp_path, net_json):
    d = json.loads(net_json.read_text())
    d["name"] = ""
    net_json.write_text(json.dumps(d))
    out = tmp_path / "out"
    line = _one_error(*run("build", net_json, "--out", out, "--panels", "none", "--format", "step")[::2])
    assert "a name must not be empty" in line, line
    assert listing(out) == []


def test_an_empty_out_is_refused_not_the_current_folder(tmp_path, net_json, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = _one_error(*run("build", net_json, "--out", "", "--panels", "none", "--format", "step")[::2])
    assert "--out ''" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["n.json"]


def test_an_empty_name_option_is_refused(tmp_path, net_json):
    line = _one_error(*run("build", net_json, "--name", "", "--out", tmp_path / "o")[::2])
    assert "--name '': a name must not be empty" in line, line


def test_a_name_that_looks_like_an_option_is_said_as_a_name(tmp_path, net_json):
    line = _one_error(*run("build", net_json, "--out", tmp_path / "o", "--name", "-rf")[::2])
    assert line == "cyclidic-cad: error: --name '-rf': a name cannot start with '.' or '-'", line


def test_argparse_complaints_come_in_the_programs_format(tmp_path):
    line = _one_error(*run("build", "four_patch_crease", "--panels")[::2])
    assert line == "cyclidic-cad: error: build: argument --panels: expected one argument", line
    line = _one_error(*run("build", "four_patch_crease", "--frobnicate")[::2])
    assert line == "cyclidic-cad: error: unrecognized arguments: --frobnicate", line


def test_an_off_file_with_more_faces_than_its_header_is_refused_at_the_extra_line(tmp_path):
    m = primitives.cylinder(radius=1, height=1, nu=3, nv=2, u_range=(0, 1))
    rows = ["OFF", f"{m.n_vertices} {m.n_faces} 0"] + [" ".join(map(repr, v.tolist())) for v in m.vertices]
    rows += ["4 " + " ".join(map(str, f)) for f in m.faces.tolist()]
    rows.append("4 " + " ".join(map(str, m.faces[0].tolist())))
    p = tmp_path / "x.off"
    p.write_text("\n".join(rows) + "\n")
    line = _one_error(*run("check", p)[::2])
    assert f"x.off:{len(rows)}: the file goes on after the {m.n_faces} faces its header announces" in line, line


def test_a_mesh_of_one_triangle_is_too_small_to_be_a_surface(tmp_path):
    p = tmp_path / "tri.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    line = _one_error(*run("build", p, "--out", tmp_path / "o")[::2])
    assert "3 vertices are too few to fit a smooth surface to (at least 6" in line, line
    assert "spans" not in line and "smoothing" not in line, line
