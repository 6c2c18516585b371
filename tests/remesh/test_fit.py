"""fit_surface against closed-form truth: meshes sampled from a sphere cap, a torus patch and the
hyperbolic paraboloid z = xy (quad grids rotated 30 degrees in their parameter domain, triangle
grids, scattered Delaunay triangles; with and without normal noise).  The fitted surface is
compared with the TRUE surface (closed-form distance) and its principal directions, from the
first and second fundamental forms of ``surface.derivatives``, with the closed-form ones."""
import numpy as np
import pytest

from cyclidic_cad.errors import MeshError
from cyclidic_cad.remesh.fit import fit_surface, parametrize
from cyclidic_cad.remesh.polymesh import PolygonMesh
from tests.remesh.fit_cases import (Saddle, Sphere, Torus, axis_angle, grid_mesh, principal_directions,
                                    scattered_mesh)

SPHERE, TORUS, SADDLE = Sphere(2.0), Torus(3.0, 1.0), Saddle()
HALF = {"sphere cap": 1.0, "torus patch": (0.25, 0.8), "hyperbolic paraboloid": 1.0}

# Stated bounds, in mean edge lengths h (measured values in docs/remesh-meshes.md):
TRUE_ALL = 0.2      # fitted surface to the true surface, anywhere inside the outline
TRUE_INNER = 0.05   # ... at least 4 h inside the outline
ANGLE_INNER = 3.0   # degrees, principal directions at least 4 h inside the outline


def make(surface, kind, noise):
    half = HALF[surface.name]
    if kind == "quads":
        return grid_mesh(surface, (0, 0), half, 21, angle_deg=30.0, noise=noise)
    if kind == "triangles":
        return grid_mesh(surface, (0, 0), half, 21, angle_deg=30.0, quads=False, noise=noise)
    stretch = np.broadcast_to(np.asarray(half, float), (2,))
    return scattered_mesh(surface, (0, 0), 1.0, 400, noise=noise, stretch=stretch)


def samples(fit, margin_edges, n=70):
    """Parameter samples inside the outline, split by distance from it (in mean edge lengths)."""
    u, v, ins = fit.surface.sample(n)
    uv = np.stack([u[ins], v[ins]], 1)
    a, b = fit.outline, np.roll(fit.outline, -1, 0)
    e = b - a
    t = np.clip(((uv[:, None] - a[None]) * e[None]).sum(-1) / (e * e).sum(-1)[None], 0, 1)
    dist = np.linalg.norm(uv[:, None] - (a[None] + t[..., None] * e[None]), axis=-1).min(1)
    return uv, dist > margin_edges * fit.mesh.mean_edge_length


@pytest.mark.parametrize("noise", [0.0, 0.05])
@pytest.mark.parametrize("kind", ["quads", "triangles", "scattered"])
@pytest.mark.parametrize("surface", [SPHERE, TORUS, SADDLE], ids=lambda s: s.name.split()[0])
def test_fit_matches_the_true_surface(surface, kind, noise):
    mesh = make(surface, kind, noise)
    fit = fit_surface(mesh)
    h = mesh.mean_edge_length
    uv, inner = samples(fit, 4)
    assert inner.sum() > 50
    p = fit.surface.points(uv[:, 0], uv[:, 1])
    d = surface.distance(p)
    assert d.max() <= TRUE_ALL * h
    assert d[inner].max() <= TRUE_INNER * h
    dirs, k = principal_directions(fit.surface.derivatives(uv[inner, 0], uv[inner, 1]))
    truth = surface.principal(p[inner])
    if truth is None:                        # sphere: umbilic, |k1| = |k2| = 1 / R
        assert np.abs(np.abs(k) - 1 / surface.R).max() <= 0.12 / surface.R
    else:
        # the larger-curvature direction is one of the two true directions; the other is normal to it
        a0 = axis_angle(dirs[:, 0], truth[0])
        a1 = axis_angle(dirs[:, 0], truth[1])
        assert np.minimum(a0, a1).max() <= ANGLE_INNER
        # the same assignment everywhere (no swapping of the two fields)
        assert np.all(a0 < a1) or np.all(a1 < a0)
    # normals agree with the mesh's face orientation
    n_fit = fit.surface.normals(uv[:, 0], uv[:, 1])
    assert np.all((n_fit * surface.normal(p)).sum(1) * np.sign((n_fit * surface.normal(p)).sum(1).mean()) > 0.99)
    # vertex residuals: noise-free meshes hug the surface; noisy ones are smoothed (noise 0.05 h)
    assert fit.fit_error.max <= 0.5 * h
    assert fit.fit_error.max_relative == pytest.approx(fit.fit_error.max / mesh.scale)


