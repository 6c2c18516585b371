"""point_mesh_distance against brute force over all triangles, with an independent point-triangle
distance (projection onto the plane when inside, else the nearest of the three segments)."""
import numpy as np
import pytest

from cyclidic_cad.errors import MeshError
from cyclidic_cad.remesh.distance import closest_point_on_triangles, point_mesh_distance


def brute(points, V, T):
    """Independent truth: for every point and EVERY triangle, the plane projection if its
    barycentric coordinates are all >= 0, else the closest of the three edge segments."""
    A, B, C = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    n = np.cross(B - A, C - A)
    nn = (n * n).sum(1)
    out = []
    for p in points:
        q = p - ((p - A) * n).sum(1)[:, None] / nn[:, None] * n          # plane projection
        # barycentric signs by sub-triangle orientation
        s1 = (np.cross(B - A, q - A) * n).sum(1)
        s2 = (np.cross(C - B, q - B) * n).sum(1)
        s3 = (np.cross(A - C, q - C) * n).sum(1)
        inside = (s1 >= 0) & (s2 >= 0) & (s3 >= 0)
        best = np.where(inside, np.linalg.norm(p - q, axis=1), np.inf)
        for X, Y in ((A, B), (B, C), (C, A)):
            e = Y - X
            t = np.clip(((p - X) * e).sum(1) / (e * e).sum(1), 0, 1)
            best = np.minimum(best, np.linalg.norm(p - (X + t[:, None] * e), axis=1))
        out.append(best.min())
    return np.array(out)


def wavy_mesh(n=30, seed=0):
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(0, 3, n), np.linspace(0, 2, n), indexing="ij")
    x = x + rng.uniform(-0.02, 0.02, x.shape)
    V = np.stack([x.ravel(), y.ravel(), (0.3 * np.sin(2 * x) * np.cos(3 * y)).ravel()], 1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return V, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def test_random_points_match_brute_force():
    V, T = wavy_mesh()
    rng = np.random.default_rng(1)
    P = rng.uniform([-0.5, -0.5, -1.0], [3.5, 2.5, 1.0], (400, 3))         # inside, above, beside the sheet
    d, q, t = point_mesh_distance(P, V, T)
    np.testing.assert_allclose(d, brute(P, V, T), rtol=1e-9, atol=1e-12)
    # the closest point is on the reported triangle, at the reported distance
    np.testing.assert_allclose(np.linalg.norm(P - q, axis=1), d, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(brute_single(P, V, T[t]), d, rtol=1e-9, atol=1e-12)


def brute_single(P, V, T):
    return np.array([brute(p[None], V, t[None])[0] for p, t in zip(P, T)])


def test_far_points_and_mixed_triangle_sizes():
    """One huge triangle among small ones (radius classes) and points far from everything."""
    V, T = wavy_mesh(12)
    big = np.array([[-20.0, -20, 5], [20, -20, 5], [0, 30, 5]])
    V2 = np.concatenate([V, big])
    T2 = np.concatenate([T, [[len(V), len(V) + 1, len(V) + 2]]])
    rng = np.random.default_rng(2)
    P = np.concatenate([rng.uniform(-5, 5, (150, 3)), rng.uniform(-40, 40, (50, 3))])
    d, q, t = point_mesh_distance(P, V2, T2, k=2)
    np.testing.assert_allclose(d, brute(P, V2, T2), rtol=1e-9, atol=1e-12)


def test_vertex_and_edge_regions():
    """Closest features that are a vertex or an edge: points pushed out from the corners and
    sides of an open patch, and above a convex ridge."""
    V = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 1.0]])
    T = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])             # a pyramid roof
    P = np.array([[-1.0, -1.0, -0.5],       # beyond corner 0: vertex 0
                  [1.0, -2.0, -0.3],        # beyond side 0-1: that edge, at (1, 0, 0)
                  [1.0, 1.0, 3.0],          # above the apex: vertex 4
                  [1.7, 1.0, 1.5]])         # above the ridge 1-4 / 2-4 region ... checked against brute force
    d, q, t = point_mesh_distance(P, V, T)
    np.testing.assert_allclose(q[0], V[0], atol=1e-12)
    np.testing.assert_allclose(d[0], np.linalg.norm(P[0] - V[0]))
    np.testing.assert_allclose(q[1], [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(q[2], V[4], atol=1e-12)
    np.testing.assert_allclose(d, brute(P, V, T), rtol=1e-12)
    # every Voronoi region of one triangle, against brute force, on a fine set of points around it
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0.2, 0.1]), np.array([0.3, 1.0, -0.2])
    g = np.linspace(-1, 2, 9)
    X = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    q = closest_point_on_triangles(X, a, b, c)
    np.testing.assert_allclose(np.linalg.norm(X - q, axis=1), brute(X, np.array([a, b, c]), np.array([[0, 1, 2]])),
                               rtol=1e-12, atol=1e-12)


def test_degenerate_triangle_is_a_segment():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    d, q, _ = point_mesh_distance([[1.5, 1.0, 0.0], [3.0, 0.0, 0.0]], V, [[0, 1, 2]])
    np.testing.assert_allclose(d, [1.0, 1.0])
    np.testing.assert_allclose(q, [[1.5, 0, 0], [2, 0, 0]], atol=1e-12)


def test_bad_input_names_the_triangle():
    V, T = wavy_mesh(4)
    with pytest.raises(MeshError) as e:
        point_mesh_distance([[0, 0, 0]], V, np.concatenate([T, [[0, 1, 99]]]))
    assert e.value.face == len(T)
    with pytest.raises(MeshError):
        point_mesh_distance([[np.nan, 0, 0]], V, T)
