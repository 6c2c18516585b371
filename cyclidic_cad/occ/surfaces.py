"""CAD faces in: STEP, IGES and BREP faces (or OCCT faces in memory) -> :class:`BSplineSurface`.

The input of principal remeshing (:mod:`cyclidic_cad.remesh`) is a smooth parametric surface; this
module takes it from a CAD file.  :func:`read_faces` lists the faces of a file (index, name, surface
type, area ...), :func:`read_surface` converts one of them, :func:`surface_from_shape` converts a
``TopoDS_Face`` held in memory (a cadquery or build123d face: ``surface_from_shape(face.wrapped)``).

The underlying surface of the face becomes a :class:`~cyclidic_cad.remesh.BSplineSurface`:

* a ``Geom_BSplineSurface`` is taken as it is: its poles, weights, knots, multiplicities and
  degrees are read through OCCT's API (no text), so the B-spline is the file's own surface, with
  its own parametrisation (a periodic B-spline is cut to the face's parameter range by exact knot
  insertion, ``Geom_BSplineSurface::Segment``);
* planes, cylinders, cones, spheres, tori, Bézier surfaces and surfaces of revolution or
  extrusion of convertible curves go through ``GeomConvert::SurfaceToBSplineSurface`` on the
  face's parameter rectangle.  That conversion is *exact* (rational B-splines represent these
  surfaces without error: the same point set to rounding), but for circles it changes the
  parametrisation (rational quadratic arcs instead of angles), so parameters of the original
  surface are not parameters of the B-spline except for planes, Bézier surfaces and B-splines;
* any other surface (offset surfaces, ...) is approximated by ``GeomConvert_ApproxSurface`` to
  ``approx_tolerance`` (relative to the face's size); :attr:`FaceInfo.exact` says which.

A trimmed face (its boundary is not the rectangle of the surface's parameters) gets an
``outline``: the outer wire's parameter curves (p-curves) sampled ``samples`` points per edge
and, where the conversion changed the parametrisation, carried onto the B-spline by projecting
the sampled 3D points (``ShapeAnalysis_Surface``).  Holes (inner wires) are not part of the
outline.  The B-spline's orientation is its own (``x_u x x_v``), which is the face's outward
normal unless the face is reversed (:attr:`FaceInfo.reversed`).

A face that closes on itself (a full cylinder, a full torus: seam edges) has no open parameter
region of its own; the remesher needs one.  By default this is an error
(:class:`ClosedFaceError`); ``closed="cut"`` accepts it, cut open along its seam (the face's
parameter rectangle).

Lengths: STEP and IGES coordinates are converted to ``unit`` (``"mm"``, OCCT's and FreeCAD's
default, or ``"m"``); BREP files have no unit and are taken as they are.

>>> import os, tempfile
>>> import cadquery as cq
>>> from cyclidic_cad.occ import export_step
>>> path = os.path.join(tempfile.mkdtemp(), "plate.step")
>>> _ = export_step(path, cq.Workplane().box(4, 2, 1).val().wrapped, unit="mm")
>>> [f.surface for f in read_faces(path)][:2]
['Plane', 'Plane']
>>> s = read_surface(path, face=0)
>>> s.domain.shape, s.u_degree
((2, 2), 1)
"""
from __future__ import annotations

import contextlib
import os
import re
import tempfile
from dataclasses import dataclass, field

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d
from OCP.BRepGProp import BRepGProp
from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
from OCP.Geom import (Geom_BezierSurface, Geom_BSplineSurface, Geom_ConicalSurface, Geom_CylindricalSurface,
                      Geom_OffsetSurface, Geom_Plane, Geom_RectangularTrimmedSurface, Geom_SphericalSurface,
                      Geom_SurfaceOfLinearExtrusion, Geom_SurfaceOfRevolution, Geom_ToroidalSurface)
from OCP.GeomAbs import GeomAbs_C2
from OCP.GeomConvert import GeomConvert, GeomConvert_ApproxSurface
from OCP.gp import gp_Pnt
from OCP.GProp import GProp_GProps
from OCP.IFSelect import IFSelect_RetDone
from OCP.Message import Message, Message_Fail, Message_PrinterOStream
from OCP.ShapeAnalysis import ShapeAnalysis_Surface
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDF import TDF_Label, TDF_LabelSequence
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS, TopoDS_Face, TopoDS_Shape
from OCP.TopTools import TopTools_IndexedMapOfShape
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import XCAFDoc_DocumentTool

