"""Named groups of shapes and their files: STEP (XCAF), BREP, STL and GLB.

A :class:`Model` is a root name and an ordered list of :class:`Group` objects — a name
(``surface``, ``creases``, ``panels``, ``beams``, ``members``, ``nodes`` ...), shapes, one name per
shape, a colour and a layer.  The surface layer (:meth:`NetShape.groups`) and the fabrication layer
add their own groups to the same model::

    model = Model("pavilion", shell.groups())
    model.add("panels", panel_solids, color=(0.6, 0.7, 0.9))
    export_step("pavilion.step", model, unit="m")

STEP product tree: ``model.name`` -> one assembly per group -> one part per shape, each named,
coloured and on the group's layer.  Every file is written to a temporary file in the target
directory and renamed into place; OCCT's global ``Interface_Static`` settings are restored after
each STEP export.
"""
from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field

from OCP.BRep import BRep_Builder
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.Interface import Interface_Static
from OCP.Message import Message, Message_Fail, Message_ProgressRange
from OCP.Quantity import Quantity_Color, Quantity_TOC_sRGB
from OCP.RWGltf import RWGltf_CafWriter
from OCP.RWMesh import RWMesh_CoordinateSystem_glTF, RWMesh_CoordinateSystem_Zup
from OCP.StlAPI import StlAPI_Writer
from OCP.STEPControl import STEPControl_Controller
from OCP.TCollection import TCollection_AsciiString, TCollection_ExtendedString
from OCP.TColStd import TColStd_IndexedDataMapOfStringString
from OCP.TDataStd import TDataStd_Name
from OCP.TDocStd import TDocStd_Document
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_ColorCurv, XCAFDoc_ColorGen, XCAFDoc_ColorSurf, XCAFDoc_DocumentTool

from ..atomic import atomic_path as _core_atomic_path, writer_error

__all__ = [
    "Group", "Model", "as_model", "make_document", "export_brep", "export_stl", "export_glb", "atomic_path",
    "UNITS", "saved_static", "quiet_messages",
]

#: length units accepted by the exporters: name -> (OCCT unit name, metres per unit)
UNITS = {"m": ("M", 1.0), "mm": ("MM", 0.001)}


@dataclass
class Group:
    """A named group of shapes exported together.

    ``shapes``: ``TopoDS_Shape`` objects (or anything with a ``.wrapped`` shape, e.g. cadquery and
    build123d objects); ``names``: one per shape (default ``"<name> <i>"``); ``color``: RGB in
    ``[0, 1]``; ``layer``: STEP layer name (default: the group's name).

    ``description``: the kernel-neutral description of the group's solids, a
    :class:`~cyclidic_cad.fabrication.solids.PlanarSolids` (panels, beams), a
    :class:`~cyclidic_cad.fabrication.solids.MemberSet` or a
    :class:`~cyclidic_cad.fabrication.solids.NodeSet`.  :func:`export_step` then writes the
    group's solids from it (:mod:`cyclidic_cad.exchange.step_records`,
    :mod:`cyclidic_cad.exchange.step_members`) instead of translating OCCT shapes, and ``shapes``
    may be None: :meth:`solids` builds them (once, with :mod:`cyclidic_cad.occ.solids`) for the
    exporters that need OCCT shapes.
    """

    name: str
    shapes: list | None
    color: tuple | None = None
    layer: str | None = None
    names: list | None = None
    description: object = None

    def __post_init__(self):
        if self.shapes is None:
            if self.description is None:
                raise ValueError(f"group {self.name!r}: shapes or a description are needed")
            if self.names is None:
                self.names = list(self.description.names)
        else:
            if isinstance(self.shapes, TopoDS_Shape) or hasattr(self.shapes, "wrapped"):
                self.shapes = [self.shapes]
            self.shapes = [_unwrap(s) for s in self.shapes]
        count = len(self.description) if self.shapes is None else len(self.shapes)
        if self.names is None:
            self.names = [self.name if count == 1 else f"{self.name} {i}" for i in range(count)]
        self.names = [str(n) for n in self.names]
        if len(self.names) != count:
            raise ValueError(f"group {self.name!r}: {len(self.names)} names for {count} shapes")
        if self.description is not None and len(self.description) != count:
            raise ValueError(f"group {self.name!r}: a description of {len(self.description)} solids "
                             f"for {count} shapes")
        if self.color is not None:
            c = tuple(float(x) for x in self.color)
            if len(c) != 3 or not all(0.0 <= x <= 1.0 for x in c):
                raise ValueError(f"group {self.name!r}: color must be three numbers in [0, 1], got {self.color}")
            self.color = c
        if self.layer is None:
            self.layer = self.name

    def __len__(self) -> int:
        return len(self.names)

    def solids(self) -> list:
        """The group's OCCT shapes (built from :attr:`description` on first use if none were given)."""
        if self.shapes is None:
            from ..fabrication.solids import MemberSet, NodeSet
            from .solids import member_solids, node_solids, planar_solids
            build = (member_solids if isinstance(self.description, MemberSet) else
                     node_solids if isinstance(self.description, NodeSet) else planar_solids)
            self.shapes = build(self.description)
        return self.shapes


