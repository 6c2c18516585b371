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
"""
from __future__ import annotations

import cadquery as cq
from OCP.BRep import BRep_Tool
from OCP.GeomAbs import GeomAbs_C0

from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..occ.export import Model, as_model
from ..occ.shells import NetShape, build_shell, to_netshape  # noqa: F401 (public here too)

__all__ = ["to_netshape", "shape", "shell", "solid", "crease_edges", "assembly", "CreaseSelector", "register",
           "cyclidic_net", "preview", "print_object"]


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
        for s, nm in zip(g.shapes, g.names):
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


def cyclidic_net(self: cq.Workplane, net, **kwargs) -> cq.Workplane:
    """Workplane plugin: push the net's solid (closed nets) or shell onto the stack.

    ``net``: a :class:`CyclidicNet`, a :class:`NetShape` or a circular ``QuadMesh`` (its natural
    net; ``creases=[...]`` may be given); other ``kwargs`` go to
    :func:`cyclidic_cad.occ.build_shell`.  With ``Workplane.invoke``:
    ``wp.invoke(lambda w: cyclidic_net(w, net))``.  The geometry is placed in global coordinates (the
    workplane's plane is not applied: the net's vertices are already in model space).
    """
    return self.newObject([shape(net, **kwargs)])


def register(name: str = "cyclidicNet") -> None:
    """Register :func:`cyclidic_net` as ``cq.Workplane.<name>`` (done on import)."""
    setattr(cq.Workplane, name, cyclidic_net)


register()


def preview(net, panels: int = 0) -> list:
    """What a CQ-editor script shows of a net: ``[(object, name, options), ...]`` with the
    surface (a ``cq.Shell``, or ``cq.Solid`` for a closed net), the crease edges as one compound
    and, with ``panels > 0``, that many curvature-line panels per patch each way as solids.
    Each entry goes to ``show_object(obj, name=name, options=options)``."""
    netshape = build_shell(net)
    out = [(shell(netshape), "surface", {"color": (200, 200, 196)})]
    creases = [edge for edge, _, _ in crease_edges(netshape)]
    if creases:
        out.append((cq.Compound.makeCompound(creases), "creases", {"color": (214, 40, 28)}))
    if panels:
        from ..fabrication import FabricationSpec, fabricate
        from ..occ.solids import planar_solids
        fab = fabricate(net, FabricationSpec(counts=panels, beams="none"))
        out.append((cq.Compound.makeCompound([cq.Solid(s) for s in planar_solids(fab.panels)]), "panels",
                    {"color": (140, 190, 230), "alpha": 0.2}))
    return out


def print_object(obj, name=None, options=None) -> None:
    """A stand-in for CQ-editor's ``show_object`` when a template runs as a plain script."""
    print(f"{name}: {type(obj).__name__} valid={obj.isValid()}")
