"""Fabrication parts closing the openings of a net (:mod:`cyclidic_cad.openings`): cap panels.

A spherical cap that shares an opening's boundary arcs is tangent to the net along the whole
loop (Joachimsthal, see :mod:`cyclidic_cad.openings.caps`), so at every panel vertex on the loop
the net's node axis is the cap sphere's normal: the radial line through the sphere's centre
``c``.  Two parts follow from this, both exact:

* **planar cap panels** (``kind="planar"``, the default): triangles fanned from the cap's pole
  ``c + R n`` to consecutive panel vertices of the loop (the panel layout's own vertices, which
  lie on the exact arcs, hence on the sphere).  Every triangle is planar, its vertices are on
  the sphere (so it is circular), and its node axes are radial: any two meet at ``c``, so the
  nodes are torsion-free.  Offsetting along radial axes by ``d`` is the homothety about ``c`` of
  ratio ``(R + s d) / R`` (``s = +1`` when the net's normal points away from ``c``): the offset
  panels stay planar and parallel, so each panel solid is a frustum of a pyramid with apex ``c``
  whose side faces are planes through ``c``.  They share the loop's vertices and node axes with
  the net's panels: the layout stays watertight around the opening.
* **a curved cap panel** (``kind="curved"``): one doubly curved panel between the cap sphere
  offset by the panel offsets (two concentric spheres, exact), bounded by the radial cones over
  the exact boundary arcs.  Its boundary is the arcs, not the panel layout's chords: it meets
  the net's planar panels up to the chords' sagitta (:attr:`CapParts.sagitta`, reported).

Pure numpy; :mod:`cyclidic_cad.occ.caps` turns the curved panel into an OCCT solid, and
:func:`cyclidic_cad.occ.solids.planar_solid` the planar ones.

The frustum of a planar cap panel is closed and consistently oriented: each of its edges is used
once in each direction by :data:`CAP_PANEL_FACES`.

>>> from cyclidic_cad.fabrication.caps import CAP_PANEL_FACES
>>> edges = [(f[i], f[(i + 1) % len(f)]) for f in CAP_PANEL_FACES for i in range(len(f))]
>>> len(edges), sorted(edges) == sorted((b, a) for a, b in edges)
(18, True)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..openings.caps import loop_sides
from .solids import FabricationError, PlanarSolids

__all__ = ["CapShell", "CapParts", "CAP_PANEL_FACES", "cap_parts", "loop_panel_vertices"]

#: faces of a triangular cap-panel frustum (vertices 0-2 bottom, 3-5 top; outward)
CAP_PANEL_FACES = ((0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5))
CAP_PANEL_FACE_NAMES = ("bottom", "top", "side0", "side1", "side2")


@dataclass(frozen=True)
class CapShell:
    """The curved cap panel of one opening, kernel-neutral.

    ``centre: (3,)``, ``radius``: the cap sphere; ``sign``: +1 when the node axes (the net's
    normal side) point away from ``centre``; ``arcs: (L, 3, 3)`` start, middle and end point of
    every boundary arc on the cap sphere, in loop order; ``lower < upper``: offsets along the node
    axes.  :attr:`radii` are the two concentric spheres bounding it."""

    name: str
    centre: np.ndarray
    radius: float
    sign: float
    arcs: np.ndarray
    lower: float
    upper: float

    @property
    def radii(self) -> tuple:
        a, b = self.radius + self.sign * self.lower, self.radius + self.sign * self.upper
        return (min(a, b), max(a, b))

    def arcs_at(self, d: float) -> np.ndarray:
        """``(L, 3, 3)``: the boundary arcs offset by ``d`` along the radial axes (a homothety)."""
        k = (self.radius + self.sign * d) / self.radius
        return self.centre + k * (self.arcs - self.centre)


@dataclass
class CapParts:
    """Cap parts of every opening.

    Attributes
    ----------
    kind: ``"planar"`` or ``"curved"``.
    panels: PlanarSolids or None — the planar cap panels (triangular frusta, ``vertices (k, 6, 3)``).
    panel_opening: (k,) int — the opening of each planar panel.
    panel_axes: (k, 3, 3) float — the radial node axis at each base corner.
    shells: list[CapShell] — the curved panels (``kind="curved"``).
    loops: list of (n_i,) int — per opening, the panel-layout vertices along its loop (in order).
    axis_mismatch: float — largest angle (rad) between the net's node axis and the cap's radial
        axis at a loop vertex (0 for an exact cap; the optimisation's residual otherwise).
    sagitta: float — largest distance between a boundary arc and the panel chord under it.
    """

    kind: str
    panels: PlanarSolids | None
    panel_opening: np.ndarray
    panel_axes: np.ndarray
    shells: list
    loops: list
    axis_mismatch: float
    sagitta: float
    data: dict = field(default_factory=dict)

    def report(self) -> dict:
        out = {"kind": self.kind, "axis_mismatch_rad": self.axis_mismatch, "sagitta": self.sagitta,
               "loop_vertices": [len(v) for v in self.loops]}
        if self.panels is not None:
            out.update({"panels": len(self.panels), "max_planarity": float(self.panels.planarity().max()),
                        "min_volume": float(self.panels.volumes().min())})
        else:
            out.update({"shells": len(self.shells)})
        return out


def loop_panel_vertices(layout, opening) -> np.ndarray:
    """``(n,) int``: the panel-layout vertices along ``opening.loop``, in the loop's order (the
    net's loop vertices and the panel vertices between them)."""
    mesh = layout.net.mesh
    fs, ss = loop_sides(mesh, opening)      # side ss[i] of fs[i] runs loop[i + 1] -> loop[i]
    out = []
    for f, s in zip(fs.tolist(), ss.tolist()):
        ids = layout.grid_ids[f]
        nu, nv = ids.shape[0] - 1, ids.shape[1] - 1
        side = {0: ids[:, 0], 1: ids[nu, :], 2: ids[::-1, nv], 3: ids[0, ::-1]}[s]   # corner s -> s+1
        out.append(side[::-1][:-1])         # loop[i] -> loop[i + 1], without the end
    return np.concatenate(out).astype(np.int64)


def _arc_middles(net, opening):
    """``(L, 3, 3)``: start, middle, end of every boundary arc in loop order (exact patch points)."""
    fs, ss = loop_sides(net.mesh, opening)
    t = np.broadcast_to(np.array([1.0, 0.5, 0.0]), (len(fs), 3))   # reversed: loop[i] -> loop[i+1]
    P, _ = net.patches.side_samples(fs, ss, t)
    return P


def cap_parts(model, openings, caps, kind: str = "planar") -> CapParts:
    """The cap parts of ``openings`` (the :class:`~cyclidic_cad.openings.Opening` list of the net
    of ``model: FabricationModel``) closed by ``caps`` (the matching spherical
    :class:`~cyclidic_cad.openings.Cap` list), between the panels' offsets
    ``[panel_offset, panel_offset + panel_thickness]``.

    Raises :class:`~cyclidic_cad.fabrication.FabricationError` naming the opening for a planar
    cap (no exact panels: a planar cap is a single flat panel, use the net's panels) or an offset
    through the sphere's centre.
    """
    if kind not in ("planar", "curved"):
        raise FabricationError(f"cap panels must be 'planar' or 'curved', got {kind!r}", parameter="cap_panels")
    lay = model.layout
    spec = model.spec
    lo, hi = spec.panel_offset, spec.panel_offset + spec.panel_thickness
    V = lay.mesh.vertices
    verts, axes, owner, loops, shells = [], [], [], [], []
    mismatch, sag = 0.0, 0.0
    for i, (o, cap) in enumerate(zip(openings, caps)):
        where = int(o.centres[0])
        if cap.kind != "sphere":
            raise FabricationError(f"the cap of the opening at vertex {where} is a {cap.kind}: cap panels need a "
                                   "sphere (build the openings with caps='sphere')", vertex=where)
        c, R = np.asarray(cap.centre, float), float(cap.radius)
        ring = loop_panel_vertices(lay, o)
        loops.append(ring)
        P = V[ring]
        radial = (P - c) / np.linalg.norm(P - c, axis=1, keepdims=True)
        sign = 1.0 if float(np.mean(np.einsum("ij,ij->i", radial, lay.vertex_axes[ring]))) > 0 else -1.0
        ax = sign * radial
        va = lay.vertex_axes[ring]
        ang = np.arctan2(np.linalg.norm(np.cross(ax, va), axis=1), np.einsum("ij,ij->i", ax, va))
        mismatch = max(mismatch, float(ang.max()))
        for d in (lo, hi):
            if not R + sign * d > 0:
                raise FabricationError(f"the panel offset {d:g} passes the centre of the cap sphere of the opening at "
                                       f"vertex {where} (radius {R:.4g})", vertex=where, parameter="panel_offset")
        arcs = _arc_middles(lay.net, o)
        # sagitta: arc middles against the chords of the panel layout along each arc
        chords = np.r_[P, P[:1]]
        seg_a, seg_b = chords[:-1], chords[1:]
        mids = arcs[:, 1]
        ab = seg_b - seg_a
        tt = np.clip(np.einsum("kij,ij->ki", mids[:, None] - seg_a[None], ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
        dist = np.linalg.norm(mids[:, None] - (seg_a[None] + tt[..., None] * ab[None]), axis=2).min(axis=1)
        sag = max(sag, float(dist.max()))
        if kind == "curved":
            shells.append(CapShell(f"cap_{i}", c, R, sign, arcs, lo, hi))
            continue
        pole_dir = P.mean(axis=0) - c
        pole = c + R * pole_dir / np.linalg.norm(pole_dir)
        n = len(ring)
        A, B = P, np.roll(P, -1, axis=0)
        tri = np.stack([np.broadcast_to(pole, A.shape), A, B], axis=1)            # (n, 3, 3)
        up = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        flip = np.einsum("ij,j->i", up, sign * pole_dir) < 0
        tri[flip] = tri[flip][:, [0, 2, 1]]
        verts.append(tri)
        axes.append(sign * (tri - c) / np.linalg.norm(tri - c, axis=2, keepdims=True))
        owner.append(np.full(n, i))
    if kind == "curved":
        return CapParts("curved", None, np.zeros(0, np.int64), np.zeros((0, 3, 3)), shells, loops, mismatch, sag)
    tri = np.concatenate(verts) if verts else np.zeros((0, 3, 3))
    ax = np.concatenate(axes) if axes else np.zeros((0, 3, 3))
    own = np.concatenate(owner) if owner else np.zeros(0, np.int64)
    return CapParts("planar", _frusta(tri, own, openings, caps, lo, hi), own, ax, [], loops, mismatch, sag)


def _frusta(tri, owner, openings, caps, lo, hi) -> PlanarSolids:
    """Triangular frusta with apex at the cap sphere's centre between offsets ``lo < hi``."""
    k = len(tri)
    C = np.stack([np.asarray(caps[int(i)].centre, float) for i in owner]) if k else np.zeros((0, 3))
    R = np.array([float(caps[int(i)].radius) for i in owner])
    pole = tri[:, 0]
    sign = np.sign(np.einsum("ij,ij->i", np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), pole - C))
    Vs = np.empty((k, 6, 3))
    planes = np.empty((k, 5, 4))
    for slot, d in ((0, lo), (1, hi)):
        f = (R + sign * d) / R
        Vs[:, 3 * slot:3 * slot + 3] = C[:, None] + f[:, None, None] * (tri - C[:, None])
    nb = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nb /= np.linalg.norm(nb, axis=1, keepdims=True)
    planes[:, 0, :3] = -nb
    planes[:, 0, 3] = np.einsum("ij,ij->i", -nb, Vs[:, 0])
    planes[:, 1, :3] = nb
    planes[:, 1, 3] = np.einsum("ij,ij->i", nb, Vs[:, 3])
    for s in range(3):
        a, b = tri[:, s], tri[:, (s + 1) % 3]
        n = np.cross(b - a, sign[:, None] * (a - C))       # plane through C, a, b; outward
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        planes[:, 2 + s, :3] = n
        planes[:, 2 + s, 3] = np.einsum("ij,ij->i", n, C)
    names = []
    count = {}
    for i in owner.tolist():
        names.append(f"cap{i}_panel{count.get(i, 0)}")
        count[i] = count.get(i, 0) + 1
    ps = PlanarSolids("cap_panel", names, Vs, CAP_PANEL_FACES, planes, CAP_PANEL_FACE_NAMES)
    vol = ps.volumes()
    if k and not (vol > 0).all():
        j = int(np.nonzero(~(vol > 0))[0][0])
        where = int(openings[int(owner[j])].centres[0])
        raise FabricationError(f"cap panel {names[j]} of the opening at vertex {where} has no positive volume",
                               vertex=where)
    ps.data = {"area": 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1),
               "thickness": np.full(k, hi - lo), "volume": vol}
    return ps
