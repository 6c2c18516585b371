import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, Frame, fair, primitives
from cyclidic_cad.fairness import FairnessEnergy, arc_energy
from cyclidic_cad.mesh import circumcircles


def measured_energy(net, samples=2001):
    """Sum over edges of the integral of kappa^2 ds, measured on the patches' boundaries:
    length from a fine polyline, curvature 1/R from the circle through three samples."""
    mesh, ps = net.mesh, net.patches
    ef, es = mesh.edge_faces, mesh.edge_sides
    use0 = ef[:, 0] >= 0
    X = np.where(use0, ef[:, 0], ef[:, 1])
    s = np.where(use0, es[:, 0], es[:, 1])
    t = np.broadcast_to(np.linspace(0, 1, samples), (len(X), samples))
    P, _ = ps.side_samples(X, s, t)
    length = np.linalg.norm(np.diff(P, axis=1), axis=-1).sum(axis=1)
    _, _, R = circumcircles(P[:, 0], P[:, samples // 2], P[:, -1])
    curv = np.where(np.isfinite(R), 1.0 / R, 0.0)
    return float(np.sum(length * curv ** 2))


def test_closed_form_arc_energy_matches_measurement():
    m = primitives.torus(R=3, r=1, nu=5, nv=4, u_range=(0, 1.5), v_range=(0.2, 1.6))
    net = CyclidicNet(m, Frame(0, 0, [0.2, 0.3, 1.0]))
    E = FairnessEnergy(m, net.transport, 0, 0)
    assert E.energy_of_seed(net.seed_matrix) == pytest.approx(measured_energy(net), rel=1e-5)
    # a single quarter circle of radius 2: integral = (pi/2 * 2) / 4
    assert arc_energy(np.pi / 4, 2 * np.sqrt(2)) == pytest.approx(np.pi / 4)


def test_fair_never_increases_and_finds_a_local_minimum():
    m = primitives.torus(R=3, r=1, nu=5, nv=4, u_range=(0, 1.5), v_range=(0.2, 1.6))
    start = CyclidicNet(m, Frame(0, 0, [0.5, -0.2, 1.0]))
    res = fair(start)
    assert res.energy_after <= res.energy_before
    assert res.iterations > 0
    fnet = res.net
    assert fnet.arc_angles().max() < np.pi
    # the energy measured on the fair net's own patches equals the reported one
    assert measured_energy(fnet) == pytest.approx(res.energy_after, rel=1e-5)
    # local optimality over the whole frame (theta, lambda, psi): no small step improves it
    E = FairnessEnergy(m, fnet.transport, fnet.frame.face, fnet.frame.corner(m),
                       reference_tangent=start.seed_matrix[:, 0])
    assert len(res.x) == 3
    assert E(res.x) == pytest.approx(res.energy_after, rel=1e-12)
    x = res.x
    steps = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)])
    for d in steps * 1e-3:
        assert E(x + d) >= E(x) - 1e-9 * E(x)
    # the paper's two-angle variant: local optimality over (theta, lambda)
    r2 = fair(start, include_tangent=False)
    assert len(r2.x) == 2 and r2.energy_after >= res.energy_after * (1 - 1e-12)
    for d in np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [-1, 1], [1, -1], [-1, -1]]) * 1e-3:
        assert E(r2.x + d) >= E(r2.x) - 1e-9 * E(r2.x)


def test_fair_prefers_the_torus_over_a_tilted_frame():
    # the torus' own frame is smooth; a strongly tilted one bends the arcs more
    m = primitives.torus(R=4, r=1.5, nu=6, nv=4, u_range=(0, 1.2), v_range=(-0.6, 0.6))
    tilted = CyclidicNet(m, Frame(0, 0, [1.0, 0.6, 0.4]))
    res = fair(tilted)
    assert res.energy_after < res.energy_before


def test_fair_keeps_arcs_under_the_limit():
    m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.5), v_range=(0.2, 1.6))
    res = fair(CyclidicNet.natural(m), max_arc_angle=np.pi / 2)
    assert res.net.arc_angles().max() < np.pi / 2 + 1e-3


from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from .test_net import random_net  # noqa: E402


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(st.integers(0, 2**32 - 1))
def test_fair_never_increases_on_random_nets(seed):
    net = random_net(seed, crease=True)
    assume(net.arc_angles().max() < np.pi * 0.999)  # a start inside the arc limit
    res = fair(net, starts=3)
    assert res.energy_after <= res.energy_before * (1 + 1e-12)
    assert measured_energy(res.net) == pytest.approx(res.energy_after, rel=1e-4)
