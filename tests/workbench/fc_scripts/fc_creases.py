"""Creases picked as shape edges, measured on FreeCAD's faces; a bad crease is reported; fair;
nets from OBJ/JSON files carrying frame and creases; Möbius inversion."""
import math
import os

import numpy as np

import fc_harness as H


def crease_report(net_obj):
    """Measure, on the FreeCAD shell, the normal angle across every interior edge."""
    mesh = net_obj.Proxy.quad_mesh(net_obj)
    sh = net_obj.Shape
    tol = 1e-6 * mesh.scale
    interior = {tuple(int(x) for x in mesh.edges[e]) for e in mesh.interior_edges}
    out = {}
    for i, e in enumerate(sh.Edges):
        k = H.edge_key(e, mesh.vertices, tol)
        if k in interior:
            out["%d-%d" % k] = {"index": i + 1, "angles": H.normal_angles_across(sh, e, 7)}
    return out


def main(p):
    import FreeCAD
    from cyclidic_cad import Crease, Frame, primitives
    from cyclidic_cad.mesh_io import write_json, write_obj
    from freecad.cyclidic_wb import make, shapes

    doc = FreeCAD.newDocument("Creases")
    res = {}
    R, r = 3000.0, 1000.0
    tor = make.make_primitive_mesh("Torus", doc, NU=6, NV=5, MajorRadius=R, MinorRadius=r,
                                   UStart=0.0, UEnd=100.0, VStart=-70.0, VEnd=80.0)
    net = make.make_net(tor)
    doc.recompute()
    mesh = net.Proxy.quad_mesh(net)
    # "pick" one interior edge of the shell (as the 3D view selection would give it)
    pairs = shapes.edge_vertex_pairs(net.Shape, mesh.vertices, 1e-6 * mesh.scale)
    interior = {tuple(int(x) for x in mesh.edges[e]) for e in mesh.interior_edges}
    picks = [pr for pr in pairs if pr in interior]
    phi = float(p.get("phi", 17.0))
    polys = make.add_crease(net, [picks[0]], phi)
    # a second crease in the same direction, through another pick on a different line, valley
    covered = {tuple(sorted(e)) for e in polys[0]}
    used_v = {v for e in polys[0] for v in e}
    other = next(pr for pr in picks if pr not in covered and not (set(pr) & used_v)
                 and mesh.edges[mesh.edge_index(*pr)].tolist() and
                 _same_direction(mesh, pr, polys[0][0]))
    polys += make.add_crease(net, [other], -0.5 * phi)
    doc.recompute()
    res["state"] = list(net.State)
    res["status"] = net.Status
    res["valid"] = net.Shape.isValid()
    res["polylines"] = [[list(e) for e in poly] for poly in polys]
    res["angles_deg"] = [phi, -0.5 * phi]
    res["measured_property"] = list(net.CreaseAnglesMeasured)
    res["crease_indices"] = list(net.CreaseEdgeIndices)
    res["edges"] = crease_report(net)
    res["boundary_vertices"] = [int(v) for v in mesh.boundary_vertices]
    res["signed"] = signed_crease_angles(net, mesh, polys)
    # a crease that stops inside the surface is refused, naming the vertex
    bad = make.make_net(tor, name="BadNet")
    try:
        make.add_crease(bad, [polys[0][0]], 10.0, extend=False)
        res["bad_refused"] = None
    except ValueError as exc:  # CreaseError, a CyclidicInputError: nothing stored
        res["bad_refused"] = str(exc)
    res["bad_stored"] = list(bad.CreaseEdges)
    # typed into the property editor instead: the recompute fails and Status names the vertex
    a, b = polys[0][0]
    bad.CreaseEdges, bad.CreaseAngles = [f"{a}-{b}"], [10.0]
    doc.recompute()
    res["bad_state"] = list(bad.State)
    res["bad_status"] = bad.Status
    doc.removeObject(bad.Name)
    # fairing from a poor frame lowers the energy
    fr = make.make_net(tor, name="FairNet", FrameMode="Angles", Theta=40.0, Lambda=20.0, Psi=10.0)
    doc.recompute()
    res["fair_state_before"] = list(fr.State)
    e0 = fr.FairnessEnergy
    out = make.fair_net(fr)
    res["fair"] = {"before": e0, "reported_before": out.energy_before, "after": out.energy_after,
                   "property_after": fr.FairnessEnergy, "valid": fr.Shape.isValid(), "state": list(fr.State)}
    # nets from files: JSON with frame and creases, OBJ
    core = primitives.torus(R, r, 6, 5, (0.0, math.radians(100.0)), (math.radians(-70.0), math.radians(80.0)))
    jpath = os.path.join(H.workdir(), "net_spec.json")
    opath = os.path.join(H.workdir(), "net_mesh.obj")
    from cyclidic_cad import natural_frame
    write_json(jpath, core, natural_frame(core), [Crease(polys[0], math.radians(phi))])
    write_obj(core, opath)
    fj = make.make_file_mesh(jpath, doc)
    nj = make.make_net(fj)
    fo = make.make_file_mesh(opath, doc)
    no = make.make_net(fo)
    doc.recompute()
    res["file_json"] = {"state": list(nj.State), "status": nj.Status, "valid": nj.Shape.isValid(),
                        "faces": len(nj.Shape.Faces), "crease_edges": list(nj.CreaseEdges),
                        "measured": list(nj.CreaseAnglesMeasured), "frame_mode": nj.FrameMode}
    res["file_obj"] = {"state": list(no.State), "valid": no.Shape.isValid(), "faces": len(no.Shape.Faces)}
    # Möbius inversion: the inverted net's FreeCAD surface maps back onto the torus
    c, k = np.array([4200.0, 900.0, 1500.0]), 9.0e6
    mob = make.make_mobius(tor, centre=c, power=k)
    nm = make.make_net(mob)
    doc.recompute()
    pts = np.concatenate([H.face_samples(f, 5) for f in nm.Shape.Faces])
    d = pts - c
    back = c + k * d / np.einsum("ij,ij->i", d, d)[:, None]
    res["mobius"] = {"state": list(nm.State), "status": nm.Status, "valid": nm.Shape.isValid(),
                     "faces": len(nm.Shape.Faces), "surfaces": H.surface_info(nm.Shape),
                     "max_distance_back": float(H.torus_distance(back, R, r).max()),
                     "mesh_circularity": mob.MaxCircularity, "scale": float(np.ptp(pts, axis=0).max())}
    return res


