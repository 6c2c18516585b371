"""The net object's Thickness property: exact thick solids (both faces and the sides exact
B-spline faces, creases mitred) measured on FreeCAD's shapes; a thickness the net cannot take
is refused by ``set_thickness`` (nothing stored) and shown in Status (the surface kept) when
typed into the property."""
import math
import os

import numpy as np

import fc_harness as H


def roof_mesh(beta, valley, W=2000.0, L=3000.0, nx=2, ny=3):
    """Two planes of slope ``beta`` meeting at a ridge (valley) along y (mm)."""
    from cyclidic_cad import QuadMesh
    xs, ys = np.linspace(-W, W, 2 * nx + 1), np.linspace(0, L, ny + 1)
    s = 1.0 if valley else -1.0
    P = np.array([[[x, y, 1000.0 + s * abs(x) * np.tan(beta)] for y in ys] for x in xs])
    ridge = [(nx * (ny + 1) + j, nx * (ny + 1) + j + 1) for j in range(ny)]
    return QuadMesh.from_grid(P), ridge


def facts(obj):
    sh = obj.Shape
    return {"state": list(obj.State), "status": obj.Status, "type": sh.ShapeType, "valid": sh.isValid(),
            "volume": float(sh.Volume) if sh.ShapeType == "Solid" else None, "thick_volume": obj.ThickVolume,
            "faces": len(sh.Faces), "shells": len(sh.Shells), "surfaces": H.surface_info(sh),
            "closed": all(s.isClosed() for s in sh.Shells)}


def net_data(obj):
    mesh = obj.Proxy.quad_mesh(obj)
    return {"vertices": mesh.vertices.tolist(), "faces": mesh.faces.tolist(),
            "creases": list(obj.CreaseEdges), "angles": list(obj.CreaseAngles)}


def main(p):
    import FreeCAD
    from cyclidic_cad.mesh_io import write_obj
    from cyclidic_cad.offsets import ThickeningError
    from freecad.cyclidic_wb import make

    doc = FreeCAD.newDocument("Thicken")
    res = {}
    # an open torus patch: 5 x 4 faces, u in [0, 80] deg, v in [-20, 70] deg
    m = make.make_primitive_mesh("Torus", doc, NU=5, NV=4, MajorRadius=3000.0, MinorRadius=1000.0,
                                 UStart=0.0, UEnd=80.0, VStart=-20.0, VEnd=70.0)
    n = make.make_net(m)
    doc.recompute()
    res["surface"] = facts(n)
    res["torus"] = {}
    for side in ("positive", "negative", "centre"):
        make.set_thickness(n, 250.0, side)
        doc.recompute()
        res["torus"][side] = facts(n)
    res["torus_net"] = net_data(n)
    # the patch normal's direction relative to the tube (to place the closed form's radii)
    net = n.Proxy.cyclidic_net(n)
    P = net.patches.evaluate([0.5], [0.5], faces=[0])[0, 0, 0]
    nn = net.patches.normals([0.5], [0.5], faces=[0])[0, 0, 0]
    core = np.array([P[0], P[1], 0.0]) * 3000.0 / math.hypot(P[0], P[1])
    res["outward"] = float(np.sign(np.dot(nn, P - core)))

    # refused before stored: inward past the tube's centre (offset 1500 > r = 1000)
    inward = "negative" if res["outward"] > 0 else "positive"
    before = (float(n.Thickness.Value), n.ThicknessSide)
    try:
        make.set_thickness(n, 1500.0, inward)
        res["refused"] = None
    except ThickeningError as exc:
        res["refused"] = {"message": str(exc), "face": exc.face}
    res["kept"] = [float(n.Thickness.Value), n.ThicknessSide] == list(before)
    # typed into the property: the surface is shown and the reason is in Status
    n.ThicknessSide = inward
    n.Thickness = 1500.0
    doc.recompute()
    res["typed"] = facts(n)
    n.Thickness = 0.0
    doc.recompute()
    res["back_to_surface"] = facts(n)

    # saved and reopened: the properties come back and the recompute gives the same solid
    make.set_thickness(n, 250.0, "centre")
    doc.recompute()
    vol, name = float(n.Shape.Volume), n.Name
    path = os.path.join(H.workdir(), "thick.FCStd")
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    doc = FreeCAD.openDocument(path)
    n = doc.getObject(name)
    n.touch()
    doc.recompute()
    res["reopened"] = dict(facts(n), saved_volume=vol, t=float(n.Thickness.Value), side=n.ThicknessSide)

    # the closed torus, centred: a hollow solid
    mc = make.make_primitive_mesh("Torus", doc, NU=10, NV=8, MajorRadius=3000.0, MinorRadius=1000.0)
    nc = make.make_net(mc, Thickness=200.0, ThicknessSide="centre")
    doc.recompute()
    res["closed"] = facts(nc)

    # a ridge and a valley roof from OBJ files, creased along the ridge line
    res["roofs"] = {}
    beta = math.radians(20.0)
    for name, valley, side in (("ridge", False, "positive"), ("valley", True, "negative"),
                               ("valley_boolean", True, "positive")):
        mesh, ridge = roof_mesh(beta, valley)
        path = os.path.join(H.workdir(), f"roof_{name}.obj")
        write_obj(mesh, path)
        fm = make.make_file_mesh(path, doc)
        rn = make.make_net(fm, CreaseEdges=[" ".join(f"{a}-{b}" for a, b in ridge)],
                           CreaseAngles=[math.degrees((-2 if valley else 2) * beta)])
        doc.recompute()
        # the roofs' frame: the natural frame gives upward normals (ridge = positive angle)
        rnet = rn.Proxy.cyclidic_net(rn)
        up = float(rnet.patches.normals([0.5], [0.5], faces=[0])[0, 0, 0][2])
        counts = make.set_thickness(rn, 300.0, side)
        doc.recompute()
        res["roofs"][name] = dict(facts(rn), counts=counts, up=up, net=net_data(rn))
    return res


H.run(main)
