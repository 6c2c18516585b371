"""Principal curvatures and directions against closed forms: torus (meridians and parallels),
the saddle z = xy, an ellipsoid away from (and at) its umbilics, a sphere (all umbilic) — sampled
as quad grids turned 20-45 degrees in their parameter domain and as triangle meshes."""
import numpy as np
import pytest

from cyclidic_cad import MeshError, Tolerance, primitives
from cyclidic_cad.analysis import edge_deviation, principal_curvatures

from .surfaces import (direction_error, ellipsoid, interior_mask, quad_grid, rotated_grid, saddle, torus,
                       triangles)

ANGLES = [np.radians(20), np.radians(30), np.radians(45)]


def _faces(kind, X, n):
    return quad_grid(X, n).faces if kind == "quad" else triangles(n, n)


def _oriented(c, exact):
    """Exact (k1, k2, d1, d2) expressed with the fit's normal (flip k and swap where opposite)."""
    k1, k2, d1, d2, nrm = exact
    same = np.einsum("ij,ij->i", c.normals, nrm) > 0
    return (np.where(same, k1, -k2), np.where(same, k2, -k1), np.where(same[:, None], d1, d2),
            np.where(same[:, None], d2, d1))


@pytest.mark.parametrize("kind", ["quad", "tri"])
@pytest.mark.parametrize("angle", ANGLES)
def test_torus_directions_are_parallels_and_meridians(kind, angle):
    errs = []
    for n in (16, 32):
        U, V = rotated_grid(n, angle, (1.0, 0.5), (0.8, 2.4))
        X, parallel, meridian = torus(U, V)
        c = principal_curvatures(X, _faces(kind, X, n))
        inner = interior_mask(n, n, 2)
        # |k| = 1/r along the meridian; the parallel's |cos v / (R + r cos v)| < 1/r is the other
        e1 = direction_error(c.d1, parallel)
        e2 = direction_error(c.d2, meridian)
        assert e1[inner].max() < 2.0 and e2[inner].max() < 2.0
        np.testing.assert_allclose(np.abs(c.k2[inner]), 1.0, atol=0.07 if n == 16 else 0.01)   # 18 / 9 deg steps
        errs.append((e1[inner].max(), e1.max()))
        assert not c.umbilic.any()
    # refinement: interior and boundary errors both shrink (at 45 degrees the interior is exact
    # to 1e-6 degrees by symmetry already)
    assert errs[1][0] < max(0.5 * errs[0][0], 1e-3)
    assert errs[1][1] < 0.7 * errs[0][1]


def test_torus_curvature_signs_follow_the_face_orientation():
    m = primitives.torus(R=3, r=1, nu=60, nv=30)
    c = principal_curvatures(m.vertices, m.faces)
    X = m.vertices
    rho = np.hypot(X[:, 0], X[:, 1])
    centre = np.stack([3.0 * X[:, 0] / rho, 3.0 * X[:, 1] / rho, 0 * rho], -1)  # tube centre
    outward = (X - centre) / np.linalg.norm(X - centre, axis=1, keepdims=True)
    side = np.sign(np.einsum("ij,ij->i", c.normals, outward))
    assert np.all(side == side[0])
    # meridian curvature 1/r towards the tube's centre: -side/r along the normal
    np.testing.assert_allclose(c.k2 if side[0] > 0 else c.k1, -side / 1.0, atol=0.03)   # 12 deg steps
    cosv = (rho - 3.0) / 1.0
    k_par = -side[0] * cosv / rho
    np.testing.assert_allclose(c.k1 if side[0] > 0 else c.k2, k_par, atol=0.01)


@pytest.mark.parametrize("kind", ["quad", "tri"])
@pytest.mark.parametrize("angle", ANGLES)
def test_saddle_directions(kind, angle):
    errs = []
    for n in (16, 32):
        U, V = rotated_grid(n, angle, (0.3, -0.2), (1.0, 1.0))
        X, exact = saddle(U, V)
        c = principal_curvatures(X, _faces(kind, X, n))
        k1, k2, d1, d2 = _oriented(c, exact)
        inner = interior_mask(n, n, 2)
        e = direction_error(c.d1, d1)
        assert e[inner].max() < 2.0
        assert np.abs(c.k1 - k1)[inner].max() < 0.02 * np.abs(k1).max()
        assert np.abs(c.k2 - k2)[inner].max() < 0.02 * np.abs(k1).max()
        errs.append((e[inner].max(), e.max()))
    assert errs[1][0] < 0.5 * errs[0][0] and errs[1][1] < 0.7 * errs[0][1]


@pytest.mark.parametrize("kind", ["quad", "tri"])
def test_ellipsoid_directions_away_from_umbilics(kind):
    errs = []
    for n in (16, 32):
        U, V = rotated_grid(n, np.radians(30), (0.9, 0.3), (0.5, 0.5))
        X, exact = ellipsoid(U, V)
        c = principal_curvatures(X, _faces(kind, X, n))
        k1, k2, d1, d2 = _oriented(c, exact)
        assert np.all((k1 - k2) > 0.1 * np.maximum(abs(k1), abs(k2)))   # really away from umbilics
        inner = interior_mask(n, n, 2)
        e = direction_error(c.d1, d1)
        assert e[inner].max() < 2.0
        assert not c.umbilic.any()
        errs.append(e[inner].max())
    assert errs[1] < 0.5 * errs[0]


