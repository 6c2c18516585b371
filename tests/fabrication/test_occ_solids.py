"""OCCT solids of the fabrication model: valid, faces planar / conical as OCCT sees them, and
the STEP product tree with the panels/beams/members/nodes groups."""
import numpy as np
import pytest

pytest.importorskip("OCP")

from OCP.BRepAdaptor import BRepAdaptor_Surface  # noqa: E402
from OCP.GeomAbs import GeomAbs_Cone  # noqa: E402
from OCP.TopAbs import TopAbs_FACE  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402

from cyclidic_cad.fabrication import FabricationSpec, fabricate  # noqa: E402
from cyclidic_cad.occ import read_step  # noqa: E402
from cyclidic_cad.occ import solids as S  # noqa: E402

from .nets import nets  # noqa: E402

NETS = nets()
SPEC = FabricationSpec(counts=(2, 2), joint_gap=0.003, beam_height=0.06, beam_width=0.015, members=True,
                       member_height=0.06, nodes="net")


@pytest.fixture(scope="module", params=["open", "crease", "closed", "closed_random", "inverted_crease",
                                        "inverted_closed", "cylinder"])
def built(request):
    m = fabricate(NETS[request.param], SPEC)
    return m, S.planar_solids(m.panels), S.planar_solids(m.beams), S.member_solids(m.members), S.node_solids(m.nodes)


def test_panels_and_beams_valid_and_planar(built):
    m, panels, beams, _, _ = built
    for kind, shapes, desc in (("panel", panels, m.panels), ("beam", beams, m.beams)):
        assert len(shapes) == len(desc)
        for i, sh in enumerate(shapes):
            assert S.is_valid(sh), f"{kind} {desc.names[i]} invalid"
            assert set(S.face_types(sh)) == {"plane"}
        vol = np.array([S.volume(sh) for sh in shapes])
        assert np.all(vol > 0)
        assert np.abs(vol / desc.volumes() - 1).max() < 1e-9


def test_members_valid_planes_and_cones(built):
    m, _, _, members, _ = built
    M = m.members
    for i, sh in enumerate(members):
        assert S.is_valid(sh), M.names[i]
        assert S.volume(sh) > 0
        types = S.face_types(sh)
        assert len(types) == 6
        # exact quadrics: planes and cones (a cylinder is the cone of half-angle 0)
        assert set(types) <= {"plane", "cone", "cylinder"}
        want = sorted(s["type"] for s in M.surfaces[i])
        assert sorted(types) == want
        # OCCT's cones have the described half-angles
        angles = sorted(abs(s["semi_angle"]) for s in M.surfaces[i] if s["type"] == "cone")
        got = []
        ex = TopExp_Explorer(sh, TopAbs_FACE)
        while ex.More():
            ad = BRepAdaptor_Surface(TopoDS.Face_s(ex.Current()))
            if ad.GetType() == GeomAbs_Cone:
                got.append(abs(ad.Cone().SemiAngle()))
            ex.Next()
        assert np.allclose(sorted(got), angles, atol=1e-12)


def test_member_volume_is_pappus(built):
    """Volume of a revolved rectangle = area x path length of its centroid (Pappus)."""
    m, _, _, members, _ = built
    M = m.members
    for i, sh in enumerate(members):
        prof = M.profile[i]
        area = 0.5 * np.linalg.norm(np.cross(prof[2] - prof[0], prof[3] - prof[1]))
        c = prof.mean(axis=0)
        if M.angle[i] == 0.0:
            d = M.extrusion[i]
            n = np.cross(prof[1] - prof[0], prof[2] - prof[1])
            expect = area * abs(d @ n) / np.linalg.norm(n)
        else:
            rel = c - M.axis_point[i]
            rc = np.linalg.norm(rel - (rel @ M.axis_dir[i]) * M.axis_dir[i])
            expect = area * rc * M.angle[i]
        assert abs(S.volume(sh) / expect - 1) < 1e-9


def test_nodes_valid(built):
    m, _, _, _, nodes = built
    h = m.nodes.heights()
    for i, sh in enumerate(nodes):
        assert S.is_valid(sh)
        assert sorted(S.face_types(sh)) == ["cylinder", "plane", "plane"]
        assert S.volume(sh) == pytest.approx(np.pi * m.nodes.radius ** 2 * h[i], rel=1e-9)


