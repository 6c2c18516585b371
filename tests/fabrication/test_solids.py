"""Kernel-neutral solids: panels, beams (central plane, ends through the node axes, mitres),
curved members (exact cones of normals), nodes, report and cutting list."""
import csv
import io

import numpy as np
import pytest

from cyclidic_cad.fabrication import FabricationError, FabricationSpec, fabricate, panel_layout

from .nets import nets

NETS = nets()
SPEC = FabricationSpec(counts=(2, 3), panel_thickness=0.02, joint_gap=0.0, beam_height=0.06, beam_width=0.015,
                       members=True, member_height=0.06, nodes="all")


@pytest.fixture(scope="module", params=sorted(NETS))
def model(request):
    return request.param, fabricate(NETS[request.param], SPEC)


def test_panels_between_offsets(model):
    _, m = model
    lay, P = m.layout, m.panels
    assert len(P) == lay.mesh.n_faces
    scale = lay.net.mesh.scale
    # with no gap the corners are the vertex offsets at the two distances (away from creases,
    # where the side faces are mitres through the bisector axes)
    assert np.abs(P.vertices[:, :4] - lay.panel_corners(0.0)).max() < 1e-12 * scale
    on_cr = lay.edge_on_crease[lay.mesh.face_edges]
    free = ~(on_cr | np.roll(on_cr, 1, axis=1))          # corner c lies on sides c and c - 1
    assert np.abs(P.vertices[:, 4:] - lay.panel_corners(0.02))[free].max() < 1e-12 * scale
    assert P.planarity().max() < 1e-12
    assert np.all(P.volumes() > 0)
    # side faces hold the node axes (they are the beams' central planes); on a crease the
    # bisector axes, and the two panels there share the side plane
    for s in range(4):
        pl = P.planes[:, 2 + s]
        for c in (s, (s + 1) % 4):
            ax = np.where(on_cr[:, s, None], lay.vertex_axes[lay.mesh.faces[:, c]], lay.corner_axes[:, c])
            for d in (-0.3, 0.5):
                x = lay.mesh.quads[:, c] + d * ax
                assert np.abs(np.einsum("ki,ki->k", x, pl[:, :3]) - pl[:, 3]).max() < 1e-12 * scale


def test_joint_gap():
    lay = panel_layout(NETS["crease"], counts=2)
    g = 0.004
    m = fabricate(lay, FabricationSpec(joint_gap=g, beams="none"))
    P = m.panels
    pm = lay.mesh
    inner = pm.interior_edges
    X, sx, Y, sy = pm.edge_faces[inner, 0], pm.edge_sides[inner, 0], pm.edge_faces[inner, 1], pm.edge_sides[inner, 1]
    smooth = ~lay.edge_on_crease[inner]
    a, b = P.planes[X, 2 + sx], P.planes[Y, 2 + sy]
    # facing side planes of neighbouring panels (smooth edges): opposite normals, g apart
    assert np.abs(a[smooth, :3] + b[smooth, :3]).max() < 1e-12
    assert np.abs(-(a[smooth, 3] + b[smooth, 3]) - g).max() < 1e-12
    assert P.planarity().max() < 1e-12 and np.all(P.volumes() > 0)
    # the panel shrank: every side face is g/2 from the base edge's central plane
    base = pm.quads
    for s in range(4):
        d = np.einsum("ki,ki->k", base[:, s], P.planes[:, 2 + s, :3]) - P.planes[:, 2 + s, 3]
        assert np.abs(d - g / 2).max() < 1e-12


