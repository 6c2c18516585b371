"""FreeCAD faces -> BSplineSurface (freecad.cyclidic_wb.surfaces), measured against FreeCAD's own
evaluation: ``face.Surface.value`` / ``getDN`` at the same parameters where the face is a B-spline
(and on ``face.toNurbs()`` for a torus), distances to the torus, FreeCAD's curvatures, outline
points against the face's outer wire, areas."""
import math

import numpy as np

import fc_harness as H

R, r = 30.0, 10.0


def fc_derivatives(surface, u, v):
    """``(k, 6, 3)`` from FreeCAD: value, getDN (1,0), (0,1), (2,0), (1,1), (0,2)."""
    out = []
    for a, b in zip(u, v):
        a, b = float(a), float(b)
        vs = [surface.value(a, b)] + [surface.getDN(a, b, i, j) for i, j in ((1, 0), (0, 1), (2, 0), (1, 1), (0, 2))]
        out.append([(w.x, w.y, w.z) for w in vs])
    return np.array(out)


def random_params(s, n, seed):
    rng = np.random.default_rng(seed)
    (u0, u1), (v0, v1) = s.domain
    return u0 + (u1 - u0) * rng.random(n), v0 + (v1 - v0) * rng.random(n)


def evaluation_errors(s, surface, size, n=30, seed=0):
    """Largest relative errors (point, first, second derivatives) against ``surface``."""
    u, v = random_params(s, n, seed)
    ours, theirs = s.derivatives(u, v), fc_derivatives(surface, u, v)
    errs = [float(np.abs(ours[:, 0] - theirs[:, 0]).max() / size)]
    for ks in ((1, 2), (3, 4, 5)):
        scale = max(float(np.linalg.norm(theirs[:, ks], axis=-1).max()), 1e-300)
        errs.append(float(np.abs(ours[:, ks] - theirs[:, ks]).max() / scale))
    return errs


def principal(d):
    n = np.cross(d[:, 1], d[:, 2])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    E, F, G = (np.einsum("ki,ki->k", d[:, a], d[:, b]) for a, b in ((1, 1), (1, 2), (2, 2)))
    L, M, N = (np.einsum("ki,ki->k", d[:, a], n) for a in (3, 4, 5))
    I = np.stack([np.stack([E, F], -1), np.stack([F, G], -1)], -2)
    II = np.stack([np.stack([L, M], -1), np.stack([M, N], -1)], -2)
    return np.sort(np.linalg.eigvals(np.linalg.solve(I, II)).real, axis=1), n


def on_surface_errors(s, face, size, n=20, seed=1):
    """Parametrisation-free: distance to the face's surface (FreeCAD's projection), normal
    angle (sin), principal curvatures against FreeCAD's ``curvature``."""
    surf = face.Surface
    u, v = random_params(s, n, seed)
    d = s.derivatives(u, v)
    k, nrm = principal(d)
    dist, ang, kerr = [], [], []
    from FreeCAD import Vector
    for i, p in enumerate(d[:, 0]):
        a, b = surf.parameter(Vector(*p))
        q = surf.value(a, b)
        dist.append(math.dist((q.x, q.y, q.z), p) / size)
        nn = surf.normal(a, b)
        nn = np.array([nn.x, nn.y, nn.z])
        ang.append(float(np.linalg.norm(np.cross(nrm[i], nn))))
        kf = np.array([surf.curvature(a, b, "Min"), surf.curvature(a, b, "Max")])
        if np.dot(nrm[i], nn) < 0:
            kf = np.sort(-kf)
        kerr.append(float(np.abs(k[i] - kf).max() / max(np.abs(kf).max(), 1.0 / size)))
    return [max(dist), max(ang), max(kerr)]


