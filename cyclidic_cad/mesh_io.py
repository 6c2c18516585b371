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


# ---------------------------------------------------------------------- text files
#: byte-order marks and their codecs (UTF-32 before UTF-16: its LE mark starts with UTF-16's)
_BOMS = ((b"\xef\xbb\xbf", "utf-8"), (b"\xff\xfe\x00\x00", "utf-32-le"), (b"\x00\x00\xfe\xff", "utf-32-be"),
         (b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be"))
#: the largest input file read (bytes)
MAX_INPUT_BYTES = 1 << 31


def _check_file(path: str, kind: str = "file") -> None:
    """Raise :class:`InputFileError` unless ``path`` is an existing regular file (a directory,
    FIFO, socket or device is named as such, not as a missing file)."""
    import stat
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file", path=None, parameter="source") from None
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{path}: cannot be read ({getattr(exc, 'strerror', None) or exc})", path=None,
                             parameter="source") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputFileError(f"{path}: is a directory, not a {kind}", path=path, parameter="source")
    if not stat.S_ISREG(st.st_mode):
        what = ("a named pipe (FIFO)" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "not a regular file")
        raise InputFileError(f"{path}: is {what}, not a {kind}", path=path, parameter="source")
    if st.st_size > MAX_INPUT_BYTES:
        raise InputFileError(f"{path}: {st.st_size} bytes is more than the {MAX_INPUT_BYTES} bytes read", path=path,
                             parameter="source")


def read_text(path, kind: str = "file") -> str:
    """The text of ``path``: UTF-8, or UTF-8/UTF-16/UTF-32 with a byte-order mark (the mark is
    dropped).  Undecodable bytes raise :class:`InputFileError` naming the line and byte."""
    path = os.fspath(path)
    _check_file(path, kind)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise InputFileError(f"{path}: cannot be read ({exc.strerror or exc})", path=path, parameter="source") from None
    codec = "utf-8"
    for bom, c in _BOMS:
        if data.startswith(bom):
            data, codec = data[len(bom):], c
            break
    try:
        return data.decode(codec)
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n" if codec == "utf-8" else "\n".encode(codec)) + 1
        raise InputFileError(f"{path}:{line}: not valid {codec.upper()} text (byte {exc.start}: {exc.reason})",
                             path=path, parameter="source") from None


# ---------------------------------------------------------------------- OBJ
def _obj_number(text: str, path, ln, line):
    try:
        x = float(text)
    except ValueError:
        raise InputFileError(f"{path}:{ln}: bad vertex line {line.strip()[:80]!r}", path=path) from None
    return x


def read_obj(path) -> QuadMesh:
    """Read the vertices and quad faces of an OBJ file (``v`` and ``f`` lines; texture/normal
    indices after ``/`` are ignored; negative indices are relative).  Non-quad faces are refused
    naming the line.  UTF-8 (a byte-order mark is skipped); messages number vertices from 1 as
    OBJ does."""
    path = os.fspath(path)
    text = read_text(path, "mesh file")
    verts, faces, face_lines = [], [], []
    for ln, line in enumerate(text.splitlines(), 1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        if parts[0] == "v":
            xyz = [_obj_number(x, path, ln, line) for x in parts[1:4]]
            if len(xyz) != 3:
                raise InputFileError(f"{path}:{ln}: a vertex needs 3 coordinates", path=path)
            if not all(math.isfinite(x) for x in xyz):
                raise InputFileError(f"{path}:{ln}: vertex {len(verts) + 1} has a non-finite coordinate "
                                     f"[{', '.join(parts[1:4])}]", path=path, vertex=len(verts))
            verts.append(xyz)
        elif parts[0] == "f":
            try:
                idx = [int(p.split("/")[0]) for p in parts[1:]]
            except ValueError:
                raise InputFileError(f"{path}:{ln}: bad face line {line.strip()[:80]!r}", path=path) from None
            if len(idx) != 4:
                raise InputFileError(f"{path}:{ln}: face {len(faces) + 1} has {len(idx)} vertices; only quads are "
                                     "accepted", path=path, face=len(faces))
            n = len(verts)
            for i in idx:
                if i == 0 or not -n <= i <= n:
                    raise InputFileError(f"{path}:{ln}: face {len(faces) + 1} refers to vertex {i}, but "
                                         f"{'OBJ indices start at 1' if i == 0 else f'only {n} vertices are defined before it'}",
                                         path=path, face=len(faces))
            faces.append([i - 1 if i > 0 else n + i for i in idx])
            face_lines.append(ln)
    if not faces:
        raise InputFileError(f"{path}: no quad faces found", path=path)
    try:
        return QuadMesh(np.array(verts, dtype=float).reshape(-1, 3), faces)
    except MeshError as exc:
        where = f":{face_lines[exc.face]}" if exc.face is not None and 0 <= exc.face < len(face_lines) else ""
        raise InputFileError(f"{path}{where}: {exc} (faces and vertices numbered from 0 here: OBJ line numbers "
                             "and indices are one more)", path=path, face=exc.face, vertex=exc.vertex,
                             edge=exc.edge) from None


def write_obj(mesh: QuadMesh, path) -> None:
    """Write ``mesh`` as OBJ (exact round trip), atomically."""
    lines = ["# cyclidic_cad quad mesh", f"# {mesh.n_vertices} vertices, {mesh.n_faces} faces"]
    lines += ["v " + " ".join(repr(float(x)) for x in v) for v in mesh.vertices]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in mesh.faces]
    atomic_write_text(path, "\n".join(lines) + "\n")


# ---------------------------------------------------------------------- JSON
def _err(msg, source, **kw):
    return InputFileError(f"{source}: {msg}", path=source if source and os.path.exists(str(source)) else None, **kw)


class _NonFinite:
    """What the JSON reader makes of ``NaN``, ``Infinity`` and ``-Infinity`` (not JSON numbers)."""

    def __init__(self, text):
        self.text = text

    def __repr__(self):
        return self.text


class _HugeInt(_NonFinite):
    """An integer literal of more digits than Python converts (``sys.get_int_max_str_digits``)."""


def _schema() -> dict:
    if "schema" not in _SCHEMA_CACHE:
        with open(SCHEMA_PATH, encoding="utf-8") as fh:
            _SCHEMA_CACHE["schema"] = json.load(fh)
    return _SCHEMA_CACHE["schema"]


_SCHEMA_CACHE: dict = {}
_MAX_DOUBLE_INT = int(np.finfo(float).max)
_TYPES = {"object": "an object", "array": "a list", "string": "a string", "integer": "an integer",
          "number": "a number", "boolean": "true or false", "null": "null"}


def _is_type(x, t: str) -> bool:
    if t == "object":
        return isinstance(x, dict)
    if t == "array":
        return isinstance(x, list)
    if t == "string":
        return isinstance(x, str)
    if t == "boolean":
        return isinstance(x, bool)
    if t == "null":
        return x is None
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    if t == "integer":
        return isinstance(x, int) or (isinstance(x, float) and x.is_integer())
    return t == "number"


def schema_errors(data, schema: dict | None = None, where: str = "", limit: int = 1) -> list:
    """``[(where, message), ...]`` (at most ``limit``): where ``data`` breaks the JSON Schema
    ``schema`` (default: the shipped net schema, :data:`SCHEMA_PATH`).  The keywords the shipped
    schema uses are implemented (``type``, ``required``, ``properties``, ``additionalProperties``,
    ``items``, ``minItems``, ``maxItems``, ``minimum``, ``maximum``, ``exclusiveMinimum``,
    ``exclusiveMaximum``, ``enum``, ``const``, ``not``), and one rule JSON cannot state: every
    number is finite (``NaN``/``Infinity`` are refused, and so are literals beyond the double
    range).  ``tests/core/test_io.py`` checks that ``jsonschema`` agrees on random documents."""
    schema = _schema() if schema is None else schema
    out: list = []
    _validate(data, schema, where or "the top level", out, limit)
    return out


def _validate(x, sch: dict, where: str, out: list, limit: int) -> None:
    if len(out) >= limit:
        return
    if isinstance(x, _HugeInt):
        out.append((where, f"{where} is the integer {x.text}, too many digits for any index or coordinate"))
        return
    if isinstance(x, _NonFinite):
        out.append((where, f"{where} is {x.text}, which is not a finite JSON number"))
        return
    t = sch.get("type")
    if t is not None:
        types = t if isinstance(t, list) else [t]
        if not any(_is_type(x, tt) for tt in types):
            got = ("true/false" if isinstance(x, bool) else "null" if x is None else
                   f"a string {x[:40]!r}" if isinstance(x, str) else _TYPES.get(type(x).__name__, None)
                   or ("an object" if isinstance(x, dict) else "a list" if isinstance(x, list)
                       else f"the number {x!r}"))
            out.append((where, f"{where} must be {' or '.join(_TYPES[tt] for tt in types)}, got {got}"))
            return
    if isinstance(x, float) and not math.isfinite(x):
        out.append((where, f"{where} is out of the range of a double (it reads as {x})"))
        return
    if isinstance(x, int) and not isinstance(x, bool) and abs(x) > _MAX_DOUBLE_INT and t == "number":
        out.append((where, f"{where} is an integer of {len(str(abs(x)))} digits, out of the range of a double"))
        return
    if "enum" in sch and not any(_json_equal(x, e) for e in sch["enum"]):
        out.append((where, f"'{where}' must be one of {sch['enum']}, got {x!r}"))
        return
    if "const" in sch and not _json_equal(x, sch["const"]):
        out.append((where, f"{where} must be {sch['const']!r}, got {x!r}"))
        return
    if "not" in sch:
        sub: list = []
        _validate(x, sch["not"], where, sub, 1)
        if not sub:
            out.append((where, f"{where} must not be {x!r}" + (f" ({sch['not']['description']})"
                                                               if "description" in sch["not"] else "")))
            return
    if _is_type(x, "number"):
        for key, ok, word in (("minimum", lambda v, b: v >= b, ">="), ("maximum", lambda v, b: v <= b, "<="),
                              ("exclusiveMinimum", lambda v, b: v > b, ">"),
                              ("exclusiveMaximum", lambda v, b: v < b, "<")):
            if key in sch and not ok(x, sch[key]):
                out.append((where, f"{where} must be {word} {sch[key]}, got {x!r}"))
                return
    if isinstance(x, dict):
        for k in sch.get("required", ()):
            if k not in x:
                out.append((where, f"missing field '{_join(where, k)}'"))
                return
        props = sch.get("properties", {})
        if sch.get("additionalProperties", True) is False:
            extra = sorted(k for k in x if k not in props)
            if extra:
                out.append((where, f"unknown field(s) {extra}" + (f" in '{where}'" if where != "the top level"
                                                                  else "")))
                return
        for k, v in x.items():
            if k in props:
                _validate(v, props[k], _join(where, k), out, limit)
    elif isinstance(x, list):
        n = len(x)
        if "minItems" in sch and n < sch["minItems"]:
            out.append((where, f"{where} must have at least {sch['minItems']} items, has {n}"))
            return
        if "maxItems" in sch and n > sch["maxItems"]:
            out.append((where, f"{where} must have at most {sch['maxItems']} items, has {n}"))
            return
        if "items" in sch:
            if _rows_valid(x, sch["items"]):   # a table of plain numbers that passes: no walk
                return
            for i, v in enumerate(x):
                _validate(v, sch["items"], f"{where}[{i}]" if where != "the top level" else f"[{i}]", out, limit)
                if len(out) >= limit:
                    return


_ROW_KEYS = {"type", "items", "minItems", "maxItems", "description"}
_LEAF_KEYS = {"type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "description"}


def _rows_valid(x: list, row: dict) -> bool:
    """True if every item of ``x`` is a list of plain ``int``/``float`` numbers that the array
    schema ``row`` accepts (its length bounds; its items' ``number``/``integer`` type and
    bounds), checked in bulk; False whenever anything else could be said (then the item-by-item
    walk finds the first problem and names it).  Only for row schemas of that simple form."""
    leaf = row.get("items")
    if row.get("type") != "array" or not isinstance(leaf, dict) or set(row) - _ROW_KEYS \
            or set(leaf) - _LEAF_KEYS or leaf.get("type") not in ("number", "integer"):
        return False
    lo, hi = row.get("minItems", 0), row.get("maxItems", None)
    if lo != hi or lo is None or not x:
        return False
    if not all(type(r) is list and len(r) == lo for r in x):
        return False
    flat = [v for r in x for v in r]
    if not all(type(v) is float or type(v) is int for v in flat):   # no bool, no marker types
        return False
    a = np.array(flat, dtype=object if any(type(v) is int and abs(v) > _MAX_DOUBLE_INT for v in flat) else float)
    if a.dtype == object:
        return False
    if not np.isfinite(a).all():
        return False
    if leaf["type"] == "integer" and not (a == np.round(a)).all():
        return False
    for key, ok in (("minimum", np.greater_equal), ("maximum", np.less_equal),
                    ("exclusiveMinimum", np.greater), ("exclusiveMaximum", np.less)):
        if key in leaf and not ok(a, leaf[key]).all():
            return False
    return True


def _join(where, key):
    return key if where == "the top level" else f"{where}.{key}"


def _json_equal(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    return type(a) in (int, float) and type(b) in (int, float) and a == b or a == b


def _index_of(where: str, key: str):
    """The list index in ``where`` just after ``key`` (``'vertices[3][0]'`` -> 3), or None."""
    import re
    m = re.match(rf"{re.escape(key)}\[(\d+)\]", where)
    return int(m.group(1)) if m else None


def parse_spec(data, source: str = "<json>", name: str = "model") -> NetSpec:
    """Build a :class:`NetSpec` from parsed JSON, naming the field at fault in every error.

    ``data`` is first validated against the shipped JSON Schema (:func:`schema_errors`), then
    the indices are checked against the mesh (every face index and the frame's face and vertex
    exist)."""
    errs = schema_errors(data)
    if errs:
        where, msg = errs[0]
        kw = {}
        if (v := _index_of(where, "vertices")) is not None:
            kw["vertex"] = v
        if (f := _index_of(where, "faces")) is not None:
            kw["face"] = f
            if where == f"faces[{f}]" and ("items" in msg):
                msg = f"faces[{f}] must be a list of 4 vertex indices (quads only): {msg}"
        if "vertex" in kw and ("finite" in msg or "range" in msg) and isinstance(data["vertices"][kw["vertex"]], list):
            coords = ", ".join(repr(c) for c in data["vertices"][kw["vertex"]])
            msg = f"vertex {kw['vertex']} has a non-finite coordinate [{coords}]: {msg}"
        raise _err(msg, source, parameter=where if where != "the top level" else None, **kw)
    verts = [[float(c) for c in v] for v in data["vertices"]]
    n = len(verts)
    faces = []
    for i, f in enumerate(data["faces"]):
        f = [int(x) for x in f]
        for x in f:
            if x >= n:
                shown = str(x) if x < 10 ** 15 else f"{float(x):.3g}" if x < 10 ** 300 else f"of {len(str(x))} digits"
                raise _err(f"faces[{i}] refers to vertex {shown}, but there are only {n} vertices (0 to {n - 1})", source,
                           face=i, parameter=f"faces[{i}]")
        faces.append(f)
    try:
        mesh = QuadMesh(verts, faces)
    except MeshError as exc:
        raise _err(str(exc), source, face=exc.face, vertex=exc.vertex, edge=exc.edge) from None
    frame = None
    if data.get("frame") is not None:
        fr = data["frame"]
        face, vertex = int(fr["face"]), int(fr["vertex"])
        if face >= mesh.n_faces:
            raise _err(f"frame.face is {face}, but there are only {mesh.n_faces} faces (0 to {mesh.n_faces - 1})",
                       source, parameter="frame.face")
        if vertex not in mesh.faces[face]:
            raise _err(f"frame.vertex {vertex} is not a corner of face {face} {mesh.faces[face].tolist()}", source,
                       face=face, parameter="frame.vertex")
        tangent = None if fr.get("tangent") is None else [float(c) for c in fr["tangent"]]
        frame = Frame(face, vertex, [float(c) for c in fr["normal"]], tangent)
    creases = []
    for ci, cr in enumerate(data.get("creases") or []):
        where = f"creases[{ci}]"
        edges = [(int(a), int(b)) for a, b in cr["edges"]]
        for a, b in edges:
            if a >= n or b >= n:
                raise _err(f"{where}.edges: edge [{a}, {b}] refers to a vertex beyond the {n} vertices", source,
                           parameter=f"{where}.edges")
        creases.append(Crease.degrees(edges, float(cr["angle_deg"])))
    return NetSpec(mesh, frame, creases, data.get("unit", "m"), str(data.get("name", name)))


#: deepest JSON nesting read (the net format needs 4 levels)
MAX_JSON_DEPTH = 64


def _depth_ok(text: str) -> bool:
    """Is the nesting of ``text`` at most :data:`MAX_JSON_DEPTH` (brackets outside strings)?"""
    import re
    depth = worst = 0
    for m in re.finditer(r'"(?:[^"\\]|\\.)*"|[\[{]|[\]}]', text):
        c = m.group()[0]
        if c in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                return False
        elif c in "]}":
            depth -= 1
    return True


def parse_json_text(text: str, source: str = "<json>"):
    """Parse JSON text as the net reader does: ``NaN``/``Infinity`` and integers of more digits than
    Python converts are kept as markers for :func:`schema_errors` to name, nesting deeper than
    :data:`MAX_JSON_DEPTH` is refused."""
    import sys
    if not _depth_ok(text):
        raise InputFileError(f"{source}: JSON nested deeper than {MAX_JSON_DEPTH} levels (the net format needs 4)",
                             path=source if os.path.exists(source) else None)
    limit = sys.get_int_max_str_digits() if hasattr(sys, "get_int_max_str_digits") else 4300
    try:
        return json.loads(text, parse_constant=_NonFinite,
                          parse_int=lambda t: int(t) if len(t) < limit else _HugeInt(t[:12] + "..." + t[-4:]))
    except json.JSONDecodeError as exc:
        raise InputFileError(f"{source}:{exc.lineno}:{exc.colno}: malformed JSON: {exc.msg}",
                             path=source if os.path.exists(source) else None) from None
    except RecursionError:
        raise InputFileError(f"{source}: JSON nested too deeply", path=source if os.path.exists(source) else None) \
            from None


def read_json(path) -> NetSpec:
    """Read a net specification (see the module docstring): UTF-8, or UTF-16/32 with a byte-order
    mark; validated against the shipped schema."""
    path = os.fspath(path)
    text = read_text(path, "JSON file")
    data = parse_json_text(text, path)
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