def test_beams(model):
    _, m = model
    lay, B = m.layout, m.beams
    pm = lay.mesh
    # members run on the patch boundaries: the beams are on the other panel edges
    assert len(B) == np.count_nonzero(lay.edge_net_edge < 0)
    assert not np.any(lay.edge_net_edge[m.beam_edges] >= 0)
    E = pm.edges[m.beam_edges]
    p0, p1 = pm.vertices[E[:, 0]], pm.vertices[E[:, 1]]
    a = lay.edge_axes[m.beam_edges]
    lo, hi = SPEC.beam_range
    w = SPEC.beam_width
    scale = lay.net.mesh.scale
    assert B.planarity().max() < 1e-12
    assert np.all(B.volumes() > 0)
    # the central plane (midway between the side faces) holds the edge and both node axes
    side_p, side_m = B.planes[:, 2], B.planes[:, 3]
    assert np.abs(side_p[:, :3] + side_m[:, :3]).max() < 1e-15 * 10
    assert np.abs(side_p[:, 3] + side_m[:, 3] - w).max() < 1e-12
    n = side_p[:, :3]
    mid = 0.5 * (side_p[:, 3] - side_m[:, 3])
    for x in (p0, p1, p0 + 0.7 * a[:, 0], p1 - 0.4 * a[:, 1]):
        assert np.abs(np.einsum("ki,ki->k", x, n) - mid).max() < 1e-12 * scale
    # the two top faces and the bottom face hold the offset edges
    for fi, d in ((0, hi), (8, hi), (1, lo)):
        pl = B.planes[:, fi]
        for x in (p0 + d * a[:, 0], p1 + d * a[:, 1]):
            assert np.abs(np.einsum("ki,ki->k", x, pl[:, :3]) - pl[:, 3]).max() < 1e-12 * scale
    # the top faces are parallel to the bottoms of the panels on their sides (smooth edges)
    pn = np.cross(pm.quads[:, 2] - pm.quads[:, 0], pm.quads[:, 3] - pm.quads[:, 1])
    pn /= np.linalg.norm(pn, axis=1, keepdims=True)
    ef = pm.edge_faces[m.beam_edges]
    smooth = ~lay.edge_on_crease[m.beam_edges] & np.all(ef >= 0, axis=1)
    for side in (0, 1):
        f = ef[smooth, side]
        cos = np.maximum(np.abs(np.einsum("ki,ki->k", B.planes[smooth, 0, :3], pn[f])),
                         np.abs(np.einsum("ki,ki->k", B.planes[smooth, 8, :3], pn[f])))
        assert np.abs(cos - 1).max() < 1e-12
    # every mitred end plane contains its node axis (the whole line); stopped ends (against a
    # member) lie beyond it, on the beam's side
    for fi, p, ax, key in ((4, p0, a[:, 0], "end0_cut"), (5, p0, a[:, 0], "end0_cut"),
                           (6, p1, a[:, 1], "end1_cut"), (7, p1, a[:, 1], "end1_cut")):
        pl = B.planes[:, fi]
        mit = B.data[key] != "stop"
        for s in (-1.0, 2.0):
            x = p + s * ax
            d = np.einsum("ki,ki->k", x, pl[:, :3]) - pl[:, 3]
            assert np.abs(d[mit]).max(initial=0.0) < 1e-12 * scale
            assert np.all(d[~mit] > 0)
    # height along the axes and width
    assert np.allclose(B.data["height"], hi - lo) and np.allclose(B.data["width"], w)
    assert np.abs(B.data["length"] - np.linalg.norm(p1 - p0, axis=1)).max() < 1e-12 * scale


def test_mitres_meet_in_common_planes():
    """At an interior node of the smooth torus, consecutive beams end in one common plane
    through the node axis (the bisector), with opposite outward normals."""
    lay = panel_layout(NETS["closed"], counts=2)
    m = fabricate(lay, FabricationSpec(beam_height=0.1, beam_width=0.03, panels=False))
    B = m.beams
    E = lay.mesh.edges[m.beam_edges]
    v = 17
    at = np.nonzero((E[:, 0] == v) | (E[:, 1] == v))[0]
    assert len(at) == 4
    planes = []
    for b in at:
        end = 0 if E[b, 0] == v else 1
        planes += [B.planes[b, 4 + 2 * end], B.planes[b, 5 + 2 * end]]
    planes = np.array(planes)
    # every end plane pairs with exactly one other end plane that is the same plane reversed
    match = np.abs(planes[:, None, :] + planes[None, :, :]).max(axis=-1) < 1e-12
    assert np.all(match.sum(axis=1) == 1)
    # and the shared faces coincide: the side edges on the mitre plane are the same lines
    ax = lay.vertex_axes[v]
    for pl in planes:
        assert abs(ax @ pl[:3]) < 1e-12
    # square joints: planes perpendicular to the central plane instead
    sq = fabricate(lay, FabricationSpec(beam_height=0.1, beam_width=0.03, panels=False, beam_joint="square")).beams
    assert np.abs(sq.planes[:, 4] - sq.planes[:, 5]).max() < 1e-12
    assert np.abs(np.einsum("ki,ki->k", sq.planes[:, 4, :3], sq.planes[:, 2, :3])).max() < 1e-12