from ..remesh.surface import BSplineSurface, SurfaceError
from .export import _unit, quiet_messages, saved_static
from .step import _name

__all__ = ["FaceInfo", "read_faces", "read_surface", "surface_from_shape", "CadFaceError", "CadFileError",
           "FaceNotFoundError",
           "ClosedFaceError", "UnsupportedSurfaceError", "FORMATS"]

#: file extensions -> format
FORMATS = {".step": "step", ".stp": "step", ".igs": "iges", ".iges": "iges", ".brep": "brep", ".brp": "brep"}

#: OCCT surface classes -> the names :attr:`FaceInfo.surface` reports
_KINDS = [(Geom_BSplineSurface, "BSplineSurface"), (Geom_BezierSurface, "BezierSurface"), (Geom_Plane, "Plane"),
          (Geom_CylindricalSurface, "Cylinder"), (Geom_ConicalSurface, "Cone"), (Geom_SphericalSurface, "Sphere"),
          (Geom_ToroidalSurface, "Torus"), (Geom_SurfaceOfRevolution, "SurfaceOfRevolution"),
          (Geom_SurfaceOfLinearExtrusion, "SurfaceOfExtrusion"), (Geom_OffsetSurface, "OffsetSurface")]
#: surface kinds that GeomConvert turns into B-splines exactly
_EXACT = {"BSplineSurface", "BezierSurface", "Plane", "Cylinder", "Cone", "Sphere", "Torus", "SurfaceOfRevolution",
          "SurfaceOfExtrusion"}


class CadFaceError(SurfaceError):
    """A CAD face that cannot be turned into a remeshable surface; ``path`` names the file
    (``None`` for a face given in memory), ``face`` its index."""

    def __init__(self, message: str, *, path=None, face: int | None = None, parameter: str | None = None):
        self.path = None if path is None else os.fspath(path)
        super().__init__(message, face=face, parameter=parameter)


class CadFileError(CadFaceError):
    """A file OCCT cannot read as the CAD format its suffix names (garbage, empty, truncated, no
    shapes); the one-line message names the file and, for STEP, the line OCCT's parser stopped at."""


class FaceNotFoundError(CadFaceError):
    """No face with the requested index or name (the message lists the file's faces)."""


class ClosedFaceError(CadFaceError):
    """A face that closes on itself (seam edges): the remesher needs an open region."""


class UnsupportedSurfaceError(CadFaceError):
    """A face whose surface OCCT could not convert to a B-spline."""


@dataclass
class FaceInfo:
    """One face of a CAD file.

    ``index`` (position in the file, the order of :func:`read_faces`), ``name`` (the face's own
    XCAF label name, else the name of the product/part holding it; ``None`` if there is none,
    always for BREP), ``part`` (that product name or ``None``), ``surface`` (``"BSplineSurface"``,
    ``"Plane"``, ``"Cylinder"``, ``"Cone"``, ``"Sphere"``, ``"Torus"``, ``"BezierSurface"``,
    ``"SurfaceOfRevolution"``, ``"SurfaceOfExtrusion"``, ``"OffsetSurface"`` or OCCT's class name),
    ``area`` (in the file's length unit squared), ``bounds`` ``(u0, u1, v0, v1)`` of the face in
    its surface's parameters, ``closed`` ``(in u, in v)`` (seam edges), ``reversed`` (face
    orientation), ``exact`` (the B-spline conversion is exact), ``shape`` the ``TopoDS_Face``
    (placed as in the file).
    """

    index: int
    name: str | None
    surface: str
    area: float
    part: str | None = None
    bounds: tuple = (0.0, 0.0, 0.0, 0.0)
    closed: tuple = (False, False)
    reversed: bool = False
    exact: bool = True
    shape: object = field(default=None, repr=False, compare=False)

    def describe(self) -> str:
        nm = "unnamed" if self.name is None else repr(self.name)
        return f"{self.index} {nm} ({self.surface})"


# --------------------------------------------------------------------------------------- files
def _format(path) -> str:
    ext = os.path.splitext(os.fspath(path))[1].lower()
    try:
        return FORMATS[ext]
    except KeyError:
        raise CadFaceError(f"{os.fspath(path)}: unknown CAD file type {ext!r} (expected one of "
                           f"{', '.join(sorted(FORMATS))})", path=path, parameter="path") from None


