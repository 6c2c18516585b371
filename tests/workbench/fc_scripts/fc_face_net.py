"""'Cyclidic net from face' in freecadcmd: a torus patch face and a B-spline face are remeshed
along their curvature lines; the nets are measured on FreeCAD's own shapes against the torus
(closed form) and against the B-spline face (FreeCAD's own projection)."""
import math

import numpy as np

import fc_harness as H

R, r = 3000.0, 1000.0


def main(p):
    import FreeCAD
    import Part
    from FreeCAD import Vector
    from freecad.cyclidic_wb import make
    doc = FreeCAD.newDocument("FaceNet")
    res = {}
    # a torus patch, placed with its axis along z
    tor = Part.Toroid()
    tor.MajorRadius, tor.MinorRadius = R, r
    feat = doc.addObject("Part::Feature", "TorusPatch")
    feat.Shape = tor.toShape(0.2, 1.4, -0.8, 0.9)
    net = make.make_net_from_face(feat, "Face1", target=250.0)
    doc.recompute()
    mesh = net.Mesh
    shell = net.Shape
    pts = np.concatenate([H.face_samples(f, 4) for f in shell.Faces])
    rho = np.hypot(pts[:, 0], pts[:, 1])
    res["torus"] = {"faces": len(shell.Faces), "mesh_faces": int(mesh.FaceCount), "valid": bool(shell.isValid()),
                    "on_torus": float(np.abs(np.hypot(rho - R, pts[:, 2]) - r).max()),
                    "status": [mesh.Status, net.Status], "coverage": float(mesh.Coverage),
                    "frame_mode": net.FrameMode, "max_deviation": float(mesh.MaxDeviation),
                    "corner": float(mesh.MaxCornerError)}
    # a B-spline face through points of a saddle-dome, off any curvature lines
    n = 9
    grid = [[Vector(-6000 + 12000 * i / (n - 1), -4000 + 8000 * j / (n - 1), 0.0) for j in range(n)] for i in range(n)]
    for row in grid:
        for q in row:
            q.z = 3000 + 4e-5 * q.x * q.y - 3e-5 * q.x * q.x - 5e-5 * q.y * q.y
    bs = Part.BSplineSurface()
    bs.interpolate(grid)
    bfeat = doc.addObject("Part::Feature", "Roof")
    bfeat.Shape = bs.toShape()
    bnet = make.make_net_from_face(bfeat, "Face1", target=800.0)
    doc.recompute()
    face = bfeat.Shape.Faces[0]
    d = []
    for f in bnet.Shape.Faces:
        for q in H.face_samples(f, 3):
            v = Vector(*[float(c) for c in q])
            d.append(face.Surface.projectPoint(v, "LowerDistance"))
    res["bspline"] = {"faces": len(bnet.Shape.Faces), "valid": bool(bnet.Shape.isValid()),
                      "distance": float(max(d)), "size": float(face.BoundBox.DiagonalLength),
                      "status": [bnet.Mesh.Status, bnet.Status], "coverage": float(bnet.Mesh.Coverage)}
    return res


H.run(main)
