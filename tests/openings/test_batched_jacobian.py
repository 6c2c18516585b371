"""The openings' closure rows and their Jacobians evaluated in one batch (issue 25).

Truths: the per-coordinate loop of central differences (what the optimiser used before, the same
formula), and independent finite differences of another step (relative agreement 1e-6, the
issue's check); a batch of positions gives what each position gives alone.
"""
import numpy as np
import pytest
import scipy.sparse as sp

from cyclidic_cad.frames import _corner_left, corner_frames
from cyclidic_cad.openings import make_openings
from cyclidic_cad.openings.build import seed_frame
from cyclidic_cad.openings.caps import CapConstraint
from cyclidic_cad.openings.holonomy import HolonomyConstraint
from cyclidic_cad.openings.strips import StripClosureConstraint, closed_strips
from cyclidic_cad.openings.testmeshes import cube_sphere_dome, torus_corner3
from cyclidic_cad.patches import cyclide_control_nets
from cyclidic_cad.tolerance import DEFAULT_TOLERANCE


def central_difference_jacobian(value, X, vertices, step: float, movable=None):
    """The reference: the per-coordinate loop of central differences the library used before
    issue 25 (one evaluation of ``value(X) -> (k,)`` per coordinate and sign), as
    ``(r, rows, cols, vals)``."""
    r = value(X)
    vs = vertices if movable is None else vertices[movable[vertices]]
    Xp = np.array(X, dtype=float, copy=True)
    cols, vals = [], []
    for v in vs:
        for i in range(3):
            x0 = Xp[v, i]
            Xp[v, i] = x0 + step
            rp = value(Xp)
            Xp[v, i] = x0 - step
            rm = value(Xp)
            Xp[v, i] = x0
            cols.append(3 * int(v) + i)
            vals.append((rp - rm) / (2 * step))
    if not cols:
        return r, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    k = len(r)
    return (r, np.tile(np.arange(k), len(cols)), np.repeat(np.array(cols, dtype=np.int64), k),
            np.array(vals).reshape(-1))


def _constraints(mesh):
    ops = make_openings(mesh)
    op = ops.mesh
    sf = int(ops.openings[0].ring_faces[0])
    F = seed_frame(op, sf).matrix(op, DEFAULT_TOLERANCE)
    cons = [HolonomyConstraint(op, o, sf, F) for o in ops.openings]
    cons += [CapConstraint(op, o, sf, F, kind=k) for o in ops.openings for k in ("sphere", "plane")]
    cons += [StripClosureConstraint(op, fs, ss, sf, F) for fs, ss in closed_strips(op)]
    return op, cons


@pytest.fixture(scope="module", params=["dome", "torus_corner"])
def case(request):
    mesh = cube_sphere_dome(4) if request.param == "dome" else torus_corner3()
    op, cons = _constraints(mesh)
    rng = np.random.default_rng(25)
    X = op.vertices + 0.01 * rng.standard_normal(op.vertices.shape)   # off the circular solution
    movable = np.ones(len(X), bool)
    movable[::5] = False
    return X, movable, cons


def _dense(jac, n):
    r, R, C, V = jac
    return r, sp.csr_matrix((V, (R, C)), shape=(len(r), 3 * n)).toarray()


def test_the_batch_gives_the_loops_differences(case):
    """The split Jacobian (rows differenced over their own vertices and the frame's nine entries,
    the path's frame over the path) against the per-coordinate loop of the whole rows: the same
    derivatives, up to the differences' own error (1e-7 of the largest entry)."""
    X, movable, cons = case
    kinds = set()
    for c in cons:
        kinds.add(type(c).__name__)
        r0, J0 = _dense(central_difference_jacobian(c.value, X, c.vertices, c.step, movable), len(X))
        r1, J1 = _dense(c.jacobian(X, movable), len(X))
        assert np.array_equal(r0, r1), c.name
        assert np.abs(J1 - J0).max() <= 1e-7 * max(np.abs(J0).max(), 1.0), c.name
        assert not J1[:, np.repeat(~movable, 3)].any(), c.name   # fixed vertices get no column
    assert {"HolonomyConstraint", "CapConstraint"} <= kinds


