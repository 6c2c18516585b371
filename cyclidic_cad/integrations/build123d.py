"""build123d objects from cyclidic nets.

>>> import build123d as bd
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.integrations import build123d as b3d
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6))
>>> s = b3d.shape(net)
>>> type(s).__name__, len(s.faces())
('Solid', 48)

In a ``BuildPart`` (builder mode) or as an algebra-mode object, :class:`CyclidicPart` is a
``build123d`` part: a closed net's solid, or with ``thickness=`` the exact slab of any net.  An
open net without thickness bounds no volume: instead of being dropped silently (``part=None``),
it raises :class:`OpenNetError` naming the parameter to give.  :func:`creases` selects the
crease edges of the shape you hold (they carry ``C0`` continuity), also after moves:

>>> part = CyclidicPart(net, thickness=0.1)           # a hollow torus, 0.1 thick
>>> type(part).__name__, round(part.volume, 6) == round(2 * 3.14159265358979 ** 2 * 3 * (1.1 ** 2 - 1), 6)
('CyclidicPart', True)
>>> with bd.BuildPart() as bp:
...     _ = CyclidicPart(net, thickness=0.1)
>>> bp.part.is_valid
True
"""
from __future__ import annotations

try:
    import build123d as bd
except ImportError as _exc:  # say which extra installs it: pip install 'cyclidic-cad[build123d]'
    from ..exchange import missing_extra as _missing
    raise (_missing(_exc) or _exc) from None

from ..errors import CyclidicInputError
from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..occ.export import Model, as_model
from ..occ.shells import to_netshape  # noqa: F401 (public here too)

__all__ = ["to_netshape", "shape", "shell", "solid", "thick", "crease_edges", "trimmed", "creases", "is_crease", "compound",
           "CyclidicPart", "OpenNetError"]


class OpenNetError(CyclidicInputError):
    """An open net (a shell) used where build123d needs a solid."""


def is_crease(edge) -> bool:
    """True for an edge whose faces meet with recorded ``C0`` continuity: a crease edge of a
    shell built by :func:`cyclidic_cad.occ.build_shell` (kept by moves and copies of it)."""
    from OCP.BRep import BRep_Tool
    from OCP.GeomAbs import GeomAbs_C0
    e = getattr(edge, "wrapped", edge)
    return bool(BRep_Tool.HasContinuity_s(e)) and BRep_Tool.MaxContinuity_s(e) == GeomAbs_C0


def creases(shape_or_edges, netshape=None, polyline: int | None = None) -> bd.ShapeList:
    """The crease edges of a build123d shape (or of a list of edges, e.g. ``part.edges()``) as a
    ``ShapeList`` — a filter for the shape the user holds, usable as
    ``part.edges().filter_by(is_crease)`` too.  With a ``NetShape`` and ``polyline``: only that
    crease polyline's edges."""
    edges = shape_or_edges.edges() if hasattr(shape_or_edges, "edges") else list(shape_or_edges)
    if netshape is None:
        return bd.ShapeList([e for e in edges if is_crease(e)])
    wanted = [c.edge for c in netshape.crease_edges if polyline is None or c.polyline == polyline]
    return bd.ShapeList([e for e in edges if any(e.wrapped.IsSame(w) for w in wanted)])


def thick(obj, thickness: float, side: str = "positive", label: str = "slab", **kwargs) -> bd.Solid:
    """The exact slab of ``thickness`` of a net (:func:`cyclidic_cad.occ.thicken.thicken`) as
    a ``build123d.Solid``."""
    from ..occ.thicken import thicken
    net = obj.net if hasattr(obj, "net") and not isinstance(obj, CyclidicNet) else obj
    if isinstance(net, QuadMesh):
        net = CyclidicNet.natural(net, kwargs.pop("creases", ()))
    return bd.Solid(thicken(net, thickness, side, **kwargs).shape, label=label)


