"""Catmull–Clark: counts, structure, exact known positions, and subdivide-then-circularize."""
import numpy as np

from cyclidic_cad import QuadMesh, primitives
from cyclidic_cad.optimize import catmull_clark, refine_and_optimize, subdivide

from .helpers import height_grid


def _cube():
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    out = []
    for f in faces:   # orient outwards
        q = v[f]
        n = np.cross(q[1] - q[0], q[2] - q[0])
        out.append(f if n @ q.mean(0) > 0 else f[::-1])
    return QuadMesh(v, out)


def test_cube_first_step_matches_the_catmull_clark_rules():
    c = _cube()
    s = catmull_clark(c)
    assert (s.n_vertices, s.n_faces, s.n_edges) == (8 + 12 + 6, 24, 48)
    assert s.is_closed
    # corners (valence 3): (F + 2R + 0 P) / 3 with F = (1/3,1/3,1/3), R = (2/3,2/3,2/3) -> 5/9
    np.testing.assert_allclose(np.abs(s.vertices[:8]), 5.0 / 9.0, rtol=0, atol=1e-15)
    # edge points: mean of the two ends and two face centres, e.g. (1, 1, 0) -> (3/4, 3/4, 0)
    ep = np.sort(np.abs(s.vertices[8:20]), axis=1)
    np.testing.assert_allclose(ep, np.tile([0.0, 0.75, 0.75], (12, 1)), atol=1e-15)
    np.testing.assert_allclose(np.sort(np.abs(s.vertices[20:]), axis=1), np.tile([0, 0, 1.0], (6, 1)), atol=1e-15)


def test_orientation_is_kept():
    c = _cube()
    s = catmull_clark(c)
    q = s.quads
    n = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    assert np.all(np.einsum("ij,ij->i", n, q.mean(1)) > 0)


def test_plane_stays_in_its_plane_and_grid_structure():
    m = height_grid(lambda x, y: 0.2 * x - 0.5 * y + 1.0, n=4)
    s = subdivide(m, 2)
    assert s.grid is not None and (s.grid.rows, s.grid.cols) == (12, 12)
    np.testing.assert_allclose(s.vertices[:, 2], 0.2 * s.vertices[:, 0] - 0.5 * s.vertices[:, 1] + 1.0, atol=1e-14)
    assert s.planarity_residuals().max() < 1e-13
    # boundary corners do not move; the boundary stays on the square
    assert np.allclose(np.abs(s.vertices[s.boundary_vertices][:, :2]).max(axis=1), 1.0)
    for c in ([-1, -1], [1, -1], [1, 1], [-1, 1]):
        assert np.any(np.all(np.isclose(s.vertices[:, :2], c), axis=1))


def test_grid_and_general_paths_agree():
    m = primitives.torus(nu=6, nv=5, u_range=(0, 2.0), v_range=(0, 2 * np.pi))
    s = catmull_clark(m)
    t = catmull_clark(QuadMesh(m.vertices, m.faces))        # no grid info
    assert s.grid is not None and t.grid is None
    a = np.unique(np.round(s.vertices, 12), axis=0)
    b = np.unique(np.round(t.vertices, 12), axis=0)
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert s.n_faces == t.n_faces == 4 * m.n_faces


def test_refine_and_circularize_gives_a_hierarchy_of_circular_meshes():
    coarse = height_grid(lambda x, y: 1.0 - 0.3 * (x * x + y * y), n=4)
    results = refine_and_optimize(coarse, levels=2)
    assert [r.mesh.n_faces for r in results] == [9, 36, 144]
    for r in results:
        assert r.converged, r.message
        assert r.mesh.circularity_residuals().max() < 1e-10