def _faces_of(shape) -> list:
    """Distinct faces of ``shape`` in explorer order."""
    m = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_FACE, m)
    return [TopoDS.Face_s(m.FindKey(i)) for i in range(1, m.Extent() + 1)]


def _xcaf_document(path, fmt: str, unit: str):
    """Read a STEP or IGES file into an XCAF document (names kept), coordinates in ``unit``."""
    occ_unit, metres = _unit(unit)
    app = XCAFApp_Application.GetApplication_s()
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    app.InitDocument(doc)
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, metres)
    if fmt == "step":
        from OCP.STEPCAFControl import STEPCAFControl_Reader
        reader = STEPCAFControl_Reader()
    else:
        from OCP.IGESCAFControl import IGESCAFControl_Reader
        from OCP.IGESControl import IGESControl_Controller
        IGESControl_Controller.Init_s()
        reader = IGESCAFControl_Reader()
    with saved_static({"xstep.cascade.unit": occ_unit}), quiet_messages(), _captured_messages() as said:
        reader.SetNameMode(True)
        reader.SetColorMode(False)
        reader.SetLayerMode(False)
        read = reader.ReadFile(os.fspath(path)) == IFSelect_RetDone
        translated = read and reader.Transfer(doc)
    if not read:
        raise CadFileError(f"{os.fspath(path)}: not a readable {fmt.upper()} file{_reason(said())}", path=path,
                           parameter="source")
    if not translated:
        raise CadFileError(f"{os.fspath(path)}: OCCT read the {fmt.upper()} file but found no shape in it (no faces)"
                           f"{_reason(said())}", path=path, parameter="source")
    return doc


def _named_faces_xcaf(doc) -> list:
    """``[(located face, own name, part name)]`` of an XCAF document, walking the product tree
    (assemblies -> components -> parts) from the free shapes; faces of a part in explorer order;
    sub-shape labels of a part give the faces' own names."""
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    free = TDF_LabelSequence()
    tool.GetFreeShapes(free)
    out: list = []

    def referred(label):
        if tool.IsReference_s(label):
            ref = TDF_Label()
            tool.GetReferredShape_s(label, ref)
            return ref
        return label

    def walk(label, loc, inherited):
        # a component, or a free shape stored as a placed reference (IGES entities with a
        # transformation matrix): its placement comes before the referred shape's
        if tool.IsReference_s(label):
            loc = loc.Multiplied(tool.GetLocation_s(label))
        ref = referred(label)
        name = _name(label) or _name(ref) or inherited
        if tool.IsAssembly_s(ref):
            seq = TDF_LabelSequence()
            tool.GetComponents_s(ref, seq, False)
            for i in range(1, seq.Length() + 1):
                walk(seq.Value(i), loc, name)
            return
        part = tool.GetShape_s(ref)
        subs = TDF_LabelSequence()
        tool.GetSubShapes_s(ref, subs)
        sub_names = []
        for i in range(1, subs.Length() + 1):
            s = tool.GetShape_s(subs.Value(i))
            if _name(subs.Value(i)) and not s.IsNull() and s.ShapeType() == TopAbs_FACE:
                sub_names.append((s, _name(subs.Value(i))))
        for f in _faces_of(part):
            own = next((n for s, n in sub_names if s.IsSame(f)), None)
            if own is None and part.ShapeType() == TopAbs_FACE:
                own = name
            out.append((TopoDS.Face_s(f.Moved(loc)), own or name or None, name or None))

    for i in range(1, free.Length() + 1):
        walk(free.Value(i), TopLoc_Location(), "")
    return out


