"""Nets the OCCT tests build: each with the independent truth it is checked against."""
from __future__ import annotations

import numpy as np

from cyclidic_cad import Crease, CyclidicNet, Frame, QuadMesh, primitives
from cyclidic_cad.errors import CyclidicInputError
from cyclidic_cad.mobius import invert_mesh

R, r = 3.0, 1.0


def random_frame_net(mesh, seed: int, creases=(), tries: int = 50) -> CyclidicNet:
    """A net with the random seed normal ``Frame(0, 0, n)`` (the first of a seeded sequence that
    gives regular patches)."""
    rng = np.random.default_rng(seed)
    for _ in range(tries):
        n = rng.normal(size=3)
        try:
            net = CyclidicNet(mesh, Frame(0, 0, n), creases)
            net.patches
            return net
        except CyclidicInputError:
            continue
    raise RuntimeError("no regular random frame found")


def partial_torus(nu=6, nv=5):
    return primitives.torus(R=R, r=r, nu=nu, nv=nv, u_range=(0, 2.0), v_range=(0.2, 2.2))


def column_crease(mesh, j: int, angle: float) -> Crease:
    """The polyline of u-edges at grid column ``j`` (boundary to boundary)."""
    nv = mesh.grid.cols + 1
    return Crease([(i * nv + j, (i + 1) * nv + j) for i in range(mesh.grid.rows)], angle)


def creased_random(seed=1, angle=0.3):
    """Partial torus grid, random frame, one crease polyline across it."""
    mesh = partial_torus()
    return random_frame_net(mesh, seed, [column_crease(mesh, 2, angle)])


def two_creases_random(seed=3):
    """Partial torus grid, random frame, a ridge and a valley."""
    mesh = partial_torus(7, 6)
    return random_frame_net(mesh, seed, [column_crease(mesh, 2, 0.25), column_crease(mesh, 4, -0.4)])


def inverted_torus():
    """A Möbius-inverted torus piece: quads are no longer isosceles trapezoids, so neighbours
    parametrise shared arcs at different speeds (rho != 1)."""
    mesh = invert_mesh(primitives.torus(R=R, r=r, nu=8, nv=6, u_range=(0, 2.0), v_range=(0.2, 2.2)),
                       np.array([5.0, 1.0, 2.0]), 20.0)
    return CyclidicNet.natural(mesh)


def closed_torus(nu=10, nv=8):
    """Full torus with its own frame: a closed solid of volume 2 pi^2 R r^2."""
    return CyclidicNet.natural(primitives.torus(R=R, r=r, nu=nu, nv=nv))


def split_net():
    """Large quads and a frame for which the core splits some patches (spans != (1, 1), arcs
    over 180 degrees)."""
    mesh = primitives.torus(R=R, r=r, nu=3, nv=3, u_range=(0, 2.5), v_range=(0.0, 3.0))
    return CyclidicNet(mesh, Frame(0, 0, (-0.9217253762584194, -0.45772582566733916, 0.2201951234700494)))


def lens(nu=12, k=4, c=0.3, R0=3.0):
    """Closed solid of revolution whose meridian is a lens of two circular arcs (centres
    ``(R0, -+c)``, corners at ``r = R0 -+ 1``), creased along the two corner parallels.

    Returns ``(net, volume)`` with the exact volume (Pappus: 2 pi R0 x lens area)."""
    rho = np.hypot(1.0, c)
    a = np.arccos(c / rho)
    ang = np.pi / 2 - a + np.linspace(0, 2 * a, k + 1)[:-1]
    top = np.stack([R0 + rho * np.cos(ang), -c + rho * np.sin(ang)], 1)
    angb = np.pi / 2 + a - np.linspace(0, 2 * a, k + 1)[:-1]
    bot = np.stack([R0 + rho * np.cos(angb), c - rho * np.sin(angb)], 1)
    mer = np.concatenate([top, bot])
    u = np.linspace(0, 2 * np.pi, nu, endpoint=False)
    pts = np.stack([mer[None, :, 0] * np.cos(u)[:, None], mer[None, :, 0] * np.sin(u)[:, None],
                    np.broadcast_to(mer[None, :, 1], (nu, len(mer)))], -1)
    mesh = QuadMesh.from_grid(pts, closed_u=True, closed_v=True)
    nv = len(mer)
    phi = np.pi - np.arccos((c * c - 1) / (rho * rho))
    creases = [Crease([(i * nv + j, ((i + 1) % nu) * nv + j) for i in range(nu)], phi) for j in (0, k)]
    # exact frame at vertex (0, 0): the right corner of the upper arc, normal from that arc's centre
    net = CyclidicNet(mesh, Frame(0, 0, (1.0, 0.0, c), (0.0, 1.0, 0.0)), creases)
    theta = 2 * a
    volume = 2 * np.pi * R0 * 2 * (rho ** 2 / 2 * (theta - np.sin(theta)))
    return net, volume


def inverted_random(seed=5):
    """The inverted torus piece with a random seed frame."""
    return random_frame_net(inverted_torus().mesh, seed)


#: the nets every STEP round trip is tried on (name -> constructor)
STEP_CASES = {
    "creased_random": creased_random,
    "two_creases_random": two_creases_random,
    "inverted_random": inverted_random,
    "closed_torus": closed_torus,
    "split": split_net,
    "lens": lambda: lens()[0],
}
