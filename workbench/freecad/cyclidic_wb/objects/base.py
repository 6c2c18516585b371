"""Common proxy machinery."""
from __future__ import annotations

import FreeCAD

__all__ = ["Proxy", "add_property", "set_readonly", "set_hidden", "mesh_of", "net_of"]


def add_property(obj, kind: str, name: str, group: str, doc: str, value=None, mode=None):
    """Add ``name`` to ``obj`` unless it exists (so ``onDocumentRestored`` can add properties
    that an older document lacks); set ``value`` when given."""
    if name not in obj.PropertiesList:
        obj.addProperty(kind, name, group, doc)
        if value is not None:
            setattr(obj, name, value)
    if mode is not None:
        obj.setEditorMode(name, mode)
    return obj


def set_readonly(obj, *names):
    for n in names:
        obj.setEditorMode(n, 1)


def set_hidden(obj, names, hidden=True):
    for n in names:
        if n in obj.PropertiesList:
            obj.setEditorMode(n, 2 if hidden else 0)


class Proxy:
    """Base of every proxy: keeps no state of its own in the saved file (everything is in
    properties), so ``__getstate__`` returns only the type name."""

    TYPE = "Cyclidic::Base"

    def __init__(self, obj):
        obj.Proxy = self
        self.Type = self.TYPE
        self.setup(obj)

    # FreeCAD 0.20 pickles proxies with __getstate__/__setstate__, 0.21+ with dumps/loads
    def __getstate__(self):
        return {"Type": self.TYPE}

    def __setstate__(self, state):
        self.Type = self.TYPE
        return None

    def dumps(self):
        return self.__getstate__()

    def loads(self, state):
        return self.__setstate__(state)

    def setup(self, obj):  # pragma: no cover - overridden
        pass

    def onDocumentRestored(self, obj):
        self.Type = self.TYPE
        self.setup(obj)

    def report_error(self, obj, exc):
        """Show a core input error on the object (Status property and the report view) and
        leave the shape empty rather than failing silently."""
        msg = f"{obj.Label}: {exc}"
        if "Status" in obj.PropertiesList:
            obj.Status = msg[:500]
        FreeCAD.Console.PrintError(msg + "\n")


def mesh_of(obj):
    """The :class:`cyclidic_cad.QuadMesh` of a mesh-like object (any proxy with ``quad_mesh``)."""
    if obj is None:
        raise ValueError("no mesh object linked")
    proxy = getattr(obj, "Proxy", None)
    if proxy is None or not hasattr(proxy, "quad_mesh"):
        raise ValueError(f"{obj.Label} is not a cyclidic mesh or net")
    return proxy.quad_mesh(obj)


def net_of(obj):
    """The :class:`cyclidic_cad.CyclidicNet` of a net object."""
    proxy = getattr(obj, "Proxy", None)
    if proxy is None or not hasattr(proxy, "cyclidic_net"):
        raise ValueError(f"{obj.Label} is not a cyclidic net")
    return proxy.cyclidic_net(obj)
