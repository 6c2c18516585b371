"""Single cyclide patches from random circular quads and random frames (hypothesis)."""
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from cyclidic_cad.patches import PatchSet, cyclide_control_nets, subdivide

from .geometry import circle_fit_residual, random_rotation

SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


def random_quad_and_frame(seed, min_gap=0.3, uniform_frame=False):
    """Four points in cyclic order on a random circle in a random plane, and a random
    orthonormal frame at v0 (any frame is admissible: 3 degrees of freedom)."""
    rng = np.random.default_rng(seed)
    R = random_rotation(rng)
    radius = rng.uniform(0.5, 5.0)
    centre = rng.normal(size=3) * 3
    gaps = rng.uniform(min_gap, 1.0, size=4)
    ang = np.cumsum(gaps / gaps.sum() * 2 * np.pi)
    pts = centre + radius * (np.stack([np.cos(ang), np.sin(ang), np.zeros(4)], axis=1) @ R.T)
    if uniform_frame:
        F = random_rotation(rng)
        return pts, F[:, 0], F[:, 1], radius
    # a random frame whose tangents lean towards their arcs' far ends (arcs under 180 degrees)
    e01 = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
    e03 = (pts[3] - pts[0]) / np.linalg.norm(pts[3] - pts[0])
    t1 = e01 + 0.9 * rng.normal(size=3)
    t1 /= np.linalg.norm(t1)
    t2 = e03 + 0.9 * rng.normal(size=3)
    t2 -= np.dot(t2, t1) * t1
    t2 /= np.linalg.norm(t2)
    return pts, t1, t2, radius


def build(seed, uniform_frame=False):
    q, t1, t2, radius = random_quad_and_frame(seed, uniform_frame=uniform_frame)
    Q, e, f = cyclide_control_nets(q[None], t1[None], t2[None])
    ps = PatchSet(Q, e, f)
    return q, t1, t2, ps


def usable(ps, t1, t2, q):
    """Arcs under 180 degrees and a regular patch: the cases a single Bézier patch covers."""
    return (not ps.singular[0] and np.dot(t1, q[1] - q[0]) > 0.05 * np.linalg.norm(q[1] - q[0])
            and np.dot(t2, q[3] - q[0]) > 0.05 * np.linalg.norm(q[3] - q[0])
            and np.all(ps.spans[0] >= 1))