def test_step_product_tree(tmp_path):
    m = fabricate(NETS["crease"], FabricationSpec(counts=(2, 1), members=True, nodes="net", beam_height=0.05,
                                                   beam_width=0.01))
    path = S.export_fabrication_step(tmp_path / "fab.step", m, name="pavilion")
    back = read_step(path)
    assert back.name == "pavilion"
    assert sorted(back.groups) == ["beams", "members", "nodes", "panels"]
    assert [n for n, _ in back.groups["beams"]] == m.beams.names
    assert [n for n, _ in back.groups["panels"]] == m.panels.names
    assert len(back.groups["members"]) == len(m.members) and len(back.groups["nodes"]) == len(m.nodes)
    text = open(path, encoding="latin-1").read()
    assert m.beams.names[0] in text and "PRESENTATION_LAYER_ASSIGNMENT" in text and "COLOUR_RGB" in text
    # every solid read back is still valid and the planar ones still planar
    for _, sh in back.groups["beams"][:10] + back.groups["panels"][:10]:
        assert S.is_valid(sh) and set(S.face_types(sh)) == {"plane"}


def test_step_with_surface_and_assemblies(tmp_path):
    """The fabrication groups join the surface groups in one product tree; the cadquery and
    build123d integrations turn the same model into an assembly / labelled compound."""
    from cyclidic_cad.occ import build_shell
    net = NETS["open"]
    m = fabricate(net, FabricationSpec(counts=1, beams="interior", members=True, nodes="net", beam_height=0.05,
                                       beam_width=0.01))
    assert m.beams is None  # one panel per patch: no edge inside a patch
    model = S.fabrication_model(m, "tower", surface=build_shell(net))
    assert [g.name for g in model.groups][-3:] == ["panels", "members", "nodes"]
    back = read_step(S.export_fabrication_step(tmp_path / "t.step", m, "tower", surface=build_shell(net)))
    assert {"surface", "panels", "members", "nodes"} <= set(back.groups)
    cqi = pytest.importorskip("cyclidic_cad.integrations.cadquery")
    asm = cqi.assembly(model)
    names = {c.name for c in asm.children}
    assert {"panels", "members", "nodes"} <= names
    panels = next(c for c in asm.children if c.name == "panels")
    assert [c.name for c in panels.children] == m.panels.names
    bdi = pytest.importorskip("cyclidic_cad.integrations.build123d")
    comp = bdi.compound(model)
    assert "members" in [c.label for c in comp.children]


@pytest.mark.parametrize("name", ["closed_random", "inverted_crease"])
def test_mitred_beams_meet_without_overlap(name):
    """At every node of a few interior vertices the mitred beams touch but do not overlap
    (OCCT Boolean common of every pair has no volume); square-cut beams do overlap."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from cyclidic_cad.fabrication import panel_layout
    lay = panel_layout(NETS[name], counts=2)
    spec = dict(beam_height=0.05, beam_width=0.02, panels=False)
    mit = fabricate(lay, FabricationSpec(**spec))
    sq = fabricate(lay, FabricationSpec(beam_joint="square", **spec))
    E = lay.mesh.edges[mit.beam_edges]
    inner = np.setdiff1d(np.arange(lay.mesh.n_vertices), lay.mesh.boundary_vertices)
    checked = overlapped = 0
    for v in inner[:: max(1, len(inner) // 4)][:4]:
        at = np.nonzero((E[:, 0] == v) | (E[:, 1] == v))[0]
        for fm, expect_zero in ((mit, True), (sq, False)):
            shapes = [S.planar_solid(fm.beams, b) for b in at]
            vols = [S.volume(BRepAlgoAPI_Common(shapes[i], shapes[j]).Shape())
                    for i in range(len(at)) for j in range(i + 1, len(at))]
            ref = min(fm.beams.data["volume"][at])
            if expect_zero:
                assert max(vols) < 1e-9 * ref
                checked += 1
            else:
                overlapped += max(vols) > 1e-3 * ref
    assert checked >= 3 and overlapped >= 1
