import numpy as np

from cyclidic_cad import CyclidicNet, Frame, primitives
from cyclidic_cad.mesh import QuadMesh
from cyclidic_cad.mobius import invert_net
from cyclidic_cad.sampling import sample_grid


def nets():
    m = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1.5), v_range=(0.2, 1.6))
    yield CyclidicNet(m, Frame(0, 0, [0.3, 0.2, 1.0]))
    yield invert_net(CyclidicNet.natural(m), (5.0, 1.0, 0.5), 4.0)


def test_sub_grids_are_circular_and_torsion_free():
    for net in nets():
        g = sample_grid(net.patches, 5, 4)
        for i in range(len(g.faces)):
            sub = g.submesh(i)
            assert sub.circularity_residuals().max() < 1e-10
            # along every grid edge the normal lines are coplanar with the edge
            P, N = g.points[i], g.normals[i]
            for a, b in (((slice(None, -1), slice(None)), (slice(1, None), slice(None))),
                         ((slice(None), slice(None, -1)), (slice(None), slice(1, None)))):
                e = P[b] - P[a]
                e /= np.linalg.norm(e, axis=-1, keepdims=True)
                det = np.einsum("...i,...i->...", e, np.cross(N[a], N[b]))
                assert np.abs(det).max() < 1e-10
                # n_j = H(v_j - v_i) n_i
                Hn = N[a] - 2 * np.einsum("...i,...i->...", N[a], e)[..., None] * e
                assert np.abs(Hn - N[b]).max() < 1e-9


def test_vertex_offsets_stay_circular():
    for net in nets():
        g = sample_grid(net.patches, 4, 4)
        for d in (-0.3, 0.1, 0.5):
            off = QuadMesh.from_grid(g.points[0] + d * g.normals[0])
            assert off.circularity_residuals().max() < 1e-10
