"""Built-in designs: the nets behind ``templates/`` and ``cyclidic-cad build NAME``.

Each design is a function of a few named parameters that returns a :class:`DesignResult`: the
net specification (mesh, seed frame, creases, unit) plus what the design claims about itself
(span, rise, crease angles, the exact surfaces some faces lie on), so that tests can measure the
built net against those claims instead of trusting them.

* ``marignane_hangar`` — Esquillan's Marignane hangars (seed ``000_*`` §5.3): a row of
  torus-shaped shells (one torus strip per shell) whose valleys, where neighbouring shells meet,
  are creases; the valley circles span ``span`` between springings at ``z = 0`` and rise ``rise``.
* ``peanut`` — a torus segment (a surface of revolution) inverted into a two-lobed "peanut"
  (Fig. 4).
* ``creased_vault`` — a vault on a moulding surface whose pointed profile gives a single crease
  along the crown (Fig. 7).
* ``four_patch_crease`` — the 2 x 2 generalized net of Fig. 6 (four patches, one crease).
* ``sphere_shells`` — sails cut from spheres of one radius (Sydney Opera House, §4.3): each
  sail is two spherical halves meeting at a ridge; neighbouring sails meet at valleys.

Everything here is pure numpy (it runs in FreeCAD's Python too).

>>> from cyclidic_cad import designs
>>> r = designs.build("four_patch_crease")
>>> r.spec.mesh.n_faces, len(r.spec.creases)
(4, 1)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import primitives
from .creases import Crease
from .errors import CyclidicInputError
from .frames import Frame
from .mesh_io import NetSpec

__all__ = ["Parameter", "Design", "DesignResult", "DESIGNS", "names", "get", "build", "coerce"]


@dataclass(frozen=True)
class Parameter:
    """A design parameter: name, default value (its type is the parameter's type), meaning."""

    name: str
    default: object
    doc: str
    minimum: float | None = None
    maximum: float | None = None


@dataclass
class DesignResult:
    """What a design builds.

    ``spec``: the :class:`~cyclidic_cad.mesh_io.NetSpec`; ``claims``: named quantities the
    design promises (``span``, ``rise``, ``crease_angles_rad`` ...); ``surface_distance``: when
    the faces lie on known exact surfaces, a function ``(points (k, ..., 3), faces (k,)) ->
    distances (k, ...)`` from each point to its face's surface (None otherwise); ``panels``:
    suggested panel counts per patch ``(nu, nv)``; ``view``: camera for pictures
    (``azimuth``, ``elevation`` in degrees, see :mod:`cyclidic_cad.render`).
    """

    spec: NetSpec
    claims: dict = field(default_factory=dict)
    surface_distance: object = None
    panels: tuple = (4, 4)
    view: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Design:
    name: str
    summary: str
    parameters: tuple
    function: object

    def defaults(self) -> dict:
        return {p.name: p.default for p in self.parameters}

    def build(self, **overrides) -> DesignResult:
        values = self.defaults()
        for key, val in overrides.items():
            if key not in values:
                raise CyclidicInputError(
                    f"design {self.name!r} has no parameter {key!r} (parameters: {', '.join(values)})",
                    parameter=key)
            values[key] = coerce(self, key, val)
        res = self.function(**values)
        res.spec.name = self.name
        return res


def coerce(design: Design, key: str, value):
    """Convert ``value`` (e.g. a command-line string) to the parameter's type and check its range."""
    p = next(p for p in design.parameters if p.name == key)
    kind = type(p.default)
    try:
        if kind is bool:
            if isinstance(value, str):
                low = value.strip().lower()
                if low not in ("1", "0", "true", "false", "yes", "no"):
                    raise ValueError
                v = low in ("1", "true", "yes")
            else:
                v = bool(value)
        elif kind is int:
            v = int(value) if not isinstance(value, str) else int(value.strip())
            if isinstance(value, float) and value != int(value):
                raise ValueError
        else:
            v = float(value)
    except (TypeError, ValueError):
        raise CyclidicInputError(f"parameter {key!r} of {design.name!r} must be {kind.__name__}, got {value!r}",
                                 parameter=key) from None
    if kind is not bool:
        if not math.isfinite(v):
            raise CyclidicInputError(f"parameter {key!r} must be finite, got {value!r}", parameter=key)
        if p.minimum is not None and v < p.minimum:
            raise CyclidicInputError(f"parameter {key!r} must be >= {p.minimum}, got {v}", parameter=key)
        if p.maximum is not None and v > p.maximum:
            raise CyclidicInputError(f"parameter {key!r} must be <= {p.maximum}, got {v}", parameter=key)
    return v


# ---------------------------------------------------------------------- helpers
@dataclass(frozen=True)
class _Arc:
    """Arc of the meridian plane ``(r, z)``: centre ``(cr, cz)``, radius ``rho``, angles
    ``a0 -> a1`` (point ``(cr + rho cos a, cz + rho sin a)``)."""

    cr: float
    cz: float
    rho: float
    a0: float
    a1: float

    def point(self, a):
        a = np.asarray(a, dtype=float)
        return np.stack([self.cr + self.rho * np.cos(a), self.cz + self.rho * np.sin(a)], axis=-1)

    def normal(self, a):
        """Surface normal in the meridian plane for a profile run from ``a0`` to ``a1`` (the
        orientation of :func:`primitives.revolution`: ``(T_z, -T_r)``)."""
        s = 1.0 if self.a1 > self.a0 else -1.0
        return s * np.array([math.cos(a), math.sin(a)])


def _revolved_arcs(arcs, per_arc, angles, basis, origin):
    """A revolution mesh whose meridian is a chain of circular arcs, placed in the world.

    ``basis: (3, 3)`` columns ``e1, e2, e3`` (right-handed; ``e3`` the axis), ``origin`` a
    point of the axis.  Local point ``(r cos th, r sin th, z)`` -> ``origin + B @ local``.
    Returns ``(mesh, frame, creases, face_arc (m,), junction_angles [(index, phi)])``: a crease
    on every junction parallel with its exact signed angle (positive = ridge).
    """
    B = np.asarray(basis, dtype=float)
    o = np.asarray(origin, dtype=float)
    angles = np.asarray(angles, dtype=float)
    pts, arc_of_seg, junctions = [], [], []
    for k, arc in enumerate(arcs):
        a = np.linspace(arc.a0, arc.a1, per_arc + 1)
        p = arc.point(a)
        if k:
            junctions.append(len(pts) - 1)
            p = p[1:]
        pts.extend(p.tolist())
        arc_of_seg.extend([k] * per_arc)
    mer = np.array(pts)
    local = primitives.revolution(mer, angles, closed=False)
    mesh = local.with_vertices(local.vertices @ B.T + o)
    nv = len(mer)
    rows = len(angles) - 1
    face_arc = np.tile(np.array(arc_of_seg), rows)  # face (i, j) = i * (nv - 1) + j

    def world_normal(arc, a, th):
        nr, nz = arc.normal(a)
        return B @ np.array([nr * math.cos(th), nr * math.sin(th), nz])

    th0 = float(angles[0])
    a_seed = arcs[0].a0
    frame = Frame(0, 0, world_normal(arcs[0], a_seed, th0), B @ np.array([-math.sin(th0), math.cos(th0), 0.0]))
    creases, jangles = [], []
    for k, J in enumerate(junctions):
        # X = face (i, J) (the arc after the junction) runs (i, J) -> (i+1, J): t along +theta
        nX = world_normal(arcs[k + 1], arcs[k + 1].a0, th0)
        nY = world_normal(arcs[k], arcs[k].a1, th0)
        t = B @ np.array([-math.sin(th0), math.cos(th0), 0.0])
        phi = math.atan2(float(np.dot(np.cross(nX, nY), t)), float(np.dot(nX, nY)))
        edges = [(i * nv + J, (i + 1) * nv + J) for i in range(rows)]
        creases.append(Crease(edges, phi))
        jangles.append((J, phi))
    return mesh, frame, creases, face_arc, jangles


def _arc_distance(arcs, face_arc, basis, origin):
    B = np.asarray(basis, dtype=float)
    o = np.asarray(origin, dtype=float)
    cr = np.array([a.cr for a in arcs])
    cz = np.array([a.cz for a in arcs])
    rho = np.array([a.rho for a in arcs])

    def dist(points, faces):
        q = (np.asarray(points, dtype=float) - o) @ B  # local coordinates
        k = face_arc[np.asarray(faces)]
        shape = (len(k),) + (1,) * (q.ndim - 2)
        r = np.hypot(q[..., 0], q[..., 1])
        return np.abs(np.hypot(r - cr[k].reshape(shape), q[..., 2] - cz[k].reshape(shape)) - rho[k].reshape(shape))
    return dist


# ---------------------------------------------------------------------- designs
def marignane_hangar(span=101.5, rise=20.0, shells=6, shell_width=10.0, wave_depth=1.2, faces_across=3,
                     faces_along=8) -> DesignResult:
    """Juxtaposed torus shells; valleys (creases) on circles of span ``span`` and rise ``rise``.

    World axes: x across the span, y along the row of shells, z up.  The valley circles have
    radius ``Rv = (span^2/4 + rise^2) / (2 rise)`` about the line ``x = 0, z = rise - Rv``; shell
    ``k`` occupies ``k w <= y <= (k+1) w`` and its cross-section is an arc of sagitta
    ``wave_depth`` above the valleys: revolved about that line it is a torus strip.
    """
    if rise >= span / 2:
        raise CyclidicInputError("rise must be less than half the span (the valley arc is less than a half circle)",
                                 parameter="rise")
    if faces_along % 2:
        raise CyclidicInputError("faces_along must be even (a vertex row at the crown)", parameter="faces_along")
    Rv = (span * span / 4 + rise * rise) / (2 * rise)
    alpha = math.asin(span / 2 / Rv)
    w, f = shell_width, wave_depth
    if not f < w / 2:
        raise CyclidicInputError("wave_depth must be less than half the shell width", parameter="wave_depth")
    rho = (w * w / 4 + f * f) / (2 * f)
    arcs = []
    for k in range(shells):
        cz = (k + 0.5) * w
        cr = Rv - (rho - f)
        half = math.atan2(w / 2, rho - f)
        arcs.append(_Arc(cr, cz, rho, -half, half))
    basis = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])  # e1 = z, e2 = x, e3 = y (columns)
    origin = np.array([0.0, 0.0, rise - Rv])
    th = np.linspace(-alpha, alpha, faces_along + 1)
    mesh, frame, creases, face_arc, jang = _revolved_arcs(arcs, faces_across, th, basis, origin)
    # every crease has the same valley angle: -2 * atan2(w/2, rho - f)... as measured above
    claims = {"span": span, "rise": rise, "shells": shells, "valley_radius": Rv,
              "crease_angles_rad": [phi for _, phi in jang],
              "tori": [(a.cr, a.rho) for a in arcs]}
    return DesignResult(NetSpec(mesh, frame, creases, "m"), claims, _arc_distance(arcs, face_arc, basis, origin),
                        panels=(3, 2), view={"azimuth": -30.0, "elevation": 15.0})


