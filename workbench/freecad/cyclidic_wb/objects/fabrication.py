"""Fabrication parts of a net: planar panels, torsion-free beams, curved members.

The solids come from the fabrication layer, :func:`cyclidic_cad.fabrication.fabricate`. It gives
kernel-neutral descriptions, and here they are built with FreeCAD's ``Part``, without any
approximation:

* Panels and Beams (:class:`~cyclidic_cad.fabrication.PlanarSolids`): every face is a planar
  polygon whose vertices are intersections of the exact face planes. It is built as
  ``Part.Face(Part.makePolygon(loop))``, and the faces are put together as one closed shell and
  solid per part.
* Members (:class:`~cyclidic_cad.fabrication.MemberSet`): the profile rectangle in the plane of
  the node axis and the circle's axis, revolved about that axis by the arc's angle (its faces
  are planes, cones and cylinders of revolution), or extruded along a straight arc.

All three read the curvature-line panel layout (``CountU`` x ``CountV`` panels per patch).
"""
from __future__ import annotations

import math

import FreeCAD
import Part

from .base import Proxy, add_property, net_of

__all__ = ["Panels", "Beams", "Members", "fabrication_model", "planar_solid"]

V = FreeCAD.Vector


def _vec(p):
    return V(float(p[0]), float(p[1]), float(p[2]))


def _enum(obj, name, group, doc, values, default):
    if name not in obj.PropertiesList:
        obj.addProperty("App::PropertyEnumeration", name, group, doc)
        setattr(obj, name, list(values))
        setattr(obj, name, default)


def _common(obj):
    add_property(obj, "App::PropertyLink", "Net", "Fabrication", "The cyclidic net")
    add_property(obj, "App::PropertyInteger", "CountU", "Layout", "Panels along u of every patch", 2)
    add_property(obj, "App::PropertyInteger", "CountV", "Layout", "Panels along v of every patch", 2)
    add_property(obj, "App::PropertyInteger", "SolidCount", "Result", "Number of solids", 0, mode=1)
    add_property(obj, "App::PropertyFloat", "MaxPlanarity", "Result",
                 "Largest panel planarity residual of the layout (relative)", 0.0, mode=1)
    add_property(obj, "App::PropertyFloat", "MaxTorsion", "Result",
                 "Largest node torsion over all panel edges (radians)", 0.0, mode=1)
    add_property(obj, "App::PropertyFloat", "MinVolume", "Result", "Smallest solid volume (mm^3)", 0.0, mode=1)
    add_property(obj, "App::PropertyStringList", "PartNames", "Result",
                 "Name of each solid (the names of cyclidic_cad.fabrication: panel_p<patch>_u<i>_v<j>, "
                 "beam_..., member_p<face>_s<side>), in the order of the shape's solids", mode=1)
    add_property(obj, "App::PropertyString", "Status", "Result", "Last error, empty when fine", "", mode=1)


def fabrication_model(obj, **spec):
    """The :class:`cyclidic_cad.fabrication.FabricationModel` of ``obj``'s net with ``spec``."""
    from cyclidic_cad.fabrication import FabricationSpec, fabricate
    counts = (max(1, int(obj.CountU)), max(1, int(obj.CountV)))
    return fabricate(net_of(obj.Net), FabricationSpec(counts=counts, **spec))


def planar_solid(loops):
    """A solid bounded by planar polygons ``loops`` (each ``(n, 3)``, outward), sharing edges."""
    edges = {}

    def edge(a, b):
        key = (min(a, b), max(a, b))
        if key not in edges:
            edges[key] = Part.LineSegment(points[key[0]], points[key[1]]).toShape()
        return edges[key]

    # merge coincident vertices so that neighbouring faces share their edges
    points, index = [], {}
    faces = []
    for loop in loops:
        ids = []
        for p in loop:
            k = tuple(round(float(x), 9) for x in p)
            if k not in index:
                index[k] = len(points)
                points.append(_vec(p))
            ids.append(index[k])
        faces.append(ids)
    shell = Part.Shell([Part.Face(Part.Wire([edge(ids[i], ids[(i + 1) % len(ids)]) for i in range(len(ids))]))
                        for ids in faces])
    solid = Part.Solid(shell)
    if solid.Volume < 0:
        solid.reverse()
    return solid


def _planar_compound(ps):
    solids = [planar_solid(ps.face_loops(i)) for i in range(len(ps))]
    return Part.makeCompound(solids), solids


