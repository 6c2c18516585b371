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

__all__ = ["Panels", "Beams", "Members", "fabrication_model", "planar_solid", "planar_solids"]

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


def fabrication_model(obj, net=None, **spec):
    """The :class:`cyclidic_cad.fabrication.FabricationModel` of ``obj``'s net (or of the
    :class:`~cyclidic_cad.CyclidicNet` ``net``) with ``spec``."""
    from cyclidic_cad.fabrication import FabricationSpec, fabricate
    counts = (max(1, int(obj.CountU)), max(1, int(obj.CountV)))
    return fabricate(net_of(obj.Net) if net is None else net, FabricationSpec(counts=counts, **spec))


def planar_solid(loops):
    """A solid bounded by planar polygons ``loops`` (each ``(n, 3)``, outward), sharing edges.

    The general (slow) path, for polyhedra :func:`planar_solids` cannot take: coincident
    corners are merged, and ``Part.Shell`` (which checks, and sews what does not fit) and
    ``Part.Solid`` put it together; a negative volume is reversed."""
    edges = {}

    def edge(a, b):
        key = (min(a, b), max(a, b))
        if key not in edges:
            edges[key] = Part.LineSegment(points[key[0]], points[key[1]]).toShape()
        return edges[key]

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


def _topology(loops):
    """The edges of polygon ``loops`` (lists of vertex indices) and each loop as edge indices.

    Returns ``(edges, wires)``: ``edges`` the sorted vertex pairs ``(a, b)``, ``a < b`` (every
    edge is built once, running ``a -> b``, and shared by the faces on both sides);
    ``wires[f]`` loop ``f``'s edges in order, starting with an edge that the loop runs in its
    own direction ``a -> b``, so that ``Part.Wire`` keeps the loop's orientation."""
    pairs = sorted({(min(l[i], l[(i + 1) % len(l)]), max(l[i], l[(i + 1) % len(l)]))
                    for l in loops for i in range(len(l))})
    eid = {pr: i for i, pr in enumerate(pairs)}
    wires = []
    for l in loops:
        n = len(l)
        start = next(i for i in range(n) if l[i] < l[(i + 1) % n])
        r = [l[(start + i) % n] for i in range(n)]
        wires.append([eid[(min(r[i], r[(i + 1) % n]), max(r[i], r[(i + 1) % n]))] for i in range(n)])
    return pairs, wires


def _solid_faces(verts, planes, edge_ids, wires):
    """The faces of one polyhedron: ``verts`` its corners as ``[x, y, z]`` lists, ``planes`` its
    face planes as ``[px, py, pz, nx, ny, nz]`` (a point and the outward normal); each face is
    that exact plane bounded by a wire of edges shared with the neighbouring faces."""
    vs = [Part.Vertex(x, y, z) for x, y, z in verts]
    es = [Part.Edge(vs[a], vs[b]) for a, b in edge_ids]
    return [Part.Face(Part.Plane(V(q[0], q[1], q[2]), V(q[3], q[4], q[5])), [Part.Wire([es[e] for e in w])])
            for q, w in zip(planes, wires)]


def _plane_frames(planes):
    """``planes: (k, nf, 4)`` with ``n . x = d`` -> ``(k, nf, 6)``: the plane's point nearest the
    origin ``d n / |n|^2`` and its normal ``n``."""
    import numpy as np
    n, d = planes[..., :3], planes[..., 3:]
    return np.concatenate([n * (d / np.einsum("...i,...i->...", n, n)[..., None]), n], axis=-1)


def planar_solids(ps):
    """The solids of :class:`~cyclidic_cad.fabrication.PlanarSolids` ``ps`` as ``Part.Solid``.

    All solids of ``ps`` share one topology, so only the first is put together by
    ``Part.Shell``/``Part.Solid`` (which check it and would sew or re-orient it); if that
    template is a valid solid made of exactly the faces given, every solid is that template
    with its faces replaced (``Shape.replaceShape``: no check, no sewing, no orientation
    search), each face on the core's exact plane with the core's corners, the edges shared
    by both neighbouring faces.  A solid whose core volume is not positive (inside out or
    flat), and every solid when the template is not valid, goes through :func:`planar_solid`."""
    import numpy as np
    k = len(ps)
    if k == 0:
        return []
    edge_ids, wires = _topology([list(l) for l in ps.faces])
    verts, planes = ps.vertices.tolist(), _plane_frames(np.asarray(ps.planes, dtype=float)).tolist()
    vols = np.asarray(ps.volumes())
    first = template = None
    for t in np.flatnonzero(vols > 0)[:1]:
        try:
            first = _solid_faces(verts[t], planes[t], edge_ids, wires)
            template = Part.Solid(Part.Shell(first))
        except Part.OCCError:
            break
    if template is None or not (template.isValid() and template.Volume > 0 and len(template.Faces) == len(first)
                                and all(a.isSame(b) for a, b in zip(template.Faces, first))):
        return [planar_solid(ps.face_loops(i)) for i in range(k)]
    out = []
    for i in range(k):
        s = None
        if vols[i] > 0:
            try:
                s = template.replaceShape(list(zip(first, _solid_faces(verts[i], planes[i], edge_ids, wires))))
            except Part.OCCError:  # e.g. two corners of this solid coincide: no edge between them
                s = None
        out.append(planar_solid(ps.face_loops(i)) if s is None else s)
    return out


class _FabProxy(Proxy):
    def volumes(self, model, solids):
        """The volume of every solid: the core's closed form for planar solids (the FreeCAD
        solids have exactly its corners; tests compare both), FreeCAD's own otherwise."""
        ps = self.planar(model)
        return [s.Volume for s in solids] if ps is None else ps.volumes().tolist()

    def planar(self, model):
        return None

    def execute(self, obj):
        try:
            net, spec = net_of(obj.Net), self.spec(obj)
            # what the solids depend on (the net is an immutable value: == compares its mesh,
            # frame, creases and tolerance); unchanged (e.g. only the net's Thickness or a
            # display property changed), the shape and results are kept as they are
            key = (net, int(obj.CountU), int(obj.CountV), tuple(sorted(spec.items())))
            if getattr(self, "_built", None) == key and not obj.Shape.isNull() and not obj.Status:
                return
            self._built = None
            model = fabrication_model(obj, net, **spec)
            solids = self.build(obj, model)
        except Exception as exc:  # noqa: BLE001 - shown on the object, re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        lay = model.layout
        obj.SolidCount = len(solids)
        obj.PartNames = [str(n) for n in self.names(model)]
        obj.MaxPlanarity = float(lay.mesh.planarity_residuals().max())
        obj.MaxTorsion = float(lay.torsion().max())
        obj.MinVolume = float(min(self.volumes(model, solids), default=0.0))
        obj.Status = ""
        obj.Shape = Part.makeCompound(solids)
        self._built = key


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
        return planar_solids(model.panels)

    def planar(self, model):
        return model.panels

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
        return [] if model.beams is None else planar_solids(model.beams)

    def planar(self, model):
        return model.beams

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
