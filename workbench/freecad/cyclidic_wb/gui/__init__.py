"""GUI side of the workbench (view providers and commands).  Imported only when
``FreeCAD.GuiUp``; the module path ``freecad.cyclidic_wb.gui.viewproviders`` is referred to by
saved documents and kept stable."""
