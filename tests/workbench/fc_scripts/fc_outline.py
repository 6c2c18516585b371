"""A net cut at a footprint in freecadcmd (issue 24): a torus net (R 3000, r 1000 mm) and an
elliptic wire; measured on FreeCAD's shapes against the torus's area inside the ellipse
(numerical integration of its area element) and the torus itself."""
import numpy as np

import fc_harness as H

R, r = 3000.0, 1000.0
CX, CY, A, B = 2600.0, 1500.0, 900.0, 600.0


def truth(n=1500, ur=(0.0, 1.2), vr=(0.3, 1.5)):
    du, dv = (ur[1] - ur[0]) / n, (vr[1] - vr[0]) / n
    U, V = np.meshgrid(ur[0] + du * (np.arange(n) + 0.5), vr[0] + dv * (np.arange(n) + 0.5), indexing="ij")
    rho = R + r * np.cos(V)
    x, y = rho * np.cos(U), rho * np.sin(U)
    return float((r * rho * du * dv)[((x - CX) / A) ** 2 + ((y - CY) / B) ** 2 <= 1].sum())


def main(p):
    import FreeCAD
    import Part
    from FreeCAD import Vector
    from freecad.cyclidic_wb import make
    doc = FreeCAD.newDocument("Outline")
    import math
    mesh = make.make_primitive_mesh("Torus", doc, MajorRadius=R, MinorRadius=r, NU=8, NV=6, UStart=0.0,
                                    UEnd=math.degrees(1.2), VStart=math.degrees(0.3), VEnd=math.degrees(1.5))
    net = make.make_net(mesh)
    doc.recompute()
    whole = net.Shape.Area
    wire = doc.addObject("Part::Feature", "Footprint")
    wire.Shape = Part.Wire(Part.Ellipse(Vector(CX, CY, 0), A, B).toShape())
    net.Outline = (wire, ["Edge1"])
    doc.recompute()
    sh = net.Shape
    # points of the cut faces: a parameter grid's points inside each face's wires
    pts = []
    for f in sh.Faces:
        u0, u1, v0, v1 = f.ParameterRange
        for u in np.linspace(u0, u1, 9):
            for v in np.linspace(v0, v1, 9):
                q = f.Surface.value(float(u), float(v))
                if f.isInside(q, 1e-6, True):
                    pts.append([q.x, q.y, q.z])
    pts = np.array(pts)
    rho = np.hypot(pts[:, 0], pts[:, 1])
    return {"status": net.Status, "valid": bool(sh.isValid()), "faces": len(sh.Faces), "area": float(sh.Area),
            "trimmed_faces": int(net.TrimmedFaces), "trimmed_area": float(net.TrimmedArea), "whole": float(whole),
            "truth": truth(), "on_torus": float(np.abs(np.hypot(rho - R, pts[:, 2]) - r).max()),
            "inside": float((((pts[:, 0] - CX) / A) ** 2 + ((pts[:, 1] - CY) / B) ** 2).max())}


H.run(main)
