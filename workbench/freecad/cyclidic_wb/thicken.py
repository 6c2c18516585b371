"""Exact thick shells of cyclidic nets as FreeCAD ``Part`` solids (App side, no OCP).

The same construction as :mod:`cyclidic_cad.occ.thicken`, through FreeCAD's own ``Part`` API:
:func:`cyclidic_cad.offsets.thickening` describes the shell (pure numpy) and this module turns
every piece into an exact face:

* ``bottom`` / ``top``: the offset cyclide patches, rational biquadratic ``Part.BSplineSurface``;
* ``sides`` and ``mitres``: the ruled surface between two arcs run at the same parameter (the
  normal cone of a curvature circle, a cylinder or a plane in the limits), a rational
  ``Part.BSplineSurface`` of degree (2, 1);
* ``caps``: planar polygons where a mitred crease meets the boundary.

The faces are made on their natural bounds and sewn (``Shape.sewShape``); nothing is
approximated.  Creases whose offsets overlap at a nonzero level (a ridge thickened on its
``-n`` side, a valley on its ``+n`` side) are built as one exact solid per smooth region
between the creases, mitred up to the crease's bisector cone, and fused with ``Part``'s Boolean
union (as the OCP version does).

Example (inside FreeCAD; lengths in mm)::

    from cyclidic_cad import CyclidicNet, primitives
    from freecad.cyclidic_wb.thicken import thick_solid
    net = CyclidicNet.natural(primitives.torus(R=3000, r=1000, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1)))
    solid, counts = thick_solid(net, 100.0)      # solid.isValid(), counts["sides"] == 14
"""
from __future__ import annotations

import numpy as np

import Part

from .shapes import bspline_surface, vec

__all__ = ["ruled_nurbs", "thick_solid", "thick_faces", "SIDES"]

#: the ``ThicknessSide`` choices (``cyclidic_cad.offsets.offset_levels``)
SIDES = ["positive", "negative", "centre"]


def _arc_spans(H, tol) -> int:
    """Fewest uniform spans (1, 2, 4, ...) in which the homogeneous arc ``H: (3, 4)`` has
    positive weights (the rule of ``cyclidic_cad.occ.faces.arc_spans``)."""
    from cyclidic_cad.patches import subdivide
    n = 1
    for _ in range(tol.max_split_depth + 2):
        w = H[:, 3] if n == 1 else subdivide(np.repeat(H[:, None, :], 3, axis=1), n, 1)[:, 0, 3]
        if np.all(w > tol.weight * np.abs(w).max()):
            return n
        n *= 2
    raise ValueError("an arc of the thick shell passes through infinity (its weights cannot be made positive)")


def ruled_nurbs(Ha, Hb, tol):
    """The exact ruled surface between homogeneous arcs ``Ha, Hb: (3, 4)`` run at the same
    parameter, ``S(t, s) = (1 - s) Ha(t) + s Hb(t)`` homogeneous, as a
    :class:`cyclidic_cad.NurbsSurface` of degree (2, 1) on ``[0, 1]^2`` (split uniformly along
    ``t`` where a weight is not positive)."""
    from cyclidic_cad.patches import NurbsSurface, subdivide
    Ha, Hb = np.asarray(Ha, dtype=float), np.asarray(Hb, dtype=float)
    n = max(_arc_spans(Ha, tol), _arc_spans(Hb, tol))
    rows = [subdivide(np.repeat(H[:, None, :], 3, axis=1), n, 1)[:, 0] if n > 1 else H for H in (Ha, Hb)]
    H = np.stack(rows, axis=1)                       # (2n + 1, 2, 4)
    w = H[..., 3]
    return NurbsSurface(H[..., :3] / w[..., None], w, np.linspace(0.0, 1.0, n + 1),
                        np.array([3] + [2] * (n - 1) + [3]), np.array([0.0, 1.0]), np.array([2, 2]), 2, 1)


def _face(ns):
    return Part.Face(bspline_surface(ns))


def _cap(points):
    pts = [vec(p) for p in np.asarray(points, dtype=float)]
    return Part.Face(Part.makePolygon(pts + [pts[0]]))


def _patch_faces(ps, faces=None):
    idx = range(len(ps)) if faces is None else faces
    return [_face(ps.nurbs(int(i))) for i in idx]


def thick_faces(th):
    """The faces of a closed exact shell ``th`` (a :class:`cyclidic_cad.offsets.Thickening`
    without overlaps) and their counts per kind."""
    tol = th.net.tol
    bottom = _patch_faces(th.bottom)
    top = _patch_faces(th.top)
    sides = [_face(ruled_nurbs(a, b, tol)) for a, b in th.sides]
    mitres = [_face(ruled_nurbs(a, b, tol)) for pair in th.mitres for a, b in pair]
    caps = [_cap(c) for c in th.caps]
    counts = {"bottom": len(bottom), "top": len(top), "sides": len(sides), "mitres": len(mitres), "caps": len(caps)}
    return bottom + top + sides + mitres + caps, counts


