"""Circular quad meshes as FeaturePython objects: from a primitive, from a file, and the Möbius
inversion of another mesh.

Every mesh object has ``quad_mesh(obj)`` (the exact :class:`cyclidic_cad.QuadMesh`, rebuilt from
the properties: it is cheap) and a ``Shape``: the mesh's planar quads as one shell with shared
straight edges.  Lengths are FreeCAD model units (mm), angles degrees.
"""
from __future__ import annotations

import math

import FreeCAD

from .base import Proxy, add_property, mesh_of

__all__ = ["PrimitiveMesh", "FileMesh", "MobiusMesh", "KINDS", "PARAMETERS"]

V = FreeCAD.Vector

KINDS = ["Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding", "Monge"]

# (property type, name, group, doc, default)
_P = [
    ("App::PropertyLength", "MajorRadius", "Torus", "Distance from the axis to the tube's centre circle", 3000.0),
    ("App::PropertyLength", "MinorRadius", "Torus", "Radius of the tube", 1000.0),
    ("App::PropertyAngle", "VStart", "Torus", "Start of the meridian angle range", 0.0),
    ("App::PropertyAngle", "VEnd", "Torus", "End of the meridian angle range (360 closes the tube)", 360.0),
    ("App::PropertyLength", "Radius", "Sphere/Cylinder", "Radius of the sphere or cylinder", 2000.0),
    ("App::PropertyAngle", "LatitudeStart", "Sphere", "Lowest latitude (> -90)", -60.0),
    ("App::PropertyAngle", "LatitudeEnd", "Sphere", "Highest latitude (< 90)", 60.0),
    ("App::PropertyDistance", "Height", "Cylinder/Cone", "Height along z", 3000.0),
    ("App::PropertyLength", "Radius0", "Cone", "Radius at z = 0", 2000.0),
    ("App::PropertyLength", "Radius1", "Cone", "Radius at z = Height", 1000.0),
    ("App::PropertyVectorList", "Profile", "Profile",
     "Profile polyline: (r, 0, z) for a revolution, (x, 0, z) in the moving plane for moulding/Monge", None),
    ("App::PropertyFloatList", "StepRadii", "Moulding", "Moulding: radius of the rolling cylinder at each step", None),
    ("App::PropertyFloatList", "StepAngles", "Moulding/Monge",
     "Rotation of the profile's plane at each step (degrees); one value is repeated", None),
    ("App::PropertyVectorList", "LinePoints", "Monge", "Monge: a point (x, 0, z) of each step's axis, in the plane", None),
    ("App::PropertyVectorList", "LineDirections", "Monge", "Monge: direction (dx, 0, dz) of each step's axis", None),
]
PARAMETERS = {
    "Torus": ["MajorRadius", "MinorRadius", "NU", "NV", "UStart", "UEnd", "VStart", "VEnd"],
    "Sphere": ["Radius", "NU", "NV", "UStart", "UEnd", "LatitudeStart", "LatitudeEnd"],
    "Cylinder": ["Radius", "Height", "NU", "NV", "UStart", "UEnd"],
    "Cone": ["Radius0", "Radius1", "Height", "NU", "NV", "UStart", "UEnd"],
    "Revolution": ["Profile", "NU", "UStart", "UEnd"],
    "Moulding": ["Profile", "StepRadii", "StepAngles"],
    "Monge": ["Profile", "LinePoints", "LineDirections", "StepAngles"],
}
_ALL = sorted({n for names in PARAMETERS.values() for n in names})

DEFAULT_PROFILE = [V(2000, 0, 0), V(2400, 0, 800), V(2500, 0, 1600), V(2300, 0, 2400), V(1800, 0, 3000)]
DEFAULT_MOULDING_PROFILE = [V(0, 0, 0), V(400, 0, 900), V(600, 0, 1800), V(500, 0, 2700)]


def value(x) -> float:
    """Plain float of a property value (Quantity or number)."""
    return float(getattr(x, "Value", x))


