"""Regions as one net (the seams as creases) and its fabrication (issue 11 item 5 follow-up).

The independent truth of the combined net is the regions' own nets: each region's patches are
built from its own frame (carried across the seams by the regions code, or optimised with the
seam rows), the combined net from one frame and creases through the net's transport."""
import importlib.util
import io
import json

import numpy as np
import pytest

from cyclidic_cad import CreaseError, CyclidicNet, Frame, FrameClosureError
from cyclidic_cad.creases import Crease
from cyclidic_cad.errors import MeshError
from cyclidic_cad.mesh import QuadMesh
from cyclidic_cad.net import irregular_message
from cyclidic_cad.regions import RegionsNotSharedError, build_regions, seam_crease_angles

from .conftest import TORUS_SEAM, saddle_rays, torus_patch

needs_occ = pytest.mark.skipif(importlib.util.find_spec("OCP") is None, reason="needs OCP")


# ---------------------------------------------------------------------- a cube corner: the net check
def cube_corner():
    """Three unit squares of a cube round its corner 0 (valence 3, interior)."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1]], dtype=float)
    return QuadMesh(V, np.array([[0, 1, 4, 2], [0, 2, 5, 3], [0, 3, 6, 1]]))


def corner_net(angles_deg):
    creases = [Crease.degrees([(0, v)], a) for v, a in zip((1, 2, 3), angles_deg)]
    return CyclidicNet(cube_corner(), Frame(0, 0, [0, 0, 1], [1, 0, 0]), creases)


def test_a_valence3_vertex_with_three_right_angle_creases_closes():
    net = corner_net([-90, -90, -90])
    assert net.closure_error <= 1e-12
    # the patches are the three squares: every control point in its coordinate plane, the corners kept
    P = net.patches.points
    for f, axis in ((0, 2), (1, 0), (2, 1)):
        assert np.abs(P[f][..., axis]).max() <= 1e-12
    assert np.allclose(net.patches.evaluate([0.0, 1.0], [0.0, 1.0])[:, [0, 1, 1, 0], [0, 0, 1, 1]],
                       net.mesh.quads, atol=1e-12)
    assert np.allclose(np.abs(np.degrees(net.normal_jumps()[1])), 90.0)


def test_a_valence3_vertex_without_creases_is_refused_with_the_same_message():
    with pytest.raises(MeshError) as err:
        CyclidicNet(cube_corner(), Frame(0, 0, [0, 0, 1], [1, 0, 0]))
    assert str(err.value).startswith(irregular_message([0], [3]))
    assert list(err.value.vertices) == [0]


def test_creases_that_do_not_close_round_a_corner_are_refused_by_the_closure_check():
    with pytest.raises(FrameClosureError, match="does not come back to itself"):
        corner_net([-90, -90, 45])
    for angles in ([-90, -90, 90], [90, -90, 90], [45, 45, 45]):
        with pytest.raises(FrameClosureError):
            corner_net(angles)


def test_the_crease_rules_still_hold_away_from_the_corners():
    with pytest.raises(CreaseError, match="belongs to creases 0 and 1"):
        CyclidicNet(cube_corner(), Frame(0, 0, [0, 0, 1], [1, 0, 0]),
                    [Crease.degrees([(0, 1)], -90), Crease.degrees([(0, 1), (0, 2)], -90)])
    with pytest.raises(CreaseError, match="angle 0"):
        CyclidicNet(cube_corner(), Frame(0, 0, [0, 0, 1], [1, 0, 0]), [Crease([(0, 1)], 0.0)])


# ---------------------------------------------------------------------- combined nets
def _same_patches(res, net):
    """Largest difference of homogeneous control points between the combined net and the
    regions' nets, relative to the mesh size."""
    H = net.patches.homogeneous
    size = float(np.ptp(res.split.mesh.vertices, axis=0).max())
    return max(float(np.abs(H[reg.faces] - rn.patches.homogeneous).max())
               for reg, rn in zip(res.split.regions, res.nets)) / size


def test_torus_split_is_the_unsplit_net():
    mesh = torus_patch()
    res = build_regions(mesh, TORUS_SEAM)
    net = res.as_net()
    assert net.creases == () and net == CyclidicNet.natural(mesh)
    assert _same_patches(res, net) <= 1e-14


def test_a_crease_rotation_across_the_torus_seam_becomes_the_crease():
    res = build_regions(torus_patch(), TORUS_SEAM, seam_angles=np.radians(17.0))
    net = res.as_net()
    assert len(net.creases) == 1 and np.degrees(net.creases[0].angle) == pytest.approx(17.0, abs=1e-9)
    assert sorted(net.creases[0].edges) == sorted(res.seam_edge_pairs())
    assert _same_patches(res, net) <= 1e-10


