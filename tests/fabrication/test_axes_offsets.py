"""Node axes (torsion-free, crease sides and bisectors) and vertex offsets."""
import numpy as np
import pytest

from cyclidic_cad.fabrication import panel_layout

from .nets import CREASE_ANGLE, nets, torus_distance, R, r

NETS = nets()


@pytest.fixture(scope="module", params=sorted(NETS))
def layout(request):
    return request.param, panel_layout(NETS[request.param], counts=(2, 3))


def _torsion_independent(lay):
    """det[e, a_i, a_j] / (|e| |e x a_i|): the sine of the angle of a_j to the plane (e, a_i)."""
    V, E = lay.mesh.vertices, lay.mesh.edges
    e = V[E[:, 1]] - V[E[:, 0]]
    a = lay.edge_axes
    det = np.einsum("ij,ij->i", np.cross(e, a[:, 0]), a[:, 1])
    return np.abs(det) / np.linalg.norm(np.cross(e, a[:, 0]), axis=1)


def test_torsion_free(layout):
    _, lay = layout
    assert lay.torsion().max() < 1e-9
    assert _torsion_independent(lay).max() < 1e-9
    # axes are unit and are the patches' normals: perpendicular to the panel edges' arcs' tangents
    assert np.abs(np.linalg.norm(lay.side_axes, axis=1) - 1).max() < 1e-14
    assert lay.axis_spread < 1e-10


def test_axes_are_patch_normals(layout):
    """Each corner axis equals the normal evaluated directly on its patch at the grid point."""
    _, lay = layout
    ps = lay.net.patches
    for f in range(0, len(ps), 3):
        U, V = lay.params[f]
        n = ps.normals(U, V, faces=[f])[0]
        g = lay.grid_ids[f]
        sel = lay.panel_patch == f
        i, j = lay.panel_cell[sel].T
        assert np.abs(lay.corner_axes[sel, 0] - n[i, j]).max() < 1e-12
        assert np.abs(lay.mesh.vertices[g] - ps.evaluate(U, V, faces=[f])[0]).max() < 1e-12 * lay.net.mesh.scale


@pytest.mark.parametrize("name", ["crease", "inverted_crease"])
def test_crease_sides_and_bisector(name):
    lay = panel_layout(NETS[name], counts=(2, 3))
    pm = lay.mesh
    cr_edges = np.nonzero(lay.edge_on_crease)[0]
    assert len(cr_edges) == 4 * 3  # 4 net crease edges along v, 3 panels each
    cverts = np.unique(pm.edges[cr_edges])
    nsides = np.bincount(lay.side_vertex, minlength=pm.n_vertices)
    assert np.all(nsides[cverts] == 2)
    other = np.setdiff1d(np.arange(pm.n_vertices), cverts)
    assert np.all(nsides[other] == 1)
    for v in cverts:
        a, b = lay.side_axes[lay.side_vertex == v]
        ang = np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)
        assert abs(ang - CREASE_ANGLE) < 1e-9
        bis = lay.vertex_axes[v]
        assert abs(bis @ a - bis @ b) < 1e-12 and abs(np.linalg.norm(bis) - 1) < 1e-14
    # beams along the crease use the bisector at both ends, and stay torsion-free
    assert np.allclose(lay.edge_axes[cr_edges, 0], lay.vertex_axes[pm.edges[cr_edges, 0]])
    assert lay.torsion()[cr_edges].max() < 1e-9


@pytest.mark.parametrize("d", [-0.07, 0.05, 0.2])
def test_offsets(layout, d):
    _, lay = layout
    om = lay.offset_mesh(d)
    base = lay.mesh.quads
    q = om.quads
    # constant vertex distance, along the own axis
    dist = np.linalg.norm(q - base, axis=-1)
    assert np.abs(dist - abs(d)).max() < 1e-12
    # planar, circular, parallel to the base panels, corresponding edges parallel
    assert om.planarity_residuals().max() < 1e-9
    assert om.circularity_residuals().max() < 1e-9
    nb = np.cross(base[:, 2] - base[:, 0], base[:, 3] - base[:, 1])
    no = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    # parallel planes (past a focal distance the offset panel turns over: still parallel)
    ang = np.arctan2(np.linalg.norm(np.cross(nb, no), axis=1), np.abs(np.einsum("ij,ij->i", nb, no)))
    assert ang.max() < 1e-9
    eb = np.roll(base, -1, axis=1) - base
    eo = np.roll(q, -1, axis=1) - q
    s = np.linalg.norm(np.cross(eb, eo), axis=-1) / (np.linalg.norm(eb, axis=-1) * np.linalg.norm(eo, axis=-1))
    assert s.max() < 1e-9


def test_offset_of_torus_is_torus():
    lay = panel_layout(NETS["closed"], counts=3)
    for d in (-0.3, 0.25):
        pts = lay.offset_points(d)
        rho = np.hypot(pts[:, 0], pts[:, 1])
        dist = np.abs(np.hypot(rho - R, pts[:, 2]) - (r + d))
        assert dist.max() < 1e-12
    assert torus_distance(lay.mesh.vertices).max() < 1e-12


def test_offset_on_crease_splits():
    lay = panel_layout(NETS["crease"], counts=2)
    om = lay.offset_mesh(0.1)
    # the crease edges become boundary edges of the offset mesh (each side moves with its own axis)
    assert len(om.boundary_edges) == len(lay.mesh.boundary_edges) + 2 * lay.edge_on_crease.sum()


def test_offset_past_focal_distance_is_refused():
    """The inverted net has strongly curved regions: an offset of 0.2 turns panels over there;
    the fabrication model refuses it, naming a panel, instead of building inside-out solids."""
    from cyclidic_cad.fabrication import FabricationError, FabricationSpec, fabricate
    net = NETS["inverted"]
    lay = panel_layout(net, counts=(2, 3))
    assert len(lay.offset_flips(0.2)) > 0 and len(lay.offset_flips(0.05)) == 0
    with pytest.raises(FabricationError, match="focal"):
        fabricate(lay, FabricationSpec(panel_offset=0.18, panel_thickness=0.02, beams="none"))
    with pytest.raises(FabricationError, match="focal"):
        fabricate(lay, FabricationSpec(beam_offset=0.0, beam_height=0.2))
    fabricate(lay, FabricationSpec(panel_offset=0.0, panel_thickness=0.02, beam_height=0.04))
