"""Exactly circular quad meshes from classical surfaces.

Every primitive here is a *reflection sweep*: a profile polyline is carried from one position to
the next by a reflection (or, equivalently inside the profile's plane, a rotation about a line
of that plane).  A quad joining two consecutive positions of two consecutive profile points is
then symmetric in a plane, hence an isosceles trapezoid, hence circular — exactly, whatever the
numbers.  Surfaces of revolution (all axes the same line), moulding surfaces (parallel axes: the
profile's plane rolls on a cylinder) and Monge surfaces (any axes: it rolls on a developable)
are the three cases of seed ``000_*`` §3.1.2.

Grids are u along the sweep, v along the profile; faces are oriented so that the normal
``(P_u x P_v)`` of a surface of revolution points away from its axis for a profile traversed
upwards at positive radius.

>>> from cyclidic_cad import primitives
>>> m = primitives.torus(R=3, r=1, nu=12, nv=8)
>>> m.n_faces, m.is_closed, bool(m.circularity_residuals().max() < 1e-12)
(96, True, True)
"""
from __future__ import annotations

import numpy as np

from .errors import CyclidicInputError
from .mesh import QuadMesh

__all__ = [
    "revolution",
    "torus",
    "sphere",
    "cylinder",
    "cone",
    "moulding",
    "monge",
    "reflection_sweep",
]


def _angles(n: int, rng, closed: bool):
    if n < 1:
        raise CyclidicInputError("a grid needs at least one face in each direction", parameter="n")
    a0, a1 = rng
    return np.linspace(a0, a1, n, endpoint=False) if closed else np.linspace(a0, a1, n + 1)


def _is_full_turn(rng) -> bool:
    return bool(np.isclose(abs(rng[1] - rng[0]), 2 * np.pi, rtol=0, atol=1e-12))


def revolution(meridian, angles, *, closed: bool | None = None, axis_origin=(0.0, 0.0, 0.0)) -> QuadMesh:
    """Surface of revolution about the z axis.

    ``meridian: (k, 2)`` points ``(r, z)``; ``angles: (l,)`` rotation angles (radians).  With
    ``closed=True`` (the default when the angles span a full turn, the last one omitted) the grid
    wraps around.  Quads are isosceles trapezoids: exactly circular.
    """
    mer = np.asarray(meridian, dtype=float)
    ang = np.asarray(angles, dtype=float)
    if mer.ndim != 2 or mer.shape[1] != 2 or len(mer) < 2:
        raise CyclidicInputError("meridian must be (k >= 2, 2) points (r, z)", parameter="meridian")
    if closed is None:
        closed = len(ang) > 2 and np.isclose((ang[1] - ang[0]) * len(ang), 2 * np.pi)
    c, s = np.cos(ang), np.sin(ang)
    pts = np.stack([mer[None, :, 0] * c[:, None], mer[None, :, 0] * s[:, None],
                    np.broadcast_to(mer[None, :, 1], (len(ang), len(mer)))], axis=-1)
    pts = pts + np.asarray(axis_origin, dtype=float)
    return QuadMesh.from_grid(pts, closed_u=bool(closed))


def torus(R: float = 3.0, r: float = 1.0, nu: int = 16, nv: int = 12, u_range=(0.0, 2 * np.pi),
          v_range=(0.0, 2 * np.pi)) -> QuadMesh:
    """Torus grid along parallels (u, about the z axis) and meridians (v).

    ``X(u, v) = ((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``; full ranges close the
    grid in that direction.
    """
    if not (R > 0 and r > 0):
        raise CyclidicInputError("torus radii must be positive", parameter="R, r")
    cu, cv = _is_full_turn(u_range), _is_full_turn(v_range)
    v = _angles(nv, v_range, cv)
    u = _angles(nu, u_range, cu)
    mer = np.stack([R + r * np.cos(v), r * np.sin(v)], axis=1)
    pts = np.stack([mer[None, :, 0] * np.cos(u)[:, None], mer[None, :, 0] * np.sin(u)[:, None],
                    np.broadcast_to(mer[None, :, 1], (len(u), len(v)))], axis=-1)
    return QuadMesh.from_grid(pts, closed_u=cu, closed_v=cv)


def sphere(radius: float = 1.0, nu: int = 16, nv: int = 8, u_range=(0.0, 2 * np.pi),
           latitude_range=(-np.pi / 3, np.pi / 3)) -> QuadMesh:
    """Sphere grid along parallels and meridians between two latitudes (the poles, where
    quads would become triangles, are left out)."""
    if not radius > 0:
        raise CyclidicInputError("sphere radius must be positive", parameter="radius")
    lo, hi = latitude_range
    if not (-np.pi / 2 < lo < hi < np.pi / 2):
        raise CyclidicInputError("latitudes must satisfy -pi/2 < lo < hi < pi/2 (poles are singular)",
                                 parameter="latitude_range")
    lat = np.linspace(lo, hi, nv + 1)
    mer = np.stack([radius * np.cos(lat), radius * np.sin(lat)], axis=1)
    cu = _is_full_turn(u_range)
    return revolution(mer, _angles(nu, u_range, cu), closed=cu)


