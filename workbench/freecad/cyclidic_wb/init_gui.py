"""The Cyclidic CAD workbench (loaded by FreeCAD's GUI start-up as ``freecad.cyclidic_wb.init_gui``)."""
import FreeCADGui as Gui

from . import icon


class CyclidicWorkbench(Gui.Workbench):
    MenuText = "Cyclidic CAD"
    ToolTip = "Circular meshes, cyclidic nets with creases, panels, beams and members"
    Icon = icon("CyclidicWorkbench")

    def Initialize(self):
        from .gui import commands
        commands.register()
        self.appendToolbar("Cyclidic meshes", commands.MESH_COMMANDS)
        self.appendToolbar("Cyclidic nets", commands.NET_COMMANDS)
        self.appendToolbar("Cyclidic fabrication", commands.FAB_COMMANDS)
        self.appendMenu("&Cyclidic", commands.MESH_COMMANDS + ["Separator"] + commands.NET_COMMANDS
                        + ["Separator"] + commands.FAB_COMMANDS)

    def Activated(self):
        pass

    def Deactivated(self):
        pass

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(CyclidicWorkbench())
