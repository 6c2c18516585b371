"""Exact offsets and thickening of cyclidic nets (kernel-neutral, pure numpy).

The offset of a cyclide patch at distance ``d`` along its normal is again a cyclide patch: the
one built from the offset corners ``v_k + d n_k`` with the same frame, and it is ``x + d n(x)``
at the same ``(u, v)`` (design note §6).  Along a patch boundary arc (a curvature circle) the
normals form a cone of revolution about the arc's axis (a cylinder or a plane in the limits), so
the ruled surface between the arc's offsets at ``d0`` and ``d1`` is an exact cone, cylinder or
plane piece, a rational B-spline of degree (2, 1).

:func:`thickening` describes the shell of thickness ``t`` between the offsets at ``d0`` and
``d1 = d0 + t`` with these exact faces only:

* ``bottom`` / ``top``: the offset patches (one per net face) at ``d0`` and ``d1``;
* ``sides``: ruled faces along the mesh boundary edges between the two levels;
* ``mitres``: across a crease the two sides' offsets separate on one side (the *gap side*: the
  ``+n`` side of a ridge, ``phi > 0``, the ``-n`` side of a valley); the gap is closed by a mitre
  whose cross-section in the arc's meridian plane is the kite ``q, q + D n_X, q + D m / cos(phi/2),
  q + D n_Y`` (``m`` the unit bisector of the two normals, ``D`` the gap side's level).  The whole
  configuration turns about the arc's axis, so its two outer faces are exact cones (degree (2, 1)
  rational B-splines again) and the kite is planar where a crease ends on the boundary (``caps``).

On the other side of a crease the two offsets overlap; that side's level must be 0 (thicken a
ridge on its ``+n`` side, a valley on its ``-n`` side) for the description to be exact without
a Boolean operation — :attr:`Thickening.overlaps` lists the crease edges where it is not.

>>> import numpy as np
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.offsets import offset_patches, thickening
>>> net = CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1)))
>>> off = offset_patches(net, 0.2)                    # the torus of tube radius 1.2
>>> P = off.evaluate([0.5], [0.5])                     # (12, 1, 1, 3)
>>> x, y, z = P[..., 0], P[..., 1], P[..., 2]
>>> bool(np.allclose((np.hypot(x, y) - 3) ** 2 + z ** 2, 1.2 ** 2))
True
>>> th = thickening(net, 0.1)
>>> th.levels, len(th.sides), len(th.mitres)
((0.0, 0.1), 14, 0)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import CyclidicInputError
from .net import CyclidicNet
from .patches import PatchSet, cyclide_control_nets

__all__ = ["ThickeningError", "Thickening", "offset_patches", "offset_levels", "canonical_arcs", "thickening"]

SIDES = ("positive", "negative", "centre")


class ThickeningError(CyclidicInputError):
    """A thickness the net cannot take exactly (offset past a focal point, a crease too sharp
    for a mitre, overlapping offsets at a crease); names the face, edge or parameter."""


def offset_levels(thickness: float, side: str = "positive", offset: float | None = None) -> tuple[float, float]:
    """``(d0, d1)`` for a shell of ``thickness`` on ``side`` (``positive``: ``[0, t]`` along the
    patch normals, ``negative``: ``[-t, 0]``, ``centre``: ``[-t/2, t/2]``), or from ``offset``
    (``[offset, offset + t]``) when given."""
    t = float(thickness)
    if not (np.isfinite(t) and t > 0):
        raise ThickeningError(f"thickness must be a positive number, got {thickness!r}", parameter="thickness")
    if offset is not None:
        d0 = float(offset)
        if not np.isfinite(d0):
            raise ThickeningError(f"offset must be finite, got {offset!r}", parameter="offset")
        return d0, d0 + t
    if side not in SIDES:
        raise ThickeningError(f"side must be one of {', '.join(SIDES)}, got {side!r}", parameter="side")
    return {"positive": (0.0, t), "negative": (-t, 0.0), "centre": (-0.5 * t, 0.5 * t)}[side]


def offset_patches(net: CyclidicNet, d: float, check: bool = True) -> PatchSet:
    """The patches of ``net`` offset by ``d`` along their normals (``Pu x Pv``): one exact
    cyclide patch per face, built from the face's offset corners ``v_k + d n_k`` (``n_k`` its own
    corner normals, so across a crease the two sides separate) with the face's own frame.

    With ``check``, a face whose offset passed a focal point (its normal turned over) raises
    :class:`ThickeningError` naming it.
    """
    d = float(d)
    if d == 0.0:
        return net.patches
    quads = net.mesh.quads + d * net.corner_normals
    Q, e, f = cyclide_control_nets(quads, net.t1, net.t2)
    ps = PatchSet(Q, e, f, net.tol)
    if not check:
        return ps
    t = np.array([0.0, 0.5, 1.0])
    with np.errstate(all="ignore"):
        n0 = net.patches.normals(t, t)
        n1 = ps.normals(t, t)
        cos = np.einsum("kabc,kabc->kab", n0, n1).reshape(len(ps), -1).min(axis=1)
    bad = np.nonzero(~(cos > 0.5))[0]
    if bad.size:
        raise ThickeningError(f"face {int(bad[0])}: an offset of {d:g} passes a focal point of its patch "
                              "(a principal radius is smaller than the offset); use a smaller thickness"
                              + (f" ({bad.size} faces)" if bad.size > 1 else ""), face=int(bad[0]))
    try:
        ps.check()
    except CyclidicInputError as err:
        raise ThickeningError(f"offset {d:g}: {err}", face=err.face) from err
    return ps


def canonical_arcs(H) -> np.ndarray:
    """Homogeneous arcs ``H: (..., 3, 4)`` reparametrised to standard form (end weights 1): the
    unique parametrisation of a rational quadratic arc, in which the offsets of one curvature
    circle along its normal cone are reached at the same parameter (they turn with it about its
    axis).  Returns ``(..., 3, 4)``."""
    H = np.asarray(H, dtype=float)
    w0, w2 = H[..., 0, 3], H[..., 2, 3]
    rho = np.sqrt(w0 / w2)
    fac = np.stack([1.0 / w0, rho / w0, rho * rho / w0], axis=-1)
    return H * fac[..., None]


@dataclass
class Thickening:
    """Kernel-neutral description of an exactly thickened net (see the module doc).

    Attributes
    ----------
    net: CyclidicNet
    levels: (d0, d1)
    bottom, top: PatchSet
        Offset patches at ``d0`` and ``d1`` (``m`` each, face order of the net).
    sides: (k, 2, 3, 4) float
        Ruled side faces along the boundary edges: homogeneous arcs at ``d0`` and ``d1`` (same
        parameter = same normal line).  ``side_edges: (k,) int`` their mesh edges.
    mitres: (c, 2, 2, 3, 4) float
        Per crease edge, the two outer faces of its mitre, each a pair of canonical arcs
        ``[X_D, apex]`` and ``[apex, Y_D]``.  ``mitre_edges: (c,) int`` their mesh edges.
    caps: list of (p, 3) float
        Planar polygons closing the mitres where a crease reaches the boundary.
    overlaps: (o,) int
        Crease edges whose overlap side is not at level 0 (not representable without a Boolean
        union); empty when the description is a closed, exact shell.
    """

    net: CyclidicNet
    levels: tuple
    bottom: PatchSet
    top: PatchSet
    sides: np.ndarray
    side_edges: np.ndarray
    mitres: np.ndarray
    mitre_edges: np.ndarray
    caps: list = field(default_factory=list)
    overlaps: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def thickness(self) -> float:
        return self.levels[1] - self.levels[0]

    @property
    def n_faces(self) -> int:
        """Faces of the closed shell: 2 per patch, one per side, two per mitre, the caps."""
        return 2 * len(self.bottom) + len(self.sides) + 2 * len(self.mitres) + len(self.caps)


def _edge_rows(ps: PatchSet, faces, sides, reverse=False) -> np.ndarray:
    H = ps.edge_homogeneous()[faces, sides]
    return H[..., ::-1, :] if reverse else H


def thickening(net: CyclidicNet, thickness: float, side: str = "positive", offset: float | None = None,
               max_crease_deg: float = 150.0) -> Thickening:
    """Describe the shell of ``thickness`` of ``net`` (levels from :func:`offset_levels`).

    Raises :class:`ThickeningError` for offsets past a focal point (naming the face) and for
    creases sharper than ``max_crease_deg`` (the mitre's apex runs off to infinity as the angle
    approaches 180 degrees; names the edge).
    """
    d0, d1 = offset_levels(thickness, side, offset)
    mesh = net.mesh
    bottom = offset_patches(net, d0)
    top = offset_patches(net, d1)
    ef, es = mesh.edge_faces, mesh.edge_sides
    # boundary edges: the one face that has them
    b = mesh.boundary_edges
    bf = np.where(ef[b, 0] >= 0, ef[b, 0], ef[b, 1])
    bs = np.where(ef[b, 0] >= 0, es[b, 0], es[b, 1])
    sides = np.stack([_edge_rows(bottom, bf, bs), _edge_rows(top, bf, bs)], axis=1) if len(b) else np.zeros((0, 2, 3, 4))
    # creases
    ce = np.asarray(net.crease_edges, dtype=np.int64)
    mitres, mitre_edges, overlaps, caps = [], [], [], []
    phi = net.edge_angle
    on_boundary = set(mesh.boundary_vertices.tolist())
    for e in ce.tolist():
        a = float(phi[e])
        X, Y, sx, sy = int(ef[e, 0]), int(ef[e, 1]), int(es[e, 0]), int(es[e, 1])
        edge = tuple(int(v) for v in mesh.edges[e])
        if abs(a) > np.radians(max_crease_deg):
            raise ThickeningError(f"edge {edge[0]}-{edge[1]}: crease of {np.degrees(a):.4g} deg is too sharp for a "
                                  f"mitre (limit {max_crease_deg:g} deg)", edge=edge)
        # ridge (phi > 0): the offsets separate on the +n side; valley: on the -n side
        D, Dother = (d1, d0) if a > 0 else (d0, d1)
        if Dother != 0.0:
            overlaps.append(e)
        if D == 0.0:
            continue
        lev = top if D == d1 else bottom
        # X runs the edge lo -> hi on side sx; Y runs it hi -> lo on side sy (reversed here)
        HX = canonical_arcs(_edge_rows(lev, [X], [sx])[0])
        HY = canonical_arcs(_edge_rows(lev, [Y], [sy], reverse=True)[0])
        H0 = canonical_arcs(_edge_rows(net.patches, [X], [sx])[0])
        c2 = np.cos(0.5 * a) ** 2
        apex = H0 + ((HX - H0) + (HY - H0)) / (2.0 * c2)
        mitres.append(((HX, apex), (apex, HY)))
        mitre_edges.append(e)
        # X's side runs from its corner sx to sx + 1
        ends = (int(mesh.faces[X, sx]), int(mesh.faces[X, (sx + 1) % 4]))
        for k, v in ((0, ends[0]), (2, ends[1])):
            if v in on_boundary:
                pts = [H0[k, :3] / H0[k, 3], HX[k, :3] / HX[k, 3], apex[k, :3] / apex[k, 3], HY[k, :3] / HY[k, 3]]
                caps.append(np.array(pts))
    mitres = np.asarray(mitres, dtype=float).reshape(-1, 2, 2, 3, 4)
    return Thickening(net, (d0, d1), bottom, top, sides, np.asarray(b, dtype=np.int64), mitres,
                      np.asarray(mitre_edges, dtype=np.int64), caps,
                      np.asarray(overlaps, dtype=np.int64))
