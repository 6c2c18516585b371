"""Regions split along seams (issue 11 item 5): split rules, frames, seam gaps, seam matching."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from cyclidic_cad import Frame
from cyclidic_cad.optimize import circularize
from cyclidic_cad.regions import (SeamError, arc_gap, build_regions, combined_patches, parse_seams,
                                  point_arc_distance, split_regions)

from .conftest import TORUS_SEAM, band, torus_patch


def _torus_distance(P, R=3.0, r=1.0):
    """Distance of points from the torus (R, r) about the z axis (closed form)."""
    rho = np.hypot(P[..., 0], P[..., 1])
    return np.abs(np.hypot(rho - R, P[..., 2]) - r)


def _side_curve(res, k, side, n=4001):
    """Dense points of side ``side``'s boundary curve of seam edge ``k``, from its region's patch."""
    sp = res.split
    ps = combined_patches(sp, res.nets)
    f, s = sp.faces[k, side], sp.sides[k, side]
    P, _ = ps.side_samples(np.array([f]), np.array([s]), np.linspace(0, 1, n)[None])
    return P[0]


def test_split_torus_along_a_parallel():
    sp = split_regions(torus_patch(), TORUS_SEAM)
    assert sp.n_regions == 2
    assert [len(r.faces) for r in sp.regions] == [12, 12]
    assert len(sp.edges) == 4 and len(sp.run_first) == 1          # one straight run
    assert np.all(sp.region_pair[:, 0] != sp.region_pair[:, 1])
    # every face on one side of the parallel i = 3 is in one region: rows 0-2 and 3-5
    rows = np.arange(24) // 4
    assert np.all(sp.labels == (rows >= 3))


def test_frames_continuing_share_the_seam_on_the_torus():
    res = build_regions(torus_patch(), TORUS_SEAM)                 # frames carried across
    assert res.shared.all() and res.not_shared.size == 0
    chord = np.linalg.norm(np.diff(torus_patch().vertices[torus_patch().edges[res.split.edges]], axis=1), axis=-1)
    assert np.all(res.gap <= 1e-12 * chord[:, 0])
    assert res.residual.max() < 1e-12
    assert np.nanmax(np.abs(res.angle)) < 1e-9                      # no crease: the torus is smooth there
    assert np.nanmax(res.point_mismatch) < 1e-12
    # independent truth: both regions' patches lie on the torus (the natural frame is the torus')
    ps = combined_patches(res.split, res.nets)
    P = ps.evaluate(np.linspace(0, 1, 7), np.linspace(0, 1, 7))
    assert _torus_distance(P).max() < 1e-12
    rep = res.report()
    assert rep["shared_edges"] == 4 and rep["gap_edges"] == 0 and rep["regions"] == 2


def test_independent_frames_report_the_gap():
    mesh = torus_patch()
    res = build_regions(mesh, TORUS_SEAM, frames=[None, Frame(20, 25, [0.3, 0.2, 1.0])])
    assert not res.shared.any()
    assert np.all(res.gap > 1e-2)
    assert "NOT shared" in res.message and "15-16" in res.message
    rep = res.report()
    assert rep["gap_edges"] == 4 and len(rep["gaps"]) == 4 and rep["max_gap"] == pytest.approx(res.gap.max())
    # independent: the two patches' boundary curves sampled densely, discrete Hausdorff distance
    for k in range(4):
        A, B = _side_curve(res, k, 0), _side_curve(res, k, 1)
        h = max(cKDTree(B).query(A)[0].max(), cKDTree(A).query(B)[0].max())
        assert res.gap[k] == pytest.approx(h, rel=1e-5)


def test_arc_gap_closed_form():
    # two quarter circles of radius 1 from (1, 0, 0) to (0, 1, 0): in the plane z = 0 about the
    # origin, and the same chord's circle turned about the chord by 90 degrees
    p0, p2 = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    ta = np.array([0, 1.0, 0])
    # turning the arc about its chord keeps the chord; the midpoints are then sagitta s apart in
    # two orthogonal directions: distance s * sqrt(2) between the midpoints
    chord = (p2 - p0) / np.sqrt(2)
    R = lambda a: np.cos(a) * np.eye(3) + np.sin(a) * np.array([[0, -chord[2], chord[1]],  # noqa: E731
                                                                [chord[2], 0, -chord[0]],
                                                                [-chord[1], chord[0], 0]]) \
        + (1 - np.cos(a)) * np.outer(chord, chord)
    tb = R(np.pi / 2) @ ta
    sag = 1 - np.sqrt(0.5)
    assert arc_gap(p0, ta, tb, p2) == pytest.approx(np.sqrt(2) * sag, rel=1e-9)
    assert arc_gap(p0, ta, ta, p2) == 0.0
    # a point on the circle but off the arc is as far as the nearer end
    assert point_arc_distance([[-1.0, 0, 0]], p0, ta, p2)[0] == pytest.approx(np.sqrt(2))


def test_band_needs_seam_matching():
    mesh, seams = band()
    noisy = mesh.with_vertices(mesh.vertices + 0.01 * np.random.default_rng(3).normal(size=mesh.vertices.shape))
    plain = build_regions(circularize(noisy).mesh, seams)
    assert plain.not_shared.size == 3                               # the seam the frame is not carried over
    assert np.all(plain.gap[plain.not_shared] > 1e-3)
    assert np.all(plain.split.seam[plain.not_shared] == 1)
    res = build_regions(noisy, seams, match_seams=True)
    assert res.converged, res.message
    assert res.shared.all()
    assert res.residual.max() <= 1e-10
    assert res.split.mesh.circularity_residuals().max() <= 1e-10
    assert np.nanmax(res.point_mismatch) <= 1e-9
    assert len(res.optimize.extra_residuals) == 1                   # one run matched, the other carried


def test_dome_with_seams_through_valence3_vertices(dome_regions):
    mesh, seams, res = dome_regions
    assert res.split.n_regions == 5
    assert res.split.mesh.circularity_residuals().max() <= 1e-10   # every quad circular
    assert res.residual.max() <= 1e-10                              # every seam edge, not only the rows
    assert res.shared.all() and len(res.split.edges) == 24
    assert np.nanmax(np.abs(np.degrees(res.angle) - 90)) < 1e-6    # 90 degree creases: a cube-like corner
    # each irregular vertex is a corner (one face) of three regions
    from cyclidic_cad.net import irregular_vertices
    for c in irregular_vertices(mesh)[0]:
        fs = np.nonzero(np.any(mesh.faces == c, axis=1))[0]
        assert len(set(res.split.labels[fs].tolist())) == 3


def test_no_crease_at_a_cube_corner_cannot_match():
    """Three regions with one face each at a vertex have mutually orthogonal seam tangents there:
    the frame must cross with a 90 degree crease; with 60 degrees the third seam has a gap, reported."""
    from cyclidic_cad import QuadMesh
    s = np.linspace(0, 1, 3)
    U, V = np.meshgrid(s, s, indexing="ij")
    Z = np.zeros_like(U)
    grids = [np.stack(g, -1) for g in ((U, V, Z), (Z, U, V), (V, Z, U))]
    pts = np.concatenate([g.reshape(-1, 3) for g in grids])
    quads = [[b + i * 3 + j, b + (i + 1) * 3 + j, b + (i + 1) * 3 + j + 1, b + i * 3 + j + 1]
             for b in (0, 9, 18) for i in range(2) for j in range(2)]
    _, first, inv = np.unique(np.round(pts, 9), axis=0, return_index=True, return_inverse=True)
    mesh = QuadMesh(pts[first], inv.reshape(-1)[np.array(quads)])
    Vx = mesh.vertices
    axis = lambda a: sorted([i for i in range(len(Vx)) if np.allclose(np.delete(Vx[i], a), 0)],  # noqa: E731
                            key=lambda i: Vx[i, a])
    seams = [axis(0)[::-1] + axis(1)[1:], axis(2)]
    ok = build_regions(mesh, seams, seam_angles=-np.pi / 2)
    assert ok.shared.all() and np.allclose(np.degrees(ok.angle), 90)
    bad = build_regions(mesh, seams, seam_angles=-np.pi / 3)
    assert bad.not_shared.size == 2 and "NOT shared" in bad.message


@pytest.mark.parametrize("seams, match", [
    ([[15, 21]], "not joined by a mesh edge"),
    ([[0, 1, 2]], "on the mesh boundary"),
    ([[15, 16, 17]], "ends at interior vertex 17"),
    ([[15, 16, 17, 18, 19], [19, 18]], "already on seam 0"),
    ([[5, 6, 7, 8, 9], [15, 16, 17, 18, 19], [6, 11, 16]], None),
])
def test_seam_rules(seams, match):
    if match is None:
        assert split_regions(torus_patch(), seams).n_regions == 4
        return
    with pytest.raises(SeamError, match=match):
        split_regions(torus_patch(), seams)


def test_a_slit_and_an_uncut_irregular_vertex_are_refused():
    from cyclidic_cad.openings.testmeshes import cube_sphere_dome, saddle_valence5
    with pytest.raises(SeamError, match="region 0 on both sides"):
        split_regions(saddle_valence5(3), [[0, 28, 29, 30]])       # from the centre to the rim only: a slit
    dome = cube_sphere_dome(4)
    V = dome.vertices
    C = V / np.abs(V).max(axis=1)[:, None]
    mid = np.nonzero(np.isclose(C[:, 2], 0.5))[0]                  # the loop half way down the sides
    loop = mid[np.argsort(np.arctan2(C[mid, 1], C[mid, 0]))].tolist()
    with pytest.raises(SeamError, match="keeps the irregular vertex 0 .valence 3. inside"):
        split_regions(dome, [loop + loop[:1]])


def test_parse_seams():
    assert parse_seams("1,2,3; 4,5") == ((1, 2, 3), (4, 5))
    with pytest.raises(SeamError, match="seam 1"):
        parse_seams("1,2;a,b")


def test_valence5_saddle_with_three_seams_through_the_vertex():
    """Three rays make the valence-5 vertex a corner of regions with 1, 1 and 3 faces there: the
    seam arcs are mutually orthogonal, the frame crosses with 90 degree creases."""
    from .conftest import saddle_rays
    mesh, c, rays = saddle_rays()
    seams = [rays[0][::-1] + rays[1][1:], rays[2]]
    res = build_regions(mesh, seams, seam_angles=np.pi / 2, match_seams=True)
    assert res.converged, res.message
    assert sorted(int(np.sum(np.any(mesh.faces[r.faces] == c, axis=1))) for r in res.split.regions) == [1, 1, 3]
    assert res.split.mesh.circularity_residuals().max() <= 1e-10
    assert res.shared.all() and res.residual.max() <= 1e-10
    assert np.allclose(np.degrees(res.angle), 90, atol=1e-6)


def test_one_seam_through_an_odd_vertex_is_refused_before_optimising():
    from .conftest import saddle_rays
    from cyclidic_cad.regions import corner_conflicts
    mesh, c, rays = saddle_rays()
    seams = [rays[0][::-1] + rays[2][1:]]               # 2 faces on one side, 3 on the other
    assert corner_conflicts(split_regions(mesh, seams)) == [(c, 3, 2)]
    with pytest.raises(SeamError, match=f"at vertex {c} one seam passes with 3 faces on one side and 2"):
        build_regions(mesh, seams, match_seams=True)


def test_failed_matching_at_a_cube_corner_says_which_crease_is_needed():
    from .conftest import saddle_rays
    mesh, c, rays = saddle_rays()
    res = build_regions(mesh, [rays[0][::-1] + rays[1][1:], rays[2]], match_seams=True, max_iter=8)
    assert not res.converged and all(n is None for n in res.nets)
    assert "did not converge" in res.message
    assert f"at vertex {c} every region has an odd number of faces" in res.message and "90 degree" in res.message


def test_a_rotation_about_the_seam_tangent_keeps_the_arcs():
    """The second region's frame rotated about the arc's tangent (a crease) keeps the arcs shared
    and turns the normal by that angle along the whole seam."""
    res = build_regions(torus_patch(), TORUS_SEAM, seam_angles=np.radians(17.0))
    assert res.shared.all() and res.residual.max() < 1e-12
    assert np.allclose(np.degrees(res.angle), 17.0, atol=1e-9)
    assert np.nanmax(res.angle_spread) < 1e-9                    # constant along each arc


def test_matching_is_two_conditions_per_run():
    """At a matched generic mesh the three rows T_0 - T_1 have rank 2 (both tangents are unit):
    two conditions per run, the third direction is the crease."""
    from cyclidic_cad.regions import CutTransport, SeamMatchingConstraint, region_tree
    from cyclidic_cad.regions.matching import corner0_matrix
    mesh, seams = band()
    noisy = mesh.with_vertices(mesh.vertices + 0.01 * np.random.default_rng(3).normal(size=mesh.vertices.shape))
    res = build_regions(noisy, seams, match_seams=True)
    sp, fr = res.split, res.frames[0]
    rf = int(sp.regions[0].faces[fr.face])
    F0 = corner0_matrix(sp.mesh, rf, fr.corner(sp.regions[0].mesh), fr.matrix(sp.regions[0].mesh))
    tree = region_tree(sp)
    (run,) = tree.other_runs
    c = SeamMatchingConstraint(sp, int(sp.run_first[run]), CutTransport(sp.mesh, sp, tree, rf), F0)
    val, R, C, V = c.jacobian(sp.mesh.vertices)
    J = np.zeros((3, 3 * sp.mesh.n_vertices))
    np.add.at(J, (R, C), V)
    s = np.linalg.svd(J, compute_uv=False)
    assert np.abs(val).max() < 1e-10
    assert s[1] > 1e-2 * s[0] and s[2] < 1e-6 * s[0]


@pytest.mark.parametrize("rule", ["natural", "seed", "fair"])
def test_each_region_its_own_frame_rule(rule):
    res = build_regions(torus_patch(), TORUS_SEAM, frames=rule)
    assert len(res.nets) == 2 and all(n.frame.face == 0 for n in res.nets)
    if rule == "natural":                 # both the torus' own frame: the arcs are the torus'
        assert res.shared.all()
    else:                                 # two independent choices do not meet, and it is said
        assert not res.shared.all() and "NOT shared" in res.message
        assert res.report()["gap_edges"] == int((~res.shared).sum()) > 0
