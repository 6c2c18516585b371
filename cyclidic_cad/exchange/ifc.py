"""IFC4 through ``ifcopenshell``: panels as ``IfcPlate``, beams as ``IfcBeam`` (planar
``IfcFacetedBrep`` solids, exactly their polyhedra), the curved members as ``IfcMember``
(``IfcRevolvedAreaSolid``: the member's rectangular section revolved about its arc's circle axis
by the arc's angle, exactly the solid of :class:`~cyclidic_cad.fabrication.MemberSet`; an
``IfcExtrudedAreaSolid`` for a straight boundary; and an ``Axis`` representation, the centre
line through the section's centroid as an ``IfcTrimmedCurve`` of an ``IfcCircle``), the cyclide surface as one ``IfcCovering``
(``ROOFING``) whose ``Surface3D`` representation holds one ``IfcRationalBSplineSurfaceWithKnots``
per patch (the exact poles, weights and knots of :meth:`PatchSet.nurbs`), every element named
with its stable name and associated with a material per group, all in one
project -> site -> building -> storey tree, lengths in metres (or millimetres), angles in
radians.

>>> import os, tempfile, ifcopenshell
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.fabrication import FabricationSpec, fabricate
>>> from cyclidic_cad.exchange.ifc import write_ifc
>>> net = CyclidicNet.natural(primitives.torus(R=30, r=10, nu=2, nv=2, u_range=(0, 1), v_range=(0, 1)))
>>> model = fabricate(net, FabricationSpec(counts=2, members=True))
>>> f = ifcopenshell.open(write_ifc(os.path.join(tempfile.mkdtemp(), "t.ifc"), model))
>>> len(f.by_type("IfcPlate")), len(f.by_type("IfcBeam")), len(f.by_type("IfcMember"))
(16, 16, 12)
>>> len(f.by_type("IfcRevolvedAreaSolid")), len(f.by_type("IfcRationalBSplineSurfaceWithKnots"))
(12, 4)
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


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _member_solid(f, profile, axis_point, axis_dir, angle, extrusion):
    """The exact solid of one member: the section ``profile: (4, 3)`` (a rectangle in a plane
    through the axis) revolved about the line ``axis_point (3,), axis_dir (3,)`` by ``angle``
    radians (right-hand rule), or extruded by ``extrusion (3,)`` when ``angle == 0``."""
    P = np.asarray(profile, dtype=float)
    if angle != 0.0:
        O, X = np.asarray(axis_point, dtype=float), _unit(axis_dir)      # local x: the circle's axis
        rel = P - O
        radial = rel - np.outer(rel @ X, X)
        Z = _unit(np.cross(X, radial[np.argmax(np.linalg.norm(radial, axis=1))]))
    else:
        O = P[0]
        Z = _unit(np.cross(P[1] - P[0], P[2] - P[1]))                     # the section's plane normal
        X = _unit(P[1] - P[0])
    Y = np.cross(Z, X)
    uv = [[float(np.dot(p - O, X)), float(np.dot(p - O, Y))] for p in P]
    pts = [f.createIfcCartesianPoint(c) for c in uv + uv[:1]]
    area = f.createIfcArbitraryClosedProfileDef("AREA", None, f.createIfcPolyline(pts))
    place = f.createIfcAxis2Placement3D(f.createIfcCartesianPoint([float(c) for c in O]),
                                        f.createIfcDirection([float(c) for c in Z]),
                                        f.createIfcDirection([float(c) for c in X]))
    if angle != 0.0:
        axis = f.createIfcAxis1Placement(f.createIfcCartesianPoint([0.0, 0.0, 0.0]),
                                         f.createIfcDirection([1.0, 0.0, 0.0]))
        return f.createIfcRevolvedAreaSolid(area, place, axis, float(angle))
    E = np.asarray(extrusion, dtype=float)
    depth = float(np.linalg.norm(E))
    d = [float(np.dot(E, X)) / depth, float(np.dot(E, Y)) / depth, float(np.dot(E, Z)) / depth]
    return f.createIfcExtrudedAreaSolid(area, place, f.createIfcDirection(d), depth)


def _member_axis(f, profile, axis_point, axis_dir, angle, extrusion):
    """The member's centre line (through the centroid of its section) for an ``Axis``
    representation: an ``IfcTrimmedCurve`` of the ``IfcCircle`` about the arc's axis, trimmed by
    the parameters 0 and ``angle`` (radians), or an ``IfcPolyline`` of a straight member."""
    g = np.asarray(profile, dtype=float).mean(axis=0)
    if angle == 0.0:
        pts = [f.createIfcCartesianPoint([float(c) for c in p]) for p in (g, g + np.asarray(extrusion, dtype=float))]
        return f.createIfcPolyline(pts)
    C, A = np.asarray(axis_point, dtype=float), _unit(axis_dir)
    c = C + np.dot(g - C, A) * A
    radius = float(np.linalg.norm(g - c))
    place = f.createIfcAxis2Placement3D(f.createIfcCartesianPoint([float(x) for x in c]),
                                        f.createIfcDirection([float(x) for x in A]),
                                        f.createIfcDirection([float(x) for x in (g - c) / radius]))
    circle = f.createIfcCircle(place, radius)
    return f.createIfcTrimmedCurve(circle, [f.createIfcParameterValue(0.0)], [f.createIfcParameterValue(float(angle))],
                                   True, "PARAMETER")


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
    """Write a fabrication model (panels, beams, members) and/or a net's exact surface to IFC4
    (atomically).  ``materials``: ``{"panels": "glass", "beams": "steel", "members": "steel",
    "surface": ...}``.  Returns the path."""
    ifcopenshell = require("ifcopenshell")
    import ifcopenshell.api as api
    import ifcopenshell.api.project  # noqa: F401
    if net is None and fabrication is not None:
        net = fabrication.layout.net
    mats = {"panels": "glass", "beams": "steel", "members": "steel", "surface": "roof surface", **(materials or {})}
    f = ifcopenshell.api.project.create_file(version="IFC4") if hasattr(api, "project") else ifcopenshell.file(schema="IFC4")
    project = api.run("root.create_entity", f, ifc_class="IfcProject", name=name)
    length = api.run("unit.add_si_unit", f, unit_type="LENGTHUNIT", prefix=None if unit == "m" else "MILLI")
    radian = api.run("unit.add_si_unit", f, unit_type="PLANEANGLEUNIT")
    api.run("unit.assign_unit", f, units=[length, radian])
    ctx = api.run("context.add_context", f, context_type="Model")
    body = api.run("context.add_context", f, context_type="Model", context_identifier="Body", target_view="MODEL_VIEW",
                   parent=ctx)
    axis_ctx = api.run("context.add_context", f, context_type="Model", context_identifier="Axis",
                       target_view="GRAPH_VIEW", parent=ctx)
    site = api.run("root.create_entity", f, ifc_class="IfcSite", name="site")
    building = api.run("root.create_entity", f, ifc_class="IfcBuilding", name=name)
    storey = api.run("root.create_entity", f, ifc_class="IfcBuildingStorey", name="structure")
    api.run("aggregate.assign_object", f, products=[site], relating_object=project)
    api.run("aggregate.assign_object", f, products=[building], relating_object=site)
    api.run("aggregate.assign_object", f, products=[storey], relating_object=building)
    origin = f.createIfcAxis2Placement3D(f.createIfcCartesianPoint([0.0, 0.0, 0.0]))
    placement = f.createIfcLocalPlacement(None, origin)
    material = {}

    def element(cls, nm, items, rep_type, group, predefined=None, axis=None):
        el = api.run("root.create_entity", f, ifc_class=cls, name=nm, predefined_type=predefined)
        el.ObjectPlacement = placement
        reps = [f.createIfcShapeRepresentation(body, "Body", rep_type, items)]
        if axis is not None:
            reps.insert(0, f.createIfcShapeRepresentation(axis_ctx, "Axis", "Curve3D", [axis]))
        el.Representation = f.createIfcProductDefinitionShape(None, None, reps)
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
        ms = fabrication.members
        if ms is not None:
            for i, nm in enumerate(ms.names):
                geo = (ms.profile[i], ms.axis_point[i], ms.axis_dir[i], float(ms.angle[i]), ms.extrusion[i])
                products.append(element("IfcMember", nm, [_member_solid(f, *geo)], "SweptSolid", "members", "MEMBER",
                                        axis=_member_axis(f, *geo)))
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