def outline_errors(s, face, size):
    """Largest distance / size from outline points (mapped through the surface) to the outer wire."""
    import Part
    from FreeCAD import Vector
    pts = s.points(s.outline[:, 0], s.outline[:, 1])
    wire = face.OuterWire
    return max(Part.Vertex(Vector(*p)).distToShape(wire)[0] for p in pts[:: max(1, len(pts) // 40)]) / size


def torus_truth(s, placement, n=20, seed=2):
    """Distance to the torus and principal curvatures against 1/r, cos(phi)/(R + r cos(phi))."""
    u, v = random_params(s, n, seed)
    d = s.derivatives(u, v)
    inv = placement.inverse()
    from FreeCAD import Vector
    loc = np.array([tuple(inv.multVec(Vector(*p))) for p in d[:, 0]])
    rho = np.hypot(loc[:, 0], loc[:, 1])
    dist = np.abs(np.hypot(rho - R, loc[:, 2]) - r) / R
    cosphi = (rho - R) / r
    want = np.sort(np.abs(np.stack([np.full_like(cosphi, 1 / r), cosphi / (R + r * cosphi)], 1)), axis=1)
    k, _ = principal(d)
    got = np.sort(np.abs(k), axis=1)
    return float(dist.max()), float((np.abs(got - want) / (1 / r)).max())


def main(p):
    import FreeCAD
    import Part
    from FreeCAD import Placement, Rotation, Vector
    from freecad.cyclidic_wb.surfaces import ClosedFaceError, freecad_face_to_surface

    res = {}
    place = Placement(Vector(5, -3, 2), Rotation(Vector(0.3, -0.2, 1.0), 35))

    # a rational B-spline (degree 3 x 2) near z = x y, placed
    nu, nv = 6, 5
    xs, ys = np.linspace(-10, 10, nu), np.linspace(-8, 8, nv)
    poles = [[Vector(float(x), float(y), float(0.05 * x * y)) for y in ys] for x in xs]
    rng = np.random.default_rng(7)
    weights = [[float(w) for w in row] for row in 0.7 + 0.6 * rng.random((nu, nv))]
    bs = Part.BSplineSurface()
    bs.buildFromPolesMultsKnots(poles, [4, 2, 4], [3, 2, 3], [0.0, 0.4, 1.0], [0.0, 0.5, 1.0],
                                False, False, 3, 2, weights)
    bface = bs.toShape()
    bface.Placement = place
    size = bface.BoundBox.DiagonalLength
    s = freecad_face_to_surface(bface, name="bspline")
    res["bspline"] = {"rational": bool(s.rational), "outline": s.outline is not None,
                      "eval": evaluation_errors(s, bface.Surface, size),
                      "eval_derivative_at": _face_derivative_errors(s, bface, size),
                      "on": on_surface_errors(s, bface, size), "area": [s.area(n=300), bface.Area]}

    # the B-spline face cut by a cylinder: trimmed
    cyl = Part.makeCylinder(6.0, 200, place.multVec(Vector(1, 0.5, -100)), place.Rotation.multVec(Vector(0, 0, 1)))
    tface = bface.common(cyl).Faces[0]
    s = freecad_face_to_surface(tface, name="trimmed bspline")
    res["trimmed_bspline"] = {"outline": None if s.outline is None else len(s.outline),
                              "eval": evaluation_errors(s, tface.Surface, size),
                              "on": on_surface_errors(s, tface, size), "boundary": outline_errors(s, tface, size),
                              "area": [s.area(n=300), tface.Area], "type": type(tface.Surface).__name__}

    # a torus patch, placed, trimmed by a cylinder along its normal
    tor = Part.Toroid()
    tor.MajorRadius, tor.MinorRadius = R, r
    patch = tor.toShape(0.2, 1.5, -1.0, 2.0)
    patch.Placement = place
    c = patch.Surface.value(0.85, 0.5)
    nrm = patch.Surface.normal(0.85, 0.5)
    cyl = Part.makeCylinder(8.0, 100, c - nrm * 50, nrm)
    trim = patch.common(cyl).Faces[0]
    tsize = trim.BoundBox.DiagonalLength
    for key, f in (("torus_patch", patch), ("trimmed_torus", trim)):
        s = freecad_face_to_surface(f, name=key)
        nurbs = f.toNurbs().Faces[0]
        fsize = f.BoundBox.DiagonalLength
        res[key] = {"type": type(f.Surface).__name__, "rational": bool(s.rational),
                    "outline": None if s.outline is None else len(s.outline),
                    "eval_nurbs": evaluation_errors(s, nurbs.Surface, fsize),
                    "on": on_surface_errors(s, f, fsize), "torus": torus_truth(s, place),
                    "area": [s.area(n=300), f.Area]}
        if s.outline is not None:
            res[key]["boundary"] = outline_errors(s, f, fsize)
    res["tsize"] = tsize

    # a whole torus closes on itself
    full = Part.makeTorus(R, r).Faces[0]
    try:
        freecad_face_to_surface(full, name="Torus.Face1")
        res["closed_error"] = None
    except ClosedFaceError as e:
        res["closed_error"] = str(e)
        from cyclidic_cad.errors import CyclidicInputError
        res["closed_is_input_error"] = isinstance(e, CyclidicInputError)
    s = freecad_face_to_surface(full, name="Torus.Face1", closed="cut")
    res["cut_torus"] = {"outline": s.outline is not None, "torus": torus_truth(s, Placement()),
                        "area": [s.area(n=300), full.Area]}
    try:
        freecad_face_to_surface(Part.makeBox(1, 1, 1), name="Box")
        res["box_error"] = None
    except ValueError as e:
        res["box_error"] = str(e)
    return res


def _face_derivative_errors(s, face, size, n=10, seed=4):
    """First derivatives against ``face.derivative1At`` (x_u, x_v) and x_uu, x_vv against
    ``face.derivative2At`` (FreeCAD 0.20 gives these two)."""
    u, v = random_params(s, n, seed)
    d = s.derivatives(u, v)
    e1, e2 = 0.0, 0.0
    s1 = max(float(np.linalg.norm(d[:, 1:3], axis=-1).max()), 1e-300)
    s2 = max(float(np.linalg.norm(d[:, 3:], axis=-1).max()), 1e-300)
    for i, (a, b) in enumerate(zip(u, v)):
        du, dv = face.derivative1At(float(a), float(b))
        duu, dvv = face.derivative2At(float(a), float(b))[:2]
        e1 = max(e1, float(np.abs(np.array([tuple(du), tuple(dv)]) - d[i, 1:3]).max()) / s1)
        e2 = max(e2, float(np.abs(np.array([tuple(duu), tuple(dvv)]) - d[i, [3, 5]]).max()) / s2)
    return [e1, e2, s2]


H.run(main)
