"""STEP files through XCAF: named product tree, colours, layers, unit, header; and reading back.

>>> import os, tempfile
>>> from cyclidic_cad import primitives, CyclidicNet
>>> from cyclidic_cad.occ import build_shell, export_step, read_step
>>> res = build_shell(CyclidicNet.natural(primitives.torus(nu=6, nv=4)))
>>> path = os.path.join(tempfile.mkdtemp(), "torus.step")
>>> _ = export_step(path, res, unit="mm")
>>> back = read_step(path, unit="mm")
>>> sorted(back.groups), len(back.faces())
(['surface'], 24)
"""
from __future__ import annotations

import io
import os
from dataclasses import dataclass, field

from OCP.APIHeaderSection import APIHeaderSection_MakeHeader
from OCP.BRep import BRep_Builder
from OCP.IFSelect import IFSelect_RetDone
from OCP.STEPCAFControl import STEPCAFControl_Reader, STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_AsIs
from OCP.StepData import StepData_StepWriter
from OCP.TCollection import TCollection_ExtendedString, TCollection_HAsciiString
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_LabelSequence
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_DocumentTool
from OCP.XSControl import XSControl_WorkSession

from .. import __version__
from .export import _unit, as_model, atomic_path, make_document, quiet_messages, saved_static

__all__ = ["export_step", "read_step", "StepContents", "SCHEMAS", "ORIGINATING_SYSTEM"]

#: user-facing schema names -> OCCT ``write.step.schema`` values
SCHEMAS = {"AP214": "AP214IS", "AP242": "AP242DIS", "AP203": "AP203"}
ORIGINATING_SYSTEM = f"cyclidic_cad {__version__}"


def export_step(path, model_or_groups, unit: str = "m", schema: str = "AP214", name: str | None = None,
                author: str = "", organization: str = "", description: str | None = None) -> str:
    """Write a STEP file through XCAF and return its path.

    ``model_or_groups``: a :class:`~cyclidic_cad.occ.export.Model`, a :class:`NetShape`, a list
    of :class:`Group`, a dict ``{group name: shapes}`` or one shape.  ``unit`` (``"m"`` or
    ``"mm"``) is the unit of the model's coordinates and is written to the file as is (no
    scaling).  ``schema``: ``"AP214"`` (default) or ``"AP242"`` (``"AP203"`` also accepted).
    The header names the originating system (``cyclidic_cad <version>``), author and
    organisation.  Written atomically; OCCT's ``Interface_Static`` settings are restored.
    """
    model = as_model(model_or_groups, name)
    occ_unit, _ = _unit(unit)
    try:
        occ_schema = SCHEMAS[schema.upper()]
    except (KeyError, AttributeError):
        raise ValueError(f"schema must be one of {sorted(SCHEMAS)}, got {schema!r}") from None
    doc = make_document(model, unit)
    settings = {
        "write.step.schema": occ_schema,
        "write.step.unit": occ_unit,
        "xstep.cascade.unit": occ_unit,
        "write.surfacecurve.mode": 1,
        "write.precision.mode": 1,  # uncertainty = the greatest shape tolerance
        "write.step.product.name": model.name,
    }
    with saved_static(settings), quiet_messages(), atomic_path(path) as tmp:
        writer = STEPCAFControl_Writer(XSControl_WorkSession(), False)
        writer.SetColorMode(True)
        writer.SetNameMode(True)
        writer.SetLayerMode(True)
        if not writer.Transfer(doc, STEPControl_AsIs):
            raise RuntimeError(f"OCCT could not translate the model for {path}")
        header = APIHeaderSection_MakeHeader(writer.ChangeWriter().Model())
        header.SetName(TCollection_HAsciiString(os.path.basename(os.fspath(path))))
        header.SetOriginatingSystem(TCollection_HAsciiString(ORIGINATING_SYSTEM))
        header.SetPreprocessorVersion(TCollection_HAsciiString(ORIGINATING_SYSTEM + " / Open CASCADE"))
        header.SetAuthorisation(TCollection_HAsciiString(organization))
        header.SetAuthorValue(1, TCollection_HAsciiString(author))
        header.SetOrganizationValue(1, TCollection_HAsciiString(organization))
        header.SetDescriptionValue(1, TCollection_HAsciiString(
            description or f"{model.name}: " + ", ".join(g.name for g in model.groups)))
        _write_model(writer, tmp)
    return os.fspath(path)


