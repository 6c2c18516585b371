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
                         text_height: float | None = None) -> dict:
    """Write every panel of a :class:`~cyclidic_cad.fabrication.FabricationModel` (its face at the
    lower panel offset) flattened and nested on sheets of ``sheet = (width, height)`` model units,
    ``gap`` apart.  Returns ``{"path", "sheets", "panels"}``."""
    from ..exchange import require
    from ..atomic import atomic_path
    ezdxf = require("ezdxf")
    lay = model.layout
    corners = lay.panel_corners(model.spec.panel_offset)
    names = model.panel_names()
    flat = flatten_panels(corners)
    lo = flat.min(axis=1)
    size = flat.max(axis=1) - lo
    where, off = nest(size, sheet, gap)
    th = text_height or 0.04 * float(np.median(size.min(axis=1)))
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
        lengths = np.linalg.norm(np.roll(corners[i], -1, axis=0) - corners[i], axis=1)
        label = f"{nm}  " + " ".join(f"{v:.4f}" for v in lengths)
        centre = pts.mean(axis=0)
        msp.add_text(label, height=th, dxfattribs={"layer": "TEXT"}).set_placement(
            tuple(centre), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    with atomic_path(path) as tmp:
        doc.saveas(tmp)
    return {"path": str(path), "sheets": int(where.max()) + 1 if len(where) else 0, "panels": len(names)}