def _load(path, unit: str) -> list:
    """``[(face, name, part)]`` of a CAD file; :class:`CadFileError` for a file OCCT cannot read."""
    fmt = _format(path)
    where = os.fspath(path)
    if not os.path.exists(where):
        raise FileNotFoundError(f"no such CAD file: {where}")
    if os.path.getsize(where) == 0:
        raise CadFileError(f"{where}: empty file, not {_a(fmt)} file", path=path, parameter="source")
    if fmt == "brep":
        with open(where, "rb") as fh:   # OCCT prints its complaint about a foreign file straight to stdout
            if b"CASCADE Topology" not in fh.read(256):
                raise CadFileError(f"{where}: not a BREP file (no 'CASCADE Topology' header)", path=path,
                                   parameter="source")
        shape = TopoDS_Shape()
        with quiet_messages(), _captured_messages() as said:
            try:
                ok = BRepTools.Read_s(shape, where, BRep_Builder())
            except Exception:  # noqa: BLE001 - OCCT's Standard_Failure on a damaged file
                ok = False
        if not ok or shape.IsNull():
            raise CadFileError(f"{where}: not a readable BREP file{_reason(said())}", path=path, parameter="source")
        return [(f, None, None) for f in _faces_of(shape)]
    return _named_faces_xcaf(_xcaf_document(path, fmt, unit))


@contextlib.contextmanager
def _captured_messages():
    """Send OCCT's default messenger to a temporary file for the block (instead of the
    terminal: a broken file's parser error is then part of our one-line message, not a red line
    on stdout); yields a function returning what was said."""
    messenger = Message.DefaultMessenger_s()
    printers = messenger.Printers()
    saved = [printers.Value(i) for i in range(1, printers.Length() + 1)]
    fd, log = tempfile.mkstemp(prefix="cyclidic-occt-", suffix=".log")
    os.close(fd)
    text: list = []
    try:
        for p in saved:
            messenger.RemovePrinter(p)
        capture = Message_PrinterOStream(log, False, Message_Fail)
        messenger.AddPrinter(capture)
        try:
            yield lambda: text[0] if text else ""
        finally:
            messenger.RemovePrinter(capture)
            del capture  # closes (and flushes) the file
            with open(log, encoding="utf-8", errors="replace") as fh:
                text.append(fh.read())
    finally:
        for p in saved:
            messenger.AddPrinter(p)
        os.unlink(log)


def _a(fmt: str) -> str:
    return ("an " if fmt == "iges" else "a ") + fmt.upper()


def _reason(said: str) -> str:
    """OCCT's first message, as one short clause (``" (OCCT: line 138: unexpected end of file)"``)."""
    for line in said.splitlines():
        line = re.sub(r"\x1b\[[0-9;]*m", "", line).strip(" *\t")
        line = re.sub(r"^ERR StepFile\s*:\s*(Undefined Parsing:\s*)?", "", line)
        line = re.sub(r"^Line (\d+):\s*Incorrect syntax:\s*", r"line \1: ", line)
        if line:
            return f" (OCCT: {line[:160]})"
    return ""


def _kind(surface) -> str:
    base = _basis(surface)
    for cls, nm in _KINDS:
        if isinstance(base, cls):
            return nm
    return type(base).__name__.removeprefix("Geom_")


def _basis(surface):
    while isinstance(surface, Geom_RectangularTrimmedSurface):
        surface = surface.BasisSurface()
    return surface


def _seams(face) -> bool:
    ex = TopExp.MapShapes_s
    m = TopTools_IndexedMapOfShape()
    ex(face, TopAbs_EDGE, m)
    return any(BRep_Tool.IsClosed_s(TopoDS.Edge_s(m.FindKey(i)), face) for i in range(1, m.Extent() + 1))


def _closed(face, surface, bounds) -> tuple:
    """``(closed in u, closed in v)``: the face has seam edges and spans the surface's whole
    closed range in that direction."""
    if not _seams(face):
        return (False, False)
    u0, u1, v0, v1 = bounds
    su0, su1, sv0, sv1 = surface.Bounds()
    out = []
    for closed, periodic, period, span, full in (
            (surface.IsUClosed(), surface.IsUPeriodic(), surface.UPeriod if surface.IsUPeriodic() else None,
             u1 - u0, su1 - su0),
            (surface.IsVClosed(), surface.IsVPeriodic(), surface.VPeriod if surface.IsVPeriodic() else None,
             v1 - v0, sv1 - sv0)):
        total = period() if periodic else full
        out.append(bool((closed or periodic) and np.isfinite(total) and span >= total * (1 - 1e-9)))
    return tuple(out)


def _area(face) -> float:
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, props)
    return float(props.Mass())


