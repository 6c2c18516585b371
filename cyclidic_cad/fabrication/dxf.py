"""DXF cutting sheets through ``ezdxf``: every panel flattened in its own plane (an isometry:
its edge lengths and angles are the panel's), labelled with its id and dimensions, nested on
rectangular sheets by shelf packing.

Layers: ``SHEET`` (sheet borders), ``OUTLINE`` (one closed polyline per panel), ``TEXT`` (the
panel name and its four edge lengths in the drawing unit).  Units: the model's (``$INSUNITS``
set to metres or millimetres).

>>> import os, tempfile, ezdxf
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> from cyclidic_cad.fabrication.dxf import write_cutting_sheets
>>> net = CyclidicNet.natural(primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1)))
>>> fm = fabricate(net, FabricationSpec(counts=2))
>>> info = write_cutting_sheets(os.path.join(tempfile.mkdtemp(), "c.dxf"), fm, sheet=(20.0, 10.0))
>>> doc = ezdxf.readfile(info["path"])
>>> len(doc.modelspace().query("LWPOLYLINE[layer=='OUTLINE']")), info["sheets"] >= 1
(16, True)
"""
from __future__ import annotations

import numpy as np

from ..errors import CyclidicInputError

__all__ = ["flatten_panels", "nest", "write_cutting_sheets"]


def flatten_panels(corners) -> np.ndarray:
    """Planar panels ``corners: (k, n, 3)`` in their own plane: ``(k, n, 2)``, corner 0 at the
    origin, edge 0 -> 1 along +x, counter-clockwise about the panel normal (the side of
    ``(c1 - c0) x (c3 - c0)``)."""
    c = np.asarray(corners, dtype=float)
    x = c[:, 1] - c[:, 0]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    n = np.cross(c[:, 1] - c[:, 0], c[:, -1] - c[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    y = np.cross(n, x)
    d = c - c[:, :1]
    return np.stack([np.einsum("kni,ki->kn", d, x), np.einsum("kni,ki->kn", d, y)], axis=-1)


def _flatten_like(points, corners) -> np.ndarray:
    """The planar polygon ``points: (k, 3)`` in the frame :func:`flatten_panels` gives the panel
    ``corners: (4, 3)`` it was cut from (its corner 0 at the origin, edge 0 -> 1 along +x)."""
    c = np.asarray(corners, dtype=float)
    x = c[1] - c[0]
    x /= np.linalg.norm(x)
    n = np.cross(c[1] - c[0], c[-1] - c[0])
    n /= np.linalg.norm(n)
    y = np.cross(n, x)
    d = np.asarray(points, dtype=float) - c[0]
    return np.stack([d @ x, d @ y], axis=-1)


def nest(sizes, sheet, gap: float):
    """Shelf packing of rectangles ``sizes: (k, 2)`` on sheets ``(width, height)``: returns
    ``(sheet index (k,), offset (k, 2))``; a rectangle larger than the sheet raises
    :class:`CyclidicInputError` naming it."""
    W, H = sheet
    order = np.argsort(-np.asarray(sizes)[:, 1], kind="stable")
    where = np.zeros(len(sizes), dtype=np.int64)
    off = np.zeros((len(sizes), 2))
    s, x, y, shelf = 0, gap, gap, 0.0
    for i in order.tolist():
        w, h = sizes[i]
        if w + 2 * gap > W or h + 2 * gap > H:
            raise CyclidicInputError(f"panel {i} ({w:.4g} x {h:.4g}) does not fit on a {W:g} x {H:g} sheet",
                                     face=i, parameter="sheet")
        if x + w + gap > W:                    # next shelf
            x, y, shelf = gap, y + shelf + gap, 0.0
        if y + h + gap > H:                    # next sheet
            s, x, y, shelf = s + 1, gap, gap, 0.0
        where[i], off[i] = s, (x, y)
        x += w + gap
        shelf = max(shelf, h)
    return where, off


def write_cutting_sheets(path, model, sheet=(3.0, 1.5), gap: float = 0.02, unit: str = "m",
                         text_height: float | None = None, trimmed=None) -> dict:
    """Write every panel of a :class:`~cyclidic_cad.fabrication.FabricationModel` (its face at the
    lower panel offset) flattened and nested on sheets of ``sheet = (width, height)`` model units,
    ``gap`` apart.  ``trimmed``: a :class:`~cyclidic_cad.fabrication.trim.TrimmedFabrication`
    (a net cut at its outline): the panels wholly inside, and the cut ones with their true
    outlines (named ``"... (cut)"``, labelled with their side lengths).  Returns ``{"path",
    "sheets", "panels"}``."""
    from ..exchange import require
    from ..atomic import atomic_path
    ezdxf = require("ezdxf")
    lay = model.layout
    corners = lay.panel_corners(model.spec.panel_offset)
    names = model.panel_names()
    flat = list(flatten_panels(corners))
    if trimmed is not None:   # a net trimmed at its outline: the panels inside, then the cut ones' true outlines
        keep = np.asarray(trimmed.kept.get("panels", np.arange(len(names))), dtype=np.int64)
        cut = [c for c in trimmed.cut.get("panels", []) if c.outline is not None and len(c.outline) >= 3]
        flat = [flat[i] for i in keep] + [_flatten_like(c.outline, corners[c.index]) for c in cut]
        corners = [corners[i] for i in keep] + [c.outline for c in cut]
        names = [names[i] for i in keep] + [f"{c.name} (cut)" for c in cut]
    lo = np.array([f.min(axis=0) for f in flat]).reshape(-1, 2)
    size = np.array([f.max(axis=0) for f in flat]).reshape(-1, 2) - lo
    where, off = nest(size, sheet, gap)
    th = text_height or (0.04 * float(np.median(size.min(axis=1))) if len(size) else 0.01)
    doc = ezdxf.new("R2010", setup=True)
    doc.units = {"m": ezdxf.units.M, "mm": ezdxf.units.MM}[unit]
    for nm, col in (("SHEET", 8), ("OUTLINE", 1), ("TEXT", 7)):
        doc.layers.add(nm, color=col)
    msp = doc.modelspace()
    pitch = sheet[0] + 10 * gap
    for s in range(int(where.max()) + 1 if len(where) else 0):
        x0 = s * pitch
        msp.add_lwpolyline([(x0, 0), (x0 + sheet[0], 0), (x0 + sheet[0], sheet[1]), (x0, sheet[1])], close=True,
                           dxfattribs={"layer": "SHEET"})
    for i, nm in enumerate(names):
        pts = flat[i] - lo[i] + off[i] + (where[i] * pitch, 0.0)
        msp.add_lwpolyline(pts.tolist(), close=True, dxfattribs={"layer": "OUTLINE"})
        c3 = np.asarray(corners[i])
        lengths = np.linalg.norm(np.roll(c3, -1, axis=0) - c3, axis=1)
        if len(lengths) > 8:   # a cut panel's sampled outline: its area instead of its sides
            f2 = flat[i]
            area = 0.5 * abs(np.dot(f2[:, 0], np.roll(f2[:, 1], -1)) - np.dot(f2[:, 1], np.roll(f2[:, 0], -1)))
            label = f"{nm}  area {area:.4f}"
        else:
            label = f"{nm}  " + " ".join(f"{v:.4f}" for v in lengths)
        centre = pts.mean(axis=0)
        msp.add_text(label, height=th, dxfattribs={"layer": "TEXT"}).set_placement(
            tuple(centre), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    with atomic_path(path) as tmp:
        doc.saveas(tmp)
    return {"path": str(path), "sheets": int(where.max()) + 1 if len(where) else 0, "panels": len(names)}