def test_dome_regions_are_one_net_with_right_angle_creases(dome_regions):
    mesh, seams, res = dome_regions
    net = res.as_net()
    assert net.closure_error <= 1e-10
    assert _same_patches(res, net) <= 1e-10
    phi, resid = seam_crease_angles(res)
    assert resid.max() <= 1e-10 and np.allclose(np.abs(np.degrees(phi)), 90.0, atol=1e-8)
    assert sum(len(c.edges) for c in net.creases) == len(res.split.edges) == 24
    # the crease angles the net has are the ones the regions measured on their patches
    ce = [net.mesh.edge_index(*e) for e in res.seam_edge_pairs()]
    assert np.allclose(np.abs(net.edge_angle[ce]), res.angle, atol=1e-8)


@pytest.fixture(scope="module")
def saddle_regions():
    mesh, c, rays = saddle_rays()
    res = build_regions(mesh, [rays[0][::-1] + rays[1][1:], rays[2]], seam_angles=np.pi / 2, match_seams=True)
    assert res.converged, res.message
    return c, res


def test_saddle_regions_are_one_net(saddle_regions):
    c, res = saddle_regions
    net = res.as_net()
    assert net.closure_error <= 1e-10 and _same_patches(res, net) <= 1e-10
    assert sorted(np.round(np.degrees([cr.angle for cr in net.creases]), 6).tolist()) == [-90.0, 90.0, 90.0]
    assert all(c in np.asarray(cr.edges) for cr in net.creases)        # every seam crease starts at the corner


def test_regions_that_do_not_meet_name_the_seam_edges_and_gaps():
    res = build_regions(torus_patch(), TORUS_SEAM, frames=[None, Frame(20, 25, [0.3, 0.2, 1.0])])
    with pytest.raises(RegionsNotSharedError) as err:
        res.as_net()
    e = err.value
    assert "4 of 4 seam edges are not shared" in str(e) and "gap 0.0959" in str(e) and "18-19" in str(e)
    assert sorted(e.edges) == sorted(res.seam_edge_pairs())
    assert np.allclose(sorted(e.gaps), sorted(res.gap))


# ---------------------------------------------------------------------- fabrication of the combined net
def test_saddle_fabrication_planar_and_torsion_free_away_from_the_corner(saddle_regions):
    from cyclidic_cad.fabrication import panel_layout
    c, res = saddle_regions
    net = res.as_net()
    lay = panel_layout(net, 2)
    assert lay.mesh.planarity_residuals().max() <= 1e-9
    tor = lay.torsion()
    corner = np.nonzero(np.linalg.norm(lay.mesh.vertices - net.mesh.vertices[c], axis=1) <= 1e-12)[0]
    at = np.isin(lay.mesh.edges, corner).any(axis=1) & lay.edge_on_crease
    assert tor[~at].max() <= 1e-9
    # the known limit (docs/regions.md): the crease beams at the corner use the bisector of all three
    # sides' normals there, not of their own two sides, and are twisted
    assert at.sum() == 3 and tor[at].max() > 0.1


