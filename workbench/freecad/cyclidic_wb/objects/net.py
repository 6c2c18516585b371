"""The generalized cyclidic net as a FeaturePython object.

``Shape`` is one shell of exact rational biquadratic B-spline faces (one per quad) with shared
arc edges.  Crease polylines are properties (``CreaseEdges``: ``"a-b b-c ..."`` per crease,
``CreaseAngles`` in degrees, positive = ridge); after a recompute ``CreaseEdgeIndices`` names the
shape's crease edges (``Edge<i>``, 1-based) and ``CreaseAnglesMeasured`` holds the normal angle
measured across each of them on the FreeCAD faces.  With ``Thickness`` > 0 the shape is the
exact thick solid of :mod:`freecad.cyclidic_wb.thicken` (``ThicknessSide``: positive, negative,
centre); a thickness the net cannot take keeps the surface and is reported in ``Status``.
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
        add_property(obj, "App::PropertyIntegerList", "CreaseGrid", "Creases",
                     "Vertex rows and columns of the grid mesh that CreaseEdges numbers refer to (kept up to date: "
                     "creases are renumbered when the grid changes)", mode=2)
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
        add_property(obj, "App::PropertyLength", "Thickness", "Thickness",
                     "0: the net's surface; > 0: the exact thick solid (offset cyclide patches, exact side cones, "
                     "mitred creases)", 0.0)
        if "ThicknessSide" not in obj.PropertiesList:
            obj.addProperty("App::PropertyEnumeration", "ThicknessSide", "Thickness",
                            "positive: [0, t] along the patch normals; negative: [-t, 0]; centre: [-t/2, t/2]")
            obj.ThicknessSide = ["positive", "negative", "centre"]
        add_property(obj, "App::PropertyFloat", "ThickVolume", "Result",
                     "Volume of the thick solid (mm^3; 0 without thickness)", 0.0, mode=1)
        add_property(obj, "App::PropertyLinkSub", "Outline", "Outline",
                     "A closed wire (a sketch, a Draft wire, a face's edges): the net is cut exactly at its vertical "
                     "prism, the patches it crosses keep their exact surfaces (empty: the whole net)")
        add_property(obj, "App::PropertyInteger", "TrimmedFaces", "Result",
                     "Faces of the net cut at the outline (0: not cut)", 0, mode=1)
        add_property(obj, "App::PropertyFloat", "TrimmedArea", "Result",
                     "Area of the net cut at the outline (mm^2; 0: not cut)", 0.0, mode=1)

    # ------------------------------------------------------------------ core objects
    def creases(self, obj):
        from cyclidic_cad import Crease, CreaseError
        from ..creases import parse_edges
        texts, angles = list(obj.CreaseEdges), list(obj.CreaseAngles)
        if len(texts) != len(angles):
            raise CreaseError(f"{len(texts)} crease polylines but {len(angles)} crease angles",
                              parameter="CreaseAngles")
        return [Crease(parse_edges(t), math.radians(a)) for t, a in zip(texts, angles)]

    @staticmethod
    def stale_frame(obj, mesh):
        """Why the stored angle frame no longer fits ``mesh`` (its face or vertex numbering
        changed since Fair or since the frame was taken from a file), or None if it fits."""
        if obj.FrameMode != "Angles":
            return None
        face, vertex = int(obj.FrameFace), int(obj.FrameVertex)
        if not 0 <= face < mesh.n_faces:
            return f"frame face {face} is not a face of the mesh (0..{mesh.n_faces - 1})"
        if vertex >= 0 and vertex not in mesh.faces[face]:
            return f"frame vertex {vertex} is not a corner of face {face} {mesh.faces[face].tolist()}"
        return None

    def frame(self, obj, mesh):
        """The frame of the properties; a stored angle frame that no longer fits the mesh
        (:meth:`stale_frame`) gives the mesh's own frame (:meth:`own_frame`) instead."""
        from cyclidic_cad import Frame, natural_frame
        if obj.FrameMode == "Natural":
            return natural_frame(mesh, min(max(int(obj.FrameFace), 0), mesh.n_faces - 1))
        if self.stale_frame(obj, mesh) is not None:
            return self.own_frame(obj, mesh)[0]
        face = int(obj.FrameFace)
        vertex = int(obj.FrameVertex)
        if vertex < 0:
            vertex = int(mesh.faces[face, 0])
        r = math.radians
        return Frame.from_angles(face, vertex, r(obj.Theta.Value), r(obj.Lambda.Value), r(obj.Psi.Value), mesh=mesh)

    def own_frame(self, obj, mesh):
        """``(frame, kind)``: the frame the mesh object hands over (a JSON file's, the one fitted
        to a remeshed face) if it fits ``mesh``, else the natural frame."""
        from cyclidic_cad import natural_frame
        spec_of = getattr(getattr(obj.Mesh, "Proxy", None), "file_spec", None)
        if spec_of is not None:
            try:
                spec = spec_of(obj.Mesh)
            except Exception:  # noqa: BLE001 - the mesh object reports its own errors
                spec = None
            if (spec is not None and spec.frame is not None and spec.mesh.n_faces == mesh.n_faces
                    and spec.frame.face < mesh.n_faces and spec.frame.vertex in mesh.faces[spec.frame.face]):
                return spec.frame, "mesh"
        return natural_frame(mesh, 0), "natural"

    def renumber_creases(self, obj, mesh):
        """Keep ``CreaseEdges`` on the same grid lines when a grid mesh's vertex numbering
        changes (``NV`` of a primitive): each polyline's first edge is moved to the same grid
        position (row, column) and grown straight to the boundary again.  A polyline whose grid
        line no longer exists is dropped; both are reported.  Returns True if anything changed."""
        from ..creases import format_edges, parse_edges, straight_polyline
        shape = _grid_vertices(mesh)
        old = [int(x) for x in obj.CreaseGrid]
        if shape is None or old == shape:
            return False
        texts, angles = list(obj.CreaseEdges), list(obj.CreaseAngles)
        if len(old) != 2 or not texts or len(texts) != len(angles):
            obj.CreaseGrid = shape  # nothing to renumber: record the grid the numbers refer to
            return False
        (ro, co), (rn, cn) = old, shape
        kept_t, kept_a, dropped = [], [], []
        for text, ang in zip(texts, angles):
            try:
                (a, b) = parse_edges(text)[0]
            except (ValueError, IndexError):
                dropped.append(text)
                continue
            (ia, ja), (ib, jb) = divmod(a, co), divmod(b, co)
            if max(ia, ib) >= rn or max(ja, jb) >= cn:
                dropped.append(text)
                continue
            try:
                kept_t.append(format_edges(straight_polyline(mesh, ia * cn + ja, ib * cn + jb)))
                kept_a.append(ang)
            except ValueError:  # MeshError: no such edge in the new grid
                dropped.append(text)
        obj.CreaseEdges, obj.CreaseAngles, obj.CreaseGrid = kept_t, kept_a, shape
        msg = (f"{obj.Label}: the mesh's grid changed from {ro} x {co} to {rn} x {cn} vertices: "
               f"{len(kept_t)} crease polyline(s) renumbered onto the same grid lines")
        if dropped:
            msg += f", {len(dropped)} dropped (their grid line is gone: {'; '.join(dropped)})"
        FreeCAD.Console.PrintWarning(msg + "\n")
        return True

    def reset_stale_frame(self, obj, mesh):
        """When the mesh's numbering changed under a stored angle frame (e.g. NV changed after
        Fair), store the mesh's own frame instead (:meth:`own_frame`: the file's or fitted frame
        as angles, else ``FrameMode = Natural``) and say so in the report view.  Returns True
        if the frame was reset."""
        why = self.stale_frame(obj, mesh)
        if why is None:
            return False
        frame, kind = self.own_frame(obj, mesh)
        if kind == "mesh":
            th, la, ps = frame_angles(mesh, frame)
            obj.FrameFace, obj.FrameVertex = int(frame.face), int(frame.vertex)
            obj.Theta, obj.Lambda, obj.Psi = math.degrees(th), math.degrees(la), math.degrees(ps)
            what = f"the frame of {obj.Mesh.Label} is used again"
        else:
            obj.FrameMode = "Natural"
            obj.FrameFace, obj.FrameVertex = 0, -1
            what = "FrameMode reset to Natural"
        FreeCAD.Console.PrintWarning(f"{obj.Label}: the stored frame no longer fits the mesh ({why}; the mesh's "
                                     f"numbering changed): {what}; run Fair again for the fairest frame\n")
        return True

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
            mesh = self.quad_mesh(obj)
            self.renumber_creases(obj, mesh)
            self.reset_stale_frame(obj, mesh)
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
        obj.MaxEdgeMismatch = float(net.edge_point_mismatch)
        obj.Status = ""
        surface = closed_solid(shell, net.mesh, faces) if net.mesh.is_closed else shell
        obj.TrimmedFaces, obj.TrimmedArea = 0, 0.0
        link = getattr(obj, "Outline", None)
        face_outline = getattr(getattr(obj.Mesh, "Proxy", None), "outline", None)
        if link or face_outline is not None:
            # issue 24: cut at a footprint's prism, or at the face's wires (a FaceMesh with Trim);
            # the thickness below applies to the whole net
            from ..trim import footprint_outline, trim_shell
            try:
                if link:
                    src, subs = link
                    edges = [src.Shape.getElement(s) for s in subs if s.startswith("Edge")] if subs else []
                    outline = footprint_outline(edges or src.Shape)
                else:
                    outline = face_outline(obj.Mesh)
                if outline is not None:
                    surface, info = trim_shell(shell, outline, float(np.median(np.linalg.norm(
                        np.diff(net.mesh.vertices[net.mesh.edges], axis=1)[:, 0], axis=1))))
                    obj.TrimmedFaces, obj.TrimmedArea = info["faces"], info["area"]
            except Exception as exc:  # noqa: BLE001 - shown on the object; the whole net is shown
                self.report_error(obj, f"Outline: {exc}; showing the whole net")
                surface = shell
        obj.ThickVolume = 0.0
        if float(obj.Thickness.Value) > 0:
            from cyclidic_cad import CyclidicInputError
            from ..thicken import thick_solid
            try:
                surface, _ = thick_solid(net, float(obj.Thickness.Value), str(obj.ThicknessSide))
                obj.ThickVolume = float(surface.Volume)
                obj.CreaseEdgeIndices = []   # they number the surface's edges, not the solid's
            except CyclidicInputError as exc:  # the user's thickness: the surface stays, the reason is shown
                self.report_error(obj, f"Thickness {obj.Thickness.Value:g} mm ({obj.ThicknessSide}): {exc}; "
                                       "showing the surface")
        obj.Shape = surface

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

    def check_creases(self, obj, texts, angles_deg):
        """Raise the core's :class:`~cyclidic_cad.CyclidicInputError` (naming the edge, vertex
        or crease) if crease properties ``texts``/``angles_deg`` do not give a valid net on the
        current mesh and frame; nothing is stored."""
        from cyclidic_cad import Crease, CreaseError, CyclidicNet
        from ..creases import parse_edges
        if len(texts) != len(angles_deg):
            raise CreaseError(f"{len(texts)} crease polylines but {len(angles_deg)} crease angles",
                              parameter="CreaseAngles")
        creases = []
        for i, (text, a) in enumerate(zip(texts, angles_deg)):
            try:
                pairs = parse_edges(text)
            except ValueError as exc:
                raise CreaseError(f"crease {i}: {exc}", parameter="CreaseEdges") from None
            if not math.isfinite(float(a)) or abs(float(a)) >= 180.0:
                raise CreaseError(f"crease {i}: angle {a} deg must lie strictly between -180 and 180",
                                  parameter="CreaseAngles")
            creases.append(Crease(pairs, math.radians(float(a))))
        mesh = self.quad_mesh(obj)
        CyclidicNet(mesh, self.frame(obj, mesh), creases).patches  # noqa: B018 - builds and checks

    def add_crease(self, obj, pairs, angle_deg: float, extend: bool = True):
        """Add crease polylines through mesh edges ``pairs`` (grown straight to the boundary
        when ``extend``) with one angle (degrees).  The new creases are checked first
        (:meth:`check_creases`): a crease that breaks the net raises the core's
        :class:`~cyclidic_cad.CyclidicInputError` and the properties stay as they were."""
        from ..creases import format_edges, polylines_through
        mesh = self.quad_mesh(obj)
        polys = polylines_through(mesh, pairs) if extend else [list(pairs)]  # MeshError: not an edge
        edges, angles = list(obj.CreaseEdges), list(obj.CreaseAngles)
        for p in polys:
            edges.append(format_edges(p))
            angles.append(float(angle_deg))
        self.check_creases(obj, edges, angles)
        obj.CreaseEdges = edges
        obj.CreaseAngles = angles
        grid = _grid_vertices(mesh)
        if grid is not None:
            obj.CreaseGrid = grid
        return polys


    def check_thickness(self, obj, thickness: float, side: str = "positive"):
        """Build the thick solid for ``thickness`` (mm) on ``side`` without storing anything:
        raises the core's :class:`~cyclidic_cad.offsets.ThickeningError` (naming the face or
        edge) if the net cannot take it; returns ``(solid, counts)``."""
        from cyclidic_cad.offsets import ThickeningError
        from ..thicken import SIDES, thick_solid
        if side not in SIDES:
            raise ThickeningError(f"side must be one of {', '.join(SIDES)}, got {side!r}", parameter="ThicknessSide")
        if not (math.isfinite(float(thickness)) and float(thickness) >= 0):
            raise ThickeningError(f"thickness must be 0 (no thickness) or a positive length, got {thickness!r}",
                                  parameter="Thickness")
        if float(thickness) == 0:
            return None, {}
        return thick_solid(self.cyclidic_net(obj), float(thickness), side)

    def set_thickness(self, obj, thickness: float, side: str = "positive"):
        """Store ``Thickness``/``ThicknessSide`` after :meth:`check_thickness`: a thickness the net
        cannot take raises and the properties stay as they were.  Returns the counts of faces."""
        _, counts = self.check_thickness(obj, thickness, side)
        obj.Thickness = float(thickness)
        obj.ThicknessSide = side
        return counts


