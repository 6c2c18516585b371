"""Fabrication parts of a net: planar panels, torsion-free beams, curved members.

All three read the curvature-line panel layout of :func:`cyclidic_cad.fabrication.panel_layout`
(panels cut along the patches' curvature lines: planar circular quads, node axes = surface
normals, exactly torsion free).  Solids are made only of exact planar faces, or — for members —
of surfaces of revolution about each arc's circle axis:

* Panels: each panel quad offset along its corner axes by ``Thickness`` (the offset quad is
  planar and the four side quads are planar trapezoids), or the flat quads when ``Thickness``
  is 0.
* Beams: on every panel edge the planar quad ``(v_i, v_j, v_j + h a_j, v_i + h a_i)`` between the
  node axes ``a`` (``h = BeamHeight``, centred on the surface), thickened by ``BeamWidth``
  along its own normal.
* Members: along every *net* edge (a circular arc), the rectangle ``BeamWidth x BeamHeight``
  in the plane of the surface normal and the circle's axis, revolved about that axis through
  the arc's angle (its faces are planes, cones and cylinders of revolution, exactly).
"""
from __future__ import annotations

import math

import FreeCAD
import Part

from .base import Proxy, add_property, net_of

__all__ = ["Panels", "Beams", "Members", "layout_of"]

V = FreeCAD.Vector


def _vec(p):
    return V(float(p[0]), float(p[1]), float(p[2]))


def _common(obj):
    add_property(obj, "App::PropertyLink", "Net", "Fabrication", "The cyclidic net")
    add_property(obj, "App::PropertyInteger", "CountU", "Layout", "Panels along u of every patch", 2)
    add_property(obj, "App::PropertyInteger", "CountV", "Layout", "Panels along v of every patch", 2)
    add_property(obj, "App::PropertyInteger", "SolidCount", "Result", "Number of solids (or faces)", 0, mode=1)
    add_property(obj, "App::PropertyFloat", "MaxPlanarity", "Result",
                 "Largest panel planarity residual (relative)", 0.0, mode=1)
    add_property(obj, "App::PropertyFloat", "MaxTorsion", "Result",
                 "Largest node torsion over all panel edges (radians)", 0.0, mode=1)
    add_property(obj, "App::PropertyString", "Status", "Result", "Last error, empty when fine", "", mode=1)


def layout_of(obj):
    from cyclidic_cad.fabrication import panel_layout
    return panel_layout(net_of(obj.Net), counts=(max(1, int(obj.CountU)), max(1, int(obj.CountV))))


def _planar_solid(loops):
    """Solid bounded by planar polygon ``loops`` (each a list of points, closed implicitly)."""
    faces = [Part.Face(Part.makePolygon([_vec(p) for p in loop] + [_vec(loop[0])])) for loop in loops]
    shell = Part.Shell(faces)
    if not shell.isClosed():
        shell = shell.removeSplitter() if hasattr(shell, "removeSplitter") else shell
    solid = Part.Solid(shell)
    if solid.Volume < 0:
        solid.reverse()
    return solid


def _hexahedron(bottom, top):
    """Solid between quads ``bottom`` and ``top`` (4 corners each, corresponding)."""
    b, t = list(bottom), list(top)
    loops = [b[::-1], t] + [[b[k], b[(k + 1) % 4], t[(k + 1) % 4], t[k]] for k in range(4)]
    return _planar_solid(loops)


class _FabProxy(Proxy):
    def execute(self, obj):
        try:
            lay = layout_of(obj)
            shape, count = self.build(obj, lay)
        except Exception as exc:  # noqa: BLE001 - shown on the object, re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        obj.SolidCount = int(count)
        obj.MaxPlanarity = float(lay.mesh.planarity_residuals().max())
        obj.MaxTorsion = float(lay.torsion().max())
        obj.Status = ""
        obj.Shape = shape