def sphere_shells(sphere_radius=75.0, ridge_height=60.0, sail_length=24.0, sails=3, faces_per_half=3,
                  faces_around=8) -> DesignResult:
    """Sails cut from spheres of radius ``sphere_radius`` (all the same, as in Utzon's solution).

    The axis is the x axis; sail ``s`` is centred at ``x_s``; its half ``x < x_s`` lies on the
    sphere centred at ``x_s + a``, the other half on the sphere centred at ``x_s - a``, with
    ``a = sqrt(R^2 - ridge_height^2)``: the halves meet at a ridge circle of radius
    ``ridge_height`` (a pointed arch), neighbouring sails at valley circles.  Revolved through
    ``0 <= theta <= pi`` the shells stand on the plane ``z = 0``.
    """
    R = sphere_radius
    if not 0 < ridge_height < R:
        raise CyclidicInputError("ridge_height must be between 0 and sphere_radius", parameter="ridge_height")
    a = math.sqrt(R * R - ridge_height * ridge_height)
    if not a + sail_length / 2 < R:
        raise CyclidicInputError("sail_length too long: the spheres would close on the axis before the sail ends "
                                 f"(need sail_length < {2 * (R - a):.6g})", parameter="sail_length")
    arcs = []
    for s in range(sails):
        xs = (s - (sails - 1) / 2) * sail_length
        for lo, hi, c in ((xs - sail_length / 2, xs, xs + a), (xs, xs + sail_length / 2, xs - a)):
            arcs.append(_Arc(0.0, c, R, math.asin((lo - c) / R), math.asin((hi - c) / R)))
    basis = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # e1 = y, e2 = z, e3 = x
    th = np.linspace(0.0, math.pi, faces_around + 1)
    mesh, frame, creases, face_arc, jang = _revolved_arcs(arcs, faces_per_half, th, basis, np.zeros(3))
    claims = {"sphere_radius": R, "ridge_height": ridge_height, "sails": sails,
              "crease_angles_rad": [phi for _, phi in jang],
              "sphere_centres_x": [a_.cz for a_ in arcs]}
    return DesignResult(NetSpec(mesh, frame, creases, "m"), claims, _arc_distance(arcs, face_arc, basis, np.zeros(3)),
                        panels=(2, 2))


