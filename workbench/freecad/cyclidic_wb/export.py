"""STEP export of the whole cyclidic model with its groups, named as the CLI names them.

The STEP file is one assembly ``<model>`` with the sub-assemblies ``surface`` (the nets' shells of
exact rational B-spline faces, one part ``surface``), ``creases`` (one part per crease polyline,
``crease <i> (<angle> deg)``), ``caps``, ``panels``, ``beams`` and ``members`` (one part per solid,
named as :mod:`cyclidic_cad.fabrication` names them: ``panel_p12_u3_v4``, ``beam_p0_u1_v0``,
``member_p3_s1``), the groups and names of ``cyclidic-cad build``.  With several source objects
in one group (two nets, two Panels objects), each gets a sub-assembly named after its label that
holds its parts, so names stay unique.  The workbench has no caps objects yet, so ``caps`` is
written only when some object supplies it.  The assembly is built in a scratch document from
copies of the shapes, so the user's document is left as it was.  Uses ``ImportGui.export`` when
the GUI is up (colours), ``Import.export`` otherwise.  The file is written atomically
(:func:`cyclidic_cad.atomic.atomic_path`: a temporary file in the same directory, given the
usual permissions ``0666 & ~umask``, then ``os.replace``).

Read such a file back with :func:`freecad.cyclidic_wb.importer.import_step`, which keeps the tree
(FreeCAD 0.20 merges or crashes otherwise: see docs/freecad.md).
"""
from __future__ import annotations

import math
import os

import FreeCAD
import Part

__all__ = ["GROUPS", "collect", "export_step", "crease_parts"]

GROUPS = ("surface", "creases", "caps", "panels", "beams", "members")
_TYPE_GROUP = {"Cyclidic::Panels": "panels", "Cyclidic::Beams": "beams", "Cyclidic::Members": "members"}


def _type(obj):
    return getattr(getattr(obj, "Proxy", None), "Type", None)


def crease_parts(net_obj):
    """``[(name, compound of edges), ...]``: one compound per crease polyline of a net object,
    named ``crease <i> (<angle> deg)`` as the CLI names them (copies of the shell's edges)."""
    from . import shapes
    from .objects.base import net_of
    net = net_of(net_obj)
    mesh = net.mesh
    shell = net_obj.Shape
    pairs = shapes.edge_vertex_pairs(shell, mesh.vertices, 1e-6 * max(mesh.scale, 1.0))
    polys = {}
    for ed, pr in zip(shell.Edges, pairs):
        if pr is None:
            continue
        try:
            p = int(net.crease_of_edge[mesh.edge_index(*pr)])
        except ValueError:  # a shape edge between vertices that share no mesh edge
            continue
        if p >= 0:
            polys.setdefault(p, []).append(ed.copy())
    return [(f"crease {p} ({math.degrees(net.creases[p].angle):.6g} deg)", Part.makeCompound(polys[p]))
            for p in sorted(polys)]


def _parts(obj):
    """The named parts of a fabrication object: its solids with ``PartNames``."""
    shape = obj.Shape
    solids = shape.childShapes() if shape.ShapeType == "Compound" else [shape]
    names = list(getattr(obj, "PartNames", []))
    if len(names) != len(solids):  # an object recomputed before PartNames existed
        names = [f"{obj.Label}_{i}" for i in range(len(solids))]
    return [(n, s.copy()) for n, s in zip(names, solids)]


def collect(doc):
    """``{group: [(object label, [(part name, shape), ...]), ...]}`` for every cyclidic object of
    ``doc`` with a shape."""
    out = {g: [] for g in GROUPS}
    for obj in doc.Objects:
        t = _type(obj)
        if t is None or obj.Shape.isNull():
            continue
        if t == "Cyclidic::Net":
            out["surface"].append((obj.Label, [("surface", obj.Shape.copy())]))
            cp = crease_parts(obj)
            if cp:
                out["creases"].append((obj.Label, cp))
        elif t in _TYPE_GROUP:
            parts = _parts(obj)
            if parts:
                out[_TYPE_GROUP[t]].append((obj.Label, parts))
    return out


def export_step(doc, path: str, model_name: str | None = None):
    """Write the model of ``doc`` to ``path`` (``.step``/``.stp``); returns ``{group: number of
    parts}``."""
    from cyclidic_cad.errors import CyclidicInputError
    groups = collect(doc)
    if not any(groups.values()):
        raise CyclidicInputError(f"{doc.Label}: no cyclidic net, panels, beams or members to export",
                                 parameter="document")
    # the STEP names are the objects' labels: the same part name under two objects (and the part
    # "surface" in the group "surface") needs duplicate labels in the scratch document
    prefs = FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Document")
    had = prefs.GetBool("DuplicateLabels", False)
    prefs.SetBool("DuplicateLabels", True)
    try:
        return _export(groups, path, model_name or doc.Label)
    finally:
        prefs.SetBool("DuplicateLabels", had)


def _export(groups, path, model_name):
    from cyclidic_cad.atomic import atomic_path
    active = FreeCAD.ActiveDocument
    try:
        scratch = FreeCAD.newDocument("CyclidicExport", hidden=True)
    except TypeError:  # a FreeCAD without hidden documents
        scratch = FreeCAD.newDocument("CyclidicExport")

    def assembly(label, parent):
        a = scratch.addObject("App::Part", "a")
        a.Label = label
        parent.addObject(a)
        return a

    try:
        root = scratch.addObject("App::Part", "model")
        root.Label = model_name
        for g in GROUPS:
            if not groups[g]:
                continue
            part = assembly(g, root)
            for label, items in groups[g]:
                holder = part if len(groups[g]) == 1 else assembly(label, part)
                for name, shape in items:
                    o = scratch.addObject("Part::Feature", "s")
                    o.Label = name
                    o.Shape = shape
                    holder.addObject(o)
        scratch.recompute()
        with atomic_path(path, suffix=os.path.splitext(path)[1] or ".step") as tmp:
            if FreeCAD.GuiUp:
                import ImportGui
                ImportGui.export([root], tmp)
            else:
                import Import
                Import.export([root], tmp)
            if not os.path.exists(tmp) or os.path.getsize(tmp) == 0:
                raise OSError(f"FreeCAD wrote no STEP data for {path}")
    finally:
        FreeCAD.closeDocument(scratch.Name)
        if active is not None and active.Name in FreeCAD.listDocuments():   # closing the scratch
            FreeCAD.setActiveDocument(active.Name)                           # left none active
    return {g: sum(len(items) for _, items in v) for g, v in groups.items()}
