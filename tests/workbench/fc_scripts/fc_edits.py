"""Invalid edits are refused before they are stored; a stored frame that the mesh's new numbering
no longer fits falls back to the mesh's own frame.  Geometry measured on FreeCAD's faces."""
import math
import os

import numpy as np

import fc_harness as H

R, r = 3000.0, 1000.0


def on_torus(shape):
    return float(max(H.torus_distance(H.face_samples(f), R, r).max() for f in shape.Faces))


def faces_on_torus(shape, tol=1e-6 * R):
    return sum(1 for f in shape.Faces if H.torus_distance(H.face_samples(f), R, r).max() < tol)


def main(p):
    import FreeCAD
    from cyclidic_cad import CyclidicInputError, primitives
    from cyclidic_cad.fairness import natural_frame
    from cyclidic_cad.mesh_io import write_json
    from freecad.cyclidic_wb import make

    doc = FreeCAD.newDocument("Edits")
    res = {"refused": {}}
    mesh = make.make_primitive_mesh("Torus", NU=8, NV=6, MajorRadius=R, MinorRadius=r, UEnd=120.0,
                                    VStart=-60.0, VEnd=120.0)
    net = make.make_net(mesh)
    doc.recompute()
    make.add_crease(net, [(9, 10)], 20.0)
    doc.recompute()
    before = (list(net.CreaseEdges), list(net.CreaseAngles))
    res["crease_edges_before"] = before[0]
    bad = {"boundary_edge": dict(pairs=[(0, 1)], extend=True),
           "stops_inside": dict(pairs=[(16, 17)], extend=False),
           "not_an_edge": dict(pairs=[(0, 20)], extend=True)}
    for name, kw in bad.items():
        try:
            make.add_crease(net, kw["pairs"], 15.0, extend=kw["extend"])
            res["refused"][name] = None
        except CyclidicInputError as exc:
            res["refused"][name] = {"type": type(exc).__name__, "message": str(exc)}
        res.setdefault("kept", {})[name] = (list(net.CreaseEdges), list(net.CreaseAngles)) == before
    doc.recompute()
    res["state_after_refusals"] = list(net.State)
    res["measured_after_refusals"] = list(net.CreaseAnglesMeasured)
    # Fair stores an angle frame; a new NV renumbers the vertices under it
    make.fair_net(net)
    res["fair_mode"] = net.FrameMode
    mesh.NV = 5
    doc.recompute()
    res["after_nv"] = {"state": list(net.State), "status": net.Status, "mode": net.FrameMode,
                       "faces": len(net.Shape.Faces), "valid": bool(net.Shape.isValid()),
                       "faces_on_torus": faces_on_torus(net.Shape), "crease_edges": list(net.CreaseEdges),
                       "measured": list(net.CreaseAnglesMeasured)}
    # a file's frame: a new file with another numbering hands over its own frame again
    work = H.workdir()
    files = []
    for k, nv in enumerate((3, 4)):
        m = primitives.torus(R, r, 4, nv, (0.0, 1.2), (-0.8, 0.8))
        path = os.path.join(work, f"edits_{k}.json")
        write_json(path, m, natural_frame(m, 0), unit="mm")
        files.append((path, natural_frame(m, 0)))
    fmesh = make.make_file_mesh(files[0][0])
    doc.recompute()
    fnet = make.make_net(fmesh)
    doc.recompute()
    fnet.FrameFace, fnet.FrameVertex = 0, 4   # a corner of face 0 (0, 4, 5, 1) of the first file only
    doc.recompute()
    res["file_first"] = {"state": list(fnet.State), "vertex": fnet.FrameVertex}
    fmesh.FileName = files[1][0]
    doc.recompute()
    res["file_second"] = {"state": list(fnet.State), "status": fnet.Status, "mode": fnet.FrameMode,
                          "face": fnet.FrameFace, "vertex": fnet.FrameVertex,
                          "file_frame": [int(files[1][1].face), int(files[1][1].vertex)],
                          "faces": len(fnet.Shape.Faces), "on_torus": on_torus(fnet.Shape)}
    return res


H.run(main)