def test_orientation_follows_the_faces():
    """Reversing every face flips the fitted surface's normal."""
    m = grid_mesh(TORUS, (0, 0), (0.25, 0.8), 15)
    rev = PolygonMesh(m.vertices, [f[::-1] for f in m.faces])
    u, v = np.array([5.0]), np.array([5.0])
    for mesh, sign in ((m, 1), (rev, -1)):
        fit = fit_surface(mesh)
        c = fit.surface.domain.mean(1)
        n = fit.surface.normals(np.array([c[0]]), np.array([c[1]]))[0]
        p = fit.surface.points(np.array([c[0]]), np.array([c[1]]))
        T = mesh.triangles()
        V = mesh.vertices
        fn = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
        near = np.argmin(np.linalg.norm(V[T].mean(1) - p, axis=1))
        assert n @ fn[near] > 0
        assert sign * (n @ TORUS.normal(p)[0]) > 0.99
    del u, v


def test_quadrics_are_reproduced_exactly():
    """z = xy sampled symmetrically about the origin has the best-fit plane z = const, so on the
    plane parametrisation it is a polynomial of degree 2: the third-order smoothing does not
    touch it, whatever its weight."""
    m = grid_mesh(SADDLE, (0.0, 0.0), 0.9, 13, angle_deg=30.0, quads=False)
    for s in (0.5, 1.5, 5.0):
        fit = fit_surface(m, smoothing=s, parametrization="plane")
        assert fit.fit_error.max_relative < 1e-9
        u, v, ins = fit.surface.sample(30)
        p = fit.surface.points(u[ins], v[ins])
        assert SADDLE.distance(p).max() < 1e-9


def test_coarse_pq_like_mesh():
    """A 9 x 9 quad grid on the torus (8 x 8 faces, like a coarse PQ mesh): principal directions
    within a few degrees at least 2 edges inside."""
    mesh = grid_mesh(TORUS, (0, 0), (0.25, 0.8), 9, angle_deg=30.0)
    fit = fit_surface(mesh)
    uv, inner = samples(fit, 2)
    p = fit.surface.points(uv[inner, 0], uv[inner, 1])
    dirs, _ = principal_directions(fit.surface.derivatives(uv[inner, 0], uv[inner, 1]))
    par, mer = TORUS.principal(p)
    assert np.minimum(axis_angle(dirs[:, 0], par), axis_angle(dirs[:, 0], mer)).max() < ANGLE_INNER
    assert TORUS.distance(p).max() < TRUE_INNER * mesh.mean_edge_length


def test_steep_patch_uses_a_conformal_map():
    """A torus band reaching round the tube (tilt > 60 degrees from its best-fit plane): the plane
    projection is refused, LSCM is used, and the result is still accurate."""
    mesh = grid_mesh(TORUS, (0, 0), (0.2, 1.5), 25, angle_deg=30.0, quads=False)
    fit = fit_surface(mesh)
    assert fit.parametrization == "lscm"
    uv, inner = samples(fit, 4)
    p = fit.surface.points(uv[:, 0], uv[:, 1])
    assert TORUS.distance(p).max() < TRUE_ALL * mesh.mean_edge_length
    dirs, _ = principal_directions(fit.surface.derivatives(uv[inner, 0], uv[inner, 1]))
    par, mer = TORUS.principal(p[inner])
    assert np.minimum(axis_angle(dirs[:, 0], par), axis_angle(dirs[:, 0], mer)).max() < ANGLE_INNER