@dataclass
class Model:
    """A root name and ordered named groups (see the module docstring)."""

    name: str = "cyclidic_cad model"
    groups: list = field(default_factory=list)

    def __post_init__(self):
        self.groups = list(self.groups)
        names = [g.name for g in self.groups]
        if len(set(names)) != len(names):
            raise ValueError(f"group names must be unique, got {names}")

    def add(self, name: str, shapes, color=None, layer=None, names=None) -> Group:
        """Append a group (``name`` must be new) and return it."""
        if any(g.name == name for g in self.groups):
            raise ValueError(f"the model already has a group named {name!r}")
        g = Group(name, shapes, color=color, layer=layer, names=names)
        self.groups.append(g)
        return g

    def group(self, name: str) -> Group:
        for g in self.groups:
            if g.name == name:
                return g
        raise KeyError(name)

    def compound(self) -> TopoDS_Compound:
        """All shapes of all groups in one compound."""
        B = BRep_Builder()
        comp = TopoDS_Compound()
        B.MakeCompound(comp)
        for g in self.groups:
            for s in g.solids():
                B.Add(comp, s)
        return comp


def _unwrap(s):
    s = getattr(s, "wrapped", s)
    if not isinstance(s, TopoDS_Shape):
        raise TypeError(f"expected a TopoDS_Shape (or an object wrapping one), got {type(s).__name__}")
    return s


def as_model(obj, name: str | None = None) -> Model:
    """A :class:`Model` from a Model, a :class:`NetShape` or a
    :class:`~cyclidic_cad.occ.trim.TrimmedShape` (its groups), a list of Groups, a dict
    ``{group name: shape or shapes}`` or a single shape (one group ``shape``)."""
    from .shells import NetShape
    if isinstance(obj, Model):
        return obj if name is None else Model(name, obj.groups)
    # a NetShape, or a TrimmedShape (occ.trim; recognised by its parts, not imported: no import circle)
    if isinstance(obj, NetShape) or (hasattr(obj, "groups") and hasattr(obj, "netshape")):
        return Model(name or "cyclidic net", obj.groups())
    if isinstance(obj, dict):
        return Model(name or "cyclidic_cad model", [v if isinstance(v, Group) else Group(k, v) for k, v in obj.items()])
    if isinstance(obj, (list, tuple)) and all(isinstance(g, Group) for g in obj):
        return Model(name or "cyclidic_cad model", obj)
    return Model(name or "cyclidic_cad model", [Group("shape", obj)])


# ---------------------------------------------------------------------------------------- files
@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """:func:`cyclidic_cad.atomic.atomic_path` (temporary file beside ``path``, renamed into
    place on success, usual permissions) that also refuses an empty result: OCCT writers can
    report success and write nothing."""
    with _core_atomic_path(path, suffix) as tmp:
        yield tmp
        if not os.path.exists(tmp) or os.path.getsize(tmp) == 0:
            raise OSError(f"nothing was written for {os.fspath(path)}")


@contextlib.contextmanager
def saved_static(values: dict):
    """Set OCCT ``Interface_Static`` parameters (``{"write.step.unit": "M"}``) for the duration
    of the block and restore the previous values afterwards, also on error."""
    STEPControl_Controller.Init_s()
    old = {}
    try:
        for k, value in values.items():
            if isinstance(value, float):
                old[k] = ("r", Interface_Static.RVal_s(k))
                ok = Interface_Static.SetRVal_s(k, value)
            elif isinstance(value, int) and not isinstance(value, bool):
                old[k] = ("i", Interface_Static.IVal_s(k))
                ok = Interface_Static.SetIVal_s(k, value)
            else:
                old[k] = ("c", Interface_Static.CVal_s(k))
                ok = Interface_Static.SetCVal_s(k, str(value))
            if not ok:
                raise ValueError(f"OCCT refused {k} = {value!r}")
        yield
    finally:
        setters = {"r": Interface_Static.SetRVal_s, "i": Interface_Static.SetIVal_s, "c": Interface_Static.SetCVal_s}
        for k, (kind, v) in old.items():
            setters[kind](k, v)


@contextlib.contextmanager
def quiet_messages():
    """Silence OCCT's default messenger below failures (the translators' statistics) for the
    block, restoring each printer's trace level afterwards."""
    printers = Message.DefaultMessenger_s().Printers()
    saved = [(printers.Value(i), printers.Value(i).GetTraceLevel()) for i in range(1, printers.Length() + 1)]
    try:
        for p, _ in saved:
            p.SetTraceLevel(Message_Fail)
        yield
    finally:
        for p, level in saved:
            p.SetTraceLevel(level)


def _unit(unit: str):
    try:
        return UNITS[unit.lower()]
    except (KeyError, AttributeError):
        raise ValueError(f"unit must be one of {sorted(UNITS)}, got {unit!r}") from None


