"""Every template through ``cyclidic-cad build`` into a temporary directory: the files, the
report's invariants, the STEP re-imported with ``STEPControl_Reader``, a real picture."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from cyclidic_cad import designs

from .helpers import image_stats, listing, reimport_step, report, run

#: small versions of every template (the tests stay fast; the defaults are built in test_defaults)
SMALL = {
    "marignane_hangar": ["shells=3", "faces_along=4", "faces_across=2"],
    "peanut": ["faces_around=6", "faces_along=6"],
    "creased_vault": ["faces_per_half=2", "faces_along=3"],
    "four_patch_crease": [],
    "sphere_shells": ["sails=2", "faces_per_half=2", "faces_around=4"],
}


def test_every_design_has_a_small_case():
    assert set(SMALL) == set(designs.names())


def _build(tmp_path, name, *extra):
    out = tmp_path / "out"
    sets = [a for s in SMALL[name] for a in ("--set", s)]
    status, stdout, stderr = run("build", name, "--out", out, *sets, "--panels", "2x1",
                                 "--format", "step,png,csv", *extra)
    assert status == 0, stderr
    return out


@pytest.fixture(scope="module", params=sorted(SMALL))
def built(request, tmp_path_factory):
    name = request.param
    out = _build(tmp_path_factory.mktemp(name), name)
    return name, out, report(out, name)


def test_files_and_nothing_else(built):
    name, out, rep = built
    assert listing(out) == sorted(f"{name}.{e}" for e in ("step", "png", "csv", "report.json"))
    assert sorted(rep["files"]) == sorted(f"{name}.{e}" for e in ("step", "png", "csv", "report.json"))


def test_report_invariants(built):
    name, out, rep = built
    overrides = dict(s.split("=") for s in SMALL[name])
    claimed = designs.build(name, **overrides)
    spec = claimed.spec
    assert rep["patches"] == spec.mesh.n_faces
    assert rep["crease_edges"] == sum(len(c.edges) for c in spec.creases)
    assert rep["max_circularity_error"] < 1e-9
    assert rep["max_g1_error_rad"] < 1e-9
    # measured crease angles (signed, positive = ridge) are the requested ones
    assert len(rep["crease_angles_rad"]) == len(spec.creases)
    for measured, c in zip(rep["crease_angles_rad"], spec.creases):
        assert abs(measured - c.angle) < 1e-9
    for a, b in zip(rep["crease_angles_rad"], claimed.claims.get("crease_angles_rad", [])):
        assert abs(a - b) < 1e-9
    # measured on the OCCT faces, edge by edge: as a multiset, each crease's angle once per edge
    occ = np.sort(np.array(rep["crease_angles_occ_rad"]))
    want = np.sort(np.concatenate([[c.angle] * len(c.edges) for c in spec.creases] or [np.zeros(0)]))
    assert occ.shape == want.shape and np.all(np.abs(occ - want) < 1e-9)
    assert rep["panels"] == 2 * spec.mesh.n_faces
    # members on every net edge; the straight beams only inside the patches (members replace them there)
    assert rep["beams"] > 0 and rep["members"] == spec.mesh.n_edges
    assert rep["fabrication_fit"]["beams_replaced_by_members"] > 0
    assert rep["max_panel_planarity"] < 1e-9
    assert rep["max_node_torsion_rad"] < 1e-9 and "twisted_beams" not in rep
    assert rep["max_offset_error"] < 1e-9 * max(1.0, spec.mesh.scale)
    assert rep["step_valid"] is True and rep["invalid_solids"] == 0
    assert set(rep["timings_s"]) >= {"net", "fabrication", "shell", "solids", "step", "png", "total"}


def test_step_reimports(built):
    name, out, rep = built
    valid, n, kinds = reimport_step(str(out / f"{name}.step"))
    assert valid
    assert n == rep["step_faces"]
    # the surface: one exact rational B-spline per patch (the panels and beams are planar solids)
    assert kinds.get("bspline", 0) >= rep["patches"]
    assert kinds.get("plane", 0) >= 6 * rep["panels"]


def test_picture_is_the_model(built):
    name, out, rep = built
    size, var, covered, red = image_stats(str(out / f"{name}.png"))
    assert size == (960, 640)
    assert var > 100.0
    assert 0.05 < covered < 0.9
    if rep["crease_edges"]:
        assert red > 1e-4  # the creases are highlighted
    assert os.path.getsize(out / f"{name}.png") < 600_000


def test_cutting_list(built):
    name, out, rep = built
    lines = (out / f"{name}.csv").read_text().splitlines()
    kinds = [ln.split(",")[1] for ln in lines[1:]]
    assert kinds.count("panel") == rep["panels"] and kinds.count("beam") == rep["beams"]
    assert kinds.count("member") == rep["members"]


def test_default_template_builds_whole_model(tmp_path):
    """No options: surface, creases, panels, beams, members; STEP, report and PNG."""
    out = tmp_path / "o"
    status, stdout, stderr = run("build", "four_patch_crease", "--out", out)
    assert status == 0, stderr
    assert listing(out) == ["four_patch_crease.png", "four_patch_crease.report.json", "four_patch_crease.step"]
    rep = report(out, "four_patch_crease")
    assert rep["panels"] == 64 and rep["beams"] > 0 and rep["members"] == 12
    assert "four_patch_crease: 4 patches" in stdout


def test_set_overrides_template_parameters(tmp_path):
    status, _, err = run("build", "four_patch_crease", "--set", "crease_deg=-45", "--out", tmp_path,
                         "--panels", "1", "--format", "png")
    assert status == 0, err
    rep = report(tmp_path, "four_patch_crease")
    assert rep["crease_angles_rad"] == pytest.approx([math.radians(-45)], abs=1e-9)
    assert rep["parameters"]["crease_deg"] == -45.0
    assert rep["step_valid"] is None  # no STEP asked for


def test_unit_mm_scales_and_states_the_unit(tmp_path):
    status, _, err = run("build", "sphere_shells", *[a for s in SMALL["sphere_shells"] for a in ("--set", s)],
                         "--unit", "mm", "--panels", "none", "--out", tmp_path)
    assert status == 0, err
    rep = report(tmp_path, "sphere_shells")
    lo, hi = np.array(rep["bounding_box"])
    assert hi[2] == pytest.approx(60_000.0, rel=1e-9)  # ridge height 60 m in millimetres
    text = (tmp_path / "sphere_shells.step").read_text(errors="replace")
    assert ".MILLI." in text
    from cyclidic_cad.occ import read_step
    back = read_step(str(tmp_path / "sphere_shells.step"), unit="mm")
    assert len(back.faces()) == rep["patches"]


def test_marignane_span_and_rise_measured_in_the_step_file(tmp_path):
    """The valley creases read back from the STEP file span 101.5 m and rise 20 m."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from cyclidic_cad.occ import read_step
    out = _build(tmp_path, "marignane_hangar")
    back = read_step(str(out / "marignane_hangar.step"))
    assert {"surface", "creases", "panels", "beams", "members"} <= set(back.groups)
    pts = []
    for _, shape in back.groups["creases"]:
        ex = TopExp_Explorer(shape, TopAbs_EDGE)
        while ex.More():
            c = BRepAdaptor_Curve(TopoDS.Edge_s(ex.Current()))
            for u in np.linspace(c.FirstParameter(), c.LastParameter(), 21):
                p = c.Value(u)
                pts.append((p.X(), p.Y(), p.Z()))
            ex.Next()
    P = np.array(pts)
    assert len(back.groups["creases"]) == 2  # 3 shells: 2 valleys
    assert P[:, 0].max() - P[:, 0].min() == pytest.approx(101.5, abs=1e-6)
    assert P[:, 2].min() == pytest.approx(0.0, abs=1e-6) and P[:, 2].max() == pytest.approx(20.0, abs=1e-6)