def _pointed_arch(span, crease):
    """Offset ``e`` of the two arcs' centres from the crown line for a pointed arch of span
    ``span`` whose halves meet at the crown with normals ``crease`` apart; returns ``(e, rho, h)``."""
    tau = math.tan(crease / 2)
    e = span * tau * (tau + math.sqrt(tau * tau + 1)) / 2
    rho = span / 2 + e
    return e, rho, math.sqrt(rho * rho - e * e)


def creased_vault(span=16.0, crease_deg=30.0, sweep_deg=70.0, inner_radius=30.0, outer_radius=45.0,
                  faces_per_half=3, faces_along=8) -> DesignResult:
    """A pointed vault swept along a plan curve of varying curvature: a moulding surface whose
    profile is two circular arcs meeting at the crown at ``crease_deg`` (the single crease).

    The profile plane rolls about vertical lines at ``radii`` from ``inner_radius`` to
    ``outer_radius`` (its own coordinates), through ``sweep_deg`` in all: a doubly curved vault
    whose crown is a crease with a constant angle, a ridge.
    """
    phi = math.radians(crease_deg)
    if not 0 < phi < math.radians(120):
        raise CyclidicInputError("crease_deg must be in (0, 120)", parameter="crease_deg")
    for key, val in (("inner_radius", inner_radius), ("outer_radius", outer_radius)):
        if not val > span / 2:
            raise CyclidicInputError(f"{key} must exceed half the span ({span / 2:g})", parameter=key)
    e, rho, h = _pointed_arch(span, phi)
    # left half: centre (+e, 0), from (-span/2, 0) up to the crown; right half mirrored
    aL0, aL1 = math.pi, math.atan2(h, -e)
    aR0, aR1 = math.atan2(h, e), 0.0
    left = _Arc(e, 0.0, rho, aL0, aL1)
    right = _Arc(-e, 0.0, rho, aR0, aR1)
    prof = np.vstack([left.point(np.linspace(aL0, aL1, faces_per_half + 1)),
                      right.point(np.linspace(aR0, aR1, faces_per_half + 1))[1:]])
    prof[faces_per_half] = (0.0, h)
    steps = faces_along
    radii = np.linspace(inner_radius, outer_radius, steps)
    angles = np.full(steps, math.radians(sweep_deg) / steps)
    # the profile's x runs across the vault: roll about lines at x = radius (profile at x < radius)
    mesh = primitives.moulding(prof, radii, -angles)
    # orientation: normals up (away from the vault's inside)
    q = mesh.quads[0]
    nrm = np.cross(q[1] - q[0], q[3] - q[0])
    centroid = mesh.vertices.mean(axis=0)
    if np.dot(nrm, q[0] - centroid) < 0:
        mesh = type(mesh)(mesh.vertices, mesh.faces[:, ::-1])
    J = faces_per_half
    nv = 2 * faces_per_half + 1
    edges = [(i * nv + J, (i + 1) * nv + J) for i in range(steps)]
    creases = [Crease(edges, phi)]
    from .fairness import natural_frame
    frame = natural_frame(mesh, 0)
    claims = {"crease_angles_rad": [phi]}
    return DesignResult(NetSpec(mesh, frame, creases, "m"), claims, None, panels=(3, 3))