# 16 decimals: >= 16 significant digits for every value (OCCT's default prints 12)
_REAL_DECIMALS = 16
# OCCT writes every real with exactly 16 decimals here; integral values are shortened to "x."
# (and a zero mantissa "0.E+00" to "0."), which keeps files about as small as OCCT's own
_ZERO_DECIMALS = b"." + b"0" * _REAL_DECIMALS


def _write_model(writer, path):
    """Write the translated STEP model of ``writer`` (an ``STEPCAFControl_Writer`` after
    ``Transfer``) with full-precision reals; the entity text is OCCT's (``StepData_StepWriter``,
    what ``Write`` uses) except that reals carry 16 decimals, trailing zeros trimmed."""
    model = writer.ChangeWriter().Model()
    protocol = writer.ChangeWriter().WS().Protocol()
    sw = StepData_StepWriter(model)
    fw = sw.FloatWriter()
    fw.SetFormat(f"%.{_REAL_DECIMALS}E", True)
    fw.SetFormatForRange(f"%.{_REAL_DECIMALS}f", 0.1, 1000.0)
    sw.SendModel(protocol, False)
    buf = io.BytesIO()
    if not sw.Print(buf):
        raise OSError(f"OCCT could not write {path}")
    with open(path, "wb") as fh:
        fh.write(buf.getvalue().replace(_ZERO_DECIMALS, b".").replace(b"0.E+00", b"0."))


@dataclass
class StepContents:
    """What :func:`read_step` found: ``shape`` (a compound of every part), ``name`` (the root
    product), ``groups`` ``{group name: [(part name, shape), ...]}`` for a file with the
    model -> group -> part tree written by :func:`export_step` (other files: one group per
    top-level product)."""

    shape: object
    name: str
    groups: dict = field(default_factory=dict)

    def faces(self) -> list:
        """Every ``TopoDS_Face`` of the file."""
        out = []
        ex = TopExp_Explorer(self.shape, TopAbs_FACE)
        while ex.More():
            out.append(TopoDS.Face_s(ex.Current()))
            ex.Next()
        return out


def _name(label) -> str:
    attr = TDataStd_Name()
    if label.FindAttribute(TDataStd_Name.GetID_s(), attr):
        return attr.Get().ToExtString()
    return ""


def read_step(path, unit: str = "m") -> StepContents:
    """Read a STEP file with ``STEPCAFControl_Reader``, coordinates in ``unit``."""
    occ_unit, metres = _unit(unit)
    app = XCAFApp_Application.GetApplication_s()
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    app.InitDocument(doc)
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, metres)
    with saved_static({"xstep.cascade.unit": occ_unit}), quiet_messages():
        reader = STEPCAFControl_Reader()
        reader.SetNameMode(True)
        reader.SetColorMode(True)
        reader.SetLayerMode(True)
        if reader.ReadFile(os.fspath(path)) != IFSelect_RetDone:
            raise OSError(f"OCCT could not read {path}")
        if not reader.Transfer(doc):
            raise OSError(f"OCCT could not translate {path}")
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    free = TDF_LabelSequence()
    tool.GetFreeShapes(free)
    B = BRep_Builder()
    comp = TopoDS_Compound()
    B.MakeCompound(comp)
    groups: dict = {}
    root_name = ""

    def referred(label):
        from OCP.TDF import TDF_Label
        if tool.IsReference_s(label):
            ref = TDF_Label()
            tool.GetReferredShape_s(label, ref)
            return ref
        return label

    def children(label):
        seq = TDF_LabelSequence()
        tool.GetComponents_s(label, seq, False)
        return [seq.Value(i + 1) for i in range(seq.Length())]

    for i in range(free.Length()):
        top = free.Value(i + 1)
        root_name = root_name or _name(top)
        kids = children(top) if tool.IsAssembly_s(top) else []
        if not kids:
            groups.setdefault(_name(top), []).append((_name(top), tool.GetShape_s(top)))
            B.Add(comp, tool.GetShape_s(top))
            continue
        for comp_label in kids:
            g = referred(comp_label)
            gname = _name(comp_label) or _name(g)
            parts = children(g) if tool.IsAssembly_s(g) else [comp_label]
            for p in parts:
                shape = tool.GetShape_s(p)
                groups.setdefault(gname, []).append((_name(p) or _name(referred(p)), shape))
                B.Add(comp, shape)
    return StepContents(comp, root_name, groups)
