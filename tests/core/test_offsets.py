"""Offsets of cyclide patches (cyclidic_cad.offsets): the patch built from the offset corners is
x + d n(x) at the same parameters, on nets whose neighbours run shared arcs at different speeds."""
import numpy as np
import pytest

from cyclidic_cad import CyclidicNet, Frame, primitives
from cyclidic_cad.mobius import invert_mesh
from cyclidic_cad.offsets import canonical_arcs, offset_levels, offset_patches


def inverted_net():
    mesh = invert_mesh(primitives.torus(R=3, r=1, nu=6, nv=5, u_range=(0, 2.0), v_range=(0.2, 2.2)),
                       np.array([5.0, 1.0, 2.0]), 20.0)
    return CyclidicNet.natural(mesh)


@pytest.mark.parametrize("d", [0.05, -0.08])
def test_offset_patch_is_the_parallel_surface_at_the_same_parameters(d):
    net = inverted_net()
    t = np.linspace(0, 1, 5)
    P, N = net.patches.evaluate(t, t), net.patches.normals(t, t)
    off = offset_patches(net, d)
    assert np.abs(off.evaluate(t, t) - (P + d * N)).max() < 1e-12 * net.mesh.scale
    # and the offset's normals are the base normals (parallel surfaces)
    assert np.abs(off.normals(t, t) - N).max() < 1e-10


def test_canonical_arcs_keep_the_curve_and_set_end_weights_to_one():
    net = inverted_net()
    H = net.patches.edge_homogeneous()[:, 1]          # side 1: end weights differ from 1
    C = canonical_arcs(H)
    assert np.allclose(C[:, 0, 3], 1) and np.allclose(C[:, 2, 3], 1)
    # the same points at the ends and the same circle: the middle of the canonical arc is on it
    from cyclidic_cad.patches import bernstein
    mid = lambda A: (bernstein(np.array([0.5])) @ A)[0]  # noqa: E731
    pts = np.array([mid(a)[:3] / mid(a)[3] for a in C])
    ends = H[:, [0, 2], :3] / H[:, [0, 2], 3:]
    # equal distances to both ends: the canonical midpoint is the arc's midpoint
    assert np.allclose(np.linalg.norm(pts - ends[:, 0], axis=1), np.linalg.norm(pts - ends[:, 1], axis=1))


def test_offset_levels():
    assert offset_levels(0.2) == (0.0, 0.2)
    assert offset_levels(0.2, "negative") == (-0.2, 0.0)
    assert offset_levels(0.2, "centre") == (-0.1, 0.1)
    assert offset_levels(0.2, offset=0.5) == (0.5, 0.7)
