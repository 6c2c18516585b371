"""Exact thickening (cyclidic_cad.offsets + cyclidic_cad.occ.thicken): valid solids whose volumes
equal closed forms computed here from plane geometry (Pappus/Steiner for torus slabs, prisms for
pitched roofs, an offset profile of circle arcs revolved for a creased torus)."""
import numpy as np
import pytest

from cyclidic_cad import Crease, CyclidicNet, Frame, QuadMesh, primitives
from cyclidic_cad.occ.solids import face_types
from cyclidic_cad.occ.thicken import thicken
from cyclidic_cad.offsets import ThickeningError, thickening

R, r = 3.0, 1.0


def torus_slab_volume(u0, u1, v0, v1, rho0, rho1):
    """Volume of {((R + p cos v) cos u, (R + p cos v) sin u, p sin v)}: p in [rho0, rho1]
    (the Jacobian is p (R + p cos v))."""
    return (u1 - u0) * (0.5 * (rho1 ** 2 - rho0 ** 2) * R * (v1 - v0)
                        + (rho1 ** 3 - rho0 ** 3) / 3.0 * (np.sin(v1) - np.sin(v0)))


def outward_sign(net):
    """+1 if the patch normals point away from the torus tube's core circle."""
    P = net.patches.evaluate([0.5], [0.5], faces=[0])[0, 0, 0]
    n = net.patches.normals([0.5], [0.5], faces=[0])[0, 0, 0]
    core = np.array([P[0], P[1], 0.0])
    core *= R / np.linalg.norm(core)
    return float(np.sign(np.dot(n, P - core)))


@pytest.mark.parametrize("side", ["positive", "negative", "centre"])
def test_torus_patch_slab_volume_steiner(side):
    u, v = (0.0, 1.4), (-0.3, 1.2)
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=5, nv=4, u_range=u, v_range=v))
    t = 0.25
    res = thicken(net, t, side)
    d0, d1 = res.thickening.levels
    s = outward_sign(net)
    expect = torus_slab_volume(*u, *v, *sorted((r + s * d0, r + s * d1)))
    assert res.is_valid() and not res.boolean
    assert abs(res.volume() - expect) < 1e-9 * expect
    kinds = face_types(res.shape)
    assert kinds.count("bspline") == len(kinds) == 2 * 20 + 2 * (5 + 4)   # every face an exact B-spline
    assert res.counts == {"bottom": 20, "top": 20, "sides": 18, "mitres": 0, "caps": 0}


def test_closed_torus_thickens_to_a_hollow_solid():
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=10, nv=8))
    t = 0.2
    res = thicken(net, t, "centre")
    expect = 2 * np.pi ** 2 * R * ((r + t / 2) ** 2 - (r - t / 2) ** 2)
    assert res.is_valid() and abs(res.volume() - expect) < 1e-9 * expect
    assert res.counts["sides"] == 0


def test_offset_past_the_focal_distance_is_refused_naming_the_face():
    net = CyclidicNet.natural(primitives.torus(R=R, r=r, nu=5, nv=4, u_range=(0, 1), v_range=(0, 1)))
    inward = "negative" if outward_sign(net) > 0 else "positive"
    with pytest.raises(ThickeningError, match="face 0: an offset of .* focal point") as err:
        thicken(net, 1.5 * r, inward)
    assert err.value.face == 0
    with pytest.raises(ThickeningError, match="thickness must be a positive"):
        thicken(net, -1.0)
    with pytest.raises(ThickeningError, match="side must be one of"):
        thicken(net, 0.1, "up")


def roof(beta, valley=False, W=2.0, L=3.0, nx=2, ny=3):
    """Two planes of slope beta meeting at a ridge (or valley) along y: rectangles, a crease of
    2 beta (ridge positive with the upward normals)."""
    xs, ys = np.linspace(-W, W, 2 * nx + 1), np.linspace(0, L, ny + 1)
    s = 1.0 if valley else -1.0
    P = np.array([[[x, y, 1 + s * abs(x) * np.tan(beta)] for y in ys] for x in xs])
    mesh = QuadMesh.from_grid(P)
    ridge = [(nx * (ny + 1) + j, nx * (ny + 1) + j + 1) for j in range(ny)]
    n = np.cross(P[1, 0] - P[0, 0], P[0, 1] - P[0, 0])
    net = CyclidicNet(mesh, Frame(0, 0, normal=n), [Crease(ridge, (-2 if valley else 2) * beta)])
    area = 2 * (W / np.cos(beta)) * L
    return net, area, L


@pytest.mark.parametrize("valley,side", [(False, "positive"), (True, "negative")])
def test_mitred_crease_prism_volume(valley, side):
    beta, t = np.radians(20), 0.3
    net, area, L = roof(beta, valley)
    res = thicken(net, t, side)
    # slabs t * area plus the mitre: a kite of area t^2 tan(beta) along the crease
    expect = t * area + L * t * t * np.tan(beta)
    assert res.is_valid() and not res.boolean
    assert abs(res.volume() - expect) < 1e-12 * expect
    assert res.counts["mitres"] == 2 * 3 and res.counts["caps"] == 2
    th = res.thickening
    # the apex of the mitre is at distance t from both offset planes' base planes
    apex = th.mitres[:, 0, 1, :, :3] / th.mitres[:, 0, 1, :, 3:]
    z_ridge = 1.0
    d = np.abs(apex[..., 2] - z_ridge)
    assert np.allclose(d, t / np.cos(beta), atol=1e-12)