def _info(i, face, name, part) -> FaceInfo:
    surf = BRep_Tool.Surface_s(face)
    bounds = tuple(float(x) for x in BRepTools.UVBounds_s(face))
    kind = _kind(surf)
    return FaceInfo(index=i, name=name, surface=kind, area=_area(face), part=part, bounds=bounds,
                    closed=_closed(face, _basis(surf), bounds), reversed=face.Orientation() == TopAbs_REVERSED,
                    exact=kind in _EXACT, shape=face)


def read_faces(path, unit: str = "mm") -> list:
    """``list[FaceInfo]``: every face of a STEP (``.step``/``.stp``), IGES (``.igs``/``.iges``) or
    BREP (``.brep``) file, in file order (the product tree walked depth first, each part's faces
    in OCCT's explorer order).  ``unit``: ``"mm"`` or ``"m"`` for STEP/IGES coordinates (and
    areas); BREP is read as is."""
    return [_info(i, f, n, p) for i, (f, n, p) in enumerate(_load(path, unit))]


def _pick(infos, face, path) -> FaceInfo:
    listing = "; ".join(f.describe() for f in infos[:30]) + (" ..." if len(infos) > 30 else "")
    where = os.fspath(path)
    if not infos:
        raise FaceNotFoundError(f"{where} has no faces", path=path, parameter="face")
    if isinstance(face, (int, np.integer)) and not isinstance(face, bool):
        i = int(face)
        if -len(infos) <= i < len(infos):
            return infos[i]
        raise FaceNotFoundError(f"{where} has no face {i}: it has {len(infos)} faces: {listing}", path=path,
                                face=i, parameter="face")
    if isinstance(face, str):
        hits = [f for f in infos if f.name == face] or [f for f in infos if f.name and f.name.casefold()
                                                        == face.casefold()]
        if len(hits) == 1:
            return hits[0]
        if not hits:
            raise FaceNotFoundError(f"{where} has no face named {face!r}; its faces: {listing}", path=path,
                                    parameter="face")
        raise FaceNotFoundError(f"{where}: {len(hits)} faces are named {face!r} (faces "
                                f"{', '.join(str(f.index) for f in hits)}); choose one by index", path=path,
                                parameter="face")
    raise FaceNotFoundError(f"{where}: face must be an index or a name, got {face!r}", path=path, parameter="face")


def read_surface(path, face: int | str = 0, unit: str = "mm", closed: str = "error", samples: int = 64,
                 approx_tolerance: float = 1e-7) -> BSplineSurface:
    """The face ``face`` (index, negative from the end, or name; see :func:`read_faces`) of a
    STEP, IGES or BREP file as a :class:`~cyclidic_cad.remesh.BSplineSurface` (see the module
    text for what is exact).  Its ``name`` is the face's name, else ``"<file> face <i>"``.

    ``closed``: ``"error"`` (default) raises :class:`ClosedFaceError` for a face that closes on
    itself, ``"cut"`` accepts it cut open along its seam.  ``samples``: outline points per
    boundary edge.  ``approx_tolerance``: relative 3D tolerance of the approximation used only
    for surfaces without an exact B-spline form.

    Raises :class:`FaceNotFoundError` (listing the file's faces) for a missing index or name,
    :class:`UnsupportedSurfaceError` / :class:`ClosedFaceError` naming file and face.
    """
    info = _pick(read_faces(path, unit), face, path)
    return _convert(info.shape, name=info.name or f"{os.path.basename(os.fspath(path))} face {info.index}",
                    where=f"{os.fspath(path)}: face {info.index}" + (f" {info.name!r}" if info.name else ""),
                    path=path, index=info.index, closed=closed, samples=samples, approx_tolerance=approx_tolerance)


def surface_from_shape(shape, name: str = "face", closed: str = "error", samples: int = 64,
                       approx_tolerance: float = 1e-7) -> BSplineSurface:
    """A ``TopoDS_Face`` (or a shape holding exactly one face, or an object with ``.wrapped``)
    as a :class:`~cyclidic_cad.remesh.BSplineSurface`, converted as :func:`read_surface` does.
    For a cadquery or build123d face: ``surface_from_shape(face.wrapped)``."""
    if hasattr(shape, "wrapped"):
        shape = shape.wrapped
    if not isinstance(shape, TopoDS_Shape) or shape.IsNull():
        raise CadFaceError(f"{name}: expected a TopoDS_Face, got {type(shape).__name__}", parameter="shape")
    if shape.ShapeType() != TopAbs_FACE:
        faces = _faces_of(shape)
        if len(faces) != 1:
            raise CadFaceError(f"{name}: the shape has {len(faces)} faces, give one TopoDS_Face "
                               "(e.g. read_faces(...)[i].shape or cq_shape.Faces()[i].wrapped)", parameter="shape")
        shape = faces[0]
    return _convert(TopoDS.Face_s(shape), name=name, where=name, path=None, index=None, closed=closed,
                    samples=samples, approx_tolerance=approx_tolerance)


