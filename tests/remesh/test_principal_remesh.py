"""Principal remeshing of parametric surfaces against closed-form curvature lines.

Every surface is given parametrised *off* its curvature lines (its own curvature-line grid
rotated by 20-40 degrees, or a graph z = g(x, y)), so the remesher has to find the lines itself.
Truth: the closed-form curvature-line parameters (a, b) of tori, surfaces of revolution,
catenoids, Enneper's surface and a Dupin cyclide; for graphs, the principal directions of
their exact Hessian by scipy's generalized eigen-solver.
"""
import numpy as np
import pytest

from cyclidic_cad.remesh import FunctionSurface, RemeshError, SurfaceError, principal_mesh, remesh
from cyclidic_cad.remesh.principal import principal

from . import surfaces as S


def _true_directions(name, uv):
    """Unit tangents ``(k, 2, 3)`` of the closed-form curvature lines (d/da, d/db) at ``uv``,
    by central differences of the closed-form map (a, b) -> x."""
    g, centre, alpha, _, _ = S.CASES[name]
    _, ab = S.rotated(g, alpha, centre)
    a, b = ab(uv[:, 0], uv[:, 1])
    h = 1e-6
    da = (g(a + h, b) - g(a - h, b)) / (2 * h)
    db = (g(a, b + h) - g(a, b - h)) / (2 * h)
    d = np.stack([da, db], 1)
    return d / np.linalg.norm(d, axis=2, keepdims=True)


def _edge_alignment_deg(pm, directions_at):
    """Worst angle between a mesh edge's chord and the nearer true principal direction at the
    edge's parameter midpoint (the chord of a curve is parallel to its midpoint tangent to second
    order)."""
    e = pm.mesh.edges
    mid = 0.5 * (pm.uv[e[:, 0]] + pm.uv[e[:, 1]])
    chord = pm.mesh.vertices[e[:, 1]] - pm.mesh.vertices[e[:, 0]]
    chord /= np.linalg.norm(chord, axis=1, keepdims=True)
    d = directions_at(mid)
    c = np.abs(np.einsum("kdi,ki->kd", d, chord)).max(axis=1)
    return float(np.degrees(np.arccos(np.clip(c, -1, 1))).max())


def test_principal_directions_of_a_rotated_torus_grid():
    name = "torus"
    f, _, dom, _ = S.case(name)
    s = FunctionSurface(f, dom)
    rng = np.random.default_rng(1)
    uv = rng.uniform(-0.6, 0.6, (40, 2))
    p = principal(s, uv[:, 0], uv[:, 1])
    t = _true_directions(name, uv)
    # d1, d2 each parallel to one closed-form direction
    c = np.abs(np.einsum("kdi,ki->kd", t, p.d1)).max(axis=1)
    assert np.degrees(np.arccos(np.minimum(c, 1))).max() < 1e-4
    # curvatures: meridian -1/r, parallel -cos(b)/(R + r cos b) (outward normal)
    _, ab = S.rotated(S.torus, 30.0, (0.4, 0.3))
    b = ab(uv[:, 0], uv[:, 1])[1]
    truth = np.sort(np.stack([-np.ones_like(b), -np.cos(b) / (3 + np.cos(b))], 1), axis=1)
    assert np.allclose(np.sort(np.stack([p.k1, p.k2], 1), axis=1), truth, atol=1e-6)


@pytest.mark.parametrize("method", ["trace", "field"])
@pytest.mark.parametrize("name,target", [("torus", 0.06), ("catenoid", 0.04), ("enneper", 0.03),
                                         ("revolution", 0.06), ("dupin_cyclide", 0.03)])
def test_remesh_follows_closed_form_curvature_lines(name, target, method):
    f, _, dom, _ = S.case(name)
    s = FunctionSurface(f, dom, name=name)
    r = remesh(s, target=target, method=method)
    pm = r.principal
    # along the true curvature lines, corners right-angled before circularization (the traced
    # lines: to 1 deg; the cross field's, whose spacing is not evened out by inserted lines, the
    # issue's 2 deg)
    assert _edge_alignment_deg(pm, lambda uv: _true_directions(name, uv)) < 0.5
    assert pm.max_corner_error_deg < (1.0 if method == "trace" else 2.0)
    assert not r.net.patches.singular.any()
    assert r.deviation.max_relative <= 0.005
    assert pm.coverage > (0.6 if method == "trace" else 0.8)
    # the fitted frame: net normals agree with the surface normals at the vertices
    assert r.frame_rms_deg < 0.5
    lo, hi = pm.edge_length_range
    assert hi <= 2.0 * target              # lines are added where a family spreads / spacing kept
    if name != "dupin_cyclide":            # ... never removed where it converges (the cyclide's do, 3.5x)
        assert 0.5 * target <= lo


