"""CadQuery objects from cyclidic nets, and a ``cq.Workplane.cyclidicNet`` plugin method.

>>> import cadquery as cq
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.integrations import cadquery as cqc
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6))
>>> wp = cq.Workplane().cyclidicNet(net)        # registered on import of this module
>>> type(wp.val()).__name__, len(wp.faces().vals())
('Solid', 48)

Crease edges carry ``C0`` continuity in the shell (all other interior edges ``G1``), so
:class:`CreaseSelector` finds them on any shape built by :func:`cyclidic_cad.occ.build_shell`:
``wp.edges(CreaseSelector()).fillet(r)`` fillets a crease of a closed net.

CadQuery works in millimetres (its STEP/STL exporters write mm).  A net in metres (every
template, every JSON net by default) is scaled on the way in with ``unit="m"``, so that it
arrives at its real size; ``thickness=`` makes the exact solid slab of an open net
(:func:`cyclidic_cad.occ.thicken.thicken`), and the workplane's location and ``combine=`` are
honoured as by ``Workplane.box``:

>>> slab = cq.Workplane().cyclidicNet(CyclidicNet.natural(primitives.torus(R=3, r=1, nu=4, nv=3,
...     u_range=(0, 1), v_range=(0, 1))), thickness=0.05, unit="m")
>>> type(slab.val()).__name__, round(slab.val().BoundingBox().xmax)      # mm
('Solid', 4050)
"""
from __future__ import annotations

try:
    import cadquery as cq
except ImportError as _exc:  # say which extra installs it: pip install 'cyclidic-cad[cadquery]'
    from ..exchange import missing_extra as _missing
    raise (_missing(_exc) or _exc) from None
from OCP.BRep import BRep_Tool
from OCP.GeomAbs import GeomAbs_C0
from OCP.gp import gp_TrsfForm
import numpy as np

from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..occ.export import Model, as_model
from ..occ.shells import NetShape, build_shell, to_netshape  # noqa: F401 (public here too)

__all__ = ["to_netshape", "shape", "shell", "solid", "thick", "crease_edges", "trimmed", "assembly", "CreaseSelector", "register",
           "cyclidic_net", "preview", "print_object", "unit_scale", "UNIT_SCALE"]

#: CadQuery's length unit is the millimetre: factor from a model unit to CadQuery's
UNIT_SCALE = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "ft": 304.8}


def unit_scale(unit=None, scale=None) -> float:
    """The factor that brings a net in ``unit`` (``"m"``, ``"mm"``, ...) into CadQuery's
    millimetres, or ``scale`` itself; 1 when neither is given (the net's numbers are used as
    they are)."""
    from ..errors import CyclidicInputError
    if unit is not None and scale is not None:
        raise CyclidicInputError("give unit= or scale=, not both", parameter="unit")
    if scale is not None:
        scale = float(scale)
        if not (np.isfinite(scale) and scale > 0):
            raise CyclidicInputError(f"scale must be a positive number, got {scale!r}", parameter="scale")
        return scale
    if unit is None:
        return 1.0
    if unit not in UNIT_SCALE:
        raise CyclidicInputError(f"unknown unit {unit!r}; one of {', '.join(UNIT_SCALE)}", parameter="unit")
    return UNIT_SCALE[unit]


def _scaled(shape: cq.Shape, factor: float) -> cq.Shape:
    """``shape`` scaled about the origin (exact: a similarity of the B-spline poles)."""
    if factor == 1.0:
        return shape
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Pnt, gp_Trsf
    tr = gp_Trsf()
    tr.SetScale(gp_Pnt(0, 0, 0), factor)
    return cq.Shape.cast(BRepBuilderAPI_Transform(shape.wrapped, tr, True).Shape())