# ----------------------------------------------------------------------------------- conversion
def _to_bspline(face, where, path, index, approx_tolerance):
    """``(Geom_BSplineSurface, same_parameters, original Geom_Surface, periods)``: ``periods``
    ``(pu, pv)`` of a periodic B-spline made non-periodic (``None`` otherwise)."""
    surf = BRep_Tool.Surface_s(face)  # the face's location applied
    base = _basis(surf)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    kind = _kind(surf)
    if isinstance(base, Geom_BSplineSurface):
        bs = base.Copy()
        if not isinstance(bs, Geom_BSplineSurface):  # OCP hands back the dynamic type
            raise UnsupportedSurfaceError(f"{where}: could not copy its B-spline surface", path=path, face=index)
        # a periodic direction: cut to the face's range (exact knot insertion, parameters kept)
        su0, su1, sv0, sv1 = bs.Bounds()
        cu = bs.IsUPeriodic() and (u1 - u0) < bs.UPeriod() * (1 - 1e-9)
        cv = bs.IsVPeriodic() and (v1 - v0) < bs.VPeriod() * (1 - 1e-9)
        if cu or cv:
            bs.Segment(u0 if cu else su0, u1 if cu else su1, v0 if cv else sv0, v1 if cv else sv1)
        periods = (bs.UPeriod() if bs.IsUPeriodic() else None, bs.VPeriod() if bs.IsVPeriodic() else None)
        if bs.IsUPeriodic():
            bs.SetUNotPeriodic()
        if bs.IsVPeriodic():
            bs.SetVNotPeriodic()
        return bs, True, surf, periods
    # trim to the face's rectangle, except in a periodic direction the face spans fully (OCCT
    # converts whole periods of its periodic surfaces, not trimmed ones)
    full_u = base.IsUPeriodic() and (u1 - u0) >= base.UPeriod() * (1 - 1e-9)
    full_v = base.IsVPeriodic() and (v1 - v0) >= base.VPeriod() * (1 - 1e-9)
    if full_u and full_v:
        trimmed = base
    elif full_u:
        trimmed = Geom_RectangularTrimmedSurface(base, v0, v1, False)
    elif full_v:
        trimmed = Geom_RectangularTrimmedSurface(base, u0, u1, True)
    else:
        trimmed = Geom_RectangularTrimmedSurface(base, u0, u1, v0, v1)
    if kind in _EXACT:
        try:
            bs = GeomConvert.SurfaceToBSplineSurface_s(trimmed)
        except Exception as exc:  # OCCT's Standard_DomainError: a basis curve without a B-spline form
            raise UnsupportedSurfaceError(f"{where}: OCCT cannot convert its {kind} to a B-spline ({exc})",
                                          path=path, face=index) from None
    else:
        size = _face_size(face)
        approx = GeomConvert_ApproxSurface(trimmed, approx_tolerance * size, GeomAbs_C2, GeomAbs_C2, 9, 9, 64, 0)
        if not approx.HasResult():
            raise UnsupportedSurfaceError(f"{where}: its {kind} could not be approximated by a B-spline to "
                                          f"{approx_tolerance:g} of its size", path=path, face=index)
        bs = approx.Surface()
    if bs.IsUPeriodic():
        bs.SetUNotPeriodic()
    if bs.IsVPeriodic():
        bs.SetVNotPeriodic()
    return bs, _same_parameters(surf, bs, (u0, u1, v0, v1), _face_size(face)), surf, (None, None)


def _face_size(face) -> float:
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    box = Bnd_Box()
    BRepBndLib.Add_s(face, box)
    x0, y0, z0, x1, y1, z1 = box.Get()
    return float(np.linalg.norm([x1 - x0, y1 - y0, z1 - z0])) or 1.0


