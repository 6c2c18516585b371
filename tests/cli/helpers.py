"""Shared helpers of the command-line tests: run ``main`` in-process, read back what it wrote."""
from __future__ import annotations

import io
import json
import os

import numpy as np

from cyclidic_cad.cli import main

BACKGROUND = (250, 250, 248)


def run(*argv):
    """``(status, stdout, stderr)`` of ``cyclidic-cad argv...``."""
    out, err = io.StringIO(), io.StringIO()
    status = main([str(a) for a in argv], stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


def report(out_dir, name):
    with open(os.path.join(out_dir, f"{name}.report.json"), encoding="utf-8") as fh:
        return json.load(fh)


def listing(path):
    """Every file under ``path`` (relative), hidden ones included."""
    if not os.path.exists(path):
        return []
    return sorted(os.path.relpath(os.path.join(d, f), path) for d, _, fs in os.walk(path) for f in fs)


def reimport_step(path):
    """Read a STEP file with ``STEPControl_Reader``: ``(valid, n_faces, surface type names)``."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.GeomAbs import GeomAbs_BSplineSurface, GeomAbs_Plane
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    r = STEPControl_Reader()
    assert r.ReadFile(path) == IFSelect_RetDone, path
    r.TransferRoots()
    shape = r.OneShape()
    kinds = {}
    ex = TopExp_Explorer(shape, TopAbs_FACE)
    n = 0
    while ex.More():
        t = BRepAdaptor_Surface(TopoDS.Face_s(ex.Current())).GetType()
        name = {GeomAbs_BSplineSurface: "bspline", GeomAbs_Plane: "plane"}.get(t, "other")
        kinds[name] = kinds.get(name, 0) + 1
        n += 1
        ex.Next()
    return bool(BRepCheck_Analyzer(shape).IsValid()), n, kinds


def image_stats(path):
    """``(size, grey variance, fraction of non-background pixels, fraction of crease-red pixels)``."""
    from PIL import Image
    with Image.open(path) as im:
        im.load()
        a = np.asarray(im.convert("RGB"), dtype=float)
    grey = a.mean(axis=2)
    model = np.any(np.abs(a - np.array(BACKGROUND)) > 12, axis=2)
    red = (a[..., 0] > 170) & (a[..., 1] < 110) & (a[..., 2] < 110)
    return (a.shape[1], a.shape[0]), float(grey.var()), float(model.mean()), float(red.mean())
