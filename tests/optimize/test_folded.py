"""Bow-tie (self-crossing) quads are never a converged result; the corner-angle report is the
geometry's.

Truth for a bow-tie is independent of the detector (which uses turning signs in the best-fit
plane): the four corners of a circular face are on its circle, and a face is self-crossing
exactly when their angular positions around the circle's centre are not in cyclic order."""
import numpy as np
import pytest

from cyclidic_cad import QuadMesh, primitives
from cyclidic_cad.optimize import ConvergenceError, catmull_clark, circularize, planarize

from .helpers import height_grid, noisy


def twisted_strip(n=5, twist=2.5):
    """A coarse grid on a strongly twisted surface: row x turned by ``twist * x`` about the x axis."""
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    a = twist * x
    return QuadMesh.from_grid(np.stack([x, y * np.cos(a), y * np.sin(a)], -1))


def winding(q):
    """Turns that the walk corner 0 -> 1 -> 2 -> 3 -> 0 of the circular quad ``q (4, 3)`` makes
    around its circle, always stepping forward (counter-clockwise about the axis of the circle
    through corners 0, 1, 2): 1 in cyclic order, 3 in reversed cyclic order, 2 when it crosses
    itself."""
    a, b, c = q[0], q[1], q[2]
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    centre = a + (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2 * (n @ n))
    n /= np.linalg.norm(n)
    u = (a - centre) / np.linalg.norm(a - centre)
    v = np.cross(n, u)
    phi = np.array([np.arctan2((p - centre) @ v, (p - centre) @ u) for p in q])
    pos = np.diff(np.append(phi, phi[0])) % (2 * np.pi)
    return int(round(pos.sum() / (2 * np.pi)))


def test_circularized_twisted_grid_with_bow_ties_is_not_converged():
    m = twisted_strip()
    res = circularize(m)
    out = res.mesh
    # the constraints are met: every face is on its circle ...
    assert out.circularity_residuals().max() <= res.target
    # ... but some faces have their corners on the circle in crossing order
    truth = np.array([winding(q) not in (1, 3) for q in out.quads])
    assert truth.any()
    assert not res.converged
    np.testing.assert_array_equal(res.folded_faces, np.nonzero(truth)[0])
    assert f"{truth.sum()} faces are bow-ties" in res.message
    assert "faces " + ", ".join(str(i) for i in np.nonzero(truth)[0][:8]) in res.message
    assert "NOT converged" in res.message
    with pytest.raises(ConvergenceError) as ei:
        res.raise_if_failed()
    assert ei.value.face == res.folded_faces[0] and ei.value.result is res
    with pytest.raises(ConvergenceError):
        circularize(m, raise_on_failure=True)


def test_fixed_boundary_failure_names_the_bow_ties_too():
    res = circularize(twisted_strip(6, 3.5), boundary="fixed")
    assert not res.converged
    assert res.max_residual > res.target
    assert len(res.folded_faces) > 0
    assert f"{len(res.folded_faces)} faces are bow-ties" in res.message and "faces above circularity" in res.message
    with pytest.raises(ConvergenceError) as ei:
        res.raise_if_failed()
    assert ei.value.face == res.worst_faces[0]           # the worst residual comes first


def convex_planar(q):
    """Is the planar quad ``q (4, 3)`` convex?  Exactly when its two diagonals cross (segment
    intersection in the quad's plane), whatever the orientation."""
    g = q.mean(axis=0)
    _, _, vt = np.linalg.svd(q - g)
    p = (q - g) @ vt[:2].T
    cross = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
    d1, d2 = p[2] - p[0], p[3] - p[1]
    s1 = cross(d1, p[1] - p[0]) * cross(d1, p[3] - p[0])   # 1 and 3 on opposite sides of 0-2
    s2 = cross(d2, p[0] - p[1]) * cross(d2, p[2] - p[1])   # 0 and 2 on opposite sides of 1-3
    return s1 < 0 and s2 < 0


def test_planarized_wavy_mesh_with_folds_is_not_converged():
    # sliding freely over a wavy height field, planarity is reached by folding faces
    m = catmull_clark(height_grid(lambda x, y: 0.3 * np.sin(2 * x) * np.cos(1.5 * y) + 0.2 * x * y))
    assert all(convex_planar(q) for q in m.with_vertices(m.vertices * [1, 1, 0]).quads)
    res = planarize(m)
    assert res.mesh.planarity_residuals().max() <= res.target
    truth = np.array([not convex_planar(q) for q in res.mesh.quads])
    assert truth.any()
    assert not res.converged
    np.testing.assert_array_equal(res.folded_faces, np.nonzero(truth)[0])
    # held to the input points it planarizes without folding: no false alarm
    held = planarize(m, tangential=1.0)
    assert held.converged and len(held.folded_faces) == 0
    assert all(convex_planar(q) for q in held.mesh.quads)


def _corner_deviation(mesh):
    worst = 0.0
    for q in mesh.quads:
        for k in range(4):
            a, b = q[(k + 1) % 4] - q[k], q[k - 1] - q[k]
            ang = np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))
            worst = max(worst, abs(ang - 90.0))
    return worst


@pytest.mark.parametrize("make", [
    lambda: primitives.torus(R=3, r=1, nu=12, nv=10),
    lambda: primitives.torus(R=3, r=1, nu=10, nv=8, u_range=(0, 2.5), v_range=(-1.5, 1.5)),
    lambda: primitives.revolution(np.array([[1.0, 0], [1.3, 0.5], [1.2, 1.0], [0.8, 1.6]]), np.linspace(0, 2.0, 7)),
])
def test_no_false_alarm_on_circular_grids(make):
    m = make()
    res = circularize(noisy(m, 0.03))
    assert res.converged, res.message
    assert len(res.folded_faces) == 0 and "bow-tie" not in res.message
    assert res.max_corner_deviation_deg == pytest.approx(_corner_deviation(res.mesh), abs=1e-9)
    assert "max corner deviation" in res.message
    # the faces of a revolution grid are isosceles trapezoids: corners near 90 only where the
    # parallels hardly change radius; the torus grid's are within 15 degrees
    assert res.max_corner_deviation_deg < 30
