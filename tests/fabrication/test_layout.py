"""Panel layout: watertight, planar, circular, on the surface, along curvature lines."""
import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.arcs import arc_circle
from cyclidic_cad.fabrication import PanelLayoutError, arc_angle_parameters, panel_layout
from cyclidic_cad.patches import PatchSet

from .nets import INV_CENTRE, INV_K, circle_residual, invert, nets, torus_distance

NETS = nets()


@pytest.fixture(scope="module", params=sorted(NETS))
def layout(request):
    return request.param, panel_layout(NETS[request.param], counts=(3, 2))


def test_panels_planar_and_circular(layout):
    _, lay = layout
    assert lay.mesh.planarity_residuals().max() < 1e-9
    assert lay.mesh.circularity_residuals().max() < 1e-9


def test_watertight(layout):
    name, lay = layout
    net, pm = lay.net, lay.mesh
    # same topology type as the net: Euler characteristic and closedness
    assert pm.n_vertices - pm.n_edges + pm.n_faces == net.mesh.n_vertices - net.mesh.n_edges + net.mesh.n_faces
    assert pm.is_closed == net.mesh.is_closed
    # boundary panel edges lie exactly on net boundary edges; their number is the sum of the counts there
    on = lay.edge_net_edge[pm.boundary_edges]
    assert np.all(on >= 0) and np.all(np.isin(on, net.mesh.boundary_edges))
    ecount = lay.counts[lay.strip_of_edge]
    assert len(pm.boundary_edges) == ecount[net.mesh.boundary_edges].sum()
    assert lay.seam_gap < 1e-12 * net.mesh.scale


def test_shared_boundary_points_on_the_net_arcs(layout):
    """Panel vertices on every net edge lie on that edge's circle (from the mesh and its tangents,
    independent of the patches), in order, and nothing is duplicated."""
    _, lay = layout
    net = lay.net
    E = net.mesh.edges
    V = net.mesh.vertices
    t = net.edge_tangents()
    centre, rad = arc_circle(V[E[:, 0]], t, V[E[:, 1]])
    pm = lay.mesh
    for e in range(net.mesh.n_edges):
        pe = np.nonzero(lay.edge_net_edge == e)[0]
        assert len(pe) == lay.counts[lay.strip_of_edge[e]]
        verts = np.unique(pm.edges[pe])
        assert len(verts) == len(pe) + 1
        pts = pm.vertices[verts]
        if np.isfinite(rad[e]):
            d = np.abs(np.linalg.norm(pts - centre[e], axis=1) - rad[e]) / rad[e]
            assert d.max() < 1e-10
            assert circle_residual(pts) < 1e-9 if len(pts) >= 3 else True
        else:  # straight ruling
            u = (V[E[e, 1]] - V[E[e, 0]]) / np.linalg.norm(V[E[e, 1]] - V[E[e, 0]])
            off = (pts - V[E[e, 0]]) - np.outer((pts - V[E[e, 0]]) @ u, u)
            assert np.abs(off).max() < 1e-12 * net.mesh.scale


def test_points_on_the_true_surface():
    """On the torus's own net the panel vertices are on the torus; on the inverted net they map
    back onto it; the axes are the torus normals."""
    from .nets import torus_normal
    lay = panel_layout(NETS["torus_open"], counts=4)
    assert torus_distance(lay.mesh.vertices).max() < 1e-12
    n = torus_normal(lay.mesh.quads)
    assert np.abs(np.abs(np.einsum("pki,pki->pk", n, lay.corner_axes)) - 1).max() < 1e-12
    lay_c = panel_layout(NETS["closed"], counts=3)
    assert torus_distance(lay_c.mesh.vertices).max() < 1e-12


def test_inverted_panels_are_the_inverted_torus_grid():
    from cyclidic_cad.mobius import invert_net
    net = invert_net(NETS["torus_open"], INV_CENTRE, INV_K)
    lay = panel_layout(net, counts=3)
    back = invert(lay.mesh.vertices, INV_CENTRE, INV_K)
    assert torus_distance(back).max() < 1e-11