def thick(net, thickness: float, side: str = "positive", **kwargs) -> cq.Solid:
    """The exact solid slab of ``net`` (open or closed, creased or not) of ``thickness`` as a
    ``cq.Solid`` (:func:`cyclidic_cad.occ.thicken.thicken`; ``side`` positive, negative or
    centre along the patch normals)."""
    from ..occ.thicken import thicken
    if isinstance(net, QuadMesh):
        net = CyclidicNet.natural(net, kwargs.pop("creases", ()))
    if isinstance(net, NetShape):
        net = net.net
    return cq.Shape.cast(thicken(net, thickness, side, **kwargs).shape)


def shape(obj, **kwargs):
    """``cq.Solid`` for a closed net, ``cq.Shell`` otherwise."""
    res = to_netshape(obj, **kwargs)
    return cq.Shape.cast(res.shape)


def shell(obj, **kwargs) -> cq.Shell:
    """The net's shell as a ``cq.Shell`` (shared edges, explicit crease continuity)."""
    return cq.Shell(to_netshape(obj, **kwargs).shell)


def solid(obj, **kwargs) -> cq.Solid:
    """The solid bounded by a closed net as a ``cq.Solid``."""
    res = to_netshape(obj, **kwargs)
    if res.shape is res.shell:
        raise ValueError("the net is not closed: it bounds no solid (use shell())")
    return cq.Solid(res.shape)


def trimmed(obj, outline, **kwargs) -> cq.Shell:
    """The net's shell trimmed exactly at ``outline`` (a :class:`cyclidic_cad.outline.Outline`:
    ``Outline.prism(footprint)``, ``read_outline("footprint.dxf")``, ``Outline.of_surface(s)``) as
    a ``cq.Shell``: the patches it crosses keep their exact surfaces (docs/outline.md)."""
    from ..occ.trim import trim_shell
    return cq.Shell(trim_shell(to_netshape(obj, **kwargs), outline).shell)


def crease_edges(obj, **kwargs) -> list:
    """``[(cq.Edge, polyline id, measured angle in radians), ...]``."""
    return [(cq.Edge(c.edge), c.polyline, c.angle) for c in to_netshape(obj, **kwargs).crease_edges]


def assembly(obj, name: str | None = None) -> cq.Assembly:
    """A ``cq.Assembly`` with one sub-assembly per named group (``surface``, ``creases``, and
    whatever the fabrication layer adds), parts named and coloured as in the
    :class:`~cyclidic_cad.occ.export.Model` (a repeated name gets a ``" #2"`` suffix: cadquery
    wants names unique over the tree).  ``obj``: a net, a NetShape, a Model or groups."""
    model: Model = as_model(to_netshape(obj) if isinstance(obj, (CyclidicNet, QuadMesh)) else obj, name)
    used: set = set()

    def unique(n: str) -> str:  # cadquery wants names unique over the whole tree
        k, out = 1, n
        while out in used:
            k += 1
            out = f"{n} #{k}"
        used.add(out)
        return out

    top = cq.Assembly(name=unique(model.name))
    for g in model.groups:
        sub = cq.Assembly(name=unique(g.name))
        color = None if g.color is None else cq.Color(*g.color)
        for s, nm in zip(g.solids(), g.names):
            sub.add(cq.Shape.cast(s), name=unique(nm), color=color)
        top.add(sub)
    return top


def _is_crease(edge) -> bool:
    e = getattr(edge, "wrapped", edge)
    return bool(BRep_Tool.HasContinuity_s(e)) and BRep_Tool.MaxContinuity_s(e) == GeomAbs_C0


class CreaseSelector(cq.Selector):
    """Selects the crease edges (interior edges whose faces meet with recorded ``C0``
    continuity).  With ``netshape`` and ``polyline`` only that polyline's edges."""

    def __init__(self, netshape: NetShape | None = None, polyline: int | None = None):
        self.netshape = netshape
        self.polyline = polyline

    def filter(self, objectList):
        if self.netshape is None:
            return [o for o in objectList if isinstance(o, cq.Edge) and _is_crease(o)]
        wanted = [c.edge for c in self.netshape.crease_edges if self.polyline is None or c.polyline == self.polyline]
        return [o for o in objectList if isinstance(o, cq.Edge) and any(o.wrapped.IsSame(w) for w in wanted)]