def test_beam_families():
    lay = panel_layout(NETS["open"], counts=(2, 3))
    n = {f: len(fabricate(lay, FabricationSpec(beams=f, panels=False)).beam_edges) for f in
         ("all", "boundaries", "interior", "u", "v")}
    assert n["all"] == lay.mesh.n_edges
    assert n["boundaries"] + n["interior"] == n["all"]
    assert n["u"] + n["v"] == n["all"]
    ecount = lay.counts[lay.strip_of_edge]
    assert n["boundaries"] == ecount.sum()
    assert fabricate(lay, FabricationSpec(beams="none")).beams is None


def test_too_wide_beams_are_refused():
    lay = panel_layout(NETS["open"], counts=(6, 6))
    with pytest.raises(FabricationError, match="too short"):
        fabricate(lay, FabricationSpec(beam_width=0.5, panels=False))


def test_members_are_revolved_normal_cones(model):
    """Member = profile revolved about the circle axis; the centre line of the profile swept
    along the arc is the strip of patch normals along the boundary (evaluated on the patch; the
    bisector of both patches' normals on a crease)."""
    _, m = model
    M = m.members
    net = m.layout.net
    ps = net.patches
    mesh = net.mesh
    lo, hi = SPEC.member_range
    w = SPEC.beam_width
    for e in range(mesh.n_edges):
        # the profile is a w x (hi - lo) rectangle centred on the centre line
        cl = M.centre_line[e]
        prof = M.profile[e]
        d0 = np.sort(np.linalg.norm(prof - cl[0], axis=1))
        d1 = np.sort(np.linalg.norm(prof - cl[1], axis=1))
        assert np.allclose(d0[:2], w / 2, atol=1e-12) and np.allclose(d1[:2], w / 2, atol=1e-12)
        assert abs(np.linalg.norm(cl[1] - cl[0]) - (hi - lo)) < 1e-12
        X = mesh.edge_faces[e, 0] if mesh.edge_faces[e, 0] >= 0 else mesh.edge_faces[e, 1]
        sx = mesh.edge_sides[e, 0] if mesh.edge_faces[e, 0] >= 0 else mesh.edge_sides[e, 1]
        t = np.linspace(0, 1, 7)[None]
        P, N = ps.side_samples([X], [sx], t)
        P, N = P[0], N[0]
        if net.crease_of_edge[e] >= 0:
            Y, sy = mesh.edge_faces[e, 1], mesh.edge_sides[e, 1]
            rho = ps.shared_edge_ratio([X], [sx], [Y], [sy])[0]
            tau = t / (t + rho * (1 - t))
            _, N2 = ps.side_samples([Y], [sy], 1 - tau)
            N = N + N2[0]
            N /= np.linalg.norm(N, axis=1, keepdims=True)
        C, A, ang = M.axis_point[e], M.axis_dir[e], M.angle[e]
        drop = M.data["drop"][e]
        for frac in (0.0, 0.4, 1.0):
            s = lo - drop + frac * (hi - lo)
            q = P + s * N
            pc = cl[0] + frac * (cl[1] - cl[0])
            if ang == 0.0:  # straight boundary: a prism along the chord
                d = M.extrusion[e] / np.linalg.norm(M.extrusion[e])
                off = (q - pc) - np.outer((q - pc) @ d, d)
                assert np.abs(off).max() < 1e-12 * mesh.scale
                continue
            z, z0 = (q - C) @ A, (pc - C) @ A
            rr = np.linalg.norm((q - C) - np.outer(z, A), axis=1)
            r0 = np.linalg.norm((pc - C) - z0 * A)
            assert np.abs(z - z0).max() < 1e-10 * mesh.scale
            assert np.abs(rr - r0).max() < 1e-10 * mesh.scale
        cut = M.data["trim"][e].sum() if ang > 0 else 0.0
        assert abs(M.data["angle_deg"][e] + np.degrees(cut) - np.degrees(net.arc_angles()[e])) < 1e-9


