"""GUI smoke test, run as a FreeCAD start-up macro under Xvfb: activate the workbench, run
every command once, save a screenshot of the 3D view, write a JSON report, quit.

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
report = {"ran": [], "errors": [], "steps": []}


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
        commands.ask_angle = lambda *a: 12.0
        doc = FreeCAD.newDocument("Smoke")
        sel = FreeCADGui.Selection

        def cmd(name):
            FreeCADGui.runCommand(name, 0)
            FreeCADGui.updateGui()
            report["ran"].append(name)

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
        cmd("Cyclidic_Crease")
        doc.recompute()
        report["crease_measured"] = list(net.CreaseAnglesMeasured)
        colours = list(net.ViewObject.LineColorArray)
        report["red_edges"] = [i + 1 for i, c in enumerate(colours) if c[0] > 0.5 and c[1] < 0.3]
        report["crease_indices"] = list(net.CreaseEdgeIndices)
        sel.clearSelection(); sel.addSelection(net)
        cmd("Cyclidic_Fair")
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
        FreeCADGui.runCommand("Cyclidic_Crease", 0)
        FreeCADGui.updateGui()
        report["refused_kept"] = list(net.CreaseEdges) == before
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
