"""Reopen a saved model in a fresh FreeCAD: proxies restored, everything recomputes, a property
change still propagates."""
import fc_harness as H


def main(p):
    import FreeCAD
    doc = FreeCAD.openDocument(p["fcstd"])
    res = {"restored": {}}
    for o in doc.Objects:
        res["restored"][o.Name] = {"type": getattr(getattr(o, "Proxy", None), "Type", None),
                                   "module": type(o.Proxy).__module__ if getattr(o, "Proxy", None) else None,
                                   "faces_loaded": len(o.Shape.Faces)}
    for o in doc.Objects:
        o.touch()
    doc.recompute()
    res["recomputed"] = {o.Name: {"state": list(o.State), "valid": o.Shape.isValid(), "faces": len(o.Shape.Faces),
                                  "solids": len(o.Shape.Solids)} for o in doc.Objects}
    net = doc.getObject("CyclidicNet")
    res["crease_measured"] = list(net.CreaseAnglesMeasured)
    res["crease_indices"] = list(net.CreaseEdgeIndices)
    net.CreaseAngles = [10.0]
    doc.getObject("TorusMesh").NU = 5  # more rows: the crease's vertex numbers stay
    doc.recompute()
    res["changed"] = {"net_faces": len(net.Shape.Faces), "crease_measured": list(net.CreaseAnglesMeasured),
                      "panels_state": list(doc.getObject("Panels").State),
                      "panels_solids": len(doc.getObject("Panels").Shape.Solids)}
    return res


H.run(main)
