"""Test nets for the fabrication layer and independent geometric truths (first principles)."""
import numpy as np

from cyclidic_cad import CyclidicNet, Crease, Frame, natural_frame, primitives
from cyclidic_cad.mobius import invert_net

R, r = 3.0, 1.0
INV_CENTRE, INV_K = np.array([4.0, 1.0, 2.0]), 5.0
CREASE_ANGLE = 0.3


def torus_patch_mesh():
    """Open 5 x 4 torus grid (6 x 5 points)."""
    return primitives.torus(R=R, r=r, nu=5, nv=4, u_range=(0, 1.5), v_range=(0.3, 1.8))


def crease_line(i, nv=5, n_edges=4):
    """The v-direction vertex line i of a (., nv) point grid as crease edges."""
    return [(i * nv + j, i * nv + j + 1) for j in range(n_edges)]


def random_frame_net(seed=3, creases=()):
    """Open torus grid with a random seed frame (a general cyclidic net, not the torus)."""
    rng = np.random.default_rng(seed)
    n = rng.normal(size=3)
    net = CyclidicNet(torus_patch_mesh(), Frame(0, 0, n), creases)
    net.patches  # noqa: B018  (checks the patches)
    return net


def nets():
    """name -> net: open/closed, with/without creases, inverted/not."""
    plain = random_frame_net()
    creased = random_frame_net(creases=[Crease(crease_line(2), CREASE_ANGLE)])
    closed = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=8, nv=6))
    # a closed net on the torus grid with another seed frame: a general cyclidic net, not the torus
    seed = natural_frame(closed.mesh, 0)
    n = np.array(seed.normal) + 0.2 * np.random.default_rng(4).normal(size=3)
    closed_random = CyclidicNet(closed.mesh, Frame(0, seed.vertex, n))
    natural_open = CyclidicNet.natural(torus_patch_mesh())
    return {
        "open": plain,
        "crease": creased,
        "closed": closed,
        "closed_random": closed_random,
        "torus_open": natural_open,
        "inverted": invert_net(plain, INV_CENTRE, INV_K),
        "inverted_crease": invert_net(creased, INV_CENTRE, INV_K),
        "inverted_closed": invert_net(closed, np.array([0.5, 0.3, 4.0]), 7.0),
        # a frame whose patches need knot insertion for positive weights (PatchSet.spans > 1)
        "split_weights": random_frame_net(seed=4),
        "cylinder": CyclidicNet.natural(primitives.cylinder(radius=2.0, height=1.5, nu=6, nv=2, u_range=(0, 2.5))),
    }


def torus_distance(p):
    p = np.asarray(p)
    rho = np.hypot(p[..., 0], p[..., 1])
    return np.abs(np.hypot(rho - R, p[..., 2]) - r)


def torus_normal(p):
    p = np.asarray(p, dtype=float)
    c = np.zeros_like(p)
    rho = np.hypot(p[..., 0], p[..., 1])
    c[..., 0] = R * p[..., 0] / rho
    c[..., 1] = R * p[..., 1] / rho
    d = p - c
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def invert(p, c, k):
    d = np.asarray(p) - c
    return c + k * d / np.sum(d * d, axis=-1, keepdims=True)


def circle_residual(points):
    """Max distance of points (k >= 3, 3) from their least-squares circle, relative to its radius."""
    p = np.asarray(points, dtype=float)
    c0 = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - c0)
    n = vt[2]
    planar = np.abs((p - c0) @ n).max()
    x, y = (p - c0) @ vt[0], (p - c0) @ vt[1]
    A = np.stack([2 * x, 2 * y, np.ones_like(x)], axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    rad = np.sqrt(c + cx * cx + cy * cy)
    return max(planar, np.abs(np.hypot(x - cx, y - cy) - rad).max()) / rad


def plane_distance(points, plane):
    """Distances of points (..., 3) from plane (n, d) (n unit)."""
    return np.abs(np.asarray(points) @ plane[:3] - plane[3])
