"""Reading and writing quad meshes and net specifications: OBJ and JSON.

Both formats round-trip exactly: coordinates are written with ``repr`` (the shortest string that
reads back to the same double).  Files are written atomically.

The JSON net format (schema: ``cyclidic_cad/schema/circular_mesh.schema.json``)::

    {"vertices": [[x, y, z], ...],
     "faces": [[i, j, k, l], ...],
     "frame": {"face": f, "vertex": v, "normal": [x, y, z], "tangent": [x, y, z]},
     "creases": [{"edges": [[i, j], ...], "angle_deg": a}],
     "unit": "m"}

``frame``, ``frame.tangent``, ``creases`` and ``unit`` (``"m"`` or ``"mm"``, default ``"m"``) are
optional.  ``normal`` is the surface normal at ``vertex``; ``tangent`` the unit tangent at
``vertex`` of the arc towards the vertex that follows it in the face's list.  A positive crease
angle is a ridge: the neighbour's normal is this face's normal turned by the angle about the
shared arc's tangent, right-hand rule, the arc run as in this face's vertex order.

>>> import os, tempfile
>>> from cyclidic_cad import primitives
>>> from cyclidic_cad.mesh_io import write_obj, read_obj
>>> m = primitives.torus(nu=6, nv=4)
>>> p = os.path.join(tempfile.mkdtemp(), "t.obj")
>>> write_obj(m, p)
>>> m2 = read_obj(p)
>>> bool((m2.vertices == m.vertices).all() and (m2.faces == m.faces).all())
True
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .atomic import atomic_write_text
from .creases import Crease
from .errors import CyclidicInputError, MeshError
from .frames import Frame
from .mesh import QuadMesh

__all__ = ["NetSpec", "read_obj", "write_obj", "read_json", "write_json", "parse_spec", "spec_to_dict",
           "read_source", "SCHEMA_PATH"]

SCHEMA_PATH = os.path.join(os.path.dirname(__file__), "schema", "circular_mesh.schema.json")
UNITS = ("m", "mm")


@dataclass
class NetSpec:
    """A mesh with the optional frame, creases and unit of the JSON format."""

    mesh: QuadMesh
    frame: Frame | None = None
    creases: list = field(default_factory=list)
    unit: str = "m"
    name: str = "model"


class InputFileError(CyclidicInputError):
    """A file that cannot be read as the format it claims (names the file and the place)."""

    def __init__(self, message, *, path=None, **kw):
        self.path = None if path is None else os.fspath(path)
        super().__init__(message, **kw)


# ---------------------------------------------------------------------- OBJ
def read_obj(path) -> QuadMesh:
    """Read the vertices and quad faces of an OBJ file (``v`` and ``f`` lines; texture/normal
    indices after ``/`` are ignored; negative indices are relative).  Non-quad faces are refused
    naming the line."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputFileError(f"{path}: no such file", path=path, parameter="source")
    verts, faces = [], []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for ln, line in enumerate(fh, 1):
            parts = line.split("#", 1)[0].split()
            if not parts:
                continue
            if parts[0] == "v":
                try:
                    xyz = [float(x) for x in parts[1:4]]
                except ValueError:
                    raise InputFileError(f"{path}:{ln}: bad vertex line {line.strip()!r}", path=path) from None
                if len(xyz) != 3:
                    raise InputFileError(f"{path}:{ln}: a vertex needs 3 coordinates", path=path)
                if not all(math.isfinite(x) for x in xyz):
                    raise InputFileError(f"{path}:{ln}: vertex {len(verts)} has a non-finite coordinate {xyz}",
                                         path=path, vertex=len(verts))
                verts.append(xyz)
            elif parts[0] == "f":
                try:
                    idx = [int(p.split("/")[0]) for p in parts[1:]]
                except ValueError:
                    raise InputFileError(f"{path}:{ln}: bad face line {line.strip()!r}", path=path) from None
                if len(idx) != 4:
                    raise InputFileError(f"{path}:{ln}: face {len(faces)} has {len(idx)} vertices; only quads are "
                                         "accepted", path=path, face=len(faces))
                n = len(verts)
                faces.append([i - 1 if i > 0 else n + i for i in idx])
    if not faces:
        raise InputFileError(f"{path}: no quad faces found", path=path)
    return QuadMesh(np.array(verts, dtype=float).reshape(-1, 3), faces)


