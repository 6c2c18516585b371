"""Circular optimisation: perturbed circular meshes come back, freeform meshes become circular,
impossible constraints are reported, and the options do what they say.

Truth is independent of the optimiser: ``QuadMesh.circularity_residuals`` (distance of the fourth
corner from the circle through the other three), the vertex positions of the input, exact
coplanarity/cocircularity of the output."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cyclidic_cad import NonCircularFaceError, Tolerance, primitives
from cyclidic_cad.optimize import ConvergenceError, catmull_clark, circularize, optimize

from .helpers import height_grid, noisy


def _concyclic_det(q):
    """Independent cocircularity test of a quad: four points are concyclic iff they are coplanar and
    the 2D 'incircle' determinant vanishes (in the best-fit plane); returns both, relative."""
    g = q.mean(axis=0)
    d = q - g
    _, s, vt = np.linalg.svd(d)
    flat = s[2] / s[0]
    uv = d @ vt[:2].T
    M = np.column_stack([uv[:, 0], uv[:, 1], (uv ** 2).sum(1), np.ones(4)])
    scale = np.abs(uv).max()
    return flat, abs(np.linalg.det(M)) / scale ** 4


@pytest.mark.parametrize("make", [
    lambda: primitives.torus(R=3, r=1, nu=12, nv=10),                              # closed both ways
    lambda: primitives.torus(R=3, r=1, nu=10, nv=8, u_range=(0, 2.5), v_range=(-1.5, 1.5)),
    lambda: primitives.sphere(radius=2, nu=12, nv=6),
    lambda: primitives.revolution(np.array([[1.0, 0], [1.3, 0.5], [1.2, 1.0], [0.8, 1.6]]),
                                  np.linspace(0, 2.0, 7)),
])
def test_perturbed_circular_meshes_return_to_circularity(make):
    m = make()
    bad = noisy(m, 0.03)
    assert bad.circularity_residuals().max() > 1e-3
    res = circularize(bad)
    assert res.converged, res.message
    out = res.mesh
    assert out.circularity_residuals().max() < 1e-10
    assert res.residuals.max() < 1e-10
    np.testing.assert_allclose(res.residuals, out.circularity_residuals())
    # the independent determinant test agrees
    for q in out.quads:
        flat, det = _concyclic_det(q)
        assert flat < 1e-9 and det < 1e-9
    # the mesh stays close: no vertex moved more than a quarter of the mean edge for 3% noise
    L = m.edge_lengths().mean()
    assert res.displacements.max() < 0.25 * L
    np.testing.assert_allclose(res.displacements, np.linalg.norm(out.vertices - bad.vertices, axis=1))
    assert out.validate(Tolerance(), circular=True) is out
    np.testing.assert_array_equal(out.faces, bad.faces)
    assert out.grid == bad.grid


@settings(max_examples=8, deadline=None)
@given(sigma=st.floats(0.002, 0.05), seed=st.integers(0, 10_000), nu=st.integers(4, 9), nv=st.integers(3, 7))
def test_random_perturbations_of_revolution_grids(sigma, seed, nu, nv):
    m = primitives.torus(R=2.5, r=1, nu=nu, nv=nv, u_range=(0, 2.0), v_range=(-1.2, 1.2))
    res = circularize(noisy(m, sigma, seed))
    assert res.converged, res.message
    assert res.mesh.circularity_residuals().max() < 1e-10
    assert res.displacements.max() < 0.5 * m.edge_lengths().mean()


@pytest.mark.parametrize("shape,limit", [
    (lambda x, y: 0.4 * (x * x - y * y), 0.4),       # saddle
    (lambda x, y: 1.0 - 0.4 * (x * x + y * y), 0.4),  # dome
])
def test_subdivided_freeform_mesh_becomes_circular(shape, limit):
    """A coarse height-field design, refined by Catmull–Clark, becomes circular with every vertex
    moved less than ``limit`` mean edges (0.31 / 0.32 measured)."""
    m = catmull_clark(height_grid(shape))
    assert m.circularity_residuals().max() > 1e-3
    res = circularize(m)
    assert res.converged, res.message
    assert res.mesh.circularity_residuals().max() < 1e-10
    L = m.edge_lengths().mean()
    assert res.displacements.max() < limit * L
    assert np.median(res.displacements) < 0.2 * L     # 0.12 measured on the saddle


def test_all_vertices_fixed_on_a_non_circular_mesh_reports_non_convergence():
    m = catmull_clark(height_grid(lambda x, y: 0.3 * np.sin(2 * x) * np.cos(1.5 * y), n=4))
    before = m.circularity_residuals()
    res = circularize(m, fixed=np.arange(m.n_vertices))
    assert not res.converged
    assert "NOT converged" in res.message
    np.testing.assert_array_equal(res.mesh.vertices, m.vertices)        # nothing moved
    assert np.all(res.displacements == 0)
    # the worst faces are the truly non-circular ones, worst first
    assert len(res.worst_faces) > 0
    assert res.worst_faces[0] == int(np.argmax(before))
    assert np.all(np.diff(res.residuals[res.worst_faces]) <= 0)
    assert f"face {res.worst_faces[0]}" in res.message
    with pytest.raises(ConvergenceError) as e:
        res.raise_if_failed()
    assert e.value.face == res.worst_faces[0] and e.value.result is res
    with pytest.raises(ConvergenceError):
        circularize(m, fixed=np.arange(m.n_vertices), raise_on_failure=True)


def test_iteration_budget_exhausted_reports_non_convergence():
    m = noisy(primitives.torus(nu=12, nv=10), 0.05)
    res = circularize(m, max_iter=2)
    assert not res.converged and res.iterations == 2
    assert "budget" in res.message
    assert len(res.worst_faces) > 0 and res.residuals[res.worst_faces[0]] == res.residuals.max()


def test_fixed_vertices_stay_put_and_fixed_boundary():
    m = noisy(primitives.torus(R=3, r=1, nu=8, nv=8, u_range=(0, 2.0), v_range=(-1.0, 1.0)), 0.02)
    fixed = [0, 5, 17]
    res = circularize(m, fixed=fixed)
    assert res.converged, res.message
    np.testing.assert_array_equal(res.mesh.vertices[fixed], m.vertices[fixed])
    # a fixed boundary taken from a circular mesh, noise inside only: feasible (the clean mesh is a
    # solution), and the boundary stays bit-exact
    clean = primitives.torus(R=3, r=1, nu=8, nv=8, u_range=(0, 2.0), v_range=(-1.0, 1.0))
    b = clean.boundary_vertices
    v = noisy(clean, 0.02).vertices.copy()
    v[b] = clean.vertices[b]
    m = clean.with_vertices(v)
    res = circularize(m, boundary="fixed")
    assert res.converged, res.message
    np.testing.assert_array_equal(res.mesh.vertices[b], m.vertices[b])
    assert res.mesh.circularity_residuals().max() < 1e-10


def test_fixed_noisy_boundary_is_overdetermined_and_reported():
    """Circular nets are a hyperbolic system: two crossing boundary polylines determine the net
    up to one parameter per face, so four noisy fixed sides cannot in general be met."""
    m = noisy(primitives.torus(R=3, r=1, nu=6, nv=6, u_range=(0, 2.0), v_range=(-1.0, 1.0)), 0.03)
    res = circularize(m, boundary="fixed", max_iter=60)
    assert not res.converged and len(res.worst_faces) > 0
    b = m.boundary_vertices
    np.testing.assert_array_equal(res.mesh.vertices[b], m.vertices[b])


def test_sliding_boundary_moves_along_the_boundary_tangent():
    clean = primitives.torus(R=3, r=1, nu=8, nv=8, u_range=(0, 2.0), v_range=(-1.0, 1.0))
    b = clean.boundary_vertices
    v = noisy(clean, 0.02).vertices.copy()
    v[b] = clean.vertices[b]
    m = clean.with_vertices(v)
    res = circularize(m, boundary="sliding")
    assert res.converged, res.message
    g = m.grid
    P = m.vertices.reshape(g.rows + 1, g.cols + 1, 3)
    Q = res.mesh.vertices.reshape(g.rows + 1, g.cols + 1, 3)
    # an edge vertex of the first row moves parallel to the chord of its two row neighbours
    for j in range(1, g.cols):
        t = P[0, j + 1] - P[0, j - 1]
        d = Q[0, j] - P[0, j]
        assert np.linalg.norm(np.cross(d, t)) <= 1e-12 * np.linalg.norm(t)
    # corners do not move
    for c in [(0, 0), (0, -1), (-1, 0), (-1, -1)]:
        np.testing.assert_array_equal(Q[c], P[c])


def test_weights_hold_vertices():
    m = noisy(primitives.torus(R=3, r=1, nu=10, nv=8, u_range=(0, 2.5), v_range=(-1.5, 1.5)), 0.04)
    free = circularize(m)
    # every other vertex of every other row: no two share a face, so holding them is feasible
    g = m.grid
    ii, jj = np.meshgrid(np.arange(0, g.rows + 1, 2), np.arange(0, g.cols + 1, 2), indexing="ij")
    heavy = (ii * (g.cols + 1) + jj).reshape(-1)
    w = np.ones(m.n_vertices)
    w[heavy] = 1e4
    held = circularize(m, weights=w)
    assert held.converged, held.message
    assert held.displacements[heavy].max() < 0.05 * free.displacements[heavy].max()
    assert held.mesh.circularity_residuals().max() < 1e-10


def test_closeness_and_fairness_trade_off():
    m = catmull_clark(height_grid(lambda x, y: 0.4 * (x * x - y * y)))
    near = circularize(m, closeness=10.0, fairness=0.0, tangential=1.0)
    far = circularize(m, closeness=0.1, fairness=1.0)
    assert near.converged and far.converged
    assert near.displacements.mean() < far.displacements.mean()


def test_already_circular_mesh_is_returned_unchanged():
    m = primitives.torus(nu=10, nv=6)
    res = circularize(m)
    assert res.converged and res.iterations == 0
    np.testing.assert_array_equal(res.mesh.vertices, m.vertices)


def test_default_target_passes_validation_and_can_be_loosened():
    m = noisy(primitives.torus(nu=8, nv=6), 0.02)
    res = circularize(m, target=1e-4)
    assert res.converged and res.residuals.max() <= 1e-4
    with pytest.raises(NonCircularFaceError):
        # 1e-4 is not the library tolerance: validation still says which face fails
        res.mesh.validate(Tolerance(circularity=1e-14), circular=True)


@pytest.mark.parametrize("kw", [dict(mode="round"), dict(boundary="glued"), dict(closeness=-1.0),
                                dict(fairness=float("nan")), dict(max_iter=0), dict(fixed=[10 ** 6]),
                                dict(weights=np.ones(3)), dict(fixed=np.ones(5, dtype=bool))])
def test_bad_options_raise_input_errors(kw):
    from cyclidic_cad import CyclidicInputError
    m = primitives.torus(nu=6, nv=4)
    kw = dict(kw)
    mode = kw.pop("mode", "circular")
    with pytest.raises(CyclidicInputError):
        optimize(m, mode, **kw)


def test_closed_mesh_with_irregular_vertices():
    """A twice-subdivided cube: closed, with eight valence-3 vertices (umbrella fairness there)."""
    from .test_subdivision import _cube
    from cyclidic_cad.optimize import subdivide
    m = subdivide(_cube(), 2)
    assert sorted(set(m.valence.tolist())) == [3, 4]
    res = circularize(m)
    assert res.converged, res.message
    assert res.mesh.circularity_residuals().max() < 1e-10
    assert res.displacements.max() < 0.5 * m.edge_lengths().mean()