def _solid_from_faces(faces, tol: float, where: str):
    """Sew ``faces`` into closed shells and make the solid (outer shell outward, cavities
    inward)."""
    from cyclidic_cad.offsets import ThickeningError
    sewn = Part.Compound(faces)
    sewn.sewShape(tol)
    shells = list(sewn.Shells)
    free = sum(1 for e in sewn.Edges if len(sewn.ancestorsOfType(e, Part.Face)) < 2)
    if free or not shells or not all(s.isClosed() for s in shells):
        raise ThickeningError(f"{where}: the thick shell does not close ({free} free edges)")
    solids = [Part.Solid(sh) for sh in shells]
    vols = [s.Volume for s in solids]
    order = np.argsort(-np.abs(vols)).tolist()
    oriented = []
    for k, i in enumerate(order):
        sh = shells[i]
        if (k == 0) != (vols[i] > 0):       # outer shell: positive volume; cavities: negative
            sh = sh.reversed()
        oriented.append(sh)
    if len(oriented) == 1:
        return Part.Solid(oriented[0])
    return Part.makeSolid(Part.makeCompound(oriented))


def _regions(net) -> np.ndarray:
    """``(m,) int``: smooth region of every face (faces joined across non-crease edges)."""
    return net.mesh.face_components(net.crease_of_edge >= 0)


def _boolean_solid(th, tol: float):
    """One exact solid per smooth region, mitred up to the creases' bisector cones, fused."""
    from cyclidic_cad.offsets import ThickeningError, canonical_arcs
    net = th.net
    mesh = net.mesh
    d0, d1 = th.levels
    region = _regions(net)
    ef, es = mesh.edge_faces, mesh.edge_sides
    on_boundary = set(mesh.boundary_vertices.tolist())
    b_face = np.where(ef[th.side_edges, 0] >= 0, ef[th.side_edges, 0], ef[th.side_edges, 1])
    counts = {"bottom": 0, "top": 0, "sides": 0, "mitres": 0, "caps": 0}

    def rows(ps, f, s, rev):
        H = ps.edge_homogeneous()[f, s]
        return canonical_arcs(H[::-1] if rev else H)

    solids = []
    for r in range(int(region.max()) + 1):
        fs = np.nonzero(region == r)[0].tolist()
        faces = _patch_faces(th.bottom, fs) + _patch_faces(th.top, fs)
        counts["bottom"] += len(fs)
        counts["top"] += len(fs)
        for (a, b), f in zip(th.sides, b_face.tolist()):
            if region[f] == r:
                faces.append(_face(ruled_nurbs(a, b, net.tol)))
                counts["sides"] += 1
        for e in net.crease_edges.tolist():
            X, Y = int(ef[e, 0]), int(ef[e, 1])
            if region[X] != r and region[Y] != r:
                continue
            phi = float(net.edge_angle[e])
            D, Dother = (d1, d0) if phi > 0 else (d0, d1)
            own = X if region[X] == r else Y
            sx, sy = int(es[e, 0]), int(es[e, 1])
            levD = th.top if D == d1 else th.bottom
            levO = th.top if Dother == d1 else th.bottom
            H0 = rows(net.patches, X, sx, False)
            HX, HY = rows(levD, X, sx, False), rows(levD, Y, sy, True)
            Hown = HX if own == X else HY
            HO = rows(levO, X, sx, False) if own == X else rows(levO, Y, sy, True)
            apex = H0 + ((HX - H0) + (HY - H0)) / (2.0 * np.cos(0.5 * phi) ** 2)
            pieces = ([(Hown, apex), (apex, H0)] if D != 0.0 else []) + ([(H0, HO)] if Dother != 0.0 else [])
            faces += [_face(ruled_nurbs(a, b, net.tol)) for a, b in pieces]
            counts["mitres"] += len(pieces)
            ends = (int(mesh.faces[X, sx]), int(mesh.faces[X, (sx + 1) % 4]))
            for k, v in ((0, ends[0]), (2, ends[1])):
                if v in on_boundary and D != 0.0:
                    pt = lambda H: H[k, :3] / H[k, 3]  # noqa: E731
                    faces.append(_cap([pt(H0), pt(apex), pt(Hown)]))
                    counts["caps"] += 1
        solids.append(_solid_from_faces(faces, tol, f"thicken region {r}"))
    if len(solids) == 1:
        return solids[0], counts
    fused = solids[0].fuse(solids[1:], tol)
    res = fused.Solids
    if len(res) != 1:
        raise ThickeningError(f"thicken: the Boolean union of the {len(solids)} regions between the creases gave "
                              f"{len(res)} solids")
    return res[0], counts


def thick_solid(net, thickness: float, side: str = "positive", offset=None, tolerance=None):
    """The exact ``Part.Solid`` of ``net`` thickened by ``thickness`` (model units, mm in FreeCAD).

    ``side``: ``positive`` (``[0, t]`` along the patch normals), ``negative`` or ``centre``;
    ``offset`` (the lower level) overrides it.  Returns ``(solid, counts)`` with the faces built
    per kind.  Raises :class:`cyclidic_cad.offsets.ThickeningError` (a ``CyclidicInputError``)
    for an offset past a focal point (naming the face), a crease too sharp for a mitre (naming
    the edge), a shell that does not close or an invalid solid.
    """
    from cyclidic_cad.offsets import ThickeningError, thickening
    th = thickening(net, thickness, side, offset)
    tol = float(tolerance) if tolerance is not None else 1e-6 * min(1.0, net.mesh.scale)
    if len(th.overlaps) == 0:
        faces, counts = thick_faces(th)
        solid = _solid_from_faces(faces, tol, "thicken")
    else:
        solid, counts = _boolean_solid(th, tol)
    if not solid.isValid():
        raise ThickeningError("thicken: the thick solid is not valid (Part's shape check)")
    return solid, counts
