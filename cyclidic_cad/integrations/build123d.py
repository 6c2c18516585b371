"""build123d objects from cyclidic nets.

>>> import build123d as bd
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.integrations import build123d as b3d
>>> net = CyclidicNet.natural(primitives.torus(nu=8, nv=6))
>>> s = b3d.shape(net)
>>> type(s).__name__, len(s.faces())
('Solid', 48)
"""
from __future__ import annotations

import build123d as bd

from ..mesh import QuadMesh
from ..net import CyclidicNet
from ..occ.export import Model, as_model
from ..occ.shells import to_netshape  # noqa: F401 (public here too)

__all__ = ["to_netshape", "shape", "shell", "solid", "crease_edges", "compound"]


def shell(obj, label: str = "surface", **kwargs) -> bd.Shell:
    """The net's shell as a ``build123d.Shell``."""
    return bd.Shell(to_netshape(obj, **kwargs).shell, label=label)


def solid(obj, label: str = "surface", **kwargs) -> bd.Solid:
    """The solid bounded by a closed net as a ``build123d.Solid``."""
    res = to_netshape(obj, **kwargs)
    if res.shape is res.shell:
        raise ValueError("the net is not closed: it bounds no solid (use shell())")
    return bd.Solid(res.shape, label=label)


def shape(obj, label: str = "surface", **kwargs):
    """``build123d.Solid`` for a closed net, ``build123d.Shell`` otherwise."""
    res = to_netshape(obj, **kwargs)
    return solid(res, label) if res.shape is not res.shell else shell(res, label)


def crease_edges(obj, **kwargs) -> list:
    """``[(build123d.Edge, polyline id, measured angle in radians), ...]``."""
    return [(bd.Edge(c.edge), c.polyline, c.angle) for c in to_netshape(obj, **kwargs).crease_edges]


def compound(obj, name: str | None = None) -> bd.Compound:
    """A labelled, coloured ``build123d.Compound`` tree: ``model.name`` -> one compound per group
    -> one shape per part; ``build123d.export_step`` writes it with names and colours."""
    model: Model = as_model(to_netshape(obj) if isinstance(obj, (CyclidicNet, QuadMesh)) else obj, name)
    groups = []
    for g in model.groups:
        color = None if g.color is None else bd.Color(*g.color)
        parts = []
        for s, nm in zip(g.shapes, g.names):
            p = bd.Shape.cast(s)
            p.label = nm
            if color is not None:
                p.color = color
            parts.append(p)
        groups.append(bd.Compound(children=parts, label=g.name))
    return bd.Compound(children=groups, label=model.name)