class Panels(_FabProxy):
    TYPE = "Cyclidic::Panels"

    def setup(self, obj):
        _common(obj)
        add_property(obj, "App::PropertyDistance", "Thickness", "Panels",
                     "Panel thickness along the node axes (0: flat panels)", 40.0)

    def build(self, obj, lay):
        d = float(obj.Thickness.Value)
        if d == 0.0:
            q = lay.mesh.quads
            faces = [Part.Face(Part.makePolygon([_vec(p) for p in quad] + [_vec(quad[0])])) for quad in q]
            return Part.makeCompound(faces), len(faces)
        bottom, top = lay.panel_corners(0.0), lay.panel_corners(d)
        solids = [_hexahedron(b, t) for b, t in zip(bottom, top)]
        return Part.makeCompound(solids), len(solids)


class Beams(_FabProxy):
    TYPE = "Cyclidic::Beams"

    def setup(self, obj):
        _common(obj)
        add_property(obj, "App::PropertyLength", "BeamHeight", "Beams", "Beam height along the node axes", 200.0)
        add_property(obj, "App::PropertyLength", "BeamWidth", "Beams", "Beam width (0: planar plates only)", 40.0)

    def build(self, obj, lay):
        import numpy as np
        h, w = float(obj.BeamHeight.Value), float(obj.BeamWidth.Value)
        Vx = lay.mesh.vertices
        E = lay.mesh.edges
        A = lay.edge_axes
        out = []
        for (i, j), (ai, aj) in zip(E, A):
            quad = np.array([Vx[i] - 0.5 * h * ai, Vx[j] - 0.5 * h * aj, Vx[j] + 0.5 * h * aj, Vx[i] + 0.5 * h * ai])
            if w == 0.0:
                out.append(Part.Face(Part.makePolygon([_vec(p) for p in quad] + [_vec(quad[0])])))
                continue
            n = np.cross(quad[1] - quad[0], quad[3] - quad[0]) + np.cross(quad[3] - quad[2], quad[1] - quad[2])
            n = 0.5 * w * n / np.linalg.norm(n)
            out.append(_hexahedron(quad - n, quad + n))
        return Part.makeCompound(out), len(out)


class Members(_FabProxy):
    TYPE = "Cyclidic::Members"

    def setup(self, obj):
        _common(obj)
        add_property(obj, "App::PropertyLength", "BeamHeight", "Members", "Member height along the normal", 200.0)
        add_property(obj, "App::PropertyLength", "BeamWidth", "Members", "Member width", 80.0)

    def build(self, obj, lay):
        import numpy as np
        net = lay.net
        mesh = net.mesh
        h, w = float(obj.BeamHeight.Value), float(obj.BeamWidth.Value)
        tangents = net.edge_tangents()
        ef, es = mesh.edge_faces, mesh.edge_sides
        cn = net.corner_normals
        arc = net.arc_angles()
        out = []
        for e, (a, b) in enumerate(mesh.edges):
            p0, p1 = mesh.vertices[a], mesh.vertices[b]
            t = tangents[e]
            # surface normal at a, from the face that runs the edge a -> b (or the other one)
            if ef[e, 0] >= 0:
                n = cn[ef[e, 0], es[e, 0]]
            else:
                n = cn[ef[e, 1], (es[e, 1] + 1) % 4]
            side = np.cross(t, n)
            rect = [p0 + s * 0.5 * w * side + u * 0.5 * h * n for s, u in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            face = Part.Face(Part.makePolygon([_vec(p) for p in rect] + [_vec(rect[0])]))
            if abs(arc[e]) < 1e-12:  # a straight edge: extrude
                out.append(face.extrude(_vec(p1 - p0)))
                continue
            # the circle through p0 with tangent t and through p1 (its axis ax, centre on the side of the chord)
            chord = p1 - p0
            ax = np.cross(t, chord)
            ax = ax / np.linalg.norm(ax)
            nrm = np.cross(ax, t)  # in-plane, towards the centre
            radius = float(np.dot(chord, chord) / (2.0 * np.dot(chord, nrm)))
            centre = p0 + radius * nrm
            out.append(face.revolve(_vec(centre), _vec(ax), math.degrees(float(arc[e]))))
        return Part.makeCompound(out), len(out)
