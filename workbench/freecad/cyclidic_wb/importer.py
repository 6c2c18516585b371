"""Read a cyclidic STEP file (the workbench's or ``cyclidic-cad build``'s) keeping its tree.

FreeCAD 0.20's STEP reader merges every part into one shape when its preference *Edit ->
Preferences -> Import-Export -> STEP -> "Enable STEP compound merge"* is on (the default), and
it can crash while merging files with many parts.  That preference is the boolean
``ReadShapeCompoundMode`` in ``User parameter:BaseApp/Preferences/Mod/Import/hSTEP`` (checked
by experiment on 0.20.2: the same key one level up has no effect).  :func:`import_step` passes
``merge=False`` (so the preference is neither read nor changed) and ``useLinkGroup=False``
(0.20's link groups crash headless on nested assemblies), and allows duplicate labels only for
the call, so each part keeps the file's name (the part ``surface`` in the group ``surface``).

Known limit of FreeCAD 0.20's reader with merge off: parts made only of edges (the ``creases``
group) are dropped; faces and solids (surface, panels, beams, members, caps) are kept.
"""
from __future__ import annotations

import os

import FreeCAD

__all__ = ["import_step", "MERGE_PARAM", "MERGE_KEY"]

MERGE_PARAM = "User parameter:BaseApp/Preferences/Mod/Import/hSTEP"
MERGE_KEY = "ReadShapeCompoundMode"


def import_step(path: str, doc=None):
    """Insert the STEP file ``path`` into ``doc`` (the active or a new document) as a tree of
    ``App::Part`` assemblies and named parts; returns the new top-level objects."""
    from cyclidic_cad.errors import CyclidicInputError
    if not os.path.isfile(path):
        raise CyclidicInputError(f"{path}: no such STEP file", parameter="path")
    doc = doc or FreeCAD.ActiveDocument or FreeCAD.newDocument("Imported")
    before = {o.Name for o in doc.Objects}
    prefs = FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Document")
    had = prefs.GetBool("DuplicateLabels", False)
    prefs.SetBool("DuplicateLabels", True)
    try:
        if FreeCAD.GuiUp:
            import ImportGui
            ImportGui.insert(path, doc.Name, merge=False, useLinkGroup=False)
        else:
            import Import
            Import.insert(path, doc.Name, merge=False, useLinkGroup=False)
    finally:
        prefs.SetBool("DuplicateLabels", had)
    new = [o for o in doc.Objects if o.Name not in before]
    return [o for o in new if not [p for p in o.InList if p in new]]
