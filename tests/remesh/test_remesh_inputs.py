"""Principal remeshing from the inputs designers have: meshes sampled off the curvature lines
(quad grids rotated 30-40 deg in the parameter plane, triangle meshes) and B-spline faces,
including one read back from a STEP file.  Truth: closed-form surfaces (torus distance, the
torus's own principal directions) and the B-spline's own evaluation."""
import numpy as np
import pytest

from cyclidic_cad.remesh import BSplineSurface, remesh

from . import fit_cases as C


def _torus_truth(r, torus):
    """Worst distance of the net's patch samples from the torus and worst angle between the
    principal mesh's chords and the torus's own principal directions (radians)."""
    g = np.linspace(0, 1, 5)
    P = r.net.patches.evaluate(g, g).reshape(-1, 3)
    dist = torus.distance(P).max()
    pm = r.principal
    e = pm.mesh.edges
    V = pm.mesh.vertices
    chord = C.unit(V[e[:, 1]] - V[e[:, 0]])
    par, mer = torus.principal(0.5 * (V[e[:, 1]] + V[e[:, 0]]))
    c = np.maximum(np.abs(np.einsum("ki,ki->k", chord, par)), np.abs(np.einsum("ki,ki->k", chord, mer)))
    return dist, np.degrees(np.arccos(np.minimum(c, 1)))


@pytest.mark.parametrize("quads,angle", [(True, 30.0), (False, 40.0)])
def test_torus_mesh_off_its_curvature_lines(quads, angle):
    torus = C.Torus()
    m = C.grid_mesh(torus, (0.5, 0.4), 0.6, 41, angle_deg=angle, quads=quads)
    r = remesh(m, target=m.mean_edge_length / 2)
    rep = r.report()
    size = r.deviation.scale
    assert rep["singular_patches"] == 0
    assert rep["max_corner_error_deg_before_circularize"] < 1.0
    assert r.deviation.max_relative <= 0.005           # against the input mesh
    dist, ang = _torus_truth(r, torus)
    assert dist <= 0.005 * size                        # against the torus itself
    # along the torus's own curvature lines, as well as the fitted surface's second derivatives
    # allow (measured: p95 0.6 deg from quads, 1.2 deg from triangles; worst within a few edges of
    # the mesh's boundary, where the fit is first order)
    assert np.quantile(ang, 0.95) < (1.0 if quads else 1.5) and ang.max() < 5.0


def test_scattered_triangle_mesh_of_a_torus():
    torus = C.Torus()
    m = C.scattered_mesh(torus, (0.5, 0.4), 0.6, 1500, seed=3)
    r = remesh(m, target=m.mean_edge_length / 2)
    assert r.report()["singular_patches"] == 0
    assert r.principal.max_corner_error_deg < 1.0
    dist, ang = _torus_truth(r, torus)
    assert dist <= 0.005 * r.deviation.scale
    assert np.quantile(ang, 0.95) < 3.5 and ang.max() < 6.0     # scattered, jittered triangles: measured 3.0 / 4.7


def _enneper_bspline(n=20, alpha=np.radians(25)):
    from scipy.interpolate import make_interp_spline

    def f(u, v):
        a = np.cos(alpha) * u - np.sin(alpha) * v
        b = np.sin(alpha) * u + np.cos(alpha) * v
        return np.stack([a - a ** 3 / 3 + a * b ** 2, b - b ** 3 / 3 + b * a ** 2, a ** 2 - b ** 2], -1)
    u = np.linspace(-0.7, 0.7, n)
    U, V = np.meshgrid(u, u, indexing="ij")
    P = f(U.ravel(), V.ravel()).reshape(n, n, 3)
    su = make_interp_spline(u, P, k=3, axis=0)
    sv = make_interp_spline(u, su.c, k=3, axis=1)
    return BSplineSurface(sv.c, su.t, sv.t, 3, 3, name="enneper B-spline")


@pytest.mark.parametrize("method", ["trace", "field"])
def test_bspline_face_converges_quadratically(method):
    s = _enneper_bspline()
    d1 = remesh(s, target=0.06, method=method)
    d2 = remesh(s, target=0.03, method=method)
    for r in (d1, d2):
        assert r.report()["singular_patches"] == 0
        assert r.deviation.max_relative <= 0.005
    # corners before circularizing: the chords' turn, kappa_g h / 2 -- linear in h (the cross
    # field's lattice does not even out its spacing: the 2 deg); the cross field's
    # lattice meets the outline anew at each density, so its largest deviation converges a
    # little less cleanly (measured order 1.81; its mean, below, as the traced lines')
    assert d2.principal.max_corner_error_deg < (1.0 if method == "trace" else 2.0)
    assert np.log2(d1.deviation.max / d2.deviation.max) >= (1.9 if method == "trace" else 1.75)
    assert np.log2(d1.deviation.mean / d2.deviation.mean) >= 1.9


def test_bspline_face_from_a_step_file(tmp_path):
    pytest.importorskip("OCP")
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.Geom import Geom_BSplineSurface
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_Array2OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal

    from cyclidic_cad.occ import Group, Model, export_step
    from cyclidic_cad.occ.surfaces import read_surface
    s = _enneper_bspline(12)
    nu, nv = s.poles.shape[:2]
    poles = TColgp_Array2OfPnt(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            poles.SetValue(i + 1, j + 1, gp_Pnt(*[float(x) for x in s.poles[i, j]]))

    def knots(t):
        k, m = np.unique(t, return_counts=True)
        K, M = TColStd_Array1OfReal(1, len(k)), TColStd_Array1OfInteger(1, len(k))
        for i, (a, b) in enumerate(zip(k, m)):
            K.SetValue(i + 1, float(a))
            M.SetValue(i + 1, int(b))
        return K, M
    (uk, um), (vk, vm) = knots(s.u_knots), knots(s.v_knots)
    face = BRepBuilderAPI_MakeFace(Geom_BSplineSurface(poles, uk, vk, um, vm, 3, 3), 1e-9).Face()
    path = str(tmp_path / "enneper.step")
    export_step(path, Model("enneper", [Group("surface", [face], names=["roof"])]), unit="m")
    back = read_surface(path, face=0, unit="m")
    rng = np.random.default_rng(0)
    u, v = rng.uniform(-0.7, 0.7, (2, 20))
    assert np.abs(back.points(u, v) - s.points(u, v)).max() < 1e-12   # the face came back exactly
    r = remesh(back, target=0.08)
    assert r.report()["singular_patches"] == 0 and r.deviation.max_relative <= 0.005
