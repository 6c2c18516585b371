"""The fabrication solids fit together (issue 12), checked with OCCT Booleans: no pair of solids
has a common volume, beam tops bear on their panels and mitred beams on each other (common face
area > 0), the invariants still hold; the clash check's index and separating planes agree with
Booleans run on every pair."""
import numpy as np
import pytest

pytest.importorskip("OCP")

from cyclidic_cad import CyclidicNet, primitives  # noqa: E402
from cyclidic_cad.fabrication import FabricationSpec, fabricate, panel_layout  # noqa: E402
from cyclidic_cad.fabrication.clashes import candidate_pairs, separated, solid_index  # noqa: E402
from cyclidic_cad.occ import solids as S  # noqa: E402
from cyclidic_cad.occ.clashes import check_clashes, common_volume, contact_area, model_shapes  # noqa: E402

from .nets import nets  # noqa: E402

NETS = nets()
MAX_OVERLAP = 1e-9  # m^3 (the nets are in metres)
SPEC = dict(counts=(2, 2), joint_gap=0.003, beam_height=0.06, beam_width=0.015, members=True, member_height=0.06)


def _all_pair_overlaps(m):
    """Booleans on every pair of solids whose OCCT bounding boxes meet (independent of the
    model's own boxes and separating planes)."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    shapes = model_shapes(m)
    boxes = []
    for sh in shapes:
        b = Bnd_Box()
        BRepBndLib.Add_s(sh, b)
        boxes.append(b.Get())
    B = np.array(boxes)
    lo, hi = B[:, :3], B[:, 3:]
    worst, pairs = 0.0, 0
    for i in range(len(shapes)):
        meet = np.nonzero(np.all((lo[i + 1:] <= hi[i]) & (lo[i] <= hi[i + 1:]), axis=1))[0] + i + 1
        for j in meet:
            worst = max(worst, common_volume(shapes[i], shapes[j]))
            pairs += 1
    return worst, pairs


@pytest.mark.parametrize("name,nodes", [("torus_open", "net"), ("inverted_crease", "none"), ("closed", "none"),
                                        ("cylinder", "all")])
def test_no_overlaps(name, nodes):
    """Panels, beams, members and nodes: no common volume between any two (members replace
    the boundary beams, beams stop at members, members at the through members and nodes)."""
    m = fabricate(NETS[name], FabricationSpec(nodes=nodes, **SPEC))
    rep = check_clashes(m)
    assert rep.overlapping_pairs == 0, rep.overlaps[:5]
    assert rep.candidate_pairs > len(m.panels)  # the index found the neighbours
    # invariants unchanged: planar panels, torsion-free axes, offsets
    r = m.report()
    assert r.worst_panel_planarity < 1e-12 and r.worst_torsion < 1e-12 and r.worst_offset_distance_error < 1e-12
    assert r.worst_solid_planarity < 1e-12
    assert r.extra["fit"]["beams_replaced_by_members"] > 0
    assert m.beams is not None and not np.any(m.layout.edge_net_edge[m.beam_edges] >= 0)


def test_no_overlaps_every_pair_by_boolean():
    """The same with a Boolean on every pair whose OCCT boxes meet (independent of the model's
    boxes and separating planes), on a cylinder net with nodes at every vertex."""
    m = fabricate(NETS["cylinder"], FabricationSpec(nodes="all", **SPEC))
    worst, pairs = _all_pair_overlaps(m)
    assert pairs > 300 and worst <= MAX_OVERLAP


def test_sphere_shells_no_overlaps():
    """The sphere_shells design (one sail: ridge and valley creases between spheres of one
    radius): no overlap, and the members along the creases are lowered just enough, touching
    the panels along them (OCCT distance ~ 0).  The panels there tilt by half the crease angle
    against the members' node axes, so lowering a member clears the panels more slowly than it
    moves; before the drops were solved exactly (Newton on each member's depth) these members
    kept penetrating their panels' corners by up to 7.7e-7 m^3 per pair."""
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    from cyclidic_cad import designs
    d = designs.build("sphere_shells", sails=1, faces_around=4)
    net = CyclidicNet(d.spec.mesh, d.spec.frame, d.spec.creases)
    m = fabricate(net, FabricationSpec(counts=d.panels, members=True))
    rep = check_clashes(m)
    assert rep.overlapping_pairs == 0, rep.overlaps[:5]
    lay = m.layout
    crease = np.nonzero(lay.net.crease_of_edge >= 0)[0]
    assert crease.size >= 4
    along = {}
    for p, s_ in np.argwhere(lay.panel_side_net_edge >= 0):
        along.setdefault(int(lay.panel_side_net_edge[p, s_]), []).append(int(p))
    for i in crease:
        mem = S.member_solid(m.members, int(i))
        gap = min(BRepExtrema_DistShapeShape(mem, S.planar_solid(m.panels, p)).Value() for p in along[int(i)])
        assert gap < 1e-6 * lay.net.mesh.scale, (m.members.names[i], gap)


@pytest.mark.parametrize("name", ["cylinder", "torus_open"])
def test_beams_bear_on_plane_member_sides(name):
    """A beam stopping at a member whose side towards it is a plane (a straight member: the
    cylinder's rulings; a circle member whose normals are perpendicular to its axis: the
    cylinder's parallels, the torus' meridians) ends in that plane: they touch in a face (most
    of the beam's end, width x height), with no common volume; on the cylinder every stop
    bears."""
    m = fabricate(NETS[name], FabricationSpec(**SPEC))
    lay, B, M = m.layout, m.beams, m.members
    E = lay.mesh.edges[m.beam_edges]
    inc = m._vertex_net_edges()
    beams = S.planar_solids(B)
    full = SPEC["beam_width"] * SPEC["beam_height"]
    bear = m.beam_ends_bearing
    assert bear.sum() == m.report().extra["fit"]["beam_ends_bearing"] > 0
    for b, e in np.argwhere(bear):
        (me,) = inc[int(E[b, e])]
        assert any(f["type"] == "plane" for f in M.surfaces[me][2:])
        mem = S.member_solid(M, me)
        assert common_volume(beams[b], mem) <= MAX_OVERLAP
        assert contact_area(beams[b], mem) > 0.7 * full
    if name == "cylinder":
        stopped = np.stack([B.data["end0_cut"] == "stop", B.data["end1_cut"] == "stop"], axis=1)
        assert np.array_equal(bear, stopped)


def test_crease_beams_without_members():
    """Straight beams everywhere (members off): at crease vertices the beams across the crease
    end against the crease beams; elsewhere mitres; no overlap."""
    m = fabricate(NETS["inverted_crease"], FabricationSpec(**{**SPEC, "members": False}))
    assert np.any(m.layout.edge_on_crease[m.beam_edges])
    rep = check_clashes(m)
    assert rep.overlapping_pairs == 0, rep.overlaps[:5]
    assert m.report().extra["fit"]["beam_ends_stopped"] > 0


def test_beam_tops_bear_on_panels():
    """Every beam top touches the panels on both sides in a face (area > 0) without entering
    them: the top follows the two panels' bottom planes."""
    m = fabricate(NETS["crease"], FabricationSpec(**SPEC))
    pm = m.layout.mesh
    beams = S.planar_solids(m.beams)
    panels = S.planar_solids(m.panels)
    w, g = SPEC["beam_width"], SPEC["joint_gap"]
    for b in range(0, len(beams), 7):
        e = m.beam_edges[b]
        for f in pm.edge_faces[e]:
            if f < 0:
                continue
            assert common_volume(beams[b], panels[f]) <= MAX_OVERLAP
            area = contact_area(beams[b], panels[f])
            # a strip (w - g) / 2 wide along most of the beam
            assert area > 0.3 * (w - g) / 2 * m.beams.data["length"][b]


def test_mitred_beams_bear_on_each_other():
    """At nodes without members or cylinders, neighbouring mitred beams share their end faces."""
    lay = panel_layout(NETS["closed_random"], counts=2)
    m = fabricate(lay, FabricationSpec(beam_height=0.05, beam_width=0.02, panels=False))
    E = lay.mesh.edges[m.beam_edges]
    beams = S.planar_solids(m.beams)
    checked = 0
    for v in range(0, lay.mesh.n_vertices, 37):
        at = np.nonzero((E[:, 0] == v) | (E[:, 1] == v))[0]
        for i in range(len(at)):
            for j in range(i + 1, len(at)):
                a, b = beams[at[i]], beams[at[j]]
                assert common_volume(a, b) <= MAX_OVERLAP
                checked += contact_area(a, b) > 1e-6
    assert checked >= 8


def test_clash_check_finds_clashes():
    """Beams raised into the panels and square-cut members: the check reports overlaps, and the
    separating planes never clear a pair that a Boolean finds overlapping."""
    m = fabricate(NETS["open"], FabricationSpec(counts=(2, 1), beam_height=0.06, beam_width=0.015,
                                                beam_offset=-0.05, members=False, nodes="net"))
    rep = check_clashes(m)
    assert rep.overlapping_pairs > 0 and rep.total_volume > 0
    idx = solid_index(m)
    pairs = candidate_pairs(idx.lo, idx.hi)
    sep = separated(m, idx, pairs, 1e-9)
    shapes = model_shapes(m)
    for i, j in pairs[sep][::5]:
        assert common_volume(shapes[i], shapes[j]) <= MAX_OVERLAP
    # the boxes hold the OCCT boxes of the solids
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    for i in range(0, len(shapes), 9):
        b = Bnd_Box()
        BRepBndLib.AddOptimal_s(shapes[i], b, False, False)
        x = np.array(b.Get())
        assert np.all(x[:3] >= idx.lo[i] - 1e-7) and np.all(x[3:] <= idx.hi[i] + 1e-7)


def test_candidate_pairs_match_all_pairs():
    rng = np.random.default_rng(0)
    lo = rng.uniform(0, 10, size=(400, 3))
    hi = lo + rng.uniform(0, 1.5, size=(400, 3))
    got = {tuple(p) for p in candidate_pairs(lo, hi).tolist()}
    meet = np.all((lo[:, None] <= hi[None]) & (lo[None] <= hi[:, None]), axis=2)
    want = {(i, j) for i, j in zip(*np.nonzero(np.triu(meet, 1)))}
    assert got == want


def test_dimensions_from_panel_size():
    """A 2.3 m cone given in millimetres builds with no dimensions given: they are derived from
    the shortest panel edge (and reported)."""
    net = CyclidicNet.natural(primitives.cone(r0=1150.0, r1=150.0, height=2300.0, nu=12, nv=4,
                                              u_range=(0, np.pi)))
    m = fabricate(net, FabricationSpec(counts=2, members=True))
    d = m.report().extra["derived"]
    L = m.layout.mesh.edge_lengths().min()
    assert set(d) == {"beam_width", "beam_height", "panel_thickness"}
    assert 0.05 * L < d["beam_width"] < 0.1 * L and d["beam_height"] > d["beam_width"] > d["panel_thickness"]
    assert m.spec.beam_width == d["beam_width"]
    assert np.all(m.beams.volumes() > 0)


def test_tolerance_fields_used():
    """The fit and the clash check take their tolerances from the one Tolerance object:
    ``fit_iterations`` (one Newton round cannot also confirm the drops: refused, naming the
    field), ``fit_in_line`` (below 0 no two members run through a smooth vertex: more member
    ends are cut back), ``clash_separation`` (a separation distance of the model's whole size clears
    every pair without a Boolean), ``clash_coplanar`` (no face pair counts as touching at -1)."""
    from cyclidic_cad import Tolerance, designs
    from cyclidic_cad.fabrication import FabricationError
    d = designs.build("sphere_shells", sails=1, faces_around=4)
    net = CyclidicNet(d.spec.mesh, d.spec.frame, d.spec.creases)
    spec = FabricationSpec(counts=d.panels, members=True)
    with pytest.raises(FabricationError, match="fit_iterations"):
        fabricate(net, spec, tol=net.tol.with_(fit_iterations=1))
    smooth = NETS["torus_open"]
    a = fabricate(smooth, FabricationSpec(**SPEC))
    b = fabricate(smooth, FabricationSpec(**SPEC), tol=smooth.tol.with_(fit_in_line=-1e-3))
    assert b.report().extra["fit"]["member_ends_trimmed"] > a.report().extra["fit"]["member_ends_trimmed"]
    assert check_clashes(a, tol=Tolerance(clash_separation=1.0)).boolean_pairs == 0
    assert check_clashes(a).boolean_pairs > 0
    beams, panels = S.planar_solids(a.beams), S.planar_solids(a.panels)
    f = int(a.layout.mesh.edge_faces[a.beam_edges[0], 0])
    assert contact_area(beams[0], panels[f]) > 0
    assert contact_area(beams[0], panels[f], tol=Tolerance(clash_coplanar=-1.0)) == 0.0