def cyclidic_net(self: cq.Workplane, net, thickness: float | None = None, side: str = "positive",
                 unit: str | None = None, scale: float | None = None, combine=True, clean: bool = True,
                 **kwargs) -> cq.Workplane:
    """Workplane plugin: the net's solid (closed nets, or any net with ``thickness``) or shell,
    placed at every point on the stack in the workplane's local coordinates (like
    ``Workplane.box``) and, for solids, combined with the solids already there.

    ``net``: a :class:`CyclidicNet`, a :class:`NetShape` or a circular ``QuadMesh`` (its natural
    net; ``creases=[...]`` may be given).  ``thickness``/``side``: the exact slab
    (:func:`thick`).  ``unit``/``scale``: the net's unit (``"m"`` scales by 1000 into CadQuery's
    millimetres) or an explicit factor; default 1.  ``combine``: ``True``/``"a"`` union,
    ``"cut"``/``"s"`` subtract, ``False`` keep separate — a shell (an open net without
    ``thickness``) bounds no volume and is never combined (``combine="cut"`` with a shell raises).
    Other ``kwargs`` go to :func:`cyclidic_cad.occ.build_shell`.
    """
    from ..errors import CyclidicInputError
    if thickness is not None:
        obj = thick(net, thickness, side, **kwargs)
    else:
        obj = shape(net, **kwargs)
    obj = _scaled(obj, unit_scale(unit, scale))
    is_solid = isinstance(obj, cq.Solid)
    if not is_solid:
        if combine in ("cut", "s"):
            raise CyclidicInputError("an open net is a shell and cuts nothing: give thickness= for a solid slab",
                                     parameter="combine")
        combine = False
    def place(loc):   # the identity keeps the net's own shapes (NetShape maps, selectors by identity)
        return obj if loc.wrapped.Transformation().Form() == gp_TrsfForm.gp_Identity else obj.moved(loc)

    return self.eachpoint(place, True, combine, clean)


def register(name: str = "cyclidicNet") -> None:
    """Register :func:`cyclidic_net` as ``cq.Workplane.<name>`` (done on import)."""
    setattr(cq.Workplane, name, cyclidic_net)


register()


def preview(net, panels: int = 0, unit: str | None = None, thickness: float = 0.0) -> list:
    """What a CQ-editor script shows of a net: ``[(object, name, options), ...]`` with the
    surface (a ``cq.Shell``, or ``cq.Solid`` for a closed net), the crease edges as one compound,
    with ``panels > 0`` that many curvature-line panels per patch each way as solids, and with
    ``thickness > 0`` the exact slab.  ``unit``: the net's unit (``"m"``: everything is scaled
    to CadQuery's millimetres, so an export from CQ-editor has the real size).  Each entry goes
    to ``show_object(obj, name=name, options=options)``."""
    k = unit_scale(unit)
    netshape = build_shell(net)
    out = [(_scaled(shell(netshape), k), "surface", {"color": (200, 200, 196)})]
    creases = [edge for edge, _, _ in crease_edges(netshape)]
    if creases:
        out.append((_scaled(cq.Compound.makeCompound(creases), k), "creases", {"color": (214, 40, 28)}))
    if panels:
        from ..fabrication import FabricationSpec, fabricate
        from ..occ.solids import planar_solids
        fab = fabricate(net, FabricationSpec(counts=panels, beams="none"))
        out.append((_scaled(cq.Compound.makeCompound([cq.Solid(s) for s in planar_solids(fab.panels)]), k), "panels",
                    {"color": (140, 190, 230), "alpha": 0.2}))
    if thickness:
        out.append((_scaled(thick(net, thickness), k), "slab", {"color": (180, 180, 170)}))
    return out


def print_object(obj, name=None, options=None) -> None:
    """A stand-in for CQ-editor's ``show_object`` when a template runs as a plain script."""
    print(f"{name}: {type(obj).__name__} valid={obj.isValid()}")
