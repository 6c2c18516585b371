"""A whole model in freecadcmd: fabrication parts, save and reopen, STEP export read back."""
import shutil

import pytest

pytestmark = pytest.mark.skipif(shutil.which("freecadcmd") is None and shutil.which("FreeCADCmd") is None,
                                reason="freecadcmd is not installed")


@pytest.fixture(scope="module")
def model(freecad):
    return freecad.run("fc_model.py")


@pytest.fixture(scope="module")
def reopened(freecad, model):
    return freecad.run("fc_reopen.py", fcstd=model["fcstd"])


def test_all_objects_recompute_valid(model):
    for name, o in model["objects"].items():
        assert "Invalid" not in o["state"], (name, o["status"])
        assert o["valid"], name


def test_panels_are_planar_solids_on_the_surface(model):
    rows, cols = model["grid"]
    cu, cv = model["counts"]
    n = rows * cols * cu * cv
    p = model["panels"]
    assert p["solid_count"] == n == model["objects"]["Panels"]["solids"]
    assert p["all_planar"] and p["faces_per_solid"] == [6] and p["min_volume"] > 0
    assert p["flat_planar"] and p["flat_solids"] == n
    assert p["corner_distance"] < 1e-6
    assert p["max_torsion"] < 1e-9


def test_beams_are_planar_solids_one_per_panel_edge(model):
    rows, cols = model["grid"]
    cu, cv = model["counts"]
    R, C = rows * cu, cols * cv
    edges = R * (C + 1) + (R + 1) * C
    b = model["beams"]
    assert b["solid_count"] == edges == model["objects"]["Beams"]["solids"]
    assert b["all_planar"] and b["min_volume"] > 0


@pytest.mark.parametrize("kind", ["panels", "beams"])
def test_planar_solids_are_the_core_polyhedra(model, kind):
    """Every FreeCAD panel / beam solid is valid and closed, has exactly the core's corners and
    lies on the core's face planes (outward normals) to 1e-9 of its size, with the core's volume."""
    c = model["core_match"][kind]
    assert c["count"][0] == c["count"][1] > 0
    assert c["valid"] and c["closed"] and c["faces_matched"]
    assert c["vertex"] < 1e-9 and c["plane"] < 1e-9 and c["normal"] < 1e-9
    assert c["volume"] < 1e-9


def test_members_follow_the_net_arcs(model):
    m = model["members"]
    assert m["solid_count"] == model["net_edges"] == model["objects"]["Members"]["solids"]
    assert set(m["types"]) <= {"Plane", "Cone", "Cylinder", "Toroid", "SurfaceOfRevolution"}
    assert m["min_volume"] > 0


def test_member_faces_are_the_exact_surfaces_described(model):
    """FreeCAD's revolved faces are the planes / cones / cylinders the fabrication layer lists."""
    c = model["members_surface_counts"]
    names = {"plane": "Plane", "cone": "Cone", "cylinder": "Cylinder"}
    assert {names[k]: v for k, v in c["want"].items()} == c["got"]


def test_crease_measured_in_the_model(model):
    assert model["crease_measured"] == pytest.approx([25.0] * len(model["crease_measured"]), abs=1e-7)
    assert len(model["crease_measured"]) == model["grid"][1]  # a v-line: one edge per column


def test_reopened_document_restores_and_recomputes(model, reopened):
    for name, saved in model["saved"].items():
        r = reopened["restored"][name]
        assert r["type"] == saved["type"]
        assert r["module"].startswith("freecad.cyclidic_wb.objects.")
        assert r["faces_loaded"] == saved["faces"]
        c = reopened["recomputed"][name]
        assert "Invalid" not in c["state"] and c["valid"], name
        assert c["faces"] == saved["faces"] and c["solids"] == saved["solids"], name
    assert reopened["crease_indices"] == model["crease_indices"]
    assert reopened["crease_measured"] == pytest.approx(model["crease_measured"], abs=1e-9)


def test_reopened_document_is_still_parametric(model, reopened):
    ch = reopened["changed"]
    cu, cv = model["counts"]
    assert ch["net_faces"] == 5 * 3
    assert ch["crease_measured"] == pytest.approx([10.0] * 3, abs=1e-7)
    assert "Invalid" not in ch["panels_state"] and ch["panels_solids"] == 5 * 3 * cu * cv


def test_step_export_leaves_the_document_alone(model):
    assert model["doc_objects_after_export"] == sorted(model["saved"])