T = np.linspace(0.0, 1.0, 7)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(SEEDS)
def test_corners_and_boundary_arcs(seed):
    q, t1, t2, ps = build(seed)
    assume(usable(ps, t1, t2, q))
    D = np.linalg.norm(q[2] - q[0])
    P = ps.evaluate(T, T)[0]
    assert np.abs(P[[0, -1, -1, 0], [0, 0, -1, -1]] - q).max() < 1e-9 * D
    # boundary v = 0 is the circle through v0, v1 tangent to t1 (independent construction)
    chord = q[1] - q[0]
    nrm = chord - np.dot(chord, t1) * t1
    if np.linalg.norm(nrm) > 1e-9 * D:
        nrm /= np.linalg.norm(nrm)
        rad = np.dot(chord, chord) / (2 * np.dot(chord, nrm))
        c = q[0] + rad * nrm
        axis = np.cross(t1, nrm)
        d = P[:, 0] - c
        assert np.abs(np.linalg.norm(d, axis=1) - abs(rad)).max() < 1e-9 * D
        assert np.abs(d @ axis).max() < 1e-9 * D
    # the patch leaves v0 along t1 and t2
    _, Pu, Pv = ps.evaluate([0.0], [0.0], derivatives=1)
    assert np.linalg.norm(np.cross(Pu[0, 0, 0], t1)) < 1e-9 * np.linalg.norm(Pu[0, 0, 0])
    assert np.linalg.norm(np.cross(Pv[0, 0, 0], t2)) < 1e-9 * np.linalg.norm(Pv[0, 0, 0])
    assert np.dot(Pu[0, 0, 0], t1) > 0 and np.dot(Pv[0, 0, 0], t2) > 0


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(SEEDS)
def test_iso_lines_are_circles_and_curvature_lines(seed):
    q, t1, t2, ps = build(seed)
    assume(usable(ps, t1, t2, q))
    t = np.linspace(0.05, 0.95, 9)
    P, Pu, Pv, Puu, Puv, Pvv = ps.evaluate(t, t, derivatives=2)
    P, Pu, Pv, Puu, Puv, Pvv = (a[0] for a in (P, Pu, Pv, Puu, Puv, Pvv))
    for k in range(len(t)):
        assert circle_fit_residual(P[k, :]) < 1e-9
        assert circle_fit_residual(P[:, k]) < 1e-9
    E = np.sum(Pu * Pu, -1)
    F = np.sum(Pu * Pv, -1)
    G = np.sum(Pv * Pv, -1)
    n = np.cross(Pu, Pv)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    L, M, N = np.sum(Puu * n, -1), np.sum(Puv * n, -1), np.sum(Pvv * n, -1)
    kappa = np.maximum(np.abs(L / E), np.abs(N / G)).max()
    assert np.abs(F / np.sqrt(E * G)).max() < 1e-9
    assert np.abs(M / np.sqrt(E * G)).max() < 1e-9 * max(kappa, 1e-300) * 10
    # Dupin: the principal curvature belonging to a curvature line is constant along it
    k_u = L / E  # along u-lines (fixed s = column)
    k_v = N / G
    scale = np.abs(np.concatenate([k_u.ravel(), k_v.ravel()])).max()
    assert np.abs(k_u - k_u[:1, :]).max() < 1e-8 * scale
    assert np.abs(k_v - k_v[:, :1]).max() < 1e-8 * scale


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(SEEDS)
def test_control_net_invariants(seed):
    q, t1, t2, ps = build(seed)
    assume(usable(ps, t1, t2, q))
    w = ps.weights[0]
    P = ps.points[0]
    d = lambda a, b: np.linalg.norm(q[a] - q[b])  # noqa: E731
    # corner invariant: w00 w22 / (w20 w02) = (d13 / d02)^2
    assert w[0, 0] * w[2, 2] / (w[2, 0] * w[0, 2]) == pytest.approx((d(1, 3) / d(0, 2)) ** 2, rel=1e-10)
    # P11 lies on all four corner tangent planes and is equidistant from the corners
    _, Pu, Pv = ps.evaluate([0, 1], [0, 1], derivatives=1)
    D = d(0, 2)
    if np.all(np.isfinite(P[1, 1])):
        for (a, b), v in zip(((0, 0), (1, 0), (1, 1), (0, 1)), q):
            n = np.cross(Pu[0, a, b], Pv[0, a, b])
            n /= np.linalg.norm(n)
            assert abs(np.dot(P[1, 1] - v, n)) < 1e-9 * max(D, np.linalg.norm(P[1, 1] - v))
        r = np.linalg.norm(P[1, 1] - q, axis=1)
        assert np.ptp(r) < 1e-9 * r.max()
    # boundary middle points are equidistant from their arc's ends
    for (i, j), (a, b) in (((1, 0), (0, 1)), ((0, 1), (0, 3)), ((2, 1), (1, 2)), ((1, 2), (3, 2))):
        assert abs(np.linalg.norm(P[i, j] - q[a]) - np.linalg.norm(P[i, j] - q[b])) < 1e-9 * D


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(SEEDS)
def test_split_representation_is_the_same_surface(seed):
    q, t1, t2, ps = build(seed, uniform_frame=True)
    assume(not ps.singular[0] and ps.spans[0, 0] > 0)
    nurbs = ps.nurbs(0)
    assert np.all(nurbs.weights > 0)
    u = np.linspace(0, 1, 11)
    uu, vv = np.meshgrid(u, u, indexing="ij")
    A = nurbs.point_at(uu.ravel(), vv.ravel())
    B = ps.evaluate(u, u)[0].reshape(-1, 3)
    assert np.abs(A - B).max() < 1e-9 * np.linalg.norm(q[2] - q[0])


def test_knot_insertion_matrix_reproduces_the_patch():
    q, t1, t2, ps = build(7)
    H = subdivide(ps.homogeneous[0], 2, 3)
    assert H.shape == (5, 7, 4)
    # first span in u, second in v: sub-Bézier on [0, 1/2] x [1/3, 2/3]
    from cyclidic_cad.patches import evaluate_homogeneous
    sub = H[0:3, 2:5]
    X = evaluate_homogeneous(sub, [0.5], [0.5])[0, 0]
    Y = evaluate_homogeneous(ps.homogeneous[0], [0.25], [0.5])[0, 0]
    assert np.allclose(X[:3] / X[3], Y[:3] / Y[3], atol=1e-12)
