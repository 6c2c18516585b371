"""Commands of the workbench (GUI only).

Commands that take parameters (crease, fair, net from face, thickness, FEM) open a task panel
(:mod:`freecad.cyclidic_wb.gui.panels`) that checks the values before anything is stored.  File
dialogs go through module-level functions (:func:`ask_open_file`, :func:`ask_save_file`), so a
macro or a test can replace them and run any command without a modal dialog.
"""
from __future__ import annotations

import FreeCAD
import FreeCADGui

from .. import icon, make

__all__ = ["COMMANDS", "PRIMITIVES", "register", "ask_open_file", "ask_save_file", "selected_objects",
           "selected_edges"]

PRIMITIVES = ["Torus", "Sphere", "Cylinder", "Cone", "Revolution", "Moulding", "Monge"]


# ---------------------------------------------------------------------- dialogs (replaceable)
def _main_window():
    return FreeCADGui.getMainWindow()


def ask_open_file(title: str, filters: str):
    from PySide import QtGui
    res = QtGui.QFileDialog.getOpenFileName(_main_window(), title, "", filters)
    return res[0] if isinstance(res, tuple) else res


def ask_save_file(title: str, filters: str):
    from PySide import QtGui
    res = QtGui.QFileDialog.getSaveFileName(_main_window(), title, "", filters)
    return res[0] if isinstance(res, tuple) else res


# ---------------------------------------------------------------------- selection
def _type(obj):
    return getattr(getattr(obj, "Proxy", None), "Type", "")


def selected_objects(types):
    """Selected objects whose proxy type is in ``types`` (the last created one if none is
    selected)."""
    sel = [o for o in FreeCADGui.Selection.getSelection() if _type(o) in types]
    if sel:
        return sel
    doc = FreeCAD.ActiveDocument
    if doc is None:
        return []
    cands = [o for o in doc.Objects if _type(o) in types]
    return cands[-1:]


def selected_edges():
    """``[(net_obj, [(a, b), ...])]``: picked shape edges of nets (or of the meshes they use)
    as mesh vertex pairs."""
    from .. import shapes
    from ..objects.base import mesh_of
    out = {}
    for sx in FreeCADGui.Selection.getSelectionEx():
        obj = sx.Object
        t = _type(obj)
        if t == "Cyclidic::Net":
            net = obj
        elif t.endswith("Mesh"):
            users = [o for o in obj.InList if _type(o) == "Cyclidic::Net"]
            if not users:
                continue
            net = users[0]
        else:
            continue
        edges = [s for s in sx.SubObjects if getattr(s, "ShapeType", "") == "Edge"]
        if not edges:
            continue
        mesh = mesh_of(obj)
        import Part
        pairs = shapes.edge_vertex_pairs(Part.makeCompound(edges), mesh.vertices, 1e-6 * max(mesh.scale, 1.0))
        out.setdefault(net.Name, (net, []))[1].extend(p for p in pairs if p is not None)
    return list(out.values())


# ---------------------------------------------------------------------- commands
class _Command:
    NAME = ""
    ICON = "CyclidicWorkbench"
    MENU = ""
    TIP = ""

    def GetResources(self):
        return {"Pixmap": icon(self.ICON), "MenuText": self.MENU, "ToolTip": self.TIP}

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        from cyclidic_cad import CyclidicInputError
        doc.openTransaction(self.MENU)
        try:
            self.run(doc)
        except CyclidicInputError as exc:  # the user's input: its reason, no traceback, nothing stored
            FreeCAD.Console.PrintError(f"{self.MENU}: refused: {exc}\n")
            doc.abortTransaction()
        except Exception as exc:  # noqa: BLE001 - report, keep the GUI alive
            FreeCAD.Console.PrintError(f"{self.MENU}: {exc}\n")
            doc.abortTransaction()
            raise
        else:
            doc.commitTransaction()
            doc.recompute()

    def run(self, doc):  # pragma: no cover - overridden
        raise NotImplementedError


def _primitive_command(kind):
    class Cmd(_Command):
        NAME = f"Cyclidic_{kind}"
        ICON = kind
        MENU = f"{kind} mesh"
        TIP = f"A circular quad mesh of a {kind.lower()} (parameters in the property view)"

        def run(self, doc):
            obj = make.make_primitive_mesh(kind, doc)
            FreeCADGui.Selection.clearSelection()
            FreeCADGui.Selection.addSelection(obj)
    Cmd.__name__ = f"Command{kind}"
    return Cmd


