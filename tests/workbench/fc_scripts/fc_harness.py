"""Helpers for scripts that the workbench tests run inside ``freecadcmd``.

Input parameters come as JSON in ``$CYCLIDIC_TEST_IN``; the script's results are written as
JSON to ``$CYCLIDIC_TEST_OUT`` (a traceback under ``"error"`` if it failed).  Measurements are
made on FreeCAD's own shapes (``Part`` faces and edges), independently of the workbench's code.
"""
import json
import math
import os
import sys
import traceback

import numpy as np


def params():
    path = os.environ.get("CYCLIDIC_TEST_IN")
    if not path or not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def workdir():
    return os.environ["CYCLIDIC_TEST_DIR"]


def run(main):
    out = {}
    try:
        res = main(params())
        out.update(res or {})
    except Exception:  # noqa: BLE001 - reported to pytest
        out["error"] = traceback.format_exc()
    with open(os.environ["CYCLIDIC_TEST_OUT"], "w") as f:
        json.dump(out, f, default=float)
    sys.__stderr__.flush()


def face_samples(face, n=5):
    """Points ``(k, 3)`` of a face on an ``n x n`` grid of its parameter range."""
    u0, u1, v0, v1 = face.ParameterRange
    pts = []
    for u in np.linspace(u0, u1, n):
        for v in np.linspace(v0, v1, n):
            p = face.Surface.value(float(u), float(v))
            pts.append((p.x, p.y, p.z))
    return np.array(pts)


def surface_info(shape):
    """Per-face surface facts: type, rational, degrees."""
    import Part
    info = []
    for f in shape.Faces:
        s = f.Surface
        is_bs = isinstance(s, Part.BSplineSurface)
        info.append({"type": type(s).__name__, "bspline": is_bs,
                     "rational": bool(is_bs and (s.isURational() or s.isVRational())),
                     "u_rational": bool(is_bs and s.isURational()), "v_rational": bool(is_bs and s.isVRational()),
                     "udeg": int(s.UDegree) if is_bs else -1, "vdeg": int(s.VDegree) if is_bs else -1})
    return info


def normal_angles_across(shell, edge, n=7):
    """Angles (rad) between the two faces' normals along ``edge`` (measured on the FreeCAD faces)."""
    import Part
    faces = shell.ancestorsOfType(edge, Part.Face)
    if len(faces) != 2:
        return None
    a, b = faces
    t0, t1 = edge.ParameterRange
    out = []
    for t in np.linspace(t0, t1, n):
        p = edge.valueAt(float(t))
        na = a.normalAt(*a.Surface.parameter(p))
        nb = b.normalAt(*b.Surface.parameter(p))
        out.append(math.atan2(na.cross(nb).Length, na.dot(nb)))
    return out


def edge_key(edge, vertices, tol):
    """Mesh vertex pair (lo, hi) of a shape edge's ends, or None."""
    ids = []
    for v in (edge.Vertexes[0], edge.Vertexes[-1]):
        d = np.linalg.norm(vertices - np.array([v.X, v.Y, v.Z]), axis=1)
        i = int(np.argmin(d))
        if d[i] > tol:
            return None
        ids.append(i)
    return (min(ids), max(ids))


def torus_distance(p, R, r):
    p = np.asarray(p)
    rho = np.hypot(p[:, 0], p[:, 1])
    return np.abs(np.hypot(rho - R, p[:, 2]) - r)
