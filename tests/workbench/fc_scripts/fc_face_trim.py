"""A net from a trimmed B-spline face, cut at the face's own wires (FaceMesh.Trim), in freecadcmd:
the face is a saddle-dome B-spline cut by an elliptic cylinder; measured on FreeCAD's shapes
against the face's own area (FreeCAD's)."""
import fc_harness as H


def main(p):
    import FreeCAD
    import Part
    from FreeCAD import Vector
    from freecad.cyclidic_wb import make
    doc = FreeCAD.newDocument("FaceTrim")
    n = 9
    grid = [[Vector(-6000 + 12000 * i / (n - 1), -4000 + 8000 * j / (n - 1), 0.0) for j in range(n)] for i in range(n)]
    for row in grid:
        for q in row:
            q.z = 3000 + 4e-5 * q.x * q.y - 3e-5 * q.x * q.x - 5e-5 * q.y * q.y
    bs = Part.BSplineSurface()
    bs.interpolate(grid)
    whole = bs.toShape()
    ell = Part.Face(Part.Wire(Part.Ellipse(Vector(0, 0, -1000), 5000, 3200).toShape()))
    cyl = ell.extrude(Vector(0, 0, 8000))
    face = whole.common(cyl).Faces[0]
    feat = doc.addObject("Part::Feature", "Roof")
    feat.Shape = face
    mesh = make.make_face_mesh(feat, "Face1", target=700.0)
    mesh.Trim = True
    doc.recompute()
    net = make.make_net(mesh)
    doc.recompute()
    sh = net.Shape
    return {"status": [mesh.Status, net.Status], "valid": bool(sh.isValid()), "area": float(sh.Area),
            "face_area": float(face.Area), "trimmed_faces": int(net.TrimmedFaces), "faces": len(sh.Faces),
            "coverage": float(mesh.Coverage)}


H.run(main)
