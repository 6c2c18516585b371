"""Task panels of the commands that take parameters (GUI only).

Each panel follows FreeCAD's task-panel protocol (as Draft's and Part's do): a ``form`` widget
(built here in code), ``accept()`` / ``reject()`` and ``getStandardButtons()``; a command opens
it with :func:`show` (``FreeCADGui.Control.showDialog``).  ``accept()`` reads the widgets
(:meth:`TaskPanel.values`) and hands them to the panel's ``apply_*`` function of
:mod:`freecad.cyclidic_wb.params` inside a document transaction.  A value the command cannot
take is refused before anything is stored: the transaction is aborted, the reason is shown in
red in the panel and in the report view (no traceback), and the panel stays open to correct it
(``accept()`` returns False).  On success the transaction is committed, the document
recomputed, the message printed and the panel closed.

A macro can fill a panel without clicking: ``panel = show(CreasePanel(doc, picked));
panel.set_values(angle=20); panel.accept()``; :data:`last` is the panel opened last.
"""
from __future__ import annotations

import traceback

import FreeCAD
import FreeCADGui
from PySide import QtGui

from .. import icon, params

__all__ = ["TaskPanel", "CreasePanel", "FairPanel", "NetFromFacePanel", "ThicknessPanel", "FemPanel", "show", "last"]

#: the panel :func:`show` opened last (for macros and tests)
last = None


def show(panel):
    """Open ``panel`` in the task view (one task dialog at a time, as FreeCAD requires)."""
    global last
    if FreeCADGui.Control.activeDialog():
        FreeCAD.Console.PrintWarning(f"{panel.TITLE}: close the open task panel first\n")
        return None
    FreeCADGui.Control.showDialog(panel)
    last = panel
    return panel


class TaskPanel:
    """Base of the panels: a form of labelled fields and a message line."""

    TITLE = ""
    ICON = "CyclidicWorkbench"
    HELP = ""

    def __init__(self, doc):
        self.doc = doc
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(self.TITLE)
        self.form.setWindowIcon(QtGui.QIcon(icon(self.ICON)))
        self.layout = QtGui.QFormLayout(self.form)
        self.fields = {}
        if self.HELP:
            self._label(self.HELP)
        self.build()
        self.message = self._label("")
        self.message.setStyleSheet("color: #c00000")
        self.error = ""

    # ------------------------------------------------------------------ fields
    def _label(self, text):
        lab = QtGui.QLabel(text)
        lab.setWordWrap(True)
        self.layout.addRow(lab)
        return lab

    def number(self, name, label, value, low=-1e12, high=1e12, decimals=3, suffix=""):
        """A number field (a spin box with a wide range: the limits that matter are checked in
        :mod:`~freecad.cyclidic_wb.params`, with the reason)."""
        w = QtGui.QDoubleSpinBox()
        w.setDecimals(decimals)
        w.setRange(low, high)
        w.setValue(float(value))
        if suffix:
            w.setSuffix(" " + suffix)
        w.setObjectName(name)
        self.layout.addRow(label, w)
        self.fields[name] = w
        return w

    def check(self, name, label, value):
        w = QtGui.QCheckBox(label)
        w.setChecked(bool(value))
        w.setObjectName(name)
        self.layout.addRow(w)
        self.fields[name] = w
        return w

    def choice(self, name, label, items, value):
        w = QtGui.QComboBox()
        w.addItems(list(items))
        w.setCurrentIndex(list(items).index(value) if value in items else 0)
        w.setObjectName(name)
        self.layout.addRow(label, w)
        self.fields[name] = w
        return w

    def values(self) -> dict:
        """The fields' current values (float, bool or str)."""
        out = {}
        for name, w in self.fields.items():
            if isinstance(w, QtGui.QDoubleSpinBox):
                out[name] = float(w.value())
            elif isinstance(w, QtGui.QCheckBox):
                out[name] = bool(w.isChecked())
            else:
                out[name] = str(w.currentText())
        return out

    def set_values(self, **values):
        """Fill fields by name (what a user types; nothing is checked or stored here)."""
        for name, v in values.items():
            w = self.fields[name]
            if isinstance(w, QtGui.QDoubleSpinBox):
                w.setValue(float(v))
            elif isinstance(w, QtGui.QCheckBox):
                w.setChecked(bool(v))
            else:
                i = w.findText(str(v))
                if i < 0:          # an editable value the list does not have: params refuses it
                    w.addItem(str(v))
                    i = w.findText(str(v))
                w.setCurrentIndex(i)
        return self

    # ------------------------------------------------------------------ protocol
    def build(self):  # pragma: no cover - overridden
        pass

    def apply(self, **values) -> str:  # pragma: no cover - overridden
        raise NotImplementedError

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def show_error(self, text: str):
        self.error = text
        self.message.setText(text)
        FreeCAD.Console.PrintError(f"{self.TITLE}: refused: {text}\n")

    def accept(self):
        from cyclidic_cad import CyclidicInputError
        doc = self.doc
        doc.openTransaction(self.TITLE)
        try:
            msg = self.apply(**self.values())
        except CyclidicInputError as exc:     # the user's values: the reason, nothing stored, panel open
            doc.abortTransaction()
            self.show_error(str(exc))
            return False
        except Exception as exc:  # noqa: BLE001 - a bug: full report, nothing stored, panel open
            doc.abortTransaction()
            self.error = f"internal error: {exc}"
            self.message.setText(self.error + " (details in the report view)")
            FreeCAD.Console.PrintError(f"{self.TITLE}: {traceback.format_exc()}\n")
            return False
        doc.commitTransaction()
        doc.recompute()
        self.error = ""
        if msg:
            FreeCAD.Console.PrintMessage(msg + "\n")
        FreeCADGui.Control.closeDialog()
        return True

    def reject(self):
        FreeCADGui.Control.closeDialog()
        return True