def _ext(text: str) -> TCollection_ExtendedString:
    """An OCCT Unicode string from a Python one (UTF-8, not byte by byte: names keep accents)."""
    return TCollection_ExtendedString(str(text), True)


def make_document(model: Model, unit: str = "m") -> TDocStd_Document:
    """An XCAF document holding ``model``: root assembly -> group assemblies -> named,
    coloured, layered parts; length unit recorded."""
    _, metres = _unit(unit)
    app = XCAFApp_Application.GetApplication_s()
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    app.InitDocument(doc)
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, metres)
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    colors = XCAFDoc_DocumentTool.ColorTool_s(doc.Main())
    layers = XCAFDoc_DocumentTool.LayerTool_s(doc.Main())
    root = shapes.NewShape()
    TDataStd_Name.Set_s(root, _ext(model.name))
    loc = TopLoc_Location()
    seen: dict = {}
    for g in model.groups:
        glabel = shapes.NewShape()
        TDataStd_Name.Set_s(glabel, _ext(g.name))
        col = None if g.color is None else Quantity_Color(*g.color, Quantity_TOC_sRGB)
        for s, nm in zip(g.solids(), g.names):
            # a located shape is an instance of its unlocated part; one part per distinct shape
            bare = s.Located(loc)
            same = [lab for other, lab in seen.get(hash(bare), ()) if other.IsEqual(bare)]
            part = same[0] if same else None
            if part is None:
                part = shapes.AddShape(bare, False, False)
                seen.setdefault(hash(bare), []).append((bare, part))
                TDataStd_Name.Set_s(part, _ext(nm))
                if col is not None:
                    for kind in (XCAFDoc_ColorGen, XCAFDoc_ColorSurf, XCAFDoc_ColorCurv):
                        colors.SetColor(part, col, kind)
                layers.SetLayer(part, _ext(g.layer))
            comp = shapes.AddComponent(glabel, part, s.Location())
            TDataStd_Name.Set_s(comp, _ext(nm))
        if col is not None:
            colors.SetColor(glabel, col, XCAFDoc_ColorGen)
        comp = shapes.AddComponent(root, glabel, loc)
        TDataStd_Name.Set_s(comp, _ext(g.name))
    shapes.UpdateAssemblies()
    return doc


def export_brep(path, model_or_groups) -> str:
    """Write all shapes (one compound) as an OCCT ``.brep`` file, atomically; returns the path."""
    model = as_model(model_or_groups)
    with atomic_path(path) as tmp:
        if not BRepTools.Write_s(model.compound(), tmp):
            raise writer_error(path, "OCCT", tmp)
    return os.fspath(path)


def _mesh(shape, deflection: float, angular: float):
    BRepMesh_IncrementalMesh(shape, deflection, False, angular, True)


def _deflection(model: Model, deflection: float | None) -> float:
    if deflection is not None:
        return float(deflection)
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    box = Bnd_Box()
    BRepBndLib.Add_s(model.compound(), box)
    return 1e-3 * max(box.SquareExtent() ** 0.5, 1e-300)


def export_stl(path, model_or_groups, deflection: float | None = None, angular: float = 0.2,
               ascii: bool = False) -> str:
    """Tessellated STL preview (binary by default) of the faces of all groups; ``deflection``
    defaults to 1e-3 of the bounding-box diagonal.  Returns the path."""
    model = as_model(model_or_groups)
    comp = model.compound()
    _mesh(comp, _deflection(model, deflection), angular)
    w = StlAPI_Writer()
    w.ASCIIMode = bool(ascii)
    with atomic_path(path) as tmp:
        if not w.Write(comp, tmp):
            raise writer_error(path, "OCCT", tmp)
    return os.fspath(path)


def export_glb(path, model_or_groups, unit: str = "m", deflection: float | None = None,
               angular: float = 0.2) -> str:
    """Binary glTF preview through ``RWGltf_CafWriter``: the model's tree, names and colours,
    z-up model coordinates in ``unit`` converted to glTF's y-up metres.  Returns the path."""
    model = as_model(model_or_groups)
    _, metres = _unit(unit)
    d = _deflection(model, deflection)
    for g in model.groups:
        for s in g.solids():
            _mesh(s, d, angular)
    doc = make_document(model, unit)
    with atomic_path(path) as tmp:
        w = RWGltf_CafWriter(TCollection_AsciiString(tmp), True)
        conv = w.ChangeCoordinateSystemConverter()
        conv.SetInputLengthUnit(metres)
        conv.SetInputCoordinateSystem(RWMesh_CoordinateSystem_Zup)
        conv.SetOutputLengthUnit(1.0)
        conv.SetOutputCoordinateSystem(RWMesh_CoordinateSystem_glTF)
        if not w.Perform(doc, TColStd_IndexedDataMapOfStringString(), Message_ProgressRange()):
            raise writer_error(path, "OCCT", tmp)
    return os.fspath(path)
