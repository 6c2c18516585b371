"""FreeCAD workbench for cyclidic_cad: parametric circular meshes, generalized cyclidic nets with
creases, and their fabrication parts, as FreeCAD objects.

Layout (module paths of the proxies are public API: saved documents refer to them):

* :mod:`freecad.cyclidic_wb.objects` — the FeaturePython proxies (App side, work in freecadcmd);
* :mod:`freecad.cyclidic_wb.make` — functions that create the objects (scripting API);
* :mod:`freecad.cyclidic_wb.shapes` — core objects -> ``Part`` shapes;
* :mod:`freecad.cyclidic_wb.export` — STEP export of the model with its groups;
* :mod:`freecad.cyclidic_wb.gui` — view providers and commands, imported only when
  ``FreeCAD.GuiUp``;
* :mod:`freecad.cyclidic_wb.init_gui` — the workbench (loaded by FreeCAD's GUI start-up).

This module is imported by FreeCAD at every start-up: it stays cheap (no numpy here).
"""
import os

__version__ = "0.1.0"

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
ICON_DIR = os.path.join(PACKAGE_DIR, "resources", "icons")


def icon(name: str) -> str:
    """Absolute path of ``resources/icons/<name>.svg``."""
    return os.path.join(ICON_DIR, name + ".svg")