class CyclidicPart(bd.BasePartObject):
    """A cyclidic net as a build123d part (builder and algebra mode).

    ``net``: a :class:`CyclidicNet`, ``NetShape`` or circular ``QuadMesh``; ``thickness`` (and
    ``side``): the exact slab, required for an open net (else :class:`OpenNetError`);
    ``rotation``, ``align``, ``mode``: as for every build123d part.
    """

    _applies_to = [bd.BuildPart._tag]

    def __init__(self, net, thickness: float | None = None, side: str = "positive", rotation=(0, 0, 0),
                 align=None, mode=bd.Mode.ADD, label: str = "cyclidic net"):
        if thickness is not None:
            solid_ = thick(net, thickness, side)
        else:
            res = to_netshape(net)
            if res.shape is res.shell:
                raise OpenNetError("an open net is a shell and bounds no volume, so build123d would drop it: give "
                                   "thickness= for the exact slab, or use build123d.shell(...)/shell(net) for the "
                                   "surface itself", parameter="thickness")
            solid_ = bd.Solid(res.shape)
        super().__init__(part=solid_, rotation=rotation, align=align, mode=mode)
        self.label = label


def shell(obj, label: str = "surface", **kwargs) -> bd.Shell:
    """The net's shell as a ``build123d.Shell``."""
    return bd.Shell(to_netshape(obj, **kwargs).shell, label=label)


def solid(obj, label: str = "surface", **kwargs) -> bd.Solid:
    """The solid bounded by a closed net as a ``build123d.Solid``."""
    res = to_netshape(obj, **kwargs)
    if res.shape is res.shell:
        raise OpenNetError("the net is not closed: it bounds no solid (use shell(), or thick(net, t))",
                           parameter="net")
    return bd.Solid(res.shape, label=label)


def shape(obj, label: str = "surface", **kwargs):
    """``build123d.Solid`` for a closed net, ``build123d.Shell`` otherwise."""
    res = to_netshape(obj, **kwargs)
    return solid(res, label) if res.shape is not res.shell else shell(res, label)


def trimmed(obj, outline, label: str = "surface", **kwargs) -> bd.Shell:
    """The net's shell trimmed exactly at ``outline`` (a :class:`cyclidic_cad.outline.Outline`:
    ``Outline.prism(footprint)``, ``read_outline("footprint.dxf")``, ``Outline.of_surface(s)``) as
    a ``build123d.Shell``: the patches it crosses keep their exact surfaces (docs/outline.md)."""
    from ..occ.trim import trim_shell
    return bd.Shell(trim_shell(to_netshape(obj, **kwargs), outline).shell, label=label)


def crease_edges(obj, **kwargs) -> list:
    """``[(build123d.Edge, polyline id, measured angle in radians), ...]``.  Give the
    ``NetShape`` whose shape you use (``shape(netshape)``, ``shell(netshape)``): the edges are
    then that shape's own edges; a net is built anew (new edges; use :func:`creases` to select
    on a shape you already hold)."""
    return [(bd.Edge(c.edge), c.polyline, c.angle) for c in to_netshape(obj, **kwargs).crease_edges]


def compound(obj, name: str | None = None) -> bd.Compound:
    """A labelled, coloured ``build123d.Compound`` tree: ``model.name`` -> one compound per group
    -> one shape per part; ``build123d.export_step`` writes it with names and colours."""
    model: Model = as_model(to_netshape(obj) if isinstance(obj, (CyclidicNet, QuadMesh)) else obj, name)
    groups = []
    for g in model.groups:
        color = None if g.color is None else bd.Color(*g.color)
        parts = []
        for s, nm in zip(g.solids(), g.names):
            p = bd.Shape.cast(s)
            p.label = nm
            if color is not None:
                p.color = color
            parts.append(p)
        groups.append(bd.Compound(children=parts, label=g.name))
    return bd.Compound(children=groups, label=model.name)