def test_other_formats_and_name(tmp_path):
    status, _, err = run("build", "four_patch_crease", "--out", tmp_path, "--name", "fig6", "--panels", "1",
                         "--format", "brep,glb,stl", "--beams", "boundaries", "--nodes", "net", "--no-members")
    assert status == 0, err
    assert listing(tmp_path) == ["fig6.brep", "fig6.glb", "fig6.report.json", "fig6.stl"]
    assert (tmp_path / "fig6.glb").read_bytes()[:4] == b"glTF"
    assert (tmp_path / "fig6.brep").read_text(errors="replace").startswith("DBRep_DrawableShape")
    assert (tmp_path / "fig6.stl").stat().st_size > 1000
    rep = report(tmp_path, "fig6")
    assert rep["step_valid"] is None and rep["nodes"] == 9 and rep["beams"] == 12


def test_check_clashes(tmp_path):
    """--check-clashes: the default build of a template has no overlapping solids (OCCT
    Booleans), and the dimensions derived from the panel size are reported."""
    status, _, err = run("build", "four_patch_crease", "--out", tmp_path, "--format", "csv", "--check-clashes")
    assert status == 0, err
    rep = report(tmp_path, "four_patch_crease")
    c = rep["clashes"]
    assert c["candidate_pairs"] > 0 and c["overlapping_pairs"] == 0 and c["total_volume"] == 0.0
    assert set(rep["fabrication_fit"]["derived_dimensions"]) == {"beam_width", "beam_height", "panel_thickness"}