def write_obj(mesh: QuadMesh, path) -> None:
    """Write ``mesh`` as OBJ (exact round trip), atomically."""
    lines = ["# cyclidic_cad quad mesh", f"# {mesh.n_vertices} vertices, {mesh.n_faces} faces"]
    lines += ["v " + " ".join(repr(float(x)) for x in v) for v in mesh.vertices]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in mesh.faces]
    atomic_write_text(path, "\n".join(lines) + "\n")


# ---------------------------------------------------------------------- JSON
def _err(msg, source, **kw):
    return InputFileError(f"{source}: {msg}", path=source if source and os.path.exists(str(source)) else None, **kw)


def _vec3(x, where, source):
    if not isinstance(x, (list, tuple)) or len(x) != 3:
        raise _err(f"{where} must be a list of 3 numbers", source, parameter=where)
    try:
        v = [float(c) for c in x]
    except (TypeError, ValueError):
        raise _err(f"{where} must be a list of 3 numbers", source, parameter=where) from None
    if not all(math.isfinite(c) for c in v):
        raise _err(f"{where} has a non-finite value {x}", source, parameter=where)
    return v


def parse_spec(data, source: str = "<json>", name: str = "model") -> NetSpec:
    """Build a :class:`NetSpec` from parsed JSON, naming the field at fault in every error."""
    if not isinstance(data, dict):
        raise _err("the top level must be an object with 'vertices' and 'faces'", source)
    unknown = set(data) - {"vertices", "faces", "frame", "creases", "unit", "name", "$schema"}
    if unknown:
        raise _err(f"unknown field(s) {sorted(unknown)}", source, parameter=sorted(unknown)[0])
    for key in ("vertices", "faces"):
        if key not in data:
            raise _err(f"missing field '{key}'", source, parameter=key)
    if not isinstance(data["vertices"], list) or not data["vertices"]:
        raise _err("'vertices' must be a non-empty list", source, parameter="vertices")
    verts = []
    for i, v in enumerate(data["vertices"]):
        if not isinstance(v, (list, tuple)) or len(v) != 3:
            raise _err(f"vertices[{i}] must be a list of 3 numbers", source, vertex=i, parameter=f"vertices[{i}]")
        try:
            xyz = [float(c) for c in v]
        except (TypeError, ValueError):
            raise _err(f"vertices[{i}] must be a list of 3 numbers", source, vertex=i,
                       parameter=f"vertices[{i}]") from None
        if not all(math.isfinite(c) for c in xyz):
            raise _err(f"vertex {i} has a non-finite coordinate {v}", source, vertex=i, parameter=f"vertices[{i}]")
        verts.append(xyz)
    faces = []
    if not isinstance(data["faces"], list) or not data["faces"]:
        raise _err("'faces' must be a non-empty list", source, parameter="faces")
    for i, f in enumerate(data["faces"]):
        if (not isinstance(f, (list, tuple)) or len(f) != 4
                or not all(isinstance(x, int) and not isinstance(x, bool) for x in f)):
            raise _err(f"faces[{i}] must be a list of 4 vertex indices (quads only)", source, face=i,
                       parameter=f"faces[{i}]")
        faces.append(list(f))
    try:
        mesh = QuadMesh(verts, faces)
    except MeshError as exc:
        raise _err(str(exc), source, face=exc.face, vertex=exc.vertex, edge=exc.edge) from None
    frame = None
    if data.get("frame") is not None:
        fr = data["frame"]
        if not isinstance(fr, dict):
            raise _err("'frame' must be an object", source, parameter="frame")
        for key in ("face", "vertex", "normal"):
            if key not in fr:
                raise _err(f"missing field 'frame.{key}'", source, parameter=f"frame.{key}")
        bad = set(fr) - {"face", "vertex", "normal", "tangent"}
        if bad:
            raise _err(f"unknown field(s) in 'frame': {sorted(bad)}", source, parameter="frame")
        for key in ("face", "vertex"):
            if not isinstance(fr[key], int) or isinstance(fr[key], bool):
                raise _err(f"'frame.{key}' must be an integer index", source, parameter=f"frame.{key}")
        tangent = None if fr.get("tangent") is None else _vec3(fr["tangent"], "frame.tangent", source)
        frame = Frame(fr["face"], fr["vertex"], _vec3(fr["normal"], "frame.normal", source), tangent)
    creases = []
    for ci, cr in enumerate(data.get("creases") or []):
        where = f"creases[{ci}]"
        if not isinstance(cr, dict) or "edges" not in cr or "angle_deg" not in cr:
            raise _err(f"{where} must be an object with 'edges' and 'angle_deg'", source, parameter=where)
        edges = cr["edges"]
        if not isinstance(edges, list) or not edges or not all(
                isinstance(e, (list, tuple)) and len(e) == 2 and all(isinstance(x, int) for x in e) for e in edges):
            raise _err(f"{where}.edges must be a non-empty list of [i, j] vertex pairs", source,
                       parameter=f"{where}.edges")
        try:
            ang = float(cr["angle_deg"])
        except (TypeError, ValueError):
            raise _err(f"{where}.angle_deg must be a number", source, parameter=f"{where}.angle_deg") from None
        if not math.isfinite(ang):
            raise _err(f"{where}.angle_deg must be finite", source, parameter=f"{where}.angle_deg")
        creases.append(Crease.degrees(edges, ang))
    unit = data.get("unit", "m")
    if unit not in UNITS:
        raise _err(f"'unit' must be one of {list(UNITS)}, got {unit!r}", source, parameter="unit")
    return NetSpec(mesh, frame, creases, unit, str(data.get("name", name)))