def test_step_has_the_groups(model):
    g = model["step_groups"]
    assert set(g) == {"surface", "creases", "panels", "beams", "members"}
    assert model["export_counts"] == {"surface": 1, "creases": 1, "caps": 0, "panels": len(g["panels"]["children"]),
                                      "beams": len(g["beams"]["children"]), "members": len(g["members"]["children"])}
    assert g["panels"]["solids"] == 2 * model["panels"]["solid_count"]  # Panels and FlatPanels
    assert g["beams"]["solids"] == model["beams"]["solid_count"]
    assert g["members"]["solids"] == model["members"]["solid_count"]
    assert g["creases"]["edges"] == len(model["crease_measured"])
    assert g["creases"]["on_torus"] < 1e-9 * 3000.0


def test_step_names_one_part_per_solid_as_the_cli(model):
    """Read back by FreeCAD's importer (merge off): one part per panel, beam and member, named as
    cyclidic_cad.fabrication names them; two Panels objects get one sub-assembly each."""
    import re
    g = model["step_groups"]
    cu, cv = model["counts"]
    want = {f"panel_p{f}_u{i}_v{j}" for f in range(model["net_faces"]) for i in range(cu) for j in range(cv)}
    by = g["panels"]["by_object"]
    assert set(by) == {"Panels", "FlatPanels"}
    for labels in by.values():
        assert len(labels) == len(want) and set(labels) == want
    assert g["panels"]["solids"] == 2 * len(want)  # one solid per part
    beams = g["beams"]["children"]
    assert len(set(beams)) == len(beams) == g["beams"]["solids"]
    assert all(re.fullmatch(r"beam_p\d+_(u\d+_v\d+|v\d+_u\d+)", b) for b in beams), beams[:5]
    members = g["members"]["children"]
    assert len(set(members)) == len(members) == model["net_edges"] == g["members"]["solids"]  # one per arc
    assert all(re.fullmatch(r"member_p\d+_s[0-3]", m) for m in members)
    assert g["surface"]["children"] == ["surface"]
    assert g["creases"]["children"] == ["crease 0 (25 deg)"]


def test_import_command_keeps_the_tree(model):
    im = model["imported"]
    assert len(im["tops"]) == 1  # one assembly, not one merged shape
    panel_names = model["step_groups"]["panels"]["children"]
    assert im["panels"] == sorted(panel_names) and len(im["panels"]) == len(panel_names) > 1
    assert im["surface"] == ["surface"]  # the file's name, not surface001
    assert im["prefs_after"] == [False, True]  # preferences restored / untouched


def test_step_file_is_written_like_the_cli(model):
    mode, expected = model["step_mode"]
    assert mode == expected and mode & 0o044  # not mkstemp's private 0600
    assert [f for f in model["step_dir"] if f.startswith(".model.step")] == []  # no temporary file left


def test_step_surface_reads_back_exact(model):
    s = model["step_groups"]["surface"]
    assert s["valid"] and s["shells"] == 1 and s["faces"] == model["net_faces"]
    assert all(f["bspline"] and f["rational"] and f["udeg"] == 2 == f["vdeg"] for f in s["surfaces"])
    assert s["max_distance"] < 1e-6
    assert s["edges"] == model["net_edges"]  # still one shared edge per mesh edge


def test_step_file_reads_as_a_valid_shape(model):
    r = model["step_read"]
    assert r["valid"]
    assert r["solids"] == sum(model[k]["solid_count"] for k in ("panels", "panels", "beams", "members"))


def test_step_read_by_an_independent_reader(model):
    """OpenCascade's XCAF reader (OCP, in this test's Python, never in FreeCAD's) sees the same
    product tree and exact rational biquadratic faces."""
    pytest.importorskip("OCP")
    from OCP.BRep import BRep_Tool
    from OCP.Geom import Geom_BSplineSurface
    from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from cyclidic_cad.occ.step import read_step

    back = read_step(model["step_path"], unit="mm")
    assert set(back.groups) == {"surface", "creases", "panels", "beams", "members"}

    def count(shape, kind):
        ex, n = TopExp_Explorer(shape, kind), 0
        while ex.More():
            n += 1
            ex.Next()
        return n

    surface = [s for _, s in back.groups["surface"]]
    faces = []
    for s in surface:
        ex = TopExp_Explorer(s, TopAbs_FACE)
        while ex.More():
            faces.append(TopoDS.Face_s(ex.Current()))
            ex.Next()
    assert len(faces) == model["net_faces"]
    for f in faces:
        bs = BRep_Tool.Surface_s(f)  # OCP hands back the concrete surface type
        assert isinstance(bs, Geom_BSplineSurface), type(bs)
        assert bs.UDegree() == 2 and bs.VDegree() == 2 and (bs.IsURational() or bs.IsVRational())
    for group, key in (("panels", "panels"), ("beams", "beams"), ("members", "members")):
        n = sum(count(s, TopAbs_SOLID) for _, s in back.groups[group])
        want = model[key]["solid_count"] * (2 if group == "panels" else 1)
        assert n == want, group