def four_patch_crease(crease_deg=30.0, R=4.0, r=2.0, u_extent=0.9, v_extent=1.2) -> DesignResult:
    """Fig. 6: a 3 x 3 circular mesh on a torus (four faces) with one crease through the middle
    vertex; the two patches on the seed side lie on the torus, the other two are the cyclides the
    crease rule gives."""
    if not 0 < r < R:
        raise CyclidicInputError("need 0 < r < R", parameter="r")
    u_range, v_range = (-u_extent / 2, u_extent / 2), (-v_extent / 2, v_extent / 2)
    mesh = primitives.torus(R=R, r=r, nu=2, nv=2, u_range=u_range, v_range=v_range)
    phi = math.radians(crease_deg)
    # the middle meridian (u index 1) from boundary to boundary: vertices (1, 0)-(1, 1)-(1, 2)
    creases = [Crease([(3, 4), (4, 5)], phi)]
    u0, v0 = u_range[0], v_range[0]
    n = np.array([math.cos(v0) * math.cos(u0), math.cos(v0) * math.sin(u0), math.sin(v0)])
    t = np.array([-math.sin(u0), math.cos(u0), 0.0])
    frame = Frame(0, 0, n, t)

    def dist(points, faces):
        p = np.asarray(points, dtype=float)
        rr = np.hypot(p[..., 0], p[..., 1])
        return np.abs(np.hypot(rr - R, p[..., 2]) - r)
    claims = {"crease_angles_rad": [phi], "torus_faces": [0, 1]}  # faces (0, 0), (0, 1): the seed side
    return DesignResult(NetSpec(mesh, frame, creases, "m"), claims, dist, panels=(4, 4))


