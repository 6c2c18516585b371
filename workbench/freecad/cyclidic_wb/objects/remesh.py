"""A principal circular mesh of a FreeCAD face: the face's curvature lines traced and crossed
(:func:`cyclidic_cad.remesh.remesh`), the quads made circular, the net's frame fitted to the
face's normals.  A net made from this object takes that frame (``file_spec``, as a JSON mesh
file hands over its frame), so the net follows the face.

The face is read with FreeCAD's own ``Part`` (:func:`freecad.cyclidic_wb.surfaces.freecad_face_to_surface`);
lengths are FreeCAD model units (mm).
"""
from __future__ import annotations

from .base import Proxy, add_property
from .mesh import _shape_props

__all__ = ["FaceMesh"]


class FaceMesh(Proxy):
    """The remeshed face (``Face``: a link to one face of a shape; ``Target``: edge length)."""

    TYPE = "Cyclidic::FaceMesh"

    def setup(self, obj):
        add_property(obj, "App::PropertyLinkSub", "Face", "Remesh", "The face to remesh (one face of a shape)")
        add_property(obj, "App::PropertyLength", "Target", "Remesh",
                     "Edge length of the quads along the curvature lines (0: 1/20 of the face's size)", 0.0)
        add_property(obj, "App::PropertyBool", "Trim", "Remesh",
                     "Lay the quads over the face's outline and cut a net made from them exactly at the face's wires "
                     "(its outer wire and holes; docs/outline.md)", False)
        _shape_props(obj)
        for name, doc in (("Coverage", "Area of the quads over the face's area"),
                          ("MaxDeviation", "Largest distance between the net and the face (mm)"),
                          ("MaxCornerError", "Largest corner angle's distance from 90 deg before circularizing"),
                          ("FrameRMS", "RMS angle between the net's normals and the face's (deg)")):
            add_property(obj, "App::PropertyFloat", name, "Result", doc, 0.0, mode=1)
        self._cache = None

    def onDocumentRestored(self, obj):
        super().onDocumentRestored(obj)
        self._cache = None

    # ------------------------------------------------------------------ core objects
    def face(self, obj):
        if not obj.Face or not obj.Face[1]:
            raise ValueError(f"{obj.Label}: link Face to one face of a shape (Face = (object, ['Face3']))")
        src, subs = obj.Face
        if len(subs) != 1:
            raise ValueError(f"{obj.Label}: Face must name exactly one face, got {list(subs)}")
        return src.Shape.getElement(subs[0]), f"{src.Label}.{subs[0]}"

    def result(self, obj):
        """The :class:`cyclidic_cad.remesh.RemeshResult` (cached per face geometry and target)."""
        from cyclidic_cad.remesh import remesh
        from ..surfaces import freecad_face_to_surface
        face, label = self.face(obj)
        trim = bool(getattr(obj, "Trim", False))
        key = (label, face.hashCode(), round(float(face.Area), 9), float(obj.Target.Value), trim)
        cache = getattr(self, "_cache", None)
        if cache is not None and cache[0] == key:
            return cache[1]
        surface = freecad_face_to_surface(face, name=label)
        target = float(obj.Target.Value) or surface.scale / 20.0
        res = remesh(surface, target=target, boundary="cover" if trim else "inside")
        self._cache = (key, res)
        return res

    def outline(self, obj):
        """The face's :class:`cyclidic_cad.outline.Outline` when ``Trim`` is on (a net made from
        this mesh is cut at it), else None."""
        if not getattr(obj, "Trim", False):
            return None
        from cyclidic_cad.outline import Outline
        return Outline.of_surface(self.result(obj).surface)

    def quad_mesh(self, obj):
        return self.result(obj).mesh

    def file_spec(self, obj):
        """The mesh with its fitted frame, handed to a net made from this object."""
        from cyclidic_cad.mesh_io import NetSpec
        r = self.result(obj)
        return NetSpec(r.mesh, r.net.frame, [], "mm", obj.Label)

    # ------------------------------------------------------------------ recompute
    def execute(self, obj):
        from .. import shapes
        try:
            r = self.result(obj)
        except Exception as exc:  # noqa: BLE001 - shown on the object, then re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        mesh = r.mesh
        obj.VertexCount = int(mesh.n_vertices)
        obj.FaceCount = int(mesh.n_faces)
        obj.MaxCircularity = float(mesh.circularity_residuals().max())
        obj.Coverage = float(r.principal.coverage)
        obj.MaxDeviation = float(r.deviation.max)
        obj.MaxCornerError = float(r.principal.max_corner_error_deg)
        obj.FrameRMS = float(r.frame_rms_deg)
        obj.Status = ""
        obj.Shape = shapes.mesh_shell(mesh)
