"""The fast constructions of the workbench (issue 17) against the slow exact ones and closed
forms: the sewn net shell, the shared-edge mesh shell, the template panel solids, and the panels
kept when nothing they depend on changed."""
import math

import numpy as np

import fc_harness as H


def main(p):
    import FreeCAD
    import Part
    from freecad.cyclidic_wb import make, shapes
    from freecad.cyclidic_wb.objects import fabrication as fab
    from freecad.cyclidic_wb.objects.base import mesh_of, net_of

    R, r, n = 3000.0, 1000.0, 8
    doc = FreeCAD.newDocument("Speed")
    tor = make.make_primitive_mesh("Torus", doc, NU=n, NV=n, MajorRadius=R, MinorRadius=r)
    net = make.make_net(tor)
    pan = make.make_panels(net)
    doc.recompute()
    res = {}
    cnet = net_of(net)
    mesh = cnet.mesh
    # the sewn shell against the shared-edge shell fixed by ShapeFix (the construction it replaces)
    sewn, faces, edges = shapes.net_shell(cnet)
    nurbs = [cnet.patches.nurbs(i) for i in range(len(cnet.patches))]
    slow = shapes.shared_edge_shell(mesh, nurbs)
    slow.fix(shapes.FIX_PRECISION, shapes.FIX_PRECISION, shapes.FIX_MAX_TOLERANCE)
    # faces[f] is patch f: its middle point is nearest to quad f's centroid, and on the torus
    cen = mesh.vertices[mesh.faces].mean(axis=1)
    mids = []
    for f in faces:
        u0, u1, v0, v1 = f.ParameterRange
        q = f.valueAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))
        mids.append([q.x, q.y, q.z])
    mids = np.array(mids)
    nearest = np.linalg.norm(mids[:, None] - cen[None], axis=2).argmin(axis=1)
    on_torus = float(H.torus_distance(mids, R, r).max())
    matched = [e for e in edges if e is not None]
    ends_err = 0.0
    for e, (a, b) in zip(edges, mesh.edges):
        ends = sorted(([v.X, v.Y, v.Z] for v in e.Vertexes), key=lambda x: np.linalg.norm(np.array(x) - mesh.vertices[a]))
        ends_err = max(ends_err, float(np.linalg.norm(np.array(ends[0]) - mesh.vertices[a])),
                       float(np.linalg.norm(np.array(ends[1]) - mesh.vertices[b])))
    solid = Part.Solid(sewn)
    res["net"] = {"valid": sewn.isValid(), "closed": sewn.isClosed(), "faces": len(sewn.Faces),
                  "edges": len(sewn.Edges), "mesh": [mesh.n_faces, mesh.n_edges], "matched": len(matched),
                  "faces_in_order": bool((nearest == np.arange(len(faces))).all()), "on_torus": on_torus, "ends_err": ends_err, "scale": float(mesh.scale),
                  "area": [sewn.Area, slow.Area], "slow_valid": slow.isValid(),
                  "shared": all(len(sewn.ancestorsOfType(e, Part.Face)) == 2 for e in matched),
                  "volume": [solid.Volume, 2 * math.pi ** 2 * R * r * r], "solid_valid": solid.isValid(),
                  "object_volume": net.Shape.Volume, "object_type": net.Shape.ShapeType}
    # the closed solid oriented without OCCT's classification, against Part.Solid (which
    # classifies): the torus, the torus inverted in a sphere through its hole (a Dupin cyclide
    # net, inside out: the inversion reverses the orientation) and the torus's mesh reversed
    from cyclidic_cad import CyclidicNet
    from cyclidic_cad.mesh import QuadMesh
    from cyclidic_cad.mobius import invert_net
    from freecad.cyclidic_wb.objects.net import closed_solid, outward_sign
    cases = {"torus": cnet, "inverted": invert_net(cnet, [0.0, 0.0, 300.0], 2.5e6),
             "reversed": CyclidicNet.natural(QuadMesh(mesh.vertices, np.asarray(mesh.faces)[:, ::-1]))}
    res["oriented"] = {}

    def oriented(sh, m, fs):
        fast, slow = closed_solid(sh, m, fs), Part.Solid(sh)
        return {"sign": outward_sign(m, fs), "type": fast.ShapeType, "valid": fast.isValid(),
                "volume": [fast.Volume, slow.Volume], "faces": [len(fast.Faces), len(sh.Faces)]}
    for key, c in cases.items():
        sh, fs, _ = shapes.net_shell(c)
        res["oriented"][key] = oriented(sh, c.mesh, fs)
    # a closed mesh made by other people (CGAL's torus_quad.off, CC0; its circular net does not
    # close its frame, so no net): the orientation of its planar-quad shell, as the file has it
    # and reversed; faces[f] is quad f (mesh_shell makes them in order)
    import os
    from cyclidic_cad.remesh.readers import read_mesh
    real = read_mesh(os.path.join(os.path.dirname(os.path.abspath(H.__file__)), os.pardir, os.pardir, "data", "real",
                                  "cgal", "torus_quad.off")).to_quadmesh()
    for key, m in (("cgal", real), ("cgal_reversed", QuadMesh(real.vertices, np.asarray(real.faces)[:, ::-1]))):
        sh = shapes.mesh_shell(m)
        res["oriented"][key] = oriented(sh, m, sh.Faces)
    # the mesh shell: every face planar through its quad's corners, edges shared, closed
    m = mesh_of(tor)
    ms = tor.Shape
    corner_err = 0.0
    for f, quad in zip(ms.Faces, m.faces):
        pts = np.array([[v.X, v.Y, v.Z] for v in f.Vertexes])
        d = np.linalg.norm(pts[:, None] - m.vertices[quad][None], axis=2)
        corner_err = max(corner_err, float(d.min(axis=1).max()), float(d.min(axis=0).max()))
    res["mesh"] = {"valid": ms.isValid(), "closed": ms.isClosed(), "type": ms.ShapeType,
                   "faces": len(ms.Faces), "edges": len(ms.Edges), "vertices": len(ms.Vertexes),
                   "want": [m.n_faces, m.n_edges, len(m.vertices)], "corner_err": corner_err,
                   "planar": all(type(f.Surface).__name__ == "Plane" for f in ms.Faces),
                   "area": [ms.Area, float(sum(0.5 * np.linalg.norm(np.cross(q[2] - q[0], q[3] - q[1]))
                                                for q in m.vertices[m.faces]))]}
    # panels: kept when only something they do not depend on changes, rebuilt on a real change
    h0 = pan.Shape.hashCode()
    net.FairTangent = not net.FairTangent          # a Fair option: touches the net, not its geometry
    doc.recompute()
    h1 = pan.Shape.hashCode()
    tor.MajorRadius = R + 50.0
    doc.recompute()
    h2 = pan.Shape.hashCode()
    model = fab.fabrication_model(pan, **pan.Proxy.spec(pan))
    V = model.panels.vertices
    fv = np.array([[[v.X, v.Y, v.Z] for v in s.Vertexes] for s in pan.Shape.Solids])
    moved = max(float(np.abs(np.sort(a, axis=0) - np.sort(b, axis=0)).max()) for a, b in zip(fv, V))
    res["panels"] = {"kept": h1 == h0, "rebuilt": h2 != h1, "solids": len(pan.Shape.Solids),
                     "want": len(model.panels), "corner_err_after": moved, "valid": pan.Shape.isValid(),
                     "states": [list(o.State) for o in (tor, net, pan)]}
    # planar_solids falls back to the slow path for a solid whose core volume is not positive
    ps = model.panels
    flipped = type(ps)(ps.kind, list(ps.names[:3]), ps.vertices[:3], tuple(tuple(l[::-1]) for l in ps.faces),
                       -ps.planes[:3], ps.face_names, None)
    sol = fab.planar_solids(flipped)
    res["fallback"] = {"valid": [s.isValid() for s in sol], "volume": [s.Volume for s in sol],
                       "want": [float(v) for v in np.abs(ps.volumes()[:3])]}
    return res


H.run(main)