class CommandMeshFromFile(_Command):
    NAME, ICON, MENU = "Cyclidic_MeshFromFile", "MeshFile", "Mesh from file"
    TIP = "A circular quad mesh read from OBJ or JSON (the cyclidic_cad net format: frame and creases too)"

    def IsActive(self):
        return True

    def Activated(self):
        if FreeCAD.ActiveDocument is None:
            FreeCAD.newDocument()
        super().Activated()

    def run(self, doc):
        path = ask_open_file("Open a circular quad mesh", "Meshes (*.obj *.json);;All files (*)")
        if path:
            make.make_file_mesh(path, doc)


MESH_TYPES = {"Cyclidic::PrimitiveMesh", "Cyclidic::FileMesh", "Cyclidic::MobiusMesh", "Cyclidic::FaceMesh"}


class CommandMobius(_Command):
    NAME, ICON, MENU = "Cyclidic_Mobius", "Mobius", "Mobius inversion"
    TIP = "Invert the selected mesh in a sphere (Centre and Power in the property view)"

    def run(self, doc):
        for m in selected_objects(MESH_TYPES):
            make.make_mobius(m)


class CommandNet(_Command):
    NAME, ICON, MENU = "Cyclidic_Net", "Net", "Cyclidic net"
    TIP = "Exact Dupin-cyclide patches (rational B-spline faces) on the selected circular mesh"

    def run(self, doc):
        for m in selected_objects(MESH_TYPES):
            make.make_net(m)


class _PanelCommand(_Command):
    """A command whose parameters come from a task panel: :meth:`panel` makes it (or returns
    None after saying why, e.g. nothing selected); the panel's ``accept()`` stores."""

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        panel = self.panel(doc)
        if panel is not None:
            from .panels import show
            show(panel)

    def panel(self, doc):  # pragma: no cover - overridden
        raise NotImplementedError


def _selected_nets(menu):
    nets = [o for o in FreeCADGui.Selection.getSelection() if _type(o) == "Cyclidic::Net"] \
        or selected_objects({"Cyclidic::Net"})
    if not nets:
        FreeCAD.Console.PrintWarning(f"{menu}: select a cyclidic net first\n")
    return nets


class CommandNetFromFace(_PanelCommand):
    NAME, ICON, MENU = "Cyclidic_NetFromFace", "Net", "Cyclidic net from face"
    TIP = ("Select a face of any shape: it is remeshed along its curvature lines into a circular mesh "
           "(the target edge length in the task panel) and a cyclidic net fitted to it")

    def panel(self, doc):
        faces = [(sx.Object, name) for sx in FreeCADGui.Selection.getSelectionEx()
                 for name in sx.SubElementNames if name.startswith("Face")]
        if not faces:
            FreeCAD.Console.PrintWarning("Cyclidic net from face: select a face of a shape in the 3D view first\n")
            return None
        from .panels import NetFromFacePanel
        return NetFromFacePanel(doc, faces)


class CommandCrease(_PanelCommand):
    NAME, ICON, MENU = "Cyclidic_Crease", "Crease", "Crease through selected edges"
    TIP = ("Select edges of a net in the 3D view: each becomes a crease polyline (grown straight to the "
           "boundary) with the angle you enter in the task panel (degrees, positive = ridge)")

    def panel(self, doc):
        picked = selected_edges()
        if not picked:
            FreeCAD.Console.PrintWarning("Crease: select one or more edges of a cyclidic net first\n")
            return None
        from .panels import CreasePanel
        return CreasePanel(doc, picked)


class CommandFair(_PanelCommand):
    NAME, ICON, MENU = "Cyclidic_Fair", "Fair", "Fair the net"
    TIP = "Choose the frame that minimises the fairness energy (sum of curvature squared along the arcs)"

    def panel(self, doc):
        nets = _selected_nets(self.MENU)
        if not nets:
            return None
        from .panels import FairPanel
        return FairPanel(doc, nets)


