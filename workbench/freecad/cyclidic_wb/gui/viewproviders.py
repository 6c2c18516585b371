"""View providers (GUI only).  Saved documents store ``<module>.<class>`` of each, so these
names are kept stable."""
from __future__ import annotations

import FreeCAD

from .. import icon

__all__ = ["ViewProviderMesh", "ViewProviderNet", "ViewProviderPanels", "ViewProviderBeams",
           "ViewProviderMembers"]

CREASE_COLOUR = (0.85, 0.1, 0.1, 0.0)
EDGE_COLOUR = (0.1, 0.1, 0.1, 0.0)


class _ViewProvider:
    ICON = "CyclidicWorkbench"
    COLOUR = None
    CHILDREN = ()

    def __init__(self, vobj):
        vobj.Proxy = self
        self.Object = vobj.Object
        if self.COLOUR is not None:
            vobj.ShapeColor = self.COLOUR

    def attach(self, vobj):
        self.Object = vobj.Object

    def getIcon(self):
        kind = getattr(getattr(self, "Object", None), "Kind", None)
        if kind and self.ICON == "Mesh":
            return icon(kind)
        return icon(self.ICON if self.ICON != "Mesh" else "MeshFile")

    def claimChildren(self):
        obj = getattr(self, "Object", None)
        out = []
        for name in self.CHILDREN:
            child = getattr(obj, name, None) if obj is not None else None
            if child is not None:
                out.append(child)
        return out

    def updateData(self, obj, prop):
        pass

    def onChanged(self, vobj, prop):
        pass

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None

    def dumps(self):
        return None

    def loads(self, state):
        return None


class ViewProviderMesh(_ViewProvider):
    ICON = "Mesh"
    COLOUR = (0.75, 0.75, 0.75, 0.0)
    CHILDREN = ("Base",)

    def getIcon(self):
        obj = getattr(self, "Object", None)
        t = getattr(getattr(obj, "Proxy", None), "Type", "")
        if t == "Cyclidic::MobiusMesh":
            return icon("Mobius")
        if t == "Cyclidic::FileMesh":
            return icon("MeshFile")
        kind = getattr(obj, "Kind", None)
        return icon(kind) if kind else icon("Net")


class ViewProviderNet(_ViewProvider):
    ICON = "Net"
    COLOUR = (0.5, 0.7, 0.9, 0.0)
    CHILDREN = ("Mesh",)

    def updateData(self, obj, prop):
        if prop in ("Shape", "CreaseEdgeIndices"):
            self._colour_creases(obj)

    def _colour_creases(self, obj):
        vobj = getattr(obj, "ViewObject", None)
        if vobj is None or obj.Shape.isNull():
            return
        n = len(obj.Shape.Edges)
        colours = [EDGE_COLOUR] * n
        for i in obj.CreaseEdgeIndices:
            if 0 < i <= n:
                colours[i - 1] = CREASE_COLOUR
        try:
            vobj.LineColorArray = colours
        except Exception:  # noqa: BLE001 - cosmetic only
            pass


class ViewProviderPanels(_ViewProvider):
    ICON = "Panels"
    COLOUR = (0.55, 0.8, 0.55, 0.0)


class ViewProviderBeams(_ViewProvider):
    ICON = "Beams"
    COLOUR = (0.8, 0.6, 0.35, 0.0)


class ViewProviderMembers(_ViewProvider):
    ICON = "Members"
    COLOUR = (0.6, 0.45, 0.3, 0.0)