def _grid_vertices(mesh):
    """``[rows, cols]`` of vertices of a grid mesh (vertex (i, j) = i * cols + j), else None."""
    g = getattr(mesh, "grid", None)
    if g is None:
        return None
    return [int(g.rows) + (0 if g.closed_u else 1), int(g.cols) + (0 if g.closed_v else 1)]


def closed_solid(shell, mesh=None, faces=None):
    """The solid bounded by the closed shell of a net closed in both directions, oriented so
    that its volume is positive (the shell is returned if FreeCAD finds it not closed).

    ``Part.Solid`` orients a closed solid itself (``BRepLib::OrientClosedSolid``: a point
    classification against every B-spline face, 0.09 s for 400 patches).  Given the net's
    ``mesh`` and ``faces`` (``faces[f]`` the shell's face of patch ``f`` as it sits in the
    shell, :func:`~freecad.cyclidic_wb.shapes.net_shell`), the orientation is decided without
    it (:func:`outward_sign`) and the solid is made around the shell or the reversed shell by
    replacing the shell of a box (``Shape.replaceShape``: no check, no classification); where
    that sign is not clear, ``Part.Solid`` decides.  Tests compare both ways' volumes."""
    import Part
    if not shell.isClosed():
        return shell
    sign = None if mesh is None or faces is None else outward_sign(mesh, faces)
    if sign is None:
        return Part.Solid(shell)
    box = Part.makeBox(1.0, 1.0, 1.0)
    return box.replaceShape([(box.Shells[0], shell if sign > 0 else shell.reversed())])


