import numpy as np
import pytest

from cyclidic_cad import Crease, CyclidicNet, Frame, primitives
from cyclidic_cad.mobius import (invert_mesh, invert_net, invert_patches, invert_points, rotate, scale,
                                 translate)
from cyclidic_cad.patches import standard_form

from .geometry import invert, torus_distance

T = np.linspace(0, 1, 6)


def creased_net():
    m = primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 1.2), v_range=(0.2, 1.5))
    return CyclidicNet(m, Frame(0, 0, [0.3, 0.2, 1.0]), [Crease([(18 + j, 19 + j) for j in range(5)], 0.3)])


def test_inversion_keeps_meshes_circular():
    m = primitives.revolution([[1, 0], [1.4, 0.5], [1.6, 1.2], [1.1, 2.0]], np.linspace(0, 2 * np.pi, 12,
                                                                                           endpoint=False))
    inv = invert_mesh(m, (0.3, 0.2, 3.0), 2.5)
    assert inv.circularity_residuals().max() < 1e-11
    assert np.abs(inv.vertices - invert(m.vertices, np.array([0.3, 0.2, 3.0]), 2.5)).max() < 1e-14


def test_inverted_torus_net_maps_back_onto_the_torus():
    c, k = np.array([4.0, 1.0, 2.0]), 3.0
    net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=8, nv=6, u_range=(0, 2), v_range=(0, 2.5)))
    inv = invert_net(net, c, k)
    P = inv.patches.evaluate(T, T)
    assert torus_distance(invert(P, c, k), 3, 1).max() < 1e-12
    # a Dupin cyclide, not a torus: the product-weight rule fails for the inverted patches
    w = inv.patches.weights
    assert np.abs(w[:, 1, 1] - w[:, 1, 0] * w[:, 0, 1]).max() > 1e-3


def test_net_on_inverted_mesh_equals_exact_inverted_patches():
    net = creased_net()
    c, k = np.array([5.0, 1.0, 0.5]), 4.0
    inv = invert_net(net, c, k)
    exact = invert_patches(net.patches, c, k)
    # same parameters: the exact map is the pointwise inversion
    assert np.abs(exact.evaluate(T, T) - invert_points(net.patches.evaluate(T, T), c, k)).max() < 1e-12
    # same surface: equal control nets in standard form
    assert np.abs(standard_form(exact.homogeneous) - inv.patches.homogeneous).max() < 1e-11


def test_inversion_keeps_creases_and_g1():
    inv = invert_net(creased_net(), (5.0, 1.0, 0.5), 4.0)
    e, ang = inv.normal_jumps()
    assert np.abs(ang - np.abs(inv.edge_angle[e])[:, None]).max() < 1e-9
    assert np.isclose(np.abs(inv.edge_angle[inv.crease_edges]), 0.3).all()


@pytest.mark.parametrize("move", [lambda n: translate(n, (1, 2, 3)),
                                  lambda n: rotate(n, (1, 1, 0), 0.7, origin=(1, 0, 0)),
                                  lambda n: scale(n, 2.5, origin=(0, 1, 0))])
def test_similarities_move_the_surface(move):
    net = creased_net()
    moved = move(net)
    # the mapped points of the original surface, from the vertex map fitted by least squares
    A = np.c_[net.mesh.vertices, np.ones(net.mesh.n_vertices)]
    M, *_ = np.linalg.lstsq(A, moved.mesh.vertices, rcond=None)
    P = net.patches.evaluate(T, T)
    Pm = np.c_[P.reshape(-1, 3), np.ones(P[..., 0].size)] @ M
    assert np.abs(Pm - moved.patches.evaluate(T, T).reshape(-1, 3)).max() < 1e-11


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_random_inversions_keep_circularity_and_commute_with_nets(seed):
    rng = np.random.default_rng(seed)
    m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.5), v_range=(0.2, 1.6))
    c = rng.normal(size=3) * 4
    if np.min(np.linalg.norm(m.vertices - c, axis=1)) < 0.5:
        c = c + 6.0
    k = float(rng.uniform(0.5, 10.0) * rng.choice([-1, 1]))
    inv = invert_mesh(m, c, k)
    assert inv.circularity_residuals().max() < 1e-10
    net = CyclidicNet.natural(m)
    try:
        inv_net = invert_net(net, c, k)
        rebuilt = inv_net.patches
    except Exception as exc:  # an image patch through infinity is refused with a named face
        from cyclidic_cad import PatchError
        assert isinstance(exc, PatchError) and exc.face is not None
        return
    exact = invert_patches(net.patches, c, k)
    scale = np.abs(exact.evaluate(T, T)).max()
    assert np.abs(rebuilt.evaluate(T, T) - standard_form_eval(exact)).max() < 1e-9 * scale


def standard_form_eval(ps):
    from cyclidic_cad.patches import PatchSet
    return PatchSet(standard_form(ps.homogeneous), ps.e, ps.f).evaluate(T, T)
