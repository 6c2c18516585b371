"""3DM (Rhino / openNURBS) through ``rhino3dm``: the exact surface and creases as NURBS, the
planar fabrication solids as closed meshes (their faces are exactly planar polygons), one layer
per group, every object named.

* ``surface``: one rational degree-(2, 2) ``NurbsSurface`` per patch, poles and weights those of
  :meth:`PatchSet.nurbs` (homogeneous control points, openNURBS knot convention: the end knots
  once fewer than in STEP), named ``patch <f>``;
* ``creases``: one rational quadratic ``NurbsCurve`` per crease edge, named ``crease <p> edge a-b``;
* ``panels`` / ``beams``: one mesh per solid with its stable name (``panel_p0_u1_v0``).

>>> import os, tempfile, rhino3dm
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.exchange.rhino import write_3dm
>>> net = CyclidicNet.natural(primitives.torus(nu=4, nv=3, u_range=(0, 1), v_range=(0, 1)))
>>> path = write_3dm(os.path.join(tempfile.mkdtemp(), "t.3dm"), net)
>>> f = rhino3dm.File3dm.Read(path)
>>> len(f.Objects), [layer.Name for layer in f.Layers]
(12, ['surface'])
"""
from __future__ import annotations

import numpy as np

from ..atomic import atomic_path, writer_error
from ..net import CyclidicNet
from . import require

__all__ = ["write_3dm", "nurbs_surface", "arc_curve"]

COLORS = {"surface": (204, 204, 199), "creases": (217, 38, 26), "panels": (140, 190, 230), "beams": (150, 110, 70)}


def _knots(knots, mults):
    """openNURBS knot vector (``n + order - 2`` values: the end knots repeated ``degree`` times)."""
    out = []
    for k, m in zip(np.asarray(knots).tolist(), np.asarray(mults).tolist()):
        out += [k] * int(m)
    return out[1:-1]


def nurbs_surface(ns):
    """A ``rhino3dm.NurbsSurface`` from a :class:`~cyclidic_cad.patches.NurbsSurface`."""
    r = require("rhino3dm")
    P, W = ns.points, ns.weights
    nu, nv = W.shape
    s = r.NurbsSurface.Create(3, True, ns.u_degree + 1, ns.v_degree + 1, nu, nv)
    for i in range(nu):
        for j in range(nv):
            w = float(W[i, j])
            x, y, z = (float(c) * w for c in P[i, j])
            s.Points[i, j] = r.Point4d(x, y, z, w)
    for k, val in enumerate(_knots(ns.u_knots, ns.u_mults)):
        s.KnotsU[k] = val
    for k, val in enumerate(_knots(ns.v_knots, ns.v_mults)):
        s.KnotsV[k] = val
    return s


def arc_curve(H):
    """A rational quadratic ``rhino3dm.NurbsCurve`` from a homogeneous arc ``H: (3, 4)``
    (``(w P, w)``, positive weights: arcs under 180 degrees)."""
    r = require("rhino3dm")
    c = r.NurbsCurve(4, True, 3, 3)
    for a, (x, y, z, w) in enumerate(np.asarray(H, dtype=float).tolist()):
        c.Points[a] = r.Point4d(x, y, z, w)
    for k, val in enumerate([0.0, 0.0, 1.0, 1.0]):
        c.Knots[k] = val
    return c


def _mesh(vertices, loops):
    r = require("rhino3dm")
    m = r.Mesh()
    for x, y, z in np.asarray(vertices, dtype=float).tolist():
        m.Vertices.Add(x, y, z)
    for loop in loops:
        loop = list(loop)
        if len(loop) in (3, 4):
            m.Faces.AddFace(*loop)
        else:                                  # fan of a convex planar polygon
            for k in range(1, len(loop) - 1):
                m.Faces.AddFace(loop[0], loop[k], loop[k + 1])
    m.Normals.ComputeNormals()
    return m


def write_3dm(path, net: CyclidicNet | None = None, fabrication=None, unit: str = "m", name: str = "cyclidic") -> str:
    """Write the net's surface and creases and/or a fabrication model's panels and beams to a
    3DM file (atomically); ``unit`` ``"m"`` or ``"mm"`` is the file's model unit.  Returns the path."""
    r = require("rhino3dm")
    if net is None and fabrication is not None:
        net = fabrication.layout.net
    f = r.File3dm()
    f.Settings.ModelUnitSystem = {"m": r.UnitSystem.Meters, "mm": r.UnitSystem.Millimeters}[unit]
    f.ApplicationName = "cyclidic_cad"
    layers = {}

    def layer(nm):
        if nm not in layers:
            L = r.Layer()
            L.Name = nm
            L.Color = (*COLORS.get(nm, (128, 128, 128)), 255)
            layers[nm] = f.Layers.Add(L)
        return layers[nm]

    def attrs(nm, lay):
        a = r.ObjectAttributes()
        a.Name = nm
        a.LayerIndex = layer(lay)
        return a

    if net is not None:
        ps = net.patches
        for i in range(len(ps)):
            f.Objects.AddSurface(nurbs_surface(ps.nurbs(i)), attrs(f"patch {i}", "surface"))
        if len(net.crease_edges):
            ef, es = net.mesh.edge_faces, net.mesh.edge_sides
            H = ps.edge_homogeneous()
            for e in net.crease_edges.tolist():
                a, b = (int(x) for x in net.mesh.edges[e])
                f.Objects.AddCurve(arc_curve(H[ef[e, 0], es[e, 0]]),
                                   attrs(f"crease {int(net.crease_of_edge[e])} edge {a}-{b}", "creases"))
    if fabrication is not None:
        for group, solids in (("panels", fabrication.panels), ("beams", fabrication.beams)):
            if solids is None:
                continue
            for i, nm in enumerate(solids.names):
                f.Objects.AddMesh(_mesh(solids.vertices[i], solids.faces), attrs(nm, group))
    with atomic_path(path) as tmp:
        if not f.Write(tmp, 7):
            raise writer_error(path, "rhino3dm", tmp)
    return str(path)