def signed_crease_angles(net_obj, mesh, polys):
    """Signed angle across each crease edge, the library's convention measured on FreeCAD's
    faces: positive when ``n_Y = R(t, phi) n_X`` with X the face that runs the edge lo -> hi and
    ``t`` the arc's tangent from lo to hi."""
    import Part
    sh = net_obj.Shape
    V = mesh.vertices
    tol = 1e-6 * mesh.scale
    # shape face -> mesh face, by corner vertices
    by_corners = {frozenset(int(x) for x in f): i for i, f in enumerate(mesh.faces)}
    out = {}
    for e in sh.Edges:
        k = H.edge_key(e, V, tol)
        if k is None:
            continue
        faces = sh.ancestorsOfType(e, Part.Face)
        if len(faces) != 2:
            continue
        mf = []
        for f in faces:
            corner_ids = []
            for v in f.Vertexes:
                d = np.linalg.norm(V - np.array([v.X, v.Y, v.Z]), axis=1)
                corner_ids.append(int(np.argmin(d)))
            mf.append(by_corners.get(frozenset(corner_ids)))
        e_idx = mesh.edge_index(*k)
        X = int(mesh.edge_faces[e_idx, 0])
        if X not in mf:
            continue
        fx, fy = (faces[0], faces[1]) if mf[0] == X else (faces[1], faces[0])
        chord = V[k[1]] - V[k[0]]
        vals = []
        t0, t1 = e.ParameterRange
        for t in np.linspace(t0, t1, 5):
            pnt = e.valueAt(float(t))
            tan = e.tangentAt(float(t))
            tv = np.array([tan.x, tan.y, tan.z])
            tv = tv * np.sign(np.dot(tv, chord)) / np.linalg.norm(tv)
            nx = fx.normalAt(*fx.Surface.parameter(pnt))
            ny = fy.normalAt(*fy.Surface.parameter(pnt))
            nxv, nyv = np.array([nx.x, nx.y, nx.z]), np.array([ny.x, ny.y, ny.z])
            vals.append(float(np.arctan2(np.dot(np.cross(nxv, nyv), tv), np.dot(nxv, nyv))))
        out["%d-%d" % k] = vals
    return out


def _same_direction(mesh, a, b):
    """Edges a and b run in the same grid direction (both u or both v): from_grid numbering."""
    g = mesh.grid
    nv = g.cols + (0 if g.closed_v else 1)
    du = lambda e: abs(e[0] // nv - e[1] // nv) > 0  # noqa: E731
    return du(a) == du(b)


H.run(main)