def test_overlapping_crease_offsets_fuse_to_the_exact_union():
    beta, t = np.radians(20), 0.3
    net, area, L = roof(beta, valley=True)
    with pytest.raises(ThickeningError, match="edge .* overlap"):
        thicken(net, t, "positive", boolean=False)
    res = thicken(net, t, "positive")
    # the slabs overlap in the same kite
    expect = t * area - L * t * t * np.tan(beta)
    assert res.boolean and res.is_valid()
    assert abs(res.volume() - expect) < 1e-9 * expect


def _revolved_moment_sector(c, rho0, rho1, a0, a1):
    """Integral of x dA over the annular sector of centre c between radii rho0, rho1 and
    angles a0..a1 (absolute value)."""
    val = (a1 - a0) * 0.5 * (rho1 ** 2 - rho0 ** 2) * c[0] + (rho1 ** 3 - rho0 ** 3) / 3.0 * (np.sin(a1) - np.sin(a0))
    return abs(val)


def _polygon_moment(pts):
    x, y = pts[:, 0], pts[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    return abs(np.sum((x + x1) * (x * y1 - x1 * y)) / 6.0)


def test_creased_torus_volume_by_pappus():
    """A crease along a parallel of a torus grid: the net stays a surface of revolution about z,
    its meridian a chain of circle arcs that turns by phi at the crease; the slab's meridian
    section (annular sectors and the mitre kite) revolved through the grid's angle."""
    nu, nv, k, phi, t = 4, 4, 2, 0.5, 0.15
    u, v = (0.0, 1.2), (-0.6, 1.0)
    mesh = primitives.torus(R=R, r=r, nu=nu, nv=nv, u_range=u, v_range=v)
    nv1 = nv + 1
    crease = Crease([(i * nv1 + k, (i + 1) * nv1 + k) for i in range(nu)], phi)
    net = CyclidicNet.natural(mesh, [crease])
    sigma = outward_sign(net)
    vs = np.linspace(*v, nv + 1)
    pts = np.stack([R + r * np.cos(vs), r * np.sin(vs)], axis=1)      # meridian points (x, z)
    side = "positive" if phi > 0 else "negative"
    res = thicken(net, t, side)
    d0, d1 = res.thickening.levels
    cross2 = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
    moment = 0.0
    # arcs on the tube before the crease: centre (R, 0), radius r
    for j in range(k):
        a0, a1 = vs[j], vs[j + 1]
        moment += _revolved_moment_sector((R, 0.0), r + sigma * d0, r + sigma * d1, a0, a1)
    # the crease vertex: tube tangent (increasing v) and the normal
    q = pts[k]
    tau = np.array([-np.sin(vs[k]), np.cos(vs[k])])
    n = sigma * np.array([np.cos(vs[k]), np.sin(vs[k])])
    # ridge: the surface beyond turns away from the normal side
    s = 1.0 if cross2(tau, n) > 0 else -1.0
    rot = lambda vec, a: np.array([np.cos(a) * vec[0] - np.sin(a) * vec[1], np.sin(a) * vec[0] + np.cos(a) * vec[1]])  # noqa: E731
    tau2, n2 = rot(tau, -s * phi), rot(n, -s * phi)
    D = d1 if phi > 0 else d0
    m = (n + n2) / np.linalg.norm(n + n2)
    kite = np.array([q, q + D * n, q + D * m / np.cos(phi / 2), q + D * n2])
    moment += _polygon_moment(kite)
    # arcs beyond: G1 chain through the remaining meridian points
    T, N = tau2, n2
    for j in range(k, nv):
        p0, p1 = pts[j], pts[j + 1]
        c = p1 - p0
        perp = np.array([-T[1], T[0]])
        rho = np.dot(c, c) / (2 * np.dot(c, perp))            # signed radius along perp
        centre = p0 + rho * perp
        sweep = 2 * np.arctan2(cross2(T, c), np.dot(T, c))
        a0 = np.arctan2(*(p0 - centre)[::-1])
        sg = np.sign(np.dot(N, (p0 - centre)))                 # +1: normal points away from the centre
        rr = abs(rho)
        moment += _revolved_moment_sector(centre, rr + sg * d0, rr + sg * d1, a0, a0 + sweep)
        ch = c / np.linalg.norm(c)
        T = 2 * np.dot(T, ch) * ch - T                         # end tangent of the arc
        N = sg * (p1 - centre) / rr
    expect = (u[1] - u[0]) * moment
    assert res.is_valid() and not res.boolean
    assert abs(res.volume() - expect) < 1e-9 * expect
    assert res.counts["mitres"] == 2 * nu and res.counts["caps"] == 2


def test_thickening_description_sharp_crease_refused():
    net, _, _ = roof(np.radians(80))
    with pytest.raises(ThickeningError, match="too sharp for a mitre") as err:
        thickening(net, 0.1)
    assert err.value.edge is not None
