"""GUI smoke test, run as a FreeCAD start-up macro under Xvfb: activate the workbench, run
every command once (the task-panel commands filled with an invalid value first, then a valid
one), save a screenshot of the 3D view, write a JSON report, quit.

Environment: CYCLIDIC_TEST_OUT (report path), CYCLIDIC_TEST_DIR (scratch folder).
"""
import json
import os
import sys
import traceback

import FreeCAD
import FreeCADGui
from PySide import QtCore

OUT = os.environ["CYCLIDIC_TEST_OUT"]
WORK = os.environ["CYCLIDIC_TEST_DIR"]
report = {"ran": [], "errors": [], "steps": [], "panels": {}}


def finish():
    with open(OUT, "w") as f:
        json.dump(report, f)
    sys.__stderr__.flush()
    os._exit(0)


def run():
    try:
        FreeCADGui.activateWorkbench("CyclidicWorkbench")
        report["workbench"] = FreeCADGui.activeWorkbench().name()
        from freecad.cyclidic_wb.gui import commands
        from cyclidic_cad import primitives, Crease
        from cyclidic_cad.mesh_io import write_json
        # dialogs replaced by answers
        mesh_file = os.path.join(WORK, "patch.json")
        write_json(mesh_file, primitives.torus(3000.0, 1000.0, 6, 4, (0.0, 1.2), (-0.8, 0.8)))
        step_file = os.path.join(WORK, "gui_model.step")
        commands.ask_open_file = lambda *a: mesh_file
        commands.ask_save_file = lambda *a: step_file
        from freecad.cyclidic_wb.gui import panels
        doc = FreeCAD.newDocument("Smoke")
        sel = FreeCADGui.Selection

        def cmd(name):
            FreeCADGui.runCommand(name, 0)
            FreeCADGui.updateGui()
            report["ran"].append(name)

        def panel_cmd(name, bad=None, good=None, key=None, probe=None):
            """Run a task-panel command: the panel opens in the task view; ``bad`` values are
            refused (accept() is False, the panel stays open with the reason), ``good`` ones are
            stored (accept() is True, the panel closes); without ``good`` the panel is cancelled."""
            panels.last = None
            report["steps"].append([name, FreeCAD.ActiveDocument.Name,
                                    [(x.Object.Name, list(x.SubElementNames)) for x in sel.getSelectionEx()]])
            FreeCADGui.runCommand(name, 0)
            FreeCADGui.updateGui()
            p = panels.last
            rec = {"opened": p is not None and bool(FreeCADGui.Control.activeDialog()),
                   "title": p.form.windowTitle() if p is not None else None}
            if p is not None and bad is not None:
                p.set_values(**bad)
                rec["bad_accept"] = p.accept()
                FreeCADGui.updateGui()
                rec["open_after_bad"] = bool(FreeCADGui.Control.activeDialog())
                rec["message"] = p.message.text()
                rec["after_bad"] = probe() if probe else None
            if p is not None and good is not None:
                p.set_values(**good)
                rec["good_accept"] = p.accept()
                FreeCADGui.updateGui()
                rec["open_after_good"] = bool(FreeCADGui.Control.activeDialog())
                rec["error_after_good"] = p.error      # the form is deleted once the panel closes
            elif p is not None:
                rec["reject"] = p.reject()
                FreeCADGui.updateGui()
                rec["open_after_reject"] = bool(FreeCADGui.Control.activeDialog())
            report["panels"][key or name] = rec
            report["ran"].append(name)
            return p

        for kind in commands.PRIMITIVES:
            cmd("Cyclidic_" + kind)
        cmd("Cyclidic_MeshFromFile")
        # a partial torus for the net, the creases and fabrication
        tor = doc.getObject("TorusMesh")
        tor.NU, tor.NV, tor.UEnd, tor.VStart, tor.VEnd = 4, 3, 90.0, -60.0, 60.0
        doc.recompute()
        sel.clearSelection(); sel.addSelection(tor)
        cmd("Cyclidic_Mobius")
        sel.clearSelection(); sel.addSelection(tor)
        cmd("Cyclidic_Net")
        net = [o for o in doc.Objects if o.Name.startswith("CyclidicNet")][0]
        # pick an interior edge of the net in the 3D view's selection
        from freecad.cyclidic_wb.shapes import edge_vertex_pairs
        mesh = net.Proxy.quad_mesh(net)
        pairs = edge_vertex_pairs(net.Shape, mesh.vertices, 1e-6 * mesh.scale)
        interior = {tuple(mesh.edges[e]) for e in mesh.interior_edges}
        nv = tor.NV + 1  # vertices per grid row: a v-edge joins two vertices of one row
        k = next(i for i, p in enumerate(pairs) if p in interior and p[0] // nv == p[1] // nv)
        sel.clearSelection(); sel.addSelection(net, "Edge%d" % (k + 1))
        panel_cmd("Cyclidic_Crease", bad={"angle": 0.0}, good={"angle": 12.0}, probe=lambda: list(net.CreaseEdges))
        doc.recompute()
        report["crease_measured"] = list(net.CreaseAnglesMeasured)
        colours = list(net.ViewObject.LineColorArray)
        report["red_edges"] = [i + 1 for i, c in enumerate(colours) if c[0] > 0.5 and c[1] < 0.3]
        report["crease_indices"] = list(net.CreaseEdgeIndices)
        sel.clearSelection(); sel.addSelection(net)
        panel_cmd("Cyclidic_Fair", good={"include_tangent": True})
        report["fair_mode"] = net.FrameMode
        sel.clearSelection(); sel.addSelection(net)
        panel_cmd("Cyclidic_Thickness", bad={"thickness": 5000.0, "side": "centre"},
                  good={"thickness": 50.0, "side": "positive"},
                  probe=lambda: [float(net.Thickness.Value), net.ThicknessSide])
        report["thick"] = {"type": net.Shape.ShapeType, "valid": net.Shape.isValid(), "t": float(net.Thickness.Value)}
        sel.clearSelection(); sel.addSelection(net)
        panel_cmd("Cyclidic_Thickness", good={"thickness": 0.0}, key="thickness_off")
        for name in ("Cyclidic_Panels", "Cyclidic_Beams", "Cyclidic_Members"):
            sel.clearSelection(); sel.addSelection(net)
            cmd(name)
        cmd("Cyclidic_ExportStep")
        report["step_size"] = os.path.getsize(step_file) if os.path.exists(step_file) else 0
        # a crease through a boundary edge is refused: nothing stored, no traceback
        before = list(net.CreaseEdges)
        bpairs = {tuple(mesh.edges[e]) for e in mesh.boundary_edges}
        kb = next(i for i, p in enumerate(edge_vertex_pairs(net.Shape, mesh.vertices, 1e-6 * mesh.scale))
                  if p in bpairs)
        sel.clearSelection(); sel.addSelection(net, "Edge%d" % (kb + 1))
        p = panel_cmd("Cyclidic_Crease", bad={"angle": 12.0}, key="crease_boundary")
        report["refused_kept"] = list(net.CreaseEdges) == before
        # a face of a Part shape: the net-from-face panel (a negative target refused)
        tor_face = doc.addObject("Part::Torus", "PartTorus")
        tor_face.Radius1, tor_face.Radius2 = 3000.0, 1000.0
        tor_face.Angle1, tor_face.Angle2, tor_face.Angle3 = -40.0, 40.0, 50.0
        doc.recompute()
        sel.clearSelection(); sel.addSelection(tor_face, "Face1")
        p = panel_cmd("Cyclidic_NetFromFace", bad={"target": -5.0}, good={"target": 400.0})
        report["face_nets"] = [{"valid": n.Shape.isValid(), "faces": len(n.Shape.Faces), "state": list(n.State)}
                               for n in getattr(p, "nets", [])]
        for o in [n for n in getattr(p, "nets", [])] + [n.Mesh for n in getattr(p, "nets", [])] + [tor_face]:
            doc.removeObject(o.Name)
        doc.recompute()
        # the FEM panel, in its own document (FEM objects have FEM's own view providers)
        fdoc = FreeCAD.newDocument("FemSmoke")
        from freecad.cyclidic_wb import make as mk
        fnet = mk.make_net(mk.make_primitive_mesh("Torus", fdoc, NU=4, NV=3, UEnd=90.0, VStart=-60.0, VEnd=60.0))
        fdoc.recompute()
        sel.clearSelection(); sel.addSelection(fnet)
        panel_cmd("Cyclidic_FemAnalysis", bad={"thickness": 0.0}, good={"thickness": 60.0})
        report["fem_objects"] = sorted(o.TypeId for o in fdoc.Objects if o.TypeId.startswith("Fem::"))
        FreeCAD.closeDocument(fdoc.Name)
        FreeCAD.setActiveDocument(doc.Name)
        # the import command reads the file back into another document with its tree
        imp = FreeCAD.newDocument("ImportSmoke")
        commands.ask_open_file = lambda *a: step_file
        cmd("Cyclidic_ImportStep")
        report["imported_panels"] = len([o for o in imp.Objects if o.Label.startswith("panel_p")])
        FreeCAD.closeDocument(imp.Name)
        FreeCAD.setActiveDocument(doc.Name)
        commands.ask_open_file = lambda *a: mesh_file
        doc.recompute()
        report["invalid"] = [o.Name for o in doc.Objects if "Invalid" in o.State]
        # show only the net and panels for the picture
        for o in doc.Objects:
            if hasattr(o, "ViewObject") and o.ViewObject is not None:
                o.ViewObject.Visibility = o.Name.startswith(("CyclidicNet", "Panels"))
        view = FreeCADGui.ActiveDocument.ActiveView
        view.viewIsometric()
        view.fitAll()
        FreeCADGui.updateGui()
        shot = os.path.join(WORK, "screenshot.png")
        view.saveImage(shot, 800, 600, "White")
        report["screenshot"] = shot
        report["objects"] = [o.Name for o in doc.Objects]
        # save, close and reopen in the GUI: view providers come back from their module paths
        fc = os.path.join(WORK, "gui_model.FCStd")
        doc.saveAs(fc)
        FreeCAD.closeDocument(doc.Name)
        doc = FreeCAD.openDocument(fc)
        FreeCADGui.updateGui()
        report["reopened_vp"] = {o.Name: type(o.ViewObject.Proxy).__module__ + "." + type(o.ViewObject.Proxy).__name__
                                 for o in doc.Objects if getattr(o.ViewObject, "Proxy", None) is not None}
        for o in doc.Objects:
            o.touch()
        doc.recompute()
        report["reopened_invalid"] = [o.Name for o in doc.Objects if "Invalid" in o.State]
    except Exception:  # noqa: BLE001 - reported to the test
        report["errors"].append(traceback.format_exc())
    finish()


QtCore.QTimer.singleShot(500, run)