def peanut(equator=3.0, thickness=1.0, latitude_deg=86.0, power=9.0, faces_around=16, faces_along=16) -> DesignResult:
    """An oblate spheroid (a surface of revolution) inverted about its centre into a peanut.

    The meridian is the ellipse ``(equator cos t, thickness sin t)``, ``|t| <= latitude_deg``
    (the poles, where quads would become triangles, are left out), revolved about its short axis.
    Inversion about the centre with power ``power`` maps it to a hippopede of revolution: the
    equator (the farthest circle) becomes the waist, the flat caps become the two lobes, the
    lobe tips stay open.  Turned so that the peanut lies along the x axis.  The net is the
    spheroid's natural net, inverted exactly (:func:`cyclidic_cad.mobius.invert_net`).
    """
    from .mobius import invert_net, rotate
    from .net import CyclidicNet
    if not 0 < thickness < equator:
        raise CyclidicInputError("need 0 < thickness < equator (an oblate spheroid)", parameter="thickness")
    if not 0 < latitude_deg < 90:
        raise CyclidicInputError("latitude_deg must be in (0, 90)", parameter="latitude_deg")
    tmax = math.radians(latitude_deg)
    t = np.linspace(-tmax, tmax, faces_along + 1)
    mer = np.stack([equator * np.cos(t), thickness * np.sin(t)], axis=1)
    ang = np.linspace(0.0, 2 * math.pi, faces_around, endpoint=False)
    spheroid = primitives.revolution(mer, ang, closed=True)
    net = invert_net(CyclidicNet.natural(spheroid), centre=(0.0, 0.0, 0.0), k=power)
    net = rotate(net, (0.0, 1.0, 0.0), math.pi / 2)
    R = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # the same rotation

    def dist(points, faces):
        """Distance of points to the inverted spheroid (first order, through the inversion)."""
        p = np.asarray(points, dtype=float) @ R  # back to the spheroid's frame (z = short axis)
        r2 = np.sum(p * p, axis=-1, keepdims=True)
        q = power * p / r2
        g = (q[..., 0] ** 2 + q[..., 1] ** 2) / equator ** 2 + q[..., 2] ** 2 / thickness ** 2 - 1.0
        grad = 2 * np.sqrt((q[..., 0] ** 2 + q[..., 1] ** 2) / equator ** 4 + q[..., 2] ** 2 / thickness ** 4)
        return np.abs(g) / grad * (power / r2[..., 0])
    claims = {"waist_radius": power / equator, "inversion_power": power,
              "lobe_radius": _hippopede_lobe(equator, thickness, power, tmax)}
    return DesignResult(NetSpec(net.mesh, net.frame, [], "m"), claims, dist, panels=(1, 1))