def _names(objs) -> str:
    return ", ".join(o.Label for o in objs)


class CreasePanel(TaskPanel):
    TITLE, ICON = "Crease through selected edges", "Crease"

    def __init__(self, doc, picked):
        self.picked = picked
        n = sum(len(p) for _, p in picked)
        self.HELP = (f"{n} picked edge(s) on {_names(net for net, _ in picked)}: each becomes a crease polyline. "
                     "The angle is the turn of the surface across it (degrees, positive = ridge).")
        super().__init__(doc)

    def build(self):
        self.number("angle", "Crease angle", 15.0, -720.0, 720.0, 4, "°")
        self.check("extend", "Grow each edge straight to the boundary", True)

    def apply(self, angle, extend):
        return params.apply_crease(self.picked, angle, extend)


class FairPanel(TaskPanel):
    TITLE, ICON = "Fair the net", "Fair"

    def __init__(self, doc, nets):
        self.nets = nets
        self.HELP = (f"Replace the frame of {_names(nets)} by the one of least fairness energy (the sum over the "
                     "arcs of the integral of curvature squared).")
        super().__init__(doc)

    def build(self):
        self.check("include_tangent", "Fair also the tangent's rotation (3 angles instead of 2)",
                   all(bool(getattr(n, "FairTangent", True)) for n in self.nets))

    def apply(self, include_tangent):
        return params.apply_fair(self.nets, include_tangent)


class NetFromFacePanel(TaskPanel):
    TITLE, ICON = "Cyclidic net from face", "Net"

    def __init__(self, doc, faces):
        self.faces = faces
        self.HELP = (f"Remesh {', '.join(f'{o.Label}.{n}' for o, n in faces)} along its curvature lines into a "
                     "circular mesh and fit a cyclidic net to it.")
        super().__init__(doc)

    def build(self):
        self.number("target", "Target edge length (0: 1/20 of the face)", 0.0, -1e9, 1e9, 3, "mm")

    def apply(self, target):
        msg, self.nets = params.apply_net_from_face(self.faces, target)
        return msg


class ThicknessPanel(TaskPanel):
    TITLE, ICON = "Thickness", "Net"

    def __init__(self, doc, nets):
        self.nets = nets
        self.HELP = (f"The exact thick solid of {_names(nets)}: offset cyclide patches, exact side cones, mitred "
                     "creases (0: the surface).")
        super().__init__(doc)

    def build(self):
        from ..thicken import SIDES
        n = self.nets[0]
        t = float(n.Thickness.Value) if "Thickness" in n.PropertiesList else 0.0
        self.number("thickness", "Thickness", t or 100.0, -1e9, 1e9, 3, "mm")
        self.choice("side", "Side", SIDES, str(getattr(n, "ThicknessSide", "positive")))

    def apply(self, thickness, side):
        return params.apply_thickness(self.nets, thickness, side)


class FemPanel(TaskPanel):
    TITLE, ICON = "FEM analysis of the net", "Net"

    def __init__(self, doc, nets):
        self.nets = nets
        self.HELP = (f"FreeCAD FEM objects for the shell of {_names(nets)}: concrete C30/37 (edit it in the FEM "
                     "workbench), a Gmsh mesh and the CalculiX solver; mesh and run it there.")
        super().__init__(doc)

    def build(self):
        g = getattr(self.nets[0].Proxy.quad_mesh(self.nets[0]), "grid", None)
        default = "u sides" if g is not None and not g.closed_u else "none"
        self.number("thickness", "Shell thickness", 80.0, -1e9, 1e9, 3, "mm")
        self.number("element_size", "Element size (0: 1/10 of the net)", 0.0, -1e9, 1e9, 3, "mm")
        self.choice("supports", "Pinned", list(params.FEM_SUPPORTS), default)
        self.check("gravity", "Self-weight", True)
        self.number("pressure", "Pressure along the normals", 0.0, -1e12, 1e12, 1, "Pa")

    def apply(self, thickness, element_size, supports, gravity, pressure):
        msg, self.fems = params.apply_fem(self.nets, thickness, element_size, supports, gravity, pressure)
        return msg
