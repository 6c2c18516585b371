"""STEP files: named product tree, colours, layers, unit, header; and reading back.

Groups of OCCT shapes go through XCAF; groups with a kernel-neutral description (panels, beams,
members, nodes: ``Group(..., description=)``) are written from it as records generated from
entities (:mod:`cyclidic_cad.exchange.step_records`, :mod:`cyclidic_cad.exchange.step_members`),
after OCCT's records and under OCCT's root product (docs/step.md).  OCCT's part is lean
(measured in ``bench/bench_step.py``): no parameter curves on the edges
(``write.surfacecurve.mode = 0``; readers rebuild them, exactly for the patch boundaries, which
are iso-parameter lines), the text printed by OCCT straight into the file, and nothing OCCT
printed is edited: layers by OCCT's own layer pass, reals with 16 decimals through the
writer's float format.
Names OCCT's reader would not give back intact are refused (:func:`step_name_problem`).  :func:`check_step` is
a cheap validity check of a written file that transfers only the named groups.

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

import contextlib
import io
import os
import zlib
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
from ..atomic import writer_error
from .export import Model, _unit, as_model, atomic_path, make_document, quiet_messages, saved_static

__all__ = ["export_step", "read_step", "check_step", "StepContents", "StepCheck", "SCHEMAS", "ORIGINATING_SYSTEM",
           "step_name_problem", "check_step_names", "step_product_names", "reader_messages"]

#: solids of each group written from a description that a default check re-reads (manifest ``keep``)
SAMPLE_PER_GROUP = 16
#: user-facing schema names -> OCCT ``write.step.schema`` values
SCHEMAS = {"AP214": "AP214IS", "AP242": "AP242DIS", "AP203": "AP203"}
ORIGINATING_SYSTEM = f"cyclidic_cad {__version__}"


def export_step(path, model_or_groups, unit: str = "m", schema: str = "AP214", name: str | None = None,
                author: str = "", organization: str = "", description: str | None = None,
                pcurves: bool = False, manifest: dict | None = None, jobs: int = 1,
                _baseline: bool = False) -> str:
    """Write a STEP file and return its path: the groups of OCCT shapes through XCAF, the groups
    with a ``description`` from it (see the module docstring).

    ``model_or_groups``: a :class:`~cyclidic_cad.occ.export.Model`, a :class:`NetShape`, a list
    of :class:`Group`, a dict ``{group name: shapes}`` or one shape.  ``unit`` (``"m"`` or
    ``"mm"``) is the unit of the model's coordinates and is written to the file as is (no
    scaling).  ``schema``: ``"AP214"`` (default) or ``"AP242"`` (``"AP203"`` also accepted).
    The header names the originating system (``cyclidic_cad <version>``), author and
    organisation.  Written atomically; OCCT's ``Interface_Static`` settings are restored.

    ``pcurves=True`` also writes the parameter curve of every edge on each of its faces
    (``SURFACE_CURVE`` / ``PCURVE``, OCCT's ``write.surfacecurve.mode = 1``): about twice the
    file size and time.  Not needed by OCCT or FreeCAD, which rebuild them on reading (exact
    lines in the patches' parameter squares, measured deviation ~1e-15 of the model size).
    ``_baseline=True`` is the previous writer (pcurves, OCCT's layer pass, text buffered in
    memory), kept for ``bench/bench_step.py``.

    ``manifest``: a dict to fill with what a check needs to re-read the file cheaply
    (:func:`cyclidic_cad.cli.stepcheck.check_structure`): ``bytes`` and ``crc32`` of every byte
    handed to the file, and ``keep``, the byte ranges of a file holding everything but the
    unsampled solids written from descriptions (:func:`~cyclidic_cad.exchange.step_records.sample_rule`,
    :data:`SAMPLE_PER_GROUP` per group, first and last included) and their groups' presentation
    records (which list every part).

    ``jobs``: processes that make the text of the large planar groups (``jobs - 1`` forked
    workers beside this one; the file is the same bytes with any number).
    """
    model = as_model(model_or_groups, name)
    check_step_names(model)
    occ_unit, _ = _unit(unit)
    try:
        occ_schema = SCHEMAS[schema.upper()]
    except (KeyError, AttributeError):
        raise ValueError(f"schema must be one of {sorted(SCHEMAS)}, got {schema!r}") from None
    # issue 17: groups with a description (panels, beams, members) are written from it, after
    # OCCT's records (cyclidic_cad.exchange.step_records, .step_members); OCCT translates the
    # others.  A model of described groups only is translated by OCCT (the records hang from a
    # root that OCCT made).
    described = [g for g in model.groups if g.description is not None and not _baseline]
    translated = [g for g in model.groups if g.description is None or _baseline]
    if not translated:
        described, translated = [], list(model.groups)
    doc = make_document(Model(model.name, translated), unit)
    settings = {
        "write.step.schema": occ_schema,
        "write.step.unit": occ_unit,
        "xstep.cascade.unit": occ_unit,
        "write.surfacecurve.mode": 1 if (pcurves or _baseline) else 0,
        "write.precision.mode": 1,  # uncertainty = the greatest shape tolerance
        "write.step.product.name": model.name,
    }
    with saved_static(settings), quiet_messages(), atomic_path(path) as tmp:
        writer = STEPCAFControl_Writer(XSControl_WorkSession(), False)
        writer.SetColorMode(True)
        writer.SetNameMode(True)
        # OCCT's own layer pass writes the PRESENTATION_LAYER_ASSIGNMENTs.  It is quadratic in
        # parts (OCCT 7.9 writeLayers checks every layered part against every transferred label
        # with TDF_Label.IsDescendant): 0.8 ms CPU per solid at 16,000 panels, ~0 at 4,000.
        # Building the same entities from Python costs more: StepVisual_LayeredItem.SetValue
        # (StepData_SelectType) takes 1.2 ms per item through OCP (measured, issue 17)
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
        if _baseline:
            _write_model_buffered(writer, tmp)
        elif described:
            info = _write_model_with_records(writer, tmp, model.name, described, jobs)
        else:
            info = _write_model(writer, tmp)
        if manifest is not None and not _baseline:
            manifest.update(info)
    return os.fspath(path)


def step_name_problem(text: str) -> str | None:
    """Why OCCT's STEP reader (7.6 to 7.9) would not give ``text`` back intact from a string
    literal its writer made, or None.  Measured: an apostrophe followed by ``,`` or ``)`` ends
    the string early ("Incorrect Syntax", the rest of the entity lost), a carriage return is
    dropped, and a backslash followed by ``X``, ``S`` or ``P`` is decoded as an ISO 10303-21
    escape although the writer doubled the backslash.  Quotes elsewhere, parentheses, commas,
    backslashes, newlines, tabs and any Unicode character come back intact."""
    import re
    m = re.search(r"'[,)]", text)
    if m:
        return f"an apostrophe followed by {text[m.start() + 1]!r} (at position {m.start()})"
    if "\r" in text:
        return "a carriage return"
    m = re.search(r"\\(X[024]?\\|S\\|P[A-I]\\)", text)
    if m:
        return f"a backslash followed by {text[m.start() + 1]!r} (at position {m.start()})"
    return None


def check_step_names(model) -> None:
    """Raise ``ValueError`` naming the first name of ``model`` (root, groups, layers, parts) that
    OCCT's reader cannot read back from STEP (:func:`step_name_problem`)."""
    names = [("the model name", model.name)]
    for g in model.groups:
        names += [("group name", g.name), (f"layer name of group {g.name!r}", g.layer)]
        names += [(f"name of a shape of group {g.name!r}", n) for n in g.names]
    for what, text in names:
        why = step_name_problem(str(text))
        if why:
            raise ValueError(f"{what} {text!r} cannot be written to STEP and read back intact: it contains {why}")


def step_product_names(model) -> set:
    """The product names :func:`export_step` writes for ``model``: the root, every group and
    every distinct part (a located copy of a shape is an instance of the same part)."""
    from OCP.TopLoc import TopLoc_Location
    out = {model.name}
    loc = TopLoc_Location()
    for g in model.groups:
        out.add(g.name)
        if g.description is not None:   # written from its description: one part per solid
            out.update(g.names)
            continue
        seen = {}
        for shape, n in zip(g.shapes, g.names):
            bare = shape.Located(loc)
            if not any(o.IsEqual(bare) for o in seen.get(hash(bare), ())):
                seen.setdefault(hash(bare), []).append(bare)
                out.add(n)
    return out


# 16 decimals: >= 17 significant digits for every value, which reads back to the same double
# (OCCT's default prints 12 and suppresses trailing zeros; its zero suppression only looks at
# the first 16 characters of a number, so it cannot be combined with 16 decimals)
_REAL_DECIMALS = 16
# the previous writer shortened integral reals by a text replacement afterwards (baseline only)
_ZERO_DECIMALS = b"." + b"0" * _REAL_DECIMALS


def _step_writer(writer, zero_suppress: bool = False):
    """An ``StepData_StepWriter`` holding the text of the translated model of ``writer`` (an
    ``STEPCAFControl_Writer`` after ``Transfer``), reals with 16 decimals through the writer's
    own ``Interface_FloatWriter`` settings."""
    model = writer.ChangeWriter().Model()
    protocol = writer.ChangeWriter().WS().Protocol()
    sw = StepData_StepWriter(model)
    fw = sw.FloatWriter()
    fw.SetFormat(f"%.{_REAL_DECIMALS}E", True)
    fw.SetFormatForRange(f"%.{_REAL_DECIMALS}f", 0.1, 1000.0)
    fw.SetZeroSuppress(zero_suppress)
    sw.SendModel(protocol, False)
    return sw


@contextlib.contextmanager
def _named(path):
    """An ``OSError`` of the file system (no space, file too large) raised while OCCT prints into
    the file comes out of the stream without a file name: give it ``path``."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None and exc.errno is not None:
            raise type(exc)(exc.errno, exc.strerror, os.fspath(path)) from None
        raise


class _Tally:
    """A binary file that counts and CRC-32s the bytes written through it.

    OCCT prints into it from C++: an exception raised there (a full disk, a file-size limit)
    would end the process (``terminate called without an active exception``), so a failed
    write is kept in ``error``, the rest of the text is discarded, and :meth:`check` raises it
    once OCCT has returned."""

    def __init__(self, fh):
        self.fh, self.bytes, self.crc32, self.error = fh, 0, 0, None

    def write(self, b):
        self.bytes += len(b)
        self.crc32 = zlib.crc32(b, self.crc32)
        if self.error is None:
            try:
                self.fh.write(b)
            except OSError as exc:
                self.error = exc
        return len(b)

    def flush(self):
        if self.error is None:
            try:
                self.fh.flush()
            except OSError as exc:
                self.error = exc

    def check(self):
        if self.error is not None:
            raise self.error


def _write_model(writer, path) -> dict:
    """Write the translated STEP model of ``writer`` to ``path``: exactly the text OCCT's
    ``StepData_StepWriter.Print`` makes, printed by OCCT straight into the open file (OCP's
    stream adapter hands it to the file in buffered chunks: the text is never held in memory
    whole, and no line passes through Python); nothing in the text is changed.  Returns the
    manifest (size, CRC-32, the whole file to keep)."""
    sw = _step_writer(writer)
    with _named(path), open(path, "wb") as fh:
        t = _Tally(fh)
        ok = sw.Print(t)
        t.check()
    if not ok:
        raise writer_error(path, "OCCT")
    return {"bytes": t.bytes, "crc32": t.crc32, "keep": [(0, t.bytes)]}


def _context_ids(model, root_name: str):
    """The :class:`~cyclidic_cad.exchange.step_records.StepContext` of the root assembly of a
    translated STEP model: its product definition and shape representation, an identity
    placement among that representation's items, and the contexts (their numbers in the model,
    which are the ids OCCT's writer prints)."""
    from OCP.StepGeom import StepGeom_Axis2Placement3d
    from ..exchange.step_records import StepContext
    roots, _, reps, _ = _product_tree(model)
    roots = [pd for pd in roots if _product_name(pd) == root_name] or roots
    if len(roots) != 1 or not reps.get(id(roots[0])):
        raise RuntimeError(f"the translated STEP model has {len(roots)} root products named {root_name!r}")
    pd = roots[0]
    rep = reps[id(pd)][0]
    items = rep.Items()
    origin = None
    for i in range(1, items.Length() + 1):
        it = items.Value(i)
        if isinstance(it, StepGeom_Axis2Placement3d):
            loc = it.Location().Coordinates()
            axis, ref = it.Axis(), it.RefDirection()
            vals = [loc.Value(j) for j in (1, 2, 3)]
            if axis is not None and ref is not None:
                vals += [axis.DirectionRatios().Value(j) for j in (1, 2, 3)]
                vals += [ref.DirectionRatios().Value(j) for j in (1, 2, 3)]
                if vals == [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]:   # -0.0 == 0.0
                    origin = it
                    break
    if origin is None:
        raise RuntimeError("the translated STEP model's root representation has no identity placement")
    product = pd.Formation().OfProduct()
    wanted = [pd, rep, origin, rep.ContextOfItems(), product.FrameOfReference().Value(1), pd.FrameOfReference()]
    return StepContext(*_numbers(model, wanted))


def _numbers(model, entities) -> list:
    """The numbers (printed ids) of ``entities`` in ``model``, found by identity from the first
    entity on (OCCT writes the root's entities first; ``Interface_InterfaceModel.Number`` gives 0
    through OCP 7.9 for the entities of a translated model, measured)."""
    left = {id(e): k for k, e in enumerate(entities)}
    out = [0] * len(entities)
    for i in range(1, model.NbEntities() + 1):
        k = left.pop(id(model.Value(i)), None)
        if k is not None:
            out[k] = i
            if not left:
                return out
    raise RuntimeError("entities of the root assembly are missing from the translated STEP model")


def _write_model_with_records(writer, path, root_name: str, groups, jobs: int = 1):
    """OCCT's records of the translated model (its header and data entities, printed by OCCT
    into the file) followed by the records of the described ``groups`` generated from their
    descriptions by :mod:`cyclidic_cad.exchange.step_records`, numbered after OCCT's and hung
    under OCCT's root assembly; the file's first line and its last two are written here."""
    from OCP.StepData import StepData_WriterLib
    from OCP.StepRepr import StepRepr_NextAssemblyUsageOccurrence
    from ..exchange.step_members import member_part_records, node_part_records
    from ..exchange.step_records import StepRecords, planar_part_records, presentation_records, sample_rule
    from ..fabrication.solids import MemberSet, NodeSet
    model = writer.ChangeWriter().Model()
    protocol = writer.ChangeWriter().WS().Protocol()
    ctx = _context_ids(model, root_name)
    n = model.NbEntities()
    rec = StepRecords(first=n + 1)
    occurrence = len(_typed(model, StepRepr_NextAssemblyUsageOccurrence)) + 1
    for g in groups:
        write = (member_part_records if isinstance(g.description, MemberSet) else
                 node_part_records if isinstance(g.description, NodeSet) else planar_part_records)
        extra = {"jobs": jobs} if write is planar_part_records else {}
        ids = write(rec, ctx, g.name, g.description, names=g.names,
                    color=g.color if g.color is not None else (0.8, 0.8, 0.8), occurrence_start=occurrence, **extra)
        occurrence += len(g) + 1
        presentation_records(rec, ctx, ids, g.layer, g.name)
    sw = StepData_StepWriter(model)
    fw = sw.FloatWriter()
    fw.SetFormat(f"%.{_REAL_DECIMALS}E", True)
    fw.SetFormatForRange(f"%.{_REAL_DECIMALS}f", 0.1, 1000.0)
    fw.SetZeroSuppress(False)
    sw.SendModel(protocol, True)       # HEADER section
    sw.SendData()
    lib = StepData_WriterLib(protocol)
    send = sw.SendEntity
    for i in range(1, n + 1):
        send(i, lib)
    picks = {g.name: set(sample_rule(len(g), SAMPLE_PER_GROUP).tolist()) for g in groups}
    with _named(path), open(path, "wb") as fh:
        t = _Tally(fh)
        t.write(b"ISO-10303-21;\n")
        ok = sw.Print(t)
        t.check()
        if not ok:
            raise writer_error(path, "OCCT")
        head = t.bytes
        kept = rec.write(t, keep=lambda tag: tag[0] == "solid" and tag[2] in picks[tag[1]])
        tail = t.bytes
        t.write(b"ENDSEC;\nEND-ISO-10303-21;\n")
        t.check()
    keep = [(0, head)] + [(head + a, head + b) for a, b in kept] + [(tail, t.bytes)]
    return {"bytes": t.bytes, "crc32": t.crc32, "keep": keep}


def _write_model_buffered(writer, path):
    """The previous writer: the whole text printed into memory, then shortened (baseline)."""
    sw = _step_writer(writer)
    buf = io.BytesIO()
    if not sw.Print(buf):
        raise OSError(f"OCCT could not write {path} (into memory)")
    with open(path, "wb") as fh:
        fh.write(buf.getvalue().replace(_ZERO_DECIMALS, b".").replace(b"0.E+00", b"0."))


def _typed(model, cls) -> list:
    """Entities of ``model`` of type ``cls`` (or a subtype), selected in OCCT."""
    it = model.Entities()
    it.SelectType(cls.get_type_descriptor_s(), True)
    out = []
    it.Start()
    while it.More():
        out.append(it.Value())
        it.Next()
    return out


def _product_tree(model):
    """``(roots, children, reps)`` of a STEP model: product definitions never used as a
    component, ``{id(pd): [(nauo, child pd), ...]}`` and ``{id(pd): [representations]}``.
    Python wrappers of one OCCT entity are one object while referenced (``is``), so ids are
    stable as long as ``keep`` lives; it is returned inside the dicts' values."""
    from OCP.StepRepr import StepRepr_NextAssemblyUsageOccurrence
    from OCP.StepShape import StepShape_ShapeDefinitionRepresentation
    children: dict = {}
    used = set()
    pds = {}
    for nauo in _typed(model, StepRepr_NextAssemblyUsageOccurrence):
        a, b = nauo.RelatingProductDefinition(), nauo.RelatedProductDefinition()
        pds[id(a)], pds[id(b)] = a, b
        children.setdefault(id(a), []).append((nauo, b))
        used.add(id(b))
    reps: dict = {}
    for sdr in _typed(model, StepShape_ShapeDefinitionRepresentation):
        try:
            pd = sdr.Definition().PropertyDefinition().Definition().ProductDefinition()
        except Exception:  # a definition that is not a product definition
            continue
        if pd is None:
            continue
        pds.setdefault(id(pd), pd)
        reps.setdefault(id(pd), []).append(sdr.UsedRepresentation())
    roots = [pd for k, pd in pds.items() if k not in used]
    return roots, children, reps, pds


def _product_name(pd) -> str:
    try:
        return pd.Formation().OfProduct().Name().ToCString()
    except Exception:
        return ""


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


@dataclass
class StepCheck:
    """What :func:`check_step` found: ``read`` (the file parsed), ``valid`` (every transferred
    shape passes ``BRepCheck_Analyzer``), ``faces`` (faces of the transferred groups),
    ``groups`` ``{group name: parts}`` of the file's product tree (all groups, transferred or
    not), ``checked`` (the groups transferred), ``file_faces`` (``ADVANCED_FACE`` entities of the
    whole file: counted, not transferred), ``entities``, ``syntax`` (the reader's fail and
    warning messages on the file's text: syntax errors, unresolved references, wrong parameter
    counts), ``names_missing`` / ``names_unexpected`` (expected product names not in the file, and
    product names of the file not expected, when ``expect_names`` was given), ``ok`` (read, no
    syntax message, valid, something was checked, ``faces`` equals the expected count and the
    product names are the expected ones, when given)."""

    read: bool
    valid: bool
    faces: int
    groups: dict
    checked: list
    file_faces: int
    entities: int
    ok: bool
    syntax: list = field(default_factory=list)
    names_missing: list = field(default_factory=list)
    names_unexpected: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("read", "valid", "faces", "groups", "checked", "file_faces",
                                              "entities", "ok", "syntax", "names_missing", "names_unexpected")}


