"""PolygonMesh: triangulation, boundary loops, topology checks and errors naming the culprit."""
import numpy as np
import pytest

from cyclidic_cad.errors import DegenerateEdgeError, MeshError
from cyclidic_cad.mesh import QuadMesh
from cyclidic_cad.remesh.polymesh import PolygonMesh


def grid(n, m, z=None):
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(m + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size) if z is None else z(x.ravel(), y.ravel())], 1)
    idx = np.arange((n + 1) * (m + 1)).reshape(n + 1, m + 1)
    F = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    return V, F


def shoelace(P):
    x, y = P[:, 0], P[:, 1]
    return 0.5 * (x * np.roll(y, -1) - np.roll(x, -1) * y).sum()


def test_quads_split_along_the_shorter_diagonal():
    # corner 1 and 3 close together: the diagonal 1-3 is the short one
    V = np.array([[0, 0, 0], [2, 0.9, 0], [4, 0, 0], [2, 1.1, 0]], float)
    m = PolygonMesh(V, [[0, 1, 2, 3]])
    T = m.triangles()
    diag = {frozenset(e) for t in T for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))
            if frozenset(e) not in ({0, 1}, {1, 2}, {2, 3}, {3, 0})}
    assert diag == {frozenset((1, 3))}
    V2 = V[[1, 2, 3, 0]]                  # same quad, renumbered: now the short diagonal is 0-2
    T2 = PolygonMesh(V2, [[0, 1, 2, 3]]).triangles()
    assert all({0, 2} <= set(t) for t in T2.tolist())


def test_polygons_fan_keeps_area_and_orientation():
    ang = np.linspace(0, 2 * np.pi, 7, endpoint=False)
    P = np.stack([np.cos(ang), 1.5 * np.sin(ang), np.zeros(7)], 1)      # a convex hexagon, CCW
    m = PolygonMesh(np.concatenate([P, [[3, 0, 0]]]), [list(range(6)), [0, 7, 1]])
    T, owner = m.triangles(return_faces=True)
    assert owner.tolist() == [0, 0, 0, 0, 1]
    V = m.vertices
    n = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    assert np.all(n[:4, 2] > 0)                                          # kept CCW
    assert m.face_areas[0] == pytest.approx(shoelace(P[:6]))
    assert 0.5 * np.linalg.norm(n[:4], axis=1).sum() == pytest.approx(shoelace(P[:6]))


def test_area_box_scale_and_quadmesh():
    V, F = grid(3, 2)
    m = PolygonMesh(V, F)
    assert m.area == pytest.approx(6.0)
    np.testing.assert_allclose(m.bounding_box, [[0, 0, 0], [3, 2, 0]])
    assert m.scale == pytest.approx(np.sqrt(13))
    q = m.to_quadmesh()
    assert isinstance(q, QuadMesh) and q.n_faces == 6
    assert PolygonMesh.from_quadmesh(q).n_faces == 6
    mixed = PolygonMesh(V, F.tolist()[:-1] + [[7, 10, 11], [7, 11, 8]])
    assert mixed.n_faces == 7 and mixed.face_sizes.tolist() == [4] * 5 + [3, 3]
    assert mixed.area == pytest.approx(6.0) and mixed.is_disk
    tri = PolygonMesh(V, [[0, 3, 4], [0, 4, 1]])
    with pytest.raises(MeshError) as e:
        tri.to_quadmesh()
    assert e.value.face == 0


def test_boundary_loops_of_a_grid_and_an_annulus():
    V, F = grid(4, 4)
    m = PolygonMesh(V, F)
    loops = m.boundary_loops()
    assert len(loops) == 1 and len(loops[0]) == 16
    assert shoelace(V[loops[0]]) > 0                      # face orientation: CCW seen from +z
    assert m.is_disk and m.euler_characteristic == 1 and not m.is_closed
    keep = [f for f in F.tolist() if f not in ([6, 11, 12, 7], [12, 17, 18, 13])]
    ring = PolygonMesh(V, keep)                          # two holes... touching at vertex 12
    with pytest.raises(MeshError) as e:
        ring.boundary_loops()
    assert e.value.vertex == 12
    keep = [f for f in F.tolist() if f != [12, 17, 18, 13]]
    ann = PolygonMesh(V, keep)
    loops = ann.boundary_loops()
    assert [len(x) for x in loops] == [16, 4]             # longest first
    assert shoelace(V[loops[1]]) < 0                       # a hole runs the other way
    assert not ann.is_disk and ann.euler_characteristic == 0


def test_closed_cube():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    F = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    m = PolygonMesh(V, F)
    assert m.is_closed and m.boundary_loops() == [] and m.euler_characteristic == 2 and not m.is_disk


def test_two_pieces_are_not_a_disk():
    V, F = grid(1, 1)
    m = PolygonMesh(np.concatenate([V, V + 5]), np.concatenate([F, F + 4]))
    assert m.n_components == 2 and not m.is_disk


@pytest.mark.parametrize("verts, faces, kind, where", [
    ([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]], MeshError, {"vertex": 1}),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]], MeshError, {"face": 1}),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2]], MeshError, {"face": 1}),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 1, 1]], DegenerateEdgeError, {"face": 1}),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], [[0, 1, 2], [0, 1, 3]], DegenerateEdgeError, {"face": 1}),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, -1, 2]], MeshError, {"face": 1}),
])
def test_validation_names_the_culprit(verts, faces, kind, where):
    with pytest.raises(kind) as e:
        PolygonMesh(verts, faces)
    for k, v in where.items():
        assert getattr(e.value, k) == v
        assert f"{k} {v}" in str(e.value)


def test_topology_errors_name_the_edge():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [1, 1, 1]], float)
    flipped = PolygonMesh(V, [[0, 1, 2], [0, 1, 3]])          # both run 0 -> 1
    with pytest.raises(MeshError) as e:
        flipped.boundary_loops()
    assert e.value.edge == (0, 1)
    fin = PolygonMesh(V, [[0, 1, 2], [1, 0, 3], [0, 4, 1]])       # three faces on edge 0-1
    with pytest.raises(MeshError) as e:
        fin.edges
    assert e.value.edge == (0, 1)


def test_with_vertices_and_repr():
    V, F = grid(2, 2)
    m = PolygonMesh(V, F)
    m2 = m.with_vertices(V * 2)
    assert m2.area == pytest.approx(4 * m.area)
    assert "4 quads" in repr(m)
    assert m.mean_edge_length == pytest.approx(1.0)
