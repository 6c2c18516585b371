"""Planar and conical modes, checked against independent truth: coplanarity of each quad by
the determinant of its corners, and the angle sums w1 + w3 = w2 + w4 computed here from the
faces' own corners (seed 001_* Prop. 3)."""
import numpy as np
import pytest

from cyclidic_cad import primitives
from cyclidic_cad.optimize import catmull_clark, conical_residuals, conicalize, optimize, planarize

from .helpers import corner_angles, height_grid, noisy


def _coplanarity(q):
    """``(m,)`` |det[b-a, c-a, d-a]| / (mean edge)^3: zero iff the quad is planar."""
    a, b, c, d = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    det = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    e = np.linalg.norm(q - np.roll(q, 1, axis=1), axis=2).mean(axis=1)
    return np.abs(det) / e ** 3


WAVY = lambda x, y: 0.3 * np.sin(2 * x) * np.cos(1.5 * y) + 0.2 * x * y  # noqa: E731


@pytest.mark.parametrize("make,options", [
    (lambda: noisy(primitives.torus(nu=12, nv=8), 0.05), {}),
    # held to the input points: sliding over the wavy surface (the default tangential=0.1) folds
    # six faces into bow-ties and darts, which is reported (tests/optimize/test_folded.py)
    (lambda: catmull_clark(height_grid(WAVY)), dict(tangential=1.0)),
])
def test_planarize(make, options):
    m = make()
    assert _coplanarity(m.quads).max() > 1e-3
    res = planarize(m, **options)
    assert res.converged, res.message
    assert _coplanarity(res.mesh.quads).max() < 1e-10
    assert res.mesh.planarity_residuals().max() < 1e-10
    np.testing.assert_allclose(res.residuals, res.mesh.planarity_residuals())
    assert np.all(np.isnan(res.vertex_residuals))


def test_planarize_moves_less_than_circularize():
    """Planarity is one condition per face, circularity two: the planar result is closer."""
    m = catmull_clark(height_grid(WAVY))
    p, c = planarize(m, tangential=1.0), optimize(m, "circular", tangential=1.0)
    assert p.converged and c.converged
    assert p.displacements.mean() < c.displacements.mean()


@pytest.mark.parametrize("make", [
    lambda: noisy(primitives.revolution(np.array([[1.0, 0], [1.4, 0.4], [1.3, 0.9], [0.9, 1.3], [0.7, 1.8]]),
                                        np.linspace(0, 2.5, 8)), 0.03),
    lambda: catmull_clark(height_grid(lambda x, y: 1.0 - 0.3 * (x * x + y * y) + 0.1 * x * y * y)),
    lambda: noisy(primitives.torus(nu=12, nv=8), 0.03),
])
def test_conicalize_satisfies_the_angle_condition_at_every_interior_vertex(make):
    m = make()
    before = corner_angles(m)
    assert max(abs(v) for v in before.values()) > 1e-3
    res = conicalize(m)
    assert res.converged, res.message
    after = corner_angles(res.mesh)
    assert set(after) == set(before) and len(after) > 0
    assert max(abs(v) for v in after.values()) < 1e-10
    assert _coplanarity(res.mesh.quads).max() < 1e-10          # conical meshes are PQ meshes
    # the reported vertex residuals are the same condition
    vr = res.vertex_residuals
    ids = np.array(sorted(after))
    np.testing.assert_allclose(vr[ids], [abs(after[i]) for i in ids], atol=1e-12)
    assert np.all(np.isnan(np.delete(vr, ids)))
    np.testing.assert_allclose(conical_residuals(res.mesh)[ids], vr[ids], atol=1e-12)


def test_surfaces_of_revolution_are_already_conical():
    """Mirror symmetry in the meridian plane gives w1 = w4, w2 = w3 at every vertex."""
    m = primitives.revolution(np.array([[1.0, 0], [1.4, 0.4], [1.3, 0.9], [0.9, 1.3]]), np.linspace(0, 2.5, 8))
    assert max(abs(v) for v in corner_angles(m).values()) < 1e-12
    res = conicalize(m)
    assert res.converged and res.iterations == 0


def test_conical_non_convergence_names_vertices():
    m = catmull_clark(height_grid(WAVY, n=4))
    res = conicalize(m, fixed=np.arange(m.n_vertices))
    assert not res.converged
    assert len(res.worst_faces) > 0 or len(res.worst_vertices) > 0
    if len(res.worst_vertices):
        assert f"vertex {res.worst_vertices[0]}" in res.message
