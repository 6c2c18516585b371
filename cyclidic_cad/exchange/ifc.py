"""IFC4 through ``ifcopenshell``: panels as ``IfcPlate``, beams as ``IfcBeam`` (planar
``IfcFacetedBrep`` solids, exactly their polyhedra), the cyclide surface as one ``IfcCovering``
(``ROOFING``) whose ``Surface3D`` representation holds one ``IfcRationalBSplineSurfaceWithKnots``
per patch (the exact poles, weights and knots of :meth:`PatchSet.nurbs`), every element named
with its stable name and associated with a material per group, all in one
project -> site -> building -> storey tree, lengths in metres (or millimetres).

Curved members (cones about the arcs' axes) are not written yet.

>>> import os, tempfile, ifcopenshell
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> from cyclidic_cad.exchange.ifc import write_ifc
>>> net = CyclidicNet.natural(primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1)))
>>> path = write_ifc(os.path.join(tempfile.mkdtemp(), "t.ifc"), fabricate(net, FabricationSpec(counts=2)))
>>> f = ifcopenshell.open(path)
>>> len(f.by_type("IfcPlate")), len(f.by_type("IfcBeam")), len(f.by_type("IfcRationalBSplineSurfaceWithKnots"))
(16, 40, 4)
"""
from __future__ import annotations

import numpy as np

from ..atomic import atomic_path
from . import require

__all__ = ["write_ifc"]


def _faceted_brep(f, vertices, loops):
    pts = [f.createIfcCartesianPoint([float(c) for c in p]) for p in np.asarray(vertices, dtype=float)]
    faces = []
    for loop in loops:
        poly = f.createIfcPolyLoop([pts[i] for i in loop])
        faces.append(f.createIfcFace([f.createIfcFaceOuterBound(poly, True)]))
    return f.createIfcFacetedBrep(f.createIfcClosedShell(faces))


def _bspline_surface(f, ns):
    nu, nv = ns.weights.shape
    pts = [[f.createIfcCartesianPoint([float(c) for c in ns.points[i, j]]) for j in range(nv)] for i in range(nu)]
    return f.createIfcRationalBSplineSurfaceWithKnots(
        ns.u_degree, ns.v_degree, pts, "UNSPECIFIED", False, False, False,
        [int(m) for m in ns.u_mults], [int(m) for m in ns.v_mults],
        [float(k) for k in ns.u_knots], [float(k) for k in ns.v_knots], "UNSPECIFIED",
        [[float(w) for w in row] for row in ns.weights])


def write_ifc(path, fabrication=None, net=None, name: str = "cyclidic", unit: str = "m",
              materials=None) -> str:
    """Write a fabrication model (panels, beams) and/or a net's exact surface to IFC4
    (atomically).  ``materials``: ``{"panels": "glass", "beams": "steel", "surface": ...}``.
    Returns the path."""
    ifcopenshell = require("ifcopenshell")
    import ifcopenshell.api as api
    import ifcopenshell.api.project  # noqa: F401
    if net is None and fabrication is not None:
        net = fabrication.layout.net
    mats = {"panels": "glass", "beams": "steel", "surface": "roof surface", **(materials or {})}
    f = ifcopenshell.api.project.create_file(version="IFC4") if hasattr(api, "project") else ifcopenshell.file(schema="IFC4")
    project = api.run("root.create_entity", f, ifc_class="IfcProject", name=name)
    length = api.run("unit.add_si_unit", f, unit_type="LENGTHUNIT", prefix=None if unit == "m" else "MILLI")
    api.run("unit.assign_unit", f, units=[length])
    ctx = api.run("context.add_context", f, context_type="Model")
    body = api.run("context.add_context", f, context_type="Model", context_identifier="Body", target_view="MODEL_VIEW",
                   parent=ctx)
    site = api.run("root.create_entity", f, ifc_class="IfcSite", name="site")
    building = api.run("root.create_entity", f, ifc_class="IfcBuilding", name=name)
    storey = api.run("root.create_entity", f, ifc_class="IfcBuildingStorey", name="structure")
    api.run("aggregate.assign_object", f, products=[site], relating_object=project)
    api.run("aggregate.assign_object", f, products=[building], relating_object=site)
    api.run("aggregate.assign_object", f, products=[storey], relating_object=building)
    origin = f.createIfcAxis2Placement3D(f.createIfcCartesianPoint([0.0, 0.0, 0.0]))
    placement = f.createIfcLocalPlacement(None, origin)
    material = {}

    def element(cls, nm, items, rep_type, group, predefined=None):
        el = api.run("root.create_entity", f, ifc_class=cls, name=nm, predefined_type=predefined)
        el.ObjectPlacement = placement
        rep = f.createIfcShapeRepresentation(body, "Body", rep_type, items)
        el.Representation = f.createIfcProductDefinitionShape(None, None, [rep])
        if group not in material:
            material[group] = (api.run("material.add_material", f, name=mats[group]), [])
        material[group][1].append(el)
        return el

    products = []
    if fabrication is not None:
        for group, cls, solids in (("panels", "IfcPlate", fabrication.panels), ("beams", "IfcBeam", fabrication.beams)):
            if solids is None:
                continue
            for i, nm in enumerate(solids.names):
                products.append(element(cls, nm, [_faceted_brep(f, solids.vertices[i], solids.faces)], "Brep", group))
    if net is not None:
        ps = net.patches
        surfaces = [_bspline_surface(f, ps.nurbs(i)) for i in range(len(ps))]
        products.append(element("IfcCovering", "surface", surfaces, "Surface3D", "surface", "ROOFING"))
    api.run("spatial.assign_container", f, products=products, relating_structure=storey)
    for mat, els in material.values():
        api.run("material.assign_material", f, products=els, material=mat)
    with atomic_path(path) as tmp:
        f.write(tmp)
    return str(path)
