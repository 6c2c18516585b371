"""A net's shell cut at a footprint, with FreeCAD's own ``Part`` (docs/outline.md).

The footprint is any closed FreeCAD wire (a sketch, a Draft wire, a face's edges): its loops,
projected on the ``xy`` plane, are a :meth:`cyclidic_cad.outline.Outline.prism`.  The prism's
curtain (a plane per straight side, a ruled B-spline through the points of each smooth piece,
``Part.BSplineCurve.interpolate`` and ``Part.makeRuledSurface``) splits the shell
(``BOPTools.SplitAPI.slice``); the faces inside the footprint (the core's ``Outline.inside`` at
points of each face) are kept, on their exact patch surfaces.  Lengths are FreeCAD model units.
"""
from __future__ import annotations

import numpy as np

__all__ = ["footprint_outline", "trim_shell"]


def footprint_outline(shape, deflection: float | None = None):
    """The :class:`cyclidic_cad.outline.Outline` prism of the closed wires of ``shape`` (a
    shape, or a list of edges: they are sorted into wires), each discretized to ``deflection``
    (default 1/20000 of the shape's size).  ``ValueError`` if no closed wire is found."""
    import Part
    from cyclidic_cad.outline import Outline
    edges = list(shape) if isinstance(shape, (list, tuple)) else list(shape.Edges)
    if not edges:
        raise ValueError("the outline has no edges: link a closed wire (a sketch, a Draft wire, a face's edges)")
    size = max(e.BoundBox.DiagonalLength for e in edges)
    d = deflection or size / 20000.0
    loops = []
    for group in Part.sortEdges(edges):
        w = Part.Wire(group)
        if not w.isClosed():
            continue
        P = np.array([[p.x, p.y] for p in w.discretize(Deflection=d)])
        if len(P) > 1 and np.allclose(P[0], P[-1]):
            P = P[:-1]
        if len(P) >= 3:
            loops.append(P)
    if not loops:
        raise ValueError("the outline has no closed wire: close the sketch or wire that bounds the net")
    from cyclidic_cad.outline import largest_first
    return Outline.prism(*largest_first(loops), name="footprint")


def _curtain(outline, z, depth):
    import Part
    from FreeCAD import Vector
    faces = []
    for P, D, closed in (outline.at_height(z) if outline.kind == "prism" else outline).pieces():
        if not closed and len(P) == 2:
            q = [P[0] - depth * D[0], P[1] - depth * D[1], P[1] + depth * D[1], P[0] + depth * D[0]]
            faces.append(Part.Face(Part.makePolygon([Vector(*map(float, x)) for x in q] + [Vector(*map(float, q[0]))])))
            continue
        if len(P) > 200:   # a surface's densely sampled outline: the curve through about 200 of its points
            keep = np.unique(np.linspace(0, len(P) - 1, 200).round().astype(int))
            P, D = P[keep], D[keep]
        seg = np.linalg.norm(np.diff(np.vstack([P, P[:1]]) if closed else P, axis=0), axis=1)
        t = np.concatenate([[0.0], np.cumsum(seg)]) / seg.sum()
        curves = []
        for s in (-depth, depth):
            c = Part.BSplineCurve()
            c.interpolate(Points=[Vector(*map(float, x)) for x in P + s * D], PeriodicFlag=bool(closed),
                          Parameters=[float(x) for x in (t if closed else t)])
            curves.append(c.toShape())
        faces.append(Part.makeRuledSurface(*curves))
    return faces


def _face_points(face, n: int = 5) -> np.ndarray:
    """Points of ``face`` (inside its wires): a parameter grid's points the face contains, else its
    centre of mass."""
    u0, u1, v0, v1 = face.ParameterRange
    out = []
    tol = 1e-7 * max(face.BoundBox.DiagonalLength, 1e-300)
    for u in np.linspace(u0, u1, n + 2)[1:-1]:
        for v in np.linspace(v0, v1, n + 2)[1:-1]:
            p = face.Surface.value(float(u), float(v))
            if face.isInside(p, tol, True):
                out.append([p.x, p.y, p.z])
    if not out:
        c = face.CenterOfMass
        out.append([c.x, c.y, c.z])
    return np.array(out)


def trim_shell(shell, outline, edge: float | None = None):
    """``(shape, info)``: ``shell`` (a ``Part.Shell`` of a net) cut at ``outline`` (a footprint
    :class:`~cyclidic_cad.outline.Outline`, or a surface's: its curtain along the normals, one
    net ``edge`` to each side), the faces inside kept as one shell; ``info``: ``{"faces",
    "cut", "area", "valid"}``.  ``ValueError`` when nothing is inside."""
    import Part
    from BOPTools import SplitAPI
    bb = shell.BoundBox
    z = 0.5 * (bb.ZMin + bb.ZMax)
    depth = 0.5 * (bb.ZMax - bb.ZMin) + 0.05 * bb.DiagonalLength
    if outline.kind != "prism":
        depth = edge or 0.05 * bb.DiagonalLength
    tools = _curtain(outline, z, depth)
    pieces = SplitAPI.slice(shell, tools, "Split")
    faces = pieces.Faces
    pts = [_face_points(f) for f in faces]
    ins = outline.inside(np.concatenate(pts))
    kept, k = [], 0
    for f, p in zip(faces, pts):
        if ins[k:k + len(p)].mean() > 0.5:
            kept.append(f)
        k += len(p)
    if not kept:
        raise ValueError("no part of the net is inside the outline")
    out = Part.Shell(kept)
    n0 = len(shell.Faces)
    return out, {"faces": len(kept), "cut": max(0, len(faces) - n0), "area": float(out.Area),
                 "valid": bool(out.isValid())}
