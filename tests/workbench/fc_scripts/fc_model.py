"""A whole model: creased net, panels, beams, members; fabrication invariants on FreeCAD's
solids; save as .FCStd; STEP export read back."""
import math
import stat
import os

import numpy as np

import fc_harness as H


def planar_faces(shape):
    return all(type(f.Surface).__name__ == "Plane" for f in shape.Faces)


def core_match(solids, ps):
    """How far FreeCAD's planar solids are from the core's :class:`PlanarSolids` ``ps`` (the
    truth they are built from): per solid, every FreeCAD vertex against the core's corners,
    every FreeCAD face's plane (corners and outward normal, orientation included) against the
    plane ``n . x = d`` of the core face with the same corners, both relative to the solid's
    size, and the volume against the core's closed form.  Also whether every solid is valid and
    closed."""
    V = np.asarray(ps.vertices, dtype=float)
    P = np.asarray(ps.planes, dtype=float)
    vols = np.asarray(ps.volumes())
    loops = {frozenset(int(x) for x in lp): j for j, lp in enumerate(ps.faces)}
    out = {"count": [len(solids), len(V)], "vertex": 0.0, "plane": 0.0, "normal": 0.0, "volume": 0.0,
           "valid": True, "closed": True, "faces_matched": True}
    for i, s in enumerate(solids):
        size = float(np.linalg.norm(V[i].max(axis=0) - V[i].min(axis=0)))
        out["valid"] &= s.isValid()
        out["closed"] &= all(sh.isClosed() for sh in s.Shells) and len(s.Shells) == 1
        fv = np.array([[q.X, q.Y, q.Z] for q in s.Vertexes])
        d = np.linalg.norm(fv[:, None] - V[i][None], axis=2)
        out["vertex"] = max(out["vertex"], float(max(d.min(axis=1).max(), d.min(axis=0).max())) / size)
        n_core = P[i, :, :3] / np.linalg.norm(P[i, :, :3], axis=1, keepdims=True)
        d_core = P[i, :, 3] / np.linalg.norm(P[i, :, :3], axis=1)
        used = set()
        for f in s.Faces:
            u0, u1, v0, v1 = f.ParameterRange
            n = f.normalAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))       # outward, orientation included
            n = np.array([n.x, n.y, n.z])
            pts = np.array([[q.X, q.Y, q.Z] for q in f.Vertexes])
            # the core face with the same corners (two faces of a beam's top may share a plane)
            ids = frozenset(int(np.argmin(np.linalg.norm(V[i] - q, axis=1))) for q in pts)
            j = loops.get(ids, -1)
            if j < 0:
                out["faces_matched"] = False
                continue
            off = float(np.abs(pts @ n_core[j] - d_core[j]).max()) / size
            used.add(j)
            out["normal"] = max(out["normal"], float(np.linalg.norm(n - n_core[j])))
            out["plane"] = max(out["plane"], off)
        if not len(used) == len(s.Faces) == P.shape[1] == len(loops):
            out["faces_matched"] = False
            out.setdefault("unmatched", [i, len(used), len(s.Faces), P.shape[1]])
        out["volume"] = max(out["volume"], abs(s.Volume - vols[i]) / abs(vols[i]))
    return out