def _same_parameters(surf, bs, bounds, size) -> bool:
    """Whether ``bs`` evaluates like ``surf`` at the same parameters (5 x 5 points of ``bounds``)."""
    u0, u1, v0, v1 = bounds
    b0, b1, c0, c1 = bs.Bounds()
    if min(u0, u1) < b0 - 1e-12 * (1 + abs(b0)) or max(u0, u1) > b1 + 1e-12 * (1 + abs(b1)) \
            or v0 < c0 - 1e-12 * (1 + abs(c0)) or v1 > c1 + 1e-12 * (1 + abs(c1)):
        return False
    for u in np.linspace(u0, u1, 5):
        for v in np.linspace(v0, v1, 5):
            if surf.Value(float(u), float(v)).Distance(bs.Value(float(u), float(v))) > 1e-12 * size:
                return False
    return True


def _arr1(a) -> np.ndarray:
    return np.array([a.Value(i) for i in range(a.Lower(), a.Upper() + 1)], dtype=float)


def _bspline_surface(bs: Geom_BSplineSurface, outline, name) -> BSplineSurface:
    nu, nv = bs.NbUPoles(), bs.NbVPoles()
    poles = np.empty((nu, nv, 3))
    weights = np.ones((nu, nv))
    for i in range(nu):
        for j in range(nv):
            p = bs.Pole(i + 1, j + 1)
            poles[i, j] = p.X(), p.Y(), p.Z()
            weights[i, j] = bs.Weight(i + 1, j + 1)
    rational = bs.IsURational() or bs.IsVRational()
    return BSplineSurface.from_knots_mults(
        poles, _arr1(bs.UKnots()), _arr1(bs.UMultiplicities()).astype(int), _arr1(bs.VKnots()),
        _arr1(bs.VMultiplicities()).astype(int), bs.UDegree(), bs.VDegree(),
        weights if rational else None, outline=outline, name=name)


def _inner_wires(face) -> list:
    """The wires of ``face`` other than its outer wire (its holes)."""
    from OCP.TopAbs import TopAbs_WIRE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    outer = BRepTools.OuterWire_s(face)
    out, ex = [], TopExp_Explorer(face, TopAbs_WIRE)
    while ex.More():
        w = TopoDS.Wire_s(ex.Current())
        if not w.IsSame(outer):
            out.append(w)
        ex.Next()
    return out


def _outer_wire_uv(face, surf, samples, wire=None) -> np.ndarray:
    """``(k, 2)``: the outer wire's (or ``wire``'s) p-curves on ``face`` sampled ``samples``
    points per edge, in wire order (3D edge points projected onto ``surf`` where an edge has no
    p-curve)."""
    wire = BRepTools.OuterWire_s(face) if wire is None else wire
    ex = BRepTools_WireExplorer(wire, face)
    pts = []
    sas = None
    while ex.More():
        e = ex.Current()
        t = np.linspace(0.0, 1.0, samples, endpoint=False)
        if e.Orientation() == TopAbs_REVERSED:
            t = 1.0 - t
        try:
            c2 = BRepAdaptor_Curve2d(e, face)
            a, b = c2.FirstParameter(), c2.LastParameter()
            for s in a + (b - a) * t:
                q = c2.Value(float(s))
                pts.append((q.X(), q.Y()))
        except Exception:  # no p-curve stored: project the 3D edge
            if BRep_Tool.Degenerated_s(e):
                ex.Next()
                continue
            c3 = BRepAdaptor_Curve(e)
            a, b = c3.FirstParameter(), c3.LastParameter()
            sas = sas or ShapeAnalysis_Surface(surf)
            for s in a + (b - a) * t:
                q = sas.ValueOfUV(c3.Value(float(s)), 1e-9)
                pts.append((q.X(), q.Y()))
        ex.Next()
    return np.array(pts, dtype=float).reshape(-1, 2)