def _hippopede_lobe(b, a, k, tmax):
    """Largest distance from the axis of the inverted spheroid (its lobes), sampled finely."""
    t = np.linspace(-tmax, tmax, 20001)
    r, z = b * np.cos(t), a * np.sin(t)
    return float(np.max(k * r / (r * r + z * z)))


def _p(name, default, doc, lo=None, hi=None):
    return Parameter(name, default, doc, lo, hi)


DESIGNS = {d.name: d for d in (
    Design("marignane_hangar", "Esquillan's Marignane hangars: torus shells, 101.5 m span, 20 m rise, creased valleys",
           (_p("span", 101.5, "span of the valley arcs between springings (m)", 1e-6),
            _p("rise", 20.0, "rise of the valley arcs (m)", 1e-6),
            _p("shells", 6, "number of juxtaposed shells", 1, 200),
            _p("shell_width", 10.0, "width of one shell (m)", 1e-6),
            _p("wave_depth", 1.2, "sagitta of a shell's cross-section above its valleys (m)", 1e-6),
            _p("faces_across", 3, "mesh faces across one shell", 1, 100),
            _p("faces_along", 8, "mesh faces along the span (even)", 2, 400)),
           marignane_hangar),
    Design("peanut", "an oblate spheroid (surface of revolution) inverted into the peanut of Fig. 4",
           (_p("equator", 3.0, "equatorial radius of the spheroid", 1e-6),
            _p("thickness", 1.0, "polar half-axis of the spheroid (< equator)", 1e-6),
            _p("latitude_deg", 86.0, "meridian from -latitude to +latitude (deg; the poles stay open)", 1.0, 89.0),
            _p("power", 9.0, "inversion power k (the waist radius is k / equator)", 1e-9),
            _p("faces_around", 16, "faces around the axis", 3, 400),
            _p("faces_along", 16, "faces along the meridian", 1, 400)),
           peanut),
    Design("creased_vault", "a doubly curved pointed vault with a single crease along its crown (Fig. 7)",
           (_p("span", 16.0, "span of the pointed profile (m)", 1e-6),
            _p("crease_deg", 30.0, "crease angle at the crown (deg, ridge)", 1e-6, 119.0),
            _p("sweep_deg", 70.0, "plan angle swept by the vault (deg)", 1e-3, 300.0),
            _p("inner_radius", 30.0, "rolling radius at the first end (m)", 1e-6),
            _p("outer_radius", 45.0, "rolling radius at the last end (m)", 1e-6),
            _p("faces_per_half", 3, "faces on each side of the crown", 1, 100),
            _p("faces_along", 8, "faces along the vault", 1, 400)),
           creased_vault),
    Design("four_patch_crease", "the four-patch generalized cyclidic net of Fig. 6 (one crease)",
           (_p("crease_deg", 30.0, "crease angle (deg; positive = ridge)", -120.0, 120.0),
            _p("R", 4.0, "torus major radius", 1e-6), _p("r", 2.0, "torus minor radius", 1e-6),
            _p("u_extent", 0.9, "angle covered along the parallels (rad)", 1e-6, 3.0),
            _p("v_extent", 1.2, "angle covered along the meridians (rad)", 1e-6, 3.0)),
           four_patch_crease),
    Design("sphere_shells", "sails cut from spheres of one radius, ridges and valleys (Sydney Opera House)",
           (_p("sphere_radius", 75.0, "radius of every sphere (m)", 1e-6),
            _p("ridge_height", 60.0, "height of each sail's ridge (m)", 1e-6),
            _p("sail_length", 24.0, "length of one sail along the axis (m)", 1e-6),
            _p("sails", 3, "number of sails", 1, 50),
            _p("faces_per_half", 3, "faces across each spherical half", 1, 100),
            _p("faces_around", 8, "faces around the axis", 1, 400)),
           sphere_shells),
)}


def names() -> list:
    return list(DESIGNS)


def get(name: str) -> Design:
    try:
        return DESIGNS[name]
    except KeyError:
        import difflib
        close = difflib.get_close_matches(name, DESIGNS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise CyclidicInputError(f"unknown template {name!r}{hint} (templates: {', '.join(DESIGNS)})",
                                 parameter="source") from None


def build(name: str, **overrides) -> DesignResult:
    """Build design ``name`` with parameters overridden (values may be strings)."""
    return get(name).build(**overrides)
