"""The generalized cyclidic net as a FeaturePython object.

``Shape`` is one shell of exact rational biquadratic B-spline faces (one per quad) with shared
arc edges.  Crease polylines are properties (``CreaseEdges``: ``"a-b b-c ..."`` per crease,
``CreaseAngles`` in degrees, positive = ridge); after a recompute ``CreaseEdgeIndices`` names the
shape's crease edges (``Edge<i>``, 1-based) and ``CreaseAnglesMeasured`` holds the normal angle
measured across each of them on the FreeCAD faces.
"""
from __future__ import annotations

import math

import FreeCAD

from .base import Proxy, add_property, mesh_of

__all__ = ["CyclidicNetFeature", "frame_angles"]


def frame_angles(mesh, frame):
    """``(theta, lam, psi)`` (radians) with ``Frame.from_angles(face, vertex, theta, lam, psi,
    mesh)`` equal to ``frame``."""
    import numpy as np
    from cyclidic_cad.frames import _default_tangent

    F = frame.matrix(mesh)
    n, t = F[:, 2], F[:, 0]
    theta = float(np.arccos(np.clip(n[2], -1.0, 1.0)))
    lam = float(np.arctan2(n[1], n[0]))
    rule = _default_tangent(mesh, frame.face, frame.corner(mesh), n)
    psi = float(np.arctan2(np.dot(np.cross(rule, t), n), np.dot(rule, t)))
    return theta, lam, psi


