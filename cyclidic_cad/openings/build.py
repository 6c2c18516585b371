"""From a quad mesh with irregular vertices to one cyclidic net with n-sided openings and caps.

:func:`build_openings` removes the star of every irregular vertex
(:func:`~cyclidic_cad.openings.topology.make_openings`), circularizes the opened mesh with the
frame-closure (holonomy) condition around every opening added to the optimisation (and, with
``caps=``, the condition that each opening's boundary arcs lie on one sphere or plane), builds the
:class:`~cyclidic_cad.CyclidicNet` (whose own closure check then passes) and reports, per
opening, the closure residual (measured on the net's own frames) and the cap with its gap.

The seed frame of a face is its corner 0 with the face's normal side:

>>> import numpy as np
>>> from cyclidic_cad import primitives
>>> mesh = primitives.torus(R=3, r=1, nu=4, nv=3, u_range=(0, 1), v_range=(0, 1))
>>> f = seed_frame(mesh, 2)
>>> f.face, f.vertex == int(mesh.faces[2, 0]), round(float(np.linalg.norm(f.normal)), 12)
(2, True, 1.0)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CyclidicInputError
from ..frames import Frame
from ..net import CyclidicNet
from ..optimize import circularize
from ..tolerance import DEFAULT_TOLERANCE, Tolerance
from .caps import CAP_KINDS, CapConstraint, fit_cap
from .holonomy import HolonomyConstraint, loop_factors
from .strips import StripClosureConstraint, closed_strips, strip_parameter_closure
from .topology import OpeningSet, make_openings

__all__ = ["OpeningsResult", "build_openings", "closure_residuals", "seed_frame"]


@dataclass
class OpeningsResult:
    """Outcome of :func:`build_openings`.

    Attributes
    ----------
    net: CyclidicNet
        The net on the opened, circularized mesh (``None`` if the optimisation did not converge;
        then ``message`` says where).
    openings: OpeningSet
        The openings (loops, ring chains) and the opened mesh before optimisation.
    optimize: OptimizeResult
        The circular optimisation with the holonomy (and cap) rows.
    closure: (k,) float
        Per opening: ``max |A F B - F|`` for the net's frame ``F`` of the ring's first face
        carried once around the opening (0 = the frame comes back to itself).
    caps: list[Cap]
        Per opening (with ``caps=``), the sphere or plane closing it and its gap.
    message: str
    strips: (s,) float
        Per closed strip of the opened mesh (:func:`~cyclidic_cad.openings.strips.closed_strips`),
        the panel parameter ``1/2`` carried once round minus ``1/2``, measured on the net (0: a
        panel layout with several panels across the strip is watertight).
    shrink: ShrinkResult or None
        With ``max_opening=``: what :func:`~cyclidic_cad.openings.shrink.shrink_openings` did
        (``net``, ``openings``, ``closure``, ``caps`` and ``strips`` are then those of the shrunk
        net; ``shrink.report()`` has the sizes before and after per opening).
    """

    net: CyclidicNet | None
    openings: OpeningSet
    optimize: object
    closure: np.ndarray
    caps: list = field(default_factory=list)
    message: str = ""
    strips: np.ndarray = field(default_factory=lambda: np.zeros(0))
    shrink: object = None

    @property
    def converged(self) -> bool:
        return self.net is not None


def seed_frame(mesh, face: int) -> Frame:
    """The seed frame at corner 0 of ``face``: normal along ``(v1 - v0) x (v3 - v0)`` (the side
    the faces' orientation points to), tangent by the chord rule."""
    q = mesh.quads[face]
    n = np.cross(q[1] - q[0], q[3] - q[0])
    return Frame(int(face), int(mesh.faces[face, 0]), n / np.linalg.norm(n))


def closure_residuals(net: CyclidicNet, openings) -> np.ndarray:
    """``(k,)``: for each opening, ``max |A F B - F|`` with ``F`` the net's corner-0 frame of
    the ring's first face and ``(A, B)`` the transport once around (same rule as the net)."""
    out = np.empty(len(openings))
    for i, o in enumerate(openings):
        A, B = loop_factors(net.mesh, o, edge_angles=net.edge_angle)
        F = net.frames[int(o.ring_faces[0])]
        out[i] = float(np.abs(A @ F @ B - F).max())
    return out


def strip_closures(net: CyclidicNet, strips) -> np.ndarray:
    """``(s,)``: :func:`~cyclidic_cad.openings.strips.strip_parameter_closure` of each closed strip
    ``(faces, sides)`` measured with ``net``'s own frames."""
    out = np.empty(len(strips))
    adj_f = net.mesh.faces
    for i, (fs, ss) in enumerate(strips):
        nxt = np.roll(fs, -1)
        a = adj_f[fs, ss]
        nsd = (np.argmax(adj_f[nxt] == a[:, None], axis=1) - 1) % 4
        fr = net.frames[fs]
        out[i] = strip_parameter_closure(net.mesh.quads[fs], fr[:, :, 0], fr[:, :, 1], ss, nsd)
    return out


def build_openings(mesh, vertices=None, *, caps: str | None = None, tol: Tolerance = DEFAULT_TOLERANCE,
                   closure_target: float | None = None, max_iter: int = 300, strip_closure: bool = True,
                   max_opening: float | None = None, **optimize_kwargs) -> OpeningsResult:
    """Open the mesh around its irregular vertices and build one cyclidic net on it.

    Parameters
    ----------
    mesh: QuadMesh
        Any consistently oriented quad mesh; its irregular interior vertices (or ``vertices``)
        must lie inside (their stars may not reach the boundary).
    vertices: (k,) int, optional
        Make openings around these vertices instead of the irregular ones (e.g. an umbilic
        region); stars that touch merge into one opening.
    caps: ``None``, ``"sphere"`` or ``"plane"``
        Also require each opening's boundary arcs to lie on one sphere (plane), so that a cap
        sharing the arcs closes it exactly (the net is then tangent to the cap along the loop,
        see :mod:`cyclidic_cad.openings.caps`).  Without it the caps are fitted afterwards and
        their gap reported.
    tol:
        The library tolerance; the closure target defaults to ``0.1 * tol.frame`` (1e-10).
    strip_closure:
        Also require the panel parameters carried round every closed strip of the opened mesh to
        come back (:mod:`cyclidic_cad.openings.strips`, target ``0.01 * tol.circularity``), so that
        a panel layout with several panels across such a strip exists.
    max_opening:
        Then shrink every opening until its loop is no wider than this (mesh units):
        :func:`~cyclidic_cad.openings.shrink.shrink_openings` (needs ``caps="sphere"``; the
        result's ``net`` is the refined, partly filled net; ``net=None`` and the message says
        why when an opening cannot be shrunk).
    optimize_kwargs:
        Passed to :func:`cyclidic_cad.optimize.circularize` (``closeness``, ``fairness``,
        ``boundary``, ``fixed``, ...).
    """
    if caps is not None and caps not in CAP_KINDS:
        raise CyclidicInputError(f"caps must be None or one of {CAP_KINDS}, got {caps!r}", parameter="caps")
    if max_opening is not None and caps != "sphere":
        raise CyclidicInputError("max_opening (shrinking the openings) lays rings of quads on each opening's cap "
                                 f"sphere: it needs caps='sphere', got caps={caps!r}", parameter="max_opening")
    ops = make_openings(mesh, vertices)
    opened = ops.mesh
    target = 0.1 * tol.frame if closure_target is None else float(closure_target)
    seed_face = int(ops.openings[0].ring_faces[0]) if ops.openings else 0
    frame = seed_frame(opened, seed_face)
    F = frame.matrix(opened, tol)
    extra = [HolonomyConstraint(opened, o, seed_face, F, target=target) for o in ops.openings]
    if caps is not None:
        extra += [CapConstraint(opened, o, seed_face, F, kind=caps, target=0.01 * tol.circularity)
                  for o in ops.openings]
    strips = closed_strips(opened) if (strip_closure and ops.openings) else []
    extra += [StripClosureConstraint(opened, fs, ss, seed_face, F, target=0.01 * tol.circularity) for fs, ss in strips]
    res = circularize(opened, tol=tol, extra=extra, max_iter=max_iter, **optimize_kwargs)
    if not res.converged:
        return OpeningsResult(None, ops, res, np.full(len(ops.openings), np.nan), [],
                              f"openings: the circular optimisation with frame closure did not converge: {res.message}")
    try:
        net = CyclidicNet(res.mesh, frame, tol=tol)
        net.patches                                   # singular patches are named here
    except CyclidicInputError as err:
        return OpeningsResult(None, ops, res, np.full(len(ops.openings), np.nan), [],
                              f"openings: the circularized mesh gives no net ({err.where}): {err}")
    clos = closure_residuals(net, ops.openings)
    sclos = strip_closures(net, strips)
    kind = caps or "sphere"
    capl = [fit_cap(net, o, kind) for o in ops.openings]
    parts = [f"{len(ops.openings)} openings ("
             + ", ".join(f"{o.n_sides}-sided at vertex {int(o.centres[0])}" for o in ops.openings) + ")",
             f"max closure residual {clos.max() if len(clos) else 0.0:.2e}",
             f"max circularity {res.max_residual:.2e}",
             f"max displacement {res.max_displacement:.3g}"]
    if strips:
        parts.append(f"{len(strips)} closed strips, parameter closure {np.abs(sclos).max():.2e}")
    if capl:
        worst = int(np.argmax([c.gap for c in capl]))
        where = f"(opening at vertex {int(ops.openings[worst].centres[0])})"
        if caps is None:   # nothing capped: say how far the loops are from spheres, not as a cap's gap
            parts.append(f"no caps (the openings stay open); the best-fit spheres miss the loops' arcs by up to "
                         f"{capl[worst].gap:.2e} {where}")
        else:
            parts.append(f"{kind} caps, largest gap {capl[worst].gap:.2e} {where}")
    out = OpeningsResult(net, ops, res, clos, capl, "openings: " + "; ".join(parts), sclos)
    if max_opening is None:
        return out
    from .shrink import ShrinkError, shrink_openings
    try:
        sh = shrink_openings(out, max_opening=max_opening, tol=tol)
    except ShrinkError as err:
        return OpeningsResult(None, ops, res, clos, capl, f"{out.message}; shrinking to {max_opening:.3g} failed: {err}",
                              sclos)
    strips2 = closed_strips(sh.net.mesh) if strip_closure else []
    return OpeningsResult(sh.net, sh.openings, res, sh.closure, sh.caps, out.message + "; " + sh.message,
                          strip_closures(sh.net, strips2), sh)