def test_curvature_lines_on_torus():
    """On the torus (natural net) every panel's u-sides lie on parallels (constant z) and its
    v-sides on meridians (constant longitude): the panel edges follow the curvature lines."""
    lay = panel_layout(NETS["closed"], counts=(3, 2))
    q = lay.mesh.quads
    assert np.abs(q[:, 0, 2] - q[:, 1, 2]).max() < 1e-12
    assert np.abs(q[:, 3, 2] - q[:, 2, 2]).max() < 1e-12
    lon = np.arctan2(q[..., 1], q[..., 0])
    dl = np.angle(np.exp(1j * (lon[:, 1] - lon[:, 2])))
    assert np.abs(dl).max() < 1e-12


def test_counts_per_row_and_column():
    net = NETS["open"]
    g = net.mesh.grid
    cu = [1, 2, 3, 4, 5][: g.rows]
    cv = [2, 1, 3, 1][: g.cols]
    lay = panel_layout(net, counts=(cu, cv))
    i, j = np.divmod(np.arange(net.mesh.n_faces), g.cols)
    assert np.array_equal(lay.face_counts[:, 0], np.asarray(cu)[i])
    assert np.array_equal(lay.face_counts[:, 1], np.asarray(cv)[j])
    assert lay.mesh.n_faces == sum(cu) * sum(cv)
    with pytest.raises(PanelLayoutError):
        panel_layout(net, counts=(cu[:-1], cv))
    with pytest.raises(PanelLayoutError):
        panel_layout(net, counts=0)


@pytest.mark.parametrize("name", ["open", "inverted", "closed", "crease"])
def test_target_size(name):
    net = NETS[name]
    target = 0.15 * net.mesh.scale
    lay = panel_layout(net, target=target)
    assert lay.mesh.edge_lengths().max() <= target
    # not absurdly fine: one fewer panel in the busiest strip would not be much shorter than target
    assert lay.mesh.edge_lengths().max() > 0.5 * target


def test_arc_angle_parameters_equal_angles():
    rng = np.random.default_rng(0)
    for theta in (0.3, 1.5, 2.5, 3.5):
        c = np.cos(theta / 2)
        rho = rng.uniform(0.3, 3.0)
        # circle arc of angle theta in a non-standard parametrisation (weights 1, rho c, rho^2)
        p0 = np.array([1.0, 0.0])
        p2 = np.array([np.cos(theta), np.sin(theta)])
        p1 = np.array([1.0, np.tan(theta / 2)])
        w = np.array([1.0, rho * c, rho * rho])
        t = arc_angle_parameters(w, 7)
        b = np.stack([(1 - t) ** 2, 2 * t * (1 - t), t * t], axis=1) * w
        pts = (b[:, :, None] * np.stack([p0, p1, p2])).sum(1) / b.sum(1)[:, None]
        ang = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
        assert np.abs(np.diff(ang) - theta / 7).max() < 1e-12


def test_closed_strip_that_does_not_close_is_refused(monkeypatch):
    """Fault injection: perturb the reparametrisation of one shared edge of a closed torus; the
    propagated parameters no longer come back and the layout says so (count 1 still works)."""
    net = CyclidicNet.natural(primitives.torus(nu=6, nv=4))
    orig = PatchSet.shared_edge_ratio

    def skewed(self, X, sx, Y, sy):
        rho = orig(self, X, sx, Y, sy)
        return rho * np.where((np.asarray(X) == 0) & (np.asarray(sx) == 1), 1.01, 1.0)

    monkeypatch.setattr(PatchSet, "shared_edge_ratio", skewed)
    with pytest.raises(PanelLayoutError, match="closes on itself"):
        panel_layout(net, counts=3)
    assert panel_layout(net, counts=1).mesh.n_faces == 24


def test_closed_strips_come_back():
    for name in ("closed", "closed_random", "inverted_closed"):
        lay = panel_layout(NETS[name], counts=4)
        assert lay.closure_error < 1e-12


def test_net_with_split_patches_is_covered():
    """One test net has patches whose Bezier weights are not all positive (represented with
    more spans); the layout evaluates the same rational surface there."""
    assert (NETS["split_weights"].patches.spans > 1).any()
