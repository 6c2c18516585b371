"""Scripting API: create the workbench's objects (works in freecadcmd and in the GUI).

>>> from freecad.cyclidic_wb import make                       # doctest: +SKIP
>>> torus = make.make_primitive_mesh("Torus", MajorRadius=3000, MinorRadius=1000)
>>> net = make.make_net(torus)
>>> net.Proxy.add_crease(net, [(0, 1)], 20.0); doc.recompute()
"""
from __future__ import annotations

import FreeCAD

__all__ = ["make_primitive_mesh", "make_file_mesh", "make_face_mesh", "make_net_from_face", "make_mobius", "make_net", "add_crease", "fair_net", "set_thickness",
           "make_panels", "make_beams", "make_members", "make_fem_analysis"]


def _doc(doc):
    return doc or FreeCAD.ActiveDocument or FreeCAD.newDocument("Cyclidic")


def _view(obj, vp_name):
    """Attach the GUI view provider when the GUI is up (never imported headless)."""
    if FreeCAD.GuiUp and getattr(obj, "ViewObject", None) is not None:
        from .gui import viewproviders
        getattr(viewproviders, vp_name)(obj.ViewObject)


def _set(obj, params):
    for k, v in params.items():
        if k not in obj.PropertiesList:
            raise AttributeError(f"{obj.Label} has no property {k!r}")
        setattr(obj, k, v)


def make_primitive_mesh(kind: str = "Torus", doc=None, name=None, **params):
    """A :class:`~freecad.cyclidic_wb.objects.mesh.PrimitiveMesh`; ``params`` set properties
    (``NU``, ``NV``, ``MajorRadius`` ...)."""
    from .objects.mesh import KINDS, PrimitiveMesh
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}")
    doc = _doc(doc)
    obj = doc.addObject("Part::FeaturePython", name or kind + "Mesh")
    PrimitiveMesh(obj)
    obj.Kind = kind
    _set(obj, params)
    _view(obj, "ViewProviderMesh")
    return obj


def make_file_mesh(path: str, doc=None, name=None, scale: float = 1.0):
    from .objects.mesh import FileMesh
    doc = _doc(doc)
    obj = doc.addObject("Part::FeaturePython", name or "FileMesh")
    FileMesh(obj)
    obj.FileName = str(path)
    obj.Scale = float(scale)
    _view(obj, "ViewProviderMesh")
    return obj


def make_face_mesh(shape_obj, face: str = "Face1", target: float = 0.0, doc=None, name=None):
    """A :class:`~freecad.cyclidic_wb.objects.remesh.FaceMesh`: face ``face`` of ``shape_obj``
    remeshed along its curvature lines into a circular mesh (``target``: edge length in mm, 0 for
    1/20 of the face's size)."""
    from .objects.remesh import FaceMesh
    doc = _doc(doc or shape_obj.Document)
    obj = doc.addObject("Part::FeaturePython", name or "FaceMesh")
    FaceMesh(obj)
    obj.Face = (shape_obj, [face])
    obj.Target = float(target)
    _view(obj, "ViewProviderMesh")
    return obj


def make_net_from_face(shape_obj, face: str = "Face1", target: float = 0.0, doc=None):
    """A cyclidic net on face ``face`` of ``shape_obj``: a :func:`make_face_mesh` and a net on it
    that takes the frame fitted to the face.  Returns the net object."""
    mesh = make_face_mesh(shape_obj, face, target, doc)
    mesh.Document.recompute()
    return make_net(mesh)


def make_mobius(base, centre=None, power=None, doc=None, name=None):
    """Inversion of ``base`` (a mesh object).  Defaults: a centre outside the mesh's bounding
    box (beyond its max corner by half the diagonal) and ``k = diagonal^2``."""
    import numpy as np
    from .objects.base import mesh_of
    from .objects.mesh import MobiusMesh
    doc = _doc(doc or base.Document)
    obj = doc.addObject("Part::FeaturePython", name or "MobiusMesh")
    MobiusMesh(obj)
    obj.Base = base
    if centre is None or power is None:
        v = mesh_of(base).vertices
        lo, hi = v.min(axis=0), v.max(axis=0)
        diag = float(np.linalg.norm(hi - lo))
        c = hi + 0.5 * diag * (hi - lo) / max(diag, 1e-300)
        centre = c if centre is None else centre
        power = diag * diag if power is None else power
    obj.Centre = FreeCAD.Vector(*[float(x) for x in centre])
    obj.Power = float(power)
    _view(obj, "ViewProviderMesh")
    return obj


