"""``build``/``check --seams`` on the command line (issue 11 item 5)."""
import importlib.util
import io
import json

import numpy as np
import pytest

from cyclidic_cad.cli import main
from cyclidic_cad.mesh_io import write_obj

from .conftest import band

pytestmark = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")

SEAMS = "0,1,2,3;24,25,26,27"


def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    status = main([str(a) for a in argv], stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def band_obj(tmp_path_factory):
    d = tmp_path_factory.mktemp("regions_cli")
    mesh, _ = band()
    noisy = mesh.with_vertices(mesh.vertices + 0.01 * np.random.default_rng(3).normal(size=mesh.vertices.shape))
    write_obj(noisy, str(d / "band.obj"))
    return d, d / "band.obj"


def _report(d, name="band"):
    with open(d / f"{name}.report.json", encoding="utf-8") as fh:
        return json.load(fh)


def test_build_with_seam_matching(band_obj):
    d, path = band_obj
    status, so, se = run("build", path, "--seams", SEAMS, "--out", d / "m")
    assert status == 0, se
    rep = _report(d / "m")
    r = rep["regions"]
    assert r["regions"] == 2 and r["seam_edges"] == 6 and r["shared_edges"] == 6 and r["gap_edges"] == 0
    assert r["max_residual"] <= 1e-10 and r["optimize"]["max_circularity"] <= 1e-10
    assert rep["shell_valid"] and rep["shells"] == 1 and rep["seam_edges_shared"] == 6
    assert rep["step_groups"] == ["region 0", "region 1", "seams"]
    # one net (the matched seam keeps a crease), but two panels across a strip closed round the band
    # do not close up: the surface is built, and the report says why
    assert "only the surface is built" in so
    assert rep["as_net"]["creases"] == 1 and rep["as_net"]["closure_error"] <= 1e-10
    assert "its fabrication failed: strip 1" in rep["not_built_reason"] and "closes on itself" in rep["not_built_reason"]


def test_build_without_matching_reports_the_gaps(band_obj):
    d, path = band_obj
    status, so, se = run("build", path, "--seams", SEAMS, "--no-seam-matching", "--out", d / "g")
    assert status == 0, se
    rep = _report(d / "g")
    r = rep["regions"]
    assert r["gap_edges"] == 3 and len(r["gaps"]) == 3 and r["max_gap"] > 1e-3
    assert rep["seam_gap_edges"] == 3 and rep["shells"] == 1 and rep["shell_valid"]
    assert "seam gaps" in rep["step_groups"]
    assert so.count("GAP") == 3 and "NOT shared" in so
    assert all(e["gap"] == pytest.approx(g["gap"]) for e, g in
               zip([e for e in r["seam_edge_list"] if not e["shared"]], r["gaps"]))


def test_check_with_a_json_seam_file(band_obj):
    d, path = band_obj
    js = d / "seams.json"
    js.write_text(json.dumps({"seams": [[0, 1, 2, 3], [24, 25, 26, 27]], "angles_deg": [0, 0]}))
    status, so, se = run("check", path, "--seams", js)
    assert status == 0, se
    assert "6 seam edges shared" in so and "regions ok" in so and "one net: 1 seam creases" in so


@pytest.mark.parametrize("seams, text", [("0,1,2,7", "not joined by a mesh edge"),
                                         ("0,1", "ends at interior vertex 1"),
                                         ("0,x", "not a comma-separated list")])
def test_bad_seams_exit_2(band_obj, seams, text):
    d, path = band_obj
    status, so, se = run("check", path, "--seams", seams)
    assert status == 2 and text in se


def test_seams_on_a_template_exit_2():
    status, so, se = run("check", "four_patch_crease", "--seams", "0,1")
    assert status == 2 and "applies to quad meshes" in se


def test_build_the_dome_from_a_json_seam_file(tmp_path):
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    from .conftest import dome_seams
    mesh = cube_sphere_dome(4)
    write_obj(mesh, str(tmp_path / "dome.obj"))
    (tmp_path / "seams.json").write_text(json.dumps({"seams": dome_seams(mesh), "angles_deg": [90, 0, 0, 0, 0]}))
    status, so, se = run("build", tmp_path / "dome.obj", "--seams", tmp_path / "seams.json", "--out", tmp_path / "o")
    assert status == 0, se
    rep = _report(tmp_path / "o", "dome")
    assert rep["regions"]["regions"] == 5 and rep["regions"]["shared_edges"] == 24
    assert rep["regions"]["max_residual"] <= 1e-10 and rep["shell_valid"]
    assert np.allclose(np.abs(rep["seam_angles_deg_occ"]), 90, atol=1e-6)
    assert rep["step_groups"] == [f"region {r}" for r in range(5)] + ["seams"]
    assert "its fabrication failed: strip 8" in rep["not_built_reason"]