def main(p):
    import FreeCAD
    import Part
    from freecad.cyclidic_wb import export, make

    import time
    T = [time.time()]
    timing = {}

    def tick(name):
        T.append(time.time())
        timing[name] = round(T[-1] - T[-2], 3)

    doc = FreeCAD.newDocument("Model")
    R, r = 3000.0, 1000.0
    tor = make.make_primitive_mesh("Torus", doc, NU=4, NV=3, MajorRadius=R, MinorRadius=r,
                                   UStart=0.0, UEnd=80.0, VStart=-60.0, VEnd=60.0)
    net = make.make_net(tor)
    doc.recompute()
    mesh = net.Proxy.quad_mesh(net)
    # crease along the middle u-line through vertex (2, 1)-(2, 2) ... : the v-edge at u index 2
    nv = 4
    make.add_crease(net, [(2 * nv + 1, 2 * nv + 2)], 25.0)
    cu, cv = 1, 2
    pan = make.make_panels(net, CountU=cu, CountV=cv, Thickness=50.0)
    flat = make.make_panels(net, name="FlatPanels", CountU=cu, CountV=cv, Thickness=0.0)
    beams = make.make_beams(net, CountU=cu, CountV=cv, BeamHeight=200.0, BeamWidth=40.0)
    mem = make.make_members(net, CountU=cu, CountV=cv, BeamHeight=200.0, BeamWidth=80.0)
    flat.Thickness = 1.0
    doc.recompute()
    tick("build+recompute")
    res = {"objects": {}, "timing": timing}
    for o in (tor, net, pan, flat, beams, mem):
        res["objects"][o.Name] = {"state": list(o.State), "status": getattr(o, "Status", ""),
                                  "valid": o.Shape.isValid(), "solids": len(o.Shape.Solids),
                                  "faces": len(o.Shape.Faces)}
    res["net_faces"] = int(mesh.n_faces)
    res["net_edges"] = int(mesh.n_edges)
    res["grid"] = [mesh.grid.rows, mesh.grid.cols]
    res["counts"] = [cu, cv]
    res["crease_measured"] = list(net.CreaseAnglesMeasured)
    res["panels"] = {"all_planar": planar_faces(pan.Shape), "solid_count": pan.SolidCount,
                     "min_volume": min(s.Volume for s in pan.Shape.Solids),
                     "faces_per_solid": sorted({len(s.Faces) for s in pan.Shape.Solids}),
                     "flat_planar": planar_faces(flat.Shape), "flat_solids": len(flat.Shape.Solids),
                     "max_torsion": pan.MaxTorsion}
    # panel corners lie on the net's surface (the panels are cut along the exact patches; with
    # the crease the surface is a torus only on one side of it)
    # (one thin panel per patch: its four bottom corners are the panel itself, at offset 0)
    worst = 0.0
    for sol in flat.Shape.Solids[::cu * cv]:
        d = sorted(net.Shape.distToShape(v)[0] for v in sol.Vertexes)
        worst = max(worst, d[3])
    res["panels"]["corner_distance"] = worst
    res["beams"] = {"all_planar": planar_faces(beams.Shape), "solid_count": beams.SolidCount,
                    "min_volume": min(s.Volume for s in beams.Shape.Solids)}
    from freecad.cyclidic_wb.objects.fabrication import fabrication_model as _fm
    res["core_match"] = {"panels": core_match(pan.Shape.Solids, _fm(pan, **pan.Proxy.spec(pan)).panels),
                         "beams": core_match(beams.Shape.Solids, _fm(beams, **beams.Proxy.spec(beams)).beams)}
    tick("panel checks")
    # the fabrication layer's classification of every member face, to compare with FreeCAD's
    from freecad.cyclidic_wb.objects.fabrication import fabrication_model
    ms = fabrication_model(mem, **mem.Proxy.spec(mem)).members
    want = {}
    for srf in ms.surfaces:
        for d in srf:
            want[d["type"]] = want.get(d["type"], 0) + 1
    got = {}
    for f in mem.Shape.Faces:
        t = type(f.Surface).__name__
        got[t] = got.get(t, 0) + 1
    res["members_surface_counts"] = {"want": want, "got": got}
    res["members"] = {"types": sorted({type(f.Surface).__name__ for f in mem.Shape.Faces}),
                      "solid_count": mem.SolidCount, "min_volume": min(s.Volume for s in mem.Shape.Solids)}
    tick("member checks")
    # save
    fc = os.path.join(H.workdir(), "model.FCStd")
    doc.saveAs(fc)
    res["fcstd"] = fc
    res["saved"] = {o.Name: {"faces": len(o.Shape.Faces), "solids": len(o.Shape.Solids),
                             "type": o.Proxy.Type} for o in doc.Objects}
    res["crease_indices"] = list(net.CreaseEdgeIndices)
    # STEP
    step = os.path.join(H.workdir(), "model.step")
    tick("save")
    res["step_path"] = step
    res["export_counts"] = export.export_step(doc, step)
    tick("export")
    res["doc_objects_after_export"] = sorted(o.Name for o in doc.Objects)
    rd = FreeCAD.newDocument("Readback")
    import Import
    # FreeCAD 0.20.2's headless STEP reader crashes (SIGSEGV) on an assembly with two parts in a
    # group when it builds link groups; plain App::Part groups read fine.  (Private test profile.)
    FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Import").SetBool("UseLinkGroup", False)
    # the reader labels objects with the file's product names: allow the same name twice (the part
    # "surface" in the group "surface"); merge off, or FreeCAD 0.20 merges/crashes (docs/freecad.md)
    FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Document").SetBool("DuplicateLabels", True)
    st = os.stat(step)
    umask = os.umask(0)
    os.umask(umask)
    res["step_mode"] = [stat.S_IMODE(st.st_mode), 0o666 & ~umask]
    res["step_dir"] = sorted(os.listdir(os.path.dirname(step)))
    Import.insert(step, rd.Name, merge=False, useLinkGroup=False)
    tick("insert")
    parts = [o for o in rd.Objects if o.TypeId == "App::Part"]
    res["step_parts"] = sorted(o.Label for o in parts)

    def leaves(g, path=()):
        """(sub-assembly labels, leaf) for every shape object under assembly ``g``."""
        for c in g.Group:
            if c.TypeId == "App::Part":
                yield from leaves(c, path + (c.Label,))
            elif hasattr(c, "Shape") and not c.Shape.isNull():
                yield path, c

    groups = {}
    for g in parts:
        if g.Label in export.GROUPS and g.InList and g.InList[0].TypeId == "App::Part" and not g.InList[0].InList:
            found = list(leaves(g))
            shapes = [c for _, c in found]
            groups[g.Label] = {"children": [c.Label for c in shapes],
                               "by_object": {"/".join(pth): [c.Label for q, c in found if q == pth]
                                             for pth in sorted({q for q, _ in found})},
                               "solids": sum(len(c.Shape.Solids) for c in shapes),
                               "faces": sum(len(c.Shape.Faces) for c in shapes),
                               "edges": sum(len(c.Shape.Edges) for c in shapes)}
            if g.Label == "surface":
                sh = shapes[0].Shape
                groups[g.Label]["surfaces"] = H.surface_info(sh)
                # the read-back faces coincide with the net's own shell (a torus only on one
                # side of the crease)
                pts = np.concatenate([H.face_samples(f, 3) for f in sh.Faces])
                groups[g.Label]["max_distance"] = max(
                    net.Shape.distToShape(Part.Vertex(FreeCAD.Vector(*q)))[0] for q in pts)
                groups[g.Label]["valid"] = sh.isValid()
                groups[g.Label]["shells"] = len(sh.Shells)
            if g.Label == "creases":
                sh = shapes[0].Shape
                # the crease arcs lie on both sides' surfaces; the near side is the torus
                groups[g.Label]["on_torus"] = float(max(
                    H.torus_distance(np.array([[q.x, q.y, q.z] for q in e.discretize(9)]), R, r).max()
                    for e in sh.Edges))
    res["step_groups"] = groups
    # the workbench's importer: the same tree, the preferences it touches left as they were
    from freecad.cyclidic_wb.importer import MERGE_KEY, MERGE_PARAM, import_step
    docp = FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Document")
    docp.SetBool("DuplicateLabels", False)
    FreeCAD.ParamGet(MERGE_PARAM).SetBool(MERGE_KEY, True)
    ri = FreeCAD.newDocument("Imported")
    tops = import_step(step, ri)
    res["imported"] = {"tops": [o.Label for o in tops],
                       "panels": sorted(o.Label for o in ri.Objects if o.Label.startswith("panel_p")),
                       "surface": [o.Label for o in ri.Objects if o.TypeId == "Part::Feature" and o.Label == "surface"],
                       "prefs_after": [docp.GetBool("DuplicateLabels", True),
                                       FreeCAD.ParamGet(MERGE_PARAM).GetBool(MERGE_KEY, False)]}
    # FreeCAD 0.20's reader drops parts made only of edges (the creases) when merge is off: read
    # the creases with merge on (this file does not hit the merge crash of docs/freecad.md)
    rm = FreeCAD.newDocument("ReadbackMerged")
    Import.insert(step, rm.Name, merge=True, useLinkGroup=False)
    cg = [o for o in rm.Objects if o.TypeId == "App::Part" and o.Label == "creases"]
    if cg:
        shapes = [c for c in cg[0].Group if hasattr(c, "Shape") and not c.Shape.isNull()]
        sh = shapes[0].Shape
        groups["creases"] = {"children": [c.Label for c in shapes], "edges": sum(len(c.Shape.Edges) for c in shapes),
                             "on_torus": float(max(H.torus_distance(np.array([[q.x, q.y, q.z] for q in e.discretize(9)]),
                                                                    R, r).max() for e in sh.Edges))}
    tick("group checks")
    whole = Part.read(step)
    res["step_read"] = {"valid": whole.isValid(), "solids": len(whole.Solids), "faces": len(whole.Faces)}
    tick("read")
    return res


H.run(main)