@pytest.mark.parametrize("method", ["plane", "lscm", "harmonic"])
def test_parameters_are_lengths_and_outline_is_the_region(method):
    mesh = grid_mesh(SPHERE, (0.2, 0.1), 0.9, 17, angle_deg=30.0)
    fit = fit_surface(mesh, parametrization=method)
    assert fit.parametrization == method
    e = mesh.edges
    l3 = np.linalg.norm(mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]], axis=1)
    l2 = np.linalg.norm(fit.uv[e[:, 0]] - fit.uv[e[:, 1]], axis=1)
    # u, v are model units: the parameter area equals the mesh area, edge lengths agree on average
    assert np.median(l2 / l3) == pytest.approx(1.0, abs=0.15)
    # principal axes: the (vertex-area weighted) uv covariance is diagonal, the longer axis along u
    w = mesh.vertex_areas()
    X = fit.uv - (w[:, None] * fit.uv).sum(0) / w.sum()
    cov = (w[:, None] * X).T @ X
    assert abs(cov[0, 1]) < 1e-8 * cov.trace() and cov[0, 0] >= cov[1, 1]
    # the outline is the boundary loop's image; triangle centroids are inside, points beyond are not
    T = mesh.triangles()
    c = fit.uv[T].mean(1)
    assert fit.surface.inside(c[:, 0], c[:, 1]).all()
    loop = mesh.boundary_loops()[0]
    np.testing.assert_allclose(fit.outline, fit.uv[loop])
    out = fit.outline + 0.3 * (fit.outline - fit.outline.mean(0))
    assert not fit.surface.inside(out[:, 0], out[:, 1]).any()
    # the surface passes near every vertex at its parameter
    r = np.linalg.norm(fit.surface.points(fit.uv[:, 0], fit.uv[:, 1]) - mesh.vertices, axis=1)
    assert r.max() == pytest.approx(fit.fit_error.max, rel=1e-6)


def test_resolution_and_smoothing_options():
    mesh = grid_mesh(TORUS, (0, 0), (0.25, 0.8), 21)
    f = fit_surface(mesh, resolution=(6, 5))
    assert f.surface.poles.shape == (9, 8, 3)
    f = fit_surface(mesh, resolution=10)
    assert max(f.surface.poles.shape[:2]) == 13
    auto = fit_surface(mesh)
    su, sv = (np.array(auto.surface.poles.shape[:2]) - 3)
    # about 9 vertices per square span
    T = mesh.triangles()
    a, b, c = auto.uv[T[:, 0]], auto.uv[T[:, 1]], auto.uv[T[:, 2]]
    d1, d2 = b - a, c - a
    area_uv = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum()
    span_area = np.prod(auto.surface.domain[:, 1] - auto.surface.domain[:, 0]) / (su * sv)
    assert 5 <= mesh.n_vertices * span_area / area_uv <= 10
    assert auto.smoothing in (1.5, 1.0, 0.7, 0.5, 0.35, 0.25)
    assert auto.lam == pytest.approx((auto.smoothing * mesh.mean_edge_length) ** 6)
    assert auto.fit_error.rms <= 0.1 * mesh.mean_edge_length or auto.smoothing == 0.25
    rough = fit_surface(mesh, smoothing=0.3)
    assert rough.fit_error.max < auto.fit_error.max
    with pytest.raises(MeshError):
        fit_surface(mesh, smoothing=-1)
    with pytest.raises(MeshError):
        fit_surface(mesh, order=4)


def test_thin_plate_order_is_available_and_flattens_the_boundary():
    """order=2 (thin plate) is offered; it is biased near the boundary, which is why 3 is the default."""
    mesh = grid_mesh(SPHERE, (0, 0), 1.0, 21)
    h = mesh.mean_edge_length
    d = {}
    for order in (2, 3):
        fit = fit_surface(mesh, order=order, smoothing=1.0)
        u, v, ins = fit.surface.sample(60)
        d[order] = SPHERE.distance(fit.surface.points(u[ins], v[ins])).max() / h
    assert d[3] < 0.5 * d[2]


# ---------------------------------------------------------------------- refusals
def _grid(n, m):
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(m + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0 * x.ravel()], 1)
    idx = np.arange((n + 1) * (m + 1)).reshape(n + 1, m + 1)
    F = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    return V, F


def test_a_plate_with_openings_is_cut_open_and_fitted():
    """A flat 8 x 6 grid with two faces taken out (two openings): cut open along two seams from
    the openings to the outline, fitted, and the fit is the plane itself."""
    V, F = _grid(8, 6)
    keep = [f for k, f in enumerate(F.tolist()) if k not in (2 * 6 + 2, 5 * 6 + 3)]   # cells (2, 2), (5, 3)
    mesh = PolygonMesh(V, keep)
    assert len(mesh.boundary_loops()) == 3
    fit = fit_surface(mesh)
    assert len(fit.seams) == 2 and fit.mesh.is_disk
    assert fit.mesh.area == pytest.approx(mesh.area, rel=1e-12)
    assert np.allclose(fit.mesh.vertices[:mesh.n_vertices], mesh.vertices)
    for seam in fit.seams:                                           # from an opening to the outline
        assert seam[0] in set(np.concatenate(mesh.boundary_loops()[1:]).tolist())
    u, v, ins = fit.surface.sample(40)
    assert np.abs(fit.surface.points(u[ins], v[ins])[:, 2]).max() < 1e-12