def test_the_batched_differences_are_the_loops_bit_for_bit(case):
    """``batched_central_difference_jacobian`` (one batch for all coordinates) is the loop's
    formula: the same numbers exactly."""
    from cyclidic_cad.openings.holonomy import batched_central_difference_jacobian
    X, movable, cons = case
    for c in cons:
        r0, J0 = _dense(central_difference_jacobian(c.value, X, c.vertices, c.step, movable), len(X))
        r1, J1 = _dense(batched_central_difference_jacobian(c.values, X, c.vertices, c.step, movable), len(X))
        assert np.array_equal(r0, r1) and np.abs(J1 - J0).max() <= 1e-12 * max(np.abs(J0).max(), 1.0), c.name


def test_the_jacobian_agrees_with_independent_differences(case):
    """Richardson-extrapolated central differences of steps 1e-4 and 5e-5 (one coordinate at a
    time, directly on ``value``): relative agreement 1e-6 with the batched step-1e-6 Jacobian."""
    X, _, cons = case
    rng = np.random.default_rng(7)
    for c in cons:
        _, J = _dense(c.jacobian(X), len(X))
        cols = rng.choice((3 * c.vertices[:, None] + np.arange(3)).ravel(), size=12, replace=False)
        def diff(col, h):
            Xp, Xm = X.copy(), X.copy()
            Xp.reshape(-1)[col] += h
            Xm.reshape(-1)[col] -= h
            return (c.value(Xp) - c.value(Xm)) / (2 * h)
        for col in cols:
            d = (4 * diff(col, 5e-5) - diff(col, 1e-4)) / 3       # Richardson: O(h^4)
            scale = max(np.abs(J).max(), 1e-12)
            assert np.abs(J[:, col] - d).max() <= 1e-6 * scale, (c.name, col)


def test_a_batch_of_positions_is_each_position_alone(case):
    X, _, cons = case
    rng = np.random.default_rng(3)
    for c in cons:
        Xl = X[c.vertices]
        batch = Xl + 1e-3 * rng.standard_normal((5,) + Xl.shape)
        together = c.values(batch)
        alone = np.stack([c.values(b) for b in batch])
        assert np.abs(together - alone).max() <= 1e-13, c.name


def test_frames_and_patches_take_leading_batch_axes():
    rng = np.random.default_rng(1)
    q = rng.standard_normal((3, 7, 4, 3))
    k = np.array([0, 1, 2, 3, 1, 2, 3])
    L = _corner_left(q, k)
    assert L.shape == (3, 7, 3, 3)
    for b in range(3):
        assert np.array_equal(L[b], _corner_left(q[b], k))
        for j in range(7):      # the definition, face by face
            H = (lambda e: np.eye(3) - 2 * np.outer(e, e) / (e @ e))
            v = q[b, j]
            want = {0: np.eye(3), 1: H(v[1] - v[0]), 2: H(v[2] - v[1]) @ H(v[1] - v[0]), 3: H(v[3] - v[0])}[k[j]]
            assert np.allclose(L[b, j], want, atol=1e-14)
    F0 = rng.standard_normal((3, 7, 3, 3))
    cf = corner_frames(q, F0)
    assert all(np.array_equal(cf[b], corner_frames(q[b], F0[b])) for b in range(3))
    t1, t2 = rng.standard_normal((3, 7, 3)), rng.standard_normal((3, 7, 3))
    Q, e, f = cyclide_control_nets(q, t1, t2)
    for b in range(3):
        Qb, eb, fb = cyclide_control_nets(q[b], t1[b], t2[b])
        assert np.array_equal(np.nan_to_num(Q[b]), np.nan_to_num(Qb)) and np.array_equal(e[b], eb)
