"""Every primitive mesh and its net: validity, face counts, rational degree-2 faces, shared
edges, points on the true surface, G1 across smooth edges, parametric recompute."""
import math

import numpy as np

import fc_harness as H


def main(p):
    import FreeCAD
    from freecad.cyclidic_wb import make

    doc = FreeCAD.newDocument("Objects")
    res = {"kinds": {}}
    small = dict(NU=8, NV=6)
    specs = {
        "Torus": dict(small, MajorRadius=3000.0, MinorRadius=1000.0),
        "Sphere": dict(small, Radius=2000.0),
        "Cylinder": dict(small, Radius=2000.0, Height=3000.0),
        "Cone": dict(small, Radius0=2000.0, Radius1=1000.0, Height=3000.0),
        "Revolution": dict(NU=8),
        "Moulding": {},
        "Monge": {},
    }
    for kind, prm in specs.items():
        m = make.make_primitive_mesh(kind, doc, **prm)
        n = make.make_net(m)
        doc.recompute()
        mesh = n.Proxy.quad_mesh(n)
        sh = n.Shape
        V = mesh.vertices
        tol = 1e-6 * mesh.scale
        keys = [H.edge_key(e, V, tol) for e in sh.Edges]
        interior = {tuple(int(x) for x in mesh.edges[e]) for e in mesh.interior_edges}
        two_faces = all(len(sh.ancestorsOfType(e, __import__("Part").Face)) == 2
                        for e, k in zip(sh.Edges, keys) if k in interior)
        smooth = []
        for e, k in zip(sh.Edges, keys):
            if k in interior:
                smooth.extend(H.normal_angles_across(sh, e, 5))
        pts = np.concatenate([H.face_samples(f, 5) for f in sh.Faces])
        if kind == "Torus":
            dist = H.torus_distance(pts, 3000.0, 1000.0)
        elif kind == "Sphere":
            dist = np.abs(np.linalg.norm(pts, axis=1) - 2000.0)
        elif kind == "Cylinder":
            dist = np.abs(np.hypot(pts[:, 0], pts[:, 1]) - 2000.0)
        elif kind == "Cone":
            # distance to the cone through (2000, 0) and (1000, 3000) in the (rho, z) half-plane
            rho, z = np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2]
            a = np.array([2000.0, 0.0]); d = np.array([-1000.0, 3000.0]); d /= np.linalg.norm(d)
            rel = np.stack([rho - a[0], z - a[1]], 1)
            dist = np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0])
        else:
            dist = None
        res["kinds"][kind] = {
            "mesh_state": list(m.State), "net_state": list(n.State), "status": n.Status,
            "mesh_faces": int(mesh.n_faces), "mesh_edges": int(mesh.n_edges),
            "mesh_shape_faces": len(m.Shape.Faces), "mesh_shape_valid": m.Shape.isValid(),
            "valid": sh.isValid(), "shape_type": sh.ShapeType, "faces": len(sh.Faces), "edges": len(sh.Edges),
            "patch_count": n.PatchCount, "surfaces": H.surface_info(sh),
            "edges_matched": sum(k is not None for k in keys), "interior_two_faces": two_faces,
            "max_smooth_angle": float(max(smooth)) if smooth else 0.0,
            "max_distance": None if dist is None else float(dist.max()),
            "closed": sh.isClosed(), "max_edge_tolerance": max(e.Tolerance for e in sh.Edges),
            "mesh_closed": bool(mesh.is_closed), "volume": float(sh.Volume) if sh.ShapeType == "Solid" else None,
        }
        if kind == "Torus":
            import Part
            res["torus_volume"] = Part.Solid(sh).Volume
            res["torus_volume_exact"] = 2 * math.pi ** 2 * 3000.0 * 1000.0 ** 2
            # parametric: a property change recomputes the net
            m.NU = 10
            doc.recompute()
            res["after_change_faces"] = len(n.Shape.Faces)
            res["after_change_valid"] = n.Shape.isValid()
    return res


H.run(main)