def run(*argv):
    from cyclidic_cad.cli import main
    out, err = io.StringIO(), io.StringIO()
    status = main([str(a) for a in argv], stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def saddle_files(tmp_path_factory):
    from cyclidic_cad.mesh_io import write_obj
    d = tmp_path_factory.mktemp("regions_fab")
    mesh, c, rays = saddle_rays()
    write_obj(mesh, str(d / "saddle.obj"))
    (d / "seams.json").write_text(json.dumps({"seams": [rays[0][::-1] + rays[1][1:], rays[2]],
                                              "angles_deg": [90, 90]}))
    return d


@needs_occ
def test_cli_build_seams_fabricates_the_saddle(saddle_files):
    from cyclidic_cad.occ import read_step
    d = saddle_files
    status, so, se = run("build", d / "saddle.obj", "--seams", d / "seams.json", "--panels", "2", "--no-members",
                         "--nodes", "net", "--check-clashes", "--format", "step,csv,obj", "--out", d / "fab")
    assert status == 0, se
    rep = json.loads((d / "fab" / "saddle.report.json").read_text())
    assert rep["panels"] == 180 and rep["beams"] > 0 and rep["max_panel_planarity"] <= 1e-9
    assert rep["step_valid"] is True and rep["shell_valid"] is True and rep["invalid_solids"] == 0
    assert rep["clashes"]["overlapping_pairs"] == 0
    assert rep["crease_edges"] == 9 and rep["seam_edges_shared"] == 9 and rep["seam_gap_edges"] == 0
    assert np.allclose(np.abs(rep["seam_angles_deg_occ"]), 90, atol=1e-6)
    assert rep["regions"]["as_net"]["closure_error"] <= 1e-10
    assert sorted(read_step(str(d / "fab" / "saddle.step")).groups) == \
        ["beams", "nodes", "panels", "region 0", "region 1", "region 2", "seams"]
    assert rep["nodes"] == saddle_rays()[0].n_vertices                  # one node per net vertex
    assert all((d / "fab" / f"saddle.{e}").is_file() for e in ("csv", "obj", "lines.json"))
    assert "3 regions as one net" in so and "0 overlapping pairs" in so
    # the three crease beams at the corner are twisted (the known limit above): said, not hidden
    assert rep["twisted_beams"]["count"] == 3 and rep["twisted_beams"]["max_rad"] > 0.1
    assert "NOT torsion-free" in so


@needs_occ
def test_cli_build_seams_with_gaps_builds_the_surface_and_says_why(tmp_path):
    from cyclidic_cad.mesh_io import write_obj
    from .conftest import band
    mesh, seams = band()
    noisy = mesh.with_vertices(mesh.vertices + 0.01 * np.random.default_rng(3).normal(size=mesh.vertices.shape))
    write_obj(noisy, str(tmp_path / "band.obj"))
    status, so, se = run("build", tmp_path / "band.obj", "--seams", "0,1,2,3;24,25,26,27", "--no-seam-matching",
                         "--out", tmp_path / "g")
    assert status == 0, se
    rep = json.loads((tmp_path / "g" / "band.report.json").read_text())
    assert rep["not_built"] == ["png", "panels", "beams", "members"]
    assert "3 of 6 seam edges are not shared" in rep["not_built_reason"] and "gap" in rep["not_built_reason"]
    assert "only the surface is built" in so and "not shared" in so


def test_cli_seams_refuses_fair_and_another_unit(saddle_files):
    d = saddle_files
    status, so, se = run("build", d / "saddle.obj", "--seams", d / "seams.json", "--fair", "--out", d / "x")
    assert status == 2 and "--fair with --seams" in se
    status, so, se = run("build", d / "saddle.obj", "--seams", d / "seams.json", "--unit", "mm", "--out", d / "x")
    assert status == 2 and "--unit mm with --seams" in se and not (d / "x").exists()


@needs_occ
def test_cli_build_seams_dome_panels_fail_on_the_right_angle_creases_and_say_so(tmp_path):
    """The dome's side regions cross the top seam with 90 degree creases, so their patch normals
    lie nearly in the sphere's tangent plane and turn by about 160 degrees across a patch of the
    ring: a one-panel patch has opposite corner axes, and its panel no volume (docs/regions.md)."""
    from cyclidic_cad.mesh_io import write_obj
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome
    from .conftest import dome_seams
    mesh = cube_sphere_dome(4)
    write_obj(mesh, str(tmp_path / "dome.obj"))
    (tmp_path / "seams.json").write_text(json.dumps({"seams": dome_seams(mesh), "angles_deg": [90, 0, 0, 0, 0]}))
    status, so, se = run("build", tmp_path / "dome.obj", "--seams", tmp_path / "seams.json", "--panels", "1",
                         "--check-clashes", "--out", tmp_path / "o")
    assert status == 0, se
    rep = json.loads((tmp_path / "o" / "dome.report.json").read_text())
    assert rep["as_net"]["creases"] == 8 and rep["as_net"]["closure_error"] <= 1e-10
    assert "fabrication failed: panel panel_p18_u0_v0 has no positive volume" in rep["not_built_reason"]
    assert rep["shell_valid"] and rep["step_groups"] == [f"region {r}" for r in range(5)] + ["seams"]
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["dome.report.json", "dome.step"]


def test_dome_side_patches_stand_across_the_sphere(dome_regions):
    """Why the dome's panels fail: the side regions' normals are 75-89 degrees from the sphere's
    radial direction at their corners, and a ring patch's corner normals nearly opposite."""
    mesh, seams, res = dome_regions
    net = res.as_net()
    V = net.mesh.vertices[net.mesh.faces]
    radial = V / np.linalg.norm(V, axis=-1, keepdims=True)
    dev = np.degrees(np.arccos(np.abs(np.einsum("fki,fki->fk", net.corner_normals, radial)))).max(axis=1)
    side = res.split.labels > 0
    assert dev[~side].max() < 20 and dev[side].min() > 70
    cn = net.corner_normals[18]
    assert float(np.min(cn @ cn.T)) < -0.9