@pytest.mark.parametrize("method", ["trace", "field"])
@pytest.mark.parametrize("name", ["catenoid", "enneper"])
def test_deviation_falls_at_least_quadratically(name, method):
    f, _, dom, L = S.case(name)
    s = FunctionSurface(f, dom, name=name)
    d1 = remesh(s, target=L, method=method).deviation
    d2 = remesh(s, target=L / 2, method=method).deviation
    # observed order of convergence (2 = quadratic; measured 2.0 to 2.3 traced, 1.9 to 2.3 from
    # the cross field, whose lattice meets the outline anew at each density)
    assert np.log2(d1.max / d2.max) >= (1.9 if method == "trace" else 1.8)
    assert np.log2(d1.mean / d2.mean) >= 1.9


def test_remeshed_dupin_cyclide_is_the_cyclide():
    """A principal net of a Dupin cyclide is a patch set of that cyclide: mapped back by the
    inversion, its samples lie on the torus."""
    name = "dupin_cyclide"
    f, _, dom, L = S.case(name)
    r = remesh(FunctionSurface(f, dom, name=name), target=L, method="trace")
    g = np.linspace(0, 1, 5)
    P = r.net.patches.evaluate(g, g).reshape(-1, 3)
    c, k = np.array([1.0, 4.5, 2.0]), 9.0
    x = P - c
    y = c + k * x / np.sum(x * x, axis=1, keepdims=True)     # the inversion is an involution
    rho = np.hypot(y[:, 0], y[:, 1])
    assert np.abs(np.hypot(rho - 3.0, y[:, 2]) - 1.0).max() < 1e-8


@pytest.mark.parametrize("method,bound", [("trace", 1e-9), ("field", 1e-7)])
def test_remeshed_torus_lies_on_the_torus(method, bound):
    """Traced lines are the meridians and parallels to the integrator's precision; the cross
    field's polished lines to about 1e-10 rad of the edge angles (the polish stops there)."""
    f, _, dom, L = S.case("torus")
    r = remesh(FunctionSurface(f, dom), target=L, method=method)
    g = np.linspace(0, 1, 5)
    P = r.net.patches.evaluate(g, g).reshape(-1, 3)
    assert np.abs(np.hypot(np.hypot(P[:, 0], P[:, 1]) - 3.0, P[:, 2]) - 1.0).max() < bound


@pytest.mark.parametrize("graph,half,target", [("hypar", (1.0, 1.0), 0.1), ("ellipsoid", (1.2, 0.8), 0.08)])
def test_graphs_against_their_exact_hessian(graph, half, target):
    g, grad, hess = S.hypar_graph() if graph == "hypar" else S.ellipsoid_graph()
    s = FunctionSurface(lambda x, y: np.stack([x, y, g(x, y)], -1), ((-half[0], half[0]), (-half[1], half[1])),
                        name=graph)
    r = remesh(s, target=target)
    pm = r.principal
    ang = _edge_alignment_deg(pm, lambda uv: S.graph_directions(grad, hess, uv[:, 0], uv[:, 1]))
    assert ang < 0.5
    assert pm.max_corner_error_deg < 1.0
    assert not r.net.patches.singular.any()
    assert r.deviation.max_relative <= 0.005


def test_an_umbilic_surface_is_refused_with_the_reason():
    sphere = FunctionSurface(lambda u, v: np.stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)], -1),
                             ((0.1, 0.9), (0.1, 0.9)), name="sphere piece")
    with pytest.raises(RemeshError, match="umbilic everywhere"):
        principal_mesh(sphere, target=0.1)


def test_lines_stop_at_an_umbilic_and_say_so():
    # ellipsoid region around an umbilic at (x, z) = (2.37, 0.61), seen as a graph over (x, y)
    # of the side x > 0 ... use the triaxial ellipsoid's upper half near its umbilic
    a, b, c = 3.0, 2.0, 1.0
    xu = a * np.sqrt((a * a - b * b) / (a * a - c * c))
    g, _, _ = S.ellipsoid_graph(a, b, c)
    s = FunctionSurface(lambda x, y: np.stack([x, y, g(x, y)], -1), ((xu - 0.8, xu + 0.3), (-0.5, 0.5)),
                        name="umbilic region")
    pm = principal_mesh(s, target=0.05)
    assert len(pm.umbilics) > 0
    near = np.hypot(pm.umbilics[:, 0] - xu, pm.umbilics[:, 1]).min()
    assert near < 0.2


def test_bad_input_is_named():
    s = FunctionSurface(lambda u, v: np.stack([u, v, u * v], -1), ((0, 1), (0, 1)))
    with pytest.raises(RemeshError, match="target"):
        principal_mesh(s, target=-1.0)
    with pytest.raises(RemeshError, match="target"):
        principal_mesh(s)
    with pytest.raises(SurfaceError, match="domain"):
        FunctionSurface(lambda u, v: u, ((1, 0), (0, 1)))
    nan = FunctionSurface(lambda u, v: np.stack([u, v, np.where(u > 0.5, np.nan, u * v)], -1), ((0, 1), (0, 1)),
                          name="holey")
    with pytest.raises(SurfaceError, match="not finite at"):
        nan.points(np.array([0.7]), np.array([0.2]))
