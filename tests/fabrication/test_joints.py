"""The closed-form extremes of the fit (``fabrication.joints``), batched over members, against
dense sampling of the swept points (independent of the closed form)."""
import numpy as np

from cyclidic_cad.fabrication.joints import arc_extreme, arc_extremes, arc_parameters
from cyclidic_cad.fabrication.solids import rotate_about


def _random(b=200, n=6, seed=5):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(b, n, 3))
    C = rng.normal(size=(b, 3))
    A = rng.normal(size=(b, 3))
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    st = np.full((b, 3), np.nan)
    sel = rng.random(b) < 0.3
    d = rng.normal(size=(b, 3))
    st[sel] = (d / np.linalg.norm(d, axis=1, keepdims=True))[sel]
    t0, t1 = rng.uniform(-1.0, 4.0, b), rng.uniform(-1.0, 4.0, b)
    m = rng.normal(size=(b, 3))
    return P, C, A, st, sel, t0, t1, m


def _swept(P, C, A, st, sel, ts):
    """``(b, len(ts), n, 3)``: the points turned by (or moved along ``st`` by) every parameter."""
    out = []
    for t in ts:
        turned = rotate_about(P, C[:, None], A[:, None], t[:, None, None])
        moved = P + t[:, None, None] * np.nan_to_num(st)[:, None]
        out.append(np.where(sel[:, None, None], moved, turned))
    return np.stack(out, axis=1)


def test_arc_extremes_against_sampling():
    P, C, A, st, sel, t0, t1, m = _random()
    lo, hi = np.minimum(t0, t1), np.maximum(t0, t1)
    ts = [lo + (hi - lo) * s for s in np.linspace(0.0, 1.0, 4001)]
    vals = np.einsum("bsni,bi->bsn", _swept(P, C, A, st, sel, ts), m)
    for sense, pick in ((1.0, np.max), (-1.0, np.min)):
        got, at = arc_extremes(P, C, A, st, t0, t1, m, sense, where=True)
        sampled = pick(vals.reshape(len(P), -1), axis=1)
        # the closed form is the true extreme: never worse than the samples, and within the
        # sampling step's second-order error of them
        assert np.all(sense * (got - sampled) >= -1e-12)
        span = np.abs(vals).max(axis=(1, 2)) * (hi - lo) ** 2
        assert np.all(np.abs(got - sampled) <= 1e-6 * (1 + span))
        # the parameter returned reaches the extreme, inside the interval
        assert np.all((at >= lo - 1e-12) & (at <= hi + 1e-12))
        x = _swept(P, C, A, st, sel, [at])[:, 0]
        assert np.abs(pick(np.einsum("bni,bi->bn", x, m), axis=1) - got).max() < 1e-12 * (1 + np.abs(got).max())
        # the one-member form agrees
        one = np.array([arc_extreme(P[i], C[i], A[i], st[i] if sel[i] else None, t0[i], t1[i], m[i], sense)
                        for i in range(len(P))])
        assert np.abs(one - got).max() < 1e-12 * (1 + np.abs(got).max())


def test_arc_parameters_invert_the_sweep():
    """A point turned by t about the axis (moved by t along a straight member) has parameter t."""
    P, C, A, st, sel, _, _, _ = _random(seed=6)
    x0 = P[:, 0]
    t = np.random.default_rng(7).uniform(-np.pi / 2 + 1e-3, 3 * np.pi / 2 - 1e-3, len(P))
    x = _swept(P[:, :1], C, A, st, sel, [t])[:, 0, 0]
    assert np.abs(arc_parameters(x, C, A, x0, st) - t).max() < 1e-9