def test_ellipsoid_umbilic_is_found_where_it_is():
    a, b, cc = 3.0, 2.0, 1.0
    umb = np.array([np.sqrt(a * a * (a * a - b * b) / (a * a - cc * cc)), 0.0,
                    np.sqrt(cc * cc * (b * b - cc * cc) / (a * a - cc * cc))])
    n = 33
    U, V = rotated_grid(n, 0.4, (0.0, np.arcsin(umb[2] / cc)), (0.4, 0.4))
    X, exact = ellipsoid(U, V, a, b, cc)
    c = principal_curvatures(X, triangles(n, n))
    k1, k2 = exact[0], exact[1]
    dist = np.linalg.norm(X - umb, axis=1)
    spacing = np.linalg.norm(X[1] - X[0])
    assert dist.min() < 1e-9 * spacing                 # the grid's centre vertex is the umbilic
    assert c.umbilic[np.argmin(dist)]
    # flagged vertices: within two grid steps of the umbilic, where the exact anisotropy is small
    assert 1 <= c.umbilic.sum() <= 25
    assert dist[c.umbilic].max() < 2.5 * spacing
    assert np.all((k1 - k2)[c.umbilic] < 0.1 * np.abs(k1[c.umbilic]))


@pytest.mark.parametrize("kind", ["quad", "tri"])
def test_sphere_is_all_umbilic(kind):
    n = 16
    U, V = rotated_grid(n, np.radians(25), (0.5, 0.2), (0.6, 0.6))
    X = 2.0 * np.stack([np.cos(U) * np.cos(V), np.sin(U) * np.cos(V), np.sin(V)], -1).reshape(-1, 3)
    c = principal_curvatures(X, _faces(kind, X, n))
    assert c.umbilic.all()
    np.testing.assert_allclose(np.abs(c.mean), 0.5, rtol=0.03)
    np.testing.assert_array_equal(c.umbilics, np.arange(len(X)))
    # the umbilic ratio is the tolerance's: a strict one refuses the discretisation error
    assert not principal_curvatures(X, _faces(kind, X, n), tol=Tolerance(umbilic=1e-6)).umbilic.all()


def test_mixed_polygons_as_lists():
    # a torus grid with every other quad cut into two triangles, faces as a ragged list
    m = primitives.torus(R=3, r=1, nu=40, nv=20)
    faces = []
    for i, f in enumerate(m.faces.tolist()):
        faces += [f[:3], [f[0], f[2], f[3]]] if i % 2 else [f]
    c = principal_curvatures(m.vertices, faces)
    X = m.vertices
    rho = np.hypot(X[:, 0], X[:, 1])
    parallel = np.stack([-X[:, 1] / rho, X[:, 0] / rho, 0 * rho], -1)
    assert direction_error(c.d1, parallel).max() < 1.0
    # a pentagon somewhere is fine too
    assert len(principal_curvatures([[0, 0, 0], [1, 0, 0], [1.3, 1, 0], [0.5, 1.6, 0], [-0.3, 1, 0]],
                                    [[0, 1, 2, 3, 4]]).k1) == 5


def test_smoothing_brings_noisy_directions_closer_to_the_truth():
    n = 32
    U, V = rotated_grid(n, np.radians(30), (1.0, 0.5), (0.8, 2.4))
    X, parallel, meridian = torus(U, V)
    L = np.linalg.norm(X[1] - X[0])
    Xn = X + 0.05 * L * np.random.default_rng(1).normal(size=X.shape)
    f = quad_grid(X, n).faces
    inner = interior_mask(n, n, 2)
    raw = np.median(direction_error(principal_curvatures(Xn, f).d1, parallel, meridian)[inner])
    for sym in (2, 4):
        sm = principal_curvatures(Xn, f, smooth=3, symmetry=sym)
        assert np.allclose(np.einsum("ij,ij->i", sm.d1, sm.normals), 0, atol=1e-12)
        assert np.allclose(np.linalg.norm(sm.d1, axis=1), 1)
        assert np.median(direction_error(sm.d1, parallel, meridian)[inner]) < 0.75 * raw


def test_edge_deviation_of_principal_and_turned_grids():
    # a torus grid along parallels/meridians: ~0; the same surface gridded 30 degrees turned: ~30
    m = primitives.torus(R=3, r=1, nu=24, nv=12, u_range=(0, 2.0), v_range=(-1.2, 1.2))
    c = principal_curvatures(m.vertices, m.faces)
    dev = np.degrees(edge_deviation(c, m.vertices, m.edges))
    inner = ~np.isin(m.edges, m.boundary_vertices).any(axis=1)
    assert dev[inner].max() < 0.5 and np.median(dev) < 0.5
    n = 24
    for turn in (20, 30):
        U, V = rotated_grid(n, np.radians(turn), (1.0, 0.0), (0.5, 1.5))   # equal-length steps: R*du ~ r*dv
        X, _, _ = torus(U, V)
        g = quad_grid(X, n)
        dev = np.degrees(edge_deviation(principal_curvatures(X, g.faces), X, g.edges))
        # the grid lines turn from the parameter lines by about `turn` (R and r differ locally,
        # so the metric skews it a little): the median is near it
        assert abs(np.median(dev) - turn) < 6


def test_bad_input_is_named():
    with pytest.raises(MeshError) as ei:
        principal_curvatures(np.zeros((3, 3)), [[0, 1, 5]])
    assert ei.value.face == 0
    with pytest.raises(MeshError) as ei:
        principal_curvatures(np.zeros((4, 3)), [[0, 1, 2], [2, 3]])
    assert ei.value.face == 1
    with pytest.raises(MeshError):
        principal_curvatures(np.zeros((3, 3)), [[0, 1, 2]], symmetry=3)