def _drop_repeats(p, tol) -> np.ndarray:
    keep = np.ones(len(p), bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
    p = p[keep]
    if len(p) > 1 and np.linalg.norm(p[0] - p[-1]) <= tol:
        p = p[:-1]
    return p


def _convert(face, name, where, path, index, closed, samples, approx_tolerance) -> BSplineSurface:
    if closed not in ("error", "cut"):
        raise CadFaceError(f"{where}: closed must be 'error' or 'cut', got {closed!r}", path=path, face=index,
                           parameter="closed")
    samples = int(samples)
    if samples < 2:
        raise CadFaceError(f"{where}: samples must be at least 2 per edge", path=path, face=index,
                           parameter="samples")
    surf = BRep_Tool.Surface_s(face)
    bounds = BRepTools.UVBounds_s(face)
    cl = _closed(face, _basis(surf), bounds)
    if any(cl) and closed == "error":
        dirs = " and ".join(d for d, c in zip("uv", cl) if c)
        raise ClosedFaceError(
            f"{where}: the face ({_kind(surf)}) closes on itself in {dirs} (seam edges); principal remeshing "
            "needs an open region: split the face, or pass closed='cut' to remesh it cut open along its seam",
            path=path, face=index, parameter="closed")
    bs, same, surf, periods = _to_bspline(face, where, path, index, approx_tolerance)
    size = _face_size(face)
    b0, b1, c0, c1 = bs.Bounds()
    span = np.array([b1 - b0, c1 - c0])
    lo, hi = np.array([b0, c0]), np.array([b1, c1])
    uv = _wire_on_bspline(_outer_wire_uv(face, surf, samples), bs, same, surf, periods, bounds, size, lo, hi)
    holes = []
    for w in _inner_wires(face):   # the face's holes, as polygons on the B-spline too (issue 24)
        h = _wire_on_bspline(_outer_wire_uv(face, surf, samples, w), bs, same, surf, periods, bounds, size, lo, hi)
        h = _drop_repeats(np.clip(h, [b0, c0], [b1, c1]), 1e-12 * float(span.max())) if len(h) else h
        if len(h) >= 3:
            holes.append(h)
    if len(uv):
        uv = np.clip(uv, [b0, c0], [b1, c1])
        uv = _drop_repeats(uv, 1e-12 * float(span.max()))
    if len(uv) < 3:
        raise UnsupportedSurfaceError(f"{where}: its outer wire gave no parameter polygon", path=path, face=index)
    on_box = (np.minimum.reduce([np.abs(uv[:, 0] - b0), np.abs(uv[:, 0] - b1)]) <= 1e-9 * span[0]) | \
             (np.minimum.reduce([np.abs(uv[:, 1] - c0), np.abs(uv[:, 1] - c1)]) <= 1e-9 * span[1])
    box = np.array([[b0, c0], [b1, c1]])
    fills = np.all(np.abs(np.array([uv.min(axis=0), uv.max(axis=0)]) - box) <= 1e-9 * span)
    outline = None if (np.all(on_box) and fills) else uv
    out = _bspline_surface(bs, outline, name)
    out.holes = holes
    return out


def _wire_on_bspline(uv, bs, same, surf, periods, bounds, size, lo, hi) -> np.ndarray:
    """A wire's parameter polygon ``uv: (k, 2)`` on the face's surface, as a polygon on its
    B-spline ``bs``."""
    if same:
        # p-curves of a periodic surface may sit a period away from the knot range
        for d, period in enumerate(periods):
            if period and len(uv):
                uv[:, d] += period * np.ceil((lo[d] - uv[:, d].min()) / period - 1e-9)
    else:
        # carry the outline onto the B-spline through its 3D points
        sas = ShapeAnalysis_Surface(bs)
        out = []
        prev = None
        for u, v in uv:
            p = surf.Value(float(u), float(v))
            q = sas.ValueOfUV(p, 1e-9 * size) if prev is None else sas.NextValueOfUV(prev, p, 1e-9 * size)
            prev = q
            out.append((q.X(), q.Y()))
        out = np.array(out).reshape(-1, 2)
        # points on the sides of the face's parameter rectangle stay on the matching side (the
        # conversion maps the rectangle's sides onto the B-spline's, in order): no seam ambiguity
        orig = np.array([[bounds[0], bounds[2]], [bounds[1], bounds[3]]])
        ospan = orig[1] - orig[0]
        for d in range(2):
            out[np.abs(uv[:, d] - orig[0, d]) <= 1e-9 * ospan[d], d] = lo[d]
            out[np.abs(uv[:, d] - orig[1, d]) <= 1e-9 * ospan[d], d] = hi[d]
        uv = out
    return uv