def reader_messages(model) -> list:
    """The fail and warning messages OCCT's STEP reader attached to ``model`` while parsing
    (``StepData_StepModel.GlobalCheck``): ``["fail: ...", "warning: ..."]``."""
    gc = model.GlobalCheck()
    return ([f"fail: {gc.CFail(i)}" for i in range(1, gc.NbFails() + 1)]
            + [f"warning: {gc.CWarning(i)}" for i in range(1, gc.NbWarnings() + 1)])


def check_step(path, expect_faces: int | None = None, groups=("surface",), unit: str = "m",
               expect_names=None) -> StepCheck:
    """Cheap validity check of a STEP file written by :func:`export_step`: parse the whole file,
    walk its product tree, transfer only the parts of the groups named in ``groups`` (if none of
    them is in the file: the first group) and check them with ``BRepCheck_Analyzer``.

    ``expect_faces``: the face count the transferred groups must have (e.g. the number of
    surface patches).  ``expect_names``: the product names the file must hold, no more and no
    less (:func:`step_product_names` of the model written).  Any message of the reader on the
    text (``syntax``) makes ``ok`` False.  Parsing stays linear in the file size (~1 s per 25 MB here); what it
    saves is the transfer and check of every fabrication solid.  Raises nothing for a bad file:
    ``read`` is False then.
    """
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.StepShape import StepShape_AdvancedFace
    from OCP.STEPControl import STEPControl_Reader
    occ_unit, _ = _unit(unit)
    with saved_static({"xstep.cascade.unit": occ_unit}), quiet_messages():
        reader = STEPControl_Reader()
        if not os.path.isfile(os.fspath(path)) or reader.ReadFile(os.fspath(path)) != IFSelect_RetDone:
            return StepCheck(False, False, 0, {}, [], 0, 0, False)
        model = reader.StepModel()
        syntax = reader_messages(model)
        file_faces = len(_typed(model, StepShape_AdvancedFace))
        missing, unexpected = [], []
        if expect_names is not None:
            from OCP.StepBasic import StepBasic_Product
            have = {p.Name().ToCString() if p.Name() is not None else "" for p in _typed(model, StepBasic_Product)}
            want_names = {str(n) for n in expect_names}
            missing, unexpected = sorted(want_names - have), sorted(have - want_names)
        roots, children, _, _ = _product_tree(model)
        found: dict = {}
        for root in roots:
            for nauo, gpd in children.get(id(root), []):
                found.setdefault(_product_name(gpd) or nauo.Name().ToCString(), gpd)
        want = [g for g in groups if g in found] or list(found)[:1]
        valid, faces = True, 0
        wanted = {}
        for gname in want:
            pd = found[gname]
            for part in [p for _, p in children.get(id(pd), [])] or [pd]:
                wanted[id(part)] = part
        # entity numbers by identity (OCP's Model.Number does not find entities handed back
        # from Python); the wanted parts keep their wrappers alive, so ``id`` is stable
        numbers = []
        for i in range(1, model.NbEntities() + 1):
            if len(numbers) == len(wanted):
                break
            if id(model.Value(i)) in wanted:
                numbers.append(i)
        valid = len(numbers) == len(wanted)
        for i in numbers:
            valid = bool(reader.TransferOne(i)) and valid
        if want:
            shape = reader.OneShape()
            valid = valid and not shape.IsNull() and BRepCheck_Analyzer(shape).IsValid()
            ex = TopExp_Explorer(shape, TopAbs_FACE)
            while ex.More():
                faces += 1
                ex.Next()
    ok = (bool(want) and valid and (expect_faces is None or faces == int(expect_faces)) and not syntax
          and not missing and not unexpected)
    return StepCheck(True, bool(valid and want), faces, {k: len(children.get(id(v), [])) for k, v in found.items()},
                     want, file_faces, model.NbEntities(), ok, syntax, missing, unexpected)