def read_json(path) -> NetSpec:
    """Read a net specification (see the module docstring)."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputFileError(f"{path}: no such file", path=path, parameter="source")
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    try:
        data = json.loads(text, parse_constant=lambda c: float("nan"))
    except json.JSONDecodeError as exc:
        raise InputFileError(f"{path}:{exc.lineno}:{exc.colno}: malformed JSON: {exc.msg}", path=path) from None
    return parse_spec(data, path, os.path.splitext(os.path.basename(path))[0])


def spec_to_dict(spec: NetSpec) -> dict:
    """The JSON object of a :class:`NetSpec`."""
    out = {"vertices": [[float(x) for x in v] for v in spec.mesh.vertices],
           "faces": [[int(i) for i in f] for f in spec.mesh.faces], "unit": spec.unit}
    if spec.frame is not None:
        fr = {"face": int(spec.frame.face), "vertex": int(spec.frame.vertex), "normal": list(spec.frame.normal)}
        if spec.frame.tangent is not None:
            fr["tangent"] = list(spec.frame.tangent)
        out["frame"] = fr
    if spec.creases:
        out["creases"] = [{"edges": [list(e) for e in c.edges], "angle_deg": math.degrees(c.angle)}
                          for c in spec.creases]
    return out


def write_json(path, mesh: QuadMesh, frame: Frame | None = None, creases=(), unit: str = "m") -> None:
    """Write a net specification (exact round trip of coordinates), atomically."""
    text = json.dumps(spec_to_dict(NetSpec(mesh, frame, list(creases), unit)), indent=1)
    atomic_write_text(path, text + "\n")


def read_source(path) -> NetSpec:
    """Read ``.json`` or ``.obj`` by extension (an OBJ gives no frame and no creases)."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext == ".json":
        return read_json(path)
    if ext == ".obj":
        return NetSpec(read_obj(path), name=os.path.splitext(os.path.basename(path))[0])
    raise InputFileError(f"{path}: unknown input format {ext!r} (use .json or .obj)", path=path, parameter="source")