class CyclidicNetFeature(Proxy):
    TYPE = "Cyclidic::Net"

    def setup(self, obj):
        add_property(obj, "App::PropertyLink", "Mesh", "Net", "The circular mesh")
        if "FrameMode" not in obj.PropertiesList:
            obj.addProperty("App::PropertyEnumeration", "FrameMode", "Frame",
                            "Natural: the mesh's own curvature-line frame; Angles: Theta, Lambda, Psi")
            obj.FrameMode = ["Natural", "Angles"]
        add_property(obj, "App::PropertyInteger", "FrameFace", "Frame", "Face whose corner carries the frame", 0)
        add_property(obj, "App::PropertyInteger", "FrameVertex", "Frame",
                     "Mesh vertex of FrameFace carrying the frame (-1: the face's first vertex)", -1)
        add_property(obj, "App::PropertyAngle", "Theta", "Frame", "Polar angle of the seed normal", 0.0)
        add_property(obj, "App::PropertyAngle", "Lambda", "Frame", "Azimuth of the seed normal", 0.0)
        add_property(obj, "App::PropertyAngle", "Psi", "Frame",
                     "Rotation of the seed tangent about the normal, from the edge-chord rule", 0.0)
        add_property(obj, "App::PropertyStringList", "CreaseEdges", "Creases",
                     "One entry per crease polyline: vertex pairs 'a-b b-c ...'")
        add_property(obj, "App::PropertyFloatList", "CreaseAngles", "Creases",
                     "Crease angle of each polyline (degrees, positive = ridge)")
        add_property(obj, "App::PropertyBool", "FairTangent", "Fair",
                     "Fair also the tangent's rotation (3 angles instead of the paper's 2)", True)
        for name, doc in [("FairnessEnergy", "Sum over edges of the integral of curvature squared (1/mm)"),
                          ("EnergyBeforeFair", "Fairness energy before the last Fair"),
                          ("ClosureError", "Largest frame mismatch around closed loops (holonomy)"),
                          ("MaxEdgeMismatch", "Largest gap between the two sides of a shared edge (mm)")]:
            add_property(obj, "App::PropertyFloat", name, "Result", doc, 0.0, mode=1)
        add_property(obj, "App::PropertyInteger", "PatchCount", "Result", "Number of cyclide patches", 0, mode=1)
        add_property(obj, "App::PropertyInteger", "SplitPatches", "Result",
                     "Patches represented with more than one Bezier span (positive weights)", 0, mode=1)
        add_property(obj, "App::PropertyIntegerList", "CreaseEdgeIndices", "Result",
                     "Shape edges on creases (Edge<i>, 1-based)", mode=1)
        add_property(obj, "App::PropertyFloatList", "CreaseAnglesMeasured", "Result",
                     "Normal angle measured across each crease edge on the FreeCAD faces (degrees)", mode=1)
        add_property(obj, "App::PropertyString", "Status", "Result", "Last error, empty when fine", "", mode=1)

    # ------------------------------------------------------------------ core objects
    def creases(self, obj):
        from cyclidic_cad import Crease, CreaseError
        from ..creases import parse_edges
        texts, angles = list(obj.CreaseEdges), list(obj.CreaseAngles)
        if len(texts) != len(angles):
            raise CreaseError(f"{len(texts)} crease polylines but {len(angles)} crease angles",
                              parameter="CreaseAngles")
        return [Crease(parse_edges(t), math.radians(a)) for t, a in zip(texts, angles)]

    def frame(self, obj, mesh):
        from cyclidic_cad import Frame, natural_frame
        if obj.FrameMode == "Natural":
            return natural_frame(mesh, int(obj.FrameFace))
        face = int(obj.FrameFace)
        vertex = int(obj.FrameVertex)
        if vertex < 0:
            vertex = int(mesh.faces[face, 0]) if 0 <= face < mesh.n_faces else 0
        r = math.radians
        return Frame.from_angles(face, vertex, r(obj.Theta.Value), r(obj.Lambda.Value), r(obj.Psi.Value), mesh=mesh)

    def quad_mesh(self, obj):
        return mesh_of(obj.Mesh)

    def cyclidic_net(self, obj):
        from cyclidic_cad import CyclidicNet
        mesh = self.quad_mesh(obj)
        return CyclidicNet(mesh, self.frame(obj, mesh), self.creases(obj))

    # ------------------------------------------------------------------ recompute
    def execute(self, obj):
        import numpy as np
        from .. import shapes
        from cyclidic_cad.fairness import FairnessEnergy
        try:
            net = self.cyclidic_net(obj)
            ps = net.patches
            shell, faces, edges = shapes.net_shell(net)
        except Exception as exc:  # noqa: BLE001 - shown on the object, re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        obj.PatchCount = len(ps)
        obj.SplitPatches = int(np.sum(np.any(ps.spans > 1, axis=1)))
        obj.ClosureError = float(net.closure_error)
        E = FairnessEnergy(net.mesh, net.transport, net.frame.face, net.frame.corner(net.mesh))
        obj.FairnessEnergy = E.energy_of_seed(net.seed_matrix)
        index = {}
        for i, ed in enumerate(shell.Edges):
            index.setdefault(ed.hashCode(), i)
        ce = [int(e) for e in net.crease_edges]
        idx, measured = [], []
        for e in ce:
            ed = edges[e]
            if ed is None:
                continue
            idx.append(index.get(ed.hashCode(), -1) + 1)
            measured.append(math.degrees(float(shapes.crease_angles_measured(shell, [ed], 5)[0])))
        obj.CreaseEdgeIndices = idx
        obj.CreaseAnglesMeasured = measured
        _, _ = net.normal_jumps(3)
        obj.MaxEdgeMismatch = float(net.edge_point_mismatch)
        obj.Status = ""
        obj.Shape = closed_solid(shell) if net.mesh.is_closed else shell

    # ------------------------------------------------------------------ actions
    def fair(self, obj, include_tangent=None):
        """Replace the frame by the fairest one (:func:`cyclidic_cad.fair`): sets
        ``FrameMode = Angles`` and the angles, records the energies; returns the FairResult."""
        from cyclidic_cad import fair
        net = self.cyclidic_net(obj)
        tangent = bool(obj.FairTangent) if include_tangent is None else bool(include_tangent)
        res = fair(net, include_tangent=tangent)
        obj.EnergyBeforeFair = float(res.energy_before)
        if not res.energy_after < res.energy_before:
            FreeCAD.Console.PrintMessage(
                f"{obj.Label}: the frame is already the fairest found (energy {res.energy_before:.6g}, "
                f"best candidate {res.energy_after:.6g}); frame kept\n")
            return res
        th, la, ps = frame_angles(net.mesh, res.net.frame)
        obj.FrameMode = "Angles"
        obj.FrameFace = int(res.net.frame.face)
        obj.FrameVertex = int(res.net.frame.vertex)
        obj.Theta, obj.Lambda, obj.Psi = math.degrees(th), math.degrees(la), math.degrees(ps)
        return res

    def add_crease(self, obj, pairs, angle_deg: float, extend: bool = True):
        """Add crease polylines through mesh edges ``pairs`` (grown straight to the boundary
        when ``extend``) with one angle (degrees)."""
        from ..creases import format_edges, polylines_through
        mesh = self.quad_mesh(obj)
        polys = polylines_through(mesh, pairs) if extend else [list(pairs)]
        edges, angles = list(obj.CreaseEdges), list(obj.CreaseAngles)
        for p in polys:
            edges.append(format_edges(p))
            angles.append(float(angle_deg))
        obj.CreaseEdges = edges
        obj.CreaseAngles = angles
        return polys


def closed_solid(shell):
    """The solid bounded by the closed shell of a net closed in both directions, oriented so
    that its volume is positive (the shell is returned if FreeCAD finds it not closed)."""
    import Part
    if not shell.isClosed():
        return shell
    solid = Part.Solid(shell)
    if solid.Volume < 0:
        solid = Part.Solid(shell.reversed())
    return solid