def outward_sign(mesh, faces, samples: int = 8):
    """+1 if the shell's faces (``faces[f]`` that of quad ``f``, as they sit in the shell) turn
    outward from the volume the closed quad ``mesh`` bounds, -1 if inward, None if unclear.

    The mesh's signed volume (:func:`cyclidic_cad.fabrication.solids.polyhedron_volumes`) says
    whether its quads, as ordered, turn outward; the normals of ``samples`` faces at their
    middles, against the normals of their quads (diagonals' cross product), say whether the shell
    agrees.  None when the volume is below 1e-6 of the cube on the mesh's bounding-box diagonal,
    or a sampled normal is within 60 degrees of tangent to its quad, or the samples disagree."""
    import numpy as np
    from cyclidic_cad.fabrication.solids import polyhedron_volumes
    if len(mesh.faces) != len(faces):
        return None
    vol = float(polyhedron_volumes(np.asarray(mesh.vertices, dtype=float)[None], mesh.faces)[0])
    if not abs(vol) > 1e-6 * float(mesh.scale) ** 3:
        return None
    Q = mesh.quads
    nrm = np.cross(Q[:, 2] - Q[:, 0], Q[:, 3] - Q[:, 1])
    agree = set()
    for f in np.unique(np.linspace(0, len(Q) - 1, samples).astype(int)).tolist():
        u0, u1, v0, v1 = faces[f].ParameterRange
        n = faces[f].normalAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))   # with the face's orientation
        n = np.array([n.x, n.y, n.z])
        c = float(n @ nrm[f]) / (np.linalg.norm(n) * np.linalg.norm(nrm[f]) or 1.0)
        if not abs(c) >= 0.5:
            return None
        agree.add(c > 0)
    if len(agree) != 1:
        return None
    return 1 if agree.pop() == (vol > 0) else -1