def test_member_surfaces_described_exactly(model):
    _, m = model
    M = m.members
    for e in range(len(M)):
        kinds = [s["type"] for s in M.surfaces[e]]
        assert kinds[:2] == ["plane", "plane"] and set(kinds) <= {"plane", "cone", "cylinder"}
        prof = M.profile[e]
        for j, s in enumerate(M.surfaces[e][2:]):
            p, q = prof[j], prof[(j + 1) % 4]
            for x in (p, q, 0.3 * p + 0.7 * q):
                if M.angle[e] == 0.0:
                    assert s["type"] == "plane"
                    assert abs((x - s["point"]) @ s["normal"]) < 1e-12
                    continue
                A, L = s.get("axis", s.get("normal")), s.get("location", s.get("point"))
                z = (x - L) @ A
                rr = np.linalg.norm((x - L) - z * A)
                if s["type"] == "plane":
                    assert abs(z) < 1e-12
                elif s["type"] == "cylinder":
                    assert abs(rr - s["radius"]) < 1e-12
                else:
                    # distance from the cone's generating line in the meridian plane
                    al = s["semi_angle"]
                    assert abs((rr - s["radius"]) * np.cos(al) - z * np.sin(al)) < 1e-12


def test_nodes(model):
    _, m = model
    N = m.nodes
    lay = m.layout
    # nodes="all" with members: every panel vertex except those a member runs through
    on_arc = np.zeros(lay.mesh.n_vertices, bool)
    on_arc[lay.mesh.edges[lay.edge_net_edge >= 0].reshape(-1)] = True
    corner = np.zeros(lay.mesh.n_vertices, bool)
    for g in lay.grid_ids:
        corner[[g[0, 0], g[-1, 0], g[-1, -1], g[0, -1]]] = True
    verts = np.nonzero(corner | ~on_arc)[0]
    assert len(N) == len(verts)
    # the cylinder's axis is the node axis through the vertex
    rel = N.base - lay.mesh.vertices[verts]
    assert np.abs(np.cross(rel, lay.vertex_axes[verts])).max() < 1e-12
    assert len(set(N.names)) == len(N)


def test_names_stable_and_unique(model):
    name, m = model
    again = fabricate(NETS[name], SPEC)
    for a, b in ((m.panels, again.panels), (m.beams, again.beams), (m.members, again.members),
                 (m.nodes, again.nodes)):
        assert a.names == b.names
        assert len(set(a.names)) == len(a.names)
    assert m.beams.names[0].startswith("beam_p") and "_u" in m.beams.names[0]


def test_report_and_cutting_list(model):
    _, m = model
    rep = m.report()
    lay = m.layout
    assert rep.worst_panel_planarity < 1e-9 and rep.worst_torsion < 1e-9
    assert rep.worst_offset_distance_error < 1e-12 and rep.worst_offset_parallelism < 1e-9
    q = lay.mesh.quads
    # glass area from a triangulation of each panel (independent of the diagonal formula)
    tri = 0.5 * (np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1)
                 + np.linalg.norm(np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 0]), axis=1))
    assert abs(rep.total_glass_area - tri.sum()) < 1e-9 * tri.sum()
    L = lay.mesh.edge_lengths()
    assert rep.min_panel_edge == pytest.approx(L.min()) and rep.max_panel_edge == pytest.approx(L.max())
    assert rep.total_beam_length == pytest.approx(L[m.beam_edges].sum())
    rows = list(csv.DictReader(io.StringIO(m.cutting_list())))
    assert len(rows) == rep.panels + rep.beams + rep.members
    ids = [r["id"] for r in rows]
    assert len(set(ids)) == len(ids)
    beams = [r for r in rows if r["kind"] == "beam"]
    assert all(float(r["length"]) > 0 and float(r["overall_length"]) > 0 for r in beams)
    # mitred beams reach the node axes: at least the edge long; a beam stopped at a member is shorter
    mitred = [r for r in beams if r["end0"] != "stop" and r["end1"] != "stop"]
    assert all(float(r["overall_length"]) >= float(r["length"]) - 1e-9 for r in mitred)

    assert "worst_torsion" in rep.table()


def _fit_plane(x):
    """Unit normal of the least-squares plane through points ``x (n, 3)`` and the largest
    distance of a point from it."""
    c = x.mean(axis=0)
    _, sv, vt = np.linalg.svd(x - c)
    n = vt[-1]
    return n, float(np.abs((x - c) @ n).max())


