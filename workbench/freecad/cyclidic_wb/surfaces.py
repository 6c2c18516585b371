"""FreeCAD faces -> :class:`cyclidic_cad.remesh.BSplineSurface` (the input of principal remeshing).

FreeCAD's ``Part`` only (never OCP; the core stays free of FreeCAD): a face on a
``Part.BSplineSurface`` is read as it is (``getPoles``, ``getWeights``, ``getUKnots`` /
``getUMultiplicities``, degrees), so the B-spline is the face's own surface with its own
parameters (a periodic B-spline is cut to the face's parameter range by ``segment``: exact knot
insertion).  Any other face (planes, cylinders, cones, spheres, tori, surfaces of revolution or
extrusion, Bézier surfaces) goes through ``face.toNurbs()`` (OCCT's ``BRepBuilderAPI_NurbsConvert``):
exact for those analytic surfaces (rational B-splines; circles become rational quadratic arcs,
so parameters change for them) and the converted face's parameter curves are used for the
outline; offset and other free-form surfaces are approximated by OCCT there.

The outline of a trimmed face is its ``OuterWire`` edges' parameter curves
(``face.curveOnSurface``) sampled ``samples`` points per edge; holes are not part of it.  A face
that closes on itself (seam edges, a full cylinder or torus) raises :class:`ClosedFaceError`
unless ``closed="cut"`` (then it is taken cut open along its seam).  Lengths are FreeCAD's mm.

    from freecad.cyclidic_wb.surfaces import freecad_face_to_surface
    surface = freecad_face_to_surface(doc.getObject("Body").Shape.Faces[2], name="Body.Face3")
"""
from __future__ import annotations

import numpy as np

import Part

from cyclidic_cad.remesh.surface import BSplineSurface, SurfaceError

__all__ = ["freecad_face_to_surface", "FreeCADFaceError", "ClosedFaceError"]


class FreeCADFaceError(SurfaceError):
    """A FreeCAD face that cannot be turned into a remeshable surface (the message names it)."""


class ClosedFaceError(FreeCADFaceError):
    """A face that closes on itself (seam edges): the remesher needs an open region."""


def _period(surface, d: int):
    """The period of ``surface`` in direction ``d`` (0 = u, 1 = v) or ``None``."""
    periodic = surface.isUPeriodic() if d == 0 else surface.isVPeriodic()
    if not periodic:
        return None
    return float(surface.UPeriod() if d == 0 else surface.VPeriod())


def _closed(face) -> tuple:
    """``(closed in u, closed in v)``: seam edges and the whole closed range of the surface."""
    try:
        seams = any(e.isSeam(face) for e in face.Edges)
    except Exception:  # noqa: BLE001 - very old FreeCAD: no isSeam
        seams = False
    if not seams:
        return (False, False)
    s = face.Surface
    u0, u1, v0, v1 = face.ParameterRange
    su0, su1, sv0, sv1 = s.bounds()
    out = []
    for d, span, full, closed in ((0, u1 - u0, su1 - su0, s.isUClosed()), (1, v1 - v0, sv1 - sv0, s.isVClosed())):
        p = _period(s, d)
        total = p if p is not None else full
        out.append(bool((closed or p is not None) and np.isfinite(total) and span >= total * (1 - 1e-9)))
    return tuple(out)


def _outline(face, samples: int) -> np.ndarray:
    """``(k, 2)``: the outer wire's parameter curves on ``face``, ``samples`` points per edge,
    chained in wire order (each edge's samples turned to continue from the previous edge)."""
    wire = face.OuterWire
    edges = wire.OrderedEdges if hasattr(wire, "OrderedEdges") else wire.Edges
    chains = []
    for e in edges:
        c2, a, b = face.curveOnSurface(e)
        t = np.linspace(0.0, 1.0, samples + 1)
        pts = []
        for s in a + (b - a) * t:
            q = c2.value(float(s))
            pts.append((q.x, q.y))
        chains.append(np.array(pts))
    out = []
    prev = None
    for i, c in enumerate(chains):
        if prev is None:
            # orient the first edge towards the second
            if len(chains) > 1:
                nxt = chains[1]
                d_end = min(np.linalg.norm(nxt[[0, -1]] - c[-1], axis=1))
                d_start = min(np.linalg.norm(nxt[[0, -1]] - c[0], axis=1))
                if d_start < d_end:
                    c = c[::-1]
        elif np.linalg.norm(c[-1] - prev) < np.linalg.norm(c[0] - prev):
            c = c[::-1]
        out.append(c[:-1])
        prev = c[-1]
    return np.concatenate(out) if out else np.zeros((0, 2))


