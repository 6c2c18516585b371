"""The task panels' logic without Qt (freecad.cyclidic_wb.params), run in freecadcmd: each
command's apply function with valid values (what it stores, measured on FreeCAD's shapes) and
with invalid ones (the error names the parameter, face or edge; nothing is stored)."""
import math

import fc_harness as H


def refused(fn, *a, **kw):
    """``{"type", "message", "parameter"}`` of the CyclidicInputError ``fn`` raises, or None."""
    from cyclidic_cad import CyclidicInputError
    try:
        fn(*a, **kw)
    except CyclidicInputError as exc:
        return {"type": type(exc).__name__, "message": str(exc), "parameter": exc.parameter,
                "face": exc.face, "edge": list(exc.edge) if exc.edge else None}
    return None


def state(obj, *names):
    return [str(getattr(obj, n)) for n in names]


def main(p):
    import FreeCAD
    import Part
    from freecad.cyclidic_wb import make, params
    from freecad.cyclidic_wb.shapes import edge_vertex_pairs

    doc = FreeCAD.newDocument("Params")
    res = {}
    m = make.make_primitive_mesh("Torus", doc, NU=6, NV=4, UEnd=90.0, VStart=-60.0, VEnd=60.0)
    a = make.make_net(m)
    b = make.make_net(m)
    doc.recompute()
    mesh = a.Proxy.quad_mesh(a)
    nv1 = 5                                     # vertices per grid row (NV + 1)
    row_edge = (1 * nv1 + 1, 1 * nv1 + 2)       # a v-edge inside the grid: grows along row 1
    boundary = tuple(int(x) for x in mesh.edges[mesh.boundary_edges[0]])
    crease_props = ("CreaseEdges", "CreaseAngles")

    # --- crease
    res["number"] = {k: refused(params.number, v, "x", 0.0) for k, v in
                     {"text": "abc", "nan": float("nan"), "negative": -1.0}.items()}
    res["number_ok"] = [params.number("12,5 mm", "x"), params.number(" 40 ", "x", 0.0)]
    before = state(a, *crease_props) + state(b, *crease_props)
    res["crease_bad"] = {
        "zero": refused(params.apply_crease, [(a, [row_edge])], 0.0),
        "straight": refused(params.apply_crease, [(a, [row_edge])], 180.0),
        "text": refused(params.apply_crease, [(a, [row_edge])], "twenty"),
        "nothing": refused(params.apply_crease, [], 10.0),
        # the second net refuses (a boundary edge is no crease): the first is not changed either
        "second_net": refused(params.apply_crease, [(a, [row_edge]), (b, [boundary])], 20.0),
        "not_an_edge": refused(params.apply_crease, [(a, [(0, 12)])], 20.0),
    }
    res["crease_kept"] = state(a, *crease_props) + state(b, *crease_props) == before
    res["crease_msg"] = params.apply_crease([(a, [row_edge])], "20")
    doc.recompute()
    res["crease"] = {"edges": list(a.CreaseEdges), "angles": list(a.CreaseAngles),
                     "measured": list(a.CreaseAnglesMeasured), "state": list(a.State)}

    # --- fair
    res["fair_bad"] = refused(params.apply_fair, [])
    e0 = a.FairnessEnergy
    res["fair_msg"] = params.apply_fair([a], include_tangent=False)
    doc.recompute()
    res["fair"] = {"mode": a.FrameMode, "tangent": bool(a.FairTangent), "before": e0, "after": a.FairnessEnergy,
                   "state": list(a.State)}

    # --- thickness
    th_props = ("Thickness", "ThicknessSide")
    before = state(b, *th_props)
    res["thickness_bad"] = {
        "negative": refused(params.apply_thickness, [b], -5.0),
        "side": refused(params.apply_thickness, [b], 50.0, "up"),
        "focal": refused(params.apply_thickness, [b], 1500.0, "negative"),
    }
    res["thickness_kept"] = state(b, *th_props) == before
    res["thickness_msg"] = params.apply_thickness([b], 80.0, "centre")
    doc.recompute()
    res["thickness"] = {"type": b.Shape.ShapeType, "valid": b.Shape.isValid(), "volume": b.Shape.Volume,
                        "t": float(b.Thickness.Value), "side": b.ThicknessSide}
    params.apply_thickness([b], 0.0)
    doc.recompute()
    res["thickness_zero"] = b.Shape.ShapeType

    # --- net from face
    tor = Part.Toroid()
    tor.MajorRadius, tor.MinorRadius = 3000.0, 1000.0
    feat = doc.addObject("Part::Feature", "TorusPatch")
    feat.Shape = tor.toShape(0.2, 1.0, -0.6, 0.6)
    box = doc.addObject("Part::Box", "Box")
    doc.recompute()
    n_before = len(doc.Objects)
    res["face_bad"] = {"negative": refused(params.apply_net_from_face, [(feat, "Face1")], -10.0),
                       "nothing": refused(params.apply_net_from_face, [], 100.0),
                       "no_face": refused(params.apply_net_from_face, [(feat, "Face7")], 100.0)}
    res["face_nothing_made"] = len(doc.Objects) == n_before
    msg, nets = params.apply_net_from_face([(feat, "Face1")], 300.0)
    doc.recompute()
    fn = nets[0]
    res["face"] = {"msg": msg, "valid": fn.Shape.isValid(), "faces": len(fn.Shape.Faces),
                   "target": float(fn.Mesh.Target.Value), "state": list(fn.State) + list(fn.Mesh.State)}

    # --- FEM
    mc = make.make_primitive_mesh("Torus", doc, NU=8, NV=6)        # closed in u and v
    closed = make.make_net(mc)
    doc.recompute()
    n_before = len(doc.Objects)
    res["fem_bad"] = {"thickness": refused(params.apply_fem, [a], 0.0),
                      "size": refused(params.apply_fem, [a], 80.0, -1.0),
                      "supports": refused(params.apply_fem, [a], 80.0, 0.0, "edges"),
                      "no_loads": refused(params.apply_fem, [a], 80.0, 0.0, "u sides", False, 0.0),
                      "closed": refused(params.apply_fem, [closed], 80.0, 0.0, "u sides")}
    res["fem_nothing_made"] = len(doc.Objects) == n_before
    msg, fems = params.apply_fem([a], 60.0, 500.0, "u sides", True, 2000.0)
    fem = fems[0]
    res["fem"] = {"msg": msg, "thickness": float(fem["thickness"].Thickness.Value),
                  "supports": len(fem["supports"]), "loads": [o.TypeId for o in fem["loads"]],
                  "size": float(fem["mesh"].CharacteristicLengthMax.Value)}
    return res


H.run(main)