def test_refuses_a_closed_mesh():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    F = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    with pytest.raises(MeshError, match="closed"):
        fit_surface(PolygonMesh(V, F))


def test_refuses_two_pieces_and_handles():
    V, F = _grid(2, 2)
    V2 = np.concatenate([V, V + [10, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    with pytest.raises(MeshError, match="boundary loops|pieces"):
        fit_surface(PolygonMesh(V2, F2))


def test_plane_projection_that_folds_is_refused():
    """A strip folded over itself (a hairpin) projects with flipped triangles."""
    t = np.linspace(0, 1.8 * np.pi, 40)
    s = np.linspace(-0.3, 0.3, 4)
    T, S = np.meshgrid(t, s, indexing="ij")
    P = np.stack([np.cos(T) * (1 + 0 * S), np.sin(T), S + 0 * T], -1)   # a bent band (cylinder piece)
    P = np.stack([P[..., 0], P[..., 2], P[..., 1]], -1).reshape(-1, 3)  # lying so that it folds over in z
    idx = np.arange(40 * 4).reshape(40, 4)
    F = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    mesh = PolygonMesh(P, F)
    with pytest.raises(MeshError, match="plane"):
        parametrize(mesh, "plane")
    uv, method, _ = parametrize(mesh, "auto")
    assert method in ("lscm", "harmonic")


# ---------------------------------------------------------------------- real meshes (tests/data/real)
REAL = __import__("os").path.join(__import__("os").path.dirname(__file__), "..", "data", "real")


def test_real_compas_hypar_is_reproduced():
    """COMPAS's hypar.obj lies on z = 0.24 (x - 2.5)(y - 2.5) + 1.5 (SOURCES.md): the fit is that
    quadric, and its principal directions are the closed-form ones."""
    import os
    from cyclidic_cad.remesh.readers import read_mesh
    path = os.path.join(REAL, "compas", "hypar.obj")
    if not os.path.exists(path):
        pytest.skip("tests/data/real not present")
    fit = fit_surface(read_mesh(path))
    u, v, ins = fit.surface.sample(40)
    P = fit.surface.points(u[ins], v[ins])
    x, y = P[:, 0] - 2.5, P[:, 1] - 2.5
    assert np.abs(P[:, 2] - (0.24 * x * y + 1.5)).max() < 1e-9
    a = 0.24
    E, G = 1 + (a * y) ** 2, 1 + (a * x) ** 2
    xu = np.stack([np.ones_like(x), 0 * x, a * y], -1)
    xv = np.stack([0 * x, np.ones_like(x), a * x], -1)
    s = np.sqrt(G / E)[:, None]
    d, _ = principal_directions(fit.surface.derivatives(u[ins], v[ins]))
    ang = np.minimum(axis_angle(d[:, 0], s * xu + xv), axis_angle(d[:, 0], s * xu - xv))
    assert ang.max() < 1e-4


@pytest.mark.parametrize("name", ["compas/quadmesh.obj", "compas/quadmesh_planar.obj", "compas/tubemesh.obj"])
def test_real_vaults_fit_within_a_fraction_of_an_edge(name):
    import os
    from cyclidic_cad.remesh.distance import point_mesh_distance
    from cyclidic_cad.remesh.readers import read_mesh
    path = os.path.join(REAL, *name.split("/"))
    if not os.path.exists(path):
        pytest.skip("tests/data/real not present")
    mesh = read_mesh(path)
    fit = fit_surface(mesh)
    h = mesh.mean_edge_length
    assert fit.fit_error.rms <= 0.1 * h
    # independent measure: exact distances of surface samples to the mesh's triangles
    u, v, ins = fit.surface.sample(40)
    d, _, _ = point_mesh_distance(fit.surface.points(u[ins], v[ins]), mesh.vertices, mesh.triangles())
    assert d.max() <= 0.5 * h