def _prepare_bspline(face, name):
    """``(Part.BSplineSurface, face whose parameter curves fit it, periods)``."""
    s = face.Surface
    if not isinstance(s, Part.BSplineSurface):
        try:
            nf = face.toNurbs().Faces
        except Exception as exc:  # noqa: BLE001 - OCCT's conversion failed
            raise FreeCADFaceError(f"{name}: FreeCAD cannot convert its {type(s).__name__} to a B-spline ({exc})",
                                   parameter="face") from None
        if len(nf) != 1 or not isinstance(nf[0].Surface, Part.BSplineSurface):
            raise FreeCADFaceError(f"{name}: face.toNurbs() gave no B-spline face for its {type(s).__name__}",
                                   parameter="face")
        face = nf[0]
        s = face.Surface
    s = s.copy()
    u0, u1, v0, v1 = face.ParameterRange
    su0, su1, sv0, sv1 = s.bounds()
    pu, pv = _period(s, 0), _period(s, 1)
    cu = pu is not None and (u1 - u0) < pu * (1 - 1e-9)
    cv = pv is not None and (v1 - v0) < pv * (1 - 1e-9)
    if cu or cv:
        s.segment(u0 if cu else su0, u1 if cu else su1, v0 if cv else sv0, v1 if cv else sv1)
    if s.isUPeriodic():
        s.setUNotPeriodic()
    if s.isVPeriodic():
        s.setVNotPeriodic()
    return s, face, (pu, pv)


def freecad_face_to_surface(face, name: str = "face", closed: str = "error", samples: int = 64) -> BSplineSurface:
    """A FreeCAD ``Part.Face`` (or a shape with exactly one face) as a
    :class:`~cyclidic_cad.remesh.BSplineSurface` in mm, trimmed by its outer wire (see the
    module text for what is exact).

    ``name`` names the face in errors and in the result (e.g. ``"Body.Face3"``); ``closed``:
    ``"error"`` (default) or ``"cut"`` for a face that closes on itself; ``samples``: outline
    points per boundary edge.  Raises :class:`FreeCADFaceError` / :class:`ClosedFaceError`.
    """
    if closed not in ("error", "cut"):
        raise FreeCADFaceError(f"{name}: closed must be 'error' or 'cut', got {closed!r}", parameter="closed")
    if int(samples) < 2:
        raise FreeCADFaceError(f"{name}: samples must be at least 2 per edge", parameter="samples")
    if not isinstance(face, Part.Face):
        faces = getattr(face, "Faces", None)
        if faces is None or len(faces) != 1:
            n = "no" if faces is None else len(faces)
            raise FreeCADFaceError(f"{name}: expected one Part.Face, got {type(face).__name__} with {n} faces",
                                   parameter="face")
        face = faces[0]
    cl = _closed(face)
    if any(cl) and closed == "error":
        dirs = " and ".join(d for d, c in zip("uv", cl) if c)
        raise ClosedFaceError(
            f"{name}: the face ({type(face.Surface).__name__}) closes on itself in {dirs} (seam edges); principal "
            "remeshing needs an open region: split the face, or pass closed='cut' to remesh it cut open along its "
            "seam", parameter="closed")
    s, pface, periods = _prepare_bspline(face, name)
    poles = np.array([[(p.x, p.y, p.z) for p in row] for row in s.getPoles()], dtype=float)
    weights = np.array(s.getWeights(), dtype=float)
    rational = bool(s.isURational() or s.isVRational())
    b0, b1, c0, c1 = s.bounds()
    lo, hi = np.array([b0, c0]), np.array([b1, c1])
    span = hi - lo
    uv = _outline(pface, int(samples))
    for d, p in enumerate(periods):  # p-curves of a periodic surface may sit a period away
        if p and len(uv):
            uv[:, d] += p * np.ceil((lo[d] - uv[:, d].min()) / p - 1e-9)
    if len(uv):
        uv = np.clip(uv, lo, hi)
        keep = np.ones(len(uv), bool)
        keep[1:] = np.linalg.norm(np.diff(uv, axis=0), axis=1) > 1e-12 * span.max()
        uv = uv[keep]
    if len(uv) < 3:
        raise FreeCADFaceError(f"{name}: its outer wire gave no parameter polygon", parameter="face")
    on_box = (np.minimum(np.abs(uv[:, 0] - b0), np.abs(uv[:, 0] - b1)) <= 1e-9 * span[0]) | \
             (np.minimum(np.abs(uv[:, 1] - c0), np.abs(uv[:, 1] - c1)) <= 1e-9 * span[1])
    fills = np.all(np.abs(np.array([uv.min(axis=0), uv.max(axis=0)]) - np.array([lo, hi])) <= 1e-9 * span)
    outline = None if (np.all(on_box) and fills) else uv
    return BSplineSurface.from_knots_mults(
        poles, s.getUKnots(), [int(m) for m in s.getUMultiplicities()], s.getVKnots(),
        [int(m) for m in s.getVMultiplicities()], int(s.UDegree), int(s.VDegree),
        weights if rational else None, outline=outline, name=name)