def _shape_props(obj):
    add_property(obj, "App::PropertyInteger", "VertexCount", "Result", "Number of mesh vertices", 0, mode=1)
    add_property(obj, "App::PropertyInteger", "FaceCount", "Result", "Number of quads", 0, mode=1)
    add_property(obj, "App::PropertyFloat", "MaxCircularity", "Result",
                 "Largest distance of a quad's 4th vertex from the circle through the others, relative to its radius",
                 0.0, mode=1)
    add_property(obj, "App::PropertyString", "Status", "Result", "Last error, empty when the mesh is fine", "", mode=1)


class _MeshProxy(Proxy):
    def execute(self, obj):
        from .. import shapes
        try:
            mesh = self.quad_mesh(obj)
        except Exception as exc:  # noqa: BLE001 - shown on the object, then re-raised for FreeCAD
            self.report_error(obj, exc)
            raise
        obj.VertexCount = int(mesh.n_vertices)
        obj.FaceCount = int(mesh.n_faces)
        obj.MaxCircularity = float(mesh.circularity_residuals().max()) if mesh.n_faces else 0.0
        obj.Status = ""
        obj.Shape = shapes.mesh_shell(mesh)


class PrimitiveMesh(_MeshProxy):
    """An exactly circular mesh from :mod:`cyclidic_cad.primitives` (``Kind`` picks which)."""

    TYPE = "Cyclidic::PrimitiveMesh"

    def setup(self, obj):
        if "Kind" not in obj.PropertiesList:
            obj.addProperty("App::PropertyEnumeration", "Kind", "Mesh", "Which primitive")
            obj.Kind = KINDS
        add_property(obj, "App::PropertyInteger", "NU", "Grid", "Faces along u (the sweep)", 12)
        add_property(obj, "App::PropertyInteger", "NV", "Grid", "Faces along v (the profile)", 8)
        add_property(obj, "App::PropertyAngle", "UStart", "Grid", "Start of the sweep angle range", 0.0)
        add_property(obj, "App::PropertyAngle", "UEnd", "Grid", "End of the sweep angle range (360 closes it)", 360.0)
        for kind, name, group, doc, default in _P:
            if name not in obj.PropertiesList:
                obj.addProperty(kind, name, group, doc)
                if default is not None:
                    setattr(obj, name, default)
        if not obj.Profile:
            obj.Profile = DEFAULT_PROFILE
        if not obj.StepRadii:
            obj.StepRadii = [3000.0, 3400.0, 3800.0, 4200.0, 4600.0, 5000.0, 5400.0, 5800.0]
        if not obj.StepAngles:
            obj.StepAngles = [9.0]
        if not obj.LinePoints:
            obj.LinePoints = [V(3000.0 + 150.0 * i, 0, 0) for i in range(8)]
        if not obj.LineDirections:
            obj.LineDirections = [V(0.04 * i, 0, 1) for i in range(8)]
        _shape_props(obj)
        self._show_parameters(obj)

    def onChanged(self, obj, prop):
        if prop == "Kind":
            self._show_parameters(obj)

    def _show_parameters(self, obj):
        if "Kind" not in obj.PropertiesList or any(n not in obj.PropertiesList for n in _ALL):
            return
        wanted = set(PARAMETERS.get(obj.Kind, []))
        for n in _ALL:
            obj.setEditorMode(n, 0 if n in wanted else 2)

    def quad_mesh(self, obj):
        import numpy as np
        from cyclidic_cad import primitives

        kind = obj.Kind
        rad = math.radians
        u_range = (rad(value(obj.UStart)), rad(value(obj.UEnd)))
        nu, nv = int(obj.NU), int(obj.NV)
        if kind == "Torus":
            return primitives.torus(value(obj.MajorRadius), value(obj.MinorRadius), nu, nv, u_range,
                                    (rad(value(obj.VStart)), rad(value(obj.VEnd))))
        if kind == "Sphere":
            return primitives.sphere(value(obj.Radius), nu, nv, u_range,
                                     (rad(value(obj.LatitudeStart)), rad(value(obj.LatitudeEnd))))
        if kind == "Cylinder":
            return primitives.cylinder(value(obj.Radius), value(obj.Height), nu, nv, u_range)
        if kind == "Cone":
            return primitives.cone(value(obj.Radius0), value(obj.Radius1), value(obj.Height), nu, nv, u_range)
        prof = np.array([[p.x, p.z] for p in obj.Profile], dtype=float)
        if kind == "Revolution":
            full = math.isclose(abs(u_range[1] - u_range[0]), 2 * math.pi, abs_tol=1e-12)
            angles = (np.linspace(u_range[0], u_range[1], nu, endpoint=False) if full
                      else np.linspace(u_range[0], u_range[1], nu + 1))
            return primitives.revolution(prof, angles, closed=full)
        steps = self._step_angles(obj, len(obj.StepRadii) if kind == "Moulding" else len(obj.LinePoints))
        if kind == "Moulding":
            return primitives.moulding(prof, np.array(obj.StepRadii, dtype=float), steps)
        if kind == "Monge":
            if len(obj.LinePoints) != len(obj.LineDirections):
                from cyclidic_cad import CyclidicInputError
                raise CyclidicInputError("Monge: LinePoints and LineDirections must have the same length",
                                         parameter="LineDirections")
            lines = [((p.x, p.z), (d.x, d.z)) for p, d in zip(obj.LinePoints, obj.LineDirections)]
            return primitives.monge(prof, lines, steps)
        raise ValueError(f"unknown primitive kind {kind!r}")

    @staticmethod
    def _step_angles(obj, n):
        import numpy as np
        a = np.radians(np.array(obj.StepAngles, dtype=float))
        if len(a) == 1:
            a = np.full(n, a[0])
        if len(a) != n:
            from cyclidic_cad import CyclidicInputError
            raise CyclidicInputError(f"StepAngles has {len(a)} values for {n} steps (give 1 or {n})",
                                     parameter="StepAngles")
        return a