def cylinder(radius: float = 1.0, height: float = 1.0, nu: int = 16, nv: int = 4,
             u_range=(0.0, 2 * np.pi)) -> QuadMesh:
    """Cylinder grid (circles and rulings)."""
    if not (radius > 0 and height != 0):
        raise CyclidicInputError("cylinder needs radius > 0 and height != 0", parameter="radius, height")
    z = np.linspace(0.0, height, nv + 1)
    mer = np.stack([np.full_like(z, radius), z], axis=1)
    cu = _is_full_turn(u_range)
    return revolution(mer, _angles(nu, u_range, cu), closed=cu)


def cone(r0: float = 1.0, r1: float = 0.5, height: float = 1.0, nu: int = 16, nv: int = 4,
         u_range=(0.0, 2 * np.pi)) -> QuadMesh:
    """Cone (frustum) grid from radius ``r0`` at ``z = 0`` to ``r1`` at ``z = height``."""
    if not (r0 > 0 and r1 > 0 and height != 0 and r0 != r1):
        raise CyclidicInputError("cone needs r0, r1 > 0, r0 != r1 and height != 0 (the apex is singular)",
                                 parameter="r0, r1, height")
    z = np.linspace(0.0, height, nv + 1)
    mer = np.stack([r0 + (r1 - r0) * z / height, z], axis=1)
    cu = _is_full_turn(u_range)
    return revolution(mer, _angles(nu, u_range, cu), closed=cu)


def reflection_sweep(profile, planes, *, closed: bool = False) -> QuadMesh:
    """The most general primitive: ``profile: (k, 3)`` carried by successive reflections.

    ``planes``: a sequence of ``(point, normal)`` pairs; position ``i + 1`` of the profile is
    the mirror image of position ``i`` in plane ``i``.  Every quad is symmetric in its plane, so
    circular.  ``closed`` joins the last position to the first (only meaningful when the
    reflections bring the profile back).
    """
    prof = np.asarray(profile, dtype=float)
    rows = [prof]
    for point, normal in planes:
        nrm = np.asarray(normal, dtype=float)
        nrm = nrm / np.linalg.norm(nrm)
        cur = rows[-1]
        d = (cur - np.asarray(point, dtype=float)) @ nrm
        rows.append(cur - 2.0 * d[:, None] * nrm)
    if closed:
        rows = rows[:-1]
    return QuadMesh.from_grid(np.stack(rows), closed_u=closed)


def _roll(profile_xz, lines, angles):
    """Carry a profile in the xz-plane by successive rotations about lines of its own plane.

    ``lines``: ``(k, 2, 2)``: for each step a point ``(x, z)`` and a direction ``(dx, dz)`` in the
    *moving* plane's coordinates; ``angles: (k,)``.
    """
    prof = np.asarray(profile_xz, dtype=float)
    if prof.ndim != 2 or prof.shape[1] != 2 or len(prof) < 2:
        raise CyclidicInputError("profile must be (k >= 2, 2) points (x, z)", parameter="profile")
    # moving frame: origin o, in-plane axes ex (profile x), ez (profile z)
    o = np.zeros(3)
    ex = np.array([1.0, 0.0, 0.0])
    ez = np.array([0.0, 0.0, 1.0])
    rows = []

    def place():
        return o + prof[:, :1] * ex + prof[:, 1:] * ez

    rows.append(place())
    for (pt, dr), ang in zip(lines, angles):
        p = o + pt[0] * ex + pt[1] * ez
        d = dr[0] * ex + dr[1] * ez
        d = d / np.linalg.norm(d)

        def rot(x, _d=d, _a=ang):
            c, s = np.cos(_a), np.sin(_a)
            return c * x + s * np.cross(_d, x) + (1 - c) * np.dot(_d, x) * _d
        o = p + rot(o - p)
        ex, ez = rot(ex), rot(ez)
        rows.append(place())
    return np.stack(rows)


def moulding(profile, radii, angles, *, closed: bool = False) -> QuadMesh:
    """Discrete moulding surface: a profile ``(k, 2)`` (``(x, z)``, in a vertical plane) whose
    plane rolls on a vertical cylinder.

    Step ``i`` rotates the plane by ``angles[i]`` about the vertical line ``x = radii[i]`` of the
    plane (so a constant radius gives a surface of revolution, varying radii a cylinder of
    varying curvature as the directrix; seed ``000_*`` §3.1.2, Mesnil et al.).
    """
    radii = np.broadcast_to(np.asarray(radii, dtype=float), np.shape(angles))
    lines = [((float(rx), 0.0), (0.0, 1.0)) for rx in radii]
    pts = _roll(profile, lines, np.asarray(angles, dtype=float))
    if closed:
        pts = pts[:-1]
    return QuadMesh.from_grid(pts, closed_u=closed)


def monge(profile, lines, angles, *, closed: bool = False) -> QuadMesh:
    """Discrete Monge surface: a profile ``(k, 2)`` in a plane that rolls on a developable.

    Step ``i`` rotates the plane by ``angles[i]`` about the line ``lines[i] = ((x, z), (dx, dz))``
    given in the moving plane's own coordinates (the developable's ruling).  Parallel lines give
    a moulding surface, one fixed line a surface of revolution.
    """
    lines = [tuple(map(tuple, np.asarray(ln, dtype=float))) for ln in lines]
    pts = _roll(profile, lines, np.asarray(angles, dtype=float))
    if closed:
        pts = pts[:-1]
    return QuadMesh.from_grid(pts, closed_u=closed)
