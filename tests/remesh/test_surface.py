"""Surfaces: B-spline basis and rational derivatives against independent evaluations."""
import numpy as np
import pytest
from scipy.interpolate import BSpline

from cyclidic_cad import CyclidicNet, primitives
from cyclidic_cad.remesh import BSplineSurface, FunctionSurface, SurfaceError
from cyclidic_cad.remesh.surface import basis_functions, points_in_polygon


@pytest.mark.parametrize("p", [1, 2, 3, 5])
def test_basis_functions_equal_scipy(p):
    rng = np.random.default_rng(p)
    t = np.sort(np.r_[[0.0] * (p + 1), rng.uniform(0, 1, 6), 0.5, 0.5, [1.0] * (p + 1)])
    n = len(t) - p - 1
    x = rng.uniform(0, 1, 100)
    span, N = basis_functions(t, p, x, 2)
    for d in range(3):
        full = BSpline(t, np.eye(n), p)(x, d)
        got = np.zeros_like(full)
        for a in range(p + 1):
            got[np.arange(len(x)), span - p + a] += N[:, d, a]
        assert np.allclose(got, full, atol=1e-9 * max(1.0, np.abs(full).max()))


def test_rational_bspline_equals_the_cyclide_patch():
    """A cyclide patch's NURBS (rational biquadratic) evaluated as a BSplineSurface equals the
    PatchSet's own homogeneous Bernstein evaluation, derivatives included."""
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.2), v_range=(0.2, 1.5)))
    ps = net.patches
    s = BSplineSurface.from_nurbs(ps.nurbs(7))
    rng = np.random.default_rng(0)
    t, q = rng.uniform(0, 1, 20), rng.uniform(0, 1, 20)
    d = s.derivatives(t, q)
    for i in range(20):
        ref = ps.evaluate([t[i]], [q[i]], faces=[7], derivatives=2)
        for k in range(6):
            assert np.allclose(d[i, k], ref[k][0, 0, 0], atol=1e-12)
    # and the points lie on the torus
    P = d[:, 0]
    assert np.abs(np.hypot(np.hypot(P[:, 0], P[:, 1]) - 3, P[:, 2]) - 1).max() < 1e-12


def test_function_surface_differences_match_exact_derivatives():
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.2), v_range=(0.2, 1.5)))
    s = BSplineSurface.from_nurbs(net.patches.nurbs(3))
    f = FunctionSurface(lambda u, v: s.points(u, v), s.domain)
    rng = np.random.default_rng(1)
    t, q = rng.uniform(0.05, 0.95, 30), rng.uniform(0.05, 0.95, 30)
    err = np.abs(f.derivatives(t, q) - s.derivatives(t, q)).max(axis=(0, 2))
    assert err[:3].max() < 1e-9 and err[3:].max() < 1e-6


def test_outline_and_validation():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert points_in_polygon([[0.5, 0.5], [1.5, 0.5]], sq).tolist() == [True, False]
    s = FunctionSurface(lambda u, v: np.stack([u, v, 0 * u], -1), ((0, 2), (0, 2)), outline=sq)
    assert s.inside(np.array([0.5, 1.5]), np.array([0.5, 0.5])).tolist() == [True, False]
    assert abs(s.area() - 1.0) < 0.02
    with pytest.raises(SurfaceError, match="knot vectors"):
        BSplineSurface(np.zeros((3, 3, 3)), [0, 0, 1, 1], [0, 0, 1, 1], 2, 2)
    with pytest.raises(SurfaceError, match="weights must be positive"):
        BSplineSurface(np.zeros((3, 3, 3)), [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], 2, 2, weights=-np.ones((3, 3)))
