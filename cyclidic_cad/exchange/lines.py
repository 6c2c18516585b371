"""The panel mesh as OBJ and the beams as a line-and-node model (JSON) for analysis tools.

The line model has one node per beam end (the panel-mesh vertex, with its node axis) and one
element per beam (its two nodes, name, section width/height, and the local z axis: the beam's
central plane normal is perpendicular to it, so that torsion-free nodes give a consistent
frame).  Standard library and numpy only.

>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> from cyclidic_cad.exchange.lines import line_model
>>> net = CyclidicNet.natural(primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1)))
>>> lm = line_model(fabricate(net, FabricationSpec(counts=2)))
>>> len(lm["nodes"]), len(lm["elements"])      # 5 x 5 grid: 25 nodes, 40 panel edges
(25, 40)
"""
from __future__ import annotations

import json

import numpy as np

from ..atomic import atomic_write_text

__all__ = ["line_model", "write_line_model", "panel_mesh_obj", "write_panel_obj"]


def line_model(model, unit: str = "m") -> dict:
    """``{"unit", "nodes": [{"id", "name", "xyz", "axis"}], "elements": [{"id", "name", "nodes": [a, b],
    "section": {"width", "height"}, "z_axis"}]}`` of a :class:`~cyclidic_cad.fabrication.FabricationModel`'s
    beam edges (all panel edges the spec's ``beams`` family selects)."""
    lay = model.layout
    pm = lay.mesh
    edges = np.asarray(model.beam_edges, dtype=np.int64)
    ends = pm.edges[edges]
    used = np.unique(ends.reshape(-1))
    index = {int(v): k for k, v in enumerate(used.tolist())}
    names = model.vertex_names(used)
    nodes = [{"id": k, "name": nm, "xyz": pm.vertices[v].tolist(), "axis": lay.vertex_axes[v].tolist()}
             for k, (v, nm) in enumerate(zip(used.tolist(), names))]
    enames = model.edge_names(edges) if len(edges) else []
    s = model.spec
    elements = []
    for k, ((a, b), nm) in enumerate(zip(ends.tolist(), enames)):
        z = lay.vertex_axes[a] + lay.vertex_axes[b]
        z = z / np.linalg.norm(z)
        elements.append({"id": k, "name": nm, "nodes": [index[a], index[b]],
                         "section": {"width": s.beam_width, "height": s.beam_height}, "z_axis": z.tolist()})
    return {"unit": unit, "nodes": nodes, "elements": elements}


def write_line_model(path, model, unit: str = "m") -> str:
    """Write :func:`line_model` as JSON (atomically); returns the path."""
    atomic_write_text(path, json.dumps(line_model(model, unit), indent=1))
    return str(path)


def panel_mesh_obj(model) -> str:
    """The panel mesh as OBJ text: one ``v`` per panel-mesh vertex, one quad ``f`` per panel,
    each in a group ``g <panel name>``."""
    pm = model.layout.mesh
    names = model.panel_names()
    out = ["# cyclidic_cad panel mesh", f"# {pm.n_vertices} vertices, {pm.n_faces} panels"]
    out += [f"v {x!r} {y!r} {z!r}" for x, y, z in pm.vertices.tolist()]
    for nm, f in zip(names, pm.faces.tolist()):
        out.append(f"g {nm}")
        out.append("f " + " ".join(str(i + 1) for i in f))
    return "\n".join(out) + "\n"


def write_panel_obj(path, model) -> str:
    """Write :func:`panel_mesh_obj` (atomically); returns the path."""
    atomic_write_text(path, panel_mesh_obj(model))
    return str(path)