class CommandThickness(_PanelCommand):
    NAME, ICON, MENU = "Cyclidic_Thickness", "Net", "Thickness"
    TIP = ("The exact thick solid of the selected net (offset cyclide patches, exact side cones, mitred creases); "
           "thickness and side in the task panel")

    def panel(self, doc):
        nets = _selected_nets(self.MENU)
        if not nets:
            return None
        from .panels import ThicknessPanel
        return ThicknessPanel(doc, nets)


def _fab_command(kind, maker, tip):
    class Cmd(_Command):
        NAME, ICON, MENU, TIP = f"Cyclidic_{kind}", kind, kind, tip

        def run(self, doc):
            for n in selected_objects({"Cyclidic::Net"}):
                maker(n)
    Cmd.__name__ = f"Command{kind}"
    return Cmd


class CommandExportStep(_Command):
    NAME, ICON, MENU = "Cyclidic_ExportStep", "ExportStep", "Export STEP"
    TIP = "Write the whole model (surface, creases, panels, beams, members groups) to a STEP file"

    def run(self, doc):
        path = ask_save_file("Export the cyclidic model", "STEP (*.step *.stp)")
        if not path:
            return
        if not path.lower().endswith((".step", ".stp")):
            path += ".step"
        from ..export import export_step
        counts = export_step(doc, path)
        FreeCAD.Console.PrintMessage(f"wrote {path}: {counts}\n")


class CommandImportStep(_Command):
    NAME, ICON, MENU = "Cyclidic_ImportStep", "ExportStep", "Import STEP (keep the tree)"
    TIP = ("Read a cyclidic STEP file with its groups and named parts (merge off, whatever the STEP "
           "'compound merge' preference says)")

    def IsActive(self):
        return True

    def Activated(self):
        if FreeCAD.ActiveDocument is None:
            FreeCAD.newDocument()
        super().Activated()

    def run(self, doc):
        path = ask_open_file("Import a cyclidic STEP file", "STEP (*.step *.stp);;All files (*)")
        if not path:
            return
        from ..importer import import_step
        tops = import_step(path, doc)
        FreeCAD.Console.PrintMessage(f"read {path}: {', '.join(o.Label for o in tops)}\n")


class CommandFemAnalysis(_PanelCommand):
    NAME, ICON, MENU = "Cyclidic_FemAnalysis", "Net", "FEM analysis of the net"
    TIP = ("FreeCAD FEM objects for the selected net's shell (shell thickness, supports, loads in the task panel; "
           "concrete, edit it in the FEM workbench), a Gmsh mesh and the CalculiX solver; mesh and run it there")

    def panel(self, doc):
        nets = [o for o in FreeCADGui.Selection.getSelection() if _type(o) == "Cyclidic::Net"]
        if not nets:
            FreeCAD.Console.PrintError(f"{self.MENU}: select a cyclidic net first\n")
            return None
        from .panels import FemPanel
        return FemPanel(doc, nets)


COMMANDS = ([_primitive_command(k) for k in PRIMITIVES]
            + [CommandMeshFromFile, CommandMobius, CommandNet, CommandNetFromFace, CommandCrease, CommandFair,
               CommandThickness,
               _fab_command("Panels", make.make_panels, "Planar panels along the curvature lines of the selected net"),
               _fab_command("Beams", make.make_beams, "Torsion-free planar beams on the panel edges"),
               _fab_command("Members", make.make_members, "Curved members along the net's arcs"),
               CommandExportStep, CommandImportStep, CommandFemAnalysis])
MESH_COMMANDS = [c.NAME for c in COMMANDS[:len(PRIMITIVES) + 1]]
NET_COMMANDS = ["Cyclidic_Mobius", "Cyclidic_Net", "Cyclidic_NetFromFace", "Cyclidic_Crease", "Cyclidic_Fair",
                "Cyclidic_Thickness"]
FAB_COMMANDS = ["Cyclidic_Panels", "Cyclidic_Beams", "Cyclidic_Members", "Cyclidic_ExportStep", "Cyclidic_ImportStep",
                "Cyclidic_FemAnalysis"]

_registered = False


def register():
    global _registered
    if _registered:
        return
    for cls in COMMANDS:
        FreeCADGui.addCommand(cls.NAME, cls())
    _registered = True