class FileMesh(_MeshProxy):
    """A mesh read from an OBJ or JSON file (:mod:`cyclidic_cad.mesh_io`).  A JSON file's frame
    and creases are offered to a net made from this mesh (see ``file_spec``)."""

    TYPE = "Cyclidic::FileMesh"

    def setup(self, obj):
        add_property(obj, "App::PropertyFile", "FileName", "Mesh", "OBJ or JSON (cyclidic_cad net format) file")
        add_property(obj, "App::PropertyFloat", "Scale", "Mesh",
                     "Factor applied to the file's coordinates (e.g. 1000 for a file in metres)", 1.0)
        _shape_props(obj)

    def file_spec(self, obj):
        from cyclidic_cad import mesh_io
        from cyclidic_cad.mobius import scale as scale_mesh
        spec = mesh_io.read_source(obj.FileName)
        s = float(obj.Scale)
        if s != 1.0:
            spec.mesh = scale_mesh(spec.mesh, s)
        return spec

    def quad_mesh(self, obj):
        return self.file_spec(obj).mesh


class MobiusMesh(_MeshProxy):
    """The image of another mesh under the inversion ``x -> c + k (x - c) / |x - c|^2``."""

    TYPE = "Cyclidic::MobiusMesh"

    def setup(self, obj):
        add_property(obj, "App::PropertyLink", "Base", "Mobius", "The mesh to invert")
        add_property(obj, "App::PropertyVector", "Centre", "Mobius", "Centre c of the inversion")
        add_property(obj, "App::PropertyFloat", "Power", "Mobius",
                     "Power k of the inversion (mm^2); negative adds a point reflection", 1.0e7)
        _shape_props(obj)

    def quad_mesh(self, obj):
        from cyclidic_cad.mobius import invert_mesh
        c = obj.Centre
        return invert_mesh(mesh_of(obj.Base), (c.x, c.y, c.z), float(obj.Power))
