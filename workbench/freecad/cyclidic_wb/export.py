"""STEP export of the whole cyclidic model with its groups.

The STEP file is one assembly ``<model>`` with the sub-assemblies ``surface`` (the nets' shells of
exact rational B-spline faces), ``creases`` (the nets' crease edges), ``panels``, ``beams`` and
``members``; each holds one part per source object, named after it.  The assembly is built in a
scratch document from copies of the shapes, so the user's document is left as it was.  Uses
``ImportGui.export`` when the GUI is up (colours), ``Import.export`` otherwise.  The file is
written atomically (temporary file in the same directory, then ``os.replace``).
"""
from __future__ import annotations

import os
import tempfile

import FreeCAD
import Part

__all__ = ["GROUPS", "collect", "export_step"]

GROUPS = ("surface", "creases", "panels", "beams", "members")
_TYPE_GROUP = {"Cyclidic::Panels": "panels", "Cyclidic::Beams": "beams", "Cyclidic::Members": "members"}


def _type(obj):
    return getattr(getattr(obj, "Proxy", None), "Type", None)


def crease_shape(net_obj):
    """Compound of a net object's crease edges (copies of the shell's edges)."""
    edges = [net_obj.Shape.Edges[i - 1].copy() for i in net_obj.CreaseEdgeIndices
             if 0 < i <= len(net_obj.Shape.Edges)]
    return Part.makeCompound(edges) if edges else None


def collect(doc):
    """``{group: [(name, shape), ...]}`` for every cyclidic object of ``doc`` with a shape."""
    out = {g: [] for g in GROUPS}
    for obj in doc.Objects:
        t = _type(obj)
        if t is None or obj.Shape.isNull():
            continue
        if t == "Cyclidic::Net":
            out["surface"].append((obj.Label, obj.Shape.copy()))
            cs = crease_shape(obj)
            if cs is not None:
                out["creases"].append((obj.Label + "_creases", cs))
        elif t in _TYPE_GROUP:
            out[_TYPE_GROUP[t]].append((obj.Label, obj.Shape.copy()))
    return out


def export_step(doc, path: str, model_name: str | None = None):
    """Write the model of ``doc`` to ``path`` (``.step``/``.stp``); returns ``{group: count}``."""
    groups = collect(doc)
    if not any(groups.values()):
        raise ValueError(f"{doc.Label}: no cyclidic net, panels, beams or members to export")
    try:
        scratch = FreeCAD.newDocument("CyclidicExport", hidden=True)
    except TypeError:  # a FreeCAD without hidden documents
        scratch = FreeCAD.newDocument("CyclidicExport")
    try:
        root = scratch.addObject("App::Part", "model")
        root.Label = model_name or doc.Label
        for g in GROUPS:
            if not groups[g]:
                continue
            part = scratch.addObject("App::Part", g)
            part.Label = g
            root.addObject(part)
            for name, shape in groups[g]:
                o = scratch.addObject("Part::Feature", "s")
                o.Label = name
                o.Shape = shape
                part.addObject(o)
        scratch.recompute()
        directory = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(suffix=os.path.splitext(path)[1] or ".step", dir=directory)
        os.close(fd)
        try:
            if FreeCAD.GuiUp:
                import ImportGui
                ImportGui.export([root], tmp)
            else:
                import Import
                Import.export([root], tmp)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
    finally:
        FreeCAD.closeDocument(scratch.Name)
    return {g: len(v) for g, v in groups.items()}