class _FabProxy(Proxy):
    def execute(self, obj):
        try:
            model = fabrication_model(obj, **self.spec(obj))
            solids = self.build(obj, model)
        except Exception as exc:  # noqa: BLE001 - shown on the object, re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        lay = model.layout
        obj.SolidCount = len(solids)
        obj.PartNames = [str(n) for n in self.names(model)]
        obj.MaxPlanarity = float(lay.mesh.planarity_residuals().max())
        obj.MaxTorsion = float(lay.torsion().max())
        obj.MinVolume = float(min((s.Volume for s in solids), default=0.0))
        obj.Status = ""
        obj.Shape = Part.makeCompound(solids)


class Panels(_FabProxy):
    """Planar panels: the layout's panels between two vertex offsets (planar, parallel)."""

    TYPE = "Cyclidic::Panels"

    def setup(self, obj):
        _common(obj)
        add_property(obj, "App::PropertyLength", "Thickness", "Panels", "Panel thickness along the node axes", 40.0)
        add_property(obj, "App::PropertyDistance", "PanelOffset", "Panels",
                     "Offset of the panel's bottom face from the surface along the node axes", 0.0)
        add_property(obj, "App::PropertyLength", "JointGap", "Panels", "Width of the joints between panels", 0.0)

    def spec(self, obj):
        return dict(panels=True, beams="none", members=False, panel_thickness=float(obj.Thickness.Value),
                    panel_offset=float(obj.PanelOffset.Value), joint_gap=float(obj.JointGap.Value))

    def build(self, obj, model):
        return _planar_compound(model.panels)[1]

    def names(self, model):
        return model.panels.names


class Beams(_FabProxy):
    """Torsion-free beams on the panel edges: planar faces between neighbouring node axes,
    mitred or square where they meet."""

    TYPE = "Cyclidic::Beams"

    def setup(self, obj):
        from cyclidic_cad.fabrication import BEAM_FAMILIES
        _common(obj)
        add_property(obj, "App::PropertyLength", "BeamHeight", "Beams", "Beam height along the node axes", 200.0)
        add_property(obj, "App::PropertyLength", "BeamWidth", "Beams", "Beam width", 40.0)
        add_property(obj, "App::PropertyDistance", "BeamOffset", "Beams",
                     "Offset of the beam's bottom from the surface along the node axes", -200.0)
        _enum(obj, "BeamFamily", "Beams", "Which panel edges carry beams", BEAM_FAMILIES, "all")
        _enum(obj, "BeamJoint", "Beams", "How beams meet at a node", ("mitre", "square"), "mitre")

    def spec(self, obj):
        return dict(panels=False, beams=str(obj.BeamFamily), members=False, beam_height=float(obj.BeamHeight.Value),
                    beam_width=float(obj.BeamWidth.Value), beam_offset=float(obj.BeamOffset.Value),
                    beam_joint=str(obj.BeamJoint))

    def build(self, obj, model):
        return [] if model.beams is None else _planar_compound(model.beams)[1]

    def names(self, model):
        return [] if model.beams is None else model.beams.names


class Members(_FabProxy):
    """Curved members along the net's arcs: a rectangle revolved about each arc's circle axis."""

    TYPE = "Cyclidic::Members"

    def setup(self, obj):
        _common(obj)
        add_property(obj, "App::PropertyLength", "BeamHeight", "Members", "Member height along the node axis", 200.0)
        add_property(obj, "App::PropertyLength", "BeamWidth", "Members", "Member width", 80.0)
        add_property(obj, "App::PropertyDistance", "MemberOffset", "Members",
                     "Offset of the member's bottom from the surface along the node axis", -200.0)

    def spec(self, obj):
        return dict(panels=False, beams="none", members=True, beam_height=float(obj.BeamHeight.Value),
                    beam_width=float(obj.BeamWidth.Value), member_offset=float(obj.MemberOffset.Value))

    def names(self, model):
        return model.members.names

    def build(self, obj, model):
        ms = model.members
        out = []
        for i in range(len(ms)):
            prof = ms.profile[i]
            face = Part.Face(Part.makePolygon([_vec(p) for p in prof] + [_vec(prof[0])]))
            if ms.angle[i] == 0.0:
                out.append(face.extrude(_vec(ms.extrusion[i])))
            else:
                out.append(face.revolve(_vec(ms.axis_point[i]), _vec(ms.axis_dir[i]), math.degrees(float(ms.angle[i]))))
        return out