def make_net(mesh_obj, doc=None, name=None, **params):
    """A cyclidic net on ``mesh_obj``.  A mesh read from a JSON file that carries a frame or
    creases hands them to the net (as angles and crease properties)."""
    import math
    from .creases import format_edges
    from .objects.net import CyclidicNetFeature, frame_angles
    doc = _doc(doc or mesh_obj.Document)
    obj = doc.addObject("Part::FeaturePython", name or "CyclidicNet")
    CyclidicNetFeature(obj)
    obj.Mesh = mesh_obj
    spec_of = getattr(getattr(mesh_obj, "Proxy", None), "file_spec", None)
    if spec_of is not None:
        spec = spec_of(mesh_obj)
        if spec.frame is not None:
            th, la, ps = frame_angles(spec.mesh, spec.frame)
            obj.FrameMode = "Angles"
            obj.FrameFace, obj.FrameVertex = int(spec.frame.face), int(spec.frame.vertex)
            obj.Theta, obj.Lambda, obj.Psi = math.degrees(th), math.degrees(la), math.degrees(ps)
        if spec.creases:
            obj.CreaseEdges = [format_edges(c.edges) for c in spec.creases]
            obj.CreaseAngles = [math.degrees(c.angle) for c in spec.creases]
    _set(obj, params)
    _view(obj, "ViewProviderNet")
    if FreeCAD.GuiUp and getattr(mesh_obj, "ViewObject", None) is not None:
        mesh_obj.ViewObject.Visibility = False
    return obj


def add_crease(net_obj, pairs, angle_deg: float, extend: bool = True):
    """Crease polylines through mesh edges ``pairs`` with angle ``angle_deg`` (see
    :meth:`CyclidicNetFeature.add_crease`)."""
    return net_obj.Proxy.add_crease(net_obj, pairs, angle_deg, extend)


def set_thickness(net_obj, thickness: float, side: str = "positive"):
    """Give the net the exact thick solid of ``thickness`` (mm; 0 for the surface) on ``side``
    (``positive``, ``negative``, ``centre``), checked first: a thickness the net cannot take
    raises :class:`cyclidic_cad.offsets.ThickeningError` (naming the face or edge) and nothing is
    stored (see :meth:`CyclidicNetFeature.set_thickness`).  Returns the faces built per kind."""
    return net_obj.Proxy.set_thickness(net_obj, thickness, side)


def fair_net(net_obj, include_tangent=None, recompute: bool = True):
    res = net_obj.Proxy.fair(net_obj, include_tangent)
    if recompute:
        net_obj.Document.recompute()
    return res


def _make_fab(cls_name, vp_name, net_obj, doc, name, params):
    from .objects import fabrication
    doc = _doc(doc or net_obj.Document)
    obj = doc.addObject("Part::FeaturePython", name or cls_name)
    getattr(fabrication, cls_name)(obj)
    obj.Net = net_obj
    _set(obj, params)
    _view(obj, vp_name)
    return obj


def make_panels(net_obj, doc=None, name=None, **params):
    """Planar panels on the net's curvature lines (``CountU``, ``CountV``, ``Thickness``)."""
    return _make_fab("Panels", "ViewProviderPanels", net_obj, doc, name, params)


def make_beams(net_obj, doc=None, name=None, **params):
    """Torsion-free beams on the panel edges (``BeamHeight``, ``BeamWidth``)."""
    return _make_fab("Beams", "ViewProviderBeams", net_obj, doc, name, params)


def make_members(net_obj, doc=None, name=None, **params):
    """Curved members along the net's arcs (``BeamHeight``, ``BeamWidth``)."""
    return _make_fab("Members", "ViewProviderMembers", net_obj, doc, name, params)


def make_fem_analysis(net_obj, thickness=80.0, material=None, element_size=None, supports=(), loads=("gravity",),
                      **kw):
    """FreeCAD FEM objects (Analysis, shell thickness, material, Gmsh mesh, supports, loads,
    CalculiX ccxtools solver) for the net's shell; see :func:`freecad.cyclidic_wb.fem.make_fem_analysis`."""
    from . import fem
    return fem.make_fem_analysis(net_obj, thickness=thickness, material=material, element_size=element_size,
                                 supports=supports, loads=loads, **kw)
