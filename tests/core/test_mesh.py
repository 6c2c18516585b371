import numpy as np
import pytest

from cyclidic_cad import DegenerateEdgeError, MeshError, NonCircularFaceError, QuadMesh, Tolerance, primitives


def square_grid(n=3):
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    return QuadMesh.from_grid(np.stack([x, y, np.zeros_like(x)], axis=-1))


def test_grid_topology_counts():
    m = square_grid(3)
    assert (m.n_vertices, m.n_faces, m.n_edges) == (16, 9, 24)
    assert len(m.boundary_edges) == 12 and len(m.interior_edges) == 12
    # every interior edge has one face on each side, running it in opposite directions
    ef = m.edge_faces[m.interior_edges]
    assert np.all(ef >= 0)
    for e, (f0, f1) in zip(m.interior_edges, ef):
        lo, hi = m.edges[e]
        k0 = list(m.faces[f0]).index(lo)
        assert m.faces[f0][(k0 + 1) % 4] == hi
        k1 = list(m.faces[f1]).index(hi)
        assert m.faces[f1][(k1 + 1) % 4] == lo
    assert m.valence[5] == 4 and m.valence[0] == 2


def test_closed_torus_has_no_boundary_and_euler_zero():
    m = primitives.torus(nu=7, nv=5)
    assert m.is_closed
    assert m.n_vertices - m.n_edges + m.n_faces == 0
    assert np.all(m.valence == 4)


def test_face_adjacency_is_symmetric():
    m = primitives.torus(nu=6, nv=4, v_range=(0, 2.0))
    adj = m.face_adjacency
    for f in range(m.n_faces):
        for g in adj[f]:
            if g >= 0:
                assert f in adj[g]


def test_circularity_residual_of_a_lifted_vertex():
    # unit square: circle through three corners has radius sqrt(2)/2; lifting the fourth corner
    # by h out of the plane puts it at distance h from that circle
    h = 1e-3
    m = QuadMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, h]], [[0, 1, 2, 3]])
    assert m.circularity_residuals()[0] == pytest.approx(h / (np.sqrt(2) / 2), rel=1e-9)
    # distance between diagonals: (0,0,0)-(1,1,0) and (1,0,0)-(0,1,h)
    d1, d2 = np.array([1, 1, 0.0]), np.array([-1, 1, h])
    n = np.cross(d1, d2)
    dist = abs(np.dot([1, 0, 0], n)) / np.linalg.norm(n)
    assert m.planarity_residuals()[0] == pytest.approx(dist / (0.5 * (np.linalg.norm(d1) + np.linalg.norm(d2))))


def test_validate_names_the_non_circular_face():
    m = square_grid(2)
    v = m.vertices.copy()
    v[4] += [0.1, 0.05, 0.0]  # the centre vertex: all four faces stop being circular
    v[8] += [0, 0, 0.2]  # a corner: face 3 worst
    with pytest.raises(NonCircularFaceError) as ei:
        m.with_vertices(v).validate(circular=True)
    assert ei.value.face == 3 and "face 3" in str(ei.value)


def test_nan_and_bad_indices_and_degenerate_edges_are_named():
    with pytest.raises(MeshError, match="vertex 2"):
        QuadMesh([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    with pytest.raises(MeshError, match="face 0"):
        QuadMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 1, 2, 3]])
    with pytest.raises(DegenerateEdgeError) as ei:
        QuadMesh([[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2, 3]]).validate()
    assert ei.value.edge == (1, 2)
    with pytest.raises(DegenerateEdgeError, match="uses a vertex twice"):
        QuadMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 1, 1, 2]])


def test_inconsistent_orientation_is_refused_naming_the_edge():
    v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]]
    with pytest.raises(MeshError) as ei:
        _ = QuadMesh(v, [[0, 1, 4, 3], [2, 1, 4, 5]]).edges  # second face reversed
    assert ei.value.edge == (1, 4)


def test_tolerance_is_used_not_a_literal():
    m = QuadMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1e-7]], [[0, 1, 2, 3]])
    with pytest.raises(NonCircularFaceError):
        m.validate(Tolerance(), circular=True)
    m.validate(Tolerance(circularity=1e-6), circular=True)


def test_a_misplaced_vertex_is_named_not_an_unrelated_edge():
    """One vertex at 1e14 (an exponent typo) makes the mesh size 1e14, so every unit edge falls below
    1e-12 of it; the error names that vertex, not the first unit edge it happens to find."""
    m = square_grid(4)
    v = m.vertices.copy()
    v[17] = [3.0, 1.0, 1e14]
    with pytest.raises(DegenerateEdgeError) as ei:
        QuadMesh(v, m.faces).validate()
    assert ei.value.vertex == 17 and ei.value.edge is None
    assert "vertex 17" in str(ei.value) and "misplaced" in str(ei.value)
    # an edge whose vertices really coincide is named itself, even with a far vertex elsewhere
    v[6] = v[5]
    with pytest.raises(DegenerateEdgeError) as ei:
        QuadMesh(v, m.faces).validate()
    assert ei.value.edge == (5, 6) and "coincide" in str(ei.value)
    # a short edge in an ordinary mesh is named with its length and the size it is measured against
    v = m.vertices.copy()
    v[6] = v[5] + [1e-13, 0.0, 0.0]
    with pytest.raises(DegenerateEdgeError) as ei:
        QuadMesh(v, m.faces).validate()
    assert ei.value.edge == (5, 6) and "below 1e-12" in str(ei.value)