@pytest.mark.parametrize("name,members,nodes,joint", [("closed", True, "all", "mitre"), ("open", True, "none", "mitre"),
                                                      ("crease", False, "none", "mitre"),
                                                      ("inverted_crease", True, "net", "mitre"),
                                                      ("open", False, "none", "square"),
                                                      ("cylinder", True, "none", "mitre")])
def test_cutting_list_end_cuts(name, members, nodes, joint):
    """Every beam end in the cutting list says what cut it is, and the numbers are the solid's:
    the end planes are fitted to the solid's end vertices (not taken from its planes) and
    compared with the printed angles: a stopped or square end is one plane containing the node
    axis direction (mitre angles 0) at the printed angle to the beam's axis; a mitred end is two
    planes through the node axis, each the printed angle from the square cut about it."""
    m = fabricate(NETS[name], FabricationSpec(counts=(2, 3), panel_thickness=0.02, beam_height=0.06, beam_width=0.015,
                                              beam_joint=joint, members=members, member_height=0.06, nodes=nodes))
    B = m.beams
    lay = m.layout
    E = lay.mesh.edges[m.beam_edges]
    X = lay.mesh.vertices
    axes = lay.edge_axes[m.beam_edges]
    text = m.cutting_list()
    assert "nan" not in text
    rows = {r["id"]: r for r in csv.DictReader(io.StringIO(text)) if r["kind"] == "beam"}
    assert len(rows) == len(B)
    seen = set()
    scale = lay.net.mesh.scale
    for i, nm in enumerate(B.names):
        r = rows[nm]
        eh = X[E[i, 1]] - X[E[i, 0]]
        eh /= np.linalg.norm(eh)
        for end, verts, faces in ((0, range(0, 6), ((0, 2, 3, 1), (0, 1, 5, 4))),
                                  (1, range(6, 12), ((6, 7, 9, 8), (6, 10, 11, 7)))):
            cut = r[f"end{end}"]
            seen.add(cut)
            a = axes[i, end]
            away = eh if end == 0 else -eh                   # along the beam, away from the node
            dp = away - (away @ a) * a
            dp /= np.linalg.norm(dp)
            if cut in ("stop", "square"):
                n, flat = _fit_plane(B.vertices[i, list(verts)])
                assert flat < 1e-12 * scale, (name, nm, end, cut)       # one plane
                assert abs(n @ a) < 1e-9                                 # it holds the node axis direction
                ang = np.degrees(np.arccos(min(1.0, abs(n @ dp))))       # from square about the axis
                assert abs(ang - float(r[f"mitre{end}_plus"])) <= 6e-4 and r[f"mitre{end}_minus"] == r[f"mitre{end}_plus"]
                if cut == "square":
                    assert float(r[f"mitre{end}_plus"]) == 0.0
                to_axis = np.degrees(np.arcsin(min(1.0, abs(n @ eh))))
                assert abs(to_axis - float(r[f"end{end}_axis_deg"])) <= 6e-4, (name, nm, end)
                if cut == "square":                                      # through the node axis line
                    p = X[E[i, end]]
                    assert abs((B.vertices[i, verts[0]] - p) @ n) < 1e-12 * scale
            else:
                assert cut == "mitre" and r[f"end{end}_axis_deg"] == ""
                for half, f in zip(("plus", "minus"), faces):
                    n, flat = _fit_plane(B.vertices[i, list(f)])
                    assert flat < 1e-12 * scale and abs(n @ a) < 1e-9
                    ang = np.degrees(np.arccos(min(1.0, abs(n @ dp))))
                    assert abs(ang - float(r[f"mitre{end}_{half}"])) <= 6e-4, (name, nm, end, half)
    # every kind of end is met: stops at members, nodes and (no members) the crease beams
    assert seen >= ({"stop"} if nodes == "all" else {joint, "stop"} if members or name == "crease" else {joint})


def test_cutting_list_file(tmp_path):
    m = fabricate(NETS["open"], FabricationSpec(counts=2))
    p = m.write_cutting_list(tmp_path / "cut.csv")
    text = open(p).read()
    assert text == m.cutting_list() and text.startswith("id,kind")
