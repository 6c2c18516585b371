import numpy as np
import pytest

from cyclidic_cad import Crease, CreaseError, CyclidicNet, primitives


@pytest.fixture
def grid():
    # 4 x 4 faces on a torus piece; vertex (i, j) = 5 i + j
    return primitives.torus(R=3, r=1, nu=4, nv=4, u_range=(0, 1.6), v_range=(0, 1.6))


def vid(i, j):
    return 5 * i + j


def vline(i, j0=0, j1=4):
    return [(vid(i, j), vid(i, j + 1)) for j in range(j0, j1)]


def test_a_straight_crease_to_the_boundary_is_accepted(grid):
    net = CyclidicNet.natural(grid, [Crease(vline(2), 0.25)])
    assert len(net.crease_edges) == 4
    assert np.allclose(net.edge_angle[net.crease_edges], 0.25)


def test_angle_changing_along_the_polyline_is_named(grid):
    with pytest.raises(CreaseError) as ei:
        CyclidicNet.natural(grid, [Crease(vline(2, 0, 2), 0.25), Crease(vline(2, 2, 4), 0.3)])
    assert ei.value.vertex == vid(2, 2) and "changes along" in str(ei.value)


def test_two_directions_at_a_vertex_are_named(grid):
    turn = [(vid(2, 0), vid(2, 1)), (vid(2, 1), vid(2, 2)), (vid(2, 2), vid(3, 2)), (vid(3, 2), vid(4, 2))]
    with pytest.raises(CreaseError) as ei:
        CyclidicNet.natural(grid, [Crease(turn, 0.2)])
    assert ei.value.vertex == vid(2, 2) and "two directions" in str(ei.value)


def test_crossing_creases_are_refused(grid):
    hline = [(vid(i, 2), vid(i + 1, 2)) for i in range(4)]
    with pytest.raises(CreaseError, match="two directions"):
        CyclidicNet.natural(grid, [Crease(vline(2), 0.2), Crease(hline, 0.2)])


def test_crease_stopping_inside_is_named(grid):
    with pytest.raises(CreaseError) as ei:
        CyclidicNet.natural(grid, [Crease(vline(2, 0, 2), 0.2)])
    assert ei.value.vertex == vid(2, 2) and "stops at interior vertex" in str(ei.value)


def test_boundary_and_missing_edges_are_named(grid):
    with pytest.raises(CreaseError, match="boundary"):
        CyclidicNet.natural(grid, [Crease(vline(0), 0.2)])
    with pytest.raises(CreaseError) as ei:
        CyclidicNet.natural(grid, [Crease([(0, 7)], 0.2)])
    assert ei.value.edge == (0, 7)
    with pytest.raises(CreaseError, match="non-finite"):
        CyclidicNet.natural(grid, [Crease(vline(2), float("nan"))])


def test_two_parallel_creases_with_different_angles_are_fine(grid):
    net = CyclidicNet.natural(grid, [Crease(vline(1), 0.2), Crease(vline(3), -0.35)])
    e, ang = net.normal_jumps()
    want = np.abs(net.edge_angle[e])
    assert np.abs(ang - want[:, None]).max() < 1e-9
    assert sorted(set(np.round(want, 12))) == [0.0, 0.2, 0.35]


def test_corners_exempt_only_their_own_vertex_from_the_vertex_rules(grid):
    """``edge_angles(..., corners=)``: a crease may stop or turn at a corner vertex, but every other
    vertex keeps the rules (a crease stopping one vertex further is still refused there)."""
    from cyclidic_cad.creases import edge_angles

    stop = [Crease(vline(2, 0, 2), 0.25)]              # ends at the interior vertex (2, 2)
    with pytest.raises(CreaseError) as ei:
        edge_angles(grid, stop)
    assert ei.value.vertex == vid(2, 2)
    angles, owner = edge_angles(grid, stop, corners=[vid(2, 2)])
    assert (owner >= 0).sum() == 2 and np.allclose(angles[owner >= 0], 0.25)
    with pytest.raises(CreaseError) as ei:                # exempting another vertex does not help
        edge_angles(grid, stop, corners=[vid(2, 3)])
    assert ei.value.vertex == vid(2, 2)
    turn = [Crease(vline(2, 0, 2) + [(vid(2, 2), vid(3, 2)), (vid(3, 2), vid(4, 2))], 0.25)]  # turns at (2, 2)
    with pytest.raises(CreaseError, match="two directions"):
        edge_angles(grid, turn)
    assert (edge_angles(grid, turn, corners=[vid(2, 2)])[1] >= 0).sum() == 4
